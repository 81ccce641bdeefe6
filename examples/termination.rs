//! Termination colours in a mist of bubbles, and the depth of the ray tree. The seed:
//!
//! > In some cases (mirrors, bubbles, etc.), there is little to no diffuse/ambient lighting
//! > and nearly 100% of the lighting is recursively sought after via reflected/transmitted
//! > rays. In those cases, any arbitrary values will show up as the final pixel color. This
//! > can look terrible, e.g. a black pixel in a mist of bubbles. One often struggles to choose
//! > realistic termination colors (common choices are the sky color, the background color,
//! > etc.)
//!
//! A mist of small clear glass bubbles (no diffuse, no ambient) over a checker floor under a
//! sky, traced with a low depth limit (3 by default). Top left: branches cut at the limit
//! return black (`Termination::Black`): black pixels all over the mist. Top right: they
//! return the sky seen along the untraced ray (`Termination::Background`). Bottom left: the
//! reference with depth 24, for judging which guess is closer. Bottom right: a heat map of the
//! depth each pixel's ray trees reached in the reference (the mean over its sub-pixel trees,
//! black 0, through purple, red and yellow, to white at 24), from a fresh `TraceStats` per
//! tree. The program prints each
//! guess's mean error against the reference and the histogram of depths.
//!
//! ```sh
//! cargo run --release --example termination -- --width 176 --out docs/images/termination.png
//! ```

mod common;

use argh::FromArgs;
use common::gallery::{compose, downsample, finish, matte, panel, render_pixels};
use common::Rendered;
use rand::{RngExt, SeedableRng};
use whitted::trace::{
    trace, Camera, Checker, Light, Material, OwnedScene, Plane, Sphere, Termination, TraceOptions,
};
use whitted::Vec3;

/// Black against sky termination in a mist of bubbles, and the ray-tree depth per pixel.
#[derive(FromArgs)]
struct Args {
    /// output PNG (default termination.png)
    #[argh(option, default = "String::from(\"termination.png\")")]
    out: String,
    /// width of each of the 2 x 2 panels; the height is 3/4 of it (default 400)
    #[argh(option, default = "400")]
    width: u32,
    /// rays per pixel along each axis (ss x ss box filter, default 2)
    #[argh(option, default = "2")]
    ss: u32,
    /// the low depth limit of the two top panels (default 3)
    #[argh(option, default = "3")]
    depth: u32,
    /// number of bubbles (default 120)
    #[argh(option, default = "120")]
    bubbles: usize,
    /// seed of the bubbles' placement (default 1)
    #[argh(option, default = "1")]
    seed: u64,
}

/// Depth limit of the reference and the top of the heat map's scale.
const REFERENCE_DEPTH: u32 = 24;

fn scene(bubbles: usize, seed: u64) -> OwnedScene {
    let mut s = OwnedScene::default();
    let mut floor = matte(Vec3::splat(0.85), 0.8, 0.4);
    floor.checker = Checker {
        color: Vec3::new(0.7, 0.2, 0.15),
        scale: 0.5,
        u: Vec3::X,
        v: Vec3::Z,
    };
    let floor = s.add_material(floor);
    let bubble = s.add_material(Material {
        k_s: 0.5,
        shininess: 150.0,
        ..Material::glass(1.5)
    });
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        floor,
    );
    // Non-overlapping bubbles in a box in front of the camera (rejection sampling).
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut placed: Vec<Sphere> = Vec::new();
    let mut tries = 0;
    while placed.len() < bubbles && tries < 100 * bubbles {
        tries += 1;
        let radius = rng.random_range(0.12..0.36);
        let center = Vec3::new(
            rng.random_range(-2.2..2.2),
            rng.random_range(0.3..2.6),
            rng.random_range(-3.0..1.2),
        );
        if placed
            .iter()
            .all(|p| p.center.distance(center) > p.radius + radius + 0.01)
        {
            placed.push(Sphere { center, radius });
        }
    }
    for b in placed {
        s.add_sphere(b, bubble);
    }
    s.lights.push(Light {
        position: Vec3::new(-4.0, 8.0, 5.0),
        intensity: Vec3::splat(0.8),
    });
    s.ambient = Vec3::splat(0.2);
    s.background = common::gallery::sky();
    s.build();
    s
}

/// A black–purple–red–yellow–white ramp of `t ∈ [0, 1]`, linear RGB.
fn heat(t: f32) -> Vec3 {
    const STOPS: [Vec3; 5] = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.25, 0.0, 0.45),
        Vec3::new(0.85, 0.05, 0.05),
        Vec3::new(1.0, 0.8, 0.0),
        Vec3::new(1.0, 1.0, 1.0),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (x as usize).min(STOPS.len() - 2);
    STOPS[i].lerp(STOPS[i + 1], x - i as f32)
}

/// Mean absolute difference per channel of two images of the same size.
fn mean_error(a: &Rendered, b: &Rendered) -> f32 {
    let sum: f32 = a.rgb.iter().zip(&b.rgb).map(|(x, y)| (x - y).abs()).sum();
    sum / a.rgb.len() as f32
}

fn main() {
    let args: Args = argh::from_env();
    let (w, h) = (args.width, args.width * 3 / 4);
    let s = scene(args.bubbles, args.seed);
    println!("{} bubbles", s.spheres.len());
    let ps = s.scene().prepare().expect("valid scene");
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.5, 4.8),
        Vec3::new(0.0, 1.2, -1.0),
        Vec3::Y,
        42.0,
        w as f32 / h as f32,
    );
    let low = |termination| TraceOptions {
        max_depth: args.depth,
        termination,
        ..TraceOptions::default()
    };
    let black = panel(
        &format!("depth {}, black termination", args.depth),
        &ps,
        &camera,
        &low(Termination::Black),
        (w, h),
        args.ss,
    );
    let sky = panel(
        &format!("depth {}, sky termination", args.depth),
        &ps,
        &camera,
        &low(Termination::Background),
        (w, h),
        args.ss,
    );
    let reference_opts = TraceOptions {
        max_depth: REFERENCE_DEPTH,
        ..TraceOptions::default()
    };
    let reference = panel(
        &format!("reference, depth {REFERENCE_DEPTH}"),
        &ps,
        &camera,
        &reference_opts,
        (w, h),
        args.ss,
    );
    // One tree per sub-pixel, each with a fresh TraceStats: its max_depth is that tree's depth.
    let (bw, bh) = (w * args.ss, h * args.ss);
    let depths = render_pixels(bw, bh, |x, y, stats| {
        let ray = camera.pixel_ray(x, y, bw, bh);
        trace(&ps, &ray, &reference_opts, stats).expect("trace");
        Vec3::splat(stats.max_depth as f32)
    });
    let mut histogram = vec![0u32; REFERENCE_DEPTH as usize + 1];
    for px in depths.rgb.chunks_exact(3) {
        histogram[px[0] as usize] += 1;
    }
    // The mean depth of each pixel's sub-pixel trees, through the ramp.
    let mut heat_map = downsample(&depths, args.ss);
    for px in heat_map.rgb.chunks_exact_mut(3) {
        px.copy_from_slice(&heat(px[0] / REFERENCE_DEPTH as f32).to_array());
    }
    common::report("ray-tree depth heat map", &heat_map);
    println!(
        "mean |error| against the reference: black {:.4}, sky {:.4}",
        mean_error(&black, &reference),
        mean_error(&sky, &reference)
    );
    let hist: Vec<String> = histogram
        .iter()
        .enumerate()
        .filter(|(_, &n)| n > 0)
        .map(|(d, n)| format!("{d}:{n}"))
        .collect();
    println!("pixels by ray-tree depth: {}", hist.join(" "));
    let image = compose(&[vec![&black, &sky], vec![&reference, &heat_map]], 4);
    finish("termination", &args.out, &image);
}
