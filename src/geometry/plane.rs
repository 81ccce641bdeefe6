use crate::{Hit, Ray};
use glam::Vec3;

/// Two-sided ray/plane intersection with the plane `{p : normal.p = offset}` (STUB).
pub fn ray_plane(ray: &Ray, normal: Vec3, offset: f32) -> Option<Hit> {
    let _ = (ray, normal, offset);
    None
}
