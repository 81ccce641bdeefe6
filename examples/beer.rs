//! Beer's law: attenuation grows with distance, per colour channel. The seed:
//!
//! > Shallow water is clear (almost no attenuation). Deeper water attenuates all the red
//! > light and looks bluish-green. Even deeper water attenuates all the green light too, and
//! > looks blue. Eventually all the light attenuates, and the color ranges from blackish-blue
//! > to black
//!
//! and
//!
//! > The color of a transparent object is described by three independent attenuation
//! > coefficients, one for each color channel (i.e. c_R, c_G, c_B). Shadow rays are also
//! > attenuated
//!
//! Left: a pool seen from straight above, its white checkered floor sloping from 0.1 deep at
//! the left edge to 16 deep at the right, water of `c = (0.5, 0.2, 0.12)` per unit length: clear,
//! then bluish-green, blue, and black (the light travels down to the floor and back up, both
//! ways attenuated by `e^{-c·x}`). Right: four panes of the same blue glass
//! (`c = (2, 1, 0.15)`), 0.05, 0.2, 0.5 and 1.2 thick, lit from behind: the tint grows with
//! the thickness, and so does the colour of the attenuated shadow each casts toward the camera.
//!
//! ```sh
//! cargo run --release --example beer -- --width 234 --out docs/images/beer.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{add_box, compose, finish, matte, panel};
use whitted::trace::{
    Background, Camera, Checker, Light, Material, OwnedScene, Plane, TraceOptions,
};
use whitted::Vec3;

/// Water darkening with depth; glass panes tinting with thickness, and their shadows.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default beer.png)
    #[argh(option, default = "String::from(\"beer.png\")")]
    out: String,
    /// width of each panel; the height is 3/4 of it (default 400)
    #[argh(option, default = "400")]
    width: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
}

fn sky() -> Background {
    Background::gradient(
        Vec3::new(0.9, 0.93, 1.0),
        Vec3::new(0.3, 0.5, 0.95),
        Vec3::Y,
        0.6,
    )
}

/// Half-width of the pool's visible floor along x; it is `0.1` deep at `x = -POOL` and `16`
/// deep at `x = +POOL`.
const POOL: f32 = 14.0;

/// The pool: a water surface y = 0 over a sloping checkered floor.
fn pool() -> OwnedScene {
    let mut s = OwnedScene::default();
    let water = s.add_material(Material {
        absorption: Vec3::new(0.5, 0.2, 0.12),
        ..Material::glass(1.33)
    });
    let mut floor = matte(Vec3::splat(0.95), 0.9, 0.3);
    floor.checker = Checker {
        color: Vec3::splat(0.7),
        scale: 0.5,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        water,
    );
    // y = -(0.1 + slope·(x + POOL)): the plane slope·x + y = -(0.1 + slope·POOL).
    let slope = (16.0 - 0.1) / (2.0 * POOL);
    s.add_plane(
        Plane {
            normal: Vec3::new(slope, 1.0, 0.0),
            offset: -(0.1 + slope * POOL),
        },
        floor,
    );
    s.lights.push(Light {
        position: Vec3::new(20.0, 40.0, 10.0),
        intensity: Vec3::splat(0.9),
    });
    s.ambient = Vec3::splat(0.1);
    s.background = sky();
    s.build();
    s
}

/// Four panes of blue glass of increasing thickness standing on a white floor.
fn panes() -> OwnedScene {
    let mut s = OwnedScene::default();
    let mut floor = matte(Vec3::splat(0.92), 0.9, 0.4);
    floor.checker = Checker {
        color: Vec3::splat(0.8),
        scale: 1.0,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let glass = s.add_material(Material {
        absorption: Vec3::new(2.0, 1.0, 0.15),
        k_s: 0.6,
        shininess: 80.0,
        ..Material::glass(1.5)
    });
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    for (i, t) in [0.05f32, 0.2, 0.5, 1.2].into_iter().enumerate() {
        let x = -2.4 + 1.6 * i as f32;
        add_box(
            &mut s,
            Vec3::new(x - 0.55, 0.0, -t),
            Vec3::new(x + 0.55, 1.4, 0.0),
            glass,
        );
    }
    s.lights.push(Light {
        position: Vec3::new(1.0, 7.0, -6.0),
        intensity: Vec3::splat(0.85),
    });
    s.ambient = Vec3::splat(0.25);
    s.background = sky();
    s.build();
    s
}

fn main() {
    let args: Args = argh::from_env();
    let (w, h) = (args.width, args.width * 3 / 4);
    let aspect = w as f32 / h as f32;
    let opts = TraceOptions {
        max_depth: 10,
        ..TraceOptions::default()
    };
    let pool = pool();
    let ps = pool.scene().prepare().expect("valid scene");
    // Straight down, framing x in [-POOL, POOL].
    let height = 60.0;
    let vfov = 2.0 * (POOL / aspect / height).atan().to_degrees();
    let above = Camera::look_at(
        Vec3::new(0.0, height, 0.0),
        Vec3::ZERO,
        -Vec3::Z, // right = forward × up = (-Y) × (-Z) = +X: depth grows to the right
        vfov,
        aspect,
    );
    let left = panel("pool, 0.1 to 16 deep", &ps, &above, &opts, (w, h), args.ss);

    let panes = panes();
    let ps = panes.scene().prepare().expect("valid scene");
    let camera = Camera::look_at(
        Vec3::new(0.0, 3.0, 6.6),
        Vec3::new(0.0, 0.45, 0.3),
        Vec3::Y,
        44.0,
        aspect,
    );
    let right = panel(
        "glass panes 0.05, 0.2, 0.5, 1.2 thick",
        &ps,
        &camera,
        &opts,
        (w, h),
        args.ss,
    );
    let image = compose(&[vec![&left, &right]], 4);
    finish("beer", &args.out, &image);
}
