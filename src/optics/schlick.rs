/// Schlick's approximation (STUB).
pub fn schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let _ = (cos_i, n1, n2);
    f32::NAN
}
