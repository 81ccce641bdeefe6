//! Golden digest: every kernel entry point over a fixed input set, hashed bit for bit.
//!
//! `.ci/run` runs this test from an x86-64 baseline build and from a `-C target-cpu=x86-64-v3`
//! build (and any other target a user cares about): all must produce the same digest, which
//! proves that no FMA contraction and no instruction-set-dependent math leaks into results.
//! When a deliberate change alters results, print the new digest with
//! `WHITTED_PRINT_DIGEST=1 cargo test --test determinism -- --nocapture` and update `GOLDEN`
//! (`GOLDEN_WIDE` for the 4-wide BVH and the 4-lane triangle test, `GOLDEN_WIDE8` for the
//! 8-wide BVH, `GOLDEN_FAST` and `GOLDEN_FAST8` for their Möller–Trumbore side).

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

/// The digest of [`wide_digest`]: the 4-wide BVH and the 4-lane triangle test.
const GOLDEN_WIDE: u64 = 0x150b_789c_2b50_53c4;

/// The digest of [`wide_digest`]'s 8-wide BVH queries.
const GOLDEN_WIDE8: u64 = 0xc0c7_8739_aeed_a34e;

/// `Triangle4::closest` / `any` on random blocks (extreme values included) and the 4-wide
/// BVH's block queries over a random soup: the SIMD paths (SSE2, AVX encodings, NEON, scalar)
/// must give the same bits everywhere, like the scalar kernel above.
fn wide_digest(fast: bool) -> (u64, u64, u64) {
    let mut d = Digest(FnvHasher::default(), 0);
    let mut r = common::rng(0x5eed_0004);
    for i in 0..20_000 {
        let pick = |r: &mut common::Rng| {
            if i % 8 == 0 {
                common::extreme(r)
            } else {
                common::unit(r)
            }
        };
        let tris: Vec<(u32, [Vec3; 3])> = (0..1 + i % 4)
            .map(|k| (k as u32, [pick(&mut r), pick(&mut r), pick(&mut r)]))
            .collect();
        // Aimed near the first triangle's centroid, so that most rays hit something.
        let [a, b, c] = tris[0].1;
        let o = pick(&mut r) * 4.0;
        let ray = Ray::new(o, (a + b + c) / 3.0 + common::unit(&mut r) * 0.1 - o);
        let block = Triangle4::new(&tris);
        let pre = WatertightRay::new(&ray);
        let (closest, any) = if fast {
            (block.closest_fast(&ray), block.any_fast(&ray))
        } else {
            (block.closest(&pre, &ray), block.any(&pre, &ray))
        };
        match closest {
            None => d.0.write_u8(0),
            Some((lane, h)) => {
                d.0.write_u8(1 + lane as u8);
                d.hit(Some(h));
            }
        }
        d.0.write_u8(any as u8);
    }
    let soup: Vec<[Vec3; 3]> = (0..3000)
        .map(|_| {
            let c = common::unit(&mut r) * 3.0;
            [
                c + common::unit(&mut r) * 0.2,
                c + common::unit(&mut r) * 0.2,
                c + common::unit(&mut r) * 0.2,
            ]
        })
        .collect();
    let owned = whitted::bvh::build_bvh4(&soup, &[], whitted::bvh::BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&soup);
    let mut stack = whitted::bvh::Bvh4Stack::new();
    block_queries(&mut d, owned.as_bvh4(), &blocks, &mut stack, &mut r, fast);
    // The 8-wide BVH of the same soup, on rays of their own: its digest joins the words.
    let owned = whitted::bvh::build_bvh8(&soup, &[], whitted::bvh::BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&soup);
    let mut stack = whitted::bvh::Bvh8Stack::new();
    let mut d8 = Digest(FnvHasher::default(), 0);
    block_queries(
        &mut d8,
        owned.as_bvh8(),
        &blocks,
        &mut stack,
        &mut common::rng(0x5eed_0008),
        fast,
    );
    (d.0.finish(), d.1 + d8.1, d8.0.finish())
}

/// 20k closest-triangle and occlusion queries through a wide BVH over `blocks`, watertight or
/// (`fast`) Möller–Trumbore.
fn block_queries<const W: usize, const N: usize>(
    d: &mut Digest,
    bvh: whitted::bvh::WideBvh<'_, W>,
    blocks: &[Triangle4],
    stack: &mut whitted::bvh::WideStack<N>,
    r: &mut common::Rng,
    fast: bool,
) {
    // The validated BVH's unchecked queries must give the same answers (not hashed again).
    let valid = bvh.validated(usize::MAX).unwrap();
    for _ in 0..20_000 {
        let o = common::unit(r) * 5.0;
        let ray = Ray::new(o, common::unit(r) * 2.0 - o);
        let seg = Ray::segment(ray.origin, ray.dir, 0.0, 2.0);
        let (closest, occluded) = if fast {
            let closest = bvh.closest_triangle_fast_with(stack, &ray, blocks);
            let occluded = bvh.occluded_triangles_fast_with(stack, &seg, blocks);
            assert_eq!(
                valid.closest_triangle_fast_with(stack, &ray, blocks),
                closest
            );
            assert_eq!(
                valid.occluded_triangles_fast_with(stack, &seg, blocks),
                occluded
            );
            (closest, occluded)
        } else {
            let closest = bvh.closest_triangle_with(stack, &ray, blocks);
            let occluded = bvh.occluded_triangles_with(stack, &seg, blocks);
            assert_eq!(valid.closest_triangle_with(stack, &ray, blocks), closest);
            assert_eq!(valid.occluded_triangles_with(stack, &seg, blocks), occluded);
            (closest, occluded)
        };
        match closest {
            Ok(Some((id, h))) => {
                d.0.write_u32(id);
                d.hit(Some(h));
            }
            Ok(None) => d.0.write_u8(0),
            Err(_) => d.0.write_u8(2),
        }
        d.0.write_u8((occluded == Ok(true)) as u8);
    }
}

#[test]
fn golden_wide_digest_is_stable() {
    let (got, words, got8) = wide_digest(false);
    if std::env::var_os("WHITTED_PRINT_DIGEST").is_some() {
        println!("wide digest = {got:#018x}, 8-wide {got8:#018x}, over {words} words");
    }
    assert!(words > 200_000, "the input set shrank: {words} words");
    assert_eq!(
        got, GOLDEN_WIDE,
        "wide digest {got:#018x} differs from GOLDEN_WIDE {GOLDEN_WIDE:#018x}"
    );
    assert_eq!(
        got8, GOLDEN_WIDE8,
        "8-wide digest {got8:#018x} differs from GOLDEN_WIDE8 {GOLDEN_WIDE8:#018x}"
    );
}

/// The digest of [`wide_digest`] on the Möller–Trumbore side: `Triangle4::closest_fast`,
/// `any_fast` and the 4-wide `*_fast_with` block queries.
const GOLDEN_FAST: u64 = 0xb5a8_c17e_919a_aebd;
/// The digest of [`wide_digest`]'s 8-wide Möller–Trumbore block queries.
const GOLDEN_FAST8: u64 = 0x523e_999b_18b7_ff2a;

#[test]
fn golden_fast_digest_is_stable() {
    let (got, words, got8) = wide_digest(true);
    if std::env::var_os("WHITTED_PRINT_DIGEST").is_some() {
        println!("fast digest = {got:#018x}, 8-wide {got8:#018x}, over {words} words");
    }
    assert!(words > 200_000, "the input set shrank: {words} words");
    assert_eq!(
        got, GOLDEN_FAST,
        "fast digest {got:#018x} differs from GOLDEN_FAST {GOLDEN_FAST:#018x}"
    );
    assert_eq!(
        got8, GOLDEN_FAST8,
        "8-wide fast digest {got8:#018x} differs from GOLDEN_FAST8 {GOLDEN_FAST8:#018x}"
    );
}
