//! The plain-old-data types of the trace over the C ABI: the scene (pointers + counts), its
//! materials, background, options, camera and statistics, and their conversions to the Rust
//! types.
//!
//! Enumerations cross as `uint32_t` fields with `#define`d constants, never as Rust enums: a
//! value from C that no constant has is reported as `WT_STATUS_INVALID_PARAMETER` by a checked
//! conversion, never read as an invalid enum. Geometry, lights and materials are read in place
//! (no copy): their layouts equal the Rust types', pinned at compile time at the bottom.
use super::bvh::{WtBvh, WtBvhNode};
use super::status::{WtStatus, WT_STATUS_INVALID_PARAMETER};
use super::types::WtVec3;
use crate::trace::{
    AmbientMode, Background, BackgroundKind, Camera, Checker, Features, Light, Material, Plane,
    SelfOcclusion, Sphere, SurfaceFresnel, Termination, TraceOptions, TraceStats, Triangle,
};
use crate::{SphereTest, TriangleTest};
use core::ffi::c_void;

/// The compile-time bound on `WtTraceOptions::max_depth` (it sizes the kernel's fixed
/// ray-tree stack).
///
/// ```
/// assert_eq!(whitted::capi::WT_MAX_DEPTH, whitted::trace::MAX_DEPTH);
/// ```
pub const WT_MAX_DEPTH: u32 = 32;

/// The deepest BVH node depth (root = 0) the traversal stack holds.
///
/// ```
/// assert_eq!(whitted::capi::WT_MAX_TRAVERSAL_DEPTH as usize, whitted::MAX_TRAVERSAL_DEPTH);
/// ```
pub const WT_MAX_TRAVERSAL_DEPTH: u32 = 64;

/// `WtScene::camera_medium` for a camera in vacuum (no medium): `UINT32_MAX`.
///
/// ```
/// assert_eq!(whitted::capi::WT_NO_MEDIUM, whitted::trace::NO_MEDIUM);
/// ```
pub const WT_NO_MEDIUM: u32 = u32::MAX;

const _: () = {
    assert!(WT_MAX_DEPTH == crate::trace::MAX_DEPTH);
    assert!(WT_MAX_TRAVERSAL_DEPTH as usize == crate::bvh::MAX_TRAVERSAL_DEPTH);
    assert!(WT_NO_MEDIUM == crate::trace::NO_MEDIUM);
};

/// How a material weights its reflection and transmission rays: one of the
/// `WT_SURFACE_FRESNEL_*` constants.
///
/// ```
/// use whitted::capi::{wt_material_glass, WT_SURFACE_FRESNEL_EXACT};
/// assert_eq!(wt_material_glass(1.5).fresnel, WT_SURFACE_FRESNEL_EXACT);
/// ```
pub type WtSurfaceFresnel = u32;
/// `k_r` and `k_t` as given, independent of the viewing angle (classic Whitted).
pub const WT_SURFACE_FRESNEL_CONSTANT: WtSurfaceFresnel = 0;
/// Dielectric: reflection `k_r·F`, transmission `k_t·(1 − F)`, exact unpolarized Fresnel.
pub const WT_SURFACE_FRESNEL_EXACT: WtSurfaceFresnel = 1;
/// As `WT_SURFACE_FRESNEL_EXACT` with Schlick's approximation of `F`.
pub const WT_SURFACE_FRESNEL_SCHLICK: WtSurfaceFresnel = 2;
/// Conductor: reflection `k_r·F_c(θ, η, k)` per channel; no transmission.
pub const WT_SURFACE_FRESNEL_CONDUCTOR: WtSurfaceFresnel = 3;

/// Which background formula: one of the `WT_BACKGROUND_*` constants.
///
/// ```
/// use whitted::capi::{wt_background_card, WtVec3, WT_BACKGROUND_CARD};
/// let up = WtVec3 { x: 0.0, y: 0.0, z: 1.0 };
/// assert_eq!(wt_background_card(up, up, 4.0).kind, WT_BACKGROUND_CARD);
/// ```
pub type WtBackgroundKind = u32;
/// `color` everywhere.
pub const WT_BACKGROUND_CONSTANT: WtBackgroundKind = 0;
/// A vertical sky gradient `lerp(color, zenith, s^exponent)`, `s = max(0, d̂·up)`.
pub const WT_BACKGROUND_GRADIENT: WtBackgroundKind = 1;
/// The business card's sky `color·(1 − d̂·up)^exponent`.
pub const WT_BACKGROUND_CARD: WtBackgroundKind = 2;

/// What an untraced branch of the ray tree contributes: one of the `WT_TERMINATION_*`
/// constants.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions, WT_TERMINATION_BACKGROUND};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!(o.termination, WT_TERMINATION_BACKGROUND);
/// ```
pub type WtTermination = u32;
/// The background seen along the untraced ray's direction.
pub const WT_TERMINATION_BACKGROUND: WtTermination = 0;
/// Black.
pub const WT_TERMINATION_BLACK: WtTermination = 1;
/// `WtTraceOptions::termination_color`.
pub const WT_TERMINATION_CONSTANT: WtTermination = 2;

/// How secondary rays avoid spurious self-occlusion: one of the `WT_SELF_OCCLUSION_*`
/// constants.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions, WT_SELF_OCCLUSION_ROBUST};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!(o.self_occlusion, WT_SELF_OCCLUSION_ROBUST);
/// ```
pub type WtSelfOcclusion = u32;
/// Start at the hit point, accept only `t > epsilon`.
pub const WT_SELF_OCCLUSION_EPSILON: WtSelfOcclusion = 0;
/// Start at `p + epsilon·N` on the side the ray leaves to.
pub const WT_SELF_OCCLUSION_NORMAL_OFFSET: WtSelfOcclusion = 1;
/// Wächter & Binder's scale-robust integer-ulp offset (Ray Tracing Gems ch. 6); the default.
pub const WT_SELF_OCCLUSION_ROBUST: WtSelfOcclusion = 2;

/// The ambient model: one of the `WT_AMBIENT_*` constants.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions, WT_AMBIENT_SHADOWED};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!(o.ambient, WT_AMBIENT_SHADOWED);
/// ```
pub type WtAmbientMode = u32;
/// `L_ambient = I_ambient·Π(1 − V)`: ambient only where lights are occluded (the seed).
pub const WT_AMBIENT_SHADOWED: WtAmbientMode = 0;
/// `L_ambient = I_ambient`: the classic always-on ambient term.
pub const WT_AMBIENT_ALWAYS: WtAmbientMode = 1;

/// The ray/triangle test: one of the `WT_TRIANGLE_TEST_*` constants.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions, WT_TRIANGLE_TEST_WATERTIGHT};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!(o.triangle_test, WT_TRIANGLE_TEST_WATERTIGHT);
/// ```
pub type WtTriangleTest = u32;
/// Woop, Benthin and Wald 2013: no ray slips through a shared edge.
pub const WT_TRIANGLE_TEST_WATERTIGHT: WtTriangleTest = 0;
/// Möller–Trumbore 1997: faster, may leak at shared edges.
pub const WT_TRIANGLE_TEST_MOLLER_TRUMBORE: WtTriangleTest = 1;

/// The ray/sphere root finder: one of the `WT_SPHERE_TEST_*` constants.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions, WT_SPHERE_TEST_STABLE};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!(o.sphere_test, WT_SPHERE_TEST_STABLE);
/// ```
pub type WtSphereTest = u32;
/// Discriminant from |f − (f·d)d| and the citardauq root (Haines et al., RTG ch. 7).
pub const WT_SPHERE_TEST_STABLE: WtSphereTest = 0;
/// The textbook quadratic b² − 4ac.
pub const WT_SPHERE_TEST_NAIVE: WtSphereTest = 1;

// The constants name the Rust variants with the same discriminants.
const _: () = {
    assert!(SurfaceFresnel::Constant as u32 == WT_SURFACE_FRESNEL_CONSTANT);
    assert!(SurfaceFresnel::Exact as u32 == WT_SURFACE_FRESNEL_EXACT);
    assert!(SurfaceFresnel::Schlick as u32 == WT_SURFACE_FRESNEL_SCHLICK);
    assert!(SurfaceFresnel::Conductor as u32 == WT_SURFACE_FRESNEL_CONDUCTOR);
};

/// The checked conversion of a `WtSurfaceFresnel` tag.
#[inline]
pub(crate) const fn surface_fresnel(tag: WtSurfaceFresnel) -> Result<SurfaceFresnel, WtStatus> {
    match tag {
        WT_SURFACE_FRESNEL_CONSTANT => Ok(SurfaceFresnel::Constant),
        WT_SURFACE_FRESNEL_EXACT => Ok(SurfaceFresnel::Exact),
        WT_SURFACE_FRESNEL_SCHLICK => Ok(SurfaceFresnel::Schlick),
        WT_SURFACE_FRESNEL_CONDUCTOR => Ok(SurfaceFresnel::Conductor),
        _ => Err(WT_STATUS_INVALID_PARAMETER),
    }
}

/// A triangle `a, b, c`; its geometric normal is `normalize((b-a)×(c-a))`.
///
/// ```
/// use whitted::capi::{WtTriangle, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let t = WtTriangle { a: v(0.0, 0.0, 0.0), b: v(1.0, 0.0, 0.0), c: v(0.0, 1.0, 0.0) };
/// assert_eq!(whitted::trace::Triangle::from(t).b, whitted::Vec3::X);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtTriangle {
    /// First vertex.
    pub a: WtVec3,
    /// Second vertex.
    pub b: WtVec3,
    /// Third vertex.
    pub c: WtVec3,
}

/// A sphere; its normal points outward. `radius <= 0` (or non-finite) is never hit.
///
/// ```
/// use whitted::capi::{WtSphere, WtVec3};
/// let s = WtSphere { center: WtVec3 { x: 0.0, y: 1.0, z: 0.0 }, radius: 0.5 };
/// assert_eq!(whitted::trace::Sphere::from(s).radius, 0.5);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtSphere {
    /// Centre.
    pub center: WtVec3,
    /// Radius.
    pub radius: f32,
}

/// The unbounded, two-sided plane `{p : normal·p = offset}`, kept outside the BVH.
///
/// ```
/// use whitted::capi::{WtPlane, WtVec3};
/// let floor = WtPlane { normal: WtVec3 { x: 0.0, y: 1.0, z: 0.0 }, offset: 0.0 };
/// assert_eq!(whitted::trace::Plane::from(floor).normal, whitted::Vec3::Y);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtPlane {
    /// Normal (any non-zero length).
    pub normal: WtVec3,
    /// Offset along the normal.
    pub offset: f32,
}

/// A point light of intensity `I` per channel (no distance fall-off, as in the seed).
///
/// ```
/// use whitted::capi::{WtLight, WtVec3};
/// let l = WtLight { position: WtVec3 { x: 0.0, y: 5.0, z: 0.0 }, intensity: WtVec3 { x: 1.0, y: 1.0, z: 1.0 } };
/// assert_eq!(whitted::trace::Light::from(l).intensity, whitted::Vec3::ONE);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtLight {
    /// Position.
    pub position: WtVec3,
    /// Intensity `I_light` per channel.
    pub intensity: WtVec3,
}

/// A procedural checker albedo (Whitted's floor): the parity of
/// `floor(scale·p·u) + floor(scale·p·v)` picks `WtMaterial::color` (even) or `color` (odd).
/// `scale == 0` disables it.
///
/// ```
/// use whitted::capi::wt_material_diffuse;
/// let m = wt_material_diffuse(whitted::capi::WtVec3 { x: 1.0, y: 1.0, z: 1.0 });
/// assert_eq!(m.checker.scale, 0.0); // no checker
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtChecker {
    /// Albedo of the odd squares.
    pub color: WtVec3,
    /// Squares per unit length; `0` disables the checker.
    pub scale: f32,
    /// First axis of the checker's plane.
    pub u: WtVec3,
    /// Second axis of the checker's plane.
    pub v: WtVec3,
}

/// A surface and, when it transmits, the medium behind it. The colour at a hit is
/// `albedo·(k_d·L_diffuse + k_a·L_ambient) + k_s·L_highlight + w_r·L_reflect + w_t·L_transmit`,
/// `w_r`, `w_t` as `fresnel` says. Start from `wt_material_diffuse`, `wt_material_mirror`,
/// `wt_material_glass` or `wt_material_conductor` and change fields.
///
/// ```
/// use whitted::capi::{wt_material_glass, WT_SURFACE_FRESNEL_EXACT};
/// let g = wt_material_glass(1.5);
/// assert_eq!((g.k_r, g.k_t, g.ior, g.fresnel), (1.0, 1.0, 1.5, WT_SURFACE_FRESNEL_EXACT));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtMaterial {
    /// The albedo (k_R, k_G, k_B).
    pub color: WtVec3,
    /// Diffuse coefficient k_d.
    pub k_d: f32,
    /// Ambient coefficient k_a.
    pub k_a: f32,
    /// Reflection coefficient k_r.
    pub k_r: f32,
    /// Transmission coefficient k_t.
    pub k_t: f32,
    /// Phong highlight coefficient k_s (white highlight `V·I·max(0, r·l)^shininess`).
    pub k_s: f32,
    /// Phong exponent.
    pub shininess: f32,
    /// Index of refraction of the medium behind the surface (> 0).
    pub ior: f32,
    /// Beer's-law attenuation coefficient per channel inside the medium (per unit length).
    pub absorption: WtVec3,
    /// A `WT_SURFACE_FRESNEL_*` constant; any other value is `WT_STATUS_INVALID_PARAMETER`.
    pub fresnel: WtSurfaceFresnel,
    /// Real part η of a conductor's complex index, per channel.
    pub conductor_eta: WtVec3,
    /// Imaginary part k of a conductor's complex index, per channel.
    pub conductor_k: WtVec3,
    /// Procedural checker albedo.
    pub checker: WtChecker,
}

/// What rays that leave the scene see (unless `WtScene::environment` is set).
///
/// ```
/// use whitted::capi::{wt_background_constant, WtVec3, WT_BACKGROUND_CONSTANT};
/// let b = wt_background_constant(WtVec3 { x: 0.1, y: 0.2, z: 0.3 });
/// assert_eq!((b.kind, b.color.z), (WT_BACKGROUND_CONSTANT, 0.3));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtBackground {
    /// A `WT_BACKGROUND_*` constant; any other value is `WT_STATUS_INVALID_PARAMETER`.
    pub kind: WtBackgroundKind,
    /// Constant colour, horizon colour (gradient) or sky colour (card).
    pub color: WtVec3,
    /// Zenith colour (gradient).
    pub zenith: WtVec3,
    /// The up direction (unit).
    pub up: WtVec3,
    /// Exponent of the gradient (>= 0).
    pub exponent: f32,
}

/// How a trace runs. Fill it with `wt_trace_options_default` and change fields.
///
/// ```
/// use whitted::capi::{wt_trace_options_default, WtTraceOptions};
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!((o.max_depth, o.min_weight), (8, 1e-3));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtTraceOptions {
    /// Reflection/transmission generations allowed (camera rays are depth 0);
    /// <= `WT_MAX_DEPTH`, else `WT_STATUS_DEPTH_OVER_MAXIMUM`.
    pub max_depth: u32,
    /// Branches whose accumulated weight (largest channel) is below this are not traced.
    pub min_weight: f32,
    /// A `WT_TERMINATION_*` constant: what untraced branches contribute.
    pub termination: WtTermination,
    /// The colour for `WT_TERMINATION_CONSTANT`.
    pub termination_color: WtVec3,
    /// A `WT_SELF_OCCLUSION_*` constant.
    pub self_occlusion: WtSelfOcclusion,
    /// ε for `WT_SELF_OCCLUSION_EPSILON` and `WT_SELF_OCCLUSION_NORMAL_OFFSET` (scene units).
    pub epsilon: f32,
    /// A `WT_AMBIENT_*` constant.
    pub ambient: WtAmbientMode,
    /// A `WT_TRIANGLE_TEST_*` constant.
    pub triangle_test: WtTriangleTest,
    /// A `WT_SPHERE_TEST_*` constant.
    pub sphere_test: WtSphereTest,
}

/// Per-call ray statistics. The trace functions *add* their counts into it (zero it first;
/// `max_depth` takes the maximum), so one struct can sum many calls.
///
/// ```
/// use whitted::capi::WtTraceStats;
/// let s = WtTraceStats { camera_rays: 2, ..WtTraceStats::default() };
/// assert_eq!(whitted::trace::TraceStats::from(s).total_rays(), 2);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WtTraceStats {
    /// Primary rays traced.
    pub camera_rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Reflection rays traced.
    pub reflection_rays: u64,
    /// Transmission (refraction) rays traced.
    pub transmission_rays: u64,
    /// Deepest ray-tree level reached (camera rays are depth 0).
    pub max_depth: u32,
    /// Branches not traced because their accumulated weight fell below `min_weight`.
    pub weight_cutoffs: u64,
    /// Branches not traced because they would exceed `max_depth`.
    pub depth_cutoffs: u64,
    /// Times a medium could not be entered because too many were nested.
    pub media_overflows: u64,
}

/// A pinhole camera: the ray through normalised image coordinates `(sx, sy) ∈ [-1, 1]²` is
/// `origin + t·(forward + sx·right + sy·up)`. Make one with `wt_camera_look_at`.
///
/// ```
/// use whitted::capi::{wt_camera_look_at, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let cam = wt_camera_look_at(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 90.0, 1.0);
/// assert_eq!(cam.forward, v(0.0, 0.0, -1.0));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtCamera {
    /// Eye position.
    pub origin: WtVec3,
    /// Unit viewing direction.
    pub forward: WtVec3,
    /// Half-width vector of the image plane at distance 1.
    pub right: WtVec3,
    /// Half-height vector of the image plane at distance 1.
    pub up: WtVec3,
}

/// What a scene holds, derived once by `wt_scene_prepare`; the trace is specialised on it.
///
/// ```
/// use whitted::capi::{wt_scene_empty, wt_scene_prepare, WtPreparedScene, WT_STATUS_OK};
/// let mut p = WtPreparedScene::default();
/// assert_eq!(unsafe { wt_scene_prepare(&wt_scene_empty(), &mut p) }, WT_STATUS_OK);
/// assert!(!p.features.lights && !p.features.transmission);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WtFeatures {
    /// Some surface spawns reflection rays.
    pub reflection: bool,
    /// Some surface spawns transmission rays (refraction, media, attenuated shadows).
    pub transmission: bool,
    /// Some medium attenuates (Beer's law).
    pub absorption: bool,
    /// The scene has lights (shadow rays).
    pub lights: bool,
    /// Some surface uses a procedural checker.
    pub textures: bool,
    /// Some surface has a Phong highlight.
    pub highlights: bool,
}

/// A host environment: the radiance seen along `dir` (any non-zero length) by rays that leave
/// the scene; `user` is `WtScene::environment_user`. It must be safe to call from every thread
/// the host traces on, must not unwind, and should be deterministic.
///
/// ```
/// use whitted::capi::{WtEnvironmentFn, WtVec3};
/// unsafe extern "C" fn sky(_user: *mut core::ffi::c_void, dir: WtVec3) -> WtVec3 { dir }
/// let f: WtEnvironmentFn = Some(sky);
/// assert!(f.is_some());
/// ```
pub type WtEnvironmentFn = Option<unsafe extern "C" fn(user: *mut c_void, dir: WtVec3) -> WtVec3>;

/// A borrowed scene: pointers into the host's arrays and their counts. Nothing is copied or
/// owned; the arrays must stay alive and unchanged while any `WtPreparedScene` made from this
/// scene is used. An array pointer may be NULL when its count is 0 (an empty array); NULL with
/// a count > 0 is `WT_STATUS_NULL_POINTER`, a misaligned pointer `WT_STATUS_MISALIGNED`.
///
/// Triangles and spheres live in the BVH, whose primitive ids are `0 .. triangle_count` for
/// the triangles followed by `triangle_count ..` for the spheres (`wt_bvh_build` numbers them
/// so); planes are unbounded and tested separately. Each per-primitive material array has the
/// same count as its primitive array. Start from `wt_scene_empty()` (a zeroed struct would
/// put the camera inside material 0).
///
/// ```
/// use whitted::capi::{wt_scene_empty, WT_NO_MEDIUM};
/// let s = wt_scene_empty();
/// assert!(s.spheres.is_null() && s.sphere_count == 0);
/// assert_eq!(s.camera_medium, WT_NO_MEDIUM);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct WtScene {
    /// The BVH over triangles and spheres (obvhs `Bvh2` node layout, 16-byte aligned).
    pub bvh_nodes: *const WtBvhNode,
    /// Number of BVH nodes (0: no triangles or spheres are seen).
    pub bvh_node_count: usize,
    /// Leaf slots to primitive ids.
    pub bvh_primitive_indices: *const u32,
    /// Number of leaf slots.
    pub bvh_primitive_index_count: usize,
    /// An optional handle from `wt_bvh_build` over this scene's triangles and spheres whose
    /// 8-wide BVH the trace walks instead of the binary one (triangles tested four at a time,
    /// the same nearest hits). NULL: the binary BVH above, as before. It is borrowed like the
    /// arrays (keep it alive while the prepared scene is used); `wt_scene_prepare` checks it
    /// against the triangles (a `WT_STATUS_BVH_*` code for a handle built over other ones).
    pub wide_bvh: *const WtBvh,
    /// Triangles.
    pub triangles: *const WtTriangle,
    /// Material index per triangle (`triangle_count` entries).
    pub triangle_materials: *const u32,
    /// Number of triangles.
    pub triangle_count: usize,
    /// Spheres.
    pub spheres: *const WtSphere,
    /// Material index per sphere (`sphere_count` entries).
    pub sphere_materials: *const u32,
    /// Number of spheres.
    pub sphere_count: usize,
    /// Planes.
    pub planes: *const WtPlane,
    /// Material index per plane (`plane_count` entries).
    pub plane_materials: *const u32,
    /// Number of planes.
    pub plane_count: usize,
    /// Materials.
    pub materials: *const WtMaterial,
    /// Number of materials.
    pub material_count: usize,
    /// Point lights.
    pub lights: *const WtLight,
    /// Number of lights.
    pub light_count: usize,
    /// `I_ambient` per channel.
    pub ambient: WtVec3,
    /// What rays leaving the scene see, unless `environment` is set.
    pub background: WtBackground,
    /// An optional host environment (NULL: use `background`).
    pub environment: WtEnvironmentFn,
    /// Passed to `environment` as its `user` argument.
    pub environment_user: *mut c_void,
    /// Index of the material whose medium the camera sits in, or `WT_NO_MEDIUM` (vacuum).
    pub camera_medium: u32,
}

impl Default for WtScene {
    /// The empty scene, as `wt_scene_empty()`.
    fn default() -> Self {
        WtScene {
            bvh_nodes: core::ptr::null(),
            bvh_node_count: 0,
            bvh_primitive_indices: core::ptr::null(),
            bvh_primitive_index_count: 0,
            wide_bvh: core::ptr::null(),
            triangles: core::ptr::null(),
            triangle_materials: core::ptr::null(),
            triangle_count: 0,
            spheres: core::ptr::null(),
            sphere_materials: core::ptr::null(),
            sphere_count: 0,
            planes: core::ptr::null(),
            plane_materials: core::ptr::null(),
            plane_count: 0,
            materials: core::ptr::null(),
            material_count: 0,
            lights: core::ptr::null(),
            light_count: 0,
            ambient: WtVec3::default(),
            background: Background::default().into(),
            environment: None,
            environment_user: core::ptr::null_mut(),
            camera_medium: WT_NO_MEDIUM,
        }
    }
}

/// A scene validated once by `wt_scene_prepare`, which fills all three fields; `wt_trace` and
/// `wt_render_rows` take this. It borrows the same arrays as its `scene` (they must stay alive
/// and unchanged). `validated_magic` is a checksum of the other fields: a struct that
/// `wt_scene_prepare` did not fill, or whose fields were changed since, gives
/// `WT_STATUS_NOT_PREPARED`. Copying the struct is fine.
///
/// ```
/// use whitted::capi::{wt_scene_empty, wt_scene_prepare, WtPreparedScene, WT_STATUS_OK};
/// let mut p = WtPreparedScene::default();
/// assert_eq!(unsafe { wt_scene_prepare(&wt_scene_empty(), &mut p) }, WT_STATUS_OK);
/// assert_ne!(p.validated_magic, 0);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct WtPreparedScene {
    /// The scene, as passed to `wt_scene_prepare`.
    pub scene: WtScene,
    /// What it holds.
    pub features: WtFeatures,
    /// Checksum of `scene` and `features` written by `wt_scene_prepare` (never 0).
    pub validated_magic: u32,
}

impl From<WtTriangle> for Triangle {
    #[inline]
    fn from(t: WtTriangle) -> Self {
        Triangle {
            a: t.a.into(),
            b: t.b.into(),
            c: t.c.into(),
        }
    }
}

impl From<WtSphere> for Sphere {
    #[inline]
    fn from(s: WtSphere) -> Self {
        Sphere {
            center: s.center.into(),
            radius: s.radius,
        }
    }
}

impl From<WtPlane> for Plane {
    #[inline]
    fn from(p: WtPlane) -> Self {
        Plane {
            normal: p.normal.into(),
            offset: p.offset,
        }
    }
}

impl From<WtLight> for Light {
    #[inline]
    fn from(l: WtLight) -> Self {
        Light {
            position: l.position.into(),
            intensity: l.intensity.into(),
        }
    }
}

impl From<Checker> for WtChecker {
    #[inline]
    fn from(c: Checker) -> Self {
        WtChecker {
            color: c.color.into(),
            scale: c.scale,
            u: c.u.into(),
            v: c.v.into(),
        }
    }
}

impl From<WtChecker> for Checker {
    #[inline]
    fn from(c: WtChecker) -> Self {
        Checker {
            color: c.color.into(),
            scale: c.scale,
            u: c.u.into(),
            v: c.v.into(),
        }
    }
}

impl From<Material> for WtMaterial {
    #[inline]
    fn from(m: Material) -> Self {
        WtMaterial {
            color: m.color.into(),
            k_d: m.k_d,
            k_a: m.k_a,
            k_r: m.k_r,
            k_t: m.k_t,
            k_s: m.k_s,
            shininess: m.shininess,
            ior: m.ior,
            absorption: m.absorption.into(),
            fresnel: m.fresnel as u32,
            conductor_eta: m.conductor_eta.into(),
            conductor_k: m.conductor_k.into(),
            checker: m.checker.into(),
        }
    }
}

impl TryFrom<WtMaterial> for Material {
    type Error = WtStatus;
    /// `WT_STATUS_INVALID_PARAMETER` for an unknown `fresnel` value.
    #[inline]
    fn try_from(m: WtMaterial) -> Result<Self, WtStatus> {
        Ok(Material {
            color: m.color.into(),
            k_d: m.k_d,
            k_a: m.k_a,
            k_r: m.k_r,
            k_t: m.k_t,
            k_s: m.k_s,
            shininess: m.shininess,
            ior: m.ior,
            absorption: m.absorption.into(),
            fresnel: surface_fresnel(m.fresnel)?,
            conductor_eta: m.conductor_eta.into(),
            conductor_k: m.conductor_k.into(),
            checker: m.checker.into(),
        })
    }
}

impl From<Background> for WtBackground {
    #[inline]
    fn from(b: Background) -> Self {
        WtBackground {
            kind: match b.kind {
                BackgroundKind::Constant => WT_BACKGROUND_CONSTANT,
                BackgroundKind::Gradient => WT_BACKGROUND_GRADIENT,
                BackgroundKind::Card => WT_BACKGROUND_CARD,
            },
            color: b.color.into(),
            zenith: b.zenith.into(),
            up: b.up.into(),
            exponent: b.exponent,
        }
    }
}

impl TryFrom<WtBackground> for Background {
    type Error = WtStatus;
    /// `WT_STATUS_INVALID_PARAMETER` for an unknown `kind`.
    #[inline]
    fn try_from(b: WtBackground) -> Result<Self, WtStatus> {
        let kind = match b.kind {
            WT_BACKGROUND_CONSTANT => BackgroundKind::Constant,
            WT_BACKGROUND_GRADIENT => BackgroundKind::Gradient,
            WT_BACKGROUND_CARD => BackgroundKind::Card,
            _ => return Err(WT_STATUS_INVALID_PARAMETER),
        };
        Ok(Background {
            kind,
            color: b.color.into(),
            zenith: b.zenith.into(),
            up: b.up.into(),
            exponent: b.exponent,
        })
    }
}

impl From<TraceOptions> for WtTraceOptions {
    #[inline]
    fn from(o: TraceOptions) -> Self {
        WtTraceOptions {
            max_depth: o.max_depth,
            min_weight: o.min_weight,
            termination: match o.termination {
                Termination::Background => WT_TERMINATION_BACKGROUND,
                Termination::Black => WT_TERMINATION_BLACK,
                Termination::Constant => WT_TERMINATION_CONSTANT,
            },
            termination_color: o.termination_color.into(),
            self_occlusion: match o.self_occlusion {
                SelfOcclusion::Epsilon => WT_SELF_OCCLUSION_EPSILON,
                SelfOcclusion::NormalOffset => WT_SELF_OCCLUSION_NORMAL_OFFSET,
                SelfOcclusion::Robust => WT_SELF_OCCLUSION_ROBUST,
            },
            epsilon: o.epsilon,
            ambient: match o.ambient {
                AmbientMode::Shadowed => WT_AMBIENT_SHADOWED,
                AmbientMode::Always => WT_AMBIENT_ALWAYS,
            },
            triangle_test: match o.triangle_test {
                TriangleTest::Watertight => WT_TRIANGLE_TEST_WATERTIGHT,
                TriangleTest::MollerTrumbore => WT_TRIANGLE_TEST_MOLLER_TRUMBORE,
            },
            sphere_test: match o.sphere_test {
                SphereTest::Stable => WT_SPHERE_TEST_STABLE,
                SphereTest::Naive => WT_SPHERE_TEST_NAIVE,
            },
        }
    }
}

impl TryFrom<WtTraceOptions> for TraceOptions {
    type Error = WtStatus;
    /// `WT_STATUS_INVALID_PARAMETER` for an unknown mode value (the numbers are checked by
    /// the trace itself).
    #[inline]
    fn try_from(o: WtTraceOptions) -> Result<Self, WtStatus> {
        const BAD: WtStatus = WT_STATUS_INVALID_PARAMETER;
        Ok(TraceOptions {
            max_depth: o.max_depth,
            min_weight: o.min_weight,
            termination: match o.termination {
                WT_TERMINATION_BACKGROUND => Termination::Background,
                WT_TERMINATION_BLACK => Termination::Black,
                WT_TERMINATION_CONSTANT => Termination::Constant,
                _ => return Err(BAD),
            },
            termination_color: o.termination_color.into(),
            self_occlusion: match o.self_occlusion {
                WT_SELF_OCCLUSION_EPSILON => SelfOcclusion::Epsilon,
                WT_SELF_OCCLUSION_NORMAL_OFFSET => SelfOcclusion::NormalOffset,
                WT_SELF_OCCLUSION_ROBUST => SelfOcclusion::Robust,
                _ => return Err(BAD),
            },
            epsilon: o.epsilon,
            ambient: match o.ambient {
                WT_AMBIENT_SHADOWED => AmbientMode::Shadowed,
                WT_AMBIENT_ALWAYS => AmbientMode::Always,
                _ => return Err(BAD),
            },
            triangle_test: match o.triangle_test {
                WT_TRIANGLE_TEST_WATERTIGHT => TriangleTest::Watertight,
                WT_TRIANGLE_TEST_MOLLER_TRUMBORE => TriangleTest::MollerTrumbore,
                _ => return Err(BAD),
            },
            sphere_test: match o.sphere_test {
                WT_SPHERE_TEST_STABLE => SphereTest::Stable,
                WT_SPHERE_TEST_NAIVE => SphereTest::Naive,
                _ => return Err(BAD),
            },
        })
    }
}

impl From<TraceStats> for WtTraceStats {
    #[inline]
    fn from(s: TraceStats) -> Self {
        WtTraceStats {
            camera_rays: s.camera_rays,
            shadow_rays: s.shadow_rays,
            reflection_rays: s.reflection_rays,
            transmission_rays: s.transmission_rays,
            max_depth: s.max_depth,
            weight_cutoffs: s.weight_cutoffs,
            depth_cutoffs: s.depth_cutoffs,
            media_overflows: s.media_overflows,
        }
    }
}

impl From<WtTraceStats> for TraceStats {
    #[inline]
    fn from(s: WtTraceStats) -> Self {
        TraceStats {
            camera_rays: s.camera_rays,
            shadow_rays: s.shadow_rays,
            reflection_rays: s.reflection_rays,
            transmission_rays: s.transmission_rays,
            max_depth: s.max_depth,
            weight_cutoffs: s.weight_cutoffs,
            depth_cutoffs: s.depth_cutoffs,
            media_overflows: s.media_overflows,
        }
    }
}

impl From<Camera> for WtCamera {
    #[inline]
    fn from(c: Camera) -> Self {
        WtCamera {
            origin: c.origin.into(),
            forward: c.forward.into(),
            right: c.right.into(),
            up: c.up.into(),
        }
    }
}

impl From<WtCamera> for Camera {
    #[inline]
    fn from(c: WtCamera) -> Self {
        Camera {
            origin: c.origin.into(),
            forward: c.forward.into(),
            right: c.right.into(),
            up: c.up.into(),
        }
    }
}

impl From<Features> for WtFeatures {
    #[inline]
    fn from(f: Features) -> Self {
        WtFeatures {
            reflection: f.reflection,
            transmission: f.transmission,
            absorption: f.absorption,
            lights: f.lights,
            textures: f.textures,
            highlights: f.highlights,
        }
    }
}

// The arrays the kernel reads in place: each Wt type has exactly the layout of its Rust type
// (same size, alignment and field offsets; every field a float, a u32 or a struct of them).
// `WtMaterial::fresnel` holds a u32 where `Material` holds a repr(C) enum of the same size:
// the trace layer checks every tag before it views a WtMaterial array as Materials.
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<WtTriangle>() == size_of::<Triangle>());
    assert!(align_of::<WtTriangle>() == align_of::<Triangle>());
    assert!(offset_of!(WtTriangle, b) == offset_of!(Triangle, b));
    assert!(offset_of!(WtTriangle, c) == offset_of!(Triangle, c));
    assert!(size_of::<WtSphere>() == size_of::<Sphere>());
    assert!(align_of::<WtSphere>() == align_of::<Sphere>());
    assert!(offset_of!(WtSphere, radius) == offset_of!(Sphere, radius));
    assert!(size_of::<WtPlane>() == size_of::<Plane>());
    assert!(align_of::<WtPlane>() == align_of::<Plane>());
    assert!(offset_of!(WtPlane, offset) == offset_of!(Plane, offset));
    assert!(size_of::<WtLight>() == size_of::<Light>());
    assert!(align_of::<WtLight>() == align_of::<Light>());
    assert!(offset_of!(WtLight, intensity) == offset_of!(Light, intensity));
    assert!(size_of::<glam::Vec3>() == size_of::<WtVec3>());
    assert!(align_of::<glam::Vec3>() == align_of::<WtVec3>());
    assert!(size_of::<SurfaceFresnel>() == size_of::<u32>());
    assert!(align_of::<SurfaceFresnel>() == align_of::<u32>());
    assert!(size_of::<WtMaterial>() == size_of::<Material>());
    assert!(size_of::<WtMaterial>() == 120);
    assert!(align_of::<WtMaterial>() == align_of::<Material>());
    assert!(offset_of!(WtMaterial, k_d) == offset_of!(Material, k_d));
    assert!(offset_of!(WtMaterial, k_a) == offset_of!(Material, k_a));
    assert!(offset_of!(WtMaterial, k_r) == offset_of!(Material, k_r));
    assert!(offset_of!(WtMaterial, k_t) == offset_of!(Material, k_t));
    assert!(offset_of!(WtMaterial, k_s) == offset_of!(Material, k_s));
    assert!(offset_of!(WtMaterial, shininess) == offset_of!(Material, shininess));
    assert!(offset_of!(WtMaterial, ior) == offset_of!(Material, ior));
    assert!(offset_of!(WtMaterial, absorption) == offset_of!(Material, absorption));
    assert!(offset_of!(WtMaterial, fresnel) == offset_of!(Material, fresnel));
    assert!(offset_of!(WtMaterial, conductor_eta) == offset_of!(Material, conductor_eta));
    assert!(offset_of!(WtMaterial, conductor_k) == offset_of!(Material, conductor_k));
    assert!(offset_of!(WtMaterial, checker) == offset_of!(Material, checker));
    assert!(size_of::<WtChecker>() == size_of::<Checker>());
    assert!(offset_of!(WtChecker, scale) == offset_of!(Checker, scale));
    assert!(offset_of!(WtChecker, u) == offset_of!(Checker, u));
    assert!(offset_of!(WtChecker, v) == offset_of!(Checker, v));
    // Read byte-wise by the trace layer (a C bool is one byte, 0 or 1).
    assert!(size_of::<WtFeatures>() == 6 && align_of::<WtFeatures>() == 1);
    assert!(offset_of!(WtFeatures, transmission) == 1);
    assert!(offset_of!(WtFeatures, absorption) == 2);
    assert!(offset_of!(WtFeatures, lights) == 3);
    assert!(offset_of!(WtFeatures, textures) == 4);
    assert!(offset_of!(WtFeatures, highlights) == 5);
    // Plain layouts C sees through the header.
    assert!(size_of::<WtBackground>() == 44 && offset_of!(WtBackground, color) == 4);
    assert!(size_of::<WtTraceOptions>() == 44);
    assert!(offset_of!(WtTraceOptions, termination_color) == 12);
    assert!(size_of::<WtTraceStats>() == 64 && offset_of!(WtTraceStats, max_depth) == 32);
    assert!(offset_of!(WtTraceStats, weight_cutoffs) == 40);
    assert!(size_of::<WtCamera>() == 48);
};
