use glam::Vec3;

/// How a material weights its reflection and transmission rays.
///
/// ```
/// use whitted::trace::SurfaceFresnel;
/// assert_eq!(SurfaceFresnel::default(), SurfaceFresnel::Constant);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SurfaceFresnel {
    /// `k_r` and `k_t` as given, independent of the viewing angle (the seed's "incorrect"
    /// curved-surface look, and the classic Whitted model).
    #[default]
    Constant,
    /// Dielectric: reflection `k_r·F`, transmission `k_t·(1 − F)` with the exact unpolarized
    /// Fresnel reflectance for the indices on either side.
    Exact,
    /// As [`SurfaceFresnel::Exact`] with Schlick's approximation of `F`.
    Schlick,
    /// Conductor: reflection `k_r·F_c(θ, η, k)` per channel from the complex index
    /// (`conductor_eta`, `conductor_k`); no transmission.
    Conductor,
}

/// A procedural checker albedo (Whitted's floor): the parity of
/// `floor(scale·p·u) + floor(scale·p·v)` picks `Material::color` (even) or `color` (odd).
///
/// ```
/// use whitted::{trace::Checker, Vec3};
/// let c = Checker { color: Vec3::ONE, scale: 0.2, u: Vec3::X, v: Vec3::Y };
/// assert!(c.is_odd(Vec3::new(5.5, 0.5, 0.0)));
/// assert!(!c.is_odd(Vec3::new(0.5, 0.5, 0.0)));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker {
    /// Albedo of the odd squares.
    pub color: Vec3,
    /// Squares per unit length; `0` disables the checker.
    pub scale: f32,
    /// First axis of the checker's plane.
    pub u: Vec3,
    /// Second axis of the checker's plane.
    pub v: Vec3,
}

impl Checker {
    /// No checker.
    pub const NONE: Checker = Checker {
        color: Vec3::ZERO,
        scale: 0.0,
        u: Vec3::X,
        v: Vec3::Y,
    };

    /// True on the odd squares.
    ///
    /// ```
    /// # use whitted::{trace::Checker, Vec3};
    /// let c = Checker { color: Vec3::ONE, scale: 1.0, u: Vec3::X, v: Vec3::Z };
    /// assert!(c.is_odd(Vec3::new(-0.5, 0.0, 0.5)));
    /// ```
    #[inline]
    pub fn is_odd(&self, p: Vec3) -> bool {
        let a = libm::floorf(self.scale * p.dot(self.u));
        let b = libm::floorf(self.scale * p.dot(self.v));
        // Parity of a + b computed in float to stay defined for any magnitude.
        let s = a + b;
        let half = s * 0.5;
        libm::floorf(half) != half
    }
}

/// A surface and, when it transmits, the medium behind it.
///
/// The colour at a hit is `albedo·(k_d·L_diffuse + k_a·L_ambient) + k_s·L_highlight +
/// w_r·L_reflect + w_t·L_transmit` where `w_r`, `w_t` follow [`SurfaceFresnel`].
///
/// ```
/// use whitted::{trace::Material, Vec3};
/// let glass = Material::glass(1.5);
/// assert_eq!((glass.k_r, glass.k_t, glass.ior), (1.0, 1.0, 1.5));
/// let chalk = Material::diffuse(Vec3::splat(0.8));
/// assert_eq!(chalk.k_t, 0.0);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// The albedo (k_R, k_G, k_B).
    pub color: Vec3,
    /// Diffuse coefficient k_d.
    pub k_d: f32,
    /// Ambient coefficient k_a.
    pub k_a: f32,
    /// Reflection coefficient k_r.
    pub k_r: f32,
    /// Transmission coefficient k_t.
    pub k_t: f32,
    /// Phong highlight coefficient k_s (white highlight, `V·I·max(0, r·l)^shininess`).
    pub k_s: f32,
    /// Phong exponent.
    pub shininess: f32,
    /// Index of refraction of the medium behind the surface (used when `k_t > 0` or with
    /// dielectric Fresnel).
    pub ior: f32,
    /// Beer's-law attenuation coefficient per channel inside the medium (per unit length).
    pub absorption: Vec3,
    /// How reflection and transmission are weighted.
    pub fresnel: SurfaceFresnel,
    /// Real part η of a conductor's complex index, per channel.
    pub conductor_eta: Vec3,
    /// Imaginary part k of a conductor's complex index, per channel.
    pub conductor_k: Vec3,
    /// Procedural checker albedo.
    pub checker: Checker,
}

impl Default for Material {
    fn default() -> Self {
        Material::diffuse(Vec3::splat(0.8))
    }
}

impl Material {
    /// A matte surface: `k_d = 1`, `k_a = 1`, nothing else.
    ///
    /// ```
    /// # use whitted::{trace::Material, Vec3};
    /// assert_eq!(Material::diffuse(Vec3::X).k_d, 1.0);
    /// ```
    pub const fn diffuse(color: Vec3) -> Self {
        Material {
            color,
            k_d: 1.0,
            k_a: 1.0,
            k_r: 0.0,
            k_t: 0.0,
            k_s: 0.0,
            shininess: 1.0,
            ior: 1.0,
            absorption: Vec3::ZERO,
            fresnel: SurfaceFresnel::Constant,
            conductor_eta: Vec3::ONE,
            conductor_k: Vec3::ZERO,
            checker: Checker::NONE,
        }
    }

    /// A perfect mirror with constant `k_r`.
    ///
    /// ```
    /// # use whitted::trace::Material;
    /// assert_eq!(Material::mirror(0.9).k_r, 0.9);
    /// ```
    pub const fn mirror(k_r: f32) -> Self {
        let mut m = Material::diffuse(Vec3::ZERO);
        m.k_d = 0.0;
        m.k_a = 0.0;
        m.k_r = k_r;
        m
    }

    /// Clear glass (or water) of index `ior` with exact Fresnel weighting.
    ///
    /// ```
    /// # use whitted::trace::{Material, SurfaceFresnel};
    /// assert_eq!(Material::glass(1.33).fresnel, SurfaceFresnel::Exact);
    /// ```
    pub const fn glass(ior: f32) -> Self {
        let mut m = Material::mirror(1.0);
        m.k_t = 1.0;
        m.ior = ior;
        m.fresnel = SurfaceFresnel::Exact;
        m
    }

    /// A conductor of complex index `eta + i k` (per channel), reflection weighted by the
    /// conductor Fresnel equations.
    ///
    /// ```
    /// # use whitted::{trace::{Material, SurfaceFresnel}, Vec3};
    /// let gold = Material::conductor(Vec3::new(0.18, 0.42, 1.37), Vec3::new(3.42, 2.35, 1.77));
    /// assert_eq!(gold.fresnel, SurfaceFresnel::Conductor);
    /// ```
    pub const fn conductor(eta: Vec3, k: Vec3) -> Self {
        let mut m = Material::mirror(1.0);
        m.fresnel = SurfaceFresnel::Conductor;
        m.conductor_eta = eta;
        m.conductor_k = k;
        m
    }

    /// True when the material spawns transmission rays.
    ///
    /// ```
    /// # use whitted::trace::Material;
    /// assert!(Material::glass(1.5).transmits());
    /// assert!(!Material::mirror(1.0).transmits());
    /// ```
    #[inline]
    pub fn transmits(&self) -> bool {
        self.k_t > 0.0 && self.fresnel != SurfaceFresnel::Conductor
    }

    /// True when the material spawns reflection rays.
    ///
    /// ```
    /// # use whitted::trace::Material;
    /// assert!(Material::glass(1.5).reflects());
    /// ```
    #[inline]
    pub fn reflects(&self) -> bool {
        self.k_r > 0.0 || self.transmits()
    }

    /// True when all parameters are finite and in range (coefficients >= 0, `ior > 0`,
    /// absorption >= 0, conductor η > 0 and k >= 0 when used).
    ///
    /// ```
    /// # use whitted::trace::Material;
    /// assert!(Material::glass(1.5).is_valid());
    /// assert!(!Material::glass(0.0).is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        let coeffs = [
            self.k_d,
            self.k_a,
            self.k_r,
            self.k_t,
            self.k_s,
            self.shininess,
        ];
        let coeffs_ok = coeffs.iter().all(|c| c.is_finite() && *c >= 0.0);
        let c = &self.checker;
        let checker_ok = c.scale.is_finite()
            && c.scale >= 0.0
            && c.color.is_finite()
            && c.u.is_finite()
            && c.v.is_finite();
        let conductor_ok = self.fresnel != SurfaceFresnel::Conductor
            || (self.conductor_eta.is_finite()
                && self.conductor_eta.cmpgt(Vec3::ZERO).all()
                && self.conductor_k.is_finite()
                && self.conductor_k.cmpge(Vec3::ZERO).all());
        coeffs_ok
            && checker_ok
            && conductor_ok
            && self.color.is_finite()
            && self.ior.is_finite()
            && self.ior > 0.0
            && self.absorption.is_finite()
            && self.absorption.cmpge(Vec3::ZERO).all()
    }

    /// The albedo at `p`, with the checker applied.
    ///
    /// ```
    /// # use whitted::{trace::{Checker, Material}, Vec3};
    /// let mut m = Material::diffuse(Vec3::ONE);
    /// m.checker = Checker { color: Vec3::X, scale: 1.0, u: Vec3::X, v: Vec3::Y };
    /// assert_eq!(m.albedo(Vec3::new(1.5, 0.5, 0.0)), Vec3::X);
    /// assert_eq!(m.albedo(Vec3::new(0.5, 0.5, 0.0)), Vec3::ONE);
    /// ```
    #[inline]
    pub fn albedo(&self, p: Vec3) -> Vec3 {
        if self.checker.scale > 0.0 && self.checker.is_odd(p) {
            self.checker.color
        } else {
            self.color
        }
    }
}
