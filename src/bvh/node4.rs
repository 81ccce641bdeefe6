//! The node of whitted's own 4-wide BVH, converted once on the host from a binary one.

/// A child slot of a [`Bvh4Node`] that holds nothing (`child[i] == EMPTY_CHILD`,
/// `count[i] == 0`, and the inverted infinite box of [`Bvh4Node::EMPTY`]).
///
/// ```
/// assert_eq!(whitted::bvh::EMPTY_CHILD, u32::MAX);
/// ```
pub const EMPTY_CHILD: u32 = u32::MAX;

/// A primitive slot of a 4-wide BVH's `primitive_indices` that names no primitive (the padding
/// that makes every leaf a whole number of 4-lane blocks); traversal skips it.
///
/// ```
/// assert_eq!(whitted::bvh::EMPTY_SLOT, u32::MAX);
/// ```
pub const EMPTY_SLOT: u32 = u32::MAX;

/// The number of children of a [`Bvh4Node`].
///
/// ```
/// assert_eq!(whitted::bvh::BVH4_WIDTH, 4);
/// ```
pub const BVH4_WIDTH: usize = 4;

/// One node of a 4-wide BVH (128 bytes, 64-byte aligned): the boxes of its four children in
/// structure-of-arrays lanes, so that one 4-lane slab test (SSE2 on x86-64, NEON on aarch64,
/// scalar elsewhere; the same IEEE operations everywhere) tests all four.
///
/// For child `i`:
/// - `min[axis][i]`, `max[axis][i]`: its box (`axis` 0, 1, 2 = x, y, z);
/// - `count[i] == 0`, `child[i] != EMPTY_CHILD`: an inner node, `nodes[child[i]]`;
/// - `count[i] > 0`: a leaf over the slots `primitive_indices[child[i] .. child[i] + count[i]]`;
/// - `count[i] == 0`, `child[i] == EMPTY_CHILD`: no child ([`EMPTY_CHILD`]); its box must be
///   the inverted infinite box of [`Bvh4Node::EMPTY`] (`+inf` minima, `-inf` maxima), which no
///   ray enters, so traversal needs no separate mask of used children.
///
/// The root is `nodes[0]`; the scene's bounds are the union of its children's boxes.
///
/// ```
/// use whitted::bvh::{Bvh4Node, EMPTY_CHILD};
/// assert_eq!(core::mem::size_of::<Bvh4Node>(), 128);
/// assert_eq!(core::mem::align_of::<Bvh4Node>(), 64);
/// let n = Bvh4Node::EMPTY;
/// assert_eq!(n.child, [EMPTY_CHILD; 4]);
/// assert!(n.is_empty(0));
/// ```
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "obvhs", derive(bytemuck::Pod, bytemuck::Zeroable))]
pub struct Bvh4Node {
    /// Box minimum corners: `min[axis][child]`.
    pub min: [[f32; 4]; 3],
    /// Box maximum corners: `max[axis][child]`.
    pub max: [[f32; 4]; 3],
    /// Inner child: its node index. Leaf child: its first slot. Empty: [`EMPTY_CHILD`].
    pub child: [u32; 4],
    /// 0 for an inner or empty child, otherwise the leaf's number of slots.
    pub count: [u32; 4],
}

impl Default for Bvh4Node {
    /// [`Bvh4Node::EMPTY`].
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert_eq!(Bvh4Node::default(), Bvh4Node::EMPTY);
    /// ```
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Bvh4Node {
    /// A node with four empty children (inverted boxes: `+inf` minima, `-inf` maxima).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert_eq!(Bvh4Node::EMPTY.min[0][0], f32::INFINITY);
    /// ```
    pub const EMPTY: Self = Self {
        min: [[f32::INFINITY; 4]; 3],
        max: [[f32::NEG_INFINITY; 4]; 3],
        child: [EMPTY_CHILD; 4],
        count: [0; 4],
    };

    /// True if child `i` is empty (or `i >= 4`).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert!(Bvh4Node::EMPTY.is_empty(3));
    /// assert!(Bvh4Node::EMPTY.is_empty(9));
    /// ```
    #[inline]
    pub const fn is_empty(&self, i: usize) -> bool {
        if i >= BVH4_WIDTH {
            return true;
        }
        self.count[i] == 0 && self.child[i] == EMPTY_CHILD
    }

    /// Sets child `i` (ignored for `i >= 4`) to the box `lo..hi` with `child` and `count` as
    /// described on [`Bvh4Node`].
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// let mut n = Bvh4Node::EMPTY;
    /// n.set_child(1, [0.0; 3], [1.0, 2.0, 3.0], 8, 4);
    /// assert_eq!((n.max[1][1], n.child[1], n.count[1]), (2.0, 8, 4));
    /// assert!(!n.is_empty(1));
    /// ```
    #[inline]
    pub fn set_child(&mut self, i: usize, lo: [f32; 3], hi: [f32; 3], child: u32, count: u32) {
        if i >= BVH4_WIDTH {
            return;
        }
        for axis in 0..3 {
            self.min[axis][i] = lo[axis];
            self.max[axis][i] = hi[axis];
        }
        self.child[i] = child;
        self.count[i] = count;
    }

    /// The box of child `i` as `(min, max)` (`i >= 4`: an inverted box).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// let mut n = Bvh4Node::EMPTY;
    /// n.set_child(2, [1.0; 3], [2.0; 3], 0, 1);
    /// assert_eq!(n.child_box(2), ([1.0; 3], [2.0; 3]));
    /// ```
    #[inline]
    pub const fn child_box(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        if i >= BVH4_WIDTH {
            return ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        }
        (
            [self.min[0][i], self.min[1][i], self.min[2][i]],
            [self.max[0][i], self.max[1][i], self.max[2][i]],
        )
    }
}
