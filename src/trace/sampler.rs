//! The deterministic per-trace sampler: the uniform numbers a jittered light, a thin lens and
//! pixel jitter draw, from a caller-chosen seed, without allocation.

use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg32;

/// A stream of uniform numbers in `[0, 1)` (PCG32, O'Neill 2014, from `rand_pcg`), fully
/// determined by its seed: the same seed gives the same numbers on every target and from every
/// thread split, so sampled renders are reproducible bit for bit.
///
/// ```
/// use whitted::trace::Sampler;
/// let mut a = Sampler::new(7, 0);
/// let mut b = Sampler::new(7, 0);
/// let x = a.next_f32();
/// assert!((0.0..1.0).contains(&x));
/// assert_eq!(x.to_bits(), b.next_f32().to_bits());
/// assert_ne!(Sampler::new(7, 1).next_f32(), x); // another stream
/// ```
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg32,
}

/// Fibonacci hashing's multiplier `2^64/φ`: spreads consecutive stream numbers over the seed space.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

impl Sampler {
    /// The stream `stream` (e.g. a pixel index) of the family `seed` (e.g. a render's seed).
    /// Both are mixed by `rand_core`'s `seed_from_u64`, so nearby pairs give unrelated streams.
    ///
    /// ```
    /// # use whitted::trace::Sampler;
    /// let mut s = Sampler::new(0, 0);
    /// let (u, v) = (s.next_f32(), s.next_f32());
    /// assert_ne!(u, v);
    /// ```
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn new(seed: u64, stream: u64) -> Self {
        Sampler {
            rng: Pcg32::seed_from_u64(seed ^ stream.wrapping_mul(GOLDEN_GAMMA)),
        }
    }

    /// The next number, uniform on the 2^24 floats `k·2^-24`, `k ∈ [0, 2^24)`: every value is
    /// exact in f32 and strictly below 1.
    ///
    /// ```
    /// # use whitted::trace::Sampler;
    /// let mut s = Sampler::new(1, 2);
    /// let mean = (0..10_000).map(|_| s.next_f32() as f64).sum::<f64>() / 10_000.0;
    /// assert!((mean - 0.5).abs() < 0.01); // σ of the mean ≈ 0.0029
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn next_f32(&mut self) -> f32 {
        // The top 24 bits scaled by 2^-24: exact, in [0, 1).
        (self.rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two numbers, `(u, v)`, drawn in that order.
    ///
    /// ```
    /// # use whitted::trace::Sampler;
    /// let (mut a, mut b) = (Sampler::new(3, 3), Sampler::new(3, 3));
    /// let (u, v) = a.next_2d();
    /// assert_eq!((u, v), (b.next_f32(), b.next_f32()));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn next_2d(&mut self) -> (f32, f32) {
        let u = self.next_f32();
        let v = self.next_f32();
        (u, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_numbers_are_pinned() {
        // Regression pin: the stream of (seed 0, stream 0) by bit pattern. A change here changes
        // every sampled render.
        let mut s = Sampler::new(0, 0);
        let got: [u32; 3] = [s.next_f32(), s.next_f32(), s.next_f32()].map(f32::to_bits);
        assert_eq!(got, PINNED);
    }

    const PINNED: [u32; 3] = [1_032_744_648, 1_065_124_927, 1_033_912_728];

    #[test]
    fn values_are_multiples_of_2_pow_minus_24_below_one() {
        let mut s = Sampler::new(42, 9);
        for _ in 0..100_000 {
            let x = s.next_f32();
            assert!((0.0..1.0).contains(&x));
            let k = x * 16_777_216.0;
            assert_eq!(k, libm::floorf(k));
        }
    }

    #[test]
    fn streams_are_uncorrelated() {
        // Pearson correlation of neighbouring streams' first numbers over 20 000 pairs:
        // |r| < 4/sqrt(n) ≈ 0.028 for independent streams.
        let n = 20_000u64;
        let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let x = Sampler::new(5, i).next_f32() as f64;
            let y = Sampler::new(5, i + 1).next_f32() as f64;
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
        }
        let nf = n as f64;
        let cov = sxy / nf - sx / nf * sy / nf;
        let r = cov / ((sxx / nf - (sx / nf).powi(2)) * (syy / nf - (sy / nf).powi(2))).sqrt();
        assert!(r.abs() < 0.028, "r = {r}");
    }
}
