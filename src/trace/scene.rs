use super::{Background, Material, TraceError};
use crate::bvh::{Bvh, BvhError, WideBvh, BVH4_WIDTH, EMPTY_SLOT};
use crate::Triangle4;
use glam::Vec3;

/// Marks "no medium" where a material index of a medium is expected.
pub const NO_MEDIUM: u32 = u32::MAX;

/// A triangle `a, b, c`; its geometric normal is `normalize((b-a)×(c-a))`.
///
/// ```
/// use whitted::{trace::Triangle, Vec3};
/// let t = Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y };
/// assert_eq!(t.b, Vec3::X);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Triangle {
    /// First vertex.
    pub a: Vec3,
    /// Second vertex.
    pub b: Vec3,
    /// Third vertex.
    pub c: Vec3,
}

/// A sphere; its normal points outward.
///
/// ```
/// use whitted::{trace::Sphere, Vec3};
/// let s = Sphere { center: Vec3::ZERO, radius: 1.0 };
/// assert_eq!(s.radius, 1.0);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (> 0, or the sphere is never hit).
    pub radius: f32,
}

/// The unbounded plane `{p : normal·p = offset}`, two-sided, kept outside the BVH.
///
/// ```
/// use whitted::{trace::Plane, Vec3};
/// let floor = Plane { normal: Vec3::Z, offset: 0.0 };
/// assert_eq!(floor.normal, Vec3::Z);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plane {
    /// Normal (any non-zero length).
    pub normal: Vec3,
    /// Offset along the normal.
    pub offset: f32,
}

/// A point light of intensity `I` per channel (no distance fall-off, as in the seed).
///
/// ```
/// use whitted::{trace::Light, Vec3};
/// let l = Light { position: Vec3::new(0.0, 5.0, 0.0), intensity: Vec3::ONE };
/// assert_eq!(l.intensity, Vec3::ONE);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Light {
    /// Position.
    pub position: Vec3,
    /// Intensity `I_light` per channel.
    pub intensity: Vec3,
}

/// A jittered light: a point light of intensity `I` whose position is drawn anew, uniformly on
/// the parallelogram `corner + u·edge_u + v·edge_v` (`u, v ∈ [0, 1)`), for every shadow ray.
/// Each shading point sees one point light (`V·I·max(0, cos θ)`, no fall-off, as in the seed);
/// averaged over many samples this is the mean of point lights over the parallelogram, whose
/// partial visibility makes soft shadows (the business card's light in `(9..10, 9..10, 16)`).
/// Zero edges make it a point light that costs one sample per shading point.
///
/// ```
/// use whitted::{trace::AreaLight, Vec3};
/// let l = AreaLight {
///     corner: Vec3::new(9.0, 9.0, 16.0),
///     edge_u: Vec3::X,
///     edge_v: Vec3::Y,
///     intensity: Vec3::ONE,
/// };
/// assert_eq!(l.point(0.5, 0.25), Vec3::new(9.5, 9.25, 16.0));
/// assert!(l.is_valid());
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AreaLight {
    /// One corner of the parallelogram.
    pub corner: Vec3,
    /// First edge.
    pub edge_u: Vec3,
    /// Second edge.
    pub edge_v: Vec3,
    /// Intensity `I_light` per channel of each drawn point light.
    pub intensity: Vec3,
}

impl AreaLight {
    /// The point at parameters `(u, v)`: `corner + u·edge_u + v·edge_v`.
    ///
    /// ```
    /// # use whitted::{trace::AreaLight, Vec3};
    /// let l = AreaLight { corner: Vec3::ZERO, edge_u: Vec3::X, edge_v: Vec3::Z, intensity: Vec3::ONE };
    /// assert_eq!(l.point(1.0, 1.0), Vec3::new(1.0, 0.0, 1.0));
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn point(&self, u: f32, v: f32) -> Vec3 {
        self.corner + self.edge_u * u + self.edge_v * v
    }

    /// True when every field is finite.
    ///
    /// ```
    /// # use whitted::{trace::AreaLight, Vec3};
    /// let l = AreaLight { edge_u: Vec3::splat(f32::NAN), ..AreaLight::default() };
    /// assert!(!l.is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        self.corner.is_finite()
            && self.edge_u.is_finite()
            && self.edge_v.is_finite()
            && self.intensity.is_finite()
    }
}

/// A wide acceleration structure for a [`Scene`] ([`SceneBvh4`], [`SceneBvh8`]): a
/// [`WideBvh`] ([`Bvh4`](crate::bvh::Bvh4) or [`Bvh8`](crate::bvh::Bvh8)) over the same primitive ids as
/// [`Scene::bvh`] (triangles `0..triangles.len()`, then the spheres) and the scene's triangles
/// as [`Triangle4`] blocks in its slot order (block `k` = slots `4k .. 4k + 4`), as
/// [`build_bvh4`](crate::bvh::build_bvh4) (or [`OwnedBvh4::from_bvh`](crate::bvh::OwnedBvh4::from_bvh))
/// and [`OwnedBvh4::triangle_blocks`](crate::bvh::OwnedBvh4::triangle_blocks) lay them out.
/// [`build_scene_bvh4`] builds both for a scene's triangles and spheres.
///
/// [`Scene::prepare`] checks the layout: [`WideBvh::validate`], one block per four slots, every
/// leaf whole blocks ([`BvhError::LeafOutOfRange`] otherwise), and every block lane exactly
/// the slot's triangle, vertices and stored normal bit for bit, or unused for a sphere or padding slot
/// ([`BvhError::PrimitiveOutOfRange`] otherwise), so that the block tests find the same
/// triangles the per-primitive tests would.
///
/// ```
/// use whitted::bvh::BuildQuality;
/// use whitted::trace::{build_scene_bvh4, Material, Scene, SceneBvh4, Triangle};
/// use whitted::Vec3;
/// let tris = [Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }];
/// let (bvh4, blocks) = build_scene_bvh4(&tris, &[], BuildQuality::Medium);
/// let mats = [Material::diffuse(Vec3::ONE)];
/// let scene = Scene {
///     bvh4: Some(SceneBvh4 { bvh: bvh4.as_bvh4(), triangle_blocks: &blocks }),
///     triangles: &tris,
///     triangle_materials: &[0],
///     materials: &mats,
///     ..Scene::default()
/// };
/// assert!(scene.prepare().is_ok());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct SceneWideBvh<'a, const W: usize> {
    /// The `W`-wide BVH; its slots hold primitive ids as in [`Scene::bvh`].
    pub bvh: WideBvh<'a, W>,
    /// The triangles of its slots, four per block, in slot order.
    pub triangle_blocks: &'a [Triangle4],
}

/// The 4-wide [`SceneWideBvh`] ([`Scene::bvh4`]).
pub type SceneBvh4<'a> = SceneWideBvh<'a, 4>;

/// The 8-wide [`SceneWideBvh`] ([`Scene::bvh8`]): the same layout and checks over a
/// [`Bvh8`](crate::bvh::Bvh8), as [`build_scene_bvh8`] builds it.
///
/// ```
/// use whitted::bvh::BuildQuality;
/// use whitted::trace::{build_scene_bvh8, Material, Scene, SceneBvh8, Triangle};
/// use whitted::Vec3;
/// let tris = [Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }];
/// let (bvh8, blocks) = build_scene_bvh8(&tris, &[], BuildQuality::Medium);
/// let mats = [Material::diffuse(Vec3::ONE)];
/// let scene = Scene {
///     bvh8: Some(SceneBvh8 { bvh: bvh8.as_bvh8(), triangle_blocks: &blocks }),
///     triangles: &tris,
///     triangle_materials: &[0],
///     materials: &mats,
///     ..Scene::default()
/// };
/// assert!(scene.prepare().is_ok());
/// ```
pub type SceneBvh8<'a> = SceneWideBvh<'a, 8>;

impl<const W: usize> SceneWideBvh<'_, W> {
    /// The block layout check of [`Scene::prepare`] (after [`WideBvh::validate`]).
    pub(crate) fn validate_blocks(&self, triangles: &[Triangle]) -> Result<(), BvhError> {
        let slots = self.bvh.primitive_indices;
        if !slots.len().is_multiple_of(BVH4_WIDTH)
            || slots.len() / BVH4_WIDTH != self.triangle_blocks.len()
            || self.bvh.nodes.iter().any(|n| {
                n.child
                    .iter()
                    .zip(&n.count)
                    .any(|(&c, &k)| k != 0 && (c % 4 != 0 || k % 4 != 0))
            })
        {
            return Err(BvhError::LeafOutOfRange);
        }
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        for (block, ids) in self
            .triangle_blocks
            .iter()
            .zip(slots.chunks_exact(BVH4_WIDTH))
        {
            for (lane, &id) in ids.iter().enumerate() {
                let expected = match triangles.get(id as usize) {
                    Some(t) if id != EMPTY_SLOT => Some((id, [t.a, t.b, t.c].map(bits))),
                    _ => None,
                };
                let got = block.lane(lane).map(|(i, v)| (i, v.map(bits)));
                // `lane` is None exactly for an unused lane (id u32::MAX).
                if got != expected {
                    return Err(BvhError::PrimitiveOutOfRange);
                }
                // The stored normal is the one the scalar test computes, bit for bit.
                if let Some((_, [a, b, c])) = block.lane(lane) {
                    let want = crate::geometry::triangle_normal(a, b, c).map(bits);
                    if block.lane_normal(lane).map(bits) != want {
                        return Err(BvhError::PrimitiveOutOfRange);
                    }
                }
            }
        }
        Ok(())
    }
}

/// What a scene holds, derived once by [`Scene::prepare`]; the trace is specialised on it.
///
/// ```
/// use whitted::trace::{Material, Scene};
/// let mats = [Material::glass(1.5)];
/// let scene = Scene { materials: &mats, ..Scene::default() };
/// let f = scene.prepare().unwrap().features();
/// assert!(!f.transmission); // no primitive uses the glass
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Some surface spawns reflection rays.
    pub reflection: bool,
    /// Some surface spawns transmission rays (refraction, media, attenuated shadows).
    pub transmission: bool,
    /// Some medium attenuates (Beer's law).
    pub absorption: bool,
    /// The scene has lights (shadow rays).
    pub lights: bool,
    /// Some surface uses a procedural checker.
    pub textures: bool,
    /// Some surface has a Phong highlight.
    pub highlights: bool,
}

/// A borrowed scene: geometry, a material index per primitive, materials, lights, ambient and
/// background. Nothing is copied or owned.
///
/// Triangles and spheres live in the BVH, whose primitive ids are `0..triangles.len()` for the
/// triangles followed by `triangles.len()..` for the spheres; planes are unbounded and tested
/// separately. When the host also supplies the 8-wide [`Scene::bvh8`] or the 4-wide
/// [`Scene::bvh4`], the trace walks it instead of [`Scene::bvh`] (which may then be empty).
///
/// ```
/// use whitted::trace::{Light, Material, Plane, Scene};
/// use whitted::Vec3;
/// let planes = [Plane { normal: Vec3::Y, offset: 0.0 }];
/// let plane_materials = [0];
/// let materials = [Material::diffuse(Vec3::ONE)];
/// let lights = [Light { position: Vec3::new(0.0, 5.0, 0.0), intensity: Vec3::ONE }];
/// let scene = Scene { planes: &planes, plane_materials: &plane_materials, materials: &materials,
///                     lights: &lights, ..Scene::default() };
/// assert!(scene.prepare().is_ok());
/// ```
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The caller's BVH over triangles and spheres.
    pub bvh: Bvh<'a>,
    /// An optional 4-wide BVH over the same primitives, with the triangles in 4-lane blocks;
    /// when present the trace uses it instead of `bvh`, testing four triangles at once with
    /// the watertight test ([`TriangleTest::Watertight`](crate::TriangleTest::Watertight);
    /// Möller–Trumbore and spheres are tested one slot at a time). The nearest hit has the
    /// same `t`, to the bit, as through `bvh`; only on an exact tie of two primitives at the
    /// same `t` may the other one be reported (the trees visit leaves in different orders).
    pub bvh4: Option<SceneBvh4<'a>>,
    /// An optional 8-wide BVH with triangle blocks, as [`Scene::bvh4`] (same nearest hits);
    /// when present the trace uses it rather than `bvh4` or `bvh`. Half the tree depth of
    /// `bvh4`, the faster of the two (docs/performance.md).
    pub bvh8: Option<SceneBvh8<'a>>,
    /// Triangles.
    pub triangles: &'a [Triangle],
    /// Material index per triangle.
    pub triangle_materials: &'a [u32],
    /// Spheres.
    pub spheres: &'a [Sphere],
    /// Material index per sphere.
    pub sphere_materials: &'a [u32],
    /// Planes.
    pub planes: &'a [Plane],
    /// Material index per plane.
    pub plane_materials: &'a [u32],
    /// Materials.
    pub materials: &'a [Material],
    /// Point lights.
    pub lights: &'a [Light],
    /// Jittered (area) lights: one point drawn per shadow ray from the trace's [`Sampler`].
    ///
    /// [`Sampler`]: super::Sampler
    pub area_lights: &'a [AreaLight],
    /// `I_ambient` per channel.
    pub ambient: Vec3,
    /// What rays leaving the scene see.
    pub background: Background,
    /// An optional host environment; when present it replaces `background`.
    pub environment: Option<&'a (dyn Fn(Vec3) -> Vec3 + Sync)>,
    /// Index of the material whose medium the camera sits in, or [`NO_MEDIUM`] (vacuum).
    pub camera_medium: u32,
}

impl Default for Scene<'_> {
    fn default() -> Self {
        Scene {
            bvh: Bvh::new(&[], &[]),
            bvh4: None,
            bvh8: None,
            triangles: &[],
            triangle_materials: &[],
            spheres: &[],
            sphere_materials: &[],
            planes: &[],
            plane_materials: &[],
            materials: &[],
            lights: &[],
            area_lights: &[],
            ambient: Vec3::ZERO,
            background: Background::default(),
            environment: None,
            camera_medium: NO_MEDIUM,
        }
    }
}

impl<'a> Scene<'a> {
    /// Validates the scene once (counts, BVH, material indices, parameters) and derives its
    /// [`Features`]. Costs one pass over the BVH and the material indices (and, with
    /// [`Scene::bvh4`] or [`Scene::bvh8`], one over the wide BVH and its triangle blocks: see
    /// [`SceneBvh4`]).
    ///
    /// ```
    /// use whitted::trace::{Scene, TraceError};
    /// let mats = [0u32];
    /// let scene = Scene { plane_materials: &mats, ..Scene::default() };
    /// assert_eq!(scene.prepare().err(), Some(TraceError::BadCounts));
    /// ```
    pub fn prepare(self) -> Result<PreparedScene<'a>, TraceError> {
        if self.triangle_materials.len() != self.triangles.len()
            || self.sphere_materials.len() != self.spheres.len()
            || self.plane_materials.len() != self.planes.len()
        {
            return Err(TraceError::BadCounts);
        }
        let prim_count = self.triangles.len().saturating_add(self.spheres.len());
        self.bvh.validate(prim_count)?;
        if let Some(b4) = &self.bvh4 {
            b4.bvh.validate(prim_count)?;
            b4.validate_blocks(self.triangles)?;
        }
        if let Some(b8) = &self.bvh8 {
            b8.bvh.validate(prim_count)?;
            b8.validate_blocks(self.triangles)?;
        }
        if !self.materials.iter().all(Material::is_valid)
            || !self.background.is_valid()
            || !self.ambient.is_finite()
            || !self
                .lights
                .iter()
                .all(|l| l.position.is_finite() && l.intensity.is_finite())
            || !self.area_lights.iter().all(AreaLight::is_valid)
            || !self
                .planes
                .iter()
                .all(|p| p.normal.is_finite() && p.offset.is_finite())
        {
            return Err(TraceError::InvalidParameter);
        }
        let mut features = Features {
            lights: !self.lights.is_empty() || !self.area_lights.is_empty(),
            ..Features::default()
        };
        let used = self
            .triangle_materials
            .iter()
            .chain(self.sphere_materials)
            .chain(self.plane_materials);
        for &m in used {
            let mat = self
                .materials
                .get(m as usize)
                .ok_or(TraceError::MaterialOutOfRange)?;
            features.add(mat);
        }
        if self.camera_medium != NO_MEDIUM {
            let mat = self
                .materials
                .get(self.camera_medium as usize)
                .ok_or(TraceError::MaterialOutOfRange)?;
            features.add(mat);
            // A camera inside a medium needs the medium machinery even if no surface transmits.
            features.transmission = true;
        }
        Ok(PreparedScene {
            scene: self,
            features,
        })
    }
}

impl Features {
    fn add(&mut self, m: &Material) {
        self.reflection |= m.reflects();
        self.transmission |= m.transmits();
        self.absorption |= m.transmits() && m.absorption != Vec3::ZERO;
        self.textures |= m.checker.scale > 0.0;
        self.highlights |= m.k_s > 0.0;
    }
}

/// A validated [`Scene`] and its [`Features`]; the trace entry points take this.
///
/// ```
/// use whitted::trace::Scene;
/// let prepared = Scene::default().prepare().unwrap();
/// assert!(!prepared.features().reflection);
/// ```
#[derive(Clone, Copy)]
pub struct PreparedScene<'a> {
    pub(crate) scene: Scene<'a>,
    pub(crate) features: Features,
}

impl<'a> PreparedScene<'a> {
    /// The scene.
    ///
    /// ```
    /// # use whitted::trace::Scene;
    /// assert!(Scene::default().prepare().unwrap().scene().lights.is_empty());
    /// ```
    pub fn scene(&self) -> &Scene<'a> {
        &self.scene
    }

    /// What the scene holds.
    ///
    /// ```
    /// # use whitted::trace::Scene;
    /// assert!(!Scene::default().prepare().unwrap().features().lights);
    /// ```
    pub fn features(&self) -> Features {
        self.features
    }

    /// Radiance of a ray leaving the scene along `dir`.
    #[inline]
    pub(crate) fn background(&self, dir: Vec3) -> Vec3 {
        match self.scene.environment {
            Some(f) => f(dir),
            None => self.scene.background.radiance(dir),
        }
    }

    /// The material at `index` (validated by `prepare`, so the fallback is never taken).
    #[inline]
    pub(crate) fn material(&self, index: u32) -> &Material {
        static FALLBACK: Material = Material::diffuse(Vec3::ZERO);
        self.scene
            .materials
            .get(index as usize)
            .unwrap_or(&FALLBACK)
    }
}

/// Host side (feature `obvhs`): builds the BVH over a scene's triangles and spheres with
/// obvhs, primitive ids `0..triangles.len()` then the spheres, as [`Scene`] expects.
///
/// ```
/// use whitted::bvh::BuildQuality;
/// use whitted::trace::{build_scene_bvh, Sphere};
/// use whitted::Vec3;
/// let spheres = [Sphere { center: Vec3::ZERO, radius: 1.0 }];
/// let owned = build_scene_bvh(&[], &spheres, BuildQuality::Medium);
/// assert!(owned.as_bvh().validate(1).is_ok());
/// ```
#[cfg(feature = "obvhs")]
pub fn build_scene_bvh(
    triangles: &[Triangle],
    spheres: &[Sphere],
    quality: crate::bvh::BuildQuality,
) -> crate::bvh::OwnedBvh {
    let tris: std::vec::Vec<[Vec3; 3]> = triangles.iter().map(|t| [t.a, t.b, t.c]).collect();
    let sph: std::vec::Vec<(Vec3, f32)> = spheres.iter().map(|s| (s.center, s.radius)).collect();
    crate::bvh::build_bvh(&tris, &sph, quality)
}

/// Host side (feature `obvhs`): builds the 4-wide BVH over a scene's triangles and spheres
/// ([`build_bvh4`](crate::bvh::build_bvh4), the same primitive ids as [`build_scene_bvh`]) and
/// its triangle blocks, ready for [`SceneBvh4`].
///
/// ```
/// use whitted::bvh::BuildQuality;
/// use whitted::trace::{build_scene_bvh4, Sphere, Triangle};
/// use whitted::Vec3;
/// let tris = [Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }];
/// let spheres = [Sphere { center: Vec3::new(0.0, 0.0, -3.0), radius: 1.0 }];
/// let (bvh4, blocks) = build_scene_bvh4(&tris, &spheres, BuildQuality::Medium);
/// assert!(bvh4.as_bvh4().validate(2).is_ok());
/// assert_eq!(blocks.len() * 4, bvh4.primitive_indices.len());
/// ```
#[cfg(feature = "obvhs")]
pub fn build_scene_bvh4(
    triangles: &[Triangle],
    spheres: &[Sphere],
    quality: crate::bvh::BuildQuality,
) -> (crate::bvh::OwnedBvh4, std::vec::Vec<Triangle4>) {
    build_scene_wide(triangles, spheres, quality, crate::bvh::build_bvh4)
}

/// Host side (feature `obvhs`): [`build_scene_bvh4`] for the 8-wide [`SceneBvh8`]
/// ([`build_bvh8`](crate::bvh::build_bvh8)).
///
/// ```
/// use whitted::bvh::BuildQuality;
/// use whitted::trace::{build_scene_bvh8, Triangle};
/// use whitted::Vec3;
/// let tris = [Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }];
/// let (bvh8, blocks) = build_scene_bvh8(&tris, &[], BuildQuality::Medium);
/// assert!(bvh8.as_bvh8().validate(1).is_ok());
/// assert_eq!(blocks.len() * 4, bvh8.primitive_indices.len());
/// ```
#[cfg(feature = "obvhs")]
pub fn build_scene_bvh8(
    triangles: &[Triangle],
    spheres: &[Sphere],
    quality: crate::bvh::BuildQuality,
) -> (crate::bvh::OwnedBvh8, std::vec::Vec<Triangle4>) {
    build_scene_wide(triangles, spheres, quality, crate::bvh::build_bvh8)
}

/// The `W`-wide BVH of a scene's primitives (ids as [`build_scene_bvh`]) and its blocks.
#[cfg(feature = "obvhs")]
fn build_scene_wide<const W: usize>(
    triangles: &[Triangle],
    spheres: &[Sphere],
    quality: crate::bvh::BuildQuality,
    build: crate::bvh::WideBuilder<W>,
) -> (crate::bvh::OwnedWideBvh<W>, std::vec::Vec<Triangle4>) {
    let (tris, sph) = corners_and_balls(triangles, spheres);
    let owned = build(&tris, &sph, quality);
    let blocks = owned.triangle_blocks(&tris);
    (owned, blocks)
}

/// The 8-wide BVH converted from a scene's binary one ([`build_scene_bvh`]'s, same ids), its
/// children ordered for occlusion rays, with its blocks: what [`OwnedScene::build`] and
/// `wt_bvh_build` keep beside the binary BVH. `None` if the conversion fails, which
/// `build_scene_bvh`'s trees never make it do.
///
/// [`OwnedScene::build`]: crate::trace::OwnedScene::build
#[cfg(feature = "obvhs")]
pub(crate) fn scene_bvh8_from(
    bvh: &crate::bvh::OwnedBvh,
    triangles: &[Triangle],
    spheres: &[Sphere],
) -> Option<(crate::bvh::OwnedBvh8, std::vec::Vec<Triangle4>)> {
    let mut wide = crate::bvh::OwnedBvh8::from_bvh(&bvh.as_bvh()).ok()?;
    let (tris, sph) = corners_and_balls(triangles, spheres);
    wide.order_for_occlusion_of(&tris, &sph);
    let blocks = wide.triangle_blocks(&tris);
    Some((wide, blocks))
}

/// The scene's primitives as the `bvh` builders take them: triangle corners, sphere centres
/// and radii.
#[cfg(feature = "obvhs")]
fn corners_and_balls(
    triangles: &[Triangle],
    spheres: &[Sphere],
) -> (std::vec::Vec<[Vec3; 3]>, std::vec::Vec<(Vec3, f32)>) {
    (
        triangles.iter().map(|t| [t.a, t.b, t.c]).collect(),
        spheres.iter().map(|s| (s.center, s.radius)).collect(),
    )
}
