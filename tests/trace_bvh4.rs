//! The trace through the wide BVHs (`Scene::bvh8` and `Scene::bvh4`: `Bvh8` / `Bvh4` +
//! `Triangle4` blocks) against the trace through the binary BVH: the same scenes rendered the
//! three ways, compared bit for bit per pixel and ray count by ray count; and malformed
//! 4-wide BVHs rejected by `prepare`.

mod common;

use common::cases::{icosphere, rng, tessellated_cube, Mesh};
use whitted::bvh::{BuildQuality, Bvh4, Bvh4Node, BvhError, EMPTY_SLOT};
use whitted::trace::{
    build_scene_bvh, build_scene_bvh4, render_rows, render_rows_sampled, AreaLight, Background,
    Camera, Checker, Light, Material, OwnedScene, Sampling, Scene, SceneBvh4, SelfOcclusion,
    Sphere, ThinLens, TraceError, TraceOptions, TraceStats, Triangle,
};
use whitted::{Triangle4, TriangleTest, Vec3};

const W: u32 = 96;
const H: u32 = 72;

/// Two renders of one scene compared.
struct Comparison {
    /// Pixels compared.
    pixels: usize,
    /// Pixels whose bits differ.
    differing: usize,
    /// The largest relative difference of a colour component.
    max_rel: f32,
    binary: TraceStats,
    wide: TraceStats,
}

/// Renders `scene` with the binary BVH only, with the 8-wide one (`OwnedScene::build` with
/// `wide_bvh`) and with the 4-wide one (`Scene::bvh4`), all converted from the same binary
/// tree, and compares both wide images with the binary one: the larger difference of the two.
fn compare(mut scene: OwnedScene, camera: &Camera, opts: &TraceOptions) -> Comparison {
    let render = |s: Scene<'_>| {
        let ps = s.prepare().expect("valid scene");
        let mut rgb = vec![0.0f32; (3 * W * H) as usize];
        let mut stats = TraceStats::default();
        render_rows(&ps, camera, opts, W, H, 0, H, &mut rgb, &mut stats).expect("render");
        (rgb, stats)
    };
    scene.wide_bvh = false;
    scene.build();
    assert!(scene.scene().bvh8.is_none() && scene.scene().bvh4.is_none());
    let (binary, binary_stats) = render(scene.scene());
    let owned4 = whitted::bvh::OwnedBvh4::from_bvh(&scene.bvh().unwrap().as_bvh()).unwrap();
    let corners: Vec<[Vec3; 3]> = scene.triangles.iter().map(|t| [t.a, t.b, t.c]).collect();
    let blocks4 = owned4.triangle_blocks(&corners);
    let (wide4, wide4_stats) = render(Scene {
        bvh4: Some(SceneBvh4 {
            bvh: owned4.as_bvh4(),
            triangle_blocks: &blocks4,
        }),
        ..scene.scene()
    });
    scene.wide_bvh = true;
    scene.build();
    assert!(scene.scene().bvh8.is_some());
    let (wide, wide_stats) = render(scene.scene());
    let c8 = images(&binary, &wide, binary_stats, wide_stats);
    let c4 = images(&binary, &wide4, binary_stats, wide4_stats);
    assert_eq!(c4.wide, c4.binary, "4-wide ray counts");
    println!(
        "  4-wide: {} of {} pixels differ, max relative difference {:e}",
        c4.differing, c4.pixels, c4.max_rel
    );
    Comparison {
        differing: c8.differing.max(c4.differing),
        max_rel: c8.max_rel.max(c4.max_rel),
        ..c8
    }
}

/// Compares two linear RGB images.
fn images(
    binary: &[f32],
    wide: &[f32],
    binary_stats: TraceStats,
    wide_stats: TraceStats,
) -> Comparison {
    let differing = binary
        .chunks_exact(3)
        .zip(wide.chunks_exact(3))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.to_bits() != y.to_bits()))
        .count();
    let max_rel = binary
        .iter()
        .zip(wide)
        .map(|(a, b)| (a - b).abs() / a.abs().max(f32::MIN_POSITIVE))
        .fold(0.0, f32::max);
    Comparison {
        pixels: binary.len() / 3,
        differing,
        max_rel,
        binary: binary_stats,
        wide: wide_stats,
    }
}

/// Asserts the two renders agree and that the scene really spawned the rays of `kinds`
/// (camera, shadow, reflection, transmission: more than 100 each), so the comparison covered
/// those queries.
///
/// The nearest hits and the opaque shadow answers are the same bits through both BVHs, so
/// without transmissive surfaces the images are identical. An attenuated shadow multiplies
/// the transmittances and sums the optical depths of its crossings in the order the tree
/// visits the blockers, and the wide trees visit them in other orders: where a shadow ray
/// crosses two or more glass surfaces, the products may round differently in the last bit
/// (measured: 0 to 4 of 6912 pixels in the glass scenes, at most 2.9e-7 relative; the count
/// moves with the traversal's visiting order). Such pixels must stay within 4 ulp of relative
/// difference and below 0.2% of the image (at least 4 allowed); ray counts are exact.
fn assert_same(name: &str, c: Comparison, kinds: [bool; 4]) {
    println!(
        "{name}: {} of {} pixels differ, max relative difference {:e}",
        c.differing, c.pixels, c.max_rel
    );
    if !kinds[3] {
        assert_eq!(c.differing, 0, "{name}: an opaque scene's pixels differ");
    }
    assert!(
        c.max_rel <= 4.0 * f32::EPSILON && c.differing <= (c.pixels / 500).max(4),
        "{name}: {} pixels differ, up to {:e}",
        c.differing,
        c.max_rel
    );
    assert_eq!(c.binary, c.wide, "{name}");
    let counts = [
        c.binary.camera_rays,
        c.binary.shadow_rays,
        c.binary.reflection_rays,
        c.binary.transmission_rays,
    ];
    for (n, want) in counts.iter().zip(kinds) {
        assert_eq!(*n > 100, want, "{name}: ray counts {counts:?}");
    }
}

/// The triangles of `mesh` scaled to radius `radius` (its bounding ball) around `at`.
fn placed(mesh: &Mesh, at: Vec3, radius: f32) -> Vec<Triangle> {
    let p = |i: usize| at + (mesh.verts[i] - mesh.center) * (radius / mesh.outer);
    mesh.tris
        .iter()
        .map(|t| Triangle {
            a: p(t[0]),
            b: p(t[1]),
            c: p(t[2]),
        })
        .collect()
}

/// A room of jittered tessellated walls (seen from inside, checkered), with a glass
/// icosphere and a mirror cube of triangles in it, two lights and an area light; with
/// `spheres`, a glass and a mirror sphere too, inside the same leaves' boxes. `glass: false`
/// makes the icosphere diffuse (an opaque scene: the early-out shadow query).
fn room(glass: bool, spheres: bool) -> (OwnedScene, Camera) {
    let mut r = rng(0x5eed_00b4);
    let mut s = OwnedScene::default();
    s.quality = BuildQuality::Medium;
    let wall = s.add_material(Material {
        k_a: 0.4,
        checker: Checker {
            color: Vec3::new(0.2, 0.3, 0.7),
            scale: 2.0,
            u: Vec3::X,
            v: Vec3::Z,
        },
        ..Material::diffuse(Vec3::new(0.8, 0.78, 0.72))
    });
    let glass_m = s.add_material(Material {
        k_s: 0.6,
        shininess: 80.0,
        absorption: Vec3::new(0.3, 0.1, 0.05),
        ..Material::glass(1.5)
    });
    let mirror = s.add_material(Material {
        color: Vec3::splat(0.9),
        ..Material::mirror(0.85)
    });
    let matte = s.add_material(Material::diffuse(Vec3::new(0.3, 0.8, 0.3)));
    for t in placed(&tessellated_cube(12, &mut r), Vec3::ZERO, 8.0) {
        s.add_triangle(t, wall);
    }
    let ball = if glass { glass_m } else { matte };
    let ico = placed(&icosphere(3, &mut r), Vec3::new(-0.6, -0.4, -0.8), 0.9);
    for &t in &ico {
        s.add_triangle(t, ball);
    }
    for t in placed(&tessellated_cube(4, &mut r), Vec3::new(1.1, 0.1, -1.6), 0.8) {
        s.add_triangle(t, mirror);
    }
    if spheres {
        s.add_sphere(
            Sphere {
                center: Vec3::new(0.3, -0.9, -0.3),
                radius: 0.45,
            },
            if glass { glass_m } else { matte },
        );
        s.add_sphere(
            Sphere {
                center: Vec3::new(-1.4, 0.6, -1.9),
                radius: 0.5,
            },
            mirror,
        );
        // Small beads on the ball's faces: spheres in the same leaves as its triangles.
        for t in ico.iter().step_by(37) {
            s.add_sphere(
                Sphere {
                    center: (t.a + t.b + t.c) / 3.0,
                    radius: 0.04,
                },
                mirror,
            );
        }
    }
    s.lights.push(Light {
        position: Vec3::new(0.5, 2.2, 0.5),
        intensity: Vec3::splat(0.6),
    });
    s.lights.push(Light {
        position: Vec3::new(-1.5, 0.5, 2.0),
        intensity: Vec3::splat(0.3),
    });
    s.area_lights.push(AreaLight {
        corner: Vec3::new(-0.5, 2.4, -1.0),
        edge_u: Vec3::X,
        edge_v: Vec3::Z * 0.5,
        intensity: Vec3::splat(0.2),
    });
    s.ambient = Vec3::splat(0.15);
    s.background = Background::constant(Vec3::ONE);
    let camera = Camera::look_at(
        Vec3::new(0.6, 0.4, 2.6),
        Vec3::new(-0.2, -0.3, -1.0),
        Vec3::Y,
        65.0,
        W as f32 / H as f32,
    );
    (s, camera)
}

#[test]
fn whitted_1980_is_the_same_through_the_4_wide_bvh() {
    let demo = whitted::scenes::whitted_1980(W, H);
    let opts = demo.options;
    // Spheres only: every slot is tested on its own (no triangle blocks to test).
    assert_same(
        "whitted 1980",
        compare(demo.scene, &demo.camera, &opts),
        [true; 4],
    );
}

#[test]
fn triangle_room_with_glass_and_mirror_is_the_same() {
    let (s, camera) = room(true, false);
    let opts = TraceOptions {
        max_depth: 8,
        ..TraceOptions::default()
    };
    // Triangles only, watertight: the block queries (closest_triangle, and the block-skipping
    // walk of the attenuated shadows).
    assert_same("room", compare(s.clone(), &camera, &opts), [true; 4]);
    // Möller–Trumbore: its block queries (closest_triangle_fast_with), slot by slot in the
    // attenuated shadows.
    let mt = TraceOptions {
        triangle_test: TriangleTest::MollerTrumbore,
        ..opts
    };
    assert_same("room, MT", compare(s.clone(), &camera, &mt), [true; 4]);
    // Another self-occlusion strategy changes every secondary origin.
    let eps = TraceOptions {
        self_occlusion: SelfOcclusion::Epsilon,
        ..opts
    };
    assert_same("room, epsilon", compare(s, &camera, &eps), [true; 4]);
}

#[test]
fn spheres_mixed_into_triangle_leaves_are_the_same() {
    let (s, camera) = room(true, true);
    // The spheres share leaves with triangles (their boxes overlap the walls' and the cube's).
    let mut built = s.clone();
    built.wide_bvh = true;
    built.build();
    let slots = &built.bvh8().unwrap().primitive_indices;
    let tris = built.triangles.len() as u32;
    let mixed = slots.chunks(4).any(|b| {
        b.iter().any(|&id| id != EMPTY_SLOT && id >= tris)
            && b.iter().any(|&id| id != EMPTY_SLOT && id < tris)
    });
    assert!(mixed, "no block holds both a sphere and a triangle");
    let opts = TraceOptions {
        max_depth: 8,
        ..TraceOptions::default()
    };
    assert_same("mixed", compare(s.clone(), &camera, &opts), [true; 4]);
    let mt = TraceOptions {
        triangle_test: TriangleTest::MollerTrumbore,
        ..opts
    };
    assert_same("mixed, MT", compare(s, &camera, &mt), [true; 4]);
}

#[test]
fn opaque_scenes_are_the_same() {
    // No glass: shadow rays take the early-out occlusion query.
    let opts = TraceOptions::default();
    for spheres in [false, true] {
        let (s, camera) = room(false, spheres);
        let name = if spheres { "opaque mixed" } else { "opaque" };
        let c = compare(s.clone(), &camera, &opts);
        assert_same(name, c, [true, true, true, false]);
        let mt = TraceOptions {
            triangle_test: TriangleTest::MollerTrumbore,
            ..opts
        };
        let c = compare(s, &camera, &mt);
        assert_same(&format!("{name}, MT"), c, [true, true, true, false]);
    }
}

#[test]
fn sampled_render_through_a_lens_is_the_same() {
    let (mut s, camera) = room(true, true);
    let lens = ThinLens {
        camera,
        lens_radius: 0.05,
        focus_distance: 3.0,
        aperture: whitted::trace::Aperture::Disk,
    };
    let sampling = Sampling {
        samples_per_pixel: 3,
        seed: 11,
    };
    let opts = TraceOptions::default();
    let mut render = |wide: bool| {
        s.wide_bvh = wide;
        s.build();
        let ps = s.scene().prepare().unwrap();
        let (w, h) = (32, 24);
        let mut rgb = vec![0.0f32; 3 * w * h];
        let mut stats = TraceStats::default();
        render_rows_sampled(
            &ps, &lens, &opts, sampling, w as u32, h as u32, 0, h as u32, &mut rgb, &mut stats,
        )
        .unwrap();
        (rgb, stats)
    };
    let ((binary, bs), (wide, ws)) = (render(false), render(true));
    assert_same("mixed, lens", images(&binary, &wide, bs, ws), [true; 4]);
}

/// A scene over `tris` and `spheres` with the given 4-wide BVH and blocks.
fn prepare_with(
    tris: &[Triangle],
    spheres: &[Sphere],
    bvh: Bvh4<'_>,
    blocks: &[Triangle4],
) -> Result<(), TraceError> {
    let mats = [Material::diffuse(Vec3::ONE)];
    let tm = vec![0u32; tris.len()];
    let sm = vec![0u32; spheres.len()];
    let binary = build_scene_bvh(tris, spheres, BuildQuality::Medium);
    Scene {
        bvh: binary.as_bvh(),
        bvh4: Some(SceneBvh4 {
            bvh,
            triangle_blocks: blocks,
        }),
        triangles: tris,
        triangle_materials: &tm,
        spheres,
        sphere_materials: &sm,
        materials: &mats,
        ..Scene::default()
    }
    .prepare()
    .map(|_| ())
}

#[test]
fn malformed_4_wide_bvhs_are_trace_errors() {
    let (s, _) = room(true, true);
    let (tris, spheres) = (&s.triangles, &s.spheres);
    let (owned, blocks) = build_scene_bvh4(tris, spheres, BuildQuality::Medium);
    let good = owned.as_bvh4();
    assert_eq!(prepare_with(tris, spheres, good, &blocks), Ok(()));
    let bvh_err = |e| Err(TraceError::Bvh(e));

    // One block too few, or too many.
    let short = &blocks[..blocks.len() - 1];
    assert_eq!(
        prepare_with(tris, spheres, good, short),
        bvh_err(BvhError::LeafOutOfRange)
    );
    let mut long = blocks.clone();
    long.push(Triangle4::EMPTY);
    assert_eq!(
        prepare_with(tris, spheres, good, &long),
        bvh_err(BvhError::LeafOutOfRange)
    );

    // A lane whose vertex differs from the scene's triangle by one ulp.
    let lane = blocks.iter().position(|b| b.ids[0] != EMPTY_SLOT).unwrap();
    let mut moved = blocks.clone();
    moved[lane].a[0][0] = f32::from_bits(moved[lane].a[0][0].to_bits() + 1);
    assert_eq!(
        prepare_with(tris, spheres, good, &moved),
        bvh_err(BvhError::PrimitiveOutOfRange)
    );
    // A lane whose stored normal is off by one ulp (the vertices are right).
    let mut tilted = blocks.clone();
    tilted[lane].n[1][0] = f32::from_bits(tilted[lane].n[1][0].to_bits() + 1);
    assert_eq!(
        prepare_with(tris, spheres, good, &tilted),
        bvh_err(BvhError::PrimitiveOutOfRange)
    );
    // A lane naming another triangle than its slot.
    let mut renamed = blocks.clone();
    renamed[lane].ids[0] ^= 1;
    assert_eq!(
        prepare_with(tris, spheres, good, &renamed),
        bvh_err(BvhError::PrimitiveOutOfRange)
    );
    // A triangle lane in a sphere's slot.
    let tri_count = tris.len() as u32;
    let sphere_slot = owned
        .primitive_indices
        .iter()
        .position(|&id| id != EMPTY_SLOT && id >= tri_count)
        .unwrap();
    let mut over_sphere = blocks.clone();
    let t0 = tris[0];
    over_sphere[sphere_slot / 4].set_lane(sphere_slot % 4, 0, [t0.a, t0.b, t0.c]);
    assert_eq!(
        prepare_with(tris, spheres, good, &over_sphere),
        bvh_err(BvhError::PrimitiveOutOfRange)
    );

    // A slot naming a primitive past the scene's (Bvh4::validate).
    let mut slots = owned.primitive_indices.clone();
    slots[sphere_slot] = tri_count + spheres.len() as u32;
    assert_eq!(
        prepare_with(tris, spheres, Bvh4::new(&owned.nodes, &slots), &blocks),
        bvh_err(BvhError::PrimitiveOutOfRange)
    );

    // A leaf that is not whole blocks: one slot of three (valid for Bvh4::validate).
    let one = [tris[0]];
    let mut root = Bvh4Node::EMPTY;
    let (lo, hi) = (t0.a.min(t0.b).min(t0.c), t0.a.max(t0.b).max(t0.c));
    root.set_child(0, lo.to_array(), hi.to_array(), 0, 3);
    let nodes = [root];
    let ids = [0, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT];
    let block = [Triangle4::new(&[(0, [t0.a, t0.b, t0.c])])];
    assert_eq!(Bvh4::new(&nodes, &ids).validate(1), Ok(()));
    assert_eq!(
        prepare_with(&one, &[], Bvh4::new(&nodes, &ids), &block),
        bvh_err(BvhError::LeafOutOfRange)
    );
    root.count[0] = 4;
    let nodes = [root];
    assert_eq!(
        prepare_with(&one, &[], Bvh4::new(&nodes, &ids), &block),
        Ok(())
    );

    // A structural error of the tree itself: a child past the nodes.
    let mut broken = owned.nodes.clone();
    broken[0].child[0] = broken.len() as u32;
    broken[0].count[0] = 0;
    assert_eq!(
        prepare_with(
            tris,
            spheres,
            Bvh4::new(&broken, &owned.primitive_indices),
            &blocks
        ),
        bvh_err(BvhError::ChildOutOfRange)
    );
}

/// A scene given only the 4-wide BVH (an empty binary one) traces the same as one given both.
#[test]
fn the_binary_bvh_may_be_left_empty() {
    let (mut s, camera) = room(true, true);
    s.wide_bvh = true;
    s.build();
    let full = s.scene();
    let only4 = Scene {
        bvh: whitted::bvh::Bvh::new(&[], &[]),
        ..full
    };
    let opts = TraceOptions::default();
    let render = |scene: Scene<'_>| {
        let ps = scene.prepare().unwrap();
        let mut rgb = vec![0.0f32; 3 * 16 * 12];
        let mut stats = TraceStats::default();
        render_rows(&ps, &camera, &opts, 16, 12, 0, 12, &mut rgb, &mut stats).unwrap();
        rgb.iter().map(|c| c.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(render(full), render(only4));
}
