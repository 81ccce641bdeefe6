//! One-pass structural validation of a wide BVH.

use super::node::{BvhError, MAX_TRAVERSAL_DEPTH};
use super::wide_node::{WideNode, EMPTY_SLOT};
use super::wide_traverse::{WideBvh, BVH8_STACK_SIZE};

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
