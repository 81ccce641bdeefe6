//! Golden digest: every kernel entry point over a fixed input set, hashed bit for bit.
//!
//! `.ci/run` runs this test from an x86-64 baseline build and from a `-C target-cpu=x86-64-v3`
//! build (and any other target a user cares about): all must produce the same digest, which
//! proves that no FMA contraction and no instruction-set-dependent math leaks into results.
//! When a deliberate change alters results, print the new digest with
//! `WHITTED_PRINT_DIGEST=1 cargo test --test determinism -- --nocapture` and update `GOLDEN`.

mod common;

use std::hash::Hasher;

use fnv::FnvHasher;
use whitted::*;

/// The digest of [`digest`] over the fixed input set.
const GOLDEN: u64 = 0xf460_9367_e2db_e7b5;

struct Digest(FnvHasher, u64);

impl Digest {
    fn f(&mut self, x: f32) {
        self.0.write_u32(x.to_bits());
        self.1 += 1;
    }
    fn v(&mut self, v: Vec3) {
        self.f(v.x);
        self.f(v.y);
        self.f(v.z);
    }
    fn hit(&mut self, h: Option<Hit>) {
        match h {
            None => self.0.write_u8(0),
            Some(h) => {
                self.0.write_u8(1);
                self.f(h.t);
                self.v(h.point);
                self.v(h.normal);
                self.f(h.u);
                self.f(h.v);
            }
        }
    }
    fn opt_v(&mut self, v: Option<Vec3>) {
        match v {
            None => self.0.write_u8(0),
            Some(v) => self.v(v),
        }
    }
}

fn digest() -> (u64, u64) {
    let mut d = Digest(FnvHasher::default(), 0);
    let mut r = common::rng(0x5eed_1980);
    for i in 0..20_000 {
        let extreme = i % 8 == 0;
        let (o, dir) = if extreme {
            (common::extreme(&mut r), common::extreme(&mut r))
        } else if i % 8 == 1 {
            (common::wide(&mut r), common::unit(&mut r))
        } else {
            (common::unit(&mut r) * 4.0, common::unit(&mut r))
        };
        let ray = Ray::new(o, dir);
        let (a, b, c) = (
            common::unit(&mut r),
            common::unit(&mut r),
            common::unit(&mut r),
        );
        d.hit(ray_sphere(&ray, Vec3::ZERO, 1.0));
        d.hit(ray_sphere_naive(&ray, Vec3::ZERO, 1.0));
        d.hit(ray_triangle(&ray, a, b, c));
        d.hit(ray_triangle_fast(&ray, a, b, c));
        d.hit(ray_plane(&ray, a, 0.25));

        let n = common::unit(&mut r);
        let (n1, n2) = (common::index(&mut r), common::index(&mut r));
        let cos_i = (-dir.dot(n)).abs();
        d.v(reflect(dir, n));
        d.opt_v(refract(dir.normalize_or_zero(), n, n1, n2));
        d.f(critical_angle(n1, n2).unwrap_or(-1.0));
        let f = fresnel_dielectric_sp(cos_i, n1, n2);
        d.f(f.rs);
        d.f(f.rp);
        d.f(f.cos_t);
        d.f(fresnel_dielectric(cos_i, n1, n2));
        d.f(schlick(cos_i, n1, n2));
        d.v(fresnel_conductor(
            cos_i,
            Vec3::new(n1, n2, 1.2),
            Vec3::new(3.9, 2.4, n1),
        ));
        d.v(beer(Vec3::new(n1, n2, 0.1), cos_i * 10.0));
    }
    // The whole trace: Whitted's scene, every pixel's radiance.
    let demo = whitted::scenes::whitted_1980(48, 36);
    let ps = demo.scene.scene().prepare().unwrap();
    let mut rgb = vec![0.0f32; 3 * 48 * 36];
    let mut stats = whitted::trace::TraceStats::default();
    whitted::trace::render_rows(
        &ps,
        &demo.camera,
        &demo.options,
        48,
        36,
        0,
        36,
        &mut rgb,
        &mut stats,
    )
    .unwrap();
    for c in rgb {
        d.f(c);
    }
    (d.0.finish(), d.1)
}

#[test]
fn golden_digest_is_stable() {
    let (got, words) = digest();
    if std::env::var_os("WHITTED_PRINT_DIGEST").is_some() {
        println!("digest = {got:#018x} over {words} words");
    }
    assert!(words > 300_000, "the input set shrank: {words} words");
    assert_eq!(
        got, GOLDEN,
        "digest {got:#018x} differs from GOLDEN {GOLDEN:#018x}"
    );
}
