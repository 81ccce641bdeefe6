//! Traversal of a caller-supplied binary BVH in obvhs's `Bvh2` node layout.
//!
//! The kernel part ([`BvhNode`], [`Bvh`], [`ray_aabb`]) is `no_std`, allocation-free and
//! panic-free: [`Bvh::validate`] checks a BVH in one pass, and [`Bvh::closest_hit`] /
//! [`Bvh::any_hit`] stay bounded and memory-safe even on a BVH that was never validated, with a
//! fixed stack of [`MAX_TRAVERSAL_DEPTH`] entries whose overflow is reported
//! ([`BvhError::StackOverflow`]), never silently dropped. The BVH itself never looks at
//! geometry: the caller's closure intersects primitives by id.
//!
//! With feature `obvhs` (std), [`build_bvh`] builds one from triangles and spheres and
//! [`OwnedBvh::as_bvh`] lends obvhs's own node array to the kernel without copying.
//!
//! ```
//! use whitted::{bvh::{build_bvh, BuildQuality}, Ray, Vec3};
//! let spheres = [(Vec3::new(0.0, 0.0, -4.0), 1.0)];
//! let owned = build_bvh(&[], &spheres, BuildQuality::Medium);
//! let bvh = owned.as_bvh();
//! bvh.validate(spheres.len()).unwrap();
//! let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
//! assert_eq!(bvh.any_hit(&ray, |id| id == 0), Ok(true));
//! ```

mod aabb;
#[cfg(feature = "obvhs")]
mod build;
#[cfg(feature = "obvhs")]
mod build4;
mod lanes;
mod node;
mod node4;
mod traverse;
mod traverse4;
mod validate;
mod validate4;

pub use aabb::{inv_dir, ray_aabb, SLAB_FAR_SCALE};
#[cfg(feature = "obvhs")]
pub use build::{build_bvh, BuildQuality, OwnedBvh};
#[cfg(feature = "obvhs")]
pub use build4::{
    build_bvh4, build_bvh4_with_params, build_bvh8, OwnedBvh4, OwnedBvh8, OwnedWideBvh,
    WideBuilder, BVH4_LEAF_PRIMS,
};
pub use node::{BvhError, BvhNode, MAX_TRAVERSAL_DEPTH};
pub use node4::{Bvh4Node, Bvh8Node, WideNode, BVH4_WIDTH, EMPTY_CHILD, EMPTY_SLOT};
pub use traverse::{Bvh, PRUNE_MARGIN};
pub use traverse4::{
    Bvh4, Bvh4Stack, Bvh8, Bvh8Stack, WideBvh, WideStack, BVH4_STACK_SIZE, BVH8_STACK_SIZE,
};
