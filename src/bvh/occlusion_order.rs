//! Host side: the children of every wide node ordered for occlusion rays (RTSAH).
//!
//! An occlusion walk stops at the first hit, so the order in which it visits a node's hit
//! children decides how much of the tree it sees before it finds a blocker. The walk visits
//! them in slot order ([`WideBvh::occluded_triangles_with`]); this pass stores every node's
//! children in the order that minimises the expected cost of that search under the ray
//! tracing SAH for occlusion rays (RTSAH: Ize and Hansen, "RTSAH Traversal Order for
//! Occlusion Rays", Computer Graphics Forum 30(2), 2011). The tree, its boxes and its leaves
//! stay the same; only the lanes of each node are permuted, so every query answers as before
//! (a closest hit is found whatever the order; an occlusion test's answer is whether any hit
//! exists).
//!
//! [`WideBvh::occluded_triangles_with`]: crate::bvh::WideBvh::occluded_triangles_with

use super::wide_build::{half_area, Box3, OwnedWideBvh};
use super::wide_node::{WideNode, EMPTY_SLOT};
use glam::Vec3;

/// The cost of one wide node's box test in [`OwnedWideBvh::order_for_occlusion`]'s model.
pub const OCCLUSION_NODE_COST: f32 = 1.0;

/// The cost of one 4-lane block test against [`OCCLUSION_NODE_COST`]. The watertight block
/// test of an occlusion walk runs 87 instructions where a node visit runs 31 (2.8×; bench,
/// bunny shadow rays, callgrind), but a block's 208 bytes miss the cache more often than a
/// node's rows (phase 11: three quarters of the walk's missed lines are blocks). Measured
/// (`docs/performance.md`, phase 14): from 4 to 8 the bench's shadow rays run within 1 % of
/// the same instructions on all three meshes; at 2.8 the bunny's run 5 % more, at 2 its 9 %.
pub const OCCLUSION_BLOCK_COST: f32 = 4.0;

/// A child's occlusion probability and expected search cost, given that a ray enters its box.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Occlusion {
    /// Probability that a ray through the box hits a primitive in it (`α`).
    alpha: f32,
    /// Expected cost of searching it, stopping at the first hit (`C`).
    cost: f32,
}

/// Surface area of the box `(lo, hi)` (an inverted axis counts as flat), at least the smallest
/// positive normal `f32` (so that a flat or point box still divides).
fn box_area((lo, hi): Box3) -> f32 {
    let hi = Vec3::from(hi).max(Vec3::from(lo)).to_array();
    (2.0 * half_area((lo, hi))).max(f32::MIN_POSITIVE)
}

/// Hit probability of a convex body of surface area `inner` inside a convex box of surface area
/// `outer`, for a ray that enters the box: `inner / outer` (Cauchy's formula: a convex body's
/// mean projected area is a quarter of its surface), at most 1. A flat triangle's "surface"
/// counts both faces, `2 A`.
fn conditional_hit(inner: f32, outer: f32) -> f32 {
    let p = inner / outer;
    if p.is_nan() {
        0.0
    } else {
        p.clamp(0.0, 1.0)
    }
}

impl<const W: usize> OwnedWideBvh<W> {
    /// Orders every node's children for occlusion walks (RTSAH, Ize and Hansen 2011), given
    /// `surface(id)`: the surface area of primitive `id` (twice the area for a triangle, both
    /// faces; `4 π r²` for a sphere). Used children keep their boxes, child indices and
    /// counts; they are only permuted within their node, and empty children go last.
    ///
    /// The model, per child `c` of a node `N`, bottom-up:
    /// - `P(c | N) = S(c) / S(N)`, the probability that a ray through `N`'s box enters `c`'s
    ///   (`S`: surface area; `N`'s box is the union of its children's);
    /// - a leaf: `α = 1 − Π (1 − min(1, surface(p) / S(leaf)))` over its primitives, cost
    ///   [`OCCLUSION_BLOCK_COST`] per block of four slots;
    /// - an inner node, its children `c₁ … c_m` in the chosen order:
    ///   `C(N) = 1 + Σ_k R_k P(c_k | N) C(c_k)` and `α(N) = 1 − R_{m+1}`, where
    ///   `R_k = Π_{j<k} (1 − P(c_j | N) α(c_j))` is the probability that the search reaches
    ///   `c_k` (every earlier child missed or was not entered);
    /// - the order: `α(c) / C(c)` decreasing, which minimises that cost for independent
    ///   children (the search tests the likeliest blocker per unit of cost first); equal keys
    ///   keep their slot order.
    ///
    /// Against the plain slot order, the bench's shadow rays run 11.8 / 5.0 / 2.3 % fewer
    /// instructions (bunny, sponza, kitchen; `docs/performance.md`, phase 14); closest-hit
    /// rays, which visit children nearest first whatever their slots, change by under 1.3 %.
    ///
    /// Deterministic (the same tree and areas give the same order), no panic: a child index
    /// that is not a later node (which [`OwnedWideBvh::from_bvh`]'s depth-first layout never
    /// gives) or a slot range outside `primitive_indices` only counts as a child of unknown
    /// occlusion (`α = 0`, cost 1); `NaN` or negative areas count as 0.
    ///
    /// ```
    /// use whitted::bvh::{Bvh8Node, OwnedBvh8, EMPTY_SLOT};
    /// // A root with two leaves of one triangle each, in boxes of the same size: a small
    /// // triangle (slot 0) and one that fills its box (slot 4).
    /// let mut root = Bvh8Node::EMPTY;
    /// root.set_child(0, [0.0; 3], [1.0, 1.0, 0.0], 0, 4);
    /// root.set_child(1, [2.0, 0.0, 0.0], [3.0, 1.0, 0.0], 4, 4);
    /// let e = EMPTY_SLOT;
    /// let mut bvh = OwnedBvh8 { nodes: vec![root], primitive_indices: vec![7, e, e, e, 9, e, e, e] };
    /// bvh.order_for_occlusion(|id| if id == 9 { 2.0 } else { 0.02 });
    /// let root = &bvh.nodes[0];
    /// assert_eq!((root.child[0], root.child[1]), (4, 0)); // the full box first
    /// assert!(root.is_empty(2));
    /// ```
    pub fn order_for_occlusion(&mut self, surface: impl Fn(u32) -> f32) {
        let mut stats = std::vec![
            Occlusion {
                alpha: 0.0,
                cost: OCCLUSION_NODE_COST
            };
            self.nodes.len()
        ];
        // Children come after their parent (from_bvh's depth-first layout), so a reverse pass
        // sees every inner child before its parent.
        for k in (0..self.nodes.len()).rev() {
            let Some(&node) = self.nodes.get(k) else {
                continue;
            };
            let (ordered, stat) = self.order_node(&node, k, &stats, &surface);
            if let (Some(slot), Some(s)) = (self.nodes.get_mut(k), stats.get_mut(k)) {
                *slot = ordered;
                *s = stat;
            }
        }
    }

    /// [`OwnedWideBvh::order_for_occlusion`] for primitives numbered as [`build_bvh`] numbers
    /// them: `triangles` first, then `spheres`; other ids have no area.
    ///
    /// [`build_bvh`]: crate::bvh::build_bvh
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality}, Vec3};
    /// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
    /// let mut bvh = build_bvh8(&tris, &[(Vec3::Z * 3.0, 1.0)], BuildQuality::Medium);
    /// let before = bvh.clone();
    /// bvh.order_for_occlusion_of(&tris, &[(Vec3::Z * 3.0, 1.0)]); // build_bvh8 already did
    /// assert_eq!(bvh, before);
    /// ```
    pub fn order_for_occlusion_of(&mut self, triangles: &[[Vec3; 3]], spheres: &[(Vec3, f32)]) {
        self.order_for_occlusion(|id| {
            let id = id as usize;
            if let Some([a, b, c]) = triangles.get(id) {
                (*b - *a).cross(*c - *a).length()
            } else if let Some((_, r)) =
                id.checked_sub(triangles.len()).and_then(|i| spheres.get(i))
            {
                4.0 * core::f32::consts::PI * r * r
            } else {
                0.0
            }
        });
    }

    /// One node of [`OwnedWideBvh::order_for_occlusion`]: its children in RTSAH order and its
    /// own occlusion statistics (`stats` holds those of the nodes after `k`).
    fn order_node(
        &self,
        node: &WideNode<W>,
        k: usize,
        stats: &[Occlusion],
        surface: &impl Fn(u32) -> f32,
    ) -> (WideNode<W>, Occlusion) {
        // (slot, box area, child statistics) of the used children, in slot order.
        let mut used = [(
            0usize,
            0.0f32,
            Occlusion {
                alpha: 0.0,
                cost: 0.0,
            },
        ); W];
        let mut n = 0;
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for i in 0..W {
            if node.is_empty(i) {
                continue;
            }
            let (child, count) = (node.child[i], node.count[i]);
            let b = node.child_box(i);
            (lo, hi) = (lo.min(b.0.into()), hi.max(b.1.into()));
            let area = box_area(b);
            let unknown = Occlusion {
                alpha: 0.0,
                cost: OCCLUSION_NODE_COST,
            };
            let stat = if count > 0 {
                let slots = (child as usize)
                    .checked_add(count as usize)
                    .and_then(|end| self.primitive_indices.get(child as usize..end));
                match slots {
                    Some(slots) => {
                        let miss = slots
                            .iter()
                            .filter(|&&id| id != EMPTY_SLOT)
                            .map(|&id| 1.0 - conditional_hit(surface(id).max(0.0), area))
                            .product::<f32>();
                        Occlusion {
                            alpha: 1.0 - miss,
                            cost: OCCLUSION_BLOCK_COST * slots.len().div_ceil(4) as f32,
                        }
                    }
                    None => unknown,
                }
            } else if (child as usize) > k {
                stats.get(child as usize).copied().unwrap_or(unknown)
            } else {
                unknown
            };
            if let Some(u) = used.get_mut(n) {
                *u = (i, area, stat);
                n += 1;
            }
        }
        let used = used.get(..n).unwrap_or(&[]);
        // Decreasing alpha / cost; a stable sort keeps equal keys in slot order.
        let mut order: [usize; W] = core::array::from_fn(|j| j);
        let order = order.get_mut(..n).unwrap_or(&mut []);
        let key = |j: usize| used.get(j).map_or(0.0, |&(_, _, s)| s.alpha / s.cost);
        order.sort_by(|&a, &b| key(b).total_cmp(&key(a)));
        let node_area = box_area((lo.to_array(), hi.to_array()));
        let mut reach = 1.0f32;
        let mut cost = OCCLUSION_NODE_COST;
        let mut out = WideNode::<W>::EMPTY;
        for (j, &o) in order.iter().enumerate() {
            let Some(&(i, area, s)) = used.get(o) else {
                continue;
            };
            let p = conditional_hit(area, node_area);
            cost += reach * p * s.cost;
            reach *= 1.0 - p * s.alpha;
            let (clo, chi) = node.child_box(i);
            out.set_child(j, clo, chi, node.child[i], node.count[i]);
        }
        (
            out,
            Occlusion {
                alpha: 1.0 - reach,
                cost,
            },
        )
    }
}
