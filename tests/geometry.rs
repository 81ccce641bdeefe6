//! Intersections against an f64 reference, at the extremes: scaled scenes (1e±30), spheres up
//! to 1e6 radii away (stable vs naive, misses counted), inside origins, tangent rays, tiny and
//! degenerate triangles, axis-aligned and -0.0 directions, NaN/inf input, open-interval
//! boundaries, ray-origin offsets, and regression values pinned by bit pattern.
//!
//! Run with `cargo test --release --test geometry -- --nocapture` to see the measured tables.

mod common;

use common::cases::{
    d, f, far_sphere_case, ref_sphere, ref_triangle, triangle_case, unit_dvec, TriangleCase,
};
use common::rng;
use glam::DVec3;
use rand::RngExt;
use whitted::{
    offset_along_normal, offset_ray_origin, ray_plane, ray_sphere, ray_sphere_naive, ray_triangle,
    ray_triangle_fast, ray_triangle_pre, Hit, Ray, Vec3, WatertightRay,
};

const EPS: f64 = f32::EPSILON as f64;

// ---------------------------------------------------------------------------------------------
// Spheres.

#[derive(Default, Debug)]
struct Tally {
    rays: usize,
    misses: usize,
    wrong: usize,
    max_t_err: f64,
    max_p_err: f64,
}

/// Compare a hit to the reference. Errors are normalised: t by eps*(|o-c|+r)/|d|, the point by
/// eps*(|o-c|+r+|c|), i.e. in units of the unavoidable f32 rounding of the inputs.
fn tally(tl: &mut Tally, ray: &Ray, c: Vec3, r: f32, hit: Option<Hit>, bound: f64) {
    let Some((t_ref, p_ref)) = ref_sphere(ray, c, r) else {
        return;
    };
    tl.rays += 1;
    let Some(hit) = hit else {
        tl.misses += 1;
        return;
    };
    let fl = (d(ray.origin) - d(c)).length() + r as f64;
    let t_err = (hit.t as f64 - t_ref).abs() / (EPS * fl / d(ray.dir).length());
    let p_err = (d(hit.point) - p_ref).length() / (EPS * (fl + d(c).length()));
    tl.max_t_err = tl.max_t_err.max(t_err);
    tl.max_p_err = tl.max_p_err.max(p_err);
    if t_err > bound || p_err > bound {
        tl.wrong += 1;
    }
}

/// The bound (in units of eps * scale) beyond which a hit counts as "badly wrong".
const SPHERE_BOUND: f64 = 16.0;

#[test]
fn far_spheres_stable_never_misses_naive_is_counted() {
    let mut rng = rng(0x5EED_0001);
    println!("sphere at distance/radius: stable vs naive over 2000 rays each");
    println!("dist/r   stable miss wrong max_t_err max_p_err | naive miss wrong max_p_err");
    let mut naive_bad = Vec::new();
    for dist in [1e3, 1e4, 1e5, 1e6] {
        let (mut st, mut nv) = (Tally::default(), Tally::default());
        for i in 0..2000 {
            let scale = [1e-3, 1.0, 1e3][i % 3];
            let (ray, c, r) = far_sphere_case(&mut rng, scale, dist);
            tally(&mut st, &ray, c, r, ray_sphere(&ray, c, r), SPHERE_BOUND);
            tally(
                &mut nv,
                &ray,
                c,
                r,
                ray_sphere_naive(&ray, c, r),
                SPHERE_BOUND,
            );
        }
        println!(
            "{dist:7.0e}  {:4} {:5} {:9.2} {:9.2} | {:10} {:5} {:9.3e}",
            st.misses, st.wrong, st.max_t_err, st.max_p_err, nv.misses, nv.wrong, nv.max_p_err
        );
        assert!(st.rays > 1900, "reference hits {}", st.rays);
        assert_eq!(st.misses, 0, "stable missed at {dist:e}");
        assert_eq!(st.wrong, 0, "stable badly wrong at {dist:e}: {st:?}");
        naive_bad.push(nv.misses + nv.wrong);
    }
    // The contrast is real: the naive form is badly wrong or misses at every distance.
    assert!(naive_bad.iter().all(|&n| n > 100), "{naive_bad:?}");
}

#[test]
fn sphere_sweep_over_scaled_scenes() {
    let mut rng = rng(0x5EED_0002);
    println!("scaled scenes: stable vs naive, 1000 rays each from 3..30 radii");
    for scale in [1e-30, 1e-20, 1e-10, 1e-3, 1.0, 1e3, 1e10, 1e20, 1e30] {
        let (mut st, mut nv) = (Tally::default(), Tally::default());
        for _ in 0..1000 {
            let dist = rng.random_range(3.0..30.0);
            let (ray, c, r) = far_sphere_case(&mut rng, scale, dist);
            tally(&mut st, &ray, c, r, ray_sphere(&ray, c, r), SPHERE_BOUND);
            tally(
                &mut nv,
                &ray,
                c,
                r,
                ray_sphere_naive(&ray, c, r),
                SPHERE_BOUND,
            );
        }
        println!(
            "scale {scale:6.0e}: stable miss {} wrong {} max_t_err {:.2} max_p_err {:.2} | naive miss {} wrong {}",
            st.misses, st.wrong, st.max_t_err, st.max_p_err, nv.misses, nv.wrong
        );
        assert!(st.rays > 950);
        assert_eq!((st.misses, st.wrong), (0, 0), "scale {scale:e}: {st:?}");
        if (1e-3..=1e3).contains(&scale) {
            assert_eq!(nv.misses, 0, "naive at scale {scale:e}: {nv:?}");
        }
    }
}

#[test]
fn sphere_from_inside_takes_the_far_root() {
    let mut rng = rng(0x5EED_0003);
    for _ in 0..2000 {
        let r = rng.random_range(0.1..100.0);
        let c = DVec3::new(
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
        );
        let o = c + unit_dvec(&mut rng) * (r * rng.random_range(0.0..0.95));
        let dir = unit_dvec(&mut rng) * rng.random_range(0.01..100.0);
        let ray = Ray::new(f(o), f(dir));
        let (c, r) = (f(c), r as f32);
        let (t_ref, _) = ref_sphere(&ray, c, r).expect("an inside origin always hits");
        for hit in [ray_sphere(&ray, c, r), ray_sphere_naive(&ray, c, r)] {
            let hit = hit.expect("hit from inside");
            assert!(hit.t > 0.0);
            assert!(
                (hit.t as f64 - t_ref).abs() <= 64.0 * EPS * t_ref.abs().max(1.0),
                "{hit:?} {t_ref}"
            );
            // The normal points outward, along the ray: we are leaving the sphere.
            assert!(hit.normal.dot(ray.dir) > 0.0);
            assert!((hit.normal.length() - 1.0).abs() <= 2.0 * f32::EPSILON);
            let rad = (d(hit.point) - d(c)).length();
            assert!((rad - r as f64).abs() <= 4.0 * EPS * (r as f64 + d(c).length()));
        }
    }
}

#[test]
fn sphere_tangent_rays() {
    // Exactly tangent (discriminant exactly 0): one hit at the touching point.
    let ray = Ray::new(Vec3::new(-10.0, 1.0, 0.0), Vec3::X);
    let hit = ray_sphere(&ray, Vec3::ZERO, 1.0).expect("tangent hit");
    assert_eq!(hit.t, 10.0);
    assert_eq!(hit.point, Vec3::Y);
    assert_eq!(hit.normal, Vec3::Y);
    // One ulp outside: a miss. One ulp inside: two nearby roots, the near one.
    let out = Ray::new(
        Vec3::new(-10.0, f32::from_bits(1.0f32.to_bits() + 1), 0.0),
        Vec3::X,
    );
    assert!(ray_sphere(&out, Vec3::ZERO, 1.0).is_none());
    let inn = Ray::new(
        Vec3::new(-10.0, f32::from_bits(1.0f32.to_bits() - 1), 0.0),
        Vec3::X,
    );
    let hit = ray_sphere(&inn, Vec3::ZERO, 1.0).expect("grazing hit");
    assert!(hit.t < 10.0 && hit.t > 9.999);
    // Tangent from a far, scaled scene: still exactly tangent after the power-of-two scaling.
    let s = 1e30f32;
    let ray = Ray::new(Vec3::new(-10.0 * s, s, 0.0), Vec3::X * s);
    let hit = ray_sphere(&ray, Vec3::ZERO, s).expect("scaled tangent hit");
    assert_eq!(hit.normal, Vec3::Y);
    assert!((hit.t - 10.0).abs() <= 1e-5);
}

#[test]
fn sphere_interval_is_open() {
    let ray = |t_min, t_max| Ray::segment(Vec3::new(0.0, 0.0, -3.0), Vec3::Z, t_min, t_max);
    let (c, r) = (Vec3::ZERO, 1.0);
    for sphere in [ray_sphere, ray_sphere_naive] {
        assert_eq!(sphere(&ray(0.0, 10.0), c, r).unwrap().t, 2.0);
        // t_max == near root: excluded; just above: included.
        assert!(sphere(&ray(0.0, 2.0), c, r).is_none());
        assert_eq!(sphere(&ray(0.0, 2.0f32.next_up()), c, r).unwrap().t, 2.0);
        // t_min == near root: the far root.
        assert_eq!(sphere(&ray(2.0, 10.0), c, r).unwrap().t, 4.0);
        assert_eq!(sphere(&ray(2.0f32.next_down(), 10.0), c, r).unwrap().t, 2.0);
        // Both roots outside / empty or reversed interval.
        assert!(sphere(&ray(4.0, 10.0), c, r).is_none());
        assert!(sphere(&ray(5.0, 1.0), c, r).is_none());
        assert!(sphere(&ray(-10.0, -1.0), c, r).is_none());
        // Negative interval allowed: the sphere behind the origin.
        let back = Ray::segment(Vec3::new(0.0, 0.0, 3.0), Vec3::Z, -10.0, 0.0);
        assert_eq!(sphere(&back, c, r).unwrap().t, -4.0);
        let back = Ray::segment(Vec3::new(0.0, 0.0, 3.0), Vec3::Z, -3.0, 0.0);
        assert_eq!(sphere(&back, c, r).unwrap().t, -2.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Triangles.

#[derive(Default, Debug)]
struct TriTally {
    rays: usize,
    misses: usize,
    max_t_err: f64,
    max_uv_err: f64,
    max_p_err: f64,
}

fn tri_tally(tl: &mut TriTally, ray: &Ray, a: Vec3, b: Vec3, c: Vec3, cos: f64, hit: Option<Hit>) {
    let Some((t_ref, u_ref, v_ref)) = ref_triangle(ray, a, b, c) else {
        return;
    };
    tl.rays += 1;
    let Some(hit) = hit else {
        tl.misses += 1;
        return;
    };
    let scale = d(a).length() + d(b).length() + d(c).length() + d(ray.origin).length();
    // t: relative error over the conditioning 1/cos; u, v: absolute; point: over the scale.
    let t_err = (hit.t as f64 - t_ref).abs() / t_ref / (EPS / cos);
    let uv_err = (hit.u as f64 - u_ref)
        .abs()
        .max((hit.v as f64 - v_ref).abs())
        / EPS;
    let p_ref = d(ray.origin) + d(ray.dir) * t_ref;
    let p_err = (d(hit.point) - p_ref).length() / (EPS * scale / cos);
    tl.max_t_err = tl.max_t_err.max(t_err);
    tl.max_uv_err = tl.max_uv_err.max(uv_err);
    tl.max_p_err = tl.max_p_err.max(p_err);
    let n_ref = (d(b) - d(a)).cross(d(c) - d(a)).normalize();
    assert!((d(hit.normal) - n_ref).length() < 1e-5, "{hit:?} {n_ref}");
}

#[test]
fn triangle_sweep_over_scaled_scenes() {
    let mut rng = rng(0x5EED_0010);
    println!("triangles, 2000 rays per scale; errors in units of eps (t: relative/cos, uv: absolute, point: of scale/cos)");
    for scale in [1e-30, 1e-20, 1e-12, 1e-3, 1.0, 1e3, 1e12, 1e20, 1e30] {
        let (mut wt, mut mt) = (TriTally::default(), TriTally::default());
        for _ in 0..2000 {
            let TriangleCase {
                ray,
                tri: [a, b, c],
                cos,
                ..
            } = triangle_case(&mut rng, scale, 0.05, 0.9);
            tri_tally(&mut wt, &ray, a, b, c, cos, ray_triangle(&ray, a, b, c));
            tri_tally(
                &mut mt,
                &ray,
                a,
                b,
                c,
                cos,
                ray_triangle_fast(&ray, a, b, c),
            );
        }
        println!(
            "scale {scale:6.0e}: watertight miss {} t {:.1} uv {:.1} p {:.1} | MT miss {} t {:.1} uv {:.1} p {:.1}",
            wt.misses, wt.max_t_err, wt.max_uv_err, wt.max_p_err, mt.misses, mt.max_t_err, mt.max_uv_err, mt.max_p_err
        );
        assert!(wt.rays > 1900, "{wt:?}");
        assert_eq!(wt.misses, 0, "watertight missed at scale {scale:e}");
        assert!(wt.max_t_err < 64.0 && wt.max_p_err < 64.0, "{wt:?}");
        assert!(wt.max_uv_err < 1024.0, "{wt:?}");
        if (1e-3..=1e3).contains(&scale) {
            assert_eq!(mt.misses, 0, "MT at scale {scale:e}");
            assert!(mt.max_t_err < 64.0 && mt.max_p_err < 64.0, "{mt:?}");
        }
    }
}

/// A triangle 1e-8 across: no determinant cut-off, so both tests hit it. The watertight test
/// works on `vertex - origin`, so the origin must be near enough for 1e-8 to be resolved there
/// (ulp(|v - o|) well below 1e-8); from farther away the f32 ray itself cannot be aimed at it.
#[test]
fn tiny_triangle_is_hit_by_both_tests() {
    let mut rng = rng(0x5EED_0013);
    let mut n = 0;
    for base in [
        Vec3::ZERO,
        Vec3::new(1e-3, -2e-3, 5e-4),
        Vec3::new(-3e-2, 1e-2, 2e-2),
    ] {
        let s = 1e-8f32;
        let (a, b, c) = (
            base,
            base + Vec3::new(s, 0.0, 0.0),
            base + Vec3::new(0.0, s, s * 0.5),
        );
        assert_ne!(a, b);
        assert_ne!(a, c);
        for _ in 0..200 {
            let (u, v) = (rng.random_range(0.1..0.8), rng.random_range(0.1..0.8));
            if u + v > 0.9 {
                continue;
            }
            let target = d(a) * (1.0 - u - v) + d(b) * u + d(c) * v;
            let o = target + unit_dvec(&mut rng) * rng.random_range(1e-7..1e-5);
            let ray = Ray::new(f(o), f(target - o));
            let Some((t_ref, u_ref, v_ref)) = ref_triangle(&ray, a, b, c) else {
                continue;
            };
            n += 1;
            for (name, hit) in [
                ("wt", ray_triangle(&ray, a, b, c)),
                ("mt", ray_triangle_fast(&ray, a, b, c)),
            ] {
                let hit =
                    hit.unwrap_or_else(|| panic!("{name}: a triangle 1e-8 across must be hit"));
                assert!(
                    (hit.t as f64 - t_ref).abs() <= 1e-3 * t_ref,
                    "{name} {hit:?} {t_ref}"
                );
                assert!(
                    (hit.u as f64 - u_ref).abs() < 0.05 && (hit.v as f64 - v_ref).abs() < 0.05,
                    "{name}"
                );
            }
        }
    }
    assert!(n > 200, "{n}");
}

#[test]
fn exactly_degenerate_triangles_are_rejected() {
    let a = Vec3::new(0.1, 0.2, 0.3);
    let b = Vec3::new(0.5, -0.25, 0.75);
    let cases = [
        (a, a, b),
        (a, b, b),
        (a, b, a),
        (a, a, a),
        // Collinear with exactly representable points: a, a + e, a + 2e.
        (
            Vec3::ZERO,
            Vec3::new(0.25, 0.5, 1.0),
            Vec3::new(0.5, 1.0, 2.0),
        ),
        (
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(4.0, 4.0, 0.0),
        ),
    ];
    let mut rng = rng(0x5EED_0011);
    for (a, b, c) in cases {
        for _ in 0..500 {
            let target =
                d(a) * rng.random::<f64>() + d(b) * rng.random::<f64>() * 0.5 + d(c) * 0.25;
            let o = target + unit_dvec(&mut rng) * 3.0;
            let ray = Ray::new(f(o), f(target - o));
            assert_eq!(ray_triangle(&ray, a, b, c), None, "{a} {b} {c}");
            assert_eq!(ray_triangle_fast(&ray, a, b, c), None, "{a} {b} {c}");
        }
    }
}

#[test]
fn axis_aligned_and_negative_zero_directions() {
    let (z, nz) = (0.0f32, -0.0f32);
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            for (p, q) in [(z, z), (nz, z), (z, nz), (nz, nz)] {
                let comp = |main: f32, p: f32, q: f32| match axis {
                    0 => Vec3::new(main, p, q),
                    1 => Vec3::new(q, main, p),
                    _ => Vec3::new(p, q, main),
                };
                let dir = comp(sign, p, q);
                // A triangle in the plane main = 0 around the origin's (0.25, 0.25) projection.
                let a = comp(0.0, -1.0, -1.0);
                let b = comp(0.0, 2.0, -1.0);
                let c = comp(0.0, -1.0, 2.0);
                let o = comp(-2.0 * sign, 0.25, 0.25);
                let ray = Ray::new(o, dir);
                for (name, hit) in [
                    ("wt", ray_triangle(&ray, a, b, c)),
                    ("mt", ray_triangle_fast(&ray, a, b, c)),
                ] {
                    let hit = hit.unwrap_or_else(|| panic!("{name} axis {axis} dir {dir:?}"));
                    assert_eq!(hit.t, 2.0, "{name} {dir:?}");
                    assert!(
                        hit.point.abs_diff_eq(comp(0.0, 0.25, 0.25), 1e-7),
                        "{name} {dir:?}"
                    );
                    assert!((hit.u - 5.0 / 12.0).abs() < 1e-6 && (hit.v - 5.0 / 12.0).abs() < 1e-6);
                }
                // Also aimed exactly at a vertex and an edge midpoint: the watertight test hits.
                for target in [b, (a + c) * 0.5] {
                    let ray = Ray::new(target - dir * 3.0, dir);
                    assert!(
                        ray_triangle(&ray, a, b, c).is_some(),
                        "vertex/edge {target} {dir:?}"
                    );
                }
                // Sphere and plane along the same axis.
                let s = ray_sphere(&Ray::new(comp(-5.0 * sign, 0.0, 0.0), dir), Vec3::ZERO, 1.0)
                    .unwrap();
                assert_eq!(s.t, 4.0);
                assert_eq!(s.normal, comp(-sign, 0.0, 0.0));
                let pl = ray_plane(&Ray::new(o, dir), comp(1.0, 0.0, 0.0), 0.0).unwrap();
                assert_eq!(pl.t, 2.0);
            }
        }
    }
}

#[test]
fn triangle_interval_is_open_and_both_windings_hit() {
    let (a, b, c) = (
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(2.0, -1.0, 0.0),
        Vec3::new(-1.0, 2.0, 0.0),
    );
    let ray = |t_min, t_max| Ray::segment(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z, t_min, t_max);
    for tri in [ray_triangle, ray_triangle_fast] {
        assert_eq!(tri(&ray(0.0, 3.0), a, b, c).unwrap().t, 2.0);
        assert!(tri(&ray(0.0, 2.0), a, b, c).is_none());
        assert!(tri(&ray(2.0, 3.0), a, b, c).is_none());
        assert_eq!(
            tri(&ray(2.0f32.next_down(), 2.0f32.next_up()), a, b, c)
                .unwrap()
                .t,
            2.0
        );
        // Back face: same hit, same (unflipped) geometric normal of the given winding.
        let front = tri(&ray(0.0, 3.0), a, b, c).unwrap();
        let back = tri(&ray(0.0, 3.0), a, c, b).unwrap();
        assert_eq!(front.normal, Vec3::Z);
        assert_eq!(back.normal, -Vec3::Z);
        assert_eq!((back.t, back.u, back.v), (front.t, front.v, front.u));
    }
}

#[test]
fn precomputed_ray_matches_the_one_shot_test() {
    let mut rng = rng(0x5EED_0012);
    for _ in 0..3000 {
        let TriangleCase {
            ray,
            tri: [a, b, c],
            ..
        } = triangle_case(&mut rng, 1.0, 0.05, 0.9);
        let pre = WatertightRay::new(&ray);
        assert_eq!(
            ray_triangle_pre(&pre, &ray, a, b, c),
            ray_triangle(&ray, a, b, c)
        );
        // And a random miss candidate.
        let e = f(unit_dvec(&mut rng));
        assert_eq!(
            ray_triangle_pre(&pre, &ray, a + e, b + e, c),
            ray_triangle(&ray, a + e, b + e, c)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Planes.

#[test]
fn plane_sweep_against_f64() {
    let mut rng = rng(0x5EED_0020);
    let mut max_err = 0.0f64;
    for scale in [1e-30, 1e-10, 1.0, 1e10, 1e30] {
        for _ in 0..2000 {
            let n = f(unit_dvec(&mut rng)
                * rng.random_range(1e-3..1e3)
                * if rng.random::<f64>() < 0.5 {
                    1e-20
                } else {
                    1e20
                });
            let p0 = unit_dvec(&mut rng) * scale;
            let offset = (d(n).dot(p0)) as f32;
            if !offset.is_finite() || offset == 0.0 {
                continue;
            }
            let o = f(p0 + unit_dvec(&mut rng) * scale * 3.0);
            let dir = f(unit_dvec(&mut rng) * scale);
            let ray = Ray::new(o, dir);
            let (nd, od) = (d(n), d(o));
            let denom = nd.dot(d(dir));
            let t_ref = (offset as f64 - nd.dot(od)) / denom;
            let hit = ray_plane(&ray, n, offset);
            if t_ref <= 0.0 || (denom.abs() / nd.length() / d(dir).length()) < 0.05 {
                continue;
            }
            let hit = hit.unwrap_or_else(|| panic!("{ray:?} {n} {offset}"));
            let err = (hit.t as f64 - t_ref).abs() / t_ref.abs().max(1.0) / EPS;
            assert!((d(hit.normal) - nd.normalize()).length() < 4.0 * EPS);
            max_err = max_err.max(
                (hit.t as f64 - t_ref).abs()
                    / (t_ref.abs() + d(o).length() / d(dir).length())
                    / EPS,
            );
            let _ = err;
        }
    }
    println!("plane: max |t - t_ref| / (eps (t + |o|/|d|)) = {max_err:.2}");
    assert!(max_err < 64.0);
}

#[test]
fn plane_parallel_two_sided_and_interval() {
    let n = Vec3::new(0.0, 3.0, 4.0); // |n| = 5: the plane 0.6 y + 0.8 z = 1
    let o = Vec3::new(1.0, 0.0, 0.0);
    let hit = ray_plane(&Ray::new(o, Vec3::Z), n, 5.0).unwrap();
    assert_eq!(hit.t, 1.25);
    assert_eq!(hit.normal, Vec3::new(0.0, 0.6, 0.8));
    let hit2 = ray_plane(&Ray::new(Vec3::new(1.0, 0.0, 3.0), -Vec3::Z), n, 5.0).unwrap();
    assert_eq!(hit2.t, 1.75);
    assert_eq!(hit2.normal, hit.normal); // not flipped toward the ray
                                         // Parallel (in or off the plane), open interval ends.
    assert!(ray_plane(&Ray::new(o, Vec3::new(0.0, 4.0, -3.0)), n, 5.0).is_none());
    assert!(ray_plane(&Ray::new(Vec3::new(0.0, 0.0, 1.25), Vec3::X), n, 5.0).is_none());
    assert!(ray_plane(&Ray::segment(o, Vec3::Z, 0.0, 1.25), n, 5.0).is_none());
    assert!(ray_plane(&Ray::segment(o, Vec3::Z, 1.25, 9.0), n, 5.0).is_none());
    assert!(ray_plane(&Ray::segment(o, Vec3::Z, 0.0, 1.25f32.next_up()), n, 5.0).is_some());
    assert!(ray_plane(&Ray::new(o, -Vec3::Z), n, 5.0).is_none()); // behind the origin
}

// ---------------------------------------------------------------------------------------------
// Invalid input.

#[test]
fn nan_inf_and_zero_inputs_give_none() {
    let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
    let good = Ray::new(Vec3::new(0.1, 0.2, -3.0), Vec3::Z);
    let (a, b, c) = (
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(2.0, -1.0, 0.0),
        Vec3::new(-1.0, 2.0, 0.0),
    );
    assert!(ray_sphere(&good, Vec3::ZERO, 1.0).is_some());
    assert!(ray_triangle(&good, a, b, c).is_some());
    assert!(ray_plane(&good, Vec3::Z, 0.0).is_some());
    let mut rays = vec![
        Ray::new(good.origin, Vec3::ZERO),
        Ray::new(good.origin, Vec3::splat(-0.0)),
    ];
    for x in bad {
        for k in 0..3 {
            let mut o = good.origin.to_array();
            let mut dd = good.dir.to_array();
            o[k] = x;
            dd[k] = x;
            rays.push(Ray::new(Vec3::from_array(o), good.dir));
            rays.push(Ray::new(good.origin, Vec3::from_array(dd)));
        }
    }
    rays.push(Ray::segment(good.origin, good.dir, f32::NAN, 10.0));
    rays.push(Ray::segment(good.origin, good.dir, 0.0, f32::NAN));
    for ray in &rays {
        assert!(ray_sphere(ray, Vec3::ZERO, 1.0).is_none(), "{ray:?}");
        assert!(ray_sphere_naive(ray, Vec3::ZERO, 1.0).is_none(), "{ray:?}");
        assert!(ray_triangle(ray, a, b, c).is_none(), "{ray:?}");
        assert!(ray_triangle_fast(ray, a, b, c).is_none(), "{ray:?}");
        assert!(
            ray_triangle_pre(&WatertightRay::new(ray), ray, a, b, c).is_none(),
            "{ray:?}"
        );
        assert!(ray_plane(ray, Vec3::Z, 0.0).is_none(), "{ray:?}");
    }
    for r in [0.0, -0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert!(ray_sphere(&good, Vec3::ZERO, r).is_none());
        assert!(ray_sphere_naive(&good, Vec3::ZERO, r).is_none());
    }
    for x in bad {
        let v = Vec3::new(x, 0.0, 0.0);
        assert!(ray_sphere(&good, v, 1.0).is_none());
        assert!(ray_sphere_naive(&good, v, 1.0).is_none());
        for (p, q, s) in [(v, b, c), (a, v, c), (a, b, v)] {
            assert!(ray_triangle(&good, p, q, s).is_none());
            assert!(ray_triangle_fast(&good, p, q, s).is_none());
        }
        assert!(ray_plane(&good, v + Vec3::Z, 0.0).is_none());
        assert!(ray_plane(&good, Vec3::Z, x).is_none());
    }
    assert!(ray_plane(&good, Vec3::ZERO, 0.0).is_none());
    assert!(ray_plane(&good, Vec3::splat(-0.0), 0.0).is_none());
    // Overflowing o - c: None rather than garbage.
    let huge = Ray::new(Vec3::new(f32::MAX, 0.0, 0.0), -Vec3::X);
    assert!(ray_sphere(&huge, Vec3::new(-f32::MAX, 0.0, 0.0), 1.0).is_none());
    // Extreme but valid values never panic (subnormal directions, f32::MAX radii).
    // t = 2e-38 / 1e-44 = 2e6: representable, though dir is subnormal.
    let sub = Ray::new(Vec3::new(0.0, 0.0, -3e-38), Vec3::new(0.0, 0.0, 1e-44));
    let hit = ray_sphere(&sub, Vec3::ZERO, 1e-38).expect("subnormal direction");
    assert!((hit.t as f64 - 2e-38 / 1e-44f32 as f64).abs() < 1e-5 * hit.t as f64);
    let (ta, tb, tc) = (a * 1e-38, b * 1e-38, c * 1e-38);
    assert!(ray_triangle(&sub, ta, tb, tc).is_some());
    // t too large for f32: None, not a hit at infinity.
    let sub = Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 1e-45));
    assert!(ray_sphere(&sub, Vec3::ZERO, 1.0).is_none());
    let _ = ray_sphere(&good, Vec3::ZERO, f32::MAX);
    let _ = ray_sphere_naive(&good, Vec3::ZERO, f32::MAX);
    let _ = ray_triangle_fast(&sub, a, b, c);
}

// ---------------------------------------------------------------------------------------------
// Ray-origin offsets: the secondary ray from an offset origin must not re-hit its surface.

#[test]
fn offset_origins_avoid_self_intersection() {
    let mut rng = rng(0x5EED_0030);
    println!(
        "self-intersections of secondary rays (2000 per scale), ulp offset vs eps*N (eps = 1e-4):"
    );
    for scale in [1e-3, 1.0, 1e3, 1e5, 1e7] {
        let (mut robust, mut naive, mut n) = (0, 0, 0);
        for _ in 0..2000 {
            let dist = rng.random_range(2.0..100.0);
            let (ray, c, r) = far_sphere_case(&mut rng, scale, dist);
            let Some(hit) = ray_sphere(&ray, c, r) else {
                continue;
            };
            n += 1;
            // Reflection-like ray leaving outward, and a transmitted ray going inward.
            let out_dir = f((d(hit.normal) + unit_dvec(&mut rng) * 0.99).normalize());
            let in_dir = -out_dir;
            let o_out = offset_ray_origin(hit.point, hit.normal);
            let o_in = offset_ray_origin(hit.point, -hit.normal);
            // Outward: must not hit the sphere at all (convex). Inward: the far side only.
            let rehit_out = ray_sphere(&Ray::new(o_out, out_dir), c, r).is_some();
            let rehit_in = ray_sphere(&Ray::new(o_in, in_dir), c, r)
                .is_some_and(|h| h.normal.dot(hit.normal) > 0.99);
            robust += (rehit_out || rehit_in) as usize;
            let e_out = offset_along_normal(hit.point, hit.normal, 1e-4);
            let e_in = offset_along_normal(hit.point, -hit.normal, 1e-4);
            let rehit_out = ray_sphere(&Ray::new(e_out, out_dir), c, r).is_some();
            let rehit_in = ray_sphere(&Ray::new(e_in, in_dir), c, r)
                .is_some_and(|h| h.normal.dot(hit.normal) > 0.99);
            naive += (rehit_out || rehit_in) as usize;
        }
        println!("  sphere scale {scale:6.0e}: {n} rays, ulp offset {robust}, eps*N {naive}");
        assert!(n > 1900);
        assert_eq!(
            robust, 0,
            "offset_ray_origin self-intersected at scale {scale:e}"
        );
        if scale >= 1e5 {
            assert!(naive > 0, "eps*N was expected to fail at scale {scale:e}");
        }
    }
    for scale in [1e-3, 1.0, 1e3, 1e5, 1e7] {
        let (mut robust, mut naive, mut n) = (0, 0, 0);
        for _ in 0..2000 {
            let TriangleCase {
                ray,
                tri: [a, b, c],
                ..
            } = triangle_case(&mut rng, scale, 0.05, 0.9);
            let Some(hit) = ray_triangle(&ray, a, b, c) else {
                continue;
            };
            n += 1;
            // Leave on the side the ray came from.
            let side = if hit.normal.dot(ray.dir) < 0.0 {
                hit.normal
            } else {
                -hit.normal
            };
            let dir = f((d(side) + unit_dvec(&mut rng) * 0.99).normalize());
            robust += ray_triangle(&Ray::new(offset_ray_origin(hit.point, side), dir), a, b, c)
                .is_some() as usize;
            naive += ray_triangle(
                &Ray::new(offset_along_normal(hit.point, side, 1e-4), dir),
                a,
                b,
                c,
            )
            .is_some() as usize;
        }
        println!("  triangle scale {scale:6.0e}: {n} rays, ulp offset {robust}, eps*N {naive}");
        assert!(n > 1900);
        assert_eq!(
            robust, 0,
            "offset_ray_origin self-intersected (triangle) at scale {scale:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Regressions pinned by bit pattern.

#[test]
fn regression_bits() {
    let ray = Ray::new(Vec3::new(0.3, -0.7, -5.0), Vec3::new(0.01, 0.02, 1.0));
    let s = ray_sphere(&ray, Vec3::new(0.1, 0.2, 0.3), 1.5).unwrap();
    let n = ray_sphere_naive(&ray, Vec3::new(0.1, 0.2, 0.3), 1.5).unwrap();
    let (a, b, c) = (
        Vec3::new(-1.0, -1.1, 0.2),
        Vec3::new(1.3, -0.9, 0.1),
        Vec3::new(0.1, 1.7, -0.3),
    );
    let w = ray_triangle(&ray, a, b, c).unwrap();
    let m = ray_triangle_fast(&ray, a, b, c).unwrap();
    let p = ray_plane(&ray, Vec3::new(0.1, 0.2, 3.0), 0.7).unwrap();
    let fo = Vec3::new(1e6, 3e5, -2e6);
    let far = Ray::new(fo, Vec3::new(0.8, -0.4, 0.2) - fo);
    let fs = ray_sphere(&far, Vec3::new(0.5, -0.25, 0.125), 1.0).unwrap();
    let fnv = ray_sphere_naive(&far, Vec3::new(0.5, -0.25, 0.125), 1.0);
    let bits = |h: &Hit| {
        [
            h.t, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z, h.u, h.v,
        ]
        .map(f32::to_bits)
    };
    // Pinned on x86-64; the determinism tests hold other targets to the same bits.
    assert_eq!(
        bits(&s),
        [
            0x40821faa, 0x3eae6b7a, 0xbf1e6159, 0xbf6f02b9, 0x3e244b09, 0xbf0bb85d, 0xbf528a59, 0,
            0
        ]
    );
    assert_eq!(bits(&n), bits(&s)); // near: the two forms agree to the bit
    assert_eq!(
        bits(&w),
        [
            0x40a27734, 0x3eb39832, 0xbf19349a, 0x3d9dcd08, 0x3ce9b9f7, 0x3e28cd6a, 0x3f7c645f,
            0x3f04f53b, 0x3e116ec7
        ]
    );
    assert_eq!(
        bits(&m),
        [
            0x40a27734, 0x3eb39830, 0xbf19349b, 0x3d9dcd09, 0x3ce9b9f7, 0x3e28cd6a, 0x3f7c645f,
            0x3f04f53b, 0x3e116ec8
        ]
    );
    assert_eq!(
        bits(&p),
        [
            0x40a85c01, 0x3eb4899a, 0xbf184333, 0x3e85c010, 0x3d0827d9, 0x3d8827d9, 0x3f7f4ab6, 0,
            0
        ]
    );
    assert_eq!(
        bits(&fs),
        [
            0x3f7ffff9, 0x3f9a786d, 0xbe8f1412, 0xbf14f0da, 0x3f34f0da, 0xbcf14123, 0xbf34f0da, 0,
            0
        ]
    );
    assert_eq!(
        fnv.map(|h| bits(&h)),
        Some([
            0x3f800000, 0x3fabcba2, 0xbf2bcba2, 0x3eec7904, 0x3f579745, 0xbed79745, 0x3eac7904, 0,
            0
        ])
    );
    assert_eq!(
        offset_ray_origin(s.point, s.normal)
            .to_array()
            .map(f32::to_bits),
        [0x3eae6ba3, 0xbf1e61e4, 0xbf6f038b]
    );
    // And the far case against f64: stable within a few eps*|o - c|, naive far off.
    let (_, p_ref) = ref_sphere(&far, Vec3::new(0.5, -0.25, 0.125), 1.0).unwrap();
    let scale = EPS * d(fo).length();
    assert!((d(fs.point) - p_ref).length() < 4.0 * scale);
    println!(
        "far: stable err {:e}, naive err {:e} (radius 1)",
        (d(fs.point) - p_ref).length(),
        (d(fnv.unwrap().point) - p_ref).length()
    );
    assert!((d(fnv.unwrap().point) - p_ref).length() > 0.25);
}
