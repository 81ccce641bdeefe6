//! Host side (feature `obvhs`): a scene that owns its data and its obvhs-built BVH.

use super::{
    build_scene_bvh, scene_bvh8_from, AreaLight, Background, Light, Material, Plane, Scene,
    SceneBvh8, Sphere, Triangle, NO_MEDIUM,
};
use crate::bvh::{BuildQuality, OwnedBvh, OwnedBvh8};
use crate::Triangle4;
use glam::Vec3;
use std::vec::Vec;

/// Owned scene data for hosts: fill the vectors, call [`OwnedScene::build`], then lend it to
/// the kernel with [`OwnedScene::scene`] (borrowed, nothing copied).
///
/// ```
/// use whitted::trace::{Material, OwnedScene, Sphere};
/// use whitted::Vec3;
/// let mut s = OwnedScene::default();
/// let glass = s.add_material(Material::glass(1.5));
/// s.add_sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }, glass);
/// s.build();
/// assert!(s.scene().prepare().unwrap().features().transmission);
/// ```
#[derive(Clone)]
pub struct OwnedScene {
    /// Triangles.
    pub triangles: Vec<Triangle>,
    /// Material index per triangle.
    pub triangle_materials: Vec<u32>,
    /// Spheres.
    pub spheres: Vec<Sphere>,
    /// Material index per sphere.
    pub sphere_materials: Vec<u32>,
    /// Planes.
    pub planes: Vec<Plane>,
    /// Material index per plane.
    pub plane_materials: Vec<u32>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Lights.
    pub lights: Vec<Light>,
    /// Jittered (area) lights.
    pub area_lights: Vec<AreaLight>,
    /// `I_ambient`.
    pub ambient: Vec3,
    /// Background.
    pub background: Background,
    /// Medium the camera is in ([`NO_MEDIUM`] for vacuum).
    pub camera_medium: u32,
    /// BVH build quality used by [`OwnedScene::build`].
    pub quality: BuildQuality,
    /// [`OwnedScene::build`] also converts the binary BVH into the 8-wide one
    /// ([`OwnedBvh8::from_bvh`](crate::bvh::OwnedWideBvh::from_bvh)) with its triangle blocks,
    /// and [`OwnedScene::scene`] lends it as [`Scene::bvh8`], so the trace tests eight boxes
    /// and four triangles at a time (same nearest hits).
    /// Off by default: the ready-made scenes trace the binary BVH (which the golden digest
    /// covers); C hosts get the same choice through `WtScene::wide_bvh`.
    pub wide_bvh: bool,
    bvh: Option<OwnedBvh>,
    bvh8: Option<(OwnedBvh8, Vec<Triangle4>)>,
}

impl Default for OwnedScene {
    fn default() -> Self {
        OwnedScene {
            triangles: Vec::new(),
            triangle_materials: Vec::new(),
            spheres: Vec::new(),
            sphere_materials: Vec::new(),
            planes: Vec::new(),
            plane_materials: Vec::new(),
            materials: Vec::new(),
            lights: Vec::new(),
            area_lights: Vec::new(),
            ambient: Vec3::ZERO,
            background: Background::default(),
            camera_medium: NO_MEDIUM,
            quality: BuildQuality::default(),
            wide_bvh: false,
            bvh: None,
            bvh8: None,
        }
    }
}

impl OwnedScene {
    /// Adds a material and returns its index.
    ///
    /// ```
    /// # use whitted::trace::{Material, OwnedScene};
    /// let mut s = OwnedScene::default();
    /// assert_eq!(s.add_material(Material::mirror(1.0)), 0);
    /// ```
    pub fn add_material(&mut self, m: Material) -> u32 {
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }

    /// Adds a sphere with material `m`.
    ///
    /// ```
    /// # use whitted::{trace::{OwnedScene, Sphere}, Vec3};
    /// let mut s = OwnedScene::default();
    /// s.add_sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }, 0);
    /// assert_eq!(s.spheres.len(), 1);
    /// ```
    pub fn add_sphere(&mut self, sphere: Sphere, m: u32) {
        self.spheres.push(sphere);
        self.sphere_materials.push(m);
    }

    /// Adds a triangle with material `m`.
    ///
    /// ```
    /// # use whitted::{trace::{OwnedScene, Triangle}, Vec3};
    /// let mut s = OwnedScene::default();
    /// s.add_triangle(Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }, 0);
    /// assert_eq!(s.triangle_materials, [0]);
    /// ```
    pub fn add_triangle(&mut self, t: Triangle, m: u32) {
        self.triangles.push(t);
        self.triangle_materials.push(m);
    }

    /// Adds a plane with material `m`.
    ///
    /// ```
    /// # use whitted::{trace::{OwnedScene, Plane}, Vec3};
    /// let mut s = OwnedScene::default();
    /// s.add_plane(Plane { normal: Vec3::Y, offset: 0.0 }, 0);
    /// assert_eq!(s.planes.len(), 1);
    /// ```
    pub fn add_plane(&mut self, p: Plane, m: u32) {
        self.planes.push(p);
        self.plane_materials.push(m);
    }

    /// (Re)builds the BVH over the triangles and spheres, and the 4-wide one too with
    /// [`OwnedScene::wide_bvh`].
    ///
    /// ```
    /// # use whitted::trace::{OwnedScene, Triangle};
    /// # use whitted::Vec3;
    /// let mut s = OwnedScene::default();
    /// s.add_triangle(Triangle { a: Vec3::ZERO, b: Vec3::X, c: Vec3::Y }, 0);
    /// s.materials.push(whitted::trace::Material::diffuse(Vec3::ONE));
    /// s.build();
    /// assert!(s.scene().prepare().is_ok() && s.scene().bvh8.is_none());
    /// s.wide_bvh = true;
    /// s.build();
    /// assert!(s.scene().prepare().is_ok() && s.scene().bvh8.is_some());
    /// ```
    pub fn build(&mut self) {
        let bvh = build_scene_bvh(&self.triangles, &self.spheres, self.quality);
        self.bvh8 = None;
        if self.wide_bvh {
            // build_scene_bvh's trees always convert (valid, ids < u32::MAX, depth bounded).
            self.bvh8 = scene_bvh8_from(&bvh, &self.triangles, &self.spheres);
        }
        self.bvh = Some(bvh);
    }

    /// The 8-wide BVH built by [`OwnedScene::build`] with [`OwnedScene::wide_bvh`], if any.
    ///
    /// ```
    /// # use whitted::trace::OwnedScene;
    /// assert!(OwnedScene::default().bvh8().is_none());
    /// ```
    pub fn bvh8(&self) -> Option<&OwnedBvh8> {
        self.bvh8.as_ref().map(|(b, _)| b)
    }

    /// The BVH built by [`OwnedScene::build`], if any.
    ///
    /// ```
    /// # use whitted::trace::OwnedScene;
    /// assert!(OwnedScene::default().bvh().is_none());
    /// ```
    pub fn bvh(&self) -> Option<&OwnedBvh> {
        self.bvh.as_ref()
    }

    /// The borrowed kernel view. Before [`OwnedScene::build`] the BVH is empty, so only the
    /// planes are seen.
    ///
    /// ```
    /// # use whitted::trace::OwnedScene;
    /// assert!(OwnedScene::default().scene().lights.is_empty());
    /// ```
    pub fn scene(&self) -> Scene<'_> {
        Scene {
            bvh: self
                .bvh
                .as_ref()
                .map_or(crate::bvh::Bvh::new(&[], &[]), OwnedBvh::as_bvh),
            bvh4: None,
            bvh8: self.bvh8.as_ref().map(|(b, blocks)| SceneBvh8 {
                bvh: b.as_bvh8(),
                triangle_blocks: blocks,
            }),
            triangles: &self.triangles,
            triangle_materials: &self.triangle_materials,
            spheres: &self.spheres,
            sphere_materials: &self.sphere_materials,
            planes: &self.planes,
            plane_materials: &self.plane_materials,
            materials: &self.materials,
            lights: &self.lights,
            area_lights: &self.area_lights,
            ambient: self.ambient,
            background: self.background,
            environment: None,
            camera_medium: self.camera_medium,
        }
    }
}
