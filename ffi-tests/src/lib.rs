//! The C side of whitted's FFI tests, seen from Rust.
//!
//! `c/wt_calls.c` (compiled by `build.rs` as strict C99 with `-ffp-contract=off`, against
//! `include/whitted.h`) holds batch drivers: each reads flat `f32` records, builds the header's
//! structs field by field, calls a `wt_*` function as any C host would and writes every output
//! back. Output pointers are pre-filled with [`SENTINEL_BITS`] and copied back whatever the
//! return value, so a test can check "left untouched on false". The wrappers here turn those
//! drivers into safe functions over slices; `tests/bit_identity.rs` compares their results bit
//! for bit with the Rust API.
//!
//! The `wt_*` symbols the C objects call are whitted's own `#[no_mangle]` functions, resolved
//! from the whitted rlib (feature `capi`) when the test binary is linked: no staticlib needed.
//!
//! ```
//! let layout = whitted_ffi_tests::c_layout();
//! assert_eq!(layout[0], core::mem::size_of::<whitted::capi::WtVec3>());
//! ```
use core::ffi::{c_char, c_int, CStr};

pub use whitted;

/// Floats in one ray record: origin xyz, dir xyz, t_min, t_max.
///
/// ```
/// assert_eq!(whitted_ffi_tests::RAY_F, 8);
/// ```
pub const RAY_F: usize = 8;

/// Floats in one hit record: t, point xyz, normal xyz, u, v.
///
/// ```
/// assert_eq!(whitted_ffi_tests::HIT_F, 9);
/// ```
pub const HIT_F: usize = 9;

/// The bit pattern (a quiet NaN with an unusual payload) that the C drivers write into output
/// locations before a call; finding it afterwards means the call left the output untouched.
///
/// ```
/// assert!(f32::from_bits(whitted_ffi_tests::SENTINEL_BITS).is_nan());
/// ```
pub const SENTINEL_BITS: u32 = 0x7fa5_a5a5;

mod sys {
    use core::ffi::{c_char, c_int};
    extern "C" {
        pub fn c_ray_sphere_batch(i: *const f32, n: usize, naive: c_int, o: *mut f32, f: *mut u8);
        pub fn c_ray_triangle_batch(i: *const f32, n: usize, fast: c_int, o: *mut f32, f: *mut u8);
        pub fn c_ray_plane_batch(i: *const f32, n: usize, o: *mut f32, f: *mut u8);
        pub fn c_reflect_batch(i: *const f32, n: usize, o: *mut f32);
        pub fn c_refract_batch(i: *const f32, n: usize, o: *mut f32, f: *mut u8);
        pub fn c_critical_angle_batch(i: *const f32, n: usize, o: *mut f32, f: *mut u8);
        pub fn c_dielectric_batch(i: *const f32, n: usize, o: *mut f32);
        pub fn c_conductor_batch(i: *const f32, n: usize, o: *mut f32);
        pub fn c_beer_batch(i: *const f32, n: usize, o: *mut f32);
        pub fn c_null_pointer_checks() -> u32;
        pub fn c_layout(out: *mut usize);
        pub fn c_version() -> *const c_char;
    }
}

/// What a batch of C calls gave: `stride` output floats per record, and for the functions
/// that return `bool`, the return values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Batch {
    /// Output floats, `stride` per record.
    pub out: Vec<f32>,
    /// The `bool` each call returned (empty for functions without one).
    pub found: Vec<bool>,
}

impl Batch {
    /// The output floats of record `i` (empty when out of range).
    ///
    /// ```
    /// let b = whitted_ffi_tests::Batch { out: vec![1.0, 2.0, 3.0, 4.0], found: vec![] };
    /// assert_eq!(b.record(1, 2), &[3.0, 4.0]);
    /// assert!(b.record(5, 2).is_empty());
    /// ```
    pub fn record(&self, i: usize, stride: usize) -> &[f32] {
        self.out.get(i * stride..(i + 1) * stride).unwrap_or(&[])
    }
}

type Driver = unsafe extern "C" fn(*const f32, usize, *mut f32, *mut u8);

/// Runs a driver over `input` (records of `in_f` floats), `out_f` output floats per record.
fn run(
    input: &[f32],
    in_f: usize,
    out_f: usize,
    with_found: bool,
    call: impl FnOnce(*const f32, usize, *mut f32, *mut u8),
) -> Batch {
    assert_eq!(
        input.len() % in_f,
        0,
        "input is not a whole number of {in_f}-float records"
    );
    let n = input.len() / in_f;
    let mut out = vec![0.0_f32; n * out_f];
    let mut found = vec![0_u8; if with_found { n } else { 0 }];
    call(input.as_ptr(), n, out.as_mut_ptr(), found.as_mut_ptr());
    Batch {
        out,
        found: found.into_iter().map(|b| b != 0).collect(),
    }
}

fn run_found(input: &[f32], in_f: usize, out_f: usize, driver: Driver) -> Batch {
    // SAFETY: `run` sizes `out` (n * out_f) and `found` (n) for the n records the driver reads.
    run(input, in_f, out_f, true, |i, n, o, f| unsafe {
        driver(i, n, o, f)
    })
}

/// `wt_ray_sphere` (or `wt_ray_sphere_naive`) from C over records ray(8) + center(3) + radius.
///
/// ```
/// let b = whitted_ffi_tests::ray_sphere(&[0.0; 12], false);
/// assert_eq!((b.out.len(), b.found), (9, vec![false])); // zero direction
/// ```
pub fn ray_sphere(input: &[f32], naive: bool) -> Batch {
    let naive = c_int::from(naive);
    // SAFETY: buffers sized by `run`.
    run(input, RAY_F + 4, HIT_F, true, |i, n, o, f| unsafe {
        sys::c_ray_sphere_batch(i, n, naive, o, f)
    })
}

/// `wt_ray_triangle` (or `wt_ray_triangle_fast`) from C over records ray(8) + a, b, c (9).
///
/// ```
/// let b = whitted_ffi_tests::ray_triangle(&[0.0; 17], true);
/// assert_eq!(b.found, vec![false]);
/// ```
pub fn ray_triangle(input: &[f32], fast: bool) -> Batch {
    let fast = c_int::from(fast);
    // SAFETY: buffers sized by `run`.
    run(input, RAY_F + 9, HIT_F, true, |i, n, o, f| unsafe {
        sys::c_ray_triangle_batch(i, n, fast, o, f)
    })
}

/// `wt_ray_plane` from C over records ray(8) + normal(3) + offset.
///
/// ```
/// let b = whitted_ffi_tests::ray_plane(&[0.0; 12]);
/// assert_eq!(b.found, vec![false]);
/// ```
pub fn ray_plane(input: &[f32]) -> Batch {
    run_found(input, RAY_F + 4, HIT_F, sys::c_ray_plane_batch)
}

/// `wt_reflect` from C over records d(3) + n(3); 3 output floats each.
///
/// ```
/// let b = whitted_ffi_tests::reflect(&[1.0, -1.0, 0.0, 0.0, 1.0, 0.0]);
/// assert_eq!(b.out, vec![1.0, 1.0, 0.0]);
/// ```
pub fn reflect(input: &[f32]) -> Batch {
    // SAFETY: buffers sized by `run`.
    run(input, 6, 3, false, |i, n, o, _| unsafe {
        sys::c_reflect_batch(i, n, o)
    })
}

/// `wt_refract` from C over records d(3) + n(3) + n1 + n2; 3 output floats each.
///
/// ```
/// let b = whitted_ffi_tests::refract(&[0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.5]);
/// assert_eq!(b.found.len(), 1);
/// ```
pub fn refract(input: &[f32]) -> Batch {
    run_found(input, 8, 3, sys::c_refract_batch)
}

/// `wt_critical_angle` from C over records n1 + n2; 1 output float each.
///
/// ```
/// let b = whitted_ffi_tests::critical_angle(&[1.0, 1.5]);
/// assert_eq!(b.found, vec![false]); // n1 <= n2: no total internal reflection
/// ```
pub fn critical_angle(input: &[f32]) -> Batch {
    run_found(input, 2, 1, sys::c_critical_angle_batch)
}

/// The dielectric Fresnel functions from C over records cos_i + n1 + n2; 7 output floats each:
/// `wt_fresnel`, `wt_fresnel_sp` (rs, rp), `wt_fresnel_dielectric_sp` (rs, rp, cos_t) and
/// `wt_schlick`.
///
/// ```
/// let b = whitted_ffi_tests::dielectric(&[1.0, 1.0, 1.5]);
/// assert_eq!(b.out.len(), 7);
/// ```
pub fn dielectric(input: &[f32]) -> Batch {
    // SAFETY: buffers sized by `run`.
    run(input, 3, 7, false, |i, n, o, _| unsafe {
        sys::c_dielectric_batch(i, n, o)
    })
}

/// `wt_fresnel_conductor` from C over records cos_i + eta(3) + k(3); 3 output floats each.
///
/// ```
/// let b = whitted_ffi_tests::conductor(&[1.0, 0.2, 0.9, 1.1, 3.9, 2.4, 2.3]);
/// assert_eq!(b.out.len(), 3);
/// ```
pub fn conductor(input: &[f32]) -> Batch {
    // SAFETY: buffers sized by `run`.
    run(input, 7, 3, false, |i, n, o, _| unsafe {
        sys::c_conductor_batch(i, n, o)
    })
}

/// `wt_beer` from C over records sigma(3) + distance; 3 output floats each.
///
/// ```
/// let b = whitted_ffi_tests::beer(&[0.0, 0.5, 1.0, 2.0]);
/// assert_eq!(b.out.len(), 3);
/// ```
pub fn beer(input: &[f32]) -> Batch {
    // SAFETY: buffers sized by `run`.
    run(input, 4, 3, false, |i, n, o, _| unsafe {
        sys::c_beer_batch(i, n, o)
    })
}

/// Every pointer-taking `wt_*` function called from C with NULL pointers (alone and together,
/// on inputs that would otherwise hit); returns the bit mask of the checks that failed, 0 when
/// all returned `false` and left the other output untouched.
///
/// ```
/// assert_eq!(whitted_ffi_tests::null_pointer_checks(), 0);
/// ```
pub fn null_pointer_checks() -> u32 {
    // SAFETY: takes no arguments; it only passes NULL or its own locals.
    unsafe { sys::c_null_pointer_checks() }
}

/// The struct layout C sees through the header: sizeof(WtVec3), offsetof(WtVec3, z),
/// sizeof(WtRay), offsetof(WtRay, dir / t_min / t_max), sizeof(WtHit), offsetof(WtHit, point /
/// normal / u / v), sizeof(WtFresnelDielectric), sizeof(bool).
///
/// ```
/// assert_eq!(whitted_ffi_tests::c_layout()[12], 1); // sizeof(bool)
/// ```
pub fn c_layout() -> [usize; 13] {
    let mut out = [0_usize; 13];
    // SAFETY: the C side writes exactly 13 `size_t`s.
    unsafe { sys::c_layout(out.as_mut_ptr()) };
    out
}

/// `wt_version()` as C sees it.
///
/// ```
/// assert!(!whitted_ffi_tests::c_version().is_empty());
/// ```
pub fn c_version() -> String {
    // SAFETY: wt_version returns a static NUL-terminated string, never NULL.
    let ptr: *const c_char = unsafe { sys::c_version() };
    // SAFETY: as above.
    unsafe { CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}
