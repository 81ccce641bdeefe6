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
        pub(crate) fn sub(self, b: Self) -> Self {
            Self(unsafe { _mm_sub_ps(self.0, b.0) })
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
        pub(crate) fn sub(self, b: Self) -> Self {
            Self(self.0 - b.0)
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
            let sub = fa.sub(fb).to_array();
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
                let (s, m) = (a[i] - b[i], a[i] * b[i]);
                assert!(sub[i].to_bits() == s.to_bits() || (s.is_nan() && sub[i].is_nan()));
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
}
