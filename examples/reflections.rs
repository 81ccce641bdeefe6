//! Less and more reflection, side by side. The seed:
//!
//! > Reflection and Transmission add light to a pixel making it brighter
//!
//! and its pair of pictures "less reflection (darker)" / "more reflection (brighter)": the same
//! scene (three coloured balls on a checker floor under a sky) with every `k_r` small on the
//! left and large on the right, `k_d` and `k_a` unchanged, so the right panel is brighter.
//!
//! ```sh
//! cargo run --release --example reflections -- --width 234 --height 176 --out docs/images/reflections.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{compose, finish, matte, panel};
use whitted::trace::{Background, Camera, Checker, Light, Material, OwnedScene, Plane, Sphere};
use whitted::Vec3;

/// The same scene with less and more k_r, side by side.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default reflections.png)
    #[argh(option, default = "String::from(\"reflections.png\")")]
    out: String,
    /// width of each panel (default 400)
    #[argh(option, default = "400")]
    width: u32,
    /// height of each panel (default 300)
    #[argh(option, default = "300")]
    height: u32,
    /// k_r of the darker panel (default 0.1)
    #[argh(option, default = "0.1")]
    less: f32,
    /// k_r of the brighter panel (default 0.5)
    #[argh(option, default = "0.5")]
    more: f32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
}

/// Three balls and the floor, every surface with reflection coefficient `k_r`.
fn scene(k_r: f32) -> OwnedScene {
    let mut s = OwnedScene::default();
    let mut floor = matte(Vec3::splat(0.75), 0.8, 0.4);
    floor.checker = Checker {
        color: Vec3::splat(0.12),
        scale: 1.0,
        u: Vec3::X,
        v: Vec3::Z,
    };
    floor.k_r = k_r;
    let floor = s.add_material(floor);
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    for (x, color) in [
        (-1.25, Vec3::new(0.8, 0.15, 0.1)),
        (0.0, Vec3::new(0.15, 0.7, 0.2)),
        (1.25, Vec3::new(0.15, 0.25, 0.85)),
    ] {
        let m = s.add_material(Material {
            k_r,
            k_s: 0.5,
            shininess: 60.0,
            ..matte(color, 0.8, 0.4)
        });
        s.add_sphere(
            Sphere {
                center: Vec3::new(x, 0.55, 0.0),
                radius: 0.55,
            },
            m,
        );
    }
    s.lights.push(Light {
        position: Vec3::new(-3.0, 5.0, 4.0),
        intensity: Vec3::splat(0.7),
    });
    s.ambient = Vec3::splat(0.15);
    s.background = Background::gradient(
        Vec3::new(0.85, 0.9, 1.0),
        Vec3::new(0.3, 0.5, 0.95),
        Vec3::Y,
        0.7,
    );
    s.build();
    s
}

fn main() {
    let args: Args = argh::from_env();
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.3, 4.0),
        Vec3::new(0.0, 0.35, 0.0),
        Vec3::Y,
        40.0,
        args.width as f32 / args.height as f32,
    );
    let opts = whitted::trace::TraceOptions::default();
    let panels: Vec<_> = [args.less, args.more]
        .iter()
        .map(|&k_r| {
            let s = scene(k_r);
            let ps = s.scene().prepare().expect("valid scene");
            panel(
                &format!("k_r = {k_r}"),
                &ps,
                &camera,
                &opts,
                (args.width, args.height),
                args.ss,
            )
        })
        .collect();
    let image = compose(&[panels.iter().collect()], 4);
    finish("reflections", &args.out, &image);
}
