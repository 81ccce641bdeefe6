//! Total internal reflection in a glass block, and the critical angle. The seed:
//!
//! > When light is going from a higher index of refraction to lower index of refraction, no
//! > light is transmitted when the incident angle exceeds a critical angle. In such a case,
//! > all the light reflects
//!
//! A right-angle glass prism, seen face on: a ray entering its front face meets the
//! hypotenuse at 45° (± the few degrees of the camera's field of view, divided by `n`). Below
//! the critical angle `asin(1/n)` the ray leaves through the hypotenuse and the face shows the
//! blue checker wall behind; above it, the hypotenuse is a perfect mirror and the face shows
//! the red ball overhead (the periscope). Three panels: `n = 1.25` (`θc` = 53.1°, all
//! transmitted), `n = √2` (`θc` = 45°: the boundary crosses the face; the rays that rise,
//! meeting the hypotenuse above 45°, are reflected, the falling ones leave), `n = 1.6`
//! (`θc` = 38.7°, all reflected).
//!
//! ```sh
//! cargo run --release --example tir -- --width 154 --out docs/images/tir.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{add_convex, compose, finish, matte, panel};
use whitted::trace::{
    Background, Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, TraceOptions,
};
use whitted::Vec3;

/// Total internal reflection in a glass prism for three indices.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default tir.png)
    #[argh(option, default = "String::from(\"tir.png\")")]
    out: String,
    /// width of each panel; the panels are square (default 300)
    #[argh(option, default = "300")]
    width: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
}

/// Height of the prism's faces (its bottom edge), and its half-length along x.
const Y0: f32 = 1.0;
const HALF: f32 = 0.9;

/// The prism of index `n` over the floor, with the ball above it.
fn scene(n: f32) -> OwnedScene {
    let mut s = OwnedScene::default();
    let mut floor = matte(Vec3::splat(0.85), 0.8, 0.4);
    floor.checker = Checker {
        color: Vec3::new(0.1, 0.45, 0.15),
        scale: 2.0,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let mut wall = matte(Vec3::splat(0.9), 0.8, 0.5);
    wall.checker = Checker {
        color: Vec3::new(0.1, 0.2, 0.75),
        scale: 2.0,
        u: Vec3::X,
        v: Vec3::Y,
    };
    let wall = s.add_material(wall);
    let glass = s.add_material(Material::glass(n));
    let ball = s.add_material(Material {
        k_s: 0.5,
        shininess: 40.0,
        ..matte(Vec3::new(0.9, 0.1, 0.08), 0.8, 0.5)
    });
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
            offset: -2.5,
        },
        wall,
    );
    // Cross-section in (y, z): front face z = 1, top face y = Y0 + 1, hypotenuse y + z = Y0 + 1
    // from the front face's bottom edge to the top face's back edge.
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, Y0 + y, z);
    let faces = vec![
        vec![
            v(-HALF, 0.0, 1.0),
            v(HALF, 0.0, 1.0),
            v(HALF, 1.0, 1.0),
            v(-HALF, 1.0, 1.0),
        ],
        vec![
            v(-HALF, 1.0, 0.0),
            v(HALF, 1.0, 0.0),
            v(HALF, 1.0, 1.0),
            v(-HALF, 1.0, 1.0),
        ],
        vec![
            v(-HALF, 0.0, 1.0),
            v(HALF, 0.0, 1.0),
            v(HALF, 1.0, 0.0),
            v(-HALF, 1.0, 0.0),
        ],
        vec![v(-HALF, 0.0, 1.0), v(-HALF, 1.0, 1.0), v(-HALF, 1.0, 0.0)],
        vec![v(HALF, 0.0, 1.0), v(HALF, 1.0, 1.0), v(HALF, 1.0, 0.0)],
    ];
    add_convex(&mut s, &faces, glass);
    s.add_sphere(
        Sphere {
            center: Vec3::new(0.0, Y0 + 3.2, 0.5),
            radius: 1.0,
        },
        ball,
    );
    s.lights.push(Light {
        position: Vec3::new(2.0, 14.0, 4.0),
        intensity: Vec3::splat(0.75),
    });
    s.ambient = Vec3::splat(0.3);
    s.background = Background::gradient(
        Vec3::new(0.9, 0.93, 1.0),
        Vec3::new(0.2, 0.4, 0.95),
        Vec3::Y,
        0.6,
    );
    s.build();
    s
}

fn main() {
    let args: Args = argh::from_env();
    let (w, h) = (args.width, args.width);
    let eye = Vec3::new(0.0, Y0 + 0.5, 7.0);
    let camera = Camera::look_at(
        eye,
        Vec3::new(0.0, Y0 + 0.5, 0.0),
        Vec3::Y,
        20.0,
        w as f32 / h as f32,
    );
    let opts = TraceOptions {
        max_depth: 12,
        ..TraceOptions::default()
    };
    // Elevation of the camera rays reaching the front face's top and bottom edges.
    let alpha = (0.5f32 / (eye.z - 1.0)).atan();
    let mut panels = Vec::new();
    for n in [1.25f32, std::f32::consts::SQRT_2, 1.6] {
        let theta_c = whitted::critical_angle(n, 1.0).expect("n > 1").to_degrees();
        // Inside, a ray of elevation ±α travels at ±asin(sin α / n) and meets the hypotenuse
        // at 45° ∓ that angle.
        let spread = ((alpha.sin() / n).asin()).to_degrees();
        let (lo, hi) = (45.0 - spread, 45.0 + spread);
        let verdict = if lo > theta_c {
            "all totally reflected"
        } else if hi < theta_c {
            "all transmitted"
        } else {
            "the boundary crosses the face"
        };
        println!(
            "n = {n:.4}: critical angle {theta_c:.2}°, incidence on the hypotenuse \
             {lo:.2}°..{hi:.2}°: {verdict}"
        );
        let s = scene(n);
        let ps = s.scene().prepare().expect("valid scene");
        panels.push(panel(
            &format!("prism n = {n:.4}"),
            &ps,
            &camera,
            &opts,
            (w, h),
            args.ss,
        ));
    }
    let image = compose(&[panels.iter().collect()], 4);
    finish("tir", &args.out, &image);
}
