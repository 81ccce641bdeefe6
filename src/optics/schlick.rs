use super::fresnel::{clamp_cos, cos_transmitted, valid_index};

/// Schlick's approximation of the unpolarized dielectric Fresnel reflectance (Schlick 1994,
/// "An Inexpensive BRDF Model for Physically-based Rendering"; the seed's R(θ)):
/// R = R0 + (1 - R0)(1 - cos θ)⁵ with R0 = ((n1 - n2)/(n1 + n2))².
///
/// For `n1 <= n2` cos θ is `cos_i`. For `n1 > n2` cos θ is cos θt, the cosine on the rarer
/// side (Fresnel reflectance is reciprocal, so the approximation is applied where it is
/// accurate), and under total internal reflection the result is exactly 1, decided by the same
/// predicate as [`refract`](crate::refract) and [`fresnel_dielectric`](crate::fresnel_dielectric).
/// For glass (1.5) the error against the exact equations is at most 0.0357 on both sides.
///
/// Conventions as [`fresnel_dielectric`](crate::fresnel_dielectric): `cos_i` is |cos θi|
/// clamped to [0, 1]; `n1 == n2` (no interface) gives 0; NaN or infinite `cos_i` or an index
/// that is NaN, infinite or <= 0 gives NaN. R0 is formed in f64 (no overflow for any finite
/// indices), the polynomial in f32 (its rounding is far below the approximation error).
///
/// ```
/// use whitted::schlick;
/// assert!((schlick(1.0, 1.0, 1.5) - 0.04).abs() < 1e-7); // R0 at normal incidence
/// assert_eq!(schlick(0.0, 1.0, 1.5), 1.0); // grazing
/// assert_eq!(schlick(0.2, 1.5, 1.0), 1.0); // total internal reflection
/// assert!((schlick(0.5, 1.0, 1.5) - whitted::fresnel_dielectric(0.5, 1.0, 1.5)).abs() < 0.036);
/// assert!(schlick(0.5, 0.0, 1.5).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let Some(c) = clamp_cos(cos_i) else {
        return f32::NAN;
    };
    if !valid_index(n1) || !valid_index(n2) {
        return f32::NAN;
    }
    if n1 == n2 {
        return 0.0;
    }
    let c = if n1 > n2 {
        match cos_transmitted(c, n1, n2) {
            Some(cos_t) => cos_t as f32,
            None => return 1.0,
        }
    } else {
        c
    };
    let r = (n1 as f64 - n2 as f64) / (n1 as f64 + n2 as f64);
    let r0 = (r * r) as f32;
    let m = 1.0 - c;
    let m2 = m * m;
    r0 + (1.0 - r0) * (m2 * m2 * m)
}
