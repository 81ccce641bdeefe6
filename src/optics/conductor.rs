use super::fresnel::clamp_cos;
use glam::Vec3;

/// A minimal f64 complex number for the conductor Fresnel equations.
#[derive(Clone, Copy)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    #[inline]
    fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    #[inline]
    fn add(self, o: Self) -> Self {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    #[inline]
    fn sub(self, o: Self) -> Self {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    #[inline]
    fn mul(self, o: Self) -> Self {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    #[inline]
    fn scale(self, s: f64) -> Self {
        Complex::new(self.re * s, self.im * s)
    }
    /// |z|².
    #[inline]
    fn norm(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    /// |z / w|² = |z|² / |w|², without forming the quotient.
    #[inline]
    fn norm_ratio(self, w: Self) -> f64 {
        self.norm() / w.norm()
    }
    #[inline]
    fn div(self, w: Self) -> Self {
        let d = w.norm();
        Complex::new(
            (self.re * w.re + self.im * w.im) / d,
            (self.im * w.re - self.re * w.im) / d,
        )
    }
    /// Principal square root (branch cut on the negative real axis, result with re >= 0).
    #[inline]
    fn sqrt(self) -> Self {
        let r = libm::hypot(self.re, self.im);
        if r == 0.0 {
            return Complex::new(0.0, 0.0);
        }
        let t = libm::sqrt(0.5 * (r + libm::fabs(self.re)));
        let u = 0.5 * self.im / t;
        if self.re >= 0.0 {
            Complex::new(t, u)
        } else {
            Complex::new(libm::fabs(u), libm::copysign(t, self.im))
        }
    }
}

/// Exact unpolarized Fresnel reflectance of a conductor (or absorbing dielectric) with complex
/// index of refraction `eta + i k` relative to the outside medium, for one channel.
///
/// The Fresnel equations with a complex index (Born & Wolf §14.2; pbrt-v4 `FrComplex`):
/// sin²θt = sin²θi/η², cos θt = sqrt(1 - sin²θt) (principal root),
/// r∥ = (η cos θi - cos θt)/(η cos θi + cos θt), r⊥ = (cos θi - η cos θt)/(cos θi + η cos θt),
/// R = (|r∥|² + |r⊥|²)/2, evaluated in f64 and rounded once.
///
/// `cos_i` is |cos θi| clamped to [0, 1]. `k = 0` reduces to
/// [`fresnel_dielectric`](crate::fresnel_dielectric)`(cos_i, 1.0, eta)` (including total
/// internal reflection for eta < 1); eta = 1, k = 0 is no interface and gives 0; grazing
/// incidence gives 1. NaN for NaN/infinite `cos_i`, an `eta` that is NaN, infinite or <= 0, or a
/// `k` that is NaN, infinite or < 0.
///
/// ```
/// use whitted::fresnel_conductor_scalar;
/// // Normal incidence: ((η-1)² + k²)/((η+1)² + k²).
/// let r = fresnel_conductor_scalar(1.0, 1.5, 3.0);
/// assert!((r - (0.25 + 9.0) / (6.25 + 9.0)).abs() < 1e-7);
/// assert_eq!(fresnel_conductor_scalar(0.0, 1.5, 3.0), 1.0);
/// assert_eq!(fresnel_conductor_scalar(0.5, 1.5, 0.0), whitted::fresnel_dielectric(0.5, 1.0, 1.5));
/// assert!(fresnel_conductor_scalar(0.5, 1.5, -1.0).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn fresnel_conductor_scalar(cos_i: f32, eta: f32, k: f32) -> f32 {
    let Some(c) = clamp_cos(cos_i) else {
        return f32::NAN;
    };
    if !(eta.is_finite() && eta > 0.0 && k.is_finite() && k >= 0.0) {
        return f32::NAN;
    }
    if eta == 1.0 && k == 0.0 {
        return 0.0; // no interface (the formulas give 0/0 at grazing)
    }
    let c = c as f64;
    let eta = Complex::new(eta as f64, k as f64);
    let sin2_i = (1.0 - c) * (1.0 + c);
    let sin2_t = Complex::new(sin2_i, 0.0).div(eta.mul(eta));
    let cos_t = Complex::new(1.0, 0.0).sub(sin2_t).sqrt();
    let eta_cos_i = eta.scale(c);
    let r_parl = eta_cos_i.sub(cos_t).norm_ratio(eta_cos_i.add(cos_t));
    let ci = Complex::new(c, 0.0);
    let eta_cos_t = eta.mul(cos_t);
    let r_perp = ci.sub(eta_cos_t).norm_ratio(ci.add(eta_cos_t));
    (0.5 * (r_parl + r_perp)) as f32
}

/// Exact unpolarized Fresnel reflectance of a conductor with complex index `eta + i k` per
/// channel (pbrt-v4 `FrComplex` per RGB channel; see [`fresnel_conductor_scalar`] for the
/// formula and special cases, applied to each channel independently).
///
/// ```
/// use whitted::{fresnel_conductor, Vec3};
/// // Aluminium-like (pbrt's Al at about 650, 550, 450 nm).
/// let eta = Vec3::new(1.657, 0.880, 0.521);
/// let k = Vec3::new(9.224, 6.270, 4.837);
/// let r = fresnel_conductor(1.0, eta, k);
/// assert!(r.min_element() > 0.9 && r.max_element() < 1.0);
/// assert_eq!(fresnel_conductor(0.0, eta, k), Vec3::ONE);
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    Vec3::new(
        fresnel_conductor_scalar(cos_i, eta.x, k.x),
        fresnel_conductor_scalar(cos_i, eta.y, k.y),
        fresnel_conductor_scalar(cos_i, eta.z, k.z),
    )
}
