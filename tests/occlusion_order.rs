//! The RTSAH child order for occlusion rays (`OwnedWideBvh::order_for_occlusion`): lanes are
//! only permuted, every query answers as before, the order is the model's (checked against an
//! f64 re-implementation of the documented formulas), malformed trees do not panic, and
//! shadow rays from a closed surface test fewer primitives than in the unordered tree.
#![cfg(feature = "obvhs")]

mod common;

use common::cases::in_cube;
use common::{rng, Rng};
use rand::RngExt;
use whitted::bvh::{
    build_bvh, build_bvh8, BuildQuality, Bvh8Node, Bvh8Stack, OwnedBvh8, EMPTY_CHILD, EMPTY_SLOT,
    OCCLUSION_BLOCK_COST, OCCLUSION_NODE_COST,
};
use whitted::{ray_triangle, Ray, Vec3};

/// A UV sphere of `2 n²` triangles (closed), centre `c`, radius `r`.
fn sphere_mesh(n: usize, c: Vec3, r: f32) -> Vec<[Vec3; 3]> {
    let p = |i: usize, j: usize| {
        let th = core::f32::consts::PI * i as f32 / n as f32;
        let ph = 2.0 * core::f32::consts::PI * j as f32 / n as f32;
        c + r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, cc, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            tris.push([a, b, cc]);
            tris.push([a, cc, d]);
        }
    }
    tris
}

/// A closed sphere over a floor of two large triangles, plus a random soup: the scene of the
/// answer checks.
fn scene(rng: &mut Rng) -> Vec<[Vec3; 3]> {
    let mut tris = sphere_mesh(40, Vec3::new(0.0, 1.0, 0.0), 1.0);
    let (a, b, c, d) = (
        Vec3::new(-8.0, 0.0, -8.0),
        Vec3::new(8.0, 0.0, -8.0),
        Vec3::new(8.0, 0.0, 8.0),
        Vec3::new(-8.0, 0.0, 8.0),
    );
    tris.push([a, b, c]);
    tris.push([a, c, d]);
    for _ in 0..500 {
        let a = in_cube(rng, -4.0, 4.0);
        let s = rng.random_range(0.05f32..0.5);
        tris.push([a, a + in_cube(rng, -s, s), a + in_cube(rng, -s, s)]);
    }
    tris
}

/// The same tree without the occlusion order (`from_bvh` alone) and with it.
fn unordered_and_ordered(tris: &[[Vec3; 3]]) -> (OwnedBvh8, OwnedBvh8) {
    let plain = OwnedBvh8::from_bvh(&build_bvh(tris, &[], BuildQuality::Medium).as_bvh()).unwrap();
    let mut ordered = plain.clone();
    ordered.order_for_occlusion_of(tris, &[]);
    (plain, ordered)
}

/// The used lanes of a node as bit patterns (box, child, count), sorted, and whether every
/// empty lane comes after every used one.
fn lanes(n: &Bvh8Node) -> (Vec<[u32; 8]>, bool) {
    let mut used = Vec::new();
    let mut seen_empty = false;
    let mut empties_last = true;
    for i in 0..8 {
        if n.is_empty(i) {
            seen_empty = true;
            continue;
        }
        empties_last &= !seen_empty;
        used.push([
            n.min[0][i].to_bits(),
            n.min[1][i].to_bits(),
            n.min[2][i].to_bits(),
            n.max[0][i].to_bits(),
            n.max[1][i].to_bits(),
            n.max[2][i].to_bits(),
            n.child[i],
            n.count[i],
        ]);
    }
    used.sort();
    (used, empties_last)
}

#[test]
fn ordering_only_permutes_each_nodes_lanes() {
    let tris = scene(&mut rng(1));
    let (plain, ordered) = unordered_and_ordered(&tris);
    assert_eq!(plain.primitive_indices, ordered.primitive_indices);
    assert_eq!(plain.nodes.len(), ordered.nodes.len());
    let mut moved = 0;
    for (a, b) in plain.nodes.iter().zip(&ordered.nodes) {
        let (la, _) = lanes(a);
        let (lb, last) = lanes(b);
        assert_eq!(la, lb);
        assert!(last, "empty lanes must come last");
        moved += (a != b) as usize;
    }
    // The order is not the slot order of the conversion in most nodes.
    assert!(
        moved * 4 > ordered.nodes.len(),
        "{moved} of {}",
        ordered.nodes.len()
    );
    assert_eq!(ordered.as_bvh8().validate(tris.len()), Ok(()));
    // build_bvh8 orders its trees, and ordering again changes nothing.
    let built = build_bvh8(&tris, &[], BuildQuality::Medium);
    let mut again = built.clone();
    again.order_for_occlusion_of(&tris, &[]);
    assert_eq!(again, built);
}

#[test]
fn ordered_trees_answer_every_query_as_before() {
    let mut rng = rng(2);
    let tris = scene(&mut rng);
    let (plain, ordered) = unordered_and_ordered(&tris);
    let (pb, ob) = (plain.triangle_blocks(&tris), ordered.triangle_blocks(&tris));
    let (p, o) = (plain.as_bvh8(), ordered.as_bvh8());
    let mut stack = Bvh8Stack::new();
    let (mut hits, mut blocked) = (0, 0);
    for _ in 0..20_000 {
        let origin = in_cube(&mut rng, -6.0, 6.0);
        let dir = in_cube(&mut rng, -1.0, 1.0);
        let ray = Ray::segment(origin, dir, 0.0, rng.random_range(0.5f32..20.0));
        let a = p.closest_triangle_with(&mut stack, &ray, &pb).unwrap();
        let b = o.closest_triangle_with(&mut stack, &ray, &ob).unwrap();
        assert_eq!(
            a.map(|(id, h)| (id, h.t.to_bits())),
            b.map(|(id, h)| (id, h.t.to_bits())),
            "{ray:?}"
        );
        let occ = o.occluded_triangles_with(&mut stack, &ray, &ob).unwrap();
        assert_eq!(
            p.occluded_triangles_with(&mut stack, &ray, &pb).unwrap(),
            occ
        );
        assert_eq!(occ, a.is_some());
        hits += a.is_some() as usize;
        blocked += occ as usize;
    }
    assert!(hits > 5_000 && blocked == hits, "{hits} {blocked}");
}

/// The documented model in f64: a leaf's `(α, C)`.
fn leaf_model(area: f64, surfaces: &[f64], slots: usize) -> (f64, f64) {
    let miss: f64 = surfaces.iter().map(|s| 1.0 - (s / area).min(1.0)).product();
    (
        1.0 - miss,
        OCCLUSION_BLOCK_COST as f64 * slots.div_ceil(4) as f64,
    )
}

/// The documented model in f64: an inner node's `(α, C)` from its children's
/// `(P(c | N), α, C)` in visiting order.
fn inner_model(children: &[(f64, f64, f64)]) -> (f64, f64) {
    let (mut reach, mut cost) = (1.0, OCCLUSION_NODE_COST as f64);
    for &(p, a, c) in children {
        cost += reach * p * c;
        reach *= 1.0 - p * a;
    }
    (1.0 - reach, cost)
}

#[test]
fn children_follow_alpha_over_cost_as_documented() {
    let e = EMPTY_SLOT;
    // Three leaves in unit squares (flat boxes, area 2): A has two blocks and a primitive of
    // surface 1.8 (α 0.9), B one block and 1.2 (α 0.6), C one block and 0.6 (α 0.3). By
    // α / C: B (0.214), A (0.161), C (0.107); by α alone it would be A, B, C.
    let mut leaves = Bvh8Node::EMPTY;
    leaves.set_child(0, [0.0; 3], [1.0, 1.0, 0.0], 0, 8); // A
    leaves.set_child(1, [2.0, 0.0, 0.0], [3.0, 1.0, 0.0], 8, 4); // B
    leaves.set_child(2, [4.0, 0.0, 0.0], [5.0, 1.0, 0.0], 12, 4); // C
                                                                  // The root: leaf D (a unit cube, one primitive of surface 3, α 0.5) and the node above.
    let mut root = Bvh8Node::EMPTY;
    root.set_child(0, [0.0, 0.0, 0.0], [5.0, 1.0, 0.0], 1, 0);
    root.set_child(1, [6.0, 0.0, 0.0], [7.0, 1.0, 1.0], 16, 4); // D
    let slots = vec![1, e, e, e, e, e, e, e, 2, e, e, e, 3, e, e, e, 4, e, e, e];
    let mut bvh = OwnedBvh8 {
        nodes: vec![root, leaves],
        primitive_indices: slots,
    };
    let surfaces = [0.0, 1.8, 1.2, 0.6, 3.0];
    bvh.order_for_occlusion(|id| surfaces[id as usize]);
    let (n0, n1) = (&bvh.nodes[0], &bvh.nodes[1]);
    assert_eq!(n1.child[..3], [8, 0, 12]);
    assert!(n1.is_empty(3));
    // The inner node's (α, C) from the model, its children in that order (box area 2 each,
    // the node's box [0,5]x[0,1]x0, area 10), against D's.
    let (a, b, c) = (
        leaf_model(2.0, &[1.8], 8),
        leaf_model(2.0, &[1.2], 4),
        leaf_model(2.0, &[0.6], 4),
    );
    let inner = inner_model(&[(0.2, b.0, b.1), (0.2, a.0, a.1), (0.2, c.0, c.1)]);
    let d = leaf_model(6.0, &[3.0], 4);
    let inner_first = inner.0 / inner.1 > d.0 / d.1;
    assert_eq!(n0.child[..2], if inner_first { [1, 16] } else { [16, 1] });
    assert_eq!(n0.count[..2], if inner_first { [0, 4] } else { [4, 0] });
    // Make D's primitive five times smaller: its key drops below the inner node's, and the
    // order follows the model.
    bvh.order_for_occlusion(|id| if id == 4 { 0.6 } else { surfaces[id as usize] });
    let d2 = leaf_model(6.0, &[0.6], 4);
    let inner_first2 = inner.0 / inner.1 > d2.0 / d2.1;
    assert_ne!(
        inner_first, inner_first2,
        "the case must flip the root's order"
    );
    assert_eq!(bvh.nodes[0].child[0], if inner_first2 { 1 } else { 16 });
}

#[test]
fn malformed_trees_and_areas_do_not_panic() {
    let mut node = Bvh8Node::EMPTY;
    node.set_child(0, [0.0; 3], [1.0; 3], 0, 0); // inner child pointing at itself
    node.set_child(1, [0.0; 3], [1.0; 3], 7, 0); // out of range
    node.set_child(2, [0.0; 3], [1.0; 3], 2, 4); // slots past the end
    node.set_child(3, [f32::NAN; 3], [1.0; 3], 0, 4); // NaN box
    node.set_child(4, [0.0; 3], [0.0; 3], u32::MAX - 1, 8); // slot range overflows
    let mut bvh = OwnedBvh8 {
        nodes: vec![node],
        primitive_indices: vec![0, 1, 2, EMPTY_SLOT],
    };
    for f in [f32::NAN, -1.0, f32::INFINITY, 0.0] {
        let before = lanes(&bvh.nodes[0]);
        bvh.order_for_occlusion(|_| f);
        assert_eq!(lanes(&bvh.nodes[0]), before);
    }
    assert_eq!(bvh.nodes[0].child[5], EMPTY_CHILD);
    OwnedBvh8::default().order_for_occlusion(|_| 1.0);
}

/// Primitive tests of an occlusion walk (through `any_hit`), summed over shadow rays from a
/// closed sphere toward a light beside it: the RTSAH order finds the blockers sooner.
#[test]
fn shadow_rays_from_a_closed_surface_test_fewer_primitives() {
    let tris = sphere_mesh(60, Vec3::ZERO, 1.0);
    let (plain, ordered) = unordered_and_ordered(&tris);
    let light = Vec3::new(5.0, 3.0, 1.0);
    let mut rng = rng(3);
    let count = |bvh: &OwnedBvh8, rays: &[Ray]| {
        let (mut tests, mut blocked) = (0usize, 0usize);
        for ray in rays {
            let hit = bvh.as_bvh8().any_hit(ray, |id| {
                tests += 1;
                let [a, b, c] = tris[id as usize];
                ray_triangle(ray, a, b, c).is_some()
            });
            blocked += hit.unwrap() as usize;
        }
        (tests, blocked)
    };
    let rays: Vec<Ray> = (0..4_000)
        .map(|_| {
            let p = in_cube(&mut rng, -1.0, 1.0).normalize() * 1.0001;
            let to = light - p;
            Ray::segment(p, to, 1e-4, 1.0)
        })
        .collect();
    let (before, b1) = count(&plain, &rays);
    let (after, b2) = count(&ordered, &rays);
    assert_eq!(b1, b2);
    assert!(b1 > 1_000, "{b1} blocked");
    eprintln!("primitive tests: slot order {before}, RTSAH order {after}");
    // 35 148 against 33 329 (-5.2 %) when written.
    assert!(after * 100 < before * 97, "{after} vs {before}");
}
