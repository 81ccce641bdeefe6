//! Ready-made scenes (feature `obvhs`): the demos, benchmarks and cross-language tests render
//! these, so that every program shows the same picture from the same numbers.

mod business_card;
mod whitted1980;

pub use business_card::{
    business_card, BusinessCard, BUSINESS_CARD_EXPOSURE, BUSINESS_CARD_ROWS, BUSINESS_CARD_SIZE,
    BUSINESS_CARD_SPP,
};
pub use whitted1980::{whitted_1980, WHITTED_1980_SIZE};

use crate::trace::{Camera, OwnedScene, TraceOptions};

/// A scene with the camera and trace options it is meant to be seen with.
///
/// ```
/// let demo = whitted::scenes::whitted_1980(64, 48);
/// assert_eq!((demo.width, demo.height), (64, 48));
/// ```
#[derive(Clone)]
pub struct Demo {
    /// The scene, BVH built.
    pub scene: OwnedScene,
    /// The camera.
    pub camera: Camera,
    /// Trace options.
    pub options: TraceOptions,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}
