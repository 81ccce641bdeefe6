use crate::bvh::BvhError;
use core::fmt;

/// Why a scene was rejected or a trace could not complete.
///
/// ```
/// use whitted::trace::TraceError;
/// assert_eq!(TraceError::MaterialOutOfRange.code(), 3);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceError {
    /// A slice of per-primitive material indices is not as long as its primitive slice.
    BadCounts,
    /// The BVH failed validation or traversal.
    Bvh(BvhError),
    /// A primitive names a material index past the end of the material slice.
    MaterialOutOfRange,
    /// A material, light, plane, sphere or option holds a NaN, an infinity or a value out of
    /// its documented range (for instance an index of refraction <= 0 on a transmissive
    /// material, or a negative absorption coefficient).
    InvalidParameter,
    /// `TraceOptions::max_depth` exceeds [`MAX_DEPTH`](crate::trace::MAX_DEPTH).
    DepthOverMaximum,
    /// The output buffer does not match the requested rows of the image.
    BadBuffer,
}

impl TraceError {
    /// A stable small integer for this error (the C ABI's status values build on it).
    ///
    /// ```
    /// use whitted::trace::TraceError;
    /// assert_eq!(TraceError::BadCounts.code(), 1);
    /// ```
    pub const fn code(self) -> i32 {
        match self {
            TraceError::BadCounts => 1,
            TraceError::Bvh(_) => 2,
            TraceError::MaterialOutOfRange => 3,
            TraceError::InvalidParameter => 4,
            TraceError::DepthOverMaximum => 5,
            TraceError::BadBuffer => 6,
        }
    }
}

impl From<BvhError> for TraceError {
    fn from(e: BvhError) -> Self {
        TraceError::Bvh(e)
    }
}

impl fmt::Display for TraceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TraceError::BadCounts => {
                f.write_str("material index slice length differs from its primitive slice")
            }
            TraceError::Bvh(e) => write!(f, "malformed BVH: {e}"),
            TraceError::MaterialOutOfRange => f.write_str("material index out of range"),
            TraceError::InvalidParameter => {
                f.write_str("non-finite or out-of-range scene parameter")
            }
            TraceError::DepthOverMaximum => f.write_str("max_depth exceeds MAX_DEPTH"),
            TraceError::BadBuffer => f.write_str("output buffer does not match the image rows"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for TraceError {}
