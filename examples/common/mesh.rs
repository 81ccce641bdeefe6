//! Loading triangle meshes from Wavefront OBJ files, optionally zstd-compressed (`.obj.zst`).

use std::fs::File;
use std::io::{BufReader, Read};

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use whitted::trace::Triangle;
use whitted::Vec3;

/// The triangles of every model in the OBJ file at `path` (`.zst` is decompressed first).
pub fn load_obj(path: &str) -> Vec<Triangle> {
    let file = File::open(path).unwrap_or_else(|e| panic!("open {path}: {e}"));
    let mut text = Vec::new();
    if path.ends_with(".zst") {
        zstd::stream::read::Decoder::new(file)
            .and_then(|mut d| d.read_to_end(&mut text))
            .expect("zstd");
    } else {
        BufReader::new(file).read_to_end(&mut text).expect("read");
    }
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut text.as_slice(), &opts, |_| Ok(Default::default()))
        .expect("parse OBJ");
    let mut tris = Vec::new();
    for m in models {
        let p = &m.mesh.positions;
        let v = |i: u32| {
            let i = 3 * i as usize;
            Vec3::new(p[i], p[i + 1], p[i + 2])
        };
        for f in m.mesh.indices.chunks_exact(3) {
            tris.push(Triangle {
                a: v(f[0]),
                b: v(f[1]),
                c: v(f[2]),
            });
        }
    }
    tris
}

/// Axis-aligned bounds of the triangles.
pub fn bounds(tris: &[Triangle]) -> (Vec3, Vec3) {
    tris.iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t.a).min(t.b).min(t.c), hi.max(t.a).max(t.b).max(t.c))
        })
}

/// The seed of [`procedural_mesh`].
const PROCEDURAL_SEED: u64 = 0x5eed_2024;

/// A procedural scene of about 100k triangles: a rolling height field (51,200 triangles)
/// with 48 bumpy spheres of 1,024 triangles each scattered over it. Same triangles on every
/// machine (fixed seed).
pub fn procedural_mesh() -> Vec<Triangle> {
    let mut rng = Pcg32::seed_from_u64(PROCEDURAL_SEED);
    let mut tris = Vec::with_capacity(101_000);
    let n = 160;
    let size = 20.0;
    let height =
        |x: f32, z: f32| 0.6 * (0.7 * x).sin() * (0.5 * z).cos() + 0.15 * (2.3 * x + z).sin();
    let grid = |i: usize, j: usize| {
        let x = -size * 0.5 + size * i as f32 / n as f32;
        let z = -size * 0.5 + size * j as f32 / n as f32;
        Vec3::new(x, height(x, z), z)
    };
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (
                grid(i, j),
                grid(i + 1, j),
                grid(i + 1, j + 1),
                grid(i, j + 1),
            );
            tris.push(Triangle { a, b: c, c: b });
            tris.push(Triangle { a, b: d, c });
        }
    }
    let (rings, segments) = (16, 32);
    for _ in 0..48 {
        let cx = (rng.random::<f32>() - 0.5) * size * 0.8;
        let cz = (rng.random::<f32>() - 0.5) * size * 0.8;
        let radius = 0.4 + 1.1 * rng.random::<f32>();
        let centre = Vec3::new(cx, height(cx, cz) + radius * 0.8, cz);
        let bump = rng.random::<f32>() * 6.0;
        let point = |ring: usize, seg: usize| {
            let theta = core::f32::consts::PI * ring as f32 / rings as f32;
            let phi = core::f32::consts::TAU * seg as f32 / segments as f32;
            let r = radius * (1.0 + 0.08 * (bump + 5.0 * theta).sin() * (3.0 * phi).cos());
            centre
                + r * Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                )
        };
        for ring in 0..rings {
            for seg in 0..segments {
                let (a, b) = (point(ring, seg), point(ring + 1, seg));
                let (c, d) = (point(ring + 1, seg + 1), point(ring, seg + 1));
                tris.push(Triangle { a, b, c });
                tris.push(Triangle { a, b: c, c: d });
            }
        }
    }
    // The poles of the spheres give zero-area triangles: leave them out.
    tris.retain(|t| (t.b - t.a).cross(t.c - t.a) != Vec3::ZERO);
    tris
}
