//! Traces any OBJ mesh (optionally `.obj.zst`) with a glass and a mirror sphere in view and
//! reports rays/s by kind:
//!
//! ```sh
//! cargo run --release --example mesh -- ../shared/meshes/kitchen.obj.zst --out kitchen.png
//! ```
//! Without `--eye/--target` the camera frames the mesh's bounds.

mod common;

use argh::FromArgs;
use whitted::bvh::BuildQuality;
use whitted::trace::{Background, Light, Material, OwnedScene, Sphere, TraceOptions};
use whitted::Vec3;

/// Trace an OBJ mesh with glass and mirror spheres.
#[derive(FromArgs)]
struct Args {
    /// OBJ file (.obj or .obj.zst)
    #[argh(positional)]
    mesh: String,
    /// output PNG (default mesh.png)
    #[argh(option, default = "String::from(\"mesh.png\")")]
    out: String,
    /// image width (default 640)
    #[argh(option, default = "640")]
    width: u32,
    /// image height (default 480)
    #[argh(option, default = "480")]
    height: u32,
    /// camera position "x,y,z"
    #[argh(option)]
    eye: Option<String>,
    /// camera target "x,y,z"
    #[argh(option)]
    target: Option<String>,
    /// trace the binary BVH only (default: the 8-wide BVH, triangles tested four at a time)
    #[argh(switch)]
    binary: bool,
    /// build the BVH with spatial splits (`BuildQuality::Spatial`; default `Medium`)
    #[argh(switch)]
    spatial: bool,
}

fn vec3(s: &str) -> Vec3 {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse().expect("number"))
        .collect();
    Vec3::new(v[0], v[1], v[2])
}

fn main() {
    let args: Args = argh::from_env();
    let t0 = std::time::Instant::now();
    let tris = common::mesh::load_obj(&args.mesh);
    let (lo, hi) = common::mesh::bounds(&tris);
    println!(
        "{}: {} triangles, bounds {lo} .. {hi}, loaded in {:.2} s",
        args.mesh,
        tris.len(),
        t0.elapsed().as_secs_f64()
    );
    let centre = (lo + hi) * 0.5;
    let extent = (hi - lo).max_element();
    let eye = args
        .eye
        .as_deref()
        .map_or(centre + Vec3::new(0.35, 0.25, 0.9) * extent, vec3);
    let target = args.target.as_deref().map_or(centre, vec3);

    let mut s = OwnedScene::default();
    s.quality = if args.spatial {
        BuildQuality::Spatial
    } else {
        BuildQuality::Medium
    };
    s.wide_bvh = !args.binary;
    let wall = s.add_material(Material {
        k_a: 0.4,
        ..Material::diffuse(Vec3::new(0.8, 0.78, 0.72))
    });
    let glass = s.add_material(Material {
        k_s: 0.6,
        shininess: 80.0,
        ..Material::glass(1.5)
    });
    let mirror = s.add_material(Material {
        color: Vec3::splat(0.9),
        ..Material::mirror(0.85)
    });
    for t in &tris {
        s.add_triangle(*t, wall);
    }
    // The spheres sit in front of the camera, side by side.
    let radius = 0.04 * extent;
    let mid = eye + (target - eye).normalize_or_zero() * (0.25 * extent);
    let side = (target - eye).cross(Vec3::Y).normalize_or_zero() * (1.2 * radius);
    s.add_sphere(
        Sphere {
            center: mid - side,
            radius,
        },
        glass,
    );
    s.add_sphere(
        Sphere {
            center: mid + side,
            radius,
        },
        mirror,
    );
    s.lights.push(Light {
        position: lo + (hi - lo) * Vec3::new(0.5, 0.85, 0.5),
        intensity: Vec3::splat(0.7),
    });
    s.lights.push(Light {
        position: eye + Vec3::Y * (0.05 * extent),
        intensity: Vec3::splat(0.3),
    });
    s.ambient = Vec3::splat(0.15);
    s.background = Background::gradient(Vec3::splat(0.8), Vec3::new(0.3, 0.5, 0.9), Vec3::Y, 1.0);
    let t1 = std::time::Instant::now();
    s.build();
    println!(
        "BVH built in {:.2} s ({})",
        t1.elapsed().as_secs_f64(),
        if s.wide_bvh {
            "binary and 8-wide"
        } else {
            "binary"
        }
    );

    let ps = s.scene().prepare().expect("valid scene");
    let camera = whitted::trace::Camera::look_at(
        eye,
        target,
        Vec3::Y,
        60.0,
        args.width as f32 / args.height as f32,
    );
    let r = common::render(
        &ps,
        &camera,
        &TraceOptions::default(),
        args.width,
        args.height,
    );
    common::save_png(&args.out, r.width, r.height, &r.rgb);
    common::report("mesh", &r);
    println!("wrote {}", args.out);
}
