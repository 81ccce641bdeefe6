/*
 * The C side of the 8-wide BVH FFI tests: a triangle scene rendered from C through
 * wt_bvh_build, wt_scene_prepare and wt_render_rows with and without WtScene::wide_bvh, and
 * the statuses of a missing, misaligned or mismatched handle. Compiled as strict C99 with
 * -ffp-contract=off (see build.rs); ffi-tests/tests/wide_bvh.rs checks the results.
 */
#include "whitted.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { BAND_ROWS = 16 };

/*
 * Renders `*base` (every array but the BVH filled in) as a width x height image into `rgb`
 * (3 floats a pixel): builds the BVH over its triangles and spheres at `quality`, points
 * the scene at it, and at its 8-wide BVH too when `wide` is non-zero, prepares it and renders
 * it in bands of BAND_ROWS rows with the default options and `max_depth`.
 */
WtStatus c_mesh_render(const WtScene *base, const WtCamera *camera, uint32_t max_depth,
                       WtBuildQuality quality, int wide, uint32_t width, uint32_t height,
                       float *rgb, size_t rgb_len, WtTraceStats *stats) {
    WtScene scene;
    WtPreparedScene prepared;
    WtTraceOptions options;
    WtBvh *bvh = NULL;
    const WtBvhNode *nodes = NULL;
    const uint32_t *indices = NULL;
    size_t node_count = 0, index_count = 0;
    uint32_t y0;
    WtStatus status;

    if (base == NULL) {
        return WT_STATUS_NULL_POINTER;
    }
    status = wt_bvh_build(base->triangles, base->triangle_count, base->spheres,
                          base->sphere_count, quality, &bvh);
    if (status != WT_STATUS_OK) {
        return status;
    }
    status = wt_bvh_view(bvh, &nodes, &node_count, &indices, &index_count);
    if (status == WT_STATUS_OK) {
        scene = *base;
        scene.bvh_nodes = nodes;
        scene.bvh_node_count = node_count;
        scene.bvh_primitive_indices = indices;
        scene.bvh_primitive_index_count = index_count;
        scene.wide_bvh = wide ? bvh : NULL;
        status = wt_scene_prepare(&scene, &prepared);
    }
    wt_trace_options_default(&options);
    options.max_depth = max_depth;
    for (y0 = 0; y0 < height && status == WT_STATUS_OK; y0 += BAND_ROWS) {
        uint32_t y1 = height - y0 < BAND_ROWS ? height : y0 + BAND_ROWS;
        size_t first = 3 * (size_t)width * y0;
        if (first > rgb_len) {
            status = WT_STATUS_BAD_BUFFER;
            break;
        }
        status = wt_render_rows(&prepared, camera, &options, width, height, y0, y1, rgb + first,
                                rgb_len - first, stats);
    }
    wt_bvh_free(bvh);
    return status;
}

/* A pointer one byte past `p`, through an integer (no misaligned object pointer arithmetic). */
static const WtBvh *misaligned(const WtBvh *p) {
    return (const WtBvh *)(uintptr_t)((uintptr_t)p + 1u);
}

/*
 * The statuses around WtScene::wide_bvh, on the triangles `tris[0..n]` (n >= 2, one material),
 * written to `out[0..cap]` in this order; returns how many there are:
 *  0 prepare, wide_bvh NULL;  1 prepare, wide_bvh of this scene;
 *  2 prepare, wide_bvh built over the triangles in reverse order;
 *  3 prepare, wide_bvh misaligned;  4 trace of the prepared wide scene;
 *  5 trace after wide_bvh was set to NULL in the prepared struct;
 *  6 trace after wide_bvh was swapped for the other handle;
 *  7 render_rows of the prepared wide scene;  8 render_rows with a NULL prepared scene;
 *  9 wt_bvh_build with a NULL `out`.
 */
size_t c_wide_bvh_statuses(const WtTriangle *tris, size_t n, uint32_t *out, size_t cap) {
    WtStatus s[10];
    size_t count = sizeof s / sizeof s[0], i;
    WtTriangle *reversed;
    uint32_t *tri_materials;
    WtMaterial material = wt_material_diffuse((WtVec3){0.5f, 0.5f, 0.5f});
    WtBvh *bvh = NULL, *other = NULL;
    const WtBvhNode *nodes = NULL;
    const uint32_t *indices = NULL;
    size_t node_count = 0, index_count = 0;
    WtScene scene;
    WtPreparedScene prepared, changed;
    WtTraceOptions options;
    WtCamera camera = wt_camera_look_at((WtVec3){0.0f, 0.0f, 3.0f}, (WtVec3){0.0f, 0.0f, 0.0f},
                                        (WtVec3){0.0f, 1.0f, 0.0f}, 60.0f, 1.0f);
    WtRay ray;
    WtVec3 color;
    float rgb[3 * 4 * 4];

    for (i = 0; i < count; ++i) {
        s[i] = UINT32_MAX;
    }
    reversed = (WtTriangle *)malloc(n * sizeof *reversed);
    tri_materials = (uint32_t *)calloc(n, sizeof *tri_materials);
    if (n < 2 || reversed == NULL || tri_materials == NULL) {
        free(reversed);
        free(tri_materials);
        return 0;
    }
    for (i = 0; i < n; ++i) {
        reversed[i] = tris[n - 1 - i];
    }
    if (wt_bvh_build(tris, n, NULL, 0, WT_BUILD_QUALITY_MEDIUM, &bvh) != WT_STATUS_OK ||
        wt_bvh_build(reversed, n, NULL, 0, WT_BUILD_QUALITY_MEDIUM, &other) != WT_STATUS_OK ||
        wt_bvh_view(bvh, &nodes, &node_count, &indices, &index_count) != WT_STATUS_OK) {
        count = 0;
        goto done;
    }
    scene = wt_scene_empty();
    scene.bvh_nodes = nodes;
    scene.bvh_node_count = node_count;
    scene.bvh_primitive_indices = indices;
    scene.bvh_primitive_index_count = index_count;
    scene.triangles = tris;
    scene.triangle_materials = tri_materials;
    scene.triangle_count = n;
    scene.materials = &material;
    scene.material_count = 1;
    wt_trace_options_default(&options);
    ray.origin = camera.origin;
    ray.dir = camera.forward;
    ray.t_min = 0.0f;
    ray.t_max = 1e30f;

    s[0] = wt_scene_prepare(&scene, &prepared);
    scene.wide_bvh = other;
    s[2] = wt_scene_prepare(&scene, &prepared);
    scene.wide_bvh = misaligned(bvh);
    s[3] = wt_scene_prepare(&scene, &prepared);
    scene.wide_bvh = bvh;
    s[1] = wt_scene_prepare(&scene, &prepared);
    s[4] = wt_trace(&prepared, &ray, &options, &color, NULL);
    changed = prepared;
    changed.scene.wide_bvh = NULL;
    s[5] = wt_trace(&changed, &ray, &options, &color, NULL);
    changed.scene.wide_bvh = other;
    s[6] = wt_trace(&changed, &ray, &options, &color, NULL);
    s[7] = wt_render_rows(&prepared, &camera, &options, 4, 4, 0, 4, rgb, sizeof rgb / sizeof rgb[0],
                          NULL);
    s[8] = wt_render_rows(NULL, &camera, &options, 4, 4, 0, 4, rgb, sizeof rgb / sizeof rgb[0],
                          NULL);
    s[9] = wt_bvh_build(tris, n, NULL, 0, WT_BUILD_QUALITY_MEDIUM, NULL);

done:
    for (i = 0; i < count && i < cap; ++i) {
        out[i] = s[i];
    }
    wt_bvh_free(bvh);
    wt_bvh_free(other);
    free(reversed);
    free(tri_materials);
    return count;
}
