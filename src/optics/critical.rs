use super::fresnel::valid_index;

/// Critical angle of total internal reflection, in radians: θc = asin(n2/n1) for a ray in the
/// denser medium `n1` meeting the rarer `n2`; `None` when `n1 <= n2` (no total internal
/// reflection is possible) or when an index is NaN, infinite or <= 0.
///
/// Convention: `n1` is the medium the ray travels in, as everywhere in this crate, and θc is
/// measured in that medium. The seed states the same angle from the other side ("for
/// n1 < n2 the critical angle is θ2 = arcsin(n1/n2)", n2 being the denser medium there);
/// ours is that formula with the indices named by the ray's side.
///
/// Evaluated as `libm::asin` of the f64 quotient, rounded once: within 1 ulp of exact, also as
/// n1/n2 → 1 where an f32 quotient would lose digits (θc → 90°). Incidence at angles above θc
/// (cos θi < cos θc) is totally reflected by [`refract`](crate::refract) and the Fresnel
/// functions, up to the rounding of cos θc.
///
/// ```
/// use whitted::critical_angle;
/// let theta = critical_angle(1.5, 1.0).unwrap(); // glass -> air, 41.81°
/// assert!((theta.to_degrees() - 41.810_31).abs() < 1e-4);
/// assert_eq!(critical_angle(1.0, 1.5), None); // air -> glass: no TIR
/// assert_eq!(critical_angle(1.5, 1.5), None);
/// assert_eq!(critical_angle(1.5, f32::NAN), None);
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn critical_angle(n1: f32, n2: f32) -> Option<f32> {
    if !valid_index(n1) || !valid_index(n2) || n1 <= n2 {
        return None;
    }
    Some(libm::asin(n2 as f64 / n1 as f64) as f32)
}
