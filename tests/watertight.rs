//! Watertightness: rays aimed exactly at the shared edges and vertices of closed meshes never
//! slip through with the watertight test (Woop, Benthin, Wald 2013); how often Möller–Trumbore
//! does is measured and printed, not hidden.
//!
//! Targets are every vertex, the f32 midpoint `(a + b) * 0.5` of every edge and f32 lerp
//! points `a + (b - a) * s` on it. Rays come from many origins outside and inside the mesh,
//! with `dir = target - origin` (so the target is at `t = 1` up to the rounding of `dir`), plus
//! axis-aligned rays whose line passes through the target exactly. A ray "hits the mesh" when
//! any triangle reports a hit with `t` within 1% of the target's. The meshes are closed
//! (indexed, every edge shared by two triangles) with vertices jittered off any grid.
//!
//! `cargo test --release --test watertight -- --nocapture` prints the table.

mod common;

use common::cases::{icosphere, tessellated_cube, Aimed, Mesh};
use common::{rng, Rng};
use whitted::{ray_triangle, ray_triangle_pre, Ray, WatertightRay};

#[derive(Default)]
struct Count {
    /// Rays grazing the surface at the target (some incident face nearly parallel to the ray,
    /// or the faces seen from opposite sides: a silhouette), where the exact ray may touch or
    /// miss the mesh; shot and not counted.
    grazing: usize,
    rays: usize,
    wt_miss: usize,
    mt_miss: usize,
    wt_any_miss: usize,
    mt_any_miss: usize,
    /// Of `rays` / `mt_miss`: the axis-aligned rays through the target exactly.
    axis_rays: usize,
    axis_mt_miss: usize,
}

fn shoot(mesh: &Mesh, aimed: &Aimed, count: &mut Count) {
    let window = aimed.window();
    count.rays += 1;
    count.axis_rays += aimed.axis as usize;
    if !mesh.hit_watertight(&window) {
        count.wt_miss += 1;
        eprintln!("watertight miss: {window:?}");
    }
    if !mesh.hit_fast(&window) {
        count.mt_miss += 1;
        count.axis_mt_miss += aimed.axis as usize;
    }
    let unbounded = Ray::new(aimed.origin, aimed.dir);
    count.wt_any_miss += !mesh.hit_watertight(&unbounded) as usize;
    count.mt_any_miss += !mesh.hit_fast(&unbounded) as usize;
}

fn run(mesh: &Mesh, rng: &mut Rng, outside: usize, inside: usize) -> (Count, Count) {
    let (vertices, edges) = mesh.targets();
    let (mut cv, mut ce) = (Count::default(), Count::default());
    for (targets, count) in [(&vertices, &mut cv), (&edges, &mut ce)] {
        for target in targets {
            for aimed in mesh.aimed_rays(target.point, rng, outside, inside) {
                if mesh.transversal(&target.faces, aimed.dir) {
                    shoot(mesh, &aimed, count);
                } else {
                    count.grazing += 1;
                }
            }
        }
    }
    (cv, ce)
}

fn report(mesh: &Mesh, what: &str, c: &Count) {
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!(
        "{:9} {:3} tris {:8}: {:6} rays (+{:5} grazing, not counted)  watertight misses {} | \
         Möller–Trumbore misses {:5} = {:.2}% (any t: {}; axis-aligned {}/{} = {:.2}%, aimed {:.2}%)",
        mesh.name,
        mesh.tris.len(),
        what,
        c.rays,
        c.grazing,
        c.wt_miss,
        c.mt_miss,
        pct(c.mt_miss, c.rays),
        c.mt_any_miss,
        c.axis_mt_miss,
        c.axis_rays,
        pct(c.axis_mt_miss, c.axis_rays),
        pct(c.mt_miss - c.axis_mt_miss, c.rays - c.axis_rays),
    );
}

#[test]
fn rays_at_shared_edges_and_vertices_never_leak_through_the_watertight_test() {
    let mut rng = rng(0x0057_A7E2);
    let meshes = [icosphere(2, &mut rng), tessellated_cube(4, &mut rng)];
    let mut total = 0;
    let mut mt_total = 0;
    for mesh in &meshes {
        let (cv, ce) = run(mesh, &mut rng, 6, 3);
        report(mesh, "vertices", &cv);
        report(mesh, "edges", &ce);
        for c in [&cv, &ce] {
            assert_eq!(c.wt_miss, 0, "{}: watertight leaked", mesh.name);
            assert_eq!(c.wt_any_miss, 0, "{}: watertight leaked", mesh.name);
            total += c.rays;
            mt_total += c.mt_miss;
        }
    }
    println!(
        "total: {total} rays, watertight misses 0, Möller–Trumbore misses {mt_total} ({:.3}%)",
        100.0 * mt_total as f64 / total as f64
    );
    // The leak rate is a measurement, not a promise; make sure it was measured on many rays.
    assert!(total > 10_000, "{total}");
}

#[test]
fn watertight_and_precomputed_forms_agree_on_the_mesh() {
    let mut rng = rng(0x0057_A7E3);
    let mesh = icosphere(1, &mut rng);
    for _ in 0..500 {
        let o = mesh.center + common::unit(&mut rng) * 5.0;
        let ray = Ray::new(o, mesh.center + common::unit(&mut rng) * 0.5 - o);
        let pre = WatertightRay::new(&ray);
        for t in &mesh.tris {
            let [a, b, c] = mesh.tri(t);
            assert_eq!(
                ray_triangle_pre(&pre, &ray, a, b, c),
                ray_triangle(&ray, a, b, c)
            );
        }
    }
}
