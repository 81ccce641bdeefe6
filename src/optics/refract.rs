use super::fresnel::{clamp_cos, cos_transmitted, valid_index};
use glam::Vec3;

/// Refraction of the unit direction `d` through an interface with unit normal `n`, from index
/// `n1` (the medium `d` travels in) into `n2`, by Snell's law; `None` under total internal
/// reflection or on invalid input.
///
/// The seed's transmitted ray (Whitted 1980; Heckbert's form):
/// D_t = D (n1/n2) - N ((n1/n2) D·N + sqrt(1 - (n1/n2)² (1 - (D·N)²))),
/// with `n` first flipped to face the incoming side when D·N > 0.
///
/// - Returns `None` exactly when [`fresnel_dielectric_sp`](crate::fresnel_dielectric_sp)
///   (and [`fresnel_dielectric`](crate::fresnel_dielectric), [`schlick`](crate::schlick))
///   report total internal reflection for `cos_i = d.dot(n).abs()` (the f32 dot product of
///   glam), and the square root argument is evaluated by the same code: the trace can rely on
///   `refract` and the Fresnel weight agreeing, also one ulp from the critical angle.
/// - `n1 == n2` returns `d` unchanged (bit for bit), grazing included; η = n1/n2 within 1e-7
///   of 1 gives no spurious TIR (only the real, near-90° critical angle for n1 > n2).
/// - `None` for a NaN or infinite component, a zero `d` or `n`, an index that is NaN,
///   infinite or <= 0, or (far outside the unit-vector contract) an f32 `d·n` that overflows.
///
/// The radicand 1 - η²(1 - cos²θi) is computed in f64 as cos²θi + (1 - η²)(1 - cos θi)(1 + cos θi)
/// (no cancellation at η → 1), and each output component is rounded once from f64. The output
/// has unit length up to the rounding of the inputs when `d` and `n` are unit.
///
/// ```
/// use whitted::{refract, Vec3};
/// // 45° from air into glass: sin θt = sin 45° / 1.5.
/// let d = Vec3::new(1.0, -1.0, 0.0).normalize();
/// let t = refract(d, Vec3::Y, 1.0, 1.5).unwrap();
/// assert!((t.x - core::f32::consts::FRAC_1_SQRT_2 / 1.5).abs() < 1e-7);
/// assert!(t.y < 0.0);
/// // The same ray leaving glass at 45° is beyond the critical angle (41.8°).
/// assert_eq!(refract(d, Vec3::Y, 1.5, 1.0), None);
/// // The normal is flipped to face the ray.
/// assert_eq!(refract(d, -Vec3::Y, 1.0, 1.5), Some(t));
/// assert_eq!(refract(d, Vec3::Y, 1.0, 0.0), None);
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn refract(d: Vec3, n: Vec3, n1: f32, n2: f32) -> Option<Vec3> {
    if !d.is_finite() || !n.is_finite() || !valid_index(n1) || !valid_index(n2) {
        return None;
    }
    if d == Vec3::ZERO || n == Vec3::ZERO {
        return None;
    }
    if n1 == n2 {
        return Some(d); // no interface
    }
    let dn = d.dot(n);
    let n = if dn > 0.0 { -n } else { n };
    let cos_i = clamp_cos(dn.abs())?;
    let cos_t = cos_transmitted(cos_i, n1, n2)?;
    // D_t = η D + (η cos θi - cos θt) N, with cos θi = -D·N for the flipped N.
    let eta = n1 as f64 / n2 as f64;
    let k = eta * cos_i as f64 - cos_t;
    let component = |dc: f32, nc: f32| (eta * dc as f64 + k * nc as f64) as f32;
    Some(Vec3::new(
        component(d.x, n.x),
        component(d.y, n.y),
        component(d.z, n.z),
    ))
}
