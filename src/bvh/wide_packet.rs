//! Occlusion of many rays in packets of up to eight: one walk of a validated 8-wide BVH per
//! packet, each ray going only where its own box tests go, so that every answer is the
//! single-ray walk's. The packets' scratch, which the closest-hit packets
//! (`wide_packet_closest`) share.

use super::wide_packet_closest::{ClosestRays, PacketPending};

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::lanes::avx::Avx;
use super::node::BvhError;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_node::EMPTY_CHILD;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_traverse::WideBvh;
use super::wide_traverse::BVH8_STACK_SIZE;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_traverse::{slot, slot_index, Pending, SlabRay8};
use super::wide_traverse::{wide_stack_size, PacketRay, WideStack};
use super::wide_validate::ValidWideBvh;
use crate::{Ray, Triangle4, Vec3, WatertightRay};

/// The most rays a packet walk takes at once.
pub(super) const PACKET: usize = 8;

/// The scratch of the packet queries ([`ValidWideBvh::occluded_triangles_packets`],
/// [`ValidWideBvh::closest_triangles_packets`]): two traversal stacks of `N` entries (the
/// single-ray walk's and the closest-hit packet walk's) and the per-ray state of a packet's
/// eight rays (about 17 KB for [`Bvh8PacketStack`]). Make one per thread and reuse it across
/// batches, as a [`WideStack`](crate::bvh::WideStack): nothing in it is initialised per
/// query.
///
/// ```
/// let scratch = whitted::bvh::Bvh8PacketStack::new();
/// assert!(core::mem::size_of_val(&scratch) < 18 * 1024);
/// ```
#[derive(Clone)]
pub struct WidePacketStack<const N: usize> {
    pub(super) stack: WideStack<N>,
    // Read by the packet walks, which only x86 CPUs with AVX2 take.
    #[cfg_attr(
        not(any(target_arch = "x86", target_arch = "x86_64")),
        allow(dead_code)
    )]
    pub(super) rays: [PacketRay; PACKET],
    #[cfg_attr(
        not(any(target_arch = "x86", target_arch = "x86_64")),
        allow(dead_code)
    )]
    pub(super) pre: [WatertightRay; PACKET],
    /// The closest-hit packet walk's stack (a pending child with its rays).
    #[cfg_attr(
        not(any(target_arch = "x86", target_arch = "x86_64")),
        allow(dead_code)
    )]
    pub(super) pending: [PacketPending; N],
    /// The closest-hit packet walk's per-ray state.
    #[cfg_attr(
        not(any(target_arch = "x86", target_arch = "x86_64")),
        allow(dead_code)
    )]
    pub(super) closest: ClosestRays,
}

/// The packet scratch of an 8-wide BVH: [`WidePacketStack`] with
/// [`BVH8_STACK_SIZE`](crate::bvh::BVH8_STACK_SIZE) entries, always enough for a validated
/// tree.
///
/// ```
/// let _ = whitted::bvh::Bvh8PacketStack::default();
/// ```
pub type Bvh8PacketStack = WidePacketStack<BVH8_STACK_SIZE>;

impl<const N: usize> WidePacketStack<N> {
    /// Scratch for packet queries.
    ///
    /// ```
    /// let _ = whitted::bvh::WidePacketStack::<64>::new();
    /// ```
    pub fn new() -> Self {
        Self {
            stack: WideStack::new(),
            rays: [PacketRay::UNUSED; PACKET],
            pre: [WatertightRay::new(&Ray::new(Vec3::ZERO, Vec3::Z)); PACKET],
            pending: [PacketPending::EMPTY; N],
            closest: ClosestRays::new(),
        }
    }
}

impl<const N: usize> WidePacketStack<N> {
    /// Sets up ray `r` of a packet (`r & 7`) for the packet walks, if they take it: a valid
    /// ray (`WatertightRay::valid` is `Ray::is_valid`, made by the set-up the watertight test
    /// needs anyway) whose segment the 8-lane box test takes. Returns whether they do.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[inline(always)]
    pub(super) fn take<const W: usize>(&mut self, test: Test, r: usize, ray: &Ray) -> bool {
        let r = r & (PACKET - 1);
        let valid = match test {
            Test::Watertight => {
                let pre = WatertightRay::setup(ray);
                self.pre[r] = pre;
                pre.valid
            }
            Test::Fast => ray.is_valid(),
        };
        if valid && SlabRay8::<W>::takes(ray) {
            self.rays[r] = PacketRay::new::<W>(ray);
            return true;
        }
        false
    }
}

impl<const N: usize> Default for WidePacketStack<N> {
    /// [`WidePacketStack::new`].
    fn default() -> Self {
        Self::new()
    }
}

/// The triangle test of a packet query: the watertight one ([`Triangle4::any_valid`]) or
/// Möller–Trumbore ([`Triangle4::any_fast_valid`]).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Test {
    Watertight,
    Fast,
}

impl<const W: usize> ValidWideBvh<'_, W> {
    /// `out[i] = occluded_triangles_with(stack, &rays[i], blocks)` for every ray (pairs as
    /// `zip` does: the shorter of `rays` and `out` sets how many), with the watertight test:
    /// the same answers, to the bit, computed by one walk per packet of up to eight
    /// consecutive rays. Returns the first error a ray's query met, after answering every
    /// ray (such a ray's answer, and those of its packet, are then `false`).
    ///
    /// A packet walk visits a node once for all the rays that reach it, and tests a ray's
    /// boxes and triangles only where that ray's own box tests lead, so it answers exactly as
    /// the single-ray walk does. It pays when consecutive rays are coherent (shadow rays from
    /// neighbouring pixels toward one light: `docs/performance.md`, phase 16). The rays of a
    /// packet walk together only if their directions share an octant; the others walk in a
    /// packet of their own.
    ///
    /// Packets need AVX2 (detected at run time, once) and an 8-wide tree; rays whose
    /// segment starts before the origin (`t_min < 0`), invalid rays, other CPUs and 4-wide
    /// trees take the single-ray query, ray by ray.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8PacketStack, Bvh8Stack}, Ray, Vec3};
    /// let tris = [[Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, -1.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    /// // Ten rays down the z axis from points along x; the triangle spans |x| <= 0.5 at y = 0.
    /// let rays: Vec<Ray> = (0..10)
    ///     .map(|i| Ray::segment(Vec3::new(-2.25 + 0.5 * i as f32, 0.0, 0.0), -Vec3::Z, 0.0, 3.0))
    ///     .collect();
    /// let mut out = [false; 10];
    /// valid.occluded_triangles_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out).unwrap();
    /// assert_eq!(out, [false, false, false, false, true, true, false, false, false, false]);
    /// // The single-ray query, ray by ray, answers the same.
    /// let mut stack = Bvh8Stack::new();
    /// for (ray, o) in rays.iter().zip(out) {
    ///     assert_eq!(valid.occluded_triangles_with(&mut stack, ray, &blocks), Ok(o));
    /// }
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_packets<const N: usize>(
        &self,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [bool],
    ) -> Result<(), BvhError> {
        self.packets(Test::Watertight, scratch, rays, blocks, out)
    }

    /// [`ValidWideBvh::occluded_triangles_packets`] with the Möller–Trumbore test: the same
    /// answers as [`ValidWideBvh::occluded_triangles_fast_with`] ray by ray.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8PacketStack}, Ray, Vec3};
    /// let tris = [[Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, -1.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    /// let rays = [Ray::segment(Vec3::ZERO, -Vec3::Z, 0.0, 3.0), Ray::segment(Vec3::ZERO, Vec3::Z, 0.0, 3.0)];
    /// let mut out = [false; 2];
    /// valid.occluded_triangles_fast_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out).unwrap();
    /// assert_eq!(out, [true, false]);
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn occluded_triangles_fast_packets<const N: usize>(
        &self,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [bool],
    ) -> Result<(), BvhError> {
        self.packets(Test::Fast, scratch, rays, blocks, out)
    }

    /// The packet queries: packets on AVX2 CPUs for 8-wide trees, else the single-ray loop.
    #[inline(always)]
    fn packets<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [bool],
    ) -> Result<(), BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(avx) = packet_isa::<W>(self.bvh.nodes.len()) {
            // SAFETY: `packet_isa` found AVX, AVX2, BMI1 and BMI2 and a non-empty 8-wide tree;
            // the tree is validated and `N` large enough.
            return unsafe { self.packets_avx::<N>(avx, test, scratch, rays, blocks, out) };
        }
        ray_by_ray(rays, out, false, |ray| {
            self.single(test, scratch, ray, blocks)
        })
    }

    /// One ray's single-ray query: [`ValidWideBvh::occluded_triangles_with`] or
    /// [`ValidWideBvh::occluded_triangles_fast_with`], through their trusted walks (the
    /// no-panic proof does not see through a call of one proven function from another).
    #[inline(always)]
    fn single<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<bool, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        let stack = &mut scratch.stack;
        // SAFETY: `self` is validated and `N >= wide_stack_size(W)` (checked above).
        unsafe {
            match test {
                Test::Watertight => self
                    .bvh
                    .occluded_triangles_in::<true, N>(stack, ray, blocks),
                Test::Fast => self
                    .bvh
                    .occluded_triangles_fast_in::<true, N>(stack, ray, blocks),
            }
        }
    }

    /// [`ValidWideBvh::packets`] on an AVX2 CPU, for `W == 8`.
    ///
    /// # Safety
    /// `N >= wide_stack_size(W)` (the token proves AVX, AVX2, BMI1 and BMI2, validation the
    /// tree).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2")]
    unsafe fn packets_avx<const N: usize>(
        &self,
        avx: Avx,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [bool],
    ) -> Result<(), BvhError> {
        let mut status = Ok(());
        let n = rays.len().min(out.len());
        let mut start = 0;
        while start < n {
            let end = n.min(start + PACKET);
            let (Some(chunk), Some(answers)) = (rays.get(start..end), out.get_mut(start..end))
            else {
                break;
            };
            start = end;
            // The rays the packets take; the others are answered at once.
            let mut pending = 0u32;
            for (r, (ray, o)) in chunk.iter().zip(answers.iter_mut()).enumerate() {
                *o = false;
                let r = r & (PACKET - 1);
                if scratch.take::<W>(test, r, ray) {
                    pending |= 1 << r;
                    continue;
                }
                *o = or_record(self.single(test, scratch, ray, blocks), false, &mut status);
            }
            // One walk per octant among them.
            let mut occluded = 0u32;
            while pending != 0 {
                let octant =
                    scratch.rays[(pending.trailing_zeros() as usize) & (PACKET - 1)].octant;
                let mut live = 0u32;
                let mut m = pending;
                while m != 0 {
                    let r = (m.trailing_zeros() as usize) & (PACKET - 1);
                    m &= m - 1;
                    if scratch.rays[r].octant == octant {
                        live |= 1 << r;
                    }
                }
                pending &= !live;
                // SAFETY: the caller's contract; `live` names rays set up above.
                let walk =
                    unsafe { self.packet_walk::<N>(avx, test, scratch, chunk, live, blocks) };
                occluded |= or_record(walk, 0, &mut status);
            }
            for (r, o) in answers.iter_mut().enumerate() {
                if occluded & (1 << (r & (PACKET - 1))) != 0 {
                    *o = true;
                }
            }
        }
        status
    }

    /// One packet's walk: the rays `live` (bits of `chunk`, set up in `scratch`, one octant)
    /// through the tree, in slot order as the single-ray occlusion walk. A node is visited
    /// with the mask of the rays whose own walk would visit it: the rays whose box test at
    /// the parent hit it, among those that visited the parent and are not yet occluded. A
    /// leaf tests each such ray's triangles; a ray stops at its first hit, the walk when all
    /// have. Returns the occluded rays.
    ///
    /// Each pending stack entry holds one child and its rays (as the bits of `t_entry`);
    /// a visit pushes at most `W - 1`, so a validated tree needs at most
    /// [`wide_stack_size`]`(W)` entries, as the closest-hit walk.
    ///
    /// # Safety
    /// [`ValidWideBvh::packets_avx`]'s.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2")]
    unsafe fn packet_walk<const N: usize>(
        &self,
        avx: Avx,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        chunk: &[Ray],
        live: u32,
        blocks: &[Triangle4],
    ) -> Result<u32, BvhError> {
        let WidePacketStack {
            stack, rays, pre, ..
        } = scratch;
        let (stack, rays, pre) = (&mut stack.entries, &*rays, &*pre);
        let nodes = self.bvh.nodes;
        let hit = |block: &Triangle4, r: usize| match (test, chunk.get(r)) {
            (Test::Watertight, Some(ray)) => block.any_valid(&pre[r & (PACKET - 1)], ray),
            (Test::Fast, Some(ray)) => block.any_fast_valid(ray),
            (_, None) => false,
        };
        // Every ray of the walk has this octant's rows.
        let rows = rays[(live.trailing_zeros() as usize) & (PACKET - 1)].rows::<W>();
        let mut done = 0u32;
        let mut len = 0usize;
        let (mut child, mut count, mut mask) = (0u32, 0u32, live);
        loop {
            mask &= !done;
            if mask != 0 {
                if count != 0 {
                    let leaf = WideBvh::<W>::leaf_blocks(child, count, blocks)?;
                    let mut m = mask;
                    while m != 0 {
                        let r = (m.trailing_zeros() as usize) & (PACKET - 1);
                        m &= m - 1;
                        for block in leaf {
                            if hit(block, r) {
                                done |= 1 << r;
                                break;
                            }
                        }
                    }
                    if done == live {
                        return Ok(done);
                    }
                } else {
                    // SAFETY: as in the single-ray walk: `child` is the root or an inner
                    // child whose box a valid ray of the packet entered, which no valid ray
                    // does for an empty child; a validated tree's inner children index
                    // `nodes`.
                    let node = unsafe { nodes.get_unchecked(child as usize) };
                    // Row r (a byte) of `hits`: the children ray r's box test hits.
                    let mut hits = 0u64;
                    let mut any = 0u32;
                    let mut m = mask;
                    while m != 0 {
                        let r = (m.trailing_zeros() as usize) & (PACKET - 1);
                        m &= m - 1;
                        let h = rays[r].test::<W>(avx, node, rows);
                        hits |= u64::from(h) << (8 * r);
                        any |= h;
                    }
                    if any != 0 {
                        // Byte c of `by_child`: the rays that hit child c.
                        let by_child = transpose8(hits);
                        let rays_of = |c: usize| (by_child >> (8 * (c & 7))) as u32 & 0xff;
                        let first = slot_index::<W>(any.trailing_zeros());
                        // Push the others last slot first, so that they pop in slot order.
                        let mut rest = any & (any - 1);
                        while rest != 0 {
                            let c = slot_index::<W>(31 - rest.leading_zeros());
                            rest &= !(1 << c);
                            // SAFETY: a validated tree's depth bound keeps `len < N` (above).
                            let entry = unsafe { slot::<true, N>(stack, len) }?;
                            *entry = Pending {
                                child: node.child.get(c).copied().unwrap_or(EMPTY_CHILD),
                                count: node.count.get(c).copied().unwrap_or(0),
                                t_entry: f32::from_bits(rays_of(c)),
                            };
                            len += 1;
                        }
                        child = node.child.get(first).copied().unwrap_or(EMPTY_CHILD);
                        count = node.count.get(first).copied().unwrap_or(0);
                        mask = rays_of(first);
                        continue;
                    }
                }
            }
            let Some(top) = len.checked_sub(1) else {
                return Ok(done);
            };
            len = top;
            let Some(p) = stack.get(top) else {
                return Ok(done);
            };
            (child, count, mask) = (p.child, p.count, p.t_entry.to_bits());
        }
    }
}

/// The instruction set of the packet walks, if they can take a validated tree of width `W`
/// with `nodes` nodes: AVX2 with BMI1 and BMI2 (detected at run time, once), 8 wide (the
/// walks' 8×8 matrix of rays by children) and not empty (an empty tree, an empty scene, has no
/// root for a walk to read: the single-ray query answers it).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn packet_isa<const W: usize>(nodes: usize) -> Option<Avx> {
    if W == 8 && nodes > 0 {
        Avx::detect()
    } else {
        None
    }
}

/// `out[i] = single(&rays[i])` for every ray (pairs as `zip` does), `none` for a ray whose
/// query fails; the first error, after answering every ray: the packet queries ray by ray.
#[inline(always)]
pub(super) fn ray_by_ray<T: Copy>(
    rays: &[Ray],
    out: &mut [T],
    none: T,
    mut single: impl FnMut(&Ray) -> Result<T, BvhError>,
) -> Result<(), BvhError> {
    let mut status = Ok(());
    for (ray, o) in rays.iter().zip(out) {
        *o = or_record(single(ray), none, &mut status);
    }
    status
}

/// `answer`'s value, or `none` with its error kept in `status` unless `status` already holds
/// one (the packet queries report the first error and answer every ray).
#[inline(always)]
pub(super) fn or_record<T>(
    answer: Result<T, BvhError>,
    none: T,
    status: &mut Result<(), BvhError>,
) -> T {
    answer.unwrap_or_else(|e| {
        *status = status.and(Err(e));
        none
    })
}

/// The transpose of the 8×8 bit matrix whose row `r` is byte `r` of `x` (bit `c` of the byte
/// is column `c`): bit `8c + r` of the result is bit `8r + c` of `x` (Hacker's Delight,
/// "Transposing a Bit Matrix", three rounds of delta swaps).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn transpose8(mut x: u64) -> u64 {
    let t = (x ^ (x >> 7)) & 0x00AA_00AA_00AA_00AA;
    x = x ^ t ^ (t << 7);
    let t = (x ^ (x >> 14)) & 0x0000_CCCC_0000_CCCC;
    x = x ^ t ^ (t << 14);
    let t = (x ^ (x >> 28)) & 0x0000_0000_F0F0_F0F0;
    x ^ t ^ (t << 28)
}

/// The rows of the 8×8 bit matrix `x` (row `r` is byte `r`) that are not empty: bit `r` of the
/// result is set if byte `r` of `x` is not zero (each byte's high bit set by a carry-free add,
/// then the eight high bits gathered into one byte by a multiplication).
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn nonzero_rows(x: u64) -> u32 {
    const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    let high = ((x & LOW7) + LOW7) | x;
    let lsb = (high >> 7) & 0x0101_0101_0101_0101;
    (lsb.wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}

#[cfg(all(test, any(target_arch = "x86", target_arch = "x86_64")))]
mod tests {
    use super::{nonzero_rows, transpose8};

    /// Bit `r` is set exactly when byte `r` is not zero, for every single bit, every byte
    /// value in every row, and mixed matrices.
    #[test]
    fn nonzero_rows_marks_the_rows_with_a_bit() {
        assert_eq!(nonzero_rows(0), 0);
        assert_eq!(nonzero_rows(u64::MAX), 0xff);
        for k in 0..64 {
            assert_eq!(nonzero_rows(1 << k), 1 << (k / 8), "bit {k}");
        }
        for r in 0..8 {
            for b in 1..=255u64 {
                assert_eq!(nonzero_rows(b << (8 * r)), 1 << r, "row {r} byte {b}");
            }
        }
        assert_eq!(nonzero_rows(0x8000_0100_00ff_0001), 0b1010_0101);
        assert_eq!(nonzero_rows(0x0080_0000_7f00_0000), 0b0100_1000);
    }

    /// Bit `8r + c` moves to `8c + r`, for every single bit and for a mixed matrix.
    #[test]
    fn transpose8_moves_each_bit_across_the_diagonal() {
        for r in 0..8 {
            for c in 0..8 {
                assert_eq!(
                    transpose8(1 << (8 * r + c)),
                    1 << (8 * c + r),
                    "r {r} c {c}"
                );
            }
        }
        let x = 0x0123_4567_89ab_cdef_u64;
        assert_eq!(transpose8(transpose8(x)), x);
        assert_eq!(transpose8(0xff), 0x0101_0101_0101_0101);
    }
}
