//! Every `wt_*` function, called from C through `include/whitted.h`, gives the same bits as the
//! Rust API on thousands of inputs: seeded random ones and the extremes (NaN, ±inf, ±0, 1e±30,
//! subnormals, grazing incidence, the critical angle ±3 ulp, η = 1 and 1 ± 1 ulp, huge spheres
//! far away, rays aimed exactly at triangle edges and vertices). When a call returns `false`,
//! its output must still hold the sentinel bits the C side wrote before the call.
//!
//! The inputs come from proptest strategies drawn with a fixed-seed runner, so every run checks
//! the same cases. The tests compare C with Rust, not with fixed values: they hold for any
//! kernel, and a self-check makes sure the generators exercise the hit paths whenever the
//! kernels find hits at all.
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use whitted::capi::{WtFresnelDielectric, WtHit, WtRay, WtVec3};
use whitted::{Hit, Ray, Vec3};
use whitted_ffi_tests as c;
use whitted_ffi_tests::{HIT_F, RAY_F, SENTINEL_BITS};

/// Random cases per function, on top of the hand-picked extremes.
const CASES: usize = 4096;

const EXTREMES: &[f32] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    1.5,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::MAX,
    f32::MIN,
    f32::MIN_POSITIVE,
    1e-45, // smallest subnormal
    -1e-45,
    1e-30,
    -1e-30,
    1e30,
    -1e30,
    1e6,
    -1e6,
    1e-7,
    f32::EPSILON,
    1.0 + f32::EPSILON,
    1.0 - f32::EPSILON / 2.0,
];

fn runner() -> TestRunner {
    let seed: [u8; 32] = *b"whitted ffi-tests bit identity!!";
    TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
    )
}

/// Draws `n` values from `s` with the fixed-seed runner.
fn draw<S: Strategy>(s: S, n: usize) -> Vec<S::Value> {
    let mut r = runner();
    (0..n)
        .map(|_| {
            s.new_tree(&mut r)
                .expect("strategy never rejects")
                .current()
        })
        .collect()
}

/// Any float: mostly moderate, often extreme, sometimes any bit pattern at all.
fn scalar() -> BoxedStrategy<f32> {
    prop_oneof![
        4 => -10.0_f32..10.0,
        2 => prop::sample::select(EXTREMES),
        1 => (-30.0_f32..30.0, any::<bool>())
            .prop_map(|(e, neg)| if neg { -(10.0_f32.powf(e)) } else { 10.0_f32.powf(e) }),
        1 => prop::num::f32::ANY,
    ]
    .boxed()
}

fn vec3(s: BoxedStrategy<f32>) -> BoxedStrategy<Vec3> {
    (s.clone(), s.clone(), s)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .boxed()
}

/// Unit vectors, with a few exactly axis-aligned and -0.0 components.
fn unit() -> BoxedStrategy<Vec3> {
    prop_oneof![
        4 => (-1.0_f32..1.0, -1.0_f32..1.0, -1.0_f32..1.0)
            .prop_filter("non-zero", |v| Vec3::from(*v).length_squared() > 1e-6)
            .prop_map(|v| Vec3::from(v).normalize()),
        1 => prop::sample::select(vec![
            Vec3::X, Vec3::Y, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z,
            Vec3::new(-0.0, -0.0, 1.0), Vec3::new(1.0, -0.0, 0.0),
        ]),
    ]
    .boxed()
}

/// Refractive indices: realistic ones, η = 1 and its ulp neighbours, and bad ones.
fn index() -> BoxedStrategy<f32> {
    prop_oneof![
        3 => 0.2_f32..4.0,
        3 => prop::sample::select(&[
            1.0, 1.5, 1.33, 2.42, 1.0 + f32::EPSILON, 1.0 - f32::EPSILON / 2.0, 1.000_001,
        ][..]),
        1 => scalar(),
    ]
    .boxed()
}

/// |cos θ|: uniform, grazing, normal, out of range and bad.
fn cosine() -> BoxedStrategy<f32> {
    prop_oneof![
        4 => 0.0_f32..=1.0,
        2 => prop::sample::select(&[
            0.0, -0.0, 1e-7, 1e-30, 1e-45, 1.0, 1.0 - f32::EPSILON / 2.0, 0.5, -0.5, 1.5,
            f32::NAN, f32::INFINITY,
        ][..]),
        1 => scalar(),
    ]
    .boxed()
}

/// cos θc for `n1 > n2` and its 3 ulp neighbours either side.
fn near_critical_cosines() -> Vec<(f32, f32, f32)> {
    let mut out = Vec::new();
    for (n1, n2) in [
        (1.5_f32, 1.0_f32),
        (1.33, 1.0),
        (2.42, 1.0),
        (1.5, 1.33),
        (1.0 + f32::EPSILON, 1.0),
    ] {
        let s = f64::from(n2) / f64::from(n1);
        let cos_c = (1.0 - s * s).sqrt() as f32;
        for k in -3_i32..=3 {
            let bits = cos_c.to_bits().wrapping_add_signed(k);
            out.push((f32::from_bits(bits), n1, n2));
        }
    }
    out
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn hit_floats(h: &Hit) -> [f32; HIT_F] {
    [
        h.t, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z, h.u, h.v,
    ]
}

fn push_ray(v: &mut Vec<f32>, r: &Ray) {
    v.extend([
        r.origin.x, r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, r.t_min, r.t_max,
    ]);
}

fn ray_from(p: &[f32]) -> Ray {
    let g = |i: usize| p.get(i).copied().unwrap_or(f32::NAN);
    Ray::segment(
        Vec3::new(g(0), g(1), g(2)),
        Vec3::new(g(3), g(4), g(5)),
        g(6),
        g(7),
    )
}

fn v3(p: &[f32], i: usize) -> Vec3 {
    let g = |k: usize| p.get(i + k).copied().unwrap_or(f32::NAN);
    Vec3::new(g(0), g(1), g(2))
}

/// Collects mismatches and fails with the first few, inputs shown as bit patterns.
#[derive(Default)]
struct Mismatches(Vec<String>, usize);

impl Mismatches {
    fn check(&mut self, what: &str, input: &[f32], c: &[f32], rust: &[f32]) {
        self.1 += 1;
        if bits(c) != bits(rust) {
            self.0.push(format!(
                "{what}: input {input:?} (bits {:08x?})\n  C    {c:?} {:08x?}\n  Rust {rust:?} {:08x?}",
                bits(input),
                bits(c),
                bits(rust)
            ));
        }
    }

    fn check_found(&mut self, what: &str, input: &[f32], c: bool, rust: bool) {
        if c != rust {
            self.0.push(format!(
                "{what}: input {input:?} (bits {:08x?}): C {c}, Rust {rust}",
                bits(input)
            ));
        }
    }

    fn finish(self, what: &str) {
        assert!(self.1 >= CASES, "{what}: only {} cases compared", self.1);
        assert!(
            self.0.is_empty(),
            "{what}: {} of {} C results differ from Rust:\n{}",
            self.0.len(),
            self.1,
            self.0
                .iter()
                .take(8)
                .cloned()
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

/// Compares a batch of C intersection results with `rust` record by record. Returns the number
/// of hits.
fn compare_hits(
    what: &str,
    input: &[f32],
    stride: usize,
    batch: &c::Batch,
    rust: impl Fn(&[f32]) -> Option<Hit>,
) -> usize {
    let sentinel = [f32::from_bits(SENTINEL_BITS); HIT_F];
    let mut m = Mismatches::default();
    let mut hits = 0;
    for (i, rec) in input.chunks_exact(stride).enumerate() {
        let found = batch.found.get(i).copied().unwrap_or(false);
        let want = rust(rec);
        m.check_found(what, rec, found, want.is_some());
        let expect = want.as_ref().map_or(sentinel, hit_floats);
        m.check(what, rec, batch.record(i, HIT_F), &expect);
        hits += usize::from(want.is_some());
    }
    m.finish(what);
    hits
}

/// Rays: random ones, and ones aimed at `target` points (so that they hit), with finite and
/// infinite intervals.
fn ray_toward(origin: Vec3, target: Vec3, scale: f32, t_min: f32, t_max: f32) -> Ray {
    Ray::segment(origin, (target - origin) * scale, t_min, t_max)
}

fn interval() -> BoxedStrategy<(f32, f32)> {
    prop_oneof![
        3 => Just((0.0_f32, f32::INFINITY)),
        1 => Just((1e-4_f32, 1e30)),
        1 => (scalar(), scalar()),
    ]
    .boxed()
}

fn random_ray() -> BoxedStrategy<Ray> {
    (vec3(scalar()), vec3(scalar()), interval())
        .prop_map(|(o, d, (a, b))| Ray::segment(o, d, a, b))
        .boxed()
}

fn sphere_inputs() -> Vec<f32> {
    let moderate = || (-10.0_f32..10.0).boxed();
    let aimed = (
        vec3(moderate()),
        vec3(moderate()),
        0.01_f32..5.0,
        unit(),
        0.5_f32..1.2,
        prop_oneof![Just(1.0_f32), 0.01_f32..100.0],
        interval(),
    )
        .prop_map(|(o, c, r, u, f, s, (a, b))| (ray_toward(o, c + u * (r * f), s, a, b), c, r));
    // Far and huge: distance/radius from 1e3 to 1e6, and coordinates near 1e±30.
    let far = (unit(), 3.0_f32..6.0, 0.1_f32..10.0, unit(), 0.0_f32..1.1).prop_map(
        |(dir, e, r, u, f)| {
            let c = dir * (r * 10.0_f32.powf(e));
            (
                ray_toward(Vec3::ZERO, c + u * (r * f), 1.0, 0.0, f32::INFINITY),
                c,
                r,
            )
        },
    );
    let random = (random_ray(), vec3(scalar()), scalar());
    let s = prop_oneof![4 => aimed, 2 => far, 2 => random];
    let mut v = Vec::new();
    for (ray, c, r) in draw(s, CASES) {
        push_ray(&mut v, &ray);
        v.extend([c.x, c.y, c.z, r]);
    }
    for &e in EXTREMES {
        let base = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        for (ray, c, r) in [
            (base, Vec3::ZERO, e),
            (base, Vec3::splat(e), 1.0),
            (Ray::new(Vec3::new(e, 0.0, -5.0), Vec3::Z), Vec3::ZERO, 1.0),
            (
                Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::new(e, 0.0, 1.0)),
                Vec3::ZERO,
                1.0,
            ),
            (
                Ray::segment(base.origin, base.dir, e, f32::INFINITY),
                Vec3::ZERO,
                1.0,
            ),
            (Ray::segment(base.origin, base.dir, 0.0, e), Vec3::ZERO, 1.0),
            (
                Ray::new(Vec3::new(1.0, 0.0, -5.0), Vec3::Z),
                Vec3::ZERO,
                1.0,
            ), // grazing tangent
        ] {
            push_ray(&mut v, &ray);
            v.extend([c.x, c.y, c.z, r]);
        }
    }
    v
}

fn triangle_inputs() -> Vec<f32> {
    let moderate = || (-10.0_f32..10.0).boxed();
    // Barycentrics of the aim point: inside, outside and exactly on edges and vertices.
    let bary = prop_oneof![
        2 => (-0.1_f32..1.1, -0.1_f32..1.1),
        1 => prop::sample::select(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5), (0.25, 0.75)][..]),
    ];
    let aimed = (
        vec3(moderate()),
        vec3(moderate()),
        vec3(moderate()),
        vec3(moderate()),
        bary,
        interval(),
    )
        .prop_map(|(o, a, b, c, (u, w), (lo, hi))| {
            let target = a + (b - a) * u + (c - a) * w;
            (ray_toward(o, target, 1.0, lo, hi), a, b, c)
        });
    // Axis-aligned rays (zero and -0.0 direction components) onto an axis-aligned triangle.
    let axis = (
        -1.0_f32..2.0,
        -1.0_f32..2.0,
        prop::sample::select(&[1.0_f32, -1.0][..]),
        any::<bool>(),
    )
        .prop_map(|(x, y, s, neg0)| {
            let z0 = if neg0 { -0.0 } else { 0.0 };
            let ray = Ray::new(Vec3::new(x, y, -5.0 * s), Vec3::new(z0, z0, s));
            (ray, Vec3::ZERO, Vec3::X, Vec3::Y)
        });
    // Tiny triangles (1e-8 across) and coordinates near 1e30.
    let tiny = (
        vec3(moderate()),
        -10.0_f32..-7.0,
        0.0_f32..1.0,
        0.0_f32..1.0,
    )
        .prop_map(|(p, e, u, w)| {
            let s = 10.0_f32.powf(e);
            let (a, b, c) = (p, p + Vec3::X * s, p + Vec3::Y * s);
            let target = a + (b - a) * u + (c - a) * w;
            (
                ray_toward(target - Vec3::Z, target, 1.0, 0.0, f32::INFINITY),
                a,
                b,
                c,
            )
        });
    let random = (random_ray(), vec3(scalar()), vec3(scalar()), vec3(scalar()));
    let s = prop_oneof![4 => aimed, 1 => axis, 1 => tiny, 2 => random];
    let mut v = Vec::new();
    for (ray, a, b, c) in draw(s, CASES) {
        push_ray(&mut v, &ray);
        v.extend([a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z]);
    }
    for &e in EXTREMES {
        let ray = Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::Z);
        for (ray, a, b, c) in [
            (ray, Vec3::new(e, 0.0, 0.0), Vec3::X, Vec3::Y),
            (ray, Vec3::ZERO, Vec3::X * e, Vec3::Y * e),
            (
                Ray::new(Vec3::new(0.25, 0.25, e), Vec3::Z),
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
            ),
            (
                Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::new(e, e, 1.0)),
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
            ),
            (ray, Vec3::ZERO, Vec3::X, Vec3::X * 2.0), // degenerate (collinear)
        ] {
            push_ray(&mut v, &ray);
            v.extend([a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z]);
        }
    }
    v
}

fn plane_inputs() -> Vec<f32> {
    let aimed = (
        vec3((-10.0_f32..10.0).boxed()),
        unit(),
        unit(),
        -10.0_f32..10.0,
        0.01_f32..100.0,
    )
        .prop_map(|(o, d, n, off, s)| (Ray::new(o, d * s), n * s, off));
    let grazing = (unit(), -1e-6_f32..1e-6).prop_map(|(n, eps)| {
        let t = n.any_orthonormal_vector();
        (Ray::new(n * 1.0, t + n * eps), n, 0.0)
    });
    let random = (random_ray(), vec3(scalar()), scalar());
    let s = prop_oneof![3 => aimed, 1 => grazing, 2 => random];
    let mut v = Vec::new();
    for (ray, n, off) in draw(s, CASES) {
        push_ray(&mut v, &ray);
        v.extend([n.x, n.y, n.z, off]);
    }
    for &e in EXTREMES {
        for (ray, n, off) in [
            (Ray::new(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y), Vec3::Y, e),
            (
                Ray::new(Vec3::new(0.0, 2.0, 0.0), -Vec3::Y),
                Vec3::new(0.0, e, 0.0),
                0.0,
            ),
            (
                Ray::new(Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, e, 0.0)),
                Vec3::Y,
                0.0,
            ),
        ] {
            push_ray(&mut v, &ray);
            v.extend([n.x, n.y, n.z, off]);
        }
    }
    v
}

/// Fails if the kernel hits anything on an easy case but the generated inputs gave (almost)
/// no hits: the comparison would then not cover the hit path.
fn assert_exercised(what: &str, hits: usize, total: usize, kernel_hits_easy_case: bool) {
    eprintln!("{what}: {hits} hits of {total} cases");
    if kernel_hits_easy_case {
        assert!(
            hits * 10 >= total,
            "{what}: only {hits} of {total} inputs hit"
        );
    }
}

#[test]
fn ray_sphere_stable_and_naive_match() {
    let input = sphere_inputs();
    let stride = RAY_F + 4;
    let total = input.len() / stride;
    let easy = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
    for (naive, what) in [(false, "wt_ray_sphere"), (true, "wt_ray_sphere_naive")] {
        let batch = c::ray_sphere(&input, naive);
        let kernel = if naive {
            whitted::ray_sphere_naive
        } else {
            whitted::ray_sphere
        };
        let hits = compare_hits(what, &input, stride, &batch, |p| {
            kernel(
                &ray_from(p),
                v3(p, RAY_F),
                p.get(RAY_F + 3).copied().unwrap_or(f32::NAN),
            )
        });
        assert_exercised(what, hits, total, kernel(&easy, Vec3::ZERO, 1.0).is_some());
    }
}

#[test]
fn ray_triangle_watertight_and_fast_match() {
    let input = triangle_inputs();
    let stride = RAY_F + 9;
    let total = input.len() / stride;
    let easy = Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::Z);
    for (fast, what) in [(false, "wt_ray_triangle"), (true, "wt_ray_triangle_fast")] {
        let batch = c::ray_triangle(&input, fast);
        let kernel = if fast {
            whitted::ray_triangle_fast
        } else {
            whitted::ray_triangle
        };
        let hits = compare_hits(what, &input, stride, &batch, |p| {
            kernel(
                &ray_from(p),
                v3(p, RAY_F),
                v3(p, RAY_F + 3),
                v3(p, RAY_F + 6),
            )
        });
        assert_exercised(
            what,
            hits,
            total,
            kernel(&easy, Vec3::ZERO, Vec3::X, Vec3::Y).is_some(),
        );
    }
}

#[test]
fn ray_plane_matches() {
    let input = plane_inputs();
    let stride = RAY_F + 4;
    let batch = c::ray_plane(&input);
    let hits = compare_hits("wt_ray_plane", &input, stride, &batch, |p| {
        whitted::ray_plane(
            &ray_from(p),
            v3(p, RAY_F),
            p.get(RAY_F + 3).copied().unwrap_or(f32::NAN),
        )
    });
    let easy = whitted::ray_plane(&Ray::new(Vec3::Y, -Vec3::Y), Vec3::Y, 0.0).is_some();
    assert_exercised("wt_ray_plane", hits, input.len() / stride, easy);
}

/// d (towards the surface), n, n1, n2: random, grazing and at the critical angle ± 3 ulp.
fn refraction_inputs() -> Vec<[f32; 8]> {
    let random = (
        prop_oneof![3 => unit(), 1 => vec3(scalar())],
        unit(),
        index(),
        index(),
    )
        .prop_map(|(d, n, n1, n2)| (d, n, n1, n2));
    let grazing = (unit(), -1e-6_f32..1e-6, index(), index()).prop_map(|(n, eps, n1, n2)| {
        (
            (n.any_orthonormal_vector() - n * eps).normalize(),
            n,
            n1,
            n2,
        )
    });
    let s = prop_oneof![3 => random, 1 => grazing];
    let mut out: Vec<[f32; 8]> = draw(s, CASES)
        .into_iter()
        .map(|(d, n, n1, n2)| [d.x, d.y, d.z, n.x, n.y, n.z, n1, n2])
        .collect();
    for (cos, n1, n2) in near_critical_cosines() {
        let sin = (1.0 - f64::from(cos) * f64::from(cos)).max(0.0).sqrt() as f32;
        out.push([sin, -cos, 0.0, 0.0, 1.0, 0.0, n1, n2]);
        out.push([sin, cos, 0.0, 0.0, 1.0, 0.0, n1, n2]); // d.n > 0: the normal is flipped
    }
    for &e in EXTREMES {
        out.push([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, e, 1.5]);
        out.push([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 1.5, e]);
        out.push([e, -1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.5]);
        out.push([0.0, -1.0, 0.0, e, 1.0, 0.0, 1.0, 1.5]);
    }
    out
}

#[test]
fn reflect_and_refract_match() {
    let input = refraction_inputs();
    let flat: Vec<f32> = input.iter().flatten().copied().collect();

    let refl_in: Vec<f32> = input
        .iter()
        .flat_map(|r| r.get(..6).unwrap_or(&[]).to_vec())
        .collect();
    let refl = c::reflect(&refl_in);
    let mut m = Mismatches::default();
    for (i, r) in refl_in.chunks_exact(6).enumerate() {
        let want = whitted::reflect(v3(r, 0), v3(r, 3));
        m.check("wt_reflect", r, refl.record(i, 3), &want.to_array());
    }
    m.finish("wt_reflect");

    let refr = c::refract(&flat);
    let sentinel = [f32::from_bits(SENTINEL_BITS); 3];
    let mut m = Mismatches::default();
    let mut some = 0;
    for (i, r) in flat.chunks_exact(8).enumerate() {
        let (n1, n2) = (
            r.get(6).copied().unwrap_or(f32::NAN),
            r.get(7).copied().unwrap_or(f32::NAN),
        );
        let want = whitted::refract(v3(r, 0), v3(r, 3), n1, n2);
        m.check_found(
            "wt_refract",
            r,
            refr.found.get(i).copied().unwrap_or(false),
            want.is_some(),
        );
        m.check(
            "wt_refract",
            r,
            refr.record(i, 3),
            &want.map_or(sentinel, |t| t.to_array()),
        );
        some += usize::from(want.is_some());
    }
    m.finish("wt_refract");
    let easy = whitted::refract(-Vec3::Y, Vec3::Y, 1.0, 1.5).is_some();
    assert_exercised("wt_refract", some, flat.len() / 8, easy);
}

#[test]
fn critical_angle_matches() {
    let mut pairs = draw((index(), index()), CASES);
    for &e in EXTREMES {
        pairs.extend([(e, 1.0), (1.5, e), (e, e)]);
    }
    pairs.extend(
        near_critical_cosines()
            .into_iter()
            .map(|(_, n1, n2)| (n1, n2)),
    );
    let flat: Vec<f32> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
    let batch = c::critical_angle(&flat);
    let sentinel = f32::from_bits(SENTINEL_BITS);
    let mut m = Mismatches::default();
    for (i, &(n1, n2)) in pairs.iter().enumerate() {
        let want = whitted::critical_angle(n1, n2);
        let found = batch.found.get(i).copied().unwrap_or(false);
        m.check_found("wt_critical_angle", &[n1, n2], found, want.is_some());
        m.check(
            "wt_critical_angle",
            &[n1, n2],
            batch.record(i, 1),
            &[want.unwrap_or(sentinel)],
        );
    }
    m.finish("wt_critical_angle");
}

#[test]
fn dielectric_fresnel_and_schlick_match() {
    let mut cases = draw((cosine(), index(), index()), CASES);
    cases.extend(near_critical_cosines());
    for &e in EXTREMES {
        cases.extend([(e, 1.0, 1.5), (e, 1.5, 1.0), (0.5, e, 1.5), (0.5, 1.5, e)]);
    }
    let flat: Vec<f32> = cases.iter().flat_map(|&(c, a, b)| [c, a, b]).collect();
    let batch = c::dielectric(&flat);
    let mut m = Mismatches::default();
    for (i, &(cos, n1, n2)) in cases.iter().enumerate() {
        let sp = whitted::fresnel_dielectric_sp(cos, n1, n2);
        let full = WtFresnelDielectric::from(sp);
        let want = [
            whitted::fresnel_dielectric(cos, n1, n2),
            sp.rs,
            sp.rp,
            full.rs,
            full.rp,
            full.cos_t,
            whitted::schlick(cos, n1, n2),
        ];
        m.check(
            "wt_fresnel/_sp/_dielectric_sp/wt_schlick",
            &[cos, n1, n2],
            batch.record(i, 7),
            &want,
        );
    }
    m.finish("dielectric Fresnel");
}

#[test]
fn conductor_fresnel_matches() {
    let positive = || prop_oneof![3 => 0.01_f32..10.0, 1 => scalar()].boxed();
    let mut cases = draw((cosine(), vec3(positive()), vec3(positive())), CASES);
    for &e in EXTREMES {
        let (eta, k) = (Vec3::new(0.2, 0.9, 1.1), Vec3::new(3.9, 2.4, 2.3));
        cases.extend([
            (e, eta, k),
            (0.5, Vec3::splat(e), k),
            (0.5, eta, Vec3::splat(e)),
        ]);
    }
    let flat: Vec<f32> = cases
        .iter()
        .flat_map(|(c, e, k)| [*c, e.x, e.y, e.z, k.x, k.y, k.z])
        .collect();
    let batch = c::conductor(&flat);
    let mut m = Mismatches::default();
    for (i, r) in flat.chunks_exact(7).enumerate() {
        let want =
            whitted::fresnel_conductor(r.first().copied().unwrap_or(f32::NAN), v3(r, 1), v3(r, 4));
        m.check(
            "wt_fresnel_conductor",
            r,
            batch.record(i, 3),
            &want.to_array(),
        );
    }
    m.finish("wt_fresnel_conductor");
}

#[test]
fn beer_matches() {
    let mut cases = draw(
        (
            vec3(prop_oneof![3 => 0.0_f32..10.0, 1 => scalar()].boxed()),
            scalar(),
        ),
        CASES,
    );
    for &e in EXTREMES {
        cases.extend([(Vec3::splat(e), 1.0), (Vec3::new(0.1, 0.5, 2.0), e)]);
    }
    let flat: Vec<f32> = cases
        .iter()
        .flat_map(|(s, d)| [s.x, s.y, s.z, *d])
        .collect();
    let batch = c::beer(&flat);
    let mut m = Mismatches::default();
    for (i, r) in flat.chunks_exact(4).enumerate() {
        let want = whitted::beer(v3(r, 0), r.get(3).copied().unwrap_or(f32::NAN));
        m.check("wt_beer", r, batch.record(i, 3), &want.to_array());
    }
    m.finish("wt_beer");
}

#[test]
fn null_pointers_give_false_from_c() {
    let failed = c::null_pointer_checks();
    assert_eq!(
        failed, 0,
        "NULL-pointer checks failed in C, bit mask {failed:#b}"
    );
}

#[test]
fn null_pointers_give_false_from_rust() {
    use core::ptr::{null, null_mut};
    use whitted::capi::*;
    let v = |x, y, z| WtVec3 { x, y, z };
    let ray = WtRay {
        origin: v(0.25, 0.25, -2.0),
        dir: v(0.0, 0.0, 1.0),
        t_min: 0.0,
        t_max: 100.0,
    };
    let (a, b, c) = (v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0));
    let sentinel = f32::from_bits(SENTINEL_BITS);
    let untouched = WtHit {
        t: sentinel,
        ..WtHit::default()
    };
    let mut hit = untouched;
    // SAFETY: every pointer is NULL or points to a live local.
    unsafe {
        assert!(!wt_ray_sphere(null(), a, 1.0, &mut hit));
        assert!(!wt_ray_sphere(&ray, a, 1.0, null_mut()));
        assert!(!wt_ray_sphere_naive(null(), a, 1.0, &mut hit));
        assert!(!wt_ray_triangle(null(), a, b, c, &mut hit));
        assert!(!wt_ray_triangle(&ray, a, b, c, null_mut()));
        assert!(!wt_ray_triangle_fast(null(), a, b, c, &mut hit));
        assert!(!wt_ray_triangle_fast(&ray, a, b, c, null_mut()));
        assert!(!wt_ray_plane(null(), v(0.0, 0.0, 1.0), 0.0, &mut hit));
        assert!(!wt_ray_plane(&ray, v(0.0, 0.0, 1.0), 0.0, null_mut()));
        assert!(!wt_refract(
            v(0.0, -1.0, 0.0),
            v(0.0, 1.0, 0.0),
            1.0,
            1.5,
            null_mut()
        ));
        assert!(!wt_critical_angle(1.5, 1.0, null_mut()));
        wt_fresnel_sp(0.5, 1.0, 1.5, null_mut(), null_mut());
    }
    assert_eq!(
        hit.t.to_bits(),
        untouched.t.to_bits(),
        "a NULL ray wrote the hit"
    );
    assert_eq!(Hit::from(hit).point, Vec3::ZERO);
}

#[test]
fn layout_and_version_agree_between_c_and_rust() {
    use core::mem::{offset_of, size_of};
    let rust = [
        size_of::<WtVec3>(),
        offset_of!(WtVec3, z),
        size_of::<WtRay>(),
        offset_of!(WtRay, dir),
        offset_of!(WtRay, t_min),
        offset_of!(WtRay, t_max),
        size_of::<WtHit>(),
        offset_of!(WtHit, point),
        offset_of!(WtHit, normal),
        offset_of!(WtHit, u),
        offset_of!(WtHit, v),
        size_of::<WtFresnelDielectric>(),
        size_of::<bool>(),
    ];
    assert_eq!(c::c_layout(), rust);
    // SAFETY: wt_version returns a static NUL-terminated string.
    let rust_version = unsafe { core::ffi::CStr::from_ptr(whitted::capi::wt_version()) };
    assert_eq!(c::c_version(), rust_version.to_str().unwrap_or("not UTF-8"));
    assert!(
        c::c_version().split('.').count() == 3,
        "version {:?} is not x.y.z",
        c::c_version()
    );
}

/// The C contract on bad input, observed from C: no hit and the output untouched (or NaN for
/// the scalar functions), never a crash.
#[test]
fn bad_input_gives_false_or_nan_from_c() {
    let good = Ray::new(Vec3::new(0.25, 0.25, -5.0), Vec3::Z);
    let bad_rays = [
        Ray::new(Vec3::new(f32::NAN, 0.0, -5.0), Vec3::Z),
        Ray::new(Vec3::new(0.0, f32::INFINITY, -5.0), Vec3::Z),
        Ray::new(Vec3::new(0.25, 0.25, -5.0), Vec3::new(0.0, 0.0, f32::NAN)),
        Ray::new(
            Vec3::new(0.25, 0.25, -5.0),
            Vec3::new(0.0, 0.0, f32::INFINITY),
        ),
        Ray::new(Vec3::new(0.25, 0.25, -5.0), Vec3::ZERO),
        Ray::new(Vec3::new(0.25, 0.25, -5.0), Vec3::new(-0.0, 0.0, -0.0)),
        Ray::segment(Vec3::new(0.25, 0.25, -5.0), Vec3::Z, f32::NAN, 10.0),
        Ray::segment(Vec3::new(0.25, 0.25, -5.0), Vec3::Z, 0.0, f32::NAN),
    ];
    let untouched = |b: &c::Batch, what: &str| {
        assert!(
            b.found.iter().all(|f| !f),
            "{what}: bad input gave a hit: {:?}",
            b.found
        );
        assert!(
            b.out.iter().all(|x| x.to_bits() == SENTINEL_BITS),
            "{what}: output written"
        );
    };

    let mut spheres = Vec::new();
    for r in &bad_rays {
        push_ray(&mut spheres, r);
        spheres.extend([0.0, 0.0, 0.0, 1.0]);
    }
    for (c, r) in [
        (Vec3::ZERO, 0.0),
        (Vec3::ZERO, -1.0),
        (Vec3::ZERO, -0.0),
        (Vec3::ZERO, f32::NAN),
        (Vec3::ZERO, f32::INFINITY),
        (Vec3::new(f32::NAN, 0.0, 0.0), 1.0),
        (Vec3::new(0.0, 0.0, f32::NEG_INFINITY), 1.0),
    ] {
        push_ray(&mut spheres, &good);
        spheres.extend([c.x, c.y, c.z, r]);
    }
    untouched(&c::ray_sphere(&spheres, false), "wt_ray_sphere");
    untouched(&c::ray_sphere(&spheres, true), "wt_ray_sphere_naive");

    let mut tris = Vec::new();
    let (a, b, cc) = (
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    );
    for r in &bad_rays {
        push_ray(&mut tris, r);
        tris.extend([a.x, a.y, a.z, b.x, b.y, b.z, cc.x, cc.y, cc.z]);
    }
    for (a, b, cc) in [
        (a, a, cc),                                  // two equal vertices
        (a, b, (a + b) * 0.5),                       // collinear
        (Vec3::new(f32::NAN, 0.0, 0.0), b, cc),      // NaN vertex
        (a, Vec3::new(0.0, f32::INFINITY, 0.0), cc), // infinite vertex
    ] {
        push_ray(&mut tris, &good);
        tris.extend([a.x, a.y, a.z, b.x, b.y, b.z, cc.x, cc.y, cc.z]);
    }
    untouched(&c::ray_triangle(&tris, false), "wt_ray_triangle");
    untouched(&c::ray_triangle(&tris, true), "wt_ray_triangle_fast");

    let mut planes = Vec::new();
    for r in &bad_rays {
        push_ray(&mut planes, r);
        planes.extend([0.0, 0.0, 1.0, 0.0]);
    }
    for (n, off) in [
        (Vec3::ZERO, 0.0),
        (Vec3::new(0.0, 0.0, f32::NAN), 0.0),
        (Vec3::Z, f32::NAN),
        (Vec3::Z, f32::INFINITY),
    ] {
        push_ray(&mut planes, &good);
        planes.extend([n.x, n.y, n.z, off]);
    }
    untouched(&c::ray_plane(&planes), "wt_ray_plane");

    let bad_index = [0.0, -0.0, -1.5, f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
    let mut refr = Vec::new();
    for &e in &bad_index {
        refr.extend([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, e, 1.5]);
        refr.extend([0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 1.5, e]);
    }
    refr.extend([f32::NAN, -1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.5]);
    refr.extend([0.0, f32::NEG_INFINITY, 0.0, 0.0, 1.0, 0.0, 1.0, 1.5]);
    refr.extend([0.0, -1.0, 0.0, 0.0, f32::NAN, 0.0, 1.0, 1.5]);
    refr.extend([0.8, -0.6, 0.0, 0.0, 1.0, 0.0, 1.5, 1.0]); // total internal reflection
    untouched(&c::refract(&refr), "wt_refract");

    let mut crit = vec![1.0, 1.5, 1.5, 1.5, 1.0, 1.0];
    for &e in &bad_index {
        crit.extend([e, 1.0, 1.5, e]);
    }
    untouched(&c::critical_angle(&crit), "wt_critical_angle");

    let mut diel = Vec::new();
    for &e in &bad_index {
        diel.extend([0.5, e, 1.5, 0.5, 1.5, e]);
    }
    diel.extend([f32::NAN, 1.0, 1.5, f32::NAN, 1.5, 1.0]);
    let d = c::dielectric(&diel);
    for (i, rec) in diel.chunks_exact(3).enumerate() {
        let o = d.record(i, 7);
        // wt_fresnel, wt_fresnel_sp's rs and rp, and wt_schlick must be NaN (not the sentinel).
        for k in [0, 1, 2, 6] {
            let x = o.get(k).copied().unwrap_or(0.0);
            assert!(
                x.is_nan() && x.to_bits() != SENTINEL_BITS,
                "dielectric {rec:?}: out[{k}] = {x}"
            );
        }
    }

    let eta = [0.2, 0.9, 1.1];
    let k = [3.9, 2.4, 2.3];
    let mut cond = Vec::new();
    cond.extend([f32::NAN]);
    cond.extend(eta);
    cond.extend(k);
    cond.extend([0.5, f32::NAN, 0.9, 1.1]);
    cond.extend(k);
    cond.extend([0.5]);
    cond.extend(eta);
    cond.extend([f32::INFINITY, 2.4, 2.3]);
    let co = c::conductor(&cond);
    assert!(
        co.record(0, 3).iter().all(|x| x.is_nan()),
        "conductor NaN cos: {:?}",
        co.record(0, 3)
    );
    assert!(
        co.record(1, 3).first().is_some_and(|x| x.is_nan()),
        "conductor NaN eta: {:?}",
        co.record(1, 3)
    );
    assert!(
        co.record(2, 3).first().is_some_and(|x| x.is_nan()),
        "conductor inf k: {:?}",
        co.record(2, 3)
    );

    let be = c::beer(&[f32::NAN, 0.5, 1.0, 1.0, 0.1, 0.5, 1.0, f32::NAN]);
    assert!(
        be.record(0, 3).first().is_some_and(|x| x.is_nan()),
        "beer NaN sigma: {:?}",
        be.record(0, 3)
    );
    assert!(
        be.record(1, 3).iter().all(|x| x.is_nan()),
        "beer NaN distance: {:?}",
        be.record(1, 3)
    );
}
