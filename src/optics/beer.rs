use glam::Vec3;
/// Beer's law transmittance exp(-sigma * distance) per channel (STUB).
pub fn beer(sigma: Vec3, distance: f32) -> Vec3 {
    let _ = (sigma, distance);
    Vec3::NAN
}
