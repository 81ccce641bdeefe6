//! # whitted
//!
//! An embeddable, `no_std`, allocation-free kernel for recursive (Whitted-style) ray optics.
//!
//! - [`geometry`]: rays, hits, ray/sphere, ray/triangle and ray/plane intersection, each in an
//!   exact and a fast variant where both exist.
//! - [`optics`]: reflection, refraction with total internal reflection, the critical angle,
//!   exact and Schlick Fresnel, conductor Fresnel and Beer's law.
//! - [`bvh`]: traversal of a caller-supplied BVH in obvhs's `Bvh2` node layout, validated,
//!   bounded and memory-safe.
//! - [`trace`]: the bounded-depth recursive trace with shadow rays, ambient, k_d/k_a/k_r/k_t,
//!   Fresnel-weighted reflection and transmission, Beer attenuation and a chosen termination colour.
//! - `capi` (feature `capi`): the `extern "C"` shell whose header is `include/whitted.h`.
//!
//! Every function is deterministic: no FMA contraction and transcendental functions from
//! `libm` on every target, so the same inputs give the same bits everywhere.
//!
//! ```
//! use whitted::{Vec3, refract};
//! let d = Vec3::new(0.0, -1.0, 0.0);
//! let t = refract(d, Vec3::Y, 1.0, 1.5).unwrap();
//! assert_eq!(t, d); // normal incidence passes straight through
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_op_in_unsafe_fn)]

pub use glam::Vec3;

pub mod bvh;
pub mod geometry;
pub mod optics;
pub mod trace;

#[cfg(feature = "obvhs")]
pub mod scenes;

#[cfg(feature = "capi")]
pub mod capi;

pub use bvh::{Bvh, BvhError, BvhNode, MAX_TRAVERSAL_DEPTH};
pub use geometry::*;
pub use optics::*;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(all(doctest, feature = "obvhs"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
