/*
 * Renders Whitted's 1980 scene (whitted_scene.c) through whitted's C ABI at 640 x 480 and
 * writes it to whitted.ppm (binary P6), with the ray counts by kind.
 *
 *   make run      (or: ./whitted [out.ppm])
 */
#include "whitted_scene.h"

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : "whitted.ppm";
    const uint32_t w = WHITTED_1980_WIDTH, h = WHITTED_1980_HEIGHT;
    const size_t bytes = 3 * (size_t)w * h;
    WtTraceStats stats = {0};
    uint8_t *rgb = (uint8_t *)malloc(bytes);
    WtStatus status;
    FILE *f;
    int ok;

    if (rgb == NULL) {
        fprintf(stderr, "whitted: out of memory\n");
        return 1;
    }
    status = whitted_1980_render_stats(w, h, rgb, &stats);
    if (status != WT_STATUS_OK) {
        fprintf(stderr, "whitted: render failed: %s (%u)\n", wt_status_str(status),
                (unsigned)status);
        free(rgb);
        return 1;
    }
    f = fopen(path, "wb");
    ok = f != NULL && fprintf(f, "P6\n%u %u\n255\n", (unsigned)w, (unsigned)h) > 0 &&
         fwrite(rgb, 1, bytes, f) == bytes;
    if (f != NULL && fclose(f) != 0) {
        ok = 0;
    }
    free(rgb);
    if (!ok) {
        fprintf(stderr, "whitted: cannot write %s\n", path);
        return 1;
    }
    printf("whitted %s: wrote %s (%ux%u)\n", wt_version(), path, (unsigned)w, (unsigned)h);
    printf("rays: camera %llu, shadow %llu, reflection %llu, transmission %llu; max depth %u; "
           "cut by weight %llu, by depth %llu\n",
           (unsigned long long)stats.camera_rays, (unsigned long long)stats.shadow_rays,
           (unsigned long long)stats.reflection_rays, (unsigned long long)stats.transmission_rays,
           (unsigned)stats.max_depth, (unsigned long long)stats.weight_cutoffs,
           (unsigned long long)stats.depth_cutoffs);
    return 0;
}
