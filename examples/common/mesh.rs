//! Loading triangle meshes from Wavefront OBJ files, optionally zstd-compressed (`.obj.zst`).

use std::fs::File;
use std::io::{BufReader, Read};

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
