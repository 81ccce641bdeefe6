//! Host-side conversion of a binary BVH into whitted's own wide BVHs, 8 or 4 children a node
//! (feature `obvhs`, std).
//!
//! The conversion is the SAH-optimal collapse (Ylitie, Karras and Laine 2017, the one obvhs
//! uses for its CwBvh, here with 4-lane triangle blocks as the leaf cost): of every way to cut
//! the binary tree into nodes of at most `W` children, it takes the one with the least
//! expected cost (node box tests plus block tests, by surface area), found bottom-up by
//! dynamic programming; sibling leaves that fit one block are then merged where the SAH cost
//! does not grow ([`OwnedBvh4::from_bvh`]). Boxes are copied bit for bit (or united); the slot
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
pub(super) type Box3 = ([f32; 3], [f32; 3]);

/// One child of a wide node while it is being collapsed.
enum Part {
    /// A binary inner node: it becomes a wide inner child.
    Inner(u32),
    /// One or more binary leaves (by node index) merged into one wide leaf child.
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
pub(super) fn half_area((lo, hi): Box3) -> f32 {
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

/// The SAH weights of the collapse: the cost of one wide node's box test and of one 4-lane
/// block test, in the same unit. Measured on the bench's meshes (callgrind, phase 10 of
/// `docs/performance.md`): a node visit takes about 50 instructions with its child
/// handling, a block test 100 to 115, so a block counts 2 nodes; weights of 1:1, 1:3 and 1:4
/// came within 0.5 % of its instruction counts on every ray set.
const SAH_NODE: f64 = 1.0;
/// See [`SAH_NODE`].
const SAH_BLOCK: f64 = 2.0;
/// The most primitives a leaf made of a whole binary subtree may hold (two blocks).
const COLLAPSE_MAX_LEAF: usize = 8;

/// How the collapse lays out a binary subtree given a budget of `k + 1` child slots.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Choice {
    /// One leaf child holding the whole subtree.
    Leaf,
    /// One inner child: a wide node made from the subtree's root.
    Node,
    /// The subtree's root opened: its first child gets a budget of `j + 1` slots, its second
    /// the rest.
    Split(u8),
    /// The layout of one slot fewer is as cheap.
    Fewer,
}

/// The collapse's tables, indexed by binary node: the least SAH cost of the subtree with a
/// budget of `1 ..= W` child slots (index `k` for `k + 1` slots), the choice giving it, the
/// subtree's primitive count, and, for an inner node, how a wide node made from it shares
/// its `W` slots (its first child gets `j + 1`).
struct Plan<const W: usize> {
    cost: Vec<[f64; W]>,
    choice: Vec<[Choice; W]>,
    prims: Vec<usize>,
    wide_split: Vec<u8>,
}

/// The SAH cost weight of a box: its half area, in f64; a box with an infinite extent (a
/// NaN or infinite area) costs infinitely much.
fn area_weight(bounds: Box3) -> f64 {
    let area = f64::from(half_area(bounds));
    if area.is_nan() {
        f64::INFINITY
    } else {
        area
    }
}

/// The SAH cost of a leaf of `prims` primitives with the box `bounds`: one block test per
/// started block.
fn leaf_cost(bounds: Box3, prims: usize) -> f64 {
    area_weight(bounds) * SAH_BLOCK * prims.div_ceil(BVH4_WIDTH) as f64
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

    /// The two children of the binary inner node `index`.
    fn child_indices(&self, index: u32) -> Result<(u32, u32), BvhError> {
        let a = self.node(index)?.first_index;
        let b = a.checked_add(1).ok_or(BvhError::ChildOutOfRange)?;
        Ok((a, b))
    }

    /// The binary node `index` as one child: a leaf child if it is a leaf, else an inner one.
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

    /// The optimal collapse's tables (Ylitie, Karras and Laine 2017, "Efficient incoherent
    /// ray traversal on GPUs through compressed wide BVHs", section 4, for 4-lane blocks),
    /// bottom-up over the binary tree. For a subtree `n` with box area `A`, `p` primitives
    /// and children `a`, `b`:
    /// - `split(n, k) = min over j of cost(a, j) + cost(b, k - j)` (its children share `k`
    ///   slots);
    /// - `cost(n, 1) = min(leaf, node)` with `leaf = A · SAH_BLOCK · ⌈p / 4⌉` (if
    ///   `p <= COLLAPSE_MAX_LEAF`) and `node = A · SAH_NODE + split(n, W)`;
    /// - `cost(n, k) = min(cost(n, k - 1), split(n, k))` for `k >= 2`.
    ///
    /// A binary leaf is always one leaf child. Ties keep the first option in that order
    /// (a node before a leaf, fewer slots before a split), so infinite costs still give a
    /// valid tree.
    fn plan<const W: usize>(&self) -> Result<Plan<W>, BvhError> {
        let n = self.bvh.nodes.len();
        let mut plan = Plan {
            cost: vec![[f64::INFINITY; W]; n],
            choice: vec![[Choice::Node; W]; n],
            prims: vec![0; n],
            wide_split: vec![0; n],
        };
        let prims = &mut plan.prims;
        let mut done = vec![false; n];
        // Post-order: a node is pushed again, `true`, to be costed after its children.
        let mut stack = vec![(0u32, false)];
        while let Some((index, children_done)) = stack.pop() {
            let node = self.node(index)?;
            let i = index as usize;
            if done.get(i).copied().unwrap_or(true) {
                continue;
            }
            let bounds = node_box(node);
            if node.is_leaf() {
                prims[i] = node.prim_count as usize;
                plan.cost[i] = [leaf_cost(bounds, prims[i]); W];
                plan.choice[i] = [Choice::Leaf; W];
                done[i] = true;
                continue;
            }
            let (a, b) = self.child_indices(index)?;
            if !children_done {
                stack.extend([(index, true), (b, false), (a, false)]);
                continue;
            }
            let (ai, bi) = (a as usize, b as usize);
            let (Some(cost_a), Some(cost_b)) = (plan.cost.get(ai), plan.cost.get(bi)) else {
                return Err(BvhError::ChildOutOfRange);
            };
            prims[i] = prims[ai].saturating_add(prims[bi]);
            // split[k]: the children of `a` and `b` in at most k + 1 slots (k >= 1).
            let mut split = [(f64::INFINITY, 0u8); W];
            for (k, best) in split.iter_mut().enumerate().skip(1) {
                for j in 0..k {
                    let c = cost_a[j] + cost_b[k - 1 - j];
                    if c < best.0 {
                        *best = (c, j as u8);
                    }
                }
            }
            plan.wide_split[i] = split[W - 1].1;
            let as_node = area_weight(bounds) * SAH_NODE + split[W - 1].0;
            let as_leaf = if prims[i] <= COLLAPSE_MAX_LEAF {
                leaf_cost(bounds, prims[i])
            } else {
                f64::INFINITY
            };
            let (mut cost, mut choice) = if as_leaf < as_node {
                (as_leaf, Choice::Leaf)
            } else {
                (as_node, Choice::Node)
            };
            for (k, &(split_cost, j)) in split.iter().enumerate() {
                if k > 0 {
                    if split_cost < cost {
                        (cost, choice) = (split_cost, Choice::Split(j));
                    } else {
                        choice = Choice::Fewer;
                    }
                }
                plan.cost[i][k] = cost;
                plan.choice[i][k] = choice;
            }
            done[i] = true;
        }
        Ok(plan)
    }

    /// The binary leaves under `index` (itself if a leaf), first child first.
    fn leaves_under(&self, index: u32) -> Result<Vec<u32>, BvhError> {
        let (mut leaves, mut stack) = (Vec::new(), vec![index]);
        while let Some(i) = stack.pop() {
            if self.node(i)?.is_leaf() {
                leaves.push(i);
            } else {
                let (a, b) = self.child_indices(i)?;
                stack.extend([b, a]);
            }
        }
        Ok(leaves)
    }

    /// Appends the children that subtree `index` becomes with a budget of `k + 1` slots, as
    /// `plan` chose. Each split or step to fewer slots lowers the budget, so the recursion
    /// is at most `W` deep.
    fn expand<const W: usize>(
        &self,
        plan: &Plan<W>,
        index: u32,
        k: usize,
        parts: &mut Vec<Part>,
    ) -> Result<(), BvhError> {
        let choice = plan.choice.get(index as usize).and_then(|c| c.get(k));
        match choice.copied() {
            Some(Choice::Fewer) if k > 0 => self.expand(plan, index, k - 1, parts),
            Some(Choice::Split(j)) if k > 0 => {
                let (a, b) = self.child_indices(index)?;
                let j = usize::from(j).min(k - 1);
                self.expand(plan, a, j, parts)?;
                self.expand(plan, b, k - 1 - j, parts)
            }
            Some(Choice::Leaf) => {
                parts.push(Part::Leaf {
                    bounds: node_box(self.node(index)?),
                    sources: self.leaves_under(index)?,
                    prims: plan.prims.get(index as usize).copied().unwrap_or(0),
                });
                Ok(())
            }
            _ => {
                parts.push(self.part(index)?);
                Ok(())
            }
        }
    }

    /// The children of the `W`-wide node made from the binary inner node `index`: its two
    /// children share the `W` slots as `plan` chose (the least SAH cost over every way to
    /// cut the subtree into at most `W` children); then, if enabled, sibling leaves that fit
    /// one block are merged while that pays ([`merge_one_pair`]).
    fn collapse<const W: usize>(&self, plan: &Plan<W>, index: u32) -> Result<Vec<Part>, BvhError> {
        let (a, b) = self.child_indices(index)?;
        let j = usize::from(plan.wide_split.get(index as usize).copied().unwrap_or(0)).min(W - 2);
        let mut parts = Vec::with_capacity(W);
        self.expand(plan, a, j, &mut parts)?;
        self.expand(plan, b, W - 2 - j, &mut parts)?;
        while self.merge_leaves && merge_one_pair(&mut parts) {}
        Ok(parts)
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
    /// Converts a binary BVH (obvhs's `Bvh2` layout, e.g. [`OwnedBvh::as_bvh`]) by the
    /// SAH-optimal collapse. Each wide node is made from a binary inner node: its children are
    /// a cut of that node's subtree into at most `W` parts, each part an inner child (a wide
    /// node made from it, recursively) or a leaf child holding the whole part (a binary leaf,
    /// or a subtree of at most 8 primitives). Of all such trees it is the one of least SAH
    /// cost, a wide node's box test counted 1 and a 4-lane block test 2 (per started block),
    /// each weighted by its box's surface area: dynamic programming over the binary tree, per
    /// node and per number of slots (Ylitie, Karras and Laine 2017, section 4), ties to the
    /// fewer slots. Then sibling leaves are merged: two leaf children of a wide node whose
    /// primitives fit one block become one leaf (box = the union) if the union's surface area
    /// is at most the sum of theirs (the SAH cost does not grow), until no pair qualifies.
    ///
    /// Against the previous greedy collapse (open the inner child of largest area until the
    /// node is full), on the bench's 8-wide trees (obvhs `Medium`, binary leaves of at most
    /// 4): nodes 5 441 / 6 220 / 6 408 -> 3 804 / 4 408 / 4 562 (kitchen, sponza, bunny), lane
    /// fill 0.78 / 0.79 / 0.80 -> 0.79 / 0.80 / 0.81, 96.2 / 95.2 / 93.4 -> 87.7 / 87.2 / 86.2
    /// bytes per triangle, and 0.7 to 3.1 % fewer instructions per query on all nine ray sets
    /// (`docs/performance.md`, phase 10); the conversion takes about as long. While it runs,
    /// its tables take about 90 bytes per binary node (8 wide; 50 for 4 wide), about twice
    /// the binary BVH itself.
    ///
    /// The binary BVH is checked first with `bvh.validate(EMPTY_SLOT as usize)`: any primitive
    /// id is accepted except [`EMPTY_SLOT`] itself (`u32::MAX`, reserved for padding), so the
    /// caller need not pass a primitive count (check ids later with the 4-wide validation).
    /// Its error is returned as is; `Err(BvhError::LeafOutOfRange)` also if the padded slots
    /// would not fit `u32` indices.
    ///
    /// Guarantees: the binary leaves' primitive ids appear exactly once each in the slots (in
    /// the binary leaves' order within a leaf); every box is one of the binary BVH's boxes or a
    /// union of such boxes of sibling leaf children, copied exactly, so leaf boxes still bound their primitives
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
        let plan = collapse.plan::<W>()?;
        // (wide node index, binary inner node it is made from), processed depth-first.
        let mut pending = vec![(0usize, 0u32)];
        let mut inner = Vec::new();
        while let Some((out_index, binary)) = pending.pop() {
            let parts = collapse.collapse(&plan, binary)?;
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
/// [`OwnedBvh4::from_bvh`], its children ordered for occlusion rays
/// ([`OwnedWideBvh::order_for_occlusion_of`]). [`build_bvh4_with_params`] takes any other
/// parameters.
///
/// Why 4: a binary leaf of 5 to 8 primitives always costs two block tests; with at most 4
/// the tree keeps the split between them and the collapse still merges small sibling leaves.
/// Measured with `Medium` (`cargo test --release --test bvh4_build -- --ignored
/// --nocapture`; SAH4 = expected 4-wide box tests plus block tests, a block test counted as
/// 1 or 2 box tests):
///
/// | mesh | leaf size | 4-wide nodes | lane fill | bytes/tri | SAH4 (1, 2) | binary build | conversion |
/// |---|---|---|---|---|---|---|---|
/// | procedural, 100k tris | 4 | 12 874 | 0.803 | 86.2 | 22.61, 26.89 | 61 ms | 12.1 ms |
/// | procedural, 100k tris | 8 | 9 627 | 0.808 | 81.5 | 23.28, 29.11 | 68 ms | 8.3 ms |
/// | kitchen, 57k tris | 4 | 7 197 | 0.781 | 87.9 | 18.33, 23.53 | 46 ms | 5.2 ms |
/// | kitchen, 57k tris | 8 | 5 646 | 0.784 | 84.1 | 18.57, 24.27 | 40 ms | 5.5 ms |
///
/// 4 gives the lower SAH cost (1 to 8% fewer expected tests, more the dearer a block test is
/// against a box test) for 4 to 6% more memory; the closest-triangle rates in the same run
/// (0.95 against 0.88 and 1.57 against 1.52 Mrays/s, an unoptimised walk) agree, within
/// the noise of a loaded 2-core machine. (Measured again after the SAH-optimal collapse,
/// 2026-12-13; with the greedy one the first row had 15 704 nodes, SAH4 23.11, 27.38.)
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
    build_wide_with_params(
        triangles,
        spheres,
        BvhBuildParams {
            max_prims_per_leaf: BVH4_LEAF_PRIMS,
            ..quality.params()
        },
        quality.spatial_splits(),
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
    build_wide_with_params(triangles, spheres, params, false)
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
        quality.spatial_splits(),
    )
}

/// The binary build of `params` (by spatial splits if `spatial_splits`), collapsed to `W`
/// wide.
fn build_wide_with_params<const W: usize>(
    triangles: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    params: BvhBuildParams,
    spatial_splits: bool,
) -> OwnedWideBvh<W> {
    let binary = build_bvh_with_params(triangles, spheres, params, spatial_splits);
    // build_bvh's trees pass validation (ids < u32::MAX, depth bounded by its fallback).
    let mut wide = OwnedWideBvh::from_bvh(&binary.as_bvh()).unwrap_or_default();
    wide.order_for_occlusion_of(triangles, spheres);
    wide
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
            let binary = build_bvh_with_params(&tris, &[], params, false);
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
        // A 1-primitive-leaf tree would pad every leaf to a block (25 % fill) if each binary
        // leaf stayed a leaf; the collapse makes leaves of whole subtrees where that pays.
        let mut params = BuildQuality::Medium.params();
        params.max_prims_per_leaf = 1;
        let binary = build_bvh_with_params(&tris, &[], params, false);
        let fill = OwnedBvh4::convert(&binary.as_bvh(), false)
            .unwrap()
            .lane_fill();
        assert!(fill > 0.3, "{fill}"); // 0.336
                                       // The preset tree converts too (leaves up to 8 primitives).
        let preset = build_bvh(&tris, &[], BuildQuality::Medium);
        assert!(OwnedBvh4::from_bvh(&preset.as_bvh()).is_ok());
    }

    /// The SAH cost of a converted tree without its root's own box test: every child of
    /// every node, an inner child at `area · SAH_NODE`, a leaf at `area · SAH_BLOCK` per block.
    fn tree_cost<const W: usize>(wide: &OwnedWideBvh<W>) -> f64 {
        let mut cost = 0.0;
        for node in &wide.nodes {
            for c in 0..W {
                if node.child[c] == crate::bvh::EMPTY_CHILD && node.count[c] == 0 {
                    continue;
                }
                let lo = [node.min[0][c], node.min[1][c], node.min[2][c]];
                let hi = [node.max[0][c], node.max[1][c], node.max[2][c]];
                cost += if node.count[c] == 0 {
                    area_weight((lo, hi)) * SAH_NODE
                } else {
                    leaf_cost((lo, hi), node.count[c] as usize)
                };
            }
        }
        cost
    }

    /// Every cut of the binary subtree `n` into at most `max` subtrees (node lists).
    fn cuts(bvh: &Bvh<'_>, n: u32, max: usize) -> Vec<Vec<u32>> {
        let mut all = vec![vec![n]];
        let node = bvh.nodes[n as usize];
        if !node.is_leaf() && max >= 2 {
            let a = node.first_index;
            for ca in cuts(bvh, a, max - 1) {
                for cb in cuts(bvh, a + 1, max - ca.len()) {
                    all.push([ca.clone(), cb].concat());
                }
            }
        }
        all
    }

    /// Brute force: the least cost of subtree `n` as one child (a leaf, or a node whose
    /// children are the best of all its cuts), with its primitive count.
    fn best_child<const W: usize>(
        bvh: &Bvh<'_>,
        n: u32,
        memo: &mut std::collections::HashMap<u32, (f64, usize)>,
    ) -> (f64, usize) {
        if let Some(&known) = memo.get(&n) {
            return known;
        }
        let node = bvh.nodes[n as usize];
        let bounds = node_box(&node);
        let result = if node.is_leaf() {
            let p = node.prim_count as usize;
            (leaf_cost(bounds, p), p)
        } else {
            let (as_node, prims) = best_node::<W>(bvh, n, memo);
            let as_leaf = if prims <= COLLAPSE_MAX_LEAF {
                leaf_cost(bounds, prims)
            } else {
                f64::INFINITY
            };
            (as_leaf.min(area_weight(bounds) * SAH_NODE + as_node), prims)
        };
        memo.insert(n, result);
        result
    }

    /// Brute force: the least cost of the children of a `W`-wide node made from `n`.
    fn best_node<const W: usize>(
        bvh: &Bvh<'_>,
        n: u32,
        memo: &mut std::collections::HashMap<u32, (f64, usize)>,
    ) -> (f64, usize) {
        let a = bvh.nodes[n as usize].first_index;
        let (mut best, mut prims) = (f64::INFINITY, 0);
        for ca in cuts(bvh, a, W - 1) {
            for cb in cuts(bvh, a + 1, W - ca.len()) {
                let (mut cost, mut p) = (0.0, 0);
                for &m in ca.iter().chain(&cb) {
                    let (c, q) = best_child::<W>(bvh, m, memo);
                    cost += c;
                    p += q;
                }
                best = best.min(cost);
                prims = p;
            }
        }
        (best, prims)
    }

    /// The collapse is the cheapest of all collapses of the binary tree (every cut of every
    /// node into at most `W` children, enumerated), and merging sibling leaves only lowers
    /// that cost, on small random soups, 4 and 8 wide, binary leaves of 1 to 4.
    #[test]
    fn collapse_is_sah_optimal() {
        fn check<const W: usize>(binary: &Bvh<'_>) {
            let plain = OwnedWideBvh::<W>::convert(binary, false).unwrap();
            let merged = OwnedWideBvh::<W>::convert(binary, true).unwrap();
            let (brute, _) = best_node::<W>(binary, 0, &mut Default::default());
            let ours = tree_cost(&plain);
            assert!(
                (ours - brute).abs() <= 1e-9 * brute,
                "{W}: {ours} vs {brute}"
            );
            assert!(tree_cost(&merged) <= ours * (1.0 + 1e-12), "{W}");
        }
        let mut rng = rand_pcg::Pcg32::seed_from_u64(11);
        for case in 0..60 {
            let n = 2 + case % 23;
            let mut v = || Vec3::new(rng.random(), rng.random(), rng.random());
            let tris: Vec<[Vec3; 3]> = (0..n)
                .map(|_| {
                    let a = v() * 6.0;
                    [a, a + v(), a + v()]
                })
                .collect();
            let mut params = BuildQuality::Medium.params();
            params.max_prims_per_leaf = 1 + (case % 4) as u32;
            let binary = build_bvh_with_params(&tris, &[], params, false);
            let bvh = binary.as_bvh();
            if bvh.nodes[0].is_leaf() {
                continue;
            }
            check::<4>(&bvh);
            check::<8>(&bvh);
        }
    }
}
