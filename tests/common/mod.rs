//! Shared fixtures for the integration tests: a portable, seeded input set that exercises
//! every kernel entry point, ordinary values and the extremes alike. The seeded geometric
//! cases, meshes and f64 references of the accuracy tests and benches are in [`cases`].
#![allow(dead_code)]

pub mod cases;

/// The portable seeded generator (PCG is specified bit-for-bit, unlike `StdRng`).
#[allow(unused_imports)] // Not every test crate draws from it.
pub use cases::{rng, Rng};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use whitted::bvh::Bvh;
use whitted::{ray_sphere, ray_triangle, Hit, Ray, Vec3};

/// Extreme scalars: signed zeros, subnormals, the largest finite, infinities, NaN, 1 ± ulp.
pub const EXTREME_SCALARS: [f32; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    f32::MIN_POSITIVE,
    1.0e-30,
    1.0e30,
    -1.0e30,
    f32::MAX,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    1.0 - f32::EPSILON / 2.0,
    1.0 + f32::EPSILON,
    1.4e-45,
    0.5,
];

/// A uniformly distributed unit vector.
pub fn unit(r: &mut Pcg64Mcg) -> Vec3 {
    loop {
        let v = Vec3::new(
            r.random_range(-1.0f32..1.0),
            r.random_range(-1.0f32..1.0),
            r.random_range(-1.0f32..1.0),
        );
        let l2 = v.length_squared();
        if l2 > 1e-4 && l2 <= 1.0 {
            return v.normalize();
        }
    }
}

/// A vector with components of varied magnitude (1e-30 .. 1e30) and sign.
pub fn wide(r: &mut Pcg64Mcg) -> Vec3 {
    let mut c = || {
        let e = r.random_range(-30i32..=30);
        let m = r.random_range(-1.0f32..1.0);
        m * 10f32.powi(e)
    };
    Vec3::new(c(), c(), c())
}

/// A vector mixing extreme scalars in.
pub fn extreme(r: &mut Pcg64Mcg) -> Vec3 {
    let mut c = || {
        if r.random_range(0..4) == 0 {
            EXTREME_SCALARS[r.random_range(0..EXTREME_SCALARS.len())]
        } else {
            r.random_range(-2.0f32..2.0)
        }
    };
    Vec3::new(c(), c(), c())
}

/// A refractive index: mostly physical (1..2.5), sometimes near 1, sometimes invalid.
pub fn index(r: &mut Pcg64Mcg) -> f32 {
    match r.random_range(0..8) {
        0 => 1.0 + r.random_range(-1.0f32..1.0) * 1e-6,
        1 => EXTREME_SCALARS[r.random_range(0..EXTREME_SCALARS.len())],
        _ => r.random_range(1.0f32..2.5),
    }
}

/// The hit of `ray` on primitive `id` of a scene whose ids are the triangles, then the
/// spheres (as `build_bvh` numbers them): the watertight `ray_triangle` or `ray_sphere`.
pub fn intersect_primitive(
    tris: &[[Vec3; 3]],
    spheres: &[(Vec3, f32)],
    id: u32,
    ray: &Ray,
) -> Option<Hit> {
    match tris.get(id as usize) {
        Some(&[a, b, c]) => ray_triangle(ray, a, b, c),
        None => {
            let (c, r) = spheres[id as usize - tris.len()];
            ray_sphere(ray, c, r)
        }
    }
}

/// The depth of the deepest node of a binary BVH (root = 0; 0 for an empty one).
pub fn binary_depth(bvh: &Bvh<'_>) -> usize {
    let mut deepest = 0;
    let mut stack = if bvh.nodes.is_empty() {
        vec![]
    } else {
        vec![(0usize, 0usize)]
    };
    while let Some((i, d)) = stack.pop() {
        let n = bvh.nodes[i];
        deepest = deepest.max(d);
        if !n.is_leaf() {
            let a = n.first_index as usize;
            stack.extend([(a, d + 1), (a + 1, d + 1)]);
        }
    }
    deepest
}
