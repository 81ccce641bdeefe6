use crate::{SphereTest, TriangleTest};
use glam::Vec3;

/// The compile-time bound on `TraceOptions::max_depth` (it sizes the fixed ray-tree stack).
pub const MAX_DEPTH: u32 = 32;

/// What an untraced branch of the ray tree contributes (the seed's "termination colour").
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Termination {
    /// The background seen along the untraced ray's direction (the sky, for a sky background).
    #[default]
    Background,
    /// Black.
    Black,
    /// `TraceOptions::termination_color`.
    Constant,
}

/// How secondary rays avoid spurious self-occlusion.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SelfOcclusion {
    /// Start at the hit point and accept only `t > epsilon` (the seed's `t ∈ (ε, ∞)`).
    Epsilon,
    /// Start at `p + ε·N` on the side the ray leaves to, `t ∈ (0, ∞)` (the seed's perturbation).
    NormalOffset,
    /// Wächter & Binder's scale-robust integer-ulp offset (Ray Tracing Gems ch. 6).
    #[default]
    Robust,
}

/// Whether ambient light is the seed's `I_ambient·Π(1 − V)` or always on.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AmbientMode {
    /// `L_ambient = I_ambient·Π(1 − V)`: ambient only where lights are occluded (the seed).
    #[default]
    Shadowed,
    /// `L_ambient = I_ambient`: the classic always-on ambient term.
    Always,
}

/// How a trace runs: its termination rules, self-occlusion handling and intersection variants.
///
/// ```
/// use whitted::trace::{TraceOptions, MAX_DEPTH};
/// let o = TraceOptions::default();
/// assert!(o.max_depth <= MAX_DEPTH);
/// assert!(o.is_valid());
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceOptions {
    /// Reflection/transmission generations allowed (camera rays are depth 0); <= [`MAX_DEPTH`].
    pub max_depth: u32,
    /// Branches whose accumulated weight (largest channel) is below this are not traced.
    pub min_weight: f32,
    /// What untraced branches contribute.
    pub termination: Termination,
    /// The colour for [`Termination::Constant`].
    pub termination_color: Vec3,
    /// Self-occlusion strategy for secondary and shadow rays.
    pub self_occlusion: SelfOcclusion,
    /// ε for [`SelfOcclusion::Epsilon`] and [`SelfOcclusion::NormalOffset`] (scene units).
    pub epsilon: f32,
    /// Ambient model.
    pub ambient: AmbientMode,
    /// Triangle test.
    pub triangle_test: TriangleTest,
    /// Sphere root finder.
    pub sphere_test: SphereTest,
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions {
            max_depth: 8,
            min_weight: 1e-3,
            termination: Termination::Background,
            termination_color: Vec3::ZERO,
            self_occlusion: SelfOcclusion::Robust,
            epsilon: 1e-4,
            ambient: AmbientMode::Shadowed,
            triangle_test: TriangleTest::Watertight,
            sphere_test: SphereTest::Stable,
        }
    }
}

impl TraceOptions {
    /// True when `max_depth <= MAX_DEPTH` and the floats are finite and >= 0.
    ///
    /// ```
    /// # use whitted::trace::TraceOptions;
    /// let o = TraceOptions { max_depth: 1000, ..Default::default() };
    /// assert!(!o.is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        self.max_depth <= MAX_DEPTH
            && self.min_weight.is_finite()
            && self.min_weight >= 0.0
            && self.termination_color.is_finite()
            && self.epsilon.is_finite()
            && self.epsilon >= 0.0
    }
}
