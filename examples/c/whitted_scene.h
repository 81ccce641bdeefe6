/*
 * Whitted's 1980 scene through whitted's C ABI (include/whitted.h): a red and yellow
 * checkered floor, a glass sphere in front of a mirror sphere, two point lights and a blue sky,
 * with exactly the numbers of the Rust scene src/scenes/whitted1980.rs, so that both renders
 * are the same bytes (checked by ffi-tests/tests/whitted_scene.rs).
 */
#ifndef WHITTED_SCENE_H
#define WHITTED_SCENE_H

#include "whitted.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The size examples/c/whitted.c renders at (the Rust WHITTED_1980_SIZE). */
#define WHITTED_1980_WIDTH 640u
#define WHITTED_1980_HEIGHT 480u

/*
 * Renders Whitted's scene at width x height into rgb8_out (3 * width * height bytes, sRGB,
 * row-major, top row first). Builds the BVH with wt_bvh_build, prepares the scene, traces it in
 * bands of rows with wt_render_rows and encodes with wt_encode_srgb8. Returns WT_STATUS_OK, the
 * first failing call's status, or WT_STATUS_NULL_POINTER / WT_STATUS_BAD_BUFFER /
 * WT_STATUS_INTERNAL_ERROR for a NULL output, a zero or too large size, or a failed malloc.
 */
WtStatus whitted_1980_render(uint32_t width, uint32_t height, uint8_t *rgb8_out);

/* As whitted_1980_render, and adds the render's ray counts into *stats (NULL: not counted). */
WtStatus whitted_1980_render_stats(uint32_t width, uint32_t height, uint8_t *rgb8_out,
                                   WtTraceStats *stats);

#ifdef __cplusplus
}
#endif

#endif /* WHITTED_SCENE_H */
