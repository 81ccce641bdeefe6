//! Seeded cases and measurements shared by `benches/tradeoffs.rs` and `tests/self_occlusion.rs`
//! (included with `#[path]`; public API of `whitted` only): a portable generator, f64
//! references, the random sphere/triangle cases of `tests/geometry.rs`, a closed jittered
//! icosphere with its shared edges and vertices, and the self-occlusion and contact-leak
//! experiments traced through the real kernel.
#![allow(dead_code)]

use glam::DVec3;
use whitted::trace::{
    trace, Background, Light, Material, OwnedScene, SelfOcclusion, Sphere, TraceOptions,
    TraceStats, Triangle,
};
use whitted::{Ray, Vec3};

/// splitmix64: portable, seeded, specified bit for bit.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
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

pub fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

pub fn f(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// A unit vector at angle `acos(cos)` from unit `axis`, in a random azimuth.
pub fn around(rng: &mut Rng, axis: DVec3, cos: f64) -> DVec3 {
    let perp = loop {
        let u = rng.unit();
        let p = u - axis * u.dot(axis);
        if p.length() > 0.1 {
            break p.normalize();
        }
    };
    axis * cos + perp * (1.0 - cos * cos).max(0.0).sqrt()
}

// ---------------------------------------------------------------------------------------------
// f64 references, evaluated on the f32 inputs (converted exactly).

/// Nearest root of |o + t d - c| = r in (t_min, t_max) in f64 (stable form).
pub fn ref_sphere(ray: &Ray, c: Vec3, r: f32) -> Option<f64> {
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
    if near > lo && near < hi {
        Some(near)
    } else if far > lo && far < hi {
        Some(far)
    } else {
        None
    }
}

/// Ray/triangle in f64 by Cramer's rule: t.
pub fn ref_triangle(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<f64> {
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
    (inside && t > ray.t_min as f64 && t < ray.t_max as f64).then_some(t)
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
    let r = scale * rng.range(0.5, 2.0);
    let c = DVec3::new(
        rng.range(-2.0, 2.0),
        rng.range(-2.0, 2.0),
        rng.range(-2.0, 2.0),
    ) * r;
    let w = rng.unit();
    let o = c + w * (dist * r);
    let target = loop {
        let u = rng.unit();
        if u.dot(w) > cap_cos {
            break c + u * r;
        }
    };
    let (o, c, r) = (f(o), f(c), r as f32);
    (Ray::new(o, f(target - d(o))), c, r)
}

/// A random triangle of size ~`scale` and a ray from ~0.5..5 `scale` away aimed at the
/// barycentric point `(u, v)` drawn from `[lo, hi)` (inside for `lo > 0`, `u + v < 1`), at
/// an angle of at least acos(0.2) from the plane. Returns the ray, the vertices and whether
/// the aimed point is inside.
pub fn triangle_case(rng: &mut Rng, scale: f64, lo: f64, hi: f64) -> (Ray, [Vec3; 3], bool) {
    loop {
        let ctr = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let (a, b, c) = (ctr + rng.unit(), ctr + rng.unit(), ctr + rng.unit());
        let (a, b, c) = (f(a * scale), f(b * scale), f(c * scale));
        let n = (d(b) - d(a)).cross(d(c) - d(a));
        if n.length() < 0.05 * scale * scale {
            continue;
        }
        let n = n.normalize();
        let (u, v) = (rng.range(lo, hi), rng.range(lo, hi));
        let inside = u > 0.0 && v > 0.0 && u + v < 1.0;
        if lo > 0.0 && u + v > 0.95 {
            continue;
        }
        let target = d(a) * (1.0 - u - v) + d(b) * u + d(c) * v;
        let w = rng.unit();
        if w.dot(n).abs() < 0.2 {
            continue;
        }
        let o = f(target + w * (scale * rng.range(0.5, 5.0)));
        let dir = f((target - d(o)) * rng.range(0.1, 10.0));
        return (Ray::new(o, dir), [a, b, c], inside);
    }
}

// ---------------------------------------------------------------------------------------------
// A closed mesh and rays aimed exactly at its shared edges and vertices.

/// An indexed, closed, consistently oriented triangle mesh.
pub struct Mesh {
    pub verts: Vec<Vec3>,
    pub tris: Vec<[usize; 3]>,
    pub center: Vec3,
    /// Radius of a ball around `center` containing the mesh.
    pub outer: f32,
}

impl Mesh {
    pub fn tri(&self, t: &[usize; 3]) -> [Vec3; 3] {
        t.map(|i| self.verts[i])
    }
    fn normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.tri(&self.tris[t]);
        (b - a).cross(c - a).normalize()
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
        *v = center + rot * (*v * (radius * rng.range(0.92, 1.08) as f32));
    }
    Mesh {
        verts,
        tris,
        center,
        outer: 1.1 * radius,
    }
}

/// Rays aimed exactly at the shared vertices and edges of `mesh`: targets are every vertex,
/// the f32 midpoint and three f32 lerp points of every edge; per target `per_target` rays
/// from random origins 1.5..6 outer radii away (`dir = target - origin`) plus the six
/// axis-aligned rays whose line passes through the target exactly. Rays that graze the
/// surface at the target (an incident face nearly edge-on, or faces seen from both sides: a
/// silhouette, where the exact ray may touch or miss) are left out. In exact arithmetic every
/// returned ray hits the closed mesh; each ray's interval is the target's `t` +-1%, so a
/// hit on the far side of the mesh does not count.
pub fn edge_vertex_rays(mesh: &Mesh, rng: &mut Rng, per_target: usize) -> Vec<Ray> {
    let mut faces_of_vertex = vec![Vec::new(); mesh.verts.len()];
    let mut faces_of_edge = std::collections::BTreeMap::new();
    for (fi, t) in mesh.tris.iter().enumerate() {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            faces_of_vertex[i].push(fi);
            faces_of_edge
                .entry((i.min(j), i.max(j)))
                .or_insert_with(Vec::new)
                .push(fi);
        }
    }
    let mut targets: Vec<(Vec3, Vec<usize>)> =
        mesh.verts.iter().copied().zip(faces_of_vertex).collect();
    for (&(i, j), faces) in &faces_of_edge {
        assert_eq!(faces.len(), 2, "not a closed mesh");
        let (a, b) = (mesh.verts[i], mesh.verts[j]);
        targets.push(((a + b) * 0.5, faces.clone()));
        for s in [0.1f32, 1.0 / 3.0, 0.77] {
            targets.push((a + (b - a) * s, faces.clone()));
        }
    }
    let transversal = |faces: &[usize], dir: Vec3| {
        let d = dir.normalize();
        let dots: Vec<f32> = faces.iter().map(|&t| mesh.normal(t).dot(d)).collect();
        dots.iter().all(|&x| x > 0.01) || dots.iter().all(|&x| x < -0.01)
    };
    let mut rays = Vec::new();
    for (target, faces) in &targets {
        for _ in 0..per_target {
            let o = d(mesh.center) + rng.unit() * (mesh.outer as f64 * rng.range(1.5, 6.0));
            let o = f(o);
            let dir = *target - o;
            if transversal(faces, dir) {
                rays.push(Ray::segment(o, dir, 0.99, 1.01));
            }
        }
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            for sign in [1.0f32, -1.0] {
                let dir = axis * sign;
                if transversal(faces, dir) {
                    let t = 3.0 * mesh.outer;
                    rays.push(Ray::segment(*target - dir * t, dir, 0.99 * t, 1.01 * t));
                }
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
                        let c = rng.range(lo, hi);
                        around(rng, light_dir, c)
                    }
                    Secondary::Reflection => {
                        let c = rng.range(-1.0, 1.0);
                        around(rng, n0, c)
                    }
                };
                (p0 + np * radius, np)
            }
            Surface::Triangle => {
                let (a, b) = (rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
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
                let c = rng.range(0.3, 1.0);
                around(rng, np, c)
            }
            // The reflected ray leaves at the same angle the camera ray came in.
            Secondary::Reflection => {
                let c = rng.range(lo, hi);
                around(rng, np, c)
            }
        };
        let origin = f(p + view * (s * rng.range(2.0, 20.0)));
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
        let (a, b) = (rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
        let cam = p0 + n0 * (0.5 * gap * s) + (t1 * a + t2 * b) * (4.0 * s);
        let c = rng.range(0.17, 0.98);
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
