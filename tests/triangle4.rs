//! `Triangle4::closest` and `Triangle4::any` against the sequential scalar loop over the lanes
//! with `ray_triangle_pre`, compared bit for bit (`to_bits` of t, u, v, point, normal, and the
//! lane): seeded nasty blocks and rays (signed zeros, subnormals, 1e±30, f32::MAX, NaN and
//! infinite vertices, shared vertices and edges, rays exactly through shared vertices so the
//! scalar f64 fallback runs, axis-aligned and -0.0 directions, all six axis permutations),
//! proptest cases, partially filled blocks, shrinking `t_max`, ties, and a closed form.
//! The Möller–Trumbore side, `Triangle4::closest_fast` and `any_fast`, is compared on the same
//! cases with the loop over `ray_triangle_fast`.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use whitted::{ray_triangle_fast, ray_triangle_pre, Hit, Ray, Triangle4, Vec3, WatertightRay};

/// The sequential reference: every used lane in order, `t_max` shrinking to each hit.
fn sequential(block: &Triangle4, pre: &WatertightRay, ray: &Ray) -> Option<(usize, Hit)> {
    let mut best = None;
    let mut r = *ray;
    for lane in 0..4 {
        if let Some((_, [a, b, c])) = block.lane(lane) {
            if let Some(h) = ray_triangle_pre(pre, &r, a, b, c) {
                r.t_max = h.t;
                best = Some((lane, h));
            }
        }
    }
    best
}

/// The sequential Möller–Trumbore reference, as [`sequential`].
fn sequential_fast(block: &Triangle4, ray: &Ray) -> Option<(usize, Hit)> {
    let mut best = None;
    let mut r = *ray;
    for lane in 0..4 {
        if let Some((_, [a, b, c])) = block.lane(lane) {
            if let Some(h) = ray_triangle_fast(&r, a, b, c) {
                r.t_max = h.t;
                best = Some((lane, h));
            }
        }
    }
    best
}

/// Asserts `closest_fast` and `any_fast` agree bit for bit with the sequential
/// Möller–Trumbore loop; returns its result.
fn check_fast(block: &Triangle4, ray: &Ray) -> Option<(usize, Hit)> {
    let want = sequential_fast(block, ray);
    let got = block.closest_fast(ray);
    assert_eq!(
        bits(got),
        bits(want),
        "closest_fast differs from the scalar loop\nray {ray:?}\nblock {block:?}\ngot {got:?}\nwant {want:?}"
    );
    assert_eq!(
        block.any_fast(ray),
        want.is_some(),
        "any_fast differs from the scalar loop\nray {ray:?}\nblock {block:?}"
    );
    want
}

/// The bits of a result: lane, t, u, v, point, normal.
fn bits(r: Option<(usize, Hit)>) -> Option<(usize, [u32; 9])> {
    r.map(|(lane, h)| {
        let [px, py, pz] = h.point.to_array().map(f32::to_bits);
        let [nx, ny, nz] = h.normal.to_array().map(f32::to_bits);
        (
            lane,
            [
                h.t.to_bits(),
                h.u.to_bits(),
                h.v.to_bits(),
                px,
                py,
                pz,
                nx,
                ny,
                nz,
            ],
        )
    })
}

/// Asserts `closest` and `any` agree bit for bit with the sequential loop, and the
/// Möller–Trumbore side with its own ([`check_fast`]); returns the watertight result.
fn check(block: &Triangle4, ray: &Ray) -> Option<(usize, Hit)> {
    check_fast(block, ray);
    let pre = WatertightRay::new(ray);
    let want = sequential(block, &pre, ray);
    let got = block.closest(&pre, ray);
    assert_eq!(
        bits(got),
        bits(want),
        "closest differs from the scalar loop\nray {ray:?}\nblock {block:?}\ngot {got:?}\nwant {want:?}"
    );
    assert_eq!(
        block.any(&pre, ray),
        want.is_some(),
        "any differs from the scalar loop\nray {ray:?}\nblock {block:?}"
    );
    want
}

/// Scalars that stress every branch: signed zeros, subnormals, tiny, huge, non-finite, 1 ± ulp.
const NASTY: [f32; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    -2.0,
    1.4e-45,
    -1e-40,
    f32::MIN_POSITIVE,
    1e-30,
    -1e-30,
    1e-20,
    1e20,
    1e30,
    -1e30,
    3e38,
    f32::MAX,
    -f32::MAX,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    1.0 + f32::EPSILON,
    1.0 - f32::EPSILON / 2.0,
    -1.0 - f32::EPSILON,
];

fn nasty(r: &mut Pcg64Mcg) -> f32 {
    NASTY[r.random_range(0..NASTY.len())]
}

/// A scalar: nasty, a small dyadic (exact coincidences), uniform, or of wide magnitude.
fn scalar(r: &mut Pcg64Mcg) -> f32 {
    match r.random_range(0..8) {
        0 => nasty(r),
        1..=3 => r.random_range(-16i32..16) as f32 / 4.0,
        4..=6 => r.random_range(-2.0f32..2.0),
        _ => r.random_range(-1.0f32..1.0) * 10f32.powi(r.random_range(-38..=38)),
    }
}

fn vec3(r: &mut Pcg64Mcg) -> Vec3 {
    Vec3::new(scalar(r), scalar(r), scalar(r))
}

/// A direction: random, axis-aligned with signed zeros, or with nasty components.
fn direction(r: &mut Pcg64Mcg) -> Vec3 {
    match r.random_range(0..4) {
        0 => {
            let axis = r.random_range(0..3);
            axis_dir(r, axis)
        }
        1 => Vec3::new(nasty(r), nasty(r), nasty(r)),
        _ => vec3(r),
    }
}

/// `±s` along `axis` with the other components `±0.0`.
fn axis_dir(r: &mut Pcg64Mcg, axis: usize) -> Vec3 {
    let z = |r: &mut Pcg64Mcg| if r.random_bool(0.5) { 0.0 } else { -0.0 };
    let mut d = [z(r), z(r), z(r)];
    let s = [1.0, 3.0, 1e-30, 1e30, 0.1][r.random_range(0..5)];
    d[axis] = if r.random_bool(0.5) { s } else { -s };
    Vec3::from_array(d)
}

/// The perm class `(kz, d[kz] < 0)` that `WatertightRay::new` picks (largest component, the
/// first of equals); only to count that every permutation was exercised.
fn perm_class(d: Vec3) -> usize {
    let m = d.abs();
    let kz = if m.x >= m.y {
        if m.x >= m.z {
            0
        } else {
            2
        }
    } else if m.y >= m.z {
        1
    } else {
        2
    };
    2 * kz + (d.to_array()[kz] < 0.0) as usize
}

#[derive(Default, Debug)]
struct Counts {
    cases: usize,
    hits: usize,
    /// Used lanes with finite vertices containing the vertex an axis-aligned ray passes through
    /// exactly: two sheared edge functions are exactly 0, so the scalar test takes its f64 path.
    through_vertex_lanes: usize,
    /// Cases whose hit came from such a lane.
    through_vertex_hits: usize,
    non_finite_lanes: usize,
    partial_blocks: usize,
    perms: [usize; 6],
    /// Cases the Möller–Trumbore loop hits.
    fast_hits: usize,
}

/// One seeded random block and ray, checked; returns what it exercised.
fn random_case(r: &mut Pcg64Mcg, counts: &mut Counts) {
    // A pool of shared vertices, sometimes all scaled to the extremes.
    let scale = [1.0, 1.0, 1.0, 1e30, 1e-30, 1e-38, 1e19][r.random_range(0..7)];
    let pool: [Vec3; 5] = core::array::from_fn(|_| vec3(r) * scale);
    let mut block = Triangle4::EMPTY;
    let mut tris = [[Vec3::ZERO; 3]; 4];
    for (lane, tri) in tris.iter_mut().enumerate() {
        *tri = core::array::from_fn(|_| {
            if r.random_bool(0.8) {
                pool[r.random_range(0..5)]
            } else {
                vec3(r)
            }
        });
        if lane > 0 && r.random_bool(0.1) {
            // A duplicate of an earlier lane (an equal-t tie), sometimes rewound.
            let earlier = tris_get(&block, r.random_range(0..lane));
            *tri = if r.random_bool(0.5) {
                earlier
            } else {
                [earlier[0], earlier[2], earlier[1]]
            };
        }
        block.set_lane(lane, lane as u32 * 7 + 1, *tri);
    }
    // Unused lanes keep their (possibly NaN) vertices: they must be ignored.
    let mut partial = false;
    for lane in 0..4 {
        if r.random_bool(0.2) {
            block.ids[lane] = u32::MAX;
            partial = true;
            if r.random_bool(0.5) {
                block.set_lane(lane, 5, [Vec3::NAN; 3]);
                block.ids[lane] = u32::MAX;
            }
        }
    }
    counts.partial_blocks += partial as usize;

    let mut through = None;
    let (origin, dir) = match r.random_range(0..5) {
        0 => (vec3(r), direction(r)),
        1 => {
            // Aimed at a shared vertex.
            let o = vec3(r);
            let p = pool[r.random_range(0..5)];
            (o, (p - o) * [1.0, 0.5, 3.0][r.random_range(0..3)])
        }
        2 | 3 => {
            // Axis-aligned, exactly through a shared vertex.
            let p = pool[r.random_range(0..5)];
            let axis = r.random_range(0..3);
            let mut o = p.to_array();
            o[axis] += [1.0, -2.0, 0.25, 1e-3, 1e3][r.random_range(0..5)] * scale;
            through = Some(p);
            (Vec3::from_array(o), axis_dir(r, axis))
        }
        _ => (vec3(r) * scale, direction(r)),
    };
    let (t_min, t_max) = match r.random_range(0..8) {
        0 => (r.random_range(-1.0f32..1.0), r.random_range(0.0f32..4.0)),
        1 => (nasty(r), nasty(r)),
        2 => (-f32::INFINITY, f32::INFINITY),
        _ => (0.0, f32::INFINITY),
    };
    let ray = Ray::segment(origin, dir, t_min, t_max);
    let hit = check(&block, &ray);
    counts.fast_hits += sequential_fast(&block, &ray).is_some() as usize;

    counts.cases += 1;
    counts.hits += hit.is_some() as usize;
    if ray.is_valid() {
        counts.perms[perm_class(dir)] += 1;
        if let Some(p) = through.filter(|p| p.is_finite() && ray.origin.is_finite()) {
            for lane in 0..4 {
                if let Some((_, tri)) = block.lane(lane) {
                    if tri.iter().all(|v| v.is_finite()) && tri.contains(&p) {
                        counts.through_vertex_lanes += 1;
                        if hit.is_some_and(|(l, _)| l == lane) {
                            counts.through_vertex_hits += 1;
                        }
                    }
                }
            }
        }
    }
    for lane in 0..4 {
        if let Some((_, tri)) = block.lane(lane) {
            counts.non_finite_lanes += !tri.iter().all(|v| v.is_finite()) as usize;
        }
    }
}

fn tris_get(block: &Triangle4, lane: usize) -> [Vec3; 3] {
    let v = |p: &[[f32; 4]; 3]| Vec3::new(p[0][lane], p[1][lane], p[2][lane]);
    [v(&block.a), v(&block.b), v(&block.c)]
}

#[test]
fn random_nasty_blocks_match_the_scalar_loop_bit_for_bit() {
    let mut r = Pcg64Mcg::seed_from_u64(0x7412_0004);
    let mut counts = Counts::default();
    for _ in 0..300_000 {
        random_case(&mut r, &mut counts);
    }
    eprintln!("{counts:#?}");
    // Not vacuous: hits, the scalar f64 fallback (through-vertex lanes, and hits decided
    // there), non-finite and unused lanes, and every axis permutation were all exercised.
    assert!(counts.hits > 30_000, "{counts:?}");
    assert!(counts.fast_hits > 25_000, "{counts:?}");
    assert!(counts.through_vertex_lanes > 50_000, "{counts:?}");
    assert!(counts.through_vertex_hits > 5_000, "{counts:?}");
    assert!(counts.non_finite_lanes > 20_000, "{counts:?}");
    assert!(counts.partial_blocks > 100_000, "{counts:?}");
    assert!(counts.perms.iter().all(|&n| n > 10_000), "{counts:?}");
}

/// A closed, jittered-free fan of 4 triangles around a shared vertex, hit along its shared
/// edges and at the shared vertex itself from every axis and sign: each ray must hit (the
/// watertight guarantee), and bit for bit as the scalar loop.
#[test]
fn shared_vertex_and_edges_of_a_fan_are_hit_exactly_as_scalar() {
    let c = Vec3::new(0.5, -0.25, 1.0);
    let rim = [Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y].map(|v| c + v);
    let mut block = Triangle4::EMPTY;
    for lane in 0..4 {
        block.set_lane(lane, lane as u32, [c, rim[lane], rim[(lane + 1) % 4]]);
    }
    let mut n = 0;
    for target in [c, (c + rim[0]) * 0.5, (c + rim[1]) * 0.5, rim[2]] {
        for zsign in [1.0f32, -1.0] {
            for zero in [0.0f32, -0.0] {
                let dir = Vec3::new(zero, -zero, -zsign * 2.0);
                let ray = Ray::new(target - dir * 1.5, dir);
                let hit = check(&block, &ray).expect("a ray through the fan slipped through");
                assert_eq!(hit.1.t, 1.5);
                n += 1;
            }
        }
    }
    assert_eq!(n, 16);
}

#[test]
fn closed_form_hit_on_lane_2_at_t_2_5() {
    let at = |z: f32, dx: f32| {
        [
            Vec3::new(dx, 0.0, z),
            Vec3::new(dx + 1.0, 0.0, z),
            Vec3::new(dx, 1.0, z),
        ]
    };
    // Lane 0 is farther, lane 1 is beside the ray, lane 3 is behind the origin.
    let block = Triangle4::new(&[
        (0, at(-4.0, 0.0)),
        (1, at(-1.0, 2.0)),
        (2, at(-2.5, 0.0)),
        (3, at(1.0, 0.0)),
    ]);
    let ray = Ray::new(Vec3::new(0.25, 0.5, 0.0), -Vec3::Z);
    let (lane, hit) = check(&block, &ray).unwrap();
    assert_eq!(lane, 2);
    assert_eq!(hit.t.to_bits(), 2.5f32.to_bits());
    assert_eq!((hit.u, hit.v), (0.25, 0.5));
    assert_eq!(hit.point, Vec3::new(0.25, 0.5, -2.5));
    assert_eq!(hit.normal, Vec3::Z);
    // With the interval ending at 2.5 (open), lane 0 is gone too: a miss.
    assert_eq!(
        check(&block, &Ray::segment(ray.origin, ray.dir, 0.0, 2.5)),
        None
    );
    // Lane 0 alone remains in (2.5, 5).
    let far = check(&block, &Ray::segment(ray.origin, ray.dir, 2.5, 5.0)).unwrap();
    assert_eq!((far.0, far.1.t), (0, 4.0));
}

#[test]
fn t_max_shrinks_within_a_block_and_ties_go_to_the_first_lane() {
    let at = |z: f32| {
        [
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(3.0, -1.0, z),
            Vec3::new(-1.0, 3.0, z),
        ]
    };
    let ray = Ray::new(Vec3::new(0.0, 0.0, 10.0), -Vec3::Z);
    // Nearer in every later lane: each one replaces the previous best.
    let block = Triangle4::new(&[(0, at(4.0)), (1, at(5.0)), (2, at(6.0)), (3, at(7.0))]);
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((3, 3.0)));
    // Farther in every later lane: the first stays.
    let block = Triangle4::new(&[(0, at(7.0)), (1, at(6.0)), (2, at(5.0)), (3, at(4.0))]);
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((0, 3.0)));
    // Two identical triangles in lanes 1 and 3, nearest: lane 1 wins.
    let block = Triangle4::new(&[(0, at(2.0)), (1, at(5.0)), (2, at(0.0)), (3, at(5.0))]);
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((1, 5.0)));
    // The same with opposite windings (normal flips, t ties): still lane 1.
    let [a, b, c] = at(5.0);
    let block = Triangle4::new(&[(0, at(2.0)), (1, [a, b, c]), (2, at(0.0)), (3, [a, c, b])]);
    let (lane, hit) = check(&block, &ray).unwrap();
    assert_eq!((lane, hit.normal), (1, Vec3::Z));
}

#[test]
fn partially_filled_and_empty_blocks_ignore_unused_lanes() {
    let tri = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(3.0, -1.0, 0.0),
        Vec3::new(-1.0, 3.0, 0.0),
    ];
    let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
    let pre = WatertightRay::new(&ray);
    // A nearer triangle in an unused lane is never reported.
    let mut block = Triangle4::new(&[(4, tri)]);
    block.set_lane(2, 9, tri.map(|v| v + Vec3::Z * 0.5));
    block.ids[2] = u32::MAX;
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((0, 1.0)));
    // Garbage (NaN, through-vertex) in unused lanes: ignored.
    let mut block = Triangle4::EMPTY;
    block.set_lane(1, 3, tri);
    block.set_lane(0, 0, [Vec3::NAN; 3]);
    block.set_lane(3, 0, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    block.ids[0] = u32::MAX;
    block.ids[3] = u32::MAX;
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((1, 1.0)));
    // Empty block, invalid ray, NaN interval: no hit.
    assert_eq!(Triangle4::EMPTY.closest(&pre, &ray), None);
    assert!(!Triangle4::EMPTY.any(&pre, &ray));
    let full = Triangle4::new(&[(0, tri); 4]);
    for bad in [
        Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO),
        Ray::new(Vec3::NAN, -Vec3::Z),
        Ray::segment(ray.origin, ray.dir, f32::NAN, 2.0),
    ] {
        assert_eq!(check(&full, &bad), None);
    }
    // A non-finite vertex in a used lane misses, the others still hit.
    let mut block = Triangle4::new(&[(0, tri); 4]);
    block.set_lane(0, 0, [Vec3::new(f32::INFINITY, 0.0, 0.0), tri[1], tri[2]]);
    block.set_lane(1, 1, [tri[0], Vec3::splat(f32::NAN), tri[2]]);
    assert_eq!(check(&block, &ray).map(|(l, h)| (l, h.t)), Some((2, 1.0)));
}

fn prop_scalar() -> impl Strategy<Value = f32> {
    prop_oneof![
        prop::sample::select(NASTY.to_vec()),
        (-16i32..16).prop_map(|i| i as f32 / 4.0),
        -2.0f32..2.0,
        any::<f32>(),
    ]
}

fn prop_vec3() -> impl Strategy<Value = Vec3> {
    (prop_scalar(), prop_scalar(), prop_scalar()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// Four triangles over a pool of four shared vertices, any subset of lanes used, a ray
    /// from anywhere (or through a pool vertex), any interval.
    #[test]
    fn closest_and_any_match_the_scalar_loop(
        pool in prop::array::uniform4(prop_vec3()),
        picks in prop::array::uniform4(prop::array::uniform3(0usize..4)),
        used in 0u8..16,
        origin in prop_vec3(),
        dir in prop_vec3(),
        aim in prop::option::of(0usize..4),
        interval in (prop_scalar(), prop_scalar()),
    ) {
        let mut block = Triangle4::EMPTY;
        for (lane, [i, j, k]) in picks.into_iter().enumerate() {
            block.set_lane(lane, lane as u32, [pool[i], pool[j], pool[k]]);
            if used & (1 << lane) == 0 {
                block.ids[lane] = u32::MAX;
            }
        }
        let dir = aim.map_or(dir, |i| pool[i] - origin);
        let ray = Ray::segment(origin, dir, interval.0.min(0.0), interval.1.abs().max(interval.0));
        check(&block, &ray);
        check(&block, &Ray::new(origin, dir));
    }
}
