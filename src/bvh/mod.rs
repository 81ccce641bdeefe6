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
//! whitted's own wide BVHs ([`WideBvh`]: [`Bvh8`] and [`Bvh4`], files `wide_*.rs`) are
//! converted once on the host from a binary one ([`build_bvh8`], [`OwnedWideBvh::from_bvh`]);
//! their nodes hold 8 or 4 children's boxes in structure-of-arrays lanes (one 4-lane slab test
//! per group of four, `lanes.rs`), and their leaves are whole [`Triangle4`](crate::Triangle4)
//! blocks, with the same contract: validated in one pass, bounded and memory-safe on any input.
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
mod lanes;
mod node;
#[cfg(feature = "obvhs")]
mod occlusion_order;
#[cfg(feature = "obvhs")]
mod spatial_build;
mod traverse;
mod validate;
#[cfg(feature = "obvhs")]
mod wide_build;
mod wide_node;
mod wide_packet;
mod wide_packet_closest;
mod wide_traverse;
mod wide_validate;

pub use aabb::{inv_dir, ray_aabb, SLAB_FAR_SCALE};
#[cfg(feature = "obvhs")]
pub use build::{build_bvh, BuildQuality, OwnedBvh};
pub use node::{BvhError, BvhNode, MAX_TRAVERSAL_DEPTH};
#[cfg(feature = "obvhs")]
pub use occlusion_order::{OCCLUSION_BLOCK_COST, OCCLUSION_NODE_COST};
pub(crate) use traverse::closest_step;
pub use traverse::{Bvh, PRUNE_MARGIN};
#[cfg(feature = "obvhs")]
pub use wide_build::{
    build_bvh4, build_bvh4_with_params, build_bvh8, OwnedBvh4, OwnedBvh8, OwnedWideBvh,
    WideBuilder, BVH4_LEAF_PRIMS,
};
pub use wide_node::{Bvh4Node, Bvh8Node, WideNode, BVH4_WIDTH, EMPTY_CHILD, EMPTY_SLOT};
pub use wide_packet::{Bvh8PacketStack, WidePacketStack};
pub use wide_traverse::{
    wide_stack_size, Bvh4, Bvh4Stack, Bvh8, Bvh8Stack, WideBvh, WideStack, BVH4_STACK_SIZE,
    BVH8_STACK_SIZE,
};
pub use wide_validate::{ValidBvh4, ValidBvh8, ValidWideBvh};
