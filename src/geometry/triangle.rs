use super::ray::{in_interval, max_abs, normalize_scaled, pow2_inv_scale};
use crate::{Hit, Ray};
use glam::{Vec3, Vec3Swizzles, Vec4};

/// Which ray/triangle test to use.
///
/// ```
/// use whitted::{Ray, TriangleTest, Vec3};
/// let ray = Ray::new(Vec3::new(0.25, 0.25, -1.0), Vec3::Z);
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
///     let hit = test.intersect(&ray, a, b, c).unwrap();
///     assert_eq!((hit.t, hit.u, hit.v), (1.0, 0.25, 0.25));
/// }
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TriangleTest {
    /// Woop, Benthin and Wald 2013: no ray ever slips through a shared edge or vertex.
    #[default]
    Watertight,
    /// Möller–Trumbore 1997: faster, may leak at shared edges.
    MollerTrumbore,
}

impl TriangleTest {
    /// Intersect with the chosen test: [`ray_triangle`] or [`ray_triangle_fast`].
    ///
    /// ```
    /// use whitted::{Ray, TriangleTest, Vec3};
    /// let ray = Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z);
    /// let hit = TriangleTest::MollerTrumbore.intersect(&ray, Vec3::ZERO, Vec3::X, Vec3::Y);
    /// assert_eq!(hit.unwrap().normal, Vec3::Z); // geometric normal, not flipped
    /// ```
    #[inline]
    pub fn intersect(self, ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
        match self {
            TriangleTest::Watertight => ray_triangle(ray, a, b, c),
            TriangleTest::MollerTrumbore => ray_triangle_fast(ray, a, b, c),
        }
    }
}

/// Unit geometric normal `normalize((b-a) x (c-a))`. The edges are rescaled by exact powers of
/// two first (no overflow at `1e30`, no underflow at `1e-30`); if the f32 cross product still
/// cancels to zero the edges and cross product are redone in f64. `None` only when the
/// triangle is degenerate (zero area) at that precision.
#[inline]
pub(crate) fn triangle_normal(a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    let e1 = b - a;
    let e2 = c - a;
    let e1s = e1 * pow2_inv_scale(max_abs(e1));
    let e2s = e2 * pow2_inv_scale(max_abs(e2));
    if let Some(n) = normalize_scaled(e1s.cross(e2s)) {
        return Some(n);
    }
    // f64: differences of f32 values and products of those are (nearly) exact.
    let d = |p: Vec3, q: Vec3| {
        (
            p.x as f64 - q.x as f64,
            p.y as f64 - q.y as f64,
            p.z as f64 - q.z as f64,
        )
    };
    let (ux, uy, uz) = d(b, a);
    let (vx, vy, vz) = d(c, a);
    let (nx, ny, nz) = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx);
    let len = libm::sqrt(nx * nx + ny * ny + nz * nz);
    if len.is_nan() || len <= 0.0 || !len.is_finite() {
        return None;
    }
    normalize_scaled(Vec3::new(
        (nx / len) as f32,
        (ny / len) as f32,
        (nz / len) as f32,
    ))
}

/// The part of [`triangle_hit`]'s acceptance that does not need the normal: `t` inside the
/// ray's interval, a finite point and finite barycentrics.
#[inline]
pub(crate) fn hit_is_finite(
    ray: &Ray,
    t: f32,
    (u, v, w): (f32, f32, f32),
    [a, b, c]: [Vec3; 3],
) -> bool {
    in_interval(ray, t) && (a * w + b * u + c * v).is_finite() && u.is_finite() && v.is_finite()
}

/// Finish a triangle hit: interval test, barycentric point `w a + u b + v c`, normal.
#[inline]
pub(crate) fn triangle_hit(
    ray: &Ray,
    t: f32,
    (u, v, w): (f32, f32, f32),
    [a, b, c]: [Vec3; 3],
) -> Option<Hit> {
    if !in_interval(ray, t) {
        return None;
    }
    triangle_hit_with_normal(ray, t, (u, v, w), [a, b, c], triangle_normal(a, b, c))
}

/// [`triangle_hit`] with the triangle's normal given (`triangle_normal(a, b, c)`, as a
/// [`Triangle4`](crate::Triangle4) stores it): the same hit, bit for bit.
#[inline]
pub(crate) fn triangle_hit_with_normal(
    ray: &Ray,
    t: f32,
    (u, v, w): (f32, f32, f32),
    [a, b, c]: [Vec3; 3],
    normal: Option<Vec3>,
) -> Option<Hit> {
    if !in_interval(ray, t) {
        return None;
    }
    let normal = normal?;
    let point = a * w + b * u + c * v;
    if !point.is_finite() || !u.is_finite() || !v.is_finite() {
        return None;
    }
    Some(Hit {
        t,
        point,
        normal,
        u,
        v,
    })
}

/// The per-ray part of the watertight test of Woop, Benthin and Wald, "Watertight Ray/Triangle
/// Intersection", JCGT 2(1), 2013: the axis `kz` of the largest direction component, `kx`,
/// `ky` the next two (swapped when `d[kz] < 0` to keep the winding), and the shear constants
/// `Sx = d[kx]/d[kz]`, `Sy = d[ky]/d[kz]`, `Sz = 1/d[kz]` that map the ray to the +z axis.
///
/// Build it once per ray and pass it to [`ray_triangle_pre`] for every triangle (BVH
/// traversal). The direction is first rescaled by an exact power of two (`|d[kz]|` in
/// `[1, 2)`), so tiny or huge directions work; `t` is converted back to units of `dir`.
/// An invalid ray ([`Ray::is_valid`]) gives a `WatertightRay` for which every test misses.
///
/// ```
/// use whitted::{ray_triangle_pre, Ray, Vec3, WatertightRay};
/// let ray = Ray::new(Vec3::new(0.2, 0.2, 2.0), Vec3::new(0.0, 0.0, -2.0));
/// let pre = WatertightRay::new(&ray);
/// let hit = ray_triangle_pre(&pre, &ray, Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
/// assert_eq!(hit.t, 1.0);
/// assert!(ray_triangle_pre(&pre, &ray, Vec3::X, Vec3::Y, Vec3::Z * 5.0).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatertightRay {
    /// `(kx, ky, kz)` as one of the six swizzles, chosen once per ray.
    pub(crate) perm: Perm,
    /// The same `(kx, ky, kz)` as axes, for reading rows of structure-of-arrays vertices
    /// ([`Triangle4`](crate::Triangle4)) in the permuted order.
    pub(crate) axes: [Axis; 3],
    pub(crate) sx: f32,
    pub(crate) sy: f32,
    pub(crate) sz: f32,
    /// Power of two that converts the sheared-space `t` back to units of `dir`.
    pub(crate) t_scale: f32,
    /// The origin negated, `-o`, so that the block test ([`Triangle4`](crate::Triangle4))
    /// forms `v - o` as `(-o) + v`: the same IEEE result (`x - y` is `x + (-y)`), with the
    /// vertex row loaded by the addition itself. Negated here, once per ray: negated in the
    /// block test, the compiler turns the addition back into a subtraction.
    pub(crate) neg_origin: Vec3,
    pub(crate) valid: bool,
}

/// One coordinate axis; the discriminant is the component's index (`x` = 0).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Axis {
    X = 0,
    Y = 1,
    Z = 2,
}

/// The axis permutation `(kx, ky, kz)` of a [`WatertightRay`]: one of the six orders of
/// `(x, y, z)`, so that a vertex is permuted by one swizzle instead of three per-axis choices.
/// The discriminant is `2 kz + swap` (see [`Perm::new`]).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Perm {
    Yzx = 0,
    Zyx = 1,
    Zxy = 2,
    Xzy = 3,
    Xyz = 4,
    Yxz = 5,
}

impl Perm {
    /// The permutation for `kz` (0 = x, 1 = y, otherwise z), `(kx, ky)` the next two axes in
    /// cyclic order, swapped when `swap`: the one whose discriminant is `2 kz + swap`.
    #[inline]
    const fn new(kz: u8, swap: bool) -> Self {
        match 2 * kz + swap as u8 {
            0 => Perm::Yzx,
            1 => Perm::Zyx,
            2 => Perm::Zxy,
            3 => Perm::Xzy,
            4 => Perm::Xyz,
            _ => Perm::Yxz,
        }
    }

    /// `(kx, ky, kz)` as axes.
    #[inline]
    const fn axes(self) -> [Axis; 3] {
        use Axis::{X, Y, Z};
        match self {
            Perm::Yzx => [Y, Z, X],
            Perm::Zyx => [Z, Y, X],
            Perm::Zxy => [Z, X, Y],
            Perm::Xzy => [X, Z, Y],
            Perm::Xyz => [X, Y, Z],
            Perm::Yxz => [Y, X, Z],
        }
    }

    /// The three vertices permuted to `(kx, ky, kz)`: one branch (the same for every triangle
    /// of a ray) instead of one per coordinate.
    #[inline(always)]
    fn apply(self, [a, b, c]: [Vec3; 3]) -> [Vec3; 3] {
        match self {
            Perm::Xyz => [a, b, c],
            Perm::Xzy => [a.xzy(), b.xzy(), c.xzy()],
            Perm::Yxz => [a.yxz(), b.yxz(), c.yxz()],
            Perm::Yzx => [a.yzx(), b.yzx(), c.yzx()],
            Perm::Zxy => [a.zxy(), b.zxy(), c.zxy()],
            Perm::Zyx => [a.zyx(), b.zyx(), c.zyx()],
        }
    }
}

/// The permutation and axes of [`WatertightRay::new`] by `order | signs << 3`: `order` bit 0
/// `|dx| >= |dy|`, bit 1 `|dx| >= |dz|`, bit 2 `|dy| >= |dz|`; `signs` the sign bits of
/// `dx, dy, dz`. `kz` is the largest component, the first of equals; the permutation is the
/// one of discriminant `2 kz + swap`, `swap` the sign of `d[kz]` ([`Perm::new`]).
const SETUP: [(Perm, [Axis; 3]); 64] = {
    let mut table = [(Perm::Xyz, [Axis::X, Axis::Y, Axis::Z]); 64];
    let mut i = 0;
    while i < 64 {
        let (x_ge_y, x_ge_z, y_ge_z) = (i & 1 != 0, i & 2 != 0, i & 4 != 0);
        let kz = if x_ge_y && x_ge_z {
            0
        } else if y_ge_z {
            1
        } else {
            2
        };
        let swap = (i >> (3 + kz)) & 1 != 0;
        let perm = Perm::new(kz as u8, swap);
        table[i] = (perm, perm.axes());
        i += 1;
    }
    table
};

/// Lane `k` of `v`.
#[inline(always)]
fn coord4(v: Vec4, k: Axis) -> f32 {
    match k {
        Axis::X => v.x,
        Axis::Y => v.y,
        Axis::Z => v.z,
    }
}

impl WatertightRay {
    /// Precompute the ray's axis permutation and shear (Woop et al. 2013, section 3).
    ///
    /// ```
    /// use whitted::{ray_triangle_pre, Ray, Vec3, WatertightRay};
    /// // Axis-aligned with a -0.0 component; one precomputation serves every triangle.
    /// let ray = Ray::new(Vec3::new(0.25, 0.25, 1.0), Vec3::new(0.0, -0.0, -3.0));
    /// let pre = WatertightRay::new(&ray);
    /// let tris = [(Vec3::ZERO, Vec3::X, Vec3::Y), (Vec3::X, Vec3::ONE, Vec3::Y)];
    /// let hits: Vec<_> = tris.iter().filter_map(|&(a, b, c)| ray_triangle_pre(&pre, &ray, a, b, c)).collect();
    /// assert_eq!(hits.len(), 1);
    /// assert_eq!(hits[0].t, 1.0 / 3.0);
    /// ```
    // Out of line: once per ray, and inlined into a BVH walk's leaf visitor it costs the walk
    // more than the call (callgrind, bunny closest-hit).
    #[inline(never)]
    pub fn new(ray: &Ray) -> Self {
        Self::setup(ray)
    }

    /// [`WatertightRay::new`] inline, for builds of it for other instruction sets (the wide
    /// BVH queries call an AVX2 build when the CPU has it).
    #[inline(always)]
    pub(crate) fn setup(ray: &Ray) -> Self {
        let dir = ray.dir;
        // `m` is `max_abs(dir)`.
        let (valid, m) = ray.validity();
        let (d0, m0) = if valid {
            (Vec4::new(dir.x, dir.y, dir.z, 0.0), m)
        } else {
            (Vec4::Z, 1.0)
        };
        let sd = pow2_inv_scale(m0);
        let d = d0 * sd;
        // The largest component (the first of equals wins, as in pbrt's MaxComponentIndex)
        // and its sign, from one comparison of magnitudes and the sign bits: `SETUP` by
        // `|dx| >= |dy|`, `|dx| >= |dz|`, `|dy| >= |dz|` (bits 0-2) and the signs of
        // `dx, dy, dz` (bits 3-5). `d[kz]` is never zero (`|d[kz]|` is in `[1, 2)`), so its
        // sign bit is `d[kz] < 0`.
        let a = d.abs();
        let order = Vec4::new(a.x, a.x, a.y, 0.0)
            .cmpge(Vec4::new(a.y, a.z, a.z, 1.0))
            .bitmask();
        let signs = d.is_negative_bitmask() & 7;
        let (perm, axes) = SETUP
            .get((order | signs << 3) as usize)
            .copied()
            .unwrap_or((Perm::Xyz, [Axis::X, Axis::Y, Axis::Z]));
        let [kx, ky, kz] = axes;
        let dz = Vec4::splat(coord4(d, kz));
        // Three IEEE divisions in one: `(d[kx], d[ky]) / d[kz]` among the first three lanes,
        // `1 / d[kz]` in the fourth.
        let q = d.with_w(1.0) / dz;
        let (sx, sy, sz) = (coord4(q, kx), coord4(q, ky), q.w);
        Self {
            perm,
            axes,
            sx,
            sy,
            sz,
            t_scale: sd,
            neg_origin: -ray.origin,
            valid,
        }
    }
}

/// Watertight ray/triangle intersection (Woop, Benthin and Wald, JCGT 2013), from a
/// precomputed [`WatertightRay`] that must have been built from `ray`.
///
/// The vertices are translated to the ray origin and sheared so the ray is the +z axis; the
/// 2D edge functions `U, V, W` of the sheared vertices decide inclusion. An edge shared by two
/// triangles gives bit-for-bit opposite edge functions in both, and a value that is exactly 0
/// (or, beyond the paper, subnormal or overflowing: coordinates near `1e±20` and beyond) is
/// recomputed in f64, where the products of f32 values are exact, so every sign is exact.
/// Zero counts as inside for both neighbours: a ray through a shared edge or vertex of a
/// closed mesh hits at least one of its triangles, and never slips through. Both windings hit
/// (no back-face culling). There is no determinant epsilon: only `det = U + V + W == 0` (the
/// ray in the triangle's plane, or a degenerate triangle) is rejected, so a triangle `1e-8`
/// across is hit; an exactly degenerate (zero-area) triangle gives `None`.
///
/// Precision: the vertices are taken relative to the ray origin in f32, so positions are
/// resolved to about `eps * |v - o|`. A triangle smaller than that (`1e-8` across seen from
/// `1` away) collapses and may be missed, but consistently with its neighbours, so no gap
/// opens in a mesh; a ray that merely grazes a silhouette edge or vertex may pass on either
/// side of it, as the exact ray may.
///
/// Returns `t` in `(t_min, t_max)` (units of `dir`), `u`, `v` the barycentrics of `b` and `c`,
/// the point `(1-u-v) a + u b + v c` and the normal `normalize((b-a) x (c-a))` (not flipped).
///
/// ```
/// use whitted::{ray_triangle_pre, Ray, Vec3, WatertightRay};
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// // Exactly through the shared edge b-c of two triangles: both report it.
/// let ray = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
/// let pre = WatertightRay::new(&ray);
/// assert!(ray_triangle_pre(&pre, &ray, a, b, c).is_some());
/// assert!(ray_triangle_pre(&pre, &ray, Vec3::ONE.with_z(0.0), c, b).is_some());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
#[inline]
pub fn ray_triangle_pre(pre: &WatertightRay, ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    let (t, uvw) = watertight_barycentrics(pre, ray, a, b, c)?;
    triangle_hit(ray, t, uvw, [a, b, c])
}

/// The part of [`ray_triangle_pre`] before its ending ([`triangle_hit`]): `t` and the
/// barycentrics `(u, v, w)` of a ray that crosses the triangle's plane inside all three
/// edges, whatever its segment; `None` otherwise (and for what `ray_triangle_pre` rejects
/// before its ending: an invalid `pre`, a non-finite vertex, `det == 0`).
#[inline(always)]
pub(crate) fn watertight_barycentrics(
    pre: &WatertightRay,
    ray: &Ray,
    a: Vec3,
    b: Vec3,
    c: Vec3,
) -> Option<(f32, (f32, f32, f32))> {
    if !pre.valid || !a.is_finite() || !b.is_finite() || !c.is_finite() {
        return None;
    }
    let o = ray.origin;
    // The vertices relative to the ray origin, permuted to (kx, ky, kz).
    let [pa, pb, pc] = pre.perm.apply([a - o, b - o, c - o]);
    // Shear and scale (Woop et al., eq. 3); z is kept unsheared until needed.
    let (ax, ay) = (pa.x - pre.sx * pa.z, pa.y - pre.sy * pa.z);
    let (bx, by) = (pb.x - pre.sx * pb.z, pb.y - pre.sy * pb.z);
    let (cx, cy) = (pc.x - pre.sx * pc.z, pc.y - pre.sy * pc.z);
    // Scaled barycentric coordinates: 2D edge functions (eq. 4).
    let eu = cx * by - cy * bx;
    let ev = ax * cy - ay * cx;
    let ew = bx * ay - by * ax;
    if eu.is_normal() && ev.is_normal() && ew.is_normal() {
        if (eu < 0.0 || ev < 0.0 || ew < 0.0) && (eu > 0.0 || ev > 0.0 || ew > 0.0) {
            return None;
        }
        let det = eu + ev + ew;
        let (az, bz, cz) = (pre.sz * pa.z, pre.sz * pb.z, pre.sz * pc.z);
        let tt = eu * az + ev * bz + ew * cz;
        if det.is_normal() && (tt.is_normal() || tt == 0.0) {
            let rcp = 1.0 / det;
            let t = tt * rcp * pre.t_scale;
            return Some((t, (ev * rcp, ew * rcp, eu * rcp)));
        }
    }
    // Double-precision fallback (Woop et al., section 3.2): f32 x f32 products are exact in
    // f64, so the signs of the edge functions are exact.
    let (ax, ay, bx, by, cx, cy) = (
        ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
    );
    let eu = cx * by - cy * bx;
    let ev = ax * cy - ay * cx;
    let ew = bx * ay - by * ax;
    if (eu < 0.0 || ev < 0.0 || ew < 0.0) && (eu > 0.0 || ev > 0.0 || ew > 0.0) {
        return None;
    }
    let det = eu + ev + ew;
    if det == 0.0 {
        return None;
    }
    let sz = pre.sz as f64;
    let (az, bz, cz) = (sz * pa.z as f64, sz * pb.z as f64, sz * pc.z as f64);
    let tt = eu * az + ev * bz + ew * cz;
    let rcp = 1.0 / det;
    let t = (tt * rcp) as f32 * pre.t_scale;
    let (u, v, w) = ((ev * rcp) as f32, (ew * rcp) as f32, (eu * rcp) as f32);
    Some((t, (u, v, w)))
}

/// Watertight ray/triangle intersection of Woop, Benthin and Wald, "Watertight Ray/Triangle
/// Intersection", JCGT 2(1), 2013; see [`ray_triangle_pre`] for the details and the
/// guarantees. This is `ray_triangle_pre(&WatertightRay::new(ray), ray, a, b, c)`; use the
/// precomputed form when testing one ray against many triangles.
///
/// `None` for a miss, an invalid ray, a non-finite vertex or a degenerate triangle.
///
/// ```
/// use whitted::{ray_triangle, Ray, Vec3};
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// let hit = ray_triangle(&Ray::new(Vec3::new(0.25, 0.5, 2.0), -Vec3::Z), a, b, c).unwrap();
/// assert_eq!((hit.t, hit.u, hit.v), (2.0, 0.25, 0.5));
/// assert_eq!(hit.point, Vec3::new(0.25, 0.5, 0.0));
/// assert_eq!(hit.normal, Vec3::Z);
/// // A triangle 1e-8 across is still hit; a degenerate one never.
/// let tiny = ray_triangle(&Ray::new(Vec3::new(2e-9, 2e-9, 1.0), -Vec3::Z), a, a + Vec3::X * 1e-8, a + Vec3::Y * 1e-8);
/// assert!(tiny.is_some());
/// assert!(ray_triangle(&Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z), a, b, b * 2.0).is_none());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_triangle(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    ray_triangle_pre(&WatertightRay::new(ray), ray, a, b, c)
}

/// Möller–Trumbore ray/triangle intersection: Möller and Trumbore, "Fast, Minimum Storage
/// Ray/Triangle Intersection", Journal of Graphics Tools 2(1), 1997 (the fast variant).
///
/// With `e1 = b - a`, `e2 = c - a`, `p = d x e2`, `det = e1.p`, `s = o - a`, `q = s x e1`:
/// `u = s.p / det`, `v = d.q / det`, `t = e2.q / det`, accepted for `u >= 0`, `v >= 0`,
/// `u + v <= 1`. There is no epsilon: only `det == 0` exactly (ray parallel to the plane or a
/// degenerate triangle) is rejected, so a triangle `1e-8` across is hit. Same outputs as
/// [`ray_triangle`] (`t`, barycentrics `u`, `v` of `b` and `c`, point `(1-u-v) a + u b + v c`,
/// normal `normalize((b-a) x (c-a))`).
///
/// Not watertight: `u`, `v` are rounded independently in each triangle, so a ray through a
/// shared edge or vertex can be rejected by all its triangles: `tests/watertight.rs` measures
/// about 7% of rays aimed at edge and vertex points of closed meshes slipping through (10% of
/// rays aimed from random origins, 1-2% of axis-aligned rays through the point exactly).
/// `det` is a product of three lengths, so it overflows for coordinates near `1e13` and
/// underflows near `1e-13` (then `None`); the watertight test rescales instead.
///
/// ```
/// use whitted::{ray_triangle_fast, Ray, Vec3};
/// let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
/// let hit = ray_triangle_fast(&Ray::new(Vec3::new(0.25, 0.5, 2.0), -Vec3::Z), a, b, c).unwrap();
/// assert_eq!((hit.t, hit.u, hit.v), (2.0, 0.25, 0.5));
/// assert!(ray_triangle_fast(&Ray::new(Vec3::new(0.25, 0.5, 2.0), Vec3::X), a, b, c).is_none());
/// ```
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub fn ray_triangle_fast(ray: &Ray, a: Vec3, b: Vec3, c: Vec3) -> Option<Hit> {
    if !ray.is_valid() || !a.is_finite() || !b.is_finite() || !c.is_finite() {
        return None;
    }
    let e1 = b - a;
    let e2 = c - a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if !(v >= 0.0 && u + v <= 1.0) {
        return None;
    }
    let t = e2.dot(q) * inv;
    triangle_hit(ray, t, (u, v, 1.0 - u - v), [a, b, c])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed zeros, small integers and halves, huge, tiny, subnormal and non-finite values.
    const SPECIAL: [f32; 22] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        2.0,
        0.5,
        -0.5,
        3.0,
        -3.0,
        1e-30,
        -1e-30,
        1e30,
        -3e38,
        3e38,
        f32::MAX,
        -f32::MAX,
        f32::from_bits(1),
        -f32::from_bits(3),
        f32::MIN_POSITIVE,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ];

    /// A xorshift64 stream from `state` (non-zero).
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// The stored-normal route of the 4-lane blocks decides and finishes exactly as
    /// `triangle_hit`: `hit_is_finite && normal.is_some()` is `triangle_hit(..).is_some()`, and
    /// `triangle_hit_with_normal` with the block's stored normal is `triangle_hit` bit for bit,
    /// on degenerate, collinear, huge, tiny, subnormal, overflowing and non-finite triangles.
    #[test]
    fn stored_normal_route_matches_triangle_hit() {
        let mut next = xorshift(0x1234_5678_9abc_def1);
        let mut pick = || SPECIAL[(next() % SPECIAL.len() as u64) as usize];
        let (mut none, mut some, mut hits) = (0, 0, 0);
        for i in 0..300_000 {
            let mut v = || Vec3::new(pick(), pick(), pick());
            let (a, b) = (v(), v());
            // Every fourth triangle collinear or repeated (degenerate in f32 or f64).
            let c = match i % 4 {
                0 => a + (b - a) * 2.0,
                1 => b,
                _ => v(),
            };
            let block = crate::Triangle4::new(&[(0, [a, b, c])]);
            let stored = block.lane_normal(0);
            let exact = triangle_normal(a, b, c);
            assert_eq!(
                stored.map(|n| n.to_array().map(f32::to_bits)),
                exact.map(|n| n.to_array().map(f32::to_bits)),
                "{a} {b} {c}"
            );
            if exact.is_some() {
                some += 1;
            } else {
                none += 1;
            }
            let ray = Ray::segment(Vec3::ZERO, Vec3::Z, pick(), pick());
            let (t, u, w) = (pick(), pick(), pick());
            let want = triangle_hit(&ray, t, (u, 0.25, w), [a, b, c]);
            assert_eq!(
                hit_is_finite(&ray, t, (u, 0.25, w), [a, b, c]) && stored.is_some(),
                want.is_some()
            );
            let got = triangle_hit_with_normal(&ray, t, (u, 0.25, w), [a, b, c], stored);
            assert_eq!(format!("{got:?}"), format!("{want:?}"));
            hits += want.is_some() as usize;
        }
        assert!(
            none > 50_000 && some > 30_000 && hits > 1_000,
            "{none} {some} {hits}"
        );
    }

    /// The reference set-up: `WatertightRay::new` as first written (branches on the largest
    /// axis, three scalar divisions).
    fn reference_pre(ray: &Ray) -> WatertightRay {
        let valid = ray.is_valid();
        let d0 = if valid { ray.dir } else { Vec3::Z };
        let sd = pow2_inv_scale(max_abs(d0));
        let d = d0 * sd;
        let m = d.abs();
        let kz: u8 = if m.x >= m.y {
            if m.x >= m.z {
                0
            } else {
                2
            }
        } else if m.y >= m.z {
            1
        } else {
            2
        };
        let mut kx = if kz == 2 { 0 } else { kz + 1 };
        let mut ky = if kx == 2 { 0 } else { kx + 1 };
        let axis = |k: u8| d.to_array()[k as usize];
        let dz = axis(kz);
        let swap = dz < 0.0;
        if swap {
            core::mem::swap(&mut kx, &mut ky);
        }
        let ax = |k: u8| [Axis::X, Axis::Y, Axis::Z][k as usize];
        let perm = match (kz, swap) {
            (0, false) => Perm::Yzx,
            (0, true) => Perm::Zyx,
            (1, false) => Perm::Zxy,
            (1, true) => Perm::Xzy,
            (_, false) => Perm::Xyz,
            (_, true) => Perm::Yxz,
        };
        let probe = Vec3::new(1.0, 2.0, 3.0);
        let [p, _, _] = perm.apply([probe; 3]);
        assert_eq!(
            p,
            Vec3::new(axis_of(probe, kx), axis_of(probe, ky), axis_of(probe, kz))
        );
        WatertightRay {
            perm,
            axes: [ax(kx), ax(ky), ax(kz)],
            sx: axis(kx) / dz,
            sy: axis(ky) / dz,
            sz: 1.0 / dz,
            t_scale: sd,
            neg_origin: -ray.origin,
            valid,
        }
    }

    fn axis_of(v: Vec3, k: u8) -> f32 {
        v.to_array()[k as usize]
    }

    /// `WatertightRay::new` (one vector division, branchless axis choice and validity) is the
    /// reference set-up bit for bit, on every permutation, ties of equal magnitudes, signed
    /// zeros, subnormal, huge and non-finite directions and invalid rays.
    #[test]
    fn watertight_ray_matches_the_reference_setup() {
        let values = SPECIAL;
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let bits = |p: &WatertightRay| {
            (
                p.perm,
                p.axes,
                [p.sx, p.sy, p.sz, p.t_scale].map(f32::to_bits),
                p.valid,
            )
        };
        let mut perms = [0usize; 6];
        for i in 0..400_000 {
            let mut pick = || {
                let r = next();
                if r & 3 == 0 {
                    (((r >> 8) % 33) as f32 - 16.0) * 0.25
                } else if r & 3 == 1 {
                    f32::from_bits((r >> 16) as u32)
                } else {
                    values[((r >> 8) % values.len() as u64) as usize]
                }
            };
            let origin = if i % 7 == 0 {
                Vec3::new(pick(), pick(), pick())
            } else {
                Vec3::ONE
            };
            let dir = Vec3::new(pick(), pick(), pick());
            let (t_min, t_max) = if i % 5 == 0 {
                (pick(), pick())
            } else {
                (0.0, f32::INFINITY)
            };
            let ray = Ray::segment(origin, dir, t_min, t_max);
            let (got, want) = (WatertightRay::new(&ray), reference_pre(&ray));
            assert_eq!(bits(&got), bits(&want), "{ray:?}");
            assert_eq!(got.valid, ray.is_valid(), "{ray:?}");
            if got.valid {
                perms[got.perm as usize] += 1;
            }
        }
        assert!(perms.iter().all(|&n| n > 10_000), "{perms:?}");
    }

    #[test]
    fn both_tests_agree_on_a_simple_hit() {
        let ray = Ray::new(Vec3::new(0.2, 0.3, 1.0), -Vec3::Z);
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let w = ray_triangle(&ray, a, b, c).unwrap();
        let m = ray_triangle_fast(&ray, a, b, c).unwrap();
        assert_eq!(w.t, 1.0);
        assert_eq!(m.t, 1.0);
        assert!((w.u - 0.2).abs() < 1e-7 && (w.v - 0.3).abs() < 1e-7);
        assert_eq!(w.normal, Vec3::Z);
        let pre = WatertightRay::new(&ray);
        assert_eq!(ray_triangle_pre(&pre, &ray, a, b, c), Some(w));
        assert!(ray_triangle(&ray, a, b, b).is_none());
        assert!(ray_triangle_fast(&ray, a, b, b).is_none());
    }
}
