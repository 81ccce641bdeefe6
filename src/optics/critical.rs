/// Critical angle asin(n2/n1) in radians, `None` when n1 <= n2 or on bad input (STUB).
pub fn critical_angle(n1: f32, n2: f32) -> Option<f32> {
    let _ = (n1, n2);
    None
}
