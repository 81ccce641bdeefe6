//! Four triangles against one ray with the Möller–Trumbore test: the fast side of
//! [`TriangleTest`](crate::TriangleTest) on [`Triangle4`] blocks.

use super::ray::in_interval;
use super::triangle::{hit_is_finite, triangle_hit_with_normal};
use super::triangle4::{at, Deferred};
use crate::{Hit, Ray, Triangle4};
use glam::{Vec3, Vec4};

/// The four lanes' Möller–Trumbore quantities: which lanes pass every test of
/// [`ray_triangle_fast`](crate::ray_triangle_fast) before its interval test, and their
/// `t, u, v`.
struct FastLanes {
    /// Used lanes with `det` non-zero and finite (so with finite vertices), `0 <= u <= 1`,
    /// `v >= 0` and `u + v <= 1`.
    candidates: u32,
    t: Vec4,
    u: Vec4,
    v: Vec4,
}

impl FastLanes {
    /// Lane `lane`'s `t` and barycentrics `(u, v, w)`, `w = 1 - u - v` as the scalar test
    /// computes it.
    #[inline(always)]
    fn lane(&self, lane: usize) -> (f32, (f32, f32, f32)) {
        let (u, v) = (at(self.u, lane), at(self.v, lane));
        (at(self.t, lane), (u, v, 1.0 - u - v))
    }
}

/// `(x, y, z)` of a structure-of-arrays coordinate block, one `Vec4` (four lanes) each.
#[inline(always)]
fn rows(p: &[[f32; 4]; 3]) -> [Vec4; 3] {
    p.map(Vec4::from_array)
}

/// `l x r` per lane, as glam's `Vec3::cross` orders the operations.
#[inline(always)]
fn cross([lx, ly, lz]: [Vec4; 3], [rx, ry, rz]: [Vec4; 3]) -> [Vec4; 3] {
    [ly * rz - ry * lz, lz * rx - rz * lx, lx * ry - rx * ly]
}

/// `l . r` per lane, as glam's `Vec3::dot` orders the operations.
#[inline(always)]
fn dot([lx, ly, lz]: [Vec4; 3], [rx, ry, rz]: [Vec4; 3]) -> Vec4 {
    (lx * rx) + (ly * ry) + (lz * rz)
}

/// `a - b` per lane and axis.
#[inline(always)]
fn sub([ax, ay, az]: [Vec4; 3], [bx, by, bz]: [Vec4; 3]) -> [Vec4; 3] {
    [ax - bx, ay - by, az - bz]
}

/// `v` in every lane, per axis.
#[inline(always)]
fn splat(v: Vec3) -> [Vec4; 3] {
    [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)]
}

impl Triangle4 {
    /// The nearest hit of `ray` among the used lanes with the Möller–Trumbore test, with its
    /// lane: exactly (bit for bit, the first lane on equal `t`) what testing the lanes in
    /// order with [`ray_triangle_fast`](crate::ray_triangle_fast) returns, shrinking `t_max`
    /// to each hit. The fast, not watertight, side of [`Triangle4::closest`]: no per-ray
    /// set-up, and a ray through a shared edge can slip between two triangles (see
    /// `ray_triangle_fast`).
    ///
    /// The four lanes run the scalar test's IEEE operations in its order (`glam::Vec4`:
    /// SSE2, NEON or scalar, so the same bits on every target); the candidates that pass its
    /// tests before the interval are then finished in lane order, with the stored normal.
    ///
    /// ```
    /// use whitted::{ray_triangle_fast, Ray, Triangle4, Vec3};
    /// let near = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, -1.0), Vec3::new(0.0, 1.0, -1.0)];
    /// let far = near.map(|v| v - Vec3::Z);
    /// let block = Triangle4::new(&[(7, far), (9, near)]);
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    /// let (lane, hit) = block.closest_fast(&ray).unwrap();
    /// assert_eq!((lane, hit.t), (1, 1.0));
    /// let [a, b, c] = near;
    /// assert_eq!(Some(hit), ray_triangle_fast(&ray, a, b, c));
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline]
    pub fn closest_fast(&self, ray: &Ray) -> Option<(usize, Hit)> {
        if !ray.is_valid() {
            return None;
        }
        self.closest_fast_valid(ray)
    }

    /// [`Triangle4::closest_fast`] for a ray the caller has found valid ([`Ray::is_valid`]),
    /// as the block queries do once per ray; for an invalid one the result is unspecified.
    #[inline(always)]
    pub(crate) fn closest_fast_valid(&self, ray: &Ray) -> Option<(usize, Hit)> {
        let lanes = self.fast_lanes(ray)?;
        let mut r = *ray;
        let mut best = None;
        let mut todo = lanes.candidates;
        while todo != 0 {
            let lane = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            if let Some(h) = self.finish_fast(&lanes, lane, &r) {
                r.t_max = h.t;
                best = Some((lane, h));
            }
        }
        best
    }

    /// True when `ray` hits some used lane with the Möller–Trumbore test:
    /// `closest_fast(ray).is_some()`, stopping at the first hit.
    ///
    /// ```
    /// use whitted::{Ray, Triangle4, Vec3};
    /// let block = Triangle4::new(&[(0, [Vec3::ZERO, Vec3::X, Vec3::Y])]);
    /// let down = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
    /// assert!(block.any_fast(&down));
    /// assert!(!block.any_fast(&Ray::segment(down.origin, down.dir, 0.0, 1.0))); // hit at t = 1
    /// assert!(!Triangle4::EMPTY.any_fast(&down));
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline]
    pub fn any_fast(&self, ray: &Ray) -> bool {
        ray.is_valid() && self.any_fast_valid(ray)
    }

    /// [`Triangle4::any_fast`] for a ray the caller has found valid, as
    /// [`Triangle4::closest_fast_valid`].
    #[inline(always)]
    pub(crate) fn any_fast_valid(&self, ray: &Ray) -> bool {
        let Some(lanes) = self.fast_lanes(ray) else {
            return false;
        };
        let mut todo = lanes.candidates;
        while todo != 0 {
            let lane = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let Some((_, tri)) = self.lane(lane) else {
                continue;
            };
            let (t, uvw) = lanes.lane(lane);
            // Exactly `triangle_hit(..).is_some()`: the stored normal exists iff
            // `triangle_normal` does.
            if hit_is_finite(ray, t, uvw, tri) && self.lane_normal(lane).is_some() {
                return true;
            }
        }
        false
    }

    /// [`ray_triangle_fast`](crate::ray_triangle_fast)'s ending for candidate `lane`: the
    /// interval, the stored normal, the point `w a + u b + v c` with `w = 1 - u - v`.
    #[inline(always)]
    fn finish_fast(&self, lanes: &FastLanes, lane: usize, ray: &Ray) -> Option<Hit> {
        let (t, uvw) = lanes.lane(lane);
        if !in_interval(ray, t) {
            return None;
        }
        let (_, tri) = self.lane(lane)?;
        triangle_hit_with_normal(ray, t, uvw, tri, self.lane_normal(lane))
    }

    /// The nearest candidate of `ray` among the used lanes with the Möller–Trumbore test:
    /// [`Triangle4::closest_fast`] with its scalar ending (normal and point) deferred to
    /// [`Deferred::finish`], as [`Triangle4::closest_deferred`] does for the watertight test,
    /// so that a closest-hit query computes one normal and one point instead of one per
    /// candidate that shrinks `t_max`. The candidate is the first lane of the smallest `t` in
    /// the interval `(ray.t_min, t_max)`: what the sequential loop keeps unless it would
    /// reject a nearer lane after the interval test (a non-finite point; a degenerate
    /// triangle is never a candidate: [`Triangle4::hittable_lanes`]), when `finish` returns
    /// `None` and the caller redoes its query with `closest_fast` (see
    /// [`Bvh4::closest_triangle_fast_with`](crate::bvh::Bvh4::closest_triangle_fast_with)).
    /// For a valid `ray` (the block queries check it once per ray).
    #[inline(always)]
    pub(crate) fn closest_fast_deferred(&self, ray: &Ray, t_max: f32) -> Option<Deferred> {
        let lanes = self.fast_lanes(ray)?;
        // The scalar interval test on all four lanes: `t > t_min && t < t_max`.
        let inside = lanes.t.cmpgt(Vec4::splat(ray.t_min)) & lanes.t.cmplt(Vec4::splat(t_max));
        let mut todo = lanes.candidates & inside.bitmask();
        if todo == 0 {
            return None;
        }
        let mut lane = todo.trailing_zeros() as usize;
        let mut t = at(lanes.t, lane);
        todo &= todo - 1;
        while todo != 0 {
            let l = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let tl = at(lanes.t, l);
            if tl < t {
                (lane, t) = (l, tl);
            }
        }
        let (_, uvw) = lanes.lane(lane);
        Some(Deferred::pending(lane, t, uvw))
    }

    /// The four lanes of `ray_triangle_fast` up to its interval test, for a valid `ray`;
    /// `None` when no used lane is a candidate.
    #[inline(always)]
    fn fast_lanes(&self, ray: &Ray) -> Option<FastLanes> {
        let hittable = self.hittable_lanes();
        let (a, b, c) = (rows(&self.a), rows(&self.b), rows(&self.c));
        // The scalar test's `a, b, c` finite is not tested here: a lane with a non-finite
        // coordinate always fails `det` finite. Such a coordinate makes some component of
        // `e1` or `e2` non-finite (NaN, or an infinity). If `e2_k` is, the two components of
        // `p = d x e2` that multiply it are non-finite whatever `d` is (`0 * inf` is NaN), and
        // `det = e1 . p` sums products with them, which are non-finite whatever `e1` is. If
        // only `e1_k` is, `det` has the term `e1_k * p_k`, non-finite whatever `p_k` is. A
        // sum with a non-finite term is non-finite.
        let d = splat(ray.dir);
        let e1 = sub(b, a);
        let e2 = sub(c, a);
        let p = cross(d, e2);
        let det = dot(e1, p);
        let det_ok = det.cmpne(Vec4::ZERO) & det.is_finite_mask();
        let inv = Vec4::ONE / det;
        let s = sub(splat(ray.origin), a);
        let u = dot(s, p) * inv;
        let u_ok = u.cmpge(Vec4::ZERO) & u.cmple(Vec4::ONE);
        // No return here when no lane is left (18-35 % of the blocks the bench's bunny rays
        // test): that skipped `q`, `v` and their tests (3.6 % fewer instructions), but its
        // branch, taken or not at random, cost more than they do: without it `whitted-mt`
        // runs the bunny's rays 4-7 % faster (docs/performance.md, phase 15).
        let early = hittable & det_ok & u_ok;
        let q = cross(s, e1);
        let v = dot(d, q) * inv;
        let v_ok = v.cmpge(Vec4::ZERO) & (u + v).cmple(Vec4::ONE);
        let candidates = (early & v_ok).bitmask();
        if candidates == 0 {
            return None;
        }
        let t = dot(e2, q) * inv;
        Some(FastLanes {
            candidates,
            t,
            u,
            v,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Calls the no-panic-annotated functions on opaque input, so the `--cfg whitted_no_panic`
    /// build has to prove them; `tests/triangle4.rs` compares them with the scalar loop.
    #[test]
    fn closest_fast_and_any_fast_run_on_opaque_input() {
        use core::hint::black_box;
        let tri = |z: f32| [Vec3::new(0.0, 0.0, z), Vec3::X.with_z(z), Vec3::Y.with_z(z)];
        let block = black_box(Triangle4::new(&[(3, tri(-2.0)), (4, tri(-1.0))]));
        let ray = black_box(Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z));
        let (lane, hit) = block.closest_fast(&ray).unwrap();
        assert_eq!((lane, hit.t, hit.u, hit.v), (1, 1.0, 0.25, 0.25));
        assert!(block.any_fast(&ray));
        let away = black_box(Ray::new(ray.origin, Vec3::Z));
        assert!(!block.any_fast(&away));
        assert!(block.closest_fast(&away).is_none());
    }
}
