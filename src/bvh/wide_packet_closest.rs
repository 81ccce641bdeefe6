//! Closest hits of many rays in packets of up to eight: one walk of a validated 8-wide BVH per
//! packet, whose rays may point anywhere, each ray testing only the boxes and triangles its
//! own walk would reach, so that every answer is the single-ray query's, bit for bit.
//!
//! A single-ray walk is one chain of dependent steps (a node's load, its box test, the next
//! node); a packet walk tests each of a node's rays independently, which the processor
//! overlaps, and reads the node once for all of them (`docs/performance.md`, phase 20).

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::lanes::avx::{Avx, F8};
use super::node::BvhError;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::traverse::far_bound;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_node::{EMPTY_CHILD, EMPTY_SLOT};
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_packet::{nonzero_rows, or_record, packet_isa, transpose8};
use super::wide_packet::{ray_by_ray, Test, WidePacketStack, PACKET};
use super::wide_traverse::wide_stack_size;
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
use super::wide_traverse::{slot_index, WideBvh};
use super::wide_validate::ValidWideBvh;
use crate::geometry::Deferred;
use crate::{Hit, Ray, Triangle4};

/// A pending child of a closest-hit packet walk: the child (as a node's `child` and `count`
/// slots), the rays whose box tests hit it and the nearest of their entry distances.
#[cfg_attr(
    not(any(target_arch = "x86", target_arch = "x86_64")),
    allow(dead_code)
)]
#[derive(Clone, Copy)]
pub(super) struct PacketPending {
    child: u32,
    count: u32,
    rays: u32,
    t_entry: f32,
}

impl PacketPending {
    /// An entry that is never read (the scratch's initial value).
    pub(super) const EMPTY: Self = Self {
        child: 0,
        count: 0,
        rays: 0,
        t_entry: 0.0,
    };
}

/// The per-ray state of a closest-hit packet walk, one lane per ray of the packet.
#[cfg_attr(
    not(any(target_arch = "x86", target_arch = "x86_64")),
    allow(dead_code)
)]
#[derive(Clone, Copy)]
pub(super) struct ClosestRays {
    /// The nearest candidate so far (its block's index and the candidate), as the single-ray
    /// walk's `best`. When another candidate at its `t` is another primitive, or the same
    /// one with other bits, the ray has a tie.
    best: [Option<(usize, Deferred)>; PACKET],
    /// The candidate's `t` (the ray's `t_max` without one): the single-ray walk's `t_max`.
    t_max: [f32; PACKET],
    /// [`far_bound`] of `t_max`, the box tests' padded far end (`-inf` for a ray that is not
    /// in the walk, which no pop keeps).
    t_far: [f32; PACKET],
    /// The end of the segment the block tests take: the ray's `t_max` until a candidate,
    /// then the next `f32` above the candidate's `t`, so that a candidate at exactly that
    /// `t` is seen.
    cut: [f32; PACKET],
    /// True if the candidate has a tie (see `best`).
    tie: [bool; PACKET],
}

impl ClosestRays {
    /// State that is never read (the scratch's initial value).
    pub(super) const fn new() -> Self {
        Self {
            best: [None; PACKET],
            t_max: [0.0; PACKET],
            t_far: [0.0; PACKET],
            cut: [0.0; PACKET],
            tie: [false; PACKET],
        }
    }
}

/// The closest-hit answer of a query: its primitive id and hit, `None` for a miss.
type Nearest = Option<(u32, Hit)>;

/// The next `f32` above a positive finite `t` (`+inf` above the largest): the end of a
/// segment `(t_min, end)` that holds `t` itself and nothing farther.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[inline(always)]
fn just_above(t: f32) -> f32 {
    f32::from_bits(t.to_bits().wrapping_add(1))
}

impl<const W: usize> ValidWideBvh<'_, W> {
    /// `out[i] = closest_triangle_with(stack, &rays[i], blocks).ok().flatten()` for every ray
    /// (pairs as `zip` does: the shorter of `rays` and `out` sets how many), with the
    /// watertight test: the same primitive and hit, to the bit, computed by one walk per
    /// packet of up to eight consecutive rays. Returns the first error a ray's query met,
    /// after answering every ray (such a ray's answer, and those of its packet, are then
    /// `None`).
    ///
    /// A packet walk visits a node once for all the rays whose own walks reach it, tests
    /// each ray's boxes with that ray's own test and segment (which shrinks as the ray finds
    /// hits), and tests a ray's triangles only in the leaves its box tests reach, so each ray
    /// finds its nearest hit as its single-ray walk does. The rays of a packet may point
    /// anywhere (each reads its own octant's planes). Children are visited nearest first for
    /// the packet (by the least entry distance among the rays that hit them), which is not
    /// each ray's own order, so the packet walk also notes any other primitive at exactly the
    /// nearest `t`: where two primitives tie, the single-ray walk keeps the one it meets
    /// first, so such a ray is answered by the single-ray query itself.
    ///
    /// It pays where consecutive rays visit common nodes: primary rays (1.18–1.26× the
    /// single-ray query on the bench's meshes), diffuse bounces that start close together
    /// (the bunny's 1.17×, sponza's 1.06×). Where the rays part at once, a node visit
    /// carries few rays and costs more than a single-ray one (the kitchen's diffuse bounces,
    /// 2.45 rays a visit: 0.97×): `docs/performance.md`, phases 20 and 21.
    ///
    /// Packets need AVX2 (detected at run time, once) and an 8-wide tree; rays whose
    /// segment starts before the origin (`t_min < 0`), invalid rays, other CPUs and other
    /// widths take the single-ray query, ray by ray.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8PacketStack, Bvh8Stack}, Ray, Vec3};
    /// // Two triangles at z = -2 and z = -1 over the unit square's lower-left half.
    /// let tris = [[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)],
    ///             [Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, -1.0), Vec3::new(0.0, 1.0, -1.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    /// // Down the z axis from points along x = y; inside the triangles while x + y <= 1.
    /// let rays: Vec<Ray> = (0..10)
    ///     .map(|i| Ray::new(Vec3::new(0.1 * i as f32, 0.1 * i as f32, 0.0), -Vec3::Z))
    ///     .collect();
    /// let mut out = [None; 10];
    /// valid.closest_triangles_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out).unwrap();
    /// assert_eq!(out[2].map(|(id, hit)| (id, hit.t)), Some((1, 1.0)));
    /// assert!(out[6].is_none());
    /// // The single-ray query, ray by ray, answers the same.
    /// let mut stack = Bvh8Stack::new();
    /// for (ray, o) in rays.iter().zip(out) {
    ///     assert_eq!(valid.closest_triangle_with(&mut stack, ray, &blocks), Ok(o));
    /// }
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn closest_triangles_packets<const N: usize>(
        &self,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [Nearest],
    ) -> Result<(), BvhError> {
        self.closest_packets(Test::Watertight, scratch, rays, blocks, out)
    }

    /// [`ValidWideBvh::closest_triangles_packets`] with the Möller–Trumbore test: the same
    /// answers as [`ValidWideBvh::closest_triangle_fast_with`] ray by ray.
    ///
    /// ```
    /// use whitted::{bvh::{build_bvh8, BuildQuality, Bvh8PacketStack}, Ray, Vec3};
    /// let tris = [[Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, -1.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]];
    /// let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    /// let blocks = owned.triangle_blocks(&tris);
    /// let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    /// let rays = [Ray::new(Vec3::ZERO, -Vec3::Z), Ray::new(Vec3::ZERO, Vec3::Z)];
    /// let mut out = [None; 2];
    /// valid.closest_triangles_fast_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out).unwrap();
    /// assert_eq!(out[0].map(|(id, hit)| (id, hit.t)), Some((0, 2.0)));
    /// assert!(out[1].is_none());
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn closest_triangles_fast_packets<const N: usize>(
        &self,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [Nearest],
    ) -> Result<(), BvhError> {
        self.closest_packets(Test::Fast, scratch, rays, blocks, out)
    }

    /// The closest-hit packet queries: packets on AVX2 CPUs for non-empty 8-wide trees, else
    /// the single-ray loop.
    #[inline(always)]
    fn closest_packets<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [Nearest],
    ) -> Result<(), BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if let Some(avx) = packet_isa::<W>(self.bvh.nodes.len()) {
            // SAFETY: `packet_isa` found AVX, AVX2, BMI1 and BMI2 and a non-empty 8-wide tree;
            // the tree is validated and `N` large enough.
            return unsafe { self.closest_packets_avx::<N>(avx, test, scratch, rays, blocks, out) };
        }
        ray_by_ray(rays, out, None, |ray| {
            self.closest_single(test, scratch, ray, blocks)
        })
    }

    /// One ray's single-ray query: [`ValidWideBvh::closest_triangle_with`] or
    /// [`ValidWideBvh::closest_triangle_fast_with`], through their trusted walks (the
    /// no-panic proof does not see through a call of one proven function from another).
    #[inline(always)]
    fn closest_single<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Nearest, BvhError> {
        const { assert!(N >= wide_stack_size(W)) };
        let stack = &mut scratch.stack;
        // SAFETY: `self` is validated and `N >= wide_stack_size(W)` (checked above).
        unsafe {
            match test {
                Test::Watertight => self.bvh.closest_triangle_in::<true, N>(stack, ray, blocks),
                Test::Fast => self
                    .bvh
                    .closest_triangle_fast_in::<true, N>(stack, ray, blocks),
            }
        }
    }

    /// [`ValidWideBvh::closest_single`] out of line, for the packet driver's rare rays (not
    /// taken, or with a tie): inlined, its walk made the driver a 27 KB function whose loops
    /// ran 12 % slower (`docs/performance.md`, phase 20).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[cold]
    #[inline(never)]
    fn closest_alone<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Nearest, BvhError> {
        self.closest_single(test, scratch, ray, blocks)
    }

    /// The query finishing every candidate ([`WideBvh::closest_triangle_exact`] or its
    /// Möller–Trumbore twin), for a ray whose deferred candidate was rejected, out of line
    /// as [`ValidWideBvh::closest_alone`].
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[cold]
    #[inline(never)]
    fn closest_exact<const N: usize>(
        &self,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        ray: &Ray,
        blocks: &[Triangle4],
    ) -> Result<Nearest, BvhError> {
        let stack = &mut scratch.stack;
        match test {
            Test::Watertight => self.bvh.closest_triangle_exact(stack, ray, blocks),
            Test::Fast => self.bvh.closest_triangle_fast_exact(stack, ray, blocks),
        }
    }

    /// [`ValidWideBvh::closest_packets`] on an AVX2 CPU.
    ///
    /// # Safety
    /// `W == 8`, `nodes` is not empty and `N >= wide_stack_size(W)` (the token proves AVX,
    /// AVX2, BMI1 and BMI2, validation the tree).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2")]
    unsafe fn closest_packets_avx<const N: usize>(
        &self,
        avx: Avx,
        test: Test,
        scratch: &mut WidePacketStack<N>,
        rays: &[Ray],
        blocks: &[Triangle4],
        out: &mut [Nearest],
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
            // The rays the packet takes; the others are answered at once.
            let mut live = 0u32;
            for (r, (ray, o)) in chunk.iter().zip(answers.iter_mut()).enumerate() {
                let r = r & (PACKET - 1);
                if scratch.take::<W>(test, r, ray) {
                    // `far_bound(ray.t_max)`, which the set-up made.
                    let t_far = scratch.rays[r].t_far;
                    let c = &mut scratch.closest;
                    (c.best[r], c.tie[r]) = (None, false);
                    (c.t_max[r], c.t_far[r], c.cut[r]) = (ray.t_max, t_far, ray.t_max);
                    live |= 1 << r;
                    continue;
                }
                // Out of the walk: no pop keeps it.
                scratch.closest.t_far[r] = f32::NEG_INFINITY;
                *o = or_record(
                    self.closest_alone(test, scratch, ray, blocks),
                    None,
                    &mut status,
                );
            }
            if live == 0 {
                continue;
            }
            // SAFETY: the caller's contract; `live` names rays set up above.
            let walk = unsafe {
                match test {
                    Test::Watertight => {
                        self.closest_packet_walk::<N, false>(avx, scratch, chunk, live, blocks)
                    }
                    Test::Fast => {
                        self.closest_packet_walk::<N, true>(avx, scratch, chunk, live, blocks)
                    }
                }
            };
            if let Err(e) = walk {
                // The packet's rays answer `None`.
                status = status.and(Err(e));
                let mut m = live;
                while m != 0 {
                    let r = m.trailing_zeros() as usize;
                    m &= m - 1;
                    if let Some(o) = answers.get_mut(r) {
                        *o = None;
                    }
                }
                continue;
            }
            // Each ray's ending, as the single-ray query's (`finish_deferred!`); a ray with a
            // tie is answered by the single-ray query.
            let mut m = live;
            while m != 0 {
                let r = m.trailing_zeros() as usize;
                m &= m - 1;
                let (Some(ray), Some(o)) = (chunk.get(r), answers.get_mut(r)) else {
                    continue;
                };
                let tie = scratch.closest.tie.get(r) == Some(&true);
                let best = scratch.closest.best.get(r).copied().flatten();
                // Each case writes its answer itself: an answer built first and then copied
                // was read back before its stores had landed (a failed store-to-load
                // forward per ray).
                match best {
                    _ if tie => {
                        let answer = self.closest_alone(test, scratch, ray, blocks);
                        *o = or_record(answer, None, &mut status);
                    }
                    None => *o = None,
                    Some((b, d)) => {
                        match blocks.get(b).map(|block| (block, d.finish(block, ray))) {
                            Some((block, Some(hit))) => {
                                *o = Some((
                                    block.ids.get(d.lane).copied().unwrap_or(EMPTY_SLOT),
                                    hit,
                                ));
                            }
                            // A rejected candidate (see `finish_deferred!`): the query that
                            // finishes every candidate, as the single-ray query's ending.
                            _ => {
                                let answer = self.closest_exact(test, scratch, ray, blocks);
                                *o = or_record(answer, None, &mut status);
                            }
                        }
                    }
                }
            }
        }
        status
    }

    /// One packet's walk: the rays `live` (bits of `chunk`, set up in `scratch`) through the
    /// tree, with the watertight test or, if `FAST`, Möller–Trumbore (one function each, so
    /// that each inlines its block test). A node is visited with the rays whose own walk
    /// would visit it: those whose box test at the parent hit it and whose segment (shrunk by
    /// their hits since) still reaches the nearest entry among them. Each ray runs its own
    /// box test there (with its octant's planes and its segment); the 8×8 bit matrix of rays
    /// by children is transposed into each child's rays (where one child is hit, its rays
    /// are those with any hit, [`nonzero_rows`]). The walk descends into the child nearest to
    /// any of its rays and pushes the others farthest deepest. A leaf tests each of its rays'
    /// triangles with the single-ray query's block test on the segment up to just above the
    /// ray's nearest candidate: a nearer candidate replaces it; another primitive at exactly
    /// its `t` (or the same primitive with other bits, [`Triangle4::same_lane`]) marks a tie.
    /// Leaves the candidates and their ties in `scratch`.
    ///
    /// A visit pushes at most `W - 1` entries, so a validated tree needs at most
    /// [`wide_stack_size`]`(W)`, as the single-ray walk.
    ///
    /// # Safety
    /// [`ValidWideBvh::closest_packets_avx`]'s.
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2")]
    #[inline(never)]
    unsafe fn closest_packet_walk<const N: usize, const FAST: bool>(
        &self,
        avx: Avx,
        scratch: &mut WidePacketStack<N>,
        chunk: &[Ray],
        live: u32,
        blocks: &[Triangle4],
    ) -> Result<(), BvhError> {
        let WidePacketStack {
            rays,
            pre,
            pending,
            closest: c,
            ..
        } = scratch;
        let nodes = self.bvh.nodes;
        // Each ray's entry and exit rows (its octant's), as a reference into the static
        // table, looked up once per walk. (Copied into the scratch at the set-up instead,
        // they were built on the stack and read back before those stores had landed: two
        // failed store-to-load forwards per ray. Copied into an array here, they cost about
        // 90 instructions a walk, and each ray's box test 2 more for the array's 48-byte
        // stride: docs/performance.md, phase 26.)
        let rows: [_; PACKET] = core::array::from_fn(|r| rays[r].rows::<W>());
        let mut len = 0usize;
        // The root (`nodes` is not empty), with every ray.
        let (mut child, mut count, mut mask) = (0u32, 0u32, live);
        loop {
            if mask != 0 {
                if count != 0 {
                    let leaf = WideBvh::<W>::leaf_blocks(child, count, blocks)?;
                    let first = (child / 4) as usize;
                    let mut m = mask;
                    while m != 0 {
                        let r = (m.trailing_zeros() as usize) & (PACKET - 1);
                        m &= m - 1;
                        let Some(ray) = chunk.get(r) else {
                            continue;
                        };
                        let (mut t_max, mut cut) = (c.t_max[r], c.cut[r]);
                        let mut found = false;
                        for (k, block) in leaf.iter().enumerate() {
                            let candidate = if FAST {
                                block.closest_fast_deferred(ray, cut)
                            } else {
                                block.closest_deferred_inline(&pre[r], ray, cut)
                            };
                            let Some(d) = candidate else {
                                continue;
                            };
                            if d.t < t_max {
                                (t_max, cut) = (d.t, just_above(d.t));
                                (c.best[r], c.tie[r]) = (Some((first + k, d)), false);
                                found = true;
                            } else if !c.best[r].is_some_and(|(b, bd)| {
                                blocks
                                    .get(b)
                                    .is_some_and(|bb| bb.same_lane(bd.lane, block, d.lane))
                            }) {
                                // `d.t == t_max` (below `cut`, not below `t_max`): another
                                // primitive at the candidate's `t`, or the same one with
                                // other bits.
                                c.tie[r] = true;
                            }
                        }
                        // Only when it changed: the pops read `t_far` as one 8-lane load,
                        // which a recent store to one lane stalls (a failed store-to-load
                        // forward).
                        if found {
                            (c.t_max[r], c.t_far[r], c.cut[r]) = (t_max, far_bound(t_max), cut);
                        }
                    }
                } else {
                    // SAFETY: as in the single-ray walk: `child` is the root (`nodes` is not
                    // empty) or an inner child whose box a valid ray of the packet entered,
                    // which no valid ray does for an empty child; a validated tree's inner
                    // children index `nodes`.
                    let node = unsafe { nodes.get_unchecked(child as usize) };
                    // Row r (a byte) of `hits`: the children ray r's box test hits; lane c
                    // of `near`: the least entry distance among the rays that hit child c.
                    let mut hits = 0u64;
                    let mut any = 0u32;
                    let mut near = F8::splat(avx, f32::INFINITY);
                    let mut m = mask;
                    while m != 0 {
                        let r = (m.trailing_zeros() as usize) & (PACKET - 1);
                        m &= m - 1;
                        let (t0, t1) = rays[r].test_lanes::<W>(avx, node, rows[r], c.t_far[r]);
                        let h = t0.le_mask(t1);
                        hits |= u64::from(h) << (8 * r);
                        any |= h;
                        near = near.min_where_le(t0, t1);
                    }
                    if any != 0 {
                        if any & (any - 1) == 0 {
                            // One child hit: every ray that hit one hit it; nothing to push.
                            let k = slot_index::<W>(any.trailing_zeros());
                            child = node.child.get(k).copied().unwrap_or(EMPTY_CHILD);
                            count = node.count.get(k).copied().unwrap_or(0);
                            mask = nonzero_rows(hits);
                            continue;
                        }
                        let near = near.to_array();
                        // One ray: it is every hit child's (no transpose).
                        let by_child = if mask & (mask - 1) == 0 {
                            u64::from(mask) * 0x0101_0101_0101_0101
                        } else {
                            transpose8(hits)
                        };
                        let rays_of = |c: usize| (by_child >> (8 * (c & 7))) as u32 & 0xff;
                        let at = |c: usize| PacketPending {
                            child: node.child.get(c).copied().unwrap_or(EMPTY_CHILD),
                            count: node.count.get(c).copied().unwrap_or(0),
                            rays: rays_of(c),
                            t_entry: near[c & 7],
                        };
                        // Keep the nearest in hand and insert the others into the top of
                        // the stack, farthest deepest (ties: the lower slot first), as the
                        // single-ray walk's `descend`.
                        let base = len;
                        let mut hand = at(slot_index::<W>(any.trailing_zeros()));
                        let mut rest = any & (any - 1);
                        while rest != 0 {
                            let next = at(slot_index::<W>(rest.trailing_zeros()));
                            rest &= rest - 1;
                            // Conditional moves, not a branch: which of the two is nearer
                            // is close to a coin toss (a branch here mispredicted 41 % of the
                            // time; docs/performance.md, phase 26).
                            let nearer = next.t_entry < hand.t_entry;
                            let p = core::hint::select_unpredictable(nearer, hand, next);
                            hand = core::hint::select_unpredictable(nearer, next, hand);
                            // Below every pending sibling with `t_entry <=` its own.
                            let mut k = len;
                            while k > base {
                                let Some(&prev) = pending.get(k - 1) else {
                                    break;
                                };
                                if prev.t_entry > p.t_entry {
                                    break;
                                }
                                if let Some(s) = pending.get_mut(k) {
                                    *s = prev;
                                }
                                k -= 1;
                            }
                            // A validated tree's depth bound keeps `len < N` (above).
                            *pending.get_mut(k).ok_or(BvhError::StackOverflow)? = p;
                            len += 1;
                        }
                        (child, count, mask) = (hand.child, hand.count, hand.rays);
                        continue;
                    }
                }
            }
            // Pop the nearest pending child that one of its rays still reaches, with those
            // rays.
            let t_far = F8::load(avx, &c.t_far);
            loop {
                let Some(top) = len.checked_sub(1) else {
                    return Ok(());
                };
                len = top;
                let Some(p) = pending.get(top) else {
                    return Ok(());
                };
                let keep = p.rays & F8::splat(avx, p.t_entry).le_mask(t_far);
                if keep != 0 {
                    (child, count, mask) = (p.child, p.count, keep);
                    break;
                }
            }
        }
    }
}
