//! The traversals under test, each behind the same two queries.

use glam::Vec3A;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::RayHit;
use whitted::bvh::{Bvh, Bvh8PacketStack, Bvh8Stack, ValidWideBvh};
use whitted::trace::Triangle;
use whitted::{ray_triangle_pre, Ray, Triangle4, WatertightRay};

/// The nearest hit of one ray: the original triangle id (`MISS` for none) and `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nearest {
    pub prim: u32,
    pub t: f32,
}

impl Nearest {
    /// No hit.
    pub const MISS: Self = Self {
        prim: u32::MAX,
        t: f32::INFINITY,
    };
}

/// One traversal: nearest hits for a batch of rays, and occlusion for a batch of segments.
pub trait Contender: Sync {
    /// The JSON name (`whitted`, `obvhs-bvh2`, `obvhs-cwbvh`, `embree3`, and the variants
    /// `whitted-mt`, `whitted-1ray`, `whitted-mt-1ray`, `whitted-spatial`, `whitted-bvh4`,
    /// `whitted-bvh2`, `embree3-robust`, `embree3-high`, `embree3-packet8`).
    fn name(&self) -> &'static str;
    /// `out[i]` = nearest hit of `rays[i]` on `(t_min, t_max)`. `coherent` says the batch is
    /// camera rays (Embree takes it as a hint).
    fn closest(&self, rays: &[Ray], out: &mut [Nearest], coherent: bool);
    /// `out[i]` = anything on the segment of `rays[i]`.
    fn occluded(&self, rays: &[Ray], out: &mut [bool]);
    /// Run once on every thread that will call the queries (Embree: FTZ/DAZ, as its
    /// documentation asks).
    fn thread_setup(&self) {}
}

/// whitted's `W`-wide BVH (`Bvh8`: contender `whitted`, the kernel's fast path; `Bvh4`:
/// `whitted-bvh4`, the trace's wide path), converted once from obvhs's `Bvh2` and validated
/// once (the queries of a [`ValidWideBvh`] skip the per-node checks), with its
/// triangles in `Triangle4` blocks, four watertight tests at a time, or four Möller–Trumbore
/// tests when `fast` (`whitted-mt`), 8-wide in packets of up to eight consecutive rays
/// (`closest_triangles_packets`, `occluded_triangles_packets`), ray by ray otherwise
/// (`closest_triangle_with`, `occluded_triangles_with`).
pub struct WhittedWide<'a, const W: usize> {
    pub bvh: ValidWideBvh<'a, W>,
    pub blocks: &'a [Triangle4],
    pub fast: bool,
    /// Closest hits and occlusion in packets of up to eight consecutive rays
    /// (`closest_triangles_packets`, `occluded_triangles_packets` and their Möller–Trumbore
    /// twins); `false`: ray by ray (`whitted-1ray`, `whitted-mt-1ray`).
    pub packets: bool,
    /// The tree is the `--with-spatial` one (`whitted-spatial`: `BuildQuality::Spatial`).
    pub spatial: bool,
}

impl<const W: usize> Contender for WhittedWide<'_, W> {
    fn name(&self) -> &'static str {
        match (W, self.fast, self.packets) {
            _ if self.spatial => "whitted-spatial",
            (8, false, true) => "whitted",
            (8, true, true) => "whitted-mt",
            (8, false, false) => "whitted-1ray",
            (8, true, false) => "whitted-mt-1ray",
            (_, false, _) => "whitted-bvh4",
            (_, true, _) => "whitted-bvh4-mt",
        }
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], _coherent: bool) {
        match (self.fast, self.packets) {
            (false, true) => self.closest_packets::<false>(rays, out),
            (true, true) => self.closest_packets::<true>(rays, out),
            (false, false) => self.closest_loop::<false>(rays, out),
            (true, false) => self.closest_loop::<true>(rays, out),
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        match (self.fast, self.packets) {
            (false, true) => self.occluded_packets::<false>(rays, out),
            (true, true) => self.occluded_packets::<true>(rays, out),
            (false, false) => self.occluded_loop::<false>(rays, out),
            (true, false) => self.occluded_loop::<true>(rays, out),
        }
    }
}

impl<const W: usize> WhittedWide<'_, W> {
    /// The closest-hit loop of one triangle test (`FAST`: Möller–Trumbore), a function of
    /// its own for each: with both tests in one loop, the code of one changed the other's
    /// register allocation (0.4-0.9 % of the watertight queries' instructions moved with an
    /// edit of the Möller–Trumbore path alone; docs/performance.md, phase 15).
    #[inline(never)]
    fn closest_loop<const FAST: bool>(&self, rays: &[Ray], out: &mut [Nearest]) {
        let mut stack = Bvh8Stack::new();
        for (ray, o) in rays.iter().zip(out) {
            let hit = if FAST {
                self.bvh
                    .closest_triangle_fast_with(&mut stack, ray, self.blocks)
            } else {
                self.bvh.closest_triangle_with(&mut stack, ray, self.blocks)
            };
            // The whole answer, as Embree's library writes its whole hit: with only the id
            // and `t` read, the compiler dropped the rest of the hit's finishing (its point
            // and unit normal), 4-5 % of the time (docs/performance.md, phase 21).
            let hit = core::hint::black_box(hit);
            *o = match hit {
                Ok(Some((prim, h))) => Nearest { prim, t: h.t },
                _ => Nearest::MISS,
            };
        }
    }

    /// The occlusion loop of one triangle test, as [`WhittedWide::closest_loop`].
    #[inline(never)]
    fn occluded_loop<const FAST: bool>(&self, rays: &[Ray], out: &mut [bool]) {
        let mut stack = Bvh8Stack::new();
        for (ray, o) in rays.iter().zip(out) {
            let hit = if FAST {
                self.bvh
                    .occluded_triangles_fast_with(&mut stack, ray, self.blocks)
            } else {
                self.bvh
                    .occluded_triangles_with(&mut stack, ray, self.blocks)
            };
            *o = hit.unwrap_or(false);
        }
    }

    /// The closest hits of one triangle test in packets, as [`WhittedWide::closest_loop`]:
    /// 64 rays at a time (eight packets), into a buffer of the queries' answers.
    #[inline(never)]
    fn closest_packets<const FAST: bool>(&self, rays: &[Ray], out: &mut [Nearest]) {
        let mut scratch = Bvh8PacketStack::new();
        let mut answers = [None; 64];
        for (rays, out) in rays.chunks(64).zip(out.chunks_mut(64)) {
            let answers = &mut answers[..rays.len()];
            let status = if FAST {
                self.bvh
                    .closest_triangles_fast_packets(&mut scratch, rays, self.blocks, answers)
            } else {
                self.bvh
                    .closest_triangles_packets(&mut scratch, rays, self.blocks, answers)
            };
            status.expect("a validated tree over its own blocks");
            for (o, a) in out.iter_mut().zip(answers.iter()) {
                *o = match a {
                    Some((prim, h)) => Nearest {
                        prim: *prim,
                        t: h.t,
                    },
                    None => Nearest::MISS,
                };
            }
        }
    }

    /// The occlusion of one triangle test in packets, as [`WhittedWide::closest_loop`].
    #[inline(never)]
    fn occluded_packets<const FAST: bool>(&self, rays: &[Ray], out: &mut [bool]) {
        let mut scratch = Bvh8PacketStack::new();
        let status = if FAST {
            self.bvh
                .occluded_triangles_fast_packets(&mut scratch, rays, self.blocks, out)
        } else {
            self.bvh
                .occluded_triangles_packets(&mut scratch, rays, self.blocks, out)
        };
        status.expect("a validated tree over its own blocks");
    }
}

/// whitted's kernel over obvhs's `Bvh2` nodes (zero-copy `Bvh` view), watertight triangles
/// with the per-ray precomputation ([`WatertightRay`]) built once per ray.
pub struct Whitted<'a> {
    pub bvh: Bvh<'a>,
    pub tris: &'a [Triangle],
}

impl Contender for Whitted<'_> {
    fn name(&self) -> &'static str {
        "whitted-bvh2"
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], _coherent: bool) {
        for (ray, o) in rays.iter().zip(out) {
            // The watertight test's per-ray shear, once per ray (ray_triangle would redo it
            // per triangle; the results are the same bits).
            let pre = WatertightRay::new(ray);
            let hit = self.bvh.closest_hit(ray, |id, r| {
                let t = self.tris.get(id as usize)?;
                ray_triangle_pre(&pre, r, t.a, t.b, t.c)
            });
            // The whole answer (see `WhittedWide::closest_loop`).
            let hit = core::hint::black_box(hit);
            *o = match hit {
                Ok(Some((prim, h))) => Nearest { prim, t: h.t },
                _ => Nearest::MISS,
            };
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        for (ray, o) in rays.iter().zip(out) {
            let pre = WatertightRay::new(ray);
            *o = self
                .bvh
                .any_hit(ray, |id| {
                    self.tris
                        .get(id as usize)
                        .is_some_and(|t| ray_triangle_pre(&pre, ray, t.a, t.b, t.c).is_some())
                })
                .unwrap_or(false);
        }
    }
}

/// The triangles in a BVH's leaf order, as obvhs's examples lay them out (no indirection).
pub fn obvhs_triangles(
    tris: &[Triangle],
    primitive_indices: &[u32],
) -> Vec<obvhs::triangle::Triangle> {
    primitive_indices
        .iter()
        .map(|&i| {
            let t = tris[i as usize];
            obvhs::triangle::Triangle {
                v0: t.a.into(),
                v1: t.b.into(),
                v2: t.c.into(),
            }
        })
        .collect()
}

fn obvhs_ray(r: &Ray) -> obvhs::ray::Ray {
    obvhs::ray::Ray::new(Vec3A::from(r.origin), Vec3A::from(r.dir), r.t_min, r.t_max)
}

/// obvhs's own `Bvh2::ray_traverse` / `ray_traverse_miss` with its `Triangle::intersect`
/// (Möller–Trumbore), triangles in leaf order.
pub struct ObvhsBvh2<'a> {
    pub bvh: &'a Bvh2,
    pub tris: Vec<obvhs::triangle::Triangle>,
}

impl Contender for ObvhsBvh2<'_> {
    fn name(&self) -> &'static str {
        "obvhs-bvh2"
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], _coherent: bool) {
        for (ray, o) in rays.iter().zip(out) {
            let mut hit = RayHit::none();
            *o = if self
                .bvh
                .ray_traverse(obvhs_ray(ray), &mut hit, |r, id| self.tris[id].intersect(r))
            {
                Nearest {
                    prim: self.bvh.primitive_indices[hit.primitive_id as usize],
                    t: hit.t,
                }
            } else {
                Nearest::MISS
            };
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        for (ray, o) in rays.iter().zip(out) {
            *o = !self
                .bvh
                .ray_traverse_miss(obvhs_ray(ray), |r, id| self.tris[id].intersect(r));
        }
    }
}

/// obvhs's own compressed wide BVH (`CwBvh::ray_traverse` / `ray_traverse_miss`), built with
/// the same PLOC parameters, triangles in its leaf order.
pub struct ObvhsCwBvh {
    pub bvh: CwBvh,
    pub tris: Vec<obvhs::triangle::Triangle>,
}

impl Contender for ObvhsCwBvh {
    fn name(&self) -> &'static str {
        "obvhs-cwbvh"
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], _coherent: bool) {
        for (ray, o) in rays.iter().zip(out) {
            let mut hit = RayHit::none();
            *o = if self
                .bvh
                .ray_traverse(obvhs_ray(ray), &mut hit, |r, id| self.tris[id].intersect(r))
            {
                Nearest {
                    prim: self.bvh.primitive_indices[hit.primitive_id as usize],
                    t: hit.t,
                }
            } else {
                Nearest::MISS
            };
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        for (ray, o) in rays.iter().zip(out) {
            *o = !self
                .bvh
                .ray_traverse_miss(obvhs_ray(ray), |r, id| self.tris[id].intersect(r));
        }
    }
}
