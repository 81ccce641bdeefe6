//! Rays, hits and ray/primitive intersection.
//!
//! Every intersection returns the nearest hit with `t` in the open interval `(t_min, t_max)`,
//! the hit point, the unit *geometric* normal (never flipped toward the ray) and, for triangles,
//! the barycentrics of `b` and `c`. Directions need not be normalised: `t` is in units of `dir`.
//! Invalid input (NaN or infinite components, a zero direction, radius <= 0, a degenerate
//! triangle, a zero plane normal) gives `None`, never a hit and never a panic.

mod hit;
mod offset;
mod plane;
mod ray;
mod sphere;
mod triangle;
mod triangle4;
mod triangle4_fast;

pub use hit::Hit;
pub use offset::{offset_along_normal, offset_ray_origin};
pub use plane::ray_plane;
pub use ray::Ray;
pub use sphere::{ray_sphere, ray_sphere_naive, SphereTest};
pub(crate) use triangle::triangle_normal;
pub use triangle::{
    ray_triangle, ray_triangle_fast, ray_triangle_pre, TriangleTest, WatertightRay,
};
pub(crate) use triangle4::Deferred;
pub use triangle4::Triangle4;
