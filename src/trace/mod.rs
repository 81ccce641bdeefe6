//! The bounded-depth recursive (Whitted) trace over a caller-supplied scene.
//!
//! Colour at a hit, as in the seed:
//! `(k_R,k_G,k_B)(k_d·L_diffuse + k_a·L_ambient) + k_r·L_reflect + k_t·L_transmit`, with
//! `L_diffuse = Σ V·I·max(0, cos θ)` (one shadow ray per light) and
//! `L_ambient = I_ambient·Π(1 − V)`. Reflection and transmission rays are traced exactly like
//! camera rays, weighted by Fresnel per viewing angle where the material asks for it, and the
//! ray tree is cut by a depth limit and a contribution threshold; a cut branch contributes the
//! caller's termination colour instead of being traced.
//!
//! The scene is borrowed ([`Scene`]), validated and analysed once ([`Scene::prepare`]) into a
//! [`PreparedScene`] whose [`Features`] select a trace specialised for what the scene holds:
//! a scene with no glass pays nothing for refraction, media or attenuated shadows.
//!
//! The ray tree is walked iteratively with a fixed-size stack: no recursion, no allocation.

mod background;
mod camera;
mod encode;
mod error;
mod integrator;
mod intersect;
mod material;
mod media;
mod options;
#[cfg(feature = "obvhs")]
mod owned;
mod sampler;
mod scene;
mod shade;
mod stats;

pub use background::{Background, BackgroundKind};
pub use camera::{render_rows, render_rows_sampled, Aperture, Camera, Sampling, ThinLens};
pub use encode::{encode_linear8, encode_srgb8, srgb_encode};
pub use error::TraceError;
pub use integrator::{trace, trace_sampled, trace_seeded};
pub use material::{Checker, Material, SurfaceFresnel};
pub use media::MAX_NESTED_MEDIA;
pub use options::{AmbientMode, SelfOcclusion, Termination, TraceOptions, MAX_DEPTH};
#[cfg(feature = "obvhs")]
pub use owned::OwnedScene;
pub use sampler::Sampler;
#[cfg(feature = "obvhs")]
pub(crate) use scene::scene_bvh8_from;
#[cfg(feature = "obvhs")]
pub use scene::{build_scene_bvh, build_scene_bvh4, build_scene_bvh8};
pub use scene::{
    AreaLight, Features, Light, Plane, PreparedScene, Scene, SceneBvh4, SceneBvh8, SceneWideBvh,
    Sphere, Triangle, NO_MEDIUM,
};
pub use stats::TraceStats;
