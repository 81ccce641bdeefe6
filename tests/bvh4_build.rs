//! The host-side conversion of binary BVHs into 4-wide ones (`OwnedBvh4::from_bvh`,
//! `build_bvh4`): structure checked against the binary BVH it came from, on random soups, a
//! grid mesh, tiny and duplicated inputs, spheres mixed in, and malformed binary BVHs; hits
//! checked against the binary traversal and brute force.
//!
//! The one-off measurement (node count, lane fill, bytes per triangle, conversion time on a
//! ~100k-triangle mesh; `WHITTED_BVH4_MESH=path.obj[.zst]` adds an OBJ mesh):
//! `cargo test --release --test bvh4_build -- --ignored --nocapture`.
#![cfg(feature = "obvhs")]

mod common;

#[allow(dead_code)] // load_obj and procedural_mesh are used
#[path = "../examples/common/mesh.rs"]
mod mesh;

use common::cases::in_cube;
use common::{binary_depth, intersect_primitive, rng, Rng};
use proptest::prelude::*;
use rand::RngExt;
use std::time::Instant;
use whitted::bvh::{
    build_bvh, build_bvh4, build_bvh4_with_params, BuildQuality, Bvh, Bvh4, Bvh4Node, BvhError,
    BvhNode, OwnedBvh, OwnedBvh4, EMPTY_CHILD, EMPTY_SLOT, MAX_TRAVERSAL_DEPTH,
};
use whitted::{Ray, Vec3};

// ---------------------------------------------------------------------------------------------
// Fixtures

fn soup(rng: &mut Rng, n: usize, extent: f32) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let a = in_cube(rng, -extent, extent);
            let size = rng.random_range(0.01f32..1.0);
            [
                a,
                a + in_cube(rng, -size, size),
                a + in_cube(rng, -size, size),
            ]
        })
        .collect()
}

fn sphere_soup(rng: &mut Rng, n: usize, extent: f32) -> Vec<(Vec3, f32)> {
    (0..n)
        .map(|_| {
            (
                in_cube(rng, -extent, extent),
                rng.random_range(0.01f32..1.0),
            )
        })
        .collect()
}

/// A `n x n` quad grid over a heightfield, two triangles per quad.
fn grid(n: usize) -> Vec<[Vec3; 3]> {
    let p = |i: usize, j: usize| {
        let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
        Vec3::new(x, 0.1 * (7.0 * x).sin() * (5.0 * z).cos(), z)
    };
    let mut tris = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            tris.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
            tris.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    tris
}

/// The bench's procedural ~100k-triangle mesh (`examples/common/mesh.rs`): a 160x160
/// heightfield and 48 bumpy spheres, without their zero-area pole triangles.
fn procedural_mesh() -> Vec<[Vec3; 3]> {
    mesh::procedural_mesh()
        .iter()
        .map(|t| [t.a, t.b, t.c])
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Structural checks

type Box3 = ([f32; 3], [f32; 3]);

fn contains((lo, hi): Box3, (plo, phi): Box3) -> bool {
    (0..3).all(|k| lo[k] >= plo[k] && hi[k] <= phi[k])
}

/// The exact box of triangle `id` or, past the triangles, the f64 box `c ± r` of sphere `id`
/// rounded outward to f32 (the box build_bvh must contain).
fn prim_box(tris: &[[Vec3; 3]], spheres: &[(Vec3, f32)], id: u32) -> Box3 {
    let id = id as usize;
    if let Some([a, b, c]) = tris.get(id) {
        return (a.min(*b).min(*c).to_array(), a.max(*b).max(*c).to_array());
    }
    let (c, r) = spheres[id - tris.len()];
    let (lo, hi) = (c.to_array(), c.to_array());
    let down = |x: f32| {
        let v = x as f64 - r as f64;
        let f = v as f32;
        if f as f64 > v {
            f32::from_bits(if f > 0.0 {
                f.to_bits() - 1
            } else {
                f.to_bits() + 1
            })
        } else {
            f
        }
    };
    let up = |x: f32| {
        let v = x as f64 + r as f64;
        let f = v as f32;
        if (f as f64) < v {
            f32::from_bits(if f >= 0.0 {
                f.to_bits() + 1
            } else {
                f.to_bits() - 1
            })
        } else {
            f
        }
    };
    (lo.map(down), hi.map(up))
}

/// What a check found, for the fill reports.
#[derive(Debug, Default)]
struct Shape {
    nodes: usize,
    leaves: usize,
    depth: usize,
    fill: f32,
}

/// Every structural promise of `OwnedBvh4::from_bvh` on `wide`, converted from `binary`
/// over the primitives `tris` then `spheres`.
fn check(binary: &Bvh<'_>, wide: &OwnedBvh4, tris: &[[Vec3; 3]], spheres: &[(Vec3, f32)]) -> Shape {
    let prim_count = tris.len() + spheres.len();
    assert_eq!(wide.as_bvh4().validate(prim_count), Ok(()));
    assert_eq!(wide.primitive_indices.len() % 4, 0);
    if binary.nodes.is_empty() {
        assert!(wide.nodes.is_empty() && wide.primitive_indices.is_empty());
        return Shape {
            fill: wide.lane_fill(),
            ..Shape::default()
        };
    }
    // Walk the 4-wide tree: each node reached once, parents before children, leaves aligned.
    let mut reached = vec![false; wide.nodes.len()];
    let mut ranges = Vec::new();
    let mut depth = 0;
    // (node, its depth, the box its parent gives it; the root's is everything)
    let everything = ([f32::NEG_INFINITY; 3], [f32::INFINITY; 3]);
    let mut stack = vec![(0usize, 0usize, everything)];
    while let Some((i, d, parent_box)) = stack.pop() {
        assert!(!reached[i], "node {i} reached twice");
        reached[i] = true;
        depth = depth.max(d);
        let node: &Bvh4Node = &wide.nodes[i];
        let used = (0..4).filter(|&c| !node.is_empty(c)).count();
        assert!(used >= 1);
        // Used children first, then the empty ones.
        assert!((0..used).all(|c| !node.is_empty(c)) && (used..4).all(|c| node.is_empty(c)));
        for c in 0..used {
            let child_box = node.child_box(c);
            assert!(
                contains(child_box, parent_box),
                "child box outside its parent"
            );
            let (child, count) = (node.child[c] as usize, node.count[c] as usize);
            if count == 0 {
                assert!(child > i, "child {child} before its parent {i}");
                stack.push((child, d + 1, child_box));
            } else {
                assert_eq!((child % 4, count % 4), (0, 0), "leaf range not 4-aligned");
                let slots = &wide.primitive_indices[child..child + count];
                let used_slots = slots.iter().filter(|&&s| s != EMPTY_SLOT).count();
                assert!(
                    used_slots > 0 && used_slots + 4 > count,
                    "a block of padding only"
                );
                // Padding only at the end of a leaf.
                assert!(slots[used_slots..].iter().all(|&s| s == EMPTY_SLOT));
                for &id in &slots[..used_slots] {
                    let pb = prim_box(tris, spheres, id);
                    assert!(contains(pb, child_box), "leaf box misses primitive {id}");
                }
                ranges.push((child, count));
            }
        }
    }
    assert!(reached.iter().all(|&r| r), "unreachable 4-wide nodes");
    // The leaves' ranges tile the slots exactly.
    ranges.sort();
    let mut next = 0;
    for &(first, count) in &ranges {
        assert_eq!(first, next, "leaf ranges overlap or leave a gap");
        next += count;
    }
    assert_eq!(next, wide.primitive_indices.len());
    // The binary BVH's ids, each exactly once.
    let mut ours: Vec<u32> = wide
        .primitive_indices
        .iter()
        .copied()
        .filter(|&s| s != EMPTY_SLOT)
        .collect();
    let mut theirs = binary.primitive_indices.to_vec();
    ours.sort_unstable();
    theirs.sort_unstable();
    assert_eq!(ours, theirs);
    assert!(depth <= binary_depth(binary) && depth <= MAX_TRAVERSAL_DEPTH);
    // The nodes and slot counts are as small as the layout allows: at most one node per
    // binary inner node, at most 3 padding slots per leaf.
    let binary_inner = binary.nodes.iter().filter(|n| !n.is_leaf()).count();
    assert!(wide.nodes.len() <= binary_inner.max(1));
    assert!(wide.primitive_indices.len() <= ours.len() + 3 * ranges.len());
    Shape {
        nodes: wide.nodes.len(),
        leaves: ranges.len(),
        depth,
        fill: wide.lane_fill(),
    }
}

/// Builds binary and 4-wide BVHs over the scene and checks the conversion.
fn build_and_check(tris: &[[Vec3; 3]], spheres: &[(Vec3, f32)], quality: BuildQuality) -> Shape {
    let binary = build_bvh(tris, spheres, quality);
    let wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    check(&binary.as_bvh(), &wide, tris, spheres)
}

// ---------------------------------------------------------------------------------------------
// Structure

#[test]
fn empty_binary_gives_empty_nodes() {
    let wide = OwnedBvh4::from_bvh(&Bvh::new(&[], &[])).unwrap();
    assert_eq!(wide, OwnedBvh4::default());
    assert_eq!(wide.as_bvh4().validate(0), Ok(()));
    assert!(build_bvh4(&[], &[], BuildQuality::Medium).nodes.is_empty());
    assert_eq!(wide.lane_fill(), 1.0);
}

#[test]
fn leaf_root_gives_one_leaf_child() {
    let tri = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
    let binary = build_bvh(&tri, &[], BuildQuality::Medium);
    assert!(binary.as_bvh().nodes[0].is_leaf());
    let wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    assert_eq!(wide.nodes.len(), 1);
    let root = wide.nodes[0];
    assert_eq!((root.child[0], root.count[0]), (0, 4));
    assert_eq!(root.child_box(0), ([0.0; 3], [1.0, 1.0, 0.0]));
    assert!((1..4).all(|c| root.is_empty(c)));
    assert_eq!(
        wide.primitive_indices,
        [0, EMPTY_SLOT, EMPTY_SLOT, EMPTY_SLOT]
    );
    assert_eq!(wide.lane_fill(), 0.25);
    check(&binary.as_bvh(), &wide, &tri, &[]);
}

#[test]
fn hand_built_binary_collapses_by_area() {
    // root -> (big inner A, small inner B); A -> (leaf 0, leaf 1); B -> (leaf 2, leaf 3).
    // Opening A (larger) then B gives four leaves; merging is off here so each stays alone.
    let n = |lo: f32, hi: f32, first: u32, count: u32| {
        BvhNode::leaf(Vec3::splat(lo), Vec3::splat(hi), first, count)
    };
    let nodes = [
        n(0.0, 10.0, 1, 0),
        n(0.0, 8.0, 3, 0),
        n(8.0, 10.0, 5, 0),
        n(0.0, 1.0, 0, 3),
        n(7.0, 8.0, 3, 3),
        n(8.0, 9.0, 6, 3),
        n(9.0, 10.0, 9, 3),
    ];
    let idx: Vec<u32> = (0..12).collect();
    let bvh = Bvh::new(&nodes, &idx);
    let wide = OwnedBvh4::from_bvh(&bvh).unwrap();
    assert_eq!(wide.nodes.len(), 1);
    let root = wide.nodes[0];
    // A's children take its place (slots 0, 1), then B's (slots 2, 3); 3 prims pad to 4.
    assert_eq!(root.child, [0, 4, 8, 12]);
    assert_eq!(root.count, [4; 4]);
    assert_eq!(root.child_box(1), ([7.0; 3], [8.0; 3]));
    assert_eq!(wide.primitive_indices[4..8], [3, 4, 5, EMPTY_SLOT]);
    assert_eq!(wide.as_bvh4().validate(12), Ok(()));

    // Sibling leaves of 1 + 2 primitives merge into one block (box = the union) when the
    // union's half area (2x2 + 2x2 + 2x2 = 12) is at most the sum of theirs (12 + 8)...
    let b = |lo: [f32; 3], hi: [f32; 3], first: u32, count: u32| {
        BvhNode::leaf(Vec3::from(lo), Vec3::from(hi), first, count)
    };
    let nodes = [
        n(0.0, 2.0, 1, 0),
        b([0.0; 3], [2.0; 3], 0, 1),
        b([0.0, 0.0, 1.0], [2.0; 3], 1, 2),
    ];
    let wide = OwnedBvh4::from_bvh(&Bvh::new(&nodes, &[5, 6, 7])).unwrap();
    let root = wide.nodes[0];
    assert_eq!((root.child[0], root.count[0]), (0, 4));
    assert!((1..4).all(|c| root.is_empty(c)));
    assert_eq!(root.child_box(0), ([0.0; 3], [2.0; 3]));
    assert_eq!(wide.primitive_indices, [5, 6, 7, EMPTY_SLOT]);
    // ... but not when it is larger (27 > 3 + 3): testing the union would cost more.
    let nodes = [n(0.0, 3.0, 1, 0), n(0.0, 1.0, 0, 1), n(2.0, 3.0, 1, 2)];
    let wide = OwnedBvh4::from_bvh(&Bvh::new(&nodes, &[5, 6, 7])).unwrap();
    let root = wide.nodes[0];
    const E: u32 = EMPTY_SLOT;
    assert_eq!(
        (&root.child[..2], &root.count[..2]),
        (&[0, 4][..], &[4, 4][..])
    );
    assert_eq!(root.child_box(1), ([2.0; 3], [3.0; 3]));
    assert_eq!(wide.primitive_indices, [5, E, E, E, 6, 7, E, E]);
}

#[test]
fn large_binary_leaf_pads_to_whole_blocks() {
    let n = |lo: f32, hi: f32, first: u32, count: u32| {
        BvhNode::leaf(Vec3::splat(lo), Vec3::splat(hi), first, count)
    };
    let nodes = [n(0.0, 4.0, 1, 0), n(0.0, 1.0, 0, 7), n(3.0, 4.0, 7, 2)];
    let idx: Vec<u32> = (0..9).collect();
    let wide = OwnedBvh4::from_bvh(&Bvh::new(&nodes, &idx)).unwrap();
    let root = wide.nodes[0];
    assert_eq!(root.child[..2], [0, 8]);
    assert_eq!(root.count[..2], [8, 4]);
    assert_eq!(wide.primitive_indices.len(), 12);
    assert_eq!(wide.primitive_indices[7], EMPTY_SLOT);
    assert_eq!(wide.lane_fill(), 0.75);
}

#[test]
fn malformed_binary_is_rejected() {
    let leaf = BvhNode::leaf(Vec3::ZERO, Vec3::ONE, 0, 1);
    // The padding id itself cannot be a primitive id.
    let r = OwnedBvh4::from_bvh(&Bvh::new(&[leaf], &[EMPTY_SLOT]));
    assert_eq!(r, Err(BvhError::PrimitiveOutOfRange));
    assert_eq!(
        OwnedBvh4::from_bvh(&Bvh::new(&[leaf], &[u32::MAX - 1])).map(|w| w.nodes.len()),
        Ok(1)
    );
    // Validation errors pass through: a cycle, a child out of range, a NaN box, a loose box.
    let inner = BvhNode::inner(Vec3::ZERO, Vec3::ONE, 0);
    assert_eq!(
        OwnedBvh4::from_bvh(&Bvh::new(&[inner, leaf], &[0])),
        Err(BvhError::Cycle)
    );
    assert_eq!(
        OwnedBvh4::from_bvh(&Bvh::new(&[BvhNode::inner(Vec3::ZERO, Vec3::ONE, 1)], &[])),
        Err(BvhError::ChildOutOfRange)
    );
    let nan = BvhNode::leaf(Vec3::splat(f32::NAN), Vec3::ONE, 0, 1);
    assert_eq!(
        OwnedBvh4::from_bvh(&Bvh::new(&[nan], &[0])),
        Err(BvhError::NanBox)
    );
    let loose = BvhNode::leaf(Vec3::ZERO, Vec3::splat(2.0), 0, 1);
    let nodes = [BvhNode::inner(Vec3::ZERO, Vec3::ONE, 1), leaf, loose];
    assert_eq!(
        OwnedBvh4::from_bvh(&Bvh::new(&nodes, &[0, 1])),
        Err(BvhError::BoxNotNested)
    );
}

#[test]
fn tiny_scenes() {
    let mut r = rng(41);
    for n in [1, 2, 3, 4, 5, 8, 9, 17] {
        let tris = soup(&mut r, n, 10.0);
        for q in [
            BuildQuality::VeryFast,
            BuildQuality::Medium,
            BuildQuality::Slow,
            BuildQuality::VerySlow,
        ] {
            let s = build_and_check(&tris, &[], q);
            assert!(s.nodes >= 1);
            // Up to 4 primitives in one merged leaf at the root.
            if n <= 4 {
                assert_eq!(s.nodes, 1);
            }
        }
    }
}

#[test]
fn random_soups_and_spheres() {
    let mut r = rng(42);
    for (n_tris, n_spheres, extent) in [(1000, 0, 10.0), (0, 500, 50.0), (700, 300, 5.0)] {
        let tris = soup(&mut r, n_tris, extent);
        let spheres = sphere_soup(&mut r, n_spheres, extent);
        let s = build_and_check(&tris, &spheres, BuildQuality::Medium);
        println!("soup {n_tris} tris + {n_spheres} spheres: {s:?}");
        assert!(s.fill > 0.5, "{s:?}");
    }
}

#[test]
fn grid_mesh() {
    let tris = grid(40);
    for q in [BuildQuality::Fast, BuildQuality::Medium] {
        let binary = build_bvh(&tris, &[], q);
        let s = check(
            &binary.as_bvh(),
            &OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap(),
            &tris,
            &[],
        );
        println!(
            "grid 3200 tris {q:?}: {s:?}, binary depth {}",
            binary_depth(&binary.as_bvh())
        );
        // A 4-wide tree over n primitives has at least n / 4 / 3 inner nodes, and here about
        // half the binary tree's depth.
        assert!(s.nodes >= 3200 / 16 && s.depth < binary_depth(&binary.as_bvh()));
    }
}

#[test]
fn duplicated_triangles_and_invalid_primitives() {
    // 300 identical triangles: obvhs chains them, build_bvh falls back to a balanced tree
    // (after reinsertion too, which the slowest preset runs over every node).
    let tris = vec![[Vec3::ZERO, Vec3::X, Vec3::Y]; 300];
    for q in [BuildQuality::Medium, BuildQuality::VerySlow] {
        let s = build_and_check(&tris, &[], q);
        assert!(s.depth <= MAX_TRAVERSAL_DEPTH, "{q:?}: {s:?}");
    }
    // Invalid primitives are left out of the binary tree, so out of the 4-wide one too.
    let mut tris = soup(&mut rng(43), 50, 3.0);
    tris[7][1] = Vec3::NAN;
    let spheres = [
        (Vec3::ZERO, 1.0),
        (Vec3::ONE, -1.0),
        (Vec3::X, f32::INFINITY),
    ];
    let binary = build_bvh(&tris, &spheres, BuildQuality::Medium);
    let wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    check(&binary.as_bvh(), &wide, &tris, &spheres);
    for id in [7, 51, 52] {
        assert!(!wide.primitive_indices.contains(&id));
    }
    assert!(wide.primitive_indices.contains(&50));
}

#[test]
fn build_bvh4_matches_its_parts() {
    let tris = soup(&mut rng(44), 400, 10.0);
    let spheres = sphere_soup(&mut rng(45), 40, 10.0);
    let mut params = BuildQuality::Medium.params();
    params.max_prims_per_leaf = whitted::bvh::BVH4_LEAF_PRIMS;
    assert_eq!(
        build_bvh4(&tris, &spheres, BuildQuality::Medium),
        build_bvh4_with_params(&tris, &spheres, params)
    );
    // Deterministic: the same input gives the same BVH.
    assert_eq!(
        build_bvh4(&tris, &spheres, BuildQuality::Medium),
        build_bvh4(&tris, &spheres, BuildQuality::Medium)
    );
    // Leaves of the 4-primitive binary build never need two blocks.
    let wide = build_bvh4(&tris, &spheres, BuildQuality::Medium);
    assert!(wide.nodes.iter().all(|n| n.count.iter().all(|&c| c <= 4)));
    let binary = build_bvh(&tris, &spheres, BuildQuality::Medium);
    let wide8 = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    assert!(wide8.nodes.iter().any(|n| n.count.contains(&8)));
}

#[test]
fn triangle_blocks_follow_the_slots() {
    let tris = soup(&mut rng(46), 300, 10.0);
    let spheres = sphere_soup(&mut rng(47), 30, 10.0);
    let wide = build_bvh4(&tris, &spheres, BuildQuality::Medium);
    let blocks = wide.triangle_blocks(&tris);
    assert_eq!(blocks.len() * 4, wide.primitive_indices.len());
    let mut triangle_lanes = 0;
    for (k, block) in blocks.iter().enumerate() {
        for lane in 0..4 {
            let id = wide.primitive_indices[4 * k + lane];
            match block.lane(lane) {
                Some((lane_id, v)) => {
                    assert_eq!(lane_id, id);
                    assert_eq!(v, tris[id as usize]);
                    triangle_lanes += 1;
                }
                None => assert!(id == EMPTY_SLOT || id as usize >= tris.len()),
            }
        }
    }
    assert_eq!(triangle_lanes, tris.len());
    // Bytes: nodes, slots and blocks.
    assert_eq!(
        wide.memory_bytes(),
        128 * wide.nodes.len() + 4 * wide.primitive_indices.len() + 208 * blocks.len()
    );
}

// ---------------------------------------------------------------------------------------------
// Hits: the conversion loses nothing traversal needs

#[test]
fn hits_match_binary_traversal_and_brute_force() {
    let mut r = rng(48);
    let tris = soup(&mut r, 600, 5.0);
    let spheres = sphere_soup(&mut r, 60, 5.0);
    let binary: OwnedBvh = build_bvh(&tris, &spheres, BuildQuality::Medium);
    let wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
    let wide4: Bvh4<'_> = wide.as_bvh4();
    let blocks = wide.triangle_blocks(&tris);
    let mut hits = 0;
    for _ in 0..3000 {
        let ray = Ray::new(in_cube(&mut r, -8.0, 8.0), in_cube(&mut r, -1.0, 1.0));
        let f = |id: u32, ray: &Ray| intersect_primitive(&tris, &spheres, id, ray);
        let brute = (0..(tris.len() + spheres.len()) as u32)
            .filter_map(|id| f(id, &ray).map(|h| h.t))
            .fold(f32::INFINITY, f32::min);
        let t2 = binary
            .as_bvh()
            .closest_hit(&ray, f)
            .unwrap()
            .map(|(_, h)| h.t);
        let t4 = wide4.closest_hit(&ray, f).unwrap().map(|(_, h)| h.t);
        assert_eq!(t4.map(f32::to_bits), t2.map(f32::to_bits));
        assert_eq!(t4.unwrap_or(f32::INFINITY).to_bits(), brute.to_bits());
        hits += t4.is_some() as usize;
        // The triangle-block path finds the nearest triangle of the same tree.
        let tri_brute = (0..tris.len() as u32)
            .filter_map(|id| f(id, &ray).map(|h| h.t))
            .fold(f32::INFINITY, f32::min);
        let tb = wide4
            .closest_triangle(&ray, &blocks)
            .unwrap()
            .map(|(_, h)| h.t);
        assert_eq!(tb.unwrap_or(f32::INFINITY).to_bits(), tri_brute.to_bits());
    }
    assert!(
        hits > 300,
        "{hits} hits: the test would not see a lost primitive"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn random_scenes_convert(seed in any::<u64>(), n_tris in 0usize..200, n_spheres in 0usize..40) {
        let mut r = rng(seed);
        let tris = soup(&mut r, n_tris, 4.0);
        let spheres = sphere_soup(&mut r, n_spheres, 4.0);
        build_and_check(&tris, &spheres, BuildQuality::Fast);
    }
}

// ---------------------------------------------------------------------------------------------
// Measurement (no assertions on time)

/// The SAH cost of a 4-wide tree relative to its root box, counting one unit per 4-wide box
/// test (a node visit) and `block_cost` per 4-lane block test: `sum_nodes A(n) + block_cost
/// sum_leaves A(l) blocks(l)`, over `A(root)`. The root node's box is the union of its
/// children's.
fn sah4(wide: &OwnedBvh4, block_cost: f64) -> f64 {
    let area = |(lo, hi): Box3| {
        let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]].map(|x| x as f64);
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    };
    let Some(root) = wide.nodes.first() else {
        return 0.0;
    };
    let root_box = (0..4).filter(|&c| !root.is_empty(c)).fold(
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
        |(lo, hi), c| {
            let (l, h) = root.child_box(c);
            (
                [0, 1, 2].map(|k| lo[k].min(l[k])),
                [0, 1, 2].map(|k| hi[k].max(h[k])),
            )
        },
    );
    let mut cost = area(root_box);
    for n in &wide.nodes {
        for c in (0..4).filter(|&c| !n.is_empty(c) && n.child[c] != EMPTY_CHILD) {
            let cost_c = if n.count[c] == 0 {
                1.0
            } else {
                block_cost * (n.count[c] / 4) as f64
            };
            cost += area(n.child_box(c)) * cost_c;
        }
    }
    cost / area(root_box)
}

fn report(name: &str, tris: &[[Vec3; 3]]) {
    println!(
        "\n{name}: {} triangles (Medium)\n| binary leaf size | binary nodes | 4-wide nodes | \
         leaves | lane fill | bytes/tri | SAH4 (block = 1, 2 box tests) | binary build | \
         conversion |\n|---|---|---|---|---|---|---|---|---|",
        tris.len()
    );
    let boxes: Vec<obvhs::aabb::Aabb> = tris
        .iter()
        .map(|[a, b, c]| obvhs::aabb::Aabb::new(a.min(*b).min(*c).into(), a.max(*b).max(*c).into()))
        .collect();
    // Rays from points around the scene's box to random triangles' centroids (mostly hits,
    // many occluded by nearer triangles: closest-hit work as in a render).
    let (lo, hi) = boxes
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), b| {
            (l.min(b.min.into()), h.max(b.max.into()))
        });
    let mut r = rng(49);
    let rays: Vec<Ray> = (0..RAYS)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(r.random(), r.random(), r.random()) * 1.4
                - (hi - lo) * 0.2;
            let [a, b, c] = tris[r.random_range(0..tris.len())];
            Ray::new(o, (a + b + c) / 3.0 - o)
        })
        .collect();
    let mut timings = Vec::new();
    for leaf in [4u32, 8] {
        let mut params = BuildQuality::Medium.params();
        params.max_prims_per_leaf = leaf;
        let t = Instant::now();
        let bvh2 = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut Default::default());
        let build = t.elapsed().as_secs_f64();
        let binary = OwnedBvh::from_bvh2(bvh2);
        // The conversion alone, best of 3.
        let mut conv = f64::INFINITY;
        let mut wide = OwnedBvh4::default();
        for _ in 0..3 {
            let t = Instant::now();
            wide = OwnedBvh4::from_bvh(&binary.as_bvh()).unwrap();
            conv = conv.min(t.elapsed().as_secs_f64());
        }
        let s = check(&binary.as_bvh(), &wide, tris, &[]);
        println!(
            "| {leaf} | {} | {} | {} | {:.3} | {:.1} | {:.2}, {:.2} | {:.0} ms | {:.1} ms |",
            binary.bvh2.nodes.len(),
            s.nodes,
            s.leaves,
            s.fill,
            wide.memory_bytes() as f64 / tris.len() as f64,
            sah4(&wide, 1.0),
            sah4(&wide, 2.0),
            build * 1e3,
            conv * 1e3,
        );
        timings.push((leaf, wide.triangle_blocks(tris), wide, f64::INFINITY));
    }
    // Closest-triangle time per configuration, interleaved rounds, best round (no assertion:
    // a loaded machine only makes the numbers noisier).
    let mut reference = None;
    for _ in 0..9 {
        for (_, blocks, wide, best) in &mut timings {
            let bvh = wide.as_bvh4();
            let t = Instant::now();
            let mut sum = 0.0f64;
            for ray in &rays {
                if let Ok(Some((_, h))) = bvh.closest_triangle(ray, blocks) {
                    sum += h.t as f64;
                }
            }
            *best = best.min(t.elapsed().as_secs_f64());
            // Every configuration finds the same hits.
            assert_eq!(*reference.get_or_insert(sum), sum);
        }
    }
    println!("\n| binary leaf size | closest_triangle, Mrays/s (1 thread) |\n|---|---|");
    for (leaf, _, _, best) in &timings {
        println!("| {leaf} | {:.2} |", RAYS as f64 / best / 1e6);
    }
}

/// Rays per timing round of [`report`].
const RAYS: usize = 200_000;

#[test]
#[ignore = "measurement: cargo test --release --test bvh4_build -- --ignored --nocapture"]
fn measure_100k() {
    report("procedural", &procedural_mesh());
    if let Ok(path) = std::env::var("WHITTED_BVH4_MESH") {
        let tris: Vec<[Vec3; 3]> = mesh::load_obj(&path)
            .iter()
            .map(|t| [t.a, t.b, t.c])
            .collect();
        report(&path, &tris);
    }
}
