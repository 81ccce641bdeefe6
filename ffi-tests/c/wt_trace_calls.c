/*
 * The C side of the trace FFI tests: the failure contract of wt_scene_prepare, wt_trace,
 * wt_render_rows and the BVH functions, observed from C on a small valid scene broken one way
 * at a time, and the host environment callback. Compiled as strict C99 with -ffp-contract=off
 * (see build.rs); ffi-tests/tests/trace_status.rs checks the statuses.
 */
#include "whitted.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* A valid scene: a floor plane and one diffuse sphere above it in a one-leaf BVH, one light. */
typedef struct Fixture {
    WtBvhNode nodes[3];
    uint32_t indices[1];
    WtSphere spheres[1];
    uint32_t sphere_materials[1];
    WtPlane planes[1];
    uint32_t plane_materials[1];
    WtMaterial materials[2];
    WtLight lights[1];
    WtScene scene;
    WtTraceOptions options;
    WtCamera camera;
    WtRay ray;
} Fixture;

static WtVec3 v3(float x, float y, float z) {
    WtVec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}

static void fixture(Fixture *f) {
    memset(f, 0, sizeof *f);
    f->nodes[0].min[0] = -1.0f;
    f->nodes[0].min[1] = 0.0f;
    f->nodes[0].min[2] = -4.0f;
    f->nodes[0].max[0] = 1.0f;
    f->nodes[0].max[1] = 2.0f;
    f->nodes[0].max[2] = -2.0f;
    f->nodes[0].prim_count = 1;
    f->nodes[0].first_index = 0;
    f->indices[0] = 0;
    f->spheres[0].center = v3(0.0f, 1.0f, -3.0f);
    f->spheres[0].radius = 1.0f;
    f->sphere_materials[0] = 1;
    f->planes[0].normal = v3(0.0f, 1.0f, 0.0f);
    f->planes[0].offset = 0.0f;
    f->plane_materials[0] = 0;
    f->materials[0] = wt_material_diffuse(v3(0.8f, 0.8f, 0.8f));
    f->materials[1] = wt_material_diffuse(v3(0.2f, 0.4f, 0.8f));
    f->lights[0].position = v3(0.0f, 5.0f, 0.0f);
    f->lights[0].intensity = v3(1.0f, 1.0f, 1.0f);
    f->scene = wt_scene_empty();
    f->scene.bvh_nodes = f->nodes;
    f->scene.bvh_node_count = 1;
    f->scene.bvh_primitive_indices = f->indices;
    f->scene.bvh_primitive_index_count = 1;
    f->scene.spheres = f->spheres;
    f->scene.sphere_materials = f->sphere_materials;
    f->scene.sphere_count = 1;
    f->scene.planes = f->planes;
    f->scene.plane_materials = f->plane_materials;
    f->scene.plane_count = 1;
    f->scene.materials = f->materials;
    f->scene.material_count = 2;
    f->scene.lights = f->lights;
    f->scene.light_count = 1;
    f->scene.ambient = v3(0.1f, 0.1f, 0.1f);
    f->scene.background = wt_background_constant(v3(0.5f, 0.6f, 0.7f));
    wt_trace_options_default(&f->options);
    f->camera = wt_camera_look_at(v3(0.0f, 1.0f, 2.0f), v3(0.0f, 1.0f, -3.0f), v3(0.0f, 1.0f, 0.0f),
                                  60.0f, 1.0f);
    f->ray.origin = v3(0.0f, 1.0f, 2.0f);
    f->ray.dir = v3(0.0f, 0.0f, -1.0f);
    f->ray.t_min = 0.0f;
    f->ray.t_max = INFINITY;
}

/* wt_scene_prepare on the fixture after `f` was modified. */
static WtStatus prepare(const Fixture *f) {
    WtPreparedScene p;
    return wt_scene_prepare(&f->scene, &p);
}

/* wt_trace on the prepared fixture with the given options/ray; *touched set when the colour
 * changed although the call failed. */
static WtStatus trace_with(const WtPreparedScene *p, const WtRay *ray, const WtTraceOptions *o,
                           int *touched) {
    WtVec3 c = v3(-7.0f, -7.0f, -7.0f);
    WtTraceStats stats;
    WtStatus s;
    memset(&stats, 0, sizeof stats);
    s = wt_trace(p, ray, o, &c, &stats);
    if (s != WT_STATUS_OK && (c.x != -7.0f || c.y != -7.0f || c.z != -7.0f ||
                              stats.camera_rays != 0)) {
        *touched = 1;
    }
    return s;
}

/*
 * Writes the statuses of the cases below, in this order, to out[0..cap) and returns how many
 * cases there are. The last entry is WT_STATUS_OK when no failing call touched its outputs.
 */
size_t c_trace_statuses(uint32_t *out, size_t cap) {
    uint32_t st[64];
    size_t n = 0, i;
    int touched = 0;
    Fixture f;
    WtPreparedScene p, broken;
    WtTraceOptions o;
    WtRay r;
    float rgb[3 * 4 * 4];
    uint8_t bytes[3];
    WtBvh *bvh = NULL;
    WtBvhNode cyc[3];
    const WtBvhNode *view_nodes = NULL;
    const uint32_t *view_ids = NULL;
    size_t view_n = 0, view_m = 0;

    /* Scene preparation. */
    fixture(&f);
    st[n++] = wt_scene_prepare(NULL, &p);                                 /* 0 */
    st[n++] = wt_scene_prepare(&f.scene, NULL);                           /* 1 */
    st[n++] = prepare(&f);                                                /* 2 ok */
    f.scene.spheres = NULL;
    st[n++] = prepare(&f);                                                /* 3 */
    fixture(&f);
    f.scene.sphere_materials = NULL;
    st[n++] = prepare(&f);                                                /* 4 */
    fixture(&f);
    f.scene.sphere_count = SIZE_MAX / 8;
    st[n++] = prepare(&f); /* 5: a count whose array cannot exist */
    fixture(&f);
    f.scene.spheres = (const WtSphere *)(uintptr_t)((uintptr_t)f.spheres + 1);
    st[n++] = prepare(&f); /* 6: misaligned */
    fixture(&f);
    f.scene.bvh_nodes = (const WtBvhNode *)(uintptr_t)((uintptr_t)f.nodes + 4);
    st[n++] = prepare(&f); /* 7: BVH nodes 4-byte but not 16-byte aligned */
    fixture(&f);
    f.nodes[0].prim_count = 0;
    f.nodes[0].first_index = 5;
    st[n++] = prepare(&f); /* 8: child link past the nodes */
    st[n++] = wt_bvh_validate(f.nodes, 1, f.indices, 1, 1);              /* 9 */
    fixture(&f);
    f.indices[0] = 5;
    st[n++] = prepare(&f); /* 10: primitive id past triangles + spheres */
    memset(cyc, 0, sizeof cyc);
    cyc[0].first_index = 1; /* children 1, 2 */
    cyc[1].first_index = 0; /* children 0, 1: back to the root */
    st[n++] = wt_bvh_validate(cyc, 3, NULL, 0, 0);                        /* 11 */
    fixture(&f);
    f.sphere_materials[0] = 7;
    st[n++] = prepare(&f); /* 12: material index out of range */
    fixture(&f);
    f.scene.camera_medium = 9;
    st[n++] = prepare(&f); /* 13 */
    fixture(&f);
    f.materials[1].fresnel = 99;
    st[n++] = prepare(&f); /* 14: unknown enum value */
    fixture(&f);
    f.scene.background.kind = 3;
    st[n++] = prepare(&f); /* 15 */
    fixture(&f);
    f.lights[0].intensity.y = NAN;
    st[n++] = prepare(&f); /* 16 */
    fixture(&f);
    f.materials[0].ior = -1.0f;
    st[n++] = prepare(&f); /* 17 */

    /* Tracing. */
    fixture(&f);
    st[n++] = wt_scene_prepare(&f.scene, &p);                             /* 18 ok */
    o = f.options;
    o.max_depth = WT_MAX_DEPTH + 1;
    st[n++] = trace_with(&p, &f.ray, &o, &touched);                      /* 19 */
    o.max_depth = WT_MAX_DEPTH;
    st[n++] = trace_with(&p, &f.ray, &o, &touched);                      /* 20 ok */
    o = f.options;
    o.termination = 7;
    st[n++] = trace_with(&p, &f.ray, &o, &touched);                      /* 21 */
    o = f.options;
    o.self_occlusion = 0xFFFFFFFFu;
    st[n++] = trace_with(&p, &f.ray, &o, &touched);                      /* 22 */
    o = f.options;
    o.min_weight = NAN;
    st[n++] = trace_with(&p, &f.ray, &o, &touched);                      /* 23 */
    st[n++] = trace_with(&p, NULL, &f.options, &touched);                /* 24 */
    st[n++] = trace_with(&p, &f.ray, NULL, &touched);                    /* 25 */
    st[n++] = trace_with(NULL, &f.ray, &f.options, &touched);            /* 26 */
    st[n++] = wt_trace(&p, &f.ray, &f.options, NULL, NULL);               /* 27 */
    r = f.ray;
    r.dir = v3(0.0f, 0.0f, 0.0f);
    st[n++] = trace_with(&p, &r, &f.options, &touched);                  /* 28 */
    memset(&broken, 0, sizeof broken);
    st[n++] = trace_with(&broken, &f.ray, &f.options, &touched);         /* 29 */
    broken = p;
    broken.scene.sphere_count = 0; /* changed after preparing */
    st[n++] = trace_with(&broken, &f.ray, &f.options, &touched);         /* 30 */
    broken = p;
    broken.features.reflection = !broken.features.reflection;
    st[n++] = trace_with(&broken, &f.ray, &f.options, &touched);         /* 31 */
    f.materials[1].fresnel = 42; /* written after preparing */
    st[n++] = trace_with(&p, &f.ray, &f.options, &touched);              /* 32 */
    f.materials[1].fresnel = WT_SURFACE_FRESNEL_CONSTANT;
    st[n++] = trace_with(&p, &f.ray, &f.options, &touched);              /* 33 ok */

    /* Rendering rows. */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 4, 4, 0, 4, rgb, 3 * 4 * 4 - 1,
                             NULL); /* 34: one float short */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 4, 4, 3, 1, rgb, 3 * 4 * 4, NULL); /* 35 */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 4, 4, 2, 5, rgb, 3 * 4 * 4, NULL); /* 36 */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 0, 4, 0, 4, rgb, 3 * 4 * 4, NULL); /* 37 */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 4, 4, 0, 4, NULL, 3 * 4 * 4, NULL); /* 38 */
    st[n++] = wt_render_rows(&p, NULL, &f.options, 4, 4, 0, 4, rgb, 3 * 4 * 4, NULL); /* 39 */
    o = f.options;
    o.ambient = 2;
    st[n++] = wt_render_rows(&p, &f.camera, &o, 4, 4, 0, 4, rgb, 3 * 4 * 4, NULL);    /* 40 */
    st[n++] = wt_render_rows(&p, &f.camera, &f.options, 4, 4, 0, 4, rgb, 3 * 4 * 4, NULL); /* 41 ok */

    /* BVH build handle. */
    st[n++] = wt_bvh_build(NULL, 0, f.spheres, 1, WT_BUILD_QUALITY_FAST, NULL); /* 42 */
    st[n++] = wt_bvh_build(NULL, 0, f.spheres, 1, 6, &bvh);                   /* 43 */
    st[n++] = wt_bvh_build(NULL, 0, NULL, 1, WT_BUILD_QUALITY_FAST, &bvh);    /* 44 */
    st[n++] = bvh == NULL ? WT_STATUS_OK : 999; /* 45: *out untouched by the failures */
    st[n++] = wt_bvh_view(NULL, &view_nodes, &view_n, &view_ids, &view_m);    /* 46 */
    st[n++] = wt_bvh_build(NULL, 0, f.spheres, 1, WT_BUILD_QUALITY_VERY_SLOW, &bvh); /* 47 ok */
    st[n++] = wt_bvh_view(bvh, &view_nodes, &view_n, NULL, &view_m);          /* 48 */
    st[n++] = wt_bvh_view(bvh, &view_nodes, &view_n, &view_ids, &view_m);     /* 49 ok */
    st[n++] = wt_bvh_validate(view_nodes, view_n, view_ids, view_m, 1);       /* 50 ok */
    wt_bvh_free(bvh);
    wt_bvh_free(NULL);

    /* Encoding: returns a count, not a status. */
    st[n++] = (uint32_t)wt_encode_srgb8(NULL, 3, bytes, 3);                   /* 51: 0 */
    st[n++] = (uint32_t)wt_encode_srgb8(rgb, 3, bytes, 2);                    /* 52: 2 */
    st[n++] = (uint32_t)wt_encode_srgb8(rgb, 0, NULL, 0);                     /* 53: 0 */

    st[n++] = touched ? 999 : WT_STATUS_OK; /* 54 */
    for (i = 0; i < n && i < cap; i++) {
        out[i] = st[i];
    }
    return n;
}

/* The host environment of c_environment_trace: `*user · dir`. */
static WtVec3 scaled_sky(void *user, WtVec3 dir) {
    float k = *(const float *)user;
    return v3(k * dir.x, k * dir.y, k * dir.z);
}

/*
 * Traces a ray along `dir` through an empty scene whose environment callback returns
 * `scale · d̂`, writing the colour to out[0..3]; returns the status.
 */
uint32_t c_environment_trace(const float dir[3], float scale, float out[3]) {
    WtScene s = wt_scene_empty();
    WtPreparedScene p;
    WtTraceOptions o;
    WtRay r;
    WtVec3 c = v3(0.0f, 0.0f, 0.0f);
    WtStatus st;
    s.environment = scaled_sky;
    s.environment_user = &scale;
    st = wt_scene_prepare(&s, &p);
    if (st != WT_STATUS_OK) {
        return st;
    }
    wt_trace_options_default(&o);
    r.origin = v3(0.0f, 0.0f, 0.0f);
    r.dir = v3(dir[0], dir[1], dir[2]);
    r.t_min = 0.0f;
    r.t_max = INFINITY;
    st = wt_trace(&p, &r, &o, &c, NULL);
    out[0] = c.x;
    out[1] = c.y;
    out[2] = c.z;
    return st;
}

/* A char then a node: the node's offset is its alignment. */
struct NodeAlign {
    char c;
    WtBvhNode n;
};

/* The layouts C sees: sizes of the trace structs and the alignment of WtBvhNode. */
void c_trace_layout(size_t out[10]) {
    out[0] = sizeof(WtBvhNode);
    out[1] = offsetof(struct NodeAlign, n);
    out[2] = sizeof(WtMaterial);
    out[3] = sizeof(WtTraceOptions);
    out[4] = sizeof(WtTraceStats);
    out[5] = sizeof(WtScene);
    out[6] = sizeof(WtPreparedScene);
    out[7] = sizeof(WtFeatures);
    out[8] = sizeof(WtBackground);
    out[9] = sizeof(WtCamera);
}
