//! The `extern "C"` layer (feature `capi`): a thin shell over the Rust API whose header,
//! `include/whitted.h`, is generated from this module by cbindgen.
//!
//! Every function converts its arguments, checks its pointers (NULL gives `false`, never a
//! crash), calls the Rust kernel of the same name and writes the result out; it never panics
//! or unwinds, and it gives the same bits as the Rust call. Output pointers are left untouched
//! when a function returns `false`.
//!
//! ```
//! use whitted::capi::{wt_fresnel, wt_version};
//! assert_eq!(wt_fresnel(0.5, 1.0, 1.5).to_bits(), whitted::fresnel_dielectric(0.5, 1.0, 1.5).to_bits());
//! let v = unsafe { std::ffi::CStr::from_ptr(wt_version()) };
//! assert_eq!(v.to_str(), Ok(env!("CARGO_PKG_VERSION")));
//! ```

mod bvh;
mod geometry;
mod optics;
mod status;
mod trace;
mod trace_types;
mod types;

pub use bvh::*;
pub use geometry::*;
pub use optics::*;
pub use status::*;
pub use trace::*;
pub use trace_types::*;
pub use types::*;

/// The crate version as a static NUL-terminated string, e.g. "0.1.0"; never NULL, never
/// to be freed.
///
/// ```
/// use whitted::capi::wt_version;
/// let v = unsafe { std::ffi::CStr::from_ptr(wt_version()) };
/// assert_eq!(v.to_str(), Ok(env!("CARGO_PKG_VERSION")));
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_version() -> *const core::ffi::c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}
