//! Four f32 lanes for the 4-wide slab test, with the exact comparison semantics the test
//! needs on every instruction set.
//!
//! The slab test keeps a running interval with `if a > b { a } else { b }` and
//! `if a < b { a } else { b }` (a NaN operand leaves the bound unchanged, and equal values keep
//! the bound). x86's `MAXPS`/`MINPS` compute exactly these (Intel SDM: "if only one value is a
//! NaN, the second operand is returned"; equal values, zeros of either sign included, return
//! the second operand), so on x86 with SSE2 they are one instruction each; elsewhere the
//! comparisons and selects are written out (NEON's `vmaxq` propagates NaN, and glam's scalar
//! `max` ignores it, so neither is used). Every lane operation here is a single IEEE
//! operation, so the results are the same bits on every target.

#[cfg(all(
    any(target_arch = "x86", target_arch = "x86_64"),
    target_feature = "sse2"
))]
mod imp {
    #[cfg(target_arch = "x86")]
    use core::arch::x86::*;
    #[cfg(target_arch = "x86_64")]
    use core::arch::x86_64::*;

    /// Four f32 lanes (an SSE register).
    #[derive(Clone, Copy)]
    pub(crate) struct F4(__m128);

    // SAFETY (every `unsafe` below): the intrinsics need SSE/SSE2, which this module is compiled
    // for only when the target has them (`target_feature = "sse2"`); the loads and stores go
    // through references to `[f32; 4]`, valid for 16 bytes (unaligned access instructions).
    impl F4 {
        #[inline(always)]
        pub(crate) fn load(a: &[f32; 4]) -> Self {
            Self(unsafe { _mm_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        pub(crate) fn splat(x: f32) -> Self {
            Self(unsafe { _mm_set1_ps(x) })
        }
        #[inline(always)]
        pub(crate) fn to_array(self) -> [f32; 4] {
            let mut out = [0.0f32; 4];
            unsafe { _mm_storeu_ps(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        pub(crate) fn add(self, b: Self) -> Self {
            Self(unsafe { _mm_add_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn mul(self, b: Self) -> Self {
            Self(unsafe { _mm_mul_ps(self.0, b.0) })
        }
        /// Lane-wise `if self > b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn max_or(self, b: Self) -> Self {
            Self(unsafe { _mm_max_ps(self.0, b.0) })
        }
        /// Lane-wise `if self < b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn min_or(self, b: Self) -> Self {
            Self(unsafe { _mm_min_ps(self.0, b.0) })
        }
        /// Bit `i` set where `self[i] <= b[i]`.
        #[inline(always)]
        pub(crate) fn le_mask(self, b: Self) -> u32 {
            (unsafe { _mm_movemask_ps(_mm_cmple_ps(self.0, b.0)) }) as u32
        }
    }
}

#[cfg(not(all(
    any(target_arch = "x86", target_arch = "x86_64"),
    target_feature = "sse2"
)))]
mod imp {
    use glam::Vec4;

    /// Four f32 lanes (glam's `Vec4`: NEON on aarch64, scalar elsewhere).
    #[derive(Clone, Copy)]
    pub(crate) struct F4(Vec4);

    impl F4 {
        #[inline(always)]
        pub(crate) fn load(a: &[f32; 4]) -> Self {
            Self(Vec4::from_array(*a))
        }
        #[inline(always)]
        pub(crate) fn splat(x: f32) -> Self {
            Self(Vec4::splat(x))
        }
        #[inline(always)]
        pub(crate) fn to_array(self) -> [f32; 4] {
            self.0.to_array()
        }
        #[inline(always)]
        pub(crate) fn add(self, b: Self) -> Self {
            Self(self.0 + b.0)
        }
        #[inline(always)]
        pub(crate) fn mul(self, b: Self) -> Self {
            Self(self.0 * b.0)
        }
        /// Lane-wise `if self > b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn max_or(self, b: Self) -> Self {
            Self(Vec4::select(self.0.cmpgt(b.0), self.0, b.0))
        }
        /// Lane-wise `if self < b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn min_or(self, b: Self) -> Self {
            Self(Vec4::select(self.0.cmplt(b.0), self.0, b.0))
        }
        /// Bit `i` set where `self[i] <= b[i]`.
        #[inline(always)]
        pub(crate) fn le_mask(self, b: Self) -> u32 {
            self.0.cmple(b.0).bitmask()
        }
    }
}

pub(crate) use imp::F4;

/// A group of f32 lanes with the slab test's operations: [`F4`] everywhere, and on x86
/// [`avx::F8`], so that one generic loop tests a node in groups of either width. The
/// constructors take `self`, which vouches for the instruction set (an `F8` exists only on a
/// CPU with AVX2).
pub(crate) trait Lanes: Copy {
    /// The number of lanes.
    const LANES: usize;
    /// `row[start .. start + LANES]` (`None` past the row's end).
    fn load_from<const W: usize>(self, row: &[f32; W], start: usize) -> Option<Self>;
    /// `x` in every lane.
    fn splat_as(self, x: f32) -> Self;
    /// Writes the lanes to `out[start .. start + LANES]` (nothing past its end).
    fn store_to<const W: usize>(self, out: &mut [f32; W], start: usize);
    /// Lane-wise `self + b`.
    fn plus(self, b: Self) -> Self;
    /// Lane-wise `self * b`.
    fn times(self, b: Self) -> Self;
    /// Lane-wise `if self > b { self } else { b }`.
    fn max_or_b(self, b: Self) -> Self;
    /// Lane-wise `if self < b { self } else { b }`.
    fn min_or_b(self, b: Self) -> Self;
    /// Bit `i` set where `self[i] <= b[i]`.
    fn le_bits(self, b: Self) -> u32;
}

/// The `Lanes` methods that forward to a lane type's inherent `to_array`, `add`, `mul`,
/// `max_or`, `min_or` and `le_mask` (`F4` and `F8` spell them alike).
macro_rules! forward_lane_ops {
    () => {
        #[inline(always)]
        fn store_to<const W: usize>(self, out: &mut [f32; W], start: usize) {
            if let Some(dst) = out.get_mut(start..start + Self::LANES) {
                dst.copy_from_slice(&self.to_array());
            }
        }
        #[inline(always)]
        fn plus(self, b: Self) -> Self {
            self.add(b)
        }
        #[inline(always)]
        fn times(self, b: Self) -> Self {
            self.mul(b)
        }
        #[inline(always)]
        fn max_or_b(self, b: Self) -> Self {
            self.max_or(b)
        }
        #[inline(always)]
        fn min_or_b(self, b: Self) -> Self {
            self.min_or(b)
        }
        #[inline(always)]
        fn le_bits(self, b: Self) -> u32 {
            self.le_mask(b)
        }
    };
}

impl Lanes for F4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn load_from<const W: usize>(self, row: &[f32; W], start: usize) -> Option<Self> {
        Some(F4::load(row.get(start..start + 4)?.try_into().ok()?))
    }
    #[inline(always)]
    fn splat_as(self, x: f32) -> Self {
        F4::splat(x)
    }
    forward_lane_ops!();
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
impl Lanes for avx::F8 {
    const LANES: usize = 8;
    #[inline(always)]
    fn load_from<const W: usize>(self, row: &[f32; W], start: usize) -> Option<Self> {
        Some(avx::F8::load(
            self.avx(),
            row.get(start..start + 8)?.try_into().ok()?,
        ))
    }
    #[inline(always)]
    fn splat_as(self, x: f32) -> Self {
        avx::F8::splat(self.avx(), x)
    }
    forward_lane_ops!();
}

/// Eight f32 lanes in one AVX register, for the 8-wide slab test on x86 CPUs that have AVX2,
/// chosen at run time ([`Avx::detect`]): the same single IEEE operations as [`F4`]
/// (`VMAXPS`/`VMINPS` are `MAXPS`/`MINPS` on eight lanes, NaN and equal operands included),
/// so the results are the bits of two `F4` halves.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
pub(crate) mod avx {
    #[cfg(target_arch = "x86")]
    use core::arch::x86::*;
    #[cfg(target_arch = "x86_64")]
    use core::arch::x86_64::*;

    cpufeatures::new!(cpuid_avx, "avx", "avx2", "bmi1", "bmi2");

    /// Proof that the running CPU (and its OS) supports AVX, AVX2, BMI1 and BMI2 (the
    /// features every `#[target_feature]` build of the walks enables): only [`Avx::detect`]
    /// makes one, and every [`F8`] is made from one, which is what makes their intrinsics
    /// sound.
    #[derive(Clone, Copy)]
    pub(crate) struct Avx(());

    impl Avx {
        /// `Some` when the CPU and OS support AVX, AVX2, BMI1 and BMI2 (CPUID and XGETBV,
        /// read once and cached). The 8-lane operations are AVX ones; AVX2 lets the walk splat
        /// a register across eight lanes in one instruction (`VBROADCASTSS ymm, xmm`), which
        /// saves about 1 % of a query's instructions (`docs/performance.md`, phase 8). BMI1 and
        /// BMI2 are integer instructions only (`BLSR` for the walks' `m &= m - 1`, `SHLX` and
        /// `SHRX` for shifts by a register), which take 3 % off a packet query's instructions
        /// and 2 % off a single-ray one's (phase 25); Intel's and AMD's AVX2 CPUs have them
        /// all (from 2013 on: Haswell, Excavator). Other CPUs run the four-lane walk.
        #[inline]
        pub(crate) fn detect() -> Option<Self> {
            cpuid_avx::get().then_some(Self(()))
        }
    }

    /// Eight f32 lanes (an AVX register).
    #[derive(Clone, Copy)]
    pub(crate) struct F8(__m256);

    // SAFETY (every `unsafe` below): an `F8` is only made by `load` or `splat`, which take an
    // `Avx` token, so AVX is available whenever one exists; the loads and stores go through
    // references to `[f32; 8]`, valid for 32 bytes (unaligned access instructions).
    impl F8 {
        /// The token this value proves: it exists, so AVX does.
        #[inline(always)]
        pub(crate) fn avx(self) -> Avx {
            Avx(())
        }
        #[inline(always)]
        pub(crate) fn load(_: Avx, a: &[f32; 8]) -> Self {
            Self(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        pub(crate) fn splat(_: Avx, x: f32) -> Self {
            Self(unsafe { _mm256_set1_ps(x) })
        }
        #[inline(always)]
        pub(crate) fn to_array(self) -> [f32; 8] {
            let mut out = [0.0f32; 8];
            unsafe { _mm256_storeu_ps(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        pub(crate) fn add(self, b: Self) -> Self {
            Self(unsafe { _mm256_add_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn mul(self, b: Self) -> Self {
            Self(unsafe { _mm256_mul_ps(self.0, b.0) })
        }
        /// Lane-wise `if self > b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn max_or(self, b: Self) -> Self {
            Self(unsafe { _mm256_max_ps(self.0, b.0) })
        }
        /// Lane-wise `if self < b { self } else { b }`.
        #[inline(always)]
        pub(crate) fn min_or(self, b: Self) -> Self {
            Self(unsafe { _mm256_min_ps(self.0, b.0) })
        }
        /// Bit `i` set where `self[i] <= b[i]` (false for NaN, as `CMPLEPS`).
        #[inline(always)]
        pub(crate) fn le_mask(self, b: Self) -> u32 {
            (unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, b.0)) }) as u32
        }
        /// Lane-wise `if t0[i] <= t1[i] && t0[i] < self[i] { t0[i] } else { self[i] }`: a
        /// running minimum of the entry distances `t0` of the boxes a slab test hits.
        #[inline(always)]
        pub(crate) fn min_where_le(self, t0: Self, t1: Self) -> Self {
            unsafe {
                let hit = _mm256_cmp_ps::<_CMP_LE_OQ>(t0.0, t1.0);
                Self(_mm256_blendv_ps(self.0, _mm256_min_ps(t0.0, self.0), hit))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::F4;
    use crate::bvh::aabb::special_values;

    /// The lane operations equal their scalar definitions bit for bit on special values
    /// (NaN, ±0, ±inf, huge, tiny): the property the slab test's cross-target determinism
    /// rests on.
    #[test]
    fn lanes_match_their_scalar_definitions_bit_for_bit() {
        let mut draw = special_values(0x1a9e5);
        for _ in 0..20_000 {
            let a: [f32; 4] = core::array::from_fn(|_| draw());
            let b: [f32; 4] = core::array::from_fn(|_| draw());
            let (fa, fb) = (F4::load(&a), F4::load(&b));
            let max = fa.max_or(fb).to_array();
            let min = fa.min_or(fb).to_array();
            let add = fa.add(fb).to_array();
            let mul = fa.mul(fb).to_array();
            let mut le = 0;
            for i in 0..4 {
                let want_max = if a[i] > b[i] { a[i] } else { b[i] };
                let want_min = if a[i] < b[i] { a[i] } else { b[i] };
                assert_eq!(
                    max[i].to_bits(),
                    want_max.to_bits(),
                    "max {:?} {:?}",
                    a[i],
                    b[i]
                );
                assert_eq!(
                    min[i].to_bits(),
                    want_min.to_bits(),
                    "min {:?} {:?}",
                    a[i],
                    b[i]
                );
                let (s, m) = (a[i] + b[i], a[i] * b[i]);
                assert!(add[i].to_bits() == s.to_bits() || (s.is_nan() && add[i].is_nan()));
                assert!(mul[i].to_bits() == m.to_bits() || (m.is_nan() && mul[i].is_nan()));
                le |= u32::from(a[i] <= b[i]) << i;
            }
            assert_eq!(fa.le_mask(fb), le);
            assert_eq!(
                F4::splat(a[0]).to_array().map(f32::to_bits),
                [a[0].to_bits(); 4]
            );
        }
    }

    /// The AVX lanes equal two SSE/portable halves bit for bit, and `min_where_le` its scalar
    /// definition (on a CPU with AVX2; elsewhere there is nothing to compare).
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[test]
    fn avx_lanes_match_two_four_lane_halves_bit_for_bit() {
        use super::avx::{Avx, F8};
        let Some(avx) = Avx::detect() else {
            return;
        };
        let mut draw = special_values(0xa7c8);
        for _ in 0..20_000 {
            let a: [f32; 8] = core::array::from_fn(|_| draw());
            let b: [f32; 8] = core::array::from_fn(|_| draw());
            let (fa, fb) = (F8::load(avx, &a), F8::load(avx, &b));
            let bits = |x: [f32; 8]| x.map(f32::to_bits);
            let halves = |op: fn(F4, F4) -> F4| -> [u32; 8] {
                let lo = op(
                    F4::load(&[a[0], a[1], a[2], a[3]]),
                    F4::load(&[b[0], b[1], b[2], b[3]]),
                );
                let hi = op(
                    F4::load(&[a[4], a[5], a[6], a[7]]),
                    F4::load(&[b[4], b[5], b[6], b[7]]),
                );
                let (lo, hi) = (lo.to_array(), hi.to_array());
                core::array::from_fn(|i| if i < 4 { lo[i] } else { hi[i - 4] }.to_bits())
            };
            assert_eq!(bits(fa.max_or(fb).to_array()), halves(F4::max_or));
            assert_eq!(bits(fa.min_or(fb).to_array()), halves(F4::min_or));
            assert_eq!(bits(fa.add(fb).to_array()), halves(F4::add));
            assert_eq!(bits(fa.mul(fb).to_array()), halves(F4::mul));
            let le = |i: usize| {
                F4::load(&[a[i], a[i + 1], a[i + 2], a[i + 3]]).le_mask(F4::load(&[
                    b[i],
                    b[i + 1],
                    b[i + 2],
                    b[i + 3],
                ]))
            };
            assert_eq!(fa.le_mask(fb), le(0) | le(4) << 4);
            assert_eq!(bits(F8::splat(avx, a[0]).to_array()), [a[0].to_bits(); 8]);
            let c: [f32; 8] = core::array::from_fn(|_| draw());
            let want: [u32; 8] = core::array::from_fn(|i| {
                let take = b[i] <= c[i] && b[i] < a[i];
                if take { b[i] } else { a[i] }.to_bits()
            });
            let fc = F8::load(avx, &c);
            assert_eq!(bits(fa.min_where_le(fb, fc).to_array()), want);
        }
    }
}
