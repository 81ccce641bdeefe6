//! Optics at an interface: reflection, refraction, the critical angle, Fresnel and Beer's law.
//!
//! Conventions (shared with the C ABI): `d` is the unit incoming direction; `n` a unit normal
//! (refract flips it to face the incoming side when `d.n > 0`); `n1` is the index of the medium
//! the ray travels in, `n2` the other side; `cos_i` is |cos θi|, clamped to [0, 1].
//! Invalid input (NaN, infinity, an index <= 0) gives `None` or NaN, never a panic.
//!
//! The exact functions evaluate in f64 from the f32 inputs and round once, so they are within
//! about 1 ulp of the exact result for the given inputs; total internal reflection is decided
//! by one private predicate shared by [`refract`], [`fresnel_dielectric_sp`],
//! [`fresnel_dielectric`] and [`schlick`], so they always agree.

mod beer;
mod conductor;
mod critical;
mod fresnel;
mod reflect;
mod refract;
mod schlick;

pub use beer::{beer, beer_scalar};
pub use conductor::{fresnel_conductor, fresnel_conductor_scalar};
pub use critical::critical_angle;
pub use fresnel::{fresnel_dielectric, fresnel_dielectric_sp, FresnelDielectric, FresnelModel};
pub use reflect::reflect;
pub use refract::refract;
pub use schlick::schlick;

#[cfg(test)]
mod tests {
    //! Calls every optics function on opaque inputs, so that under
    //! `RUSTFLAGS="--cfg whitted_no_panic" cargo test --release --lib` each one is
    //! instantiated and the no-panic proof is checked at link time.
    use super::*;
    use core::hint::black_box;
    use glam::Vec3;

    #[test]
    fn every_function_runs_on_opaque_input() {
        let d = black_box(Vec3::new(0.6, -0.8, 0.0));
        let n = black_box(Vec3::Y);
        let (c, n1, n2) = (black_box(0.5f32), black_box(1.0f32), black_box(1.5f32));
        assert_eq!(reflect(d, n), Vec3::new(0.6, 0.8, 0.0));
        assert!(refract(d, n, n1, n2).is_some());
        assert_eq!(critical_angle(n1, n2), None);
        let f = fresnel_dielectric_sp(c, n1, n2);
        assert!(!f.is_tir());
        assert!((fresnel_dielectric(c, n1, n2) - 0.5 * (f.rs + f.rp)).abs() < 1e-7);
        assert!(schlick(c, n1, n2) > 0.0);
        assert!(FresnelModel::Schlick.reflectance(c, n1, n2) > 0.0);
        let eta = black_box(Vec3::splat(1.5));
        let k = black_box(Vec3::ZERO);
        assert_eq!(
            fresnel_conductor(c, eta, k).x,
            fresnel_dielectric(c, 1.0, 1.5)
        );
        assert_eq!(
            fresnel_conductor_scalar(c, 1.5, 0.0),
            fresnel_dielectric(c, 1.0, 1.5)
        );
        assert_eq!(
            beer(black_box(Vec3::ZERO), black_box(f32::INFINITY)),
            Vec3::ONE
        );
        assert_eq!(beer_scalar(black_box(0.0), black_box(1.0)), 1.0);
    }
}
