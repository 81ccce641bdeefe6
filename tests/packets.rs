//! The packet occlusion queries (`ValidWideBvh::occluded_triangles_packets` and its
//! Möller–Trumbore twin) answer every ray exactly as the single-ray queries do: on the
//! procedural mesh and a random soup, for coherent shadow rays toward a light, incoherent rays
//! in every octant, segments starting behind their origin, invalid rays and batch lengths that
//! are not multiples of eight; a truncated block array is reported as the single-ray query
//! reports it; an empty tree answers every ray `false`.
#![cfg(feature = "obvhs")]

mod common;

#[allow(dead_code)] // procedural_mesh and bounds are used
#[path = "../examples/common/mesh.rs"]
mod mesh;

use common::cases::{batch_slices, in_cube, incoherent_segments};
use common::{rng, Rng};
use whitted::bvh::{
    build_bvh8, BuildQuality, Bvh8, Bvh8PacketStack, Bvh8Stack, BvhError, ValidBvh8,
};
use whitted::{Ray, Triangle4, Vec3};

/// The procedural ~100k-triangle mesh without its zero-area triangles, as vertex triples,
/// and its bounds (`mesh::bounds`).
fn procedural_mesh() -> (Vec<[Vec3; 3]>, (Vec3, Vec3)) {
    let mesh = mesh::procedural_mesh();
    let tris = mesh.iter().map(|t| [t.a, t.b, t.c]).collect();
    (tris, mesh::bounds(&mesh))
}

/// `n` random triangles of size up to 1 in the cube `[-extent, extent]³`.
fn soup(rng: &mut Rng, n: usize, extent: f32) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let a = in_cube(rng, -extent, extent);
            [a, a + in_cube(rng, -1.0, 1.0), a + in_cube(rng, -1.0, 1.0)]
        })
        .collect()
}

/// Coherent shadow segments: from a grid of points on the plane `y = y0` (row by row, as
/// pixels) toward `light`, ending just short of it.
fn shadow_rays(lo: Vec3, hi: Vec3, y0: f32, light: Vec3, n: usize) -> Vec<Ray> {
    let mut rays = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let p = Vec3::new(lo.x + u * (hi.x - lo.x), y0, lo.z + v * (hi.z - lo.z));
            let d = light - p;
            rays.push(Ray::segment(p, d, 1e-4, 0.999));
        }
    }
    rays
}

/// Both packet queries against their single-ray queries, on the whole batch and on a few
/// odd-sized slices of it; returns how many rays each found occluded.
fn check(valid: &ValidBvh8<'_>, blocks: &[Triangle4], rays: &[Ray]) -> [usize; 2] {
    let mut stack = Bvh8Stack::new();
    let mut scratch = Bvh8PacketStack::new();
    let mut occluded = [0; 2];
    for (k, fast) in [false, true].into_iter().enumerate() {
        let want: Vec<bool> = rays
            .iter()
            .map(|r| {
                if fast {
                    valid.occluded_triangles_fast_with(&mut stack, r, blocks)
                } else {
                    valid.occluded_triangles_with(&mut stack, r, blocks)
                }
                .unwrap()
            })
            .collect();
        occluded[k] = want.iter().filter(|&&o| o).count();
        for slice in batch_slices(rays.len()) {
            let (start, end) = (slice.start, slice.end);
            let batch = &rays[slice];
            // Stale answers must be overwritten.
            let mut got = vec![true; batch.len()];
            if fast {
                valid.occluded_triangles_fast_packets(&mut scratch, batch, blocks, &mut got)
            } else {
                valid.occluded_triangles_packets(&mut scratch, batch, blocks, &mut got)
            }
            .unwrap();
            for (i, (g, w)) in got.iter().zip(&want[start..end]).enumerate() {
                assert_eq!(g, w, "fast {fast}, ray {} {:?}", start + i, batch[i]);
            }
        }
    }
    occluded
}

#[test]
fn packets_answer_as_single_rays_on_the_procedural_mesh() {
    let (tris, (lo, hi)) = procedural_mesh();
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let light = Vec3::new(0.3 * lo.x + 0.7 * hi.x, hi.y + 2.0, 0.6 * lo.z + 0.4 * hi.z);
    let shadow = shadow_rays(lo, hi, 0.5 * (lo.y + hi.y), light, 60);
    let [a, b] = check(&valid, &blocks, &shadow);
    // Both answers occur often, so the comparison above decides something.
    assert!(
        a > 200 && a < 3400 && b > 200 && b < 3400,
        "{a} {b} of 3600"
    );
    let random = incoherent_segments(&mut rng(0x9ac4e7), lo, hi, 3000);
    let [a, b] = check(&valid, &blocks, &random);
    assert!(
        a > 100 && a < 2900 && b > 100 && b < 2900,
        "{a} {b} of 3000"
    );
}

#[test]
fn packets_answer_as_single_rays_on_a_random_soup() {
    let mut r = rng(0x51de);
    let tris = soup(&mut r, 3000, 10.0);
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let (lo, hi) = (Vec3::splat(-10.0), Vec3::splat(10.0));
    let shadow = shadow_rays(lo, hi, 0.0, Vec3::new(1.0, 14.0, -2.0), 50);
    let [a, _] = check(&valid, &blocks, &shadow);
    assert!(a > 100 && a < 2400, "{a} of 2500");
    let random = incoherent_segments(&mut r, lo, hi, 4000);
    let [a, _] = check(&valid, &blocks, &random);
    assert!(a > 100 && a < 3900, "{a} of 4000");
}

#[test]
fn four_wide_trees_answer_ray_by_ray() {
    // No packets for 4-wide trees: the single-ray query of each ray.
    let tris = soup(&mut rng(11), 800, 6.0);
    let owned = whitted::bvh::build_bvh4(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh4().validated(tris.len()).unwrap();
    let rays = incoherent_segments(&mut rng(12), Vec3::splat(-6.0), Vec3::splat(6.0), 500);
    let mut stack = whitted::bvh::Bvh4Stack::new();
    let mut out = vec![false; rays.len()];
    valid
        .occluded_triangles_packets(&mut Bvh8PacketStack::new(), &rays, &blocks, &mut out)
        .unwrap();
    let mut occluded = 0;
    for (ray, o) in rays.iter().zip(&out) {
        assert_eq!(
            valid.occluded_triangles_with(&mut stack, ray, &blocks),
            Ok(*o)
        );
        occluded += usize::from(*o);
    }
    assert!(occluded > 20 && occluded < 480, "{occluded} of 500");
}

#[test]
fn packets_report_a_truncated_block_array() {
    let tris = soup(&mut rng(7), 500, 5.0);
    let owned = build_bvh8(&tris, &[], BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let valid = owned.as_bvh8().validated(tris.len()).unwrap();
    let short = &blocks[..blocks.len() / 2];
    let rays = shadow_rays(Vec3::splat(-5.0), Vec3::splat(5.0), 0.0, Vec3::Y * 9.0, 12);
    let mut stack = Bvh8Stack::new();
    let single: Vec<_> = rays
        .iter()
        .map(|r| valid.occluded_triangles_with(&mut stack, r, short))
        .collect();
    assert!(single.contains(&Err(BvhError::LeafOutOfRange)));
    let mut out = vec![true; rays.len()];
    let status =
        valid.occluded_triangles_packets(&mut Bvh8PacketStack::default(), &rays, short, &mut out);
    assert_eq!(status, Err(BvhError::LeafOutOfRange));
    // The rays whose single-ray query succeeded in a packet without error answer as it did;
    // every answer is written.
    for (chunk, answers) in single.chunks(8).zip(out.chunks(8)) {
        if chunk.iter().all(Result::is_ok) {
            for (s, o) in chunk.iter().zip(answers) {
                assert_eq!(s, &Ok(*o));
            }
        }
    }
}

#[test]
fn an_empty_tree_occludes_nothing() {
    // The empty scene: no root node for a packet walk to read (it once read node 0 anyway).
    let valid = Bvh8::new(&[], &[]).validated(0).unwrap();
    let rays = incoherent_segments(&mut rng(3), Vec3::splat(-1.0), Vec3::splat(1.0), 19);
    for fast in [false, true] {
        let mut out = vec![true; rays.len()];
        let mut scratch = Bvh8PacketStack::new();
        if fast {
            valid.occluded_triangles_fast_packets(&mut scratch, &rays, &[], &mut out)
        } else {
            valid.occluded_triangles_packets(&mut scratch, &rays, &[], &mut out)
        }
        .unwrap();
        assert_eq!(out, vec![false; rays.len()], "fast {fast}");
    }
}
