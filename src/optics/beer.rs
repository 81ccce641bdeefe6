use glam::Vec3;

/// Beer's law transmittance exp(-σ x) per channel: the fraction of light left after a
/// distance `distance` through a homogeneous medium with attenuation coefficient `sigma`
/// (Beer–Lambert law, the seed's I(x) = I0 e^(-c x); pbrt-v4 `Transmittance` for a
/// homogeneous medium).
///
/// Channels are independent ([`beer_scalar`] each). Special cases, per channel:
/// σ = 0 or `distance` = 0 gives exactly 1 (even with the other factor infinite: no 0·∞);
/// σ = ∞ or `distance` = ∞ otherwise gives 0; a negative or NaN σ or `distance` gives NaN
/// (-0.0 counts as 0). σ·x is formed exactly in f64 and `libm::exp` is rounded once, so each
/// channel is within 1 ulp of exact, subnormal results included.
///
/// ```
/// use whitted::{beer, Vec3};
/// let t = beer(Vec3::new(0.0, 1.0, 2.0), 0.5);
/// assert_eq!(t.x, 1.0);
/// assert!((t.y - (-0.5f32).exp()).abs() < 1e-7);
/// assert!((t.z - (-1.0f32).exp()).abs() < 1e-7);
/// assert_eq!(beer(Vec3::ZERO, f32::INFINITY), Vec3::ONE);
/// assert!(beer(Vec3::ONE, -1.0).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn beer(sigma: Vec3, distance: f32) -> Vec3 {
    Vec3::new(
        beer_scalar(sigma.x, distance),
        beer_scalar(sigma.y, distance),
        beer_scalar(sigma.z, distance),
    )
}

/// Beer's law transmittance exp(-σ x) of one channel; the per-channel kernel of [`beer`], with
/// the same special cases (σ = 0 or x = 0 gives 1, a negative or NaN argument gives NaN).
///
/// ```
/// use whitted::beer_scalar;
/// assert_eq!(beer_scalar(0.0, f32::INFINITY), 1.0);
/// assert_eq!(beer_scalar(f32::INFINITY, 0.0), 1.0);
/// assert_eq!(beer_scalar(1.0, f32::INFINITY), 0.0);
/// assert!((beer_scalar(2.0, 1.5) - (-3.0f32).exp()).abs() < 1e-8);
/// assert!(beer_scalar(f32::NAN, 0.0).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn beer_scalar(sigma: f32, distance: f32) -> f32 {
    if sigma.is_nan() || distance.is_nan() || sigma < 0.0 || distance < 0.0 {
        return f32::NAN;
    }
    if sigma == 0.0 || distance == 0.0 {
        return 1.0;
    }
    libm::exp(-(sigma as f64 * distance as f64)) as f32
}
