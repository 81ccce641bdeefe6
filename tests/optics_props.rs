//! Property tests of the optical identities: Snell's law, |reflect(d)| = 1, reciprocity
//! F(θi, n1, n2) = F(θt, n2, n1), R + T = 1 with T from the Fresnel transmission amplitudes,
//! and refract(refract(d, n1 → n2), n2 → n1) = d. Tolerances are derived from the rounding of
//! the f32 inputs, so each property can fail.

use proptest::prelude::*;
use whitted::{fresnel_dielectric, fresnel_dielectric_sp, reflect, refract, Vec3};

const CASES: u32 = 4000;

/// The spacing of f32 at |x|.
fn ulp(x: f64) -> f64 {
    let f = (x.abs() as f32).min(f32::MAX);
    (f32::from_bits(f.to_bits() + 1) as f64) - f as f64
}

fn f64s(v: Vec3) -> [f64; 3] {
    v.to_array().map(f64::from)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn len(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// A unit vector (normalized in f32, as callers produce them).
fn unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not too short", |(x, y, z)| x * x + y * y + z * z > 0.01)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

/// Index pairs: ordinary media both ways, and ratios within a few ulps of 1.
fn indices() -> impl Strategy<Value = (f32, f32)> {
    prop_oneof![
        3 => (1.0f32..3.0, 1.0f32..3.0),
        1 => (1.0f32..3.0, -8i32..=8).prop_map(|(n, k)| (n, f32::from_bits((n.to_bits() as i32 + k) as u32))),
    ]
}

/// |cos θi| in [0, 1], with extra weight at grazing and normal incidence.
fn cosine() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => 0.0f32..=1.0,
        1 => (0u32..40).prop_map(|e| 2f32.powi(-(e as i32))),
        1 => (1u32..24).prop_map(|e| 1.0 - 2f32.powi(-(e as i32))),
        1 => Just(0.0f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// n1 sin θi = n2 sin θt, the transmitted ray lies in the plane of incidence on the far side,
    /// and refract's None is exactly the Fresnel TIR for cos θi = |d·n|.
    #[test]
    fn snell_law(d in unit(), n in unit(), (n1, n2) in indices()) {
        let t = refract(d, n, n1, n2);
        let ci = d.dot(n).abs().min(1.0);
        prop_assert_eq!(t.is_none(), fresnel_dielectric_sp(ci, n1, n2).is_tir());
        let (dd, nn) = (f64s(d), f64s(n));
        let sin_i = len(cross(dd, nn)) / (len(dd) * len(nn));
        let Some(t) = t else {
            // TIR only where Snell's law has no solution (up to the rounding of the inputs).
            prop_assert!(n1 > n2);
            prop_assert!(n1 as f64 * sin_i >= n2 as f64 * (1.0 - 1e-6));
            return Ok(());
        };
        let tt = f64s(t);
        let sin_t = len(cross(tt, nn)) / (len(tt) * len(nn));
        // 1e-6 covers the unit-length rounding of d, n and t (a few 1e-7 each).
        let tol = 1e-6 * (n1.max(n2) as f64);
        prop_assert!((n1 as f64 * sin_i - n2 as f64 * sin_t).abs() <= tol,
            "n1 sin_i = {}, n2 sin_t = {}", n1 as f64 * sin_i, n2 as f64 * sin_t);
        prop_assert!(dot(cross(dd, nn), tt).abs() <= 1e-6, "not coplanar");
        prop_assert!(dot(tt, nn) * dot(dd, nn) >= 0.0, "not on the far side");
        // |t| = 1 only up to the rounding of the inputs, which η amplifies: with
        // k = η cos θi - cos θt (cos θi the f32 |d·n|, as refract takes it) the exact
        // |η d + k n|² is 1 + η² (|d|² - 1) + k² (|n|² - 1) + 2 η k (cos θi - |d·n|), and each
        // output component is rounded once more (a relative 2^-24). So the bound is derived
        // per case (at η ≈ 3 near the critical angle the inputs' terms reach 1.1e-6).
        let eta = n1 as f64 / n2 as f64;
        let c = ci as f64;
        let cos_t = (c * c + (1.0 - eta * eta) * (1.0 - c) * (1.0 + c)).max(0.0).sqrt();
        let k = eta * c - cos_t;
        let inputs = eta * eta * (dot(dd, dd) - 1.0).abs()
            + k * k * (dot(nn, nn) - 1.0).abs()
            + 2.0 * eta * k.abs() * (c - dot(dd, nn).abs()).abs();
        let len_tol = 0.5 * inputs + 4.0 * ulp(1.0);
        prop_assert!((len(tt) - 1.0).abs() <= len_tol, "|t| = {}, bound {}", len(tt), len_tol);
    }

    /// |reflect(d)| = 1 for unit d and n, to 1 ulp of the exact |D - 2(D·N)N| of the f32
    /// inputs, which is itself within 8 ulps of 1 (the inputs are only unit up to rounding).
    #[test]
    fn reflect_keeps_unit_length(d in unit(), n in unit()) {
        let r = reflect(d, n);
        let (dd, nn) = (f64s(d), f64s(n));
        let dn = dot(dd, nn);
        let exact = len([dd[0] - 2.0 * dn * nn[0], dd[1] - 2.0 * dn * nn[1], dd[2] - 2.0 * dn * nn[2]]);
        let got = len(f64s(r));
        prop_assert!((got - exact).abs() <= ulp(1.0), "|r| = {got}, exact {exact}");
        prop_assert!((got - 1.0).abs() <= 8.0 * ulp(1.0), "|r| = {got}");
        // and the angle of reflection equals the angle of incidence: exactly,
        // r·n + d·n = 2(d·n)(1 - |n|²), plus the rounding of r's components.
        let inherent = 2.0 * dn.abs() * (1.0 - dot(nn, nn)).abs();
        prop_assert!((dot(f64s(r), nn) + dn).abs() <= inherent + 2.0 * ulp(1.0));
    }

    /// Reciprocity: F(θi, n1, n2) = F(θt, n2, n1). cos θt is rounded to f32, so the reverse
    /// reflectance is checked against the range of F over cos θt ± 1 ulp, plus 2 ulps.
    #[test]
    fn fresnel_is_reciprocal(c in cosine(), (n1, n2) in indices()) {
        let f = fresnel_dielectric_sp(c, n1, n2);
        if f.is_tir() {
            return Ok(()); // no transmitted ray to reverse
        }
        let forward = fresnel_dielectric(c, n1, n2) as f64;
        let ct = f.cos_t;
        let around = [f32::from_bits(ct.to_bits().saturating_sub(1)), ct, f32::from_bits(ct.to_bits() + 1)]
            .map(|x| fresnel_dielectric(x.min(1.0), n2, n1) as f64);
        let lo = around.iter().cloned().fold(f64::INFINITY, f64::min) - 2.0 * ulp(forward);
        let hi = around.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 2.0 * ulp(forward);
        prop_assert!(lo <= forward && forward <= hi, "F = {forward}, reverse in [{lo}, {hi}]");
    }

    /// R + T = 1 per polarization, with T from the transmission amplitudes
    /// t_s = 2 n1 cos θi/(n1 cos θi + n2 cos θt), t_p = 2 n1 cos θi/(n2 cos θi + n1 cos θt),
    /// T = (n2 cos θt)/(n1 cos θi) |t|², and cos θt from Snell's law in f64 (independent of the
    /// code under test).
    #[test]
    fn energy_is_conserved(c in cosine(), (n1, n2) in indices()) {
        prop_assume!(c > 0.0);
        let f = fresnel_dielectric_sp(c, n1, n2);
        let (ci, a, b) = (c as f64, n1 as f64, n2 as f64);
        let sin_t = a / b * ((1.0 - ci) * (1.0 + ci)).sqrt();
        if sin_t >= 1.0 {
            prop_assume!(sin_t > 1.0 + 1e-12); // not on the knife edge of the f64 predicate
            prop_assert!(f.is_tir());
            prop_assert_eq!(fresnel_dielectric(c, n1, n2), 1.0);
            return Ok(());
        }
        prop_assume!(sin_t < 1.0 - 1e-12);
        prop_assert!(!f.is_tir());
        let ct = ((1.0 - sin_t) * (1.0 + sin_t)).sqrt();
        let ts = 2.0 * a * ci / (a * ci + b * ct);
        let tp = 2.0 * a * ci / (b * ci + a * ct);
        let w = (b * ct) / (a * ci);
        let (t_s, t_p) = (w * ts * ts, w * tp * tp);
        let (rs, rp) = (f.rs as f64, f.rp as f64);
        prop_assert!((rs + t_s - 1.0).abs() <= ulp(rs) + 1e-9, "R_s + T_s = {}", rs + t_s);
        prop_assert!((rp + t_p - 1.0).abs() <= ulp(rp) + 1e-9, "R_p + T_p = {}", rp + t_p);
        let r = fresnel_dielectric(c, n1, n2) as f64;
        prop_assert!((r + 0.5 * (t_s + t_p) - 1.0).abs() <= ulp(r) + 1e-9);
    }

    /// Through a slab and back: refract(refract(d, n, n1, n2), n, n2, n1) = d. The back
    /// refraction recovers cos θi from cos²θi = 1 - (n2/n1)²(1 - cos²θt), so an error ε in
    /// t·n (a few ulps of 1: t, n are unit only up to rounding) becomes (n2/n1)² cos θt ε/cos θi;
    /// the tolerance is that with ε = 4 ulps. cos θi >= 0.01 keeps the reverse off the knife
    /// edge of TIR.
    #[test]
    fn refraction_is_reversible(d in unit(), n in unit(), (n1, n2) in indices()) {
        let ci = d.dot(n).abs();
        prop_assume!(ci >= 0.01);
        let Some(t) = refract(d, n, n1, n2) else { return Ok(()) };
        let back = refract(t, n, n2, n1);
        prop_assert!(back.is_some(), "reverse TIR at cos_i {ci}");
        let back = back.unwrap();
        let err = (back - d).length() as f64;
        let eta_back = n2 as f64 / n1 as f64;
        let tol = 1e-6 + eta_back * eta_back * 4.0 * ulp(1.0) / ci as f64;
        prop_assert!(err <= tol, "|back - d| = {err:e} > {tol:e} at cos_i {ci}");
    }
}
