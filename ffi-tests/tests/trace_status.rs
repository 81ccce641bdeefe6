//! The trace's C contract on bad input, observed from C (`c/wt_trace_calls.c`): a NULL scene,
//! NULL arrays with counts, impossible counts, misaligned pointers, bad BVH links and cycles,
//! material indices out of range, unknown enum values, NaN parameters, `max_depth` over
//! `WT_MAX_DEPTH`, scenes not prepared or changed since, buffers too small; each gives its
//! status, and failing calls leave their outputs untouched.
use whitted::capi::*;
use whitted::trace::{trace, Background, Scene, TraceOptions, TraceStats};
use whitted::{Ray, Vec3};
// The C objects are bundled in this package's library: name it so that it is linked.
use whitted_ffi_tests as _;

extern "C" {
    fn c_trace_statuses(out: *mut u32, cap: usize) -> usize;
    fn c_environment_trace(dir: *const f32, scale: f32, out: *mut f32) -> u32;
    fn c_trace_layout(out: *mut usize);
}

#[test]
fn every_failure_has_its_status() {
    const OK: u32 = WT_STATUS_OK;
    let expected: &[(&str, u32)] = &[
        ("prepare: NULL scene", WT_STATUS_NULL_POINTER),
        ("prepare: NULL out", WT_STATUS_NULL_POINTER),
        ("prepare: valid scene", OK),
        ("prepare: spheres NULL, count 1", WT_STATUS_NULL_POINTER),
        (
            "prepare: sphere materials NULL, count 1",
            WT_STATUS_NULL_POINTER,
        ),
        ("prepare: sphere count SIZE_MAX/8", WT_STATUS_BAD_COUNTS),
        ("prepare: spheres misaligned", WT_STATUS_MISALIGNED),
        (
            "prepare: BVH nodes not 16-byte aligned",
            WT_STATUS_MISALIGNED,
        ),
        (
            "prepare: BVH child link past the nodes",
            WT_STATUS_BVH_CHILD_OUT_OF_RANGE,
        ),
        (
            "wt_bvh_validate: same link",
            WT_STATUS_BVH_CHILD_OUT_OF_RANGE,
        ),
        (
            "prepare: BVH primitive id 5 of 1",
            WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE,
        ),
        ("wt_bvh_validate: cycle", WT_STATUS_BVH_CYCLE),
        (
            "prepare: sphere material 7 of 2",
            WT_STATUS_MATERIAL_OUT_OF_RANGE,
        ),
        (
            "prepare: camera_medium 9 of 2",
            WT_STATUS_MATERIAL_OUT_OF_RANGE,
        ),
        ("prepare: material fresnel 99", WT_STATUS_INVALID_PARAMETER),
        ("prepare: background kind 3", WT_STATUS_INVALID_PARAMETER),
        ("prepare: NaN light intensity", WT_STATUS_INVALID_PARAMETER),
        ("prepare: ior -1", WT_STATUS_INVALID_PARAMETER),
        ("prepare: valid scene again", OK),
        (
            "trace: max_depth WT_MAX_DEPTH + 1",
            WT_STATUS_DEPTH_OVER_MAXIMUM,
        ),
        ("trace: max_depth WT_MAX_DEPTH", OK),
        ("trace: termination 7", WT_STATUS_INVALID_PARAMETER),
        (
            "trace: self_occlusion 0xFFFFFFFF",
            WT_STATUS_INVALID_PARAMETER,
        ),
        ("trace: min_weight NaN", WT_STATUS_INVALID_PARAMETER),
        ("trace: NULL ray", WT_STATUS_NULL_POINTER),
        ("trace: NULL options", WT_STATUS_NULL_POINTER),
        ("trace: NULL scene", WT_STATUS_NULL_POINTER),
        ("trace: NULL color", WT_STATUS_NULL_POINTER),
        ("trace: zero direction", WT_STATUS_INVALID_PARAMETER),
        ("trace: zeroed WtPreparedScene", WT_STATUS_NOT_PREPARED),
        (
            "trace: sphere_count changed after preparing",
            WT_STATUS_NOT_PREPARED,
        ),
        (
            "trace: features changed after preparing",
            WT_STATUS_NOT_PREPARED,
        ),
        (
            "trace: material fresnel 42 written after preparing",
            WT_STATUS_INVALID_PARAMETER,
        ),
        ("trace: material restored", OK),
        ("render_rows: buffer one float short", WT_STATUS_BAD_BUFFER),
        ("render_rows: y0 > y1", WT_STATUS_BAD_BUFFER),
        ("render_rows: y1 > height", WT_STATUS_BAD_BUFFER),
        ("render_rows: width 0", WT_STATUS_BAD_BUFFER),
        ("render_rows: NULL rgb, len 48", WT_STATUS_NULL_POINTER),
        ("render_rows: NULL camera", WT_STATUS_NULL_POINTER),
        ("render_rows: ambient mode 2", WT_STATUS_INVALID_PARAMETER),
        ("render_rows: valid", OK),
        ("bvh_build: NULL out", WT_STATUS_NULL_POINTER),
        (
            "bvh_build: quality 6 (unknown)",
            WT_STATUS_INVALID_PARAMETER,
        ),
        ("bvh_build: spheres NULL, count 1", WT_STATUS_NULL_POINTER),
        ("bvh_build: *out untouched by the failures", OK),
        ("bvh_view: NULL handle", WT_STATUS_NULL_POINTER),
        ("bvh_build: valid (WT_BUILD_QUALITY_VERY_SLOW)", OK),
        ("bvh_view: NULL output", WT_STATUS_NULL_POINTER),
        ("bvh_view: valid", OK),
        ("bvh_validate: the built BVH", OK),
        ("encode_srgb8: NULL input, n 3 (bytes written)", 0),
        ("encode_srgb8: out_len 2 (bytes written)", 2),
        ("encode_srgb8: n 0, NULL out (bytes written)", 0),
        ("failing wt_trace calls left color and stats untouched", OK),
    ];
    let mut got = [u32::MAX; 64];
    // SAFETY: `got` holds 64 entries, the C side writes at most `cap`.
    let n = unsafe { c_trace_statuses(got.as_mut_ptr(), got.len()) };
    assert_eq!(
        n,
        expected.len(),
        "the C cases and this list are out of step"
    );
    let mut wrong = Vec::new();
    for (i, (&(name, want), &have)) in expected.iter().zip(&got).enumerate() {
        if want != have {
            // SAFETY: wt_status_str returns a static C string.
            let s = unsafe { std::ffi::CStr::from_ptr(wt_status_str(have)) };
            wrong.push(format!("case {i} {name}: want {want}, got {have} ({s:?})"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_host_environment_callback_is_seen_along_the_unit_direction() {
    let dir = [0.0f32, 3.0, 4.0];
    let mut c = [0.0f32; 3];
    // SAFETY: 3 floats in, 3 floats out.
    let status = unsafe { c_environment_trace(dir.as_ptr(), 0.5, c.as_mut_ptr()) };
    assert_eq!(status, WT_STATUS_OK);
    // 0.5 · (0, 0.6, 0.8), computed as the kernel does: the direction divided by its length.
    let d = Vec3::from(dir) / Vec3::from(dir).length();
    assert_eq!(c, (d * 0.5).to_array());
    assert!((c[1] - 0.3).abs() < 1e-7 && (c[2] - 0.4).abs() < 1e-7);
    // The Rust trace with the same environment as a closure gives the same bits.
    let env = |d: Vec3| d * 0.5;
    let scene = Scene {
        environment: Some(&env),
        background: Background::constant(Vec3::ONE),
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    let rust = trace(
        &ps,
        &Ray::new(Vec3::ZERO, Vec3::from(dir)),
        &TraceOptions::default(),
        &mut TraceStats::default(),
    )
    .unwrap();
    assert_eq!(c, rust.to_array());
}

#[test]
fn c_sees_the_rust_layouts() {
    use core::mem::{align_of, size_of};
    let mut l = [0usize; 10];
    // SAFETY: the C side writes exactly 10 size_t.
    unsafe { c_trace_layout(l.as_mut_ptr()) };
    assert_eq!(
        l,
        [
            size_of::<WtBvhNode>(),
            align_of::<WtBvhNode>(),
            size_of::<WtMaterial>(),
            size_of::<WtTraceOptions>(),
            size_of::<WtTraceStats>(),
            size_of::<WtScene>(),
            size_of::<WtPreparedScene>(),
            size_of::<WtFeatures>(),
            size_of::<WtBackground>(),
            size_of::<WtCamera>(),
        ]
    );
    assert_eq!((l[0], l[1]), (48, 16));
}
