/*
 * The C side of whitted's FFI tests: batch drivers that build the header's structs field by
 * field from flat float arrays handed over by Rust, call the wt_* functions exactly as a C
 * host would, and write every output back as floats. Compiled as strict C99 with
 * -ffp-contract=off (see build.rs); it does no arithmetic of its own.
 *
 * Before each call that takes an output pointer the output is filled with SENTINEL bits, and
 * it is copied back whatever the return value, so that Rust can check "left untouched on false".
 */
#include "whitted.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* A quiet NaN with a payload no computation produces. */
#define SENTINEL_BITS 0x7fa5a5a5u

/* Stride (in floats) of one record in the flat arrays; mirrored in ffi-tests/src/lib.rs. */
#define RAY_F 8 /* origin xyz, dir xyz, t_min, t_max */
#define HIT_F 9 /* t, point xyz, normal xyz, u, v */

static float sentinel(void) {
    uint32_t bits = SENTINEL_BITS;
    float f;
    memcpy(&f, &bits, sizeof f);
    return f;
}

static WtVec3 vec3_at(const float *p) {
    WtVec3 v;
    v.x = p[0];
    v.y = p[1];
    v.z = p[2];
    return v;
}

static void put_vec3(float *out, WtVec3 v) {
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
}

static WtRay ray_at(const float *p) {
    WtRay r;
    r.origin = vec3_at(p);
    r.dir = vec3_at(p + 3);
    r.t_min = p[6];
    r.t_max = p[7];
    return r;
}

static void sentinel_hit(WtHit *h) {
    float s = sentinel();
    h->t = s;
    h->point.x = s;
    h->point.y = s;
    h->point.z = s;
    h->normal.x = s;
    h->normal.y = s;
    h->normal.z = s;
    h->u = s;
    h->v = s;
}

static void put_hit(float *out, const WtHit *h) {
    out[0] = h->t;
    put_vec3(out + 1, h->point);
    put_vec3(out + 4, h->normal);
    out[7] = h->u;
    out[8] = h->v;
}

static WtVec3 sentinel_vec3(void) {
    WtVec3 v;
    v.x = sentinel();
    v.y = v.x;
    v.z = v.x;
    return v;
}

/* ---- geometry: input records are ray (8) + primitive parameters ---- */

/* in: ray, center xyz, radius (12 floats). */
void c_ray_sphere_batch(const float *in, size_t n, int naive, float *out, uint8_t *found) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * (RAY_F + 4);
        WtRay ray = ray_at(p);
        WtHit hit;
        bool ok;
        sentinel_hit(&hit);
        ok = naive ? wt_ray_sphere_naive(&ray, vec3_at(p + RAY_F), p[RAY_F + 3], &hit)
                   : wt_ray_sphere(&ray, vec3_at(p + RAY_F), p[RAY_F + 3], &hit);
        found[i] = ok ? 1u : 0u;
        put_hit(out + i * HIT_F, &hit);
    }
}

/* in: ray, a xyz, b xyz, c xyz (17 floats). */
void c_ray_triangle_batch(const float *in, size_t n, int fast, float *out, uint8_t *found) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * (RAY_F + 9);
        WtRay ray = ray_at(p);
        WtVec3 a = vec3_at(p + RAY_F), b = vec3_at(p + RAY_F + 3), c = vec3_at(p + RAY_F + 6);
        WtHit hit;
        bool ok;
        sentinel_hit(&hit);
        ok = fast ? wt_ray_triangle_fast(&ray, a, b, c, &hit)
                  : wt_ray_triangle(&ray, a, b, c, &hit);
        found[i] = ok ? 1u : 0u;
        put_hit(out + i * HIT_F, &hit);
    }
}

/* in: ray, normal xyz, offset (12 floats). */
void c_ray_plane_batch(const float *in, size_t n, float *out, uint8_t *found) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * (RAY_F + 4);
        WtRay ray = ray_at(p);
        WtHit hit;
        bool ok;
        sentinel_hit(&hit);
        ok = wt_ray_plane(&ray, vec3_at(p + RAY_F), p[RAY_F + 3], &hit);
        found[i] = ok ? 1u : 0u;
        put_hit(out + i * HIT_F, &hit);
    }
}

/* ---- optics ---- */

/* in: d xyz, n xyz (6); out: 3. */
void c_reflect_batch(const float *in, size_t n, float *out) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * 6;
        put_vec3(out + i * 3, wt_reflect(vec3_at(p), vec3_at(p + 3)));
    }
}

/* in: d xyz, n xyz, n1, n2 (8); out: 3. */
void c_refract_batch(const float *in, size_t n, float *out, uint8_t *found) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * 8;
        WtVec3 t = sentinel_vec3();
        found[i] = wt_refract(vec3_at(p), vec3_at(p + 3), p[6], p[7], &t) ? 1u : 0u;
        put_vec3(out + i * 3, t);
    }
}

/* in: n1, n2 (2); out: 1. */
void c_critical_angle_batch(const float *in, size_t n, float *out, uint8_t *found) {
    size_t i;
    for (i = 0; i < n; ++i) {
        float theta = sentinel();
        found[i] = wt_critical_angle(in[2 * i], in[2 * i + 1], &theta) ? 1u : 0u;
        out[i] = theta;
    }
}

/* in: cos_i, n1, n2 (3); out: fresnel, rs, rp, full.rs, full.rp, full.cos_t, schlick (7). */
void c_dielectric_batch(const float *in, size_t n, float *out) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * 3;
        float *o = out + i * 7;
        float rs = sentinel(), rp = sentinel();
        WtFresnelDielectric f = wt_fresnel_dielectric_sp(p[0], p[1], p[2]);
        o[0] = wt_fresnel(p[0], p[1], p[2]);
        wt_fresnel_sp(p[0], p[1], p[2], &rs, &rp);
        o[1] = rs;
        o[2] = rp;
        o[3] = f.rs;
        o[4] = f.rp;
        o[5] = f.cos_t;
        o[6] = wt_schlick(p[0], p[1], p[2]);
    }
}

/* in: cos_i, eta xyz, k xyz (7); out: 3. */
void c_conductor_batch(const float *in, size_t n, float *out) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * 7;
        put_vec3(out + i * 3, wt_fresnel_conductor(p[0], vec3_at(p + 1), vec3_at(p + 4)));
    }
}

/* in: sigma xyz, distance (4); out: 3. */
void c_beer_batch(const float *in, size_t n, float *out) {
    size_t i;
    for (i = 0; i < n; ++i) {
        const float *p = in + i * 4;
        put_vec3(out + i * 3, wt_beer(vec3_at(p), p[3]));
    }
}

/* ---- NULL pointers: every pointer argument, alone and together ---- */

static int hit_untouched(const WtHit *h) {
    WtHit s;
    sentinel_hit(&s);
    return memcmp(h, &s, sizeof s) == 0;
}

static int float_is_sentinel(float f) {
    uint32_t bits;
    memcpy(&bits, &f, sizeof bits);
    return bits == SENTINEL_BITS;
}

/* Returns a bit mask of the checks that FAILED (0 when every NULL case returned false and
 * left the other output untouched). The inputs would hit, so only the NULL can say no. */
uint32_t c_null_pointer_checks(void) {
    uint32_t failed = 0;
    WtRay ray;
    WtHit hit;
    WtVec3 zero, a, b, c, up, down;
    float rs, rp;

    zero.x = 0.0f;
    zero.y = 0.0f;
    zero.z = 0.0f;
    a = zero;
    b = zero;
    c = zero;
    b.x = 1.0f;
    c.y = 1.0f;
    up = zero;
    up.z = 1.0f;
    down = zero;
    down.z = -1.0f;
    ray.origin.x = 0.25f;
    ray.origin.y = 0.25f;
    ray.origin.z = -2.0f;
    ray.dir = up;
    ray.t_min = 0.0f;
    ray.t_max = 100.0f;

#define CHECK(bit, cond) \
    do { \
        if (!(cond)) failed |= (uint32_t)1u << (bit); \
    } while (0)

    sentinel_hit(&hit);
    CHECK(0, !wt_ray_sphere(NULL, zero, 1.0f, &hit) && hit_untouched(&hit));
    CHECK(1, !wt_ray_sphere(&ray, zero, 1.0f, NULL));
    CHECK(2, !wt_ray_sphere(NULL, zero, 1.0f, NULL));
    CHECK(3, !wt_ray_sphere_naive(NULL, zero, 1.0f, &hit) && hit_untouched(&hit));
    CHECK(4, !wt_ray_sphere_naive(&ray, zero, 1.0f, NULL));
    CHECK(5, !wt_ray_triangle(NULL, a, b, c, &hit) && hit_untouched(&hit));
    CHECK(6, !wt_ray_triangle(&ray, a, b, c, NULL));
    CHECK(7, !wt_ray_triangle(NULL, a, b, c, NULL));
    CHECK(8, !wt_ray_triangle_fast(NULL, a, b, c, &hit) && hit_untouched(&hit));
    CHECK(9, !wt_ray_triangle_fast(&ray, a, b, c, NULL));
    CHECK(10, !wt_ray_triangle_fast(NULL, a, b, c, NULL));
    CHECK(11, !wt_ray_plane(NULL, up, 0.0f, &hit) && hit_untouched(&hit));
    CHECK(12, !wt_ray_plane(&ray, up, 0.0f, NULL));
    CHECK(13, !wt_ray_plane(NULL, up, 0.0f, NULL));
    CHECK(14, !wt_refract(down, up, 1.0f, 1.5f, NULL));
    CHECK(15, !wt_critical_angle(1.5f, 1.0f, NULL));

    /* wt_fresnel_sp skips a NULL output and still writes the other one. */
    rs = sentinel();
    rp = sentinel();
    wt_fresnel_sp(0.5f, 1.0f, 1.5f, NULL, NULL);
    wt_fresnel_sp(0.5f, 1.0f, 1.5f, &rs, NULL);
    CHECK(16, !float_is_sentinel(rs));
    wt_fresnel_sp(0.5f, 1.0f, 1.5f, NULL, &rp);
    CHECK(17, !float_is_sentinel(rp));
#undef CHECK
    return failed;
}

/* ---- the layout the header gives, for Rust to compare with its own ---- */

/* Writes 13 numbers: sizeof/alignment-relevant offsets of WtVec3, WtRay, WtHit,
 * WtFresnelDielectric, and sizeof(bool). */
void c_layout(size_t *out) {
    out[0] = sizeof(WtVec3);
    out[1] = offsetof(WtVec3, z);
    out[2] = sizeof(WtRay);
    out[3] = offsetof(WtRay, dir);
    out[4] = offsetof(WtRay, t_min);
    out[5] = offsetof(WtRay, t_max);
    out[6] = sizeof(WtHit);
    out[7] = offsetof(WtHit, point);
    out[8] = offsetof(WtHit, normal);
    out[9] = offsetof(WtHit, u);
    out[10] = offsetof(WtHit, v);
    out[11] = sizeof(WtFresnelDielectric);
    out[12] = sizeof(bool);
}

/* wt_version as seen from C. */
const char *c_version(void) { return wt_version(); }
