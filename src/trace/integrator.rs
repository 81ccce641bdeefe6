//! The ray tree, walked depth-first with a fixed-size stack.

use super::intersect::{closest_hit, Scratch};
use super::media::MediumStack;
use super::options::{Termination, MAX_DEPTH};
use super::shade::{local, spawn};
use super::{
    Material, PreparedScene, Sampler, SurfaceFresnel, TraceError, TraceOptions, TraceStats,
    NO_MEDIUM,
};
use crate::{optics, Ray, Vec3};

/// A ray waiting to be traced and the weight its radiance carries into the pixel.
#[derive(Clone, Copy)]
struct Pending {
    ray: Ray,
    weight: Vec3,
    depth: u32,
    media: MediumStack,
}

impl Pending {
    const EMPTY: Pending = Pending {
        ray: Ray::new(Vec3::ZERO, Vec3::X),
        weight: Vec3::ZERO,
        depth: 0,
        media: MediumStack::EMPTY,
    };
}

/// A depth-first walk pushes at most one pending sibling per level, plus the current ray.
const TREE_STACK: usize = MAX_DEPTH as usize + 2;

/// Traces one ray through the scene and returns its radiance.
///
/// The ray may have any non-zero direction; its `t_min`/`t_max` bound the first segment.
/// Statistics are added into `stats`. Errors: [`TraceError::DepthOverMaximum`] or
/// [`TraceError::InvalidParameter`] for bad options or a NaN/zero ray, [`TraceError::Bvh`]
/// when traversal fails on the caller's BVH.
///
/// ```
/// use whitted::trace::{trace, Background, Scene, TraceOptions, TraceStats};
/// use whitted::{Ray, Vec3};
/// let scene = Scene { background: Background::constant(Vec3::new(0.1, 0.2, 0.3)), ..Scene::default() };
/// let prepared = scene.prepare().unwrap();
/// let mut stats = TraceStats::default();
/// let c = trace(&prepared, &Ray::new(Vec3::ZERO, Vec3::Z), &TraceOptions::default(), &mut stats).unwrap();
/// assert_eq!(c, Vec3::new(0.1, 0.2, 0.3));
/// assert_eq!(stats.camera_rays, 1);
/// ```
///
/// Area lights draw their points from the sampler of seed 0: `trace` is
/// [`trace_seeded`] with `seed = 0`.
pub fn trace(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    stats: &mut TraceStats,
) -> Result<Vec3, TraceError> {
    trace_seeded(ps, ray, opts, 0, stats)
}

/// [`trace`] with the area lights' points drawn from `Sampler::new(seed, 0)`: the same seed
/// gives the same bits; different seeds give independent samples of the soft shadows. A scene
/// without area lights gives the same result for every seed.
///
/// ```
/// use whitted::trace::{trace_seeded, AreaLight, Material, Plane, Scene, TraceOptions, TraceStats};
/// use whitted::{Ray, Vec3};
/// let planes = [Plane { normal: Vec3::Z, offset: 0.0 }];
/// let mats = [Material::diffuse(Vec3::ONE)];
/// // A 1×1 light 1 above the floor, drawn anew per trace.
/// let lights = [AreaLight { corner: Vec3::new(-0.5, -0.5, 1.0), edge_u: Vec3::X,
///                           edge_v: Vec3::Y, intensity: Vec3::ONE }];
/// let scene = Scene { planes: &planes, plane_materials: &[0], materials: &mats,
///                     area_lights: &lights, ..Scene::default() }.prepare().unwrap();
/// let ray = Ray::new(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z);
/// let o = TraceOptions::default();
/// let c = |seed| trace_seeded(&scene, &ray, &o, seed, &mut TraceStats::default()).unwrap();
/// assert_eq!(c(1), c(1));
/// assert_ne!(c(1), c(2));
/// // cos θ of the drawn point ∈ [1/sqrt(1.5), 1] (the light's corners are farthest).
/// assert!(c(3).x >= 1.0 / 1.5f32.sqrt() && c(3).x <= 1.0);
/// ```
pub fn trace_seeded(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    seed: u64,
    stats: &mut TraceStats,
) -> Result<Vec3, TraceError> {
    trace_sampled(ps, ray, opts, &mut Sampler::new(seed, 0), stats)
}

/// [`trace`] drawing the area lights' points from the caller's `sampler` (which advances by
/// two numbers per area light per shaded hit): a pixel's lens, jitter and light samples can
/// share one stream.
///
/// ```
/// use whitted::trace::{trace_sampled, Background, Sampler, Scene, TraceOptions, TraceStats};
/// use whitted::{Ray, Vec3};
/// let scene = Scene { background: Background::constant(Vec3::ONE), ..Scene::default() };
/// let ps = scene.prepare().unwrap();
/// let mut s = Sampler::new(9, 0);
/// let c = trace_sampled(&ps, &Ray::new(Vec3::ZERO, Vec3::X), &TraceOptions::default(), &mut s,
///                       &mut TraceStats::default()).unwrap();
/// assert_eq!(c, Vec3::ONE);
/// assert_eq!(s.next_f32(), Sampler::new(9, 0).next_f32()); // no area light drew from it
/// ```
pub fn trace_sampled(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    sampler: &mut Sampler,
    stats: &mut TraceStats,
) -> Result<Vec3, TraceError> {
    trace_with(ps, ray, opts, sampler, stats, &mut Scratch::new())
}

/// [`trace_sampled`] with the caller's query scratch (the renderers keep one per call).
pub(crate) fn trace_with(
    ps: &PreparedScene<'_>,
    ray: &Ray,
    opts: &TraceOptions,
    sampler: &mut Sampler,
    stats: &mut TraceStats,
    scratch: &mut Scratch,
) -> Result<Vec3, TraceError> {
    if opts.max_depth > MAX_DEPTH {
        return Err(TraceError::DepthOverMaximum);
    }
    if !opts.is_valid() || !ray.is_valid() {
        return Err(TraceError::InvalidParameter);
    }
    let f = ps.features;
    // Model only what the scene requires: each combination is its own monomorphised loop.
    match (f.reflection || f.transmission, f.transmission, f.absorption) {
        (false, _, _) => {
            trace_tree::<false, false, false, 1>(ps, ray, opts, sampler, stats, scratch)
        }
        (true, false, _) => {
            trace_tree::<true, false, false, 1>(ps, ray, opts, sampler, stats, scratch)
        }
        (true, true, false) => {
            trace_tree::<true, true, false, TREE_STACK>(ps, ray, opts, sampler, stats, scratch)
        }
        (true, true, true) => {
            trace_tree::<true, true, true, TREE_STACK>(ps, ray, opts, sampler, stats, scratch)
        }
    }
}

/// Index of refraction of the medium `id` is made of (vacuum when there is none).
#[inline]
fn ior_of(ps: &PreparedScene<'_>, id: Option<u32>) -> f32 {
    id.map_or(1.0, |m| ps.material(m).ior)
}

/// The weights of the reflected and transmitted branches, the transmitted direction and the
/// media behind the surface, for a hit on `mat` (index `m`) seen along unit `d`.
struct Split {
    reflect: Vec3,
    transmit: f32,
    t_dir: Option<Vec3>,
    t_media: MediumStack,
    overflow: bool,
}

#[inline]
fn split<const TRANSMIT: bool>(
    ps: &PreparedScene<'_>,
    mat: &Material,
    m: u32,
    d: Vec3,
    n: Vec3,
    media: &MediumStack,
) -> Split {
    let cos_dn = d.dot(n);
    let entering = cos_dn < 0.0;
    let cos_i = cos_dn.abs();
    let mut out = Split {
        reflect: Vec3::splat(mat.k_r),
        transmit: 0.0,
        t_dir: None,
        t_media: *media,
        overflow: false,
    };
    // Indices on either side: n1 where the ray is, n2 behind the surface.
    let (n1, n2) = if entering {
        (ior_of(ps, media.top()), mat.ior)
    } else {
        out.t_media.remove(m);
        (mat.ior, ior_of(ps, out.t_media.top()))
    };
    // F: the dielectric Fresnel reflectance when the material asks for it.
    let f = match mat.fresnel {
        SurfaceFresnel::Constant => None,
        SurfaceFresnel::Exact => Some(optics::fresnel_dielectric(cos_i, n1, n2)),
        SurfaceFresnel::Schlick => Some(optics::schlick(cos_i, n1, n2)),
        SurfaceFresnel::Conductor => {
            out.reflect =
                optics::fresnel_conductor(cos_i, mat.conductor_eta, mat.conductor_k) * mat.k_r;
            return out;
        }
    };
    out.reflect = Vec3::splat(mat.k_r * f.unwrap_or(1.0));
    if TRANSMIT && mat.transmits() {
        match optics::refract(d, n, n1, n2) {
            Some(t) => {
                out.transmit = mat.k_t * (1.0 - f.unwrap_or(0.0));
                out.t_dir = Some(t);
                if entering {
                    out.overflow = !out.t_media.push(m);
                }
            }
            // Total internal reflection: the would-be transmitted share goes to reflection
            // (with Fresnel weighting F = 1 already carries it).
            None if f.is_none() => out.reflect += Vec3::splat(mat.k_t),
            None => {}
        }
    }
    out
}

fn trace_tree<const REFLECT: bool, const TRANSMIT: bool, const ABSORB: bool, const N: usize>(
    ps: &PreparedScene<'_>,
    camera_ray: &Ray,
    opts: &TraceOptions,
    sampler: &mut Sampler,
    stats: &mut TraceStats,
    scratch: &mut Scratch,
) -> Result<Vec3, TraceError> {
    let mut media = MediumStack::EMPTY;
    if TRANSMIT && ps.scene.camera_medium != NO_MEDIUM {
        media.push(ps.scene.camera_medium);
    }
    let mut stack = [Pending::EMPTY; N];
    let mut len = 0usize;
    if let Some(slot) = stack.get_mut(0) {
        *slot = Pending {
            ray: *camera_ray,
            weight: Vec3::ONE,
            depth: 0,
            media,
        };
        len = 1;
    }
    stats.camera_rays += 1;
    let termination = |dir: Vec3| match opts.termination {
        Termination::Background => ps.background(dir),
        Termination::Black => Vec3::ZERO,
        Termination::Constant => opts.termination_color,
    };
    let mut color = Vec3::ZERO;
    while len > 0 {
        len -= 1;
        let Some(&p) = stack.get(len) else { break };
        stats.max_depth = stats.max_depth.max(p.depth);
        let dir_len = p.ray.dir.length();
        let d = p.ray.dir / dir_len;
        let mut w = p.weight;
        let sigma = if ABSORB {
            p.media
                .top()
                .map_or(Vec3::ZERO, |m| ps.material(m).absorption)
        } else {
            Vec3::ZERO
        };
        let Some(sh) = closest_hit(ps, &p.ray, opts, scratch)? else {
            if ABSORB && sigma != Vec3::ZERO {
                w *= optics::beer(sigma, f32::INFINITY);
            }
            color += w * ps.background(d);
            continue;
        };
        if ABSORB && sigma != Vec3::ZERO {
            // Beer's law over the distance travelled inside the current medium.
            w *= optics::beer(sigma, sh.hit.t * dir_len);
        }
        let mat = ps.material(sh.material);
        let n = sh.hit.normal;
        let n_f = if d.dot(n) < 0.0 { n } else { -n };
        let here = sh.hit.point;
        color += w * local::<TRANSMIT, ABSORB>(
            ps, opts, mat, here, n_f, d, &p.media, sampler, stats, scratch,
        )?;
        if !REFLECT || !mat.reflects() {
            continue;
        }
        let sp = split::<TRANSMIT>(ps, mat, sh.material, d, n, &p.media);
        if sp.overflow {
            stats.media_overflows += 1;
        }
        let reflected = (w * sp.reflect, optics::reflect(d, n_f), n_f, p.media, false);
        let transmitted = sp
            .t_dir
            .map(|t| (w * sp.transmit, t, -n_f, sp.t_media, true));
        for (cw, dir, side, child_media, is_t) in core::iter::once(reflected).chain(transmitted) {
            if cw == Vec3::ZERO {
                continue;
            }
            let depth = p.depth + 1;
            if depth > opts.max_depth {
                stats.depth_cutoffs += 1;
                color += cw * termination(dir);
                continue;
            }
            if cw.max_element() < opts.min_weight {
                stats.weight_cutoffs += 1;
                color += cw * termination(dir);
                continue;
            }
            let Some(slot) = stack.get_mut(len) else {
                stats.depth_cutoffs += 1;
                color += cw * termination(dir);
                continue;
            };
            *slot = Pending {
                ray: spawn(sh.hit.point, side, dir, f32::INFINITY, opts),
                weight: cw,
                depth,
                media: child_media,
            };
            len += 1;
            if is_t {
                stats.transmission_rays += 1;
            } else {
                stats.reflection_rays += 1;
            }
        }
    }
    Ok(color)
}
