//! Scene queries: the nearest surface along a ray, and what a shadow ray lets through.

use super::{PreparedScene, Scene, SceneWideBvh, TraceError, TraceOptions};
use crate::bvh::{Bvh4Stack, Bvh8Stack, BvhError, WideStack, BVH4_WIDTH, EMPTY_SLOT};
use crate::{
    optics, ray_plane, ray_triangle, ray_triangle_fast, ray_triangle_pre, Hit, Ray, Triangle4,
    TriangleTest, Vec3, WatertightRay,
};

use super::material::SurfaceFresnel;

/// A hit and the material index of the surface.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceHit {
    pub(crate) hit: Hit,
    pub(crate) material: u32,
}

/// Intersects BVH primitives by id (triangles first, then spheres) with the selected tests,
/// the watertight test's per-ray shear set up once per query rather than once per triangle.
struct Primitives<'s, 'a> {
    s: &'s Scene<'a>,
    opts: &'s TraceOptions,
    /// The watertight shear, only when the scene has triangles and the test needs it.
    pre: Option<WatertightRay>,
}

impl<'s, 'a> Primitives<'s, 'a> {
    /// For queries along `ray`'s direction (any interval: the shear depends on `dir` only).
    #[inline]
    fn new(s: &'s Scene<'a>, opts: &'s TraceOptions, ray: &Ray) -> Self {
        let needs_pre = !s.triangles.is_empty() && opts.triangle_test == TriangleTest::Watertight;
        Primitives {
            s,
            opts,
            pre: needs_pre.then(|| WatertightRay::new(ray)),
        }
    }

    #[inline]
    fn hit(&self, id: u32, ray: &Ray) -> Option<Hit> {
        let id = id as usize;
        if let Some(t) = self.s.triangles.get(id) {
            return match self.opts.triangle_test {
                TriangleTest::Watertight => match &self.pre {
                    Some(pre) => ray_triangle_pre(pre, ray, t.a, t.b, t.c),
                    None => ray_triangle(ray, t.a, t.b, t.c),
                },
                TriangleTest::MollerTrumbore => ray_triangle_fast(ray, t.a, t.b, t.c),
            };
        }
        let sphere = self
            .s
            .spheres
            .get(id.wrapping_sub(self.s.triangles.len()))?;
        self.opts
            .sphere_test
            .intersect(ray, sphere.center, sphere.radius)
    }
}

/// Scratch memory of one trace's scene queries: the wide traversal stack (2.3 KB for
/// [`Scene::bvh4`], 5.3 KB for [`Scene::bvh8`]), made on the first query through it and reused
/// by every later one (its contents on entry do not matter), so a scene without a wide BVH
/// never initialises one.
pub(crate) struct Scratch {
    stack4: Option<Bvh4Stack>,
    stack8: Option<Bvh8Stack>,
}

impl Scratch {
    /// No stack yet.
    #[inline]
    pub(crate) const fn new() -> Self {
        Scratch {
            stack4: None,
            stack8: None,
        }
    }

    #[inline]
    fn stack4(&mut self) -> &mut Bvh4Stack {
        self.stack4.get_or_insert_with(Bvh4Stack::new)
    }

    #[inline]
    fn stack8(&mut self) -> &mut Bvh8Stack {
        self.stack8.get_or_insert_with(Bvh8Stack::new)
    }
}

/// The slots `first .. first + count` of a wide leaf and their triangle blocks (whole
/// blocks, as `prepare` checks; anything else is `LeafOutOfRange`).
#[inline(always)]
fn leaf4<'b, const W: usize>(
    b4: &SceneWideBvh<'b, W>,
    first: u32,
    count: u32,
) -> Result<(&'b [u32], &'b [Triangle4]), BvhError> {
    let w = BVH4_WIDTH as u32;
    if !first.is_multiple_of(w) || !count.is_multiple_of(w) {
        return Err(BvhError::LeafOutOfRange);
    }
    let start = first as usize;
    let end = start
        .checked_add(count as usize)
        .ok_or(BvhError::LeafOutOfRange)?;
    let slots = b4
        .bvh
        .primitive_indices
        .get(start..end)
        .ok_or(BvhError::LeafOutOfRange)?;
    let blocks = b4
        .triangle_blocks
        .get(start / BVH4_WIDTH..end / BVH4_WIDTH)
        .ok_or(BvhError::LeafOutOfRange)?;
    Ok((slots, blocks))
}

/// True if slot `id` holds a sphere (not padding, not a triangle).
#[inline(always)]
fn is_sphere(s: &Scene<'_>, id: u32) -> bool {
    id != EMPTY_SLOT && id as usize >= s.triangles.len()
}

/// True when the triangles are tested in blocks: the watertight test on a scene with triangles.
#[inline(always)]
fn block_tested(s: &Scene<'_>, opts: &TraceOptions) -> bool {
    !s.triangles.is_empty() && opts.triangle_test == TriangleTest::Watertight
}

/// True when a scene of triangles alone is tested in blocks with Möller–Trumbore
/// ([`Triangle4::closest_fast`](crate::Triangle4::closest_fast)); beside spheres, those
/// triangles are tested slot by slot.
#[inline(always)]
fn fast_block_tested(s: &Scene<'_>, opts: &TraceOptions) -> bool {
    !s.triangles.is_empty()
        && s.spheres.is_empty()
        && opts.triangle_test == TriangleTest::MollerTrumbore
}

/// Slot `id` against `probe` (whose `t_max` becomes the nearest hit so far): the closest-hit
/// walks' per-primitive step ([`closest_step`](crate::bvh::closest_step)) on the scene's primitives.
#[inline(always)]
fn closest_slot(
    prims: &Primitives<'_, '_>,
    id: u32,
    probe: &mut Ray,
    t_max: &mut f32,
    best: &mut Option<(u32, Hit)>,
) {
    crate::bvh::closest_step(id, probe, t_max, best, |id, r| prims.hit(id, r));
}

/// The nearest BVH primitive along `ray` through the wide BVH: triangles four at a time
/// with the watertight test, spheres (and Möller–Trumbore triangles beside spheres) one slot
/// at a time. A scene of triangles alone takes the block query of its triangle test without
/// looking at the slots (`closest_triangle_with`, or `closest_triangle_fast_with`, whose
/// answer is the slot-by-slot one to the bit).
fn closest4<const W: usize, const N: usize>(
    s: &Scene<'_>,
    b4: &SceneWideBvh<'_, W>,
    opts: &TraceOptions,
    ray: &Ray,
    stack: &mut WideStack<N>,
) -> Result<Option<(u32, Hit)>, BvhError> {
    if block_tested(s, opts) && s.spheres.is_empty() {
        return b4.bvh.closest_triangle_with(stack, ray, b4.triangle_blocks);
    }
    if fast_block_tested(s, opts) {
        return b4
            .bvh
            .closest_triangle_fast_with(stack, ray, b4.triangle_blocks);
    }
    let prims = Primitives::new(s, opts, ray);
    let mut best: Option<(u32, Hit)> = None;
    let mut probe = *ray;
    b4.bvh
        .walk::<true, N, _>(stack, ray, |first, count, t_max| {
            let (slots, blocks) = leaf4(b4, first, count)?;
            match &prims.pre {
                // Triangles and spheres: each block's triangles at once, then its spheres.
                Some(pre) => {
                    for (block, ids) in blocks.iter().zip(slots.chunks_exact(BVH4_WIDTH)) {
                        probe.t_max = *t_max;
                        if let Some((lane, hit)) = block.closest(pre, &probe) {
                            *t_max = hit.t;
                            best = Some((block.ids.get(lane).copied().unwrap_or(EMPTY_SLOT), hit));
                        }
                        for &id in ids {
                            if is_sphere(s, id) {
                                closest_slot(&prims, id, &mut probe, t_max, &mut best);
                            }
                        }
                    }
                }
                None => {
                    for &id in slots {
                        if id != EMPTY_SLOT {
                            closest_slot(&prims, id, &mut probe, t_max, &mut best);
                        }
                    }
                }
            }
            Ok(false)
        })?;
    Ok(best)
}

/// True when a BVH primitive lies on the segment, through the wide BVH (early out).
fn occluded4<const W: usize, const N: usize>(
    s: &Scene<'_>,
    b4: &SceneWideBvh<'_, W>,
    opts: &TraceOptions,
    ray: &Ray,
    stack: &mut WideStack<N>,
) -> Result<bool, BvhError> {
    if block_tested(s, opts) && s.spheres.is_empty() {
        return b4
            .bvh
            .occluded_triangles_with(stack, ray, b4.triangle_blocks);
    }
    if fast_block_tested(s, opts) {
        return b4
            .bvh
            .occluded_triangles_fast_with(stack, ray, b4.triangle_blocks);
    }
    let prims = Primitives::new(s, opts, ray);
    b4.bvh.walk::<true, N, _>(stack, ray, |first, count, _| {
        let (slots, blocks) = leaf4(b4, first, count)?;
        Ok(match &prims.pre {
            Some(pre) => blocks
                .iter()
                .zip(slots.chunks_exact(BVH4_WIDTH))
                .any(|(block, ids)| {
                    block.any(pre, ray)
                        || ids
                            .iter()
                            .any(|&id| is_sphere(s, id) && prims.hit(id, ray).is_some())
                }),
            None => slots
                .iter()
                .any(|&id| id != EMPTY_SLOT && prims.hit(id, ray).is_some()),
        })
    })
}

/// Visits every BVH primitive slot a wide walk reaches along `ray` with `visit(id)` until it
/// returns true (each primitive once: every id is in one slot). A triangle block whose four
/// lanes all miss (`Triangle4::any`, exactly `ray_triangle_pre`'s answer) and that holds no
/// sphere is skipped without visiting its slots.
fn any_slot4<const W: usize, const N: usize>(
    s: &Scene<'_>,
    b4: &SceneWideBvh<'_, W>,
    pre: Option<&WatertightRay>,
    ray: &Ray,
    stack: &mut WideStack<N>,
    mut visit: impl FnMut(u32) -> bool,
) -> Result<bool, BvhError> {
    b4.bvh.walk::<true, N, _>(stack, ray, |first, count, _| {
        let (slots, blocks) = leaf4(b4, first, count)?;
        for (block, ids) in blocks.iter().zip(slots.chunks_exact(BVH4_WIDTH)) {
            if let Some(pre) = pre {
                let spheres = !s.spheres.is_empty() && ids.iter().any(|&id| is_sphere(s, id));
                if !spheres && !block.any(pre, ray) {
                    continue;
                }
            }
            if ids.iter().any(|&id| id != EMPTY_SLOT && visit(id)) {
                return Ok(true);
            }
        }
        Ok(false)
    })
}

/// Material index of BVH primitive `id` (validated by `prepare`).
#[inline]
fn primitive_material(s: &Scene<'_>, id: u32) -> u32 {
    let id = id as usize;
    match s.triangle_materials.get(id) {
        Some(&m) => m,
        None => s
            .sphere_materials
            .get(id.wrapping_sub(s.triangles.len()))
            .copied()
            .unwrap_or(0),
    }
}

/// The nearest surface along `ray`: BVH primitives, then the unbounded planes.
pub(crate) fn closest_hit(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    scratch: &mut Scratch,
) -> Result<Option<SurfaceHit>, TraceError> {
    let s = &ps.scene;
    let found = match (&s.bvh8, &s.bvh4) {
        (Some(b8), _) => closest4(s, b8, opts, ray, scratch.stack8())?,
        (None, Some(b4)) => closest4(s, b4, opts, ray, scratch.stack4())?,
        (None, None) => {
            let prims = Primitives::new(s, opts, ray);
            s.bvh.closest_hit(ray, |id, r| prims.hit(id, r))?
        }
    };
    let mut best = found.map(|(id, hit)| SurfaceHit {
        hit,
        material: primitive_material(s, id),
    });
    let mut r = *ray;
    if let Some(b) = &best {
        r.t_max = b.hit.t;
    }
    for (plane, &material) in s.planes.iter().zip(s.plane_materials) {
        if let Some(hit) = ray_plane(&r, plane.normal, plane.offset) {
            r.t_max = hit.t;
            best = Some(SurfaceHit { hit, material });
        }
    }
    Ok(best)
}

/// True when anything lies on the segment (opaque scenes: early out on the first hit).
pub(crate) fn occluded(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    scratch: &mut Scratch,
) -> Result<bool, TraceError> {
    let s = &ps.scene;
    if s.planes
        .iter()
        .any(|p| ray_plane(ray, p.normal, p.offset).is_some())
    {
        return Ok(true);
    }
    if let Some(b8) = &s.bvh8 {
        return Ok(occluded4(s, b8, opts, ray, scratch.stack8())?);
    }
    if let Some(b4) = &s.bvh4 {
        return Ok(occluded4(s, b4, opts, ray, scratch.stack4())?);
    }
    let prims = Primitives::new(s, opts, ray);
    Ok(s.bvh.any_hit(ray, |id| prims.hit(id, ray).is_some())?)
}

/// Accumulates what a shadow segment lets through: a product of per-crossing transmittances
/// and Beer's law over the distance travelled inside each medium.
///
/// Crossings arrive in any order, so optical depth is summed as
/// `τ = Σ_leave σ·t − Σ_enter σ·t + σ_open·t_end`, where `σ_open` is the absorption of the media
/// still open at the end of the segment (starting with those the origin is inside). This is
/// exact for properly nested closed media, whatever the visiting order.
struct ShadowAccumulator {
    transmittance: Vec3,
    tau: Vec3,
    open: Vec3,
}

impl ShadowAccumulator {
    /// One crossing of material `m` at `hit`; false when the surface is opaque.
    #[inline]
    fn cross(&mut self, ps: &PreparedScene<'_>, m: u32, dir: Vec3, hit: &Hit) -> bool {
        let mat = ps.material(m);
        if !mat.transmits() {
            self.transmittance = Vec3::ZERO;
            return false;
        }
        let cos = dir.dot(hit.normal);
        let entering = cos < 0.0;
        let k = match mat.fresnel {
            SurfaceFresnel::Constant | SurfaceFresnel::Conductor => mat.k_t,
            SurfaceFresnel::Exact | SurfaceFresnel::Schlick => {
                let (n1, n2) = if entering {
                    (1.0, mat.ior)
                } else {
                    (mat.ior, 1.0)
                };
                let c = cos.abs();
                let f = if mat.fresnel == SurfaceFresnel::Exact {
                    optics::fresnel_dielectric(c, n1, n2)
                } else {
                    optics::schlick(c, n1, n2)
                };
                mat.k_t * (1.0 - f)
            }
        };
        self.transmittance *= k;
        let sigma = mat.absorption;
        if entering {
            self.tau -= sigma * hit.t;
            self.open += sigma;
        } else {
            self.tau += sigma * hit.t;
            self.open -= sigma;
        }
        self.transmittance != Vec3::ZERO
    }
}

/// Visits every crossing of primitive `id` with the segment (both roots of a sphere).
#[inline]
fn for_each_crossing(
    prims: &Primitives<'_, '_>,
    id: u32,
    ray: &Ray,
    mut f: impl FnMut(&Hit) -> bool,
) -> bool {
    let Some(first) = prims.hit(id, ray) else {
        return true;
    };
    if !f(&first) {
        return false;
    }
    if (id as usize) >= prims.s.triangles.len() {
        let rest = Ray {
            t_min: first.t,
            ..*ray
        };
        if let Some(second) = prims.hit(id, &rest) {
            return f(&second);
        }
    }
    true
}

/// What reaches the end of the shadow segment `ray` (t in `(t_min, t_max)`, `dir` from the
/// shaded point to the light) through transmissive occluders: per-channel visibility in [0, 1].
/// `open_sigma` is the absorption of the media the shaded point is inside.
pub(crate) fn transmittance<const ABSORB: bool>(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    open_sigma: Vec3,
    scratch: &mut Scratch,
) -> Result<Vec3, TraceError> {
    let s = &ps.scene;
    let mut acc = ShadowAccumulator {
        transmittance: Vec3::ONE,
        tau: Vec3::ZERO,
        open: open_sigma,
    };
    for (plane, &m) in s.planes.iter().zip(s.plane_materials) {
        if let Some(hit) = ray_plane(ray, plane.normal, plane.offset) {
            if !acc.cross(ps, m, ray.dir, &hit) {
                return Ok(Vec3::ZERO);
            }
        }
    }
    let prims = Primitives::new(s, opts, ray);
    let blocks_light = |id| {
        let m = primitive_material(s, id);
        !for_each_crossing(&prims, id, ray, |hit| acc.cross(ps, m, ray.dir, hit))
    };
    let pre = prims.pre.as_ref();
    let blocked = match (&s.bvh8, &s.bvh4) {
        (Some(b8), _) => any_slot4(s, b8, pre, ray, scratch.stack8(), blocks_light)?,
        (None, Some(b4)) => any_slot4(s, b4, pre, ray, scratch.stack4(), blocks_light)?,
        (None, None) => s.bvh.any_hit(ray, blocks_light)?,
    };
    if blocked {
        return Ok(Vec3::ZERO);
    }
    if !ABSORB {
        return Ok(acc.transmittance);
    }
    let t_end = if ray.t_max.is_finite() {
        ray.t_max
    } else {
        0.0
    };
    let tau = (acc.tau + acc.open * t_end) * ray.dir.length();
    Ok(acc.transmittance * optics::beer(tau.max(Vec3::ZERO), 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::{Bvh4, Bvh4Node};
    use crate::trace::SceneBvh4;
    use crate::trace::{Material, Sphere, Triangle};
    use core::hint::black_box;

    /// The block layout check of `prepare`, on its own for the `whitted_no_panic` proof.
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    #[inline(never)]
    fn validate_blocks(b4: &SceneBvh4<'_>, triangles: &[Triangle]) -> Result<(), BvhError> {
        b4.validate_blocks(triangles)
    }

    /// The 4-wide queries and the block layout check on opaque input (the `whitted_no_panic`
    /// build proves the check; the queries, like the whole trace, are not proven): one leaf
    /// block holding a triangle at z = -2 and a sphere reaching z = -1.5.
    #[test]
    fn four_wide_queries_on_one_mixed_block() {
        let tri = Triangle {
            a: Vec3::new(-1.0, -1.0, -2.0),
            b: Vec3::new(1.0, -1.0, -2.0),
            c: Vec3::new(0.0, 1.0, -2.0),
        };
        let sphere = Sphere {
            center: Vec3::new(0.0, 0.0, -3.0),
            radius: 1.5,
        };
        let mut root = Bvh4Node::EMPTY;
        root.set_child(0, [-1.5, -1.5, -4.5], [1.5, 1.5, -1.5], 0, 4);
        let nodes = [root];
        let slots = [1, 0, EMPTY_SLOT, EMPTY_SLOT];
        let mut block = Triangle4::EMPTY;
        block.set_lane(1, 0, [tri.a, tri.b, tri.c]);
        let blocks = [block];
        let b4 = SceneBvh4 {
            bvh: Bvh4::new(&nodes, &slots),
            triangle_blocks: &blocks,
        };
        let (tris, spheres, mats) = ([tri], [sphere], [Material::diffuse(Vec3::ONE)]);
        let scene = Scene {
            bvh4: Some(b4),
            triangles: &tris,
            triangle_materials: &[0],
            spheres: &spheres,
            sphere_materials: &[0],
            materials: &mats,
            ..Scene::default()
        };
        assert!(black_box(scene).prepare().is_ok());
        assert_eq!(validate_blocks(black_box(&b4), black_box(&tris)), Ok(()));
        assert_eq!(
            validate_blocks(black_box(&b4), black_box(&[])),
            Err(BvhError::PrimitiveOutOfRange)
        );
        let opts = TraceOptions::default();
        let mut stack = Bvh4Stack::new();
        let ray = Ray::new(Vec3::ZERO, -Vec3::Z);
        let (s, b4, ray) = (black_box(&scene), black_box(&b4), black_box(&ray));
        // The sphere's front at t = 1.5 is nearer than the triangle at t = 2.
        let hit = closest4(s, b4, &opts, ray, &mut stack);
        assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((1, 1.5))));
        let short = Ray::segment(Vec3::ZERO, -Vec3::Z, 0.0, 1.0);
        assert_eq!(
            occluded4(s, b4, &opts, black_box(&short), &mut stack),
            Ok(false)
        );
        assert_eq!(occluded4(s, b4, &opts, ray, &mut stack), Ok(true));
        // Without the sphere, the block query finds the triangle.
        let tris_only = Scene {
            spheres: &[],
            sphere_materials: &[],
            ..*s
        };
        let hit = closest4(black_box(&tris_only), b4, &opts, ray, &mut stack);
        assert_eq!(hit.map(|h| h.map(|(id, h)| (id, h.t))), Ok(Some((0, 2.0))));
    }
}
