//! The spatial-split build (`BuildQuality::Spatial`): its trees cover every point of every
//! triangle with a leaf box that names it, keep spheres whole, stay within the reference bound
//! and the traversal's depth, are the same bits every time, and give the nearest hits and
//! occlusion answers of brute force through the binary, 4-wide and 8-wide walks, on slanted
//! walls among clutter (which make it split), adversarial inputs and coordinates from 1e-30 to 1e30.
#![cfg(feature = "obvhs")]

mod common;

use common::cases::in_cube;
use common::{binary_depth, intersect_primitive, rng, Rng};
use rand::RngExt;
use whitted::bvh::{
    build_bvh, build_bvh4, build_bvh8, BuildQuality, Bvh4Stack, Bvh8Stack, OwnedBvh,
    MAX_TRAVERSAL_DEPTH,
};
use whitted::{Ray, Vec3};

const SPATIAL: BuildQuality = BuildQuality::Spatial;

// ---------------------------------------------------------------------------------------------
// Fixtures

/// An architectural soup in the cube `[-s, s]^3`: `n / 40` large slanted triangles across it
/// (2 s long, up to 0.3 s wide: walls and beams whose boxes overlap everything) among `n`
/// small ones (up to 0.1 s). The kind of scene spatial splits are for.
fn architecture(r: &mut Rng, n: usize, s: f32) -> Vec<[Vec3; 3]> {
    let mut tris = Vec::with_capacity(n + n / 40);
    for _ in 0..n / 40 {
        let a = in_cube(r, -s, s);
        let dir = in_cube(r, -1.0, 1.0).normalize_or(Vec3::X);
        let b = a + dir * r.random_range(s..2.0 * s);
        let c = a + in_cube(r, -0.3 * s, 0.3 * s);
        tris.push([a, b, c]);
    }
    for _ in 0..n {
        let a = in_cube(r, -s, s);
        tris.push([
            a,
            a + in_cube(r, -0.1 * s, 0.1 * s),
            a + in_cube(r, -0.1 * s, 0.1 * s),
        ]);
    }
    tris
}

/// The nearest hit of `ray` among `tris` (then `spheres`, ids after the triangles) by brute
/// force, and whether anything lies on its segment.
fn brute(tris: &[[Vec3; 3]], spheres: &[(Vec3, f32)], ray: &Ray) -> (Option<f32>, bool) {
    let t = (0..(tris.len() + spheres.len()) as u32)
        .filter_map(|id| intersect_primitive(tris, spheres, id, ray).map(|h| h.t))
        .reduce(f32::min);
    (t, t.is_some())
}

/// How often each primitive id appears in the leaves.
fn reference_counts(owned: &OwnedBvh, primitives: usize) -> Vec<usize> {
    let mut counts = vec![0; primitives];
    for &id in &owned.bvh2.primitive_indices {
        counts[id as usize] += 1;
    }
    counts
}

/// Rays from the cube `center + [-2s, 2s]^3`, half of them aimed at a point of a random
/// triangle.
fn rays(r: &mut Rng, tris: &[[Vec3; 3]], center: Vec3, s: f32, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|i| {
            let o = center + in_cube(r, -2.0 * s, 2.0 * s);
            let dir = if i % 2 == 0 && !tris.is_empty() {
                let [a, b, c] = tris[r.random_range(0..tris.len())];
                let (u, v) = (r.random_range(0.0f32..0.5), r.random_range(0.0f32..0.5));
                a + (b - a) * u + (c - a) * v - o
            } else {
                in_cube(r, -1.0, 1.0)
            };
            Ray::new(o, dir)
        })
        .collect()
}

/// Every walk over the spatial-split trees of `tris` and `spheres` gives brute force's
/// nearest hit (to the bit) and occlusion answer; returns how many rays hit.
fn assert_walks_match_brute_force(
    tris: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    rays: &[Ray],
) -> usize {
    let n = tris.len() + spheres.len();
    let binary = build_bvh(tris, spheres, SPATIAL);
    let binary = binary.as_bvh();
    binary.validate(n).unwrap();
    let (w4, w8) = (
        build_bvh4(tris, spheres, SPATIAL),
        build_bvh8(tris, spheres, SPATIAL),
    );
    let (v4, v8) = (
        w4.as_bvh4().validated(n).unwrap(),
        w8.as_bvh8().validated(n).unwrap(),
    );
    let (b4, b8) = (w4.triangle_blocks(tris), w8.triangle_blocks(tris));
    let (mut s4, mut s8) = (Bvh4Stack::new(), Bvh8Stack::new());
    let f = |id: u32, ray: &Ray| intersect_primitive(tris, spheres, id, ray);
    let mut hits = 0;
    for ray in rays {
        let (want, occluded) = brute(tris, spheres, ray);
        let bits = |t: Option<f32>| t.map(f32::to_bits);
        let t2 = binary.closest_hit(ray, f).unwrap().map(|(_, h)| h.t);
        assert_eq!(bits(t2), bits(want), "binary: {ray:?}");
        assert_eq!(
            binary.any_hit(ray, |id| f(id, ray).is_some()),
            Ok(occluded),
            "{ray:?}"
        );
        for (name, t, o) in [
            (
                "4-wide",
                w4.as_bvh4().closest_hit(ray, f),
                w4.as_bvh4().any_hit(ray, |id| f(id, ray).is_some()),
            ),
            (
                "8-wide",
                w8.as_bvh8().closest_hit(ray, f),
                w8.as_bvh8().any_hit(ray, |id| f(id, ray).is_some()),
            ),
        ] {
            assert_eq!(
                bits(t.unwrap().map(|(_, h)| h.t)),
                bits(want),
                "{name}: {ray:?}"
            );
            assert_eq!(o, Ok(occluded), "{name}: {ray:?}");
        }
        if spheres.is_empty() {
            // The triangle-block walks (the trace's path).
            let t4 = v4
                .closest_triangle_with(&mut s4, ray, &b4)
                .unwrap()
                .map(|(_, h)| h.t);
            let t8 = v8
                .closest_triangle_with(&mut s8, ray, &b8)
                .unwrap()
                .map(|(_, h)| h.t);
            assert_eq!(
                (bits(t4), bits(t8)),
                (bits(want), bits(want)),
                "blocks: {ray:?}"
            );
            assert_eq!(v4.occluded_triangles_with(&mut s4, ray, &b4), Ok(occluded));
            assert_eq!(v8.occluded_triangles_with(&mut s8, ray, &b8), Ok(occluded));
        }
        hits += want.is_some() as usize;
    }
    hits
}

// ---------------------------------------------------------------------------------------------
// Structure

#[test]
fn empty_and_single_primitive() {
    assert!(build_bvh(&[], &[], SPATIAL).bvh2.nodes.is_empty());
    let one = build_bvh(&[[Vec3::ZERO, Vec3::X, Vec3::Y]], &[], SPATIAL);
    assert_eq!(one.bvh2.nodes.len(), 1);
    assert_eq!(one.bvh2.primitive_indices, [0]);
    // Invalid primitives are left out, as by the PLOC build.
    let nan = [
        [Vec3::NAN, Vec3::X, Vec3::Y],
        [Vec3::ZERO, Vec3::X, Vec3::Y],
    ];
    let owned = build_bvh(&nan, &[(Vec3::ZERO, -1.0)], SPATIAL);
    assert_eq!(owned.bvh2.primitive_indices, [1]);
}

/// Large slanted triangles make it split (more references than triangles), within the bound
/// of twice as many; every triangle keeps at least one reference.
#[test]
fn walls_are_split_within_the_reference_bound() {
    let tris = architecture(&mut rng(1), 2000, 10.0);
    let owned = build_bvh(&tris, &[], SPATIAL);
    owned.as_bvh().validate(tris.len()).unwrap();
    let counts = reference_counts(&owned, tris.len());
    let refs: usize = counts.iter().sum();
    assert!(counts.iter().all(|&c| c >= 1));
    assert!(
        refs > tris.len() + tris.len() / 50,
        "{refs} references: few splits"
    );
    assert!(refs <= 2 * tris.len(), "{refs} references");
    // The PLOC build of the same triangles: each exactly once.
    let ploc = build_bvh(&tris, &[], BuildQuality::VerySlow);
    assert!(reference_counts(&ploc, tris.len()).iter().all(|&c| c == 1));
}

/// Every point of every triangle (dyadic barycentric samples, exact in f64) lies in the box
/// of a leaf that names the triangle: what the walks need to find every hit.
#[test]
fn leaf_boxes_cover_every_triangle() {
    for (seed, s) in [(2, 10.0f32), (3, 1e30), (4, 1e-30)] {
        let tris = architecture(&mut rng(seed), 400, s);
        let owned = build_bvh(&tris, &[], SPATIAL);
        let bvh = owned.as_bvh();
        let mut boxes: Vec<Vec<([f64; 3], [f64; 3])>> = vec![Vec::new(); tris.len()];
        for node in bvh.nodes.iter().filter(|n| n.is_leaf()) {
            let (lo, hi) = (
                node.aabb_min().as_dvec3().to_array(),
                node.aabb_max().as_dvec3().to_array(),
            );
            let first = node.first_index as usize;
            for &id in &bvh.primitive_indices[first..first + node.prim_count as usize] {
                boxes[id as usize].push((lo, hi));
            }
        }
        for (id, [a, b, c]) in tris.iter().map(|t| t.map(|p| p.as_dvec3())).enumerate() {
            for i in 0..=16 {
                for j in 0..=16 - i {
                    let (u, v) = (i as f64 / 16.0, j as f64 / 16.0);
                    let p = (a + (b - a) * u + (c - a) * v).to_array();
                    let inside = |(lo, hi): &([f64; 3], [f64; 3])| {
                        (0..3).all(|k| lo[k] <= p[k] && p[k] <= hi[k])
                    };
                    assert!(
                        boxes[id].iter().any(inside),
                        "scale {s}: triangle {id} at ({u}, {v}) uncovered"
                    );
                }
            }
        }
    }
}

/// Spheres are never split: each sphere id appears exactly once, also among straddling
/// walls; the mixed tree's walks give brute force's answers.
#[test]
fn spheres_are_never_split() {
    let mut r = rng(5);
    let tris = architecture(&mut r, 1200, 10.0);
    let spheres: Vec<(Vec3, f32)> = (0..40)
        .map(|_| (in_cube(&mut r, -10.0, 10.0), r.random_range(0.5f32..4.0)))
        .collect();
    let owned = build_bvh(&tris, &spheres, SPATIAL);
    let counts = reference_counts(&owned, tris.len() + spheres.len());
    assert!(
        counts[tris.len()..].iter().all(|&c| c == 1),
        "{:?}",
        &counts[tris.len()..]
    );
    assert!(
        counts[..tris.len()].iter().sum::<usize>() > tris.len(),
        "no triangle split"
    );
    let rays = rays(&mut r, &tris, Vec3::ZERO, 10.0, 1500);
    assert!(assert_walks_match_brute_force(&tris, &spheres, &rays) > 500);
}

/// Chains the SAH would build (nested triangles halving in size), 2000 coincident copies of
/// one triangle and a fan of 600 slivers through one point (every plane straddled) stay
/// within the traversal's depth and the reference bound, and walk like brute force.
#[test]
fn adversarial_inputs_stay_within_the_depth() {
    let nested: Vec<[Vec3; 3]> = (0..120)
        .map(|i| {
            let s = 0.5f32.powi(i);
            [Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(0.0, s, s)]
        })
        .collect();
    let coincident = vec![[Vec3::ZERO, Vec3::X, Vec3::Y]; 2000];
    let mut r = rng(6);
    let fan: Vec<[Vec3; 3]> = (0..600)
        .map(|_| {
            let d = in_cube(&mut r, -1.0, 1.0).normalize_or(Vec3::X) * 10.0;
            [-d, d, d + in_cube(&mut r, -0.1, 0.1)]
        })
        .collect();
    for (name, tris) in [("nested", nested), ("coincident", coincident), ("fan", fan)] {
        let owned = build_bvh(&tris, &[], SPATIAL);
        let bvh = owned.as_bvh();
        assert_eq!(bvh.validate(tris.len()), Ok(()), "{name}");
        assert!(
            binary_depth(&bvh) <= MAX_TRAVERSAL_DEPTH,
            "{name}: depth {}",
            binary_depth(&bvh)
        );
        let refs = owned.bvh2.primitive_indices.len();
        assert!(
            refs >= tris.len() && refs <= 2 * tris.len(),
            "{name}: {refs} references"
        );
        let rays = rays(&mut r, &tris, Vec3::ZERO, 2.0, 300);
        assert!(
            assert_walks_match_brute_force(&tris, &[], &rays) > 100,
            "{name}"
        );
    }
}

#[test]
fn the_same_bits_every_time() {
    let tris = architecture(&mut rng(7), 1200, 10.0);
    let (a, b) = (
        build_bvh8(&tris, &[], SPATIAL),
        build_bvh8(&tris, &[], SPATIAL),
    );
    // Debug prints each f32 in its shortest round-trip form: equal text, equal bits.
    assert_eq!(format!("{:?}", a.nodes), format!("{:?}", b.nodes));
    assert_eq!(a.primitive_indices, b.primitive_indices);
    assert!(!a.nodes.is_empty());
}

// ---------------------------------------------------------------------------------------------
// Hits

/// Walls and clutter at unit scale, at 1e30, 1e-30 and 5e37 (where areas overflow f32), and
/// 1e6 away from the origin: every walk gives brute force's nearest hit to the bit, and its
/// occlusion answer.
#[test]
fn walks_match_brute_force_at_every_scale() {
    for (seed, s, offset) in [
        (8, 10.0f32, 0.0f32),
        (9, 1e30, 0.0),
        (10, 1e-30, 0.0),
        (11, 10.0, 1e6),
        (12, 5e37, 0.0),
    ] {
        let mut r = rng(seed);
        let tris: Vec<[Vec3; 3]> = architecture(&mut r, 1200, s)
            .into_iter()
            .map(|t| t.map(|p| p + Vec3::splat(offset)))
            .collect();
        let rays = rays(&mut r, &tris, Vec3::splat(offset), s, 2000);
        let hits = assert_walks_match_brute_force(&tris, &[], &rays);
        assert!(hits > 700, "scale {s}, offset {offset}: {hits} hits");
    }
}
