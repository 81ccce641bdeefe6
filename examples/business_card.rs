//! The business-card ray tracer (the seed's "Code Simplicity" example) rebuilt on whitted's
//! kernel: `cargo run --release --example business_card -- --spp 64 --out card.png`.
//!
//! Same camera, thin lens, jittered light, checker floor, mirror spheres with the highlight and
//! sky as the original, and its display transform (`⌊13 + 3.5·Σ samples⌋`, linear bytes).
//! `--compare FILE` (a PNG or the original's PPM) prints the mean absolute difference and the
//! PSNR between this render and that image.

mod common;

use argh::FromArgs;
use whitted::scenes::{business_card, BUSINESS_CARD_EXPOSURE, BUSINESS_CARD_SPP};
use whitted::trace::{encode_linear8, Sampling};

/// Renders the business card with whitted.
#[derive(FromArgs)]
struct Args {
    /// samples per pixel (the original: 64)
    #[argh(option, default = "BUSINESS_CARD_SPP")]
    spp: u32,
    /// image size, N or WxH (the original: 512)
    #[argh(option, default = "String::from(\"512\")")]
    size: String,
    /// worker threads (0: all cores)
    #[argh(option, default = "0")]
    threads: usize,
    /// seed of the pixel sample streams
    #[argh(option, default = "1")]
    seed: u64,
    /// output PNG
    #[argh(option, default = "String::from(\"card.png\")")]
    out: String,
    /// an image of the same size (PNG or PPM) to compare against
    #[argh(option)]
    compare: Option<String>,
}

fn parse_size(s: &str) -> (u32, u32) {
    let (w, h) = s.split_once('x').unwrap_or((s, s));
    (
        w.parse().expect("--size N or WxH"),
        h.parse().expect("--size N or WxH"),
    )
}

/// Mean absolute and mean signed difference `a − b` (in byte units, over all channels) and
/// PSNR (dB, peak 255).
fn difference(a: &[u8], b: &[u8]) -> (f64, f64, f64) {
    let n = a.len() as f64;
    let (mut abs, mut sum, mut sq) = (0.0f64, 0.0f64, 0.0f64);
    for (&x, &y) in a.iter().zip(b) {
        let d = x as f64 - y as f64;
        abs += d.abs();
        sum += d;
        sq += d * d;
    }
    (
        abs / n,
        sum / n,
        10.0 * (255.0f64 * 255.0 / (sq / n)).log10(),
    )
}

/// Writes 8-bit RGB bytes as a PNG with the encoder's best compression.
fn save_png_best(path: &str, bytes: &[u8], width: u32, height: u32) {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let file = std::fs::File::create(path).unwrap_or_else(|e| panic!("create {path}: {e}"));
    PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        CompressionType::Best,
        FilterType::Adaptive,
    )
    .write_image(bytes, width, height, image::ExtendedColorType::Rgb8)
    .expect("write PNG");
}

fn main() {
    let args: Args = argh::from_env();
    if args.threads > 0 {
        rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads)
            .build_global()
            .expect("thread pool");
    }
    let (width, height) = parse_size(&args.size);
    let card = business_card(width, height);
    let ps = card.demo.scene.scene().prepare().expect("valid scene");
    let sampling = Sampling {
        samples_per_pixel: args.spp,
        seed: args.seed,
    };
    let r = common::render_sampled(&ps, &card.lens, &card.demo.options, sampling, width, height);
    // The original's exposure at its 64 samples, whatever --spp is: more samples, less noise.
    let (gain, offset) = BUSINESS_CARD_EXPOSURE;
    let mut bytes = vec![0u8; r.rgb.len()];
    encode_linear8(&r.rgb, gain, offset, &mut bytes);
    save_png_best(&args.out, &bytes, width, height);
    common::report("business_card", &r);
    println!("  {} samples per pixel, seed {}", args.spp, args.seed);
    println!("wrote {}", args.out);
    if let Some(path) = args.compare {
        let other = image::open(&path).expect("read --compare image").to_rgb8();
        assert_eq!(
            other.dimensions(),
            (width, height),
            "--compare image has another size"
        );
        let (mad, bias, psnr) = difference(&bytes, other.as_raw());
        println!(
            "compared with {path}: mean |difference| {mad:.3}, mean difference {bias:+.3} \
             (of 255), PSNR {psnr:.2} dB"
        );
    }
}
