use glam::Vec3;

/// Which background a ray that leaves the scene sees.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BackgroundKind {
    /// `color` everywhere.
    #[default]
    Constant,
    /// A vertical sky gradient: `lerp(color, zenith, s^exponent)` with `s = max(0, d̂·up)`.
    Gradient,
    /// The business card's sky: `color·(1 − d̂·up)^exponent`.
    Card,
}

/// The radiance of rays that leave the scene.
///
/// ```
/// use whitted::{trace::Background, Vec3};
/// let sky = Background::gradient(Vec3::ONE, Vec3::new(0.2, 0.4, 1.0), Vec3::Z, 1.0);
/// assert_eq!(sky.radiance(Vec3::Z), Vec3::new(0.2, 0.4, 1.0));
/// assert_eq!(sky.radiance(-Vec3::Z), Vec3::ONE);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Background {
    /// Which formula.
    pub kind: BackgroundKind,
    /// Constant colour, horizon colour (gradient) or sky colour (card).
    pub color: Vec3,
    /// Zenith colour (gradient).
    pub zenith: Vec3,
    /// The up direction (unit).
    pub up: Vec3,
    /// Exponent of the gradient.
    pub exponent: f32,
}

impl Default for Background {
    fn default() -> Self {
        Background::constant(Vec3::ZERO)
    }
}

impl Background {
    /// A constant colour.
    ///
    /// ```
    /// # use whitted::{trace::Background, Vec3};
    /// assert_eq!(Background::constant(Vec3::X).radiance(Vec3::Y), Vec3::X);
    /// ```
    pub const fn constant(color: Vec3) -> Self {
        Background {
            kind: BackgroundKind::Constant,
            color,
            zenith: color,
            up: Vec3::Y,
            exponent: 1.0,
        }
    }

    /// A vertical gradient from `horizon` (and below) to `zenith`.
    ///
    /// ```
    /// # use whitted::{trace::Background, Vec3};
    /// let b = Background::gradient(Vec3::ZERO, Vec3::ONE, Vec3::Y, 1.0);
    /// // 30° above the horizon: s = sin 30° = 0.5.
    /// let c = b.radiance(Vec3::new(0.75f32.sqrt(), 0.5, 0.0));
    /// assert!((c - Vec3::splat(0.5)).abs().max_element() < 1e-6);
    /// ```
    pub const fn gradient(horizon: Vec3, zenith: Vec3, up: Vec3, exponent: f32) -> Self {
        Background {
            kind: BackgroundKind::Gradient,
            color: horizon,
            zenith,
            up,
            exponent,
        }
    }

    /// The business card's sky `color·(1 − d̂·up)^exponent`.
    ///
    /// ```
    /// # use whitted::{trace::Background, Vec3};
    /// let b = Background::card(Vec3::new(0.7, 0.6, 1.0), Vec3::Z, 4.0);
    /// assert_eq!(b.radiance(Vec3::Z), Vec3::ZERO);
    /// ```
    pub const fn card(color: Vec3, up: Vec3, exponent: f32) -> Self {
        Background {
            kind: BackgroundKind::Card,
            color,
            zenith: Vec3::ZERO,
            up,
            exponent,
        }
    }

    /// True when every field is finite and the exponent is >= 0.
    ///
    /// ```
    /// # use whitted::{trace::Background, Vec3};
    /// assert!(Background::constant(Vec3::ONE).is_valid());
    /// assert!(!Background::constant(Vec3::NAN).is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        self.color.is_finite()
            && self.zenith.is_finite()
            && self.up.is_finite()
            && self.exponent.is_finite()
            && self.exponent >= 0.0
    }

    /// Radiance seen along `dir` (any non-zero length).
    ///
    /// ```
    /// # use whitted::{trace::Background, Vec3};
    /// let b = Background::card(Vec3::ONE, Vec3::Z, 1.0);
    /// assert_eq!(b.radiance(Vec3::new(0.0, 0.0, -3.0)), Vec3::splat(2.0));
    /// ```
    #[inline]
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        match self.kind {
            BackgroundKind::Constant => self.color,
            BackgroundKind::Gradient => {
                let s = dir.normalize_or_zero().dot(self.up).max(0.0);
                self.color.lerp(self.zenith, libm::powf(s, self.exponent))
            }
            BackgroundKind::Card => {
                let s = 1.0 - dir.normalize_or_zero().dot(self.up);
                self.color * libm::powf(s.max(0.0), self.exponent)
            }
        }
    }
}
