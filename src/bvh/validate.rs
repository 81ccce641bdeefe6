use super::node::{BvhError, BvhNode, MAX_TRAVERSAL_DEPTH};
use super::traverse::Bvh;

/// True if `child`'s box lies inside `parent`'s (x, y, z; NaN compares as inside, NaN boxes
/// are reported on their own).
#[inline(always)]
fn nested(child: &BvhNode, parent: &BvhNode) -> bool {
    let (c0, c1, p0, p1) = (
        child.aabb_min(),
        child.aabb_max(),
        parent.aabb_min(),
        parent.aabb_max(),
    );
    !(c0.x < p0.x || c0.y < p0.y || c0.z < p0.z || c1.x > p1.x || c1.y > p1.y || c1.z > p1.z)
}

/// True if some node appears twice in `path`.
#[inline(always)]
fn has_repeat(path: &[u32]) -> bool {
    let mut i = 0;
    while let Some((&a, rest)) = path.get(i..).and_then(|s| s.split_first()) {
        if rest.contains(&a) {
            return true;
        }
        i += 1;
    }
    false
}

impl Bvh<'_> {
    /// One-pass, allocation-free structural check, in depth-first order (the first problem
    /// found is returned):
    ///
    /// - every inner node's children `first_index`, `first_index + 1` exist
    ///   ([`BvhError::ChildOutOfRange`]);
    /// - every leaf range lies inside `primitive_indices` ([`BvhError::LeafOutOfRange`]) and
    ///   every primitive index it lists is `< primitive_count`
    ///   ([`BvhError::PrimitiveOutOfRange`]);
    /// - no node is reached twice ([`BvhError::Cycle`]): the visits are bounded by
    ///   `nodes.len()`, a root-to-node path must not repeat a node, and the leaves reached may
    ///   list at most `primitive_indices.len()` slots. (Without a visited set, a subtree shared
    ///   by two parents can only slip through if nodes *and* primitive slots are left
    ///   unreachable; traversal is memory-safe and bounded then too, it just visits the shared
    ///   leaves twice.)
    /// - no node deeper than [`MAX_TRAVERSAL_DEPTH`] ([`BvhError::TooDeep`]), so traversal
    ///   never overflows its stack;
    /// - no NaN box coordinate ([`BvhError::NanBox`]) and every child box inside its parent's
    ///   ([`BvhError::BoxNotNested`]), so traversal finds every primitive whose leaf box
    ///   bounds it.
    ///
    /// Nodes need not be ordered (obvhs's reinsertion moves children before parents); nodes
    /// not reachable from the root are ignored. An empty `nodes` is an empty scene: `Ok`.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh, Bvh, BvhError, BvhNode, BuildQuality}, Vec3};
    /// let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y], [Vec3::Z, Vec3::ONE, Vec3::Y]];
    /// let owned = build_bvh(&tris, &[], BuildQuality::Fast);
    /// assert_eq!(owned.as_bvh().validate(2), Ok(()));
    /// assert_eq!(owned.as_bvh().validate(1), Err(BvhError::PrimitiveOutOfRange));
    /// // A root whose children would be nodes 1 and 2 of a one-node array:
    /// let bad = [BvhNode::inner(Vec3::ZERO, Vec3::ONE, 1)];
    /// assert_eq!(Bvh::new(&bad, &[]).validate(0), Err(BvhError::ChildOutOfRange));
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn validate(&self, primitive_count: usize) -> Result<(), BvhError> {
        if self.nodes.is_empty() {
            return Ok(());
        }
        // Pending second children with their depth; path[d] = the node at depth d on the
        // current root-to-node path.
        let mut stack = [(0u32, 0usize); MAX_TRAVERSAL_DEPTH];
        let mut len = 0usize;
        let mut path = [0u32; MAX_TRAVERSAL_DEPTH + 1];
        let mut visits = 0usize;
        let mut slots = 0usize;
        let (mut current, mut depth) = (0u32, 0usize);
        loop {
            visits += 1;
            if visits > self.nodes.len() {
                return Err(BvhError::Cycle);
            }
            if let Some(p) = path.get_mut(depth) {
                *p = current;
            }
            let node = self
                .nodes
                .get(current as usize)
                .ok_or(BvhError::ChildOutOfRange)?;
            if node.has_nan_box() {
                return Err(BvhError::NanBox);
            }
            if node.is_leaf() {
                let prims = self.leaf_prims(node)?;
                slots = slots.saturating_add(prims.len());
                if slots > self.primitive_indices.len() {
                    return Err(BvhError::Cycle);
                }
                if prims.iter().any(|&p| p as usize >= primitive_count) {
                    return Err(BvhError::PrimitiveOutOfRange);
                }
            } else {
                let a = node.first_index;
                let b = a.checked_add(1).ok_or(BvhError::ChildOutOfRange)?;
                let child_a = self
                    .nodes
                    .get(a as usize)
                    .ok_or(BvhError::ChildOutOfRange)?;
                let child_b = self
                    .nodes
                    .get(b as usize)
                    .ok_or(BvhError::ChildOutOfRange)?;
                if !nested(child_a, node) || !nested(child_b, node) {
                    return Err(BvhError::BoxNotNested);
                }
                if depth >= MAX_TRAVERSAL_DEPTH {
                    // Children would be too deep. A repeated node on the way here (or a child
                    // that is an ancestor) means the depth comes from a cycle.
                    let on_path = path.get(..=depth).unwrap_or(&path);
                    if has_repeat(on_path) || on_path.contains(&a) || on_path.contains(&b) {
                        return Err(BvhError::Cycle);
                    }
                    return Err(BvhError::TooDeep);
                }
                // Stack entries have strictly increasing depths 1..=depth, so len <= depth < MAX.
                let slot = stack.get_mut(len).ok_or(BvhError::StackOverflow)?;
                *slot = (b, depth + 1);
                len += 1;
                current = a;
                depth += 1;
                continue;
            }
            let Some(new_len) = len.checked_sub(1) else {
                return Ok(());
            };
            len = new_len;
            let Some(&(node, d)) = stack.get(len) else {
                return Ok(());
            };
            current = node;
            depth = d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::{inv_dir, ray_aabb};
    use core::hint::black_box;
    use glam::Vec3;

    /// Calls the no-panic-annotated kernel functions on opaque input, so the
    /// `--cfg whitted_no_panic` build has to prove them.
    #[test]
    fn kernel_functions_run_on_opaque_input() {
        let nodes = black_box([
            BvhNode::inner(Vec3::ZERO, Vec3::ONE, 1),
            BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 1),
            BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 1, 1),
        ]);
        let idx = black_box([0u32, 1]);
        let bvh = Bvh::new(&nodes, &idx);
        assert_eq!(bvh.validate(black_box(2)), Ok(()));
        assert_eq!(
            bvh.validate(black_box(1)),
            Err(BvhError::PrimitiveOutOfRange)
        );
        let inv = inv_dir(black_box(Vec3::new(0.0, 0.0, -1.0)));
        let t = ray_aabb(
            black_box(Vec3::new(0.5, 0.5, 3.0)),
            inv,
            0.0,
            f32::INFINITY,
            Vec3::ZERO,
            Vec3::ONE,
        );
        assert_eq!(t, Some(2.0));
    }
}
