//! The closest-hit packet queries (`ValidWideBvh::closest_triangles_packets` and its
//! Möller–Trumbore twin) answer every ray exactly as the single-ray queries do, primitive and
//! hit bit for bit: on the procedural mesh (primary rays from a camera, diffuse bounces from
//! their hits, incoherent rays with invalid ones and segments starting behind their origin),
//! on a random soup, on a spatial-split tree (references duplicated across leaves), on tiles
//! whose shared edges the rays hit exactly (ties between primitives at the same `t`), and on
//! a tie that the packet meets in another order than the single-ray walk; batches of every
//! length; an empty tree misses every ray; a 4-wide tree answers ray by ray; a truncated block
//! array is reported.
#![cfg(feature = "obvhs")]

mod common;

#[allow(dead_code)] // procedural_mesh and bounds are used
#[path = "../examples/common/mesh.rs"]
mod mesh;

use common::cases::{batch_slices, in_cube, incoherent_segments, unit_dvec};
use common::{rng, Rng};
use rand::RngExt;
use whitted::bvh::{
    build_bvh8, BuildQuality, Bvh8, Bvh8Node, Bvh8PacketStack, Bvh8Stack, BvhError, ValidBvh8,
    EMPTY_SLOT,
};
use whitted::{Hit, Ray, Triangle4, Vec3};

type Nearest = Option<(u32, Hit)>;

/// The procedural ~100k-triangle mesh without its zero-area triangles, as vertex triples,
/// and its bounds (`mesh::bounds`).
fn procedural_mesh() -> (Vec<[Vec3; 3]>, (Vec3, Vec3)) {
    let mesh = mesh::procedural_mesh();
    let tris = mesh.iter().map(|t| [t.a, t.b, t.c]).collect();
    (tris, mesh::bounds(&mesh))
}

/// Primary rays: an `n` x `n` pixel grid, row by row, from an eye above and in front of the
/// box `lo..hi` toward its middle.
fn primary_rays(lo: Vec3, hi: Vec3, n: usize) -> Vec<Ray> {
    let (mid, size) = (0.5 * (lo + hi), hi - lo);
    let eye = mid + Vec3::new(0.3 * size.x, 0.6 * size.y, 1.5 * size.z.max(size.x));
    let (right, up) = (Vec3::X * 0.6 * size.x, Vec3::Y * 0.6 * size.y);
    let mut rays = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (u, v) = (
                (i as f32 + 0.5) / n as f32 - 0.5,
                0.5 - (j as f32 + 0.5) / n as f32,
            );
            let target = mid + right * (2.0 * u) + up * (2.0 * v);
            rays.push(Ray::new(eye, (target - eye).normalize()));
        }
    }
    rays
}

/// A diffuse bounce from each hit of `answers` (in their order, as a renderer issues them):
/// from the hit point, lifted off the surface, in a random direction on the side the ray came
/// from.
fn bounce_rays(rng: &mut Rng, rays: &[Ray], answers: &[Nearest], lift: f32) -> Vec<Ray> {
    rays.iter()
        .zip(answers)
        .filter_map(|(ray, a)| {
            let (_, hit) = (*a)?;
            let n = if hit.normal.dot(ray.dir) < 0.0 {
                hit.normal
            } else {
                -hit.normal
            };
            let mut d = unit_dvec(rng).as_vec3();
            if d.dot(n) < 0.0 {
                d = -d;
            }
            Some(Ray::segment(hit.point + n * lift, d, 0.0, f32::INFINITY))
        })
        .collect()
}

/// An answer's bits (the primitive, and the hit's every field), so that equal means equal
/// to the bit.
fn bits(a: &Nearest) -> Option<(u32, [u32; 9])> {
    a.map(|(id, h)| {
        let f = [
            h.t, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z, h.u, h.v,
        ];
        (id, f.map(f32::to_bits))
    })
}

/// Both packet queries against their single-ray queries, on the whole batch and on a few
/// odd-sized slices of it; returns the single-ray answers of each test (watertight,
/// Möller–Trumbore).
fn check(valid: &ValidBvh8<'_>, blocks: &[Triangle4], rays: &[Ray]) -> [Vec<Nearest>; 2] {
    let mut stack = Bvh8Stack::new();
    let mut scratch = Bvh8PacketStack::new();
    [false, true].map(|fast| {
        let want: Vec<Nearest> = rays
            .iter()
            .map(|r| {
                if fast {
                    valid.closest_triangle_fast_with(&mut stack, r, blocks)
                } else {
                    valid.closest_triangle_with(&mut stack, r, blocks)
                }
                .unwrap()
            })
            .collect();
        for slice in batch_slices(rays.len()) {
            let (start, end) = (slice.start, slice.end);
            let batch = &rays[slice];
            // Stale answers must be overwritten.
            let stale = Some((
                7,
                Hit {
                    t: 1.0,
                    point: Vec3::ONE,
                    normal: Vec3::X,
                    u: 0.0,
                    v: 0.0,
                },
            ));
            let mut got = vec![stale; batch.len()];
            if fast {
                valid.closest_triangles_fast_packets(&mut scratch, batch, blocks, &mut got)
            } else {
                valid.closest_triangles_packets(&mut scratch, batch, blocks, &mut got)
            }
            .unwrap();
            for (i, (g, w)) in got.iter().zip(&want[start..end]).enumerate() {
                assert_eq!(
                    bits(g),
                    bits(w),
                    "fast {fast}, ray {} {:?}",
                    start + i,
                    batch[i]
                );
            }
        }
        want
    })
}

/// How many answers hit something.
fn hits(answers: &[Nearest]) -> usize {
    answers.iter().filter(|a| a.is_some()).count()
}

#[test]
fn packets_answer_as_single_rays_on_the_procedural_mesh() {
    let (tris, (lo, hi)) = procedural_mesh();
    let mut r = rng(0x7c1a);
    for quality in [BuildQuality::Medium, BuildQuality::Spatial] {
        let owned = build_bvh8(&tris, &[], quality);
        let blocks = owned.triangle_blocks(&tris);
        let valid = owned.as_bvh8().validated(tris.len()).unwrap();
        let primary = primary_rays(lo, hi, 72);
        let [want, _] = check(&valid, &blocks, &primary);
        // Both answers occur often, so the comparison above decides something.
        let h = hits(&want);
        assert!(h > 1000 && h < 5000, "{quality:?}: {h} of 5184");
        let bounces = bounce_rays(&mut r, &primary, &want, 1e-4 * (hi - lo).length());
        let [want, _] = check(&valid, &blocks, &bounces);
        let h = hits(&want);
        assert!(
            h > 100 && h + 100 < bounces.len(),
            "{quality:?}: {h} of {}",
            bounces.len()
        );
        let random = incoherent_segments(&mut r, lo, hi, 3000);
        let [want, _] = check(&valid, &blocks, &random);
        let h = hits(&want);
        assert!(h > 100 && h < 2900, "{quality:?}: {h} of 3000");
    }
}

#[test]
fn packets_answer_as_single_rays_on_a_random_soup() {
    let mut r = rng(0x51de);
    let tris: Vec<[Vec3; 3]> = (0..3000)
        .map(|_| {
            let a = in_cube(&mut r, -10.0, 10.0);
            [
                a,
                a + in_cube(&mut r, -1.0, 1.0),
                a + in_cube(&mut r, -1.0, 1.0),
            ]
        })
        .collect();
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let random = incoherent_segments(&mut r, Vec3::splat(-10.0), Vec3::splat(10.0), 4000);
    let [want, _] = check(&valid, &blocks, &random);
    let h = hits(&want);
    assert!(h > 100 && h < 3900, "{h} of 4000");
}

/// A floor of `n` x `n` unit tiles at `z = 0`, each two triangles split along its diagonal.
fn tiles(n: usize) -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32, j as f32);
            let p = |dx: f32, dy: f32| Vec3::new(x + dx, y + dy, 0.0);
            tris.push([p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)]);
            tris.push([p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
        }
    }
    tris
}

#[test]
fn packets_answer_ties_as_single_rays_do() {
    // Rays that meet the floor exactly on tile edges and diagonals (several primitives at the
    // same `t`), mixed in each packet with oblique rays, which change the packet's order.
    let n = 40;
    let tris = tiles(n);
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let mut r = rng(0x71e5);
    let mut rays = Vec::new();
    for k in 0..4000 {
        let (i, j) = (
            r.random_range(1..n as u32) as f32,
            r.random_range(1..n as u32) as f32,
        );
        let f: f32 = r.random();
        let o = match k % 4 {
            0 => Vec3::new(i, j, 2.0),         // a tile corner: four or more triangles
            1 => Vec3::new(i, j - f, 2.0),     // a tile edge
            2 => Vec3::new(i - f, j - f, 2.0), // a diagonal
            _ => Vec3::new(i - f, j - 0.5 * f, 3.0),
        };
        let d = if k % 4 == 3 {
            Vec3::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0), -1.0).normalize()
        } else {
            -Vec3::Z
        };
        rays.push(Ray::new(o, d));
    }
    let [want, fast] = check(&valid, &blocks, &rays);
    assert!(hits(&want) > 3500 && hits(&fast) > 3500);
    // Ties are there to decide: on the corner rays, more than one triangle is hit at the
    // nearest t (brute force).
    let mut tied = 0;
    for ray in rays.iter().step_by(4).take(200) {
        let pre = whitted::WatertightRay::new(ray);
        let ts: Vec<f32> = tris
            .iter()
            .filter_map(|&[a, b, c]| whitted::ray_triangle_pre(&pre, ray, a, b, c).map(|h| h.t))
            .collect();
        let min = ts.iter().copied().fold(f32::INFINITY, f32::min);
        tied += usize::from(ts.iter().filter(|&&t| t == min).count() > 1);
    }
    assert!(tied > 150, "{tied} of 200");
}

#[test]
fn a_tie_met_in_another_order_is_answered_as_the_single_ray_walk_answers_it() {
    // The same triangle (ids 0 and 1) in two leaves. Ray A, down from (0.25, 0.25), enters
    // leaf 1's taller box first (t = 0.5, against 1 for leaf 0's flat box): its single-ray walk
    // keeps id 1 and rejects id 0 at the same t. Ray B enters leaf 0 at t = 0.1 and misses
    // leaf 1, so the packet of A and B visits leaf 0 first, where A meets id 0 first.
    let tri = [
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(2.0, 0.0, -1.0),
        Vec3::new(0.0, 2.0, -1.0),
    ];
    let blocks = [Triangle4::new(&[(0, tri)]), Triangle4::new(&[(1, tri)])];
    let mut root = Bvh8Node::EMPTY;
    root.set_child(0, [0.0, 0.0, -1.0], [2.0, 2.0, -1.0], 0, 4);
    root.set_child(1, [0.0, 0.0, -1.0], [1.0, 1.0, -0.5], 4, 4);
    let nodes = [root];
    let slots = [
        0, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT, 1, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT,
    ];
    let valid = Bvh8::new(&nodes, &slots).validated(2).unwrap();
    let a = Ray::new(Vec3::new(0.25, 0.25, 0.0), -Vec3::Z);
    let b = Ray::new(Vec3::new(1.5, 0.2, -0.9), -Vec3::Z);
    let mut stack = Bvh8Stack::new();
    let single = valid
        .closest_triangle_with(&mut stack, &a, &blocks)
        .unwrap();
    assert_eq!(single.map(|(id, h)| (id, h.t)), Some((1, 1.0)));
    for rays in [[a, b], [b, a]] {
        let [want, _] = check(&valid, &blocks, &rays);
        assert_eq!(
            want.iter()
                .map(|w| w.map(|(id, _)| id))
                .collect::<Vec<_>>()
                .len(),
            2
        );
    }
}

#[test]
fn an_empty_tree_misses_every_ray() {
    let valid = Bvh8::new(&[], &[]).validated(0).unwrap();
    let rays = incoherent_segments(&mut rng(3), Vec3::splat(-1.0), Vec3::splat(1.0), 19);
    let [want, fast] = check(&valid, &[], &rays);
    assert_eq!(hits(&want) + hits(&fast), 0);
}

#[test]
fn four_wide_trees_answer_ray_by_ray() {
    let tris = tiles(12);
    let owned = whitted::bvh::build_bvh4(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh4().validated(tris.len()).unwrap();
    let rays = incoherent_segments(
        &mut rng(12),
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::new(12.0, 12.0, 3.0),
        500,
    );
    let mut stack = whitted::bvh::Bvh4Stack::new();
    let mut out = vec![None; rays.len()];
    valid
        .closest_triangles_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out)
        .unwrap();
    for (ray, o) in rays.iter().zip(&out) {
        let want = valid
            .closest_triangle_with(&mut stack, ray, &blocks)
            .unwrap();
        assert_eq!(bits(o), bits(&want));
    }
    assert!(hits(&out) > 20 && hits(&out) < 480, "{} of 500", hits(&out));
}

#[test]
fn packets_report_a_truncated_block_array() {
    let tris = tiles(20);
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let short = &blocks[..blocks.len() / 2];
    let rays = primary_rays(Vec3::ZERO, Vec3::new(20.0, 20.0, 0.0), 12);
    let mut stack = Bvh8Stack::new();
    let single: Vec<_> = rays
        .iter()
        .map(|r| valid.closest_triangle_with(&mut stack, r, short))
        .collect();
    assert!(single.contains(&Err(BvhError::LeafOutOfRange)));
    let mut out = vec![None; rays.len()];
    let status =
        valid.closest_triangles_packets(&mut Bvh8PacketStack::default(), &rays, short, &mut out);
    assert_eq!(status, Err(BvhError::LeafOutOfRange));
    // The rays of a packet whose rays all succeeded alone answer as they did.
    let mut compared = 0;
    for (chunk, answers) in single.chunks(8).zip(out.chunks(8)) {
        if chunk.iter().all(Result::is_ok) {
            for (s, o) in chunk.iter().zip(answers) {
                assert_eq!(s.as_ref().map(bits), Ok(bits(o)));
                compared += 1;
            }
        }
    }
    assert!(compared > 0);
}
