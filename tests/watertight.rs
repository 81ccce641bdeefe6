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

use whitted::{ray_triangle, ray_triangle_fast, ray_triangle_pre, Ray, Vec3, WatertightRay};

struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

struct Mesh {
    name: &'static str,
    verts: Vec<Vec3>,
    tris: Vec<[usize; 3]>,
    center: Vec3,
    /// Radius of a ball around `center` inside the mesh.
    inner: f32,
    /// Radius of a ball around `center` containing the mesh.
    outer: f32,
}

impl Mesh {
    fn tri(&self, t: &[usize; 3]) -> (Vec3, Vec3, Vec3) {
        (self.verts[t[0]], self.verts[t[1]], self.verts[t[2]])
    }

    /// Every undirected edge, and a check that the mesh is closed (each edge used twice, once
    /// in each direction: consistently oriented).
    fn edges(&self) -> Vec<(usize, usize)> {
        use std::collections::HashMap;
        let mut count: HashMap<(usize, usize), (u32, u32)> = HashMap::new();
        for t in &self.tris {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                let e = count.entry((i.min(j), i.max(j))).or_default();
                if i < j {
                    e.0 += 1
                } else {
                    e.1 += 1
                }
            }
        }
        assert!(
            count.values().all(|&c| c == (1, 1)),
            "{}: not a closed, oriented mesh",
            self.name
        );
        let mut e: Vec<_> = count.into_keys().collect();
        e.sort_unstable();
        e
    }
}

/// An icosahedron subdivided `levels` times, projected on a sphere with the radius jittered by
/// +-8% per vertex, rotated and moved off the origin.
fn icosphere(levels: u32, rng: &mut Rng) -> Mesh {
    let p = (1.0 + 5f32.sqrt()) / 2.0;
    let mut verts: Vec<Vec3> = [
        (-1.0, p, 0.0),
        (1.0, p, 0.0),
        (-1.0, -p, 0.0),
        (1.0, -p, 0.0),
        (0.0, -1.0, p),
        (0.0, 1.0, p),
        (0.0, -1.0, -p),
        (0.0, 1.0, -p),
        (p, 0.0, -1.0),
        (p, 0.0, 1.0),
        (-p, 0.0, -1.0),
        (-p, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::new();
        let mut midpoint = |i: usize, j: usize, verts: &mut Vec<Vec3>| {
            *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                verts.push(((verts[i] + verts[j]) * 0.5).normalize());
                verts.len() - 1
            })
        };
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut verts);
            let bc = midpoint(b, c, &mut verts);
            let ca = midpoint(c, a, &mut verts);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let radius = 1.37f32;
    let center = Vec3::new(0.31, -0.77, 0.193);
    let rot = glam::Quat::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize(), 0.7);
    for v in &mut verts {
        *v = center + rot * (*v * (radius * rng.range(0.92, 1.08)));
    }
    Mesh {
        name: "icosphere",
        verts,
        tris,
        center,
        inner: 0.85 * radius,
        outer: 1.1 * radius,
    }
}

/// A cube with each face split into an `n x n` grid of quads (two triangles each), vertices
/// jittered by up to 20% of a cell, rotated and moved off the origin.
fn tessellated_cube(n: usize, rng: &mut Rng) -> Mesh {
    use std::collections::HashMap;
    let mut index: HashMap<(i64, i64, i64), usize> = HashMap::new();
    let mut verts = Vec::new();
    let mut tris = Vec::new();
    let mut vertex = |p: [i64; 3], verts: &mut Vec<Vec3>| {
        *index.entry((p[0], p[1], p[2])).or_insert_with(|| {
            verts.push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            verts.len() - 1
        })
    };
    let n = n as i64;
    // Faces: fixed axis k at 0 or n, the other two axes (u, w) spanning the grid; the order
    // of (u, w) flips with the side so every face winds outward.
    for k in 0..3usize {
        for side in [0, n] {
            let (u, w) = ((k + 1) % 3, (k + 2) % 3);
            let (u, w) = if side == 0 { (w, u) } else { (u, w) };
            for i in 0..n {
                for j in 0..n {
                    let corner = |di: i64, dj: i64| {
                        let mut p = [0i64; 3];
                        p[k] = side;
                        p[u] = i + di;
                        p[w] = j + dj;
                        p
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                    let q = q.map(|c| vertex(c, &mut verts));
                    tris.push([q[0], q[1], q[2]]);
                    tris.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    let half = n as f32 / 2.0;
    let center = Vec3::new(-0.41, 0.26, 0.87);
    let cell = 2.3 / n as f32;
    let rot = glam::Quat::from_axis_angle(Vec3::new(-0.5, 0.2, 1.0).normalize(), 0.45);
    for v in &mut verts {
        let jitter = rng.unit() * (0.2 * rng.f32());
        *v = center + rot * ((*v - Vec3::splat(half) + jitter) * cell);
    }
    let h = 1.15f32;
    Mesh {
        name: "cube",
        verts,
        tris,
        center,
        inner: 0.7 * h,
        outer: 1.9 * h,
    }
}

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

/// Does any triangle report a hit with t in (lo, hi)?
fn mesh_hit_wt(mesh: &Mesh, ray: &Ray) -> bool {
    let pre = WatertightRay::new(ray);
    mesh.tris.iter().any(|t| {
        let (a, b, c) = mesh.tri(t);
        ray_triangle_pre(&pre, ray, a, b, c).is_some()
    })
}

fn mesh_hit_mt(mesh: &Mesh, ray: &Ray) -> bool {
    mesh.tris.iter().any(|t| {
        let (a, b, c) = mesh.tri(t);
        ray_triangle_fast(ray, a, b, c).is_some()
    })
}

fn shoot(mesh: &Mesh, origin: Vec3, dir: Vec3, t_target: f32, axis: bool, count: &mut Count) {
    let window = Ray::segment(origin, dir, t_target * 0.99, t_target * 1.01);
    count.rays += 1;
    count.axis_rays += axis as usize;
    if !mesh_hit_wt(mesh, &window) {
        count.wt_miss += 1;
        eprintln!("watertight miss: {window:?}");
    }
    if !mesh_hit_mt(mesh, &window) {
        count.mt_miss += 1;
        count.axis_mt_miss += axis as usize;
    }
    let unbounded = Ray::new(origin, dir);
    count.wt_any_miss += !mesh_hit_wt(mesh, &unbounded) as usize;
    count.mt_any_miss += !mesh_hit_mt(mesh, &unbounded) as usize;
}

/// Unit geometric normal of triangle `t`.
fn face_normal(mesh: &Mesh, t: usize) -> Vec3 {
    let (a, b, c) = mesh.tri(&mesh.tris[t]);
    (b - a).cross(c - a).normalize()
}

/// The ray crosses the surface transversally at a target whose incident faces are `faces`:
/// it sees all of them from the same side, none nearly edge-on. Then in exact arithmetic the
/// faces' projection covers a whole neighbourhood of the target and the ray must hit.
fn transversal(mesh: &Mesh, faces: &[usize], dir: Vec3) -> bool {
    let d = dir.normalize();
    let dots: Vec<f32> = faces.iter().map(|&f| face_normal(mesh, f).dot(d)).collect();
    dots.iter().all(|&x| x > 0.01) || dots.iter().all(|&x| x < -0.01)
}

fn run(mesh: &Mesh, rng: &mut Rng, outside: usize, inside: usize) -> (Count, Count) {
    let edges = mesh.edges();
    let mut faces_of_vertex = vec![Vec::new(); mesh.verts.len()];
    let mut faces_of_edge = std::collections::HashMap::new();
    for (f, t) in mesh.tris.iter().enumerate() {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            faces_of_vertex[i].push(f);
            faces_of_edge
                .entry((i.min(j), i.max(j)))
                .or_insert_with(Vec::new)
                .push(f);
        }
    }
    let targets_v: Vec<(Vec3, Vec<usize>)> =
        mesh.verts.iter().copied().zip(faces_of_vertex).collect();
    let mut targets_e = Vec::new();
    for &(i, j) in &edges {
        let (a, b) = (mesh.verts[i], mesh.verts[j]);
        let faces = faces_of_edge[&(i, j)].clone();
        targets_e.push(((a + b) * 0.5, faces.clone()));
        for s in [0.1f32, 1.0 / 3.0, 0.77] {
            targets_e.push((a + (b - a) * s, faces.clone()));
        }
    }
    let (mut cv, mut ce) = (Count::default(), Count::default());
    for (targets, count) in [(&targets_v, &mut cv), (&targets_e, &mut ce)] {
        for (target, faces) in targets.iter() {
            let target = *target;
            let mut rays = Vec::new();
            for k in 0..outside + inside {
                let origin = if k < outside {
                    mesh.center + rng.unit() * (mesh.outer * rng.range(1.5, 6.0))
                } else {
                    mesh.center + rng.unit() * (mesh.inner * rng.range(0.0, 0.9))
                };
                rays.push((origin, target - origin, 1.0, false));
            }
            // Axis-aligned, through the target exactly: origin's off-axis coordinates are
            // target's (0 * dist = 0).
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                for sign in [1.0f32, -1.0] {
                    let dir = axis * sign;
                    let origin = target - dir * (3.0 * mesh.outer);
                    rays.push((origin, dir, (target - origin).dot(dir), true));
                }
            }
            for (origin, dir, t, axis) in rays {
                if transversal(mesh, faces, dir) {
                    shoot(mesh, origin, dir, t, axis, count);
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
    let mut rng = Rng(0x0057_A7E2);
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
    let mut rng = Rng(0x0057_A7E3);
    let mesh = icosphere(1, &mut rng);
    for _ in 0..500 {
        let o = mesh.center + rng.unit() * 5.0;
        let ray = Ray::new(o, mesh.center + rng.unit() * 0.5 - o);
        let pre = WatertightRay::new(&ray);
        for t in &mesh.tris {
            let (a, b, c) = mesh.tri(t);
            assert_eq!(
                ray_triangle_pre(&pre, &ray, a, b, c),
                ray_triangle(&ray, a, b, c)
            );
        }
    }
}
