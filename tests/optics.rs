//! The optics functions against an f64 reference (double-double where cancellation matters)
//! and closed forms, at the extremes: grazing incidence, the critical angle ±1 ulp, η → 1,
//! Brewster's angle, NaN/∞/zero/negative input. Max errors are measured, printed
//! (`cargo test --test optics -- --nocapture`) and asserted.

use whitted::{
    beer, beer_scalar, critical_angle, fresnel_conductor, fresnel_conductor_scalar,
    fresnel_dielectric, fresnel_dielectric_sp, reflect, refract, schlick, FresnelModel, Vec3,
};

// ---------------------------------------------------------------------------------------------
// f64 reference
// ---------------------------------------------------------------------------------------------

/// Error-free a + b (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Veltkamp split for Dekker's product.
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// Error-free a * b (Dekker's TwoProduct, no FMA).
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// Double-double sum of two exact products a*b + c*d, returned as (hi, lo).
fn dd_dot2(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let (p, pe) = two_prod(a, b);
    let (q, qe) = two_prod(c, d);
    let (s, se) = two_sum(p, q);
    let lo = se + pe + qe;
    let (hi, lo2) = two_sum(s, lo);
    (hi, lo2)
}

/// Reference cos θt for f32 inputs, accurate to about 1 f64 ulp even next to the critical
/// angle: n2² cos²θt = n2² cos²θi - (n1 - n2)(n1 + n2)(1 - cos θi)(1 + cos θi), evaluated in
/// double-double (every factor is an exact f64 for these inputs). `None` is TIR.
fn ref_cos_t(c: f32, n1: f32, n2: f32) -> Option<f64> {
    let (c, a, b) = (c as f64, n1 as f64, n2 as f64);
    if a == b {
        return Some(c);
    }
    let b2 = b * b; // exact
    let c2 = c * c; // exact
    let diff = (a - b) * (a + b); // exact for the indices used here
    let s2 = (1.0 - c) * (1.0 + c); // exact for c >= 2^-29
    let (hi, lo) = dd_dot2(b2, c2, -diff, s2);
    if hi + lo <= 0.0 {
        return None;
    }
    // sqrt of a double-double, one Newton correction.
    let r = hi.sqrt();
    let (r2, r2e) = two_prod(r, r);
    let r = r + ((hi - r2) - r2e + lo) / (2.0 * r);
    Some(r / b)
}

/// Reference Fresnel (R_s, R_p) from the reference cos θt; `None` is TIR.
fn ref_sp(c: f32, n1: f32, n2: f32) -> Option<(f64, f64, f64)> {
    let ct = ref_cos_t(c, n1, n2)?;
    let (c, a, b) = (c as f64, n1 as f64, n2 as f64);
    if a == b {
        return Some((0.0, 0.0, ct));
    }
    let s = (a * c - b * ct) / (a * c + b * ct);
    let p = (a * ct - b * c) / (a * ct + b * c);
    Some((s * s, p * p, ct))
}

/// Reference conductor Fresnel in real arithmetic (the closed form of pbrt-v3 `FrConductor`,
/// after S. Lagarde 2013), an independent formulation from the complex one under test.
fn ref_conductor(c: f64, eta: f64, k: f64) -> f64 {
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let (eta2, k2) = (eta * eta, k * k);
    let t0 = eta2 - k2 - s2;
    let a2b2 = (t0 * t0 + 4.0 * eta2 * k2).sqrt();
    let t1 = a2b2 + c2;
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let t2 = 2.0 * c * a;
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + s2 * s2;
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    0.5 * (rs + rp)
}

/// The spacing of f32 at |x| (the ulp of the f32 nearest to x).
fn ulp(x: f64) -> f64 {
    let f = (x.abs() as f32).min(f32::MAX);
    let next = f32::from_bits(f.to_bits() + 1);
    (next as f64) - (f as f64)
}

/// Error of `got` against the f64 reference `want`, in ulps of f32 at `want`.
fn ulps(got: f32, want: f64) -> f64 {
    (got as f64 - want).abs() / ulp(want)
}

/// Index pairs (n1, n2) the sweeps run over: glass, water, diamond both ways, glass/water,
/// η within 1e-7 of 1 both ways, and a large contrast.
const PAIRS: [(f32, f32); 14] = [
    (1.0, 1.5),
    (1.5, 1.0),
    (1.0, 1.333),
    (1.333, 1.0),
    (1.5, 1.333),
    (1.333, 1.5),
    (1.0, 2.42),
    (2.42, 1.0),
    (1.0, 1.000_000_1),
    (1.000_000_1, 1.0),
    (1.0, 0.999_999_9),
    (0.999_999_9, 1.0),
    (1.0, 4.0),
    (3.5, 1.2),
];

/// cos θi sample points: a uniform grid, geometric grids toward 0 (grazing) and 1 (normal),
/// the exact ends, and ±16 ulps around the critical cosine of each pair.
fn cos_samples(n1: f32, n2: f32) -> Vec<f32> {
    let mut v: Vec<f32> = (0..=20_000).map(|i| i as f32 / 20_000.0).collect();
    for e in 1..=60 {
        let t = 2f32.powi(-e);
        v.push(t);
        v.push(1.0 - t);
        v.push(3.0 * t / 4.0);
    }
    if n1 > n2 {
        let r = n2 as f64 / n1 as f64;
        let cc = ((1.0 - r) * (1.0 + r)).sqrt() as f32;
        for k in -16i32..=16 {
            v.push(f32::from_bits((cc.to_bits() as i32 + k) as u32));
        }
    }
    v.retain(|c| (0.0..=1.0).contains(c));
    v
}

// ---------------------------------------------------------------------------------------------
// Exact dielectric Fresnel
// ---------------------------------------------------------------------------------------------

#[test]
fn fresnel_sp_matches_reference_within_one_ulp() {
    let (mut max_s, mut max_p, mut max_t, mut max_r) = (0f64, 0f64, 0f64, 0f64);
    let mut brewster_abs = 0f64;
    let mut count = 0usize;
    for (n1, n2) in PAIRS {
        for c in cos_samples(n1, n2) {
            let f = fresnel_dielectric_sp(c, n1, n2);
            let r = fresnel_dielectric(c, n1, n2);
            count += 1;
            match ref_sp(c, n1, n2) {
                None => {
                    assert!(f.is_tir(), "expected TIR at c={c:e} n1={n1} n2={n2}: {f:?}");
                    assert_eq!((f.rs, f.rp, f.cos_t, r), (1.0, 1.0, 0.0, 1.0));
                }
                Some((rs, rp, ct)) => {
                    assert!(!f.is_tir(), "spurious TIR at c={c:e} n1={n1} n2={n2}");
                    assert!(f.cos_t > 0.0 || (n1 == n2 && c == 0.0));
                    max_s = max_s.max(ulps(f.rs, rs));
                    max_t = max_t.max(ulps(f.cos_t, ct));
                    max_r = max_r.max(ulps(r, 0.5 * (rs + rp)));
                    if rp > 1e-9 {
                        max_p = max_p.max(ulps(f.rp, rp));
                    } else {
                        // Brewster's zero of R_p: cancellation makes ulps meaningless.
                        brewster_abs = brewster_abs.max((f.rp as f64 - rp).abs());
                    }
                }
            }
        }
    }
    eprintln!(
        "fresnel_dielectric_sp over {count} points: max ulps rs {max_s:.3}, rp {max_p:.3}, \
         cos_t {max_t:.3}, unpolarized {max_r:.3}; |rp - ref| near Brewster {brewster_abs:.2e}"
    );
    assert!(max_s <= 1.0 && max_p <= 1.0 && max_t <= 1.0 && max_r <= 1.0);
    assert!(brewster_abs < 1e-15);
}

#[test]
fn normal_incidence_is_the_closed_form() {
    for (n1, n2) in PAIRS {
        let want = ((n1 as f64 - n2 as f64) / (n1 as f64 + n2 as f64)).powi(2);
        let f = fresnel_dielectric_sp(1.0, n1, n2);
        assert_eq!(f.cos_t, 1.0);
        assert!(
            ulps(f.rs, want) <= 0.5 + 1e-9,
            "{n1} {n2}: {} vs {want}",
            f.rs
        );
        assert_eq!(f.rs, f.rp);
        assert!(ulps(fresnel_dielectric(1.0, n1, n2), want) <= 0.5 + 1e-9);
        assert!(ulps(schlick(1.0, n1, n2), want) <= 1.0);
    }
    assert_eq!(fresnel_dielectric(1.0, 1.0, 1.5), 0.04);
}

#[test]
fn brewster_angle_zeroes_rp() {
    for (n1, n2) in PAIRS {
        if n1 == n2 {
            continue;
        }
        // tan θB = n2/n1, so cos θB = n1 / sqrt(n1² + n2²).
        let (a, b) = (n1 as f64, n2 as f64);
        let cb = (a / (a * a + b * b).sqrt()) as f32;
        let at = fresnel_dielectric_sp(cb, n1, n2);
        // sin θB = n2/sqrt(n1² + n2²) < n2/n1: Brewster's angle is never beyond θc.
        assert!(!at.is_tir());
        // cb is cos θB rounded to f32, so R_p is a rounding residue, not exactly 0.
        assert!(at.rp < 1e-11, "rp at Brewster {n1} {n2}: {}", at.rp);
        let (_, rp_ref, _) = ref_sp(cb, n1, n2).unwrap();
        // R_p = p² with p's numerator cancelling: |Δp| ~ 2^-53, so |ΔR_p| ~ 2|p| 2^-53.
        let tol = ulp(rp_ref) + 1e-15 * rp_ref.sqrt();
        assert!(
            (at.rp as f64 - rp_ref).abs() <= tol,
            "{n1} {n2} {cb:e} {} {rp_ref:e} {}",
            at.rp,
            ulps(at.rp, rp_ref)
        );
        assert!(at.rs > 1e-16);
        // and it is a minimum: 1000 ulps away R_p is larger.
        let lo = fresnel_dielectric_sp(f32::from_bits(cb.to_bits() - 1000), n1, n2).rp;
        let hi = fresnel_dielectric_sp(f32::from_bits(cb.to_bits() + 1000), n1, n2).rp;
        assert!(lo > at.rp && hi > at.rp);
    }
}

#[test]
fn grazing_incidence_reflects_everything() {
    for (n1, n2) in PAIRS {
        let f = fresnel_dielectric_sp(0.0, n1, n2);
        assert_eq!((f.rs, f.rp), (1.0, 1.0), "{n1} {n2}");
        assert_eq!(fresnel_dielectric(0.0, n1, n2), 1.0);
        assert_eq!(schlick(0.0, n1, n2), 1.0);
        assert_eq!(f.is_tir(), n1 > n2);
        if n1 < n2 {
            // the transmitted ray leaves at the critical angle of the other side
            let want = (1.0 - (n1 as f64 / n2 as f64).powi(2)).sqrt();
            assert!(ulps(f.cos_t, want) <= 1.0);
        }
    }
}

#[test]
fn eta_one_is_no_interface() {
    for n in [1.0f32, 1.333, 1.5, 1e-30, 1e30, f32::MAX, f32::MIN_POSITIVE] {
        for c in [0.0f32, 1e-30, 0.1, 0.5, 0.999_999_9, 1.0] {
            let f = fresnel_dielectric_sp(c, n, n);
            assert_eq!((f.rs, f.rp, f.cos_t), (0.0, 0.0, c));
            assert!(!f.is_tir());
            assert_eq!(fresnel_dielectric(c, n, n), 0.0);
            assert_eq!(schlick(c, n, n), 0.0);
            assert_eq!(fresnel_conductor_scalar(c, 1.0, 0.0), 0.0);
        }
        for d in [
            Vec3::new(0.6, -0.8, 0.0),
            Vec3::new(1.0, 0.0, 0.0), // grazing
            Vec3::new(-0.0, -1.0, 0.0),
            Vec3::new(0.36, 0.48, 0.8),
        ] {
            let t = refract(d, Vec3::Y, n, n).unwrap();
            assert_eq!(
                t.to_array().map(f32::to_bits),
                d.to_array().map(f32::to_bits)
            );
        }
    }
}

#[test]
fn eta_near_one_has_no_spurious_tir() {
    let near = [1.000_000_1f32, 0.999_999_9];
    assert!(near[0] > 1.0 && near[1] < 1.0);
    for m in near {
        for c in cos_samples(1.0, m).into_iter().chain(cos_samples(m, 1.0)) {
            for (n1, n2) in [(1.0, m), (m, 1.0)] {
                let f = fresnel_dielectric_sp(c, n1, n2);
                assert!(!f.rs.is_nan() && !f.rp.is_nan() && !f.cos_t.is_nan());
                // TIR only where the exact predicate says so (denser side, c below ~5e-4).
                assert_eq!(
                    f.is_tir(),
                    ref_cos_t(c, n1, n2).is_none(),
                    "c={c:e} {n1} {n2}"
                );
                if f.is_tir() {
                    assert!(n1 > n2 && c < 5e-4);
                }
                let s = (1.0 - c * c).max(0.0).sqrt();
                let t = refract(Vec3::new(s, -c, 0.0), Vec3::Y, n1, n2);
                assert_eq!(t.is_none(), f.is_tir());
            }
        }
    }
    // At normal incidence R = ((η - 1)/(η + 1))² ≈ 3.5e-15, not 0 and not NaN.
    let r = fresnel_dielectric(1.0, 1.0, 1.000_000_1);
    assert!(r > 3e-15 && r < 4e-15, "{r:e}");
}

#[test]
fn critical_angle_plus_minus_one_ulp() {
    for (n1, n2) in PAIRS.into_iter().filter(|(a, b)| a > b) {
        let r = n2 as f64 / n1 as f64;
        let cc = ((1.0 - r) * (1.0 + r)).sqrt() as f32; // cos θc, rounded
        let above = f32::from_bits(cc.to_bits() + 1); // closer to the normal: transmits
        let below = f32::from_bits(cc.to_bits() - 1); // beyond θc: TIR
        let t = fresnel_dielectric_sp(above, n1, n2);
        let ct = ref_cos_t(above, n1, n2).expect("reference transmits above θc");
        assert!(!t.is_tir(), "{n1} {n2}");
        assert!(t.cos_t > 0.0 && t.cos_t < 2e-3, "small cos_t: {}", t.cos_t);
        assert!(ulps(t.cos_t, ct) <= 1.0);
        assert!(fresnel_dielectric(above, n1, n2) < 1.0);
        let b = fresnel_dielectric_sp(below, n1, n2);
        assert!(ref_cos_t(below, n1, n2).is_none());
        assert!(b.is_tir());
        assert_eq!(fresnel_dielectric(below, n1, n2), 1.0);
        assert_eq!(schlick(below, n1, n2), 1.0);
        assert!(schlick(above, n1, n2) < 1.0);
        for (c, tir) in [(above, false), (below, true)] {
            let s = ((1.0 - c as f64) * (1.0 + c as f64)).sqrt() as f32;
            let d = Vec3::new(s, -c, 0.0); // d·Y == -c exactly
            assert_eq!(refract(d, Vec3::Y, n1, n2).is_none(), tir);
            assert_eq!(refract(d, -Vec3::Y, n1, n2).is_none(), tir);
        }
        // critical_angle agrees with the rounded cosine it was derived from.
        let theta = critical_angle(n1, n2).unwrap();
        assert!((libm::cos(theta as f64) - cc as f64).abs() < 1e-6);
    }
}

#[test]
fn bad_input_gives_nan() {
    let bad_index = [
        0.0f32,
        -0.0,
        -1.5,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    for b in bad_index {
        for (n1, n2) in [(b, 1.5), (1.5, b)] {
            let f = fresnel_dielectric_sp(0.5, n1, n2);
            assert!(f.rs.is_nan() && f.rp.is_nan() && f.cos_t.is_nan() && !f.is_tir());
            assert!(fresnel_dielectric(0.5, n1, n2).is_nan());
            assert!(schlick(0.5, n1, n2).is_nan());
            assert!(FresnelModel::Exact.reflectance(0.5, n1, n2).is_nan());
            assert_eq!(critical_angle(n1, n2), None);
            assert_eq!(refract(Vec3::new(0.6, -0.8, 0.0), Vec3::Y, n1, n2), None);
        }
    }
    for c in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert!(fresnel_dielectric_sp(c, 1.0, 1.5).rs.is_nan());
        assert!(fresnel_dielectric(c, 1.0, 1.5).is_nan());
        assert!(schlick(c, 1.5, 1.0).is_nan());
        assert!(fresnel_conductor_scalar(c, 1.5, 2.0).is_nan());
    }
}

#[test]
fn cos_i_outside_unit_interval_is_clamped() {
    for (n1, n2) in PAIRS {
        for (outside, inside) in [(1.5f32, 1.0f32), (1.000_001, 1.0), (-0.3, 0.0), (-0.0, 0.0)] {
            assert_eq!(
                fresnel_dielectric_sp(outside, n1, n2),
                fresnel_dielectric_sp(inside, n1, n2)
            );
            assert_eq!(schlick(outside, n1, n2), schlick(inside, n1, n2));
            assert_eq!(
                fresnel_conductor_scalar(outside, 1.5, 2.0),
                fresnel_conductor_scalar(inside, 1.5, 2.0)
            );
        }
    }
}

#[test]
fn reflectance_model_dispatches() {
    for (n1, n2) in PAIRS {
        for c in [0.0f32, 0.3, 0.9] {
            assert_eq!(
                FresnelModel::Exact.reflectance(c, n1, n2),
                fresnel_dielectric(c, n1, n2)
            );
            assert_eq!(
                FresnelModel::Schlick.reflectance(c, n1, n2),
                schlick(c, n1, n2)
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Schlick
// ---------------------------------------------------------------------------------------------

/// Max |Schlick - exact| over a dense sweep of cos θi, returned with where it occurs.
fn schlick_max_error(n1: f32, n2: f32, steps: u32) -> (f64, f32) {
    let mut worst = (0f64, 0f32);
    for i in 0..=steps {
        let c = i as f32 / steps as f32;
        let want = match ref_sp(c, n1, n2) {
            Some((rs, rp, _)) => 0.5 * (rs + rp),
            None => 1.0,
        };
        let e = (schlick(c, n1, n2) as f64 - want).abs();
        if e > worst.0 {
            worst = (e, c);
        }
    }
    worst
}

#[test]
fn schlick_is_within_0_036_of_exact_on_both_sides_for_glass() {
    let (outside, at_o) = schlick_max_error(1.0, 1.5, 200_000);
    let (inside, at_i) = schlick_max_error(1.5, 1.0, 200_000);
    eprintln!(
        "Schlick vs exact, glass 1.5: max error outside {outside:.6} at cos_i {at_o}, \
         inside {inside:.6} at cos_i {at_i}"
    );
    assert!(outside < 0.036 && inside < 0.036);
    // The measured maximum is the known one of the approximation (not an accident of the sweep).
    assert!(outside > 0.035 && inside > 0.035);
    // Using cos θi (instead of cos θt) inside glass would be far worse: check that we do not.
    let naive_inside = (0..=1000)
        .map(|i| i as f32 / 1000.0)
        .map(|c| {
            let r0 = 0.04f64;
            let naive = r0 + (1.0 - r0) * (1.0 - c as f64).powi(5);
            (naive - fresnel_dielectric(c, 1.5, 1.0) as f64).abs()
        })
        .fold(0.0, f64::max);
    assert!(naive_inside > 0.5);
    for (n1, n2) in [(1.0, 1.333), (1.333, 1.0), (1.0, 2.42), (2.42, 1.0)] {
        let (e, _) = schlick_max_error(n1, n2, 20_000);
        eprintln!("Schlick vs exact, {n1} -> {n2}: max error {e:.6}");
        assert!(e < 0.2);
    }
}

// ---------------------------------------------------------------------------------------------
// refract / reflect
// ---------------------------------------------------------------------------------------------

/// Unit directions in the xy-plane hitting a y-up surface at each sampled cos, plus tilted
/// out-of-plane ones against a tilted normal.
fn directions(c: f32) -> [(Vec3, Vec3); 3] {
    let s = ((1.0 - c as f64) * (1.0 + c as f64)).sqrt() as f32;
    let n2 = Vec3::new(0.3, 0.9, -0.2).normalize();
    let t2 = n2.any_orthonormal_vector();
    let d2 = (t2 * s - n2 * c).normalize();
    [
        (Vec3::new(s, -c, 0.0), Vec3::Y),
        (Vec3::new(-s, c, 0.0), Vec3::Y), // from below: the normal gets flipped
        (d2, n2),
    ]
}

#[test]
fn refract_matches_reference_and_agrees_with_fresnel() {
    let mut max_err = 0f64; // in ulps of each component, cancellation floored at ulp(1)/2^20
    let mut count = 0usize;
    for (n1, n2) in PAIRS {
        for c in cos_samples(n1, n2).into_iter().step_by(7) {
            for (d, n) in directions(c) {
                let got = refract(d, n, n1, n2);
                let dn = d.dot(n);
                let ci = dn.abs().min(1.0);
                let f = fresnel_dielectric_sp(ci, n1, n2);
                assert_eq!(got.is_none(), f.is_tir(), "agreement at c={c:e} {n1} {n2}");
                let Some(t) = got else { continue };
                count += 1;
                let nf = if dn > 0.0 { -n } else { n };
                let eta = n1 as f64 / n2 as f64;
                let ct = ref_cos_t(ci, n1, n2).unwrap();
                let k = eta * ci as f64 - ct;
                for (tc, (dc, nc)) in t
                    .to_array()
                    .into_iter()
                    .zip(d.to_array().into_iter().zip(nf.to_array()))
                {
                    let want = eta * dc as f64 + k * nc as f64;
                    let e = (tc as f64 - want).abs() / ulp(want).max(ulp(1.0) / 1048576.0);
                    max_err = max_err.max(e);
                }
                // on the far side of the interface
                assert!(t.dot(nf) <= 0.0);
            }
        }
    }
    eprintln!("refract over {count} transmitted rays: max component error {max_err:.3} ulps");
    assert!(max_err <= 1.0);
}

#[test]
fn refract_normal_incidence_and_closed_form() {
    let d = Vec3::new(0.0, -1.0, 0.0);
    for (n1, n2) in PAIRS {
        assert_eq!(refract(d, Vec3::Y, n1, n2), Some(d));
    }
    // 60° in air to water-like n = sqrt(3): sin θt = sin 60° / sqrt 3 = 1/2.
    let n2 = 3f32.sqrt();
    let d = Vec3::new(0.75f32.sqrt(), -0.5, 0.0);
    let t = refract(d, Vec3::Y, 1.0, n2).unwrap();
    assert!((t.x - 0.5).abs() < 1e-7 && (t.y + 0.75f32.sqrt()).abs() < 1e-7 && t.z == 0.0);
}

#[test]
fn refract_rejects_bad_vectors() {
    let good = Vec3::new(0.6, -0.8, 0.0);
    for bad in [
        Vec3::ZERO,
        Vec3::new(f32::NAN, -1.0, 0.0),
        Vec3::new(0.0, f32::INFINITY, 0.0),
        Vec3::new(0.0, 0.0, f32::NEG_INFINITY),
    ] {
        assert_eq!(refract(bad, Vec3::Y, 1.0, 1.5), None);
        assert_eq!(refract(good, bad, 1.0, 1.5), None);
        assert!(reflect(bad, Vec3::Y).is_nan() || bad == Vec3::ZERO);
        assert!(reflect(good, bad).is_nan() || bad == Vec3::ZERO);
    }
    assert_eq!(reflect(Vec3::ZERO, Vec3::Y), Vec3::ZERO);
}

#[test]
fn reflect_matches_reference() {
    let mut max_err = 0f64;
    let mut max_len = 0f64;
    for i in 0..2000 {
        let a = i as f32 * 0.0031;
        let d = Vec3::new(a.cos(), -(a * 1.7).sin().abs() - 0.01, (a * 0.3).sin()).normalize();
        let n = Vec3::new((a * 2.3).sin(), 1.0, (a * 0.9).cos()).normalize();
        let r = reflect(d, n);
        let (dd, nn) = (d.to_array().map(f64::from), n.to_array().map(f64::from));
        let dn: f64 = dd.iter().zip(nn).map(|(a, b)| a * b).sum();
        let want: [f64; 3] = core::array::from_fn(|i| dd[i] - 2.0 * dn * nn[i]);
        for (g, w) in r.to_array().into_iter().zip(want) {
            max_err = max_err.max((g as f64 - w).abs() / ulp(w).max(ulp(1.0) / 1048576.0));
        }
        // |r| = 1 up to the inputs' own lengths: compare with the exact |want|.
        let len = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        max_len = max_len.max((len(r.to_array().map(f64::from)) - len(want)).abs() / ulp(1.0));
        assert!(r.dot(n) * d.dot(n) <= 0.0);
    }
    eprintln!(
        "reflect: max component error {max_err:.3} ulps, | |r| - |r_exact| | {max_len:.3} ulp(1)"
    );
    assert!(max_err <= 0.5 + 1e-9);
    assert!(max_len <= 1.0);
}

// ---------------------------------------------------------------------------------------------
// Critical angle
// ---------------------------------------------------------------------------------------------

#[test]
fn critical_angle_matches_reference() {
    let mut max = 0f64;
    for (n1, n2) in PAIRS
        .into_iter()
        .chain([(1.000_000_1, 1.0), (1.0, 0.999_999_9), (1e30, 1e-30)])
    {
        let got = critical_angle(n1, n2);
        if n1 <= n2 {
            assert_eq!(got, None);
            continue;
        }
        let want = (n2 as f64 / n1 as f64).asin();
        let e = ulps(got.unwrap(), want);
        max = max.max(e);
    }
    eprintln!("critical_angle: max error {max:.3} ulps");
    assert!(max <= 0.5 + 1e-9);
    // η → 1: θc → 90°, where asin amplifies the rounding of an f32 quotient n2/n1 by
    // 1/sqrt(1 - (n2/n1)²). Measure ours against the f32 route libm::asinf(n2 / n1).
    let (mut ours, mut f32_route) = (0f64, 0f64);
    for i in 1..4000 {
        let n1 = 1.0 + i as f32 * 3.7e-6;
        let n2 = 1.0 + i as f32 * 1.3e-6;
        let want = (n2 as f64 / n1 as f64).asin();
        ours = ours.max(ulps(critical_angle(n1, n2).unwrap(), want));
        f32_route = f32_route.max(ulps(libm::asinf(n2 / n1), want));
    }
    eprintln!("critical_angle near η = 1: max error {ours:.3} ulps (libm::asinf(n2 / n1): {f32_route:.1} ulps)");
    assert!(ours <= 0.5 + 1e-9);
    assert!(f32_route > 10.0 * ours.max(0.1));
    let theta = critical_angle(1.000_000_1, 1.0).unwrap() as f64;
    let want = (1.0 / 1.000_000_119_209_289_6f64).asin();
    assert!(ulps(theta as f32, want) <= 0.5 + 1e-9 && theta < core::f64::consts::FRAC_PI_2);
    assert_eq!(critical_angle(1.5, 1.5), None);
    assert_eq!(critical_angle(1.0, 1.5), None);
}

// ---------------------------------------------------------------------------------------------
// Conductor
// ---------------------------------------------------------------------------------------------

/// pbrt's aluminium at about 650, 550 and 450 nm.
const AL_ETA: Vec3 = Vec3::new(1.657_46, 0.880_369, 0.521_229);
const AL_K: Vec3 = Vec3::new(9.223_869, 6.269_523, 4.837_001);

#[test]
fn conductor_matches_reference() {
    let mut max = 0f64;
    let metals = [
        (AL_ETA, AL_K),
        (Vec3::new(0.2, 0.92, 1.1), Vec3::new(3.9, 2.45, 2.14)), // gold-like
        (Vec3::new(0.155, 0.117, 0.138), Vec3::new(4.83, 3.12, 2.15)), // silver-like
        (Vec3::new(1.5, 2.4, 0.5), Vec3::new(1e-3, 0.5, 1e-6)),  // weakly absorbing
    ];
    for (eta, k) in metals {
        for i in 0..=20_000 {
            let c = i as f32 / 20_000.0;
            let r = fresnel_conductor(c, eta, k);
            for ((g, e), kk) in r
                .to_array()
                .into_iter()
                .zip(eta.to_array())
                .zip(k.to_array())
            {
                assert_eq!(g, fresnel_conductor_scalar(c, e, kk));
                let want = ref_conductor(c as f64, e as f64, kk as f64);
                max = max.max(ulps(g, want));
            }
        }
    }
    eprintln!("fresnel_conductor vs real-arithmetic reference: max error {max:.3} ulps");
    assert!(max <= 1.0);
}

#[test]
fn conductor_closed_forms_and_grazing() {
    // Normal incidence: ((η-1)² + k²)/((η+1)² + k²).
    for (e, k) in AL_ETA.to_array().into_iter().zip(AL_K.to_array()) {
        let (e64, k64) = (e as f64, k as f64);
        let want = ((e64 - 1.0).powi(2) + k64 * k64) / ((e64 + 1.0).powi(2) + k64 * k64);
        assert!(ulps(fresnel_conductor_scalar(1.0, e, k), want) <= 0.5 + 1e-9);
    }
    // Aluminium stays within 0.84..1 (red dips to 0.8498 near 85°) and rises to exactly 1 at grazing, monotonically near it.
    assert_eq!(fresnel_conductor(0.0, AL_ETA, AL_K), Vec3::ONE);
    let mut prev = Vec3::ONE;
    for i in 0..=1000 {
        let c = i as f32 / 1000.0;
        let r = fresnel_conductor(c, AL_ETA, AL_K);
        assert!(r.min_element() > 0.84 && r.max_element() <= 1.0, "{c} {r}");
        if c <= 0.1 {
            assert!(
                r.cmple(prev).all(),
                "not decreasing away from grazing at {c}"
            );
        }
        prev = r;
    }
}

#[test]
fn conductor_with_k_zero_is_the_dielectric() {
    let mut max = 0f64;
    for eta in [1.5f32, 1.333, 2.42, 0.8, 0.5, 1.000_000_1, 0.999_999_9] {
        for i in 0..=10_000 {
            let c = i as f32 / 10_000.0;
            let cond = fresnel_conductor_scalar(c, eta, 0.0);
            let diel = fresnel_dielectric(c, 1.0, eta);
            max = max.max((cond as f64 - diel as f64).abs() / ulp(diel as f64));
        }
    }
    eprintln!("fresnel_conductor(k = 0) vs fresnel_dielectric: max difference {max:.3} ulps");
    assert!(max <= 1.0);
    // eta < 1 (a "conductor" rarer than outside) beyond its critical angle: R = 1.
    assert_eq!(fresnel_conductor_scalar(0.1, 0.8, 0.0), 1.0);
}

#[test]
fn conductor_bad_input() {
    for (e, k) in [
        (0.0, 1.0),
        (-1.0, 1.0),
        (1.0, -1.0),
        (f32::NAN, 1.0),
        (1.0, f32::INFINITY),
        (f32::INFINITY, 0.0),
    ] {
        assert!(fresnel_conductor_scalar(0.5, e, k).is_nan(), "{e} {k}");
    }
    let r = fresnel_conductor(
        0.5,
        Vec3::new(1.5, -1.0, 1.5),
        Vec3::new(2.0, 2.0, f32::NAN),
    );
    assert!(!r.x.is_nan() && r.y.is_nan() && r.z.is_nan());
    assert!(fresnel_conductor(f32::NAN, AL_ETA, AL_K).is_nan());
}

// ---------------------------------------------------------------------------------------------
// Beer
// ---------------------------------------------------------------------------------------------

#[test]
fn beer_closed_form_and_special_cases() {
    let mut max = 0f64;
    for i in 0..=2000 {
        let s = i as f32 * 0.013;
        for x in [0.1f32, 1.0, 3.7, 50.0, 1e-20, 1e3] {
            let want = (-(s as f64) * x as f64).exp();
            max = max.max(ulps(beer_scalar(s, x), want));
        }
    }
    eprintln!("beer vs f64 exp: max error {max:.3} ulps");
    assert!(max <= 0.5 + 1e-6);
    let t = beer(Vec3::new(0.0, 1.0, 2.0), 1.0);
    assert_eq!(t.x, 1.0);
    assert!(ulps(t.y, (-1f64).exp()) <= 0.5 && ulps(t.z, (-2f64).exp()) <= 0.5);
    // Beer's law composes: T(x1 + x2) = T(x1) T(x2).
    let a = beer_scalar(0.7, 1.25) as f64 * beer_scalar(0.7, 2.5) as f64;
    assert!((beer_scalar(0.7, 3.75) as f64 - a).abs() < 2.0 * ulp(a));
    assert_eq!(beer(Vec3::ZERO, f32::INFINITY), Vec3::ONE);
    assert_eq!(beer(Vec3::splat(f32::INFINITY), 0.0), Vec3::ONE);
    assert_eq!(beer(Vec3::ONE, 0.0), Vec3::ONE);
    assert_eq!(beer(Vec3::ONE, f32::INFINITY), Vec3::ZERO);
    assert_eq!(beer_scalar(f32::INFINITY, 1e-30), 0.0);
    assert_eq!(beer_scalar(1.0, 200.0), 0.0); // underflows cleanly
    assert!(beer_scalar(1.0, 100.0) > 0.0); // subnormal, not flushed
    assert_eq!(beer_scalar(-0.0, 1.0), 1.0);
    for (s, x) in [
        (-1.0, 1.0),
        (1.0, -1.0),
        (f32::NAN, 1.0),
        (1.0, f32::NAN),
        (f32::NAN, 0.0),
        (0.0, f32::NAN),
        (f32::NEG_INFINITY, 1.0),
    ] {
        assert!(beer_scalar(s, x).is_nan(), "{s} {x}");
    }
    let m = beer(Vec3::new(1.0, -1.0, 0.0), 2.0);
    assert!(!m.x.is_nan() && m.y.is_nan() && m.z == 1.0);
}

// ---------------------------------------------------------------------------------------------
// Regressions pinned by bit pattern
// ---------------------------------------------------------------------------------------------

#[test]
fn pinned_regressions() {
    // (what, value, pinned bits, f64 reference, allowed ulps from the reference). The bits pin
    // today's rounding; the reference check says the pinned bits are the right ones.
    let c_above = f32::from_bits(((1.0f64 - (1.0f64 / 1.5).powi(2)).sqrt() as f32).to_bits() + 1);
    let unpolarized = |c, n1, n2| ref_sp(c, n1, n2).map(|(s, p, _)| 0.5 * (s + p)).unwrap();
    let pins = [
        // 8.918671280221e-2
        (
            "fresnel_dielectric(0.5, 1, 1.5)",
            fresnel_dielectric(0.5, 1.0, 1.5),
            0x3db6_a786,
            unpolarized(0.5, 1.0, 1.5),
            0.5,
        ),
        // 2.181743428068e-1
        (
            "fresnel_dielectric_sp(0.8, 1.5, 1).rs",
            fresnel_dielectric_sp(0.8, 1.5, 1.0).rs,
            0x3e5f_6918,
            ref_sp(0.8, 1.5, 1.0).unwrap().0,
            0.5,
        ),
        // 4.358899435813e-1
        (
            "fresnel_dielectric_sp(0.8, 1.5, 1).cos_t",
            fresnel_dielectric_sp(0.8, 1.5, 1.0).cos_t,
            0x3edf_2cf7,
            ref_sp(0.8, 1.5, 1.0).unwrap().2,
            0.5,
        ),
        // one ulp above the critical cosine of glass: 3.214740046795e-4
        (
            "fresnel_dielectric_sp(c_above, 1.5, 1).cos_t",
            fresnel_dielectric_sp(c_above, 1.5, 1.0).cos_t,
            0x39a8_8b83,
            ref_cos_t(c_above, 1.5, 1.0).unwrap(),
            0.5,
        ),
        // η = 1 + 2^-23 at normal incidence: 3.552713255284e-15
        (
            "fresnel_dielectric(1, 1, 1.0000001)",
            fresnel_dielectric(1.0, 1.0, 1.000_000_1),
            0x277f_fffe,
            unpolarized(1.0, 1.0, 1.000_000_1),
            0.5,
        ),
        // 0.04 + 0.96 * 0.7^5 = 0.2013472 (the polynomial runs in f32)
        (
            "schlick(0.3, 1, 1.5)",
            schlick(0.3, 1.0, 1.5),
            0x3e4e_2df4,
            0.04 + 0.96 * 0.7f64.powi(5),
            2.0,
        ),
        // asin(2/3) = 7.297276562270e-1
        (
            "critical_angle(1.5, 1)",
            critical_angle(1.5, 1.0).unwrap(),
            0x3f3a_cf6f,
            (1.0f64 / 1.5).asin(),
            0.5,
        ),
        // 9.136660873260e-1
        (
            "fresnel_conductor_scalar(0.5, Al red)",
            fresnel_conductor_scalar(0.5, AL_ETA.x, AL_K.x),
            0x3f69_e605,
            ref_conductor(0.5, AL_ETA.x as f64, AL_K.x as f64),
            0.5,
        ),
        // exp(-1.5) = 2.231301601484e-1
        (
            "beer_scalar(0.5, 3)",
            beer_scalar(0.5, 3.0),
            0x3e64_7c3c,
            (-1.5f64).exp(),
            0.5,
        ),
        // 0.6f32 / 1.5 = 4.000000158946e-1
        (
            "refract((0.6, -0.8, 0), Y, 1, 1.5).x",
            refract(Vec3::new(0.6, -0.8, 0.0), Vec3::Y, 1.0, 1.5)
                .unwrap()
                .x,
            0x3ecc_cccd,
            0.6f32 as f64 / 1.5,
            0.5,
        ),
    ];
    for (what, got, bits, want, tol) in pins {
        assert_eq!(
            got.to_bits(),
            bits,
            "{what}: {got:e} = 0x{:08x}",
            got.to_bits()
        );
        assert!(ulps(got, want) <= tol, "{what}: {got:e} vs {want:e}");
    }
}
