//! Optics at an interface: reflection, refraction, the critical angle, Fresnel and Beer's law.
//!
//! Conventions (shared with the C ABI): `d` is the unit incoming direction; `n` a unit normal
//! (refract flips it to face the incoming side when `d.n > 0`); `n1` is the index of the medium
//! the ray travels in, `n2` the other side; `cos_i` is |cos θi|, clamped to [0, 1].
//! Invalid input (NaN, infinity, an index <= 0) gives `None` or NaN, never a panic.

mod beer;
mod conductor;
mod critical;
mod fresnel;
mod reflect;
mod refract;
mod schlick;

pub use beer::beer;
pub use conductor::fresnel_conductor;
pub use critical::critical_angle;
pub use fresnel::{fresnel_dielectric, fresnel_dielectric_sp, FresnelDielectric, FresnelModel};
pub use reflect::reflect;
pub use refract::refract;
pub use schlick::schlick;
