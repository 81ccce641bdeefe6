/// Which dielectric Fresnel to use.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FresnelModel {
    /// The exact Fresnel equations, unpolarized.
    #[default]
    Exact,
    /// Schlick's approximation.
    Schlick,
}

/// Exact dielectric Fresnel reflectances (STUB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelDielectric {
    /// s-polarized reflectance R_s.
    pub rs: f32,
    /// p-polarized reflectance R_p.
    pub rp: f32,
    /// cos θt of the transmitted ray (0 under total internal reflection).
    pub cos_t: f32,
}

/// Exact dielectric Fresnel, s and p (STUB).
pub fn fresnel_dielectric_sp(cos_i: f32, n1: f32, n2: f32) -> FresnelDielectric {
    let _ = (cos_i, n1, n2);
    FresnelDielectric { rs: f32::NAN, rp: f32::NAN, cos_t: f32::NAN }
}

/// Exact dielectric Fresnel, unpolarized (STUB).
pub fn fresnel_dielectric(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let f = fresnel_dielectric_sp(cos_i, n1, n2);
    0.5 * (f.rs + f.rp)
}
