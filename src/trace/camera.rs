//! A pinhole camera and the row-range renderer hosts parallelise over.

use super::{trace, PreparedScene, TraceError, TraceOptions, TraceStats};
use crate::{Ray, Vec3};

/// A pinhole camera: the ray through normalised image coordinates `(sx, sy) ∈ [-1, 1]²` is
/// `origin + t·(forward + sx·right + sy·up)`; `right` and `up` carry the field of view.
///
/// ```
/// use whitted::{trace::Camera, Vec3};
/// let cam = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0, 1.0);
/// let r = cam.ray(0.0, 0.0);
/// assert_eq!(r.dir, -Vec3::Z);
/// assert!((cam.up.length() - 1.0).abs() < 1e-6); // tan(45°)
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub origin: Vec3,
    /// Unit viewing direction.
    pub forward: Vec3,
    /// Half-width vector of the image plane at distance 1.
    pub right: Vec3,
    /// Half-height vector of the image plane at distance 1.
    pub up: Vec3,
}

impl Camera {
    /// A camera at `eye` looking at `target`, `vfov_deg` the vertical field of view and
    /// `aspect` = width / height.
    ///
    /// ```
    /// # use whitted::{trace::Camera, Vec3};
    /// let cam = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 60.0, 2.0);
    /// assert!((cam.right.length() / cam.up.length() - 2.0).abs() < 1e-6);
    /// ```
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, vfov_deg: f32, aspect: f32) -> Self {
        let forward = (target - eye).normalize_or_zero();
        let right = forward.cross(up).normalize_or_zero();
        let true_up = right.cross(forward);
        let h = libm::tanf(0.5 * vfov_deg * (core::f32::consts::PI / 180.0));
        Camera {
            origin: eye,
            forward,
            right: right * (h * aspect),
            up: true_up * h,
        }
    }

    /// The ray through `(sx, sy) ∈ [-1, 1]²` (x to the right, y up).
    ///
    /// ```
    /// # use whitted::{trace::Camera, Vec3};
    /// let cam = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 90.0, 1.0);
    /// assert_eq!(cam.ray(0.0, 1.0).dir.z, cam.up.z);
    /// ```
    #[inline]
    pub fn ray(&self, sx: f32, sy: f32) -> Ray {
        Ray::new(self.origin, self.forward + self.right * sx + self.up * sy)
    }

    /// The ray through the centre of pixel `(x, y)` of a `width × height` image (row 0 at the top).
    ///
    /// ```
    /// # use whitted::{trace::Camera, Vec3};
    /// let cam = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 90.0, 1.0);
    /// assert_eq!(cam.pixel_ray(1, 1, 3, 3).dir, Vec3::X);
    /// ```
    #[inline]
    pub fn pixel_ray(&self, x: u32, y: u32, width: u32, height: u32) -> Ray {
        let sx = 2.0 * ((x as f32 + 0.5) / width as f32) - 1.0;
        let sy = 1.0 - 2.0 * ((y as f32 + 0.5) / height as f32);
        self.ray(sx, sy)
    }
}

/// Renders rows `y0..y1` of a `width × height` image into `out`, linear RGB, 3 floats a pixel,
/// row-major starting at row `y0` (`out.len()` must be `3·width·(y1 − y0)`). Hosts split the
/// rows across threads; each call is independent and allocation-free.
///
/// ```
/// use whitted::trace::{render_rows, Background, Camera, Scene, TraceOptions, TraceStats};
/// use whitted::Vec3;
/// let scene = Scene { background: Background::constant(Vec3::ONE), ..Scene::default() }.prepare().unwrap();
/// let cam = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 60.0, 1.0);
/// let mut rgb = [0.0f32; 3 * 4 * 2];
/// let mut stats = TraceStats::default();
/// render_rows(&scene, &cam, &TraceOptions::default(), 4, 4, 1, 3, &mut rgb, &mut stats).unwrap();
/// assert!(rgb.iter().all(|&c| c == 1.0));
/// assert_eq!(stats.camera_rays, 8);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn render_rows(
    ps: &PreparedScene<'_>,
    camera: &Camera,
    opts: &TraceOptions,
    width: u32,
    height: u32,
    y0: u32,
    y1: u32,
    out: &mut [f32],
    stats: &mut TraceStats,
) -> Result<(), TraceError> {
    let rows = y1.checked_sub(y0).ok_or(TraceError::BadBuffer)?;
    let expected = (width as usize)
        .checked_mul(rows as usize)
        .and_then(|n| n.checked_mul(3));
    if y1 > height || width == 0 || expected != Some(out.len()) {
        return Err(TraceError::BadBuffer);
    }
    let mut pixels = out.chunks_exact_mut(3);
    for y in y0..y1 {
        for x in 0..width {
            let c = trace(ps, &camera.pixel_ray(x, y, width, height), opts, stats)?;
            if let Some(px) = pixels.next() {
                px.copy_from_slice(&c.to_array());
            }
        }
    }
    Ok(())
}
