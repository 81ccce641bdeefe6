//! Snell's window: the sky seen from under a water surface. The seed:
//!
//! > When light is going from a higher index of refraction to lower index of refraction, no
//! > light is transmitted when the incident angle exceeds a critical angle
//!
//! and its "Snell's Window — Yes, fish can see you on the shore!". The camera is under a
//! flat water surface (`Scene::camera_medium` = the water, `n` = 1.33), looking straight up
//! with a wide field of view. The whole sky and the two balls on the shore are squeezed into a
//! bright disc of half-angle `θc = asin(1/1.33)` = 48.75°, dimming at its rim as the Fresnel
//! transmittance `1 − F` falls to 0; outside it the surface totally reflects the checkered
//! floor of the pool. The program measures the disc on the image's middle row (a pixel is
//! inside when its camera ray spawned a transmission ray) and prints it against the
//! prediction.
//!
//! ```sh
//! cargo run --release --example snells_window -- --size 300 --out docs/images/snells_window.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{finish, matte, panel};
use whitted::trace::{
    trace, Background, Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, TraceOptions,
    TraceStats,
};
use whitted::Vec3;

/// The sky seen from under water: Snell's window.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default snells_window.png)
    #[argh(option, default = "String::from(\"snells_window.png\")")]
    out: String,
    /// width and height of the square image (default 600)
    #[argh(option, default = "600")]
    size: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
    /// vertical (and horizontal) field of view in degrees (default 130)
    #[argh(option, default = "130.0")]
    fov: f32,
}

/// Index of refraction of the water.
const WATER: f32 = 1.33;

fn main() {
    let args: Args = argh::from_env();
    let mut s = OwnedScene::default();
    let water = s.add_material(Material {
        absorption: Vec3::new(0.12, 0.035, 0.02),
        ..Material::glass(WATER)
    });
    let mut floor = matte(Vec3::splat(0.85), 0.9, 0.5);
    floor.checker = Checker {
        color: Vec3::new(0.05, 0.3, 0.35),
        scale: 1.0,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let red = s.add_material(matte(Vec3::new(0.9, 0.12, 0.08), 0.8, 0.5));
    let yellow = s.add_material(matte(Vec3::new(0.95, 0.8, 0.1), 0.8, 0.5));
    // The water surface y = 0 and the pool's floor 4 below it.
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        water,
    );
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: -4.0,
        },
        floor,
    );
    // Two balls on the shore, low over the horizon as the fish sees them.
    s.add_sphere(
        Sphere {
            center: Vec3::new(4.0, 1.5, 1.0),
            radius: 1.0,
        },
        red,
    );
    s.add_sphere(
        Sphere {
            center: Vec3::new(-2.0, 2.5, -3.0),
            radius: 0.8,
        },
        yellow,
    );
    s.camera_medium = water;
    s.lights.push(Light {
        position: Vec3::new(1.0, 12.0, 3.0),
        intensity: Vec3::splat(0.8),
    });
    s.ambient = Vec3::splat(0.2);
    s.background = Background::gradient(
        Vec3::new(0.95, 0.97, 1.0),
        Vec3::new(0.25, 0.5, 1.0),
        Vec3::Y,
        0.5,
    );
    s.build();
    let ps = s.scene().prepare().expect("valid scene");

    let eye = Vec3::new(0.0, -1.5, 0.0);
    let camera = Camera::look_at(eye, eye + Vec3::Y, Vec3::Z, args.fov, 1.0);
    let opts = TraceOptions {
        max_depth: 8,
        ..TraceOptions::default()
    };
    let image = panel(
        "snell's window",
        &ps,
        &camera,
        &opts,
        (args.size, args.size),
        args.ss,
    );

    // Measure: along the middle row, which pixels see through the surface?
    let n = args.size * args.ss;
    let exact = TraceOptions {
        min_weight: 0.0,
        ..opts
    };
    let inside: Vec<u32> = (0..n)
        .filter(|&x| {
            let mut st = TraceStats::default();
            let ray = camera.ray(2.0 * ((x as f32 + 0.5) / n as f32) - 1.0, 0.0);
            trace(&ps, &ray, &exact, &mut st).expect("trace");
            st.transmission_rays > 0
        })
        .collect();
    let (first, last) = (inside[0], inside[inside.len() - 1]);
    // The disc's half-width in image-plane units at distance 1, then the angle it subtends.
    let half = (last - first + 1) as f32 / n as f32 * camera.right.length();
    let measured = half.atan().to_degrees();
    let predicted = whitted::critical_angle(WATER, 1.0)
        .expect("water is denser")
        .to_degrees();
    // dθ = d(tan θ)·cos²θ: the angle one pixel spans at the rim.
    let rim_pixel =
        (2.0 * camera.right.length() / n as f32 * measured.to_radians().cos().powi(2)).to_degrees();
    println!(
        "Snell's window: measured half-angle {measured:.2}° ({} of {n} pixels on the middle \
         row), predicted asin(1/{WATER}) = {predicted:.2}° (one pixel at the rim is about \
         {:.2}°)",
        last - first + 1,
        rim_pixel
    );
    finish("snells_window", &args.out, &image);
}
