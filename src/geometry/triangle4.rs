//! Four triangles in structure-of-arrays lanes, tested against one ray at once.

use super::triangle::{
    hit_is_finite, ray_triangle_pre, triangle_hit_with_normal, triangle_normal, Perm, WatertightRay,
};
use crate::{Hit, Ray};
use glam::{BVec4A, Vec3, Vec4};

/// Four triangles `(a, b, c)` in structure-of-arrays lanes (208 bytes, 16-byte aligned):
/// `a[axis][lane]` and so on, with `ids[lane]` the primitive id of each lane, or
/// [`EMPTY_SLOT`](crate::bvh::EMPTY_SLOT) (`u32::MAX`) for an unused lane, and `n[axis][lane]`
/// its unit geometric normal, computed once by [`Triangle4::set_lane`] exactly as
/// [`ray_triangle`](crate::ray_triangle) computes it per hit (NaN for a degenerate triangle),
/// so that finishing a hit costs a load instead of a normalisation.
///
/// A 4-wide BVH's leaves cover whole blocks, and a host lays the blocks out in its slot order
/// (block `k` = slots `4k .. 4k + 4`), so the kernel reads a leaf's triangles contiguously.
///
/// ```
/// use whitted::{Triangle4, Vec3};
/// let t = Triangle4::new(&[(7, [Vec3::ZERO, Vec3::X, Vec3::Y])]);
/// assert_eq!(t.ids, [7, u32::MAX, u32::MAX, u32::MAX]);
/// assert_eq!(t.lane(0), Some((7, [Vec3::ZERO, Vec3::X, Vec3::Y])));
/// assert_eq!(t.lane(1), None);
/// ```
#[repr(C, align(16))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "obvhs", derive(bytemuck::Pod, bytemuck::Zeroable))]
pub struct Triangle4 {
    /// First vertices: `a[axis][lane]`.
    pub a: [[f32; 4]; 3],
    /// Second vertices.
    pub b: [[f32; 4]; 3],
    /// Third vertices.
    pub c: [[f32; 4]; 3],
    /// Primitive id of each lane; `u32::MAX` for an unused lane.
    pub ids: [u32; 4],
    /// Unit geometric normals `normalize((b - a) x (c - a))` (NaN: degenerate or unused lane);
    /// [`Triangle4::set_lane`] keeps them in step with the vertices.
    pub n: [[f32; 4]; 3],
}

impl Triangle4 {
    /// A block with no triangle (every lane unused, vertices zero).
    ///
    /// ```
    /// # use whitted::Triangle4;
    /// assert_eq!(Triangle4::EMPTY.ids, [u32::MAX; 4]);
    /// ```
    pub const EMPTY: Self = Self {
        a: [[0.0; 4]; 3],
        b: [[0.0; 4]; 3],
        c: [[0.0; 4]; 3],
        ids: [u32::MAX; 4],
        n: [[f32::NAN; 4]; 3],
    };

    /// A block of up to four `(id, [a, b, c])` triangles in lane order; lanes past
    /// `tris.len()` (and triangles past the fourth) are left unused.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// let t = Triangle4::new(&[(1, [Vec3::X; 3]), (2, [Vec3::Y; 3])]);
    /// assert_eq!(t.ids, [1, 2, u32::MAX, u32::MAX]);
    /// assert_eq!(t.a[1][1], 1.0); // lane 1's a.y
    /// ```
    pub fn new(tris: &[(u32, [Vec3; 3])]) -> Self {
        let mut block = Self::EMPTY;
        for (lane, &(id, [a, b, c])) in tris.iter().take(4).enumerate() {
            block.set_lane(lane, id, [a, b, c]);
        }
        block
    }

    /// Sets lane `lane` (ignored for `lane >= 4`) and its normal.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// let mut t = Triangle4::EMPTY;
    /// t.set_lane(3, 9, [Vec3::ZERO, Vec3::X, Vec3::Z]);
    /// assert_eq!(t.lane(3), Some((9, [Vec3::ZERO, Vec3::X, Vec3::Z])));
    /// assert_eq!(t.lane_normal(3), Some(-Vec3::Y));
    /// ```
    pub fn set_lane(&mut self, lane: usize, id: u32, [a, b, c]: [Vec3; 3]) {
        if lane >= 4 {
            return;
        }
        let n = triangle_normal(a, b, c).unwrap_or(Vec3::NAN);
        for axis in 0..3 {
            self.a[axis][lane] = a[axis];
            self.b[axis][lane] = b[axis];
            self.c[axis][lane] = c[axis];
            self.n[axis][lane] = n[axis];
        }
        self.ids[lane] = id;
    }

    /// Lane `lane`'s stored unit normal; `None` for a degenerate triangle, an unused lane or
    /// `lane >= 4`.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// let t = Triangle4::new(&[(0, [Vec3::ZERO, Vec3::X, Vec3::Y]), (1, [Vec3::ZERO, Vec3::X, Vec3::X * 2.0])]);
    /// assert_eq!(t.lane_normal(0), Some(Vec3::Z));
    /// assert_eq!(t.lane_normal(1), None); // collinear
    /// assert_eq!(t.lane_normal(2), None);
    /// ```
    #[inline]
    pub fn lane_normal(&self, lane: usize) -> Option<Vec3> {
        if *self.ids.get(lane)? == u32::MAX {
            return None;
        }
        let n = Vec3::new(
            *self.n[0].get(lane)?,
            *self.n[1].get(lane)?,
            *self.n[2].get(lane)?,
        );
        (!n.is_nan()).then_some(n)
    }

    /// Lane `lane`'s id and vertices, `None` for an unused lane or `lane >= 4`.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// assert_eq!(Triangle4::EMPTY.lane(0), None);
    /// ```
    #[inline]
    pub fn lane(&self, lane: usize) -> Option<(u32, [Vec3; 3])> {
        let id = *self.ids.get(lane)?;
        if id == u32::MAX {
            return None;
        }
        let v = |p: &[[f32; 4]; 3]| -> Option<Vec3> {
            Some(Vec3::new(
                *p[0].get(lane)?,
                *p[1].get(lane)?,
                *p[2].get(lane)?,
            ))
        };
        Some((id, [v(&self.a)?, v(&self.b)?, v(&self.c)?]))
    }

    /// The nearest hit of `ray` among the used lanes, with its lane: exactly (bit for bit,
    /// the first lane on equal `t`) what testing the lanes in order with
    /// [`ray_triangle_pre`] returns, shrinking `t_max` to each hit:
    ///
    /// ```
    /// use whitted::{ray_triangle_pre, Ray, Triangle4, Vec3, WatertightRay};
    /// let tri = |z: f32| [Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z), Vec3::new(0.0, 1.0, z)];
    /// let block = Triangle4::new(&[(10, tri(-4.0)), (11, tri(-2.5)), (12, tri(-3.0))]);
    /// let ray = Ray::new(Vec3::new(0.25, 0.5, 0.0), -Vec3::Z);
    /// let pre = WatertightRay::new(&ray);
    /// let (lane, hit) = block.closest(&pre, &ray).unwrap();
    /// assert_eq!((lane, block.ids[lane], hit.t, hit.u, hit.v), (1, 11, 2.5, 0.25, 0.5));
    /// assert_eq!(hit.point, Vec3::new(0.25, 0.5, -2.5));
    /// // The same as the sequential scalar loop.
    /// let mut r = ray;
    /// let mut best = None;
    /// for lane in 0..4 {
    ///     if let Some((_, [a, b, c])) = block.lane(lane) {
    ///         if let Some(h) = ray_triangle_pre(&pre, &r, a, b, c) {
    ///             r.t_max = h.t;
    ///             best = Some((lane, h));
    ///         }
    ///     }
    /// }
    /// assert_eq!(best, Some((lane, hit)));
    /// ```
    ///
    /// The sheared-space part of the watertight test (Woop, Benthin and Wald, "Watertight
    /// Ray/Triangle Intersection", JCGT 2(1), 2013) runs on all four lanes at once in
    /// `glam::Vec4` (SSE2, NEON or scalar: the same IEEE operations in the same order as the
    /// scalar test, so the same bits on every target). A lane the scalar test would send to
    /// its f64 fallback (an edge function, `det` or `t` zero, subnormal or not finite, which
    /// includes every lane with a non-finite vertex) is handed to [`ray_triangle_pre`]
    /// itself. `None` for an invalid ray, a miss, or an empty block.
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline]
    pub fn closest(&self, pre: &WatertightRay, ray: &Ray) -> Option<(usize, Hit)> {
        if !pre.valid {
            return None;
        }
        let lanes = self.lanes(pre, ray);
        if lanes.fast | lanes.fallback == 0 {
            return None;
        }
        let mut r = *ray;
        let mut best = None;
        for lane in 0..4 {
            if let Some(h) = self.finish(&lanes, lane, pre, &r) {
                r.t_max = h.t;
                best = Some((lane, h));
            }
        }
        best
    }

    /// True when `ray` hits some used lane: `closest(pre, ray).is_some()`, stopping at the
    /// first hit.
    ///
    /// ```
    /// use whitted::{Ray, Triangle4, Vec3, WatertightRay};
    /// let block = Triangle4::new(&[(0, [Vec3::ZERO, Vec3::X, Vec3::Y])]);
    /// let down = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
    /// assert!(block.any(&WatertightRay::new(&down), &down));
    /// // Through the shared vertex at the origin, axis-aligned: the exact f64 path decides.
    /// let corner = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
    /// assert!(block.any(&WatertightRay::new(&corner), &corner));
    /// let short = Ray::segment(down.origin, down.dir, 0.0, 1.0); // the hit is at t = 1
    /// assert!(!block.any(&WatertightRay::new(&short), &short));
    /// assert!(!Triangle4::EMPTY.any(&WatertightRay::new(&down), &down));
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline]
    pub fn any(&self, pre: &WatertightRay, ray: &Ray) -> bool {
        if !pre.valid {
            return false;
        }
        let lanes = self.lanes(pre, ray);
        if lanes.fast | lanes.fallback == 0 {
            return false;
        }
        (0..4).any(|lane| self.finish_exists(&lanes, lane, pre, ray))
    }

    /// Exactly `self.finish(lanes, lane, pre, ray).is_some()`, without the normal of a fast
    /// lane (no square root: the stored normal says whether it exists).
    #[inline(always)]
    fn finish_exists(&self, lanes: &Lanes, lane: usize, pre: &WatertightRay, ray: &Ray) -> bool {
        let bit = 1u32 << (lane & 3);
        if (lanes.fast | lanes.fallback) & bit == 0 {
            return false;
        }
        let Some((_, tri)) = self.lane(lane) else {
            return false;
        };
        if lanes.fallback & bit != 0 {
            let [a, b, c] = tri;
            return ray_triangle_pre(pre, ray, a, b, c).is_some();
        }
        let (Some(&t), Some(&u), Some(&v), Some(&w)) = (
            lanes.t.get(lane),
            lanes.u.get(lane),
            lanes.v.get(lane),
            lanes.w.get(lane),
        ) else {
            return false;
        };
        // Exactly `triangle_hit(..).is_some()`: the stored normal exists iff `triangle_normal` does.
        hit_is_finite(ray, t, (u, v, w), tri) && self.lane_normal(lane).is_some()
    }

    /// The nearest candidate of `ray` among the used lanes: [`Triangle4::closest`] with the
    /// scalar ending of the fast lanes (normal and point, [`triangle_hit`]) deferred to
    /// [`Deferred::finish`], so that a closest-hit query computes one normal instead of one
    /// per candidate that shrinks `t_max`. Fallback lanes are finished at once
    /// ([`ray_triangle_pre`]).
    ///
    /// The candidate's lane and `t` are the ones `closest` reports unless `closest` would
    /// reject a nearer candidate after its interval test (a degenerate triangle or a
    /// non-finite point): `finish` then returns `None`, and the caller redoes its query with
    /// `closest` (see [`Bvh4::closest_triangle_with`](crate::bvh::Bvh4::closest_triangle_with)).
    #[inline]
    pub(crate) fn closest_deferred(&self, pre: &WatertightRay, ray: &Ray) -> Option<Deferred> {
        if !pre.valid {
            return None;
        }
        let lanes = self.lanes(pre, ray);
        if lanes.fast | lanes.fallback == 0 {
            return None;
        }
        let mut r = *ray;
        let mut best = None;
        for lane in 0..4usize {
            let bit = 1u32 << lane;
            if lanes.fallback & bit != 0 {
                let Some((_, [a, b, c])) = self.lane(lane) else {
                    continue;
                };
                if let Some(h) = ray_triangle_pre(pre, &r, a, b, c) {
                    r.t_max = h.t;
                    best = Some(Deferred {
                        lane,
                        t: h.t,
                        uvw: (h.u, h.v, 0.0),
                        hit: Some(h),
                    });
                }
            } else if lanes.fast & bit != 0 {
                let (Some(&t), Some(&u), Some(&v), Some(&w)) = (
                    lanes.t.get(lane),
                    lanes.u.get(lane),
                    lanes.v.get(lane),
                    lanes.w.get(lane),
                ) else {
                    continue;
                };
                if t > r.t_min && t < r.t_max {
                    r.t_max = t;
                    best = Some(Deferred {
                        lane,
                        t,
                        uvw: (u, v, w),
                        hit: None,
                    });
                }
            }
        }
        best
    }

    /// The scalar ending of lane `lane` against `ray` (whose `t_max` may have shrunk since
    /// [`Self::lanes`]): [`ray_triangle_pre`] itself for a fallback lane, the scalar
    /// [`triangle_hit`] (interval, normal, point) for a fast lane, `None` otherwise.
    #[inline(always)]
    fn finish(&self, lanes: &Lanes, lane: usize, pre: &WatertightRay, ray: &Ray) -> Option<Hit> {
        let bit = 1u32 << (lane & 3);
        if (lanes.fast | lanes.fallback) & bit == 0 {
            return None;
        }
        let (_, tri) = self.lane(lane)?;
        if lanes.fallback & bit != 0 {
            let [a, b, c] = tri;
            return ray_triangle_pre(pre, ray, a, b, c);
        }
        let t = *lanes.t.get(lane)?;
        let uvw = (
            *lanes.u.get(lane)?,
            *lanes.v.get(lane)?,
            *lanes.w.get(lane)?,
        );
        triangle_hit_with_normal(ray, t, uvw, tri, self.lane_normal(lane))
    }

    /// The four lanes' sheared-space test, operation for operation the f32 part of
    /// [`ray_triangle_pre`]: which lanes end on the fast path (inside, `t` in the ray's
    /// interval) and which need the scalar test (its f64 fallback).
    #[inline(always)]
    fn lanes(&self, pre: &WatertightRay, ray: &Ray) -> Lanes {
        let o = ray.origin;
        // The vertices relative to the ray origin (rows x, y, z), then the rows permuted to
        // (kx, ky, kz): the scalar code's `perm.apply([a - o, b - o, c - o])`.
        let rel = |p: &[[f32; 4]; 3]| {
            let [x, y, z] = *p;
            perm_rows(
                pre.perm,
                [
                    Vec4::from_array(x) - Vec4::splat(o.x),
                    Vec4::from_array(y) - Vec4::splat(o.y),
                    Vec4::from_array(z) - Vec4::splat(o.z),
                ],
            )
        };
        let [pax, pay, paz] = rel(&self.a);
        let [pbx, pby, pbz] = rel(&self.b);
        let [pcx, pcy, pcz] = rel(&self.c);
        let (sx, sy, sz) = (
            Vec4::splat(pre.sx),
            Vec4::splat(pre.sy),
            Vec4::splat(pre.sz),
        );
        // Shear (Woop et al., eq. 3).
        let (ax, ay) = (pax - sx * paz, pay - sy * paz);
        let (bx, by) = (pbx - sx * pbz, pby - sy * pbz);
        let (cx, cy) = (pcx - sx * pcz, pcy - sy * pcz);
        // Edge functions (eq. 4).
        let eu = cx * by - cy * bx;
        let ev = ax * cy - ay * cx;
        let ew = bx * ay - by * ax;
        let normal3 = is_normal(eu) & is_normal(ev) & is_normal(ew);
        let zero = Vec4::ZERO;
        let mixed = (eu.cmplt(zero) | ev.cmplt(zero) | ew.cmplt(zero))
            & (eu.cmpgt(zero) | ev.cmpgt(zero) | ew.cmpgt(zero));
        let det = eu + ev + ew;
        let (az, bz, cz) = (sz * paz, sz * pbz, sz * pcz);
        let tt = eu * az + ev * bz + ew * cz;
        let gate = is_normal(det) & (is_normal(tt) | tt.cmpeq(zero));
        let rcp = Vec4::ONE / det;
        let t = tt * rcp * Vec4::splat(pre.t_scale);
        let inside = t.cmpgt(Vec4::splat(ray.t_min)) & t.cmplt(Vec4::splat(ray.t_max));
        let [i0, i1, i2, i3] = self.ids;
        let used = BVec4A::new(
            i0 != u32::MAX,
            i1 != u32::MAX,
            i2 != u32::MAX,
            i3 != u32::MAX,
        );
        // Scalar: all three normal -> mixed signs miss, else det/tt gate -> fast, else f64.
        // A non-finite vertex (or `v - o` overflowing) makes two edge functions non-finite,
        // so such a lane always lands in `fallback`, where `ray_triangle_pre` rejects it.
        let fast = used & normal3 & !mixed & gate & inside;
        let fallback = used & !(normal3 & (mixed | gate));
        Lanes {
            fast: fast.bitmask(),
            fallback: fallback.bitmask(),
            t: t.to_array(),
            u: (ev * rcp).to_array(),
            v: (ew * rcp).to_array(),
            w: (eu * rcp).to_array(),
        }
    }

    /// Bitmasks (bit = lane) of the lanes that [`Self::closest`] ends on the fast path and of
    /// those it hands to the scalar test; for tests only.
    #[cfg(test)]
    fn lane_masks(&self, pre: &WatertightRay, ray: &Ray) -> (u32, u32) {
        let l = self.lanes(pre, ray);
        (l.fast, l.fallback)
    }
}

/// A nearest-hit candidate of [`Triangle4::closest_deferred`]: its lane and `t`, and either
/// the finished hit (a fallback lane) or the barycentrics to finish it with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deferred {
    pub(crate) lane: usize,
    pub(crate) t: f32,
    uvw: (f32, f32, f32),
    hit: Option<Hit>,
}

impl Deferred {
    /// The hit [`Triangle4::closest`] reports for this lane of `block` (the block that made
    /// the candidate), for a `ray` whose interval contains `t`; `None` if [`triangle_hit`]
    /// rejects it.
    #[inline]
    pub(crate) fn finish(&self, block: &Triangle4, ray: &Ray) -> Option<Hit> {
        if let Some(h) = self.hit {
            return Some(h);
        }
        let (_, tri) = block.lane(self.lane)?;
        triangle_hit_with_normal(ray, self.t, self.uvw, tri, block.lane_normal(self.lane))
    }
}

/// The result of [`Triangle4::lanes`]: lane bitmasks and the fast lanes' `t`, `u`, `v`, `w`.
struct Lanes {
    /// Lanes inside all three edges with `t` in the ray's interval, on the f32 path.
    fast: u32,
    /// Used lanes that the scalar test would finish in f64.
    fallback: u32,
    t: [f32; 4],
    u: [f32; 4],
    v: [f32; 4],
    w: [f32; 4],
}

/// `f32::is_normal` per lane: `MIN_POSITIVE <= |x| < inf` (false for NaN).
#[inline(always)]
fn is_normal(x: Vec4) -> BVec4A {
    let m = x.abs();
    m.cmpge(Vec4::splat(f32::MIN_POSITIVE)) & m.cmplt(Vec4::splat(f32::INFINITY))
}

/// The rows `[x, y, z]` of four vectors in the order `(kx, ky, kz)` of `perm`: the SoA form
/// of [`Perm::apply`].
#[inline(always)]
fn perm_rows(perm: Perm, [x, y, z]: [Vec4; 3]) -> [Vec4; 3] {
    match perm {
        Perm::Xyz => [x, y, z],
        Perm::Xzy => [x, z, y],
        Perm::Yxz => [y, x, z],
        Perm::Yzx => [y, z, x],
        Perm::Zxy => [z, x, y],
        Perm::Zyx => [z, y, x],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values that stress every branch of the gate: signed zeros, subnormals, huge, tiny,
    /// non-finite, and small dyadics for exact coincidences.
    const NASTY: [f32; 20] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        2.0,
        -3.0,
        1e-40,
        -1e-42,
        f32::MIN_POSITIVE,
        1e-30,
        -1e30,
        1e30,
        f32::MAX,
        -f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        1e20,
        -1e-20,
    ];

    struct XorShift(u64);
    impl XorShift {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        /// A nasty value or, half the time, a dyadic in `[-4, 4)`.
        fn value(&mut self) -> f32 {
            let i = self.next();
            if i & 1 == 0 {
                return ((i >> 8) % 64) as f32 / 8.0 - 4.0;
            }
            NASTY[((i >> 8) % NASTY.len() as u64) as usize]
        }
        fn vec(&mut self) -> Vec3 {
            Vec3::new(self.value(), self.value(), self.value())
        }
    }

    /// Calls the no-panic-annotated functions on opaque input, so the `--cfg whitted_no_panic`
    /// build has to prove them.
    #[test]
    fn closest_and_any_run_on_opaque_input() {
        use core::hint::black_box;
        let tri = |z: f32| [Vec3::new(0.0, 0.0, z), Vec3::X.with_z(z), Vec3::Y.with_z(z)];
        let block = black_box(Triangle4::new(&[(3, tri(-2.0)), (4, tri(-1.0))]));
        let ray = black_box(Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z));
        let pre = WatertightRay::new(&ray);
        let (lane, hit) = block.closest(&pre, &ray).unwrap();
        assert_eq!((lane, hit.t, hit.u, hit.v), (1, 1.0, 0.25, 0.25));
        assert!(block.any(&pre, &ray));
        let away = black_box(Ray::new(ray.origin, Vec3::Z));
        assert!(!block.any(&WatertightRay::new(&away), &away));
    }

    #[test]
    fn non_finite_and_unused_lanes_are_routed_as_the_scalar_test_requires() {
        let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
        let (mut non_finite, mut fallback, mut fast) = (0u32, 0u32, 0u32);
        for _ in 0..50_000 {
            let ray = Ray::new(rng.vec(), rng.vec());
            let pre = WatertightRay::new(&ray);
            if !pre.valid {
                continue;
            }
            let mut block = Triangle4::EMPTY;
            for lane in 0..4 {
                block.set_lane(lane, lane as u32, [rng.vec(), rng.vec(), rng.vec()]);
            }
            let used = (rng.next() & 15) as u32;
            for lane in 0..4 {
                if used & (1 << lane) == 0 {
                    block.ids[lane] = u32::MAX;
                }
            }
            let (f, fb) = block.lane_masks(&pre, &ray);
            assert_eq!(f & fb, 0, "a lane on both paths");
            assert_eq!((f | fb) & !used, 0, "an unused lane was tested: {block:?}");
            for lane in 0..4 {
                let bit = 1 << lane;
                if let Some((_, [a, b, c])) = block.lane(lane) {
                    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                        non_finite += 1;
                        assert_ne!(fb & bit, 0, "non-finite lane {lane} not in the fallback");
                    }
                }
                fallback += (fb & bit != 0) as u32;
                fast += (f & bit != 0) as u32;
            }
        }

        assert!(non_finite > 10_000 && fallback > non_finite && fast > 500);
    }
}
