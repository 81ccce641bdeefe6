//! The 8-wide BVH from C (`c/wt_wide_calls.c`): a triangle scene (an icosphere, a tessellated
//! floor and a sphere primitive, so blocks mix triangles and spheres) rendered through
//! `wt_bvh_build`, `wt_scene_prepare` and `wt_render_rows` with `WtScene::wide_bvh` is the
//! Rust render with `Scene::bvh8` bit for bit, ray count for ray count; without it, the Rust
//! render through the binary BVH. The opaque scene gives the same image both ways (and so
//! does the glass one here, though only the opaque one is guaranteed to), so the images alone
//! cannot show the handle is used: the statuses of a NULL, misaligned or mismatched handle,
//! and of a prepared scene whose handle changed, do.
use whitted::capi::*;
use whitted::trace::{
    render_rows, Background, Camera, Light, Material, OwnedScene, Sphere, TraceOptions, TraceStats,
    Triangle,
};
use whitted::{bvh::BuildQuality, Vec3};
// The C objects are bundled in this package's library: name it so that it is linked.
use whitted_ffi_tests as _;

// `WtScene::wide_bvh` points to the opaque `WtBvh` (not `repr(C)`: C only holds pointers to it).
#[allow(improper_ctypes)]
extern "C" {
    fn c_mesh_render(
        base: *const WtScene,
        camera: *const WtCamera,
        max_depth: u32,
        quality: WtBuildQuality,
        wide: i32,
        width: u32,
        height: u32,
        rgb: *mut f32,
        rgb_len: usize,
        stats: *mut WtTraceStats,
    ) -> WtStatus;
    fn c_wide_bvh_statuses(tris: *const WtTriangle, n: usize, out: *mut u32, cap: usize) -> usize;
}

const W: u32 = 96;
const H: u32 = 72;
const MAX_DEPTH: u32 = 6;

fn v(x: f32, y: f32, z: f32) -> WtVec3 {
    WtVec3 { x, y, z }
}

/// An octahedron subdivided twice (128 triangles) projected onto the sphere `(c, r)`.
fn icosphere(c: Vec3, r: f32) -> Vec<WtTriangle> {
    let mut faces: Vec<[Vec3; 3]> = Vec::new();
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for sx in [1.0f32, -1.0] {
        for sy in [1.0f32, -1.0] {
            for sz in [1.0f32, -1.0] {
                let [a, b, c] = [axes[0] * sx, axes[1] * sy, axes[2] * sz];
                // Counter-clockwise seen from outside.
                faces.push(if sx * sy * sz > 0.0 {
                    [a, b, c]
                } else {
                    [a, c, b]
                });
            }
        }
    }
    for _ in 0..2 {
        faces = faces
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (
                    ((a + b) * 0.5).normalize(),
                    ((b + c) * 0.5).normalize(),
                    ((c + a) * 0.5).normalize(),
                );
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|p| (c + p * r).into());
            WtTriangle { a, b, c }
        })
        .collect()
}

/// An `n × n` grid of quads (two triangles each) on `y = 0` over `[-4, 4] × [-7, 1]`.
fn floor(n: u32) -> Vec<WtTriangle> {
    let at = |i: u32, j: u32| {
        v(
            -4.0 + 8.0 * i as f32 / n as f32,
            0.0,
            1.0 - 8.0 * j as f32 / n as f32,
        )
    };
    (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .flat_map(|(i, j)| {
            let (p, q, r, s) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            [
                WtTriangle { a: p, b: q, c: r },
                WtTriangle { a: p, b: r, c: s },
            ]
        })
        .collect()
}

/// The test scene's arrays in their C form.
struct Arrays {
    triangles: Vec<WtTriangle>,
    triangle_materials: Vec<u32>,
    spheres: Vec<WtSphere>,
    sphere_materials: Vec<u32>,
    materials: Vec<WtMaterial>,
    lights: Vec<WtLight>,
    background: WtBackground,
    ambient: WtVec3,
}

/// Floor (checkered), icosphere (diffuse with a highlight, or glass), a mirror sphere
/// primitive; two lights.
fn arrays(glass: bool) -> Arrays {
    let mut floor_m = wt_material_diffuse(v(0.9, 0.85, 0.4));
    floor_m.k_a = 0.3;
    floor_m.checker.color = v(0.8, 0.1, 0.1);
    floor_m.checker.scale = 1.0;
    floor_m.checker.u = v(1.0, 0.0, 0.0);
    floor_m.checker.v = v(0.0, 0.0, 1.0);
    let ball = if glass {
        let mut g = wt_material_glass(1.5);
        g.absorption = v(0.05, 0.02, 0.01);
        g
    } else {
        let mut d = wt_material_diffuse(v(0.2, 0.4, 0.85));
        d.k_s = 0.6;
        d.shininess = 40.0;
        d
    };
    let mut mirror = wt_material_mirror(0.8);
    mirror.k_d = 0.1;
    let ico = icosphere(Vec3::new(-0.4, 1.0, -3.0), 1.0);
    let ground = floor(8);
    let (n_ico, n_floor) = (ico.len(), ground.len());
    Arrays {
        triangles: ico.into_iter().chain(ground).collect(),
        triangle_materials: std::iter::repeat_n(1, n_ico)
            .chain(std::iter::repeat_n(0, n_floor))
            .collect(),
        spheres: vec![WtSphere {
            center: v(1.3, 0.7, -2.0),
            radius: 0.7,
        }],
        sphere_materials: vec![2],
        materials: vec![floor_m, ball, mirror],
        lights: vec![
            WtLight {
                position: v(-4.0, 6.0, 2.0),
                intensity: v(0.6, 0.6, 0.6),
            },
            WtLight {
                position: v(5.0, 7.0, -1.0),
                intensity: v(0.5, 0.5, 0.5),
            },
        ],
        background: wt_background_gradient(
            v(0.8, 0.85, 1.0),
            v(0.2, 0.4, 0.9),
            v(0.0, 1.0, 0.0),
            0.8,
        ),
        ambient: v(0.1, 0.1, 0.1),
    }
}

fn camera() -> WtCamera {
    wt_camera_look_at(
        v(0.3, 1.6, 3.0),
        v(0.0, 0.8, -2.5),
        v(0.0, 1.0, 0.0),
        45.0,
        W as f32 / H as f32,
    )
}

/// The C and Rust names of the build qualities the renders compare: obvhs's PLOC preset and
/// whitted's spatial splits.
const QUALITIES: [(WtBuildQuality, BuildQuality); 2] = [
    (WT_BUILD_QUALITY_MEDIUM, BuildQuality::Medium),
    (WT_BUILD_QUALITY_SPATIAL, BuildQuality::Spatial),
];

/// The C render: the arrays as a `WtScene` (no BVH), handed to `c_mesh_render` with the
/// BVH built at `quality`.
fn c_render(a: &Arrays, quality: WtBuildQuality, wide: bool) -> (Vec<f32>, TraceStats) {
    let mut base = wt_scene_empty();
    (base.triangles, base.triangle_materials, base.triangle_count) = (
        a.triangles.as_ptr(),
        a.triangle_materials.as_ptr(),
        a.triangles.len(),
    );
    (base.spheres, base.sphere_materials, base.sphere_count) = (
        a.spheres.as_ptr(),
        a.sphere_materials.as_ptr(),
        a.spheres.len(),
    );
    (base.materials, base.material_count) = (a.materials.as_ptr(), a.materials.len());
    (base.lights, base.light_count) = (a.lights.as_ptr(), a.lights.len());
    (base.background, base.ambient) = (a.background, a.ambient);
    let mut rgb = vec![f32::NAN; (3 * W * H) as usize];
    let mut stats = WtTraceStats::default();
    // SAFETY: every pointer is to a live array of its count or a live local.
    let s = unsafe {
        c_mesh_render(
            &base,
            &camera(),
            MAX_DEPTH,
            quality,
            i32::from(wide),
            W,
            H,
            rgb.as_mut_ptr(),
            rgb.len(),
            &mut stats,
        )
    };
    assert_eq!(s, WT_STATUS_OK, "C render (wide: {wide})");
    (rgb, stats.into())
}

/// The Rust render of the same scene through `OwnedScene` built at `quality` (`wide_bvh`:
/// `Scene::bvh8`).
fn rust_render(a: &Arrays, quality: BuildQuality, wide: bool) -> (Vec<f32>, TraceStats) {
    let mut s = OwnedScene::default();
    s.triangles = a.triangles.iter().map(|&t| Triangle::from(t)).collect();
    s.triangle_materials = a.triangle_materials.clone();
    s.spheres = a.spheres.iter().map(|&s| Sphere::from(s)).collect();
    s.sphere_materials = a.sphere_materials.clone();
    s.materials = a
        .materials
        .iter()
        .map(|&m| Material::try_from(m).unwrap())
        .collect();
    s.lights = a.lights.iter().map(|&l| Light::from(l)).collect();
    s.ambient = a.ambient.into();
    s.background = Background::try_from(a.background).unwrap();
    s.quality = quality;
    s.wide_bvh = wide;
    s.build();
    assert_eq!(s.scene().bvh8.is_some(), wide);
    let ps = s.scene().prepare().expect("valid scene");
    let opts = TraceOptions {
        max_depth: MAX_DEPTH,
        ..TraceOptions::default()
    };
    let mut rgb = vec![0.0f32; (3 * W * H) as usize];
    let mut stats = TraceStats::default();
    render_rows(
        &ps,
        &Camera::from(camera()),
        &opts,
        W,
        H,
        0,
        H,
        &mut rgb,
        &mut stats,
    )
    .expect("render");
    (rgb, stats)
}

fn bits(rgb: &[f32]) -> Vec<u32> {
    rgb.iter().map(|c| c.to_bits()).collect()
}

#[test]
fn c_render_through_the_wide_bvh_is_the_rust_render_bit_for_bit() {
    for ((c_quality, quality), glass) in QUALITIES.into_iter().flat_map(|q| [(q, false), (q, true)])
    {
        let a = arrays(glass);
        let (c_wide, c_wide_stats) = c_render(&a, c_quality, true);
        let (rust_wide, rust_wide_stats) = rust_render(&a, quality, true);
        assert!(
            bits(&c_wide) == bits(&rust_wide),
            "{quality:?}, glass {glass}: C and Rust 8-wide renders differ"
        );
        assert_eq!(c_wide_stats, rust_wide_stats, "{quality:?}, glass {glass}");
        let (c_binary, c_binary_stats) = c_render(&a, c_quality, false);
        let (rust_binary, rust_binary_stats) = rust_render(&a, quality, false);
        assert!(
            bits(&c_binary) == bits(&rust_binary),
            "{quality:?}, glass {glass}: C and Rust binary renders differ"
        );
        assert_eq!(
            c_binary_stats, rust_binary_stats,
            "{quality:?}, glass {glass}"
        );
        // The scene exercised the trace: every kind of ray, in numbers.
        let s = c_wide_stats;
        assert_eq!(s.camera_rays, u64::from(W * H));
        assert!(s.shadow_rays > 5000 && s.reflection_rays > 300, "{s:?}");
        assert_eq!(s.transmission_rays > 500, glass, "{s:?}");
        if !glass {
            // Opaque: the 8-wide BVH finds the same nearest hits, so the same image.
            assert!(
                bits(&c_wide) == bits(&c_binary),
                "opaque scene: 8-wide and binary differ"
            );
            assert_eq!(c_wide_stats, c_binary_stats);
        }
    }
}

#[test]
fn the_render_shows_the_mesh() {
    let a = arrays(false);
    let (rgb, _) = c_render(&a, WT_BUILD_QUALITY_MEDIUM, true);
    let px = |x: u32, y: u32| {
        let i = 3 * (y * W + x) as usize;
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    // Top-left corner: the sky gradient (blue the largest channel, no surface).
    let sky = px(0, 0);
    assert!(sky[2] > sky[0] && sky[2] > 0.8, "{sky:?}");
    // The icosphere fills the image a little left of the centre: its blue albedo dominates.
    let ball = px(W / 2 - 10, H / 2);
    assert!(ball[2] > 1.5 * ball[0], "{ball:?}");
    // The bottom row is the floor: yellow (red and green above blue) or red squares.
    let ground = px(W / 2, H - 1);
    assert!(ground[0] > ground[2], "{ground:?}");
}

#[test]
fn wide_bvh_handles_give_their_statuses() {
    let tris = icosphere(Vec3::new(0.0, 0.0, 0.0), 1.0);
    let mut out = [u32::MAX; 16];
    // SAFETY: live arrays of their counts.
    let n = unsafe { c_wide_bvh_statuses(tris.as_ptr(), tris.len(), out.as_mut_ptr(), out.len()) };
    assert_eq!(n, 10);
    let [null, own, other, misaligned, trace, unset, swapped, rows, no_prepared, no_out] =
        <[u32; 10]>::try_from(&out[..10]).unwrap();
    assert_eq!((null, own), (WT_STATUS_OK, WT_STATUS_OK));
    // Built over the same triangles in another order: the blocks' lanes are not the scene's
    // triangles (or, if the tree came out otherwise, its leaves are not whole blocks).
    assert!(
        [
            WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE,
            WT_STATUS_BVH_LEAF_OUT_OF_RANGE
        ]
        .contains(&other),
        "{other}"
    );
    assert_eq!(misaligned, WT_STATUS_MISALIGNED);
    assert_eq!(trace, WT_STATUS_OK);
    // The handle is part of the prepared scene's checksum.
    assert_eq!(
        (unset, swapped),
        (WT_STATUS_NOT_PREPARED, WT_STATUS_NOT_PREPARED)
    );
    assert_eq!(rows, WT_STATUS_OK);
    assert_eq!(
        (no_prepared, no_out),
        (WT_STATUS_NULL_POINTER, WT_STATUS_NULL_POINTER)
    );
}
