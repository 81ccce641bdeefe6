use glam::Vec3;

/// The fixed number of entries of the traversal stack, and so the deepest node
/// depth (root = depth 0) that [`Bvh::validate`](crate::bvh::Bvh::validate) accepts.
///
/// Traversal descends into the nearer child and pushes the farther one, so the stack holds at
/// most one entry per level: a tree whose nodes all have depth `<= MAX_TRAVERSAL_DEPTH` never
/// overflows it. obvhs's PLOC builds of ordinary scenes are far shallower (a few dozen levels).
///
/// ```
/// assert_eq!(whitted::bvh::MAX_TRAVERSAL_DEPTH, 64);
/// ```
pub const MAX_TRAVERSAL_DEPTH: usize = 64;

/// One node of a binary BVH in obvhs's `Bvh2Node` layout (48 bytes, 16-byte aligned).
///
/// - `min`, `max`: the box corners as 16-byte lanes `x, y, z, pad` (obvhs's `Vec3A`); the pad
///   lane is ignored.
/// - `prim_count == 0`: an inner node whose children are `nodes[first_index]` and
///   `nodes[first_index + 1]`.
/// - `prim_count > 0`: a leaf holding the primitives
///   `primitive_indices[first_index .. first_index + prim_count]`.
/// - `meta1`, `meta2`: free words, ignored by traversal.
///
/// With feature `obvhs`, `&[obvhs::bvh2::node::Bvh2Node]` casts to `&[BvhNode]` without
/// copying (the layout is asserted at compile time, see [`OwnedBvh`](crate::bvh::OwnedBvh)).
///
/// ```
/// use whitted::{bvh::BvhNode, Vec3};
/// assert_eq!(core::mem::size_of::<BvhNode>(), 48);
/// assert_eq!(core::mem::align_of::<BvhNode>(), 16);
/// let leaf = BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 2);
/// assert!(leaf.is_leaf());
/// assert_eq!(leaf.max, [1.0, 1.0, 1.0, 0.0]);
/// ```
#[repr(C, align(16))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "obvhs", derive(bytemuck::Pod, bytemuck::Zeroable))]
pub struct BvhNode {
    /// Box minimum corner: `x, y, z, pad`.
    pub min: [f32; 4],
    /// Box maximum corner: `x, y, z, pad`.
    pub max: [f32; 4],
    /// 0 for an inner node, otherwise the number of primitives in this leaf.
    pub prim_count: u32,
    /// Inner node: index of the first child. Leaf: index of the first entry in
    /// `primitive_indices`.
    pub first_index: u32,
    /// Free word (obvhs `meta1`), ignored.
    pub meta1: u32,
    /// Free word (obvhs `meta2`), ignored.
    pub meta2: u32,
}

impl BvhNode {
    /// A leaf over `primitive_indices[first_index .. first_index + prim_count]`.
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// let n = BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 4, 3);
    /// assert_eq!((n.first_index, n.prim_count), (4, 3));
    /// ```
    #[inline]
    pub const fn leaf(min: Vec3, max: Vec3, first_index: u32, prim_count: u32) -> Self {
        Self {
            min: [min.x, min.y, min.z, 0.0],
            max: [max.x, max.y, max.z, 0.0],
            prim_count,
            first_index,
            meta1: 0,
            meta2: 0,
        }
    }

    /// An inner node whose children are `nodes[first_child]` and `nodes[first_child + 1]`.
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// let n = BvhNode::inner(Vec3::ZERO, Vec3::ONE, 1);
    /// assert!(!n.is_leaf());
    /// assert_eq!(n.first_index, 1);
    /// ```
    #[inline]
    pub const fn inner(min: Vec3, max: Vec3, first_child: u32) -> Self {
        Self::leaf(min, max, first_child, 0)
    }

    /// True for a leaf (`prim_count > 0`).
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// assert!(BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 1).is_leaf());
    /// assert!(!BvhNode::default().is_leaf());
    /// ```
    #[inline]
    pub const fn is_leaf(&self) -> bool {
        self.prim_count != 0
    }

    /// The box minimum corner (pad lane dropped).
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// let n = BvhNode::leaf(Vec3::new(1.0, 2.0, 3.0), Vec3::splat(4.0), 0, 1);
    /// assert_eq!(n.aabb_min(), Vec3::new(1.0, 2.0, 3.0));
    /// ```
    #[inline]
    pub const fn aabb_min(&self) -> Vec3 {
        let [x, y, z, _] = self.min;
        Vec3::new(x, y, z)
    }

    /// The box maximum corner (pad lane dropped).
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// let n = BvhNode::leaf(Vec3::ZERO, Vec3::new(4.0, 5.0, 6.0), 0, 1);
    /// assert_eq!(n.aabb_max(), Vec3::new(4.0, 5.0, 6.0));
    /// ```
    #[inline]
    pub const fn aabb_max(&self) -> Vec3 {
        let [x, y, z, _] = self.max;
        Vec3::new(x, y, z)
    }

    /// True if a box coordinate (x, y or z of `min` or `max`) is NaN.
    ///
    /// ```
    /// # use whitted::{bvh::BvhNode, Vec3};
    /// let mut n = BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 1);
    /// assert!(!n.has_nan_box());
    /// n.max[3] = f32::NAN; // the pad lane does not count
    /// assert!(!n.has_nan_box());
    /// n.min[1] = f32::NAN;
    /// assert!(n.has_nan_box());
    /// ```
    #[inline]
    pub const fn has_nan_box(&self) -> bool {
        let [a, b, c, _] = self.min;
        let [d, e, f, _] = self.max;
        a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() || e.is_nan() || f.is_nan()
    }
}

/// Why a BVH was rejected by [`Bvh::validate`](crate::bvh::Bvh::validate) or why a traversal
/// stopped. Discriminants are stable (the C layer may expose them as status codes).
///
/// ```
/// use whitted::bvh::BvhError;
/// assert_eq!(BvhError::Cycle as u32, 4);
/// assert_eq!(BvhError::TooDeep.to_string(), "BVH deeper than the traversal stack (64 levels)");
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BvhError {
    /// An inner node's `first_index + 1` is not a valid index into `nodes`.
    ChildOutOfRange = 1,
    /// A leaf's range `first_index .. first_index + prim_count` runs past the end of
    /// `primitive_indices` (this includes obvhs's "invalid node" flag, the top bit of
    /// `prim_count`).
    LeafOutOfRange = 2,
    /// An entry of `primitive_indices` reached from a leaf is `>= primitive_count`.
    PrimitiveOutOfRange = 3,
    /// A node is reached twice: a cycle, a self-loop or a shared subtree. Detected when the
    /// number of node visits exceeds `nodes.len()`, when a root-to-node path repeats a node, or
    /// when the leaves reached list more primitives than `primitive_indices` holds.
    Cycle = 4,
    /// A node deeper than [`MAX_TRAVERSAL_DEPTH`] (the root has depth 0).
    TooDeep = 5,
    /// A traversal needed more than [`MAX_TRAVERSAL_DEPTH`] stack entries. Only an
    /// unvalidated BVH can cause this; no node is ever dropped silently.
    StackOverflow = 6,
    /// A node's box has a NaN coordinate.
    NanBox = 7,
    /// A child's box is not inside its parent's box, so traversal could miss its primitives.
    BoxNotNested = 8,
}

impl core::fmt::Display for BvhError {
    /// ```
    /// assert_eq!(whitted::bvh::BvhError::NanBox.to_string(), "BVH node box has a NaN coordinate");
    /// ```
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::ChildOutOfRange => "BVH child index out of range",
            Self::LeafOutOfRange => "BVH leaf range runs past primitive_indices",
            Self::PrimitiveOutOfRange => "BVH primitive index out of range",
            Self::Cycle => "BVH node reached twice (cycle or shared subtree)",
            Self::TooDeep => "BVH deeper than the traversal stack (64 levels)",
            Self::StackOverflow => "BVH traversal stack overflow",
            Self::NanBox => "BVH node box has a NaN coordinate",
            Self::BoxNotNested => "BVH child box not inside its parent box",
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for BvhError {}
