//! A pinhole camera, a thin lens around it, and the row-range renderers hosts parallelise over.

use super::integrator::trace_with;
use super::intersect::Scratch;
use super::{PreparedScene, Sampler, TraceError, TraceOptions, TraceStats};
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

/// The shape of a thin lens's aperture.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Aperture {
    /// A disc of radius `lens_radius` (a real lens), sampled by Shirley and Chiu's concentric
    /// map of the unit square.
    #[default]
    Disk,
    /// A square of half-width `lens_radius` with edges along the camera's `right` and `up`
    /// (the business card's lens).
    Square,
}

/// A thin lens: the rays of a [`Camera`] refocused through a point of an aperture around its
/// origin. Every ray through `(sx, sy)` meets the pinhole ray at the focal point
/// `F = origin + focus_distance·(forward + sx·right + sy·up)` on the plane at distance
/// `focus_distance` along `forward` (sharp there), and leaves from
/// `L = origin + lens_radius·(a·r̂ + b·û)` where `(a, b)` is the aperture point of `(lens_u,
/// lens_v) ∈ [0, 1)²`; points off the focal plane blur by `lens_radius·|1 − focus/depth|`.
///
/// The camera's `forward` must be unit and `right`, `up` perpendicular to it (as
/// [`Camera::look_at`] makes them); `lens_radius = 0` is the pinhole camera, bit for bit.
///
/// ```
/// use whitted::{trace::{Aperture, Camera, ThinLens}, Vec3};
/// let camera = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, 1.0);
/// let lens = ThinLens { camera, lens_radius: 0.1, focus_distance: 4.0, aperture: Aperture::Square };
/// // The lens corner (1, 1) of the square: leaves from (0.1, 0.1, 0) towards F = (0, 0, -4).
/// let r = lens.ray(0.0, 0.0, 1.0, 1.0);
/// assert!((r.origin - Vec3::new(0.1, 0.1, 0.0)).length() < 1e-6);
/// assert!((r.origin + r.dir - Vec3::new(0.0, 0.0, -4.0)).length() < 1e-6);
/// assert_eq!(ThinLens { lens_radius: 0.0, ..lens }.ray(0.3, 0.2, 0.9, 0.1), camera.ray(0.3, 0.2));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// The pinhole camera whose rays are refocused.
    pub camera: Camera,
    /// Radius of the disc, or half-width of the square (scene units); `0` is a pinhole.
    pub lens_radius: f32,
    /// Distance of the plane in focus along `forward` (> 0).
    pub focus_distance: f32,
    /// Shape of the aperture.
    pub aperture: Aperture,
}

impl ThinLens {
    /// A pinhole: `lens_radius = 0`, in focus everywhere.
    ///
    /// ```
    /// # use whitted::{trace::{Camera, ThinLens}, Vec3};
    /// let cam = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 90.0, 1.0);
    /// assert_eq!(ThinLens::pinhole(cam).ray(0.5, 0.5, 0.7, 0.7), cam.ray(0.5, 0.5));
    /// ```
    pub const fn pinhole(camera: Camera) -> Self {
        ThinLens {
            camera,
            lens_radius: 0.0,
            focus_distance: 1.0,
            aperture: Aperture::Disk,
        }
    }

    /// The ray through image point `(sx, sy) ∈ [-1, 1]²` leaving from the aperture point of
    /// `(lens_u, lens_v) ∈ [0, 1)²`. Its direction is `F − L` (not unit: the trace normalises).
    ///
    /// ```
    /// # use whitted::{trace::{Aperture, Camera, ThinLens}, Vec3};
    /// let camera = Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 90.0, 1.0);
    /// let lens = ThinLens { camera, lens_radius: 0.5, focus_distance: 2.0, aperture: Aperture::Disk };
    /// // The centre of the unit square maps to the centre of the disc: the pinhole ray, × 2.
    /// assert_eq!(lens.ray(0.0, 0.0, 0.5, 0.5).dir, Vec3::new(2.0, 0.0, 0.0));
    /// // (1, 0.5) maps to the disc's rim along +right.
    /// let r = lens.ray(0.0, 0.0, 1.0, 0.5);
    /// assert!((r.origin.length() - 0.5).abs() < 1e-6);
    /// ```
    #[inline]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub fn ray(&self, sx: f32, sy: f32, lens_u: f32, lens_v: f32) -> Ray {
        let c = &self.camera;
        if self.lens_radius == 0.0 {
            return c.ray(sx, sy);
        }
        let (a, b) = match self.aperture {
            Aperture::Disk => concentric_disk(lens_u, lens_v),
            Aperture::Square => (2.0 * lens_u - 1.0, 2.0 * lens_v - 1.0),
        };
        let pinhole = c.forward + c.right * sx + c.up * sy;
        let focus = pinhole * self.focus_distance;
        let offset =
            (c.right.normalize_or_zero() * a + c.up.normalize_or_zero() * b) * self.lens_radius;
        Ray::new(c.origin + offset, focus - offset)
    }
}

/// Shirley and Chiu's concentric map of `[0, 1)²` onto the unit disc (area-preserving, low
/// distortion): `(u, v) ↦ r·(cos φ, sin φ)` with `r`, `φ` from the square ring of `(2u−1, 2v−1)`.
#[inline]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
fn concentric_disk(u: f32, v: f32) -> (f32, f32) {
    let (x, y) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if x == 0.0 && y == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = core::f32::consts::FRAC_PI_4;
    let (r, phi) = if x.abs() > y.abs() {
        (x, quarter * (y / x))
    } else {
        (y, 2.0 * quarter - quarter * (x / y))
    };
    (r * libm::cosf(phi), r * libm::sinf(phi))
}

/// How many samples a pixel averages and the seed of its streams (see [`render_rows_sampled`]).
///
/// ```
/// use whitted::trace::Sampling;
/// let s = Sampling { samples_per_pixel: 64, seed: 1 };
/// assert_eq!(s.samples_per_pixel, 64);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampling {
    /// Samples per pixel (> 0).
    pub samples_per_pixel: u32,
    /// Seed of the render: pixel `i = y·width + x` uses the stream `Sampler::new(seed, i)`.
    pub seed: u64,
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
    check_rows(width, height, y0, y1, out)?;
    // One query scratch for all the pixels; each pixel is `trace` (the sampler of seed 0).
    let mut scratch = Scratch::new();
    fill_rows(width, y0, y1, out, |x, y| {
        let ray = camera.pixel_ray(x, y, width, height);
        let mut sampler = Sampler::new(0, 0);
        trace_with(ps, &ray, opts, &mut sampler, stats, &mut scratch)
    })
}

/// [`TraceError::BadBuffer`] unless `out` holds exactly rows `y0..y1` of a `width × height`
/// RGB image.
fn check_rows(width: u32, height: u32, y0: u32, y1: u32, out: &[f32]) -> Result<(), TraceError> {
    let rows = y1.checked_sub(y0).ok_or(TraceError::BadBuffer)?;
    let expected = (width as usize)
        .checked_mul(rows as usize)
        .and_then(|n| n.checked_mul(3));
    if y1 > height || width == 0 || expected != Some(out.len()) {
        return Err(TraceError::BadBuffer);
    }
    Ok(())
}

/// Fills rows `y0..y1` (checked by [`check_rows`]) pixel by pixel, row-major, with
/// `pixel(x, y)`.
fn fill_rows(
    width: u32,
    y0: u32,
    y1: u32,
    out: &mut [f32],
    mut pixel: impl FnMut(u32, u32) -> Result<Vec3, TraceError>,
) -> Result<(), TraceError> {
    let mut pixels = out.chunks_exact_mut(3);
    for y in y0..y1 {
        for x in 0..width {
            let c = pixel(x, y)?;
            if let Some(px) = pixels.next() {
                px.copy_from_slice(&c.to_array());
            }
        }
    }
    Ok(())
}

/// Renders rows `y0..y1` like [`render_rows`], each pixel the mean of
/// `sampling.samples_per_pixel` rays through the thin `lens`. Pixel `(x, y)` draws everything
/// from its own stream `Sampler::new(sampling.seed, y·width + x)`: per sample the jitter
/// `(j_x, j_y)` of the image point `(x + j_x, y + j_y)`, then the lens point, then the area
/// lights' points along the ray tree. The result is therefore independent of how the rows are
/// split across threads. `samples_per_pixel = 0` is [`TraceError::InvalidParameter`].
///
/// ```
/// use whitted::trace::{render_rows_sampled, Background, Camera, Sampling, Scene, ThinLens,
///                      TraceOptions, TraceStats};
/// use whitted::Vec3;
/// let scene = Scene { background: Background::constant(Vec3::ONE), ..Scene::default() }.prepare().unwrap();
/// let lens = ThinLens::pinhole(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Z, 60.0, 1.0));
/// let mut rgb = [0.0f32; 3 * 4 * 2];
/// let mut stats = TraceStats::default();
/// let sampling = Sampling { samples_per_pixel: 5, seed: 0 };
/// render_rows_sampled(&scene, &lens, &TraceOptions::default(), sampling, 4, 4, 1, 3, &mut rgb, &mut stats).unwrap();
/// assert!(rgb.iter().all(|&c| (c - 1.0).abs() < 1e-6));
/// assert_eq!(stats.camera_rays, 8 * 5);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn render_rows_sampled(
    ps: &PreparedScene<'_>,
    lens: &ThinLens,
    opts: &TraceOptions,
    sampling: Sampling,
    width: u32,
    height: u32,
    y0: u32,
    y1: u32,
    out: &mut [f32],
    stats: &mut TraceStats,
) -> Result<(), TraceError> {
    check_rows(width, height, y0, y1, out)?;
    let spp = sampling.samples_per_pixel;
    if spp == 0 {
        return Err(TraceError::InvalidParameter);
    }
    let (w, h) = (width as f32, height as f32);
    let mut scratch = Scratch::new();
    fill_rows(width, y0, y1, out, |x, y| {
        let index = u64::from(y) * u64::from(width) + u64::from(x);
        let mut sampler = Sampler::new(sampling.seed, index);
        let mut sum = Vec3::ZERO;
        for _ in 0..spp {
            let (jx, jy) = sampler.next_2d();
            let (lu, lv) = sampler.next_2d();
            let sx = 2.0 * ((x as f32 + jx) / w) - 1.0;
            let sy = 1.0 - 2.0 * ((y as f32 + jy) / h);
            let ray = lens.ray(sx, sy, lu, lv);
            sum += trace_with(ps, &ray, opts, &mut sampler, stats, &mut scratch)?;
        }
        Ok(sum / spp as f32)
    })
}
