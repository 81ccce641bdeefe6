//! Ray origins for secondary rays that do not re-hit the surface they start on.
//!
//! Two methods, measured against each other: the seed's fixed `epsilon * N` perturbation
//! ([`offset_along_normal`]) and the scale-robust ulp offset of Wächter and Binder
//! ([`offset_ray_origin`]). (A third, an interval `t in (epsilon, inf)`, is just
//! [`Ray::segment`](crate::Ray::segment).)

use glam::Vec3;

/// Below this magnitude a component is offset by a fixed amount (RTG ch. 6, `origin()`).
const ORIGIN: f32 = 1.0 / 32.0;
/// The fixed offset near the origin, per unit of normal (RTG ch. 6, `float_scale()`).
const FLOAT_SCALE: f32 = 1.0 / 65536.0;
/// The offset in ulps, per unit of normal (RTG ch. 6, `int_scale()`).
const INT_SCALE: f32 = 256.0;

/// One component of Wächter and Binder's offset.
#[inline]
fn offset_component(p: f32, n: f32) -> f32 {
    if p.abs() < ORIGIN {
        return p + FLOAT_SCALE * n;
    }
    // `as` saturates and maps NaN to 0: never UB, never a panic.
    let of_i = (INT_SCALE * n) as i32;
    let bits = p.to_bits() as i32;
    // Moving the integer bits away from zero grows |p|; flip for negative p so that the
    // offset always goes the way n points.
    let moved = if p < 0.0 {
        bits.saturating_sub(of_i)
    } else {
        bits.saturating_add(of_i)
    };
    let q = f32::from_bits(moved as u32);
    // Near f32::MAX (or for a huge non-unit n) the bits run past the finite range or across
    // zero: keep p rather than return garbage.
    if q.is_finite() && (q < 0.0) == (p < 0.0) {
        q
    } else {
        p
    }
}

/// Scale-robust origin for a ray leaving a surface at `p` with unit geometric normal `n`:
/// Wächter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing
/// Gems (2019) ch. 6.
///
/// Each component is moved the way `n` points by `256 * n_i` ulps (an integer offset on the
/// float's bits, so the step grows with `|p_i|` as the rounding error of a computed hit point
/// does); components within `1/32` of zero, where ulps become tiny, are moved by the fixed
/// `n_i / 65536` instead. Pass `-n` to start below the surface (refraction, transmission).
///
/// When it fails:
/// - the hit point's error is larger than the offset: the method assumes `p` came from an
///   accurate computation (a barycentric interpolation of the vertices, or the sphere's
///   reprojection); a point computed as `o + t d` far from the ray origin, with error
///   proportional to `|o|` rather than `|p|`, can still self-intersect;
/// - geometry thinner than the offset (about `256` ulps of `|p|`, or `1/65536` near the
///   origin, so mind scenes scaled down to `1e-5` and below) is stepped over, leaking light
///   through or shadows past it;
/// - `n` must be a unit (or at least not huge) vector pointing to the intended side; at
///   grazing angles the ray may still re-enter the surface's neighbourhood;
/// - next to `±f32::MAX` a component that cannot move is returned unchanged, and a NaN
///   component stays NaN.
///
/// ```
/// use whitted::{offset_ray_origin, Vec3};
/// let p = Vec3::new(1000.0, 0.0, -3.0);
/// let up = offset_ray_origin(p, Vec3::Y);
/// assert_eq!(up, Vec3::new(1000.0, 1.0 / 65536.0, -3.0)); // near zero: a fixed step
/// let out = offset_ray_origin(p, Vec3::X);
/// assert_eq!(out.x.to_bits(), 1000f32.to_bits() + 256); // 256 ulps further out
/// let below = offset_ray_origin(p, -Vec3::Z);
/// assert!(below.z < -3.0);
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
#[inline]
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    Vec3::new(
        offset_component(p.x, n.x),
        offset_component(p.y, n.y),
        offset_component(p.z, n.z),
    )
}

/// The seed's perturbed origin `p + eps * n` ("perturb the starting point of the reflected ray
/// to be slightly away from the object, from R(t_int) to R(t_int) + epsilon N").
///
/// When it fails: `eps` is an absolute length, so it is right for one scene scale only.
/// Far from the origin (`eps` below about half an ulp of `|p|`, e.g. `eps = 1e-4` at
/// `|p| > 1e3`) the point does not move at all and the ray re-hits its own surface (acne);
/// for small scenes (features comparable to `eps`) the ray starts beyond nearby or thin
/// geometry (light leaks, missing contact shadows). `eps` and `n` are not checked; NaN
/// propagates.
///
/// ```
/// use whitted::{offset_along_normal, Vec3};
/// assert_eq!(offset_along_normal(Vec3::ONE, Vec3::Y, 0.5), Vec3::new(1.0, 1.5, 1.0));
/// // Too far from the origin for this epsilon: nothing moves.
/// let p = Vec3::new(1e4, 0.0, 0.0);
/// assert_eq!(offset_along_normal(p, Vec3::X, 1e-4), p);
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
#[inline]
pub fn offset_along_normal(p: Vec3, n: Vec3, eps: f32) -> Vec3 {
    p + n * eps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_move_to_the_normal_side() {
        for p in [Vec3::new(-5.0, 7.0, 0.01), Vec3::new(1e20, -1e-20, -1e5)] {
            for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
                let q = offset_ray_origin(p, n);
                assert!((q - p).dot(n) > 0.0, "{p:?} {n:?} {q:?}");
            }
        }
        let m = Vec3::splat(f32::MAX);
        assert_eq!(offset_ray_origin(m, Vec3::ONE.normalize()), m);
        assert_eq!(offset_along_normal(Vec3::ZERO, Vec3::X, 2.0), Vec3::X * 2.0);
    }
}
