//! The trace against closed forms: each scene is built so that the seed's model has an exact
//! answer, computed here in f64.

use whitted::bvh::{BuildQuality, OwnedBvh};
use whitted::trace::*;
use whitted::{Ray, Vec3};

fn no_bvh() -> OwnedBvh {
    build_scene_bvh(&[], &[], BuildQuality::Medium)
}

/// f64 exact unpolarized Fresnel reflectance.
fn fresnel64(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let sin_t2 = (n1 / n2).powi(2) * (1.0 - cos_i * cos_i);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = ((n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t)).powi(2);
    let rp = ((n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i)).powi(2);
    0.5 * (rs + rp)
}

/// An axis-aligned box as 12 outward-facing triangles.
fn boxed(lo: Vec3, hi: Vec3) -> Vec<Triangle> {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 != 0 { hi.x } else { lo.x },
            if i & 2 != 0 { hi.y } else { lo.y },
            if i & 4 != 0 { hi.z } else { lo.z },
        )
    };
    // Each face as a quad (p0, p1, p2, p3) counter-clockwise seen from outside.
    let quads = [
        [0, 2, 3, 1], // z = lo
        [4, 5, 7, 6], // z = hi
        [0, 1, 5, 4], // y = lo
        [2, 6, 7, 3], // y = hi
        [0, 4, 6, 2], // x = lo
        [1, 3, 7, 5], // x = hi
    ];
    let mid = (lo + hi) * 0.5;
    let mut out = Vec::new();
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            let tri = Triangle {
                a: c(t[0]),
                b: c(t[1]),
                c: c(t[2]),
            };
            let n = (tri.b - tri.a).cross(tri.c - tri.a);
            assert!(n.dot(tri.a - mid) > 0.0, "box triangle faces inward");
            out.push(tri);
        }
    }
    out
}

fn run(ps: &PreparedScene<'_>, ray: Ray, opts: &TraceOptions) -> (Vec3, TraceStats) {
    let mut stats = TraceStats::default();
    let c = trace(ps, &ray, opts, &mut stats).expect("trace");
    (c, stats)
}

#[test]
fn lit_diffuse_sphere_is_k_kd_i_cos() {
    let spheres = [Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    }];
    let bvh = build_scene_bvh(&[], &spheres, BuildQuality::Medium);
    let mut mat = Material::diffuse(Vec3::new(0.9, 0.6, 0.3));
    mat.k_d = 0.7;
    let materials = [mat];
    let lights = [Light {
        position: Vec3::new(0.0, 100.0, 0.0),
        intensity: Vec3::new(1.0, 2.0, 0.5),
    }];
    let scene = Scene {
        bvh: bvh.as_bvh(),
        spheres: &spheres,
        sphere_materials: &[0],
        materials: &materials,
        lights: &lights,
        ambient: Vec3::splat(0.25),
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    for theta_deg in [0.0f64, 10.0, 30.0, 45.0, 60.0, 80.0] {
        let th = theta_deg.to_radians();
        // The point at polar angle θ from the light's axis, seen head-on along its normal.
        let n = Vec3::new(th.sin() as f32, th.cos() as f32, 0.0);
        let ray = Ray::new(n * 5.0, -n);
        let (c, stats) = run(&ps, ray, &TraceOptions::default());
        let p = n.as_dvec3();
        let l = (glam::DVec3::new(0.0, 100.0, 0.0) - p).normalize();
        let cos = p.dot(l);
        for (ch, (k, i)) in [(0.9, 1.0), (0.6, 2.0), (0.3, 0.5)].into_iter().enumerate() {
            let expected = k * 0.7 * i * cos; // visible light: ambient·(1 − V) = 0
            let got = c.to_array()[ch] as f64;
            assert!(
                (got - expected).abs() < 2e-6 * expected.max(1.0),
                "θ={theta_deg} ch{ch}: {got} vs {expected}"
            );
        }
        assert_eq!((stats.camera_rays, stats.shadow_rays), (1, 1));
    }
    // Facing away from the light: V = 0 so the seed's ambient term I_a·Π(1−V) appears.
    let (c, _) = run(
        &ps,
        Ray::new(Vec3::new(0.0, -5.0, 0.0), Vec3::Y),
        &TraceOptions::default(),
    );
    assert_eq!(c, Vec3::new(0.9, 0.6, 0.3) * 0.25);
}

/// Background that is white looking down -z and black looking up: only what went through
/// the slab is seen.
fn backlight() -> Background {
    Background::gradient(Vec3::ZERO, Vec3::ONE, -Vec3::Z, 1.0)
}

#[test]
fn glass_slab_transmits_fresnel_and_beer_with_the_interreflection_series() {
    let thickness = 0.5f64;
    let tris = boxed(Vec3::new(-50.0, -50.0, -0.5), Vec3::new(50.0, 50.0, 0.0));
    let bvh = build_scene_bvh(&tris, &[], BuildQuality::Medium);
    let sigma = [0.2f64, 1.0, 3.0];
    let mut glass = Material::glass(1.5);
    glass.absorption = Vec3::new(sigma[0] as f32, sigma[1] as f32, sigma[2] as f32);
    let materials = [glass];
    let mats = vec![0u32; tris.len()];
    let scene = Scene {
        bvh: bvh.as_bvh(),
        triangles: &tris,
        triangle_materials: &mats,
        materials: &materials,
        background: backlight(),
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    assert!(ps.features().transmission && ps.features().absorption);
    let r = fresnel64(1.0, 1.0, 1.5);
    for max_depth in [2u32, 4, 6, 12] {
        let opts = TraceOptions {
            max_depth,
            min_weight: 0.0,
            termination: Termination::Black,
            ..Default::default()
        };
        let (c, stats) = run(&ps, Ray::new(Vec3::new(0.3, 0.2, 3.0), -Vec3::Z), &opts);
        let terms = (max_depth - 2) / 2;
        for (ch, s) in sigma.into_iter().enumerate() {
            let a = (-s * thickness).exp();
            let expected: f64 = (0..=terms)
                .map(|k| (1.0 - r).powi(2) * a.powi(2 * k as i32 + 1) * r.powi(2 * k as i32))
                .sum();
            let got = c.to_array()[ch] as f64;
            assert!(
                (got - expected).abs() < 1e-5,
                "depth {max_depth} ch{ch}: {got} vs {expected}"
            );
        }
        assert_eq!(stats.max_depth, max_depth);
    }
}

#[test]
fn snells_window_half_angle_is_asin_one_over_1_33() {
    let water = Material::glass(1.33);
    let floor = Material::diffuse(Vec3::ZERO);
    let materials = [water, floor];
    let planes = [
        Plane {
            normal: Vec3::Z,
            offset: 0.0,
        },
        Plane {
            normal: Vec3::Z,
            offset: -10.0,
        },
    ];
    let bvh = no_bvh();
    let scene = Scene {
        bvh: bvh.as_bvh(),
        planes: &planes,
        plane_materials: &[0, 1],
        materials: &materials,
        background: Background::constant(Vec3::ONE),
        camera_medium: 0,
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    let opts = TraceOptions {
        max_depth: 4,
        min_weight: 0.0,
        termination: Termination::Black,
        ..Default::default()
    };
    let window = (1.0f64 / 1.33).asin();
    for theta in [
        0.0,
        0.3,
        0.6,
        window * (1.0 - 1e-3),
        window * (1.0 + 1e-3),
        1.0,
        1.3,
    ] {
        let dir = Vec3::new(theta.sin() as f32, 0.0, theta.cos() as f32);
        let (c, _) = run(&ps, Ray::new(Vec3::new(0.0, 0.0, -1.0), dir), &opts);
        // Inside the window the sky comes through weighted by 1 − F; outside it is totally
        // internally reflected onto the black floor.
        let expected = if theta < window {
            1.0 - fresnel64(theta.cos(), 1.33, 1.0)
        } else {
            0.0
        };
        assert!(
            (c.x as f64 - expected).abs() < 2e-4,
            "θ={theta}: {} vs {expected}",
            c.x
        );
    }
}

#[test]
fn ray_trapped_by_tir_in_a_glass_sphere_ends_with_the_termination_colour() {
    let spheres = [Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    }];
    let bvh = build_scene_bvh(&[], &spheres, BuildQuality::Medium);
    let materials = [Material::glass(1.5)];
    let scene = Scene {
        bvh: bvh.as_bvh(),
        spheres: &spheres,
        sphere_materials: &[0],
        materials: &materials,
        background: Background::constant(Vec3::ONE),
        camera_medium: 0,
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    let colour = Vec3::new(0.25, 0.5, 0.75);
    for max_depth in [1u32, 5, 16, MAX_DEPTH] {
        let opts = TraceOptions {
            max_depth,
            termination: Termination::Constant,
            termination_color: colour,
            ..Default::default()
        };
        // A chord at distance 0.9 from the centre meets the surface at sin θ = 0.9 > 1/1.5 at
        // every bounce: total internal reflection all the way down the tree.
        let (c, stats) = run(&ps, Ray::new(Vec3::new(0.0, 0.9, 0.0), Vec3::X), &opts);
        assert_eq!(c, colour, "depth {max_depth}");
        assert_eq!(stats.transmission_rays, 0);
        assert_eq!(stats.reflection_rays, max_depth as u64);
        assert_eq!(stats.depth_cutoffs, 1);
        assert_eq!(stats.max_depth, max_depth);
    }
    let black = TraceOptions {
        max_depth: 3,
        termination: Termination::Black,
        ..Default::default()
    };
    assert_eq!(
        run(&ps, Ray::new(Vec3::new(0.0, 0.9, 0.0), Vec3::X), &black).0,
        Vec3::ZERO
    );
}

#[test]
fn shadow_through_a_coloured_slab_takes_its_beer_colour() {
    // Index-matched (η = 1) absorbing slab: no Fresnel loss, no bending, only Beer's law.
    let tris = boxed(Vec3::new(-2.0, -2.0, 1.0), Vec3::new(2.0, 2.0, 1.75));
    let bvh = build_scene_bvh(&tris, &[], BuildQuality::Medium);
    let sigma = Vec3::new(0.1, 0.8, 2.0);
    let mut tinted = Material::glass(1.0);
    tinted.absorption = sigma;
    let floor = Material::diffuse(Vec3::ONE);
    let materials = [tinted, floor];
    let mats = vec![0u32; tris.len()];
    let planes = [Plane {
        normal: Vec3::Z,
        offset: 0.0,
    }];
    // (The light and the shaded point sit off the faces' diagonals, see the edge test below.)
    let lights = [Light {
        position: Vec3::new(0.3, 0.2, 5.0),
        intensity: Vec3::ONE,
    }];
    let scene = Scene {
        bvh: bvh.as_bvh(),
        triangles: &tris,
        triangle_materials: &mats,
        planes: &planes,
        plane_materials: &[1],
        materials: &materials,
        lights: &lights,
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    let (c, stats) = run(
        &ps,
        Ray::new(Vec3::new(0.3, 0.2, 0.5), -Vec3::Z),
        &TraceOptions::default(),
    );
    let expected = Vec3::new(
        (-0.1f32 * 0.75).exp(),
        (-0.8f32 * 0.75).exp(),
        (-2.0f32 * 0.75).exp(),
    );
    assert!(
        (c - expected).abs().max_element() < 1e-5,
        "{c} vs {expected}"
    );
    assert_eq!(stats.shadow_rays, 1);
    // Light inside the slab: only the part of the segment inside is attenuated.
    let lights_in = [Light {
        position: Vec3::new(0.3, 0.2, 1.5),
        intensity: Vec3::ONE,
    }];
    let ps = Scene {
        lights: &lights_in,
        ..scene
    }
    .prepare()
    .unwrap();
    let (c, _) = run(
        &ps,
        Ray::new(Vec3::new(0.3, 0.2, 0.5), -Vec3::Z),
        &TraceOptions::default(),
    );
    let expected = Vec3::new(
        (-0.1f32 * 0.5).exp(),
        (-0.8f32 * 0.5).exp(),
        (-2.0f32 * 0.5).exp(),
    );
    assert!(
        (c - expected).abs().max_element() < 1e-5,
        "{c} vs {expected}"
    );
}

#[test]
fn scene_without_glass_takes_the_opaque_path() {
    let planes = [Plane {
        normal: Vec3::Y,
        offset: 0.0,
    }];
    let materials = [Material::diffuse(Vec3::ONE), Material::glass(1.5)];
    let scene = Scene {
        planes: &planes,
        plane_materials: &[0],
        materials: &materials,
        ..Scene::default()
    };
    let f = scene.prepare().unwrap().features();
    assert_eq!(
        f,
        Features {
            reflection: false,
            transmission: false,
            absorption: false,
            lights: false,
            textures: false,
            highlights: false
        }
    );
}

#[test]
fn malformed_scenes_and_options_return_their_status() {
    let planes = [Plane {
        normal: Vec3::Y,
        offset: 0.0,
    }];
    let materials = [Material::diffuse(Vec3::ONE)];
    let ok = Scene {
        planes: &planes,
        plane_materials: &[0],
        materials: &materials,
        ..Scene::default()
    };
    assert!(ok.prepare().is_ok());
    assert_eq!(
        Scene {
            plane_materials: &[1],
            ..ok
        }
        .prepare()
        .err(),
        Some(TraceError::MaterialOutOfRange)
    );
    assert_eq!(
        Scene {
            plane_materials: &[],
            ..ok
        }
        .prepare()
        .err(),
        Some(TraceError::BadCounts)
    );
    assert_eq!(
        Scene {
            camera_medium: 7,
            ..ok
        }
        .prepare()
        .err(),
        Some(TraceError::MaterialOutOfRange)
    );
    let bad = [Material {
        ior: f32::NAN,
        ..Material::glass(1.5)
    }];
    assert_eq!(
        Scene {
            materials: &bad,
            ..ok
        }
        .prepare()
        .err(),
        Some(TraceError::InvalidParameter)
    );
    let nan_plane = [Plane {
        normal: Vec3::NAN,
        offset: 0.0,
    }];
    assert_eq!(
        Scene {
            planes: &nan_plane,
            ..ok
        }
        .prepare()
        .err(),
        Some(TraceError::InvalidParameter)
    );
    let ps = ok.prepare().unwrap();
    let mut stats = TraceStats::default();
    let deep = TraceOptions {
        max_depth: MAX_DEPTH + 1,
        ..Default::default()
    };
    assert_eq!(
        trace(&ps, &Ray::new(Vec3::Y, -Vec3::Y), &deep, &mut stats),
        Err(TraceError::DepthOverMaximum)
    );
    let o = TraceOptions::default();
    assert_eq!(
        trace(&ps, &Ray::new(Vec3::Y, Vec3::ZERO), &o, &mut stats),
        Err(TraceError::InvalidParameter)
    );
    assert_eq!(
        trace(&ps, &Ray::new(Vec3::NAN, Vec3::Y), &o, &mut stats),
        Err(TraceError::InvalidParameter)
    );
    let nan_opts = TraceOptions {
        min_weight: f32::NAN,
        ..Default::default()
    };
    assert_eq!(
        trace(&ps, &Ray::new(Vec3::Y, -Vec3::Y), &nan_opts, &mut stats),
        Err(TraceError::InvalidParameter)
    );
    // A malformed BVH is a status, not a crash.
    let tris = [Triangle {
        a: Vec3::ZERO,
        b: Vec3::X,
        c: Vec3::Y,
    }];
    let nodes = [whitted::bvh::BvhNode {
        prim_count: 0,
        first_index: 5,
        ..Default::default()
    }];
    let idx = [0u32];
    let broken = Scene {
        bvh: whitted::bvh::Bvh::new(&nodes, &idx),
        triangles: &tris,
        triangle_materials: &[0],
        ..ok
    };
    assert!(matches!(broken.prepare().err(), Some(TraceError::Bvh(_))));
}

#[test]
fn weight_cutoff_stops_spawning_faint_rays() {
    // Two facing mirrors with k_r = 0.5: the n-th bounce carries 0.5^n.
    let planes = [
        Plane {
            normal: Vec3::Z,
            offset: 0.0,
        },
        Plane {
            normal: Vec3::Z,
            offset: 1.0,
        },
    ];
    let materials = [Material::mirror(0.5)];
    let bvh = no_bvh();
    let scene = Scene {
        bvh: bvh.as_bvh(),
        planes: &planes,
        plane_materials: &[0, 0],
        materials: &materials,
        ..Scene::default()
    };
    let ps = scene.prepare().unwrap();
    let opts = TraceOptions {
        max_depth: MAX_DEPTH,
        min_weight: 0.01,
        termination: Termination::Constant,
        termination_color: Vec3::ONE,
        ..Default::default()
    };
    let (c, stats) = run(
        &ps,
        Ray::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.1, 0.0, 1.0)),
        &opts,
    );
    // 0.5^7 = 0.0078 < 0.01: the 7th reflection is cut and contributes its weight times white.
    assert_eq!(stats.weight_cutoffs, 1);
    assert_eq!(stats.reflection_rays, 6);
    assert_eq!(c, Vec3::splat(0.5f32.powi(7)));
}
