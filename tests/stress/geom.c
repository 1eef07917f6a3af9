/*
 * geom.c - the camera and ray geometry of qvr.h in double precision, per pixel: the chord each
 * pixel's ray cuts from the domain, its length in unit distances and in cells, and how much that
 * length can change when the ray moves by the core's position error (grazing rays, edges, and
 * degenerate one-voxel axes, where a tiny shift changes the chord a lot).
 */
#include <math.h>
#include <string.h>

#include "stress.h"
#include "ref/reference.h"

double stress_radius(const qvr_volume *v)
{
    double s2 = 0, smax = 0;
    for (int a = 0; a < 3; a++) {
        double sa = v->spacing[a] / 65536.0, e = ((&v->nx)[a] - 1) * sa;
        s2 += e * e;
        if (sa > smax) smax = sa;
    }
    return s2 > 0 ? 0.5 * sqrt(s2) : 0.5 * smax;
}

/* One unit distance in world units. */
double stress_unit_world(const qvr_volume *v, const qvr_render_config *cfg)
{
    double smin = fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0;
    double ud = cfg->unit_distance ? cfg->unit_distance / 65536.0 : 1.0;
    return ud * smin;
}

/* sin, cos of a Q16.16 angle in degrees with exact reduction modulo 360 and to an octant, so
 * multiples of 90 degrees give exact 0 and +-1: the reference's own (axis-parallel rays stay
 * exactly axis-parallel) */
static void sincos_deg(int32_t deg, double *s, double *c)
{
    ref_sincos_deg_q16(deg, s, c);
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double a[3])
{
    double m = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (m > 0) for (int i = 0; i < 3; i++) a[i] /= m;
}

/* Slab clipping of o + t d (t >= 0) against [0, n_a - 1] per axis (closed box). */
static bool clip(const double o[3], const double d[3], const uint32_t n[3], double *t0, double *t1)
{
    double lo = 0, hi = INFINITY;
    for (int a = 0; a < 3; a++) {
        double mx = (double)n[a] - 1;
        if (d[a] == 0) {
            if (o[a] < 0 || o[a] > mx) return false;
            continue;
        }
        double ta = (0 - o[a]) / d[a], tb = (mx - o[a]) / d[a];
        if (ta > tb) { double x = ta; ta = tb; tb = x; }
        if (ta > lo) lo = ta;
        if (tb < hi) hi = tb;
    }
    *t0 = lo; *t1 = hi;
    return hi >= lo;
}

/* World ray (origin, unit dir) -> index space; returns the index-space length per world unit. */
static double to_index(const qvr_volume *v, const double wo[3], const double wd[3], double o[3],
                       double d[3])
{
    double m2 = 0;
    for (int a = 0; a < 3; a++) {
        double sa = v->spacing[a] / 65536.0;
        o[a] = wo[a] / sa + ((&v->nx)[a] - 1) / 2.0;
        d[a] = wd[a] / sa;
        m2 += d[a] * d[a];
    }
    double m = sqrt(m2);
    for (int a = 0; a < 3; a++) d[a] /= m;
    return m;
}

static double chord_ud(const qvr_volume *v, const double o[3], const double d[3], double idx_per_world,
                       double unit_world, double *t0, double *t1)
{
    uint32_t n[3] = {v->nx, v->ny, v->nz};
    double a, b;
    if (!clip(o, d, n, &a, &b)) { if (t0) { *t0 = 0; *t1 = -1; } return 0; }
    if (t0) { *t0 = a; *t1 = b; }
    return (b - a) / idx_per_world / unit_world;
}

void stress_pixel_ray(const qvr_volume *v, const qvr_camera *cam, const qvr_render_config *cfg,
                      uint32_t px, uint32_t py, stress_ray *ray)
{
    memset(ray, 0, sizeof *ray);
    double R = stress_radius(v);
    double fov = (cam->fov_deg ? cam->fov_deg / 65536.0 : 30.0) * M_PI / 180.0;
    bool persp = cam->projection == QVR_PERSPECTIVE;
    double dist = cam->distance_r ? cam->distance_r / 65536.0 : (persp ? 1.0 / sin(fov / 2) : 2.0);
    double sa, ca, se, ce;
    sincos_deg(cam->azimuth_deg, &sa, &ca);
    sincos_deg(cam->elevation_deg, &se, &ce);
    double eye[3] = {dist * R * ce * sa, -dist * R * ce * ca, dist * R * se};
    double fw[3] = {-ce * sa, ce * ca, -se};
    double Z[3] = {0, 0, 1}, rt[3], up[3];
    /* exactly at the poles (elevation = +-90 mod 360) the convention fixes right */
    int32_t em = cam->elevation_deg % (360 * 65536);
    if (em < 0) em += 360 * 65536;
    if (em == 90 * 65536 || em == 270 * 65536) {
        rt[0] = ca; rt[1] = sa; rt[2] = 0;
        fw[0] = 0; fw[1] = 0; fw[2] = em == 90 * 65536 ? -1 : 1;
    } else {
        cross(fw, Z, rt);
        normalize(rt);
    }
    cross(rt, fw, up);
    double W = cfg->width, H = cfg->height;
    double u = 2 * (px + 0.5) / W - 1, vv = 1 - 2 * (py + 0.5) / H;
    double wo[3], wd[3];
    if (persp) {
        double tf = tan(fov / 2);
        for (int i = 0; i < 3; i++) {
            wo[i] = eye[i];
            wd[i] = fw[i] + u * tf * (W / H) * rt[i] + vv * tf * up[i];
        }
        normalize(wd);
    } else {
        double hv = (cam->view_height_r ? cam->view_height_r / 65536.0 : 2.0) * R;
        for (int i = 0; i < 3; i++) {
            wo[i] = eye[i] + u * (hv * W / H) / 2 * rt[i] + vv * (hv / 2) * up[i];
            wd[i] = fw[i];
        }
    }
    double unit_world = stress_unit_world(v, cfg);
    double ipw = to_index(v, wo, wd, ray->o, ray->d);
    ray->len_ud = chord_ud(v, ray->o, ray->d, ipw, unit_world, &ray->t0, &ray->t1);
    ray->ud_per_index = 1.0 / ipw / unit_world;
    if (ray->t1 >= ray->t0)
        for (int i = 0; i < 3; i++) ray->cells += fabs(ray->d[i]) * (ray->t1 - ray->t0);

    /* Sensitivity: the core places rays with Q16.16 index positions and Q2.30 directions, and
     * builds its camera from Q2.30 sin/cos, so its ray can sit a little off this one. Perturb
     * the origin by +-dp index units per axis and the direction by +-dd per component, and take
     * the largest change of the chord length. dp: 4 Q16.16 LSB plus the direction error times
     * the distance travelled to the box (the eye can be 10^4 R away); dd: 2^-20 (a few hundred
     * Q2.30 LSB, covering the basis built from the 3-LSB sin/cos). See README.md. */
    double dist_idx = fabs(ray->t0) + 1.0;
    double dd = 1.0 / (1 << 20);
    double dp = 4.0 / 65536 + dd * dist_idx * 2;
    double dmax = 0;
    /* all 26 origin shifts (-dp, 0, +dp per axis: a ray along an edge or a corner needs two or
     * three axes moved at once) and 6 direction tilts */
    for (int k = 0; k < 33; k++) {
        double o[3], d[3];
        memcpy(o, ray->o, sizeof o);
        memcpy(d, ray->d, sizeof d);
        if (k < 27) {
            if (k == 13) continue;                       /* (0, 0, 0): the ray itself */
            o[0] += (k % 3 - 1) * dp;
            o[1] += ((k / 3) % 3 - 1) * dp;
            o[2] += (k / 9 - 1) * dp;
        } else {
            d[(k - 27) / 2] += ((k - 27) & 1 ? 1 : -1) * dd;
            normalize(d);
        }
        double l = chord_ud(v, o, d, ipw, unit_world, NULL, NULL);
        double dl = fabs(l - ray->len_ud);
        if (dl > dmax) dmax = dl;
    }
    /* plus the length error of a perfectly placed ray: the core's t in Q16.16 index units */
    ray->dlen_ud = dmax + 4.0 / 65536 * ray->ud_per_index;
}
