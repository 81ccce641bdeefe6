//! Status codes of the fallible trace and BVH functions of the C ABI, and the pointer checks
//! that produce most of them.
//!
//! Every fallible function returns a `WtStatus`: `WT_STATUS_OK` (0) or one error code. The
//! values are stable; `wt_status_str` names them. Codes 1 and 3..=6 equal
//! [`TraceError::code`] of the Rust error they report; a BVH error is `16 +` its
//! [`BvhError`] discriminant.
use crate::bvh::BvhError;
use crate::trace::TraceError;
use core::ffi::c_char;

/// The result of a fallible `wt_*` function: `WT_STATUS_OK` or one of the `WT_STATUS_*`
/// error codes (a `uint32_t`, never a C enum, so any value is safe to pass around).
///
/// ```
/// use whitted::capi::{WtStatus, WT_STATUS_OK, WT_STATUS_BVH_CYCLE};
/// let s: WtStatus = WT_STATUS_BVH_CYCLE;
/// assert_ne!(s, WT_STATUS_OK);
/// ```
pub type WtStatus = u32;

/// Success.
pub const WT_STATUS_OK: WtStatus = 0;
/// A count is impossible for the array it describes (count × element size exceeds
/// `PTRDIFF_MAX` or wraps the address space).
pub const WT_STATUS_BAD_COUNTS: WtStatus = 1;
/// A primitive (or `camera_medium`) names a material index `>= material_count`.
pub const WT_STATUS_MATERIAL_OUT_OF_RANGE: WtStatus = 3;
/// A NaN, an infinity, a value out of its documented range, or an enum field
/// (`WtMaterial::fresnel`, `WtBackground::kind`, the `WtTraceOptions` modes, a build
/// quality) holding a value none of its constants has.
pub const WT_STATUS_INVALID_PARAMETER: WtStatus = 4;
/// `WtTraceOptions::max_depth` exceeds `WT_MAX_DEPTH`.
pub const WT_STATUS_DEPTH_OVER_MAXIMUM: WtStatus = 5;
/// An output buffer is too small for the requested rows, or the rows are not a range inside
/// the image (`y0 > y1`, `y1 > height`, `width == 0`).
pub const WT_STATUS_BAD_BUFFER: WtStatus = 6;
/// A required pointer is NULL, or an array pointer is NULL while its count is > 0.
pub const WT_STATUS_NULL_POINTER: WtStatus = 7;
/// A pointer is not aligned for its type (`WtBvhNode` arrays need 16 bytes).
pub const WT_STATUS_MISALIGNED: WtStatus = 8;
/// A `WtPreparedScene` that `wt_scene_prepare` did not fill, or whose fields were changed
/// since (its `validated_magic` does not match them).
pub const WT_STATUS_NOT_PREPARED: WtStatus = 9;
/// A host-side helper (`wt_bvh_build`) failed unexpectedly; nothing was returned.
pub const WT_STATUS_INTERNAL_ERROR: WtStatus = 10;
/// BVH: an inner node's children `first_index`, `first_index + 1` are not both valid nodes.
pub const WT_STATUS_BVH_CHILD_OUT_OF_RANGE: WtStatus = 17;
/// BVH: a leaf's range runs past the end of the primitive-index array.
pub const WT_STATUS_BVH_LEAF_OUT_OF_RANGE: WtStatus = 18;
/// BVH: a primitive index is `>= triangle_count + sphere_count`.
pub const WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE: WtStatus = 19;
/// BVH: a node is reached twice (a cycle, a self-loop or a shared subtree).
pub const WT_STATUS_BVH_CYCLE: WtStatus = 20;
/// BVH: a node is deeper than `WT_MAX_TRAVERSAL_DEPTH`.
pub const WT_STATUS_BVH_TOO_DEEP: WtStatus = 21;
/// BVH: a traversal of an unvalidated BVH ran out of stack (no node was dropped silently).
pub const WT_STATUS_BVH_STACK_OVERFLOW: WtStatus = 22;
/// BVH: a node's box has a NaN coordinate.
pub const WT_STATUS_BVH_NAN_BOX: WtStatus = 23;
/// BVH: a child's box is not inside its parent's.
pub const WT_STATUS_BVH_BOX_NOT_NESTED: WtStatus = 24;

/// The status reporting a BVH error.
#[inline]
pub(crate) const fn bvh_status(e: BvhError) -> WtStatus {
    match e {
        BvhError::ChildOutOfRange => WT_STATUS_BVH_CHILD_OUT_OF_RANGE,
        BvhError::LeafOutOfRange => WT_STATUS_BVH_LEAF_OUT_OF_RANGE,
        BvhError::PrimitiveOutOfRange => WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE,
        BvhError::Cycle => WT_STATUS_BVH_CYCLE,
        BvhError::TooDeep => WT_STATUS_BVH_TOO_DEEP,
        BvhError::StackOverflow => WT_STATUS_BVH_STACK_OVERFLOW,
        BvhError::NanBox => WT_STATUS_BVH_NAN_BOX,
        BvhError::BoxNotNested => WT_STATUS_BVH_BOX_NOT_NESTED,
    }
}

/// The status reporting a trace error.
#[inline]
pub(crate) const fn trace_status(e: TraceError) -> WtStatus {
    match e {
        TraceError::BadCounts => WT_STATUS_BAD_COUNTS,
        TraceError::Bvh(b) => bvh_status(b),
        TraceError::MaterialOutOfRange => WT_STATUS_MATERIAL_OUT_OF_RANGE,
        TraceError::InvalidParameter => WT_STATUS_INVALID_PARAMETER,
        TraceError::DepthOverMaximum => WT_STATUS_DEPTH_OVER_MAXIMUM,
        TraceError::BadBuffer => WT_STATUS_BAD_BUFFER,
    }
}

// The documented correspondence with the Rust error codes and discriminants.
const _: () = {
    assert!(WT_STATUS_BAD_COUNTS as i32 == TraceError::BadCounts.code());
    assert!(WT_STATUS_MATERIAL_OUT_OF_RANGE as i32 == TraceError::MaterialOutOfRange.code());
    assert!(WT_STATUS_INVALID_PARAMETER as i32 == TraceError::InvalidParameter.code());
    assert!(WT_STATUS_DEPTH_OVER_MAXIMUM as i32 == TraceError::DepthOverMaximum.code());
    assert!(WT_STATUS_BAD_BUFFER as i32 == TraceError::BadBuffer.code());
    assert!(bvh_status(BvhError::ChildOutOfRange) == 16 + BvhError::ChildOutOfRange as u32);
    assert!(bvh_status(BvhError::LeafOutOfRange) == 16 + BvhError::LeafOutOfRange as u32);
    assert!(bvh_status(BvhError::PrimitiveOutOfRange) == 16 + BvhError::PrimitiveOutOfRange as u32);
    assert!(bvh_status(BvhError::Cycle) == 16 + BvhError::Cycle as u32);
    assert!(bvh_status(BvhError::TooDeep) == 16 + BvhError::TooDeep as u32);
    assert!(bvh_status(BvhError::StackOverflow) == 16 + BvhError::StackOverflow as u32);
    assert!(bvh_status(BvhError::NanBox) == 16 + BvhError::NanBox as u32);
    assert!(bvh_status(BvhError::BoxNotNested) == 16 + BvhError::BoxNotNested as u32);
};

/// `Ok(())` as `WT_STATUS_OK`, an error as itself.
#[inline]
pub(crate) fn status(r: Result<(), WtStatus>) -> WtStatus {
    match r {
        Ok(()) => WT_STATUS_OK,
        Err(s) => s,
    }
}

/// A static NUL-terminated English description of `status`, e.g. "ok" or
/// "BVH node reached twice (cycle or shared subtree)"; "unknown status" for a value that is
/// no `WT_STATUS_*` constant. Never NULL, never to be freed.
///
/// ```
/// use whitted::capi::{wt_status_str, WT_STATUS_OK, WT_STATUS_NULL_POINTER};
/// let s = |code| unsafe { std::ffi::CStr::from_ptr(wt_status_str(code)) }.to_str().unwrap();
/// assert_eq!(s(WT_STATUS_OK), "ok");
/// assert_eq!(s(WT_STATUS_NULL_POINTER), "NULL pointer");
/// assert_eq!(s(12345), "unknown status");
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub extern "C" fn wt_status_str(status: WtStatus) -> *const c_char {
    let s: &'static str = match status {
        WT_STATUS_OK => "ok\0",
        WT_STATUS_BAD_COUNTS => "count too large for its array\0",
        WT_STATUS_MATERIAL_OUT_OF_RANGE => "material index out of range\0",
        WT_STATUS_INVALID_PARAMETER => {
            "non-finite or out-of-range parameter, or unknown enum value\0"
        }
        WT_STATUS_DEPTH_OVER_MAXIMUM => "max_depth exceeds WT_MAX_DEPTH\0",
        WT_STATUS_BAD_BUFFER => "output buffer too small or rows outside the image\0",
        WT_STATUS_NULL_POINTER => "NULL pointer\0",
        WT_STATUS_MISALIGNED => "misaligned pointer\0",
        WT_STATUS_NOT_PREPARED => "scene not prepared by wt_scene_prepare, or changed since\0",
        WT_STATUS_INTERNAL_ERROR => "internal error in a host-side helper\0",
        WT_STATUS_BVH_CHILD_OUT_OF_RANGE => "BVH child index out of range\0",
        WT_STATUS_BVH_LEAF_OUT_OF_RANGE => "BVH leaf range runs past primitive_indices\0",
        WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE => "BVH primitive index out of range\0",
        WT_STATUS_BVH_CYCLE => "BVH node reached twice (cycle or shared subtree)\0",
        WT_STATUS_BVH_TOO_DEEP => "BVH deeper than the traversal stack\0",
        WT_STATUS_BVH_STACK_OVERFLOW => "BVH traversal stack overflow\0",
        WT_STATUS_BVH_NAN_BOX => "BVH node box has a NaN coordinate\0",
        WT_STATUS_BVH_BOX_NOT_NESTED => "BVH child box not inside its parent box\0",
        _ => "unknown status\0",
    };
    s.as_ptr().cast()
}

/// The C array `ptr[0..len]` as a slice: empty when `len == 0` (whatever `ptr`), else
/// `WT_STATUS_NULL_POINTER` for NULL, `WT_STATUS_MISALIGNED` for a misaligned pointer and
/// `WT_STATUS_BAD_COUNTS` when the array could not exist (more than `isize::MAX` bytes or
/// wrapping the address space).
///
/// # Safety
/// When the checks pass, `ptr[0..len]` must be readable and not written during `'a`.
#[inline]
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, len: usize) -> Result<&'a [T], WtStatus> {
    if len == 0 {
        return Ok(&[]);
    }
    check_array(ptr, len)?;
    // SAFETY: non-NULL, aligned, in-bounds size; readability is the caller's contract.
    Ok(unsafe { core::slice::from_raw_parts(ptr, len) })
}

/// As [`slice`], for an output array.
///
/// # Safety
/// When the checks pass, `ptr[0..len]` must be writable and not otherwise accessed during `'a`.
#[inline]
pub(crate) unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize) -> Result<&'a mut [T], WtStatus> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_array(ptr.cast_const(), len)?;
    // SAFETY: non-NULL, aligned, in-bounds size; writability is the caller's contract.
    Ok(unsafe { core::slice::from_raw_parts_mut(ptr, len) })
}

/// The checks shared by [`slice`] and [`slice_mut`] for `len > 0`.
#[inline]
fn check_array<T>(ptr: *const T, len: usize) -> Result<(), WtStatus> {
    check_ptr(ptr)?;
    let bytes = len
        .checked_mul(core::mem::size_of::<T>())
        .ok_or(WT_STATUS_BAD_COUNTS)?;
    let fits = bytes <= isize::MAX as usize && (ptr as usize).checked_add(bytes).is_some();
    if fits {
        Ok(())
    } else {
        Err(WT_STATUS_BAD_COUNTS)
    }
}

/// `WT_STATUS_NULL_POINTER` for NULL, `WT_STATUS_MISALIGNED` for a misaligned pointer.
#[inline]
pub(crate) fn check_ptr<T>(ptr: *const T) -> Result<(), WtStatus> {
    if ptr.is_null() {
        Err(WT_STATUS_NULL_POINTER)
    } else if !ptr.is_aligned() {
        Err(WT_STATUS_MISALIGNED)
    } else {
        Ok(())
    }
}

/// As [`check_ptr`], but NULL is fine (an optional pointer): `Ok(false)` for NULL.
#[inline]
pub(crate) fn check_optional<T>(ptr: *const T) -> Result<bool, WtStatus> {
    if ptr.is_null() {
        Ok(false)
    } else {
        check_ptr(ptr).map(|()| true)
    }
}

/// Copies `*ptr` out after [`check_ptr`].
///
/// # Safety
/// When the checks pass, `ptr` must be readable, and every bit pattern C can store in it must
/// be a valid `T` (plain numbers, raw and optional function pointers; no `bool`, no enum).
#[inline]
pub(crate) unsafe fn read<T: Copy>(ptr: *const T) -> Result<T, WtStatus> {
    check_ptr(ptr)?;
    // SAFETY: non-NULL and aligned; the rest is the caller's contract.
    Ok(unsafe { ptr.read() })
}
