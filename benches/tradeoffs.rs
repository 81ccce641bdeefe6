//! The trade-offs, measured in one run: time and error side by side for every pair of a faster
//! and a more exact method (watertight vs Möller–Trumbore triangles, stable vs naive sphere
//! roots, exact Fresnel vs Schlick, the three self-occlusion modes, and the termination rules).
//!
//! `cargo bench --bench tradeoffs` first prints the accuracy tables (markdown, as pasted into
//! `docs/tradeoffs.md`), then runs the divan timings. Divan options follow `--`
//! (`cargo bench --bench tradeoffs -- --help`); `-- --list` only lists.

#[path = "../tests/common/cases.rs"]
mod cases;

use cases::{
    edge_vertex_rays, far_sphere_case, icosphere, ref_fresnel, ref_sphere, ref_triangle, rng,
    sphere_case, triangle_case, TriangleCase,
};
use divan::black_box;
use rand::RngExt;
use std::time::{Duration, Instant};
use whitted::trace::{
    trace, Background, Camera, Checker, Light, Material, OwnedScene, Plane, SelfOcclusion, Sphere,
    Termination, TraceOptions, TraceStats, MAX_DEPTH,
};
use whitted::{
    fresnel_dielectric, ray_sphere, ray_sphere_naive, ray_triangle, ray_triangle_fast,
    ray_triangle_pre, schlick, Ray, Triangle4, Vec3, WatertightRay,
};

/// Size of every timing batch (a power of two: the benches cycle through it with a mask).
const BATCH: usize = 1024;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let only_listing = args
        .iter()
        .any(|a| a == "--list" || a == "--help" || a == "-h");
    if !only_listing {
        let start = Instant::now();
        accuracy_tables();
        println!(
            "(accuracy tables: {:.1} s)\n",
            start.elapsed().as_secs_f64()
        );
    }
    divan::Divan::default()
        .sample_count(40)
        .max_time(Duration::from_millis(400))
        .config_with_args()
        .main();
}

fn accuracy_tables() {
    println!("# whitted trade-offs: accuracy (time: the divan table below)\n");
    triangles();
    spheres();
    fresnel();
    self_occlusion();
    termination();
}

// ---------------------------------------------------------------------------------------------
// Watertight vs Möller–Trumbore.

fn triangles() {
    let mut rng = rng(0x7EAD_0001);
    let mesh = icosphere(2, &mut rng);
    let rays = edge_vertex_rays(&mesh, &mut rng, 6);
    let wt_leaks = rays.iter().filter(|r| !mesh.hit_watertight(r)).count();
    let mt_leaks = rays.iter().filter(|r| !mesh.hit_fast(r)).count();
    println!(
        "## Triangles: watertight vs Möller–Trumbore\n\n\
         Leaks: {} rays aimed exactly at the shared edges and vertices of a closed, jittered \
         icosphere ({} triangles); a leak is a ray that hits no triangle within 1% of the \
         target's t.\n",
        rays.len(),
        mesh.tris.len()
    );
    println!("| test | leaks | leak rate |\n|---|---:|---:|");
    for (name, n) in [("watertight", wt_leaks), ("Möller–Trumbore", mt_leaks)] {
        println!(
            "| {name} | {n} | {:.3}% |",
            100.0 * n as f64 / rays.len() as f64
        );
    }
    println!(
        "\nRandom hits: 4000 rays per scale aimed inside random triangles (at least 11.5° \
         off the plane); max relative t error vs an f64 reference.\n"
    );
    println!(
        "| scale | watertight misses | watertight max rel t err | MT misses | MT max rel t err |"
    );
    println!("|---:|---:|---:|---:|---:|");
    for scale in [1e-3, 1.0, 1e3, 1e6] {
        let (mut wt, mut mt) = ((0, 0.0f64), (0, 0.0f64));
        for _ in 0..4000 {
            let TriangleCase {
                ray,
                tri: [a, b, c],
                ..
            } = triangle_case(&mut rng, scale, 0.05, 0.9);
            let Some((t_ref, _, _)) = ref_triangle(&ray, a, b, c) else {
                continue;
            };
            for (acc, hit) in [
                (&mut wt, ray_triangle(&ray, a, b, c)),
                (&mut mt, ray_triangle_fast(&ray, a, b, c)),
            ] {
                match hit {
                    None => acc.0 += 1,
                    Some(h) => acc.1 = acc.1.max((h.t as f64 - t_ref).abs() / t_ref),
                }
            }
        }
        println!(
            "| {scale:.0e} | {} | {:.2e} | {} | {:.2e} |",
            wt.0, wt.1, mt.0, mt.1
        );
    }
    println!();
}

// ---------------------------------------------------------------------------------------------
// Stable vs naive sphere roots.

fn spheres() {
    let mut rng = rng(0x7EAD_0002);
    println!(
        "## Spheres: stable (RTG ch. 7) vs naive quadratic\n\n\
         2000 rays per distance from `dist` radii away (sphere sizes 1e-3, 1, 1e3 in turn) \
         aimed inside the near cap (within 60° of the axis; 25° at dist/r = 2, where 60° \
         would reach the tangent cone), so every ray hits in exact arithmetic. Over the rays \
         that hit: max relative t error vs an f64 reference, and the same error as a distance \
         along the ray in radii (|Δt|·|d|/r: how far from the true hit point). dist/r = 2 \
         stands for the 1e0 order (an origin at exactly 1 radius would sit on the \
         surface).\n"
    );
    println!(
        "| dist/r | stable misses | stable max rel t err | stable max Δ/r | \
         naive misses | naive max rel t err | naive max Δ/r |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for dist in [2.0, 1e3, 1e4, 1e5, 1e6] {
        let (mut st, mut nv, mut n) = ((0, 0.0f64, 0.0f64), (0, 0.0f64, 0.0f64), 0);
        for i in 0..2000 {
            let scale = [1e-3, 1.0, 1e3][i % 3];
            let cap = if dist < 10.0 { 0.9 } else { 0.5 };
            let (ray, c, r) = sphere_case(&mut rng, scale, dist, cap);
            let Some((t_ref, _)) = ref_sphere(&ray, c, r) else {
                continue;
            };
            n += 1;
            for (acc, hit) in [
                (&mut st, ray_sphere(&ray, c, r)),
                (&mut nv, ray_sphere_naive(&ray, c, r)),
            ] {
                let Some(h) = hit else {
                    acc.0 += 1;
                    continue;
                };
                let dt = (h.t as f64 - t_ref).abs();
                acc.1 = acc.1.max(dt / t_ref);
                acc.2 = acc.2.max(dt * ray.dir.as_dvec3().length() / r as f64);
            }
        }
        let pct = |m: usize| 100.0 * m as f64 / n as f64;
        println!(
            "| {dist:.0e} | {} ({:.1}%) | {:.2e} | {:.2e} | {} ({:.1}%) | {:.2e} | {:.2e} |",
            st.0,
            pct(st.0),
            st.1,
            st.2,
            nv.0,
            pct(nv.0),
            nv.1,
            nv.2
        );
    }
    println!();
}

// ---------------------------------------------------------------------------------------------
// Exact Fresnel vs Schlick.

fn fresnel() {
    println!(
        "## Fresnel: exact vs Schlick\n\n\
         cos θi swept over 200001 points of [0, 1]; max |error| against the f64 Fresnel \
         equations (n1 is the side the ray travels in). Schlick uses cos θt when n1 > n2 and \
         gives 1 under total internal reflection.\n"
    );
    println!("| interface | n1 → n2 | exact max err | Schlick max err | at cos θi |");
    println!("|---|---|---:|---:|---:|");
    for (name, n1, n2) in [
        ("glass, from outside", 1.0f32, 1.5f32),
        ("glass, from inside", 1.5, 1.0),
        ("water, from outside", 1.0, 1.33),
        ("water, from inside", 1.33, 1.0),
    ] {
        let (mut e_exact, mut e_schlick, mut at) = (0.0f64, 0.0f64, 0.0);
        for i in 0..=200_000 {
            let c = i as f32 / 200_000.0;
            let r = ref_fresnel(c as f64, n1 as f64, n2 as f64);
            e_exact = e_exact.max((fresnel_dielectric(c, n1, n2) as f64 - r).abs());
            let e = (schlick(c, n1, n2) as f64 - r).abs();
            if e > e_schlick {
                (e_schlick, at) = (e, c);
            }
        }
        println!("| {name} | {n1} → {n2} | {e_exact:.1e} | {e_schlick:.4} | {at:.4} |");
    }
    println!();
}

// ---------------------------------------------------------------------------------------------
// Self-occlusion.

fn self_occlusion() {
    use cases::{contact_leaks, self_hits, Angle, Secondary, Surface, MODES, SCALES};
    const N: usize = 1000;
    println!(
        "## Self-occlusion: Epsilon (t > 1e-4) vs NormalOffset (p + 1e-4 N) vs Robust \
         (Wächter–Binder)\n\n\
         Spurious self-intersections, traced through `trace()` in a scene holding only the \
         surface, scaled by `scale` (coordinates ~3·scale): {N} camera rays per cell, each \
         hitting the surface once; a cell counts the shadow rays (diffuse surface, light at \
         that angle) or mirror reflection rays that re-hit the surface they leave. \
         normal = within 18° of the normal, grazing = 0.6°..3.4° above the tangent plane. \
         Cells: sphere shadow normal / grazing, sphere reflection normal / grazing, triangle \
         (same four). Percent of rays.\n"
    );
    let cells: [(Surface, Secondary, Angle); 8] = [
        (Surface::Sphere, Secondary::Shadow, Angle::Normal),
        (Surface::Sphere, Secondary::Shadow, Angle::Grazing),
        (Surface::Sphere, Secondary::Reflection, Angle::Normal),
        (Surface::Sphere, Secondary::Reflection, Angle::Grazing),
        (Surface::Triangle, Secondary::Shadow, Angle::Normal),
        (Surface::Triangle, Secondary::Shadow, Angle::Grazing),
        (Surface::Triangle, Secondary::Reflection, Angle::Normal),
        (Surface::Triangle, Secondary::Reflection, Angle::Grazing),
    ];
    println!(
        "| mode | scale | sph shadow ⊥ | sph shadow grazing | sph refl ⊥ | sph refl grazing | \
         tri shadow ⊥ | tri shadow grazing | tri refl ⊥ | tri refl grazing | all |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rng = rng(0x7EAD_0003);
    for (mode, name) in MODES {
        for s in SCALES {
            let mut row = String::new();
            let (mut all, mut rays) = (0, 0);
            for (surface, kind, angle) in cells {
                let h = self_hits(mode, s, surface, kind, angle, N, &mut rng);
                row += &format!(" {:.1} |", h.percent());
                all += h.spurious;
                rays += h.rays;
            }
            println!(
                "| {name} | {s:.0e} |{row} {:.1}% of {rays} |",
                100.0 * all as f64 / rays as f64
            );
        }
    }
    println!(
        "\nLight leaks past a legitimate near occluder: a floor and a parallel opaque sheet \
         `gap·scale` above it, light straight above, the camera inside the gap looking at the \
         shadowed floor; percent of {N} floor points wrongly lit.\n"
    );
    println!("| mode | scale | gap 1e-2 | gap 1e-4 |\n|---|---:|---:|---:|");
    for (mode, name) in MODES {
        for s in SCALES {
            let a = contact_leaks(mode, s, 1e-2, N, &mut rng);
            let b = contact_leaks(mode, s, 1e-4, N, &mut rng);
            println!(
                "| {name} | {s:.0e} | {:.1}% | {:.1}% |",
                a.percent(),
                b.percent()
            );
        }
    }
    println!(
        "\nOn `scenes::whitted_1980` (48×36, its own options; the timing is `bench_trace` \
         below): rays per camera ray and the mean / max pixel difference from the Robust \
         image.\n"
    );
    println!(
        "| mode | rays per camera ray | mean diff vs Robust | max diff |\n|---|---:|---:|---:|"
    );
    let demo = whitted::scenes::whitted_1980(48, 36);
    let image = |mode: SelfOcclusion| {
        let opts = TraceOptions {
            self_occlusion: mode,
            epsilon: 1e-4,
            ..demo.options
        };
        let (px, rays, _) = render_at(&demo.scene, &demo.camera, &opts, 1, (48, 36));
        (px, rays)
    };
    let (robust, _) = image(SelfOcclusion::Robust);
    for (mode, name) in MODES {
        let (px, rays) = image(mode);
        let (mean, max) = diff(&px, &robust);
        println!("| {name} | {rays:.2} | {mean:.2e} | {max:.3} |");
    }
    println!();
}

// ---------------------------------------------------------------------------------------------
// Termination.

/// Two facing mirrors (k_r 0.85) with a diffuse and a mirror sphere between them over a
/// checker floor: every camera ray's tree is a long chain of reflections.
/// Returns the scene, the eye and the look-at target.
fn hall_of_mirrors() -> (OwnedScene, Vec3, Vec3) {
    let mut s = OwnedScene::default();
    let mut mirror = Material::mirror(0.85);
    mirror.color = Vec3::splat(0.9);
    mirror.k_d = 0.05;
    mirror.k_a = 0.05;
    let mirror = s.add_material(mirror);
    let mut floor = Material::diffuse(Vec3::new(0.9, 0.85, 0.7));
    floor.k_d = 0.7;
    floor.k_a = 0.2;
    floor.k_r = 0.2;
    floor.checker = Checker {
        color: Vec3::new(0.15, 0.2, 0.5),
        scale: 0.5,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let red = s.add_material(Material::diffuse(Vec3::new(0.9, 0.2, 0.1)));
    let ball = s.add_material(Material::mirror(0.9));
    for (normal, offset) in [(Vec3::X, -2.0), (-Vec3::X, -2.0)] {
        s.add_plane(Plane { normal, offset }, mirror);
    }
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    for (c, r, m) in [
        (Vec3::new(-0.6, 0.6, -3.0), 0.6, red),
        (Vec3::new(0.8, 0.7, -4.5), 0.7, ball),
    ] {
        s.add_sphere(
            Sphere {
                center: c,
                radius: r,
            },
            m,
        );
    }
    s.lights.push(Light {
        position: Vec3::new(0.5, 5.0, -2.0),
        intensity: Vec3::splat(0.9),
    });
    s.ambient = Vec3::splat(0.1);
    s.background = Background::gradient(
        Vec3::new(0.8, 0.85, 1.0),
        Vec3::new(0.25, 0.45, 0.9),
        Vec3::Y,
        0.8,
    );
    s.build();
    (s, Vec3::new(1.6, 1.2, 1.0), Vec3::new(-1.2, 0.6, -4.0))
}

/// A mist of 40 small glass bubbles (ior 1.33, exact Fresnel, no diffuse at all) in front of a
/// sky: nearly all light is sought recursively, the seed's "black pixel in a mist of bubbles".
fn bubbles() -> (OwnedScene, Vec3, Vec3) {
    let mut s = OwnedScene::default();
    let water = s.add_material(Material::glass(1.33));
    let mut rng = rng(0x0B0B_B1E5);
    for _ in 0..40 {
        let c = Vec3::new(
            rng.random_range(-2.0..2.0) as f32,
            rng.random_range(-1.5..1.5) as f32,
            rng.random_range(-6.0..-2.0) as f32,
        );
        s.add_sphere(
            Sphere {
                center: c,
                radius: rng.random_range(0.15..0.4) as f32,
            },
            water,
        );
    }
    s.background = Background::gradient(
        Vec3::new(0.9, 0.9, 0.85),
        Vec3::new(0.2, 0.4, 0.9),
        Vec3::Y,
        0.6,
    );
    s.build();
    (s, Vec3::new(0.0, 0.0, 1.5), Vec3::new(0.0, 0.0, -4.0))
}

const TW: u32 = 64;
const TH: u32 = 48;

/// Renders the scene; returns the pixels, the rays per pixel and the best-of-`reps` time.
fn render(
    scene: &OwnedScene,
    cam: &Camera,
    opts: &TraceOptions,
    reps: usize,
) -> (Vec<Vec3>, f64, Duration) {
    render_at(scene, cam, opts, reps, (TW, TH))
}

/// [`render`] at `(w, h)` pixels.
fn render_at(
    scene: &OwnedScene,
    cam: &Camera,
    opts: &TraceOptions,
    reps: usize,
    (w, h): (u32, u32),
) -> (Vec<Vec3>, f64, Duration) {
    let sc = scene.scene();
    let ps = sc.prepare().expect("valid scene");
    let mut best = Duration::MAX;
    let mut px = Vec::new();
    let mut rays = 0;
    for _ in 0..reps {
        let t0 = Instant::now();
        let mut stats = TraceStats::default();
        px.clear();
        for y in 0..h {
            for x in 0..w {
                let ray = cam.pixel_ray(x, y, w, h);
                px.push(trace(&ps, &ray, opts, &mut stats).expect("trace"));
            }
        }
        best = best.min(t0.elapsed());
        rays = stats.total_rays();
    }
    (px, rays as f64 / (w * h) as f64, best)
}

/// Mean and max over pixels of the largest channel difference.
fn diff(a: &[Vec3], b: &[Vec3]) -> (f64, f64) {
    let e: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element() as f64)
        .collect();
    (
        e.iter().sum::<f64>() / e.len() as f64,
        e.iter().cloned().fold(0.0, f64::max),
    )
}

fn termination() {
    println!(
        "## Termination: max_depth and min_weight vs a deep reference\n\n\
         {TW}×{TH} pixels, one camera ray each; the reference is max_depth = MAX_DEPTH \
         ({MAX_DEPTH}), min_weight = 0, Termination::Background. Error: largest channel \
         difference per pixel (linear radiance), mean and max over pixels, and the share of \
         pixels off by more than 1/255. rays/px counts camera, shadow, reflection and \
         transmission rays. Time: best of 3 single-threaded renders.\n"
    );
    for (name, (scene, eye, target)) in [
        ("two facing mirrors", hall_of_mirrors()),
        ("mist of bubbles", bubbles()),
    ] {
        let cam = Camera::look_at(eye, target, Vec3::Y, 50.0, TW as f32 / TH as f32);
        let base = TraceOptions {
            max_depth: MAX_DEPTH,
            min_weight: 0.0,
            termination: Termination::Background,
            ..TraceOptions::default()
        };
        let (reference, ref_rays, ref_time) = render(&scene, &cam, &base, 1);
        // The reference's own termination error: its branches cut at MAX_DEPTH, shown as the
        // difference between terminating them with the background and with black.
        let ref_black = TraceOptions {
            termination: Termination::Black,
            ..base
        };
        let (unc_mean, unc_max) = diff(&render(&scene, &cam, &ref_black, 1).0, &reference);
        println!(
            "### {name}\n\nreference: {ref_rays:.1} rays/px, {:.1} ms/image; its own \
             termination error (reference with Termination::Black instead): mean {unc_mean:.1e}, \
             max {unc_max:.1e}\n",
            ref_time.as_secs_f64() * 1e3
        );
        println!(
            "| max_depth | min_weight | mean err | max err | px > 1/255 | rays/px | ms/image |"
        );
        println!("|---:|---:|---:|---:|---:|---:|---:|");
        let mut configs: Vec<(u32, f32)> = [1, 2, 4, 8].iter().map(|&d| (d, 0.0)).collect();
        configs.extend([0.0, 1e-3, 1e-2, 1e-1].iter().map(|&w| (MAX_DEPTH, w)));
        configs.push((8, 1e-3)); // the default options
        for (max_depth, min_weight) in configs {
            let opts = TraceOptions {
                max_depth,
                min_weight,
                ..base
            };
            let (img, rays, time) = if opts == base {
                (reference.clone(), ref_rays, ref_time)
            } else {
                render(&scene, &cam, &opts, 3)
            };
            let (mean, max) = diff(&img, &reference);
            let off = img
                .iter()
                .zip(&reference)
                .filter(|(a, b)| (**a - **b).abs().max_element() > 1.0 / 255.0)
                .count();
            println!(
                "| {max_depth} | {min_weight} | {mean:.2e} | {max:.3} | {:.1}% | {rays:.1} | {:.2} |",
                100.0 * off as f64 / reference.len() as f64,
                time.as_secs_f64() * 1e3
            );
        }
        println!(
            "\nTermination colour at low depth (min_weight = 0): mean error vs the reference \
             with Termination::Background and Termination::Black, and the mean difference \
             between the two images.\n"
        );
        println!("| max_depth | Background: mean err | Black: mean err | mean abs(Background − Black) | max |");
        println!("|---:|---:|---:|---:|---:|");
        for max_depth in [1, 2, 4] {
            let opts = TraceOptions { max_depth, ..base };
            let (bg, _, _) = render(&scene, &cam, &opts, 1);
            let black = TraceOptions {
                termination: Termination::Black,
                ..opts
            };
            let (bl, _, _) = render(&scene, &cam, &black, 1);
            let (e_bg, _) = diff(&bg, &reference);
            let (e_bl, _) = diff(&bl, &reference);
            let (m, mx) = diff(&bg, &bl);
            println!("| {max_depth} | {e_bg:.2e} | {e_bl:.2e} | {m:.2e} | {mx:.3} |");
        }
        println!();
    }
}

// ---------------------------------------------------------------------------------------------
// Timings (divan). Each iteration is one test on the next input of a 1024-case batch.

mod bench_triangles {
    use super::*;

    fn batch() -> Vec<(Ray, [Vec3; 3])> {
        let mut rng = rng(0x7EAD_0101);
        // Barycentrics over [-0.3, 1)²: about 30% of the rays hit.
        (0..BATCH)
            .map(|_| {
                let case = triangle_case(&mut rng, 1.0, -0.3, 1.0);
                (case.ray, case.tri)
            })
            .collect()
    }

    #[divan::bench]
    fn watertight(b: divan::Bencher) {
        let cases = batch();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (ray, [a, bb, c]) = black_box(&cases[i]);
            black_box(ray_triangle(ray, *a, *bb, *c))
        });
    }

    #[divan::bench]
    fn watertight_precomputed_ray(b: divan::Bencher) {
        let cases: Vec<_> = batch()
            .into_iter()
            .map(|(r, t)| (WatertightRay::new(&r), r, t))
            .collect();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (pre, ray, [a, bb, c]) = black_box(&cases[i]);
            black_box(ray_triangle_pre(pre, ray, *a, *bb, *c))
        });
    }

    #[divan::bench]
    fn moller_trumbore(b: divan::Bencher) {
        let cases = batch();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (ray, [a, bb, c]) = black_box(&cases[i]);
            black_box(ray_triangle_fast(ray, *a, *bb, *c))
        });
    }

    /// A BVH leaf: one ray against four triangles (its own case's and three others), as four
    /// triangles for the scalar loop and as one `Triangle4` block.
    fn blocks() -> Vec<(WatertightRay, Ray, [[Vec3; 3]; 4], Triangle4)> {
        let cases = batch();
        (0..BATCH)
            .map(|i| {
                let ray = cases[i].0;
                let tris: [[Vec3; 3]; 4] =
                    std::array::from_fn(|k| cases[(i + 97 * k) & (BATCH - 1)].1);
                let block =
                    Triangle4::new(&std::array::from_fn::<_, 4, _>(|k| (k as u32, tris[k])));
                (WatertightRay::new(&ray), ray, tris, block)
            })
            .collect()
    }

    /// Four `ray_triangle_pre` calls, `t_max` shrinking to each hit (per iteration: 4 triangles).
    #[divan::bench]
    fn watertight_4_triangles_scalar(b: divan::Bencher) {
        let cases = blocks();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (pre, ray, tris, _) = black_box(&cases[i]);
            let mut r = *ray;
            let mut best = None;
            for (lane, [a, bb, c]) in tris.iter().enumerate() {
                if let Some(h) = ray_triangle_pre(pre, &r, *a, *bb, *c) {
                    r.t_max = h.t;
                    best = Some((lane, h));
                }
            }
            black_box(best)
        });
    }

    /// One `Triangle4::closest` on the same four triangles (bit-identical result).
    #[divan::bench]
    fn watertight_4_triangles_simd(b: divan::Bencher) {
        let cases = blocks();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (pre, ray, _, block) = black_box(&cases[i]);
            black_box(block.closest(pre, ray))
        });
    }
}

mod bench_spheres {
    use super::*;

    fn batch() -> Vec<(Ray, Vec3, f32)> {
        let mut rng = rng(0x7EAD_0102);
        (0..BATCH)
            .map(|i| {
                let (mut ray, c, r) = far_sphere_case(&mut rng, 1.0, 10.0);
                if i % 2 == 1 {
                    // A miss: turned away from the sphere.
                    ray.dir = -ray.dir;
                }
                (ray, c, r)
            })
            .collect()
    }

    #[divan::bench]
    fn stable(b: divan::Bencher) {
        let cases = batch();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (ray, c, r) = black_box(&cases[i]);
            black_box(ray_sphere(ray, *c, *r))
        });
    }

    #[divan::bench]
    fn naive(b: divan::Bencher) {
        let cases = batch();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            let (ray, c, r) = black_box(&cases[i]);
            black_box(ray_sphere_naive(ray, *c, *r))
        });
    }
}

mod bench_fresnel {
    use super::*;

    fn cosines() -> Vec<f32> {
        let mut rng = rng(0x7EAD_0103);
        (0..BATCH).map(|_| rng.random::<f32>()).collect()
    }

    /// (n1, n2): glass from outside and from inside.
    const SIDES: [(f32, f32); 2] = [(1.0, 1.5), (1.5, 1.0)];

    #[divan::bench(args = SIDES)]
    fn exact(b: divan::Bencher, (n1, n2): (f32, f32)) {
        let cs = cosines();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            black_box(fresnel_dielectric(black_box(cs[i]), n1, n2))
        });
    }

    #[divan::bench(args = SIDES)]
    fn schlick(b: divan::Bencher, (n1, n2): (f32, f32)) {
        let cs = cosines();
        let mut i = 0;
        b.bench_local(|| {
            i = (i + 1) & (BATCH - 1);
            black_box(whitted::schlick(black_box(cs[i]), n1, n2))
        });
    }
}

mod bench_trace {
    use super::*;

    /// Whitted's scene at 48×36: each iteration traces every camera ray (its whole ray tree:
    /// shadow, reflection and transmission rays included); the throughput is camera rays/s.
    #[divan::bench(args = ["Epsilon", "NormalOffset", "Robust"])]
    fn whitted_1980(b: divan::Bencher, mode: &str) {
        let (w, h) = (48, 36);
        let demo = whitted::scenes::whitted_1980(w, h);
        let sc = demo.scene.scene();
        let ps = sc.prepare().expect("valid scene");
        let opts = TraceOptions {
            self_occlusion: match mode {
                "Epsilon" => SelfOcclusion::Epsilon,
                "NormalOffset" => SelfOcclusion::NormalOffset,
                _ => SelfOcclusion::Robust,
            },
            epsilon: 1e-4,
            ..demo.options
        };
        let rays: Vec<Ray> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| demo.camera.pixel_ray(x, y, w, h))
            .collect();
        let mut stats = TraceStats::default();
        b.counter(divan::counter::ItemsCount::new(rays.len()))
            .bench_local(|| {
                for ray in &rays {
                    let _ = black_box(trace(&ps, black_box(ray), &opts, &mut stats));
                }
            });
    }
}
