/*
 * fresnel_table: whitted's C ABI from plain C99.
 *
 * Prints the dielectric Fresnel reflectances of glass (n = 1.5) seen from outside (air -> glass)
 * and from inside (glass -> air): R_s, R_p, the unpolarized R and Schlick's approximation, with
 * the band of total internal reflection past the critical angle marked; then a few ray
 * intersections (sphere, triangle by both tests, plane) and the NULL-pointer contract.
 *
 * Build and run (see README.md):  make run
 */
#include "whitted.h"

#include <math.h>
#include <stdio.h>

static const double PI = 3.14159265358979323846;

static WtVec3 vec3(float x, float y, float z) {
    WtVec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}

static WtRay ray(WtVec3 origin, WtVec3 dir) {
    WtRay r;
    r.origin = origin;
    r.dir = dir;
    r.t_min = 0.0f;
    r.t_max = INFINITY;
    return r;
}

static void print_row(double deg, float n1, float n2, float theta_c_deg, int has_tir,
                      const char *note, float *max_err) {
    float cos_i = (float)cos(deg * PI / 180.0);
    float rs = NAN, rp = NAN;
    float r, s, err;
    const char *tir;
    if (cos_i < 0.0f) cos_i = 0.0f; /* cos(90 deg) rounds to -4e-8 in float */
    wt_fresnel_sp(cos_i, n1, n2, &rs, &rp);
    r = wt_fresnel(cos_i, n1, n2);
    s = wt_schlick(cos_i, n1, n2);
    err = fabsf(r - s);
    if (err > *max_err) *max_err = err;
    tir = has_tir && deg > theta_c_deg ? "TIR" : "";
    printf("  %7.3f  %9.6f  %9.6f  %9.6f  %9.6f  %9.6f%s%s%s\n", deg, rs, rp, r, s, err,
           (*tir || *note) ? "  " : "", tir, note);
}

static void fresnel_table(const char *title, float n1, float n2) {
    float theta_c = 0.0f, theta_c_deg = 90.0f, max_err = 0.0f;
    int has_tir = wt_critical_angle(n1, n2, &theta_c);
    int deg;
    printf("\n%s (n1 = %.2f, n2 = %.2f)\n", title, n1, n2);
    if (has_tir) {
        theta_c_deg = (float)(theta_c * 180.0 / PI);
        printf("  critical angle (wt_critical_angle): %.4f deg = %.6f rad; TIR past it\n",
               theta_c_deg, theta_c);
    } else {
        printf("  no critical angle: wt_critical_angle returns false (n1 <= n2)\n");
    }
    printf("  %7s  %9s  %9s  %9s  %9s  %9s\n", "theta_i", "R_s", "R_p", "R", "Schlick",
           "|R-Schl|");
    for (deg = 0; deg <= 90; deg += 5) {
        if (has_tir && deg - 5 < theta_c_deg && theta_c_deg < deg) {
            print_row(theta_c_deg, n1, n2, theta_c_deg, has_tir, "<- critical angle", &max_err);
        }
        print_row(deg, n1, n2, theta_c_deg, has_tir, "", &max_err);
    }
    printf("  max |R - Schlick| over these rows: %.6f\n", max_err);
}

static void print_hit(const char *what, bool found, const WtHit *h) {
    if (!found) {
        printf("  %-34s miss\n", what);
        return;
    }
    printf("  %-34s t = %g, point = (%g, %g, %g), normal = (%g, %g, %g), u = %g, v = %g\n",
           what, h->t, h->point.x, h->point.y, h->point.z, h->normal.x, h->normal.y,
           h->normal.z, h->u, h->v);
}

static void intersections(void) {
    WtHit hit;
    WtRay r = ray(vec3(0.0f, 0.0f, -5.0f), vec3(0.0f, 0.0f, 1.0f));
    WtVec3 a = vec3(-1.0f, -1.0f, 0.0f), b = vec3(1.0f, -1.0f, 0.0f), c = vec3(0.0f, 1.0f, 0.0f);
    WtVec3 t;
    bool ok;

    printf("\nIntersections (ray from (0, 0, -5) along +z)\n");
    ok = wt_ray_sphere(&r, vec3(0.0f, 0.0f, 0.0f), 1.0f, &hit);
    print_hit("sphere r=1 at origin:", ok, &hit);
    ok = wt_ray_sphere_naive(&r, vec3(0.0f, 0.0f, 0.0f), 1.0f, &hit);
    print_hit("same, naive quadratic:", ok, &hit);
    ok = wt_ray_triangle(&r, a, b, c, &hit);
    print_hit("triangle, watertight:", ok, &hit);
    ok = wt_ray_triangle_fast(&r, a, b, c, &hit);
    print_hit("triangle, Moller-Trumbore:", ok, &hit);
    ok = wt_ray_plane(&r, vec3(0.0f, 0.0f, 1.0f), 2.0f, &hit);
    print_hit("plane z = 2:", ok, &hit);
    ok = wt_ray_sphere(&r, vec3(3.0f, 0.0f, 0.0f), 1.0f, &hit);
    print_hit("sphere r=1 at (3, 0, 0):", ok, &hit);

    printf("\nOptics\n");
    t = wt_reflect(vec3(0.6f, -0.8f, 0.0f), vec3(0.0f, 1.0f, 0.0f));
    printf("  reflect (0.6, -0.8, 0) about +y:   (%g, %g, %g)\n", t.x, t.y, t.z);
    if (wt_refract(vec3(0.6f, -0.8f, 0.0f), vec3(0.0f, 1.0f, 0.0f), 1.0f, 1.5f, &t)) {
        printf("  refract it into glass 1.5:         (%g, %g, %g)\n", t.x, t.y, t.z);
    }
    if (!wt_refract(vec3(0.8f, -0.6f, 0.0f), vec3(0.0f, 1.0f, 0.0f), 1.5f, 1.0f, &t)) {
        printf("  (0.8, -0.6, 0) from glass into air: total internal reflection\n");
    }
    t = wt_fresnel_conductor(1.0f, vec3(0.2f, 0.92f, 1.1f), vec3(3.9f, 2.45f, 2.14f));
    printf("  gold-like conductor, normal incidence: R = (%g, %g, %g)\n", t.x, t.y, t.z);
    t = wt_beer(vec3(0.1f, 0.5f, 2.0f), 1.0f);
    printf("  Beer transmittance over 1 unit of sigma = (0.1, 0.5, 2): (%g, %g, %g)\n", t.x,
           t.y, t.z);

    printf("\nContract: NULL pointers give false, never a crash\n");
    printf("  wt_ray_sphere(NULL, ...) = %s\n",
           wt_ray_sphere(NULL, vec3(0.0f, 0.0f, 0.0f), 1.0f, &hit) ? "true" : "false");
    printf("  wt_ray_sphere(&ray, ..., radius = -1) = %s\n",
           wt_ray_sphere(&r, vec3(0.0f, 0.0f, 0.0f), -1.0f, &hit) ? "true" : "false");
}

int main(void) {
    printf("whitted %s: Fresnel table for glass (n = 1.5)\n", wt_version());
    fresnel_table("From outside: air -> glass", 1.0f, 1.5f);
    fresnel_table("From inside: glass -> air", 1.5f, 1.0f);
    intersections();
    return 0;
}
