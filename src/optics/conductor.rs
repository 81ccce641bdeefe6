use glam::Vec3;
/// Conductor Fresnel with complex index eta + i k per channel (STUB).
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    let _ = (cos_i, eta, k);
    Vec3::NAN
}
