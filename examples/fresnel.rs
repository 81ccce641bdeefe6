//! Reflection against transmission by viewing angle. The seed, on curved surfaces:
//!
//! > The viewing angle can vary (from perpendicular to parallel) across the surface of an
//! > object. Thus, the amount of reflection vs. transmission can similarly vary across the
//! > object. Capturing this is especially important for visual realism when rendering
//! > dielectrics
//!
//! and on opaque objects:
//!
//! > As the viewing angle changes from overhead to a more grazing angle (from left to right),
//! > the amount of reflection off of the table increases (and one can better see the book's
//! > reflection)
//!
//! Top row: a glass sphere weighted by the exact Fresnel equations per viewing angle
//! ("correct reflection vs. transmission", its rim mirrors the sky) next to the same sphere
//! with constant `k_r = 0.25`, `k_t = 0.75` ("incorrect ... with no dependence on viewing
//! angle"). Bottom row: a varnished table (diffuse, plus a dielectric reflection `k_r·F` with
//! exact Fresnel and `k_t = 0`) with a book standing on it, seen from overhead to grazing.
//!
//! ```sh
//! cargo run --release --example fresnel -- --width 234 --out docs/images/fresnel.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{add_box, compose, finish, matte, panel};
use whitted::trace::{
    Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, SurfaceFresnel, TraceOptions,
};
use whitted::Vec3;

/// A glass sphere with exact and constant Fresnel weights; a table from overhead to grazing.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default fresnel.png)
    #[argh(option, default = "String::from(\"fresnel.png\")")]
    out: String,
    /// width of each sphere panel; the table panels are half as wide (default 400)
    #[argh(option, default = "400")]
    width: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
}

/// A glass sphere in front of a checkered wall on a checkered floor.
fn sphere_scene(glass: Material) -> OwnedScene {
    let mut s = OwnedScene::default();
    let mut floor = matte(Vec3::splat(0.8), 0.8, 0.4);
    floor.checker = Checker {
        color: Vec3::new(0.1, 0.15, 0.45),
        scale: 1.5,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let mut wall = matte(Vec3::new(0.95, 0.6, 0.15), 0.8, 0.4);
    wall.checker = Checker {
        color: Vec3::splat(0.9),
        scale: 2.0,
        u: Vec3::X,
        v: Vec3::Y,
    };
    let wall = s.add_material(wall);
    let glass = s.add_material(glass);
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    s.add_plane(
        Plane {
            normal: Vec3::Z,
            offset: -3.0,
        },
        wall,
    );
    s.add_sphere(
        Sphere {
            center: Vec3::new(0.0, 1.0, 0.0),
            radius: 1.0,
        },
        glass,
    );
    s.lights.push(Light {
        position: Vec3::new(-4.0, 6.0, 5.0),
        intensity: Vec3::splat(0.75),
    });
    s.ambient = Vec3::splat(0.2);
    s.background = common::gallery::sky();
    s.build();
    s
}

/// A varnished wooden table top (the plane y = 0) with a red book standing on it.
fn table_scene() -> OwnedScene {
    let mut s = OwnedScene::default();
    let table = s.add_material(Material {
        k_r: 1.0,
        k_t: 0.0,
        ior: 1.5,
        fresnel: SurfaceFresnel::Exact,
        ..matte(Vec3::new(0.45, 0.26, 0.12), 0.8, 0.4)
    });
    let cover = s.add_material(matte(Vec3::new(0.75, 0.12, 0.1), 0.9, 0.4));
    let pages = s.add_material(matte(Vec3::splat(0.92), 0.9, 0.4));
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        table,
    );
    add_box(
        &mut s,
        Vec3::new(-0.55, 0.0, -0.12),
        Vec3::new(0.55, 1.5, 0.12),
        cover,
    );
    add_box(
        &mut s,
        Vec3::new(-0.45, 0.0, 0.5),
        Vec3::new(0.45, 0.3, 1.1),
        pages,
    );
    s.lights.push(Light {
        position: Vec3::new(-3.0, 8.0, 6.0),
        intensity: Vec3::splat(0.75),
    });
    s.ambient = Vec3::splat(0.2);
    s.background = common::gallery::sky();
    s.build();
    s
}

fn main() {
    let args: Args = argh::from_env();
    let (w, h) = (args.width, args.width * 3 / 4);
    let opts = TraceOptions {
        max_depth: 12,
        ..TraceOptions::default()
    };
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.7, 5.5),
        Vec3::new(0.0, 0.9, 0.0),
        Vec3::Y,
        32.0,
        w as f32 / h as f32,
    );
    let exact = Material {
        k_s: 0.6,
        shininess: 120.0,
        ..Material::glass(1.5)
    };
    let constant = Material {
        k_r: 0.25,
        k_t: 0.75,
        fresnel: SurfaceFresnel::Constant,
        ..exact
    };
    let mut top = Vec::new();
    for (name, m) in [("exact Fresnel", exact), ("constant k_r, k_t", constant)] {
        let s = sphere_scene(m);
        let ps = s.scene().prepare().expect("valid scene");
        top.push(panel(name, &ps, &camera, &opts, (w, h), args.ss));
    }

    let table = table_scene();
    let ps = table.scene().prepare().expect("valid scene");
    let target = Vec3::new(0.0, 0.55, 0.3);
    let mut bottom = Vec::new();
    for elevation in [80.0f32, 50.0, 25.0, 7.0] {
        let e = elevation.to_radians();
        let eye = target + Vec3::new(0.0, e.sin(), e.cos()) * 4.2;
        let cam = Camera::look_at(eye, target, Vec3::Y, 40.0, w as f32 / h as f32);
        let name = format!("table seen {elevation}° above the surface");
        bottom.push(panel(&name, &ps, &cam, &opts, (w / 2 - 2, h / 2), args.ss));
    }
    let image = compose(&[top.iter().collect(), bottom.iter().collect()], 4);
    finish("fresnel", &args.out, &image);
}
