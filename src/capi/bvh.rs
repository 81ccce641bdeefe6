//! The caller's BVH over the C ABI: its node type, the one-pass validation and (feature
//! `obvhs`, on in the default C build) a host-side build into an owned handle.
//!
//! A `WtBvhNode` array and a `uint32_t` primitive-index array are read in place (no copy),
//! exactly as the Rust kernel reads obvhs's `Bvh2::nodes` and `Bvh2::primitive_indices`.
use super::status::{bvh_status, check_optional, slice, status, WtStatus};
use crate::bvh::{Bvh, BvhNode};

/// One node of a binary BVH in obvhs's `Bvh2Node` layout: 48 bytes, 16-byte aligned.
///
/// - `min`, `max`: box corners as `x, y, z, pad` (the pad lane is ignored);
/// - `prim_count == 0`: an inner node whose children are `nodes[first_index]` and
///   `nodes[first_index + 1]`;
/// - `prim_count > 0`: a leaf over `primitive_indices[first_index .. first_index + prim_count]`;
/// - `meta1`, `meta2`: free words, ignored.
///
/// `nodes[0]` is the root. An array of them must be 16-byte aligned (the header declares the
/// alignment; `malloc` may not give it: use `aligned_alloc` or an array of this type).
///
/// ```
/// use whitted::capi::WtBvhNode;
/// assert_eq!((core::mem::size_of::<WtBvhNode>(), core::mem::align_of::<WtBvhNode>()), (48, 16));
/// let leaf = WtBvhNode { min: [0.0; 4], max: [1.0; 4], prim_count: 1, ..WtBvhNode::default() };
/// assert!(whitted::BvhNode::from(leaf).is_leaf());
/// ```
#[repr(C, align(16))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WtBvhNode {
    /// Box minimum corner: `x, y, z, pad`.
    pub min: [f32; 4],
    /// Box maximum corner: `x, y, z, pad`.
    pub max: [f32; 4],
    /// 0 for an inner node, otherwise the number of primitives in this leaf.
    pub prim_count: u32,
    /// Inner node: index of the first child. Leaf: first entry in the primitive indices.
    pub first_index: u32,
    /// Free word (obvhs `meta1`), ignored.
    pub meta1: u32,
    /// Free word (obvhs `meta2`), ignored.
    pub meta2: u32,
}

// `&[WtBvhNode]` is viewed as `&[BvhNode]` in place: same size, alignment and field offsets,
// and every field a float or a u32 (any bits are a valid value of both).
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<WtBvhNode>() == 48 && align_of::<WtBvhNode>() == 16);
    assert!(size_of::<BvhNode>() == size_of::<WtBvhNode>());
    assert!(align_of::<BvhNode>() == align_of::<WtBvhNode>());
    assert!(offset_of!(WtBvhNode, min) == offset_of!(BvhNode, min));
    assert!(offset_of!(WtBvhNode, max) == offset_of!(BvhNode, max));
    assert!(offset_of!(WtBvhNode, prim_count) == offset_of!(BvhNode, prim_count));
    assert!(offset_of!(WtBvhNode, first_index) == offset_of!(BvhNode, first_index));
    assert!(offset_of!(WtBvhNode, meta1) == offset_of!(BvhNode, meta1));
    assert!(offset_of!(WtBvhNode, meta2) == offset_of!(BvhNode, meta2));
};

impl From<WtBvhNode> for BvhNode {
    #[inline]
    fn from(n: WtBvhNode) -> Self {
        BvhNode {
            min: n.min,
            max: n.max,
            prim_count: n.prim_count,
            first_index: n.first_index,
            meta1: n.meta1,
            meta2: n.meta2,
        }
    }
}

impl From<BvhNode> for WtBvhNode {
    #[inline]
    fn from(n: BvhNode) -> Self {
        WtBvhNode {
            min: n.min,
            max: n.max,
            prim_count: n.prim_count,
            first_index: n.first_index,
            meta1: n.meta1,
            meta2: n.meta2,
        }
    }
}

/// Views `nodes[0..node_count]` and `indices[0..index_count]` as the kernel's borrowed BVH.
///
/// # Safety
/// As [`slice`] for both arrays.
#[inline]
pub(crate) unsafe fn borrow_bvh<'a>(
    nodes: *const WtBvhNode,
    node_count: usize,
    indices: *const u32,
    index_count: usize,
) -> Result<Bvh<'a>, WtStatus> {
    // SAFETY: forwarded from this function's contract.
    let nodes = unsafe { slice(nodes, node_count) }?;
    // SAFETY: as above.
    let indices = unsafe { slice(indices, index_count) }?;
    // SAFETY: same layout, any bits valid for both (asserted above); same length.
    let nodes =
        unsafe { core::slice::from_raw_parts(nodes.as_ptr().cast::<BvhNode>(), nodes.len()) };
    Ok(Bvh::new(nodes, indices))
}

/// Checks a BVH in one allocation-free pass (depth first; the first problem found is
/// returned): child links inside `nodes` (`WT_STATUS_BVH_CHILD_OUT_OF_RANGE`), leaf ranges
/// inside `primitive_indices` (`WT_STATUS_BVH_LEAF_OUT_OF_RANGE`), primitive ids
/// `< primitive_count` (`WT_STATUS_BVH_PRIMITIVE_OUT_OF_RANGE`), no node reached twice
/// (`WT_STATUS_BVH_CYCLE`), no node deeper than `WT_MAX_TRAVERSAL_DEPTH`
/// (`WT_STATUS_BVH_TOO_DEEP`), no NaN box (`WT_STATUS_BVH_NAN_BOX`), child boxes inside their
/// parents' (`WT_STATUS_BVH_BOX_NOT_NESTED`). `node_count == 0` is an empty scene:
/// `WT_STATUS_OK`. NULL with a count > 0 is `WT_STATUS_NULL_POINTER`, a node array that is
/// not 16-byte aligned `WT_STATUS_MISALIGNED`. `wt_scene_prepare` runs the same check;
/// traversal stays memory-safe on a BVH that never passed it.
///
/// # Safety
/// `nodes` must be NULL or point to `node_count` readable nodes, `primitive_indices` NULL or
/// to `primitive_index_count` readable `uint32_t`s.
///
/// ```
/// use whitted::capi::{wt_bvh_validate, WtBvhNode, WT_STATUS_OK, WT_STATUS_BVH_CHILD_OUT_OF_RANGE};
/// let leaf = WtBvhNode { min: [0.0; 4], max: [1.0; 4], prim_count: 1, ..WtBvhNode::default() };
/// let ids = [0u32];
/// assert_eq!(unsafe { wt_bvh_validate(&leaf, 1, ids.as_ptr(), 1, 1) }, WT_STATUS_OK);
/// // An inner node whose children would be nodes 1 and 2 of a one-node array:
/// let root = WtBvhNode { prim_count: 0, first_index: 1, ..leaf };
/// assert_eq!(unsafe { wt_bvh_validate(&root, 1, ids.as_ptr(), 1, 1) }, WT_STATUS_BVH_CHILD_OUT_OF_RANGE);
/// ```
#[no_mangle]
#[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
pub unsafe extern "C" fn wt_bvh_validate(
    nodes: *const WtBvhNode,
    node_count: usize,
    primitive_indices: *const u32,
    primitive_index_count: usize,
    primitive_count: usize,
) -> WtStatus {
    // SAFETY: forwarded from this function's contract.
    let bvh = unsafe { borrow_bvh(nodes, node_count, primitive_indices, primitive_index_count) };
    status(bvh.and_then(|b| b.validate(primitive_count).map_err(bvh_status)))
}

/// An owned BVH built by `wt_bvh_build`: the binary BVH (read its arrays with `wt_bvh_view`
/// for `WtScene::bvh_nodes` / `bvh_primitive_indices`) and the 8-wide BVH converted from it
/// with its triangle blocks (pass the handle itself as `WtScene::wide_bvh`). Free it with
/// `wt_bvh_free`. Opaque to C. Without the `obvhs` feature no handle can be made.
///
/// ```
/// use whitted::capi::{wt_bvh_build, wt_bvh_free, WtBvh, WT_BUILD_QUALITY_FAST, WT_STATUS_OK};
/// let mut bvh: *mut WtBvh = std::ptr::null_mut();
/// let s = unsafe { wt_bvh_build(std::ptr::null(), 0, std::ptr::null(), 0, WT_BUILD_QUALITY_FAST, &mut bvh) };
/// assert_eq!(s, WT_STATUS_OK);
/// unsafe { wt_bvh_free(bvh) };
/// ```
pub struct WtBvh {
    /// The binary BVH.
    #[cfg(feature = "obvhs")]
    owned: crate::bvh::OwnedBvh,
    /// The 8-wide BVH converted from `owned` (`OwnedBvh8::from_bvh`, as `OwnedScene::build`
    /// with `wide_bvh`) and its triangle blocks; `None` only if the conversion failed, which
    /// `build_scene_bvh`'s trees never make it do.
    #[cfg(feature = "obvhs")]
    wide: Option<(crate::bvh::OwnedBvh8, std::vec::Vec<crate::Triangle4>)>,
    /// Without `obvhs`: no value exists.
    #[cfg(not(feature = "obvhs"))]
    _never: core::convert::Infallible,
}

/// The kernel's 8-wide view of the handle `wide` (`WtScene::wide_bvh`): `None` for NULL (the
/// binary BVH is traced), `WT_STATUS_MISALIGNED` for a misaligned pointer,
/// `WT_STATUS_INVALID_PARAMETER` for a handle without an 8-wide BVH.
///
/// # Safety
/// `wide` must be NULL or a live handle from `wt_bvh_build`, not freed during `'a`.
#[inline]
pub(crate) unsafe fn borrow_bvh8<'a>(
    wide: *const WtBvh,
) -> Result<Option<crate::trace::SceneBvh8<'a>>, WtStatus> {
    if !check_optional(wide)? {
        return Ok(None);
    }
    #[cfg(feature = "obvhs")]
    {
        // SAFETY: non-NULL and aligned; a live handle per the contract.
        let handle: &'a WtBvh = unsafe { &*wide };
        match &handle.wide {
            Some((b8, blocks)) => Ok(Some(crate::trace::SceneBvh8 {
                bvh: b8.as_bvh8(),
                triangle_blocks: blocks,
            })),
            None => Err(super::status::WT_STATUS_INVALID_PARAMETER),
        }
    }
    #[cfg(not(feature = "obvhs"))]
    {
        Err(super::status::WT_STATUS_INVALID_PARAMETER)
    }
}

#[cfg(feature = "obvhs")]
pub use build::*;

#[cfg(feature = "obvhs")]
mod build {
    use super::super::status::{
        check_ptr, slice, status, WtStatus, WT_STATUS_INTERNAL_ERROR, WT_STATUS_INVALID_PARAMETER,
        WT_STATUS_OK,
    };
    use super::super::trace_types::{WtSphere, WtTriangle};
    use super::{WtBvh, WtBvhNode};
    use crate::bvh::BuildQuality;
    use crate::trace::{build_scene_bvh, scene_bvh8_from, Sphere, Triangle};

    /// How much build time `wt_bvh_build` spends for traversal speed: one of the
    /// `WT_BUILD_QUALITY_*` constants (obvhs's `BvhBuildParams` presets, or whitted's
    /// spatial-split build).
    ///
    /// ```
    /// assert_eq!(whitted::capi::WT_BUILD_QUALITY_MEDIUM, 2);
    /// ```
    pub type WtBuildQuality = u32;
    /// obvhs `very_fast_build`.
    pub const WT_BUILD_QUALITY_VERY_FAST: WtBuildQuality = 0;
    /// obvhs `fast_build`.
    pub const WT_BUILD_QUALITY_FAST: WtBuildQuality = 1;
    /// obvhs `medium_build`, the default of the Rust `OwnedScene`.
    pub const WT_BUILD_QUALITY_MEDIUM: WtBuildQuality = 2;
    /// obvhs `slow_build`.
    pub const WT_BUILD_QUALITY_SLOW: WtBuildQuality = 3;
    /// obvhs `very_slow_build` (reinsertion over the whole tree): the slowest PLOC build.
    pub const WT_BUILD_QUALITY_VERY_SLOW: WtBuildQuality = 4;
    /// whitted's spatial-split build (the Rust `BuildQuality::Spatial`): a triangle may be
    /// cut between nodes and appear in more than one leaf; the tightest boxes, the slowest
    /// build. Its split build runs on the threads of rayon's global pool (all cores unless
    /// `RAYON_NUM_THREADS` says otherwise), with the same tree on any number of them. The
    /// peer of Embree's `RTC_BUILD_QUALITY_HIGH`.
    pub const WT_BUILD_QUALITY_SPATIAL: WtBuildQuality = 5;

    /// Host side: builds a BVH over `triangles` and `spheres` with obvhs's PLOC builder (by
    /// spatial splits for `WT_BUILD_QUALITY_SPATIAL`), primitive ids `0 .. triangle_count` for
    /// the triangles then `triangle_count ..` for the spheres (as `WtScene` expects); primitives the intersectors can never hit (non-finite,
    /// `radius <= 0`) are left out. The same call as the Rust `build_scene_bvh`, so the same
    /// nodes. The handle also holds the 8-wide BVH converted from that one and its triangle
    /// blocks (as the Rust `OwnedScene::build` with `wide_bvh`: the same 8-wide nodes), built
    /// for every scene and traced when the handle is passed as `WtScene::wide_bvh`. On
    /// `WT_STATUS_OK`, `*out` holds a new handle (free it with `wt_bvh_free`); otherwise
    /// `*out` is untouched. `WT_STATUS_INVALID_PARAMETER` for an unknown `quality`.
    ///
    /// # Safety
    /// `triangles` / `spheres` must be NULL or point to `triangle_count` / `sphere_count`
    /// readable elements; `out` must be NULL or writable.
    ///
    /// ```
    /// use whitted::capi::*;
    /// let spheres = [WtSphere { center: WtVec3 { x: 0.0, y: 0.0, z: -4.0 }, radius: 1.0 }];
    /// let mut bvh: *mut WtBvh = std::ptr::null_mut();
    /// let s = unsafe { wt_bvh_build(std::ptr::null(), 0, spheres.as_ptr(), 1, WT_BUILD_QUALITY_MEDIUM, &mut bvh) };
    /// assert_eq!(s, WT_STATUS_OK);
    /// let (mut nodes, mut n, mut ids, mut m) = (std::ptr::null(), 0, std::ptr::null(), 0);
    /// assert_eq!(unsafe { wt_bvh_view(bvh, &mut nodes, &mut n, &mut ids, &mut m) }, WT_STATUS_OK);
    /// assert_eq!((n, m), (1, 1)); // one sphere: a root leaf
    /// assert_eq!(unsafe { wt_bvh_validate(nodes, n, ids, m, 1) }, WT_STATUS_OK);
    /// // Trace its 8-wide BVH: the sphere straight ahead is hit (its material is black).
    /// let (materials, sphere_materials) = ([wt_material_diffuse(WtVec3::default())], [0u32]);
    /// let mut s = wt_scene_empty();
    /// (s.bvh_nodes, s.bvh_node_count, s.bvh_primitive_indices, s.bvh_primitive_index_count) =
    ///     (nodes, n, ids, m);
    /// (s.spheres, s.sphere_materials, s.sphere_count) = (spheres.as_ptr(), sphere_materials.as_ptr(), 1);
    /// (s.materials, s.material_count, s.wide_bvh) = (materials.as_ptr(), 1, bvh);
    /// s.background = wt_background_constant(WtVec3 { x: 1.0, y: 1.0, z: 1.0 });
    /// let mut p = WtPreparedScene::default();
    /// assert_eq!(unsafe { wt_scene_prepare(&s, &mut p) }, WT_STATUS_OK);
    /// let mut o = WtTraceOptions::default();
    /// unsafe { wt_trace_options_default(&mut o) };
    /// let ahead = |z| WtRay { origin: WtVec3::default(), dir: WtVec3 { x: 0.0, y: z, z: -1.0 }, t_min: 0.0, t_max: f32::INFINITY };
    /// let mut c = WtVec3 { x: 9.0, y: 9.0, z: 9.0 };
    /// assert_eq!(unsafe { wt_trace(&p, &ahead(0.0), &o, &mut c, std::ptr::null_mut()) }, WT_STATUS_OK);
    /// assert_eq!(c, WtVec3::default());
    /// assert_eq!(unsafe { wt_trace(&p, &ahead(1.0), &o, &mut c, std::ptr::null_mut()) }, WT_STATUS_OK);
    /// assert_eq!(c, WtVec3 { x: 1.0, y: 1.0, z: 1.0 }); // above it: the background
    /// unsafe { wt_bvh_free(bvh) };
    /// ```
    #[no_mangle]
    pub unsafe extern "C" fn wt_bvh_build(
        triangles: *const WtTriangle,
        triangle_count: usize,
        spheres: *const WtSphere,
        sphere_count: usize,
        quality: WtBuildQuality,
        out: *mut *mut WtBvh,
    ) -> WtStatus {
        if let Err(s) = check_ptr(out.cast_const()) {
            return s;
        }
        let quality = match quality {
            WT_BUILD_QUALITY_VERY_FAST => BuildQuality::VeryFast,
            WT_BUILD_QUALITY_FAST => BuildQuality::Fast,
            WT_BUILD_QUALITY_MEDIUM => BuildQuality::Medium,
            WT_BUILD_QUALITY_SLOW => BuildQuality::Slow,
            WT_BUILD_QUALITY_VERY_SLOW => BuildQuality::VerySlow,
            WT_BUILD_QUALITY_SPATIAL => BuildQuality::Spatial,
            _ => return WT_STATUS_INVALID_PARAMETER,
        };
        // SAFETY: forwarded from this function's contract.
        let tris = match unsafe { slice(triangles, triangle_count) } {
            Ok(t) => t,
            Err(s) => return s,
        };
        // SAFETY: as above.
        let sph = match unsafe { slice(spheres, sphere_count) } {
            Ok(s) => s,
            Err(s) => return s,
        };
        // SAFETY: same layouts, any bits valid (asserted in trace_types.rs); same lengths.
        let (tris, sph) = unsafe {
            (
                core::slice::from_raw_parts(tris.as_ptr().cast::<Triangle>(), tris.len()),
                core::slice::from_raw_parts(sph.as_ptr().cast::<Sphere>(), sph.len()),
            )
        };
        // A panic must not unwind into C (it would abort the host): report it instead.
        let built = std::panic::catch_unwind(|| {
            let owned = build_scene_bvh(tris, sph, quality);
            let wide = scene_bvh8_from(&owned, tris, sph);
            WtBvh { owned, wide }
        });
        match built {
            Ok(bvh) => {
                let handle = std::boxed::Box::into_raw(std::boxed::Box::new(bvh));
                // SAFETY: `out` checked non-NULL and aligned; writable per the contract.
                unsafe { out.write(handle) };
                WT_STATUS_OK
            }
            Err(_) => WT_STATUS_INTERNAL_ERROR,
        }
    }

    /// Frees a BVH from `wt_bvh_build` (NULL is ignored). Pointers from `wt_bvh_view` dangle
    /// afterwards.
    ///
    /// # Safety
    /// `bvh` must be NULL or a handle from `wt_bvh_build` not freed before.
    ///
    /// ```
    /// unsafe { whitted::capi::wt_bvh_free(std::ptr::null_mut()) }; // a no-op
    /// ```
    #[no_mangle]
    pub unsafe extern "C" fn wt_bvh_free(bvh: *mut WtBvh) {
        if !bvh.is_null() {
            // SAFETY: a live handle from wt_bvh_build (Box::into_raw), per the contract.
            drop(unsafe { std::boxed::Box::from_raw(bvh) });
        }
    }

    /// The arrays of a built BVH, borrowed (valid until `wt_bvh_free`), ready for
    /// `WtScene::bvh_nodes` / `bvh_primitive_indices`: writes the node array (16-byte
    /// aligned) and its length, and the primitive-index array and its length.
    /// `WT_STATUS_NULL_POINTER` (outputs untouched) if any pointer is NULL. An empty BVH gives
    /// counts of 0.
    ///
    /// # Safety
    /// `bvh` must be NULL or a live handle from `wt_bvh_build`; each output NULL or writable.
    ///
    /// ```
    /// use whitted::capi::*;
    /// let (mut nodes, mut n, mut ids, mut m) = (std::ptr::null(), 9, std::ptr::null(), 9);
    /// let s = unsafe { wt_bvh_view(std::ptr::null(), &mut nodes, &mut n, &mut ids, &mut m) };
    /// assert_eq!((s, n), (WT_STATUS_NULL_POINTER, 9));
    /// ```
    #[no_mangle]
    #[cfg_attr(all(test, whitted_no_panic), no_panic::no_panic)]
    pub unsafe extern "C" fn wt_bvh_view(
        bvh: *const WtBvh,
        nodes: *mut *const WtBvhNode,
        node_count: *mut usize,
        primitive_indices: *mut *const u32,
        primitive_index_count: *mut usize,
    ) -> WtStatus {
        status((|| {
            check_ptr(bvh)?;
            check_ptr(nodes.cast_const())?;
            check_ptr(node_count.cast_const())?;
            check_ptr(primitive_indices.cast_const())?;
            check_ptr(primitive_index_count.cast_const())?;
            // SAFETY: a live handle, per the contract.
            let owned = unsafe { &(*bvh).owned };
            let n = owned.nodes();
            let ids = owned.bvh2.primitive_indices.as_slice();
            // SAFETY: all four checked non-NULL and aligned; writable per the contract.
            unsafe {
                nodes.write(n.as_ptr().cast::<WtBvhNode>());
                node_count.write(n.len());
                primitive_indices.write(ids.as_ptr());
                primitive_index_count.write(ids.len());
            }
            Ok(())
        })())
    }
}
