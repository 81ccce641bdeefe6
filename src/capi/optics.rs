//! Optics at an interface over the C ABI: each function converts, calls the Rust kernel of the
//! same name and writes the result out.
//!
//! Conventions: `d` is the unit incoming direction; `n` a unit normal (refraction flips it to
//! face the incoming side when d·n > 0); `n1` is the index of the medium the ray travels in,
//! `n2` the other side; `cos_i` is |cos θi|, clamped to [0, 1]. A NaN or infinite input or an
//! index <= 0 gives `false` (output left untouched) or NaN, never a crash.
use super::types::{WtFresnelDielectric, WtVec3};

/// Mirror reflection D - 2(D·N)N of `d` about the unit normal `n`.
///
/// ```
/// use whitted::capi::{wt_reflect, WtVec3};
/// let r = wt_reflect(WtVec3 { x: 1.0, y: -1.0, z: 0.0 }, WtVec3 { x: 0.0, y: 1.0, z: 0.0 });
/// assert_eq!(r, WtVec3 { x: 1.0, y: 1.0, z: 0.0 });
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_reflect(d: WtVec3, n: WtVec3) -> WtVec3 {
    crate::reflect(d.into(), n.into()).into()
}

/// Refraction of the unit direction `d` through the interface with unit normal `n`, from index
/// `n1` into `n2` (Snell's law; `n` is flipped to face `d` when d·n > 0).
///
/// Writes the unit transmitted direction to `*out` and returns `true`; returns `false`, leaving
/// `*out` untouched, under total internal reflection, on a NULL `out`, a NaN or infinite
/// input or an index <= 0.
///
/// # Safety
/// `out` must be NULL or point to a writable `WtVec3`.
///
/// ```
/// use whitted::capi::{wt_refract, WtVec3};
/// let d = WtVec3 { x: 0.0, y: -1.0, z: 0.0 };
/// let n = WtVec3 { x: 0.0, y: 1.0, z: 0.0 };
/// let mut t = WtVec3::default();
/// assert!(unsafe { wt_refract(d, n, 1.0, 1.5, &mut t) });
/// assert_eq!(t, d); // normal incidence passes straight through
/// let steep = WtVec3 { x: 0.8, y: -0.6, z: 0.0 };
/// assert!(!unsafe { wt_refract(steep, n, 1.5, 1.0, &mut t) }); // total internal reflection
/// assert_eq!(t, d); // left untouched
/// assert!(!unsafe { wt_refract(d, n, 1.0, 1.5, std::ptr::null_mut()) });
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_refract(
    d: WtVec3,
    n: WtVec3,
    n1: f32,
    n2: f32,
    out: *mut WtVec3,
) -> bool {
    // SAFETY: the caller guarantees `out` is NULL or valid for writes.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return false;
    };
    match crate::refract(d.into(), n.into(), n1, n2) {
        Some(t) => {
            *out = t.into();
            true
        }
        None => false,
    }
}

/// Critical angle θc = asin(n2/n1) in radians, past which light going from `n1` into `n2` is
/// totally internally reflected.
///
/// Writes θc to `*theta` and returns `true`; returns `false`, leaving `*theta` untouched, when
/// n1 <= n2 (no total internal reflection), on a NULL `theta`, a NaN or infinite index or an
/// index <= 0.
///
/// # Safety
/// `theta` must be NULL or point to a writable `float`.
///
/// ```
/// use whitted::capi::wt_critical_angle;
/// let mut theta = 0.0_f32;
/// assert!(unsafe { wt_critical_angle(1.5, 1.0, &mut theta) });
/// assert!((theta - (1.0_f32 / 1.5).asin()).abs() < 1e-6); // 41.81 degrees
/// assert!(!unsafe { wt_critical_angle(1.0, 1.5, &mut theta) }); // n1 <= n2
/// assert!(!unsafe { wt_critical_angle(1.5, 1.0, std::ptr::null_mut()) });
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_critical_angle(n1: f32, n2: f32, theta: *mut f32) -> bool {
    // SAFETY: the caller guarantees `theta` is NULL or valid for writes.
    let Some(theta) = (unsafe { theta.as_mut() }) else {
        return false;
    };
    match crate::critical_angle(n1, n2) {
        Some(angle) => {
            *theta = angle;
            true
        }
        None => false,
    }
}

/// Exact unpolarized dielectric Fresnel reflectance (R_s + R_p) / 2 at |cos θi| = `cos_i`
/// going from index `n1` into `n2`; 1 under total internal reflection, NaN on bad input.
///
/// ```
/// use whitted::capi::wt_fresnel;
/// assert!((wt_fresnel(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6); // ((1.5 - 1) / (1.5 + 1))^2
/// assert_eq!(wt_fresnel(0.5, 1.5, 1.0), 1.0); // past the critical angle
/// assert!(wt_fresnel(0.5, 1.0, -1.5).is_nan());
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_fresnel(cos_i: f32, n1: f32, n2: f32) -> f32 {
    crate::fresnel_dielectric(cos_i, n1, n2)
}

/// Exact dielectric Fresnel reflectances for s- and p-polarized light, written to `*rs` and
/// `*rp` (either may be NULL and is then skipped); both are 1 under total internal reflection
/// and NaN on bad input.
///
/// # Safety
/// `rs` and `rp` must each be NULL or point to a writable `float`.
///
/// ```
/// use whitted::capi::wt_fresnel_sp;
/// let (mut rs, mut rp) = (0.0_f32, 0.0_f32);
/// unsafe { wt_fresnel_sp(0.5, 1.0, 1.5, &mut rs, &mut rp) };
/// let f = whitted::fresnel_dielectric_sp(0.5, 1.0, 1.5);
/// assert_eq!((rs.to_bits(), rp.to_bits()), (f.rs.to_bits(), f.rp.to_bits()));
/// assert!(rs > rp); // s-polarized light reflects more
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_fresnel_sp(cos_i: f32, n1: f32, n2: f32, rs: *mut f32, rp: *mut f32) {
    let f = crate::fresnel_dielectric_sp(cos_i, n1, n2);
    // SAFETY: the caller guarantees each pointer is NULL or valid for writes.
    if let Some(rs) = unsafe { rs.as_mut() } {
        *rs = f.rs;
    }
    // SAFETY: as above.
    if let Some(rp) = unsafe { rp.as_mut() } {
        *rp = f.rp;
    }
}

/// Exact dielectric Fresnel in one call: R_s, R_p and cos θt of the transmitted ray (0 under
/// total internal reflection); all NaN on bad input.
///
/// ```
/// use whitted::capi::wt_fresnel_dielectric_sp;
/// let f = wt_fresnel_dielectric_sp(1.0, 1.0, 1.5);
/// assert!((f.rs - 0.04).abs() < 1e-6 && (f.rp - 0.04).abs() < 1e-6 && f.cos_t == 1.0);
/// assert_eq!(wt_fresnel_dielectric_sp(0.5, 1.5, 1.0).cos_t, 0.0); // total internal reflection
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_fresnel_dielectric_sp(cos_i: f32, n1: f32, n2: f32) -> WtFresnelDielectric {
    crate::fresnel_dielectric_sp(cos_i, n1, n2).into()
}

/// Schlick's approximation R0 + (1 - R0)(1 - cos)^5 with R0 = ((n1 - n2)/(n1 + n2))²; for
/// n1 > n2 it uses cos θt and gives 1 under total internal reflection. NaN on bad input.
///
/// ```
/// use whitted::capi::wt_schlick;
/// assert!((wt_schlick(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6); // R0 at normal incidence
/// assert_eq!(wt_schlick(0.5, 1.5, 1.0), 1.0); // past the critical angle
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    crate::schlick(cos_i, n1, n2)
}

/// Unpolarized Fresnel reflectance of a conductor with complex index η + iκ (relative to the
/// outside medium), per RGB channel, at |cos θi| = `cos_i`. NaN channels on bad input.
///
/// ```
/// use whitted::capi::{wt_fresnel_conductor, WtVec3};
/// let eta = WtVec3 { x: 0.2, y: 0.9, z: 1.1 };
/// let k = WtVec3 { x: 3.9, y: 2.4, z: 2.3 };
/// let r = wt_fresnel_conductor(1.0, eta, k);
/// // Normal incidence: ((η - 1)² + κ²) / ((η + 1)² + κ²) per channel.
/// let want = (0.8_f32 * 0.8 + 3.9 * 3.9) / (1.2 * 1.2 + 3.9 * 3.9);
/// assert!((r.x - want).abs() < 1e-5);
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_fresnel_conductor(cos_i: f32, eta: WtVec3, k: WtVec3) -> WtVec3 {
    crate::fresnel_conductor(cos_i, eta.into(), k.into()).into()
}

/// Beer's law transmittance exp(-σ·x) per channel for attenuation coefficients `sigma` over
/// the path length `distance`. NaN channels on bad input.
///
/// ```
/// use whitted::capi::{wt_beer, WtVec3};
/// let sigma = WtVec3 { x: 0.0, y: 0.5, z: 1.0 };
/// let t = wt_beer(sigma, 2.0);
/// assert_eq!(t.x, 1.0);
/// assert!((t.z - (-2.0_f32).exp()).abs() < 1e-6);
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_beer(sigma: WtVec3, distance: f32) -> WtVec3 {
    crate::beer(sigma.into(), distance).into()
}
