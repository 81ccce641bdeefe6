/*
 * Whitted's 1980 scene built through the C ABI with exactly the numbers of
 * src/scenes/whitted1980.rs (float literals with the f suffix, so each rounds once, as Rust's
 * f32 literals do). See whitted_scene.h.
 */
#include "whitted_scene.h"

#include <stdlib.h>

/* Rows per wt_render_rows call: a host would hand each band to a thread. */
#define BAND_ROWS 16u

static WtVec3 v3(float x, float y, float z) {
    WtVec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}

WtStatus whitted_1980_render(uint32_t width, uint32_t height, uint8_t *rgb8_out) {
    return whitted_1980_render_stats(width, height, rgb8_out, NULL);
}

WtStatus whitted_1980_render_stats(uint32_t width, uint32_t height, uint8_t *rgb8_out,
                                   WtTraceStats *stats) {
    enum { FLOOR, MIRROR, GLASS, MATERIAL_COUNT };
    WtMaterial materials[MATERIAL_COUNT];
    WtPlane planes[1];
    uint32_t plane_materials[1] = {FLOOR};
    WtSphere spheres[2];
    uint32_t sphere_materials[2] = {MIRROR, GLASS};
    WtLight lights[2];
    WtScene scene;
    WtPreparedScene prepared;
    WtTraceOptions options;
    WtCamera camera;
    WtBvh *bvh = NULL;
    const WtBvhNode *nodes = NULL;
    const uint32_t *indices = NULL;
    size_t node_count = 0, index_count = 0;
    size_t pixels, floats;
    float *linear;
    uint32_t y0;
    float aspect;
    WtStatus status;

    if (rgb8_out == NULL) {
        return WT_STATUS_NULL_POINTER;
    }
    if (width == 0 || height == 0 || (size_t)width > SIZE_MAX / 3 / height) {
        return WT_STATUS_BAD_BUFFER;
    }
    pixels = (size_t)width * height;
    floats = 3 * pixels;

    /* Floor: yellow, with red odd squares of side 1 in the x-z plane. */
    materials[FLOOR] = wt_material_diffuse(v3(1.0f, 0.85f, 0.1f));
    materials[FLOOR].k_d = 0.8f;
    materials[FLOOR].k_a = 0.3f;
    materials[FLOOR].checker.color = v3(0.9f, 0.1f, 0.08f);
    materials[FLOOR].checker.scale = 1.0f;
    materials[FLOOR].checker.u = v3(1.0f, 0.0f, 0.0f);
    materials[FLOOR].checker.v = v3(0.0f, 0.0f, 1.0f);
    /* Mirror: k_r 0.75 with a little diffuse grey and a highlight. */
    materials[MIRROR] = wt_material_mirror(0.75f);
    materials[MIRROR].color = v3(0.6f, 0.6f, 0.6f);
    materials[MIRROR].k_d = 0.15f;
    materials[MIRROR].k_a = 0.1f;
    materials[MIRROR].k_s = 0.8f;
    materials[MIRROR].shininess = 60.0f;
    /* Glass: n = 1.5, exact Fresnel, a highlight and a faint Beer's-law tint. */
    materials[GLASS] = wt_material_glass(1.5f);
    materials[GLASS].k_s = 0.8f;
    materials[GLASS].shininess = 120.0f;
    materials[GLASS].absorption = v3(0.06f, 0.03f, 0.01f);

    planes[0].normal = v3(0.0f, 1.0f, 0.0f);
    planes[0].offset = 0.0f;
    spheres[0].center = v3(-0.9f, 1.25f, -3.6f);
    spheres[0].radius = 1.0f;
    spheres[1].center = v3(0.55f, 0.95f, -1.7f);
    spheres[1].radius = 0.75f;
    lights[0].position = v3(-4.0f, 6.0f, 2.5f);
    lights[0].intensity = v3(0.65f, 0.65f, 0.65f);
    lights[1].position = v3(5.0f, 7.0f, -0.5f);
    lights[1].intensity = v3(0.45f, 0.45f, 0.45f);

    /* The BVH over the two spheres (no triangles), as the Rust OwnedScene builds it. */
    status = wt_bvh_build(NULL, 0, spheres, 2, WT_BUILD_QUALITY_MEDIUM, &bvh);
    if (status != WT_STATUS_OK) {
        return status;
    }
    status = wt_bvh_view(bvh, &nodes, &node_count, &indices, &index_count);
    if (status != WT_STATUS_OK) {
        wt_bvh_free(bvh);
        return status;
    }

    scene = wt_scene_empty();
    scene.bvh_nodes = nodes;
    scene.bvh_node_count = node_count;
    scene.bvh_primitive_indices = indices;
    scene.bvh_primitive_index_count = index_count;
    scene.spheres = spheres;
    scene.sphere_materials = sphere_materials;
    scene.sphere_count = 2;
    scene.planes = planes;
    scene.plane_materials = plane_materials;
    scene.plane_count = 1;
    scene.materials = materials;
    scene.material_count = MATERIAL_COUNT;
    scene.lights = lights;
    scene.light_count = 2;
    scene.ambient = v3(0.12f, 0.12f, 0.12f);
    scene.background = wt_background_gradient(v3(0.78f, 0.86f, 1.0f), v3(0.2f, 0.42f, 0.9f),
                                              v3(0.0f, 1.0f, 0.0f), 0.8f);
    status = wt_scene_prepare(&scene, &prepared);
    if (status != WT_STATUS_OK) {
        wt_bvh_free(bvh);
        return status;
    }

    aspect = (float)width / (float)height;
    camera = wt_camera_look_at(v3(0.0f, 1.7f, 3.2f), v3(-0.1f, 0.9f, -2.4f), v3(0.0f, 1.0f, 0.0f),
                               42.0f, aspect);
    wt_trace_options_default(&options);
    options.max_depth = 10;

    linear = (float *)malloc(floats * sizeof *linear);
    if (linear == NULL) {
        wt_bvh_free(bvh);
        return WT_STATUS_INTERNAL_ERROR;
    }
    for (y0 = 0; y0 < height && status == WT_STATUS_OK; y0 += BAND_ROWS) {
        uint32_t y1 = height - y0 < BAND_ROWS ? height : y0 + BAND_ROWS;
        size_t first = 3 * (size_t)width * y0;
        status = wt_render_rows(&prepared, &camera, &options, width, height, y0, y1,
                                linear + first, floats - first, stats);
    }
    if (status == WT_STATUS_OK && wt_encode_srgb8(linear, floats, rgb8_out, floats) != floats) {
        status = WT_STATUS_INTERNAL_ERROR;
    }
    free(linear);
    wt_bvh_free(bvh);
    return status;
}
