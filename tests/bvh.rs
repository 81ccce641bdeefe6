//! BVH traversal against brute force, malformed BVHs, mutation fuzzing, edge-case rays.
//!
//! The intersectors here are local, deliberately simple and deterministic: the BVH must give
//! the same answer as brute force whatever intersector the caller uses.
#![cfg(feature = "obvhs")]

mod common;

use common::cases::in_cube;
use common::{rng, Rng};
use proptest::prelude::*;
use rand::RngExt;
use whitted::bvh::{
    build_bvh, BuildQuality, Bvh, BvhError, BvhNode, OwnedBvh, MAX_TRAVERSAL_DEPTH,
};
use whitted::{Hit, Ray, Vec3};

// ---------------------------------------------------------------------------------------------
// Fixtures

#[derive(Clone)]
struct Scene {
    tris: Vec<[Vec3; 3]>,
    spheres: Vec<(Vec3, f32)>,
    /// Intersect with the crate's `ray_triangle` / `ray_sphere` instead of the local ones.
    crate_intersectors: bool,
}

impl Scene {
    fn random(rng: &mut Rng, n_tris: usize, n_spheres: usize, extent: f32) -> Self {
        let tris = (0..n_tris)
            .map(|_| {
                let c = in_cube(rng, -extent, extent);
                let s = extent * 0.08;
                [
                    c + in_cube(rng, -s, s),
                    c + in_cube(rng, -s, s),
                    c + in_cube(rng, -s, s),
                ]
            })
            .collect();
        let spheres = (0..n_spheres)
            .map(|_| {
                (
                    in_cube(rng, -extent, extent),
                    rng.random_range(0.005..0.05) * extent,
                )
            })
            .collect();
        Self {
            tris,
            spheres,
            crate_intersectors: false,
        }
    }

    fn count(&self) -> usize {
        self.tris.len() + self.spheres.len()
    }

    /// Intersect primitive `id` (triangles first, then spheres); unknown ids miss.
    fn intersect(&self, id: u32, ray: &Ray) -> Option<Hit> {
        let id = id as usize;
        if let Some(&[a, b, c]) = self.tris.get(id) {
            return if self.crate_intersectors {
                whitted::ray_triangle(ray, a, b, c)
            } else {
                tri_hit(ray, a, b, c)
            };
        }
        let &(c, r) = self.spheres.get(id.checked_sub(self.tris.len())?)?;
        if self.crate_intersectors {
            whitted::ray_sphere(ray, c, r)
        } else {
            sphere_hit(ray, c, r)
        }
    }

    /// Nearest hit over every primitive (first id wins ties).
    fn brute_closest(&self, ray: &Ray) -> Option<(u32, Hit)> {
        let mut best = None;
        let mut r = *ray;
        for id in 0..self.count() as u32 {
            if let Some(h) = self.intersect(id, &r) {
                if h.t < r.t_max {
                    r.t_max = h.t;
                    best = Some((id, h));
                }
            }
        }
        best
    }

    fn brute_hits(&self, ray: &Ray) -> Vec<u32> {
        (0..self.count() as u32)
            .filter(|&id| self.intersect(id, ray).is_some())
            .collect()
    }
}

/// Möller–Trumbore, plain f32 (the test's own, independent of the crate's).
fn tri_hit(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    let e1 = b - a;
    let e2 = c - a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if !(v >= 0.0 && u + v <= 1.0) {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > ray.t_min && t < ray.t_max).then(|| Hit {
        t,
        point: ray.at(t),
        normal: e1.cross(e2).normalize_or_zero(),
        u,
        v,
    })
}

/// Textbook quadratic, nearest root in range.
fn sphere_hit(ray: &Ray, c: Vec3, r: f32) -> Option<Hit> {
    let oc = ray.origin - c;
    let a = ray.dir.dot(ray.dir);
    let b = oc.dot(ray.dir);
    let disc = b * b - a * (oc.dot(oc) - r * r);
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    [(-b - sq) / a, (-b + sq) / a]
        .into_iter()
        .find(|&t| t > ray.t_min && t < ray.t_max)
        .map(|t| {
            let point = ray.at(t);
            Hit {
                t,
                point,
                normal: (point - c) / r,
                u: 0.0,
                v: 0.0,
            }
        })
}

/// Random rays: from outside and inside the scene, random and axis-aligned directions
/// (with `-0.0` components), some finite segments with `t_min > 0`.
fn random_ray(rng: &mut Rng, extent: f32) -> Ray {
    let origin = if rng.random_range(0..2) == 0 {
        in_cube(rng, -extent, extent)
    } else {
        in_cube(rng, -3.0 * extent, 3.0 * extent)
    };
    let target = in_cube(rng, -extent, extent);
    let mut dir = target - origin;
    match rng.random_range(0..8) {
        0 => {
            // Axis-aligned, the other components +0.0 or -0.0.
            let axis = rng.random_range(0..3);
            let sign = if rng.random_range(0..2) == 0 {
                1.0
            } else {
                -1.0
            };
            let z0 = if rng.random_range(0..2) == 0 {
                0.0
            } else {
                -0.0
            };
            let z1 = if rng.random_range(0..2) == 0 {
                0.0
            } else {
                -0.0
            };
            dir = match axis {
                0 => Vec3::new(sign, z0, z1),
                1 => Vec3::new(z0, sign, z1),
                _ => Vec3::new(z0, z1, sign),
            };
        }
        1 => dir.y = -0.0,
        _ => {}
    }
    let mut ray = Ray::new(origin, dir);
    match rng.random_range(0..8) {
        0 | 1 => {
            ray.t_min = rng.random_range(0.0..0.5);
            ray.t_max = rng.random_range(0.5..1.5);
        }
        // A segment reaching behind the origin (the box tests' padded-after-the-product
        // build).
        2 => ray.t_min = -rng.random_range(0.0..2.0),
        _ => {}
    }
    ray
}

fn build(scene: &Scene, q: BuildQuality) -> OwnedBvh {
    build_bvh(&scene.tris, &scene.spheres, q)
}

/// The BVH's nearest hit must be brute force's: same t bits, same id (or a primitive that
/// ties it exactly).
fn assert_closest_agrees(scene: &Scene, bvh: Bvh<'_>, ray: &Ray) {
    let got = bvh
        .closest_hit(ray, |id, r| scene.intersect(id, r))
        .unwrap();
    let want = scene.brute_closest(ray);
    match (got, want) {
        (None, None) => {}
        (Some((gi, gh)), Some((wi, wh))) => {
            assert_eq!(
                gh.t.to_bits(),
                wh.t.to_bits(),
                "t differs for {ray:?}: {gi} vs {wi}"
            );
            if gi != wi {
                let tie = scene.intersect(gi, ray).map(|h| h.t.to_bits());
                assert_eq!(tie, Some(wh.t.to_bits()), "id {gi} vs {wi} for {ray:?}");
            }
            assert_eq!(gh, scene.intersect(gi, ray).unwrap());
        }
        (g, w) => panic!("bvh {g:?} vs brute force {w:?} for {ray:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Agreement with brute force

#[test]
fn closest_hit_equals_brute_force() {
    let rng = &mut rng(1);
    let mut hits = 0;
    let mut rays = 0;
    for (i, &q) in [
        BuildQuality::VeryFast,
        BuildQuality::Fast,
        BuildQuality::Medium,
        BuildQuality::Slow,
        BuildQuality::VerySlow,
    ]
    .iter()
    .enumerate()
    {
        let extent = [1.0, 10.0, 1e4, 1e-2, 1e2][i];
        let scene = Scene::random(rng, 1500, 150, extent);
        let owned = build(&scene, q);
        let bvh = owned.as_bvh();
        assert_eq!(bvh.validate(scene.count()), Ok(()));
        for _ in 0..1500 {
            let ray = random_ray(rng, extent);
            assert_closest_agrees(&scene, bvh, &ray);
            hits += scene.brute_closest(&ray).is_some() as usize;
            rays += 1;
        }
    }
    // The test is only meaningful if a good share of rays hit something.
    assert!(hits * 5 > rays, "{hits} hits of {rays}");
}

#[test]
fn any_hit_equals_brute_force_occlusion() {
    let rng = &mut rng(2);
    let scene = Scene::random(rng, 1200, 100, 5.0);
    let owned = build(&scene, BuildQuality::Medium);
    let bvh = owned.as_bvh();
    let mut occluded = 0;
    for _ in 0..2000 {
        let ray = random_ray(rng, 5.0);
        let want = scene.brute_hits(&ray);
        // Early-out occlusion.
        let got = bvh
            .any_hit(&ray, |id| scene.intersect(id, &ray).is_some())
            .unwrap();
        assert_eq!(got, !want.is_empty(), "{ray:?}");
        occluded += got as usize;
        // Visit-all mode (attenuated shadow rays): every blocker is visited exactly once.
        let mut seen = Vec::new();
        let stopped = bvh
            .any_hit(&ray, |id| {
                if scene.intersect(id, &ray).is_some() {
                    seen.push(id);
                }
                false
            })
            .unwrap();
        assert!(!stopped);
        seen.sort_unstable();
        assert_eq!(seen, want, "{ray:?}");
    }
    assert!(occluded > 200, "{occluded}");
}

#[test]
fn axis_aligned_rays_on_box_faces() {
    // A grid of axis-aligned triangles (flat leaf boxes); rays along -z through vertices and
    // edges, i.e. origins exactly on leaf box faces (0 * inf = NaN slabs), with +0 and -0.
    let mut tris = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            let (x, y, z) = (i as f32, j as f32, -((i * 12 + j) % 5) as f32 - 1.0);
            tris.push([
                Vec3::new(x, y, z),
                Vec3::new(x + 1.0, y, z),
                Vec3::new(x, y + 1.0, z),
            ]);
        }
    }
    let scene = Scene {
        tris,
        spheres: vec![],
        crate_intersectors: false,
    };
    let owned = build(&scene, BuildQuality::Medium);
    let bvh = owned.as_bvh();
    bvh.validate(scene.count()).unwrap();
    let mut hits = 0;
    for i in 0..=24 {
        for j in 0..=24 {
            let o = Vec3::new(i as f32 * 0.5, j as f32 * 0.5, 1.0);
            for dir in [
                Vec3::new(0.0, 0.0, -1.0),
                Vec3::new(-0.0, -0.0, -1.0),
                Vec3::new(0.0, -0.0, -1.0),
                Vec3::new(-0.0, 0.0, -1.0),
            ] {
                let ray = Ray::new(o, dir);
                assert_closest_agrees(&scene, bvh, &ray);
                hits += scene.brute_closest(&ray).is_some() as usize;
                // Rays along x and y inside a triangle plane hit nothing, and must not crash.
                let side = Ray::new(Vec3::new(-1.0, o.y, -1.0), Vec3::new(1.0, -0.0, 0.0));
                assert_closest_agrees(&scene, bvh, &side);
            }
        }
    }
    assert!(hits > 1000, "{hits}");
}

#[test]
fn flat_leaf_box_hit_is_not_culled() {
    // One triangle in the plane z = -3 (its box has zero thickness): entry == exit distance.
    let scene = Scene {
        tris: vec![[
            Vec3::new(-1.0, -1.0, -3.0),
            Vec3::new(1.0, -1.0, -3.0),
            Vec3::new(0.0, 1.0, -3.0),
        ]],
        spheres: vec![(Vec3::new(5.0, 5.0, 5.0), 0.5)],
        crate_intersectors: false,
    };
    let owned = build(&scene, BuildQuality::Fast);
    let bvh = owned.as_bvh();
    let rng = &mut rng(3);
    let (mut tri_hits, mut behind_sphere) = (0, 0);
    for _ in 0..2000 {
        let o = in_cube(rng, -20.0, 20.0);
        let target = Vec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.3),
            -3.0,
        );
        let ray = Ray::new(o, target - o);
        if let Some((id, _)) = scene.brute_closest(&ray) {
            // The triangle, unless the ray passes the distractor sphere on its way.
            let (c, r) = scene.spheres[0];
            if sphere_hit(&ray, c, r).is_some() {
                behind_sphere += 1;
            } else {
                assert_eq!(id, 0, "{ray:?}");
                tri_hits += 1;
            }
        }
        assert_closest_agrees(&scene, bvh, &ray);
    }
    eprintln!("{tri_hits} triangle hits, {behind_sphere} rays through the sphere");
    assert!(tri_hits > 1500, "{tri_hits}");
}

#[test]
fn empty_and_single_primitive_scenes() {
    let empty = build_bvh(&[], &[], BuildQuality::Medium);
    assert!(empty.bvh2.nodes.is_empty() && empty.bvh2.primitive_indices.is_empty());
    let bvh = empty.as_bvh();
    let ray = Ray::new(Vec3::ZERO, Vec3::X);
    assert_eq!(bvh.validate(0), Ok(()));
    assert_eq!(bvh.closest_hit(&ray, |_, _| unreachable!()), Ok(None));
    assert_eq!(bvh.any_hit(&ray, |_| unreachable!()), Ok(false));

    // One primitive: obvhs makes the root a leaf.
    let one = build_bvh(&[], &[(Vec3::new(3.0, 0.0, 0.0), 1.0)], BuildQuality::Slow);
    let bvh = one.as_bvh();
    assert_eq!(bvh.nodes.len(), 1);
    assert_eq!((bvh.nodes[0].prim_count, bvh.nodes[0].first_index), (1, 0));
    assert_eq!(bvh.primitive_indices, [0]);
    let got = bvh.closest_hit(&ray, |id, r| {
        sphere_hit(r, Vec3::new(3.0, 0.0, 0.0), 1.0).filter(|_| id == 0)
    });
    assert_eq!(got.unwrap().unwrap().1.t, 2.0);
    let away = Ray::new(Vec3::ZERO, -Vec3::X);
    assert_eq!(bvh.any_hit(&away, |_| true), Ok(false));
}

#[test]
fn invalid_rays_hit_nothing() {
    let rng = &mut rng(4);
    let scene = Scene::random(rng, 50, 5, 1.0);
    let owned = build(&scene, BuildQuality::Fast);
    let bvh = owned.as_bvh();
    for ray in [
        Ray::new(Vec3::NAN, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
        Ray::new(Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)),
        Ray::segment(Vec3::ZERO, Vec3::X, f32::NAN, 1.0),
    ] {
        assert_eq!(bvh.closest_hit(&ray, |_, _| unreachable!()), Ok(None));
        assert_eq!(bvh.any_hit(&ray, |_| unreachable!()), Ok(false));
    }
}

#[test]
fn obvhs_degenerate_inputs_build_valid_bvhs() {
    // Identical boxes, a single point-sized sphere cluster, NaN/inf primitives left out.
    let same = vec![(Vec3::ONE, 0.5); 100];
    let owned = build_bvh(&[], &same, BuildQuality::Medium);
    assert_eq!(owned.as_bvh().validate(100), Ok(()));
    let ray = Ray::new(Vec3::new(1.0, 1.0, 5.0), -Vec3::Z);
    let mut seen = Vec::new();
    owned
        .as_bvh()
        .any_hit(&ray, |id| {
            seen.push(id);
            false
        })
        .unwrap();
    seen.sort_unstable();
    assert_eq!(seen, (0..100).collect::<Vec<_>>());

    // 1000 copies of one triangle: obvhs's PLOC chains them (depth ~1000); build_bvh falls
    // back to a balanced build, and every ray ties on all copies.
    let copies = Scene {
        tris: vec![[Vec3::ZERO, Vec3::X, Vec3::Y]; 1000],
        spheres: vec![],
        crate_intersectors: false,
    };
    let owned = build(&copies, BuildQuality::Medium);
    assert_eq!(owned.as_bvh().validate(1000), Ok(()));
    let rng = &mut rng(6);
    for _ in 0..200 {
        assert_closest_agrees(&copies, owned.as_bvh(), &random_ray(rng, 1.0));
    }

    let bad_tris = [
        [Vec3::ZERO, Vec3::X, Vec3::Y],
        [Vec3::NAN, Vec3::X, Vec3::Y],
        [Vec3::ZERO, Vec3::INFINITY, Vec3::Y],
        [Vec3::ZERO; 3], // degenerate but finite: kept
    ];
    let bad_spheres = [
        (Vec3::ZERO, 1.0),
        (Vec3::ZERO, 0.0),
        (Vec3::NAN, 1.0),
        (Vec3::ZERO, f32::MAX),
    ];
    let owned = build_bvh(&bad_tris, &bad_spheres, BuildQuality::Slow);
    let mut ids = owned.bvh2.primitive_indices.clone();
    ids.sort_unstable();
    assert_eq!(ids, [0, 3, 4]);
    assert_eq!(owned.as_bvh().validate(8), Ok(()));
}

// ---------------------------------------------------------------------------------------------
// Malformed BVHs

fn unit_inner(first_child: u32) -> BvhNode {
    BvhNode::inner(Vec3::ZERO, Vec3::ONE, first_child)
}

fn unit_leaf(first: u32, count: u32) -> BvhNode {
    BvhNode::leaf(Vec3::ZERO, Vec3::ONE, first, count)
}

/// A ray through the unit box.
fn unit_ray() -> Ray {
    Ray::new(Vec3::new(0.5, 0.5, 5.0), -Vec3::Z)
}

/// Runs both queries on an unvalidated BVH with a "hit everything inside the unit box at
/// t = 4 + id/1000" intersector (the nearest hit is the smallest reachable id) and returns their results (they must return, not panic or hang).
type Queries = (Result<Option<(u32, Hit)>, BvhError>, Result<bool, BvhError>);

/// The intersector of the malformed-BVH queries: every primitive is hit at `t = 4 + id/1000`
/// (so the nearest hit is the smallest reachable id), counting the calls in `calls`.
fn hit_at_4_plus_id(calls: &mut usize) -> impl FnMut(u32, &Ray) -> Option<Hit> + '_ {
    move |id, r| {
        *calls += 1;
        let t = 4.0 + id as f32 * 1e-3;
        (t < r.t_max).then(|| Hit {
            t,
            ..Hit::default()
        })
    }
}

fn run_queries(bvh: Bvh<'_>) -> Queries {
    let ray = unit_ray();
    let mut calls = 0usize;
    let closest = bvh.closest_hit(&ray, hit_at_4_plus_id(&mut calls));
    let bound = bvh.nodes.len() * bvh.primitive_indices.len().max(1);
    assert!(calls <= bound, "{calls} intersect calls > {bound}");
    let any = bvh.any_hit(&ray, |_| false);
    (closest, any)
}

#[test]
fn child_out_of_range() {
    let nodes = [unit_inner(1), unit_leaf(0, 1), unit_inner(7)];
    let bvh = Bvh::new(&nodes, &[0]);
    assert_eq!(bvh.validate(1), Err(BvhError::ChildOutOfRange));
    // Node 2 is the second child of the root and points past the end.
    let (c, a) = run_queries(bvh);
    assert_eq!(
        (c.map(|_| ()), a),
        (
            Err(BvhError::ChildOutOfRange),
            Err(BvhError::ChildOutOfRange)
        )
    );
    // first_index = u32::MAX: first_index + 1 must not overflow.
    let nodes = [unit_inner(u32::MAX)];
    assert_eq!(
        Bvh::new(&nodes, &[]).validate(0),
        Err(BvhError::ChildOutOfRange)
    );
    assert_eq!(
        run_queries(Bvh::new(&nodes, &[])).1,
        Err(BvhError::ChildOutOfRange)
    );
}

#[test]
fn cycle_and_self_loop() {
    // 0 -> (1, 2); 1 -> (3, 4); 3 -> (1, 2): back to an ancestor's pair.
    let nodes = [
        unit_inner(1),
        unit_inner(3),
        unit_leaf(0, 1),
        unit_inner(1),
        unit_leaf(1, 1),
    ];
    let bvh = Bvh::new(&nodes, &[0, 1]);
    assert_eq!(bvh.validate(2), Err(BvhError::Cycle));
    let (c, a) = run_queries(bvh);
    assert!(
        matches!(c, Err(BvhError::Cycle | BvhError::StackOverflow)),
        "{c:?}"
    );
    assert!(
        matches!(a, Err(BvhError::Cycle | BvhError::StackOverflow)),
        "{a:?}"
    );

    // Self-loop at the root, small and large arrays (large: caught on the 65-deep path).
    for extra in [1usize, 500] {
        let mut nodes = vec![unit_inner(0)];
        nodes.extend(std::iter::repeat_n(unit_leaf(0, 1), extra));
        let bvh = Bvh::new(&nodes, &[0]);
        assert_eq!(bvh.validate(1), Err(BvhError::Cycle), "extra {extra}");
        let (c, a) = run_queries(bvh);
        assert!(
            matches!(c, Err(BvhError::Cycle | BvhError::StackOverflow)),
            "{c:?}"
        );
        assert!(
            matches!(a, Err(BvhError::Cycle | BvhError::StackOverflow)),
            "{a:?}"
        );
    }
    // Self-loop whose second child misses the ray: no stack growth, only the visit budget
    // stops the walk.
    let far = BvhNode::leaf(Vec3::splat(10.0), Vec3::splat(11.0), 0, 1);
    let nodes = [unit_inner(1), unit_inner(1), far];
    let bvh = Bvh::new(&nodes, &[0]);
    assert_eq!(bvh.validate(1), Err(BvhError::BoxNotNested));
    let (c, a) = run_queries(bvh);
    assert_eq!(
        (c.map(|_| ()), a),
        (Err(BvhError::Cycle), Err(BvhError::Cycle))
    );

    // A subtree shared by two parents: 0 -> (1, 2), 1 -> (3, 4), 2 -> (3, 4).
    let nodes = [
        unit_inner(1),
        unit_inner(3),
        unit_inner(3),
        unit_leaf(0, 1),
        unit_leaf(1, 1),
    ];
    let bvh = Bvh::new(&nodes, &[0, 1]);
    assert_eq!(bvh.validate(2), Err(BvhError::Cycle));
    let (c, a) = run_queries(bvh);
    assert!(
        matches!(c, Err(BvhError::Cycle) | Ok(Some((0, _)))),
        "{c:?}"
    );
    assert!(matches!(a, Err(BvhError::Cycle) | Ok(false)), "{a:?}");
}

#[test]
fn leaf_range_and_primitive_index() {
    // Leaf range past primitive_indices, also with a range end that overflows u32.
    for (first, count) in [
        (1, 2),
        (0, 3),
        (u32::MAX, 1),
        (1, u32::MAX),
        (0, 0x8000_0001),
    ] {
        let nodes = [unit_inner(1), unit_leaf(0, 1), unit_leaf(first, count)];
        let bvh = Bvh::new(&nodes, &[0, 1]);
        assert_eq!(
            bvh.validate(2),
            Err(BvhError::LeafOutOfRange),
            "{first} {count}"
        );
        let (c, a) = run_queries(bvh);
        assert_eq!(c.map(|_| ()), Err(BvhError::LeafOutOfRange));
        assert_eq!(a, Err(BvhError::LeafOutOfRange));
    }
    // A primitive index >= primitive_count: validate rejects it; traversal just passes the id on.
    let nodes = [unit_inner(1), unit_leaf(0, 1), unit_leaf(1, 1)];
    let bvh = Bvh::new(&nodes, &[0, 7]);
    assert_eq!(bvh.validate(2), Err(BvhError::PrimitiveOutOfRange));
    assert_eq!(bvh.validate(8), Ok(()));
    let (c, a) = run_queries(bvh);
    assert_eq!(c.unwrap().unwrap().0, 0);
    assert_eq!(a, Ok(false));
}

/// A chain `depth` inner levels deep: every inner node's pair is (inner, leaf) or (leaf,
/// inner), all boxes the unit box, so the deepest leaf has depth `depth`.
fn chain(depth: usize, inner_first: bool) -> (Vec<BvhNode>, Vec<u32>) {
    let mut nodes = vec![unit_inner(1)];
    for level in 0..depth {
        let pair = nodes.len() as u32;
        let next_pair = pair + 2;
        let leaf = unit_leaf(level as u32, 1);
        let inner = if level + 1 == depth {
            unit_leaf(depth as u32, 1)
        } else {
            unit_inner(next_pair)
        };
        if inner_first {
            nodes.extend([inner, leaf]);
        } else {
            nodes.extend([leaf, inner]);
        }
    }
    (nodes, (0..=depth as u32).collect())
}

#[test]
fn depth_limit() {
    for inner_first in [true, false] {
        let (nodes, idx) = chain(MAX_TRAVERSAL_DEPTH, inner_first);
        let bvh = Bvh::new(&nodes, &idx);
        assert_eq!(bvh.validate(idx.len()), Ok(()));
        let (c, a) = run_queries(bvh);
        assert_eq!(c.unwrap().unwrap().0, 0);
        assert_eq!(a, Ok(false));

        let (nodes, idx) = chain(MAX_TRAVERSAL_DEPTH + 1, inner_first);
        let bvh = Bvh::new(&nodes, &idx);
        assert_eq!(bvh.validate(idx.len()), Err(BvhError::TooDeep));
        let (c, a) = run_queries(bvh);
        if inner_first {
            // Every level pushes its leaf: the 65th push overflows, and says so.
            assert_eq!(c.map(|_| ()), Err(BvhError::StackOverflow));
            assert_eq!(a, Err(BvhError::StackOverflow));
        } else {
            // Leaves first: the stack never grows, the answer is right.
            assert_eq!(c.unwrap().unwrap().0, 0);
            assert_eq!(a, Ok(false));
        }
    }
}

#[test]
fn nan_and_unnested_boxes() {
    for lane in 0..6 {
        let mut nodes = [unit_inner(1), unit_leaf(0, 1), unit_leaf(1, 1)];
        if lane < 3 {
            nodes[2].min[lane] = f32::NAN;
        } else {
            nodes[0].max[lane - 3] = f32::NAN;
        }
        let bvh = Bvh::new(&nodes, &[0, 1]);
        assert_eq!(bvh.validate(2), Err(BvhError::NanBox));
        // NaN slabs are conservatively entered: the answer is the true nearest.
        let (c, a) = run_queries(bvh);
        assert_eq!(c.unwrap().unwrap().0, 0);
        assert_eq!(a, Ok(false));
    }
    // The pad lane is not part of the box.
    let mut nodes = [unit_inner(1), unit_leaf(0, 1), unit_leaf(1, 1)];
    nodes[1].min[3] = f32::NAN;
    assert_eq!(Bvh::new(&nodes, &[0, 1]).validate(2), Ok(()));
    // A child sticking out of its parent.
    nodes[2].max[1] = 2.0;
    assert_eq!(
        Bvh::new(&nodes, &[0, 1]).validate(2),
        Err(BvhError::BoxNotNested)
    );
}

// ---------------------------------------------------------------------------------------------
// Mutation fuzzing

fn fuzz_scene() -> &'static (Scene, OwnedBvh) {
    static SCENE: std::sync::OnceLock<(Scene, OwnedBvh)> = std::sync::OnceLock::new();
    SCENE.get_or_init(|| {
        let rng = &mut rng(5);
        let scene = Scene::random(rng, 60, 10, 2.0);
        let owned = build(&scene, BuildQuality::Medium);
        (scene, owned)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Random field mutations of a valid BVH: validate and both queries always return
    /// (the intersect-call bound holds), and mutating only the ignored words changes nothing.
    #[test]
    fn mutated_bvh_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..16, any::<u32>()), 1..4),
        ray_seed in any::<u64>(),
    ) {
        let (scene, owned) = fuzz_scene();
        prop_assert_eq!(owned.as_bvh().validate(scene.count()), Ok(()));
        let mut nodes = owned.nodes().to_vec();
        let mut idx = owned.bvh2.primitive_indices.clone();
        let mut only_ignored = true;
        for &(at, field, value) in &edits {
            let n = at.get_mut(&mut nodes);
            let small = value % (nodes_len_hint() as u32); // small values hit interesting cases
            match field {
                0..=2 => n.min[field] = f32::from_bits(value),
                3..=5 => n.max[field - 3] = f32::from_bits(value),
                6 => n.prim_count = value % 4,
                7 => n.prim_count = value,
                8 => n.first_index = small,
                9 => n.first_index = value,
                10 => { n.meta1 = value; }
                11 => { n.meta2 = value; }
                12 => { n.min[3] = f32::from_bits(value); n.max[3] = f32::from_bits(!value); }
                13 => { let k = value as usize % idx.len().max(1); if let Some(s) = idx.get_mut(k) { *s = small; } }
                14 => { idx.truncate(value as usize % (idx.len() + 1)); }
                _ => { let m = nodes.len(); nodes.truncate(1 + value as usize % m); }
            }
            only_ignored &= (10..=12).contains(&field);
        }
        let bvh = Bvh::new(&nodes, &idx);
        let valid = bvh.validate(scene.count());
        prop_assert!(!only_ignored || valid.is_ok());
        let rng = &mut rng(ray_seed);
        for _ in 0..4 {
            let ray = random_ray(rng, 2.0);
            let mut calls = 0usize;
            let closest = bvh.closest_hit(&ray, |id, r| { calls += 1; scene.intersect(id, r) });
            prop_assert!(calls <= nodes.len() * idx.len().max(1));
            let any = bvh.any_hit(&ray, |id| scene.intersect(id, &ray).is_some());
            if only_ignored {
                prop_assert_eq!(closest.unwrap(), owned.as_bvh().closest_hit(&ray, |id, r| scene.intersect(id, r)).unwrap());
                prop_assert_eq!(any.unwrap(), !scene.brute_hits(&ray).is_empty());
            }
            if valid.is_ok() {
                // A validated BVH never errors during traversal.
                prop_assert!(closest.is_ok() && any.is_ok());
            }
        }
    }
}

/// Range for "small" mutated indices, around the fuzz BVH's node count.
fn nodes_len_hint() -> usize {
    256
}

/// The unpadded textbook slab test (for comparison only).
fn naive_slab(ray: &Ray, lo: Vec3, hi: Vec3) -> bool {
    let inv = Vec3::ONE / ray.dir;
    let (mut t0, mut t1) = (ray.t_min, ray.t_max);
    for a in 0..3 {
        let (n, f) = (
            (lo[a] - ray.origin[a]) * inv[a],
            (hi[a] - ray.origin[a]) * inv[a],
        );
        let (n, f) = if n > f { (f, n) } else { (n, f) };
        if n > t0 {
            t0 = n;
        }
        if f < t1 {
            t1 = f;
        }
    }
    t0 <= t1
}

#[test]
fn padded_slab_never_culls_a_vertex_hit() {
    // Rays aimed exactly at triangle vertices and edge midpoints from far away: the exact hit
    // lies on the box boundary, where rounding decides. Ize's padding keeps every such box;
    // the textbook slab test culls some (counted, printed).
    let rng = &mut rng(7);
    let (mut hits, mut naive_misses) = (0, 0);
    for _ in 0..100_000 {
        let scale = [1e-3, 1.0, 1e3, 1e5][rng.random_range(0..4)];
        let c = in_cube(rng, -scale, scale);
        let tri = [
            c + in_cube(rng, -scale, scale),
            c + in_cube(rng, -scale, scale),
            c + in_cube(rng, -scale, scale),
        ];
        let target = match rng.random_range(0..3) {
            0 => tri[0],
            1 => (tri[1] + tri[2]) * 0.5,
            _ => tri[2],
        };
        let o = target + in_cube(rng, -50.0 * scale, 50.0 * scale);
        let ray = Ray::new(o, target - o);
        if tri_hit(&ray, tri[0], tri[1], tri[2]).is_none() {
            continue;
        }
        hits += 1;
        let (lo, hi) = (
            tri[0].min(tri[1]).min(tri[2]),
            tri[0].max(tri[1]).max(tri[2]),
        );
        let inv = whitted::bvh::inv_dir(ray.dir);
        let entry = whitted::bvh::ray_aabb(ray.origin, inv, ray.t_min, ray.t_max, lo, hi);
        assert!(entry.is_some(), "{ray:?} {tri:?}");
        naive_misses += !naive_slab(&ray, lo, hi) as usize;
    }
    eprintln!("{hits} boundary hits; the unpadded slab test culls {naive_misses}");
    assert!(hits > 10_000);
}

/// A random heightfield mesh: `n x n` cells, two triangles each, sharing vertices and edges.
fn heightfield(rng: &mut Rng, n: usize, scale: f32) -> Scene {
    let h: Vec<f32> = (0..(n + 1) * (n + 1))
        .map(|_| rng.random_range(-0.3..0.3) * scale)
        .collect();
    let p = |i: usize, j: usize| Vec3::new(i as f32 * scale, h[i * (n + 1) + j], j as f32 * scale);
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            tris.push([p(i, j), p(i + 1, j), p(i, j + 1)]);
            tris.push([p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    Scene {
        tris,
        spheres: vec![],
        crate_intersectors: false,
    }
}

/// A ray from above a [`heightfield`] of cell size `scale`, 2..2000 cells away, aimed exactly
/// at a random triangle's vertex or edge midpoint (shared by up to six triangles).
fn ray_at_shared_point(rng: &mut Rng, mesh: &Scene, scale: f32) -> Ray {
    let [a, b, _] = mesh.tris[rng.random_range(0..mesh.tris.len())];
    let target = if rng.random_range(0..2) == 0 {
        a
    } else {
        (a + b) * 0.5
    };
    let far = [2.0, 40.0, 2000.0][rng.random_range(0..3)] * scale;
    let o = target + in_cube(rng, -far, far) + Vec3::Y * far;
    Ray::new(o, target - o)
}

#[test]
fn rays_through_shared_vertices_and_edges() {
    // Up to six triangles meet at a vertex and their computed t differ in the last bits; the
    // BVH must still return brute force's nearest (its pruning margin covers the
    // intersector's rounding, which Ize's box padding alone does not).
    let rng = &mut rng(8);
    for scale in [1e-2, 1.0, 1e3] {
        let scene = heightfield(rng, 24, scale);
        let owned = build(&scene, BuildQuality::Medium);
        let bvh = owned.as_bvh();
        bvh.validate(scene.count()).unwrap();
        let mut hits = 0;
        for _ in 0..8000 {
            let ray = ray_at_shared_point(rng, &scene, scale);
            assert_closest_agrees(&scene, bvh, &ray);
            hits += scene.brute_closest(&ray).is_some() as usize;
        }
        assert!(hits > 6000, "{hits}");
    }
}

#[test]
fn crate_intersectors_agree_with_brute_force() {
    // The same checks with whitted's own watertight ray_triangle and stable ray_sphere:
    // random soups with spheres, and rays through a mesh's shared vertices and edges.
    let rng = &mut rng(9);
    let mut scene = Scene::random(rng, 1000, 200, 10.0);
    scene.crate_intersectors = true;
    let owned = build(&scene, BuildQuality::Medium);
    let mut hits = 0;
    for _ in 0..2000 {
        let ray = random_ray(rng, 10.0);
        assert_closest_agrees(&scene, owned.as_bvh(), &ray);
        hits += scene.brute_closest(&ray).is_some() as usize;
    }
    assert!(hits > 400, "{hits}");
    for scale in [1e-2, 1e3] {
        let mut mesh = heightfield(rng, 16, scale);
        mesh.crate_intersectors = true;
        let owned = build(&mesh, BuildQuality::Fast);
        for _ in 0..3000 {
            let ray = ray_at_shared_point(rng, &mesh, scale);
            assert_closest_agrees(&mesh, owned.as_bvh(), &ray);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The 4-wide BVH (converted from the binary one): the same answers, and the same safety

use whitted::bvh::{
    Bvh4, Bvh4Node, Bvh4Stack, Bvh8Stack, OwnedBvh4, OwnedBvh8, WideBvh, WideNode, WideStack,
    BVH4_STACK_SIZE, BVH8_STACK_SIZE, EMPTY_CHILD, EMPTY_SLOT,
};
use whitted::Triangle4;

fn to_bvh4(owned: &OwnedBvh) -> OwnedBvh4 {
    OwnedBvh4::from_bvh(&owned.as_bvh()).expect("a valid binary BVH converts")
}

/// The 4- or 8-wide BVH's nearest hit must be brute force's (as [`assert_closest_agrees`]).
fn assert_closest4_agrees<const W: usize>(scene: &Scene, bvh: WideBvh<'_, W>, ray: &Ray) {
    let got = bvh
        .closest_hit(ray, |id, r| scene.intersect(id, r))
        .unwrap();
    let want = scene.brute_closest(ray);
    match (got, want) {
        (None, None) => {}
        (Some((gi, gh)), Some((wi, wh))) => {
            assert_eq!(gh.t.to_bits(), wh.t.to_bits(), "t: {gi} vs {wi}, {ray:?}");
            if gi != wi {
                let tie = scene.intersect(gi, ray).map(|h| h.t.to_bits());
                assert_eq!(tie, Some(wh.t.to_bits()), "id {gi} vs {wi} for {ray:?}");
            }
        }
        (g, w) => panic!("bvh4 {g:?} vs brute force {w:?} for {ray:?}"),
    }
}

/// An `any_hit` walk that never stops visits every blocker of `ray` (brute force's `want`,
/// sorted) exactly once.
fn assert_blockers_visited_once<const W: usize>(
    scene: &Scene,
    bvh: WideBvh<'_, W>,
    ray: &Ray,
    want: &[u32],
) {
    let mut seen = Vec::new();
    bvh.any_hit(ray, |id| {
        if scene.intersect(id, ray).is_some() {
            seen.push(id);
        }
        false
    })
    .unwrap();
    seen.sort_unstable();
    assert_eq!(seen, want, "{W}-wide: every blocker visited once: {ray:?}");
}

/// A scalar ray/triangle test: `ray_triangle` (watertight) or `ray_triangle_fast`.
type TriangleFn = fn(&Ray, Vec3, Vec3, Vec3) -> Option<Hit>;

/// The nearest hit of `ray` among `tris` by brute force with `test`, `t_max` shrinking to each
/// hit; and whether any triangle lies on the ray's segment.
fn brute_force(tris: &[[Vec3; 3]], ray: &Ray, test: TriangleFn) -> (Option<(u32, Hit)>, bool) {
    let mut want: Option<(u32, Hit)> = None;
    let mut r = *ray;
    for (id, &[a, b, c]) in tris.iter().enumerate() {
        if let Some(h) = test(&r, a, b, c) {
            r.t_max = h.t;
            want = Some((id as u32, h));
        }
    }
    let occluded = tris.iter().any(|&[a, b, c]| test(ray, a, b, c).is_some());
    (want, occluded)
}

/// Asserts a block query's nearest hit equals brute force's: the same `t` to the bit, and
/// the very hit `test` gives for the triangle it names (on ties, another triangle than brute
/// force's may be named).
fn assert_nearest(
    got: Option<(u32, Hit)>,
    want: Option<(u32, Hit)>,
    tris: &[[Vec3; 3]],
    ray: &Ray,
    test: TriangleFn,
) {
    match (got, want) {
        (None, None) => {}
        (Some((gi, gh)), Some((wi, wh))) => {
            assert_eq!(gh.t.to_bits(), wh.t.to_bits(), "t: {gi} vs {wi}, {ray:?}");
            let [a, b, c] = tris[gi as usize];
            assert_eq!(Some(gh), test(ray, a, b, c), "{ray:?}");
        }
        (g, w) => panic!("blocks {g:?} vs brute force {w:?} for {ray:?}"),
    }
}

/// One triangle test's block queries along `ray`, checked and validated (`closest`: their
/// nearest hits, `occluded`: their occlusion answers), against brute force with `test`;
/// returns whether the ray's segment is occluded.
fn assert_side(
    tris: &[[Vec3; 3]],
    ray: &Ray,
    test: TriangleFn,
    closest: [Result<Option<(u32, Hit)>, BvhError>; 2],
    occluded: [Result<bool, BvhError>; 2],
) -> bool {
    let (want, occludes) = brute_force(tris, ray, test);
    let [got, valid] = closest;
    // The validated BVH's unchecked queries: the same answers, to the bit.
    assert_eq!(valid, got, "{ray:?}");
    assert_nearest(got.unwrap(), want, tris, ray, test);
    assert_eq!(occluded, [Ok(occludes); 2], "{ray:?}");
    occludes
}

/// `closest_triangle` / `occluded_triangles` over `Triangle4` blocks must equal brute force
/// with the crate's watertight `ray_triangle`, to the bit (t, u, v, point, normal), checked
/// and validated; and their Möller–Trumbore side (`*_fast_with`) brute force with
/// `ray_triangle_fast`. Returns whether the ray's segment is occluded (watertight).
fn assert_blocks_agree<const W: usize, const N: usize>(
    tris: &[[Vec3; 3]],
    bvh: WideBvh<'_, W>,
    blocks: &[Triangle4],
    stack: &mut WideStack<N>,
    ray: &Ray,
) -> bool {
    let valid = bvh.validated(tris.len()).unwrap();
    assert_side(
        tris,
        ray,
        whitted::ray_triangle_fast,
        [
            bvh.closest_triangle_fast_with(stack, ray, blocks),
            valid.closest_triangle_fast_with(stack, ray, blocks),
        ],
        [
            bvh.occluded_triangles_fast_with(stack, ray, blocks),
            valid.occluded_triangles_fast_with(stack, ray, blocks),
        ],
    );
    assert_side(
        tris,
        ray,
        whitted::ray_triangle,
        [
            bvh.closest_triangle_with(stack, ray, blocks),
            valid.closest_triangle_with(stack, ray, blocks),
        ],
        [
            bvh.occluded_triangles_with(stack, ray, blocks),
            valid.occluded_triangles_with(stack, ray, blocks),
        ],
    )
}

#[test]
fn bvh4_equals_brute_force() {
    let rng = &mut rng(21);
    let mut hits = 0;
    for (q, extent) in [
        (BuildQuality::VeryFast, 1.0),
        (BuildQuality::Medium, 1e4),
        (BuildQuality::Slow, 1e-2),
    ] {
        let scene = Scene::random(rng, 1500, 150, extent);
        let binary = build(&scene, q);
        let owned = to_bvh4(&binary);
        let bvh = owned.as_bvh4();
        assert_eq!(bvh.validate(scene.count()), Ok(()));
        let owned8 = OwnedBvh8::from_bvh(&binary.as_bvh()).unwrap();
        let bvh8 = owned8.as_bvh8();
        assert_eq!(bvh8.validate(scene.count()), Ok(()));
        assert!(owned8.nodes.len() < owned.nodes.len());
        for _ in 0..1500 {
            let ray = random_ray(rng, extent);
            assert_closest4_agrees(&scene, bvh, &ray);
            assert_closest4_agrees(&scene, bvh8, &ray);
            let want = scene.brute_hits(&ray);
            let got = bvh.any_hit(&ray, |id| scene.intersect(id, &ray).is_some());
            assert_eq!(got, Ok(!want.is_empty()), "{ray:?}");
            assert_blockers_visited_once(&scene, bvh, &ray, &want);
            assert_blockers_visited_once(&scene, bvh8, &ray, &want);
            hits += !want.is_empty() as usize;
        }
    }
    assert!(hits > 900, "{hits}");
}

/// A flat leaf box (one triangle in the plane z = -3) behind the ray's origin, on a segment
/// that starts at negative `t`: its far distance must be padded toward zero, not away from it
/// (the box tests' build for `t_min < 0`). Binary, 4- and 8-wide BVHs, generic and block
/// queries, against brute force.
#[test]
fn flat_leaf_box_behind_the_origin_is_hit() {
    let tri = [
        Vec3::new(-1.0, -1.0, -3.0),
        Vec3::new(1.0, -1.0, -3.0),
        Vec3::new(0.0, 1.0, -3.0),
    ];
    let scene = Scene {
        tris: vec![tri, tri.map(|v| v + Vec3::new(9.0, 9.0, 9.0))],
        spheres: vec![],
        crate_intersectors: false,
    };
    let binary = build(&scene, BuildQuality::Fast);
    let owned4 = build_bvh4_for(&scene.tris);
    let owned8 = whitted::bvh::build_bvh8(&scene.tris, &[], BuildQuality::Medium);
    let (blocks4, blocks8) = (
        owned4.triangle_blocks(&scene.tris),
        owned8.triangle_blocks(&scene.tris),
    );
    let (mut stack4, mut stack8) = (Bvh4Stack::new(), Bvh8Stack::new());
    let rng = &mut rng(31);
    let mut hits = 0;
    for _ in 0..2000 {
        let o = in_cube(rng, -20.0, 20.0);
        // Inside the triangle by a margin.
        let target = Vec3::new(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.5..0.0),
            -3.0,
        );
        // The triangle is at t = -1 along dir = o - target.
        let ray = Ray::segment(o, o - target, -2.0, f32::INFINITY);
        let want = scene.brute_closest(&ray);
        assert!(want.is_some_and(|(_, h)| h.t <= -1.0 + 1e-5), "{ray:?}");
        assert_closest_agrees(&scene, binary.as_bvh(), &ray);
        assert_closest4_agrees(&scene, to_bvh4(&binary).as_bvh4(), &ray);
        assert_closest4_agrees(
            &scene,
            OwnedBvh8::from_bvh(&binary.as_bvh()).unwrap().as_bvh8(),
            &ray,
        );
        assert!(assert_blocks_agree(
            &scene.tris,
            owned4.as_bvh4(),
            &blocks4,
            &mut stack4,
            &ray
        ));
        assert!(assert_blocks_agree(
            &scene.tris,
            owned8.as_bvh8(),
            &blocks8,
            &mut stack8,
            &ray
        ));
        hits += 1;
    }
    assert_eq!(hits, 2000);
}

#[test]
fn bvh4_triangle_blocks_equal_brute_force_bit_for_bit() {
    let rng = &mut rng(22);
    let (mut stack, mut stack8) = (Bvh4Stack::new(), Bvh8Stack::new());
    let mut occluded = 0;
    // Random soups at several scales, and meshes with rays through shared vertices and edges;
    // the 4-wide and the 8-wide BVH of each.
    for extent in [1e-3, 1.0, 1e5] {
        let scene = Scene::random(rng, 800, 0, extent);
        let owned = build_bvh4_for(&scene.tris);
        let blocks = owned.triangle_blocks(&scene.tris);
        let owned8 = whitted::bvh::build_bvh8(&scene.tris, &[], BuildQuality::Medium);
        let blocks8 = owned8.triangle_blocks(&scene.tris);
        for _ in 0..1500 {
            let ray = random_ray(rng, extent);
            let hit4 = assert_blocks_agree(&scene.tris, owned.as_bvh4(), &blocks, &mut stack, &ray);
            let hit8 =
                assert_blocks_agree(&scene.tris, owned8.as_bvh8(), &blocks8, &mut stack8, &ray);
            assert_eq!(hit4, hit8);
            occluded += hit4 as usize;
        }
    }
    for scale in [1e-2, 1.0, 1e3] {
        let mesh = heightfield(rng, 16, scale);
        let owned = build_bvh4_for(&mesh.tris);
        let blocks = owned.triangle_blocks(&mesh.tris);
        let owned8 = whitted::bvh::build_bvh8(&mesh.tris, &[], BuildQuality::Medium);
        let blocks8 = owned8.triangle_blocks(&mesh.tris);
        for _ in 0..3000 {
            let ray = ray_at_shared_point(rng, &mesh, scale);
            let hit4 = assert_blocks_agree(&mesh.tris, owned.as_bvh4(), &blocks, &mut stack, &ray);
            let hit8 =
                assert_blocks_agree(&mesh.tris, owned8.as_bvh8(), &blocks8, &mut stack8, &ray);
            assert_eq!(hit4, hit8);
            occluded += hit4 as usize;
        }
    }
    assert!(occluded > 9000, "{occluded}");
}

fn build_bvh4_for(tris: &[[Vec3; 3]]) -> OwnedBvh4 {
    whitted::bvh::build_bvh4(tris, &[], BuildQuality::Medium)
}

#[test]
fn bvh4_empty_and_tiny_scenes() {
    let empty = OwnedBvh4::from_bvh(&Bvh::new(&[], &[])).unwrap();
    assert!(empty.nodes.is_empty());
    assert_eq!(empty.as_bvh4().closest_triangle(&unit_ray(), &[]), Ok(None));
    let tri = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
    let one = build_bvh4_for(&tri);
    let blocks = one.triangle_blocks(&tri);
    let ray = Ray::new(Vec3::new(0.25, 0.25, 2.0), -Vec3::Z);
    let (id, hit) = one
        .as_bvh4()
        .closest_triangle(&ray, &blocks)
        .unwrap()
        .unwrap();
    assert_eq!((id, hit.t, hit.u, hit.v), (0, 2.0, 0.25, 0.25));
    // Invalid rays hit nothing and do not error.
    for bad in [
        Ray::new(Vec3::NAN, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
    ] {
        assert_eq!(one.as_bvh4().closest_triangle(&bad, &blocks), Ok(None));
        assert_eq!(one.as_bvh4().occluded_triangles(&bad, &blocks), Ok(false));
    }
}

fn node4(children: &[(u32, u32)]) -> Bvh4Node {
    node_w(children)
}

fn node_w<const W: usize>(children: &[(u32, u32)]) -> WideNode<W> {
    let mut n = WideNode::EMPTY;
    for (i, &(child, count)) in children.iter().enumerate() {
        n.set_child(i, [0.0; 3], [1.0; 3], child, count);
    }
    n
}

/// Both generic queries and both block queries on an unvalidated 4-wide BVH (they must
/// return, not panic or hang).
fn run_queries4(bvh: Bvh4<'_>, blocks: &[Triangle4]) -> [Result<bool, BvhError>; 4] {
    let ray = unit_ray();
    let mut calls = 0usize;
    let closest = bvh.closest_hit(&ray, hit_at_4_plus_id(&mut calls));
    let bound = 4 * bvh.nodes.len() * bvh.primitive_indices.len().max(1);
    assert!(calls <= bound, "{calls} intersect calls > {bound}");
    [
        closest.map(|h| h.is_some()),
        bvh.any_hit(&ray, |_| false),
        bvh.closest_triangle(&ray, blocks).map(|h| h.is_some()),
        bvh.occluded_triangles(&ray, blocks),
    ]
}

#[test]
fn bvh4_malformed_is_an_error() {
    let blocks = [Triangle4::new(&[(0, [Vec3::ZERO, Vec3::X, Vec3::Y])])];
    let e = |e: BvhError| [Err(e); 4];
    // An inner child past the end.
    let nodes = [node4(&[(7, 0), (0, 4)])];
    let bvh = Bvh4::new(&nodes, &[0, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT]);
    assert_eq!(bvh.validate(1), Err(BvhError::ChildOutOfRange));
    assert_eq!(run_queries4(bvh, &blocks), e(BvhError::ChildOutOfRange));
    // A self-loop and a two-node cycle.
    for nodes in [
        vec![node4(&[(0, 0)])],
        vec![node4(&[(1, 0)]), node4(&[(0, 0)])],
    ] {
        let bvh = Bvh4::new(&nodes, &[]);
        assert_eq!(bvh.validate(0), Err(BvhError::Cycle));
        assert_eq!(run_queries4(bvh, &blocks), e(BvhError::Cycle));
    }
    // A leaf past primitive_indices (and past the blocks), and a huge count.
    for (first, count) in [(4, 4), (0, u32::MAX), (u32::MAX, 4)] {
        let nodes = [node4(&[(first, count)])];
        let bvh = Bvh4::new(&nodes, &[0, 1, 2, 3]);
        assert_eq!(bvh.validate(4), Err(BvhError::LeafOutOfRange));
        assert_eq!(run_queries4(bvh, &blocks), e(BvhError::LeafOutOfRange));
    }
    // A leaf that is not whole blocks: fine for the generic queries, an error for blocks.
    let nodes = [node4(&[(1, 2)])];
    let bvh = Bvh4::new(&nodes, &[0, 0, 0, 0]);
    assert_eq!(bvh.validate(1), Ok(()));
    let [c, a, cb, ob] = run_queries4(bvh, &blocks);
    assert_eq!((c, a), (Ok(true), Ok(false)));
    assert_eq!(
        (cb, ob),
        (Err(BvhError::LeafOutOfRange), Err(BvhError::LeafOutOfRange))
    );
    // A primitive id out of range; padding slots are fine.
    let nodes = [node4(&[(0, 4)])];
    assert_eq!(
        Bvh4::new(&nodes, &[0, 9, EMPTY_SLOT, EMPTY_SLOT]).validate(2),
        Err(BvhError::PrimitiveOutOfRange)
    );
    assert_eq!(
        Bvh4::new(&nodes, &[0, 1, EMPTY_SLOT, EMPTY_SLOT]).validate(2),
        Ok(())
    );
    // An empty child must have the inverted infinite box: one a ray can enter is an error,
    // in validate and in traversal.
    let mut nodes = [node4(&[(1, 0)]), node4(&[(0, 4)])];
    assert_eq!(Bvh4::new(&nodes, &[0; 4]).validate(1), Ok(()));
    let mut open_empty = nodes;
    open_empty[0] = Bvh4Node::EMPTY;
    open_empty[0].set_child(3, [0.0; 3], [1.0; 3], 1, 0);
    open_empty[0].min = [[0.0; 4]; 3]; // empty children 0..3 now enter first (ties: index)
    open_empty[0].max = [[1.0; 4]; 3];
    let bvh = Bvh4::new(&open_empty, &[0; 4]);
    assert_eq!(bvh.validate(1), Err(BvhError::ChildOutOfRange));
    assert_eq!(run_queries4(bvh, &blocks), e(BvhError::ChildOutOfRange));
    // NaN and un-nested boxes.
    nodes[1].max[1][0] = 2.0;
    assert_eq!(
        Bvh4::new(&nodes, &[0; 4]).validate(1),
        Err(BvhError::BoxNotNested)
    );
    nodes[1].max[1][0] = f32::NAN;
    assert_eq!(
        Bvh4::new(&nodes, &[0; 4]).validate(1),
        Err(BvhError::NanBox)
    );
    // An "empty" child marker with a leaf count is a leaf, not empty.
    let nodes = [node4(&[(EMPTY_CHILD, 4)])];
    assert_eq!(
        Bvh4::new(&nodes, &[0; 4]).validate(1),
        Err(BvhError::LeafOutOfRange)
    );
}

/// A chain of inner nodes `depth` deep (the last holds a leaf).
fn chain4(depth: usize) -> Vec<Bvh4Node> {
    let mut nodes: Vec<Bvh4Node> = (0..depth).map(|i| node4(&[(i as u32 + 1, 0)])).collect();
    nodes.push(node4(&[(0, 4)]));
    nodes
}

#[test]
fn bvh4_depth_limit_and_stack() {
    let idx = [0u32; 4];
    let ok = chain4(MAX_TRAVERSAL_DEPTH);
    assert_eq!(Bvh4::new(&ok, &idx).validate(1), Ok(()));
    let deep = chain4(MAX_TRAVERSAL_DEPTH + 1);
    assert_eq!(Bvh4::new(&deep, &idx).validate(1), Err(BvhError::TooDeep));
    full_chain_fills_the_stack::<4, BVH4_STACK_SIZE>();
    full_chain_fills_the_stack::<8, BVH8_STACK_SIZE>();
}

/// A full `W`-wide chain at the depth limit: `W - 1` pending siblings per level fit the stack
/// of `N` entries exactly as its bound says, and one level more overflows it and says so.
fn full_chain_fills_the_stack<const W: usize, const N: usize>() {
    let d = MAX_TRAVERSAL_DEPTH;
    // Leaves own distinct slots (shared slots would be reported as a cycle).
    let leaf = |i: usize, k: usize| ((4 * (W * i + k)) as u32, 4);
    let level = |i: usize, next: (u32, u32)| {
        let children: Vec<(u32, u32)> = (0..W)
            .map(|k| if k == 0 { next } else { leaf(i, k) })
            .collect();
        node_w::<W>(&children)
    };
    let nodes: Vec<WideNode<W>> = (0..=d)
        .map(|i| level(i, if i < d { (i as u32 + 1, 0) } else { leaf(i, 0) }))
        .collect();
    let idx = vec![0u32; 4 * W * (d + 2)];
    // Every box is entered at t = 4: ties keep child order, so the inner child 0 is
    // descended into and the W - 1 leaves of every level stay pending.
    let bvh = WideBvh::new(&nodes, &idx);
    assert_eq!(bvh.validate(1), Ok(()));
    assert_eq!(N, (W - 1) * (d + 1));
    let mut stack = WideStack::<N>::new();
    let mut leaves = 0;
    assert_eq!(
        bvh.visit_leaves_with(&mut stack, &unit_ray(), |_, _, _| {
            leaves += 1;
            false
        }),
        Ok(false)
    );
    assert_eq!(leaves, (W - 1) * d + W);
    // One level deeper (unvalidated) must overflow the stack and say so.
    let mut deeper = nodes.clone();
    let last = deeper.len() as u32;
    deeper
        .last_mut()
        .unwrap()
        .set_child(0, [0.0; 3], [1.0; 3], last, 0);
    deeper.push(level(d + 1, leaf(d + 1, 0)));
    let r = WideBvh::new(&deeper, &idx).visit_leaves_with(&mut stack, &unit_ray(), |_, _, _| false);
    assert_eq!(r, Err(BvhError::StackOverflow));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    /// Random field mutations of a valid 4-wide BVH: validate and all four queries always
    /// return, and a BVH that validates never errors during traversal.
    #[test]
    fn mutated_bvh4_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..10, 0usize..4, any::<u32>()), 1..4),
        ray_seed in any::<u64>(),
    ) {
        let (scene, owned) = fuzz_scene();
        mutated_wide_bvh_never_panics(scene, &to_bvh4(owned), &edits, ray_seed, &mut Bvh4Stack::new())?;
    }

    /// The same for the 8-wide BVH.
    #[test]
    fn mutated_bvh8_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..10, 0usize..8, any::<u32>()), 1..4),
        ray_seed in any::<u64>(),
    ) {
        let (scene, owned) = fuzz_scene();
        let owned8 = OwnedBvh8::from_bvh(&owned.as_bvh()).unwrap();
        mutated_wide_bvh_never_panics(scene, &owned8, &edits, ray_seed, &mut Bvh8Stack::new())?;
    }
}

/// Applies `edits` (node, field, lane, value) to a copy of `owned`, then validates and runs
/// the four queries on a few rays: none may panic or hang, and a BVH that validates never
/// errors (except block queries on a leaf a count edit misaligned).
fn mutated_wide_bvh_never_panics<const W: usize, const N: usize>(
    scene: &Scene,
    owned: &whitted::bvh::OwnedWideBvh<W>,
    edits: &[(prop::sample::Index, usize, usize, u32)],
    ray_seed: u64,
    stack: &mut WideStack<N>,
) -> Result<(), TestCaseError> {
    let blocks = owned.triangle_blocks(&scene.tris);
    let mut nodes = owned.nodes.clone();
    let mut idx = owned.primitive_indices.clone();
    for &(at, field, lane, value) in edits {
        let n = at.get_mut(&mut nodes);
        let small = value % (nodes_len_hint() as u32);
        match field {
            0..=2 => n.min[field][lane] = f32::from_bits(value),
            3..=5 => n.max[field - 3][lane] = f32::from_bits(value),
            6 => n.child[lane] = small,
            7 => n.count[lane] = value % 9,
            8 => {
                let k = value as usize % idx.len().max(1);
                if let Some(s) = idx.get_mut(k) {
                    *s = small;
                }
            }
            _ => {
                let m = nodes.len();
                nodes.truncate(1 + value as usize % m);
            }
        }
    }
    let bvh = WideBvh::new(&nodes, &idx);
    let valid = bvh.validate(scene.count());
    let trusted = bvh.validated(scene.count());
    prop_assert_eq!(trusted.map(|_| ()), valid);
    let rng = &mut rng(ray_seed);
    for _ in 0..4 {
        let ray = random_ray(rng, 2.0);
        let closest = bvh.closest_hit(&ray, |id, r| scene.intersect(id, r));
        let any = bvh.any_hit(&ray, |id| scene.intersect(id, &ray).is_some());
        let cb = bvh.closest_triangle_with(stack, &ray, &blocks);
        let ob = bvh.occluded_triangles_with(stack, &ray, &blocks);
        if valid.is_ok() {
            prop_assert!(closest.is_ok() && any.is_ok());
            // Blocks may still be misaligned by a count edit; anything else is fine.
            prop_assert!(cb.is_ok() || cb == Err(BvhError::LeafOutOfRange));
            prop_assert!(ob.is_ok() || ob == Err(BvhError::LeafOutOfRange));
        }
        // A mutated tree that validates: the unchecked queries give the same answers (here,
        // where they trust the tree, an unsound validation would read out of bounds).
        if let Ok(trusted) = &trusted {
            prop_assert_eq!(trusted.closest_triangle_with(stack, &ray, &blocks), cb);
            prop_assert_eq!(trusted.occluded_triangles_with(stack, &ray, &blocks), ob);
        }
    }
    Ok(())
}
