//! Whitted's 1980 scene: a red and yellow checkered floor, a glass sphere in front of a mirror
//! sphere, two point lights and a blue sky ("An Improved Illumination Model for Shaded
//! Display", CACM 23(6), 1980, figure 3, approximately).

use super::Demo;
use crate::trace::{
    Background, Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, TraceOptions,
};
use glam::Vec3;

/// The size `cargo run --example whitted` renders at.
pub const WHITTED_1980_SIZE: (u32, u32) = (640, 480);

/// Whitted's scene at `width × height`. The C example `examples/c/whitted.c` builds the same
/// numbers through the C ABI, and an ffi-test requires both renders to be identical bytes.
///
/// ```
/// let demo = whitted::scenes::whitted_1980(32, 24);
/// let f = demo.scene.scene().prepare().unwrap().features();
/// assert!(f.transmission && f.reflection && f.textures && f.lights);
/// ```
pub fn whitted_1980(width: u32, height: u32) -> Demo {
    let mut s = OwnedScene::default();
    let mut floor = Material::diffuse(Vec3::new(1.0, 0.85, 0.1));
    floor.k_d = 0.8;
    floor.k_a = 0.3;
    floor.checker = Checker {
        color: Vec3::new(0.9, 0.1, 0.08),
        scale: 1.0,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let mut mirror = Material::mirror(0.75);
    mirror.color = Vec3::splat(0.6);
    mirror.k_d = 0.15;
    mirror.k_a = 0.1;
    mirror.k_s = 0.8;
    mirror.shininess = 60.0;
    let mirror = s.add_material(mirror);
    let mut glass = Material::glass(1.5);
    glass.k_s = 0.8;
    glass.shininess = 120.0;
    glass.absorption = Vec3::new(0.06, 0.03, 0.01);
    let glass = s.add_material(glass);

    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    s.add_sphere(
        Sphere {
            center: Vec3::new(-0.9, 1.25, -3.6),
            radius: 1.0,
        },
        mirror,
    );
    s.add_sphere(
        Sphere {
            center: Vec3::new(0.55, 0.95, -1.7),
            radius: 0.75,
        },
        glass,
    );
    s.lights.push(Light {
        position: Vec3::new(-4.0, 6.0, 2.5),
        intensity: Vec3::splat(0.65),
    });
    s.lights.push(Light {
        position: Vec3::new(5.0, 7.0, -0.5),
        intensity: Vec3::splat(0.45),
    });
    s.ambient = Vec3::splat(0.12);
    s.background = Background::gradient(
        Vec3::new(0.78, 0.86, 1.0),
        Vec3::new(0.2, 0.42, 0.9),
        Vec3::Y,
        0.8,
    );
    s.build();
    let aspect = width as f32 / height.max(1) as f32;
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.7, 3.2),
        Vec3::new(-0.1, 0.9, -2.4),
        Vec3::Y,
        42.0,
        aspect,
    );
    let options = TraceOptions {
        max_depth: 10,
        ..TraceOptions::default()
    };
    Demo {
        scene: s,
        camera,
        options,
        width,
        height,
    }
}
