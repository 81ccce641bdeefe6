//! Exact dielectric Fresnel reflectance and the transmission predicate shared by every
//! dielectric function of the crate (refraction, exact Fresnel and Schlick).

/// Which dielectric Fresnel to use.
///
/// ```
/// use whitted::FresnelModel;
/// assert_eq!(FresnelModel::default(), FresnelModel::Exact);
/// let exact = FresnelModel::Exact.reflectance(1.0, 1.0, 1.5);
/// let schlick = FresnelModel::Schlick.reflectance(1.0, 1.0, 1.5);
/// assert!((exact - 0.04).abs() < 1e-7 && (schlick - 0.04).abs() < 1e-7);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FresnelModel {
    /// The exact Fresnel equations, unpolarized ([`fresnel_dielectric`]).
    #[default]
    Exact,
    /// Schlick's approximation ([`schlick`](crate::schlick)).
    Schlick,
}

impl FresnelModel {
    /// Unpolarized reflectance of a dielectric interface by this model: [`fresnel_dielectric`]
    /// for [`FresnelModel::Exact`], [`schlick`](crate::schlick) for [`FresnelModel::Schlick`].
    ///
    /// Both models share the total-internal-reflection predicate of [`refract`](crate::refract)
    /// (they give exactly 1 where `refract` gives `None`) and the input conventions of
    /// [`fresnel_dielectric_sp`].
    ///
    /// ```
    /// use whitted::FresnelModel;
    /// // Inside glass beyond the critical angle both models reflect everything.
    /// assert_eq!(FresnelModel::Exact.reflectance(0.1, 1.5, 1.0), 1.0);
    /// assert_eq!(FresnelModel::Schlick.reflectance(0.1, 1.5, 1.0), 1.0);
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn reflectance(self, cos_i: f32, n1: f32, n2: f32) -> f32 {
        match self {
            FresnelModel::Exact => fresnel_dielectric(cos_i, n1, n2),
            FresnelModel::Schlick => crate::schlick(cos_i, n1, n2),
        }
    }
}

/// Exact dielectric Fresnel reflectances for s and p polarization, with cos θt.
///
/// Returned by [`fresnel_dielectric_sp`]. Under total internal reflection `rs = rp = 1` and
/// `cos_t = 0`; on invalid input every field is NaN.
///
/// ```
/// use whitted::fresnel_dielectric_sp;
/// let f = fresnel_dielectric_sp(1.0, 1.0, 1.5);
/// assert_eq!((f.rs, f.rp, f.cos_t), (0.04, 0.04, 1.0));
/// assert!(!f.is_tir());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelDielectric {
    /// s-polarized reflectance R_s.
    pub rs: f32,
    /// p-polarized reflectance R_p.
    pub rp: f32,
    /// cos θt of the transmitted ray (0 under total internal reflection).
    pub cos_t: f32,
}

impl FresnelDielectric {
    /// True when this is total internal reflection (`rs == 1` and `cos_t == 0`), i.e. exactly
    /// when [`refract`](crate::refract) returns `None` for the same cos θi and indices.
    ///
    /// Every transmitting result has `cos_t > 0`, except the index-matched grazing case
    /// (`n1 == n2`, `cos_i == 0`), which has `cos_t == 0` and `rs == 0`.
    ///
    /// ```
    /// use whitted::fresnel_dielectric_sp;
    /// assert!(fresnel_dielectric_sp(0.2, 1.5, 1.0).is_tir());
    /// assert!(!fresnel_dielectric_sp(0.2, 1.0, 1.5).is_tir());
    /// assert!(!fresnel_dielectric_sp(f32::NAN, 1.0, 1.5).is_tir());
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn is_tir(&self) -> bool {
        self.cos_t == 0.0 && self.rs == 1.0
    }
}

/// True for a usable index of refraction: finite and > 0.
#[inline]
pub(crate) fn valid_index(n: f32) -> bool {
    n.is_finite() && n > 0.0
}

/// |cos θ| as the public functions take it: a finite value clamped to [0, 1]; `None` for NaN
/// or an infinity.
#[inline]
pub(crate) fn clamp_cos(c: f32) -> Option<f32> {
    if !c.is_finite() {
        None
    } else if c > 1.0 {
        Some(1.0)
    } else if c > 0.0 {
        Some(c)
    } else {
        Some(0.0) // also maps -0.0 to +0.0
    }
}

/// cos θt by Snell's law for a ray in index `n1` meeting index `n2` at `cos_i` (already
/// clamped to [0, 1], indices already validated); `None` is total internal reflection.
///
/// THE transmission predicate of the crate: `refract`, `fresnel_dielectric_sp`,
/// `fresnel_dielectric` and `schlick` all decide TIR here, so they always agree.
///
/// Evaluated in f64 as cos²θt = cos²θi + (1 - η²) sin²θi with η = n1/n2,
/// 1 - η² = (n2 - n1)(n2 + n1)/n2² and sin²θi = (1 - cos θi)(1 + cos θi): the products of the
/// f32 inputs are exact in f64, so the predicate is decided correctly even one ulp of cos θi
/// away from the critical angle, and for n1 == n2 the result is exactly cos θi. TIR is
/// cos²θt < 0, or cos²θt == 0 with n1 != n2 (the exact critical angle carries no energy);
/// n1 == n2 is no interface and always transmits, also at grazing.
#[inline]
pub(crate) fn cos_transmitted(cos_i: f32, n1: f32, n2: f32) -> Option<f64> {
    if n1 == n2 {
        return Some(cos_i as f64);
    }
    let c = cos_i as f64;
    let (a, b) = (n1 as f64, n2 as f64);
    let sin2_i = (1.0 - c) * (1.0 + c);
    let one_minus_eta2 = ((b - a) * (b + a)) / (b * b);
    let cos2_t = c * c + one_minus_eta2 * sin2_i;
    if cos2_t > 0.0 {
        Some(libm::sqrt(cos2_t))
    } else {
        None
    }
}

/// The three outcomes of a dielectric interface, in f64 before the final rounding.
pub(crate) enum Dielectric {
    /// NaN or infinite cos θi, or an index that is not finite and > 0.
    Invalid,
    /// Total internal reflection.
    Tir,
    /// Reflection and transmission: R_s, R_p and cos θt.
    Transmit { rs: f64, rp: f64, cos_t: f64 },
}

/// The Fresnel equations for a dielectric interface (Hecht, Optics, §4.6.2; the seed's R_s and
/// R_p), evaluated in f64: R_s = ((n1 cos θi - n2 cos θt)/(n1 cos θi + n2 cos θt))²,
/// R_p = ((n1 cos θt - n2 cos θi)/(n1 cos θt + n2 cos θi))².
#[inline]
pub(crate) fn dielectric(cos_i: f32, n1: f32, n2: f32) -> Dielectric {
    let Some(c) = clamp_cos(cos_i) else {
        return Dielectric::Invalid;
    };
    if !valid_index(n1) || !valid_index(n2) {
        return Dielectric::Invalid;
    }
    let Some(ct) = cos_transmitted(c, n1, n2) else {
        return Dielectric::Tir;
    };
    if n1 == n2 {
        // No interface: nothing reflects (also at grazing, where the formulas give 0/0).
        return Dielectric::Transmit {
            rs: 0.0,
            rp: 0.0,
            cos_t: ct,
        };
    }
    let (c, a, b) = (c as f64, n1 as f64, n2 as f64);
    // With n1 != n2 and no TIR, cos θt > 0, so both denominators are > 0.
    let s = (a * c - b * ct) / (a * c + b * ct);
    let p = (a * ct - b * c) / (a * ct + b * c);
    Dielectric::Transmit {
        rs: s * s,
        rp: p * p,
        cos_t: ct,
    }
}

/// Exact dielectric Fresnel reflectances R_s, R_p and cos θt (the Fresnel equations, Hecht,
/// Optics §4.6.2; pbrt-v4 `FrDielectric` before averaging).
///
/// `cos_i` is |cos θi| of the incoming ray, clamped to [0, 1] (negative values count as 0);
/// `n1` is the index of the medium the ray travels in, `n2` the other side.
///
/// - R_s = ((n1 cos θi - n2 cos θt)/(n1 cos θi + n2 cos θt))²,
///   R_p = ((n1 cos θt - n2 cos θi)/(n1 cos θt + n2 cos θi))², cos θt by Snell's law.
/// - Total internal reflection (exactly when [`refract`](crate::refract) gives `None` for the
///   same cos θi = |d·n|): `rs = rp = 1`, `cos_t = 0` (see [`FresnelDielectric::is_tir`]).
/// - `n1 == n2`: no interface, `rs = rp = 0`, `cos_t = cos_i`. Grazing incidence with
///   n1 != n2 gives `rs = rp = 1`.
/// - NaN or infinite `cos_i`, or an index that is NaN, infinite or <= 0: all fields NaN.
///
/// Evaluated in f64 and rounded once per field, so each field is within 1 ulp of the exact
/// value for the given f32 inputs (cancellation aside: R_p near Brewster's angle is exact to
/// about 1e-16 absolute).
///
/// ```
/// use whitted::fresnel_dielectric_sp;
/// // Normal incidence air -> glass: ((1 - 1.5)/(1 + 1.5))^2 = 0.04 for both polarizations.
/// let f = fresnel_dielectric_sp(1.0, 1.0, 1.5);
/// assert_eq!((f.rs, f.rp, f.cos_t), (0.04, 0.04, 1.0));
/// // Beyond the critical angle inside glass: total internal reflection.
/// let t = fresnel_dielectric_sp(0.3, 1.5, 1.0);
/// assert_eq!((t.rs, t.rp, t.cos_t), (1.0, 1.0, 0.0));
/// assert!(fresnel_dielectric_sp(0.5, 1.0, -1.5).rs.is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn fresnel_dielectric_sp(cos_i: f32, n1: f32, n2: f32) -> FresnelDielectric {
    match dielectric(cos_i, n1, n2) {
        Dielectric::Invalid => FresnelDielectric {
            rs: f32::NAN,
            rp: f32::NAN,
            cos_t: f32::NAN,
        },
        Dielectric::Tir => FresnelDielectric {
            rs: 1.0,
            rp: 1.0,
            cos_t: 0.0,
        },
        Dielectric::Transmit { rs, rp, cos_t } => FresnelDielectric {
            rs: rs as f32,
            rp: rp as f32,
            cos_t: cos_t as f32,
        },
    }
}

/// Exact unpolarized dielectric Fresnel reflectance R = (R_s + R_p)/2 (the Fresnel equations;
/// pbrt-v4 `FrDielectric`). The transmitted fraction is 1 - R.
///
/// Same conventions and special cases as [`fresnel_dielectric_sp`]: 1 under total internal
/// reflection (exactly when [`refract`](crate::refract) gives `None`), 0 for `n1 == n2`, 1 at
/// grazing incidence with `n1 != n2`, NaN for NaN/infinite `cos_i` or an invalid index. The
/// average is taken in f64 before the single rounding, so the result is within 1 ulp of exact.
///
/// ```
/// use whitted::fresnel_dielectric;
/// assert_eq!(fresnel_dielectric(1.0, 1.0, 1.5), 0.04);
/// assert_eq!(fresnel_dielectric(0.0, 1.0, 1.5), 1.0); // grazing
/// assert_eq!(fresnel_dielectric(0.5, 1.33, 1.33), 0.0); // no interface
/// assert_eq!(fresnel_dielectric(0.2, 1.5, 1.0), 1.0); // total internal reflection
/// assert!(fresnel_dielectric(f32::NAN, 1.0, 1.5).is_nan());
/// ```
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn fresnel_dielectric(cos_i: f32, n1: f32, n2: f32) -> f32 {
    match dielectric(cos_i, n1, n2) {
        Dielectric::Invalid => f32::NAN,
        Dielectric::Tir => 1.0,
        Dielectric::Transmit { rs, rp, .. } => (0.5 * (rs + rp)) as f32,
    }
}
