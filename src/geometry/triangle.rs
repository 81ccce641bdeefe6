use crate::{Hit, Ray};
use glam::Vec3;

/// Which ray/triangle test to use.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TriangleTest {
    /// Woop, Benthin and Wald 2013: no ray ever slips through a shared edge or vertex.
    #[default]
    Watertight,
    /// Möller–Trumbore 1997: faster, may leak at shared edges.
    MollerTrumbore,
}

/// Watertight ray/triangle intersection (STUB: to be implemented).
pub fn ray_triangle(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    let _ = (ray, a, b, c);
    None
}

/// Möller–Trumbore ray/triangle intersection (STUB: to be implemented).
pub fn ray_triangle_fast(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    let _ = (ray, a, b, c);
    None
}
