use glam::{Vec3, Vec4};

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
        self.validity().0
    }

    /// `(self.is_valid(), the direction's largest |component|)`, which the watertight set-up
    /// needs both of. In two 4-lane operations, without branches (every query starts here):
    /// `0 x` is `±0` for a finite `x` and NaN otherwise, and `t + ±0` is NaN exactly when `t`
    /// is (`±inf + ±0` is `±inf`), so a lane of `s` is NaN iff its origin or direction
    /// component is not finite or its `t` is NaN; a finite direction is non-zero iff its
    /// largest `|x|` is positive.
    #[inline(always)]
    pub(crate) fn validity(&self) -> (bool, f32) {
        let (o, d) = (self.origin, self.dir);
        // The fourth lane, 0, changes no maximum of absolute values.
        let m = Vec4::new(d.x, d.y, d.z, 0.0).abs().max_element();
        let zeros = Vec4::new(o.x, o.y, o.z, d.x) * Vec4::ZERO;
        let s = zeros + Vec4::new(d.y, d.z, self.t_min, self.t_max) * Vec4::new(0.0, 0.0, 1.0, 1.0);
        (!s.is_nan_mask().any() & (m > 0.0), m)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free `is_valid` equals its definition (finite origin and direction, a
    /// non-zero direction, no NaN bound) on every combination of special values per field.
    #[test]
    fn is_valid_equals_its_definition_on_special_values() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-45,
            -1e-40,
            f32::MIN_POSITIVE,
            f32::MAX,
            -f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001), // signalling NaN
        ];
        let n = special.len();
        let (mut valid, mut total) = (0, 0);
        for i in 0..n.pow(4) {
            let pick = |k: u32| special[(i / n.pow(k)) % n];
            // Vary one origin and two direction components fully, the rest in step.
            let ray = Ray::segment(
                Vec3::new(pick(0), 1.0, pick(3)),
                Vec3::new(pick(1), pick(2), pick(3) * 0.0),
                pick(2),
                pick(1),
            );
            let want = ray.origin.is_finite()
                && ray.dir.is_finite()
                && ray.dir != Vec3::ZERO
                && !ray.t_min.is_nan()
                && !ray.t_max.is_nan();
            assert_eq!(ray.is_valid(), want, "{ray:?}");
            valid += want as u32;
            total += 1;
        }
        assert!(valid > 1000 && total - valid > 10_000, "{valid} of {total}");
    }
}
