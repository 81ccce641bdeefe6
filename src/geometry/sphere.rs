use super::ray::{in_interval, max_abs, normalize_scaled, pow2_inv_scale};
use crate::{Hit, Ray};
use glam::Vec3;

/// Which ray/sphere root finder to use.
///
/// ```
/// use whitted::{Ray, SphereTest, Vec3};
/// let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
/// for test in [SphereTest::Stable, SphereTest::Naive] {
///     assert_eq!(test.intersect(&ray, Vec3::ZERO, 1.0).unwrap().t, 4.0);
/// }
/// assert_eq!(SphereTest::default(), SphereTest::Stable);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SphereTest {
    /// Discriminant from |f - (f.d)d| and the citardauq root (Haines et al., RTG ch. 7).
    #[default]
    Stable,
    /// The textbook quadratic b^2 - 4ac with (-b -/+ sqrt)/2a.
    Naive,
}

impl SphereTest {
    /// Intersect with the chosen root finder: [`ray_sphere`] or [`ray_sphere_naive`].
    ///
    /// ```
    /// use whitted::{Ray, SphereTest, Vec3};
    /// let ray = Ray::new(Vec3::ZERO, Vec3::X);
    /// let hit = SphereTest::Naive.intersect(&ray, Vec3::ZERO, 2.0).unwrap();
    /// assert_eq!((hit.t, hit.normal), (2.0, Vec3::X));
    /// ```
    #[inline]
    pub fn intersect(self, ray: &Ray, center: Vec3, radius: f32) -> Option<Hit> {
        match self {
            SphereTest::Stable => ray_sphere(ray, center, radius),
            SphereTest::Naive => ray_sphere_naive(ray, center, radius),
        }
    }
}

/// Build the sphere hit from the hit point relative to the centre, `rel = p - c` (at any
/// positive scale): unit outward normal `normalize(rel)`, point reprojected onto the surface
/// as `c + r * n`.
#[inline]
fn sphere_hit(t: f32, center: Vec3, radius: f32, rel: Vec3) -> Option<Hit> {
    let normal = normalize_scaled(rel)?;
    let point = center + normal * radius;
    if !point.is_finite() {
        return None;
    }
    Some(Hit {
        t,
        point,
        normal,
        u: 0.0,
        v: 0.0,
    })
}

/// The nearest of two roots inside the ray's open interval (NaN roots are skipped).
#[inline]
fn nearest_root(ray: &Ray, t0: f32, t1: f32) -> Option<f32> {
    let (near, far) = if t1 < t0 { (t1, t0) } else { (t0, t1) };
    if in_interval(ray, near) {
        Some(near)
    } else if in_interval(ray, far) {
        Some(far)
    } else {
        None
    }
}

#[inline]
fn sphere_input_ok(ray: &Ray, center: Vec3, radius: f32) -> bool {
    ray.is_valid() && center.is_finite() && radius > 0.0 && radius.is_finite()
}

/// Ray/sphere intersection, numerically stable form: Haines, Günther and Akenine-Möller,
/// "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems (2019) ch. 7.
///
/// With `f = o - c` and `a = d.d`, `b = -f.d`, `c' = f.f - r^2`, the quarter discriminant is
/// taken as `a (r^2 - |f - (f.d/a) d|^2)` (the squared distance from the centre to the ray's
/// line, which does not cancel catastrophically when the sphere is far away), and the roots by
/// the citardauq pair `q = b + sign(b) sqrt(disc)`, `t0 = c'/q`, `t1 = q/a`. Before that, `f`,
/// `r` and `d` are rescaled by exact powers of two so that scenes at `1e±30` neither overflow
/// nor underflow.
///
/// Returns the nearest root with `t` in the open interval `(t_min, t_max)` (the far root when
/// the near one is outside it, e.g. from inside the sphere), `t` in units of `dir`, the point
/// reprojected onto the surface (`c + r * normalize(p - c)`), the unit outward normal and
/// `u = v = 0`. A tangent ray (discriminant exactly 0) hits once.
///
/// Accuracy: `t` has a relative error of a few ulps. The point error is bounded by about
/// `eps * |o - c|` (the rounding of `o - c` itself), so for a sphere `1e6` radii away it is a
/// few percent of the radius; the reprojection removes the radial part of it.
///
/// `None` for a miss, an invalid ray ([`Ray::is_valid`]), a non-finite centre, a radius that
/// is not finite and `> 0`, or `|o - c|` overflowing `f32`.
///
/// ```
/// use whitted::{ray_sphere, Ray, Vec3};
/// // From outside: the near root.
/// let hit = ray_sphere(&Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::Z * 2.0), Vec3::ZERO, 1.0)
///     .unwrap();
/// assert_eq!(hit.t, 1.0); // t in units of dir
/// assert_eq!(hit.point, Vec3::new(0.0, 0.0, -1.0));
/// assert_eq!(hit.normal, -Vec3::Z);
/// // From inside: the far root.
/// let hit = ray_sphere(&Ray::new(Vec3::ZERO, Vec3::X), Vec3::ZERO, 1.0).unwrap();
/// assert_eq!((hit.t, hit.normal), (1.0, Vec3::X));
/// // A sphere a million radii away is still hit.
/// let far = Ray::new(Vec3::new(0.0, 0.5, -1e6), Vec3::Z);
/// assert!(ray_sphere(&far, Vec3::ZERO, 1.0).is_some());
/// assert!(ray_sphere(&far, Vec3::ZERO, -1.0).is_none());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<Hit> {
    if !sphere_input_ok(ray, center, radius) {
        return None;
    }
    let f = ray.origin - center;
    if !f.is_finite() {
        return None;
    }
    // Exact power-of-two rescaling: |f|, r <= 2 and |d| in [1, 2).
    let s = pow2_inv_scale(max_abs(f).max(radius));
    let sd = pow2_inv_scale(max_abs(ray.dir));
    let (f, r, d) = (f * s, radius * s, ray.dir * sd);

    let a = d.dot(d);
    let b = -f.dot(d);
    // Foot of the perpendicular from the centre to the ray's line (RTG 7, eq. 7.8).
    let l = f + d * (b / a);
    let disc = a * (r * r - l.dot(l));
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let c = f.dot(f) - r * r;
    // Citardauq: never subtract nearly equal numbers (RTG 7, eq. 7.9).
    let sq = libm::sqrtf(disc);
    let q = if b < 0.0 { b - sq } else { b + sq };
    let (tau, t) = nearest_root_scaled(ray, c / q, q / a, sd as f64 / s as f64)?;
    sphere_hit(t, center, radius, f + d * tau)
}

/// Convert the two scaled roots to ray units (`t = tau * k` with `k` a power of two, applied
/// in f64 so that no intermediate overflows) and pick the nearest inside the interval;
/// returns `(tau, t)`.
#[inline]
fn nearest_root_scaled(ray: &Ray, tau0: f32, tau1: f32, k: f64) -> Option<(f32, f32)> {
    let (near, far) = if tau1 < tau0 {
        (tau1, tau0)
    } else {
        (tau0, tau1)
    };
    let (t_near, t_far) = ((near as f64 * k) as f32, (far as f64 * k) as f32);
    if in_interval(ray, t_near) {
        Some((near, t_near))
    } else if in_interval(ray, t_far) {
        Some((far, t_far))
    } else {
        None
    }
}

/// Ray/sphere intersection by the textbook quadratic: `a t^2 + b t + c = 0` with `a = d.d`,
/// `b = 2 f.d`, `c = f.f - r^2`, discriminant `b^2 - 4ac` and roots `(-b -/+ sqrt)/2a`
/// (e.g. Glassner, "An Introduction to Ray Tracing", 1989). The fast, inexact contrast to
/// [`ray_sphere`]; same contract (nearest root in `(t_min, t_max)`, point reprojected, unit
/// outward normal, `u = v = 0`).
///
/// Fails where `ray_sphere` does not: `b^2 - 4ac` cancels catastrophically when the sphere is
/// far away compared to its radius (relative error about `eps * (|o - c| / r)^2`): in
/// `tests/geometry.rs`, of 2000 rays aimed at the sphere, at `1e3` radii 97% land more than
/// 16 eps·|o - c| off, and from `1e4` to `1e6` radii about 30% miss outright. `b^2` and `4ac`
/// are fourth powers of length, so they overflow once `|o - c| |d|` passes about `1e19`
/// (scenes at `1e10` with directions of the same size) and underflow for scenes at `1e-20`
/// and below: then `None` or a wrong hit.
///
/// ```
/// use whitted::{ray_sphere_naive, Ray, Vec3};
/// let hit = ray_sphere_naive(&Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::Z), Vec3::ZERO, 1.0)
///     .unwrap();
/// assert_eq!((hit.t, hit.normal), (2.0, -Vec3::Z));
/// // Far away, the discriminant cancels to nothing and the ray through the centre misses.
/// let far = Ray::new(Vec3::new(0.0, 0.0, -1e5), Vec3::Z);
/// assert!(ray_sphere_naive(&far, Vec3::ZERO, 1.0).is_none());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_sphere_naive(ray: &Ray, center: Vec3, radius: f32) -> Option<Hit> {
    if !sphere_input_ok(ray, center, radius) {
        return None;
    }
    let f = ray.origin - center;
    let d = ray.dir;
    let a = d.dot(d);
    let b = 2.0 * f.dot(d);
    let c = f.dot(f) - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let sq = libm::sqrtf(disc);
    let t = nearest_root(ray, (-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a))?;
    sphere_hit(t, center, radius, f + d * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_sphere_both_forms() {
        let ray = Ray::new(Vec3::new(0.25, 0.0, -4.0), Vec3::Z);
        let s = ray_sphere(&ray, Vec3::ZERO, 1.0).unwrap();
        let n = ray_sphere_naive(&ray, Vec3::ZERO, 1.0).unwrap();
        let expect = 4.0 - (1.0f32 - 0.0625).sqrt();
        assert!((s.t - expect).abs() <= 4.0 * f32::EPSILON * 4.0);
        assert!((n.t - expect).abs() <= 4.0 * f32::EPSILON * 4.0);
        assert!((s.normal.length() - 1.0).abs() < 1e-6);
        assert!(ray_sphere(&Ray::new(Vec3::ZERO, Vec3::ZERO), Vec3::ZERO, 1.0).is_none());
        assert!(ray_sphere_naive(&ray, Vec3::ZERO, f32::NAN).is_none());
    }
}
