use super::ray::{in_interval, max_abs, normalize_scaled, pow2_inv_scale};
use crate::{Hit, Ray};
use glam::Vec3;

/// Two-sided ray/plane intersection with the plane `{p : normal.p = offset}`: the implicit
/// plane equation solved for the ray, `t = (offset - n.o) / (n.d)`.
///
/// `normal` need not be unit length: it and `offset` are first rescaled by the same exact power
/// of two (so `1e±30` normals neither overflow nor underflow), and the returned `Hit.normal` is
/// the normalised `normal` (not flipped toward the ray). The point is `o + t d`, `u = v = 0`.
///
/// `None` for a ray parallel to the plane (`n.d == 0`, including a ray lying in it), `t` outside
/// the open interval `(t_min, t_max)`, an invalid ray, a zero or non-finite normal, or a
/// non-finite offset.
///
/// ```
/// use whitted::{ray_plane, Ray, Vec3};
/// // The plane z = 2 written with a non-unit normal: 4z = 8.
/// let hit = ray_plane(&Ray::new(Vec3::ZERO, Vec3::Z), Vec3::Z * 4.0, 8.0).unwrap();
/// assert_eq!((hit.t, hit.normal, hit.point), (2.0, Vec3::Z, Vec3::new(0.0, 0.0, 2.0)));
/// // Two-sided: hit from the other side too.
/// assert!(ray_plane(&Ray::new(Vec3::Z * 5.0, -Vec3::Z), Vec3::Z, 2.0).is_some());
/// // Parallel, zero normal, NaN: no hit.
/// assert!(ray_plane(&Ray::new(Vec3::ZERO, Vec3::X), Vec3::Z, 2.0).is_none());
/// assert!(ray_plane(&Ray::new(Vec3::ZERO, Vec3::Z), Vec3::ZERO, 2.0).is_none());
/// assert!(ray_plane(&Ray::new(Vec3::ZERO, Vec3::Z), Vec3::Z, f32::NAN).is_none());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_plane(ray: &Ray, normal: Vec3, offset: f32) -> Option<Hit> {
    if !ray.is_valid() || !normal.is_finite() || !offset.is_finite() {
        return None;
    }
    let m = max_abs(normal);
    if m == 0.0 {
        return None;
    }
    let s = pow2_inv_scale(m);
    let (n, k) = (normal * s, offset * s);
    let denom = n.dot(ray.dir);
    if denom == 0.0 || !denom.is_finite() {
        return None;
    }
    let t = (k - n.dot(ray.origin)) / denom;
    if !in_interval(ray, t) {
        return None;
    }
    let point = ray.at(t);
    let normal = normalize_scaled(n)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_basic() {
        let hit = ray_plane(
            &Ray::new(Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)),
            Vec3::Y * 1e30,
            3e30,
        );
        let hit = hit.unwrap();
        assert_eq!(hit.normal, Vec3::Y);
        assert!((hit.t - 1.5).abs() < 1e-6);
        assert!(ray_plane(&Ray::new(Vec3::ZERO, Vec3::X), Vec3::Y, 1.0).is_none());
    }
}
