//! Host-side BVH building with obvhs (feature `obvhs`, needs std).

use super::node::{BvhError, BvhNode};
use super::traverse::Bvh;
use core::mem::{align_of, offset_of, size_of};
use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::Bvh2;
use obvhs::BvhBuildParams;

// The zero-copy cast `&[Bvh2Node] -> &[BvhNode]` is sound only if the layouts agree field by
// field (both are Pod, so any bytes are valid values). Vec3A's lanes x, y, z sit at byte
// offsets 0, 4, 8 (glam's documented layout; pinned by the `cast_matches_fields` test).
const _: () = {
    assert!(size_of::<BvhNode>() == 48);
    assert!(align_of::<BvhNode>() == 16);
    assert!(size_of::<Bvh2Node>() == size_of::<BvhNode>());
    assert!(align_of::<Bvh2Node>() == align_of::<BvhNode>());
    assert!(size_of::<Vec3A>() == 16);
    assert!(offset_of!(Bvh2Node, aabb) + offset_of!(Aabb, min) == offset_of!(BvhNode, min));
    assert!(offset_of!(Bvh2Node, aabb) + offset_of!(Aabb, max) == offset_of!(BvhNode, max));
    assert!(offset_of!(Bvh2Node, prim_count) == offset_of!(BvhNode, prim_count));
    assert!(offset_of!(Bvh2Node, first_index) == offset_of!(BvhNode, first_index));
    assert!(offset_of!(Bvh2Node, meta1) == offset_of!(BvhNode, meta1));
    assert!(offset_of!(Bvh2Node, meta2) == offset_of!(BvhNode, meta2));
};

/// How much build time to spend for traversal speed: obvhs's `BvhBuildParams` presets
/// (PLOC, reinsertion, SAH leaf collapse up to 8 primitives per leaf), or whitted's own
/// spatial-split build in place of PLOC.
///
/// ```
/// use whitted::bvh::BuildQuality;
/// assert_eq!(BuildQuality::default(), BuildQuality::Medium);
/// assert_eq!(BuildQuality::Slow.params().max_prims_per_leaf, 8);
/// assert_eq!(BuildQuality::VerySlow.params().reinsertion_batch_ratio, 1.0);
/// assert!(BuildQuality::Spatial.spatial_splits() && !BuildQuality::VerySlow.spatial_splits());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// `BvhBuildParams::very_fast_build()`.
    VeryFast,
    /// `BvhBuildParams::fast_build()`.
    Fast,
    /// `BvhBuildParams::medium_build()` (about Embree's build time, faster traversal).
    #[default]
    Medium,
    /// `BvhBuildParams::slow_build()` (its `pre_split` does not apply: primitives are boxes).
    Slow,
    /// `BvhBuildParams::very_slow_build()`: reinsertion over the whole tree (every node a
    /// candidate, against 5 % for `Medium`; its `pre_split` does not apply either). About 6 to
    /// 7 times `Medium`'s build time; on the bench's meshes its walks run 3 to 10 % fewer
    /// instructions on 7 of 9 mesh × ray rows, up to 7 % more on the other two
    /// (docs/performance.md, phase 17). The bench's default.
    VerySlow,
    /// A spatial-split build (Stich et al., HPG 2009: a node may cut a triangle in two and
    /// give each child the box of its part; spheres are never cut), then `VerySlow`'s
    /// reinsertion and leaf collapse. A triangle may appear in more than one leaf (at most
    /// twice as many references as primitives). The tightest boxes where long or slanted
    /// triangles overlap. The split build runs subtrees of 4096 references or more side by
    /// side on rayon's current pool (the global one unless called inside
    /// `rayon::ThreadPool::install`), and gives the same tree, bit for bit, on any number of
    /// threads. Builds take 2 to 3 times `VerySlow`'s on one thread, 1.1 to 1.6 times on
    /// two (docs/performance.md, phases 19 and 22). The peer of Embree's high-quality build.
    Spatial,
}

impl BuildQuality {
    /// The obvhs preset (for `Spatial`, `very_slow_build`'s, of which the reinsertion and
    /// leaf collapse parameters apply).
    ///
    /// ```
    /// use whitted::bvh::BuildQuality;
    /// assert_eq!(BuildQuality::VeryFast.params().reinsertion_batch_ratio, 0.01);
    /// ```
    pub const fn params(self) -> BvhBuildParams {
        match self {
            Self::VeryFast => BvhBuildParams::very_fast_build(),
            Self::Fast => BvhBuildParams::fast_build(),
            Self::Medium => BvhBuildParams::medium_build(),
            Self::Slow => BvhBuildParams::slow_build(),
            Self::VerySlow | Self::Spatial => BvhBuildParams::very_slow_build(),
        }
    }

    /// Whether the build makes spatial splits (`Spatial`) rather than running obvhs's PLOC.
    ///
    /// ```
    /// use whitted::bvh::BuildQuality;
    /// assert!(!BuildQuality::Medium.spatial_splits());
    /// ```
    pub const fn spatial_splits(self) -> bool {
        matches!(self, Self::Spatial)
    }
}

/// An obvhs `Bvh2` owned by the host; [`OwnedBvh::as_bvh`] borrows it for the kernel.
///
/// ```
/// use whitted::{bvh::{build_bvh, BuildQuality}, Vec3};
/// let owned = build_bvh(&[[Vec3::ZERO, Vec3::X, Vec3::Y]], &[], BuildQuality::Fast);
/// assert_eq!(owned.bvh2.nodes.len(), 1); // one primitive: the root is a leaf
/// assert!(owned.as_bvh().nodes[0].is_leaf());
/// ```
#[derive(Clone)]
pub struct OwnedBvh {
    /// The obvhs BVH (nodes and primitive_indices are what the kernel reads).
    pub bvh2: Bvh2,
}

impl OwnedBvh {
    /// Wraps a `Bvh2` built any other way (still check it with [`Bvh::validate`]).
    ///
    /// ```
    /// use whitted::bvh::OwnedBvh;
    /// let owned = OwnedBvh::from_bvh2(obvhs::bvh2::Bvh2::default());
    /// assert_eq!(owned.as_bvh().validate(0), Ok(()));
    /// ```
    pub fn from_bvh2(bvh2: Bvh2) -> Self {
        Self { bvh2 }
    }

    /// obvhs's nodes viewed as [`BvhNode`]s, without copying.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, BuildQuality}, Vec3};
    /// let owned = build_bvh(&[], &[(Vec3::ZERO, 1.0)], BuildQuality::Fast);
    /// assert_eq!(owned.nodes().as_ptr() as usize, owned.bvh2.nodes.as_ptr() as usize);
    /// ```
    pub fn nodes(&self) -> &[BvhNode] {
        bytemuck::cast_slice(&self.bvh2.nodes)
    }

    /// The borrowed kernel view (zero-copy).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, BuildQuality}, Vec3};
    /// let owned = build_bvh(&[], &[(Vec3::ZERO, 1.0), (Vec3::X, 1.0)], BuildQuality::Fast);
    /// let bvh = owned.as_bvh();
    /// assert_eq!(bvh.primitive_indices.len(), 2);
    /// assert_eq!(bvh.validate(2), Ok(()));
    /// ```
    pub fn as_bvh(&self) -> Bvh<'_> {
        Bvh::new(self.nodes(), &self.bvh2.primitive_indices)
    }
}

/// The smallest f32 above `x` (Rust 1.85 lacks `f32::next_up`); NaN and +inf unchanged.
pub(super) fn next_up(x: f32) -> f32 {
    if x.is_nan() || x == f32::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f32::from_bits(1);
    }
    let bits = x.to_bits();
    f32::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
}

/// The largest f32 below `x`.
pub(super) fn next_down(x: f32) -> f32 {
    -next_up(-x)
}

/// A box that surely contains the sphere: `center ± radius`, each bound rounded outward by
/// one ulp (the sum itself is rounded to nearest). `None` for a non-finite box or
/// `radius <= 0` (ray_sphere never hits those).
fn sphere_aabb(center: Vec3, radius: f32) -> Option<Aabb> {
    if radius.is_nan() || radius <= 0.0 {
        return None;
    }
    let r = Vec3::splat(radius);
    let lo = center - r;
    let hi = center + r;
    let lo = Vec3::new(next_down(lo.x), next_down(lo.y), next_down(lo.z));
    let hi = Vec3::new(next_up(hi.x), next_up(hi.y), next_up(hi.z));
    (lo.is_finite() && hi.is_finite()).then(|| Aabb::new(lo.into(), hi.into()))
}

/// The exact bounding box of a triangle (min/max round nothing). `None` if non-finite.
fn triangle_aabb([a, b, c]: [Vec3; 3]) -> Option<Aabb> {
    let box_ = Aabb::new(a.min(b).min(c).into(), a.max(b).max(c).into());
    (a.is_finite() && b.is_finite() && c.is_finite()).then_some(box_)
}

/// Builds a BVH over triangles and spheres with obvhs's PLOC builder, or with spatial splits
/// for [`BuildQuality::Spatial`] (where a triangle's id may appear in several leaves).
///
/// Primitive ids (the values in `primitive_indices`): triangle `i` is `i`, sphere `j` is
/// `triangles.len() + j`. Primitives the intersectors can never hit are left out of the tree
/// (their id appears nowhere): non-finite vertices, centres or radii, `radius <= 0`, and ids
/// beyond `u32::MAX`. Sphere boxes are rounded outward by one ulp. If obvhs's tree is deeper
/// than [`MAX_TRAVERSAL_DEPTH`](crate::bvh::MAX_TRAVERSAL_DEPTH) (PLOC chains coincident
/// boxes, e.g. duplicated triangles), it is replaced by a balanced object-median build.
///
/// obvhs facts: zero primitives give an empty `nodes` (an empty scene); one primitive gives a
/// single root leaf; otherwise `nodes[0]` is the root and children come in pairs at odd
/// indices, in no guaranteed order relative to their parents.
///
/// ```
/// use whitted::{bvh::{build_bvh, BuildQuality}, Vec3};
/// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y]; 3];
/// let spheres = [(Vec3::ZERO, 1.0), (Vec3::ONE, f32::NAN)];
/// let owned = build_bvh(&tris, &spheres, BuildQuality::Medium);
/// let mut ids = owned.bvh2.primitive_indices.clone();
/// ids.sort();
/// assert_eq!(ids, [0, 1, 2, 3]); // sphere 4 (NaN radius) left out
/// assert_eq!(owned.as_bvh().validate(5), Ok(()));
/// assert!(build_bvh(&[], &[], BuildQuality::Fast).bvh2.nodes.is_empty());
/// ```
pub fn build_bvh(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    quality: BuildQuality,
) -> OwnedBvh {
    build_bvh_with_params(
        triangles,
        spheres,
        quality.params(),
        quality.spatial_splits(),
    )
}

/// [`build_bvh`] with explicit obvhs build parameters (the 4-wide conversion picks its own
/// `max_prims_per_leaf`), by spatial splits instead of PLOC if `spatial_splits`.
pub(super) fn build_bvh_with_params(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    params: BvhBuildParams,
    spatial_splits: bool,
) -> OwnedBvh {
    let prims = triangles
        .iter()
        .map(|&t| triangle_aabb(t))
        .chain(spheres.iter().map(|&(c, r)| sphere_aabb(c, r)));
    let mut boxes = Vec::new();
    let mut ids = Vec::new();
    for (id, aabb) in prims.enumerate() {
        if let (Some(aabb), Ok(id)) = (aabb, u32::try_from(id)) {
            boxes.push(aabb);
            ids.push(id);
        }
    }
    let mut bvh2 = if spatial_splits {
        let shapes = |slot: u32| {
            let id = *ids.get(slot as usize)?;
            triangles.get(id as usize).copied()
        };
        super::spatial_build::spatial_split_bvh2(&boxes, &shapes, &params)
    } else {
        obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Default::default())
    };
    // PLOC degenerates into a chain on coincident boxes (equal merge costs pair only the last
    // two nodes per pass: 100 identical spheres give depth 92). Such a tree does not fit the
    // traversal stack, so rebuild it balanced.
    let kept = boxes.len();
    if Bvh::new(bytemuck::cast_slice(&bvh2.nodes), &bvh2.primitive_indices).validate(kept)
        == Err(BvhError::TooDeep)
    {
        bvh2 = median_split_bvh2(&boxes);
    }
    // obvhs numbered the kept boxes 0..boxes.len(); map back to the caller's ids.
    for slot in &mut bvh2.primitive_indices {
        *slot = ids.get(*slot as usize).copied().unwrap_or(u32::MAX);
    }
    OwnedBvh { bvh2 }
}

/// Leaf size of the balanced fallback build.
const MEDIAN_LEAF_SIZE: usize = 4;

/// A balanced BVH by object-median splits on the widest centroid axis (depth at most
/// `ceil(log2(n / MEDIAN_LEAF_SIZE)) + 1`, whatever the boxes). Leaves name `0..boxes.len()`.
fn median_split_bvh2(boxes: &[Aabb]) -> Bvh2 {
    let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
    let mut nodes = vec![Bvh2Node::default()];
    if boxes.is_empty() {
        nodes.clear();
    } else {
        median_split(boxes, &mut order, 0, 0, &mut nodes);
    }
    Bvh2 {
        nodes,
        primitive_indices: order,
        children_are_ordered_after_parents: true,
        ..Bvh2::default()
    }
}

/// Fills `nodes[node]` with the subtree over `order` (whose first slot is `first`).
fn median_split(
    boxes: &[Aabb],
    order: &mut [u32],
    first: usize,
    node: usize,
    nodes: &mut Vec<Bvh2Node>,
) {
    let box_of = |i: &u32| boxes.get(*i as usize).copied().unwrap_or(Aabb::INVALID);
    let mut bounds = Aabb::INVALID;
    let mut centroids = Aabb::INVALID;
    for i in order.iter() {
        bounds = bounds.union(&box_of(i));
        centroids.extend(box_of(i).center());
    }
    let count = order.len();
    if count <= MEDIAN_LEAF_SIZE {
        if let Some(n) = nodes.get_mut(node) {
            *n = Bvh2Node::new(bounds, count as u32, first as u32);
        }
        return;
    }
    let axis = centroids.largest_axis();
    let mid = count / 2;
    order.select_nth_unstable_by(mid, |a, b| {
        box_of(a).center()[axis].total_cmp(&box_of(b).center()[axis])
    });
    let child = nodes.len();
    nodes.extend([Bvh2Node::default(); 2]);
    if let Some(n) = nodes.get_mut(node) {
        *n = Bvh2Node::new(bounds, 0, child as u32);
    }
    let (left, right) = order.split_at_mut(mid);
    median_split(boxes, left, first, child, nodes);
    median_split(boxes, right, first + mid, child + 1, nodes);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cast_matches_fields() {
        let mut n = Bvh2Node::new(
            Aabb::new(Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(4.0, 5.0, 6.0)),
            7,
            8,
        );
        (n.meta1, n.meta2) = (9, 10);
        let nodes = [n];
        let ours: &[BvhNode] = bytemuck::cast_slice(&nodes);
        let o = ours[0];
        assert_eq!(o.aabb_min(), Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(o.aabb_max(), Vec3::new(4.0, 5.0, 6.0));
        assert_eq!(
            (o.prim_count, o.first_index, o.meta1, o.meta2),
            (7, 8, 9, 10)
        );
    }

    #[test]
    fn next_up_down() {
        assert_eq!(next_up(1.0).to_bits(), 0x3f80_0001);
        assert_eq!(next_down(1.0).to_bits(), 0x3f7f_ffff);
        assert_eq!(next_up(-1.0).to_bits(), 0xbf7f_ffff);
        assert_eq!(next_up(0.0), f32::from_bits(1));
        assert_eq!(next_down(0.0), -f32::from_bits(1));
        assert_eq!(next_up(f32::MAX), f32::INFINITY);
    }

    #[test]
    fn sphere_box_contains_sphere() {
        // 1e6 + 0.28 rounds down to 1e6 + 0.25 in f32; the box must still contain the sphere.
        let r = 0.28f32;
        assert_eq!(1e6f32 + r, 1_000_000.25);
        let b = sphere_aabb(Vec3::new(1e6, 0.0, -3.0), r).unwrap();
        assert!(b.max.x as f64 >= 1e6 + r as f64 && b.min.x as f64 <= 1e6 - r as f64);
        assert!(sphere_aabb(Vec3::ZERO, 0.0).is_none());
        assert!(sphere_aabb(Vec3::ZERO, f32::INFINITY).is_none());
        assert!(sphere_aabb(Vec3::ZERO, -1.0).is_none());
    }
}
