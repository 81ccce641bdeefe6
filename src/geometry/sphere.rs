use crate::{Hit, Ray};
use glam::Vec3;

/// Which ray/sphere root finder to use.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SphereTest {
    /// Discriminant from |f - (f.d)d| and the citardauq root (Haines et al., RTG ch. 7).
    #[default]
    Stable,
    /// The textbook quadratic b^2 - 4ac with (-b -/+ sqrt)/2a.
    Naive,
}

/// Ray/sphere intersection, numerically stable form (STUB: to be implemented).
pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<Hit> {
    let _ = (ray, center, radius);
    None
}

/// Ray/sphere intersection, textbook quadratic (STUB: to be implemented).
pub fn ray_sphere_naive(ray: &Ray, center: Vec3, radius: f32) -> Option<Hit> {
    let _ = (ray, center, radius);
    None
}
