//! Host-side spatial-split BVH building ([`BuildQuality::Spatial`](super::BuildQuality)).
//!
//! A top-down binned SAH build whose nodes may cut a triangle in two and give each child the
//! box of its part: spatial splits (Stich, Friedrich and Dietrich, "Spatial Splits in Bounding
//! Volume Hierarchies", HPG 2009), with their reference unsplitting. Where long or slanted
//! triangles make the children of every object partition overlap, a split plane that cuts
//! them gives tighter boxes, at the price of references that appear in more than one leaf.
//! obvhs's reinsertion and leaf collapse then refine the tree as in its presets.
//!
//! What is split and how far:
//! - only triangles (a sphere's part of a slab is not worth a clipped box here): in a spatial
//!   split a sphere goes whole to one side;
//! - triangle parts are clipped in f64 and their boxes rounded outward to f32, then
//!   intersected with the reference's box, so a box always contains its part;
//! - at most one duplicate reference per primitive on average (the total is at most twice the
//!   primitive count), each one charged [`DUPLICATE_COST`] in the split cost;
//! - the split build's depth stays below [`SPLIT_DEPTH_LIMIT`]: past it, object-median splits.

use super::build::{next_down, next_up};
use super::node::MAX_TRAVERSAL_DEPTH;
use glam::{DVec3, Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::bvh2::Bvh2;
use obvhs::BvhBuildParams;

/// Bins per axis, for object and spatial splits alike.
const BINS: usize = 32;

/// The SAH cost of visiting a node, in units of one primitive test.
const TRAVERSAL_COST: f64 = 1.0;

/// Spatial splits are tried at a node where the children of its best object split overlap
/// by more than this fraction of the root's half area (Stich et al.'s α, 1e-5 in their paper).
const OVERLAP_THRESHOLD: f64 = 1e-5;

/// Spatial splits are tried only at nodes of at least this many references. Below it, cutting
/// every straddling triangle at up to 31 planes an axis took most of the build time (the
/// bunny: 2.2 s, 0.8 s with this limit) for splits that change the walks by less than 0.2 %
/// in instructions (docs/performance.md, phase 19).
const SPATIAL_MIN_REFERENCES: usize = 64;

/// The SAH charge of each reference a spatial split duplicates, in primitive tests at the
/// node. Without it, duplicated references cost more traversal time than the SAH says: +63 %
/// references on sponza and 3 to 7 % slower walks on the kitchen; with it, +8 % and +7 %
/// (docs/performance.md, phases 18 and 19).
const DUPLICATE_COST: f64 = 1.0;

/// The duplicates a build may make, as a fraction of its primitives (shared among the
/// subtrees in proportion to their references).
const DUPLICATE_BUDGET: f64 = 1.0;

/// The split build's depth limit: a node at depth `d` with `n` references is split at its
/// object median once `d + ceil(log2(n))` reaches it, so no leaf lies deeper. The margin
/// below [`MAX_TRAVERSAL_DEPTH`] is for obvhs's reinsertion, which may deepen the tree (a
/// tree that still ends too deep is rebuilt balanced by `build_bvh`).
const SPLIT_DEPTH_LIMIT: usize = MAX_TRAVERSAL_DEPTH - 8;

/// One reference to a primitive: the slot of its box in the build's input and the box of the
/// part it stands for.
#[derive(Clone, Copy, Debug)]
struct Reference {
    slot: u32,
    bounds: Aabb,
}

/// A subtree to build: its references, its root's depth, and how many duplicates it may
/// still make.
struct Task {
    refs: Vec<Reference>,
    depth: usize,
    budget: usize,
}

/// What a node of the build becomes: a leaf over its references, or an inner node whose two
/// children are still to build.
enum Step {
    Leaf(Aabb, Vec<Reference>),
    Split {
        bounds: Aabb,
        left: Task,
        right: Task,
    },
}

/// A built subtree: its nodes, its root first and each pair of children after its parent,
/// and the slots its leaves name, in the order the serial build makes them (each left
/// subtree whole before its right sibling).
#[derive(Default)]
struct Part {
    nodes: Vec<Bvh2Node>,
    primitive_indices: Vec<u32>,
}

/// The binning of references by their centroids on one axis: `BINS` equal bins over the
/// range of the centroids.
#[derive(Clone, Copy, Debug)]
struct CentroidBins {
    axis: usize,
    lo: f64,
    scale: f64,
}

impl CentroidBins {
    /// The bins of `refs` on `axis`; `None` if their centroids do not spread on it.
    fn new(refs: &[Reference], axis: usize) -> Option<Self> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in refs {
            let c = centroid(&r.bounds, axis);
            (lo, hi) = (lo.min(c), hi.max(c));
        }
        (hi > lo).then(|| Self {
            axis,
            lo,
            scale: BINS as f64 / (hi - lo),
        })
    }

    /// The bin of `r`'s centroid.
    fn of(&self, r: &Reference) -> usize {
        (((centroid(&r.bounds, self.axis) - self.lo) * self.scale) as usize).min(BINS - 1)
    }
}

/// The best split found at a node.
#[derive(Clone, Copy, Debug)]
enum Split {
    /// References whose centroid bin is below `bin` go left.
    Object { bins: CentroidBins, bin: usize },
    /// The plane `p[axis] = plane` cuts the references that straddle it.
    Spatial { axis: usize, plane: f32 },
}

/// Half the surface area of a box, in f64 (no overflow for any finite f32 box); 0 for an
/// empty box.
fn half_area(b: &Aabb) -> f64 {
    if !b.valid() {
        return 0.0;
    }
    let d = b.max.as_dvec3() - b.min.as_dvec3();
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The centroid coordinate of a box on `axis`, in f64.
fn centroid(b: &Aabb, axis: usize) -> f64 {
    (b.min[axis] as f64 + b.max[axis] as f64) * 0.5
}

/// The largest f32 at or below `x`.
fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        next_down(f)
    } else {
        f
    }
}

/// The smallest f32 at or above `x`.
fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        next_up(f)
    } else {
        f
    }
}

/// A box in f64 as its corners (`min > max`: empty).
type Corners = (DVec3, DVec3);

const NO_CORNERS: Corners = (DVec3::INFINITY, DVec3::NEG_INFINITY);

/// The points where the edges of triangle `v` cross the plane `p[axis] = plane` (strictly),
/// as a box: each point `p + (q - p) (plane - p_axis) / (q_axis - p_axis)` padded by 2⁻⁴⁸ of
/// its edge's magnitude (far above f64's rounding error, far below f32's ulp), its `axis`
/// coordinate the plane itself.
fn plane_crossings(v: &[DVec3; 3], axis: usize, plane: f64) -> Corners {
    let (mut min, mut max) = NO_CORNERS;
    for i in 0..3 {
        let (p, q) = (v[i], v[(i + 1) % 3]);
        let (pa, qa) = (p[axis], q[axis]);
        if (pa < plane && plane < qa) || (qa < plane && plane < pa) {
            let mut x = p + (q - p) * ((plane - pa) / (qa - pa));
            let mut pad = p.abs().max(q.abs()) * f64::powi(2.0, -48);
            (x[axis], pad[axis]) = (plane, 0.0);
            min = min.min(x - pad);
            max = max.max(x + pad);
        }
    }
    (min, max)
}

/// The box of the part of triangle `v` between `lo` and `hi` on `axis`, given the crossings
/// of both planes: those points and the vertices in the slab, rounded outward to f32,
/// intersected with `within` and the slab; `None` if empty.
fn slab_part(
    v: &[DVec3; 3],
    axis: usize,
    (lo, hi): (f32, f32),
    crossings: [Corners; 2],
    within: &Aabb,
) -> Option<Aabb> {
    let (mut min, mut max) = (
        crossings[0].0.min(crossings[1].0),
        crossings[0].1.max(crossings[1].1),
    );
    for p in v {
        if lo as f64 <= p[axis] && p[axis] <= hi as f64 {
            min = min.min(*p);
            max = max.max(*p);
        }
    }
    if min.x > max.x || min.x.is_nan() {
        return None;
    }
    let rounded = Aabb::new(
        Vec3A::new(round_down(min.x), round_down(min.y), round_down(min.z)),
        Vec3A::new(round_up(max.x), round_up(max.y), round_up(max.z)),
    );
    let mut b = rounded.intersection(within);
    b.min[axis] = b.min[axis].max(lo);
    b.max[axis] = b.max[axis].min(hi);
    b.valid().then_some(b)
}

/// The box of the part of triangle `tri` between the planes `p[axis] = lo` and
/// `p[axis] = hi`, intersected with `within`; `None` where that part is empty.
///
/// Sutherland–Hodgman clipping of the triangle against the slab, in f64: the vertices inside
/// and the points where edges cross either plane ([`plane_crossings`], padded), rounded
/// outward to f32. So the box contains the part.
fn clip_triangle(tri: &[Vec3; 3], axis: usize, lo: f32, hi: f32, within: &Aabb) -> Option<Aabb> {
    let v = tri.map(|p| p.as_dvec3());
    let crossings = [
        plane_crossings(&v, axis, lo as f64),
        plane_crossings(&v, axis, hi as f64),
    ];
    slab_part(&v, axis, (lo, hi), crossings, within)
}

/// The parts of triangle `tri` cut by the ascending planes `cuts` on `axis`: part `i` lies
/// between `cuts[i - 1]` and `cuts[i]` (the first below `cuts[0]`, the last above the last
/// cut); each one's box, as [`clip_triangle`] gives it, goes to `part(i, box)` unless empty.
/// Each plane's crossings are computed once for the two parts it bounds.
fn clip_triangle_parts(
    tri: &[Vec3; 3],
    axis: usize,
    cuts: &[f32],
    within: &Aabb,
    mut part: impl FnMut(usize, Aabb),
) {
    let v = tri.map(|p| p.as_dvec3());
    let mut below = (f32::NEG_INFINITY, NO_CORNERS);
    for i in 0..=cuts.len() {
        let above = match cuts.get(i) {
            Some(&c) => (c, plane_crossings(&v, axis, c as f64)),
            None => (f32::INFINITY, NO_CORNERS),
        };
        if let Some(b) = slab_part(&v, axis, (below.0, above.0), [below.1, above.1], within) {
            part(i, b);
        }
        below = above;
    }
}

/// `ceil(log2(n))` (0 for `n <= 1`).
fn ceil_log2(n: usize) -> usize {
    (usize::BITS - n.saturating_sub(1).leading_zeros()) as usize
}

/// The union of the references' boxes.
fn bounds_of(refs: &[Reference]) -> Aabb {
    refs.iter().fold(Aabb::INVALID, |b, r| b.union(&r.bounds))
}

/// The SAH sweep over `BINS` bins: for each plane `k` in `1..BINS` between bins `k - 1` and
/// `k`, `cost(k, left box, left count, right box, right count)` where the left side is bins
/// `..k` (counting the references that enter a bin there) and the right side bins `k..`
/// (counting those that leave a bin there); planes with an empty side are skipped.
fn sweep_bins(
    boxes: &[Aabb; BINS],
    enter: &[usize; BINS],
    exit: &[usize; BINS],
    mut cost: impl FnMut(usize, &Aabb, usize, &Aabb, usize),
) {
    let mut right = [(Aabb::INVALID, 0usize); BINS];
    let mut acc = (Aabb::INVALID, 0usize);
    for k in (1..BINS).rev() {
        acc = (acc.0.union(&boxes[k]), acc.1 + exit[k]);
        right[k] = acc;
    }
    let mut left = (Aabb::INVALID, 0usize);
    for k in 1..BINS {
        left = (left.0.union(&boxes[k - 1]), left.1 + enter[k - 1]);
        let (rb, rn) = right[k];
        if left.1 != 0 && rn != 0 {
            cost(k, &left.0, left.1, &rb, rn);
        }
    }
}

/// The settings of one build, shared by the threads that build its subtrees.
struct SpatialBuilder<'a> {
    /// The input's primitives by slot: a triangle's vertices, `None` for a sphere.
    shapes: &'a (dyn Fn(u32) -> Option<[Vec3; 3]> + Sync),
    max_leaf: usize,
    /// Nodes at depth `d` with `n` references are split at their object median once
    /// `d + ceil(log2(n))` reaches it.
    depth_limit: usize,
    /// Half area of the root box (the reference of [`OVERLAP_THRESHOLD`]).
    root_area: f64,
}

impl Part {
    /// A subtree whose root, node 0, is still to fill.
    fn with_root() -> Self {
        Self {
            nodes: vec![Bvh2Node::default()],
            ..Self::default()
        }
    }

    /// A subtree of one leaf over `refs`, whose boxes' union is `bounds`.
    fn leaf(bounds: Aabb, refs: &[Reference]) -> Self {
        let mut part = Self::with_root();
        part.set_leaf(0, bounds, refs);
        part
    }

    /// Makes `node` a leaf over `refs`, whose boxes' union is `bounds`.
    fn set_leaf(&mut self, node: usize, bounds: Aabb, refs: &[Reference]) {
        let first = self.primitive_indices.len() as u32;
        self.primitive_indices.extend(refs.iter().map(|r| r.slot));
        if let Some(n) = self.nodes.get_mut(node) {
            *n = Bvh2Node::new(bounds, refs.len() as u32, first);
        }
    }

    /// The subtree of an inner node over `bounds` whose children are the subtrees `left`
    /// and `right`: laid out as the serial build lays it out (the root, the two children's
    /// roots, then the rest of `left`, then the rest of `right`), so the same nodes to the
    /// bit.
    fn joined(bounds: Aabb, left: Part, right: Part) -> Self {
        let (nl, pl) = (left.nodes.len(), left.primitive_indices.len());
        let mut nodes = Vec::with_capacity(1 + nl + right.nodes.len());
        nodes.push(Bvh2Node::new(bounds, 0, 1));
        // A part's root lands at 1 (left) or 2 (right), its node `i >= 1` at `i + shift`:
        // an inner node's children (never a part's root) move by `shift`, a leaf's
        // primitives by `prims`.
        let moved = |n: &Bvh2Node, shift: usize, prims: usize| {
            let mut n = *n;
            n.first_index += if n.prim_count == 0 { shift } else { prims } as u32;
            n
        };
        let (sl, sr) = (2, nl + 1);
        for (part, shift, prims) in [(&left, sl, 0), (&right, sr, pl)] {
            nodes.extend(part.nodes.first().map(|n| moved(n, shift, prims)));
        }
        for (part, shift, prims) in [(&left, sl, 0), (&right, sr, pl)] {
            nodes.extend(part.nodes.iter().skip(1).map(|n| moved(n, shift, prims)));
        }
        let mut primitive_indices = left.primitive_indices;
        primitive_indices.extend(right.primitive_indices);
        Self {
            nodes,
            primitive_indices,
        }
    }
}

impl SpatialBuilder<'_> {
    /// Builds the subtree of `task` on this thread: the nodes depth first, left before right.
    fn serial(&self, task: Task) -> Part {
        let mut part = Part::with_root();
        let mut tasks = vec![(0usize, task)];
        while let Some((node, task)) = tasks.pop() {
            match self.step(task) {
                Step::Leaf(bounds, refs) => part.set_leaf(node, bounds, &refs),
                Step::Split {
                    bounds,
                    left,
                    right,
                } => {
                    let child = part.nodes.len();
                    part.nodes.extend([Bvh2Node::default(); 2]);
                    if let Some(n) = part.nodes.get_mut(node) {
                        *n = Bvh2Node::new(bounds, 0, child as u32);
                    }
                    tasks.push((child + 1, right));
                    tasks.push((child, left));
                }
            }
        }
        part
    }

    /// Builds the subtree of `task`, the two children of each node of at least `parallel`
    /// references side by side on rayon's current pool (the global one unless called in
    /// `ThreadPool::install`), smaller subtrees on one thread ([`SpatialBuilder::serial`]).
    /// The same nodes to the bit as the serial build, whatever the number of threads.
    fn parallel(&self, task: Task, parallel: usize) -> Part {
        if task.refs.len() < parallel {
            return self.serial(task);
        }
        match self.step(task) {
            Step::Leaf(bounds, refs) => Part::leaf(bounds, &refs),
            Step::Split {
                bounds,
                left,
                right,
            } => {
                let (l, r) = rayon::join(
                    || self.parallel(left, parallel),
                    || self.parallel(right, parallel),
                );
                Part::joined(bounds, l, r)
            }
        }
    }

    /// The cheapest object split of `refs` by binned SAH, its cost relative to a primitive
    /// test, and the half area of its children's overlap.
    fn best_object_split(&self, refs: &[Reference], area: f64) -> Option<(Split, f64, f64)> {
        let mut best: Option<(Split, f64, f64)> = None;
        for axis in 0..3 {
            let Some(centroids) = CentroidBins::new(refs, axis) else {
                continue;
            };
            let mut boxes = [Aabb::INVALID; BINS];
            let mut counts = [0usize; BINS];
            for r in refs {
                let k = centroids.of(r);
                (boxes[k], counts[k]) = (boxes[k].union(&r.bounds), counts[k] + 1);
            }
            sweep_bins(&boxes, &counts, &counts, |k, lb, ln, rb, rn| {
                let cost =
                    TRAVERSAL_COST + (half_area(lb) * ln as f64 + half_area(rb) * rn as f64) / area;
                if best.is_none_or(|(_, c, _)| cost < c) {
                    let overlap = half_area(&lb.intersection(rb));
                    let split = Split::Object {
                        bins: centroids,
                        bin: k,
                    };
                    best = Some((split, cost, overlap));
                }
            });
        }
        best
    }

    /// The cheapest spatial split of `refs` (inside `bounds`) by binned SAH, each duplicate
    /// charged [`DUPLICATE_COST`], and its cost.
    fn best_spatial_split(
        &self,
        refs: &[Reference],
        bounds: &Aabb,
        area: f64,
    ) -> Option<(Split, f64)> {
        let n = refs.len();
        let mut best: Option<(Split, f64)> = None;
        for axis in 0..3 {
            let (bl, bh) = (bounds.min[axis] as f64, bounds.max[axis] as f64);
            if bh <= bl || bh.is_nan() || bl.is_nan() {
                continue;
            }
            let plane = |k: usize| (bl + (bh - bl) * (k as f64 / BINS as f64)) as f32;
            let inv_width = BINS as f64 / (bh - bl);
            let bin_of = |x: f64| (((x - bl) * inv_width).max(0.0) as usize).min(BINS - 1);
            let mut bins = [Aabb::INVALID; BINS];
            let (mut enter, mut exit) = ([0usize; BINS], [0usize; BINS]);
            for r in refs {
                let tri = (self.shapes)(r.slot);
                let (k0, k1) = match tri {
                    Some(_) => (
                        bin_of(r.bounds.min[axis] as f64),
                        bin_of(r.bounds.max[axis] as f64),
                    ),
                    None => {
                        let k = bin_of(centroid(&r.bounds, axis));
                        (k, k)
                    }
                };
                enter[k0] += 1;
                exit[k1] += 1;
                match tri {
                    Some(t) if k0 < k1 => {
                        let mut cuts = [0.0f32; BINS];
                        for (c, k) in cuts.iter_mut().zip(k0 + 1..=k1) {
                            *c = plane(k);
                        }
                        clip_triangle_parts(&t, axis, &cuts[..k1 - k0], &r.bounds, |i, b| {
                            bins[k0 + i] = bins[k0 + i].union(&b);
                        });
                    }
                    _ => bins[k0] = bins[k0].union(&r.bounds),
                }
            }
            sweep_bins(&bins, &enter, &exit, |k, lb, ln, rb, rn| {
                let p = plane(k);
                if !(bounds.min[axis] < p && p < bounds.max[axis]) {
                    return;
                }
                let duplicates = (ln + rn).saturating_sub(n) as f64;
                let cost = TRAVERSAL_COST
                    + (half_area(lb) * ln as f64 + half_area(rb) * rn as f64) / area
                    + DUPLICATE_COST * duplicates;
                if best.is_none_or(|(_, c)| cost < c) {
                    best = Some((Split::Spatial { axis, plane: p }, cost));
                }
            });
        }
        best
    }

    /// Partitions `refs` by a spatial split: references on one side go there; a straddling
    /// one is cut in two, or kept whole on one side where that is cheaper (Stich et al.'s
    /// reference unsplitting), and always kept whole for a sphere or once the duplicate
    /// budget is spent (each cut takes one from it).
    fn partition_spatial(
        &self,
        refs: Vec<Reference>,
        axis: usize,
        plane: f32,
        budget: &mut usize,
    ) -> (Vec<Reference>, Vec<Reference>) {
        let (mut left, mut right, mut straddling) = (Vec::new(), Vec::new(), Vec::new());
        let (mut lb, mut rb) = (Aabb::INVALID, Aabb::INVALID);
        for r in refs {
            if r.bounds.max[axis] <= plane {
                lb = lb.union(&r.bounds);
                left.push(r);
            } else if r.bounds.min[axis] >= plane {
                rb = rb.union(&r.bounds);
                right.push(r);
            } else {
                straddling.push(r);
            }
        }
        for r in straddling {
            let (nl, nr) = (left.len() as f64, right.len() as f64);
            let whole_left = half_area(&lb.union(&r.bounds)) * (nl + 1.0) + half_area(&rb) * nr;
            let whole_right = half_area(&lb) * nl + half_area(&rb.union(&r.bounds)) * (nr + 1.0);
            let parts = match (self.shapes)(r.slot) {
                Some(tri) if *budget > 0 => {
                    let (lo, hi) = (r.bounds.min[axis], r.bounds.max[axis]);
                    match (
                        clip_triangle(&tri, axis, lo, plane, &r.bounds),
                        clip_triangle(&tri, axis, plane, hi, &r.bounds),
                    ) {
                        (Some(a), Some(b)) => Some((a, b)),
                        // Rounding left no part on one side: the whole box goes to the other.
                        (Some(_), None) => {
                            lb = lb.union(&r.bounds);
                            left.push(r);
                            continue;
                        }
                        (None, _) => {
                            rb = rb.union(&r.bounds);
                            right.push(r);
                            continue;
                        }
                    }
                }
                _ => None,
            };
            let split = parts.map(|(a, b)| {
                let cost =
                    half_area(&lb.union(&a)) * (nl + 1.0) + half_area(&rb.union(&b)) * (nr + 1.0);
                (a, b, cost)
            });
            match split {
                Some((a, b, cost)) if cost <= whole_left && cost <= whole_right => {
                    *budget -= 1;
                    lb = lb.union(&a);
                    rb = rb.union(&b);
                    left.push(Reference {
                        slot: r.slot,
                        bounds: a,
                    });
                    right.push(Reference {
                        slot: r.slot,
                        bounds: b,
                    });
                }
                _ if whole_left <= whole_right => {
                    lb = lb.union(&r.bounds);
                    left.push(r);
                }
                _ => {
                    rb = rb.union(&r.bounds);
                    right.push(r);
                }
            }
        }
        (left, right)
    }

    /// Decides one node: a leaf, or a split into two children still to build.
    fn step(&self, task: Task) -> Step {
        let Task {
            refs,
            depth,
            mut budget,
        } = task;
        let n = refs.len();
        let bounds = bounds_of(&refs);
        let forced_median = depth + ceil_log2(n) >= self.depth_limit;
        if n <= 1 || (forced_median && n <= self.max_leaf) {
            return Step::Leaf(bounds, refs);
        }
        let mut split = None;
        if !forced_median {
            let area = half_area(&bounds).max(f64::MIN_POSITIVE);
            let object = self.best_object_split(&refs, area);
            let mut best = object.map(|(s, cost, _)| (s, cost));
            let overlap = object.map_or(0.0, |(_, _, o)| o);
            if budget > 0
                && n >= SPATIAL_MIN_REFERENCES
                && overlap > OVERLAP_THRESHOLD * self.root_area
            {
                if let Some((s, cost)) = self.best_spatial_split(&refs, &bounds, area) {
                    if best.is_none_or(|(_, c)| cost < c) {
                        best = Some((s, cost));
                    }
                }
            }
            if n <= self.max_leaf && best.is_none_or(|(_, cost)| n as f64 <= cost) {
                return Step::Leaf(bounds, refs);
            }
            split = best.map(|(s, _)| s);
        }
        let (mut left, mut right) = match split {
            Some(Split::Object { bins, bin }) => refs.into_iter().partition(|r| bins.of(r) < bin),
            Some(Split::Spatial { axis, plane }) => {
                self.partition_spatial(refs, axis, plane, &mut budget)
            }
            None => (refs, Vec::new()),
        };
        if left.is_empty() || right.is_empty() {
            // No split, or one that left a side empty: the object median on the widest
            // centroid axis (stable sort: the same order for the same input).
            let mut all = left;
            all.append(&mut right);
            if all.len() <= self.max_leaf {
                return Step::Leaf(bounds, all);
            }
            let c = all.iter().fold(Aabb::INVALID, |b, r| {
                let mut b = b;
                b.extend(r.bounds.center());
                b
            });
            let axis = c.largest_axis();
            all.sort_by(|a, b| centroid(&a.bounds, axis).total_cmp(&centroid(&b.bounds, axis)));
            right = all.split_off(all.len() / 2);
            left = all;
        }
        // What is left of the budget goes to the children in proportion to their references
        // (as Embree shares its extended range), so neither side's splits starve the other's.
        let left_budget =
            (budget as u128 * left.len() as u128 / (left.len() + right.len()) as u128) as usize;
        Step::Split {
            bounds,
            right: Task {
                budget: budget - left_budget,
                refs: right,
                depth: depth + 1,
            },
            left: Task {
                budget: left_budget,
                refs: left,
                depth: depth + 1,
            },
        }
    }
}

/// Subtrees of at least this many references build their two children side by side
/// ([`SpatialBuilder::parallel`]); below it, one thread builds the whole subtree. Large
/// enough that a join (microseconds) and the copy of a subtree's nodes that it costs are
/// small against the binning and clipping of the subtree's references.
const PARALLEL_MIN_REFERENCES: usize = 4096;

/// A spatial-split BVH over `boxes` (leaves name slots `0..boxes.len()`, a slot may appear in
/// several leaves), refined by obvhs's reinsertion and leaf collapse with `params` (PLOC's
/// parameters do not apply). `shapes(slot)` gives the vertices of the triangle in a slot,
/// `None` for any other primitive, which is never split. The split build runs on rayon's
/// current pool; deterministic: the same tree, bit for bit, whatever the number of threads
/// (stable orders, and each subtree laid out as one thread would lay it out).
pub(super) fn spatial_split_bvh2(
    boxes: &[Aabb],
    shapes: &(dyn Fn(u32) -> Option<[Vec3; 3]> + Sync),
    params: &BvhBuildParams,
) -> Bvh2 {
    let max_leaf = params.max_prims_per_leaf.clamp(1, 255);
    let duplicates = (boxes.len() as f64 * DUPLICATE_BUDGET) as usize;
    let mut bvh2 = split_build(
        boxes,
        shapes,
        max_leaf as usize,
        SPLIT_DEPTH_LIMIT,
        duplicates,
        PARALLEL_MIN_REFERENCES,
    );
    let mut reinsertion = ReinsertionOptimizer::default();
    reinsertion.run(&mut bvh2, params.reinsertion_batch_ratio, None);
    collapse(&mut bvh2, max_leaf, params.collapse_traversal_cost);
    reinsertion.run(
        &mut bvh2,
        params.reinsertion_batch_ratio * params.post_collapse_reinsertion_batch_ratio_multiplier,
        None,
    );
    bvh2
}

/// The split build alone: leaves of at most `max_leaf` references, no deeper than
/// `depth_limit`, at most `duplicates` references more than `boxes`; subtrees of at least
/// `parallel` references split across threads (`usize::MAX`: all on this thread).
fn split_build(
    boxes: &[Aabb],
    shapes: &(dyn Fn(u32) -> Option<[Vec3; 3]> + Sync),
    max_leaf: usize,
    depth_limit: usize,
    duplicates: usize,
    parallel: usize,
) -> Bvh2 {
    let refs: Vec<Reference> = (0u32..)
        .zip(boxes)
        .map(|(slot, &bounds)| Reference { slot, bounds })
        .collect();
    let builder = SpatialBuilder {
        shapes,
        max_leaf,
        depth_limit,
        root_area: half_area(&bounds_of(&refs)),
    };
    let part = if refs.is_empty() {
        Part::default()
    } else {
        let task = Task {
            refs,
            depth: 0,
            budget: duplicates,
        };
        builder.parallel(task, parallel)
    };
    Bvh2 {
        nodes: part.nodes,
        primitive_indices: part.primitive_indices,
        children_are_ordered_after_parents: true,
        uses_spatial_splits: true,
        ..Bvh2::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_outward() {
        let third = 1.0f64 / 3.0;
        assert!((round_down(third) as f64) <= third && (round_up(third) as f64) >= third);
        assert_eq!(round_up(third).to_bits(), round_down(third).to_bits() + 1);
        assert_eq!(round_down(0.5), 0.5);
        assert_eq!(round_up(0.5), 0.5);
        assert_eq!(
            [0, 1, 2, 3, 4, 5, 8, 9].map(ceil_log2),
            [0, 0, 1, 2, 2, 3, 3, 4]
        );
    }

    #[test]
    fn half_area_is_exact_and_zero_when_empty() {
        let b = Aabb::new(Vec3A::ZERO, Vec3A::new(1.0, 2.0, 3.0));
        assert_eq!(half_area(&b), 2.0 + 6.0 + 3.0);
        assert_eq!(half_area(&Aabb::INVALID), 0.0);
        // f32::MAX-wide boxes: finite in f64.
        let huge = Aabb::new(Vec3A::splat(-f32::MAX), Vec3A::splat(f32::MAX));
        assert!(half_area(&huge).is_finite());
    }

    /// A right triangle cut by x = 0.5: the left part's box is [0, 0.5] x [0, 1], the right
    /// part's [0.5, 1] x [0, 0.5] (up to the padding's outward ulp).
    #[test]
    fn clip_of_a_right_triangle() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let all = Aabb::new(Vec3A::ZERO, Vec3A::new(1.0, 1.0, 0.0));
        let l = clip_triangle(&tri, 0, 0.0, 0.5, &all).unwrap();
        let r = clip_triangle(&tri, 0, 0.5, 1.0, &all).unwrap();
        assert_eq!((l.min, l.max), (Vec3A::ZERO, Vec3A::new(0.5, 1.0, 0.0)));
        assert_eq!((r.min.x, r.min.y, r.max.x), (0.5, 0.0, 1.0));
        assert!(r.max.y >= 0.5 && r.max.y <= next_up(0.5));
        assert!(clip_triangle(&tri, 0, 2.0, 3.0, &all).is_none());
        assert!(clip_triangle(&tri, 1, -1.0, -0.5, &all).is_none());
    }

    /// The deepest leaf of `bvh` (root = 0).
    fn depth(bvh: &Bvh2) -> usize {
        let (mut deepest, mut stack) = (0, vec![(0usize, 0usize)]);
        while let Some((i, d)) = stack.pop() {
            deepest = deepest.max(d);
            let n = bvh.nodes[i];
            if n.prim_count == 0 {
                let a = n.first_index as usize;
                stack.extend([(a, d + 1), (a + 1, d + 1)]);
            }
        }
        deepest
    }

    /// Uniform numbers in `[0, 1)` from a seeded PCG32.
    fn uniform(seed: u64) -> impl FnMut() -> f32 {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg32::seed_from_u64(seed);
        move || rng.random::<f32>()
    }

    /// The exact boxes of `tris`.
    fn boxes_of(tris: &[[Vec3; 3]]) -> Vec<Aabb> {
        tris.iter()
            .map(|[a, b, c]| Aabb::new(a.min(*b).min(*c).into(), a.max(*b).max(*c).into()))
            .collect()
    }

    /// 4000 random triangles, whose tree is 14 levels deep, built with a depth limit of 13
    /// (above the root's `ceil(log2(4000)) = 12`, so SAH splits come first): the limit bounds
    /// the tree, and every triangle is still in it.
    #[test]
    fn split_depth_is_bounded_by_the_limit() {
        let mut next = uniform(1);
        let tris: Vec<[Vec3; 3]> = (0..4000)
            .map(|_| {
                let p = Vec3::new(next(), next(), next()) * 10.0;
                [
                    p,
                    p + Vec3::new(next(), next(), 0.0) * 0.2,
                    p + Vec3::new(0.0, next(), next()) * 0.2,
                ]
            })
            .collect();
        let boxes = boxes_of(&tris);
        let shapes = |slot: u32| tris.get(slot as usize).copied();
        let free = depth(&split_build(
            &boxes,
            &shapes,
            4,
            SPLIT_DEPTH_LIMIT,
            0,
            usize::MAX,
        ));
        let bvh = split_build(&boxes, &shapes, 4, 13, 0, usize::MAX);
        let d = depth(&bvh);
        assert!(
            free > 13 && (12..=13).contains(&d),
            "depth {d}, {free} without the limit"
        );
        let mut ids = bvh.primitive_indices.clone();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), tris.len());
    }

    /// 20 walls (long triangles) across a 10-unit box among 2000 small triangles: a soup
    /// that spatial splits cut.
    fn long_among_small(seed: u64) -> Vec<[Vec3; 3]> {
        let mut next = uniform(seed);
        let mut tris: Vec<[Vec3; 3]> = (0..20)
            .map(|_| {
                let a = Vec3::new(next(), next(), next()) * 10.0;
                let b = Vec3::new(next(), next(), next()) * 10.0;
                [a, b, a + Vec3::new(next(), next(), next())]
            })
            .collect();
        tris.extend((0..2000).map(|_| {
            let p = Vec3::new(next(), next(), next()) * 10.0;
            [
                p,
                p + Vec3::new(next(), 0.0, next()) * 0.3,
                p + Vec3::new(0.0, next(), next()) * 0.3,
            ]
        }));
        tris
    }

    /// The split build with subtrees side by side (from 8 references up, so nearly every
    /// node joins two subtrees built apart) gives the serial build's nodes and slots, bit
    /// for bit, on pools of one, two and three threads.
    #[test]
    fn parallel_split_build_is_the_serial_one() {
        let tris = long_among_small(11);
        let boxes = boxes_of(&tris);
        let shapes = |slot: u32| tris.get(slot as usize).copied();
        let serial = split_build(&boxes, &shapes, 4, SPLIT_DEPTH_LIMIT, 2000, usize::MAX);
        assert!(
            serial.primitive_indices.len() > tris.len(),
            "no spatial split"
        );
        for threads in 1..=3 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let parallel =
                pool.install(|| split_build(&boxes, &shapes, 4, SPLIT_DEPTH_LIMIT, 2000, 8));
            assert_eq!(parallel.primitive_indices, serial.primitive_indices);
            let bytes = |b: &Bvh2| bytemuck::cast_slice::<Bvh2Node, u8>(&b.nodes).to_vec();
            assert_eq!(bytes(&parallel), bytes(&serial), "{threads} threads");
        }
    }

    /// 20 walls across a box among 2000 small triangles, where spatial splits pay: the build
    /// makes duplicates, never more than it is allowed, and none without a budget.
    #[test]
    fn duplicates_stay_within_the_budget() {
        let tris = long_among_small(7);
        let boxes = boxes_of(&tris);
        let shapes = |slot: u32| tris.get(slot as usize).copied();
        for budget in [0, 10, 100, 2000] {
            let refs = split_build(&boxes, &shapes, 4, SPLIT_DEPTH_LIMIT, budget, usize::MAX)
                .primitive_indices
                .len();
            assert!(
                refs <= tris.len() + budget,
                "budget {budget}: {refs} references"
            );
            assert_eq!(
                refs > tris.len(),
                budget > 0,
                "budget {budget}: {refs} references"
            );
        }
    }

    /// The f32 vertices `v` scaled by `2^e` (exact).
    fn scaled(v: [[f32; 3]; 3], e: i32) -> [Vec3; 3] {
        v.map(|p| Vec3::from(p) * f32::powi(2.0, e))
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
        /// The parts between several cuts are the clips between consecutive ones, bit for
        /// bit (the first from -inf, the last to +inf).
        #[test]
        fn parts_are_the_clips_between_cuts(
            v in proptest::array::uniform3(proptest::array::uniform3(-8.0f32..8.0)),
            axis in 0usize..3,
            mut cuts in proptest::collection::vec(-9.0f32..9.0, 0..8),
        ) {
            let tri = v.map(Vec3::from);
            cuts.sort_by(f32::total_cmp);
            let within = Aabb::new(
                Vec3A::from(tri[0].min(tri[1]).min(tri[2])),
                Vec3A::from(tri[0].max(tri[1]).max(tri[2])),
            );
            let mut got = vec![None; cuts.len() + 1];
            clip_triangle_parts(&tri, axis, &cuts, &within, |i, b| got[i] = Some(b));
            for (i, g) in got.iter().enumerate() {
                let lo = if i == 0 { f32::NEG_INFINITY } else { cuts[i - 1] };
                let hi = cuts.get(i).copied().unwrap_or(f32::INFINITY);
                let want = clip_triangle(&tri, axis, lo, hi, &within);
                let bits = |b: Option<Aabb>| b.map(|b| (b.min.to_array().map(f32::to_bits), b.max.to_array().map(f32::to_bits)));
                proptest::prop_assert_eq!(bits(*g), bits(want), "part {}", i);
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// Every point of the triangle inside the slab (dyadic barycentric samples, exact in
        /// f64) lies in the clipped box, which lies in the triangle's box; at scales 2^-100
        /// to 2^100.
        #[test]
        fn clipped_box_contains_the_part(
            v in proptest::array::uniform3(proptest::array::uniform3(-8.0f32..8.0)),
            e in -100i32..100,
            axis in 0usize..3,
            (a, b) in (-1.0f32..1.0, -1.0f32..1.0),
        ) {
            let tri = scaled(v, e);
            let within = Aabb::new(
                Vec3A::from(tri[0].min(tri[1]).min(tri[2])),
                Vec3A::from(tri[0].max(tri[1]).max(tri[2])),
            );
            let (lo, hi) = (a.min(b) * 8.0 * f32::powi(2.0, e), a.max(b) * 8.0 * f32::powi(2.0, e));
            let clipped = clip_triangle(&tri, axis, lo, hi, &within);
            if let Some(c) = clipped {
                proptest::prop_assert!(c.min.cmpge(within.min).all() && c.max.cmple(within.max).all());
                proptest::prop_assert!(c.min[axis] >= lo && c.max[axis] <= hi);
            }
            let [p0, p1, p2] = tri.map(|p| p.as_dvec3());
            let inside = |c: &Aabb, p: DVec3| (0..3).all(|k| c.min[k] as f64 <= p[k] && p[k] <= c.max[k] as f64);
            // The corners of the clipped polygon where an edge crosses a plane, in f64 (where
            // f32 rounding to nearest would lose half an ulp).
            for (p, q) in [(p0, p1), (p1, p2), (p2, p0)] {
                for plane in [lo as f64, hi as f64] {
                    if (p[axis] < plane && plane < q[axis]) || (q[axis] < plane && plane < p[axis]) {
                        let mut x = p + (q - p) * ((plane - p[axis]) / (q[axis] - p[axis]));
                        x[axis] = plane;
                        let c = clipped.expect("an edge crosses the slab, no box");
                        proptest::prop_assert!(inside(&c, x), "{x:?} outside {c:?}");
                    }
                }
            }
            for i in 0..=32 {
                for j in 0..=32 - i {
                    let (u, w) = (i as f64 / 32.0, j as f64 / 32.0);
                    let p = p0 + (p1 - p0) * u + (p2 - p0) * w;
                    if p[axis] < lo as f64 || p[axis] > hi as f64 {
                        continue;
                    }
                    let c = clipped.expect("a point in the slab, no box");
                    proptest::prop_assert!(inside(&c, p), "{p:?} outside {c:?}");
                }
            }
        }
    }
}
