//! Four triangles in structure-of-arrays lanes, tested against one ray at once.

use super::triangle::{
    ray_triangle_pre, triangle_hit_with_normal, triangle_normal, watertight_barycentrics, Axis,
    WatertightRay,
};
use crate::bvh::EMPTY_SLOT;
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

/// The body of [`Triangle4::closest_deferred`] and `closest_deferred_inline`, which differ
/// only in how they are inlined: `$self` the block, `$pre` the ray's set-up, `$ray` the ray,
/// `$t_max` the segment's end.
macro_rules! closest_deferred_body {
    ($self:ident, $pre:ident, $ray:ident, $t_max:ident) => {{
        if !$pre.valid {
            return None;
        }
        let lanes = $self.lanes($pre, $ray.t_min, $t_max)?;
        if lanes.fallback != 0 {
            return $self.closest_deferred_fallback(
                $pre,
                &Ray {
                    t_max: $t_max,
                    ..*$ray
                },
            );
        }
        // Only fast lanes: every `t` lies in the ray's interval, so the sequential loop keeps
        // the first lane of the smallest `t` (a later lane must be strictly nearer).
        let mut todo = lanes.fast;
        if todo == 0 {
            return None;
        }
        let mut lane = todo.trailing_zeros() as usize;
        let mut t = lanes.t(lane);
        todo &= todo - 1;
        while todo != 0 {
            let l = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let tl = lanes.t(l);
            if tl < t {
                (lane, t) = (l, tl);
            }
        }
        Some(Deferred::pending(lane, t, lanes.uvw(lane)))
    }};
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

    /// True if lane `lane` of `self` and lane `other_lane` of `other` hold the same
    /// primitive with the same bits: id, vertices and normal, so that a hit on either is
    /// the same hit, to the bit (a primitive referenced from two leaves, as spatial splits
    /// make). False for an unused or out-of-range lane.
    #[cfg_attr(
        not(any(target_arch = "x86", target_arch = "x86_64")),
        allow(dead_code)
    )]
    pub(crate) fn same_lane(&self, lane: usize, other: &Triangle4, other_lane: usize) -> bool {
        let bits = |t: &Triangle4, l: usize| -> Option<[u32; 13]> {
            let id = *t.ids.get(l)?;
            if id == u32::MAX {
                return None;
            }
            let mut out = [id; 13];
            for (k, rows) in [&t.a, &t.b, &t.c, &t.n].into_iter().enumerate() {
                for (axis, row) in rows.iter().enumerate() {
                    *out.get_mut(1 + 3 * k + axis)? = row.get(l)?.to_bits();
                }
            }
            Some(out)
        };
        match (bits(self, lane), bits(other, other_lane)) {
            (Some(x), Some(y)) => x == y,
            _ => false,
        }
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
    /// scalar test, so the same bits on every target); only the tests that route a lane are
    /// cheaper forms of the scalar ones (a minimum over the edge functions, their sign bits),
    /// and a block whose used lanes all miss inside an edge stops before `t`. A lane the
    /// scalar test would send to its f64 fallback (an edge function, `det` or `t` zero,
    /// subnormal or not finite, which includes every lane with a non-finite vertex), or that
    /// the cheaper routing cannot decide (an overflowing `det` of a lane outside an edge), is
    /// handed to [`ray_triangle_pre`] itself. The candidate lanes are visited in order, by
    /// their set bits. `None` for an invalid ray, a miss, or an empty block.
    ///
    /// `pre` must be made from a ray with `ray`'s origin and direction
    /// (`WatertightRay::new(ray)`, as for [`ray_triangle_pre`]; the segment is `ray`'s own):
    /// the four-lane test takes the origin from `pre`.
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline]
    pub fn closest(&self, pre: &WatertightRay, ray: &Ray) -> Option<(usize, Hit)> {
        if !pre.valid {
            return None;
        }
        let lanes = self.lanes(pre, ray.t_min, ray.t_max)?;
        let mut r = *ray;
        let mut best = None;
        // The candidate lanes in lane order.
        let mut todo = lanes.fast | lanes.fallback;
        while todo != 0 {
            let lane = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            if let Some(h) = self.finish(&lanes, lane, pre, &r) {
                r.t_max = h.t;
                best = Some((lane, h));
            }
        }
        best
    }

    /// True when `ray` hits some used lane: `closest(pre, ray).is_some()`, stopping at the
    /// first hit (`pre` as for [`Triangle4::closest`]).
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
        pre.valid && self.any_valid(pre, ray)
    }

    /// [`Triangle4::any`] for a `pre` known to be valid (`pre.valid`; for an invalid one the
    /// answer is unspecified, never unsafe): the block test of the occlusion walks, which
    /// check it once per ray.
    #[inline(always)]
    pub(crate) fn any_valid(&self, pre: &WatertightRay, ray: &Ray) -> bool {
        let Some(lanes) = self.lanes(pre, ray.t_min, ray.t_max) else {
            return false;
        };
        // The fast lanes first (any order gives the same answer), then the rare f64 ones.
        (lanes.fast != 0 && lanes.fast & self.fast_lanes_accepted(&lanes) != 0)
            || (lanes.fallback != 0 && self.any_fallback(lanes.fallback, pre, ray))
    }

    /// The lanes whose fast-path hit [`triangle_hit`] would accept, as a bitmask, all four at
    /// once: for a fast lane of `lanes` (a used lane whose `t` passed `lanes`' interval test,
    /// the same `t > t_min && t < t_max` on the same `t` and ray), bit `i` is exactly
    /// `self.finish(lanes, i, pre, ray).is_some()`: the point `w a + u b + v c` and `u`, `v`
    /// finite (the same IEEE operations in the same order as the scalar ending, lane by lane)
    /// and the stored normal not NaN (it is NaN iff `triangle_normal` is `None`). Bits of
    /// other lanes mean nothing.
    #[inline(always)]
    fn fast_lanes_accepted(&self, lanes: &Lanes) -> u32 {
        let (u, v, w) = lanes.uvw4();
        let point = |k: Axis| row(&self.a, k) * w + row(&self.b, k) * u + row(&self.c, k) * v;
        let finite = point(Axis::X).is_finite_mask()
            & point(Axis::Y).is_finite_mask()
            & point(Axis::Z).is_finite_mask()
            & u.is_finite_mask()
            & v.is_finite_mask();
        let normal = |k: Axis| row(&self.n, k).is_nan_mask();
        let no_normal = normal(Axis::X) | normal(Axis::Y) | normal(Axis::Z);
        (finite & !no_normal).bitmask()
    }

    /// [`Triangle4::any`] over the lanes (bitmask `fallback`) that the scalar test finishes in
    /// f64: [`ray_triangle_pre`] itself, out of line (they are rare).
    #[cold]
    #[inline(never)]
    fn any_fallback(&self, fallback: u32, pre: &WatertightRay, ray: &Ray) -> bool {
        let mut todo = fallback;
        while todo != 0 {
            let lane = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            if let Some((_, [a, b, c])) = self.lane(lane) {
                if ray_triangle_pre(pre, ray, a, b, c).is_some() {
                    return true;
                }
            }
        }
        false
    }

    /// The nearest candidate of `ray` among the used lanes: [`Triangle4::closest`] with the
    /// scalar ending of the fast lanes (normal and point, [`triangle_hit`]) deferred to
    /// [`Deferred::finish`], so that a closest-hit query computes one normal instead of one
    /// per candidate that shrinks `t_max`. Fallback lanes are finished at once
    /// ([`ray_triangle_pre`]), out of line: a block without one takes the first fast lane of
    /// the smallest `t` (what the sequential loop keeps) and computes `u, v, w` for it only.
    ///
    /// The candidate's lane and `t` are the ones `closest` reports unless `closest` would
    /// reject a nearer candidate after its interval test (a non-finite point, or a stored
    /// normal that is NaN in `y` or `z` only, which no block made by
    /// [`Triangle4::set_lane`] has; a degenerate triangle is never a candidate): `finish`
    /// then returns `None`, and the caller redoes its query with `closest` (see
    /// [`Bvh4::closest_triangle_with`](crate::bvh::Bvh4::closest_triangle_with)).
    ///
    /// The segment is `ray`'s with its end at `t_max` (the nearest hit so far): passed apart
    /// so that a walk does not copy its ray to shrink it.
    #[inline]
    pub(crate) fn closest_deferred(
        &self,
        pre: &WatertightRay,
        ray: &Ray,
        t_max: f32,
    ) -> Option<Deferred> {
        closest_deferred_body!(self, pre, ray, t_max)
    }

    /// [`Triangle4::closest_deferred`], always inlined: for the closest-hit packet walk,
    /// whose size makes the compiler call the `#[inline]` one out of line (a call per block
    /// test: 5 % more instructions on the bench's bunny diffuse rays). The body is the same
    /// macro's, not a call of one function from the other: with `closest_deferred` a wrapper
    /// of this one, the single-ray walk that inlines it came out with 4.9 % more
    /// instructions (`docs/performance.md`, phase 20).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(crate) fn closest_deferred_inline(
        &self,
        pre: &WatertightRay,
        ray: &Ray,
        t_max: f32,
    ) -> Option<Deferred> {
        closest_deferred_body!(self, pre, ray, t_max)
    }

    /// [`Triangle4::closest_deferred`] for a block with some lane on the f64 path: the
    /// sequential loop over the candidate lanes, out of line (such blocks are rare).
    #[cold]
    #[inline(never)]
    fn closest_deferred_fallback(&self, pre: &WatertightRay, ray: &Ray) -> Option<Deferred> {
        let lanes = self.lanes(pre, ray.t_min, ray.t_max)?;
        let mut r = *ray;
        let mut best = None;
        let mut todo = lanes.fast | lanes.fallback;
        while todo != 0 {
            let lane = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            if lanes.fallback & (1 << lane) != 0 {
                let Some((_, [a, b, c])) = self.lane(lane) else {
                    continue;
                };
                if let Some(h) = ray_triangle_pre(pre, &r, a, b, c) {
                    r.t_max = h.t;
                    best = Some(Deferred {
                        lane,
                        t: h.t,
                        uvw: (0.0, 0.0, 0.0),
                        exact: true,
                    });
                }
            } else {
                let t = lanes.t(lane);
                if t > r.t_min && t < r.t_max {
                    r.t_max = t;
                    best = Some(Deferred::pending(lane, t, lanes.uvw(lane)));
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
        triangle_hit_with_normal(
            ray,
            lanes.t(lane),
            lanes.uvw(lane),
            tri,
            self.lane_normal(lane),
        )
    }

    /// The four lanes' sheared-space test, operation for operation the f32 part of
    /// [`ray_triangle_pre`] for the ray `pre` was made from, on its segment `(t_min, t_max)`:
    /// which lanes end on the fast path (inside, `t` in the interval) and which need the
    /// scalar test (its f64 fallback); `None` when no used lane is either (checked before
    /// `t` is computed).
    #[inline(always)]
    fn lanes(&self, pre: &WatertightRay, t_min: f32, t_max: f32) -> Option<Lanes> {
        let [kx, ky, kz] = pre.axes;
        // `-o`, its rows in the order (kx, ky, kz).
        let o = &pre.neg_origin;
        let (ox, oy, oz) = (
            Vec4::splat(coord(o, kx)),
            Vec4::splat(coord(o, ky)),
            Vec4::splat(coord(o, kz)),
        );
        // The vertices relative to the ray origin, rows in the order (kx, ky, kz): the scalar
        // code's `perm.apply([a - o, b - o, c - o])`, as `(-o) + v` (the same IEEE results;
        // the addition loads the row itself: `WatertightRay::neg_origin`).
        let rel = |p: &[[f32; 4]; 3]| (ox + row(p, kx), oy + row(p, ky), oz + row(p, kz));
        let (pax, pay, paz) = rel(&self.a);
        let (pbx, pby, pbz) = rel(&self.b);
        let (pcx, pcy, pcz) = rel(&self.c);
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
        let det = eu + ev + ew;
        // The scalar test: all of `eu, ev, ew` normal (`N3`) with mixed signs -> miss; `N3`,
        // `det` normal and `tt` normal or zero (the gate) -> the f32 ending (a hit iff `t` is
        // in the interval); otherwise -> f64. Here, with fewer operations:
        // - `n3` = `N3` and `det` finite: the smallest `|e|` at least `MIN_POSITIVE` and
        //   `|det| < inf`, which fails for a NaN or infinite edge function (`det` is then NaN
        //   or infinite), so the `min` decides only among finite values (whatever `min` does
        //   with NaN on a target);
        // - `mixed`, under `N3` (no zero, no NaN): the sign bits differ;
        // - under `n3` with equal signs, `|det| >= max |e| >= MIN_POSITIVE`, so `det` is
        //   normal and the gate is `tt` finite with `|tt| >= MIN_POSITIVE` or `tt == 0`.
        // So the fast lanes and the misses are exactly the scalar ones; the rest (including
        // mixed `N3` lanes whose `det` overflows, a miss for the scalar test) go to f64.
        // A non-finite vertex leaves its lane without a normal, so out of `hittable`; `v - o`
        // overflowing makes two edge functions non-finite, so such a lane always lands in
        // `fallback`, where `ray_triangle_pre` decides it.
        let min_pos = Vec4::splat(f32::MIN_POSITIVE);
        let n3 =
            eu.abs().min(ev.abs()).min(ew.abs()).cmpge(min_pos) & det.abs().cmplt(Vec4::INFINITY);
        let neg_u = eu.is_negative_bitmask();
        let mixed = (neg_u ^ ev.is_negative_bitmask()) | (neg_u ^ ew.is_negative_bitmask());
        let hittable = self.hittable_lanes().bitmask();
        // The hittable lanes that are not certain misses; most blocks have none.
        let open = hittable & !(n3.bitmask() & mixed);
        if open == 0 {
            return None;
        }
        let (az, bz, cz) = (sz * paz, sz * pbz, sz * pcz);
        let tt = eu * az + ev * bz + ew * cz;
        let rcp = Vec4::ONE / det;
        let t = tt * rcp * Vec4::splat(pre.t_scale);
        let att = tt.abs();
        // Within `open`, `gate` implies equal signs.
        let gate = n3 & att.cmplt(Vec4::INFINITY) & (att.cmpge(min_pos) | tt.cmpeq(Vec4::ZERO));
        let inside = t.cmpgt(Vec4::splat(t_min)) & t.cmplt(Vec4::splat(t_max));
        Some(Lanes {
            fast: open & (gate & inside).bitmask(),
            fallback: open & !gate.bitmask(),
            t,
            eu,
            ev,
            ew,
            rcp,
        })
    }

    /// The lanes a ray can hit: used (id not [`EMPTY_SLOT`](crate::bvh::EMPTY_SLOT)) and with
    /// a normal (its stored `x` not NaN). [`triangle_hit`] rejects a triangle without one (a
    /// degenerate triangle, for which [`Triangle4::set_lane`] stores NaN), so leaving such a
    /// lane out of the tests changes no answer, and spares the rejection at the end of a
    /// degenerate lane that the f32 arithmetic accepts: 20 % of the mispredicted branches of
    /// the bench's single-ray shadow rays on sponza, 14 % on the kitchen, 6 % on the bunny,
    /// for 0.2-0.6 % more instructions (docs/performance.md, phase 23).
    #[inline(always)]
    pub(crate) fn hittable_lanes(&self) -> BVec4A {
        let [i0, i1, i2, i3] = self.ids;
        let nx = Vec4::from_array(self.n[0]);
        BVec4A::new(
            i0 != EMPTY_SLOT,
            i1 != EMPTY_SLOT,
            i2 != EMPTY_SLOT,
            i3 != EMPTY_SLOT,
        ) & nx.cmpeq(nx)
    }

    /// Bitmasks (bit = lane) of the lanes that [`Self::closest`] ends on the fast path and of
    /// those it hands to the scalar test; for tests only.
    #[cfg(test)]
    fn lane_masks(&self, pre: &WatertightRay, ray: &Ray) -> (u32, u32) {
        self.lanes(pre, ray.t_min, ray.t_max)
            .map_or((0, 0), |l| (l.fast, l.fallback))
    }
}

/// A nearest-hit candidate of [`Triangle4::closest_deferred`]: its lane and `t`, and either
/// the barycentrics to finish it with or, for a lane the f64 path decided, a mark that its
/// ending runs the scalar test again.
///
/// It holds no [`Hit`]: with the fallback lane's hit in it (64 bytes), the walks moved each
/// candidate through a stack copy that the out-of-line fallback's return had put in memory,
/// its loads wider than the fast path's stores to it (a failed store-to-load forward per
/// candidate, two in the packet walk).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deferred {
    pub(crate) lane: usize,
    pub(crate) t: f32,
    uvw: (f32, f32, f32),
    /// The f64 path decided the lane ([`ray_triangle_pre`]): `uvw` is unused.
    exact: bool,
}

impl Deferred {
    /// A candidate of a fast lane, finished later by [`Deferred::finish`] from its
    /// barycentrics `uvw` (`(u, v, w)`, as [`triangle_hit`] takes them).
    #[inline(always)]
    pub(crate) fn pending(lane: usize, t: f32, uvw: (f32, f32, f32)) -> Self {
        Self {
            lane,
            t,
            uvw,
            exact: false,
        }
    }

    /// The hit [`Triangle4::closest`] reports for this lane of `block` (the block that made
    /// the candidate), for a `ray` whose interval contains `t`; `None` if [`triangle_hit`]
    /// rejects it.
    #[inline(always)]
    pub(crate) fn finish(&self, block: &Triangle4, ray: &Ray) -> Option<Hit> {
        let (t, uvw) = if self.exact {
            let [t, u, v, w] = exact_again(block, self.lane, ray);
            (t, (u, v, w))
        } else {
            (self.t, self.uvw)
        };
        // After the call: the vertices are not kept in registers across it.
        let (_, tri) = block.lane(self.lane)?;
        triangle_hit_with_normal(ray, t, uvw, tri, block.lane_normal(self.lane))
    }
}

/// `t, u, v, w` of a lane the f64 path decided, as [`ray_triangle_pre`] computes them again
/// (`t` NaN for none), out of line (such lanes are rare). [`Deferred::finish`] then ends it
/// as a fast lane, with the stored normal, which is `ray_triangle_pre`'s (the invariant of
/// [`Triangle4::n`]). The same bits as in the block test: the walks' set-up is
/// `WatertightRay::new(ray)`'s, and the segment only matters to the ending's interval test.
/// Four floats, so that they come back in registers: a returned `Hit` met the fast lane's
/// at the ending through memory.
#[cold]
#[inline(never)]
fn exact_again(block: &Triangle4, lane: usize, ray: &Ray) -> [f32; 4] {
    let Some((_, [a, b, c])) = block.lane(lane) else {
        return [f32::NAN; 4];
    };
    match watertight_barycentrics(&WatertightRay::new(ray), ray, a, b, c) {
        Some((t, (u, v, w))) => [t, u, v, w],
        None => [f32::NAN; 4],
    }
}

/// The result of [`Triangle4::lanes`]: lane bitmasks, the lanes' `t`, and the edge
/// functions and `1 / det` that give a fast lane's barycentrics.
struct Lanes {
    /// Lanes inside all three edges with `t` in the ray's interval, on the f32 path.
    fast: u32,
    /// Used lanes that the scalar test would finish in f64.
    fallback: u32,
    t: Vec4,
    eu: Vec4,
    ev: Vec4,
    ew: Vec4,
    rcp: Vec4,
}

impl Lanes {
    /// Lane `lane`'s `t`.
    #[inline(always)]
    fn t(&self, lane: usize) -> f32 {
        at(self.t, lane)
    }

    /// All four lanes' `(u, v, w) = (ev, ew, eu) / det`, as the scalar test multiplies them.
    #[inline(always)]
    fn uvw4(&self) -> (Vec4, Vec4, Vec4) {
        (self.ev * self.rcp, self.ew * self.rcp, self.eu * self.rcp)
    }

    /// Lane `lane`'s [`Lanes::uvw4`], the same products on the lane's scalars (cheaper for
    /// one lane than the vector products and their extraction).
    #[inline(always)]
    fn uvw(&self, lane: usize) -> (f32, f32, f32) {
        let rcp = at(self.rcp, lane);
        (
            at(self.ev, lane) * rcp,
            at(self.ew, lane) * rcp,
            at(self.eu, lane) * rcp,
        )
    }
}

/// Lane `lane & 3` of `v`.
#[inline(always)]
pub(super) fn at(v: Vec4, lane: usize) -> f32 {
    let [x, y, z, w] = v.to_array();
    [x, y, z, w].get(lane & 3).copied().unwrap_or(x)
}

/// Row `k` of a structure-of-arrays coordinate block: one load at offset `16 k`.
#[inline(always)]
fn row(p: &[[f32; 4]; 3], k: Axis) -> Vec4 {
    p.get(k as usize)
        .map_or(Vec4::ZERO, |r| Vec4::from_array(*r))
}

/// Component `k` of `v`.
#[inline(always)]
fn coord(v: &Vec3, k: Axis) -> f32 {
    let c: &[f32; 3] = v.as_ref();
    c.get(k as usize).copied().unwrap_or(0.0)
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

    /// Lanes that no ray can hit are on neither path: unused lanes, and lanes without a
    /// normal (a non-finite vertex, or degenerate), which [`triangle_hit`] would reject; the
    /// others are on at most one.
    #[test]
    fn non_finite_and_unhittable_lanes_are_left_out() {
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
                let normal = block.lane_normal(lane);
                if let Some((_, [a, b, c])) = block.lane(lane) {
                    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                        non_finite += 1;
                        assert_eq!(normal, None);
                    }
                }
                if normal.is_none() {
                    assert_eq!((f | fb) & bit, 0, "lane {lane} has no normal: {block:?}");
                }
                fallback += (fb & bit != 0) as u32;
                fast += (f & bit != 0) as u32;
            }
        }
        eprintln!("{non_finite} non-finite lanes, {fallback} on the f64 path, {fast} fast");
        assert!(non_finite > 10_000 && fallback > 5_000 && fast > 500);
    }

    /// The bits of a hit: t, u, v, point, normal.
    fn hit_bits(h: &Hit) -> [u32; 9] {
        let [px, py, pz] = h.point.to_array().map(f32::to_bits);
        let [nx, ny, nz] = h.normal.to_array().map(f32::to_bits);
        [
            h.t.to_bits(),
            h.u.to_bits(),
            h.v.to_bits(),
            px,
            py,
            pz,
            nx,
            ny,
            nz,
        ]
    }

    /// `closest_deferred` (the nearest fast lane chosen over the set bits, `u, v, w` of the
    /// winner only, blocks with an f64 lane out of line) against `closest` and the sequential
    /// scalar loop: a finished candidate is their hit bit for bit, with its lane; no candidate
    /// means no hit; an unfinished one would be the nearest candidate that `triangle_hit`
    /// rejects, and there is none: the degenerate lanes, which the f32 arithmetic accepted in
    /// more than 200 of these cases, are no candidates (`hittable_lanes`). Stacked copies of one
    /// triangle (ties, several fast lanes, shrinking `t_max`), nasty and degenerate lanes,
    /// partially used blocks. More than 5 000 winners are lanes the f64 path decided, whose
    /// ending runs the scalar test again (7 048 with this seed).
    #[test]
    fn closest_deferred_is_closest_bit_for_bit() {
        let mut rng = XorShift(0xD1B5_4A32_D192_ED03);
        let (mut multi, mut ties, mut finished, mut rejected) = (0, 0, 0, 0);
        let (mut fast_only, mut with_fallback, mut exact) = (0, 0, 0);
        for i in 0..200_000 {
            let mut dyadic = || ((rng.next() >> 8) % 64) as f32 / 8.0 - 4.0;
            let mut dvec = || Vec3::new(dyadic(), dyadic(), dyadic());
            let base = [dvec(), dvec(), dvec()];
            let (u, v) = ((rng.next() % 5) as f32 / 8.0, (rng.next() % 5) as f32 / 8.0);
            let target = base[0] + (base[1] - base[0]) * u + (base[2] - base[0]) * v;
            let dz = [0.0, 0.0, 0.5, -1.0, 2.0, 1e-30, 1e30];
            let mut block = Triangle4::EMPTY;
            for lane in 0..4 {
                let k = (rng.next() % 16) as usize;
                let tri = match k {
                    0 => [rng.vec(), rng.vec(), rng.vec()],
                    // Exactly collinear through the target: no normal, but in sheared f32
                    // space usually a thin triangle that the fast path hits.
                    1 | 2 => {
                        let e = Vec3::new(
                            (rng.next() % 5) as f32 - 2.0,
                            (rng.next() % 5) as f32 - 2.0,
                            (rng.next() % 3) as f32 - 1.0,
                        );
                        [target - e, target, target + e]
                    }
                    _ => base.map(|v| v + Vec3::Z * dz[k % dz.len()]),
                };
                block.set_lane(lane, lane as u32 + 100, tri);
                if rng.next().is_multiple_of(8) {
                    block.ids[lane] = u32::MAX;
                }
            }
            // Aimed at the target (or anywhere, every eighth case).
            let jitter = Vec3::new(0.37, 0.11, 0.0) * (rng.next() % 3) as f32;
            let origin = if i % 8 == 0 {
                rng.vec()
            } else {
                let mut dyadic = || ((rng.next() >> 8) % 64) as f32 / 8.0 - 4.0;
                target + Vec3::new(dyadic(), dyadic(), 3.0 + dyadic().abs()) + jitter
            };
            let dir = if i % 8 == 0 {
                rng.vec()
            } else {
                target - origin
            };
            let (t_min, t_max) = match rng.next() % 4 {
                0 => (rng.value(), rng.value()),
                1 => (0.0, 1.0),
                _ => (0.0, f32::INFINITY),
            };
            let ray = Ray::segment(origin, dir, t_min, t_max);
            let pre = WatertightRay::new(&ray);
            let (fast, fb) = block.lane_masks(&pre, &ray);
            multi += (fast.count_ones() > 1) as u32;
            with_fallback += (pre.valid && fb != 0) as u32;
            fast_only += (pre.valid && fb == 0 && fast != 0) as u32;
            let want = block.closest(&pre, &ray);
            // The sequential scalar loop agrees with `closest` (pinned in tests/triangle4.rs).
            let mut r = ray;
            let mut seq = None;
            for lane in 0..4 {
                if let Some((_, [a, b, c])) = block.lane(lane) {
                    if let Some(h) = ray_triangle_pre(&pre, &r, a, b, c) {
                        r.t_max = h.t;
                        seq = Some((lane, h));
                    }
                }
            }
            assert_eq!(
                want.map(|(l, h)| (l, hit_bits(&h))),
                seq.map(|(l, h)| (l, hit_bits(&h)))
            );
            let Some(d) = block.closest_deferred(&pre, &ray, ray.t_max) else {
                assert!(want.is_none(), "{ray:?} {block:?}");
                continue;
            };
            // The candidate: the first lane of the smallest t among the lanes the scalar
            // loop would reach before `triangle_hit`.
            let t_of = |lane: usize| {
                let l = block.lanes(&pre, ray.t_min, ray.t_max).unwrap();
                if l.fast & (1 << lane) != 0 {
                    Some(l.t(lane))
                } else {
                    None
                }
            };
            if let Some(t) = t_of(d.lane) {
                assert_eq!(t.to_bits(), d.t.to_bits());
                for lane in 0..4 {
                    if let Some(tl) = t_of(lane) {
                        assert!(tl > t || (tl == t && lane >= d.lane), "{ray:?} {block:?}");
                        ties += (lane != d.lane && tl == t) as u32;
                    }
                }
            }
            exact += d.exact as u32;
            match d.finish(&block, &ray) {
                Some(h) => {
                    finished += 1;
                    assert_eq!(
                        want.map(|(l, h)| (l, hit_bits(&h))),
                        Some((d.lane, hit_bits(&h))),
                        "{ray:?} {block:?}"
                    );
                    assert_eq!(h.t.to_bits(), d.t.to_bits());
                }
                None => {
                    rejected += 1;
                    let (_, [a, b, c]) = block.lane(d.lane).unwrap();
                    let h = crate::geometry::triangle::triangle_hit(&ray, d.t, d.uvw, [a, b, c]);
                    assert!(h.is_none(), "{ray:?} {block:?}");
                }
            }
        }
        assert!(
            multi > 25_000
                && ties > 20_000
                && fast_only > 30_000
                && with_fallback > 30_000
                && finished > 50_000
                && exact > 5_000
                && rejected == 0,
            "{multi} {ties} {fast_only} {with_fallback} {finished} {exact} {rejected}"
        );
    }
}
