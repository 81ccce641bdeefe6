use super::aabb::{far_reciprocal, inv_dir, pad_far, SLAB_FAR_SCALE, SLAB_FAR_SCALE_NEG};
use super::node::{BvhError, BvhNode, MAX_TRAVERSAL_DEPTH};
use crate::{Hit, Ray};
use glam::{BVec4A, Vec4};

/// A borrowed binary BVH: obvhs's `Bvh2::nodes` and `Bvh2::primitive_indices`, not copied.
///
/// `nodes[0]` is the root (an empty `nodes` is an empty scene). Leaves name primitives through
/// `primitive_indices`; the queries hand the caller those *original* primitive ids.
///
/// ```
/// use whitted::{bvh::{build_bvh, BuildQuality}, Vec3};
/// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
/// let owned = build_bvh(&tris, &[(Vec3::new(0.0, 0.0, -5.0), 1.0)], BuildQuality::Medium);
/// let bvh = owned.as_bvh();
/// assert_eq!(bvh.validate(2), Ok(()));
/// assert_eq!(bvh.nodes.len(), 3); // a root and two single-primitive leaves
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Bvh<'a> {
    /// The nodes; `nodes[0]` is the root.
    pub nodes: &'a [BvhNode],
    /// Leaf slots to original primitive ids.
    pub primitive_indices: &'a [u32],
}

/// One entry of the traversal stack: a node to visit and its box entry distance.
#[derive(Clone, Copy)]
struct Pending {
    node: u32,
    t_entry: f32,
}

impl<'a> Bvh<'a> {
    /// Borrows `nodes` and `primitive_indices` (no check: see [`Bvh::validate`]).
    ///
    /// ```
    /// use whitted::bvh::Bvh;
    /// let empty = Bvh::new(&[], &[]);
    /// assert_eq!(empty.validate(0), Ok(()));
    /// ```
    #[inline]
    pub const fn new(nodes: &'a [BvhNode], primitive_indices: &'a [u32]) -> Self {
        Self {
            nodes,
            primitive_indices,
        }
    }

    /// The box of the node at `index`, if it exists.
    #[inline(always)]
    fn child(&self, index: usize) -> Result<&'a BvhNode, BvhError> {
        self.nodes.get(index).ok_or(BvhError::ChildOutOfRange)
    }

    /// The slice of `primitive_indices` a leaf covers.
    #[inline(always)]
    pub(super) fn leaf_prims(&self, node: &BvhNode) -> Result<&'a [u32], BvhError> {
        let start = node.first_index as usize;
        let end = start
            .checked_add(node.prim_count as usize)
            .ok_or(BvhError::LeafOutOfRange)?;
        self.primitive_indices
            .get(start..end)
            .ok_or(BvhError::LeafOutOfRange)
    }

    /// Front-to-back walk over the leaves whose boxes the segment `(ray.t_min, t_max)`
    /// overlaps, where `t_max` starts at `ray.t_max` and `on_prim(prim_id, &mut t_max)` may
    /// shrink it. Stops with `Ok(true)` as soon as `on_prim` returns true.
    ///
    /// Bounded on any input: at most `nodes.len()` node visits (then `Cycle`), a fixed stack
    /// (then `StackOverflow`), every index checked.
    #[inline(always)]
    fn walk<F: FnMut(u32, &mut f32) -> bool>(
        &self,
        ray: &Ray,
        mut on_prim: F,
    ) -> Result<bool, BvhError> {
        let Some(root) = self.nodes.first() else {
            return Ok(false);
        };
        if !ray.is_valid() {
            return Ok(false);
        }
        let slab = SlabRay::new(ray);
        let mut t_max = ray.t_max;
        // The far bound every box test and stack pop compares against; follows t_max.
        let mut t_far = far_bound(t_max);
        if slab.test(root, t_far).is_none() {
            return Ok(false);
        }

        let mut stack = [Pending {
            node: 0,
            t_entry: 0.0,
        }; MAX_TRAVERSAL_DEPTH];
        let mut len = 0usize;
        let mut budget = self.nodes.len();
        let mut current = 0usize;
        loop {
            if budget == 0 {
                return Err(BvhError::Cycle);
            }
            budget -= 1;
            let node = self.child(current)?;
            if node.is_leaf() {
                for &prim in self.leaf_prims(node)? {
                    if on_prim(prim, &mut t_max) {
                        return Ok(true);
                    }
                }
                t_far = far_bound(t_max);
            } else {
                let a = node.first_index as usize;
                let b = a.checked_add(1).ok_or(BvhError::ChildOutOfRange)?;
                let (node_a, node_b) = (self.child(a)?, self.child(b)?);
                match (slab.test(node_a, t_far), slab.test(node_b, t_far)) {
                    (Some(ta), Some(tb)) => {
                        // Visit the nearer child now, the farther one later (ties: first child).
                        let (near, far, t_far) = if tb < ta { (b, a, ta) } else { (a, b, tb) };
                        let slot = stack.get_mut(len).ok_or(BvhError::StackOverflow)?;
                        // `far` came from a u32 (or u32 + 1 < nodes.len() <= usize::MAX).
                        *slot = Pending {
                            node: far as u32,
                            t_entry: t_far,
                        };
                        len += 1;
                        current = near;
                        continue;
                    }
                    (Some(_), None) => {
                        current = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        current = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the nearest pending node still in front of the (possibly shrunk) t_max.
            loop {
                let Some(new_len) = len.checked_sub(1) else {
                    return Ok(false);
                };
                len = new_len;
                let Some(p) = stack.get(len) else {
                    return Ok(false);
                };
                if p.t_entry <= t_far {
                    current = p.node as usize;
                    break;
                }
            }
        }
    }

    /// The nearest hit along `ray`.
    ///
    /// `intersect(prim_id, &ray)` receives the original primitive id (the value stored in
    /// `primitive_indices`) and a copy of `ray` whose `t_max` has shrunk to the closest hit
    /// found so far. A returned hit counts only if `ray.t_min < hit.t < current t_max` (a NaN
    /// or out-of-range `t` is ignored), so on equal `t` the first primitive visited wins.
    /// Returns the id and hit, `Ok(None)` on a miss, an empty BVH or an invalid ray
    /// ([`Ray::is_valid`]), or the error that stopped the walk on a malformed BVH.
    ///
    /// Leaf boxes are tested conservatively ([`ray_aabb`](crate::bvh::ray_aabb), over the
    /// segment widened by [`PRUNE_MARGIN`]), children front to back; the walk is bounded and
    /// panic-free even on an unvalidated BVH.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, BuildQuality}, Hit, Ray, Vec3};
    /// // Three unit spheres along -z, intersected as their front planes z = c + r for brevity.
    /// let spheres = [(Vec3::new(0.0, 0.0, -3.0), 1.0), (Vec3::new(0.0, 0.0, -6.0), 1.0),
    ///                (Vec3::new(0.0, 0.0, -9.0), 1.0)];
    /// let owned = build_bvh(&[], &spheres, BuildQuality::Medium);
    /// let bvh = owned.as_bvh();
    /// let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
    /// let hit = bvh.closest_hit(&ray, |id, r| {
    ///     let (c, radius) = spheres[id as usize];
    ///     let t = (c.z + radius - r.origin.z) / r.dir.z;
    ///     (t > r.t_min && t < r.t_max).then(|| Hit { t, ..Hit::default() })
    /// });
    /// let (id, h) = hit.unwrap().unwrap();
    /// assert_eq!((id, h.t), (0, 2.0));
    /// ```
    pub fn closest_hit<F: FnMut(u32, &Ray) -> Option<Hit>>(
        &self,
        ray: &Ray,
        mut intersect: F,
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        let mut best: Option<(u32, Hit)> = None;
        let mut probe = *ray;
        self.walk(ray, |prim, t_max| {
            closest_step(prim, &mut probe, t_max, &mut best, &mut intersect);
            false
        })?;
        Ok(best)
    }

    /// Visits the candidate primitives of `ray` (those in leaves whose boxes overlap the
    /// segment `(t_min, t_max)`) until `visit(prim_id)` returns true; `Ok(true)` if it did.
    ///
    /// `prim_id` is the original primitive id. Every candidate is visited at most once per
    /// leaf slot, roughly front to back; the visitor does its own intersection. Use it for
    /// occlusion with early out (return true on the first blocker) or for attenuated shadow
    /// rays (accumulate transmittance and return false to continue). `Ok(false)` for an empty
    /// BVH or an invalid ray; the error that stopped the walk on a malformed BVH.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, BuildQuality}, Ray, Vec3};
    /// let spheres = [(Vec3::new(0.0, 0.0, -3.0), 1.0), (Vec3::new(5.0, 0.0, -3.0), 1.0)];
    /// let owned = build_bvh(&[], &spheres, BuildQuality::Fast);
    /// let bvh = owned.as_bvh();
    /// // The segment to z = -1.5 passes through the first sphere's box only.
    /// let ray = Ray::segment(Vec3::ZERO, -Vec3::Z, 0.0, 1.5);
    /// let mut seen = Vec::new();
    /// assert_eq!(bvh.any_hit(&ray, |id| { seen.push(id); false }), Ok(false));
    /// assert_eq!(seen, [] as [u32; 0]); // box starts at t = 2
    /// let ray = Ray::segment(Vec3::ZERO, -Vec3::Z, 0.0, 10.0);
    /// assert_eq!(bvh.any_hit(&ray, |id| { seen.push(id); id == 0 }), Ok(true));
    /// assert_eq!(seen, [0]);
    /// ```
    pub fn any_hit<F: FnMut(u32) -> bool>(
        &self,
        ray: &Ray,
        mut visit: F,
    ) -> Result<bool, BvhError> {
        self.walk(ray, |prim, _| visit(prim))
    }
}

/// The relative margin by which traversal widens the segment `[t_min, t_max]` before its box
/// tests (on top of the slab test's own 2γ(3) padding).
///
/// Ize's padding makes the box test exact-ray conservative, but an intersector's computed `t`
/// has its own rounding: a ray through a mesh vertex gets `t` values that differ in the last
/// bits from each triangle meeting there, and some fall just *before* their leaf box's computed
/// entry. Without this margin the walk can cull the leaf holding the nearest such hit once a
/// neighbour's hit a few ulps farther has shrunk `t_max` (measured: Möller–Trumbore rays
/// from 2000 cell sizes away). With it, [`Bvh::closest_hit`] returns brute force's nearest hit
/// whenever the intersector's relative `t` error is below the margin, for the price of
/// visiting boxes entered up to 0.1 % beyond the current nearest hit.
///
/// ```
/// assert_eq!(whitted::bvh::PRUNE_MARGIN, 1.0 / 1024.0);
/// ```
pub const PRUNE_MARGIN: f32 = 1.0 / 1024.0;

/// `t` moved toward +inf by [`PRUNE_MARGIN`] (relative; 0, infinities and NaN unchanged).
#[inline(always)]
pub(super) fn widen_max(t: f32) -> f32 {
    if t > 0.0 {
        t * (1.0 + PRUNE_MARGIN)
    } else {
        t * (1.0 - PRUNE_MARGIN)
    }
}

/// One primitive of a closest-hit walk (binary, wide, and the trace's slot loops):
/// `intersect(prim, probe)` with `probe.t_max` set to the nearest hit so far `t_max`; a hit
/// strictly inside `(probe.t_min, t_max)` becomes the nearest (so on equal `t` the first
/// visited wins).
#[inline(always)]
pub(crate) fn closest_step(
    prim: u32,
    probe: &mut Ray,
    t_max: &mut f32,
    best: &mut Option<(u32, Hit)>,
    intersect: impl FnOnce(u32, &Ray) -> Option<Hit>,
) {
    probe.t_max = *t_max;
    if let Some(hit) = intersect(prim, probe) {
        if hit.t > probe.t_min && hit.t < *t_max {
            *t_max = hit.t;
            *best = Some((prim, hit));
        }
    }
}

/// `t` moved toward -inf by [`PRUNE_MARGIN`] (relative; 0, infinities and NaN unchanged).
#[inline(always)]
pub(super) fn widen_min(t: f32) -> f32 {
    if t > 0.0 {
        t * (1.0 - PRUNE_MARGIN)
    } else {
        t * (1.0 + PRUNE_MARGIN)
    }
}

/// The far bound of the box tests for the current nearest hit `t_max`: widened by
/// [`PRUNE_MARGIN`], then padded like a slab distance (the `t_max` that
/// [`ray_aabb`](crate::bvh::ray_aabb) pads, computed once per change instead of per box).
///
/// For `t_max >= 0` (every query's after a hit, and every ray's whose segment is not
/// reversed) that is `t_max · (1 + PRUNE_MARGIN) · SLAB_FAR_SCALE`, both selects decided: the
/// same bits (`±0` stays `±0` either way), fewer instructions on the walks' hot paths.
#[inline(always)]
pub(super) fn far_bound(t_max: f32) -> f32 {
    if t_max >= 0.0 {
        t_max * (1.0 + PRUNE_MARGIN) * SLAB_FAR_SCALE
    } else {
        pad_far(widen_max(t_max))
    }
}

/// The per-ray part of [`ray_aabb`](crate::bvh::ray_aabb), laid out for 4-lane arithmetic
/// (glam's `Vec4`: SSE2 on x86-64, NEON on aarch64, scalar elsewhere; the same IEEE
/// operations in every case, so the same bits).
#[derive(Clone, Copy)]
struct SlabRay {
    origin: Vec4,
    inv: Vec4,
    /// The reciprocal of the far planes ([`far_reciprocal`]).
    inv_far: Vec4,
    /// True if the far distances are padded after the product (`t_min < 0`).
    pad_products: bool,
    /// Lanes whose `1 / d` is negative: the entry plane is the box maximum there.
    negative: BVec4A,
    /// `t_min` widened by [`PRUNE_MARGIN`].
    t_min: f32,
}

impl SlabRay {
    #[inline(always)]
    fn new(ray: &Ray) -> Self {
        let inv = inv_dir(ray.dir);
        let t_min = widen_min(ray.t_min);
        let (inv_far, pad_products) = far_reciprocal(inv, t_min);
        Self {
            origin: ray.origin.extend(0.0),
            inv: inv.extend(1.0),
            inv_far: inv_far.extend(1.0),
            pad_products,
            negative: BVec4A::new(
                inv.x.is_sign_negative(),
                inv.y.is_sign_negative(),
                inv.z.is_sign_negative(),
                false,
            ),
            t_min,
        }
    }

    /// Exactly `ray_aabb(origin, inv, t_min, t_max, node.min, node.max)` for the `t_max`
    /// whose padded bound is `t_far` ([`far_bound`]): the six slab distances are computed
    /// lane-wise, then folded in ray_aabb's order with its comparisons (a NaN distance
    /// constrains nothing); the pad lane is ignored.
    #[inline(always)]
    fn test(&self, node: &BvhNode, t_far: f32) -> Option<f32> {
        let lo = Vec4::from_array(node.min);
        let hi = Vec4::from_array(node.max);
        let entry = Vec4::select(self.negative, hi, lo);
        let exit = Vec4::select(self.negative, lo, hi);
        let near = (entry - self.origin) * self.inv;
        let mut far = (exit - self.origin) * self.inv_far;
        if self.pad_products {
            // pad_far lane-wise: NaN fails the comparison and stays NaN, as in the scalar form.
            far = Vec4::select(
                far.cmpgt(Vec4::ZERO),
                far * SLAB_FAR_SCALE,
                far * SLAB_FAR_SCALE_NEG,
            );
        }
        let mut t0 = self.t_min;
        let mut t1 = t_far;
        for (n, f) in [(near.x, far.x), (near.y, far.y), (near.z, far.z)] {
            if n > t0 {
                t0 = n;
            }
            if f < t1 {
                t1 = f;
            }
        }
        if t0 <= t1 {
            Some(t0)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::aabb::{grazing_cases, special_values};
    use crate::bvh::ray_aabb;
    use glam::Vec3;

    /// The lane-wise box test returns the same bits as `ray_aabb` on every combination of
    /// special values (±0, ±inf, NaN, huge, tiny), including NaN box corners and pad lanes.
    #[test]
    fn slab_ray_matches_ray_aabb_bit_for_bit() {
        let mut pick = special_values(0x2545_f491_4f6c_dd1du64);
        let mut compared = 0;
        for _ in 0..200_000 {
            let v = |p: &mut dyn FnMut() -> f32| Vec3::new(p(), p(), p());
            let (origin, dir) = (v(&mut pick), v(&mut pick));
            let ray = Ray::segment(origin, dir, pick(), pick());
            if !ray.is_valid() {
                continue;
            }
            let (lo, hi) = (v(&mut pick), v(&mut pick));
            let mut node = BvhNode::leaf(lo, hi, 0, 1);
            node.min[3] = pick();
            node.max[3] = pick();
            let t_max = pick();
            let slab = SlabRay::new(&ray);
            let expected = ray_aabb(
                origin,
                inv_dir(dir),
                widen_min(ray.t_min),
                widen_max(t_max),
                lo,
                hi,
            );
            let got = slab.test(&node, far_bound(t_max));
            assert_eq!(
                got.map(f32::to_bits),
                expected.map(f32::to_bits),
                "{ray:?} {node:?} {t_max}"
            );
            compared += 1;
        }
        assert!(compared > 10_000, "{compared}");
        // Boxes the ray leaves within a few ulps of entering them: each rounding decides.
        let mut case = grazing_cases(0x7f4a_7c15_9e37_79b9u64);
        let mut hits = 0;
        for _ in 0..20_000 {
            let (origin, dir, t_min, lo, hi) = case();
            let ray = Ray::segment(origin, dir, t_min, f32::INFINITY);
            let node = BvhNode::leaf(lo, hi, 0, 1);
            let t_min = widen_min(ray.t_min);
            let expected = ray_aabb(origin, inv_dir(dir), t_min, f32::INFINITY, lo, hi);
            let got = SlabRay::new(&ray).test(&node, far_bound(f32::INFINITY));
            assert_eq!(
                got.map(f32::to_bits),
                expected.map(f32::to_bits),
                "{ray:?} {lo} {hi}"
            );
            hits += got.is_some() as u32;
        }
        assert!((5_000..15_000).contains(&hits), "{hits}");
    }
}
