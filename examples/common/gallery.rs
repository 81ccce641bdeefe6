//! What the gallery examples share: side-by-side panels composed into one text-free image, a
//! per-pixel renderer (for images that are not plain radiance, such as a depth heat map), and
//! closed boxes of triangles for glass blocks and slabs.

use whitted::trace::{
    encode_srgb8, Background, Camera, Material, OwnedScene, PreparedScene, TraceOptions,
    TraceStats, Triangle,
};
use whitted::Vec3;

use super::{render, report, Rendered};

/// Linear colour of the gaps between panels (a neutral dark grey).
pub const GAP_COLOR: [f32; 3] = [0.02, 0.02, 0.02];

/// Renders one panel of a composite on all threads and prints its statistics under `name`:
/// `ss × ss` camera rays per pixel (pixel centres of an `ss`-times larger image) averaged by a
/// box filter, so that small gallery images are not aliased.
pub fn panel(
    name: &str,
    ps: &PreparedScene<'_>,
    camera: &Camera,
    opts: &TraceOptions,
    (width, height): (u32, u32),
    ss: u32,
) -> Rendered {
    let ss = ss.max(1);
    let big = render(ps, camera, opts, width * ss, height * ss);
    let r = downsample(&big, ss);
    report(name, &r);
    r
}

/// Averages `ss × ss` blocks of pixels.
pub fn downsample(big: &Rendered, ss: u32) -> Rendered {
    let (width, height) = (big.width / ss, big.height / ss);
    let mut rgb = vec![0.0f32; 3 * width as usize * height as usize];
    let scale = 1.0 / (ss * ss) as f32;
    for y in 0..height {
        for x in 0..width {
            let mut sum = Vec3::ZERO;
            for dy in 0..ss {
                for dx in 0..ss {
                    let i = 3 * ((y * ss + dy) * big.width + x * ss + dx) as usize;
                    sum += Vec3::from_slice(&big.rgb[i..i + 3]);
                }
            }
            let o = 3 * (y * width + x) as usize;
            rgb[o..o + 3].copy_from_slice(&(sum * scale).to_array());
        }
    }
    Rendered {
        width,
        height,
        rgb,
        stats: big.stats,
        seconds: big.seconds,
    }
}

/// Renders `f(x, y, stats)` for every pixel on rayon's threads with a progress bar; `f` returns
/// linear RGB and adds its rays into the `TraceStats` it is given (fresh for every pixel, then
/// merged), so it can also look at one pixel's ray tree.
pub fn render_pixels(
    width: u32,
    height: u32,
    f: impl Fn(u32, u32, &mut TraceStats) -> Vec3 + Sync,
) -> Rendered {
    super::render_by_rows(width, height, |y, row, total| {
        for (x, px) in row.chunks_exact_mut(3).enumerate() {
            let mut s = TraceStats::default();
            let c = f(x as u32, y, &mut s);
            px.copy_from_slice(&c.to_array());
            total.merge(&s);
        }
    })
}

/// Lays rows of panels out in one image: `gap` pixels of [`GAP_COLOR`] between and around the
/// panels, every row centred horizontally. Statistics are merged and times added.
pub fn compose(rows: &[Vec<&Rendered>], gap: u32) -> Rendered {
    let row_width = |row: &Vec<&Rendered>| row.iter().map(|p| p.width + gap).sum::<u32>() + gap;
    let width = rows.iter().map(row_width).max().unwrap_or(0);
    let height = rows
        .iter()
        .map(|row| row.iter().map(|p| p.height).max().unwrap_or(0) + gap)
        .sum::<u32>()
        + gap;
    let mut rgb: Vec<f32> = GAP_COLOR
        .iter()
        .copied()
        .cycle()
        .take(3 * width as usize * height as usize)
        .collect();
    let mut stats = TraceStats::default();
    let mut seconds = 0.0;
    let mut y0 = gap;
    for row in rows {
        let mut x0 = gap + (width - row_width(row)) / 2;
        for p in row {
            for y in 0..p.height {
                let src = 3 * (y * p.width) as usize;
                let dst = 3 * ((y0 + y) * width + x0) as usize;
                let n = 3 * p.width as usize;
                rgb[dst..dst + n].copy_from_slice(&p.rgb[src..src + n]);
            }
            stats.merge(&p.stats);
            seconds += p.seconds;
            x0 += p.width + gap;
        }
        y0 += row.iter().map(|p| p.height).max().unwrap_or(0) + gap;
    }
    Rendered {
        width,
        height,
        rgb,
        stats,
        seconds,
    }
}

/// Writes the composite as a PNG (best compression: gallery images are committed) and prints
/// its overall statistics and time.
pub fn finish(name: &str, out: &str, image: &Rendered) {
    save_png_compact(out, image);
    report(&format!("{name} (all panels)"), image);
    println!("wrote {out}");
}

/// Writes linear RGB as an 8-bit sRGB PNG with the encoder's best compression.
pub fn save_png_compact(path: &str, image: &Rendered) {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let mut bytes = vec![0u8; image.rgb.len()];
    encode_srgb8(&image.rgb, &mut bytes);
    let file = std::fs::File::create(path).unwrap_or_else(|e| panic!("create {path}: {e}"));
    PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        CompressionType::Best,
        FilterType::Adaptive,
    )
    .write_image(
        &bytes,
        image.width,
        image.height,
        image::ExtendedColorType::Rgb8,
    )
    .expect("write PNG");
}

/// Adds the closed box `[lo, hi]` as 12 triangles of material `m`, every normal pointing out
/// of the box (the trace tells entering from leaving a medium by the side of the normal).
pub fn add_box(s: &mut OwnedScene, lo: Vec3, hi: Vec3, m: u32) {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    // The six faces by corner indices (bit 0: x, bit 1: y, bit 2: z).
    let faces = [
        [0, 2, 6, 4],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 5, 7, 6],
    ];
    let faces: Vec<Vec<Vec3>> = faces.iter().map(|f| f.map(c).to_vec()).collect();
    add_convex(s, &faces, m);
}

/// Adds a closed convex solid given by its planar convex faces (vertices in order around each
/// face), fan-triangulated, every normal turned to point away from the solid's centroid.
pub fn add_convex(s: &mut OwnedScene, faces: &[Vec<Vec3>], m: u32) {
    let all: Vec<Vec3> = faces.iter().flatten().copied().collect();
    let centre = all.iter().copied().sum::<Vec3>() / all.len() as f32;
    for face in faces {
        for k in 1..face.len() - 1 {
            let (p, q, r) = (face[0], face[k], face[k + 1]);
            let outward = (p + q + r) / 3.0 - centre;
            let t = if (q - p).cross(r - p).dot(outward) >= 0.0 {
                Triangle { a: p, b: q, c: r }
            } else {
                Triangle { a: p, b: r, c: q }
            };
            s.add_triangle(t, m);
        }
    }
}

/// A diffuse material with the given `k_d`, `k_a`.
pub fn matte(color: Vec3, k_d: f32, k_a: f32) -> Material {
    Material {
        k_d,
        k_a,
        ..Material::diffuse(color)
    }
}

/// The gallery's daylight sky: a pale horizon under a blue zenith.
pub fn sky() -> Background {
    Background::gradient(
        Vec3::new(0.9, 0.93, 1.0),
        Vec3::new(0.25, 0.45, 0.95),
        Vec3::Y,
        0.6,
    )
}
