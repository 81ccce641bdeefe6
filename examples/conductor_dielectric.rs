//! Conductors against dielectrics, the viewing angle swept from overhead to grazing. The seed:
//!
//! > Conductors of electricity (e.g. metals) mostly reflect light (low absorption, zero
//! > transmission). The amount of light reflected doesn't change much with the viewing angle
//! > (e.g. aluminum varies from 90% to 100% as the viewing angle changes from overhead to
//! > grazing). [...] In contrast, dielectrics (e.g. glass) have significant variance in
//! > reflection vs. transmission with viewing angle
//!
//! On a dark floor, in front of a low checkered wall under a sky: an aluminium plate and ball
//! (conductor Fresnel from the complex index `η + ik`, pbrt's Al at about 650, 550, 450 nm) on
//! the left, a black-glass plate (exact dielectric Fresnel, `n` = 1.5, `k_t` = 0: only its
//! reflection is seen) with a clear glass ball on the right. Four panels, the camera 75°, 45°,
//! 20° and 7° above the plates: the aluminium mirrors the sky and wall in every view, the
//! black glass is black from overhead and becomes a mirror only toward grazing; each ball
//! sweeps the whole range of angles across its own surface.
//!
//! ```sh
//! cargo run --release --example conductor_dielectric -- --width 234 --out docs/images/conductor_dielectric.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{compose, finish, matte, panel};
use whitted::trace::{
    Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, SurfaceFresnel, TraceOptions,
    Triangle,
};
use whitted::Vec3;

/// Aluminium and glass from overhead to grazing.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default conductor_dielectric.png)
    #[argh(option, default = "String::from(\"conductor_dielectric.png\")")]
    out: String,
    /// width of each of the 2 x 2 panels; the height is 3/4 of it (default 400)
    #[argh(option, default = "400")]
    width: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
}

/// Aluminium's complex index of refraction, red, green, blue.
const AL_ETA: Vec3 = Vec3::new(1.657, 0.880, 0.521);
const AL_K: Vec3 = Vec3::new(9.224, 6.270, 4.837);

/// The horizontal square plate of half-size 1 centred at `c`, just above the floor.
fn plate(s: &mut OwnedScene, c: Vec3, m: u32) {
    let p = |dx: f32, dz: f32| c + Vec3::new(dx, 0.0, dz);
    let (a, b, cc, d) = (p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0));
    s.add_triangle(Triangle { a, b: d, c: cc }, m);
    s.add_triangle(Triangle { a, b: cc, c: b }, m);
}

fn scene() -> OwnedScene {
    let mut s = OwnedScene::default();
    let floor = s.add_material(matte(Vec3::splat(0.08), 0.9, 0.4));
    let mut wall = matte(Vec3::new(0.95, 0.75, 0.2), 0.9, 0.5);
    wall.checker = Checker {
        color: Vec3::new(0.15, 0.3, 0.8),
        scale: 1.0,
        u: Vec3::X,
        v: Vec3::Y,
    };
    let wall = s.add_material(wall);
    let aluminium = s.add_material(Material {
        k_s: 0.6,
        shininess: 200.0,
        ..Material::conductor(AL_ETA, AL_K)
    });
    let black_glass = s.add_material(Material {
        k_r: 1.0,
        k_t: 0.0,
        ior: 1.5,
        fresnel: SurfaceFresnel::Exact,
        ..Material::diffuse(Vec3::ZERO)
    });
    let clear_glass = s.add_material(Material {
        k_s: 0.6,
        shininess: 200.0,
        ..Material::glass(1.5)
    });
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    // A finite wall, 3 high, so that steep reflections see the sky.
    let corner = |x: f32, y: f32| Vec3::new(x, y, -6.0);
    let (a, b, c, d) = (
        corner(-14.0, 0.0),
        corner(14.0, 0.0),
        corner(14.0, 3.0),
        corner(-14.0, 3.0),
    );
    s.add_triangle(Triangle { a, b, c }, wall);
    s.add_triangle(Triangle { a, b: c, c: d }, wall);
    plate(&mut s, Vec3::new(-1.15, 0.01, 0.0), aluminium);
    plate(&mut s, Vec3::new(1.15, 0.01, 0.0), black_glass);
    for (x, m) in [(-1.15, aluminium), (1.15, clear_glass)] {
        s.add_sphere(
            Sphere {
                center: Vec3::new(x, 0.41, -0.45),
                radius: 0.4,
            },
            m,
        );
    }
    s.lights.push(Light {
        position: Vec3::new(-4.0, 8.0, 6.0),
        intensity: Vec3::splat(0.8),
    });
    s.ambient = Vec3::splat(0.2);
    s.background = common::gallery::sky();
    s.build();
    s
}

fn main() {
    let args: Args = argh::from_env();
    let (w, h) = (args.width, args.width * 3 / 4);
    let s = scene();
    let ps = s.scene().prepare().expect("valid scene");
    let opts = TraceOptions {
        max_depth: 10,
        ..TraceOptions::default()
    };
    let target = Vec3::new(0.0, 0.1, 0.0);
    let mut panels = Vec::new();
    for elevation in [75.0f32, 45.0, 20.0, 7.0] {
        let e = elevation.to_radians();
        let eye = target + Vec3::new(0.0, e.sin(), e.cos()) * 6.5;
        let camera = Camera::look_at(eye, target, Vec3::Y, 36.0, w as f32 / h as f32);
        // At a plate's centre the view makes angle `elevation` with the surface.
        let cos_i = e.sin();
        let al = whitted::fresnel_conductor(cos_i, AL_ETA, AL_K);
        let glass = whitted::fresnel_dielectric(cos_i, 1.0, 1.5);
        println!(
            "{elevation}° above the plates: aluminium reflects {:.3} {:.3} {:.3} (R G B), \
             glass {glass:.3}",
            al.x, al.y, al.z
        );
        panels.push(panel(
            &format!("{elevation}° above"),
            &ps,
            &camera,
            &opts,
            (w, h),
            args.ss,
        ));
    }
    let image = compose(
        &[vec![&panels[0], &panels[1]], vec![&panels[2], &panels[3]]],
        4,
    );
    finish("conductor_dielectric", &args.out, &image);
}
