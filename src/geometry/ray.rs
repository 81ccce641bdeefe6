use glam::Vec3;

/// A ray `origin + t * dir` restricted to `t` in the open interval `(t_min, t_max)`.
///
/// `dir` need not be unit length; `t` is measured in units of `dir`.
///
/// ```
/// use whitted::{Ray, Vec3};
/// let r = Ray::new(Vec3::ZERO, Vec3::X);
/// assert_eq!(r.at(2.0), Vec3::new(2.0, 0.0, 0.0));
/// assert_eq!((r.t_min, r.t_max), (0.0, f32::INFINITY));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Its direction (any non-zero length).
    pub dir: Vec3,
    /// Hits must have `t > t_min`.
    pub t_min: f32,
    /// Hits must have `t < t_max`.
    pub t_max: f32,
}

impl Ray {
    /// A ray over `(0, +inf)`.
    ///
    /// ```
    /// # use whitted::{Ray, Vec3};
    /// assert_eq!(Ray::new(Vec3::ZERO, Vec3::Y).dir, Vec3::Y);
    /// ```
    #[inline]
    pub const fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// A ray over `(t_min, t_max)`.
    ///
    /// ```
    /// # use whitted::{Ray, Vec3};
    /// let r = Ray::segment(Vec3::ZERO, Vec3::Y, 1e-3, 10.0);
    /// assert_eq!((r.t_min, r.t_max), (1e-3, 10.0));
    /// ```
    #[inline]
    pub const fn segment(origin: Vec3, dir: Vec3, t_min: f32, t_max: f32) -> Self {
        Self {
            origin,
            dir,
            t_min,
            t_max,
        }
    }

    /// The point `origin + t * dir`.
    ///
    /// ```
    /// # use whitted::{Ray, Vec3};
    /// assert_eq!(Ray::new(Vec3::ONE, Vec3::Z).at(1.0), Vec3::new(1.0, 1.0, 2.0));
    /// ```
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }

    /// True when origin and direction are finite, the direction is non-zero, and the
    /// interval is not NaN (`t_max` may be `+inf`). Intersections return `None` otherwise.
    ///
    /// ```
    /// # use whitted::{Ray, Vec3};
    /// assert!(Ray::new(Vec3::ZERO, Vec3::X).is_valid());
    /// assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
    /// assert!(!Ray::new(Vec3::NAN, Vec3::X).is_valid());
    /// ```
    #[inline]
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite()
            && self.dir.is_finite()
            && self.dir != Vec3::ZERO
            && !self.t_min.is_nan()
            && !self.t_max.is_nan()
    }
}

/// The power of two `2^-e` with `e` the binary exponent of `m >= 0`, so that `m * s` lies in
/// `[1, 2)` for normal `m` (clamped to a finite normal power of two; `m = 0` gives `2^127`).
/// Multiplying by it is exact (barring underflow of much smaller components), which lets the
/// intersection routines work at scale 1 when scene coordinates are near `1e±30`.
#[inline]
pub(crate) fn pow2_inv_scale(m: f32) -> f32 {
    let e = (m.to_bits() >> 23) & 0xff;
    let biased = 254u32.saturating_sub(e).clamp(1, 254);
    f32::from_bits(biased << 23)
}

/// Largest absolute component of `v`.
#[inline]
pub(crate) fn max_abs(v: Vec3) -> f32 {
    v.abs().max_element()
}

/// Exactly rescale `v` by a power of two so its largest component lies in `[1, 2)`, then
/// normalise. `None` when `v` is zero or not finite.
#[inline]
pub(crate) fn normalize_scaled(v: Vec3) -> Option<Vec3> {
    if !v.is_finite() {
        return None;
    }
    let m = max_abs(v);
    if m == 0.0 {
        return None;
    }
    let w = v * pow2_inv_scale(m);
    let len = libm::sqrtf(w.dot(w));
    let n = w / len;
    if n.is_finite() {
        Some(n)
    } else {
        None
    }
}

/// `t` strictly inside the ray's open interval (false for NaN).
#[inline]
pub(crate) fn in_interval(ray: &Ray, t: f32) -> bool {
    t > ray.t_min && t < ray.t_max
}
