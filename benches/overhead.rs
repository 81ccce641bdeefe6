//! What the general trace costs on a scene that needs none of its machinery: an opaque,
//! diffuse scene rendered by `trace()` and by a minimal hand-written loop of the same model
//! (closest hit, one shadow ray per light, Lambert, the seed's ambient). Both must produce the
//! same image (checked before timing).
//!
//! `cargo bench --bench overhead`

use std::hint::black_box;

use whitted::bvh::{BuildQuality, Bvh};
use whitted::trace::{
    trace, Camera, Light, Material, OwnedScene, Plane, PreparedScene, Sphere, TraceOptions,
    TraceStats,
};
use whitted::{offset_ray_origin, ray_plane, ray_sphere, Ray, Vec3};

const W: u32 = 160;
const H: u32 = 120;

fn scene() -> OwnedScene {
    let mut s = OwnedScene::default();
    let grey = s.add_material(Material {
        k_a: 0.5,
        ..Material::diffuse(Vec3::splat(0.7))
    });
    let red = s.add_material(Material {
        k_a: 0.5,
        ..Material::diffuse(Vec3::new(0.8, 0.2, 0.2))
    });
    s.add_plane(
        Plane {
            normal: Vec3::Y,
            offset: 0.0,
        },
        grey,
    );
    for i in 0..5 {
        for j in 0..5 {
            let c = Vec3::new(i as f32 * 1.2 - 2.4, 0.5, -2.0 - j as f32 * 1.2);
            s.add_sphere(
                Sphere {
                    center: c,
                    radius: 0.5,
                },
                if (i + j) % 2 == 0 { red } else { grey },
            );
        }
    }
    s.lights.push(Light {
        position: Vec3::new(-3.0, 6.0, 2.0),
        intensity: Vec3::splat(0.6),
    });
    s.lights.push(Light {
        position: Vec3::new(4.0, 5.0, 0.0),
        intensity: Vec3::splat(0.4),
    });
    s.ambient = Vec3::splat(0.2);
    s.quality = BuildQuality::Medium;
    s.build();
    s
}

fn camera() -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 2.5, 3.0),
        Vec3::new(0.0, 0.3, -4.0),
        Vec3::Y,
        50.0,
        W as f32 / H as f32,
    )
}

fn render_general(ps: &PreparedScene<'_>, cam: &Camera, out: &mut [Vec3]) {
    let opts = TraceOptions::default();
    let mut stats = TraceStats::default();
    for y in 0..H {
        for x in 0..W {
            out[(y * W + x) as usize] =
                trace(ps, &cam.pixel_ray(x, y, W, H), &opts, &mut stats).unwrap();
        }
    }
}

/// The same model with nothing else: what a hand-written tracer for this scene would do.
struct Minimal<'a> {
    bvh: Bvh<'a>,
    spheres: &'a [Sphere],
    sphere_materials: &'a [u32],
    planes: &'a [Plane],
    plane_materials: &'a [u32],
    materials: &'a [Material],
    lights: &'a [Light],
    ambient: Vec3,
}

impl Minimal<'_> {
    fn closest(&self, ray: &Ray) -> Option<(whitted::Hit, u32)> {
        let found = self
            .bvh
            .closest_hit(ray, |id, r| {
                let s = self.spheres[id as usize];
                ray_sphere(r, s.center, s.radius)
            })
            .unwrap();
        let mut best = found.map(|(id, h)| (h, self.sphere_materials[id as usize]));
        for (p, &m) in self.planes.iter().zip(self.plane_materials) {
            let r = Ray {
                t_max: best.map_or(ray.t_max, |b| b.0.t),
                ..*ray
            };
            if let Some(h) = ray_plane(&r, p.normal, p.offset) {
                best = Some((h, m));
            }
        }
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.planes
            .iter()
            .any(|p| ray_plane(ray, p.normal, p.offset).is_some())
            || self
                .bvh
                .any_hit(ray, |id| {
                    let s = self.spheres[id as usize];
                    ray_sphere(ray, s.center, s.radius).is_some()
                })
                .unwrap()
    }

    fn shade(&self, ray: &Ray) -> Vec3 {
        let Some((h, m)) = self.closest(ray) else {
            return Vec3::ZERO;
        };
        let mat = self.materials[m as usize];
        let d = ray.dir.normalize();
        let n = if d.dot(h.normal) < 0.0 {
            h.normal
        } else {
            -h.normal
        };
        let o = offset_ray_origin(h.point, n);
        let (mut diffuse, mut unlit) = (Vec3::ZERO, Vec3::ONE);
        for l in self.lights {
            let cos = n.dot((l.position - h.point).normalize_or_zero());
            if cos <= 0.0 {
                continue;
            }
            let v = if self.occluded(&Ray::segment(o, l.position - o, 0.0, 1.0)) {
                0.0
            } else {
                1.0
            };
            diffuse += l.intensity * (v * cos);
            unlit *= 1.0 - v;
        }
        mat.color * (diffuse * mat.k_d + self.ambient * unlit * mat.k_a)
    }
}

fn render_minimal(m: &Minimal<'_>, cam: &Camera, out: &mut [Vec3]) {
    for y in 0..H {
        for x in 0..W {
            out[(y * W + x) as usize] = m.shade(&cam.pixel_ray(x, y, W, H));
        }
    }
}

fn with_both<R>(f: impl FnOnce(&PreparedScene<'_>, &Minimal<'_>, &Camera) -> R) -> R {
    let s = scene();
    let ps = s.scene().prepare().unwrap();
    let m = Minimal {
        bvh: s.bvh().unwrap().as_bvh(),
        spheres: &s.spheres,
        sphere_materials: &s.sphere_materials,
        planes: &s.planes,
        plane_materials: &s.plane_materials,
        materials: &s.materials,
        lights: &s.lights,
        ambient: s.ambient,
    };
    f(&ps, &m, &camera())
}

#[divan::bench]
fn general_trace(bencher: divan::Bencher) {
    with_both(|ps, _, cam| {
        let mut img = vec![Vec3::ZERO; (W * H) as usize];
        bencher.bench_local(|| render_general(black_box(ps), cam, &mut img));
    })
}

#[divan::bench]
fn minimal_loop(bencher: divan::Bencher) {
    with_both(|_, m, cam| {
        let mut img = vec![Vec3::ZERO; (W * H) as usize];
        bencher.bench_local(|| render_minimal(black_box(m), cam, &mut img));
    })
}

fn main() {
    // The comparison only means something if both compute the same image.
    with_both(|ps, m, cam| {
        let (mut a, mut b) = (
            vec![Vec3::ZERO; (W * H) as usize],
            vec![Vec3::ZERO; (W * H) as usize],
        );
        render_general(ps, cam, &mut a);
        render_minimal(m, cam, &mut b);
        let max = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (*x - *y).abs().max_element())
            .fold(0.0f32, f32::max);
        println!("features: {:?}", ps.features());
        println!("{W}x{H} opaque diffuse scene: max |general - minimal| = {max:e}");
        assert!(max == 0.0, "the two renders differ");
    });
    divan::main();
}
