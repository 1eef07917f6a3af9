/*
 * sabella_ref.c - the double-precision yardstick of Sabella's per-ray quantities and of the HSV
 * colour mapping (qvr.h's conventions), sharing none of the core's code.
 *
 * METHOD
 *  Rays: ref_camera_setup / ref_camera_ray (reference.c's camera, so every ray is ref_render's
 *  ray), clipped to the closed domain box in voxel-index space by the same slab test as
 *  reference.c, t measured in world units from the entry point. The cells are walked exactly
 *  (the crossings with every integer plane computed directly as (k - u0) / du), and in each cell
 *  segment the trilinear field is the exact cubic f(s) = k0 + k1 s + k2 s^2 + k3 s^3, s in
 *  [0, 1] (reference.c's expansion of the 8 corners). Per segment of world length L starting at
 *  t_a (unit length l = L / unit distance):
 *   M: the cubic's largest value on [0, 1], exactly: the ends and the real roots of f' inside
 *      (clamped into the corners' range, which the trilinear field cannot leave), so the true
 *      peak of the continuous field, not of samples; D its t, the nearest on ties (candidates
 *      are visited in t order and only a strictly larger value replaces the peak).
 *   S: l int_0^1 f ds / f_max, exact for the cubic (rounding only).
 *   C: the first moment l int_0^1 (t_a + L s) f(s) ds / f_max, exact (a quartic), over S.
 *   I: B = (1 - T) / tau with T from ref_render (the reference's adaptive Clenshaw-Curtis pair,
 *      or the closed form for gamma = 1, with the clamp sigma <= 16 ln 2 split out exactly):
 *      its alpha channel is 1 - T within the tolerance.
 *  So every quantity but I has rounding error only (~1e-15 relative); I is within the
 *  tolerance (absolute, on tau I = 1 - T, so I within tolerance / tau).
 * ARGUMENTS are checked by ref_render (volume, configuration, camera: the core's checks in its
 *  order) on a copy of cfg whose SABELLA_Q format is replaced by RGB888 (ref_render knows no
 *  quantity format), then the Sabella-specific fields as qvr_init checks them (the mapping by
 *  qvr.h's rules, written out here, not by the core's qvr_sabella_mapping_check); a bad camera
 *  together with a bad Sabella field therefore reports the camera's status first.
 */
#include "ref/sabella_ref.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ref/reference.h"

#define SREF_DEFAULT_TOLERANCE 1e-6

/* The volume as the walk reads it. */
typedef struct {
    const uint8_t *v8;
    const uint16_t *v16;
    int n[3];
    size_t stride[3];
    double sp[3];
    double vmax;       /* f_max: 255 or 65535 */
    double unit_world; /* one unit distance in world units */
    double two_r;      /* 2R of qvr.h, world units */
} sref_vol;

/* One ray clipped to the domain: u(t) = u0 + t du in voxel-index space, t in [0, t_len] of the
 * parameter; world = t * world_per_t. */
typedef struct {
    double u0[3], du[3];
    double t_len, world_per_t;
} sref_ray;

typedef struct {
    double m, d_world, mass, moment; /* peak, its t (world), int rho ds, int t rho ds */
    int seen;                        /* a candidate for the peak was visited */
} sref_acc;

static inline double sref_voxel(const sref_vol *v, size_t idx)
{
    return v->v8 ? (double)v->v8[idx] : (double)v->v16[idx];
}

static inline double sref_cubic(const double *k, double s) { return k[0] + s * (k[1] + s * (k[2] + s * k[3])); }

static double sref_radius(const qvr_volume *vol)
{
    double r2 = 0.0, smax = 0.0;
    uint32_t n[3] = { vol->nx, vol->ny, vol->nz };
    for (int a = 0; a < 3; a++) {
        double sp = vol->spacing[a] / 65536.0, ext = (n[a] - 1) * sp;
        smax = fmax(smax, sp);
        r2 += ext * ext;
    }
    return r2 > 0.0 ? 0.5 * sqrt(r2) : 0.5 * smax;
}

static void sref_vol_init(const qvr_volume *vol, const qvr_render_config *cfg, sref_vol *v)
{
    memset(v, 0, sizeof *v);
    v->n[0] = (int)vol->nx; v->n[1] = (int)vol->ny; v->n[2] = (int)vol->nz;
    v->stride[0] = 1;
    v->stride[1] = vol->nx;
    v->stride[2] = (size_t)vol->nx * vol->ny;
    if (vol->type == QVR_VOXEL_U8) { v->v8 = vol->voxels; v->vmax = 255.0; }
    else { v->v16 = vol->voxels; v->vmax = 65535.0; }
    double smin = INFINITY;
    for (int a = 0; a < 3; a++) {
        v->sp[a] = vol->spacing[a] / 65536.0;
        smin = fmin(smin, v->sp[a]);
    }
    v->unit_world = (cfg->unit_distance ? cfg->unit_distance / 65536.0 : 1.0) * smin;
    v->two_r = 2.0 * sref_radius(vol);
}

/* The ray o + t d clipped to the domain by the reference's own clip (ref_clip_ray). 0 on a miss. */
static int sref_clip(const sref_vol *v, const double o[3], const double d[3], sref_ray *r)
{
    if (!ref_clip_ray(v->n, v->sp, o, d, r->u0, r->du, &r->t_len)) return 0;
    r->world_per_t = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return 1;
}

/* The cell of index-space point u (clamped into the grid) and its far corner indices. */
static void sref_cell(const sref_vol *v, const double u[3], int ci[3], int i1[3])
{
    for (int a = 0; a < 3; a++) {
        int hi = v->n[a] > 1 ? v->n[a] - 2 : 0;
        double fl = floor(u[a]);
        ci[a] = fl < 0.0 ? 0 : fl > hi ? hi : (int)fl;
        i1[a] = ci[a] + 1 < v->n[a] ? ci[a] + 1 : ci[a];
    }
}

static void sref_corners(const sref_vol *v, const int ci[3], const int i1[3], double c[8])
{
    for (int corner = 0; corner < 8; corner++) {
        size_t idx = (size_t)((corner & 1) ? i1[0] : ci[0]) * v->stride[0] +
                     (size_t)((corner & 2) ? i1[1] : ci[1]) * v->stride[1] +
                     (size_t)((corner & 4) ? i1[2] : ci[2]) * v->stride[2];
        c[corner] = sref_voxel(v, idx);
    }
}

/* Roots of f' = k1 + 2 k2 s + 3 k3 s^2 strictly inside (0, 1), ascending; their count. */
static int sref_critical(const double *k, double out[2])
{
    double qa = 3.0 * k[3], qb = 2.0 * k[2], qc = k[1], r[2];
    int n = 0, m = 0;
    if (qa == 0.0) {
        if (qb != 0.0) r[n++] = -qc / qb;
    } else {
        double disc = qb * qb - 4.0 * qa * qc;
        if (disc > 0.0) {
            double q = -0.5 * (qb + (qb >= 0.0 ? sqrt(disc) : -sqrt(disc)));
            r[n++] = q / qa;
            if (q != 0.0) r[n++] = qc / q;
        }
    }
    for (int i = 0; i < n; i++)
        if (r[i] > 0.0 && r[i] < 1.0) out[m++] = r[i];
    if (m == 2 && out[0] > out[1]) { double t = out[0]; out[0] = out[1]; out[1] = t; }
    return m;
}

/* One cell segment [ta, tb] of the ray parameter. */
static void sref_segment(const sref_vol *v, const sref_ray *r, double ta, double tb, sref_acc *acc)
{
    double tm = 0.5 * (ta + tb), um[3], x0[3], dx[3], c[8];
    int ci[3], i1[3];
    for (int a = 0; a < 3; a++) um[a] = r->u0[a] + tm * r->du[a];
    sref_cell(v, um, ci, i1);
    for (int a = 0; a < 3; a++) {
        x0[a] = r->u0[a] + ta * r->du[a] - ci[a];
        dx[a] = (tb - ta) * r->du[a];
    }
    sref_corners(v, ci, i1, c);
    double vlo = c[0], vhi = c[0];
    for (int i = 1; i < 8; i++) {
        vlo = fmin(vlo, c[i]);
        vhi = fmax(vhi, c[i]);
    }
    if (vhi == 0.0) return; /* rho = 0 on the whole segment: no candidate beats 0, no mass */
    double k[4];
    if (vlo == vhi) {
        k[0] = c[0]; k[1] = k[2] = k[3] = 0.0;
    } else {
        double A = c[0], Bx = c[1] - c[0], By = c[2] - c[0], Bz = c[4] - c[0];
        double Cxy = c[3] - c[1] - c[2] + c[0], Cxz = c[5] - c[1] - c[4] + c[0];
        double Cyz = c[6] - c[2] - c[4] + c[0];
        double D = c[7] - c[3] - c[5] - c[6] + c[1] + c[2] + c[4] - c[0];
        double x = x0[0], y = x0[1], z = x0[2], p = dx[0], q = dx[1], s = dx[2];
        k[0] = A + Bx * x + By * y + Bz * z + Cxy * x * y + Cxz * x * z + Cyz * y * z + D * x * y * z;
        k[1] = Bx * p + By * q + Bz * s + Cxy * (x * q + y * p) + Cxz * (x * s + z * p) +
               Cyz * (y * s + z * q) + D * (x * y * s + x * q * z + p * y * z);
        k[2] = Cxy * p * q + Cxz * p * s + Cyz * q * s + D * (x * q * s + p * y * s + p * q * z);
        k[3] = D * p * q * s;
    }
    double t_a = ta * r->world_per_t, L = (tb - ta) * r->world_per_t, l = L / v->unit_world;
    /* the peak: candidates in t order, a strictly larger value wins (ties: the nearest) */
    double cand[4], crit[2];
    int nc = sref_critical(k, crit), n = 0;
    cand[n++] = 0.0;
    for (int i = 0; i < nc; i++) cand[n++] = crit[i];
    cand[n++] = 1.0;
    for (int i = 0; i < n; i++) {
        double f = sref_cubic(k, cand[i]);
        f = f < vlo ? vlo : f > vhi ? vhi : f;
        if (!acc->seen || f > acc->m) {
            acc->m = f;
            acc->d_world = t_a + cand[i] * L;
        }
        acc->seen = 1;
    }
    /* int_0^1 f and int_0^1 s f, exactly */
    double i0 = k[0] + k[1] / 2.0 + k[2] / 3.0 + k[3] / 4.0;
    double i1s = k[0] / 2.0 + k[1] / 3.0 + k[2] / 4.0 + k[3] / 5.0;
    double mass = l * i0 / v->vmax, moment = l * (t_a * i0 + L * i1s) / v->vmax;
    acc->mass += mass > 0.0 ? mass : 0.0;
    acc->moment += moment > 0.0 ? moment : 0.0;
}

/* One ray's cells through the reference's own walk (ref_walk_cells). */
typedef struct {
    const sref_vol *v;
    const sref_ray *r;
    sref_acc *acc;
} sref_walk_job;

static bool sref_walk_segment(void *user, double t0, double t1)
{
    sref_walk_job *j = user;
    sref_segment(j->v, j->r, t0, t1, j->acc);
    return true;
}

static void sref_walk(const sref_vol *v, const sref_ray *r, sref_acc *acc)
{
    sref_walk_job j = {v, r, acc};
    ref_walk_cells(r->u0, r->du, r->t_len, v->n, sref_walk_segment, &j);
}

/* qvr.h's rules for one channel of a mapping (Q16.16): 0 <= in_lo < in_hi <= in_max, outputs
 * in [0, out_max], no curve or 2..QVR_SABELLA_CURVE_POINTS points with x ascending from exactly
 * 0 to exactly 1 and y in [0, 1]. */
static bool sref_channel_ok(const qvr_sabella_channel *ch, int64_t in_max, int64_t out_max)
{
    if (ch->in_lo < 0 || ch->in_lo >= ch->in_hi || ch->in_hi > in_max) return false;
    if (ch->out_lo < 0 || ch->out_lo > out_max || ch->out_hi < 0 || ch->out_hi > out_max) return false;
    if (ch->curve_points == 0) return true;
    if (ch->curve_points < 2 || ch->curve_points > QVR_SABELLA_CURVE_POINTS) return false;
    uint32_t n = ch->curve_points;
    if (ch->curve_x[0] != 0 || ch->curve_x[n - 1] != 65536) return false;
    for (uint32_t i = 0; i < n; i++) {
        if (ch->curve_y[i] < 0 || ch->curve_y[i] > 65536) return false;
        if (i > 0 && ch->curve_x[i] <= ch->curve_x[i - 1]) return false;
    }
    return true;
}

/* The Sabella-specific checks of qvr_init (the rest is ref_render's). */
static qvr_status sref_check_sabella(const qvr_render_config *cfg)
{
    if (cfg->method != QVR_METHOD_SABELLA) return QVR_ERR_PARAM;
    if ((unsigned)cfg->sabella_map > (unsigned)QVR_SABELLA_MAP_MCI) return QVR_ERR_PARAM;
    bool quantities = cfg->sabella_map != QVR_SABELLA_MAP_NONE || cfg->format == QVR_PIXEL_SABELLA_Q;
    if (quantities && !QVR_ENABLE_SABELLA_MAP) return QVR_ERR_PARAM;
    if (cfg->format == QVR_PIXEL_SABELLA_Q && cfg->sabella_map != QVR_SABELLA_MAP_NONE) return QVR_ERR_PARAM;
    if (quantities && cfg->refine_tol > 0) return QVR_ERR_PARAM;
    if (cfg->sabella_mapping && cfg->sabella_map == QVR_SABELLA_MAP_NONE) return QVR_ERR_PARAM;
    if (cfg->sabella_stop_all && !quantities) return QVR_ERR_PARAM;
    const qvr_sabella_mapping *m = cfg->sabella_mapping;
    if (m && (!sref_channel_ok(&m->hue, 65536, QVR_SABELLA_HUE_MAX) || !sref_channel_ok(&m->sat, 65536, 65536) ||
              !sref_channel_ok(&m->val, 64 * 65536, 65536)))
        return QVR_ERR_PARAM;
    return QVR_OK;
}

qvr_status ref_sabella_quantities(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                                  double tolerance, ref_sabella_q *out)
{
    if (!vol || !cfg || !out) return QVR_ERR_NULL;
    if (!(tolerance >= 0.0) || isinf(tolerance)) return QVR_ERR_PARAM;
    qvr_render_config rc = *cfg;
    if (rc.format == QVR_PIXEL_SABELLA_Q) rc.format = QVR_PIXEL_RGB888;
    /* ref_render predates pre-integration and refuses it; the quality knobs do not matter to
     * the exact integral, so a valid pre-integrated configuration is checked as uniform */
    if (rc.integration == QVR_INTEGRATE_PREINT) {
        if (!QVR_ENABLE_PREINT || !QVR_ENABLE_CELL) return QVR_ERR_PARAM;
        rc.integration = QVR_INTEGRATE_UNIFORM;
    }
    size_t npix = (size_t)(rc.width ? rc.width : 1) * (rc.height ? rc.height : 1);
    double *rgba = malloc(npix * 4 * sizeof *rgba);
    if (!rgba) return QVR_ERR_MEM;
    /* ref_render needs a TF it does not read for Sabella: one transparent point */
    const qvr_tf_point tf0 = { 0, 0, 0, 0, 0 };
    ref_options opts;
    memset(&opts, 0, sizeof opts);
    opts.tolerance = tolerance > 0.0 ? tolerance : SREF_DEFAULT_TOLERANCE;
    qvr_status st = ref_render(vol, &tf0, 1, cam, &rc, rgba, &opts);
    if (st == QVR_OK) st = sref_check_sabella(cfg);
    if (st != QVR_OK) {
        free(rgba);
        return st;
    }
    memset(out, 0, npix * sizeof *out);
    if (vol->nx < 2 || vol->ny < 2 || vol->nz < 2) { /* no cells: empty (qvr.h) */
        free(rgba);
        return QVR_OK;
    }
    sref_vol v;
    sref_vol_init(vol, cfg, &v);
    ref_camera k;
    ref_camera_setup(vol, cam, cfg, &k);
    double tau = cfg->sabella_tau / 65536.0;
    for (uint32_t py = 0; py < cfg->height; py++)
        for (uint32_t px = 0; px < cfg->width; px++) {
            size_t p = (size_t)py * cfg->width + px;
            ref_sabella_q *q = &out[p];
            double o[3], d[3];
            sref_ray r;
            ref_camera_ray(&k, px, py, o, d);
            if (!sref_clip(&v, o, d, &r)) continue;
            sref_acc acc;
            memset(&acc, 0, sizeof acc);
            if (r.t_len > 0.0) sref_walk(&v, &r, &acc);
            if (!(acc.m > 0.0)) continue; /* no density: all zero */
            q->density = true;
            q->m = acc.m / v.vmax;
            q->d = acc.d_world / v.two_r;
            q->s = acc.mass;
            q->c = acc.mass > 0.0 ? acc.moment / acc.mass / v.two_r : 0.0;
            double A = rgba[4 * p + 3];
            q->i = (A > 0.0 ? A : 0.0) / tau;
        }
    free(rgba);
    return QVR_OK;
}

/* The trilinear field at index-space point u (clamped into the grid), in voxel units. */
static double sref_field(const sref_vol *v, const double u[3])
{
    double c[8], f = 0.0;
    int ci[3], i1[3];
    sref_cell(v, u, ci, i1);
    sref_corners(v, ci, i1, c);
    for (int corner = 0; corner < 8; corner++) {
        double w = 1.0;
        for (int a = 0; a < 3; a++) {
            double x = u[a] - ci[a];
            x = x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
            w *= ((corner >> a) & 1) ? x : 1.0 - x;
        }
        f += w * c[corner];
    }
    return f;
}

/* Pixel (px, py)'s clipped ray; 0 when it misses the domain or the volume has no cells. */
static int sref_pixel_ray(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                          uint32_t px, uint32_t py, sref_vol *v, sref_ray *r)
{
    ref_camera k;
    double o[3], dir[3];
    if (vol->nx < 2 || vol->ny < 2 || vol->nz < 2) return 0;
    sref_vol_init(vol, cfg, v);
    ref_camera_setup(vol, cam, cfg, &k);
    ref_camera_ray(&k, px, py, o, dir);
    return sref_clip(v, o, dir, r);
}

int ref_sabella_rho_at(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                       uint32_t px, uint32_t py, double d, double *rho)
{
    sref_vol v;
    sref_ray r;
    double u[3];
    *rho = 0.0;
    if (!sref_pixel_ray(vol, cam, cfg, px, py, &v, &r)) return 0;
    /* a D rounded to 2R/65536 may land just past the chord's ends: up to 2 LSB are clamped */
    double t = d * v.two_r / r.world_per_t, slack = 2.0 * v.two_r / 65536.0 / r.world_per_t;
    if (t < -slack || t > r.t_len + slack) return 0;
    t = t < 0.0 ? 0.0 : t > r.t_len ? r.t_len : t;
    for (int a = 0; a < 3; a++) u[a] = r.u0[a] + t * r.du[a];
    *rho = sref_field(&v, u) / v.vmax;
    return 1;
}

size_t ref_sabella_profile(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                           uint32_t px, uint32_t py, double dt, size_t max_n, double *rho, double *chord)
{
    sref_vol v;
    sref_ray r;
    *chord = 0.0;
    if (!(dt > 0.0) || !sref_pixel_ray(vol, cam, cfg, px, py, &v, &r)) return 0;
    double len = r.t_len * r.world_per_t;
    *chord = len;
    size_t n = 0;
    for (; n < max_n && (double)n * dt <= len; n++) {
        double t = (double)n * dt / r.world_per_t, u[3];
        for (int a = 0; a < 3; a++) u[a] = r.u0[a] + t * r.du[a];
        rho[n] = sref_field(&v, u) / v.vmax;
    }
    return n;
}

/* round to nearest, saturated at top */
static uint32_t sref_round_sat(double x, double top)
{
    if (!(x > 0.0)) return 0;
    double r = floor(x + 0.5);
    return r >= top ? (uint32_t)top : (uint32_t)r;
}

void ref_sabella_to_record(const ref_sabella_q *q, double tau, qvr_sabella_q *rec)
{
    memset(rec, 0, sizeof *rec);
    rec->m = (uint16_t)sref_round_sat(65535.0 * q->m, 65535.0);
    rec->d = (uint16_t)sref_round_sat(65536.0 * q->d, 65535.0);
    rec->c = (uint16_t)sref_round_sat(65536.0 * q->c, 65535.0);
    rec->s = sref_round_sat(65536.0 * q->s, 4294967295.0);
    rec->a = sref_round_sat(4294967296.0 * tau * q->i, 4294967295.0);
    rec->flags = (uint16_t)(q->density ? QVR_SABELLA_Q_DENSITY : 0u);
}

/* One channel of the mapping: x -> u = clamp((x - lo) / (hi - lo), 0, 1) -> y = curve(u) ->
 * out_lo + (out_hi - out_lo) y, all in double from the exact Q16.16 values. */
static double sref_channel(const qvr_sabella_channel *ch, double x)
{
    double lo = ch->in_lo / 65536.0, hi = ch->in_hi / 65536.0;
    double u = (x - lo) / (hi - lo);
    u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
    double y = u;
    if (ch->curve_points >= 2) {
        uint32_t n = ch->curve_points, i = 0;
        while (i + 2 < n && u > ch->curve_x[i + 1] / 65536.0) i++;
        double x0 = ch->curve_x[i] / 65536.0, x1 = ch->curve_x[i + 1] / 65536.0;
        double y0 = ch->curve_y[i] / 65536.0, y1 = ch->curve_y[i + 1] / 65536.0;
        y = x1 > x0 ? y0 + (y1 - y0) * (u - x0) / (x1 - x0) : y1;
    }
    double ol = ch->out_lo / 65536.0, oh = ch->out_hi / 65536.0;
    return ol + (oh - ol) * y;
}

void ref_sabella_map(const qvr_sabella_mapping *m, qvr_sabella_map map, const qvr_sabella_q *rec, double rgb[3],
                     double *v)
{
    qvr_sabella_mapping def;
    if (!m) {
        /* qvr.h's defaults, written out here rather than taken from the core */
        memset(&def, 0, sizeof def);
        def.hue.in_lo = 0; def.hue.in_hi = 65536; def.hue.out_lo = 240 * 65536; def.hue.out_hi = 0;
        def.sat.in_lo = 0; def.sat.in_hi = 65536; def.sat.out_lo = 65536; def.sat.out_hi = 0;
        def.val.in_lo = 0; def.val.in_hi = 65536; def.val.out_lo = 0; def.val.out_hi = 65536;
        m = &def;
    }
    double M = rec->m / 65535.0;
    double DC = (map == QVR_SABELLA_MAP_MCI ? rec->c : rec->d) / 65536.0;
    double tauI = rec->a / 4294967296.0;
    double H = sref_channel(&m->hue, M), S = sref_channel(&m->sat, DC), V = sref_channel(&m->val, tauI);
    ref_hsv_to_rgb(H, S, V, rgb);
    *v = V;
}

void ref_hsv_to_rgb(double h, double s, double v, double rgb[3])
{
    h = fmod(h, 360.0);
    if (h < 0.0) h += 360.0;
    double hh = h / 60.0, fl = floor(hh), f = hh - fl;
    int i = (int)fl % 6;
    double p = v * (1.0 - s), q = v * (1.0 - s * f), t = v * (1.0 - s * (1.0 - f));
    double r, g, b;
    switch (i) {
    case 0: r = v; g = t; b = p; break;
    case 1: r = q; g = v; b = p; break;
    case 2: r = p; g = v; b = t; break;
    case 3: r = p; g = q; b = v; break;
    case 4: r = t; g = p; b = v; break;
    default: r = v; g = p; b = q; break;
    }
    rgb[0] = r;
    rgb[1] = g;
    rgb[2] = b;
}
