//! Traversal speed of whitted against obvhs's own `Bvh2` and `CwBvh` traversals and Embree 3
//! (default, `RTC_SCENE_FLAG_ROBUST`, and its 8-ray packets), all on the same rays, with the
//! nearest hits cross-checked before anything is timed.
//!
//! ```sh
//! cargo run --release -p whitted-bench --features embree -- \
//!     --mesh ../shared/meshes/kitchen.obj.zst --threads 2 --json run.json
//! ```
//! Without `--mesh` it generates a procedural mesh of about 100k triangles.

mod contenders;
#[cfg(feature = "embree")]
mod embree;
#[path = "../../examples/common/mesh.rs"]
mod mesh;
mod rays;

use std::time::{Duration, Instant};

use argh::FromArgs;
use contenders::{Contender, Nearest, ObvhsBvh2, ObvhsCwBvh, Whitted, WhittedWide};
use rayon::prelude::*;
use serde::Serialize;
use whitted::bvh::{build_bvh, build_bvh4, build_bvh8, BuildQuality, OwnedWideBvh, WideBuilder};
use whitted::trace::Triangle;
use whitted::Ray;

/// Traversal benchmark: whitted vs obvhs (Bvh2, CwBvh) vs Embree 3 on the same rays.
#[derive(FromArgs)]
struct Args {
    /// OBJ mesh (.obj or .obj.zst); repeat for several; none = procedural ~100k triangles
    #[argh(option)]
    mesh: Vec<String>,
    /// threads of the "all threads" runs (default: all available cores)
    #[argh(option)]
    threads: Option<usize>,
    /// image width of the primary rays (default 1280)
    #[argh(option, default = "1280")]
    width: u32,
    /// image height of the primary rays (default 720)
    #[argh(option, default = "720")]
    height: u32,
    /// timed repetitions, the fastest counts (default 3)
    #[argh(option, default = "3")]
    reps: u32,
    /// write the rows as a JSON array to this file
    #[argh(option)]
    json: Option<String>,
    /// exit with status 1 if a contender disagrees with whitted on more than this fraction of
    /// a ray set (default: never)
    #[argh(option)]
    max_mismatch_rate: Option<f64>,
    /// time the single-thread runs by the thread's CPU time instead of wall time (steadier on
    /// a machine busy with other work)
    #[argh(switch)]
    cpu_time: bool,
    /// also time whitted's binary traversal over obvhs's Bvh2 (contender `whitted-bvh2`)
    #[argh(switch)]
    with_bvh2: bool,
    /// also time whitted's 8-wide contenders with closest hits and occlusion ray by ray
    /// instead of in packets (`whitted-1ray`, `whitted-mt-1ray`)
    #[argh(switch)]
    with_1ray: bool,
    /// also time whitted's 8-wide walk over a spatial-split build (`BuildQuality::Spatial`,
    /// contender `whitted-spatial`, shadow rays in packets)
    #[argh(switch)]
    with_spatial: bool,
    /// time only these contenders (repeatable; default: all); whitted always runs first, as
    /// the reference of the mismatch counts
    #[argh(option)]
    only: Vec<String>,
    /// run only these ray sets (`primary`, `shadow`, `diffuse`; repeatable; default: all)
    #[argh(option)]
    rays: Vec<String>,
    /// build quality of whitted's and obvhs's trees: `very-fast`, `fast`, `medium`, `slow` or
    /// `very-slow` (obvhs's presets; default `very-slow`), or `spatial` (whitted's
    /// spatial-split build; obvhs's own trees then use `very-slow`)
    #[argh(option, default = "BuildQuality::VerySlow", from_str_fn(parse_quality))]
    quality: BuildQuality,
}

/// The names of `--quality`, with the name of the binary build each gives.
const QUALITIES: [(&str, BuildQuality, &str); 6] = [
    (
        "very-fast",
        BuildQuality::VeryFast,
        "obvhs PLOC very_fast_build",
    ),
    ("fast", BuildQuality::Fast, "obvhs PLOC fast_build"),
    ("medium", BuildQuality::Medium, "obvhs PLOC medium_build"),
    ("slow", BuildQuality::Slow, "obvhs PLOC slow_build"),
    (
        "very-slow",
        BuildQuality::VerySlow,
        "obvhs PLOC very_slow_build",
    ),
    (
        "spatial",
        BuildQuality::Spatial,
        "whitted's spatial splits (split build on all cores) with very_slow_build's reinsertion and collapse",
    ),
];

fn parse_quality(s: &str) -> Result<BuildQuality, String> {
    QUALITIES
        .iter()
        .find(|(name, ..)| *name == s)
        .map(|&(_, q, _)| q)
        .ok_or_else(|| {
            let names: Vec<&str> = QUALITIES.iter().map(|&(name, ..)| name).collect();
            format!("unknown quality `{s}` ({})", names.join(", "))
        })
}

/// The name of the binary build of `q`.
fn preset_name(q: BuildQuality) -> &'static str {
    QUALITIES
        .iter()
        .find(|&&(_, x, _)| x == q)
        .map_or("?", |&(.., name)| name)
}

/// One row of `--json`.
#[derive(Serialize, Clone)]
struct Row {
    mesh: String,
    rays: &'static str,
    contender: &'static str,
    threads: usize,
    mrays_per_s: f64,
    mismatches: usize,
    /// Size of the ray set (not written: the JSON keys are fixed).
    #[serde(skip)]
    ray_count: usize,
}

/// What a ray set asks for.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Primary,
    Shadow,
    Diffuse,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Primary => "primary",
            Kind::Shadow => "shadow",
            Kind::Diffuse => "diffuse",
        }
    }
}

/// The answers of one contender to one ray set.
#[derive(Clone, PartialEq)]
enum Answers {
    Nearest(Vec<Nearest>),
    Occluded(Vec<bool>),
}

/// Relative tolerance on `t` under which two different triangle ids still count as the same
/// nearest hit (a ray through a shared edge or vertex).
const T_TOLERANCE: f32 = 1e-4;

/// Rays on which `a` and `b` disagree: hit vs miss, or different triangles at different `t`.
fn mismatches(a: &Answers, b: &Answers) -> usize {
    match (a, b) {
        (Answers::Nearest(a), Answers::Nearest(b)) => a
            .iter()
            .zip(b)
            .filter(|(x, y)| {
                let (hx, hy) = (x.prim != u32::MAX, y.prim != u32::MAX);
                if hx != hy {
                    return true;
                }
                hx && x.prim != y.prim && (x.t - y.t).abs() > T_TOLERANCE * x.t.abs().max(y.t.abs())
            })
            .count(),
        (Answers::Occluded(a), Answers::Occluded(b)) => {
            a.iter().zip(b).filter(|(x, y)| x != y).count()
        }
        _ => usize::MAX,
    }
}

/// Rays per batch handed to one rayon task.
const CHUNK: usize = 256;

/// CPU time consumed so far by the calling thread.
fn thread_cpu_time() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// Traces `rays` once with `c` on `threads` threads (1: this thread, else `pool`). Returns the
/// wall time, the calling thread's CPU time, and the answers.
fn run(
    c: &dyn Contender,
    kind: Kind,
    rays: &[Ray],
    pool: Option<&rayon::ThreadPool>,
) -> (Duration, Duration, Answers) {
    let start;
    let cpu_start;
    let answers = match kind {
        Kind::Shadow => {
            let mut out = vec![false; rays.len()];
            cpu_start = thread_cpu_time();
            start = Instant::now();
            match pool {
                None => c.occluded(rays, &mut out),
                Some(p) => p.install(|| {
                    rays.par_chunks(CHUNK)
                        .zip(out.par_chunks_mut(CHUNK))
                        .for_each(|(r, o)| {
                            c.thread_setup();
                            c.occluded(r, o)
                        })
                }),
            }
            Answers::Occluded(out)
        }
        _ => {
            let mut out = vec![Nearest::MISS; rays.len()];
            let coherent = kind == Kind::Primary;
            cpu_start = thread_cpu_time();
            start = Instant::now();
            match pool {
                None => c.closest(rays, &mut out, coherent),
                Some(p) => p.install(|| {
                    rays.par_chunks(CHUNK)
                        .zip(out.par_chunks_mut(CHUNK))
                        .for_each(|(r, o)| {
                            c.thread_setup();
                            c.closest(r, o, coherent)
                        })
                }),
            }
            Answers::Nearest(out)
        }
    };
    (start.elapsed(), thread_cpu_time() - cpu_start, answers)
}

/// The host's steal time and the time the CPUs ran or were stolen so far, in clock ticks
/// summed over every CPU (`/proc/stat`'s `cpu` line; idle and I/O-wait time left out, so
/// that an idle CPU does not dilute it); `None` where there is no such file. Steal is time a
/// virtual CPU was ready but the hypervisor ran someone else: more than a few percent during
/// a run means the cores are shared with other guests (docs/performance.md, phase 24).
fn host_ticks() -> Option<(u64, u64)> {
    parse_host_ticks(&std::fs::read_to_string("/proc/stat").ok()?)
}

/// [`host_ticks`] from the text of `/proc/stat`.
fn parse_host_ticks(stat: &str) -> Option<(u64, u64)> {
    let line = stat.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().ok())
        .collect::<Option<_>>()?;
    // user nice system idle iowait irq softirq steal (guest time is inside user and nice)
    let [user, nice, system, _idle, _iowait, irq, softirq, steal] = *ticks.get(..8)? else {
        return None;
    };
    Some((steal, user + nice + system + irq + softirq + steal))
}

/// Steal time between two [`host_ticks`] readings, in percent of the time the CPUs ran or
/// were stolen; `None` over fewer than 100 ticks (one CPU-second at the usual 100 Hz), too
/// few to mean anything.
fn steal_percent(before: Option<(u64, u64)>, after: Option<(u64, u64)>) -> Option<f64> {
    let ((s0, t0), (s1, t1)) = (before?, after?);
    let total = t1.checked_sub(t0).filter(|&t| t >= 100)?;
    Some(100.0 * s1.saturating_sub(s0) as f64 / total as f64)
}

/// Per contender: best single-thread time, best all-threads time, single-thread answers,
/// and whether the all-threads answers equal the single-thread ones.
struct Timing {
    best_1: Duration,
    best_n: Duration,
    answers: Answers,
    mt_differs: usize,
}

/// Times every contender on `rays`, repetitions interleaved (a busy machine slows all alike).
fn time_all(
    contenders: &[&dyn Contender],
    kind: Kind,
    rays: &[Ray],
    threads: usize,
    reps: u32,
    cpu_time: bool,
) -> Vec<Timing> {
    let mut timings: Vec<Option<Timing>> = contenders.iter().map(|_| None).collect();
    for _ in 0..reps.max(1) {
        for (c, slot) in contenders.iter().zip(&mut timings) {
            // Single thread: a fresh thread, so one contender's thread setup (Embree's FTZ/DAZ)
            // never reaches another's arithmetic.
            let (wall, cpu, a1) = std::thread::scope(|s| {
                s.spawn(|| {
                    c.thread_setup();
                    run(*c, kind, rays, None)
                })
                .join()
                .expect("single-thread run")
            });
            let d1 = if cpu_time { cpu } else { wall };
            let (dn, an) = if threads > 1 {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("thread pool");
                let (wall, _, an) = run(*c, kind, rays, Some(&pool));
                (wall, an)
            } else {
                (d1, a1.clone())
            };
            match slot {
                None => {
                    *slot = Some(Timing {
                        best_1: d1,
                        best_n: dn,
                        mt_differs: mismatches(&a1, &an),
                        answers: a1,
                    })
                }
                Some(t) => {
                    t.best_1 = t.best_1.min(d1);
                    t.best_n = t.best_n.min(dn);
                }
            }
        }
    }
    timings.into_iter().flatten().collect()
}

fn mrays(n: usize, d: Duration) -> f64 {
    n as f64 / d.as_secs_f64().max(1e-9) / 1e6
}

/// Benchmarks one mesh, prints its Markdown tables, returns its JSON rows.
fn bench_mesh(name: &str, tris: &[Triangle], args: &Args, threads: usize) -> Vec<Row> {
    let (lo, hi) = mesh::bounds(tris);
    println!("\n### {name}: {} triangles\n", tris.len());

    let start = Instant::now();
    let triangles: Vec<[whitted::Vec3; 3]> = tris.iter().map(|t| [t.a, t.b, t.c]).collect();
    let owned = build_bvh(&triangles, &[], args.quality);
    let whitted_build = start.elapsed();
    let bvh = owned.as_bvh();
    bvh.validate(tris.len())
        .expect("whitted accepts obvhs's BVH");

    let start = Instant::now();
    let obvhs_tris: Vec<obvhs::triangle::Triangle> =
        contenders::obvhs_triangles(tris, &(0..tris.len() as u32).collect::<Vec<_>>());
    let cwbvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
        &obvhs_tris,
        args.quality.params(),
        &mut Duration::default(),
    );
    let cw_build = start.elapsed();

    // whitted's own 8- and 4-wide BVHs: the same binary build (binary leaves of at most 4),
    // then the host-side collapse; the time counts both.
    let (owned4, blocks, build4) = build_wide(&triangles, build_bvh4, args.quality);
    let whitted4 = WhittedWide {
        bvh: owned4
            .as_wide()
            .validated(triangles.len())
            .expect("the wide conversion is valid"),
        blocks: &blocks,
        fast: false,
        packets: false,
        spatial: false,
    };
    let bvh4_bytes = owned4.memory_bytes();
    let (owned8, blocks8, build8) = build_wide(&triangles, build_bvh8, args.quality);
    let whitted8 = WhittedWide {
        bvh: owned8
            .as_wide()
            .validated(triangles.len())
            .expect("the wide conversion is valid"),
        blocks: &blocks8,
        fast: false,
        packets: true,
        spatial: false,
    };
    // The same walk over a spatial-split build, if asked for.
    let spatial8 = args
        .with_spatial
        .then(|| build_wide(&triangles, build_bvh8, BuildQuality::Spatial));
    let whitted8_spatial = spatial8.as_ref().map(|(owned, blocks, _)| WhittedWide {
        bvh: owned
            .as_wide()
            .validated(triangles.len())
            .expect("the wide conversion is valid"),
        blocks,
        spatial: true,
        ..whitted8
    });
    // The same tree and blocks, Möller–Trumbore triangles (the fast side of TriangleTest).
    let whitted8_mt = WhittedWide {
        fast: true,
        ..whitted8
    };
    // Both again ray by ray: what packets gain.
    let whitted8_1ray = WhittedWide {
        packets: false,
        ..whitted8
    };
    let whitted8_mt_1ray = WhittedWide {
        packets: false,
        ..whitted8_mt
    };
    let whitted = Whitted { bvh, tris };
    let obvhs2 = ObvhsBvh2 {
        bvh: &owned.bvh2,
        tris: contenders::obvhs_triangles(tris, &owned.bvh2.primitive_indices),
    };
    let obvhs_cw = ObvhsCwBvh {
        tris: contenders::obvhs_triangles(tris, &cwbvh.primitive_indices),
        bvh: cwbvh,
    };
    let bvh2_bytes = owned.bvh2.nodes.len() * 48 + owned.bvh2.primitive_indices.len() * 4;
    let cw_bytes = obvhs_cw.bvh.nodes.len() * core::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>()
        + obvhs_cw.bvh.primitive_indices.len() * 4;
    let per_tri = |b: usize| b as f64 / tris.len().max(1) as f64;

    println!("| contender | BVH | build (ms) | BVH bytes / triangle |");
    println!("|---|---|---:|---:|");
    println!(
        "| whitted | whitted Bvh8 ({} nodes, {:.0} % of block lanes used) from {} with leaves <= 4, Triangle4 blocks (copies of the vertices, with their normals) | {:.1} | {:.1} |",
        owned8.nodes.len(),
        100.0 * owned8.lane_fill(),
        preset_name(args.quality),
        build8.as_secs_f64() * 1e3,
        per_tri(owned8.memory_bytes())
    );
    println!(
        "| whitted-mt | whitted's Bvh8 and Triangle4 blocks, Möller–Trumbore tests (closest_triangle_fast_with) | {:.1} | {:.1} |",
        build8.as_secs_f64() * 1e3,
        per_tri(owned8.memory_bytes())
    );
    if let Some((owned, _, build)) = &spatial8 {
        println!(
            "| whitted-spatial | whitted Bvh8 ({} nodes, {:.0} % of block lanes used, {} references for {} triangles) from {} with leaves <= 4, Triangle4 blocks | {:.1} | {:.1} |",
            owned.nodes.len(),
            100.0 * owned.lane_fill(),
            owned.primitive_indices.iter().filter(|&&i| i != whitted::bvh::EMPTY_SLOT).count(),
            tris.len(),
            preset_name(BuildQuality::Spatial),
            build.as_secs_f64() * 1e3,
            per_tri(owned.memory_bytes())
        );
    }
    println!(
        "| whitted-bvh4 | whitted Bvh4 ({} nodes, {:.0} % of block lanes used), the same binary build collapsed to 4 wide, Triangle4 blocks | {:.1} | {:.1} |",
        owned4.nodes.len(),
        100.0 * owned4.lane_fill(),
        build4.as_secs_f64() * 1e3,
        per_tri(bvh4_bytes)
    );
    println!(
        "| whitted-bvh2, obvhs-bvh2 | obvhs Bvh2 ({}, leaves <= 8), one build shared | {:.1} | {:.1} |",
        preset_name(args.quality),
        whitted_build.as_secs_f64() * 1e3,
        per_tri(bvh2_bytes)
    );
    println!(
        "| obvhs-cwbvh | obvhs CwBvh (obvhs PLOC with the same parameters, leaves <= 3) | {:.1} | {:.1} |",
        cw_build.as_secs_f64() * 1e3,
        per_tri(cw_bytes)
    );

    #[cfg(feature = "embree")]
    let [embree, embree_robust, embree_high] = [
        embree::Mode::Default,
        embree::Mode::Robust,
        embree::Mode::High,
    ]
    .map(|mode| {
        std::thread::scope(|s| {
            s.spawn(|| embree::Embree::new(tris, mode))
                .join()
                .expect("Embree build")
        })
    });
    #[cfg(feature = "embree")]
    println!(
        "| embree3 | Embree default (BVH4/8 + triangle4 blocks, its own copy of the vertices), TBB build on all cores | {:.1} | {:.1} |",
        embree.build_time.as_secs_f64() * 1e3,
        per_tri(embree.commit_bytes)
    );
    #[cfg(feature = "embree")]
    println!(
        "| embree3-robust | Embree with RTC_SCENE_FLAG_ROBUST (robust box test, watertight Pluecker triangle4v blocks), TBB build on all cores | {:.1} | {:.1} |",
        embree_robust.build_time.as_secs_f64() * 1e3,
        per_tri(embree_robust.commit_bytes)
    );
    #[cfg(feature = "embree")]
    println!(
        "| embree3-high | Embree with RTC_BUILD_QUALITY_HIGH (spatial splits), default flags, TBB build on all cores | {:.1} | {:.1} |",
        embree_high.build_time.as_secs_f64() * 1e3,
        per_tri(embree_high.commit_bytes)
    );

    let mut contenders: Vec<&dyn Contender> = vec![&whitted8, &whitted8_mt, &whitted4];
    if let Some(c) = &whitted8_spatial {
        contenders.push(c);
    }
    if args.with_1ray {
        contenders.extend([&whitted8_1ray as &dyn Contender, &whitted8_mt_1ray]);
    }
    if args.with_bvh2 {
        contenders.push(&whitted);
    }
    contenders.extend([&obvhs2 as &dyn Contender, &obvhs_cw]);
    #[cfg(feature = "embree")]
    let embree_packet = embree::EmbreePacket8(&embree);
    #[cfg(feature = "embree")]
    contenders.extend([
        &embree as &dyn Contender,
        &embree_robust,
        &embree_high,
        &embree_packet,
    ]);
    if !args.only.is_empty() {
        let keep =
            |c: &&dyn Contender| c.name() == "whitted" || args.only.iter().any(|o| o == c.name());
        contenders.retain(keep);
    }

    let camera = rays::Camera::framing(name, lo, hi);
    let primary = camera.primary_rays(args.width, args.height);
    let light = rays::light_position(lo, hi);
    let (shadow, diffuse) = rays::secondary_rays(&bvh, tris, &primary, light);
    println!(
        "\nRays: {} primary ({}x{}, eye {}, target {}), {} shadow (light {light}), {} diffuse; {threads} threads for \"all threads\".\n",
        primary.len(), args.width, args.height, camera.eye, camera.target, shadow.len(), diffuse.len()
    );
    println!("| rays | contender | Mrays/s 1 thread | Mrays/s {threads} threads | mismatches | whitted / this (1 thread) | whitted / this ({threads} threads) |");
    println!("|---|---|---:|---:|---:|---:|---:|");

    let mut rows = Vec::new();
    let mut steal = Vec::new();
    for (kind, set) in [
        (Kind::Primary, &primary),
        (Kind::Shadow, &shadow),
        (Kind::Diffuse, &diffuse),
    ] {
        if !args.rays.is_empty() && !args.rays.iter().any(|r| r == kind.name()) {
            continue;
        }
        let ticks = host_ticks();
        let timings = time_all(&contenders, kind, set, threads, args.reps, args.cpu_time);
        if let Some(p) = steal_percent(ticks, host_ticks()) {
            steal.push(format!("{} {p:.1} %", kind.name()));
        }
        let reference = &timings[0];
        for (c, t) in contenders.iter().zip(&timings) {
            let miss = mismatches(&reference.answers, &t.answers);
            let (m1, mn) = (mrays(set.len(), t.best_1), mrays(set.len(), t.best_n));
            let (w1, wn) = (
                mrays(set.len(), reference.best_1),
                mrays(set.len(), reference.best_n),
            );
            println!(
                "| {} | {} | {m1:.2} | {mn:.2} | {miss}{} | {:.2} | {:.2} |",
                kind.name(),
                c.name(),
                if t.mt_differs > 0 {
                    format!(" (threads differ on {})", t.mt_differs)
                } else {
                    String::new()
                },
                w1 / m1,
                wn / mn
            );
            let per_threads: &[(usize, f64)] = if threads == 1 {
                &[(1, m1)]
            } else {
                &[(1, m1), (threads, mn)]
            };
            for &(th, v) in per_threads {
                rows.push(Row {
                    mesh: name.to_string(),
                    rays: kind.name(),
                    contender: c.name(),
                    threads: th,
                    mrays_per_s: v,
                    mismatches: miss + if th == 1 { 0 } else { t.mt_differs },
                    ray_count: set.len(),
                });
            }
        }
    }
    if !steal.is_empty() {
        println!(
            "\nHost steal time while timing (of the time the CPUs ran): {}. Above a few percent the cores are shared with other guests and the ratios are a busy host's (docs/performance.md, phase 24).",
            steal.join(", ")
        );
    }
    rows
}

/// A wide BVH over `triangles` by `build` at `quality`, its triangle blocks and the time both
/// took; the conversion must validate.
fn build_wide<const W: usize>(
    triangles: &[[whitted::Vec3; 3]],
    build: WideBuilder<W>,
    quality: BuildQuality,
) -> (OwnedWideBvh<W>, Vec<whitted::Triangle4>, Duration) {
    let start = Instant::now();
    let owned = build(triangles, &[], quality);
    let blocks = owned.triangle_blocks(triangles);
    let time = start.elapsed();
    owned
        .as_wide()
        .validate(triangles.len())
        .expect("the wide conversion is valid");
    (owned, blocks, time)
}

fn main() {
    let args: Args = argh::from_env();
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let mut rows = Vec::new();
    if args.mesh.is_empty() {
        let tris = mesh::procedural_mesh();
        rows.extend(bench_mesh("procedural", &tris, &args, threads));
    }
    for path in &args.mesh {
        let start = Instant::now();
        let tris = mesh::load_obj(path);
        eprintln!("{path}: loaded in {:.2} s", start.elapsed().as_secs_f64());
        let name = std::path::Path::new(path)
            .file_name()
            .and_then(|f| f.to_str())
            .map_or(path.as_str(), |f| f.split('.').next().unwrap_or(f));
        rows.extend(bench_mesh(name, &tris, &args, threads));
    }
    if let Some(file) = &args.json {
        let text = serde_json::to_string_pretty(&rows).expect("JSON");
        std::fs::write(file, text).unwrap_or_else(|e| panic!("write {file}: {e}"));
    }
    if let Some(rate) = args.max_mismatch_rate {
        let bad: Vec<&Row> = rows
            .iter()
            .filter(|r| r.mismatches as f64 > rate * r.ray_count as f64)
            .collect();
        for r in &bad {
            eprintln!(
                "{} {} {} ({} threads): {} of {} rays disagree with whitted",
                r.mesh, r.rays, r.contender, r.threads, r.mismatches, r.ray_count
            );
        }
        if !bad.is_empty() {
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{parse_host_ticks, steal_percent};

    #[test]
    fn steal_is_the_eighth_field_of_the_cpu_line() {
        let stat = "cpu  377967 0 11527 307224 450 0 151 14464 0 0\ncpu0 1 2 3 4 5 6 7 8 0 0\n";
        // Idle (307 224) and I/O wait (450) left out.
        let total = 377_967 + 11_527 + 151 + 14_464;
        assert_eq!(parse_host_ticks(stat), Some((14_464, total)));
        assert_eq!(parse_host_ticks("cpu0 1 2 3\n"), None);
        assert_eq!(parse_host_ticks("cpu  1 2 3\n"), None);
        assert_eq!(parse_host_ticks("cpu  1 2 x 4 5 6 7 8\n"), None);
    }

    #[test]
    fn steal_percent_of_the_ticks_between_two_readings() {
        assert_eq!(
            steal_percent(Some((10, 1000)), Some((30, 1200))),
            Some(10.0)
        );
        // Too few ticks to mean anything, a missing reading, a clock that went back.
        assert_eq!(steal_percent(Some((10, 1000)), Some((30, 1050))), None);
        assert_eq!(steal_percent(None, Some((30, 1200))), None);
        assert_eq!(steal_percent(Some((10, 1200)), Some((30, 1000))), None);
    }
}
