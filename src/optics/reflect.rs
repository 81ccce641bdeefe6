use glam::Vec3;
/// Mirror reflection D - 2(D.N)N (STUB).
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}
