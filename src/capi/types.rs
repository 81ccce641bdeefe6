//! The plain-old-data types that cross the C ABI, and their lossless conversions to the
//! Rust types. Every field is an `f32`; layouts are `#[repr(C)]` and pinned by the
//! compile-time assertions at the bottom of this file.
use crate::{FresnelDielectric, Hit, Ray, Vec3};

/// A 3-vector of `float`s (a point, a direction, a normal or an RGB triple).
///
/// ```
/// use whitted::capi::WtVec3;
/// use whitted::Vec3;
/// let v = WtVec3 { x: 1.0, y: 2.0, z: 3.0 };
/// assert_eq!(Vec3::from(v), Vec3::new(1.0, 2.0, 3.0));
/// assert_eq!(WtVec3::from(Vec3::Z), WtVec3 { x: 0.0, y: 0.0, z: 1.0 });
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtVec3 {
    /// First component.
    pub x: f32,
    /// Second component.
    pub y: f32,
    /// Third component.
    pub z: f32,
}

/// A ray `origin + t * dir`, restricted to `t` in the open interval `(t_min, t_max)`.
///
/// `dir` need not be unit length; `t` is measured in units of `dir`. `t_max` may be
/// `INFINITY`; any NaN or infinite `origin`/`dir` component, or a zero `dir`, is invalid input.
///
/// ```
/// use whitted::capi::{WtRay, WtVec3};
/// use whitted::{Ray, Vec3};
/// let r = WtRay {
///     origin: WtVec3 { x: 0.0, y: 0.0, z: 0.0 },
///     dir: WtVec3 { x: 0.0, y: 0.0, z: 1.0 },
///     t_min: 0.0,
///     t_max: f32::INFINITY,
/// };
/// assert_eq!(Ray::from(r), Ray::new(Vec3::ZERO, Vec3::Z));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtRay {
    /// Where the ray starts.
    pub origin: WtVec3,
    /// Its direction (any non-zero length).
    pub dir: WtVec3,
    /// Hits must have `t > t_min`.
    pub t_min: f32,
    /// Hits must have `t < t_max`.
    pub t_max: f32,
}

/// The nearest intersection found along a ray.
///
/// ```
/// use whitted::capi::WtHit;
/// use whitted::Hit;
/// let h = WtHit::from(Hit { t: 2.0, ..Hit::default() });
/// assert_eq!(h.t, 2.0);
/// assert_eq!(Hit::from(h).t, 2.0);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtHit {
    /// Ray parameter of the hit, in units of the ray's `dir`.
    pub t: f32,
    /// The hit point (for spheres reprojected onto the surface).
    pub point: WtVec3,
    /// Unit geometric normal: outward for spheres, `normalize((b-a)x(c-a))` for triangles,
    /// the normalised plane normal for planes. Never flipped toward the ray.
    pub normal: WtVec3,
    /// Barycentric coordinate of `b` (triangles; 0 otherwise).
    pub u: f32,
    /// Barycentric coordinate of `c` (triangles; 0 otherwise).
    pub v: f32,
}

/// Exact dielectric Fresnel reflectances and the cosine of the transmitted angle.
///
/// ```
/// use whitted::capi::WtFresnelDielectric;
/// use whitted::FresnelDielectric;
/// let f = WtFresnelDielectric::from(FresnelDielectric { rs: 0.04, rp: 0.04, cos_t: 1.0 });
/// assert_eq!((f.rs, f.rp, f.cos_t), (0.04, 0.04, 1.0));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtFresnelDielectric {
    /// s-polarized reflectance R_s.
    pub rs: f32,
    /// p-polarized reflectance R_p.
    pub rp: f32,
    /// cos θt of the transmitted ray (0 under total internal reflection).
    pub cos_t: f32,
}

impl From<Vec3> for WtVec3 {
    #[inline]
    fn from(v: Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<WtVec3> for Vec3 {
    #[inline]
    fn from(v: WtVec3) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl From<WtRay> for Ray {
    #[inline]
    fn from(r: WtRay) -> Self {
        Ray::segment(r.origin.into(), r.dir.into(), r.t_min, r.t_max)
    }
}

impl From<Ray> for WtRay {
    #[inline]
    fn from(r: Ray) -> Self {
        Self {
            origin: r.origin.into(),
            dir: r.dir.into(),
            t_min: r.t_min,
            t_max: r.t_max,
        }
    }
}

impl From<Hit> for WtHit {
    #[inline]
    fn from(h: Hit) -> Self {
        Self {
            t: h.t,
            point: h.point.into(),
            normal: h.normal.into(),
            u: h.u,
            v: h.v,
        }
    }
}

impl From<WtHit> for Hit {
    #[inline]
    fn from(h: WtHit) -> Self {
        Self {
            t: h.t,
            point: h.point.into(),
            normal: h.normal.into(),
            u: h.u,
            v: h.v,
        }
    }
}

impl From<FresnelDielectric> for WtFresnelDielectric {
    #[inline]
    fn from(f: FresnelDielectric) -> Self {
        Self {
            rs: f.rs,
            rp: f.rp,
            cos_t: f.cos_t,
        }
    }
}

// The layouts the header promises: tightly packed floats, 4-byte alignment.
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<WtVec3>() == 12 && align_of::<WtVec3>() == 4);
    assert!(size_of::<WtRay>() == 32 && align_of::<WtRay>() == 4);
    assert!(offset_of!(WtRay, dir) == 12 && offset_of!(WtRay, t_min) == 24);
    assert!(offset_of!(WtRay, t_max) == 28);
    assert!(size_of::<WtHit>() == 36 && align_of::<WtHit>() == 4);
    assert!(offset_of!(WtHit, point) == 4 && offset_of!(WtHit, normal) == 16);
    assert!(offset_of!(WtHit, u) == 28 && offset_of!(WtHit, v) == 32);
    assert!(size_of::<WtFresnelDielectric>() == 12);
};
