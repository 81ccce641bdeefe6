//! The `extern "C"` layer (feature `capi`): a thin shell over the Rust API (work in progress).
