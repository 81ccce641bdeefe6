use glam::Vec3;

/// Mirror reflection of the direction `d` about the unit normal `n`: D - 2(D·N)N (the law of
/// reflection, the seed's reflected ray; pbrt-v4 `Reflect` with the incoming sign convention).
///
/// The side of `n` does not matter (`n` and `-n` give the same result). The dot product and
/// each component are evaluated in f64 and rounded once, so for unit `d` and `n` the result
/// has unit length within a few ulps (the rounding of the inputs' own lengths dominates).
/// A NaN or infinite component in `d` or `n` gives all-NaN.
///
/// ```
/// use whitted::{reflect, Vec3};
/// let r = reflect(Vec3::new(1.0, -1.0, 0.0), Vec3::Y);
/// assert_eq!(r, Vec3::new(1.0, 1.0, 0.0));
/// assert_eq!(reflect(Vec3::new(1.0, -1.0, 0.0), -Vec3::Y), r);
/// assert!(reflect(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    if !d.is_finite() || !n.is_finite() {
        return Vec3::NAN;
    }
    let (dx, dy, dz) = (d.x as f64, d.y as f64, d.z as f64);
    let (nx, ny, nz) = (n.x as f64, n.y as f64, n.z as f64);
    let two_dn = 2.0 * (dx * nx + dy * ny + dz * nz);
    Vec3::new(
        (dx - two_dn * nx) as f32,
        (dy - two_dn * ny) as f32,
        (dz - two_dn * nz) as f32,
    )
}
