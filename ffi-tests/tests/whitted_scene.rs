//! Whitted's 1980 scene rendered twice: by `examples/c/whitted_scene.c` through the C ABI
//! (`wt_bvh_build`, `wt_scene_prepare`, `wt_render_rows` in bands of 16 rows,
//! `wt_encode_srgb8`) and by the Rust API (`scenes::whitted_1980`, `render_rows` in one call,
//! `encode_srgb8`). The two must be identical bytes, and count identical rays.
use whitted::capi::{
    WtStatus, WtTraceStats, WT_STATUS_BAD_BUFFER, WT_STATUS_NULL_POINTER, WT_STATUS_OK,
};
use whitted::trace::{encode_srgb8, render_rows, TraceStats};
// The C objects are bundled in this package's library: name it so that it is linked.
use whitted_ffi_tests as _;

extern "C" {
    fn whitted_1980_render(width: u32, height: u32, rgb8_out: *mut u8) -> WtStatus;
    fn whitted_1980_render_stats(
        width: u32,
        height: u32,
        rgb8_out: *mut u8,
        stats: *mut WtTraceStats,
    ) -> WtStatus;
}

/// The C render: bytes and ray counts.
fn c_render(width: u32, height: u32) -> (Vec<u8>, TraceStats) {
    let mut rgb = vec![0u8; 3 * width as usize * height as usize];
    let mut stats = WtTraceStats::default();
    // SAFETY: `rgb` holds 3·width·height bytes, `stats` is a valid WtTraceStats.
    let status = unsafe { whitted_1980_render_stats(width, height, rgb.as_mut_ptr(), &mut stats) };
    assert_eq!(status, WT_STATUS_OK, "C render of {width}x{height} failed");
    (rgb, stats.into())
}

/// The Rust render of the same scene: bytes and ray counts.
fn rust_render(width: u32, height: u32) -> (Vec<u8>, TraceStats) {
    let demo = whitted::scenes::whitted_1980(width, height);
    let prepared = demo
        .scene
        .scene()
        .prepare()
        .expect("Whitted's scene is valid");
    let n = 3 * width as usize * height as usize;
    let mut linear = vec![0.0f32; n];
    let mut stats = TraceStats::default();
    render_rows(
        &prepared,
        &demo.camera,
        &demo.options,
        width,
        height,
        0,
        height,
        &mut linear,
        &mut stats,
    )
    .expect("render");
    let mut rgb = vec![0u8; n];
    assert_eq!(encode_srgb8(&linear, &mut rgb), n);
    (rgb, stats)
}

/// The pixel at `(x, y)` of a `width`-wide RGB8 image.
fn pixel(rgb: &[u8], width: u32, x: u32, y: u32) -> [u8; 3] {
    let i = 3 * (y as usize * width as usize + x as usize);
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

#[test]
fn c_render_is_the_rust_render_byte_for_byte() {
    // 160x120 as the issue asks; 37x23 leaves a partial band of 7 rows and an odd aspect.
    for (w, h) in [(160u32, 120u32), (37, 23)] {
        let (c, c_stats) = c_render(w, h);
        let (rust, rust_stats) = rust_render(w, h);
        assert_eq!(c.len(), rust.len());
        let differing = c.iter().zip(&rust).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing,
            0,
            "{w}x{h}: {differing} of {} bytes differ",
            c.len()
        );
        assert_eq!(c_stats, rust_stats, "{w}x{h}: ray counts differ");
        assert_eq!(c_stats.camera_rays, u64::from(w * h));
        assert!(c_stats.transmission_rays > 0 && c_stats.reflection_rays > 0);
    }
}

#[test]
fn the_render_shows_the_scene() {
    // Guards against two identical but empty pictures: sky at the top, floor at the bottom.
    let (w, h) = (160, 120);
    let (rgb, _) = c_render(w, h);
    let [r, _, b] = pixel(&rgb, w, w / 2, 0);
    assert!(b > r, "top centre should be blue sky, got r {r} b {b}");
    let [r, g, b] = pixel(&rgb, w, 2, h - 1);
    assert!(
        r > b && (g > b || r > 2 * b),
        "bottom left should be the red/yellow floor, got {r} {g} {b}"
    );
    let distinct: std::collections::HashSet<[u8; 3]> =
        (0..w * h).map(|i| pixel(&rgb, w, i % w, i / w)).collect();
    assert!(
        distinct.len() > 1000,
        "only {} distinct colours",
        distinct.len()
    );
}

#[test]
fn the_c_scene_function_checks_its_arguments() {
    let mut px = [0u8; 3];
    // SAFETY: NULL is what is tested; `px` holds one pixel.
    unsafe {
        assert_eq!(
            whitted_1980_render(1, 1, std::ptr::null_mut()),
            WT_STATUS_NULL_POINTER
        );
        assert_eq!(
            whitted_1980_render(0, 1, px.as_mut_ptr()),
            WT_STATUS_BAD_BUFFER
        );
        assert_eq!(whitted_1980_render(1, 1, px.as_mut_ptr()), WT_STATUS_OK);
    }
    assert_eq!(px.to_vec(), rust_render(1, 1).0);
}

/// A prepared scene shared by the render threads (the C ABI's structs hold raw pointers).
struct Shared(whitted::capi::WtPreparedScene);
// SAFETY: the arrays it points to are only read, and outlive the threads.
unsafe impl Sync for Shared {}

#[test]
fn rows_rendered_on_threads_through_the_c_abi_are_the_rust_render() {
    use whitted::capi::*;
    let (w, h) = (96u32, 64u32);
    let demo = whitted::scenes::whitted_1980(w, h);
    let s = &demo.scene;
    let bvh = s.bvh().expect("built").as_bvh();
    let mut scene = wt_scene_empty();
    scene.bvh_nodes = bvh.nodes.as_ptr().cast::<WtBvhNode>();
    scene.bvh_node_count = bvh.nodes.len();
    scene.bvh_primitive_indices = bvh.primitive_indices.as_ptr();
    scene.bvh_primitive_index_count = bvh.primitive_indices.len();
    scene.spheres = s.spheres.as_ptr().cast::<WtSphere>();
    scene.sphere_materials = s.sphere_materials.as_ptr();
    scene.sphere_count = s.spheres.len();
    scene.planes = s.planes.as_ptr().cast::<WtPlane>();
    scene.plane_materials = s.plane_materials.as_ptr();
    scene.plane_count = s.planes.len();
    let materials: Vec<WtMaterial> = s.materials.iter().map(|&m| m.into()).collect();
    scene.materials = materials.as_ptr();
    scene.material_count = materials.len();
    let lights: Vec<WtLight> = s
        .lights
        .iter()
        .map(|l| WtLight {
            position: l.position.into(),
            intensity: l.intensity.into(),
        })
        .collect();
    scene.lights = lights.as_ptr();
    scene.light_count = lights.len();
    scene.ambient = s.ambient.into();
    scene.background = s.background.into();
    let mut prepared = WtPreparedScene::default();
    // SAFETY: every array lives until the end of this test and is not written.
    assert_eq!(
        unsafe { wt_scene_prepare(&scene, &mut prepared) },
        WT_STATUS_OK
    );
    let shared = Shared(prepared);
    let camera = WtCamera::from(demo.camera);
    let options = WtTraceOptions::from(demo.options);
    let row = 3 * w as usize;
    let mut linear = vec![0.0f32; row * h as usize];
    let bands = 4usize;
    let rows_per_band = (h as usize).div_ceil(bands);
    let shared = &shared;
    let stats: Vec<WtTraceStats> = std::thread::scope(|t| {
        let handles: Vec<_> = linear
            .chunks_mut(row * rows_per_band)
            .enumerate()
            .map(|(i, band)| {
                t.spawn(move || {
                    let y0 = (i * rows_per_band) as u32;
                    let y1 = y0 + (band.len() / row) as u32;
                    let mut st = WtTraceStats::default();
                    // SAFETY: `band` holds exactly the rows y0..y1; the rest is read-only.
                    let s = unsafe {
                        wt_render_rows(
                            &shared.0,
                            &camera,
                            &options,
                            w,
                            h,
                            y0,
                            y1,
                            band.as_mut_ptr(),
                            band.len(),
                            &mut st,
                        )
                    };
                    assert_eq!(s, WT_STATUS_OK);
                    st
                })
            })
            .collect();
        handles.into_iter().map(|j| j.join().unwrap()).collect()
    });
    let mut rgb = vec![0u8; linear.len()];
    // SAFETY: both buffers hold linear.len() elements.
    let n = unsafe { wt_encode_srgb8(linear.as_ptr(), linear.len(), rgb.as_mut_ptr(), rgb.len()) };
    assert_eq!(n, rgb.len());
    let (rust, rust_stats) = rust_render(w, h);
    assert!(
        rgb == rust,
        "threaded C-ABI render differs from the Rust render"
    );
    let camera_rays: u64 = stats.iter().map(|s| s.camera_rays).sum();
    let shadow_rays: u64 = stats.iter().map(|s| s.shadow_rays).sum();
    assert_eq!(
        (camera_rays, shadow_rays),
        (rust_stats.camera_rays, rust_stats.shadow_rays)
    );
    assert_eq!(stats.len(), bands);
}
