//! Paul Heckbert's business-card ray tracer (Andrew Kensler's 1337-character version), rebuilt
//! from the numbers in its code: a red/white checkered floor, the letters "aek" in unit mirror
//! spheres with a Phong highlight, one jittered light, a purple sky and a thin lens.

use super::Demo;
use crate::trace::{
    AmbientMode, Aperture, AreaLight, Background, Camera, Checker, Material, OwnedScene, Plane,
    SelfOcclusion, Sphere, ThinLens, TraceOptions, MAX_DEPTH,
};
use glam::Vec3;

/// The size and samples per pixel the original renders: 512×512, 64 samples.
pub const BUSINESS_CARD_SIZE: (u32, u32) = (512, 512);

/// Samples per pixel of the original.
pub const BUSINESS_CARD_SPP: u32 = 64;

/// The original's display transform as `(gain, offset)` for [`encode_linear8`]: it sums
/// `3.5·S` over its 64 samples onto 13 and truncates to a byte, i.e. `⌊13 + 224·mean⌋`.
///
/// [`encode_linear8`]: crate::trace::encode_linear8
pub const BUSINESS_CARD_EXPOSURE: (f32, f32) = (3.5 * 64.0, 13.0);

/// The bitmaps of the letters: bit `k` of row `j` puts a sphere at `(k, 0, j + 4)`.
pub const BUSINESS_CARD_ROWS: [u32; 9] = [
    247_570, 280_596, 280_600, 249_748, 18_578, 18_577, 231_184, 16, 16,
];

/// The business card: its [`Demo`] (pinhole camera) and the thin lens the original sees it with.
#[derive(Clone)]
pub struct BusinessCard {
    /// Scene, pinhole camera, options and size.
    pub demo: Demo,
    /// The depth-of-field lens around `demo.camera`.
    pub lens: ThinLens,
}

/// `v·(1/√(v·v))`, the card's `!v`, in the card's order of operations.
fn card_normalize(v: Vec3) -> Vec3 {
    v * (1.0 / libm::sqrtf(v.dot(v)))
}

/// The business card at `width × height` (the original is 512×512).
///
/// Read off the code: camera at `(17, 16, 8)` looking along `g = !(-6, -16, 0)`; its image-plane
/// vectors `a = !(z × g)·0.002`, `b = !(g × a)·0.002` and `c = g − 256(a + b)` put pixel
/// `(x, y)` of 512 along `c + x·a + y·b` (the image is written from `x = 511`, so screen right
/// is `−a`, up is `b`), and its lens is a square of side `99·0.002` in the `a, b` plane focused
/// at 16 (`dir = !(−t + 16·D)`). Floor `z = 0`: `(3, 3, 3)` and `(3, 1, 1)` squares of side 5
/// (`ceil(0.2·x) + ceil(0.2·y)` parity), shaded `color·(0.2·b + 0.1)` with `b = l·n` (k_d =
/// 0.2, always-on ambient 0.1). Unit spheres at `(k, 0, j + 4)` for the set bits `k` of
/// [`BUSINESS_CARD_ROWS`]`[j]`: no diffuse, highlight `(l·r)^99`, reflection `0.5`, depth
/// unbounded (here [`MAX_DEPTH`] with no weight cut: `0.5^32` is below a byte). One light of
/// intensity 1 drawn in `(9..10, 9..10, 16)` per shading point; sky
/// `(0.7, 0.6, 1)·(1 − d_z)^4`; every surface test accepts `t > 0.01`.
///
/// ```
/// let card = whitted::scenes::business_card(64, 64);
/// assert_eq!(card.demo.scene.spheres.len(), 49);
/// let f = card.demo.scene.scene().prepare().unwrap().features();
/// assert!(f.reflection && f.textures && f.highlights && !f.transmission);
/// assert_eq!(card.lens.focus_distance, 16.0);
/// ```
pub fn business_card(width: u32, height: u32) -> BusinessCard {
    let mut s = OwnedScene::default();
    let mut floor = Material::diffuse(Vec3::splat(3.0));
    floor.k_d = 0.2;
    floor.k_a = 1.0;
    floor.checker = Checker {
        color: Vec3::new(3.0, 1.0, 1.0),
        scale: 0.2,
        u: Vec3::X,
        v: Vec3::Y,
    };
    let floor = s.add_material(floor);
    let mut mirror = Material::mirror(0.5);
    mirror.k_s = 1.0;
    mirror.shininess = 99.0;
    let mirror = s.add_material(mirror);
    s.add_plane(
        Plane {
            normal: Vec3::Z,
            offset: 0.0,
        },
        floor,
    );
    for (j, row) in BUSINESS_CARD_ROWS.iter().enumerate() {
        for k in 0..19u32 {
            if row & (1 << k) != 0 {
                let center = Vec3::new(k as f32, 0.0, j as f32 + 4.0);
                s.add_sphere(
                    Sphere {
                        center,
                        radius: 1.0,
                    },
                    mirror,
                );
            }
        }
    }
    s.area_lights.push(AreaLight {
        corner: Vec3::new(9.0, 9.0, 16.0),
        edge_u: Vec3::X,
        edge_v: Vec3::Y,
        intensity: Vec3::ONE,
    });
    s.ambient = Vec3::splat(0.1);
    s.background = Background::card(Vec3::new(0.7, 0.6, 1.0), Vec3::Z, 4.0);
    s.build();

    let g = card_normalize(Vec3::new(-6.0, -16.0, 0.0));
    let a = card_normalize(Vec3::Z.cross(g)) * 0.002;
    let b = card_normalize(g.cross(a)) * 0.002;
    // 512 pixels of 0.002 span the image's height; the width follows the aspect ratio.
    let aspect = width as f32 / height.max(1) as f32;
    let camera = Camera {
        origin: Vec3::new(17.0, 16.0, 8.0),
        forward: g,
        right: a * (-256.0 * aspect),
        up: b * 256.0,
    };
    let lens = ThinLens {
        camera,
        lens_radius: 0.5 * 99.0 * 0.002,
        focus_distance: 16.0,
        aperture: Aperture::Square,
    };
    let options = TraceOptions {
        max_depth: MAX_DEPTH,
        min_weight: 0.0,
        self_occlusion: SelfOcclusion::Epsilon,
        epsilon: 0.01,
        ambient: AmbientMode::Always,
        ..TraceOptions::default()
    };
    BusinessCard {
        demo: Demo {
            scene: s,
            camera,
            options,
            width,
            height,
        },
        lens,
    }
}
