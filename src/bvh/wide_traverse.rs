//! Traversal of whitted's wide BVHs: the per-ray slab test over `W / 4` lane groups, the
//! front-to-back walk with its fixed stack, and the triangle-block queries.

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::aabb::inv_dir4;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::aabb::pads_products;
use super::aabb::{far_reciprocal, inv_dir, SLAB_FAR_SCALE, SLAB_FAR_SCALE_NEG};
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::lanes::avx::{Avx, F8};
use super::lanes::{Lanes, F4};
use super::node::{BvhError, MAX_TRAVERSAL_DEPTH};
use super::traverse::{closest_step, far_bound, widen_min};
use super::wide_node::{RowOffset, WideNode, EMPTY_CHILD, EMPTY_SLOT};
use crate::geometry::Deferred;
use crate::{Hit, Ray, Triangle4, WatertightRay};

/// The fixed number of entries of the 4-wide traversal stack: every inner node visited pushes
/// at most three of its children, and the pending entries are siblings of the nodes on the
/// current root-to-node path, so a tree whose inner nodes have depth `<=`
/// [`MAX_TRAVERSAL_DEPTH`] (the root has depth 0) needs at most
/// `3 * (MAX_TRAVERSAL_DEPTH + 1)` entries (12 bytes each).
///
/// ```
/// assert_eq!(whitted::bvh::BVH4_STACK_SIZE, 3 * (whitted::bvh::MAX_TRAVERSAL_DEPTH + 1));
/// ```
pub const BVH4_STACK_SIZE: usize = wide_stack_size(4);

/// The same bound for the 8-wide walk (seven pushes per visit): `7 * (MAX_TRAVERSAL_DEPTH + 1)`
/// entries.
///
/// ```
/// assert_eq!(whitted::bvh::BVH8_STACK_SIZE, 7 * (whitted::bvh::MAX_TRAVERSAL_DEPTH + 1));
/// ```
pub const BVH8_STACK_SIZE: usize = wide_stack_size(8);

/// A borrowed `W`-wide BVH ([`WideNode`]s and their leaf slots), as
/// [`OwnedWideBvh`](crate::bvh::OwnedWideBvh) converts it once on the host from a binary BVH:
/// [`Bvh4`] (`W` = 4) or [`Bvh8`] (`W` = 8).
///
/// Same contract as the binary [`Bvh`](crate::bvh::Bvh): the queries hand the caller the
/// original primitive ids stored in `primitive_indices` (slots equal to [`EMPTY_SLOT`] are
/// padding and skipped), return the same nearest hit as a brute-force loop would (same
/// conservative box test, same [`PRUNE_MARGIN`](crate::bvh::PRUNE_MARGIN)), and stay bounded,
/// allocation-free and panic-free on any input, reporting a malformed BVH as a [`BvhError`].
///
/// ```
/// use whitted::bvh::{Bvh4, Bvh4Node};
/// let mut root = Bvh4Node::EMPTY;
/// root.set_child(0, [0.0; 3], [1.0; 3], 0, 1); // one leaf over slot 0
/// let nodes = [root];
/// let bvh = Bvh4::new(&nodes, &[0]);
/// assert_eq!(bvh.validate(1), Ok(()));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct WideBvh<'a, const W: usize> {
    /// The nodes; `nodes[0]` is the root.
    pub nodes: &'a [WideNode<W>],
    /// Leaf slots to original primitive ids ([`EMPTY_SLOT`] for padding).
    pub primitive_indices: &'a [u32],
}

/// A borrowed 4-wide BVH: [`WideBvh`] over [`Bvh4Node`](crate::bvh::Bvh4Node)s.
///
/// ```
/// let bvh = whitted::bvh::Bvh4::new(&[], &[]);
/// assert!(bvh.nodes.is_empty());
/// ```
pub type Bvh4<'a> = WideBvh<'a, 4>;

/// A borrowed 8-wide BVH: [`WideBvh`] over [`Bvh8Node`](crate::bvh::Bvh8Node)s, as
/// [`OwnedBvh8`](crate::bvh::OwnedBvh8) converts it. The same queries as [`Bvh4`]: each node
/// visit runs two 4-lane slab tests, for half the tree depth. On x86 CPUs with AVX2 (detected
/// at run time, once) every query runs a build of the walk for AVX2 that tests all eight
/// lanes at once: the same IEEE operations per lane, so the same results to the bit.
///
/// ```
/// use whitted::bvh::{Bvh8, Bvh8Node};
/// let mut root = Bvh8Node::EMPTY;
/// root.set_child(6, [0.0; 3], [1.0; 3], 0, 4);
/// let nodes = [root];
/// assert_eq!(Bvh8::new(&nodes, &[0; 4]).validate(1), Ok(()));
/// ```
pub type Bvh8<'a> = WideBvh<'a, 8>;

/// One entry of the traversal stack: a child reference (as in [`Bvh4Node`]) and its box
/// entry distance.
#[derive(Clone, Copy)]
pub(super) struct Pending {
    pub(super) child: u32,
    pub(super) count: u32,
    /// The entry distance (closest-hit walks); packet walks keep their rays' mask here, as
    /// its bits ([`f32::from_bits`]).
    pub(super) t_entry: f32,
}

pub(super) const NO_PENDING: Pending = Pending {
    child: EMPTY_CHILD,
    count: 0,
    t_entry: 0.0,
};

/// The traversal stack of a [`WideBvh`] walk, `N` entries of 12 bytes: make one per thread or
/// batch and reuse it across rays ([`WideBvh::visit_leaves_with`],
/// [`WideBvh::closest_triangle_with`], [`WideBvh::occluded_triangles_with`]), so that no ray
/// pays for initialising it. Any `N` is memory-safe (a walk that needs more entries stops with
/// [`BvhError::StackOverflow`]); [`Bvh4Stack`] and [`Bvh8Stack`] are always enough for a
/// validated tree of their width.
///
/// ```
/// let stack = whitted::bvh::Bvh4Stack::new();
/// assert_eq!(core::mem::size_of_val(&stack), 12 * whitted::bvh::BVH4_STACK_SIZE);
/// ```
#[derive(Clone)]
pub struct WideStack<const N: usize> {
    pub(super) entries: [Pending; N],
}

/// The stack of a 4-wide walk ([`BVH4_STACK_SIZE`] entries, 2.3 KB).
///
/// ```
/// let _ = whitted::bvh::Bvh4Stack::new();
/// ```
pub type Bvh4Stack = WideStack<BVH4_STACK_SIZE>;

/// The stack of an 8-wide walk ([`BVH8_STACK_SIZE`] entries, 5.3 KB).
///
/// ```
/// let _ = whitted::bvh::Bvh8Stack::new();
/// ```
pub type Bvh8Stack = WideStack<BVH8_STACK_SIZE>;

impl<const N: usize> WideStack<N> {
    /// An empty stack.
    ///
    /// ```
    /// let _ = whitted::bvh::Bvh4Stack::new();
    /// ```
    #[inline]
    pub const fn new() -> Self {
        Self {
            entries: [NO_PENDING; N],
        }
    }
}

impl<const N: usize> Default for WideStack<N> {
    /// [`WideStack::new`].
    ///
    /// ```
    /// let _ = whitted::bvh::Bvh4Stack::default();
    /// ```
    fn default() -> Self {
        Self::new()
    }
}

/// The per-ray part of the wide slab test: origin, `1 / d`, the entry and exit planes per
/// axis, each axis splatted across a group of lanes `L` ([`F4`]; [`F8`] in [`SlabRay8`]).
#[derive(Clone, Copy)]
pub(crate) struct SlabRay<L, const W: usize> {
    /// The origin negated: a plane's distance is `(row + (-o)) · inv`, the same IEEE result
    /// as `(row - o) · inv` (IEEE 754 defines `x - y` as `x + (-y)`), but an addition can
    /// take the node row straight from memory as its second operand, which a subtraction
    /// of the origin cannot: six loads fewer per node (docs/performance.md, phase 12).
    neg_origin: [L; 3],
    inv: [L; 3],
    /// The far planes' reciprocal ([`far_reciprocal`]: `1 / d` grown by [`SLAB_FAR_SCALE`]
    /// when `t_min >= 0`).
    inv_far: [L; 3],
    /// True if the far distances are padded after the product (`t_min < 0`, the rare case).
    pad_products: bool,
    /// Per axis: the node row ([`WideNode::rows`]) of the entry plane (the box minimum, or the
    /// maximum when `1 / d` is negative) and of the exit plane, as byte offsets in a node of
    /// width `W`.
    entry: [RowOffset<W>; 3],
    exit: [RowOffset<W>; 3],
    /// `t_min` widened by [`PRUNE_MARGIN`](crate::bvh::PRUNE_MARGIN).
    t_min: L,
}

/// The four-lane slab test (SSE2, NEON or scalar), for every width and CPU.
type SlabRay4<const W: usize> = SlabRay<F4, W>;

impl<const W: usize> SlabRay4<W> {
    #[inline(always)]
    fn new(ray: &Ray) -> Self {
        SlabRay::with(ray, F4::splat)
    }
}

/// The per-ray scalars of a [`SlabRay`]: `1 / d`, the entry and exit rows, the widened
/// `t_min`, the far planes' reciprocal and whether far distances are padded after the product.
#[derive(Clone, Copy)]
struct SlabScalars<const W: usize> {
    inv: glam::Vec3,
    entry: [RowOffset<W>; 3],
    exit: [RowOffset<W>; 3],
    t_min: f32,
    inv_far: glam::Vec3,
    pad_products: bool,
}

impl<const W: usize> SlabScalars<W> {
    /// The scalars of any valid `ray`.
    #[inline(always)]
    fn new(ray: &Ray) -> Self {
        let inv = inv_dir(ray.dir);
        let (entry, exit) = planes(inv);
        let (entry, exit) = (entry.map(RowOffset::new), exit.map(RowOffset::new));
        let t_min = widen_min(ray.t_min);
        let (inv_far, pad_products) = far_reciprocal(inv, t_min);
        Self {
            inv,
            entry,
            exit,
            t_min,
            inv_far,
            pad_products,
        }
    }

    /// [`SlabScalars::new`] for a ray that [`SlabRay8::takes`] (`t_min >= 0` once widened):
    /// the same values to the bit (test `slab_scalars_ahead_are_the_general_ones`), with
    /// fewer instructions: the rows from a table by octant, and no selects on the signs of
    /// `t_min` (`widen_min` of `t >= 0` is `t · (1 − PRUNE_MARGIN)`: for `±0` both give `±0`).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    fn ahead(ray: &Ray) -> Self {
        let inv4 = inv_dir4(ray.dir);
        let inv = inv4.into();
        let (entry, exit) = OctantRows::<W>::of(octant(inv4));
        Self {
            inv,
            entry,
            exit,
            t_min: ray.t_min * (1.0 - crate::bvh::PRUNE_MARGIN),
            inv_far: inv * SLAB_FAR_SCALE,
            pad_products: false,
        }
    }
}

/// The octant of `1 / d` (`inv4`, [`inv_dir4`]'s `Vec3A`, whose fourth lane is not read): bit
/// `a` set when its component on axis `a` has its sign bit set (`-0.0` included), the index
/// of [`OctantRows::TABLE`]. One sign-mask instruction (`MOVMSKPS`) and a mask, where three
/// scalar sign tests took 13 instructions (bunny diffuse rays, callgrind).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[inline(always)]
fn octant(inv4: glam::Vec3A) -> usize {
    inv4.is_negative_bitmask() as usize
}

/// The entry and exit rows of [`planes`] for each ray octant (bit `a` set when `1 / d` has
/// its sign bit set on axis `a`), as byte offsets in a node of width `W`.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
struct OctantRows<const W: usize>;

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl<const W: usize> OctantRows<W> {
    const TABLE: [PacketRows<W>; 8] = {
        let mut table = [PacketRows {
            entry: [RowOffset::new(0); 3],
            exit: [RowOffset::new(0); 3],
        }; 8];
        let mut octant = 0;
        while octant < 8 {
            let (nx, ny, nz) = (3 * (octant & 1), 3 * ((octant >> 1) & 1), 3 * (octant >> 2));
            table[octant] = PacketRows {
                entry: [
                    RowOffset::new(nx),
                    RowOffset::new(1 + ny),
                    RowOffset::new(2 + nz),
                ],
                exit: [
                    RowOffset::new(3 - nx),
                    RowOffset::new(4 - ny),
                    RowOffset::new(5 - nz),
                ],
            };
            octant += 1;
        }
        table
    };

    /// The entry and exit rows of `octant` (an index of [`OctantRows::TABLE`]; `0`'s for any
    /// other value, which [`octant`] never gives).
    #[inline(always)]
    fn of(octant: usize) -> ([RowOffset<W>; 3], [RowOffset<W>; 3]) {
        let rows = Self::TABLE.get(octant).copied().unwrap_or(Self::TABLE[0]);
        (rows.entry, rows.exit)
    }
}

impl<L: Lanes, const W: usize> SlabRay<L, W> {
    /// The test for `ray`, its lanes made by `splat`.
    #[inline(always)]
    fn with(ray: &Ray, splat: impl Fn(f32) -> L) -> Self {
        Self::from_scalars(ray, SlabScalars::new(ray), splat)
    }

    /// The test for `ray` from its scalars `s` ([`SlabScalars`]), its lanes made by `splat`.
    #[inline(always)]
    fn from_scalars(ray: &Ray, s: SlabScalars<W>, splat: impl Fn(f32) -> L) -> Self {
        let SlabScalars {
            inv,
            entry,
            exit,
            t_min,
            inv_far,
            pad_products,
        } = s;
        let o = ray.origin;
        Self {
            neg_origin: [splat(-o.x), splat(-o.y), splat(-o.z)],
            inv: [splat(inv.x), splat(inv.y), splat(inv.z)],
            inv_far: [splat(inv_far.x), splat(inv_far.y), splat(inv_far.z)],
            pad_products,
            entry,
            exit,
            t_min: splat(t_min),
        }
    }

    /// The children's boxes against the segment `(t_min, t_max)` whose padded far end is
    /// `t_far` ([`far_bound`]`(t_max)`): lane `i` decides exactly as
    /// `ray_aabb(origin, inv, t_min, widen_max(t_max), box_i)` and returns its entry distance
    /// (test `slab_ray4_matches_ray_aabb_bit_for_bit`). Returns the bitmask of boxes hit and
    /// the entry distances.
    ///
    /// For `t_min >= 0` the far distances are computed with the padded reciprocal, as in
    /// `ray_aabb`, so the box test has no padding step of its own. Otherwise `ray_aabb` pads
    /// every far distance and takes the minimum with the padded `t_max`; here the minimum is
    /// taken first and padded once. The padding is monotone (`x <= y` implies
    /// `pad(x) <= pad(y)` after rounding), so `pad(min) == min(pad)` and the decisions are the
    /// same; a NaN slab distance constrains nothing in both (it fails every comparison), and
    /// the running bounds are never NaN (`t_min`, `t_far` are not). That pad is
    /// `max(t·(1+2γ), t·(1−2γ))`: the first for `t > 0`, the second otherwise (equal for zeros
    /// and infinities), which is `pad_far` without a select.
    ///
    /// The entry and exit planes are node rows chosen once per ray ([`WideNode::rows`]), so
    /// no branch or select depends on the ray's direction.
    ///
    /// A `W`-wide node is tested as `W / L::LANES` independent groups of lanes (`W` must be a
    /// multiple of 4, at most 32, checked at compile time, and of `L::LANES`, which
    /// [`SlabRay8`] checks).
    ///
    /// `PAD = false` is for a ray made with `pad_products` false (`t_min >= 0`), which then
    /// skips its test per node: the test is the same, one branch shorter.
    #[inline(always)]
    fn test_groups<const PAD: bool>(&self, node: &WideNode<W>, t_far: f32) -> (u32, [f32; W]) {
        const { assert!(W.is_multiple_of(4) && W > 0 && W <= 32) };
        let mut mask = 0u32;
        let mut t_entry = [0.0f32; W];
        for group in 0..W / L::LANES {
            let start = L::LANES * group;
            let (t0, t1) = self.group::<PAD>(node, start, t_far);
            mask |= t0.le_bits(t1) << start;
            t0.store_to(&mut t_entry, start);
        }
        (mask, t_entry)
    }

    /// The group of children `start .. start + L::LANES` of [`SlabRay::test_groups`]: their
    /// entry and exit distances `(t0, t1)`; a box is hit where `t0 <= t1`.
    #[inline(always)]
    fn group<const PAD: bool>(&self, node: &WideNode<W>, start: usize, t_far: f32) -> (L, L) {
        let pad_products = PAD && self.pad_products;
        let t_start = if pad_products { f32::INFINITY } else { t_far };
        let mut t0 = self.t_min;
        let mut t1 = self.t_min.splat_as(t_start);
        for axis in 0..3 {
            let (Some(o), Some(inv), Some(inv_far), Some(&entry), Some(&exit)) = (
                self.neg_origin.get(axis),
                self.inv.get(axis),
                self.inv_far.get(axis),
                self.entry.get(axis),
                self.exit.get(axis),
            ) else {
                continue;
            };
            let (Some(entry), Some(exit)) = (
                o.load_from(node.row_at(entry), start),
                o.load_from(node.row_at(exit), start),
            ) else {
                continue;
            };
            let near = entry.plus(*o).times(*inv);
            let far = exit.plus(*o).times(*inv_far);
            t0 = near.max_or_b(t0);
            t1 = far.min_or_b(t1);
        }
        if pad_products {
            t1 = t1
                .times(t1.splat_as(SLAB_FAR_SCALE))
                .max_or_b(t1.times(t1.splat_as(SLAB_FAR_SCALE_NEG)))
                .min_or_b(t1.splat_as(t_far));
        }
        (t0, t1)
    }
}

/// The per-ray slab test of a `W`-wide walk: [`SlabRay4`] (four-lane groups: SSE2, NEON or
/// scalar) or, on x86 CPUs with AVX2, [`SlabRay8`] (eight-lane groups). Both decide every lane
/// exactly as [`ray_aabb`](crate::bvh::ray_aabb) does and return the same entry bits.
pub(crate) trait SlabTest<const W: usize>: Copy {
    /// The bitmask of the children's boxes the segment `(t_min, t_max)` (padded far end
    /// `t_far`, [`far_bound`]`(t_max)`) overlaps, and their entry distances.
    fn test(&self, node: &WideNode<W>, t_far: f32) -> (u32, [f32; W]);

    /// The instruction set the walk with this test runs in.
    fn isa(&self) -> Isa;
}

impl<const W: usize> SlabTest<W> for SlabRay4<W> {
    #[inline(always)]
    fn test(&self, node: &WideNode<W>, t_far: f32) -> (u32, [f32; W]) {
        self.test_groups::<true>(node, t_far)
    }

    #[inline(always)]
    fn isa(&self) -> Isa {
        Isa::Baseline
    }
}

/// The slab test in groups of eight lanes (AVX), for widths that are multiples of 8: the same
/// operations in the same order on each lane as [`SlabRay4`], so the same decisions and entry
/// bits.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[derive(Clone, Copy)]
pub(crate) struct SlabRay8<const W: usize> {
    wide: SlabRay<F8, W>,
    /// The four-lane test, for widths that are not a multiple of 8 (the dispatch never makes
    /// a `SlabRay8` for them; for the others this is never read, and optimised away).
    quad: SlabRay4<W>,
    avx: Avx,
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl<const W: usize> SlabRay8<W> {
    /// The 8-lane test of `ray`, which must be one that [`SlabRay8::takes`]. It skips the
    /// per-node test of the rare case it does not take (`t_min < 0`, which pads every far
    /// distance after its product: the four-lane walk does it, with the same bits).
    #[inline(always)]
    pub(crate) fn new(avx: Avx, ray: &Ray) -> Self {
        let wide = SlabRay::from_scalars(ray, SlabScalars::ahead(ray), |x| F8::splat(avx, x));
        debug_assert!(
            !wide.pad_products,
            "SlabRay8 is for segments from t_min >= 0"
        );
        Self {
            wide,
            quad: SlabRay4::new(ray),
            avx,
        }
    }

    /// True if the 8-lane test can take `ray`: its segment starts at `t_min >= 0` (once
    /// widened), so its far distances are padded through the reciprocal
    /// ([`far_reciprocal`]), never after the product.
    #[inline(always)]
    pub(crate) fn takes(ray: &Ray) -> bool {
        !pads_products(widen_min(ray.t_min))
    }
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl<const W: usize> SlabTest<W> for SlabRay8<W> {
    /// [`SlabRay::test_groups`] on groups of eight lanes (of four for a width that is not a
    /// multiple of 8).
    #[inline(always)]
    fn test(&self, node: &WideNode<W>, t_far: f32) -> (u32, [f32; W]) {
        if !W.is_multiple_of(8) {
            return self.quad.test_groups::<true>(node, t_far);
        }
        self.wide.test_groups::<false>(node, t_far)
    }

    #[inline(always)]
    fn isa(&self) -> Isa {
        Isa::Avx(self.avx)
    }
}

/// One ray of a packet walk ([`crate::bvh::WidePacketStack`]): the per-ray values of the
/// 8-lane slab test, each already in all eight lanes, so that a node test reads them from
/// memory as operands (a packet's rays cannot all stay in registers) and a packet's set-up
/// writes only its own rays. The same values as [`SlabRay8::new`] makes (`pad_products` is
/// false: packet walks take only rays that [`SlabRay8::takes`]).
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(super) struct PacketRay {
    neg_origin: [[f32; 8]; 3],
    inv: [[f32; 8]; 3],
    inv_far: [[f32; 8]; 3],
    t_min: [f32; 8],
    /// The ray's octant ([`OctantRows::TABLE`]'s index): rays of one octant share their
    /// entry and exit rows, and a packet walk takes one octant at a time.
    pub(super) octant: usize,
    /// [`far_bound`] of the ray's `t_max` (occlusion walks never shrink it).
    pub(super) t_far: f32,
}

/// The node rows of an octant ([`OctantRows::TABLE`], [`PacketRay::rows`]).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[derive(Clone, Copy)]
pub(super) struct PacketRows<const W: usize> {
    entry: [RowOffset<W>; 3],
    exit: [RowOffset<W>; 3],
}

impl PacketRay {
    /// A ray that is never read (the scratch's initial value).
    pub(super) const UNUSED: Self = Self {
        neg_origin: [[0.0; 8]; 3],
        inv: [[0.0; 8]; 3],
        inv_far: [[0.0; 8]; 3],
        t_min: [0.0; 8],
        octant: 0,
        t_far: 0.0,
    };

    /// The values of `SlabRay8::<W>::new(ray)`, for a valid `ray` that [`SlabRay8::takes`].
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(super) fn new<const W: usize>(ray: &Ray) -> Self {
        let s = SlabScalars::<W>::ahead(ray);
        let o = ray.origin;
        Self {
            neg_origin: [[-o.x; 8], [-o.y; 8], [-o.z; 8]],
            inv: [[s.inv.x; 8], [s.inv.y; 8], [s.inv.z; 8]],
            inv_far: [[s.inv_far.x; 8], [s.inv_far.y; 8], [s.inv_far.z; 8]],
            t_min: [s.t_min; 8],
            octant: octant(inv_dir4(ray.dir)),
            t_far: far_bound(ray.t_max),
        }
    }

    /// The entry and exit rows of this ray's octant (in a static table), which every ray of
    /// an occlusion packet walk shares ([`PacketRay::test`]).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(super) fn rows<const W: usize>(&self) -> &'static PacketRows<W> {
        // `octant` is below 8 (`octant()`'s three bits): the mask spares the check.
        let table: &'static [PacketRows<W>; 8] = &OctantRows::<W>::TABLE;
        &table[self.octant & 7]
    }

    /// The bitmask of `node`'s children whose boxes this ray's segment overlaps: exactly
    /// `SlabRay8::<W>::new(ray).test(node, t_far).0` (the same operations on the same
    /// values), for `rows` = [`PacketRay::rows`] (read once per walk, not once per test)
    /// and `W` a multiple of 8.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(super) fn test<const W: usize>(
        &self,
        avx: Avx,
        node: &WideNode<W>,
        rows: &PacketRows<W>,
    ) -> u32 {
        self.slab::<W>(avx, rows)
            .test_groups::<false>(node, self.t_far)
            .0
    }

    /// The first eight children of `node` (all of an 8-wide node's) against the segment whose
    /// padded far end is `t_far` (a closest-hit walk's, which shrinks): their entry and exit
    /// distances `(t0, t1)`, a box hit where `t0 <= t1`, exactly `SlabRay8::<W>::new(ray)`'s
    /// (its `test(node, t_far)` is the mask of `t0 <= t1` and the entries `t0`).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(super) fn test_lanes<const W: usize>(
        &self,
        avx: Avx,
        node: &WideNode<W>,
        rows: &PacketRows<W>,
        t_far: f32,
    ) -> (F8, F8) {
        self.slab::<W>(avx, rows).group::<false>(node, 0, t_far)
    }

    /// The 8-lane slab test of this ray with `rows`.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    fn slab<const W: usize>(&self, avx: Avx, rows: &PacketRows<W>) -> SlabRay<F8, W> {
        let PacketRows { entry, exit } = *rows;
        let lanes = |rows: &[[f32; 8]; 3]| rows.each_ref().map(|r| F8::load(avx, r));
        SlabRay::<F8, W> {
            neg_origin: lanes(&self.neg_origin),
            inv: lanes(&self.inv),
            inv_far: lanes(&self.inv_far),
            pad_products: false,
            entry,
            exit,
            t_min: F8::load(avx, &self.t_min),
        }
    }
}

/// The instruction set a walk runs in ([`SlabTest::isa`]), for the set-up it makes of its
/// leaf visitor ([`WideBvh::walk_prepared`]'s `prepare`).
#[derive(Clone, Copy)]
pub(crate) enum Isa {
    /// The target's baseline: SSE2, NEON or scalar.
    Baseline,
    /// AVX, AVX2, BMI1 and BMI2, which the token proves.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    Avx(Avx),
}

impl Isa {
    /// [`WatertightRay::new`], compiled for this instruction set (see [`watertight_setup`]).
    #[inline(always)]
    pub(crate) fn watertight(self, ray: &Ray) -> WatertightRay {
        match self {
            Isa::Baseline => WatertightRay::new(ray),
            // SAFETY: the token proves AVX, AVX2, BMI1 and BMI2.
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Avx(avx) => unsafe { watertight_avx(avx, ray) },
        }
    }
}

/// [`WatertightRay::new`] for a query outside the walk (the occlusion query's set-up, made
/// before it), compiled for AVX2 when the CPU has it: the VEX encoding's three-operand
/// instructions spare about ten register copies of the SSE2 build. Called from the AVX walk
/// ([`Isa::watertight`], the closest-hit query's set-up), that build also needs no
/// `VZEROUPPER` before the call. The same IEEE operations, so the same bits (no FMA: only
/// `avx`, `avx2` and the integer `bmi1` and `bmi2` are enabled). Bench rays, callgrind:
/// 0.8-1.1 % fewer instructions on shadow rays, 0.6-1.0 % on closest-hit rays
/// (docs/performance.md, phase 13).
#[inline(always)]
fn watertight_setup(ray: &Ray) -> WatertightRay {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    if let Some(avx) = Avx::detect() {
        // SAFETY: `detect` found AVX, AVX2, BMI1 and BMI2 on this CPU.
        return unsafe { watertight_avx(avx, ray) };
    }
    WatertightRay::new(ray)
}

/// [`WatertightRay::new`] compiled for AVX2 (see [`watertight_setup`]); the token proves the
/// CPU has AVX, AVX2, BMI1 and BMI2, which the build enables.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx,avx2,bmi1,bmi2")]
#[inline(never)]
fn watertight_avx(_: Avx, ray: &Ray) -> WatertightRay {
    WatertightRay::setup(ray)
}

/// The per-ray set-up of a walk's leaf visitor ([`WideBvh::walk_prepared`]), made after the
/// root's box test; a walk goes on only if it is usable.
pub(crate) trait Prepared {
    /// False ends the walk with `Ok(false)` (for a [`WatertightRay`]: the ray is invalid).
    fn usable(&self) -> bool;
}

impl Prepared for () {
    #[inline(always)]
    fn usable(&self) -> bool {
        true
    }
}

/// Whether the ray is valid ([`Ray::is_valid`]): the set-up of the queries that need no other.
#[derive(Clone, Copy)]
pub(crate) struct Valid(pub(crate) bool);

impl Prepared for Valid {
    #[inline(always)]
    fn usable(&self) -> bool {
        self.0
    }
}

impl Prepared for WatertightRay {
    #[inline(always)]
    fn usable(&self) -> bool {
        self.valid
    }
}

/// Per axis, the node rows ([`WideNode::rows`]) of a ray's entry and exit planes: the box
/// minimum and maximum, swapped where `1 / d` is negative (`-0.0` included, as `ray_aabb`).
#[inline(always)]
fn planes(inv: glam::Vec3) -> ([usize; 3], [usize; 3]) {
    let neg = |x: f32| 3 * usize::from(x.is_sign_negative());
    let (nx, ny, nz) = (neg(inv.x), neg(inv.y), neg(inv.z));
    ([nx, 1 + ny, 2 + nz], [3 - nx, 4 - ny, 5 - nz])
}

/// A child slot index `i` of a `W`-wide node reduced into `0..W` without a branch when `W`
/// is a power of two (`i & (W - 1)`; the walks only pass `i < W`, so it is `i` itself), so
/// that reading the slot needs no bounds check.
#[inline(always)]
pub(super) const fn slot_index<const W: usize>(i: u32) -> usize {
    if W.is_power_of_two() {
        i as usize & (W - 1)
    } else {
        i as usize
    }
}

/// The stack entries a walk over a validated `W`-wide tree can need: every visit pushes at
/// most `W - 1` children, and the pending entries are siblings of the nodes on the current
/// path, whose depth [`WideBvh::validate`] bounds by [`MAX_TRAVERSAL_DEPTH`]:
/// `(W - 1) * (MAX_TRAVERSAL_DEPTH + 1)`, which defines [`BVH4_STACK_SIZE`] and
/// [`BVH8_STACK_SIZE`].
///
/// ```
/// use whitted::bvh::{wide_stack_size, BVH4_STACK_SIZE, BVH8_STACK_SIZE};
/// assert_eq!((wide_stack_size(4), wide_stack_size(8)), (BVH4_STACK_SIZE, BVH8_STACK_SIZE));
/// ```
pub const fn wide_stack_size(width: usize) -> usize {
    width.saturating_sub(1) * (MAX_TRAVERSAL_DEPTH + 1)
}

/// `stack[i]`: checked (past the end is [`BvhError::StackOverflow`]) unless `TRUSTED`.
///
/// # Safety
/// If `TRUSTED`, `i < N`.
#[inline(always)]
pub(super) unsafe fn slot<const TRUSTED: bool, const N: usize>(
    stack: &mut [Pending; N],
    i: usize,
) -> Result<&mut Pending, BvhError> {
    if TRUSTED {
        // SAFETY: the caller's contract.
        Ok(unsafe { stack.get_unchecked_mut(i) })
    } else {
        stack.get_mut(i).ok_or(BvhError::StackOverflow)
    }
}

/// `stack[base..=last]`, checked unless `TRUSTED`.
///
/// # Safety
/// If `TRUSTED`, `base <= last < N`.
#[inline(always)]
unsafe fn segment<const TRUSTED: bool, const N: usize>(
    stack: &mut [Pending; N],
    base: usize,
    last: usize,
) -> Result<&mut [Pending], BvhError> {
    if TRUSTED {
        // SAFETY: the caller's contract.
        Ok(unsafe { stack.get_unchecked_mut(base..=last) })
    } else {
        stack.get_mut(base..=last).ok_or(BvhError::StackOverflow)
    }
}

/// The ending of a deferred closest-hit query ([`WideBvh::closest_deferred_in_blocks`]):
/// `Ok(None)` without a candidate, else the primitive id and hit of the nearest candidate
/// `$best` on `$ray`, or `$redo` if the ending rejects it. That is a non-finite point (a
/// degenerate triangle is never a candidate), which may have hidden a farther hit; `$redo` is
/// the query finishing every candidate at once, exactly as the block's sequential test does.
/// A macro, so that each query has it written out: a function taking the redo as a closure
/// cost the watertight queries 0.3-0.6 % more instructions, one returning an `Option` for the
/// caller to redo 2.2 % (docs/performance.md, phase 15).
macro_rules! finish_deferred {
    ($best:expr, $ray:expr, $redo:expr) => {{
        let Some((block, d)) = $best else {
            return Ok(None);
        };
        match d.finish(block, $ray) {
            Some(hit) => Ok(Some((
                block.ids.get(d.lane).copied().unwrap_or(EMPTY_SLOT),
                hit,
            ))),
            None => $redo,
        }
    }};
}

impl<'a, const W: usize> WideBvh<'a, W> {
    /// Borrows `nodes` and `primitive_indices` (no check: see [`WideBvh::validate`]).
    ///
    /// ```
    /// use whitted::bvh::Bvh4;
    /// assert_eq!(Bvh4::new(&[], &[]).validate(0), Ok(()));
    /// ```
    #[inline]
    pub const fn new(nodes: &'a [WideNode<W>], primitive_indices: &'a [u32]) -> Self {
        Self {
            nodes,
            primitive_indices,
        }
    }

    /// Front-to-back walk over the leaves whose boxes the segment `(ray.t_min, t_max)`
    /// overlaps, where `t_max` starts at `ray.t_max` and `on_leaf(first_slot, slot_count,
    /// &mut t_max)` may shrink it. Stops with `Ok(true)` as soon as `on_leaf` returns true.
    ///
    /// The children of a node are visited nearest entry first (ties: lower child index
    /// first); a pending child whose entry lies beyond the shrunk `t_max` is dropped. Bounded
    /// on any input: at most `nodes.len()` inner-node visits (then [`BvhError::Cycle`]), a
    /// fixed stack of [`BVH4_STACK_SIZE`] or [`BVH8_STACK_SIZE`] entries by the width (then [`BvhError::StackOverflow`]), every
    /// index checked. `Ok(false)` for an empty BVH or an invalid ray ([`Ray::is_valid`]).
    ///
    /// This makes a fresh stack ([`Bvh4Stack`], 2.3 KB to initialise, or [`Bvh8Stack`],
    /// 5.3 KB, by the width); a loop over many rays should make one and call
    /// [`WideBvh::visit_leaves_with`].
    ///
    /// ```
    /// use whitted::{bvh::{Bvh4, Bvh4Node}, Ray, Vec3};
    /// let mut root = Bvh4Node::EMPTY;
    /// root.set_child(0, [0.0, 0.0, -5.0], [1.0, 1.0, -4.0], 4, 4); // farther leaf
    /// root.set_child(3, [0.0, 0.0, -2.0], [1.0, 1.0, -1.0], 0, 4); // nearer leaf
    /// let nodes = [root];
    /// let bvh = Bvh4::new(&nodes, &[0; 8]);
    /// let mut order = Vec::new();
    /// let ray = Ray::new(Vec3::new(0.5, 0.5, 0.0), -Vec3::Z);
    /// let r = bvh.visit_leaves(&ray, |first, count, _| { order.push((first, count)); false });
    /// assert_eq!((r, order), (Ok(false), vec![(0, 4), (4, 4)]));
    /// ```
    #[inline]
    pub fn visit_leaves<F: FnMut(u32, u32, &mut f32) -> bool>(
        &self,
        ray: &Ray,
        mut on_leaf: F,
    ) -> Result<bool, BvhError> {
        self.walk_fresh::<true, _>(ray, |first, count, t_max| Ok(on_leaf(first, count, t_max)))
    }

    /// [`WideBvh::walk`] on a fresh stack of the size this width needs: [`Bvh4Stack`] up to 4
    /// children, [`Bvh8Stack`] above (the branch is decided at compile time).
    #[inline(always)]
    fn walk_fresh<const ORDERED: bool, F: FnMut(u32, u32, &mut f32) -> Result<bool, BvhError>>(
        &self,
        ray: &Ray,
        on_leaf: F,
    ) -> Result<bool, BvhError> {
        if W <= 4 {
            self.walk::<ORDERED, BVH4_STACK_SIZE, F>(&mut Bvh4Stack::new(), ray, on_leaf)
        } else {
            self.walk::<ORDERED, BVH8_STACK_SIZE, F>(&mut Bvh8Stack::new(), ray, on_leaf)
        }
    }

    /// [`Bvh4::visit_leaves`] on a caller-owned stack (its contents on entry do not matter).
    ///
    /// ```
    /// use whitted::{bvh::{Bvh4, Bvh4Node, Bvh4Stack}, Ray, Vec3};
    /// let mut root = Bvh4Node::EMPTY;
    /// root.set_child(0, [0.0; 3], [1.0; 3], 0, 4);
    /// let nodes = [root];
    /// let bvh = Bvh4::new(&nodes, &[0; 4]);
    /// let mut stack = Bvh4Stack::new();
    /// for x in [0.5, 2.0] {
    ///     let ray = Ray::new(Vec3::new(x, 0.5, 3.0), -Vec3::Z);
    ///     let hit = bvh.visit_leaves_with(&mut stack, &ray, |_, _, _| true);
    ///     assert_eq!(hit, Ok(x < 1.0));
    /// }
    /// ```
    #[inline(always)]
    pub fn visit_leaves_with<const N: usize, F: FnMut(u32, u32, &mut f32) -> bool>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        mut on_leaf: F,
    ) -> Result<bool, BvhError> {
        self.walk::<true, N, _>(stack, ray, |first, count, t_max| {
            Ok(on_leaf(first, count, t_max))
        })
    }

    /// The walk behind [`Bvh4::visit_leaves_with`], whose `on_leaf` may fail: its error ends
    /// the walk and is returned (a leaf whose range is malformed, say). `ORDERED == false`
    /// (occlusion queries, which stop at any blocker and never shrink `t_max`) skips sorting
    /// the children by entry distance: it visits a node's hit children in slot order, depth
    /// first (the order `OwnedWideBvh::order_for_occlusion` chooses, in the trees whitted
    /// builds), keeping one stack entry per node for them (the node and a mask of the
    /// children left); it does not drop
    /// pending children when `on_leaf` shrinks `t_max` either (the boxes of their children
    /// are still tested against the shrunk segment).
    ///
    /// On x86 CPUs with AVX2 (detected at run time, once), a walk over nodes whose width is a
    /// multiple of 8 of a ray whose segment starts at `t_min >= 0` runs a build of the walk,
    /// `on_leaf` included, compiled for AVX2, with the 8-lane slab test ([`SlabRay8`]);
    /// elsewhere it runs the four-lane slab test
    /// ([`SlabRay4`]: SSE2, NEON or scalar). Both make the same IEEE operations per lane, so
    /// the same decisions to the bit.
    #[inline(always)]
    pub(crate) fn walk<
        const ORDERED: bool,
        const N: usize,
        F: FnMut(u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        on_leaf: F,
    ) -> Result<bool, BvhError> {
        if !ray.is_valid() {
            return Ok(false);
        }
        // SAFETY: not trusted: every index is checked.
        unsafe { self.walk_valid::<ORDERED, false, N, F>(stack, ray, on_leaf) }
    }

    /// [`WideBvh::walk`] for a ray the caller has found valid ([`Ray::is_valid`]). Untrusted,
    /// an invalid ray here is not memory-unsafe (every index is still checked, the walk still
    /// bounded), but which leaves it visits is unspecified.
    ///
    /// `TRUSTED` drops the checks that [`WideBvh::validate`] has made once for the whole tree
    /// (node indices, the cycle budget, the stack's capacity; see [`ValidWideBvh`]).
    ///
    /// # Safety
    /// If `TRUSTED`: `self` passed [`WideBvh::validate`], `ray` is valid, and `N` is at least
    /// [`wide_stack_size`]`(W)`.
    #[inline(always)]
    unsafe fn walk_valid<
        const ORDERED: bool,
        const TRUSTED: bool,
        const N: usize,
        F: FnMut(u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        mut on_leaf: F,
    ) -> Result<bool, BvhError> {
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_prepared::<ORDERED, TRUSTED, N, (), _>(
                stack,
                ray,
                |_| (),
                |(), first, count, t_max| on_leaf(first, count, t_max),
            )
        }
    }

    /// [`WideBvh::walk_valid`] with a per-ray set-up of the leaf visitor: the value `p` of
    /// `prepare()` goes to every `on_leaf(&p, ..)`; one that is not [`Prepared::usable`] ends
    /// the walk with `Ok(false)`. In closest-hit walks (`ORDERED`) `prepare` runs after the
    /// root's box test, and only if a child of the root was hit: the closest-hit block query
    /// makes its [`WatertightRay`] there, which also says whether the ray is valid, so a ray
    /// that misses every child of the root costs no watertight set-up (half of the bench's
    /// bunny primary rays). Occlusion walks run it first.
    ///
    /// # Safety
    /// If `TRUSTED`: `self` passed [`WideBvh::validate`], `ray` is valid whenever `prepare`
    /// returns a usable value (the root's box test before it only reads the root), and `N`
    /// is at least [`wide_stack_size`]`(W)`.
    #[inline(always)]
    unsafe fn walk_prepared<
        const ORDERED: bool,
        const TRUSTED: bool,
        const N: usize,
        P: Prepared,
        F: FnMut(&P, u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        prepare: impl FnOnce(Isa) -> P,
        on_leaf: F,
    ) -> Result<bool, BvhError> {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if W.is_multiple_of(8) && SlabRay8::<W>::takes(ray) {
            if let Some(avx) = Avx::detect() {
                // SAFETY: `detect` found AVX, AVX2, BMI1 and BMI2 on this CPU; the rest is the
                // caller's contract.
                return unsafe {
                    self.walk_avx::<ORDERED, TRUSTED, N, P, F>(avx, stack, ray, prepare, on_leaf)
                };
            }
        }
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_slab::<ORDERED, TRUSTED, N, _, P, F>(
                stack,
                ray,
                SlabRay4::new(ray),
                prepare,
                on_leaf,
            )
        }
    }

    /// [`WideBvh::walk`] with the four-lane slab test on every CPU ([`SlabRay4`]: SSE2, NEON
    /// or scalar), for the tests that compare it with the dispatched walk.
    #[cfg(test)]
    pub(crate) fn walk_portable<
        const ORDERED: bool,
        const N: usize,
        F: FnMut(u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        mut on_leaf: F,
    ) -> Result<bool, BvhError> {
        if !ray.is_valid() {
            return Ok(false);
        }
        // SAFETY: not trusted: every index is checked.
        unsafe {
            self.walk_slab::<ORDERED, false, N, _, (), _>(
                stack,
                ray,
                SlabRay4::new(ray),
                |_| (),
                |(), first, count, t_max| on_leaf(first, count, t_max),
            )
        }
    }

    /// [`WideBvh::walk_prepared`] compiled for AVX2, with the 8-lane slab test.
    ///
    /// # Safety
    /// [`WideBvh::walk_prepared`]'s.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2")]
    unsafe fn walk_avx<
        const ORDERED: bool,
        const TRUSTED: bool,
        const N: usize,
        P: Prepared,
        F: FnMut(&P, u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        avx: Avx,
        stack: &mut WideStack<N>,
        ray: &Ray,
        prepare: impl FnOnce(Isa) -> P,
        on_leaf: F,
    ) -> Result<bool, BvhError> {
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_slab::<ORDERED, TRUSTED, N, _, P, F>(
                stack,
                ray,
                SlabRay8::new(avx, ray),
                prepare,
                on_leaf,
            )
        }
    }

    /// [`WideBvh::walk_prepared`] with the slab test `slab` (made from `ray`).
    ///
    /// # Safety
    /// [`WideBvh::walk_prepared`]'s.
    #[inline(always)]
    unsafe fn walk_slab<
        const ORDERED: bool,
        const TRUSTED: bool,
        const N: usize,
        S: SlabTest<W>,
        P: Prepared,
        F: FnMut(&P, u32, u32, &mut f32) -> Result<bool, BvhError>,
    >(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        slab: S,
        prepare: impl FnOnce(Isa) -> P,
        mut on_leaf: F,
    ) -> Result<bool, BvhError> {
        let Some(root) = self.nodes.first() else {
            return Ok(false);
        };
        let stack = &mut stack.entries;
        let mut t_max = ray.t_max;
        // The padded far bound of the stack pops and the box tests.
        let mut t_far = far_bound(t_max);
        let mut len = 0usize;
        let mut budget = self.nodes.len();
        // The root node itself has no box: its children are tested on its visit. Closest-hit
        // walks visit it before the loop, so that `prepare` runs only for a ray that enters
        // one of them (half of the bench's bunny primary rays do not). Occlusion walks, whose
        // rays nearly all enter the root (and whose queries make their set-up before the
        // walk), visit it in the loop as any other node.
        let (p, mut child, mut count) = if ORDERED {
            budget -= 1; // the root's visit (`nodes` is not empty)
            let (hits, t_entry) = slab.test(root, t_far);
            if hits == 0 {
                return Ok(false);
            }
            let p = prepare(slab.isa());
            if !p.usable() {
                return Ok(false);
            }
            // SAFETY: the caller's contract (the ray is valid now that `prepare` gave a
            // usable value).
            let (child, count, pushed) =
                unsafe { Self::descend::<TRUSTED, N>(root, hits, &t_entry, stack, 0) }?;
            len = pushed;
            (p, child, count)
        } else {
            let p = prepare(slab.isa());
            if !p.usable() {
                return Ok(false);
            }
            (p, 0u32, 0u32)
        };
        loop {
            if count != 0 {
                let before = t_max;
                if on_leaf(&p, child, count, &mut t_max)? {
                    return Ok(true);
                }
                if t_max.to_bits() != before.to_bits() {
                    t_far = far_bound(t_max);
                }
            } else {
                let index = child;
                let node = if TRUSTED {
                    // SAFETY: `child` is the root (`nodes` is not empty) or an inner child of
                    // a node, reached because the valid ray entered its box, which no valid
                    // ray does for an empty child's inverted infinite box; a validated tree's
                    // inner children index `nodes`. Its structure bounds the walk as the
                    // budget does (`validate` visited every node this walk can reach).
                    unsafe { self.nodes.get_unchecked(child as usize) }
                } else {
                    let node = self
                        .nodes
                        .get(child as usize)
                        .ok_or(BvhError::ChildOutOfRange)?;
                    if budget == 0 {
                        return Err(BvhError::Cycle);
                    }
                    budget -= 1;
                    node
                };
                // Empty children have inverted infinite boxes, which no valid ray enters
                // (validate checks it; untrusted, an empty child entered anyway is
                // ChildOutOfRange at its fetch above).
                let (hits, t_entry) = slab.test(node, t_far);
                if hits != 0 {
                    if !ORDERED {
                        // Occlusion: slot order; descend into the first and push the rest as
                        // one entry, this node and the mask of its children still to visit
                        // (the pop takes them lowest slot first). Inline here, not through
                        // `descend`: that cost the bench's shadow rays 10-17 % in time for
                        // the same instructions (phase 9).
                        let first = slot_index::<W>(hits.trailing_zeros());
                        let rest = hits & (hits - 1);
                        if rest != 0 {
                            // The entry's `t_entry` is not read by occlusion pops, so it is
                            // left as it was.
                            // SAFETY: if trusted, a validated tree's depth bound keeps
                            // `len < wide_stack_size(W) <= N` (see `wide_stack_size`).
                            let entry = unsafe { slot::<TRUSTED, N>(stack, len) }?;
                            (entry.child, entry.count) = (index, rest);
                            len += 1;
                        }
                        child = node.child.get(first).copied().unwrap_or(EMPTY_CHILD);
                        count = node.count.get(first).copied().unwrap_or(0);
                        continue;
                    }
                    // SAFETY: the caller's contract.
                    (child, count, len) =
                        unsafe { Self::descend::<TRUSTED, N>(node, hits, &t_entry, stack, len) }?;
                    continue;
                }
            }
            if !ORDERED {
                // Take the lowest pending child of the node on top (slot order, which
                // `OwnedWideBvh::order_for_occlusion` makes the RTSAH order), and drop the
                // entry once it has none left. An entry's mask is never empty (it is pushed
                // with a child left and dropped with its last); the mask's bits are child
                // slots (`< W`).
                let Some(top) = len.checked_sub(1) else {
                    return Ok(false);
                };
                let p = if TRUSTED {
                    // SAFETY: `top < len <= N`: every push went through `slot`, which kept
                    // `len < N` before it (the caller's contract, if trusted).
                    unsafe { stack.get_unchecked_mut(top) }
                } else {
                    let Some(p) = stack.get_mut(top) else {
                        return Ok(false);
                    };
                    p
                };
                let (index, mask) = (p.child, p.count);
                let i = mask.trailing_zeros();
                let rest = mask & mask.wrapping_sub(1);
                p.count = rest;
                if rest == 0 {
                    len = top;
                }
                let node = if TRUSTED {
                    // SAFETY: `index` is a node this walk has visited (fetched above).
                    unsafe { self.nodes.get_unchecked(index as usize) }
                } else {
                    self.nodes
                        .get(index as usize)
                        .ok_or(BvhError::ChildOutOfRange)?
                };
                let i = slot_index::<W>(i);
                child = node.child.get(i).copied().unwrap_or(EMPTY_CHILD);
                count = node.count.get(i).copied().unwrap_or(0);
                continue;
            }
            // Pop the nearest pending child still in front of the (possibly shrunk) t_max.
            loop {
                let Some(new_len) = len.checked_sub(1) else {
                    return Ok(false);
                };
                len = new_len;
                let Some(p) = stack.get(len) else {
                    return Ok(false);
                };
                if p.t_entry <= t_far {
                    (child, count) = (p.child, p.count);
                    break;
                }
            }
        }
    }

    /// Descends from a node of a closest-hit walk whose box test hit the children in `hits`
    /// (not empty), with their entry distances `t_entry`: takes the nearest child and pushes
    /// the others onto `stack[len..]` so that they pop nearest first (ties: the lower index
    /// first); returns the child to visit now (with its slot count, 0 for an inner node) and
    /// the new length.
    ///
    /// # Safety
    /// If `TRUSTED`: the pushes stay below `N`, which a validated tree's depth bound gives
    /// (see `wide_stack_size`).
    #[inline(always)]
    unsafe fn descend<const TRUSTED: bool, const N: usize>(
        node: &WideNode<W>,
        hits: u32,
        t_entry: &[f32; W],
        stack: &mut [Pending; N],
        mut len: usize,
    ) -> Result<(u32, u32, usize), BvhError> {
        let at = |i: usize| Pending {
            child: node.child.get(i).copied().unwrap_or(EMPTY_CHILD),
            count: node.count.get(i).copied().unwrap_or(0),
            t_entry: t_entry.get(i).copied().unwrap_or(f32::INFINITY),
        };
        let first = hits.trailing_zeros() as usize;
        let rest = hits & (hits - 1);
        if rest == 0 {
            // One child hit: descend, nothing to push.
            let p = at(first);
            return Ok((p.child, p.count, len));
        }
        if rest & (rest - 1) == 0 {
            // Exactly two children hit (the commonest case after one): descend
            // into the nearer, push the other (ties: the lower index first).
            let (a, b) = (at(first), at(rest.trailing_zeros() as usize));
            let (near, far) = if b.t_entry < a.t_entry {
                (b, a)
            } else {
                (a, b)
            };
            // SAFETY (here and below): if trusted, the caller's contract keeps the pushes
            // below `N`.
            *unsafe { slot::<TRUSTED, N>(stack, len) }? = far;
            len += 1;
            return Ok((near.child, near.count, len));
        }
        // Three or more children hit: keep the nearest in hand and insert the others
        // into the top of the stack, farthest deepest, so that they pop nearest
        // first (ties: lower child index first). Children arrive in index order,
        // so a newcomer goes below every pending sibling with `t_entry <=` its
        // own; a nearest that a newcomer displaces goes on top (every pending
        // sibling is at least as far, and any equal one has a higher index).
        let base = len;
        let mut near = at(first);
        let mut more = rest;
        while more != 0 {
            let mut p = at(more.trailing_zeros() as usize);
            more &= more - 1;
            if p.t_entry < near.t_entry {
                core::mem::swap(&mut p, &mut near);
                // SAFETY: as above.
                *unsafe { slot::<TRUSTED, N>(stack, len) }? = p;
            } else {
                // SAFETY: as above (`base <= len`).
                let seg = unsafe { segment::<TRUSTED, N>(stack, base, len) }?;
                let mut k = seg.len() - 1;
                while let Some(&prev) = k.checked_sub(1).and_then(|j| seg.get(j)) {
                    if prev.t_entry > p.t_entry {
                        break;
                    }
                    if let Some(s) = seg.get_mut(k) {
                        *s = prev;
                    }
                    k -= 1;
                }
                if let Some(s) = seg.get_mut(k) {
                    *s = p;
                }
            }
            len += 1;
        }
        Ok((near.child, near.count, len))
    }

    /// The slots `first .. first + count` of a leaf.
    #[inline(always)]
    fn leaf_slots(&self, first: u32, count: u32) -> Result<&'a [u32], BvhError> {
        let start = first as usize;
        let end = start
            .checked_add(count as usize)
            .ok_or(BvhError::LeafOutOfRange)?;
        self.primitive_indices
            .get(start..end)
            .ok_or(BvhError::LeafOutOfRange)
    }

    /// The nearest hit along `ray`, with the same contract as the binary
    /// [`Bvh::closest_hit`](crate::bvh::Bvh::closest_hit): `intersect(prim_id, &ray)` gets
    /// the original id and a copy of `ray` whose `t_max` is the nearest hit so far; a hit
    /// counts only if `ray.t_min < hit.t < t_max`; on equal `t` the first visited wins.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Hit, Ray, Vec3};
    /// let spheres = [(Vec3::new(0.0, 0.0, -3.0), 1.0), (Vec3::new(0.0, 0.0, -6.0), 1.0)];
    /// let owned = build_bvh4(&[], &spheres, BuildQuality::Medium);
    /// let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
    /// let hit = owned.as_bvh4().closest_hit(&ray, |id, r| {
    ///     let (c, radius) = spheres[id as usize];
    ///     let t = (c.z + radius - r.origin.z) / r.dir.z; // the front plane, for brevity
    ///     (t > r.t_min && t < r.t_max).then(|| Hit { t, ..Hit::default() })
    /// });
    /// assert_eq!(hit.unwrap().map(|(id, h)| (id, h.t)), Some((0, 2.0)));
    /// ```
    pub fn closest_hit<F: FnMut(u32, &Ray) -> Option<Hit>>(
        &self,
        ray: &Ray,
        mut intersect: F,
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        let mut best: Option<(u32, Hit)> = None;
        let mut probe = *ray;
        self.walk_fresh::<true, _>(ray, |first, count, t_max| {
            for &prim in self.leaf_slots(first, count)? {
                if prim != EMPTY_SLOT {
                    closest_step(prim, &mut probe, t_max, &mut best, &mut intersect);
                }
            }
            Ok(false)
        })?;
        Ok(best)
    }

    /// Visits the candidate primitives of `ray` until `visit(prim_id)` returns true, with
    /// the same contract as the binary [`Bvh::any_hit`](crate::bvh::Bvh::any_hit).
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Ray, Vec3};
    /// let spheres = [(Vec3::new(0.0, 0.0, -3.0), 1.0), (Vec3::new(5.0, 0.0, -3.0), 1.0)];
    /// let owned = build_bvh4(&[], &spheres, BuildQuality::Fast);
    /// let ray = Ray::segment(Vec3::ZERO, -Vec3::Z, 0.0, 10.0);
    /// assert_eq!(owned.as_bvh4().any_hit(&ray, |id| id == 0), Ok(true));
    /// assert_eq!(owned.as_bvh4().any_hit(&ray, |id| id == 1), Ok(false)); // not on the path
    /// ```
    pub fn any_hit<F: FnMut(u32) -> bool>(
        &self,
        ray: &Ray,
        mut visit: F,
    ) -> Result<bool, BvhError> {
        self.walk_fresh::<false, _>(ray, |first, count, _| {
            let slots = self.leaf_slots(first, count)?;
            Ok(slots.iter().any(|&p| p != EMPTY_SLOT && visit(p)))
        })
    }

    /// The blocks `blocks[first / 4 .. (first + count) / 4]` of a leaf, whose slot range must
    /// be whole blocks.
    #[inline(always)]
    pub(super) fn leaf_blocks(
        first: u32,
        count: u32,
        blocks: &[Triangle4],
    ) -> Result<&[Triangle4], BvhError> {
        if !first.is_multiple_of(4) || !count.is_multiple_of(4) {
            return Err(BvhError::LeafOutOfRange);
        }
        let start = (first / 4) as usize;
        let end = start
            .checked_add((count / 4) as usize)
            .ok_or(BvhError::LeafOutOfRange)?;
        blocks.get(start..end).ok_or(BvhError::LeafOutOfRange)
    }

    /// The nearest triangle along `ray` when the leaves' triangles are stored as
    /// [`Triangle4`] blocks in slot order (block `k` = slots `4k .. 4k + 4`, as
    /// [`OwnedBvh4::triangle_blocks`](crate::bvh::OwnedBvh4::triangle_blocks) lays them out),
    /// tested four at a time with the watertight test: the same hit, to the bit, as
    /// [`Bvh4::closest_hit`] with [`ray_triangle_pre`](crate::ray_triangle_pre) over the same
    /// triangles. Returns the block lane's id and the hit.
    ///
    /// `primitive_indices` is not read; a leaf whose range is not whole blocks or runs past
    /// `blocks` is [`BvhError::LeafOutOfRange`].
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)],
    ///             [Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, -1.0), Vec3::new(0.0, 1.0, -1.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    /// let (id, hit) = owned.as_bvh4().closest_triangle(&ray, &blocks).unwrap().unwrap();
    /// assert_eq!((id, hit.t), (1, 1.0));
    /// ```
    pub fn closest_triangle(
        &self,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        if W <= 4 {
            self.closest_triangle_with(&mut Bvh4Stack::new(), ray, blocks)
        } else {
            self.closest_triangle_with(&mut Bvh8Stack::new(), ray, blocks)
        }
    }

    /// [`Bvh4::closest_triangle`] on a caller-owned stack, reused across rays.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let mut stack = Bvh4Stack::new();
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    /// let hit = owned.as_bvh4().closest_triangle_with(&mut stack, &ray, &blocks).unwrap();
    /// assert_eq!(hit.map(|(id, h)| (id, h.t)), Some((0, 2.0)));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn closest_triangle_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        // SAFETY: not trusted: every index is checked.
        unsafe { self.closest_triangle_in::<false, N>(stack, ray, blocks) }
    }

    /// [`Bvh4::closest_triangle_with`], trusting the tree's structure if `TRUSTED`
    /// ([`ValidWideBvh::closest_triangle_with`]).
    ///
    /// # Safety
    /// If `TRUSTED`: `self` passed [`WideBvh::validate`] and `N >= wide_stack_size(W)`.
    #[inline(always)]
    pub(crate) unsafe fn closest_triangle_in<const TRUSTED: bool, const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        // The watertight set-up, once per ray, after the root's box test (`walk_prepared`):
        // a ray that misses every child of the root never pays it (half of the bench's bunny
        // primary rays), and for the others nothing in the next box tests waits for it, so
        // out-of-order execution overlaps its long chain (a division) with them. Made lazily
        // at the first leaf instead, it sat on the path to that leaf: 3-8 % fewer closest-hit
        // rays per second on the three benchmark meshes (docs/performance.md, phases 6, 9).
        // The nearest candidate so far, its normal and point not yet computed (one per query).
        let mut best = None;
        // SAFETY: the caller's contract; `pre.valid` is `ray.is_valid()`.
        unsafe {
            self.closest_deferred_in_blocks::<TRUSTED, N, _>(
                stack,
                ray,
                blocks,
                &mut best,
                |isa| isa.watertight(ray),
                |pre, block, t_max| block.closest_deferred(pre, ray, t_max),
            )
        }?;
        finish_deferred!(best, ray, self.closest_triangle_exact(stack, ray, blocks))
    }

    /// The nearest candidate of `blocks` along `ray`, its normal and point not yet computed,
    /// into `best` (`None` when called): each block of a leaf reached tested by
    /// `deferred(&p, block, t_max)` (its nearest candidate on `ray`'s segment ending at
    /// `t_max`, the nearest candidate so far), `p` the query's set-up made by `prepare` after
    /// the root's box test (the walk ends if it is not usable). The walk of the closest-hit
    /// block queries ([`Bvh4::closest_triangle_with`], [`Bvh4::closest_triangle_fast_with`]),
    /// which then finish the candidate (`finish_deferred!`).
    ///
    /// # Safety
    /// [`WideBvh::walk_prepared`]'s.
    #[inline(always)]
    unsafe fn closest_deferred_in_blocks<'b, const TRUSTED: bool, const N: usize, P: Prepared>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &'b [Triangle4],
        best: &mut Option<(&'b Triangle4, Deferred)>,
        prepare: impl FnOnce(Isa) -> P,
        mut deferred: impl FnMut(&P, &Triangle4, f32) -> Option<Deferred>,
    ) -> Result<(), BvhError> {
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_prepared::<true, TRUSTED, N, _, _>(
                stack,
                ray,
                prepare,
                move |p, first, count, t_max| {
                    let leaf = Self::leaf_blocks(first, count, blocks)?;
                    for block in leaf {
                        if let Some(d) = deferred(p, block, *t_max) {
                            *t_max = d.t;
                            *best = Some((block, d));
                        }
                    }
                    Ok(false)
                },
            )
        }?;
        Ok(())
    }

    /// [`Bvh4::closest_triangle_with`] finishing every candidate at once
    /// ([`Triangle4::closest`]): the rare path when the deferred winner is rejected.
    #[cold]
    pub(crate) fn closest_triangle_exact<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        // SAFETY: not trusted: every index is checked.
        unsafe {
            self.closest_in_blocks::<false, N, _>(
                stack,
                ray,
                blocks,
                |isa| isa.watertight(ray),
                |pre, block, probe| block.closest(pre, probe),
            )
        }
    }

    /// The nearest triangle of `blocks` along `ray`, each block of a leaf reached tested by
    /// `closest(&p, block, probe)` (its nearest lane and hit on `probe`'s segment, whose
    /// `t_max` is the nearest hit so far), `p` the query's set-up made by `prepare` after the
    /// root's box test (the walk ends if it is not usable): the walk of the block queries
    /// that finish every candidate ([`WideBvh::closest_triangle_exact`],
    /// [`WideBvh::closest_triangle_fast_exact`]).
    ///
    /// # Safety
    /// [`WideBvh::walk_prepared`]'s.
    #[inline(always)]
    unsafe fn closest_in_blocks<const TRUSTED: bool, const N: usize, P: Prepared>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
        prepare: impl FnOnce(Isa) -> P,
        mut closest: impl FnMut(&P, &Triangle4, &Ray) -> Option<(usize, Hit)>,
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        let mut best: Option<(u32, Hit)> = None;
        let mut probe = *ray;
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_prepared::<true, TRUSTED, N, P, _>(
                stack,
                ray,
                prepare,
                |p, first, count, t_max| {
                    for block in Self::leaf_blocks(first, count, blocks)? {
                        probe.t_max = *t_max;
                        if let Some((lane, hit)) = closest(p, block, &probe) {
                            *t_max = hit.t;
                            best = Some((block.ids.get(lane).copied().unwrap_or(EMPTY_SLOT), hit));
                        }
                    }
                    Ok(false)
                },
            )
        }?;
        Ok(best)
    }

    /// True if `any(block)` holds for some block of a leaf that a valid `ray` reaches: the
    /// walk of the occlusion block queries ([`Bvh4::occluded_triangles_with`],
    /// [`Bvh4::occluded_triangles_fast_with`]), in the occlusion walk's order
    /// ([`WideBvh::walk`]), stopping at the first.
    ///
    /// # Safety
    /// [`WideBvh::walk_valid`]'s.
    #[inline(always)]
    unsafe fn any_in_blocks<const TRUSTED: bool, const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
        any: impl Fn(&Triangle4) -> bool,
    ) -> Result<bool, BvhError> {
        // SAFETY: the caller's contract.
        unsafe {
            self.walk_valid::<false, TRUSTED, N, _>(stack, ray, |first, count, _| {
                let leaf = Self::leaf_blocks(first, count, blocks)?;
                // A closure, not `&any`: passing the reference cost 3 % more instructions on
                // the bench's shadow rays (callgrind), the closure none.
                #[allow(clippy::redundant_closure)]
                Ok(leaf.iter().any(|b| any(b)))
            })
        }
    }

    /// True if a triangle stored in `blocks` (laid out as for [`Bvh4::closest_triangle`])
    /// lies on the segment `(ray.t_min, ray.t_max)`: the same answer as [`Bvh4::any_hit`] with
    /// [`ray_triangle_pre`](crate::ray_triangle_pre), with early out.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let bvh = owned.as_bvh4();
    /// let o = Vec3::new(0.25, 0.25, 0.0);
    /// assert_eq!(bvh.occluded_triangles(&Ray::segment(o, -Vec3::Z, 0.0, 3.0), &blocks), Ok(true));
    /// assert_eq!(bvh.occluded_triangles(&Ray::segment(o, -Vec3::Z, 0.0, 1.5), &blocks), Ok(false));
    /// ```
    pub fn occluded_triangles(&self, ray: &Ray, blocks: &[Triangle4]) -> Result<bool, BvhError> {
        if W <= 4 {
            self.occluded_triangles_with(&mut Bvh4Stack::new(), ray, blocks)
        } else {
            self.occluded_triangles_with(&mut Bvh8Stack::new(), ray, blocks)
        }
    }

    /// [`Bvh4::occluded_triangles`] on a caller-owned stack, reused across rays.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let mut stack = Bvh4Stack::new();
    /// let ray = Ray::segment(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z, 0.0, 3.0);
    /// assert_eq!(owned.as_bvh4().occluded_triangles_with(&mut stack, &ray, &blocks), Ok(true));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        // SAFETY: not trusted: every index is checked.
        unsafe { self.occluded_triangles_in::<false, N>(stack, ray, blocks) }
    }

    /// [`Bvh4::occluded_triangles_with`], trusting the tree's structure if `TRUSTED`
    /// ([`ValidWideBvh::occluded_triangles_with`]).
    ///
    /// # Safety
    /// If `TRUSTED`: `self` passed [`WideBvh::validate`] and `N >= wide_stack_size(W)`.
    #[inline(always)]
    pub(crate) unsafe fn occluded_triangles_in<const TRUSTED: bool, const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        // Before the walk: made after the root's box test, as the closest-hit query does, it
        // cost 1.0-3.6 % more instructions on the bench's shadow rays, which nearly all enter
        // the root (docs/performance.md, phase 9).
        let pre = watertight_setup(ray);
        if !pre.valid {
            return Ok(false);
        }
        // SAFETY: the caller's contract; `pre.valid` is `ray.is_valid()`.
        unsafe { self.any_in_blocks::<TRUSTED, N>(stack, ray, blocks, |b| b.any_valid(&pre, ray)) }
    }

    /// [`Bvh4::closest_triangle_with`] with the Möller–Trumbore test
    /// ([`Triangle4::closest_fast`]), the fast side of
    /// [`TriangleTest`](crate::TriangleTest): no per-ray set-up and a cheaper block test, but
    /// not watertight. The same hit, to the bit, as [`Bvh4::closest_hit`] with
    /// [`ray_triangle_fast`](crate::ray_triangle_fast) over the same triangles; the same
    /// leaf rules as `closest_triangle_with`.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    /// let hit = owned.as_bvh8().closest_triangle_fast_with(&mut Bvh8Stack::new(), &ray, &blocks);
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
        // SAFETY: not trusted: every index is checked.
        unsafe { self.closest_triangle_fast_in::<false, N>(stack, ray, blocks) }
    }

    /// [`Bvh4::closest_triangle_fast_with`], trusting the tree's structure if `TRUSTED`.
    ///
    /// # Safety
    /// [`WideBvh::closest_triangle_in`]'s.
    #[inline(always)]
    pub(crate) unsafe fn closest_triangle_fast_in<const TRUSTED: bool, const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        // The validity test after the root's box test, as the watertight set-up
        // (`closest_triangle_with`), and the ending deferred to the nearest candidate.
        let mut best = None;
        // SAFETY: the caller's contract; the walk goes on only for a valid ray.
        unsafe {
            self.closest_deferred_in_blocks::<TRUSTED, N, _>(
                stack,
                ray,
                blocks,
                &mut best,
                |_| Valid(ray.is_valid()),
                move |_, block, t_max| block.closest_fast_deferred(ray, t_max),
            )
        }?;
        finish_deferred!(
            best,
            ray,
            self.closest_triangle_fast_exact(stack, ray, blocks)
        )
    }

    /// [`Bvh4::closest_triangle_fast_with`] finishing every candidate at once
    /// ([`Triangle4::closest_fast`]): the rare path when the deferred winner is rejected.
    #[cold]
    pub(crate) fn closest_triangle_fast_exact<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Option<(u32, Hit)>, BvhError> {
        // SAFETY: not trusted: every index is checked.
        unsafe {
            self.closest_in_blocks::<false, N, _>(
                stack,
                ray,
                blocks,
                |_| Valid(ray.is_valid()),
                |_, block, probe| block.closest_fast_valid(probe),
            )
        }
    }

    /// [`Bvh4::occluded_triangles_with`] with the Möller–Trumbore test
    /// ([`Triangle4::any_fast`]): the same answer as [`Bvh4::any_hit`] with
    /// [`ray_triangle_fast`](crate::ray_triangle_fast), with early out.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh4, BuildQuality, Bvh4Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh4(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let (bvh, mut stack) = (owned.as_bvh4(), Bvh4Stack::new());
    /// let o = Vec3::new(0.25, 0.25, 0.0);
    /// let long = Ray::segment(o, -Vec3::Z, 0.0, 3.0);
    /// assert_eq!(bvh.occluded_triangles_fast_with(&mut stack, &long, &blocks), Ok(true));
    /// let short = Ray::segment(o, -Vec3::Z, 0.0, 1.5);
    /// assert_eq!(bvh.occluded_triangles_fast_with(&mut stack, &short, &blocks), Ok(false));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_fast_with<const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        // SAFETY: not trusted: every index is checked.
        unsafe { self.occluded_triangles_fast_in::<false, N>(stack, ray, blocks) }
    }

    /// [`Bvh4::occluded_triangles_fast_with`], trusting the tree's structure if `TRUSTED`.
    ///
    /// # Safety
    /// [`WideBvh::closest_triangle_in`]'s.
    #[inline(always)]
    pub(crate) unsafe fn occluded_triangles_fast_in<const TRUSTED: bool, const N: usize>(
        &self,
        stack: &mut WideStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        if !ray.is_valid() {
            return Ok(false);
        }
        // SAFETY: the caller's contract; the ray is valid.
        unsafe { self.any_in_blocks::<TRUSTED, N>(stack, ray, blocks, |b| b.any_fast_valid(ray)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::aabb::{grazing_cases, special_values, xorshift};
    use crate::bvh::traverse::widen_max;
    use crate::bvh::{ray_aabb, Bvh4Node, Bvh8Node};
    use glam::Vec3;

    /// Calls `validate` and the block queries (checked and validated, 4- and 8-wide) on
    /// opaque (black-boxed) input, so that the `whitted_no_panic` build must prove them
    /// panic-free; pins one closed-form answer.
    #[test]
    fn block_queries_on_opaque_input() {
        let mut root = Bvh4Node::EMPTY;
        root.set_child(0, [0.0, 0.0, -2.0], [1.0, 1.0, -2.0], 0, 4);
        let nodes = core::hint::black_box([root]);
        let tri = [
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(1.0, 0.0, -2.0),
            Vec3::new(0.0, 1.0, -2.0),
        ];
        let blocks = core::hint::black_box([Triangle4::new(&[(7, tri)])]);
        let bvh = Bvh4::new(&nodes, &[]);
        let slots = core::hint::black_box([7, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT]);
        assert_eq!(Bvh4::new(&nodes, &slots).validate(8), Ok(()));
        let mut stack = Bvh4Stack::new();
        let ray = core::hint::black_box(Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z));
        let hit = bvh.closest_triangle_with(&mut stack, &ray, &blocks);
        assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((7, 2.0))));
        assert_eq!(
            bvh.occluded_triangles_with(&mut stack, &ray, &blocks),
            Ok(true)
        );
        let valid = Bvh4::new(&nodes, &slots).validated(8).unwrap();
        let hit = valid.closest_triangle_with(&mut stack, &ray, &blocks);
        assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((7, 2.0))));
        assert_eq!(
            valid.occluded_triangles_with(&mut stack, &ray, &blocks),
            Ok(true)
        );
        // The 8-wide queries (the AVX walk where the CPU has AVX2), checked and validated.
        let mut root8 = Bvh8Node::EMPTY;
        root8.set_child(5, [0.0, 0.0, -2.0], [1.0, 1.0, -2.0], 0, 4);
        let nodes8 = core::hint::black_box([root8]);
        let bvh8 = Bvh8::new(&nodes8, &slots);
        let valid8 = bvh8.validated(8).unwrap();
        let mut stack8 = Bvh8Stack::new();
        for hit in [
            bvh8.closest_triangle_with(&mut stack8, &ray, &blocks),
            valid8.closest_triangle_with(&mut stack8, &ray, &blocks),
        ] {
            assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((7, 2.0))));
        }
        assert_eq!(
            bvh8.occluded_triangles_with(&mut stack8, &ray, &blocks),
            Ok(true)
        );
        assert_eq!(
            valid8.occluded_triangles_with(&mut stack8, &ray, &blocks),
            Ok(true)
        );
        // The Möller–Trumbore block queries, 4- and 8-wide, checked and validated.
        for hit in [
            bvh.closest_triangle_fast_with(&mut stack, &ray, &blocks),
            valid.closest_triangle_fast_with(&mut stack, &ray, &blocks),
            bvh8.closest_triangle_fast_with(&mut stack8, &ray, &blocks),
            valid8.closest_triangle_fast_with(&mut stack8, &ray, &blocks),
        ] {
            assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((7, 2.0))));
        }
        for occluded in [
            bvh.occluded_triangles_fast_with(&mut stack, &ray, &blocks),
            valid.occluded_triangles_fast_with(&mut stack, &ray, &blocks),
            bvh8.occluded_triangles_fast_with(&mut stack8, &ray, &blocks),
            valid8.occluded_triangles_fast_with(&mut stack8, &ray, &blocks),
        ] {
            assert_eq!(occluded, Ok(true));
        }
        // The packet queries: a hit, a ray pointing away, one starting behind its origin.
        let rays = core::hint::black_box([
            ray,
            Ray::new(ray.origin, Vec3::Z),
            Ray::segment(ray.origin, ray.dir, -1.0, 3.0),
        ]);
        let mut scratch = crate::bvh::Bvh8PacketStack::new();
        let mut out = [false; 3];
        assert_eq!(
            valid8.occluded_triangles_packets(&mut scratch, &rays, &blocks, &mut out),
            Ok(())
        );
        assert_eq!(out, [true, false, true]);
        out = [false; 3];
        assert_eq!(
            valid8.occluded_triangles_fast_packets(&mut scratch, &rays, &blocks, &mut out),
            Ok(())
        );
        assert_eq!(out, [true, false, true]);
    }

    /// One block test's closest-hit queries, for [`check_deferred_with_slivers`].
    struct DeferredCase {
        /// The xorshift seed of the cases.
        seed: u64,
        /// An exactly collinear triangle from a vertex `a` and a small-integer step `e`.
        sliver: fn(Vec3, Vec3) -> [Vec3; 3],
        /// The point a ray aims at, on the sliver's line, from `a`, `e` and a random
        /// integer in `0..4`.
        aim: fn(Vec3, Vec3, f32) -> Vec3,
        /// Whether the block's deferred candidate is one its ending rejects (`None`: no
        /// candidate).
        rejected: fn(&Triangle4, &Ray) -> Option<bool>,
        /// The query, and the query finishing every candidate.
        query: BlockQuery,
        exact: BlockQuery,
        /// The scalar test, looped over the triangles in order as the reference.
        scalar: fn(&Ray, Vec3, Vec3, Vec3) -> Option<Hit>,
    }

    type BlockQuery =
        fn(&Bvh4<'_>, &mut Bvh4Stack, &Ray, &[Triangle4]) -> Result<Option<(u32, Hit)>, BvhError>;

    /// The deferred closest hit of `case` equals the exact one (every candidate finished) and
    /// the sequential scalar loop on 20 000 rays with exactly collinear triangles in front of
    /// a valid one, rays aimed at a point of the collinear segment (the f32 arithmetic then
    /// often accepts the sliver). As `Triangle4::new` makes the block, the sliver has no
    /// normal and is never a candidate: no re-run. With its stored normal's `x` set (a block
    /// against the invariant, to reach the re-run path), it is a candidate that the finishing
    /// rejects: the re-run path must run more than 100 times, or the test proves nothing
    /// about it, and the answers stay the same.
    fn check_deferred_with_slivers(case: DeferredCase) {
        let mut state = case.seed;
        let mut next = move |n: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n) as f32
        };
        let (mut reruns, mut marked_reruns, mut hits) = (0, 0, 0);
        for _ in 0..20_000 {
            let a = Vec3::new(next(8) - 4.0, next(8) - 4.0, -4.0 - next(4));
            let e = Vec3::new(next(5) - 2.0, next(5) - 2.0, next(3) - 1.0);
            let sliver = (case.sliver)(a, e);
            let z = a.z - 3.0;
            let wall = [
                Vec3::new(-50.0, -50.0, z),
                Vec3::new(50.0, -50.0, z),
                Vec3::new(0.0, 50.0, z),
            ];
            let tris = [sliver, wall];
            let block = Triangle4::new(&[(0, sliver), (1, wall)]);
            let mut root = Bvh4Node::EMPTY;
            root.set_child(0, [-60.0, -60.0, -60.0], [60.0, 60.0, 60.0], 0, 4);
            let nodes = [root];
            let bvh = Bvh4::new(&nodes, &[0, 1, EMPTY_SLOT, EMPTY_SLOT]);
            let o = Vec3::new(next(7) - 3.0 + 0.37, next(7) - 3.0 + 0.11, 1.0 + next(3));
            let ray = Ray::new(o, (case.aim)(a, e, next(4)) - o);
            let mut marked = block;
            marked.n[0][0] = 0.0;
            reruns += ((case.rejected)(&block, &ray) == Some(true)) as usize;
            marked_reruns += ((case.rejected)(&marked, &ray) == Some(true)) as usize;
            let mut stack = Bvh4Stack::new();
            let got = (case.query)(&bvh, &mut stack, &ray, &[block]);
            let exact = (case.exact)(&bvh, &mut stack, &ray, &[block]);
            assert_eq!(got, exact, "{ray:?}");
            assert_eq!(
                (case.query)(&bvh, &mut stack, &ray, &[marked]),
                got,
                "{ray:?}"
            );
            assert_eq!(
                (case.exact)(&bvh, &mut stack, &ray, &[marked]),
                got,
                "{ray:?}"
            );
            let mut r = ray;
            let mut want = None;
            for (id, &[x, y, w]) in tris.iter().enumerate() {
                if let Some(h) = (case.scalar)(&r, x, y, w) {
                    r.t_max = h.t;
                    want = Some((id as u32, h));
                }
            }
            assert_eq!(got, Ok(want), "{ray:?}");
            hits += want.is_some() as usize;
        }
        eprintln!("{reruns} re-runs, {marked_reruns} with the normal's x set, {hits} hits");
        assert!(
            reruns == 0 && marked_reruns > 100 && hits > 10_000,
            "{reruns} re-runs, {marked_reruns} with the normal's x set, {hits} hits"
        );
    }

    /// [`check_deferred_with_slivers`] for the watertight queries (the sheared f32 edge
    /// functions accept slivers).
    #[test]
    fn deferred_closest_hit_equals_exact_with_degenerate_candidates() {
        check_deferred_with_slivers(DeferredCase {
            seed: 0x2545_f491_4f6c_dd1d,
            sliver: |a, e| [a, a + e, a + e * 2.0],
            aim: |a, e, _| a + e,
            rejected: |block, ray| {
                let pre = WatertightRay::new(ray);
                let d = block.closest_deferred(&pre, ray, ray.t_max)?;
                Some(d.finish(block, ray).is_none())
            },
            query: |bvh, stack, ray, blocks| bvh.closest_triangle_with(stack, ray, blocks),
            exact: |bvh, stack, ray, blocks| bvh.closest_triangle_exact(stack, ray, blocks),
            scalar: crate::ray_triangle,
        });
    }

    /// [`check_deferred_with_slivers`] for the Möller–Trumbore queries (`det` of a sliver is
    /// rounding noise, often not zero).
    #[test]
    fn deferred_fast_closest_hit_equals_exact_with_degenerate_candidates() {
        check_deferred_with_slivers(DeferredCase {
            seed: 0x9e37_79b9_7f4a_7c15,
            sliver: |a, e| [a, a + e * 3.0, a + e],
            aim: |a, e, k| a + e * (1.0 + k * 0.25),
            rejected: |block, ray| {
                let d = block.closest_fast_deferred(ray, ray.t_max)?;
                Some(d.finish(block, ray).is_none())
            },
            query: |bvh, stack, ray, blocks| bvh.closest_triangle_fast_with(stack, ray, blocks),
            exact: |bvh, stack, ray, blocks| bvh.closest_triangle_fast_exact(stack, ray, blocks),
            scalar: crate::ray_triangle_fast,
        });
    }

    /// Hit children are visited nearest first, ties in child order, whatever their number:
    /// one root with eight leaf children at entry distances 3, 1, 2, 1, 5, 2, 4, 1 (both the
    /// AVX build, where the CPU has AVX2, and the four-lane walk), and every subset of them.
    #[test]
    fn children_are_visited_nearest_first_ties_in_index_order() {
        let entry = [3.0f32, 1.0, 2.0, 1.0, 5.0, 2.0, 4.0, 1.0];
        for subset in 1u32..256 {
            let mut root = Bvh8Node::EMPTY;
            for (i, &t) in entry.iter().enumerate() {
                if subset >> i & 1 == 1 {
                    let (lo, hi) = ([t, -1.0, -1.0], [t + 0.5, 1.0, 1.0]);
                    root.set_child(i, lo, hi, 4 * i as u32, 4);
                }
            }
            let slots = [EMPTY_SLOT; 32];
            let nodes = [root];
            let bvh = Bvh8::new(&nodes, &slots);
            let ray = Ray::new(Vec3::ZERO, Vec3::X);
            let mut want: Vec<usize> = (0..8).filter(|i| subset >> i & 1 == 1).collect();
            want.sort_by(|&a, &b| entry[a].total_cmp(&entry[b]).then(a.cmp(&b)));
            let mut seen = Vec::new();
            let done = bvh.visit_leaves(&ray, |first, _, _| {
                seen.push(first as usize / 4);
                false
            });
            assert_eq!((done, &seen), (Ok(false), &want), "subset {subset:#b}");
            let mut seen = Vec::new();
            let mut stack = Bvh8Stack::new();
            let done = bvh.walk_portable::<true, { BVH8_STACK_SIZE }, _>(
                &mut stack,
                &ray,
                |first, _, _| {
                    seen.push(first as usize / 4);
                    Ok(false)
                },
            );
            assert_eq!((done, &seen), (Ok(false), &want), "subset {subset:#b}");
        }
    }

    /// The AVX2 build of the watertight set-up (`watertight_avx`, what the queries call on
    /// CPUs that have AVX2) equals `WatertightRay::new` to the bit, field by field, on rays
    /// of special values (±0, subnormals, infinities, NaN, the extremes) and random bit
    /// patterns, valid or not.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[test]
    fn watertight_avx_is_watertight_new_bit_for_bit() {
        let Some(avx) = Avx::detect() else {
            return;
        };
        let bits = |p: &WatertightRay| {
            let f = [
                p.sx,
                p.sy,
                p.sz,
                p.t_scale,
                p.neg_origin.x,
                p.neg_origin.y,
                p.neg_origin.z,
            ];
            (p.perm, p.axes, f.map(f32::to_bits), p.valid)
        };
        let mut pick = special_values(0x6a09_e667_f3bc_c908u64);
        let mut next = xorshift(0xbb67_ae85_84ca_a73bu64);
        let mut random = move || f32::from_bits((next() >> 32) as u32);
        let mut valid = 0u32;
        for i in 0..100_000u32 {
            let mut any = |k: u32| {
                if (i + k).is_multiple_of(3) {
                    random()
                } else {
                    pick()
                }
            };
            let v = |a: &mut dyn FnMut(u32) -> f32| Vec3::new(a(1), a(2), a(3));
            let (origin, dir) = (v(&mut any), v(&mut any));
            let ray = Ray::segment(origin, dir, any(4), any(5));
            let want = WatertightRay::new(&ray);
            // SAFETY: `detect` found AVX, AVX2, BMI1 and BMI2.
            let got = unsafe { watertight_avx(avx, &ray) };
            assert_eq!(bits(&got), bits(&want), "{ray:?}");
            valid += u32::from(want.valid);
        }
        assert!(valid > 10_000, "{valid}");
    }

    /// `SlabScalars::ahead`, the set-up of the 8-lane walk, equals the general set-up to the
    /// bit on every ray it takes (all eight octants, ±0 components and `t_min`, random bit
    /// patterns), and `far_bound` its two-select definition on every `f32` class.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[test]
    fn slab_scalars_ahead_are_the_general_ones() {
        use crate::bvh::aabb::pad_far;
        let mut pick = special_values(0x2545_f491_4f6c_dd1du64);
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15u64);
        let mut bits = move || f32::from_bits((next() >> 32) as u32);
        let (mut taken, mut octants) = (0u32, [0u32; 8]);
        for i in 0..200_000 {
            let mut any = |k: u32| {
                if (i + k).is_multiple_of(2) {
                    pick()
                } else {
                    bits()
                }
            };
            let t = any(0);
            assert_eq!(
                far_bound(t).to_bits(),
                pad_far(widen_max(t)).to_bits(),
                "far_bound({t:e})"
            );
            let v = |a: &mut dyn FnMut(u32) -> f32| Vec3::new(a(1), a(2), a(3));
            let (origin, dir) = (v(&mut any), v(&mut any));
            // `t_min >= 0`, `-0.0` kept.
            let t_min = any(4);
            let t_min = if t_min < 0.0 { -t_min } else { t_min };
            let ray = Ray::segment(origin, dir, t_min, any(5));
            if !ray.is_valid() || !SlabRay8::<8>::takes(&ray) {
                continue;
            }
            let (general, ahead) = (SlabScalars::<8>::new(&ray), SlabScalars::<8>::ahead(&ray));
            assert_eq!(general.t_min.to_bits(), ahead.t_min.to_bits(), "{ray:?}");
            assert_eq!(
                general.inv.to_array().map(f32::to_bits),
                ahead.inv.to_array().map(f32::to_bits)
            );
            assert_eq!(
                general.inv_far.to_array().map(f32::to_bits),
                ahead.inv_far.to_array().map(f32::to_bits)
            );
            assert_eq!((general.entry, general.exit), (ahead.entry, ahead.exit));
            taken += 1;
            octants[octant(general.inv.into())] += 1;
        }
        assert!(
            taken > 20_000 && octants.iter().all(|&n| n > 1_000),
            "{taken} {octants:?}"
        );
    }

    /// Each lane of the 4- and 8-wide box tests decides as `ray_aabb` does and returns its
    /// entry distance bits, on every combination of special values (±0, ±inf, NaN, huge,
    /// tiny).
    #[test]
    fn slab_ray4_matches_ray_aabb_bit_for_bit() {
        let mut pick = special_values(0x9e37_79b9_7f4a_7c15u64);
        let (mut compared, mut hits, mut wide) = (0, 0, 0u32);
        for _ in 0..100_000 {
            let v = |p: &mut dyn FnMut() -> f32| Vec3::new(p(), p(), p());
            let (origin, dir) = (v(&mut pick), v(&mut pick));
            let ray = Ray::segment(origin, dir, pick(), pick());
            if !ray.is_valid() {
                continue;
            }
            let t_max = pick();
            if t_max.is_nan() {
                continue; // traversal's t_max is never NaN (the ray's is not, hits are not)
            }
            let (mut node, mut node8) = (Bvh4Node::EMPTY, Bvh8Node::EMPTY);
            let mut boxes = [(Vec3::ZERO, Vec3::ZERO); 8];
            for (i, b) in boxes.iter_mut().enumerate() {
                *b = (v(&mut pick), v(&mut pick));
                node.set_child(i, b.0.to_array(), b.1.to_array(), 0, 1);
                node8.set_child(i, b.0.to_array(), b.1.to_array(), 0, 1);
            }
            let (mask4, t4) = SlabRay4::new(&ray).test(&node, far_bound(t_max));
            let (mask, t0) = SlabRay4::new(&ray).test(&node8, far_bound(t_max));
            // The 4-wide node holds the first four boxes: the same lanes, the same bits.
            assert_eq!(mask4, mask & 0xf);
            // The AVX test of the 8-wide node: the same lanes, the same bits.
            // (The 8-lane test takes the segments from t_min >= 0, the four-lane walk the rest.)
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            if let Some(avx) = Avx::detect().filter(|_| SlabRay8::<8>::takes(&ray)) {
                wide += 1;
                let (mask8, t8) = SlabRay8::new(avx, &ray).test(&node8, far_bound(t_max));
                assert_eq!(mask8, mask);
                assert_eq!(t8.map(f32::to_bits), t0.map(f32::to_bits));
                let (mask8_4, t8_4) = SlabRay8::new(avx, &ray).test(&node, far_bound(t_max));
                assert_eq!(
                    (mask8_4, t8_4.map(f32::to_bits)),
                    (mask4, t4.map(f32::to_bits))
                );
            }
            assert_eq!(t4.map(f32::to_bits), [0, 1, 2, 3].map(|i| t0[i].to_bits()));
            for (i, &(lo, hi)) in boxes.iter().enumerate() {
                let expected = ray_aabb(
                    origin,
                    inv_dir(dir),
                    widen_min(ray.t_min),
                    widen_max(t_max),
                    lo,
                    hi,
                );
                let got = (mask >> i & 1 == 1).then(|| t0[i]);
                assert_eq!(
                    got.map(f32::to_bits),
                    expected.map(f32::to_bits),
                    "{ray:?} {lo} {hi} {t_max}"
                );
                compared += 1;
                hits += expected.is_some() as usize;
            }
        }
        assert!(compared > 80_000 && hits > 2_000, "{compared} {hits}");
        assert!(wide == 0 || wide > 2_000, "{wide} rays for the 8-lane test");
    }

    /// The same on boxes the ray leaves within a few ulps of entering them, where the
    /// rounding of each far distance decides (4-lane and, with AVX, 8-lane tests).
    #[test]
    fn slab_ray4_matches_ray_aabb_on_grazing_boxes() {
        let mut case = grazing_cases(0x51ed_2701_b3a4_c9e5u64);
        let (mut hits, mut misses, mut wide) = (0, 0, 0u32);
        for _ in 0..20_000 {
            let mut node = Bvh8Node::EMPTY;
            // One ray per node, the grazing box made for it in lane 0, seven others.
            let (origin, dir, t_min, lo, hi) = case();
            let ray = Ray::segment(origin, dir, t_min, f32::INFINITY);
            node.set_child(0, lo.to_array(), hi.to_array(), 0, 1);
            for i in 1..8 {
                let (_, _, _, lo, hi) = case();
                node.set_child(i, lo.to_array(), hi.to_array(), 0, 1);
            }
            let (mask, t0) = SlabRay4::new(&ray).test(&node, far_bound(ray.t_max));
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            if let Some(avx) = Avx::detect().filter(|_| SlabRay8::<8>::takes(&ray)) {
                wide += 1;
                let (mask8, t8) = SlabRay8::new(avx, &ray).test(&node, far_bound(ray.t_max));
                assert_eq!((mask8, t8.map(f32::to_bits)), (mask, t0.map(f32::to_bits)));
                // A packet ray's test too.
                let packet = PacketRay::new::<8>(&ray);
                assert_eq!(packet.test::<8>(avx, &node, packet.rows::<8>()), mask);
            }
            let expected = ray_aabb(
                origin,
                inv_dir(dir),
                widen_min(t_min),
                widen_max(ray.t_max),
                lo,
                hi,
            );
            let got = (mask & 1 == 1).then(|| t0[0]);
            assert_eq!(
                got.map(f32::to_bits),
                expected.map(f32::to_bits),
                "{ray:?} {lo} {hi}"
            );
            hits += expected.is_some() as u32;
            misses += expected.is_none() as u32;
        }
        assert!(hits > 5_000 && misses > 5_000, "{hits} {misses}");
        assert!(wide == 0 || wide > 5_000, "{wide} rays for the 8-lane test");
    }

    /// A leaf visit: first slot, slot count, and the bits of `t_max` at the visit.
    #[cfg(feature = "obvhs")]
    type Visit = (u32, u32, u32);

    /// The leaves a closest-hit (`ORDERED`) or occlusion walk over `bvh` visits along `ray`,
    /// in order, with the `t_max` they were visited under, and how the walk ended: the AVX
    /// build of [`WideBvh::walk`] where the CPU has AVX2, or [`WideBvh::walk_portable`]. The
    /// leaf callback tests the leaf's blocks as the block queries do (shrinking `t_max` to
    /// each hit, or stopping at the first blocker).
    #[cfg(feature = "obvhs")]
    fn leaves_visited<const ORDERED: bool>(
        bvh: &Bvh8<'_>,
        ray: &Ray,
        blocks: &[Triangle4],
        portable: bool,
    ) -> (Vec<Visit>, Result<bool, BvhError>) {
        let pre = WatertightRay::new(ray);
        let mut visited = Vec::new();
        let mut probe = *ray;
        let on_leaf = |first, count, t_max: &mut f32| {
            visited.push((first, count, t_max.to_bits()));
            for block in Bvh8::leaf_blocks(first, count, blocks)? {
                probe.t_max = *t_max;
                if let Some((_, hit)) = block.closest(&pre, &probe) {
                    if !ORDERED {
                        return Ok(true);
                    }
                    *t_max = hit.t;
                }
            }
            Ok(false)
        };
        let mut stack = Bvh8Stack::new();
        let ended = if portable {
            bvh.walk_portable::<ORDERED, BVH8_STACK_SIZE, _>(&mut stack, ray, on_leaf)
        } else {
            bvh.walk::<ORDERED, BVH8_STACK_SIZE, _>(&mut stack, ray, on_leaf)
        };
        (visited, ended)
    }

    /// A soup of 3000 triangles in `[-10, 10]³` built into an 8-wide BVH, its blocks, and
    /// 20 000 rays from everywhere (inside the soup, far away, axis-aligned with signed
    /// zeros, bounded).
    #[cfg(feature = "obvhs")]
    fn soup_and_rays() -> (crate::bvh::OwnedBvh8, Vec<Triangle4>, Vec<Ray>) {
        use crate::bvh::{build_bvh8, BuildQuality};
        let mut next = xorshift(0x853c_49e6_748f_ea9bu64);
        let mut unit = move || (next() >> 40) as f32 / (1u64 << 24) as f32;
        let mut tris = Vec::new();
        for _ in 0..3000 {
            let c = Vec3::new(unit(), unit(), unit()) * 20.0 - 10.0;
            let e = |u: &mut dyn FnMut() -> f32| (Vec3::new(u(), u(), u()) - 0.5) * 3.0;
            tris.push([c, c + e(&mut unit), c + e(&mut unit)]);
        }
        let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
        let blocks = owned.triangle_blocks(&tris);
        let rays = (0..20_000)
            .map(|i| {
                let o = Vec3::new(unit(), unit(), unit()) * 40.0 - 20.0;
                let mut d = Vec3::new(unit(), unit(), unit()) - 0.5;
                if i % 7 == 0 {
                    d = Vec3::new(d.x, 0.0, -0.0); // axis-aligned, signed zeros
                }
                Ray::segment(o, d, 0.0, if i % 3 == 0 { 15.0 } else { f32::INFINITY })
            })
            .collect();
        (owned, blocks, rays)
    }

    /// A packet ray's node test ([`PacketRay::test`], with its octant's rows) is the
    /// single-ray 8-lane test (`SlabRay8`) and the four-lane one, mask for mask, on every
    /// node of a tree and rays in every octant, axis-aligned ones with signed zeros among them;
    /// [`PacketRay::test_lanes`] gives `SlabRay8`'s masks and entry bits at a closest-hit
    /// walk's shrunk far bound too.
    #[cfg(all(feature = "obvhs", any(target_arch = "x86", target_arch = "x86_64")))]
    #[test]
    fn packet_ray_test_is_the_single_ray_test() {
        let Some(avx) = Avx::detect() else {
            return;
        };
        let (owned, _, rays) = soup_and_rays();
        let nodes = &owned.as_bvh8().nodes;
        let mut hits = 0usize;
        for ray in rays.iter().step_by(7) {
            let packet = PacketRay::new::<8>(ray);
            let rows = packet.rows::<8>();
            let (eight, four) = (SlabRay8::<8>::new(avx, ray), SlabRay4::<8>::new(ray));
            let t_far = far_bound(ray.t_max);
            // A closest-hit walk's shrunk far bound as well as the ray's own.
            let shrunk = far_bound(0.3 * ray.t_max.min(1e3));
            for node in nodes.iter() {
                let mask = packet.test::<8>(avx, node, rows);
                assert_eq!(mask, eight.test(node, t_far).0, "{ray:?}");
                assert_eq!(mask, four.test(node, t_far).0, "{ray:?}");
                hits += mask.count_ones() as usize;
                for t in [t_far, shrunk] {
                    let (t0, t1) = packet.test_lanes::<8>(avx, node, rows, t);
                    let (want, want_entries) = eight.test(node, t);
                    assert_eq!(t0.le_mask(t1), want, "{ray:?}");
                    let entries = t0.to_array().map(f32::to_bits);
                    assert_eq!(entries, want_entries.map(f32::to_bits));
                }
            }
        }
        assert!(hits > 5_000, "{hits}");
    }

    /// On a CPU with AVX2, walks over an 8-wide BVH run the AVX2 build; they visit the same
    /// leaves in the same order under the same `t_max`, and end the same way, as the
    /// four-lane walk over the same tree, for closest-hit and occlusion walks.
    #[cfg(all(feature = "obvhs", any(target_arch = "x86", target_arch = "x86_64")))]
    #[test]
    fn avx_walk_visits_what_the_four_lane_walk_visits() {
        if Avx::detect().is_none() {
            return;
        }
        let (owned, blocks, rays) = soup_and_rays();
        let bvh = owned.as_bvh8();
        let (mut shrunk, mut blocked) = (0, 0);
        for ray in &rays {
            let four = leaves_visited::<true>(&bvh, ray, &blocks, true);
            assert_eq!(
                leaves_visited::<true>(&bvh, ray, &blocks, false),
                four,
                "{ray:?}"
            );
            shrunk += four.0.windows(2).any(|w| w[0].2 != w[1].2) as usize;
            let four = leaves_visited::<false>(&bvh, ray, &blocks, true);
            assert_eq!(
                leaves_visited::<false>(&bvh, ray, &blocks, false),
                four,
                "{ray:?}"
            );
            blocked += (four.1 == Ok(true)) as usize;
        }
        assert!(shrunk > 1_000 && blocked > 3_000, "{shrunk} {blocked}");
    }

    /// Occlusion walks visit a node's hit children depth first in slot order, in both builds
    /// of the walk: the order of a recursive reference walk, up to the first blocker.
    #[cfg(feature = "obvhs")]
    #[test]
    fn occlusion_walks_visit_hit_children_in_slot_order() {
        fn reference(bvh: &Bvh8<'_>, ray: &Ray, node: u32, out: &mut Vec<(u32, u32)>) {
            let n = &bvh.nodes[node as usize];
            let (mask, _) = SlabRay4::<8>::new(ray).test(n, far_bound(ray.t_max));
            if mask == 0 {
                return;
            }
            for i in (0..8).filter(|&i| mask >> i & 1 == 1) {
                match n.count[i] {
                    0 => reference(bvh, ray, n.child[i], out),
                    count => out.push((n.child[i], count)),
                }
            }
        }
        let (owned, blocks, rays) = soup_and_rays();
        let bvh = owned.as_bvh8();
        let (mut long, mut blocked) = (0, 0);
        for ray in &rays {
            let mut expected = Vec::new();
            reference(&bvh, ray, 0, &mut expected);
            for portable in [true, false] {
                let (visited, ended) = leaves_visited::<false>(&bvh, ray, &blocks, portable);
                let visited: Vec<_> = visited
                    .iter()
                    .map(|&(first, count, _)| (first, count))
                    .collect();
                match ended {
                    Ok(true) => assert_eq!(visited[..], expected[..visited.len()], "{ray:?}"),
                    _ => assert_eq!(visited, expected, "{ray:?}"),
                }
                blocked += (ended == Ok(true)) as usize;
            }
            long += (expected.len() > 3) as usize;
        }
        assert!(long > 2_000 && blocked > 6_000, "{long} {blocked}");
    }
}
