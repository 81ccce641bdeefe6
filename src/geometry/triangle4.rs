//! Four triangles in structure-of-arrays lanes, tested against one ray at once.

use glam::Vec3;

/// Four triangles `(a, b, c)` in structure-of-arrays lanes (160 bytes, 16-byte aligned):
/// `a[axis][lane]` and so on, with `ids[lane]` the primitive id of each lane, or
/// [`EMPTY_SLOT`](crate::bvh::EMPTY_SLOT) (`u32::MAX`) for an unused lane.
///
/// A 4-wide BVH's leaves cover whole blocks, and a host lays the blocks out in its slot order
/// (block `k` = slots `4k .. 4k + 4`), so the kernel reads a leaf's triangles contiguously.
///
/// ```
/// use whitted::{Triangle4, Vec3};
/// let t = Triangle4::new(&[(7, [Vec3::ZERO, Vec3::X, Vec3::Y])]);
/// assert_eq!(t.ids, [7, u32::MAX, u32::MAX, u32::MAX]);
/// assert_eq!(t.lane(0), Some((7, [Vec3::ZERO, Vec3::X, Vec3::Y])));
/// assert_eq!(t.lane(1), None);
/// ```
#[repr(C, align(16))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "obvhs", derive(bytemuck::Pod, bytemuck::Zeroable))]
pub struct Triangle4 {
    /// First vertices: `a[axis][lane]`.
    pub a: [[f32; 4]; 3],
    /// Second vertices.
    pub b: [[f32; 4]; 3],
    /// Third vertices.
    pub c: [[f32; 4]; 3],
    /// Primitive id of each lane; `u32::MAX` for an unused lane.
    pub ids: [u32; 4],
}

impl Triangle4 {
    /// A block with no triangle (every lane unused, vertices zero).
    ///
    /// ```
    /// # use whitted::Triangle4;
    /// assert_eq!(Triangle4::EMPTY.ids, [u32::MAX; 4]);
    /// ```
    pub const EMPTY: Self = Self {
        a: [[0.0; 4]; 3],
        b: [[0.0; 4]; 3],
        c: [[0.0; 4]; 3],
        ids: [u32::MAX; 4],
    };

    /// A block of up to four `(id, [a, b, c])` triangles in lane order; lanes past
    /// `tris.len()` (and triangles past the fourth) are left unused.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// let t = Triangle4::new(&[(1, [Vec3::X; 3]), (2, [Vec3::Y; 3])]);
    /// assert_eq!(t.ids, [1, 2, u32::MAX, u32::MAX]);
    /// assert_eq!(t.a[1][1], 1.0); // lane 1's a.y
    /// ```
    pub fn new(tris: &[(u32, [Vec3; 3])]) -> Self {
        let mut block = Self::EMPTY;
        for (lane, &(id, [a, b, c])) in tris.iter().take(4).enumerate() {
            block.set_lane(lane, id, [a, b, c]);
        }
        block
    }

    /// Sets lane `lane` (ignored for `lane >= 4`).
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// let mut t = Triangle4::EMPTY;
    /// t.set_lane(3, 9, [Vec3::ZERO, Vec3::X, Vec3::Z]);
    /// assert_eq!(t.lane(3), Some((9, [Vec3::ZERO, Vec3::X, Vec3::Z])));
    /// ```
    pub fn set_lane(&mut self, lane: usize, id: u32, [a, b, c]: [Vec3; 3]) {
        if lane >= 4 {
            return;
        }
        for axis in 0..3 {
            self.a[axis][lane] = a[axis];
            self.b[axis][lane] = b[axis];
            self.c[axis][lane] = c[axis];
        }
        self.ids[lane] = id;
    }

    /// Lane `lane`'s id and vertices, `None` for an unused lane or `lane >= 4`.
    ///
    /// ```
    /// # use whitted::{Triangle4, Vec3};
    /// assert_eq!(Triangle4::EMPTY.lane(0), None);
    /// ```
    #[inline]
    pub fn lane(&self, lane: usize) -> Option<(u32, [Vec3; 3])> {
        let id = *self.ids.get(lane)?;
        if id == u32::MAX {
            return None;
        }
        let v = |p: &[[f32; 4]; 3]| -> Option<Vec3> {
            Some(Vec3::new(
                *p[0].get(lane)?,
                *p[1].get(lane)?,
                *p[2].get(lane)?,
            ))
        };
        Some((id, [v(&self.a)?, v(&self.b)?, v(&self.c)?]))
    }
}
