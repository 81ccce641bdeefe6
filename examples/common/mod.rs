//! What every example shares: a parallel renderer with a progress bar, PNG output and a report
//! of the ray statistics.
#![allow(dead_code)]

pub mod gallery;
pub mod mesh;

use std::time::Instant;

use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use whitted::trace::{encode_srgb8, render_rows, Camera, PreparedScene, TraceOptions, TraceStats};

/// A finished image: linear RGB floats, statistics and wall time.
pub struct Rendered {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<f32>,
    pub stats: TraceStats,
    pub seconds: f64,
}

/// Renders the image row by row on all of rayon's threads with a progress bar on stderr:
/// `row(y, rgb, stats)` fills one row of linear RGB and adds its rays into `stats`.
pub fn render_by_rows(
    width: u32,
    height: u32,
    row: impl Fn(u32, &mut [f32], &mut TraceStats) + Sync,
) -> Rendered {
    let start = Instant::now();
    let bar = ProgressBar::new(height as u64).with_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} rows, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message("rendering");
    let mut rgb = vec![0.0f32; 3 * width as usize * height as usize];
    let stats = rgb
        .par_chunks_mut(3 * width as usize)
        .enumerate()
        .progress_with(bar.clone())
        .map(|(y, px)| {
            let mut s = TraceStats::default();
            row(y as u32, px, &mut s);
            s
        })
        .reduce(TraceStats::default, |mut a, b| {
            a.merge(&b);
            a
        });
    bar.finish_and_clear();
    Rendered {
        width,
        height,
        rgb,
        stats,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Renders the image through a pinhole camera, one ray per pixel centre.
pub fn render(
    ps: &PreparedScene<'_>,
    camera: &Camera,
    opts: &TraceOptions,
    width: u32,
    height: u32,
) -> Rendered {
    render_by_rows(width, height, |y, px, s| {
        render_rows(ps, camera, opts, width, height, y, y + 1, px, s).expect("render");
    })
}

/// Writes linear RGB floats as an 8-bit sRGB PNG.
pub fn save_png(path: &str, width: u32, height: u32, rgb: &[f32]) {
    let mut bytes = vec![0u8; rgb.len()];
    encode_srgb8(rgb, &mut bytes);
    image::save_buffer(path, &bytes, width, height, image::ExtendedColorType::Rgb8)
        .expect("write PNG");
}

/// Prints the statistics and throughput of a render.
pub fn report(name: &str, r: &Rendered) {
    let s = &r.stats;
    println!(
        "{name}: {}x{} in {:.3} s on {} threads",
        r.width,
        r.height,
        r.seconds,
        rayon::current_num_threads()
    );
    println!(
        "  rays: {} camera, {} shadow, {} reflection, {} transmission; {:.2} Mrays/s",
        s.camera_rays,
        s.shadow_rays,
        s.reflection_rays,
        s.transmission_rays,
        s.total_rays() as f64 / r.seconds / 1e6
    );
    println!(
        "  tree: max depth {}, {} cut by depth, {} cut by weight, {} media overflows",
        s.max_depth, s.depth_cutoffs, s.weight_cutoffs, s.media_overflows
    );
}

/// Renders `sampling.samples_per_pixel` rays per pixel through a thin lens, row by row on all
/// of rayon's threads, showing progress on stderr (pixel streams are seeded per pixel, so the
/// image does not depend on the thread count).
pub fn render_sampled(
    ps: &PreparedScene<'_>,
    lens: &whitted::trace::ThinLens,
    opts: &TraceOptions,
    sampling: whitted::trace::Sampling,
    width: u32,
    height: u32,
) -> Rendered {
    render_by_rows(width, height, |y, px, st| {
        whitted::trace::render_rows_sampled(
            ps,
            lens,
            opts,
            sampling,
            width,
            height,
            y,
            y + 1,
            px,
            st,
        )
        .expect("render");
    })
}
