//! The meshes and the three ray sets every contender traces.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use whitted::trace::Triangle;
use whitted::{bvh::Bvh, offset_ray_origin, ray_triangle, Hit, Ray, Vec3};

/// Seed of every random choice (procedural mesh, diffuse directions).
pub const SEED: u64 = 0x5eed_2024;

/// A pinhole camera: `eye`, the point it looks at and the vertical field of view.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_y_deg: f32,
}

impl Camera {
    /// The camera of the issue for obvhs's kitchen (the view of obvhs's own example), one
    /// inside Sponza's atrium, or one framing the bounds from the front-right-above for any
    /// other mesh.
    pub fn framing(name: &str, lo: Vec3, hi: Vec3) -> Self {
        if name.contains("kitchen") {
            return Self {
                eye: Vec3::new(3.0, 1.5, 1.4),
                target: Vec3::new(-3.94, 1.5, -1.73),
                fov_y_deg: 60.0,
            };
        }
        if name.contains("sponza") {
            // Inside the atrium of Dabrovic's Sponza (x is its long axis), looking down it.
            return Self {
                eye: Vec3::new(13.0, 3.0, 0.5),
                target: Vec3::new(-13.0, 5.0, -0.5),
                fov_y_deg: 60.0,
            };
        }
        let centre = (lo + hi) * 0.5;
        let extent = (hi - lo).max_element();
        Self {
            eye: centre + Vec3::new(0.35, 0.25, 0.9) * extent,
            target: centre,
            fov_y_deg: 60.0,
        }
    }

    /// One ray per pixel centre, row by row from the top (a coherent primary ray set).
    pub fn primary_rays(&self, width: u32, height: u32) -> Vec<Ray> {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let half_h = (self.fov_y_deg.to_radians() * 0.5).tan();
        let half_w = half_h * width as f32 / height as f32;
        let mut rays = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            let sy = (1.0 - 2.0 * (y as f32 + 0.5) / height as f32) * half_h;
            for x in 0..width {
                let sx = (2.0 * (x as f32 + 0.5) / width as f32 - 1.0) * half_w;
                let dir = (forward + right * sx + up * sy).normalize();
                rays.push(Ray::new(self.eye, dir));
            }
        }
        rays
    }
}

/// The point light of the shadow rays: inside the upper part of the bounds (under the
/// ceiling of an interior such as the kitchen, above a single object).
pub fn light_position(lo: Vec3, hi: Vec3) -> Vec3 {
    lo + (hi - lo) * Vec3::new(0.45, 0.85, 0.55)
}

/// The shadow and diffuse rays spawned at the primary hits (found with whitted, the
/// reference): from the hit point offset to the side the primary ray came from
/// ([`offset_ray_origin`]), a segment toward the light and one cosine-distributed direction
/// about that side's normal (Malley's method).
pub fn secondary_rays(
    bvh: &Bvh<'_>,
    tris: &[Triangle],
    primary: &[Ray],
    light: Vec3,
) -> (Vec<Ray>, Vec<Ray>) {
    let mut rng = Pcg32::seed_from_u64(SEED);
    let mut shadow = Vec::new();
    let mut diffuse = Vec::new();
    for ray in primary {
        let Some(hit) = closest_reference(bvh, tris, ray) else {
            continue;
        };
        let n = if hit.normal.dot(ray.dir) > 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        let origin = offset_ray_origin(hit.point, n);
        let to_light = light - origin;
        let dist = to_light.length();
        shadow.push(Ray::segment(
            origin,
            to_light / dist,
            0.0,
            dist * (1.0 - 1e-4),
        ));
        // Cosine-weighted hemisphere (Malley): a uniform disk point lifted to the hemisphere.
        let (u1, u2): (f32, f32) = (rng.random(), rng.random());
        let r = u1.sqrt();
        let phi = core::f32::consts::TAU * u2;
        let (b1, b2) = n.any_orthonormal_pair();
        let dir = (b1 * (r * phi.cos()) + b2 * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt())
            .normalize();
        diffuse.push(Ray::new(origin, dir));
    }
    (shadow, diffuse)
}

/// whitted's nearest hit with the watertight test (used to spawn the secondary rays).
fn closest_reference(bvh: &Bvh<'_>, tris: &[Triangle], ray: &Ray) -> Option<Hit> {
    bvh.closest_hit(ray, |id, r| {
        let t = tris.get(id as usize)?;
        ray_triangle(r, t.a, t.b, t.c)
    })
    .ok()
    .flatten()
    .map(|(_, h)| h)
}
