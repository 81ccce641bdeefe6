//! The business card scene (`whitted::scenes::business_card`) against the card's own formulas:
//! its camera vectors and lens, its sky, its floor, and its whole shading recursion `S(o, d)`
//! re-implemented in f64 with the light points drawn from the same sampler stream.

use whitted::scenes::{business_card, BUSINESS_CARD_EXPOSURE, BUSINESS_CARD_ROWS};
use whitted::trace::{
    encode_linear8, render_rows_sampled, trace_sampled, Sampler, Sampling, TraceStats,
};
use whitted::{Ray, Vec3};

type V = [f64; 3];

fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn mul(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: V) -> V {
    mul(a, 1.0 / dot(a, a).sqrt())
}
fn f64v(v: Vec3) -> V {
    [v.x as f64, v.y as f64, v.z as f64]
}

/// The card's spheres, from its bitmaps.
fn centers() -> Vec<V> {
    let mut c = Vec::new();
    for (j, row) in BUSINESS_CARD_ROWS.iter().enumerate() {
        for k in 0..19 {
            if row & (1 << k) != 0 {
                c.push([k as f64, 0.0, j as f64 + 4.0]);
            }
        }
    }
    c
}

/// The card's `T`: 0 = sky, 1 = floor, 2 = sphere; nearest `t > 0.01` along unit `d`.
///
/// The card tests only the entering root `s = −b − √q` of each sphere. Where that root lies in
/// `(0, 0.01]` (a ray leaving one sphere 0.01 from entering an overlapping one) the card skips
/// the sphere, while the kernel takes its exit root: `skipped` records such a segment.
fn card_t(spheres: &[V], o: V, d: V, skipped: &mut bool) -> (u8, f64, V) {
    let (mut t, mut m, mut n) = (1e9, 0u8, [0.0; 3]);
    let p = -o[2] / d[2];
    if 0.01 < p {
        (t, n, m) = (p, [0.0, 0.0, 1.0], 1);
    }
    for c in spheres {
        let p = add(o, mul(*c, -1.0));
        let (b, cc) = (dot(p, d), dot(p, p) - 1.0);
        let q = b * b - cc;
        if q > 0.0 {
            let s = -b - q.sqrt();
            if s > 0.0 && s <= 0.01 {
                *skipped = true;
            }
            if s < t && s > 0.01 {
                (t, n, m) = (s, unit(add(p, mul(d, s))), 2);
            }
        }
    }
    (m, t, n)
}

/// The card's sky `(0.7, 0.6, 1)·(1 − d_z)^4`.
fn card_sky(d: V) -> V {
    mul([0.7, 0.6, 1.0], (1.0 - d[2]).powi(4))
}

/// The card's `S(o, d)` in f64, drawing the light point `(9 + u, 9 + v, 16)` from `sampler`
/// at every hit, as the kernel does. The highlight is `max(0, l·r)^99` (the kernel's Phong
/// term; the card's `pow` of a negative `l·r` differs by `|l·r|^99`, invisible here).
fn card_s(spheres: &[V], o: V, d: V, sampler: &mut Sampler, depth: u32, skip: &mut bool) -> V {
    let (m, t, n) = card_t(spheres, o, d, skip);
    if m == 0 {
        return card_sky(d);
    }
    if depth > 40 {
        return [0.0; 3]; // weight 0.5^40
    }
    let h = add(o, mul(d, t));
    let (u, v) = sampler.next_2d();
    let l = unit(add([9.0 + u as f64, 9.0 + v as f64, 16.0], mul(h, -1.0)));
    let r = add(d, mul(n, -2.0 * dot(n, d)));
    let mut b = dot(l, n);
    if b < 0.0 || card_t(spheres, h, l, skip).0 != 0 {
        b = 0.0;
    }
    if m == 1 {
        let hs = mul(h, 0.2);
        let odd = ((hs[0].ceil() + hs[1].ceil()) as i64) & 1 == 1;
        let color = if odd {
            [3.0, 1.0, 1.0]
        } else {
            [3.0, 3.0, 3.0]
        };
        return mul(color, b * 0.2 + 0.1);
    }
    let p = if b > 0.0 {
        dot(l, r).max(0.0).powi(99)
    } else {
        0.0
    };
    add(
        [p; 3],
        mul(card_s(spheres, h, r, sampler, depth + 1, skip), 0.5),
    )
}

fn max_err(a: Vec3, b: V) -> f64 {
    let a = f64v(a);
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn camera_and_lens_are_the_cards() {
    // The card: g = !(-6,-16,0), a = !(z×g)·.002, b = !(g×a)·.002, c = (a+b)·(-256) + g; pixel
    // x, y (written from x = 511, y = 511) looks along D = a(R+x) + b(y+R) + c, from
    // o = eye + t with t = a(R−.5)·99 + b(R−.5)·99, along !(−t + 16·D).
    let card = business_card(512, 512);
    let g = unit([-6.0, -16.0, 0.0]);
    let a = mul(unit(cross([0.0, 0.0, 1.0], g)), 0.002);
    let b = mul(unit(cross(g, a)), 0.002);
    let c = add(mul(add(a, b), -256.0), g);
    let eye = [17.0, 16.0, 8.0];
    for (x, y, rx, ry, r1, r2) in [
        (0.0, 0.0, 0.25, 0.5, 0.0, 0.0),
        (511.0, 511.0, 0.75, 0.125, 0.9, 0.3),
        (100.0, 400.0, 0.5, 0.5, 0.5, 0.5),
        (300.0, 37.0, 0.1, 0.9, 0.99, 0.01),
    ] {
        let dd = add(add(mul(a, rx + x), mul(b, y + ry)), c);
        let t = add(mul(a, (r1 - 0.5) * 99.0), mul(b, (r2 - 0.5) * 99.0));
        let want_o = add(eye, t);
        let want_d = unit(add(mul(t, -1.0), mul(dd, 16.0)));
        // Output column i = 511 − x, row j = 511 − y; jitter 1 − R along the flipped axis.
        let (i, j) = (511.0 - x, 511.0 - y);
        let sx = 2.0 * ((i + (1.0 - rx)) / 512.0) - 1.0;
        let sy = 1.0 - 2.0 * ((j + (1.0 - ry)) / 512.0);
        let ray = card
            .lens
            .ray(sx as f32, sy as f32, (1.0 - r1) as f32, r2 as f32);
        let got_d = unit(f64v(ray.dir));
        let o_err = (0..3)
            .map(|k| (f64v(ray.origin)[k] - want_o[k]).abs())
            .fold(0.0, f64::max);
        let d_err = (0..3)
            .map(|k| (got_d[k] - want_d[k]).abs())
            .fold(0.0, f64::max);
        assert!(o_err < 2e-6, "origin off by {o_err} at ({x}, {y})");
        assert!(d_err < 2e-6, "direction off by {d_err} at ({x}, {y})");
    }
}

#[test]
fn sky_pixel_is_the_cards_sky() {
    let card = business_card(64, 64);
    let ps = card.demo.scene.scene().prepare().unwrap();
    // The top-left pixel sees the sky: (0.7, 0.6, 1)·(1 − d̂_z)^4.
    let ray = card.demo.camera.pixel_ray(0, 0, 64, 64);
    let mut s = Sampler::new(0, 0);
    let got = trace_sampled(
        &ps,
        &ray,
        &card.demo.options,
        &mut s,
        &mut TraceStats::default(),
    )
    .unwrap();
    let d = unit(f64v(ray.dir));
    assert!(d[2] > 0.0);
    let want = card_sky(d);
    assert!(max_err(got, want) < 1e-6, "{got} vs {want:?}");
}

#[test]
fn lit_floor_pixel_is_checker_times_point_two_b_plus_point_one() {
    let card = business_card(64, 64);
    let ps = card.demo.scene.scene().prepare().unwrap();
    let spheres = centers();
    // The bottom-centre pixel sees the floor in front of the letters, lit.
    let ray = card.demo.camera.pixel_ray(32, 63, 64, 64);
    let (o, d) = (f64v(ray.origin), unit(f64v(ray.dir)));
    let mut skipped = false;
    let (m, t, _) = card_t(&spheres, o, d, &mut skipped);
    assert_eq!(m, 1, "the floor");
    let h = add(o, mul(d, t));
    for seed in 0..8 {
        let mut s = Sampler::new(seed, 0);
        let got = trace_sampled(
            &ps,
            &ray,
            &card.demo.options,
            &mut s.clone(),
            &mut TraceStats::default(),
        )
        .unwrap();
        let (u, v) = s.next_2d();
        let l = unit(add([9.0 + u as f64, 9.0 + v as f64, 16.0], mul(h, -1.0)));
        assert_eq!(card_t(&spheres, h, l, &mut skipped).0, 0, "unoccluded");
        assert!(!skipped);
        let b = l[2]; // n = +z
        let hs = mul(h, 0.2);
        let odd = ((hs[0].ceil() + hs[1].ceil()) as i64) & 1 == 1;
        let color = if odd {
            [3.0, 1.0, 1.0]
        } else {
            [3.0, 3.0, 3.0]
        };
        let want = mul(color, b * 0.2 + 0.1);
        assert!(max_err(got, want) < 1e-5, "seed {seed}: {got} vs {want:?}");
    }
}

#[test]
fn every_ray_matches_the_cards_recursion_in_f64() {
    // 48×48 pixel centres through the lens: floor, shadows, spheres, their highlights and
    // reflections of reflections, each against the f64 card with the same light points.
    let (w, h) = (48u32, 48u32);
    let card = business_card(w, h);
    let ps = card.demo.scene.scene().prepare().unwrap();
    let spheres = centers();
    let (mut worst, mut hits, mut skips) = (0.0f64, [0u32; 3], 0u32);
    for y in 0..h {
        for x in 0..w {
            let mut s = Sampler::new(11, u64::from(y * w + x));
            let (lu, lv) = s.next_2d();
            let sx = 2.0 * ((x as f32 + 0.5) / w as f32) - 1.0;
            let sy = 1.0 - 2.0 * ((y as f32 + 0.5) / h as f32);
            let ray: Ray = card.lens.ray(sx, sy, lu, lv);
            let got = trace_sampled(
                &ps,
                &ray,
                &card.demo.options,
                &mut s.clone(),
                &mut TraceStats::default(),
            )
            .unwrap();
            let (o, d) = (f64v(ray.origin), unit(f64v(ray.dir)));
            let mut skipped = false;
            hits[card_t(&spheres, o, d, &mut skipped).0 as usize] += 1;
            let want = card_s(&spheres, o, d, &mut s, 0, &mut skipped);
            if skipped {
                // The card's one-root artefact (see `card_t`): not the kernel's geometry.
                skips += 1;
                continue;
            }
            let e = max_err(got, want);
            worst = worst.max(e);
            assert!(e < 1e-4, "pixel ({x}, {y}): {got} vs {want:?}");
        }
    }
    // All three kinds of surface were exercised; the card's artefact is rare.
    assert!(hits.iter().all(|&n| n > 100), "{hits:?}");
    assert!(skips <= 4, "{skips} of {} rays", w * h);
    println!("worst |whitted − f64 card| = {worst:e}; {skips} rays meet the card's artefact");
}

#[test]
fn sampled_render_is_deterministic_and_exposed_like_the_card() {
    let (w, h) = (16u32, 16u32);
    let card = business_card(w, h);
    let ps = card.demo.scene.scene().prepare().unwrap();
    let o = &card.demo.options;
    let sampling = Sampling {
        samples_per_pixel: 4,
        seed: 3,
    };
    let render = |y0: u32, y1: u32, sampling: Sampling| {
        let mut rgb = vec![0.0f32; (3 * w * (y1 - y0)) as usize];
        let mut st = TraceStats::default();
        render_rows_sampled(
            &ps, &card.lens, o, sampling, w, h, y0, y1, &mut rgb, &mut st,
        )
        .unwrap();
        (rgb, st)
    };
    let (whole, stats) = render(0, h, sampling);
    assert_eq!(stats.camera_rays, u64::from(w * h * 4));
    // Split in two row ranges (as threads do): the same bits.
    let (mut top, _) = render(0, 7, sampling);
    top.extend(render(7, h, sampling).0);
    assert_eq!(
        whole.iter().map(|c| c.to_bits()).collect::<Vec<_>>(),
        top.iter().map(|c| c.to_bits()).collect::<Vec<_>>()
    );
    let other = render(
        0,
        h,
        Sampling {
            seed: 4,
            ..sampling
        },
    )
    .0;
    assert_ne!(whole, other);
    // The top-left pixel is the mean of sky samples: between the sky of its top and bottom
    // edges, and exposed as ⌊13 + 224·value⌋.
    let sky_at = |sy: f32| {
        let d = unit(f64v(card.demo.camera.ray(-1.0, sy).dir));
        card_sky(d)[2]
    };
    let (top, bottom) = (sky_at(1.0), sky_at(1.0 - 2.0 / h as f32));
    let (lo, hi) = (top.min(bottom), top.max(bottom));
    let blue = whole[2] as f64;
    // Lens rays are refocused at 16, so allow the blur of a 0.1-wide aperture (< 1%).
    assert!(blue > lo * 0.99 && blue < hi * 1.01, "{lo} < {blue} < {hi}");
    let mut px = [0u8; 3];
    let (gain, offset) = BUSINESS_CARD_EXPOSURE;
    encode_linear8(&whole[..3], gain, offset, &mut px);
    for (byte, &c) in px.iter().zip(&whole[..3]) {
        assert_eq!(*byte, (13.0 + 224.0 * c as f64).floor() as u8);
    }
}
