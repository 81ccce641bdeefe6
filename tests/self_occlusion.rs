//! Self-occlusion: a secondary ray must not re-hit the surface it leaves. The scale-robust
//! origin (Wächter and Binder, RTG ch. 6; the default `SelfOcclusion::Robust`) is held to zero
//! self-intersections; the seed's two fixed-epsilon methods are measured and printed, not
//! asserted (`cargo test --release --test self_occlusion -- --nocapture`; the same experiment,
//! with light leaks and timings, is `cargo bench --bench tradeoffs`).

mod common;

use common::cases::{self_hits, Angle, Secondary, Surface, MODES, SCALES};
use common::rng;
use rand::RngExt;
use whitted::trace::SelfOcclusion;
use whitted::{offset_along_normal, offset_ray_origin, ray_plane, ray_triangle, Ray, Vec3};

/// The next representable f32 above `x > 0`.
fn next_up(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1)
}

#[test]
fn a_point_one_ulp_above_a_surface_at_1e5_does_not_self_shadow_with_the_robust_offset() {
    // The plane y = 1e5 and a triangle in it, far from the origin in every coordinate.
    let h = 1.0e5f32;
    let (a, b, c) = (
        Vec3::new(0.9e5, h, 0.9e5),
        Vec3::new(1.2e5, h, 0.95e5),
        Vec3::new(1.0e5, h, 1.2e5),
    );
    let p = Vec3::new(1.0e5, next_up(h), 1.0e5);
    assert_eq!(p.y.to_bits(), 0x47C3_5001); // 100000.0078125: one ulp (2^-7) above
    assert_eq!(p.y - h, 0.0078125);
    let light = Vec3::new(1.3e5, 2.0e5, 0.7e5);
    let o = offset_ray_origin(p, Vec3::Y);
    // 256 ulps in y; x and z move by 0 ulps (n has no x, z component).
    assert_eq!(o.y.to_bits(), p.y.to_bits() + 256);
    assert_eq!((o.x, o.z), (p.x, p.z));
    let shadow = Ray::segment(o, light - o, 0.0, 1.0);
    assert!(ray_triangle(&shadow, a, b, c).is_none(), "{shadow:?}");
    assert!(ray_plane(&shadow, Vec3::Y, h).is_none(), "{shadow:?}");
    // Leaving from one ulp *below* (the rounding went the other way), the robust offset still
    // clears the surface: 256 ulps up.
    let q = Vec3::new(1.0e5, f32::from_bits(h.to_bits() - 1), 1.0e5);
    let o = offset_ray_origin(q, Vec3::Y);
    assert!(o.y > h);
    assert!(ray_triangle(&Ray::segment(o, light - o, 0.0, 1.0), a, b, c).is_none());
    // The seed's p + 1e-4 N does not move the point at all there (ulp(1e5) = 2^-10 * 8),
    // so from one ulp below the shadow ray hits its own triangle.
    let e = offset_along_normal(q, Vec3::Y, 1e-4);
    assert_eq!(e, q);
    assert!(ray_triangle(&Ray::segment(e, light - e, 0.0, 1.0), a, b, c).is_some());
}

#[test]
fn robust_offsets_are_exact_at_the_ulp_level_across_scales() {
    // Points one ulp below a plane y = s (the worst rounding of a hit point), offset toward a
    // light above with `offset_ray_origin`: never below or on the plane again.
    let mut rng = rng(0x5E1F_0001);
    for s in SCALES {
        let h = s as f32;
        for _ in 0..2000 {
            let x = (rng.random_range(-3.0..3.0) * s) as f32;
            let z = (rng.random_range(-3.0..3.0) * s) as f32;
            let p = Vec3::new(x, f32::from_bits(h.to_bits() - 1), z);
            let n = Vec3::new(
                rng.random_range(-0.5..0.5) as f32,
                1.0,
                rng.random_range(-0.5..0.5) as f32,
            )
            .normalize();
            let o = offset_ray_origin(p, n);
            assert!(o.y > h, "scale {s:e}: {p:?} -> {o:?}");
            let light = o + Vec3::new(0.3, 1.0, -0.2) * h;
            let shadow = Ray::segment(o, light - o, 0.0, 1.0);
            assert!(ray_plane(&shadow, Vec3::Y, h).is_none(), "{shadow:?}");
        }
    }
}

#[test]
fn robust_mode_never_self_intersects_through_the_trace() {
    const N: usize = 400;
    let mut rng = rng(0x5E1F_0002);
    let cells = [
        (Surface::Sphere, Secondary::Shadow),
        (Surface::Sphere, Secondary::Reflection),
        (Surface::Triangle, Secondary::Shadow),
        (Surface::Triangle, Secondary::Reflection),
    ];
    println!("spurious self-intersections (shadow + reflection rays, sphere + triangle, normal + grazing)");
    let mut robust_rays = 0;
    for (mode, name) in MODES {
        for s in SCALES {
            let (mut spurious, mut rays) = (0, 0);
            for (surface, kind) in cells {
                for angle in [Angle::Normal, Angle::Grazing] {
                    let h = self_hits(mode, s, surface, kind, angle, N, &mut rng);
                    if mode == SelfOcclusion::Robust {
                        assert_eq!(
                            h.spurious, 0,
                            "Robust self-intersected: scale {s:e} {surface:?} {kind:?} {angle:?}: {h:?}"
                        );
                        robust_rays += h.rays;
                    }
                    // Every cell really traced its rays (the experiment cannot pass vacuously).
                    assert!(
                        h.rays > N * 9 / 10,
                        "{s:e} {surface:?} {kind:?} {angle:?}: {h:?}"
                    );
                    spurious += h.spurious;
                    rays += h.rays;
                }
            }
            println!("  {name:18} scale {s:6.0e}: {spurious:5} of {rays} rays");
        }
    }
    assert!(robust_rays > 18_000, "{robust_rays}");
}

#[test]
fn fixed_epsilon_modes_do_self_intersect_far_from_the_origin() {
    // The contrast that makes the robust mode worth having: at scale 1e5 eps = 1e-4 is below
    // half an ulp of the coordinates, and grazing shadow rays re-hit their own triangle.
    let mut rng = rng(0x5E1F_0003);
    for mode in [SelfOcclusion::Epsilon, SelfOcclusion::NormalOffset] {
        let h = self_hits(
            mode,
            1e5,
            Surface::Triangle,
            Secondary::Shadow,
            Angle::Grazing,
            400,
            &mut rng,
        );
        println!("{mode:?} at 1e5, grazing shadow rays on a triangle: {h:?}");
        assert!(h.spurious > 0, "{mode:?}: {h:?}");
    }
}
