//! Seeded cases and measurements shared by the integration tests (`tests/geometry.rs`,
//! `tests/watertight.rs`, `tests/self_occlusion.rs`, through `tests/common/mod.rs`) and
//! `benches/tradeoffs.rs` (included with `#[path]`), on the public API of `whitted` only: the
//! seeded generator, f64 references, random sphere and triangle cases, closed jittered meshes
//! with rays aimed exactly at their shared edges and vertices, and the self-occlusion and
//! contact-leak experiments traced through the real kernel.
#![allow(dead_code)]

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use whitted::trace::{
    trace, Background, Light, Material, OwnedScene, SelfOcclusion, Sphere, TraceOptions,
    TraceStats, Triangle,
};
use whitted::{ray_triangle_fast, ray_triangle_pre, Ray, Vec3, WatertightRay};

/// The generator of every seeded case: PCG (specified bit for bit, unlike `StdRng`).
pub type Rng = Pcg64Mcg;

/// The seeded generator.
pub fn rng(seed: u64) -> Rng {
    Pcg64Mcg::seed_from_u64(seed)
}

/// A uniformly distributed unit vector in f64 (rejection from the cube, `|v|` in (0.1, 1]).
pub fn unit_dvec(rng: &mut Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// A vector uniform in the cube `[lo, hi)^3`.
pub fn in_cube(rng: &mut Rng, lo: f32, hi: f32) -> Vec3 {
    Vec3::new(
        rng.random_range(lo..hi),
        rng.random_range(lo..hi),
        rng.random_range(lo..hi),
    )
}

/// f32 to f64, exactly.
pub fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// f64 to f32, rounded to nearest.
pub fn f(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// A unit vector at angle `acos(cos)` from unit `axis`, in a random azimuth.
pub fn around(rng: &mut Rng, axis: DVec3, cos: f64) -> DVec3 {
    let perp = loop {
        let u = unit_dvec(rng);
        let p = u - axis * u.dot(axis);
        if p.length() > 0.1 {
            break p.normalize();
        }
    };
    axis * cos + perp * (1.0 - cos * cos).max(0.0).sqrt()
}

// ---------------------------------------------------------------------------------------------
// f64 references, evaluated on the f32 inputs (converted exactly).

/// Nearest root of |o + t d - c| = r in (t_min, t_max), and its point, in f64 (stable form).
pub fn ref_sphere(ray: &Ray, c: Vec3, r: f32) -> Option<(f64, DVec3)> {
    let (o, dir, c, r) = (d(ray.origin), d(ray.dir), d(c), r as f64);
    let fv = o - c;
    let a = dir.dot(dir);
    let b = -fv.dot(dir);
    let l = fv + dir * (b / a);
    let disc = a * (r * r - l.dot(l));
    if disc < 0.0 {
        return None;
    }
    let cc = fv.dot(fv) - r * r;
    let q = b + disc.sqrt().copysign(b);
    let (t0, t1) = (cc / q, q / a);
    let (near, far) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
    let (lo, hi) = (ray.t_min as f64, ray.t_max as f64);
    let t = if near > lo && near < hi {
        near
    } else if far > lo && far < hi {
        far
    } else {
        return None;
    };
    Some((t, o + dir * t))
}

/// Ray/triangle in f64 by Cramer's rule: (t, u, v).
pub fn ref_triangle(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<(f64, f64, f64)> {
    let (o, dir, a, b, c) = (d(ray.origin), d(ray.dir), d(a), d(b), d(c));
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let s = o - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    let inside = u >= 0.0 && v >= 0.0 && u + v <= 1.0;
    (inside && t > ray.t_min as f64 && t < ray.t_max as f64).then_some((t, u, v))
}

/// Unpolarized dielectric Fresnel reflectance in f64 (1 under total internal reflection).
pub fn ref_fresnel(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let sin_t2 = (n1 / n2) * (n1 / n2) * (1.0 - cos_i * cos_i);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    0.5 * (rs * rs + rp * rp)
}

// ---------------------------------------------------------------------------------------------
// Random cases (the constructions of tests/geometry.rs).

/// A ray from `dist` radii away aimed at a random point of the sphere's near cap (the points
/// within 60 degrees of the direction to the origin; impact parameter at most ~0.87 r, so for
/// `dist >> 1` the exact answer is a clear hit); sphere of size ~`scale`.
pub fn far_sphere_case(rng: &mut Rng, scale: f64, dist: f64) -> (Ray, Vec3, f32) {
    sphere_case(rng, scale, dist, 0.5)
}

/// As [`far_sphere_case`], the target within `acos(cap_cos)` of the direction to the origin
/// (from 2 radii the cap of 60 degrees reaches the tangent cone: use a smaller cap there).
pub fn sphere_case(rng: &mut Rng, scale: f64, dist: f64, cap_cos: f64) -> (Ray, Vec3, f32) {
    let r = scale * rng.random_range(0.5..2.0);
    let c = DVec3::new(
        rng.random_range(-2.0..2.0),
        rng.random_range(-2.0..2.0),
        rng.random_range(-2.0..2.0),
    ) * r;
    let w = unit_dvec(rng);
    let o = c + w * (dist * r);
    let target = loop {
        let u = unit_dvec(rng);
        if u.dot(w) > cap_cos {
            break c + u * r;
        }
    };
    let (o, c, r) = (f(o), f(c), r as f32);
    (Ray::new(o, f(target - d(o))), c, r)
}

/// A random triangle and a ray at it (see [`triangle_case`]).
#[derive(Clone, Copy, Debug)]
pub struct TriangleCase {
    pub ray: Ray,
    pub tri: [Vec3; 3],
    /// The aimed point is inside the triangle.
    pub inside: bool,
    /// |cos| of the angle between the ray and the triangle's normal (at least 0.2).
    pub cos: f64,
}

/// A random triangle of size ~`scale` and a ray from ~0.5..5 `scale` away aimed at the
/// barycentric point `(u, v)` drawn from `[lo, hi)` (inside for `lo > 0`, `u + v < 0.95`), at
/// an angle of at least acos(0.2) from the plane.
pub fn triangle_case(rng: &mut Rng, scale: f64, lo: f64, hi: f64) -> TriangleCase {
    loop {
        let ctr = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let (a, b, c) = (
            ctr + unit_dvec(rng),
            ctr + unit_dvec(rng),
            ctr + unit_dvec(rng),
        );
        let (a, b, c) = (f(a * scale), f(b * scale), f(c * scale));
        let n = (d(b) - d(a)).cross(d(c) - d(a));
        if n.length() < 0.05 * scale * scale {
            continue;
        }
        let n = n.normalize();
        let (u, v) = (rng.random_range(lo..hi), rng.random_range(lo..hi));
        let inside = u > 0.0 && v > 0.0 && u + v < 1.0;
        if lo > 0.0 && u + v > 0.95 {
            continue;
        }
        let target = d(a) * (1.0 - u - v) + d(b) * u + d(c) * v;
        let w = unit_dvec(rng);
        let cos = w.dot(n).abs();
        if cos < 0.2 {
            continue;
        }
        let o = f(target + w * (scale * rng.random_range(0.5..5.0)));
        let dir = f((target - d(o)) * rng.random_range(0.1..10.0));
        return TriangleCase {
            ray: Ray::new(o, dir),
            tri: [a, b, c],
            inside,
            cos,
        };
    }
}

// ---------------------------------------------------------------------------------------------
// Closed meshes and rays aimed exactly at their shared edges and vertices.

/// An indexed, closed, consistently oriented triangle mesh.
pub struct Mesh {
    pub name: &'static str,
    pub verts: Vec<Vec3>,
    pub tris: Vec<[usize; 3]>,
    pub center: Vec3,
    /// Radius of a ball around `center` inside the mesh.
    pub inner: f32,
    /// Radius of a ball around `center` containing the mesh.
    pub outer: f32,
}

/// A point of the mesh aimed at, and the faces incident to it.
pub struct Target {
    pub point: Vec3,
    pub faces: Vec<usize>,
}

/// A ray aimed at a [`Target`]: the target is at `t` (up to the rounding of `dir`).
#[derive(Clone, Copy, Debug)]
pub struct Aimed {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t: f32,
    /// Axis-aligned, its line through the target exactly.
    pub axis: bool,
}

impl Aimed {
    /// The ray restricted to the target's `t` +-1% (a hit on the far side does not count).
    pub fn window(&self) -> Ray {
        Ray::segment(self.origin, self.dir, 0.99 * self.t, 1.01 * self.t)
    }
}

impl Mesh {
    pub fn tri(&self, t: &[usize; 3]) -> [Vec3; 3] {
        t.map(|i| self.verts[i])
    }

    /// Unit geometric normal of triangle `t`.
    pub fn normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.tri(&self.tris[t]);
        (b - a).cross(c - a).normalize()
    }

    /// Does any triangle report a hit in the ray's interval with the watertight test?
    pub fn hit_watertight(&self, ray: &Ray) -> bool {
        let pre = WatertightRay::new(ray);
        self.tris.iter().any(|t| {
            let [a, b, c] = self.tri(t);
            ray_triangle_pre(&pre, ray, a, b, c).is_some()
        })
    }

    /// Does any triangle report a hit in the ray's interval with Möller–Trumbore?
    pub fn hit_fast(&self, ray: &Ray) -> bool {
        self.tris.iter().any(|t| {
            let [a, b, c] = self.tri(t);
            ray_triangle_fast(ray, a, b, c).is_some()
        })
    }

    /// The targets: every vertex, and the f32 midpoint `(a + b) * 0.5` and three f32 lerp
    /// points `a + (b - a) * s` of every edge, with their incident faces. Asserts the mesh is
    /// closed and consistently oriented (every edge used once in each direction).
    pub fn targets(&self) -> (Vec<Target>, Vec<Target>) {
        let mut of_vertex = vec![Vec::new(); self.verts.len()];
        // Per undirected edge: its faces, and how often it is used as (lo, hi) and (hi, lo).
        let mut of_edge = std::collections::BTreeMap::new();
        for (fi, t) in self.tris.iter().enumerate() {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                of_vertex[i].push(fi);
                let e = of_edge
                    .entry((i.min(j), i.max(j)))
                    .or_insert((Vec::new(), 0u32, 0u32));
                e.0.push(fi);
                if i < j {
                    e.1 += 1;
                } else {
                    e.2 += 1;
                }
            }
        }
        let vertices = (self.verts.iter().copied().zip(of_vertex))
            .map(|(point, faces)| Target { point, faces })
            .collect();
        let mut edges = Vec::new();
        for (&(i, j), (faces, fwd, back)) in &of_edge {
            assert!(
                (*fwd, *back) == (1, 1),
                "{}: not closed and oriented",
                self.name
            );
            let (a, b) = (self.verts[i], self.verts[j]);
            let lerp = |s: f32| a + (b - a) * s;
            for point in [(a + b) * 0.5, lerp(0.1), lerp(1.0 / 3.0), lerp(0.77)] {
                edges.push(Target {
                    point,
                    faces: faces.clone(),
                });
            }
        }
        (vertices, edges)
    }

    /// The ray crosses the surface transversally at a target whose incident faces are
    /// `faces`: it sees all of them from the same side, none nearly edge-on. Then in exact
    /// arithmetic the faces' projection covers a whole neighbourhood of the target and the ray
    /// must hit. The others graze the surface there (an incident face nearly parallel to the
    /// ray, or faces seen from opposite sides: a silhouette), where the exact ray may touch or
    /// miss.
    pub fn transversal(&self, faces: &[usize], dir: Vec3) -> bool {
        let d = dir.normalize();
        let dots: Vec<f32> = faces.iter().map(|&t| self.normal(t).dot(d)).collect();
        dots.iter().all(|&x| x > 0.01) || dots.iter().all(|&x| x < -0.01)
    }

    /// Rays at `target`: `outside` from random origins 1.5..6 outer radii away and `inside`
    /// from random origins within 0.9 inner radii (`dir = target - origin`, `t = 1`), then the
    /// six axis-aligned rays whose line passes through the target exactly (the origin's
    /// off-axis coordinates are the target's), from 3 outer radii away.
    pub fn aimed_rays(
        &self,
        target: Vec3,
        rng: &mut Rng,
        outside: usize,
        inside: usize,
    ) -> Vec<Aimed> {
        let mut rays = Vec::new();
        for k in 0..outside + inside {
            let (radius, lo, hi) = if k < outside {
                (self.outer, 1.5, 6.0)
            } else {
                (self.inner, 0.0, 0.9)
            };
            let dist = radius as f64 * rng.random_range(lo..hi);
            let origin = f(d(self.center) + unit_dvec(rng) * dist);
            rays.push(Aimed {
                origin,
                dir: target - origin,
                t: 1.0,
                axis: false,
            });
        }
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for sign in [1.0f32, -1.0] {
                let dir = axis * sign;
                let origin = target - dir * (3.0 * self.outer);
                rays.push(Aimed {
                    origin,
                    dir,
                    t: (target - origin).dot(dir),
                    axis: true,
                });
            }
        }
        rays
    }
}

/// An icosahedron subdivided `levels` times on a sphere, the radius jittered by +-8% per
/// vertex (so no two faces are coplanar and no vertex is on a grid), rotated and moved off
/// the origin.
pub fn icosphere(levels: u32, rng: &mut Rng) -> Mesh {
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
    #[rustfmt::skip]
    let mut tris: Vec<[usize; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
        [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
        [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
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
        *v = center + rot * (*v * (radius * rng.random_range(0.92f32..1.08)));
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
pub fn tessellated_cube(n: usize, rng: &mut Rng) -> Mesh {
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
        let jitter = f(unit_dvec(rng)) * (0.2 * rng.random::<f32>());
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

/// Rays aimed exactly at the shared vertices and edges of `mesh` ([`Mesh::targets`]), per
/// target `per_target` from outside plus the six axis-aligned ones ([`Mesh::aimed_rays`]),
/// each restricted to the target's `t` +-1% ([`Aimed::window`]). Rays that graze the surface
/// at the target ([`Mesh::transversal`]) are left out: in exact arithmetic every returned ray
/// hits the closed mesh.
pub fn edge_vertex_rays(mesh: &Mesh, rng: &mut Rng, per_target: usize) -> Vec<Ray> {
    let (vertices, edges) = mesh.targets();
    let mut rays = Vec::new();
    for target in vertices.iter().chain(&edges) {
        for aimed in mesh.aimed_rays(target.point, rng, per_target, 0) {
            if mesh.transversal(&target.faces, aimed.dir) {
                rays.push(aimed.window());
            }
        }
    }
    rays
}

// ---------------------------------------------------------------------------------------------
// Self-occlusion, traced through the kernel.

/// The three self-occlusion modes as the trace options that select them (`epsilon = 1e-4`).
pub const MODES: [(SelfOcclusion, &str); 3] = [
    (SelfOcclusion::Epsilon, "Epsilon 1e-4"),
    (SelfOcclusion::NormalOffset, "NormalOffset 1e-4"),
    (SelfOcclusion::Robust, "Robust"),
];

/// The scene scales measured.
pub const SCALES: [f64; 6] = [1e-3, 1e-1, 1e1, 1e3, 1e5, 1e6];

/// Trace options for a self-occlusion experiment.
pub fn options(mode: SelfOcclusion) -> TraceOptions {
    TraceOptions {
        self_occlusion: mode,
        epsilon: 1e-4,
        max_depth: 4,
        min_weight: 0.0,
        ..TraceOptions::default()
    }
}

/// The surface a secondary ray leaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    Sphere,
    Triangle,
}

/// The secondary ray measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Secondary {
    /// A shadow ray toward a point light on the surface's side.
    Shadow,
    /// The mirror reflection of the camera ray.
    Reflection,
}

/// Normal: the secondary ray leaves within ~18 degrees of the normal. Grazing: 0.6..3.4
/// degrees above the tangent plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Angle {
    Normal,
    Grazing,
}

impl Angle {
    /// The band of cosines between the secondary ray and the normal.
    fn cos_band(self) -> (f64, f64) {
        match self {
            Angle::Normal => (0.95, 1.0),
            Angle::Grazing => (0.01, 0.06),
        }
    }
}

/// Rays traced and spurious self-intersections counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SelfHits {
    pub rays: usize,
    pub spurious: usize,
}

/// The base point and normal of the measured surface at scale `s`: coordinates of order `s`,
/// off every axis.
fn frame(s: f64) -> (DVec3, DVec3) {
    (
        DVec3::new(3.0, 2.0, -1.0) * s,
        DVec3::new(0.3, 1.0, 0.2).normalize(),
    )
}

/// Two unit tangents completing `n`.
fn tangents(n: DVec3) -> (DVec3, DVec3) {
    let t = n.cross(DVec3::new(0.6, 0.0, 0.8)).normalize();
    (t, n.cross(t))
}

/// Spurious self-intersections of `n` secondary rays of kind `kind` leaving `surface` at
/// `angle`, in a scene that holds only that surface, scaled by `s`, traced with `mode`.
///
/// Each camera ray (from 2..20 `s` away, seeing the surface from the normal's side at least
/// 17 degrees above its plane; the reflection case aims within the band instead) hits the
/// surface at a random point. Shadow: a diffuse surface (k_d = 1, ambient 0) lit by one light
/// `1e4 s` away at `angle` from the normal; the only thing a shadow ray could hit is the
/// surface itself, so a pixel of exactly 0 is a spurious self-shadow. Reflection: a perfect
/// mirror; a convex or flat surface cannot see itself, so a second reflection ray in the tree
/// is a spurious self-hit. Camera rays that miss (or a light the kernel finds behind the
/// surface) are not counted.
pub fn self_hits(
    mode: SelfOcclusion,
    s: f64,
    surface: Surface,
    kind: Secondary,
    angle: Angle,
    n: usize,
    rng: &mut Rng,
) -> SelfHits {
    let (p0, n0) = frame(s);
    let (t1, t2) = tangents(n0);
    let (lo, hi) = angle.cos_band();
    // The light (shadow case): in the band as seen from the base point / the sphere's centre.
    let light_dir = around(rng, n0, 0.5 * (lo + hi));
    let light = p0 + light_dir * (1e4 * s);
    let mut scene = OwnedScene::default();
    let m = scene.add_material(match kind {
        Secondary::Shadow => Material::diffuse(Vec3::ONE),
        Secondary::Reflection => Material::mirror(1.0),
    });
    let radius = s;
    match surface {
        Surface::Sphere => scene.add_sphere(
            Sphere {
                center: f(p0),
                radius: radius as f32,
            },
            m,
        ),
        Surface::Triangle => {
            let v = |a: f64, b: f64| f(p0 + (t1 * a + t2 * b) * (4.0 * s));
            scene.add_triangle(
                Triangle {
                    a: v(-1.0, -1.0),
                    b: v(1.2, -0.8),
                    c: v(-0.3, 1.1),
                },
                m,
            )
        }
    }
    if kind == Secondary::Shadow {
        scene.lights.push(Light {
            position: f(light),
            intensity: Vec3::ONE,
        });
    }
    scene.background = Background::constant(Vec3::splat(0.5));
    scene.build();
    let sc = scene.scene();
    let Ok(ps) = sc.prepare() else {
        return SelfHits::default();
    };
    let opts = options(mode);
    let mut out = SelfHits::default();
    for _ in 0..n {
        // The target point and its normal.
        let (p, np) = match surface {
            Surface::Sphere => {
                let np = match kind {
                    // Where the light is at `angle` from the normal.
                    Secondary::Shadow => {
                        let c = rng.random_range(lo..hi);
                        around(rng, light_dir, c)
                    }
                    Secondary::Reflection => {
                        let c = rng.random_range(-1.0..1.0);
                        around(rng, n0, c)
                    }
                };
                (p0 + np * radius, np)
            }
            Surface::Triangle => {
                let (a, b) = (rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
                (p0 + (t1 * a + t2 * b) * (4.0 * s), n0)
            }
        };
        let view = match kind {
            Secondary::Shadow => {
                let l = (light - p).normalize();
                let c = l.dot(np);
                if !(c > lo * 0.5 && c < hi * 1.5) {
                    continue;
                }
                let c = rng.random_range(0.3..1.0);
                around(rng, np, c)
            }
            // The reflected ray leaves at the same angle the camera ray came in.
            Secondary::Reflection => {
                let c = rng.random_range(lo..hi);
                around(rng, np, c)
            }
        };
        let origin = f(p + view * (s * rng.random_range(2.0..20.0)));
        let ray = Ray::new(origin, f(p) - origin);
        let mut stats = TraceStats::default();
        let Ok(c) = trace(&ps, &ray, &opts, &mut stats) else {
            continue;
        };
        match kind {
            Secondary::Shadow => {
                if stats.shadow_rays == 0 {
                    continue;
                }
                out.rays += 1;
                out.spurious += (c.x == 0.0) as usize;
            }
            Secondary::Reflection => {
                if stats.reflection_rays == 0 {
                    continue;
                }
                out.rays += 1;
                out.spurious += (stats.reflection_rays > 1) as usize;
            }
        }
    }
    out
}

/// Light leaks past a legitimate near occluder: a diffuse floor (the surface of
/// [`self_hits`]) and, `gap` (relative to `s`) above it, a parallel opaque sheet; the light
/// is straight above, so every floor point under the sheet is in shadow (ambient 0: pixel 0).
/// The camera sits inside the gap, at half its height, and looks down at the floor under the
/// sheet's middle at 10..80 degrees. A lit pixel is a leak: the shadow ray started beyond the
/// sheet (`NormalOffset`, `Robust` when the offset exceeds the gap) or skipped it
/// (`Epsilon`: `t_min` longer than the gap).
pub fn contact_leaks(mode: SelfOcclusion, s: f64, gap: f64, n: usize, rng: &mut Rng) -> SelfHits {
    let (p0, n0) = frame(s);
    let (t1, t2) = tangents(n0);
    let mut scene = OwnedScene::default();
    let m = scene.add_material(Material::diffuse(Vec3::ONE));
    let tri = |h: f64, k: f64| {
        let v = |a: f64, b: f64| f(p0 + n0 * (h * s) + (t1 * a + t2 * b) * (k * s));
        Triangle {
            a: v(-1.0, -1.0),
            b: v(1.2, -0.8),
            c: v(-0.3, 1.1),
        }
    };
    scene.add_triangle(tri(0.0, 8.0), m);
    scene.add_triangle(tri(gap, 4.0), m);
    scene.lights.push(Light {
        position: f(p0 + n0 * (1e4 * s)),
        intensity: Vec3::ONE,
    });
    scene.build();
    let sc = scene.scene();
    let Ok(ps) = sc.prepare() else {
        return SelfHits::default();
    };
    let opts = options(mode);
    let mut out = SelfHits::default();
    for _ in 0..n {
        let (a, b) = (rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
        let cam = p0 + n0 * (0.5 * gap * s) + (t1 * a + t2 * b) * (4.0 * s);
        let c = rng.random_range(0.17..0.98);
        let dir = around(rng, -n0, c);
        let ray = Ray::new(f(cam), f(dir));
        let mut stats = TraceStats::default();
        let Ok(c) = trace(&ps, &ray, &opts, &mut stats) else {
            continue;
        };
        if stats.shadow_rays == 0 {
            continue;
        }
        out.rays += 1;
        out.leaks_add(c.x > 0.0);
    }
    out
}

impl SelfHits {
    fn leaks_add(&mut self, leak: bool) {
        self.spurious += leak as usize;
    }
    /// `spurious / rays` in percent.
    pub fn percent(&self) -> f64 {
        100.0 * self.spurious as f64 / self.rays.max(1) as f64
    }
}

/// The batches the packet queries' tests (`tests/packets.rs`, `tests/packets_closest.rs`) run
/// on, as ranges of a batch of `n` rays: the whole batch, then a few odd-sized slices of it
/// (clamped to `n`), so that packets start mid-batch and end short.
pub fn batch_slices(n: usize) -> [core::ops::Range<usize>; 5] {
    [(0, n), (3, 13), (1, 1), (5, 0), (7, 77)]
        .map(|(start, len)| start.min(n)..(start + len).min(n))
}

/// Incoherent segments for the packet queries' tests (`tests/packets.rs`,
/// `tests/packets_closest.rs`): from random points of the box `lo..hi` in random directions
/// (every octant), some of them starting behind their origin (`t_min < 0`), some invalid
/// (NaN, zero or infinite parts, an empty segment).
pub fn incoherent_segments(rng: &mut Rng, lo: Vec3, hi: Vec3, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|i| {
            let o = lo + (hi - lo) * Vec3::new(rng.random(), rng.random(), rng.random());
            let d = unit_dvec(rng).as_vec3();
            let len = rng.random_range(0.01f32..2.0) * (hi - lo).length();
            match i % 41 {
                0 => Ray::segment(o, d, -0.5, len),
                1 => Ray::segment(o, Vec3::new(f32::NAN, 0.0, 1.0), 0.0, len),
                2 => Ray::segment(o, Vec3::ZERO, 0.0, len),
                3 => Ray::segment(Vec3::new(0.0, f32::INFINITY, 0.0), d, 0.0, len),
                4 => Ray::segment(o, d, 0.0, f32::INFINITY),
                5 => Ray::segment(o, d, len, 0.5 * len),
                _ => Ray::segment(o, d, 0.0, len),
            }
        })
        .collect()
}
