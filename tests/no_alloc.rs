//! Proof that kernel calls never allocate: a counting global allocator wraps the system one,
//! and every entry point runs over the shared input set while the count must stay at zero.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use whitted::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: defers to `System`, only counting calls on the current thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn optics_and_intersections_never_allocate() {
    // Inputs are generated up front: only the kernel calls run while counting.
    let mut r = common::rng(7);
    let inputs: Vec<_> = (0..5_000)
        .map(|_| {
            (
                common::extreme(&mut r),
                common::unit(&mut r),
                common::unit(&mut r),
                common::index(&mut r),
                common::index(&mut r),
            )
        })
        .collect();
    let before = allocations();
    let mut sink = 0.0f32;
    for &(o, d, n, n1, n2) in &inputs {
        let ray = Ray::new(o, d);
        let hits = [
            ray_sphere(&ray, Vec3::ZERO, 1.0),
            ray_sphere_naive(&ray, Vec3::ZERO, 1.0),
            ray_triangle(&ray, n, -n, Vec3::X),
            ray_triangle_fast(&ray, n, -n, Vec3::X),
            ray_plane(&ray, n, 0.0),
        ];
        for h in hits.into_iter().flatten() {
            sink += h.t;
        }
        let block = Triangle4::new(&[(0, [n, -n, Vec3::X]), (1, [Vec3::ZERO, d, n])]);
        let pre = WatertightRay::new(&ray);
        sink += block.closest(&pre, &ray).map_or(0.0, |(_, h)| h.t);
        sink += block.any(&pre, &ray) as u8 as f32;
        let c = d.dot(n).abs();
        sink += reflect(d, n).x + refract(d, n, n1, n2).map_or(0.0, |t| t.y);
        sink += critical_angle(n1, n2).unwrap_or(0.0);
        sink += fresnel_dielectric(c, n1, n2) + schlick(c, n1, n2);
        sink += fresnel_dielectric_sp(c, n1, n2).rp;
        sink += fresnel_conductor(c, Vec3::splat(n1), Vec3::splat(n2)).z;
        sink += beer(Vec3::splat(n1), c).x;
    }
    let after = allocations();
    std::hint::black_box(sink);
    assert_eq!(
        after - before,
        0,
        "kernel calls allocated {} times",
        after - before
    );
}

/// Renders `demo` (made at 40x30) into `rgb` with its camera and options.
fn render_40x30(
    ps: &whitted::trace::PreparedScene<'_>,
    demo: &whitted::scenes::Demo,
    rgb: &mut [f32],
    stats: &mut whitted::trace::TraceStats,
) {
    whitted::trace::render_rows(ps, &demo.camera, &demo.options, 40, 30, 0, 30, rgb, stats)
        .unwrap();
}

#[test]
fn tracing_a_scene_never_allocates() {
    // Scene building (BVH, vectors) allocates on the host side; the trace itself must not.
    let demo = whitted::scenes::whitted_1980(40, 30);
    let mut rgb = vec![0.0f32; 3 * 40 * 30];
    let mut stats = whitted::trace::TraceStats::default();
    let before = allocations();
    let ps = demo.scene.scene().prepare().unwrap();
    render_40x30(&ps, &demo, &mut rgb, &mut stats);
    let after = allocations();
    assert!(
        stats.transmission_rays > 0 && stats.shadow_rays > 0,
        "the scene exercised little: {stats:?}"
    );
    assert_eq!(
        after - before,
        0,
        "prepare + render allocated {} times",
        after - before
    );
}

#[test]
fn the_counter_counts() {
    // The proof above is only worth something if the allocator really counts.
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(allocations() - before, 1);
    drop(v);
}

#[test]
fn the_wide_bvhs_never_allocate() {
    // The renderer on the 8-wide BVH (OwnedScene's) and on a 4-wide one (its traversal stacks
    // are made lazily, on the stack), and the block queries of both.
    let mut demo = whitted::scenes::whitted_1980(40, 30);
    demo.scene.wide_bvh = true;
    demo.scene.build();
    assert!(demo.scene.scene().bvh8.is_some());
    let owned4 = whitted::bvh::OwnedBvh4::from_bvh(&demo.scene.bvh().unwrap().as_bvh()).unwrap();
    let corners: Vec<[Vec3; 3]> = demo
        .scene
        .triangles
        .iter()
        .map(|t| [t.a, t.b, t.c])
        .collect();
    let blocks4 = owned4.triangle_blocks(&corners);
    let tris: Vec<[Vec3; 3]> = (0..64)
        .map(|i| {
            let z = -1.0 - i as f32 * 0.1;
            [
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(1.0, -1.0, z),
                Vec3::new(0.0, 1.0, z),
            ]
        })
        .collect();
    let owned = whitted::bvh::build_bvh4(&tris, &[], whitted::bvh::BuildQuality::Medium);
    let blocks = owned.triangle_blocks(&tris);
    let owned8 = whitted::bvh::build_bvh8(&tris, &[], whitted::bvh::BuildQuality::Medium);
    let blocks8 = owned8.triangle_blocks(&tris);
    let mut rgb = vec![0.0f32; 3 * 40 * 30];
    let mut stats = whitted::trace::TraceStats::default();
    let mut stats4 = whitted::trace::TraceStats::default();
    let mut scratch = whitted::bvh::Bvh8PacketStack::new();
    let before = allocations();
    let ps = demo.scene.scene().prepare().unwrap();
    render_40x30(&ps, &demo, &mut rgb, &mut stats);
    let scene4 = whitted::trace::Scene {
        bvh8: None,
        bvh4: Some(whitted::trace::SceneBvh4 {
            bvh: owned4.as_bvh4(),
            triangle_blocks: &blocks4,
        }),
        ..demo.scene.scene()
    };
    let ps4 = scene4.prepare().unwrap();
    render_40x30(&ps4, &demo, &mut rgb, &mut stats4);
    let ray = whitted::Ray::new(Vec3::ZERO, -Vec3::Z);
    let (bvh, bvh8) = (owned.as_bvh4(), owned8.as_bvh8());
    let hit = bvh.closest_triangle(&ray, &blocks).unwrap();
    let hit8 = bvh8.closest_triangle(&ray, &blocks8).unwrap();
    let blocked = bvh.occluded_triangles(&ray, &blocks).unwrap()
        && bvh8.occluded_triangles(&ray, &blocks8).unwrap();
    let validated = bvh.validate(tris.len()).and(bvh8.validate(tris.len()));
    // The packet queries, on a scratch made before the count starts.
    let valid8 = bvh8.validated(tris.len()).unwrap();
    let rays: [whitted::Ray; 11] =
        std::array::from_fn(|i| whitted::Ray::new(Vec3::new(0.05 * i as f32, 0.0, 0.0), -Vec3::Z));
    let mut packets = [[false; 11]; 2];
    let packets_ok = valid8
        .occluded_triangles_packets(&mut scratch, &rays, &blocks8, &mut packets[0])
        .and(valid8.occluded_triangles_fast_packets(
            &mut scratch,
            &rays,
            &blocks8,
            &mut packets[1],
        ));
    // And the closest-hit packet queries.
    let mut nearest = [[None; 11]; 2];
    let nearest_ok = valid8
        .closest_triangles_packets(&mut scratch, &rays, &blocks8, &mut nearest[0])
        .and(valid8.closest_triangles_fast_packets(&mut scratch, &rays, &blocks8, &mut nearest[1]));
    let after = allocations();
    assert!(packets_ok.is_ok() && packets == [[true; 11]; 2]);
    assert!(nearest_ok.is_ok());
    for n in nearest.iter().flatten() {
        assert_eq!(n.map(|(id, h)| (id, h.t)), Some((0, 1.0)));
    }
    assert_eq!(hit.map(|(id, h)| (id, h.t)), Some((0, 1.0)));
    assert_eq!(hit8.map(|(id, h)| (id, h.t)), Some((0, 1.0)));
    assert!(blocked && validated.is_ok() && stats.transmission_rays > 0);
    assert_eq!(stats, stats4);
    assert_eq!(after - before, 0, "allocated {} times", after - before);
}
