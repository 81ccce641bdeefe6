//! Ray/primitive intersection over the C ABI: each function reads the ray, calls the Rust
//! kernel of the same name and writes the hit.
//!
//! Shared contract: the return value is `true` exactly when there is a hit with `t` in the open
//! interval `(ray->t_min, ray->t_max)`; then `*hit` holds the nearest one. On `false` (a miss, a
//! NULL pointer, a NaN or infinite input, a zero direction, radius <= 0, a degenerate triangle,
//! a zero plane normal) `*hit` is left untouched.
use super::types::{WtHit, WtRay, WtVec3};
use crate::{Hit, Ray};

/// Reads `*ray`, runs `test` on it and writes the hit to `*hit`: the shell all four share.
///
/// # Safety
/// `ray` and `hit` must each be NULL or valid, aligned pointers (see the public functions).
#[inline]
unsafe fn intersect(
    ray: *const WtRay,
    hit: *mut WtHit,
    test: impl FnOnce(&Ray) -> Option<Hit>,
) -> bool {
    // Copy the ray out before taking `&mut` of `hit`, so that aliasing pointers are harmless.
    // SAFETY: the caller guarantees `ray` is NULL or valid for reads.
    let Some(ray) = (unsafe { ray.as_ref() }).copied() else {
        return false;
    };
    // SAFETY: the caller guarantees `hit` is NULL or valid for writes.
    let Some(out) = (unsafe { hit.as_mut() }) else {
        return false;
    };
    match test(&Ray::from(ray)) {
        Some(found) => {
            *out = WtHit::from(found);
            true
        }
        None => false,
    }
}

/// Nearest ray/sphere hit, numerically stable form (discriminant from |f - (f.d)d|, Haines
/// et al., Ray Tracing Gems ch. 7, and the citardauq root); the hit point is reprojected onto
/// the sphere and the normal points outward.
///
/// Returns `false` (leaving `*hit` untouched) on a miss, a NULL pointer, non-finite input,
/// a zero direction or `radius <= 0`.
///
/// # Safety
/// `ray` must be NULL or point to a readable `WtRay`; `hit` must be NULL or point to a
/// writable `WtHit`.
///
/// ```
/// use whitted::capi::{wt_ray_sphere, WtHit, WtRay, WtVec3};
/// let ray = WtRay {
///     origin: WtVec3 { x: 0.0, y: 0.0, z: -5.0 },
///     dir: WtVec3 { x: 0.0, y: 0.0, z: 1.0 },
///     t_min: 0.0,
///     t_max: f32::INFINITY,
/// };
/// let center = WtVec3 { x: 0.0, y: 0.0, z: 0.0 };
/// let mut hit = WtHit::default();
/// assert!(unsafe { wt_ray_sphere(&ray, center, 1.0, &mut hit) });
/// assert_eq!((hit.t, hit.point.z, hit.normal.z), (4.0, -1.0, -1.0));
/// assert!(!unsafe { wt_ray_sphere(std::ptr::null(), center, 1.0, &mut hit) });
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_ray_sphere(
    ray: *const WtRay,
    center: WtVec3,
    radius: f32,
    hit: *mut WtHit,
) -> bool {
    // SAFETY: forwarded from this function's contract.
    unsafe { intersect(ray, hit, |r| crate::ray_sphere(r, center.into(), radius)) }
}

/// Nearest ray/sphere hit by the textbook quadratic b² - 4ac (the fast, less accurate
/// variant, kept so that callers can measure the difference). Same contract as
/// `wt_ray_sphere`.
///
/// # Safety
/// `ray` must be NULL or point to a readable `WtRay`; `hit` must be NULL or point to a
/// writable `WtHit`.
///
/// ```
/// use whitted::capi::{wt_ray_sphere_naive, WtHit, WtRay, WtVec3};
/// let ray = WtRay {
///     origin: WtVec3 { x: 0.0, y: 0.0, z: -5.0 },
///     dir: WtVec3 { x: 0.0, y: 0.0, z: 1.0 },
///     t_min: 0.0,
///     t_max: f32::INFINITY,
/// };
/// let center = WtVec3 { x: 0.0, y: 0.0, z: 0.0 };
/// let mut hit = WtHit::default();
/// assert!(unsafe { wt_ray_sphere_naive(&ray, center, 1.0, &mut hit) });
/// assert_eq!((hit.t, hit.normal.z), (4.0, -1.0));
/// assert!(!unsafe { wt_ray_sphere_naive(&ray, center, -1.0, &mut hit) }); // radius <= 0
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_ray_sphere_naive(
    ray: *const WtRay,
    center: WtVec3,
    radius: f32,
    hit: *mut WtHit,
) -> bool {
    // SAFETY: forwarded from this function's contract.
    unsafe {
        intersect(ray, hit, |r| {
            crate::ray_sphere_naive(r, center.into(), radius)
        })
    }
}

/// Nearest ray/triangle hit, watertight (Woop, Benthin and Wald 2013): a ray aimed exactly at
/// an edge or vertex shared by two triangles never slips between them.
///
/// `hit->u`, `hit->v` are the barycentrics of `b` and `c`; `hit->normal` is
/// normalize((b-a)×(c-a)). Returns `false` (leaving `*hit` untouched) on a miss, a NULL
/// pointer, non-finite input, a zero direction or an exactly degenerate triangle.
///
/// # Safety
/// `ray` must be NULL or point to a readable `WtRay`; `hit` must be NULL or point to a
/// writable `WtHit`.
///
/// ```
/// use whitted::capi::{wt_ray_triangle, WtHit, WtRay, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let ray = WtRay { origin: v(0.2, 0.2, -1.0), dir: v(0.0, 0.0, 1.0), t_min: 0.0, t_max: 10.0 };
/// let (a, b, c) = (v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0));
/// let mut hit = WtHit::default();
/// assert!(unsafe { wt_ray_triangle(&ray, a, b, c, &mut hit) });
/// assert!((hit.t - 1.0).abs() < 1e-6 && (hit.u - 0.2).abs() < 1e-6 && (hit.v - 0.2).abs() < 1e-6);
/// assert_eq!(hit.normal, v(0.0, 0.0, 1.0));
/// assert!(!unsafe { wt_ray_triangle(&ray, a, b, b, &mut hit) }); // degenerate
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_ray_triangle(
    ray: *const WtRay,
    a: WtVec3,
    b: WtVec3,
    c: WtVec3,
    hit: *mut WtHit,
) -> bool {
    // SAFETY: forwarded from this function's contract.
    unsafe {
        intersect(ray, hit, |r| {
            crate::ray_triangle(r, a.into(), b.into(), c.into())
        })
    }
}

/// Nearest ray/triangle hit by Möller–Trumbore 1997: faster than `wt_ray_triangle`, but a ray
/// aimed at a shared edge may miss both triangles. Same outputs and contract as
/// `wt_ray_triangle`.
///
/// # Safety
/// `ray` must be NULL or point to a readable `WtRay`; `hit` must be NULL or point to a
/// writable `WtHit`.
///
/// ```
/// use whitted::capi::{wt_ray_triangle_fast, WtHit, WtRay, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let ray = WtRay { origin: v(0.2, 0.2, -1.0), dir: v(0.0, 0.0, 1.0), t_min: 0.0, t_max: 10.0 };
/// let (a, b, c) = (v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0));
/// let mut hit = WtHit::default();
/// assert!(unsafe { wt_ray_triangle_fast(&ray, a, b, c, &mut hit) });
/// assert!((hit.t - 1.0).abs() < 1e-6 && (hit.u - 0.2).abs() < 1e-6 && (hit.v - 0.2).abs() < 1e-6);
/// assert_eq!(hit.normal, v(0.0, 0.0, 1.0));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_ray_triangle_fast(
    ray: *const WtRay,
    a: WtVec3,
    b: WtVec3,
    c: WtVec3,
    hit: *mut WtHit,
) -> bool {
    // SAFETY: forwarded from this function's contract.
    unsafe {
        intersect(ray, hit, |r| {
            crate::ray_triangle_fast(r, a.into(), b.into(), c.into())
        })
    }
}

/// Two-sided ray/plane hit with the plane {p : normal·p = offset}; `hit->normal` is the
/// normalised `normal` (not flipped toward the ray).
///
/// Returns `false` (leaving `*hit` untouched) on a miss (including a ray parallel to the
/// plane), a NULL pointer, non-finite input, a zero direction or a zero normal.
///
/// # Safety
/// `ray` must be NULL or point to a readable `WtRay`; `hit` must be NULL or point to a
/// writable `WtHit`.
///
/// ```
/// use whitted::capi::{wt_ray_plane, WtHit, WtRay, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let ray = WtRay { origin: v(0.0, 2.0, 0.0), dir: v(0.0, -1.0, 0.0), t_min: 0.0, t_max: 10.0 };
/// let mut hit = WtHit::default();
/// assert!(unsafe { wt_ray_plane(&ray, v(0.0, 2.0, 0.0), 0.0, &mut hit) });
/// assert_eq!((hit.t, hit.point, hit.normal), (2.0, v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0)));
/// assert!(!unsafe { wt_ray_plane(&ray, v(0.0, 0.0, 0.0), 0.0, &mut hit) }); // zero normal
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_ray_plane(
    ray: *const WtRay,
    normal: WtVec3,
    offset: f32,
    hit: *mut WtHit,
) -> bool {
    // SAFETY: forwarded from this function's contract.
    unsafe { intersect(ray, hit, |r| crate::ray_plane(r, normal.into(), offset)) }
}
