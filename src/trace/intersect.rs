//! Scene queries: the nearest surface along a ray, and what a shadow ray lets through.

use super::{PreparedScene, Scene, TraceError, TraceOptions};
use crate::{
    optics, ray_plane, ray_triangle, ray_triangle_fast, ray_triangle_pre, Hit, Ray, TriangleTest,
    Vec3, WatertightRay,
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
) -> Result<Option<SurfaceHit>, TraceError> {
    let s = &ps.scene;
    let prims = Primitives::new(s, opts, ray);
    let found = s.bvh.closest_hit(ray, |id, r| prims.hit(id, r))?;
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
) -> Result<bool, TraceError> {
    let s = &ps.scene;
    if s.planes
        .iter()
        .any(|p| ray_plane(ray, p.normal, p.offset).is_some())
    {
        return Ok(true);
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
    let blocked = s.bvh.any_hit(ray, |id| {
        let m = primitive_material(s, id);
        !for_each_crossing(&prims, id, ray, |hit| acc.cross(ps, m, ray.dir, hit))
    })?;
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
