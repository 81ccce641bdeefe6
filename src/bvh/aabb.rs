use glam::Vec3;

/// Unit roundoff of f32, u = 2^-24.
const UNIT_ROUNDOFF: f32 = f32::EPSILON * 0.5;

/// pbrt's γ(3) = 3u / (1 - 3u): the relative error bound of a slab distance (o - b) * (1/d).
const GAMMA3: f32 = 3.0 * UNIT_ROUNDOFF / (1.0 - 3.0 * UNIT_ROUNDOFF);

/// Ize 2013, "Robust BVH Ray Traversal": scaling t_far by 1 + 2γ(3) makes the slab test
/// conservative (a box the exact ray touches is never culled by rounding).
///
/// ```
/// let s = whitted::bvh::SLAB_FAR_SCALE;
/// assert!(s > 1.0 && s < 1.0 + 4.0 * f32::EPSILON);
/// ```
pub const SLAB_FAR_SCALE: f32 = 1.0 + 2.0 * GAMMA3;

/// The same padding for negative distances (moves them toward +infinity).
pub(super) const SLAB_FAR_SCALE_NEG: f32 = 1.0 - 2.0 * GAMMA3;

/// Grows an upper bound `t` by 2γ(3) relative, toward +infinity (NaN stays NaN).
#[inline(always)]
pub(super) fn pad_far(t: f32) -> f32 {
    if t > 0.0 {
        t * SLAB_FAR_SCALE
    } else {
        t * SLAB_FAR_SCALE_NEG
    }
}

/// The componentwise reciprocal `1 / dir` used by [`ray_aabb`]; `±0.0` gives `±inf`
/// (IEEE division, so the sign of a `-0.0` component is kept).
///
/// ```
/// use whitted::{bvh::inv_dir, Vec3};
/// let i = inv_dir(Vec3::new(2.0, -0.0, 0.0));
/// assert_eq!(i.x, 0.5);
/// assert_eq!(i.y, f32::NEG_INFINITY);
/// assert_eq!(i.z, f32::INFINITY);
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn inv_dir(dir: Vec3) -> Vec3 {
    inv_dir4(dir).into()
}

/// [`inv_dir`] as a `Vec3A` (four lanes, the fourth unused).
///
/// One 4-lane division (the same IEEE quotient per lane as three scalar ones): a wide walk's
/// set-up waits on it, and the closest-hit walks run 0.7-1.3 % fewer instructions than with
/// three divisions (docs/performance.md, phase 12). The wide walks also take the ray's
/// octant from its sign bits in one instruction.
#[inline(always)]
pub(crate) fn inv_dir4(dir: Vec3) -> glam::Vec3A {
    glam::Vec3A::ONE / glam::Vec3A::from(dir)
}

/// The reciprocal that far-plane distances are computed with, and whether those distances
/// still need [`pad_far`] afterwards: for a segment starting at `t_min >= 0`, `1 / d` scaled
/// by [`SLAB_FAR_SCALE`] once per ray (the padded reciprocal of madmann91's `bvh` library);
/// otherwise `1 / d` itself, each distance padded after the product.
///
/// Why the two are equally conservative: the exact far distance `F = (b - o) / d` is computed
/// either as `fl(fl(fl(b - o) · fl(1/d)) · S)` or as `fl(fl(b - o) · fl(fl(1/d) · S))`: `F · S`
/// under four roundings in both, so Ize's bound `S (1 - u)^4 >= 1` covers both when `F >= 0`.
/// Scaling the product grows a negative distance toward zero, but scaling the reciprocal
/// grows it away from zero, which could cull a flat box crossed at negative `t`; a negative
/// distance is exactly a negative `F` (IEEE subtraction and multiplication keep the exact
/// sign), so with `t_min >= 0` such a box is behind the segment and culled rightly.
#[inline(always)]
pub(super) fn far_reciprocal(inv: Vec3, t_min: f32) -> (Vec3, bool) {
    if pads_products(t_min) {
        (inv, true)
    } else {
        (inv * SLAB_FAR_SCALE, false)
    }
}

/// True if a segment from `t_min` pads its far distances after the product (`t_min < 0` or
/// NaN), false if through the reciprocal ([`far_reciprocal`]).
#[inline(always)]
pub(super) fn pads_products(t_min: f32) -> bool {
    t_min.is_nan() || t_min < 0.0
}

/// Conservative ray/box slab test (Kay & Kajiya 1986 slabs; Ize 2013 robust far bound).
///
/// Returns the entry distance `max(t_min, t_near)` when the segment `[t_min, t_max]` of
/// `origin + t * dir` overlaps the box `[min, max]`, else `None`. `inv_dir` is
/// [`inv_dir`]`(dir)`. Boundaries count as inside.
///
/// Robustness:
/// - the far distances (and `t_max`) are grown by [`SLAB_FAR_SCALE`], so rounding never
///   culls a box the exact ray touches: for `t_min >= 0` the far distances are computed with
///   `1 / d` scaled by it (one multiplication per ray in the BVH walks), otherwise each
///   distance is scaled toward +infinity, which is as conservative (its proof is at the
///   crate-private `far_reciprocal`);
/// - a slab distance that is NaN (`0 * inf`: a ray parallel to an axis whose origin lies
///   exactly on the slab plane, including `-0.0` direction components) or a NaN box coordinate
///   imposes no constraint on that axis, so the test errs toward "hit";
/// - an inverted box (`min > max` on an axis, like obvhs's `Aabb::INVALID`) is empty and is
///   missed (unless it is inverted by less than the padding);
/// - a NaN `t_min` or `t_max` gives `None`.
///
/// Comparisons are explicit (not `f32::min`/SIMD min), so the result is the same bits on
/// every instruction set.
///
/// ```
/// use whitted::{bvh::{inv_dir, ray_aabb}, Vec3};
/// let (o, d) = (Vec3::new(-2.0, 0.5, 0.5), Vec3::X);
/// let inv = inv_dir(d);
/// assert_eq!(ray_aabb(o, inv, 0.0, f32::INFINITY, Vec3::ZERO, Vec3::ONE), Some(2.0));
/// assert_eq!(ray_aabb(o, inv, 0.0, 1.0, Vec3::ZERO, Vec3::ONE), None); // segment too short
/// // Origin exactly on the y = 0 face, moving along it: 0 * inf = NaN is handled.
/// let on_face = Vec3::new(-2.0, 0.0, 0.5);
/// assert_eq!(ray_aabb(on_face, inv, 0.0, f32::INFINITY, Vec3::ZERO, Vec3::ONE), Some(2.0));
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_aabb(
    origin: Vec3,
    inv_dir: Vec3,
    t_min: f32,
    t_max: f32,
    min: Vec3,
    max: Vec3,
) -> Option<f32> {
    let mut t0 = t_min;
    let mut t1 = pad_far(t_max);
    let (inv_far, pad_products) = far_reciprocal(inv_dir, t_min);
    let axes = [
        (origin.x, inv_dir.x, inv_far.x, min.x, max.x),
        (origin.y, inv_dir.y, inv_far.y, min.y, max.y),
        (origin.z, inv_dir.z, inv_far.z, min.z, max.z),
    ];
    for (o, inv, inv_far, lo, hi) in axes {
        // Pick the entry plane by the sign of 1/d (pbrt's dirIsNeg), not by comparing the two
        // distances: with a parallel ray on a face one distance is NaN and cannot be ordered.
        let (entry, exit) = if inv.is_sign_negative() {
            (hi, lo)
        } else {
            (lo, hi)
        };
        let near = (entry - o) * inv;
        let far = (exit - o) * inv_far;
        let far = if pad_products { pad_far(far) } else { far };
        // A NaN distance fails both comparisons and leaves the interval unchanged.
        if near > t0 {
            t0 = near;
        }
        if far < t1 {
            t1 = far;
        }
    }
    if t0 <= t1 {
        Some(t0)
    } else {
        None
    }
}

/// For the box-test tests: an endless xorshift draw (seeded) from the values that stress a
/// slab test (±0, ±inf, NaN, huge, tiny, small dyadics).
#[cfg(test)]
pub(super) fn special_values(seed: u64) -> impl FnMut() -> f32 {
    const VALUES: [f32; 13] = [
        f32::NEG_INFINITY,
        -1e30,
        -2.0,
        -1.0,
        -0.0,
        0.0,
        1e-30,
        0.5,
        1.0,
        3.0,
        1e30,
        f32::INFINITY,
        f32::NAN,
    ];
    let mut next = xorshift(seed);
    move || VALUES[(next() % VALUES.len() as u64) as usize]
}

/// For the box-test draws: a xorshift64 stream from `seed` (non-zero).
#[cfg(test)]
pub(super) fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}

/// For the box-test tests: an endless seeded draw of `(origin, dir, t_min, lo, hi)` whose box
/// the ray leaves on one axis within a few ulps of where it enters it on another (non-dyadic
/// coordinates, crossings at positive and negative `t`, `t_min` zero, positive or negative),
/// so that the rounding of each slab distance and of the padding decides hit or miss.
#[cfg(test)]
pub(super) fn grazing_cases(seed: u64) -> impl FnMut() -> (Vec3, Vec3, f32, Vec3, Vec3) {
    let mut next = xorshift(seed);
    move || {
        let mut unit = || (next() >> 40) as f32 / (1u64 << 24) as f32;
        let o = Vec3::new(unit(), unit(), unit()) * 8.0 - 4.0;
        let d = Vec3::new(unit(), unit(), unit()) * 2.0 - 1.0;
        let t_exit = unit() * 12.0 - 4.0;
        let t_min = [0.0, unit(), -8.0 * unit()][(next() % 3) as usize];
        let ulps = (next() % 17) as i32 - 8;
        let t_entry = f32::from_bits(t_exit.to_bits().wrapping_add_signed(ulps));
        let a = (next() % 3) as usize;
        let b = (a + 1) % 3;
        let (mut lo, mut hi) = ([-1e3f32; 3], [1e3f32; 3]);
        // Axis a: the exit plane at t_exit; axis b: the entry plane at t_entry.
        let (exit, entry) = (o[a] + t_exit * d[a], o[b] + t_entry * d[b]);
        (lo[a], hi[a]) = if d[a] > 0.0 {
            (exit - 64.0, exit)
        } else {
            (exit, exit + 64.0)
        };
        (lo[b], hi[b]) = if d[b] > 0.0 {
            (entry, entry + 64.0)
        } else {
            (entry - 64.0, entry)
        };
        (o, d, t_min, Vec3::from_array(lo), Vec3::from_array(hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_is_ize_bound() {
        // 1 + 2γ(3) = 1 + 6u/(1-3u) with u = 2^-24, computed in f64.
        let u = 2f64.powi(-24);
        let exact = 1.0 + 6.0 * u / (1.0 - 3.0 * u);
        assert_eq!(SLAB_FAR_SCALE, exact as f32);
        assert_eq!(SLAB_FAR_SCALE.to_bits(), 0x3f80_0003);
    }

    #[test]
    fn negative_zero_and_parallel_rays() {
        let inv = inv_dir(Vec3::new(-0.0, 0.0, -1.0));
        let o = Vec3::new(0.0, 1.0, 5.0); // on the x = 0 and y = 1 faces
        let hit = ray_aabb(o, inv, 0.0, f32::INFINITY, Vec3::ZERO, Vec3::ONE);
        assert_eq!(hit, Some(4.0));
        // Parallel and outside the y slab: miss.
        let o = Vec3::new(0.5, 1.5, 5.0);
        assert_eq!(
            ray_aabb(o, inv, 0.0, f32::INFINITY, Vec3::ZERO, Vec3::ONE),
            None
        );
    }

    #[test]
    fn nan_box_is_entered_inverted_box_missed() {
        let inv = inv_dir(Vec3::X);
        let o = Vec3::new(-1.0, 0.5, 0.5);
        let nan = Vec3::new(f32::NAN, 0.0, 0.0);
        assert_eq!(ray_aabb(o, inv, 0.0, 9.0, nan, Vec3::ONE), Some(0.0));
        assert_eq!(ray_aabb(o, inv, 0.0, 9.0, Vec3::ONE, Vec3::ZERO), None);
        assert_eq!(ray_aabb(o, inv, f32::NAN, 9.0, Vec3::ZERO, Vec3::ONE), None);
        assert_eq!(ray_aabb(o, inv, 0.0, f32::NAN, Vec3::ZERO, Vec3::ONE), None);
    }

    #[test]
    fn flat_boxes_are_hit_at_negative_and_positive_t() {
        // A box of zero width in x, crossed at t = -1 and at t = 1: its near and far
        // distances are equal, so only the padding keeps it. At negative t the far distance
        // must grow toward zero, which the padded reciprocal would not do (it is used for
        // t_min >= 0 only).
        let (o, inv) = (Vec3::ZERO, inv_dir(Vec3::X));
        let behind = (Vec3::new(-1.0, -1.0, -1.0), Vec3::new(-1.0, 1.0, 1.0));
        let ahead = (Vec3::new(1.0, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0));
        assert_eq!(
            ray_aabb(o, inv, -10.0, 10.0, behind.0, behind.1),
            Some(-1.0)
        );
        assert_eq!(ray_aabb(o, inv, -10.0, 10.0, ahead.0, ahead.1), Some(1.0));
        assert_eq!(ray_aabb(o, inv, 0.0, 10.0, ahead.0, ahead.1), Some(1.0));
        assert_eq!(ray_aabb(o, inv, 0.0, 10.0, behind.0, behind.1), None);
        // The same along -x (a negative reciprocal).
        let inv = inv_dir(-Vec3::X);
        assert_eq!(ray_aabb(o, inv, -10.0, 10.0, ahead.0, ahead.1), Some(-1.0));
        assert_eq!(ray_aabb(o, inv, 0.0, 10.0, behind.0, behind.1), Some(1.0));
        // The padded reciprocal itself: one rounding of 1/d times SLAB_FAR_SCALE.
        let inv = Vec3::new(0.5, -0.5, f32::NEG_INFINITY);
        assert_eq!(far_reciprocal(inv, 0.0), (inv * SLAB_FAR_SCALE, false));
        assert_eq!(far_reciprocal(inv, -0.0), (inv * SLAB_FAR_SCALE, false));
        assert_eq!(far_reciprocal(inv, -1e-30), (inv, true));
    }

    /// Conservative: wherever the exact ray (in f64) overlaps a box over `[t_min, t_max]`,
    /// `ray_aabb` reports a hit, on boxes it leaves within a few ulps of entering them.
    #[test]
    fn ray_aabb_is_conservative_on_grazing_boxes() {
        let mut case = grazing_cases(0x0bad_5eed_1234_5678u64);
        let (mut tight, mut culled) = (0, 0);
        for _ in 0..200_000 {
            let (o, d, t_min, lo, hi) = case();
            let (mut t0, mut t1) = (f64::from(t_min), f64::INFINITY);
            for a in 0..3 {
                let (oa, da) = (f64::from(o[a]), f64::from(d[a]));
                let (n, f) = ((f64::from(lo[a]) - oa) / da, (f64::from(hi[a]) - oa) / da);
                t0 = t0.max(n.min(f));
                t1 = t1.min(n.max(f));
            }
            let got = ray_aabb(o, inv_dir(d), t_min, f32::INFINITY, lo, hi);
            // The f64 slab distances are within 1e-15 relative of the exact ones.
            if t0 <= t1 - 1e-12 * t1.abs() {
                assert!(got.is_some(), "{o} {d} {t_min} {lo} {hi}: exact {t0} {t1}");
                tight += ((t1 - t0) < 1e-6 * t1.abs()) as u32;
            }
            culled += got.is_none() as u32;
        }
        assert!(tight > 20_000 && culled > 20_000, "{tight} {culled}");
    }

    #[test]
    fn far_bound_is_padded() {
        // A ray that leaves the box one ulp before t_min would be culled without padding.
        let inv = inv_dir(Vec3::X);
        let o = Vec3::ZERO;
        let t_min = f32::from_bits(1.0f32.to_bits() + 1);
        assert_eq!(
            ray_aabb(o, inv, t_min, 2.0, Vec3::ZERO, Vec3::ONE),
            Some(t_min)
        );
        let t_min = f32::from_bits(1.0f32.to_bits() + 8);
        assert_eq!(ray_aabb(o, inv, t_min, 2.0, Vec3::ZERO, Vec3::ONE), None);
    }
}
