//! Host-side conversion of a binary BVH into whitted's own wide BVHs, 8 or 4 children a node
//! (feature `obvhs`, std).
//!
//! The conversion is the standard collapse (Embree's and tinybvh's BVH4 conversion): a 4-wide
//! node starts from a binary inner node's two children and repeatedly opens the inner child
//! with the largest surface area, replacing it by its two children, until it has four children
//! or only leaves; sibling leaves that fit one block are then merged where the SAH cost does
//! not grow ([`OwnedBvh4::from_bvh`]). Boxes are copied bit for bit (or united); the slot
//! layout changes: every leaf covers whole 4-lane blocks (see [`OwnedBvh4`]).

use super::build::{build_bvh_with_params, BuildQuality};
use super::node::{BvhError, BvhNode};
use super::traverse::Bvh;
use super::wide_node::{WideNode, BVH4_WIDTH, EMPTY_SLOT};
use super::wide_traverse::{Bvh4, Bvh8, WideBvh};
use crate::geometry::Triangle4;
use glam::Vec3;
use obvhs::BvhBuildParams;

/// The `max_prims_per_leaf` that [`build_bvh4`] gives obvhs's binary build: one 4-lane
/// block (obvhs's presets allow 8). Why, and what it costs, is measured on [`build_bvh4`].
///
/// ```
/// assert_eq!(whitted::bvh::BVH4_LEAF_PRIMS, 4);
/// ```
pub const BVH4_LEAF_PRIMS: u32 = 4;

/// A `W`-wide BVH owned by the host ([`OwnedBvh4`], [`OwnedBvh8`]); [`OwnedWideBvh::as_wide`]
/// lends it to the kernel.
///
/// Layout (the contract of [`WideNode`]):
/// - `nodes[0]` is the root; an empty `nodes` is an empty scene. Nodes are in depth-first
///   order: a node's inner children are contiguous and come after it.
/// - every leaf child's slot range `child .. child + count` starts at a multiple of 4 and
///   has a multiple of 4 slots, so block `k` of [`OwnedBvh4::triangle_blocks`] is exactly
///   the slots `4k .. 4k + 4`; padding slots are [`EMPTY_SLOT`].
/// - every slot is used by exactly one leaf (no slot is shared or left over).
///
/// ```
/// use whitted::{bvh::{build_bvh4, BuildQuality, EMPTY_SLOT}, Vec3};
/// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y], [Vec3::Z, Vec3::ONE, Vec3::Y]];
/// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
/// assert_eq!(owned.nodes.len(), 1); // a root with one leaf child holding both triangles
/// assert_eq!(owned.nodes[0].count[0], 4);
/// let mut slots = owned.primitive_indices.clone();
/// slots.sort();
/// assert_eq!(slots, [0, 1, EMPTY_SLOT, EMPTY_SLOT]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedWideBvh<const W: usize> {
    /// The nodes; `nodes[0]` is the root.
    pub nodes: Vec<WideNode<W>>,
    /// Leaf slots to original primitive ids ([`EMPTY_SLOT`] for padding); a multiple of 4 long.
    pub primitive_indices: Vec<u32>,
}

impl<const W: usize> Default for OwnedWideBvh<W> {
    /// An empty BVH (an empty scene).
    ///
    /// ```
    /// assert!(whitted::bvh::OwnedBvh4::default().nodes.is_empty());
    /// ```
    fn default() -> Self {
        Self {
            nodes: Vec::new(),
            primitive_indices: Vec::new(),
        }
    }
}

/// A host-owned 4-wide BVH ([`OwnedWideBvh`] of [`Bvh4Node`](crate::bvh::Bvh4Node)s).
///
/// ```
/// assert!(whitted::bvh::OwnedBvh4::default().as_bvh4().nodes.is_empty());
/// ```
pub type OwnedBvh4 = OwnedWideBvh<4>;

/// A host-owned 8-wide BVH ([`OwnedWideBvh`] of [`Bvh8Node`](crate::bvh::Bvh8Node)s): the same
/// collapse, opening inner children until a node has eight.
///
/// ```
/// use whitted::{bvh::{build_bvh, BuildQuality, OwnedBvh4, OwnedBvh8}, Vec3};
/// let spheres: Vec<_> = (0..200).map(|i| (Vec3::new(3.0 * i as f32, 0.0, 0.0), 1.0)).collect();
/// let binary = build_bvh(&[], &spheres, BuildQuality::Medium);
/// let (b4, b8) = (OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap(), OwnedBvh8::from_bvh(&binary.as_bvh()).unwrap());
/// assert!(b8.nodes.len() < b4.nodes.len());
/// assert_eq!(b8.as_bvh8().validate(200), Ok(()));
/// ```
pub type OwnedBvh8 = OwnedWideBvh<8>;

/// An axis-aligned box as `(min, max)` corners, copied exactly from binary nodes.
type Box3 = ([f32; 3], [f32; 3]);

/// One child of a 4-wide node while it is being collapsed.
enum Part {
    /// A binary inner node, not opened (yet): it becomes a 4-wide inner child.
    Inner(u32),
    /// One or more binary leaves (by node index) merged into one 4-wide leaf child.
    Leaf {
        /// The union of the leaves' boxes.
        bounds: Box3,
        /// The binary leaf nodes, in order.
        sources: Vec<u32>,
        /// Their total primitive count.
        prims: usize,
    },
}

/// The box of a binary node.
fn node_box(node: &BvhNode) -> Box3 {
    (node.aabb_min().to_array(), node.aabb_max().to_array())
}

/// Half the surface area of a box, `xy + yz + zx` (the SAH's hit-probability weight).
fn half_area((lo, hi): Box3) -> f32 {
    let d = Vec3::from(hi) - Vec3::from(lo);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The union of two boxes (min/max round nothing).
fn union((lo_a, hi_a): Box3, (lo_b, hi_b): Box3) -> Box3 {
    (
        Vec3::from(lo_a).min(Vec3::from(lo_b)).to_array(),
        Vec3::from(hi_a).max(Vec3::from(hi_b)).to_array(),
    )
}

/// The next multiple of 4 at or above `n`, `None` on overflow.
fn round_up_4(n: usize) -> Option<usize> {
    n.checked_add(BVH4_WIDTH - 1)
        .map(|m| m / BVH4_WIDTH * BVH4_WIDTH)
}

/// Converts a `usize` index or count into the node's `u32` field.
fn to_u32(n: usize, error: BvhError) -> Result<u32, BvhError> {
    u32::try_from(n).map_err(|_| error)
}

/// The collapse of one binary BVH, borrowed.
struct Collapse<'a, 'b> {
    bvh: &'b Bvh<'a>,
    /// Merge sibling leaves whose primitives fit one block together.
    merge_leaves: bool,
}

impl Collapse<'_, '_> {
    fn node(&self, index: u32) -> Result<&BvhNode, BvhError> {
        self.bvh
            .nodes
            .get(index as usize)
            .ok_or(BvhError::ChildOutOfRange)
    }

    /// The binary node `index` as an unopened part.
    fn part(&self, index: u32) -> Result<Part, BvhError> {
        let node = self.node(index)?;
        Ok(if node.is_leaf() {
            Part::Leaf {
                bounds: node_box(node),
                sources: vec![index],
                prims: node.prim_count as usize,
            }
        } else {
            Part::Inner(index)
        })
    }

    /// The two children of the binary inner node `index`.
    fn children(&self, index: u32) -> Result<[Part; 2], BvhError> {
        let a = self.node(index)?.first_index;
        let b = a.checked_add(1).ok_or(BvhError::ChildOutOfRange)?;
        Ok([self.part(a)?, self.part(b)?])
    }

    /// The children of the `W`-wide node made from the binary inner node `index`: open the
    /// inner part with the largest surface area (ties: the first) until there are `W` parts
    /// or only leaves; then, if enabled, merge two sibling leaves ([`merge_one_pair`]) and
    /// open again, until no merge applies.
    fn collapse<const W: usize>(&self, index: u32) -> Result<Vec<Part>, BvhError> {
        let mut parts: Vec<Part> = self.children(index)?.into();
        loop {
            while parts.len() < W {
                let mut widest: Option<(usize, f32)> = None;
                for (i, part) in parts.iter().enumerate() {
                    if let Part::Inner(n) = *part {
                        let area = half_area(node_box(self.node(n)?));
                        // A NaN area (a box with infinite extent) is opened only if first.
                        if widest.is_none_or(|(_, best)| area > best) {
                            widest = Some((i, area));
                        }
                    }
                }
                let Some((i, _)) = widest else { break };
                let Some(&Part::Inner(n)) = parts.get(i) else {
                    break;
                };
                let [a, b] = self.children(n)?;
                parts.splice(i..=i, [a, b]);
            }
            if !(self.merge_leaves && merge_one_pair(&mut parts)) {
                return Ok(parts);
            }
        }
    }
}

/// Merges the pair of leaf parts whose primitives fit one block, whose union's surface area
/// is at most the sum of theirs (so the SAH cost of their block tests does not grow), and
/// whose union is the smallest (ties: the first pair), into the first of the two. False if no
/// pair qualifies.
fn merge_one_pair(parts: &mut Vec<Part>) -> bool {
    let mut best: Option<(usize, usize, f32)> = None;
    for (i, a) in parts.iter().enumerate() {
        for (j, b) in parts.iter().enumerate().skip(i + 1) {
            if let (
                Part::Leaf {
                    bounds: box_a,
                    prims: n_a,
                    ..
                },
                Part::Leaf {
                    bounds: box_b,
                    prims: n_b,
                    ..
                },
            ) = (a, b)
            {
                let area = half_area(union(*box_a, *box_b));
                // SAH: one block tested when the union is hit vs one per box hit.
                let pays = area <= half_area(*box_a) + half_area(*box_b);
                if n_a + n_b <= BVH4_WIDTH
                    && pays
                    && best.is_none_or(|(_, _, smallest)| area < smallest)
                {
                    best = Some((i, j, area));
                }
            }
        }
    }
    let Some((i, j, _)) = best else {
        return false;
    };
    let Part::Leaf {
        bounds: box_b,
        sources: src_b,
        prims: n_b,
    } = parts.remove(j)
    else {
        return false;
    };
    if let Some(Part::Leaf {
        bounds,
        sources,
        prims,
    }) = parts.get_mut(i)
    {
        *bounds = union(*bounds, box_b);
        sources.extend(src_b);
        *prims += n_b;
    }
    true
}

impl<const W: usize> OwnedWideBvh<W> {
    /// Converts a binary BVH (obvhs's `Bvh2` layout, e.g. [`OwnedBvh::as_bvh`]) by the standard
    /// collapse (Embree's and tinybvh's BVH4 conversion): each 4-wide node starts from a binary
    /// inner node's two children and repeatedly opens the inner child with the largest surface
    /// area (ties: the first), replacing it by its two children, until it has four children or
    /// only leaves. Then it merges sibling leaves: two leaf children of a 4-wide node whose
    /// primitives fit one block become one leaf (box = the union) if the union's surface area
    /// is at most the sum of theirs (so the SAH cost of their block tests does not grow); the
    /// freed child slot is filled by opening the next inner child. Measured on a 100k-triangle
    /// mesh like the bench's (other sphere positions; binary leaves of at most 4): lane fill 0.775 -> 0.794 and 15 691 ->
    /// 15 593 nodes, SAH cost 23.61 -> 23.56; on the kitchen 0.728 -> 0.765, 19.49 -> 19.16.
    /// (Merging every pair that fits fills more lanes, 0.827 and 0.817, but raises the SAH cost
    /// on the first mesh, so it is not done.)
    ///
    /// The binary BVH is checked first with `bvh.validate(EMPTY_SLOT as usize)`: any primitive
    /// id is accepted except [`EMPTY_SLOT`] itself (`u32::MAX`, reserved for padding), so the
    /// caller need not pass a primitive count (check ids later with the 4-wide validation).
    /// Its error is returned as is; `Err(BvhError::LeafOutOfRange)` also if the padded slots
    /// would not fit `u32` indices.
    ///
    /// Guarantees: the binary leaves' primitive ids appear exactly once each in the slots (in
    /// the binary leaves' order within a leaf); every box is one of the binary BVH's boxes or a
    /// union of sibling leaf boxes, copied exactly, so leaf boxes still bound their primitives
    /// and child boxes nest in their parent's; no node is deeper than the binary node it came
    /// from (depth never grows). A binary root that is a leaf gives a root with one leaf
    /// child; an empty binary BVH gives empty `nodes` and `primitive_indices`.
    ///
    /// [`OwnedBvh::as_bvh`]: crate::bvh::OwnedBvh::as_bvh
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, BuildQuality, OwnedBvh4}, Vec3};
    /// let spheres: Vec<_> = (0..20).map(|i| (Vec3::new(3.0 * i as f32, 0.0, 0.0), 1.0)).collect();
    /// let binary = build_bvh(&[], &spheres, BuildQuality::Medium);
    /// let wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    /// assert!(wide.nodes.len() < binary.bvh2.nodes.len());
    /// assert_eq!(wide.primitive_indices.len() % 4, 0);
    /// let mut ids: Vec<u32> = wide.primitive_indices.iter().copied()
    ///     .filter(|&id| id != whitted::bvh::EMPTY_SLOT).collect();
    /// ids.sort();
    /// assert_eq!(ids, (0..20).collect::<Vec<u32>>());
    /// ```
    pub fn from_bvh(bvh: &Bvh<'_>) -> Result<Self, BvhError> {
        Self::convert(bvh, true)
    }

    /// [`OwnedBvh4::from_bvh`], with or without merging sibling leaves.
    fn convert(bvh: &Bvh<'_>, merge_leaves: bool) -> Result<Self, BvhError> {
        bvh.validate(EMPTY_SLOT as usize)?;
        let mut out = Self::default();
        let Some(root) = bvh.nodes.first() else {
            return Ok(out);
        };
        let collapse = Collapse { bvh, merge_leaves };
        out.nodes.push(WideNode::EMPTY);
        if root.is_leaf() {
            let part = collapse.part(0)?;
            out.fill(&collapse, 0, vec![part], &mut Vec::new())?;
            return Ok(out);
        }
        // (4-wide node index, binary inner node it is made from), processed depth-first.
        let mut pending = vec![(0usize, 0u32)];
        let mut inner = Vec::new();
        while let Some((out_index, binary)) = pending.pop() {
            let parts = collapse.collapse::<W>(binary)?;
            out.fill(&collapse, out_index, parts, &mut inner)?;
            // Reversed, so the first inner child is converted (and its leaves laid out) first.
            pending.extend(inner.drain(..).rev());
        }
        Ok(out)
    }

    /// Writes `nodes[out_index]` from its parts: leaves get their padded slot ranges now,
    /// inner parts get contiguous new nodes, returned in `inner` to be filled later.
    fn fill(
        &mut self,
        collapse: &Collapse<'_, '_>,
        out_index: usize,
        parts: Vec<Part>,
        inner: &mut Vec<(usize, u32)>,
    ) -> Result<(), BvhError> {
        let mut node = WideNode::<W>::EMPTY;
        for (i, part) in parts.into_iter().enumerate() {
            match part {
                Part::Inner(binary) => {
                    let index = self.nodes.len();
                    let child = to_u32(index, BvhError::ChildOutOfRange)?;
                    // EMPTY_CHILD (u32::MAX) must never name a node.
                    if child == u32::MAX {
                        return Err(BvhError::ChildOutOfRange);
                    }
                    self.nodes.push(WideNode::EMPTY);
                    let (lo, hi) = node_box(collapse.node(binary)?);
                    node.set_child(i, lo, hi, child, 0);
                    inner.push((index, binary));
                }
                Part::Leaf {
                    bounds: (lo, hi),
                    sources,
                    prims,
                } => {
                    let first = self.primitive_indices.len();
                    for leaf in sources {
                        let slots = collapse.bvh.leaf_prims(collapse.node(leaf)?)?;
                        self.primitive_indices.extend_from_slice(slots);
                    }
                    let end = round_up_4(first + prims).ok_or(BvhError::LeafOutOfRange)?;
                    self.primitive_indices.resize(end, EMPTY_SLOT);
                    let start = to_u32(first, BvhError::LeafOutOfRange)?;
                    let count = to_u32(end - first, BvhError::LeafOutOfRange)?;
                    to_u32(end, BvhError::LeafOutOfRange)?;
                    node.set_child(i, lo, hi, start, count);
                }
            }
        }
        let slot = self
            .nodes
            .get_mut(out_index)
            .ok_or(BvhError::ChildOutOfRange)?;
        *slot = node;
        Ok(())
    }

    /// The borrowed kernel view (zero-copy).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
    /// let owned = build_bvh4(&[], &[(Vec3::ZERO, 1.0), (Vec3::X, 1.0)], BuildQuality::Fast);
    /// let bvh = owned.as_wide();
    /// assert_eq!(bvh.nodes.as_ptr(), owned.nodes.as_ptr());
    /// assert_eq!(bvh.primitive_indices.len(), 4); // both spheres in one padded block
    /// ```
    pub fn as_wide(&self) -> WideBvh<'_, W> {
        WideBvh::new(&self.nodes, &self.primitive_indices)
    }

    /// The 4-lane triangle blocks in slot order: block `k` holds slots `4k .. 4k + 4`. A lane
    /// holds triangle `id` if its slot's id is `< triangles.len()` (the ids [`build_bvh`] gives
    /// triangles); a padding slot ([`EMPTY_SLOT`]) or any larger id (a sphere) leaves the lane
    /// unused (`ids[lane] == u32::MAX`).
    ///
    /// [`build_bvh`]: crate::bvh::build_bvh
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
    /// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
    /// let spheres = [(Vec3::new(0.0, 0.0, 0.5), 0.5)];
    /// let owned = build_bvh4(&tris, &spheres, BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// assert_eq!(blocks.len(), owned.primitive_indices.len() / 4);
    /// let lanes: Vec<_> = blocks.iter().flat_map(|b| (0..4).filter_map(|l| b.lane(l))).collect();
    /// assert_eq!(lanes, [(0, tris[0])]); // the sphere (id 1) is not a triangle lane
    /// ```
    pub fn triangle_blocks(&self, triangles: &[[Vec3; 3]]) -> Vec<Triangle4> {
        self.primitive_indices
            .chunks(BVH4_WIDTH)
            .map(|slots| {
                let mut block = Triangle4::EMPTY;
                for (lane, &id) in slots.iter().enumerate() {
                    if let Some(&tri) = triangles.get(id as usize) {
                        block.set_lane(lane, id, tri);
                    }
                }
                block
            })
            .collect()
    }

    /// The fraction of slots that hold a primitive (not [`EMPTY_SLOT`]): the lane fill rate of
    /// the 4-lane primitive blocks. 1.0 when there are no slots (no lane is wasted).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
    /// let spheres = [(Vec3::ZERO, 1.0), (Vec3::X, 1.0), (Vec3::Y, 1.0)];
    /// assert_eq!(build_bvh4(&[], &spheres, BuildQuality::Fast).lane_fill(), 0.75);
    /// assert_eq!(build_bvh4(&[], &[], BuildQuality::Fast).lane_fill(), 1.0);
    /// ```
    pub fn lane_fill(&self) -> f32 {
        let slots = self.primitive_indices.len();
        if slots == 0 {
            return 1.0;
        }
        let used = self
            .primitive_indices
            .iter()
            .filter(|&&id| id != EMPTY_SLOT)
            .count();
        (used as f64 / slots as f64) as f32
    }

    /// The bytes the kernel reads for this BVH and its triangle blocks: the nodes, the slots
    /// and one [`Triangle4`] per block (`32 W * nodes + 4 * slots + 208 * slots / 4`). Divide by
    /// the triangle count for bytes per triangle.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
    /// let owned = build_bvh4(&[[Vec3::ZERO, Vec3::X, Vec3::Y]], &[], BuildQuality::Fast);
    /// assert_eq!(owned.memory_bytes(), 128 + 4 * 4 + 208);
    /// ```
    pub fn memory_bytes(&self) -> usize {
        let slots = self.primitive_indices.len();
        core::mem::size_of::<WideNode<W>>() * self.nodes.len()
            + core::mem::size_of::<u32>() * slots
            + core::mem::size_of::<Triangle4>() * slots.div_ceil(BVH4_WIDTH)
    }
}

impl OwnedBvh4 {
    /// [`OwnedWideBvh::as_wide`] as a [`Bvh4`].
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
    /// let owned = build_bvh4(&[], &[(Vec3::ZERO, 1.0)], BuildQuality::Fast);
    /// assert_eq!(owned.as_bvh4().validate(1), Ok(()));
    /// ```
    pub fn as_bvh4(&self) -> Bvh4<'_> {
        self.as_wide()
    }
}

impl OwnedBvh8 {
    /// [`OwnedWideBvh::as_wide`] as a [`Bvh8`].
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality}, Vec3};
    /// let owned = build_bvh8(&[], &[(Vec3::ZERO, 1.0)], BuildQuality::Fast);
    /// assert_eq!(owned.as_bvh8().validate(1), Ok(()));
    /// ```
    pub fn as_bvh8(&self) -> Bvh8<'_> {
        self.as_wide()
    }
}

/// A wide BVH builder over triangle corners and spheres, as [`build_bvh4`] and [`build_bvh8`]
/// are.
///
/// ```
/// use whitted::bvh::{build_bvh8, BuildQuality, WideBuilder};
/// let build: WideBuilder<8> = build_bvh8;
/// assert!(build(&[], &[], BuildQuality::Fast).nodes.is_empty());
/// ```
pub type WideBuilder<const W: usize> =
    fn(&[[Vec3; 3]], &[(Vec3, f32)], BuildQuality) -> OwnedWideBvh<W>;

/// Builds a 4-wide BVH over triangles and spheres: obvhs's binary build of `quality`
/// ([`build_bvh`](crate::bvh::build_bvh): same primitive ids, same primitives left out) with
/// at most [`BVH4_LEAF_PRIMS`] (4) primitives per binary leaf instead of the preset's 8, then
/// [`OwnedBvh4::from_bvh`]. [`build_bvh4_with_params`] takes any other parameters.
///
/// Why 4: a binary leaf of 5 to 8 primitives always costs two block tests; with at most 4
/// the tree keeps the split between them and the collapse still merges small sibling leaves.
/// Measured with `Medium` (`cargo test --release --test bvh4_build -- --ignored
/// --nocapture`; SAH4 = expected 4-wide box tests plus block tests, a block test counted as
/// 1 or 2 box tests):
///
/// | mesh | leaf size | 4-wide nodes | lane fill | bytes/tri | SAH4 (1, 2) | binary build | conversion |
/// |---|---|---|---|---|---|---|---|
/// | procedural, 100k tris | 4 | 15 704 | 0.795 | 75.4 | 23.11, 27.38 | 68 ms | 9.5 ms |
/// | procedural, 100k tris | 8 | 11 541 | 0.803 | 69.5 | 23.73, 29.54 | 70 ms | 12.9 ms |
/// | kitchen, 57k tris | 4 | 8 855 | 0.765 | 77.4 | 19.16, 24.38 | 58 ms | 6 ms |
/// | kitchen, 57k tris | 8 | 6 353 | 0.779 | 70.8 | 19.39, 25.12 | 54 ms | 6 ms |
///
/// 4 gives the lower SAH cost (1 to 8% fewer expected tests, more the dearer a block test is
/// against a box test) for about 8% more memory and a slower binary build; the measured
/// closest-triangle times of the two were within the noise of a loaded 2-core machine
/// (+-4%, either way round).
///
/// ```
/// use whitted::{bvh::{build_bvh4, BuildQuality}, Vec3};
/// let tris: Vec<[Vec3; 3]> = (0..100)
///     .map(|i| { let p = Vec3::new(i as f32, 0.0, 0.0); [p, p + Vec3::X, p + Vec3::Y] })
///     .collect();
/// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
/// assert!(owned.lane_fill() > 0.5);
/// assert_eq!(owned.triangle_blocks(&tris).len() * 4, owned.primitive_indices.len());
/// ```
pub fn build_bvh4(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    quality: BuildQuality,
) -> OwnedBvh4 {
    build_bvh4_with_params(
        triangles,
        spheres,
        BvhBuildParams {
            max_prims_per_leaf: BVH4_LEAF_PRIMS,
            ..quality.params()
        },
    )
}

/// [`build_bvh4`] with obvhs's build parameters given in full (to compare leaf sizes, say).
///
/// ```
/// use whitted::{bvh::{build_bvh4_with_params, BuildQuality}, Vec3};
/// let spheres: Vec<_> = (0..64).map(|i| (Vec3::new(i as f32, 0.0, 0.0), 0.4)).collect();
/// let params = BuildQuality::Medium.params(); // up to 8 primitives per binary leaf
/// let owned = build_bvh4_with_params(&[], &spheres, params);
/// assert_eq!(owned.primitive_indices.len() % 4, 0);
/// ```
pub fn build_bvh4_with_params(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    params: BvhBuildParams,
) -> OwnedBvh4 {
    build_wide_with_params(triangles, spheres, params)
}

/// [`build_bvh4`] for 8-wide nodes: the same binary build (leaves of at most
/// [`BVH4_LEAF_PRIMS`]), collapsed to [`OwnedBvh8`].
///
/// ```
/// use whitted::{bvh::{build_bvh8, BuildQuality}, Vec3};
/// let tris: Vec<[Vec3; 3]> = (0..100)
///     .map(|i| { let p = Vec3::new(i as f32, 0.0, 0.0); [p, p + Vec3::X, p + Vec3::Y] })
///     .collect();
/// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
/// assert_eq!(owned.as_bvh8().validate(tris.len()), Ok(()));
/// assert_eq!(owned.triangle_blocks(&tris).len() * 4, owned.primitive_indices.len());
/// ```
pub fn build_bvh8(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    quality: BuildQuality,
) -> OwnedBvh8 {
    build_wide_with_params(
        triangles,
        spheres,
        BvhBuildParams {
            max_prims_per_leaf: BVH4_LEAF_PRIMS,
            ..quality.params()
        },
    )
}

/// The binary build of `params`, collapsed to `W` wide.
fn build_wide_with_params<const W: usize>(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    params: BvhBuildParams,
) -> OwnedWideBvh<W> {
    let binary = build_bvh_with_params(triangles, spheres, params);
    // build_bvh's trees pass validation (ids < u32::MAX, depth bounded by its fallback).
    OwnedWideBvh::from_bvh(&binary.as_bvh()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::build_bvh;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn box_helpers() {
        assert_eq!(half_area(([0.0; 3], [1.0, 2.0, 3.0])), 2.0 + 6.0 + 3.0);
        let u = union(
            ([0.0, 1.0, 2.0], [1.0; 3]),
            ([-1.0, 2.0, 0.5], [0.5, 4.0, 3.0]),
        );
        assert_eq!(u, ([-1.0, 1.0, 0.5], [1.0, 4.0, 3.0]));
        assert_eq!([0, 1, 4, 5, 8].map(round_up_4), [0, 4, 4, 8, 8].map(Some));
        assert_eq!(round_up_4(usize::MAX), None);
    }

    /// Merging sibling leaves fills more lanes and never loses or duplicates a primitive.
    #[test]
    fn merging_fills_more_lanes() {
        let mut rng = rand_pcg::Pcg32::seed_from_u64(7);
        let mut v = || Vec3::new(rng.random(), rng.random(), rng.random());
        let tris: Vec<[Vec3; 3]> = (0..2000)
            .map(|_| {
                let a = v() * 20.0;
                [a, a + v(), a + v()]
            })
            .collect();
        for leaf in [1, 4, 8] {
            let mut params = BuildQuality::Medium.params();
            params.max_prims_per_leaf = leaf;
            let binary = build_bvh_with_params(&tris, &[], params);
            let merged = OwnedBvh4::convert(&binary.as_bvh(), true).unwrap();
            let plain = OwnedBvh4::convert(&binary.as_bvh(), false).unwrap();
            let ids = |w: &OwnedBvh4| {
                let mut ids: Vec<u32> = w
                    .primitive_indices
                    .iter()
                    .copied()
                    .filter(|&i| i != EMPTY_SLOT)
                    .collect();
                ids.sort_unstable();
                ids
            };
            assert_eq!(ids(&merged), (0..2000).collect::<Vec<u32>>());
            assert_eq!(ids(&plain), ids(&merged));
            assert!(
                merged.lane_fill() > plain.lane_fill(),
                "leaf {leaf}: {} vs {}",
                merged.lane_fill(),
                plain.lane_fill()
            );
            assert!(merged.nodes.len() <= plain.nodes.len());
            assert_eq!(merged.as_bvh4().validate(2000), Ok(()));
        }
        // Without merging, a 1-primitive-leaf tree pads every leaf to a block: 25% fill.
        let mut params = BuildQuality::Medium.params();
        params.max_prims_per_leaf = 1;
        let binary = build_bvh_with_params(&tris, &[], params);
        assert_eq!(
            OwnedBvh4::convert(&binary.as_bvh(), false)
                .unwrap()
                .lane_fill(),
            0.25
        );
        // The preset tree converts too (leaves up to 8 primitives).
        let preset = build_bvh(&tris, &[], BuildQuality::Medium);
        assert!(OwnedBvh4::from_bvh(&preset.as_bvh()).is_ok());
    }
}
