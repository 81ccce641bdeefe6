//! Embree 3 (Debian's libembree-dev, through the `embree3` crate) as a contender.

use std::sync::atomic::{AtomicIsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use embree3::{
    BufferUsage, BuildQuality, Device, Format, Geometry, GeometryKind, Hit8, IntersectContext,
    Ray8, RayHit, RayHit8, Scene, SceneFlags, ValidMask, ValidMaskN, INVALID_ID,
};
use whitted::trace::Triangle;
use whitted::Ray;

use crate::contenders::{Contender, Nearest};

/// How an Embree contender's scene is set up.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Default build quality and scene flags: what a user linking Embree gets.
    Default,
    /// `RTC_SCENE_FLAG_ROBUST`: Embree's robust box test and watertight (Pluecker) triangle
    /// test, the guarantees whitted's walk always gives.
    Robust,
    /// `RTC_BUILD_QUALITY_HIGH` (spatial splits, a slower build), default flags: Embree's
    /// best tree, the peer of whitted's slowest build.
    High,
}

/// An Embree scene with one triangle mesh (triangle `i` = primID `i`), set up as `mode` says.
pub struct Embree {
    mode: Mode,
    scene: Scene<'static>,
    _geometry: Geometry<'static>,
    _device: Device,
    /// Bytes Embree allocated while committing the scene (BVH and its triangle blocks).
    pub commit_bytes: usize,
    /// Wall time of `rtcCommitScene` (Embree builds with TBB on all cores).
    pub build_time: Duration,
}

/// Sets FTZ and DAZ on this thread, as Embree's documentation asks of every thread that calls
/// it (the `embree3` crate does it for the thread that creates the device).
#[allow(deprecated)]
fn ftz_daz() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: reading and writing MXCSR only changes this thread's float rounding flags.
    unsafe {
        use core::arch::x86_64::{_mm_getcsr, _mm_setcsr};
        _mm_setcsr(_mm_getcsr() | 0x8040);
    }
}

impl Embree {
    /// Builds the scene. Call it on a thread of its own: creating a device sets FTZ/DAZ on the
    /// calling thread, which would change the other contenders' arithmetic there.
    pub fn new(tris: &[Triangle], mode: Mode) -> Self {
        let device = Device::new().expect("Embree device (is libembree-dev installed?)");
        let allocated = Arc::new(AtomicIsize::new(0));
        let counter = allocated.clone();
        // Embree reports an allocation before it happens (post = false) and a release after.
        device.set_memory_monitor_function(move |bytes, _post| {
            counter.fetch_add(bytes, Ordering::Relaxed);
            true
        });
        let mut mesh = device
            .create_geometry(GeometryKind::TRIANGLE)
            .expect("triangle geometry");
        let n = u32::try_from(tris.len()).expect("too many triangles");
        mesh.set_new_buffer::<[f32; 3]>(BufferUsage::VERTEX, 0, Format::FLOAT3, 12, 3 * n as usize)
            .expect("vertex buffer")
            .iter_mut()
            .zip(tris.iter().flat_map(|t| [t.a, t.b, t.c]))
            .for_each(|(slot, v)| *slot = v.to_array());
        mesh.set_new_buffer::<[u32; 3]>(BufferUsage::INDEX, 0, Format::UINT3, 12, n as usize)
            .expect("index buffer")
            .iter_mut()
            .zip(0..n)
            .for_each(|(slot, i)| *slot = [3 * i, 3 * i + 1, 3 * i + 2]);
        let geometry = mesh.commit();
        let mut scene = device.create_scene().expect("scene");
        match mode {
            Mode::Default => {}
            Mode::Robust => scene.set_flags(scene.get_flags() | SceneFlags::ROBUST),
            Mode::High => scene.set_build_quality(BuildQuality::HIGH),
        }
        scene.attach_geometry(&geometry);
        let before = allocated.load(Ordering::Relaxed);
        let start = Instant::now();
        scene.commit();
        let build_time = start.elapsed();
        let commit_bytes = (allocated.load(Ordering::Relaxed) - before).max(0) as usize;
        device.unset_memory_monitor_function();
        Self {
            mode,
            scene,
            _geometry: geometry,
            _device: device,
            commit_bytes,
            build_time,
        }
    }
}

/// Embree's hint for a batch of rays: coherent (camera and shadow rays in pixel order) or not.
fn context(coherent: bool) -> IntersectContext {
    if coherent {
        IntersectContext::coherent()
    } else {
        IntersectContext::incoherent()
    }
}

fn embree_ray(r: &Ray) -> embree3::Ray {
    embree3::Ray::segment(r.origin.to_array(), r.dir.to_array(), r.t_min, r.t_max)
}

impl Contender for Embree {
    fn name(&self) -> &'static str {
        match self.mode {
            Mode::Default => "embree3",
            Mode::Robust => "embree3-robust",
            Mode::High => "embree3-high",
        }
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], coherent: bool) {
        let mut ctx = context(coherent);
        for (ray, o) in rays.iter().zip(out) {
            let mut rh = RayHit::from_ray(embree_ray(ray));
            self.scene.intersect(&mut ctx, &mut rh);
            *o = if rh.hit.geomID == INVALID_ID {
                Nearest::MISS
            } else {
                Nearest {
                    prim: rh.hit.primID,
                    t: rh.ray.tfar,
                }
            };
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        let mut ctx = IntersectContext::incoherent();
        for (ray, o) in rays.iter().zip(out) {
            let mut r = embree_ray(ray);
            *o = self.scene.occluded(&mut ctx, &mut r);
        }
    }

    fn thread_setup(&self) {
        ftz_daz();
    }
}

/// Embree's default scene through its 8-ray packet queries (`rtcIntersect8`, `rtcOccluded8`)
/// on consecutive rays, the peer of whitted's packet occlusion: contender `embree3-packet8`.
pub struct EmbreePacket8<'a>(pub &'a Embree);

/// Up to eight rays as an Embree packet, and its validity mask (the lanes past `rays.len()`
/// inactive).
fn embree_ray8(rays: &[Ray]) -> (Ray8, ValidMaskN<8>) {
    let mut packet = Ray8::empty();
    let mut valid = [ValidMask::Invalid; 8];
    for (i, r) in rays.iter().take(8).enumerate() {
        [packet.org_x[i], packet.org_y[i], packet.org_z[i]] = r.origin.to_array();
        [packet.dir_x[i], packet.dir_y[i], packet.dir_z[i]] = r.dir.to_array();
        packet.tnear[i] = r.t_min;
        packet.tfar[i] = r.t_max;
        valid[i] = ValidMask::Valid;
    }
    (packet, ValidMaskN::new(valid))
}

impl Contender for EmbreePacket8<'_> {
    fn name(&self) -> &'static str {
        "embree3-packet8"
    }

    fn closest(&self, rays: &[Ray], out: &mut [Nearest], coherent: bool) {
        let mut ctx = context(coherent);
        for (chunk, outs) in rays.chunks(8).zip(out.chunks_mut(8)) {
            let (ray, valid) = embree_ray8(chunk);
            let mut rh = RayHit8 {
                ray,
                hit: Hit8::new(),
            };
            self.0.scene.intersect8(&mut ctx, &mut rh, &valid);
            for (i, o) in outs.iter_mut().enumerate() {
                *o = if rh.hit.geomID[i] == INVALID_ID {
                    Nearest::MISS
                } else {
                    Nearest {
                        prim: rh.hit.primID[i],
                        t: rh.ray.tfar[i],
                    }
                };
            }
        }
    }

    fn occluded(&self, rays: &[Ray], out: &mut [bool]) {
        let mut ctx = context(true);
        for (chunk, outs) in rays.chunks(8).zip(out.chunks_mut(8)) {
            let (mut ray, valid) = embree_ray8(chunk);
            self.0.scene.occluded8(&mut ctx, &mut ray, &valid);
            // An occluded ray comes back with `tfar = -inf`.
            for (i, o) in outs.iter_mut().enumerate() {
                *o = ray.tfar[i] == f32::NEG_INFINITY;
            }
        }
    }

    fn thread_setup(&self) {
        ftz_daz();
    }
}
