use glam::Vec3;
/// Refraction by Snell's law, `None` on total internal reflection or bad input (STUB).
pub fn refract(d: Vec3, n: Vec3, n1: f32, n2: f32) -> Option<Vec3> {
    let _ = (n, n1, n2);
    Some(d)
}
