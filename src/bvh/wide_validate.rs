//! One-pass structural validation of a wide BVH.

use super::node::{BvhError, MAX_TRAVERSAL_DEPTH};
use super::wide_node::{WideNode, EMPTY_SLOT};
use super::wide_traverse::{wide_stack_size, WideBvh, WideStack, BVH8_STACK_SIZE};
use crate::{Hit, Ray, Triangle4};

/// True if the box `(lo, hi)` lies inside `(plo, phi)` (NaN compares as inside; NaN boxes
/// are reported on their own).
#[inline(always)]
fn nested((lo, hi): ([f32; 3], [f32; 3]), (plo, phi): ([f32; 3], [f32; 3])) -> bool {
    !(lo[0] < plo[0]
        || lo[1] < plo[1]
        || lo[2] < plo[2]
        || hi[0] > phi[0]
        || hi[1] > phi[1]
        || hi[2] > phi[2])
}

/// True if a coordinate of the box is NaN.
#[inline(always)]
fn has_nan((lo, hi): ([f32; 3], [f32; 3])) -> bool {
    lo.iter().chain(hi.iter()).any(|v| v.is_nan())
}

/// One pending inner child: its node index, the node and slot that reference it (for its
/// box), and its depth.
#[derive(Clone, Copy)]
struct Pending {
    node: u32,
    parent: u32,
    slot: u8,
    depth: u8,
}

impl<const W: usize> WideBvh<'_, W> {
    /// One-pass, allocation-free structural check of a `W`-wide BVH (`W` <= 8), in depth-first order
    /// (the first problem found is returned), with the binary
    /// [`Bvh::validate`](crate::bvh::Bvh::validate)'s errors:
    ///
    /// - every inner child index exists ([`BvhError::ChildOutOfRange`]);
    /// - every leaf range lies inside `primitive_indices` ([`BvhError::LeafOutOfRange`]) and
    ///   each slot is `< primitive_count` or [`EMPTY_SLOT`]
    ///   ([`BvhError::PrimitiveOutOfRange`]);
    /// - no node is reached twice ([`BvhError::Cycle`]: visits bounded by `nodes.len()`, no
    ///   repeated node on a root-to-node path, leaf slots reached at most
    ///   `primitive_indices.len()`);
    /// - no inner node deeper than [`MAX_TRAVERSAL_DEPTH`] ([`BvhError::TooDeep`]), so the
    ///   traversal stack never overflows;
    /// - no NaN coordinate in a used child's box ([`BvhError::NanBox`]) and every child box
    ///   of a node inside the box its parent gives that node ([`BvhError::BoxNotNested`]).
    ///
    /// - every empty child ([`EMPTY_CHILD`](crate::bvh::EMPTY_CHILD)) has the inverted
    ///   infinite box of [`WideNode::EMPTY`] ([`BvhError::ChildOutOfRange`] otherwise: traversal
    ///   would enter it and find no node there).
    ///
    /// An empty `nodes` is an empty scene: `Ok`.
    ///
    /// ```
    /// use whitted::bvh::{Bvh4, Bvh4Node, BvhError};
    /// let mut root = Bvh4Node::EMPTY;
    /// root.set_child(0, [0.0; 3], [1.0; 3], 1, 0); // an inner child: node 1
    /// let mut inner = Bvh4Node::EMPTY;
    /// inner.set_child(0, [0.0; 3], [2.0; 3], 0, 4); // a leaf whose box sticks out
    /// let nodes = [root, inner];
    /// let bvh = Bvh4::new(&nodes, &[0, 1, 2, 3]);
    /// assert_eq!(bvh.validate(4), Err(BvhError::BoxNotNested));
    /// assert_eq!(Bvh4::new(&nodes[..1], &[]).validate(4), Err(BvhError::ChildOutOfRange));
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn validate(&self, primitive_count: usize) -> Result<(), BvhError> {
        if self.nodes.is_empty() {
            return Ok(());
        }
        // Every popped node pushes at most W <= 8 children; the pending ones are siblings of
        // the nodes on the current path (more than that is reported as StackOverflow).
        let mut stack = [Pending {
            node: 0,
            parent: 0,
            slot: u8::MAX,
            depth: 0,
        }; BVH8_STACK_SIZE + 8];
        let mut len = 1usize;
        let mut path = [0u32; MAX_TRAVERSAL_DEPTH + 1];
        let mut visits = 0usize;
        let mut slots = 0usize;
        while let Some(new_len) = len.checked_sub(1) {
            len = new_len;
            let p = *stack.get(len).ok_or(BvhError::StackOverflow)?;
            visits += 1;
            if visits > self.nodes.len() {
                return Err(BvhError::Cycle);
            }
            let depth = p.depth as usize;
            if depth > MAX_TRAVERSAL_DEPTH {
                return Err(BvhError::TooDeep);
            }
            if path.get(..depth).is_some_and(|up| up.contains(&p.node)) {
                return Err(BvhError::Cycle);
            }
            if let Some(d) = path.get_mut(depth) {
                *d = p.node;
            }
            let node = self
                .nodes
                .get(p.node as usize)
                .ok_or(BvhError::ChildOutOfRange)?;
            // The box this node's children must lie in (the root has none).
            let bound = match p.slot {
                u8::MAX => None,
                s => self
                    .nodes
                    .get(p.parent as usize)
                    .map(|parent: &WideNode<W>| parent.child_box(s as usize)),
            };
            for i in 0..W {
                if node.is_empty(i) {
                    // Traversal tests every box; an empty child must be one no ray enters.
                    if node.child_box(i) != WideNode::<W>::EMPTY.child_box(0) {
                        return Err(BvhError::ChildOutOfRange);
                    }
                    continue;
                }
                let b = node.child_box(i);
                if has_nan(b) {
                    return Err(BvhError::NanBox);
                }
                if bound.is_some_and(|pb| !nested(b, pb)) {
                    return Err(BvhError::BoxNotNested);
                }
                let (Some(&child), Some(&count)) = (node.child.get(i), node.count.get(i)) else {
                    continue;
                };
                if count != 0 {
                    let start = child as usize;
                    let leaf = start
                        .checked_add(count as usize)
                        .and_then(|end| self.primitive_indices.get(start..end))
                        .ok_or(BvhError::LeafOutOfRange)?;
                    slots += leaf.len();
                    if slots > self.primitive_indices.len() {
                        return Err(BvhError::Cycle);
                    }
                    if leaf
                        .iter()
                        .any(|&id| id != EMPTY_SLOT && id as usize >= primitive_count)
                    {
                        return Err(BvhError::PrimitiveOutOfRange);
                    }
                } else {
                    if child as usize >= self.nodes.len() {
                        return Err(BvhError::ChildOutOfRange);
                    }
                    if depth >= MAX_TRAVERSAL_DEPTH {
                        return Err(BvhError::TooDeep);
                    }
                    let slot = stack.get_mut(len).ok_or(BvhError::StackOverflow)?;
                    *slot = Pending {
                        node: child,
                        parent: p.node,
                        slot: i as u8,
                        depth: (depth + 1) as u8,
                    };
                    len += 1;
                }
            }
        }
        Ok(())
    }
}

/// A [`WideBvh`] that passed [`WideBvh::validate`], made only by [`WideBvh::validated`]. It
/// borrows the same slices, which cannot change while borrowed, so its block queries skip the
/// checks that validation has made once for the whole tree: the node index bounds, the cycle
/// budget and the stack's capacity. Their stack must have at least
/// [`wide_stack_size`]`(W)` entries ([`Bvh4Stack`](crate::bvh::Bvh4Stack),
/// [`Bvh8Stack`](crate::bvh::Bvh8Stack)), which is checked at compile time.
///
/// The answers are those of the same [`WideBvh`] queries, bit for bit; a leaf whose slots are
/// not whole blocks of `blocks` is still [`BvhError::LeafOutOfRange`]. This is the fast path
/// for a host that validates its BVH once and traces many rays through it (4 to 8 % fewer
/// instructions per query on the benchmark meshes, `docs/performance.md`, phase 7).
///
/// ```
/// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8Stack}, Ray, Vec3};
/// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
/// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
/// let blocks = owned.triangle_blocks(&tris);
/// let valid = owned.as_bvh8().validated(tris.len()).unwrap();
/// let mut stack = Bvh8Stack::new();
/// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
/// let hit = valid.closest_triangle_with(&mut stack, &ray, &blocks).unwrap();
/// assert_eq!(hit.map(|(id, h)| (id, h.t)), Some((0, 2.0)));
/// assert_eq!(valid.occluded_triangles_with(&mut stack, &ray, &blocks), Ok(true));
/// ```
///
/// A stack too small for the width does not compile:
///
/// ```compile_fail
/// use whitted::{bvh::{Bvh8, WideStack}, Ray, Vec3};
/// let valid = Bvh8::new(&[], &[]).validated(0).unwrap();
/// let mut small = WideStack::<4>::new();
/// let _ = valid.occluded_triangles_with(&mut small, &Ray::new(Vec3::ZERO, Vec3::X), &[]);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ValidWideBvh<'a, const W: usize> {
    pub(super) bvh: WideBvh<'a, W>,
}

/// A validated 4-wide BVH ([`ValidWideBvh`] of a [`Bvh4`](crate::bvh::Bvh4)).
///
/// ```
/// let valid = whitted::bvh::Bvh4::new(&[], &[]).validated(0).unwrap();
/// assert!(valid.bvh().nodes.is_empty());
/// ```
pub type ValidBvh4<'a> = ValidWideBvh<'a, 4>;

/// A validated 8-wide BVH ([`ValidWideBvh`] of a [`Bvh8`](crate::bvh::Bvh8)).
///
/// ```
/// let valid = whitted::bvh::Bvh8::new(&[], &[]).validated(0).unwrap();
/// assert!(valid.bvh().nodes.is_empty());
/// ```
pub type ValidBvh8<'a> = ValidWideBvh<'a, 8>;

impl<'a, const W: usize> WideBvh<'a, W> {
    /// [`WideBvh::validate`], keeping the proof: the [`ValidWideBvh`] whose queries need not
    /// check the tree again, or the first error found.
    ///
    /// ```
    /// use whitted::bvh::{Bvh4, Bvh4Node, BvhError};
    /// let mut root = Bvh4Node::EMPTY;
    /// root.set_child(0, [0.0; 3], [1.0; 3], 7, 0); // an inner child: node 7, missing
    /// let nodes = [root];
    /// let bvh = Bvh4::new(&nodes, &[]);
    /// assert_eq!(bvh.validated(0).map(|_| ()), Err(BvhError::ChildOutOfRange));
    /// ```
    pub fn validated(self, primitive_count: usize) -> Result<ValidWideBvh<'a, W>, BvhError> {
        self.validate(primitive_count)?;
        Ok(ValidWideBvh { bvh: self })
    }
}

impl<'a, const W: usize> ValidWideBvh<'a, W> {
    /// The validated BVH, for its other queries (which check as they go).
    ///
    /// ```
    /// let valid = whitted::bvh::Bvh8::new(&[], &[]).validated(0).unwrap();
    /// assert_eq!(valid.bvh().primitive_indices.len(), 0);
    /// ```
    #[inline]
    pub const fn bvh(&self) -> WideBvh<'a, W> {
        self.bvh
    }

    /// [`WideBvh::closest_triangle_with`] without the checks validation has made; `N` must be
    /// at least [`wide_stack_size`]`(W)` (a compile-time error otherwise).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh4().validated(1).unwrap();
    /// let ray = Ray::new(Vec3::new(2.0, 0.25, 0.0), -Vec3::Z); // beside the triangle
    /// assert_eq!(valid.closest_triangle_with(&mut Bvh4Stack::new(), &ray, &blocks), Ok(None));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn closest_triangle_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        // SAFETY: `self.bvh` passed `validate` (the only way to make `self`) and borrows
        // immutable slices; `N` is large enough (asserted above).
        unsafe { self.bvh.closest_triangle_in::<true, N>(stack, ray, blocks) }
    }

    /// [`WideBvh::occluded_triangles_with`] without the checks validation has made; `N` must
    /// be at least [`wide_stack_size`]`(W)` (a compile-time error otherwise).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh4().validated(1).unwrap();
    /// let o = Vec3::new(0.25, 0.25, 0.0);
    /// let mut stack = Bvh4Stack::new();
    /// assert_eq!(valid.occluded_triangles_with(&mut stack, &Ray::segment(o, -Vec3::Z, 0.0, 1.5), &blocks), Ok(false));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        // SAFETY: as in `closest_triangle_with`.
        unsafe {
            self.bvh
                .occluded_triangles_in::<true, N>(stack, ray, blocks)
        }
    }

    /// [`WideBvh::closest_triangle_fast_with`] (Möller–Trumbore) without the checks
    /// validation has made; `N` must be at least [`wide_stack_size`]`(W)`.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh8().validated(1).unwrap();
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    /// let hit = valid.closest_triangle_fast_with(&mut Bvh8Stack::new(), &ray, &blocks);
    /// assert_eq!(hit.unwrap().map(|(id, h)| (id, h.t)), Some((0, 2.0)));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn closest_triangle_fast_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        // SAFETY: as in `closest_triangle_with`.
        unsafe {
            self.bvh
                .closest_triangle_fast_in::<true, N>(stack, ray, blocks)
        }
    }

    /// [`WideBvh::occluded_triangles_fast_with`] (Möller–Trumbore) without the checks
    /// validation has made; `N` must be at least [`wide_stack_size`]`(W)`.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh4().validated(1).unwrap();
    /// let ray = Ray::segment(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z, 0.0, 3.0);
    /// assert_eq!(valid.occluded_triangles_fast_with(&mut Bvh4Stack::new(), &ray, &blocks), Ok(true));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_fast_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        // SAFETY: as in `closest_triangle_with`.
        unsafe {
            self.bvh
                .occluded_triangles_fast_in::<true, N>(stack, ray, blocks)
        }
    }
}
