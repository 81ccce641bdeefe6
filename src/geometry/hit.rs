use glam::Vec3;

/// The nearest intersection found along a [`Ray`](crate::Ray).
///
/// ```
/// use whitted::{ray_plane, Ray, Vec3};
/// let hit = ray_plane(&Ray::new(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y), Vec3::Y, 0.0).unwrap();
/// assert_eq!(hit.t, 2.0);
/// assert_eq!(hit.normal, Vec3::Y);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit, in units of the ray's `dir`.
    pub t: f32,
    /// The hit point (for spheres reprojected onto the surface).
    pub point: Vec3,
    /// Unit geometric normal: outward for spheres, `normalize((b-a)x(c-a))` for triangles,
    /// the normalised plane normal for planes. Not flipped toward the ray.
    pub normal: Vec3,
    /// Barycentric coordinate of `b` (triangles; 0 otherwise).
    pub u: f32,
    /// Barycentric coordinate of `c` (triangles; 0 otherwise).
    pub v: f32,
}
