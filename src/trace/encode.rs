//! Display encoding of linear radiance, shared by Rust and C hosts so both write the same bytes.

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to [0, 1]; NaN maps to 0.
///
/// ```
/// use whitted::trace::srgb_encode;
/// assert_eq!(srgb_encode(0.0), 0.0);
/// assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
/// assert!((srgb_encode(0.5) - 0.735_356_7).abs() < 1e-6);
/// ```
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    // `max`/`min` map NaN to 0, where `clamp` would keep it.
    #[allow(clippy::manual_clamp)]
    let c = linear.max(0.0).min(1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * libm::powf(c, 1.0 / 2.4) - 0.055
    }
}

/// Encodes linear RGB floats to 8-bit sRGB, `out.len()` values (extra input is ignored; a
/// shorter input leaves the rest of `out` untouched). Returns how many bytes were written.
///
/// ```
/// use whitted::trace::encode_srgb8;
/// let mut px = [0u8; 3];
/// assert_eq!(encode_srgb8(&[0.0, 1.0, 2.0], &mut px), 3);
/// assert_eq!(px, [0, 255, 255]);
/// ```
pub fn encode_srgb8(linear: &[f32], out: &mut [u8]) -> usize {
    let mut n = 0;
    for (o, &c) in out.iter_mut().zip(linear) {
        // In [0, 255.5): the cast cannot saturate.
        *o = (srgb_encode(c) * 255.0 + 0.5) as u8;
        n += 1;
    }
    n
}

/// Encodes linear values to bytes by a linear exposure, `⌊offset + gain·x⌋` clamped to
/// `[0, 255]` (NaN maps to 0), `out.len()` values as [`encode_srgb8`]. This is the business
/// card's display transform: it truncates `13 + 3.5·Σ samples` to a byte, i.e. `offset = 13`,
/// `gain = 3.5·64` for the mean of its 64 samples. Returns how many bytes were written.
///
/// ```
/// use whitted::trace::encode_linear8;
/// let mut px = [0u8; 4];
/// assert_eq!(encode_linear8(&[0.0, 0.5, 2.0, f32::NAN], 224.0, 13.0, &mut px), 4);
/// assert_eq!(px, [13, 125, 255, 0]); // 13 + 112 = 125; 461 clamps to 255
/// ```
pub fn encode_linear8(linear: &[f32], gain: f32, offset: f32, out: &mut [u8]) -> usize {
    let mut n = 0;
    for (o, &c) in out.iter_mut().zip(linear) {
        // `max`/`min` map NaN to 0; the cast truncates towards zero.
        #[allow(clippy::manual_clamp)]
        let e = (offset + gain * c).max(0.0).min(255.0);
        *o = e as u8;
        n += 1;
    }
    n
}
