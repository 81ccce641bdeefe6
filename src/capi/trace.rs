//! The recursive trace over the C ABI: scene preparation, one ray, a row range of a pinhole
//! image, sRGB encoding, and the constructors of materials, backgrounds, options and cameras.
//!
//! A thin shell: each function checks its pointers, converts (enum fields by a checked match),
//! calls the Rust function of the same name and writes the result out. It never allocates,
//! never panics, and gives the same bits as the Rust call. Outputs are left untouched when a
//! function returns an error status (except the pixels of `wt_render_rows`).
use super::bvh::{borrow_bvh, borrow_bvh8};
use super::status::{
    check_optional, check_ptr, read, slice, slice_mut, status, trace_status, WtStatus,
    WT_STATUS_BAD_BUFFER, WT_STATUS_INVALID_PARAMETER, WT_STATUS_NOT_PREPARED,
};
use super::trace_types::{
    surface_fresnel, WtBackground, WtCamera, WtFeatures, WtMaterial, WtPreparedScene, WtScene,
    WtTraceOptions, WtTraceStats,
};
use super::types::{WtRay, WtVec3};
use crate::trace::{
    Background, Camera, Features, Light, Material, Plane, PreparedScene, Scene, Sphere,
    TraceOptions, TraceStats, Triangle,
};
use crate::{Ray, Vec3};
use core::ffi::c_void;
use core::ptr::addr_of;

/// Views the C array `ptr[0..len]` of `W` as `R`s in place.
///
/// # Safety
/// As [`slice`]; `W` and `R` must have the same size and alignment, and every value of `W` in
/// the array must be a valid `R`.
#[inline]
unsafe fn view<'a, W, R>(ptr: *const W, len: usize) -> Result<&'a [R], WtStatus> {
    // SAFETY: forwarded from this function's contract.
    let s = unsafe { slice(ptr, len) }?;
    // SAFETY: same size and alignment, valid values (the caller's contract); same length.
    Ok(unsafe { core::slice::from_raw_parts(s.as_ptr().cast::<R>(), s.len()) })
}

/// The kernel's borrowed scene over the arrays `s` points to, without its environment.
/// Every `WtMaterial::fresnel` tag is checked here, on every call, before the material array
/// is viewed as `Material`s; the background kind likewise.
///
/// # Safety
/// Each array of `s` must be NULL or readable for its count, and unchanged during `'a`;
/// `s.wide_bvh` NULL or a live handle from `wt_bvh_build`, not freed during `'a`.
unsafe fn borrow_scene<'a>(s: &WtScene) -> Result<Scene<'a>, WtStatus> {
    // SAFETY (all blocks below): forwarded from this function's contract; the Wt element types
    // have the layouts of the Rust ones (asserted in trace_types.rs and bvh.rs) and hold only
    // floats and u32s, except WtMaterial::fresnel, checked before the view.
    let bvh = unsafe {
        borrow_bvh(
            s.bvh_nodes,
            s.bvh_node_count,
            s.bvh_primitive_indices,
            s.bvh_primitive_index_count,
        )
    }?;
    let tagged: &[WtMaterial] = unsafe { slice(s.materials, s.material_count) }?;
    if tagged.iter().any(|m| surface_fresnel(m.fresnel).is_err()) {
        return Err(WT_STATUS_INVALID_PARAMETER);
    }
    let materials =
        unsafe { core::slice::from_raw_parts(tagged.as_ptr().cast::<Material>(), tagged.len()) };
    Ok(Scene {
        bvh,
        bvh4: None,
        bvh8: unsafe { borrow_bvh8(s.wide_bvh) }?,
        triangles: unsafe { view::<_, Triangle>(s.triangles, s.triangle_count) }?,
        triangle_materials: unsafe { slice(s.triangle_materials, s.triangle_count) }?,
        spheres: unsafe { view::<_, Sphere>(s.spheres, s.sphere_count) }?,
        sphere_materials: unsafe { slice(s.sphere_materials, s.sphere_count) }?,
        planes: unsafe { view::<_, Plane>(s.planes, s.plane_count) }?,
        plane_materials: unsafe { slice(s.plane_materials, s.plane_count) }?,
        materials,
        lights: unsafe { view::<_, Light>(s.lights, s.light_count) }?,
        ambient: s.ambient.into(),
        background: Background::try_from(s.background)?,
        environment: None,
        camera_medium: s.camera_medium,
        // Whatever the C ABI does not express yet stays empty.
        ..Scene::default()
    })
}

/// The host's environment callback and its user pointer.
#[derive(Clone, Copy)]
struct HostEnvironment {
    f: unsafe extern "C" fn(*mut c_void, WtVec3) -> WtVec3,
    user: *mut c_void,
}

// SAFETY: the kernel calls the environment only on the thread that called wt_trace /
// wt_render_rows; `Scene` requires `Sync` for Rust hosts that share it across threads. The C
// contract (WtEnvironmentFn) makes the callback safe to call from every thread the host
// traces on.
unsafe impl Sync for HostEnvironment {}

impl HostEnvironment {
    #[inline]
    fn radiance(&self, dir: Vec3) -> Vec3 {
        // SAFETY: the host's callback and its own user pointer, per WtEnvironmentFn's contract.
        unsafe { (self.f)(self.user, dir.into()) }.into()
    }
}

/// FNV-1a over the words of a prepared scene: pointers, counts, floats' bits, features. Never
/// 0, so a zeroed `WtPreparedScene` is never taken as prepared.
fn scene_magic(s: &WtScene, f: &Features) -> u32 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let v = |v: WtVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()].map(u64::from);
    let b = &s.background;
    let features = [
        f.reflection,
        f.transmission,
        f.absorption,
        f.lights,
        f.textures,
        f.highlights,
    ]
    .iter()
    .enumerate()
    .fold(0u64, |acc, (i, &on)| acc | (u64::from(on) << i));
    let words = [
        s.bvh_nodes as usize as u64,
        s.bvh_node_count as u64,
        s.bvh_primitive_indices as usize as u64,
        s.bvh_primitive_index_count as u64,
        s.wide_bvh as usize as u64,
        s.triangles as usize as u64,
        s.triangle_materials as usize as u64,
        s.triangle_count as u64,
        s.spheres as usize as u64,
        s.sphere_materials as usize as u64,
        s.sphere_count as u64,
        s.planes as usize as u64,
        s.plane_materials as usize as u64,
        s.plane_count as u64,
        s.materials as usize as u64,
        s.material_count as u64,
        s.lights as usize as u64,
        s.light_count as u64,
        u64::from(b.kind),
        u64::from(b.exponent.to_bits()),
        s.environment.map_or(0, |e| e as usize as u64),
        s.environment_user as usize as u64,
        u64::from(s.camera_medium),
        features,
    ];
    let vectors = [s.ambient, b.color, b.zenith, b.up];
    let mut h = OFFSET;
    for w in words.into_iter().chain(vectors.into_iter().flat_map(v)) {
        for byte in w.to_le_bytes() {
            h = (h ^ u64::from(byte)).wrapping_mul(PRIME);
        }
    }
    let folded = (h ^ (h >> 32)) as u32;
    folded.max(1)
}

/// Reads `*p` (checked NULL/aligned, the magic matched against its fields), rebuilds the
/// borrowed prepared scene and runs `body` on it.
///
/// # Safety
/// `p` must be NULL or readable; a prepared scene's arrays must still be alive and unchanged.
unsafe fn with_prepared<R>(
    p: *const WtPreparedScene,
    body: impl FnOnce(&PreparedScene<'_>) -> Result<R, WtStatus>,
) -> Result<R, WtStatus> {
    check_ptr(p)?;
    // SAFETY: `p` is non-NULL, aligned and readable. Only fields valid for every bit pattern
    // are read as themselves; the C bools of `features` are read as bytes (any byte value is
    // tolerated, and then fails the magic unless it is 0 or 1).
    let (s, magic, bytes) = unsafe {
        (
            addr_of!((*p).scene).read(),
            addr_of!((*p).validated_magic).read(),
            addr_of!((*p).features).cast::<[u8; 6]>().read(),
        )
    };
    if bytes.iter().any(|&b| b > 1) {
        return Err(WT_STATUS_NOT_PREPARED);
    }
    let [reflection, transmission, absorption, lights, textures, highlights] =
        bytes.map(|b| b != 0);
    let features = Features {
        reflection,
        transmission,
        absorption,
        lights,
        textures,
        highlights,
    };
    if magic != scene_magic(&s, &features) {
        return Err(WT_STATUS_NOT_PREPARED);
    }
    // SAFETY: forwarded from this function's contract.
    let mut scene = unsafe { borrow_scene(&s) }?;
    let env = s.environment.map(|f| HostEnvironment {
        f,
        user: s.environment_user,
    });
    let radiance = move |d: Vec3| env.map_or(Vec3::ZERO, |e| e.radiance(d));
    if env.is_some() {
        scene.environment = Some(&radiance);
    }
    body(&PreparedScene { scene, features })
}

/// Adds `add` into the optional `*stats`.
///
/// # Safety
/// `stats` must be NULL or checked aligned and writable.
#[inline]
unsafe fn add_stats(stats: *mut WtTraceStats, add: &TraceStats) {
    // SAFETY: the caller's contract; WtTraceStats holds only integers.
    if let Some(out) = unsafe { stats.as_mut() } {
        let mut sum = TraceStats::from(*out);
        sum.merge(add);
        *out = sum.into();
    }
}

/// The empty scene: every array NULL with count 0, ambient 0, a black constant background, no
/// environment, the camera in vacuum (`WT_NO_MEDIUM`). Fill in the arrays you have.
///
/// ```
/// use whitted::capi::{wt_scene_empty, WT_BACKGROUND_CONSTANT};
/// let s = wt_scene_empty();
/// assert_eq!((s.material_count, s.background.kind), (0, WT_BACKGROUND_CONSTANT));
/// assert!(s.environment.is_none());
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_scene_empty() -> WtScene {
    WtScene::default()
}

/// Validates `*scene` once (counts, pointers, BVH, material indices, enum fields and
/// parameters), derives its features and fills `*out`, which `wt_trace` and `wt_render_rows`
/// then take. Costs one pass over the BVH and the material indices (and, with
/// `WtScene::wide_bvh`, one over the 8-wide BVH and its triangle blocks, checked against the
/// triangles). The scene's arrays are borrowed, not copied: they must stay alive and unchanged
/// while `*out` is used.
///
/// Errors (`*out` untouched): `WT_STATUS_NULL_POINTER` (NULL `scene`/`out`, or an array NULL
/// with a count > 0), `WT_STATUS_MISALIGNED`, `WT_STATUS_BAD_COUNTS`, a `WT_STATUS_BVH_*`
/// code, `WT_STATUS_MATERIAL_OUT_OF_RANGE` (a primitive's material index or `camera_medium`),
/// `WT_STATUS_INVALID_PARAMETER` (NaN/inf or out-of-range values, unknown enum values).
///
/// # Safety
/// `scene` must be NULL or readable, each of its arrays NULL or readable for its count, its
/// `wide_bvh` NULL or a live handle from `wt_bvh_build`;
/// `out` must be NULL or writable.
///
/// ```
/// use whitted::capi::*;
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let planes = [WtPlane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }];
/// let plane_materials = [0u32];
/// let materials = [wt_material_diffuse(v(1.0, 1.0, 1.0))];
/// let mut s = wt_scene_empty();
/// (s.planes, s.plane_materials, s.plane_count) = (planes.as_ptr(), plane_materials.as_ptr(), 1);
/// (s.materials, s.material_count) = (materials.as_ptr(), 1);
/// let mut p = WtPreparedScene::default();
/// assert_eq!(unsafe { wt_scene_prepare(&s, &mut p) }, WT_STATUS_OK);
/// s.material_count = 0; // plane material 0 no longer exists
/// assert_eq!(unsafe { wt_scene_prepare(&s, &mut p) }, WT_STATUS_MATERIAL_OUT_OF_RANGE);
/// assert_eq!(unsafe { wt_scene_prepare(std::ptr::null(), &mut p) }, WT_STATUS_NULL_POINTER);
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_scene_prepare(
    scene: *const WtScene,
    out: *mut WtPreparedScene,
) -> WtStatus {
    status((|| {
        // SAFETY: WtScene holds only pointers, integers, floats and an optional fn pointer.
        let s = unsafe { read(scene) }?;
        check_ptr(out.cast_const())?;
        // SAFETY: forwarded from this function's contract.
        let prepared = unsafe { borrow_scene(&s) }?
            .prepare()
            .map_err(trace_status)?;
        let features = prepared.features();
        let filled = WtPreparedScene {
            scene: s,
            features: WtFeatures::from(features),
            validated_magic: scene_magic(&s, &features),
        };
        // SAFETY: `out` checked non-NULL and aligned; writable per the contract.
        unsafe { out.write(filled) };
        Ok(())
    })())
}

/// Traces one ray through a prepared scene and writes its radiance (linear RGB) to `*color`;
/// the ray's counts are added into `*stats` when it is not NULL. The ray may have any
/// non-zero direction; its `t_min`/`t_max` bound the first segment.
///
/// Errors (`*color` and `*stats` untouched): `WT_STATUS_NULL_POINTER`, `WT_STATUS_MISALIGNED`,
/// `WT_STATUS_NOT_PREPARED`, `WT_STATUS_INVALID_PARAMETER` (unknown option modes, NaN options,
/// a NaN/inf/zero-direction ray, or an unknown material `fresnel` tag written since
/// preparing), `WT_STATUS_DEPTH_OVER_MAXIMUM`, a `WT_STATUS_BVH_*` code when traversal fails.
/// Each call re-checks the material tags (one pass over the materials): trace many rays with
/// `wt_render_rows` where possible.
///
/// # Safety
/// `scene` must be NULL or a readable prepared scene whose arrays are still alive and
/// unchanged; `ray` and `options` NULL or readable; `color` NULL or writable; `stats` NULL or
/// readable and writable.
///
/// ```
/// use whitted::capi::*;
/// let mut s = wt_scene_empty();
/// s.background = wt_background_constant(WtVec3 { x: 0.1, y: 0.2, z: 0.3 });
/// let mut p = WtPreparedScene::default();
/// assert_eq!(unsafe { wt_scene_prepare(&s, &mut p) }, WT_STATUS_OK);
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// let ray = WtRay { origin: WtVec3::default(), dir: WtVec3 { x: 0.0, y: 0.0, z: 1.0 }, t_min: 0.0, t_max: f32::INFINITY };
/// let (mut c, mut stats) = (WtVec3::default(), WtTraceStats::default());
/// assert_eq!(unsafe { wt_trace(&p, &ray, &o, &mut c, &mut stats) }, WT_STATUS_OK);
/// assert_eq!((c.x, c.y, c.z, stats.camera_rays), (0.1, 0.2, 0.3, 1));
/// o.max_depth = WT_MAX_DEPTH + 1;
/// assert_eq!(unsafe { wt_trace(&p, &ray, &o, &mut c, std::ptr::null_mut()) }, WT_STATUS_DEPTH_OVER_MAXIMUM);
/// ```
#[no_mangle]
// No `no_panic` proof: it covers the Rust trace, which the proof build cannot show
// panic-free (the kernel's `trace` carries no such attribute either).
pub unsafe extern "C" fn wt_trace(
    scene: *const WtPreparedScene,
    ray: *const WtRay,
    options: *const WtTraceOptions,
    color: *mut WtVec3,
    stats: *mut WtTraceStats,
) -> WtStatus {
    status((|| {
        check_ptr(scene)?;
        // SAFETY: WtRay and WtTraceOptions hold only floats and u32s.
        let ray = Ray::from(unsafe { read(ray) }?);
        // SAFETY: as above.
        let options = unsafe { read(options) }?;
        check_ptr(color.cast_const())?;
        check_optional(stats.cast_const())?;
        let options = TraceOptions::try_from(options)?;
        let mut counted = TraceStats::default();
        // SAFETY: forwarded from this function's contract.
        let c = unsafe {
            with_prepared(scene, |ps| {
                crate::trace::trace(ps, &ray, &options, &mut counted).map_err(trace_status)
            })
        }?;
        // SAFETY: `color` checked non-NULL and aligned, `stats` NULL or aligned; both
        // writable per the contract.
        unsafe {
            color.write(c.into());
            add_stats(stats, &counted);
        }
        Ok(())
    })())
}

/// Renders rows `y0 .. y1` of a `width × height` pinhole image of a prepared scene into
/// `rgb`: linear RGB, 3 floats a pixel, row-major, starting with row `y0` at `rgb[0]` (row 0
/// is the top of the image, pixel centres at `(x + 0.5, y + 0.5)`). `rgb_len` is the number
/// of floats available at `rgb` and must be at least `3·width·(y1 − y0)`; only those are
/// written. Calls for disjoint row ranges are independent: hosts parallelise by rows, one
/// call per thread. The rows' counts are added into `*stats` when it is not NULL.
///
/// Errors: `WT_STATUS_BAD_BUFFER` (buffer too small, `y0 > y1`, `y1 > height`, `width == 0`),
/// and those of `wt_trace`; `*stats` is then untouched, and the contents of `rgb` are
/// unspecified when a BVH traversal error stopped the render midway.
///
/// # Safety
/// As `wt_trace`; `camera` NULL or readable; `rgb` NULL or writable for `rgb_len` floats, not
/// overlapping anything else passed.
///
/// ```
/// use whitted::capi::*;
/// let mut s = wt_scene_empty();
/// s.background = wt_background_constant(WtVec3 { x: 1.0, y: 1.0, z: 1.0 });
/// let mut p = WtPreparedScene::default();
/// assert_eq!(unsafe { wt_scene_prepare(&s, &mut p) }, WT_STATUS_OK);
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let cam = wt_camera_look_at(v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 0.0, 1.0), 60.0, 1.0);
/// let mut rgb = [0.0f32; 3 * 4 * 2];
/// let mut stats = WtTraceStats::default();
/// let st = unsafe { wt_render_rows(&p, &cam, &o, 4, 4, 1, 3, rgb.as_mut_ptr(), rgb.len(), &mut stats) };
/// assert_eq!((st, stats.camera_rays), (WT_STATUS_OK, 8));
/// assert!(rgb.iter().all(|&c| c == 1.0));
/// let small = unsafe { wt_render_rows(&p, &cam, &o, 4, 4, 0, 3, rgb.as_mut_ptr(), rgb.len(), &mut stats) };
/// assert_eq!(small, WT_STATUS_BAD_BUFFER);
/// ```
#[no_mangle]
// No `no_panic` proof: it covers the Rust trace, which the proof build cannot show
// panic-free (the kernel's `trace` carries no such attribute either).
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn wt_render_rows(
    scene: *const WtPreparedScene,
    camera: *const WtCamera,
    options: *const WtTraceOptions,
    width: u32,
    height: u32,
    y0: u32,
    y1: u32,
    rgb: *mut f32,
    rgb_len: usize,
    stats: *mut WtTraceStats,
) -> WtStatus {
    status((|| {
        check_ptr(scene)?;
        // SAFETY: WtCamera and WtTraceOptions hold only floats and u32s.
        let camera = Camera::from(unsafe { read(camera) }?);
        // SAFETY: as above.
        let options = unsafe { read(options) }?;
        check_optional(stats.cast_const())?;
        let needed = y1
            .checked_sub(y0)
            .and_then(|rows| (rows as usize).checked_mul(width as usize))
            .and_then(|px| px.checked_mul(3))
            .ok_or(WT_STATUS_BAD_BUFFER)?;
        if rgb_len < needed {
            return Err(WT_STATUS_BAD_BUFFER);
        }
        // SAFETY: forwarded from this function's contract.
        let out = unsafe { slice_mut(rgb, rgb_len) }?;
        let out = out.get_mut(..needed).ok_or(WT_STATUS_BAD_BUFFER)?;
        let options = TraceOptions::try_from(options)?;
        let mut counted = TraceStats::default();
        // SAFETY: forwarded from this function's contract.
        unsafe {
            with_prepared(scene, |ps| {
                crate::trace::render_rows(
                    ps,
                    &camera,
                    &options,
                    width,
                    height,
                    y0,
                    y1,
                    out,
                    &mut counted,
                )
                .map_err(trace_status)
            })
        }?;
        // SAFETY: `stats` NULL or checked aligned; writable per the contract.
        unsafe { add_stats(stats, &counted) };
        Ok(())
    })())
}

/// Encodes linear RGB floats to 8-bit sRGB (IEC 61966-2-1 on values clamped to [0, 1], NaN as
/// 0, rounded to nearest): `min(n, out_len)` bytes, the same bytes as the Rust
/// `encode_srgb8`. Returns how many bytes were written: 0 for a NULL or misaligned pointer
/// whose count is > 0.
///
/// # Safety
/// `linear` must be NULL or readable for `n` floats; `out` NULL or writable for `out_len`
/// bytes.
///
/// ```
/// use whitted::capi::wt_encode_srgb8;
/// let mut px = [0u8; 3];
/// assert_eq!(unsafe { wt_encode_srgb8([0.0f32, 1.0, 0.5].as_ptr(), 3, px.as_mut_ptr(), 3) }, 3);
/// assert_eq!(px, [0, 255, 188]);
/// assert_eq!(unsafe { wt_encode_srgb8(std::ptr::null(), 3, px.as_mut_ptr(), 3) }, 0);
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_encode_srgb8(
    linear: *const f32,
    n: usize,
    out: *mut u8,
    out_len: usize,
) -> usize {
    // SAFETY: forwarded from this function's contract.
    let (Ok(linear), Ok(out)) = (unsafe { slice(linear, n) }, unsafe {
        slice_mut(out, out_len)
    }) else {
        return 0;
    };
    crate::trace::encode_srgb8(linear, out)
}

/// Writes the default trace options to `*out` (NULL: nothing): `max_depth` 8, `min_weight`
/// 1e-3, background termination (`termination_color` black), the robust self-occlusion
/// offset (`epsilon` 1e-4 for the other modes), shadowed ambient, watertight triangles,
/// stable spheres.
///
/// # Safety
/// `out` must be NULL or writable.
///
/// ```
/// use whitted::capi::*;
/// let mut o = WtTraceOptions::default();
/// unsafe { wt_trace_options_default(&mut o) };
/// assert_eq!((o.max_depth, o.epsilon, o.self_occlusion), (8, 1e-4, WT_SELF_OCCLUSION_ROBUST));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_trace_options_default(out: *mut WtTraceOptions) {
    if check_ptr(out.cast_const()).is_ok() {
        // SAFETY: non-NULL, aligned, writable per the contract.
        unsafe { out.write(TraceOptions::default().into()) };
    }
}

/// A pinhole camera at `eye` looking at `target`, `up` roughly up, `vfov_deg` the vertical
/// field of view in degrees, `aspect` = width / height (the Rust `Camera::look_at`).
///
/// ```
/// use whitted::capi::{wt_camera_look_at, WtVec3};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let cam = wt_camera_look_at(v(0.0, 0.0, 5.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 90.0, 2.0);
/// assert_eq!(cam.forward, v(0.0, 0.0, -1.0));
/// assert!((cam.up.y - 1.0).abs() < 1e-6 && (cam.right.x - 2.0).abs() < 1e-6); // tan 45° = 1
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_camera_look_at(
    eye: WtVec3,
    target: WtVec3,
    up: WtVec3,
    vfov_deg: f32,
    aspect: f32,
) -> WtCamera {
    Camera::look_at(eye.into(), target.into(), up.into(), vfov_deg, aspect).into()
}

/// A matte surface of albedo `color`: `k_d = 1`, `k_a = 1`, nothing else.
///
/// ```
/// use whitted::capi::{wt_material_diffuse, WtVec3};
/// let m = wt_material_diffuse(WtVec3 { x: 0.8, y: 0.8, z: 0.8 });
/// assert_eq!((m.k_d, m.k_a, m.k_r, m.k_t), (1.0, 1.0, 0.0, 0.0));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_material_diffuse(color: WtVec3) -> WtMaterial {
    Material::diffuse(color.into()).into()
}

/// A perfect mirror with constant reflection coefficient `k_r` (no diffuse, no ambient).
///
/// ```
/// use whitted::capi::{wt_material_mirror, WT_SURFACE_FRESNEL_CONSTANT};
/// let m = wt_material_mirror(0.9);
/// assert_eq!((m.k_r, m.k_d, m.fresnel), (0.9, 0.0, WT_SURFACE_FRESNEL_CONSTANT));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_material_mirror(k_r: f32) -> WtMaterial {
    Material::mirror(k_r).into()
}

/// Clear glass (or water) of index `ior`, weighted by exact Fresnel (`k_r = k_t = 1`).
///
/// ```
/// use whitted::capi::{wt_material_glass, WT_SURFACE_FRESNEL_EXACT};
/// let m = wt_material_glass(1.33);
/// assert_eq!((m.ior, m.k_t, m.fresnel), (1.33, 1.0, WT_SURFACE_FRESNEL_EXACT));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_material_glass(ior: f32) -> WtMaterial {
    Material::glass(ior).into()
}

/// A conductor of complex index `eta + i k` per channel, reflection weighted by the conductor
/// Fresnel equations.
///
/// ```
/// use whitted::capi::{wt_material_conductor, WtVec3, WT_SURFACE_FRESNEL_CONDUCTOR};
/// let gold = wt_material_conductor(WtVec3 { x: 0.18, y: 0.42, z: 1.37 }, WtVec3 { x: 3.42, y: 2.35, z: 1.77 });
/// assert_eq!((gold.fresnel, gold.conductor_k.x), (WT_SURFACE_FRESNEL_CONDUCTOR, 3.42));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_material_conductor(eta: WtVec3, k: WtVec3) -> WtMaterial {
    Material::conductor(eta.into(), k.into()).into()
}

/// A constant background `color`.
///
/// ```
/// use whitted::capi::{wt_background_constant, WtVec3, WT_BACKGROUND_CONSTANT};
/// let b = wt_background_constant(WtVec3 { x: 1.0, y: 0.0, z: 0.0 });
/// assert_eq!((b.kind, b.color.x), (WT_BACKGROUND_CONSTANT, 1.0));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_background_constant(color: WtVec3) -> WtBackground {
    Background::constant(color.into()).into()
}

/// A vertical sky gradient from `horizon` (and below) to `zenith` along unit `up`:
/// `lerp(horizon, zenith, max(0, d̂·up)^exponent)`.
///
/// ```
/// use whitted::capi::{wt_background_gradient, WtVec3, WT_BACKGROUND_GRADIENT};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let b = wt_background_gradient(v(1.0, 1.0, 1.0), v(0.2, 0.4, 1.0), v(0.0, 1.0, 0.0), 0.8);
/// assert_eq!((b.kind, b.zenith.y, b.exponent), (WT_BACKGROUND_GRADIENT, 0.4, 0.8));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_background_gradient(
    horizon: WtVec3,
    zenith: WtVec3,
    up: WtVec3,
    exponent: f32,
) -> WtBackground {
    Background::gradient(horizon.into(), zenith.into(), up.into(), exponent).into()
}

/// The business card's sky `color·(1 − d̂·up)^exponent`.
///
/// ```
/// use whitted::capi::{wt_background_card, WtVec3, WT_BACKGROUND_CARD};
/// let v = |x, y, z| WtVec3 { x, y, z };
/// let b = wt_background_card(v(0.7, 0.6, 1.0), v(0.0, 0.0, 1.0), 4.0);
/// assert_eq!((b.kind, b.exponent), (WT_BACKGROUND_CARD, 4.0));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_background_card(color: WtVec3, up: WtVec3, exponent: f32) -> WtBackground {
    Background::card(color.into(), up.into(), exponent).into()
}

#[cfg(test)]
mod tests {
    use super::super::bvh::wt_bvh_validate;
    use super::super::status::{wt_status_str, WT_STATUS_OK};
    use super::*;
    use core::hint::black_box;

    /// Calls every no-panic-annotated function of the trace's C layer on opaque input, so that
    /// the `--cfg whitted_no_panic` build has to prove them, and checks what they return.
    #[test]
    fn annotated_functions_run_on_opaque_input() {
        let v = |x: f32, y: f32, z: f32| WtVec3 {
            x: black_box(x),
            y: black_box(y),
            z: black_box(z),
        };
        let mut materials = [
            wt_material_diffuse(v(0.8, 0.8, 0.8)),
            wt_material_mirror(black_box(0.9)),
            wt_material_glass(black_box(1.5)),
            wt_material_conductor(v(0.2, 0.9, 1.1), v(3.9, 2.4, 2.3)),
        ];
        materials[0].checker.scale = black_box(1.0);
        let backgrounds = [
            wt_background_constant(v(0.1, 0.2, 0.3)),
            wt_background_gradient(v(1.0, 1.0, 1.0), v(0.2, 0.4, 1.0), v(0.0, 1.0, 0.0), 0.8),
            wt_background_card(v(0.7, 0.6, 1.0), v(0.0, 0.0, 1.0), 4.0),
        ];
        let mut options = WtTraceOptions::default();
        // SAFETY: a valid, writable struct.
        unsafe { wt_trace_options_default(black_box(&mut options)) };
        let camera = wt_camera_look_at(
            v(0.0, 1.0, 3.0),
            v(0.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0),
            black_box(60.0),
            black_box(1.0),
        );
        let planes = [super::super::trace_types::WtPlane {
            normal: v(0.0, 1.0, 0.0),
            offset: 0.0,
        }];
        let plane_materials = [black_box(0u32)];
        let mut scene = wt_scene_empty();
        scene.planes = planes.as_ptr();
        scene.plane_materials = plane_materials.as_ptr();
        scene.plane_count = black_box(1);
        scene.materials = materials.as_ptr();
        scene.material_count = black_box(materials.len());
        scene.background = backgrounds[black_box(1)];
        let mut prepared = WtPreparedScene::default();
        // SAFETY: valid pointers to live arrays throughout.
        unsafe {
            assert_eq!(
                wt_scene_prepare(black_box(&scene), &mut prepared),
                WT_STATUS_OK
            );
            assert!(prepared.features.textures && !prepared.features.lights);
            let mut rgb = [0.0f32; 3 * 2 * 2];
            let mut stats = WtTraceStats::default();
            let s = wt_render_rows(
                &prepared,
                &camera,
                &options,
                2,
                black_box(2),
                0,
                2,
                rgb.as_mut_ptr(),
                rgb.len(),
                &mut stats,
            );
            assert_eq!((s, stats.camera_rays), (WT_STATUS_OK, 4));
            // The two top pixels see the blue sky; the two bottom ones the floor, black
            // without lights or ambient.
            assert!(rgb[2] > rgb[0] && rgb[5] > rgb[3] && rgb[0] > 0.0);
            assert_eq!(&rgb[6..], &[0.0; 6]);
            let ray = WtRay {
                origin: camera.origin,
                dir: camera.forward,
                t_min: 0.0,
                t_max: f32::INFINITY,
            };
            let mut c = WtVec3::default();
            let s = wt_trace(&prepared, &ray, &options, &mut c, core::ptr::null_mut());
            assert_eq!(s, WT_STATUS_OK);
            assert_eq!(c, backgrounds[1].color); // along the horizon: the horizon colour
            let mut px = [0u8; 12];
            assert_eq!(wt_encode_srgb8(rgb.as_ptr(), 12, px.as_mut_ptr(), 12), 12);
            assert_eq!(
                wt_bvh_validate(core::ptr::null(), 0, core::ptr::null(), 0, 0),
                0
            );
            assert!(!wt_status_str(black_box(3)).is_null());
        }
    }
}
