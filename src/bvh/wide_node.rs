//! The node of whitted's own wide BVHs (8 or 4 children), converted once on the host from a
//! binary one.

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

/// The number of children of a [`Bvh4Node`], and the number of slots (lanes) of a leaf block
/// ([`Triangle4`](crate::Triangle4)) in both 4- and 8-wide BVHs.
///
/// ```
/// assert_eq!(whitted::bvh::BVH4_WIDTH, 4);
/// ```
pub const BVH4_WIDTH: usize = 4;

/// One node of a `W`-wide BVH (`W` = 4: [`Bvh4Node`], 128 bytes; `W` = 8: [`Bvh8Node`], 256
/// bytes; 64-byte aligned): the boxes of its `W` children in structure-of-arrays lanes, so that
/// `W / 4` four-lane slab tests (SSE2 on x86-64, NEON on aarch64, scalar elsewhere; the same
/// IEEE operations everywhere) test them all. Traversal supports `W` = 4 and 8.
///
/// For child `i`:
/// - `min[axis][i]`, `max[axis][i]`: its box (`axis` 0, 1, 2 = x, y, z);
/// - `count[i] == 0`, `child[i] != EMPTY_CHILD`: an inner node, `nodes[child[i]]`;
/// - `count[i] > 0`: a leaf over the slots `primitive_indices[child[i] .. child[i] + count[i]]`;
/// - `count[i] == 0`, `child[i] == EMPTY_CHILD`: no child ([`EMPTY_CHILD`]); its box must be
///   the inverted infinite box of [`WideNode::EMPTY`] (`+inf` minima, `-inf` maxima), which no
///   ray enters, so traversal needs no separate mask of used children.
///
/// The root is `nodes[0]`; the scene's bounds are the union of its children's boxes.
///
/// ```
/// use whitted::bvh::{Bvh4Node, Bvh8Node, EMPTY_CHILD};
/// assert_eq!(core::mem::size_of::<Bvh4Node>(), 128);
/// assert_eq!(core::mem::size_of::<Bvh8Node>(), 256);
/// assert_eq!(core::mem::align_of::<Bvh4Node>(), 64);
/// let n = Bvh4Node::EMPTY;
/// assert_eq!(n.child, [EMPTY_CHILD; 4]);
/// assert!(n.is_empty(0));
/// ```
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WideNode<const W: usize> {
    /// Box minimum corners: `min[axis][child]`.
    pub min: [[f32; W]; 3],
    /// Box maximum corners: `max[axis][child]`.
    pub max: [[f32; W]; 3],
    /// Inner child: its node index. Leaf child: its first slot. Empty: [`EMPTY_CHILD`].
    pub child: [u32; W],
    /// 0 for an inner or empty child, otherwise the leaf's number of slots.
    pub count: [u32; W],
}

/// A row of [`WideNode::rows`] (`0..8`) as the byte offset of its first lane in a
/// `WideNode<W>`, for [`WideNode::row_at`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RowOffset<const W: usize>(usize);

impl<const W: usize> RowOffset<W> {
    /// Row `row & 7`.
    #[inline(always)]
    pub(crate) const fn new(row: usize) -> Self {
        Self((row & 7) * core::mem::size_of::<[f32; W]>())
    }
}

/// The node of a 4-wide BVH ([`Bvh4`](crate::bvh::Bvh4)): [`WideNode`] with four children.
///
/// ```
/// assert_eq!(whitted::bvh::Bvh4Node::EMPTY.child.len(), 4);
/// ```
pub type Bvh4Node = WideNode<4>;

/// The node of an 8-wide BVH ([`Bvh8`](crate::bvh::Bvh8)): [`WideNode`] with eight children.
///
/// ```
/// assert_eq!(whitted::bvh::Bvh8Node::EMPTY.child.len(), 8);
/// ```
pub type Bvh8Node = WideNode<8>;

impl<const W: usize> Default for WideNode<W> {
    /// [`WideNode::EMPTY`].
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert_eq!(Bvh4Node::default(), Bvh4Node::EMPTY);
    /// ```
    fn default() -> Self {
        Self::EMPTY
    }
}

impl<const W: usize> WideNode<W> {
    /// The node as eight rows of `W` lanes: `min` x, y, z (rows 0-2), `max` x, y, z (rows
    /// 3-5), then `child` and `count` as f32 bit patterns (rows 6, 7). The slab test picks a
    /// ray's entry and exit planes as row numbers chosen once per ray, which costs an address
    /// offset per plane instead of a select.
    #[inline(always)]
    pub(crate) fn rows(&self) -> &[[f32; W]; 8] {
        const {
            assert!(core::mem::size_of::<Self>() == 8 * 4 * W);
            assert!(core::mem::offset_of!(Self, max) == 3 * 4 * W);
            assert!(core::mem::offset_of!(Self, child) == 6 * 4 * W);
        };
        // SAFETY: `Self` is `repr(C)`: six `[f32; W]` rows and two `[u32; W]` rows, with no
        // padding (asserted above: the size is exactly eight rows of 4-byte lanes), so it is
        // valid for reads as `[[f32; W]; 8]` (align 4 <= 64); every bit pattern is a valid f32,
        // and the borrow keeps `self` immutable for the result's lifetime.
        unsafe { &*(self as *const Self).cast::<[[f32; W]; 8]>() }
    }

    /// Row `row` of [`WideNode::rows`], addressed by its byte offset (one address addition
    /// per plane in the slab test, no multiplication).
    #[inline(always)]
    pub(crate) fn row_at(&self, row: RowOffset<W>) -> &[f32; W] {
        // SAFETY: `row.0` is `r * size_of::<[f32; W]>()` for some `r < 8` (`RowOffset::new`),
        // so the `[f32; W]` there lies inside the eight rows of `rows()` (same layout, same
        // borrow), aligned (4-byte lanes, offset a multiple of 4).
        unsafe {
            &*(self.rows() as *const [[f32; W]; 8])
                .cast::<u8>()
                .add(row.0)
                .cast::<[f32; W]>()
        }
    }

    /// A node with no children (inverted boxes: `+inf` minima, `-inf` maxima).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert_eq!(Bvh4Node::EMPTY.min[0][0], f32::INFINITY);
    /// ```
    pub const EMPTY: Self = Self {
        min: [[f32::INFINITY; W]; 3],
        max: [[f32::NEG_INFINITY; W]; 3],
        child: [EMPTY_CHILD; W],
        count: [0; W],
    };

    /// True if child `i` is empty (or `i >= W`).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// assert!(Bvh4Node::EMPTY.is_empty(3));
    /// assert!(Bvh4Node::EMPTY.is_empty(9));
    /// ```
    #[inline]
    pub const fn is_empty(&self, i: usize) -> bool {
        if i >= W {
            return true;
        }
        self.count[i] == 0 && self.child[i] == EMPTY_CHILD
    }

    /// Sets child `i` (ignored for `i >= W`) to the box `lo..hi` with `child` and `count` as
    /// described on [`WideNode`].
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
        if i >= W {
            return;
        }
        for axis in 0..3 {
            self.min[axis][i] = lo[axis];
            self.max[axis][i] = hi[axis];
        }
        self.child[i] = child;
        self.count[i] = count;
    }

    /// The box of child `i` as `(min, max)` (`i >= W`: an inverted box).
    ///
    /// ```
    /// # use whitted::bvh::Bvh4Node;
    /// let mut n = Bvh4Node::EMPTY;
    /// n.set_child(2, [1.0; 3], [2.0; 3], 0, 1);
    /// assert_eq!(n.child_box(2), ([1.0; 3], [2.0; 3]));
    /// ```
    #[inline]
    pub const fn child_box(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        if i >= W {
            return ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        }
        (
            [self.min[0][i], self.min[1][i], self.min[2][i]],
            [self.max[0][i], self.max[1][i], self.max[2][i]],
        )
    }
}
