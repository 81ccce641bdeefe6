//! Local shading at a hit: diffuse and ambient from shadow rays, and the Phong highlight.

use super::intersect::{occluded, transmittance, Scratch};
use super::media::MediumStack;
use super::options::{AmbientMode, SelfOcclusion};
use super::{Material, PreparedScene, Sampler, TraceError, TraceOptions, TraceStats};
use crate::{offset_along_normal, offset_ray_origin, optics, Ray, Vec3};

/// A secondary ray leaving `p` on the side `n_side` points to, along `dir`, over `(0, t_max)`
/// in units of `dir`, built by the chosen self-occlusion strategy.
#[inline]
pub(crate) fn spawn(p: Vec3, n_side: Vec3, dir: Vec3, t_max: f32, opts: &TraceOptions) -> Ray {
    match opts.self_occlusion {
        SelfOcclusion::Epsilon => {
            let len = dir.length();
            let t_min = if len > 0.0 {
                opts.epsilon / len
            } else {
                opts.epsilon
            };
            Ray::segment(p, dir, t_min, t_max)
        }
        SelfOcclusion::NormalOffset => Ray::segment(
            offset_along_normal(p, n_side, opts.epsilon),
            dir,
            0.0,
            t_max,
        ),
        SelfOcclusion::Robust => Ray::segment(offset_ray_origin(p, n_side), dir, 0.0, t_max),
    }
}

/// A shadow segment from `p` (leaving on the side of `n_f`) to `light`, `t ∈ (·, 1)`.
#[inline]
fn shadow_ray(p: Vec3, n_f: Vec3, light: Vec3, opts: &TraceOptions) -> Ray {
    match opts.self_occlusion {
        SelfOcclusion::Epsilon => spawn(p, n_f, light - p, 1.0, opts),
        SelfOcclusion::NormalOffset => {
            let o = offset_along_normal(p, n_f, opts.epsilon);
            Ray::segment(o, light - o, 0.0, 1.0)
        }
        SelfOcclusion::Robust => {
            let o = offset_ray_origin(p, n_f);
            Ray::segment(o, light - o, 0.0, 1.0)
        }
    }
}

/// `albedo·(k_d·L_diffuse + k_a·L_ambient) + k_s·L_highlight` at `p` with facing normal `n_f`,
/// seen along unit `d`. `L_diffuse = Σ V·I·max(0, cos θ)`, `L_ambient = I_a·Π(1 − V)` (or
/// `I_a` with [`AmbientMode::Always`]), `L_highlight = Σ V·I·max(0, r·l)^shininess`, the sums
/// over the point lights and then over one point per area light drawn from `sampler`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn local<const TRANSMIT: bool, const ABSORB: bool>(
    ps: &PreparedScene<'_>,
    opts: &TraceOptions,
    mat: &Material,
    p: Vec3,
    n_f: Vec3,
    d: Vec3,
    media: &MediumStack,
    sampler: &mut Sampler,
    stats: &mut TraceStats,
    scratch: &mut Scratch,
) -> Result<Vec3, TraceError> {
    let s = &ps.scene;
    let needs_visibility =
        mat.k_d > 0.0 || mat.k_s > 0.0 || (mat.k_a > 0.0 && opts.ambient == AmbientMode::Shadowed);
    let mut diffuse = Vec3::ZERO;
    let mut highlight = Vec3::ZERO;
    let mut unlit = Vec3::ONE;
    if needs_visibility {
        // The mirror direction, for the highlight only.
        let r = if mat.k_s > 0.0 {
            optics::reflect(d, n_f)
        } else {
            Vec3::ZERO
        };
        let open_sigma = if ABSORB {
            media
                .as_slice()
                .iter()
                .fold(Vec3::ZERO, |acc, &m| acc + ps.material(m).absorption)
        } else {
            Vec3::ZERO
        };
        // Point lights, then one drawn point per area light: the same terms for both.
        let drawn = s.area_lights.iter().map(|a| {
            let (u, v) = sampler.next_2d();
            (a.point(u, v), a.intensity)
        });
        let points = s.lights.iter().map(|l| (l.position, l.intensity));
        for (position, intensity) in points.chain(drawn) {
            let l = (position - p).normalize_or_zero();
            let cos = n_f.dot(l);
            if cos <= 0.0 {
                continue; // the light is behind the surface: V = 0
            }
            let ray = shadow_ray(p, n_f, position, opts);
            stats.shadow_rays += 1;
            let v = if TRANSMIT {
                transmittance::<ABSORB>(ps, &ray, opts, open_sigma, scratch)?
            } else if occluded(ps, &ray, opts, scratch)? {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
            diffuse += v * intensity * cos;
            if mat.k_s > 0.0 {
                highlight += v * intensity * libm::powf(r.dot(l).max(0.0), mat.shininess);
            }
            unlit *= Vec3::ONE - v;
        }
    }
    let ambient = match opts.ambient {
        AmbientMode::Shadowed => s.ambient * unlit,
        AmbientMode::Always => s.ambient,
    };
    let albedo = mat.albedo(p);
    Ok(albedo * (diffuse * mat.k_d + ambient * mat.k_a) + highlight * mat.k_s)
}
