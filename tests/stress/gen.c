/*
 * gen.c - the seeded scene generator of the stress campaign.
 *
 * A scene is a pure function of its seed. The generator covers the cases issue 6 lists (dims
 * 1..300 incl. 1x1xN, Nx1x1, 2x2x2 and thin slabs; u8 and u16 over the full range; spacing
 * 0.01..100 with anisotropy up to 1000; all-zero, all-one, spike, near-one, steep, extreme-colour
 * and finely quantising TFs; cameras inside, far away (10^4 R), grazing, axis-aligned, through
 * lattice points and edges, at the poles; orthographic and perspective with fov 1..170; steps
 * 1/1024..4; Sabella gamma 0.1..8, tau 1e-3..1e3) while keeping every scene cheap: tiny images
 * and a sample budget per render (STRESS_SAMPLE_BUDGET), so 100,000 scenes fit in minutes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "stress.h"

/* Core samples one render may take (pixels x samples per ray, estimated from the bounding
 * sphere). Small steps then come with small volumes or images of a few pixels. */
#define STRESS_SAMPLE_BUDGET 24000.0

static const char *const tf_names[TF_KIND_COUNT] = {
    "random", "all-zero", "all-one", "spike", "near-one", "steep", "extreme-colour",
    "fine-u16", "constant"};
static const char *const vox_names[VOX_KIND_COUNT] = {
    "random", "constant", "smooth", "ramp", "checker", "sparse", "block", "extremes"};
static const char *const cam_names[CAM_KIND_COUNT] = {
    "random", "axis", "grazing", "inside", "far", "corner", "pole"};

const char *stress_tf_kind_name(stress_tf_kind k) { return tf_names[k]; }
const char *stress_vox_kind_name(stress_vox_kind k) { return vox_names[k]; }
const char *stress_cam_kind_name(stress_cam_kind k) { return cam_names[k]; }

uint32_t stress_voxel(const qvr_volume *v, uint32_t i, uint32_t j, uint32_t k)
{
    size_t idx = i + (size_t)v->nx * (j + (size_t)v->ny * k);
    if (v->type == QVR_VOXEL_U8) return ((const uint8_t *)v->voxels)[idx];
    return ((const uint16_t *)v->voxels)[idx];
}

static qvr_q16 q16(double x)
{
    double r = floor(x * 65536.0 + 0.5);
    if (r > 2147483647.0) r = 2147483647.0;
    if (r < -2147483648.0) r = -2147483648.0;
    return (qvr_q16)r;
}

static uint32_t pick_dim(stress_rng *r, uint32_t hi)
{
    /* log-uniform in [1, hi], biased towards small */
    double x = rng_logu(r, 1.0, (double)hi + 0.999);
    uint32_t d = (uint32_t)x;
    return d < 1 ? 1 : (d > hi ? hi : d);
}

static void gen_dims(stress_rng *r, uint32_t n[3])
{
    double p = rng_unit(r);
    if (p < 0.12) {
        /* the special shapes */
        uint32_t N = pick_dim(r, 64) + 1, M = pick_dim(r, 16) + 1;
        switch (rng_range(r, 0, 8)) {
        case 0: n[0] = 1; n[1] = 1; n[2] = 1; break;
        case 1: n[0] = 1; n[1] = 1; n[2] = N; break;
        case 2: n[0] = N; n[1] = 1; n[2] = 1; break;
        case 3: n[0] = 1; n[1] = N; n[2] = 1; break;
        case 4: n[0] = 2; n[1] = 2; n[2] = 2; break;
        case 5: n[0] = N; n[1] = M; n[2] = 1; break;          /* one-voxel slab */
        case 6: n[0] = N; n[1] = M; n[2] = 2; break;          /* one-cell slab */
        case 7: n[0] = 2; n[1] = N; n[2] = M; break;
        default: n[0] = M; n[1] = 1; n[2] = N; break;
        }
    } else if (p < 0.94) {
        for (int a = 0; a < 3; a++) n[a] = pick_dim(r, 16);
    } else if (p < 0.99) {
        for (int a = 0; a < 3; a++) n[a] = pick_dim(r, 64);
    } else {
        /* a few big ones: one long axis up to 300, or a 300-wide slab */
        int a = (int)rng_range(r, 0, 2);
        for (int b = 0; b < 3; b++) n[b] = pick_dim(r, 10);
        n[a] = (uint32_t)rng_range(r, 100, 300);
        if (rng_chance(r, 0.3)) n[(a + 1) % 3] = (uint32_t)rng_range(r, 100, 300);
    }
}

static void gen_voxels(stress_rng *r, stress_scene *s)
{
    qvr_volume *v = &s->vol;
    size_t count = (size_t)v->nx * v->ny * v->nz;
    uint32_t vmax = v->type == QVR_VOXEL_U8 ? 255u : 65535u;
    s->voxels = malloc(count * (v->type == QVR_VOXEL_U8 ? 1 : 2));
    v->voxels = s->voxels;
    uint32_t cval = rng_chance(r, 0.3) ? (rng_chance(r, 0.5) ? 0 : vmax)
                                       : (uint32_t)rng_range(r, 0, vmax);
    /* smooth field: a few Gaussian blobs in index space */
    double bc[3][3], bw[3], ba[3];
    int nb = (int)rng_range(r, 1, 3);
    for (int b = 0; b < nb; b++) {
        for (int a = 0; a < 3; a++) bc[b][a] = rng_uniform(r, -0.2, 1.2) * ((&v->nx)[a] - 1);
        bw[b] = rng_logu(r, 0.5, 40.0);
        ba[b] = rng_uniform(r, 0.2, 1.0);
    }
    int axis = (int)rng_range(r, 0, 2);
    double ra = rng_uniform(r, 0, vmax), rb = rng_uniform(r, 0, vmax);
    uint32_t lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        uint32_t na = (&v->nx)[a];
        lo[a] = (uint32_t)rng_range(r, 0, na - 1);
        hi[a] = (uint32_t)rng_range(r, lo[a], na - 1);
    }
    for (uint32_t k = 0; k < v->nz; k++)
        for (uint32_t j = 0; j < v->ny; j++)
            for (uint32_t i = 0; i < v->nx; i++) {
                uint32_t val = 0, ijk[3] = {i, j, k};
                switch (s->vox_kind) {
                case VOX_RANDOM: val = (uint32_t)rng_range(r, 0, vmax); break;
                case VOX_CONSTANT: val = cval; break;
                case VOX_SMOOTH: {
                    double f = 0;
                    for (int b = 0; b < nb; b++) {
                        double d2 = 0;
                        for (int a = 0; a < 3; a++) d2 += (ijk[a] - bc[b][a]) * (ijk[a] - bc[b][a]);
                        f += ba[b] * exp(-d2 / (2 * bw[b] * bw[b]));
                    }
                    if (f > 1) f = 1;
                    val = (uint32_t)floor(f * vmax + 0.5);
                    break;
                }
                case VOX_RAMP: {
                    uint32_t na = (&v->nx)[axis];
                    double t = na > 1 ? (double)ijk[axis] / (na - 1) : 0.5;
                    val = (uint32_t)floor(ra + (rb - ra) * t + 0.5);
                    break;
                }
                case VOX_CHECKER: val = ((i + j + k) & 1u) ? vmax : 0; break;
                case VOX_SPARSE: val = rng_chance(r, 0.05) ? (uint32_t)rng_range(r, 0, vmax) : 0; break;
                case VOX_BLOCK:
                    val = (i >= lo[0] && i <= hi[0] && j >= lo[1] && j <= hi[1] && k >= lo[2] &&
                           k <= hi[2]) ? cval : 0;
                    break;
                default: val = rng_chance(r, 0.5) ? vmax : 0; break;
                }
                if (val > vmax) val = vmax;
                size_t idx = i + (size_t)v->nx * (j + (size_t)v->ny * k);
                if (v->type == QVR_VOXEL_U8) ((uint8_t *)s->voxels)[idx] = (uint8_t)val;
                else ((uint16_t *)s->voxels)[idx] = (uint16_t)val;
            }
}

/* Spacing in [0.01, 100] with anisotropy (largest / smallest) up to 1000, the range;
 * 3% of scenes go further, up to 8000: above QVR_MAX_ANISOTROPY (4096) the core must refuse
 * the volume with QVR_ERR_SPACING (s->expect_status). */
static void gen_spacing(stress_rng *r, stress_scene *s)
{
    qvr_volume *v = &s->vol;
    double sp[3], p = rng_unit(r), ratio_cap = 1000;
    if (rng_chance(r, 0.03)) ratio_cap = 8000;
    if (p < 0.6) {
        double base = rng_logu(r, 0.01, 100.0);
        sp[0] = sp[1] = sp[2] = base;
    } else if (p < 0.85) {
        for (int a = 0; a < 3; a++) sp[a] = rng_logu(r, 0.01, 100.0);
    } else {
        /* one axis at the extreme ratio */
        double ratio = rng_chance(r, 0.5) ? ratio_cap : rng_logu(r, 10, ratio_cap);
        double lo = rng_logu(r, 0.01, 100.0 / fmin(ratio, 9999.0));
        sp[0] = sp[1] = sp[2] = lo;
        sp[rng_range(r, 0, 2)] = lo * ratio;
    }
    double mn = fmin(sp[0], fmin(sp[1], sp[2]));
    for (int a = 0; a < 3; a++) {
        if (sp[a] > mn * ratio_cap) sp[a] = mn * ratio_cap;
        qvr_q16 q = q16(sp[a]);
        if (q < 655) q = 655;              /* 0.01 after rounding */
        if (q > 100 * 65536) q = 100 * 65536;
        v->spacing[a] = q;
    }
    qvr_q16 lo = v->spacing[0], hi = v->spacing[0];
    for (int a = 1; a < 3; a++) { if (v->spacing[a] < lo) lo = v->spacing[a]; if (v->spacing[a] > hi) hi = v->spacing[a]; }
    s->expect_status = (int64_t)hi > (int64_t)lo * QVR_MAX_ANISOTROPY ? QVR_ERR_SPACING : QVR_OK;
}

static uint32_t ch(stress_rng *r)
{
    double p = rng_unit(r);
    if (p < 0.15) return 0;
    if (p < 0.3) return 65536;
    return (uint32_t)rng_range(r, 0, 65536);
}

static void gen_tf(stress_rng *r, stress_scene *s)
{
    uint32_t vmax = s->vol.type == QVR_VOXEL_U8 ? 255u : 65535u;
    uint32_t vmax8 = vmax << 8;
    qvr_tf_point *t = s->tf;
    size_t n = 0;
    stress_tf_kind kind = (stress_tf_kind)rng_range(r, 0, TF_KIND_COUNT - 1);
    if (kind == TF_FINE_U16 && s->vol.type == QVR_VOXEL_U8) kind = TF_RANDOM;
    s->tf_kind = kind;
    bool frac = rng_chance(r, 0.2); /* control points at fractional values (UQ24.8) */
    switch (kind) {
    case TF_RANDOM:
    case TF_ZERO:
    case TF_ONE:
    case TF_NEAR_ONE:
    case TF_EXTREME_COLOUR: {
        n = (size_t)rng_range(r, 1, rng_chance(r, 0.05) ? QVR_MAX_TF_POINTS : 12);
        if (n > vmax + 1u && !frac) n = vmax + 1u;
        /* strictly ascending values: n distinct picks from the value range */
        uint32_t prev = 0;
        for (size_t i = 0; i < n; i++) {
            uint32_t room = vmax8 - prev, left = (uint32_t)(n - i);
            uint32_t unit = frac ? 1u : 256u;
            uint32_t maxadv = room / unit >= left ? (room / unit) / left * 2 : 1;
            uint32_t adv = i == 0 ? (uint32_t)rng_range(r, 0, maxadv / 2) * unit
                                  : (uint32_t)rng_range(r, 1, maxadv > 1 ? maxadv : 1) * unit;
            uint32_t val = prev + adv;
            if (val > vmax8 || (i > 0 && val <= t[i - 1].value)) { n = i; break; }
            t[i].value = val;
            prev = val;
            t[i].r = ch(r); t[i].g = ch(r); t[i].b = ch(r);
            if (kind == TF_EXTREME_COLOUR) {
                t[i].r = rng_chance(r, 0.5) ? 65536 : 0;
                t[i].g = rng_chance(r, 0.5) ? 65536 : 0;
                t[i].b = rng_chance(r, 0.5) ? 65536 : 0;
            }
            t[i].a = kind == TF_ZERO ? 0 : kind == TF_ONE ? 65536
                   : kind == TF_NEAR_ONE ? (uint32_t)rng_range(r, 65535, 65536)
                   : rng_chance(r, 0.3) ? (uint32_t)rng_range(r, 0, 2000) : ch(r);
        }
        if (n == 0) { n = 1; t[0].value = 0; t[0].r = t[0].g = t[0].b = 65536; t[0].a = 0; }
        /* transparent low values (empty space, transparent blocks to leap) */
        if (kind == TF_RANDOM && n > 1 && rng_chance(r, 0.4)) t[0].a = 0;
        break;
    }
    case TF_SPIKE:
    case TF_STEEP: {
        uint32_t w = rng_chance(r, 0.5) ? 1u : rng_chance(r, 0.5) ? 256u : 16u * 256u;
        if (w > vmax8 / 4) w = 1;
        uint32_t v0 = (uint32_t)rng_range(r, 0, vmax8);
        uint32_t c[3] = {ch(r), ch(r), ch(r)};
        if (kind == TF_SPIKE) {
            if (v0 >= w) { t[n] = (qvr_tf_point){v0 - w, c[0], c[1], c[2], 0}; n++; }
            t[n] = (qvr_tf_point){v0, c[0], c[1], c[2], 65536}; n++;
            if (v0 + w <= vmax8) { t[n] = (qvr_tf_point){v0 + w, c[0], c[1], c[2], 0}; n++; }
        } else {
            if (v0 + w > vmax8) v0 = vmax8 - w;
            t[n++] = (qvr_tf_point){v0, c[0], c[1], c[2], 0};
            t[n++] = (qvr_tf_point){v0 + w, ch(r), ch(r), ch(r), rng_chance(r, 0.5) ? 65536 : ch(r)};
        }
        break;
    }
    case TF_FINE_U16: {
        /* points 1..16 values apart (below the core's 16-value table interval) */
        n = (size_t)rng_range(r, 16, QVR_MAX_TF_POINTS);
        uint32_t v = (uint32_t)rng_range(r, 0, 40000) << 8;
        for (size_t i = 0; i < n; i++) {
            if (v > vmax8) { n = i; break; }
            t[i] = (qvr_tf_point){v, ch(r), ch(r), ch(r),
                                  rng_chance(r, 0.5) ? (uint32_t)rng_range(r, 0, 1024) : ch(r)};
            v += (uint32_t)rng_range(r, 1, 16) << 8;
        }
        break;
    }
    default: /* TF_CONSTANT */
        n = 1;
        t[0] = (qvr_tf_point){(uint32_t)rng_range(r, 0, vmax8), ch(r), ch(r), ch(r), ch(r)};
        if (rng_chance(r, 0.3)) t[0].a = (uint32_t)rng_range(r, 1, 64);
        break;
    }
    s->tf_n = n;
}

static double box_extent_world(const qvr_volume *v, int a)
{
    return ((&v->nx)[a] - 1) * (v->spacing[a] / 65536.0);
}

static void gen_camera(stress_rng *r, stress_scene *s)
{
    qvr_camera *c = &s->cam;
    *c = qvr_camera_default();
    const qvr_volume *v = &s->vol;
    double R = stress_radius(v);
    c->projection = rng_chance(r, 0.5) ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
    double p = rng_unit(r);
    if (rng_chance(r, 0.15)) c->fov_deg = rng_chance(r, 0.5) ? 65536 : 170 * 65536;
    else if (rng_chance(r, 0.5)) c->fov_deg = q16(rng_uniform(r, 1.0, 170.0));
    else c->fov_deg = 0;
    s->cam_kind = (stress_cam_kind)rng_range(r, 0, CAM_KIND_COUNT - 1);
    (void)p;
    static const int axis_az[] = {0, 90, 180, 270, -90, 360, 450, -180};
    switch (s->cam_kind) {
    case CAM_RANDOM:
        c->azimuth_deg = (qvr_q16)rng_range(r, -720 * 65536, 720 * 65536);
        c->elevation_deg = (qvr_q16)rng_range(r, -90 * 65536, 90 * 65536);
        if (rng_chance(r, 0.5)) c->distance_r = q16(rng_logu(r, 1.05, 20.0));
        break;
    case CAM_AXIS:
        c->azimuth_deg = axis_az[rng_range(r, 0, 7)] * 65536;
        c->elevation_deg = rng_chance(r, 0.6) ? 0 : (rng_chance(r, 0.5) ? 90 : -90) * 65536;
        if (rng_chance(r, 0.5)) c->distance_r = q16(rng_logu(r, 1.05, 20.0));
        break;
    case CAM_GRAZING: {
        /* rays along a face: ortho el = 0 with the top and bottom pixel rows on the z faces, or
         * a perspective eye in the plane of the top face */
        c->azimuth_deg = rng_chance(r, 0.5) ? axis_az[rng_range(r, 0, 7)] * 65536
                                            : (qvr_q16)rng_range(r, 0, 360 * 65536);
        double ez = box_extent_world(v, 2);
        uint32_t H = s->cfg.height;
        if (c->projection == QVR_ORTHOGRAPHIC) {
            c->elevation_deg = 0;
            if (H > 1 && ez > 0) c->view_height_r = q16(ez * H / (H - 1) / R);
            if (c->view_height_r <= 0) c->view_height_r = 0;
        } else {
            double d = rng_logu(r, 1.5, 20.0);
            c->distance_r = q16(d);
            double se = (ez / 2) / (d * R);
            if (se > 1) se = 1;
            c->elevation_deg = q16(asin(se) * 180.0 / M_PI);
        }
        break;
    }
    case CAM_INSIDE:
        c->azimuth_deg = (qvr_q16)rng_range(r, 0, 360 * 65536);
        c->elevation_deg = (qvr_q16)rng_range(r, -90 * 65536, 90 * 65536);
        c->distance_r = q16(rng_logu(r, 0.001, 0.6));
        if (c->distance_r < 1) c->distance_r = 1;
        break;
    case CAM_FAR:
        c->azimuth_deg = (qvr_q16)rng_range(r, 0, 360 * 65536);
        c->elevation_deg = (qvr_q16)rng_range(r, -90 * 65536, 90 * 65536);
        c->distance_r = rng_chance(r, 0.5) ? 10000 * 65536 : q16(rng_logu(r, 100.0, 10000.0));
        if (c->projection == QVR_PERSPECTIVE && rng_chance(r, 0.7)) c->fov_deg = 65536; /* 1 deg */
        break;
    case CAM_CORNER: {
        /* forward along a lattice diagonal (index-space (+-1,+-1,+-1)) or a face diagonal, so
         * with odd dims and odd image sizes the centre ray runs through voxel centres (the cell
         * corners) or along cell edges */
        double E[3];
        for (int a = 0; a < 3; a++) E[a] = (v->spacing[a] / 65536.0) * (rng_chance(r, 0.5) ? 1 : -1);
        if (rng_chance(r, 0.4)) E[rng_range(r, 0, 2)] = 0;
        double m = sqrt(E[0] * E[0] + E[1] * E[1] + E[2] * E[2]);
        c->elevation_deg = q16(asin(E[2] / m) * 180.0 / M_PI);
        c->azimuth_deg = q16(atan2(E[0], -E[1]) * 180.0 / M_PI);
        break;
    }
    default: /* CAM_POLE */
        c->azimuth_deg = (qvr_q16)rng_range(r, -360 * 65536, 360 * 65536);
        c->elevation_deg = (rng_chance(r, 0.5) ? 90 : -90) * 65536 +
                           (qvr_q16)rng_range(r, -2, 2) * (rng_chance(r, 0.5) ? 1 : 4096);
        break;
    }
    if (c->projection == QVR_ORTHOGRAPHIC && c->view_height_r == 0 && rng_chance(r, 0.3))
        c->view_height_r = q16(rng_logu(r, 0.05, 20.0));
}

void stress_generate(stress_scene *s, uint64_t seed)
{
    memset(s, 0, sizeof *s);
    s->seed = seed;
    stress_rng rr = {seed * 0xD1B54A32D192ED03ull + 0x2545F4914F6CDD1Dull}, *r = &rr;
    qvr_volume *v = &s->vol;
    uint32_t n[3];
    s->vox_kind = (stress_vox_kind)rng_range(r, 0, VOX_KIND_COUNT - 1);
    gen_dims(r, n);
    if ((s->vox_kind == VOX_BLOCK || s->vox_kind == VOX_SPARSE) && rng_chance(r, 0.5)) {
        /* several 8^3 min-max blocks per axis, so that rays leap transparent ones */
        for (int a = 0; a < 3; a++) n[a] = (uint32_t)rng_range(r, 9, 40);
    }
    v->nx = n[0]; v->ny = n[1]; v->nz = n[2];
    v->type = rng_chance(r, 0.5) ? QVR_VOXEL_U8 : QVR_VOXEL_U16;
    gen_spacing(r, s);
    gen_voxels(r, s);
    gen_tf(r, s);

    /* configuration */
    uint32_t W = (uint32_t)rng_range(r, 1, 16), H = (uint32_t)rng_range(r, 1, 16);
    if (rng_chance(r, 0.5)) { W = (uint32_t)rng_range(r, 2, 8); H = (uint32_t)rng_range(r, 2, 8); }
    qvr_render_config *cfg = &s->cfg;
    *cfg = qvr_config_default(W, H);
    cfg->format = QVR_PIXEL_RGBA16;
    double pm = rng_unit(r);
    cfg->method = pm < 0.7 ? QVR_METHOD_EMISSION_ABSORPTION : pm < 0.9 ? QVR_METHOD_SABELLA
                                                                         : QVR_METHOD_MIP;
    cfg->integration = rng_chance(r, 0.5) ? QVR_INTEGRATE_UNIFORM : QVR_INTEGRATE_CELL;
    cfg->order = rng_chance(r, 0.5) ? QVR_ORDER_FRONT_TO_BACK : QVR_ORDER_BACK_TO_FRONT;
    double ps = rng_unit(r);
    cfg->step = ps < 0.08 ? 64 : ps < 0.16 ? 262144 : ps < 0.3 ? 65536
              : q16(rng_logu(r, 1.0 / 1024, 4.0));
    if (cfg->step < 64) cfg->step = 64;
    if (cfg->step > 262144) cfg->step = 262144;
    /* unit distance: default 1, or anywhere in its documented range [1/16, 1024] */
    if (rng_chance(r, 0.25)) cfg->unit_distance = q16(rng_chance(r, 0.8) ? rng_logu(r, 0.25, 4.0)
                                                                           : rng_logu(r, 1.0 / 16, 1024.0));
    if (cfg->unit_distance && cfg->unit_distance < 4096) cfg->unit_distance = 4096;
    double pe = rng_unit(r);
    cfg->ert = pe < 0.6 ? QVR_ERT_DEFAULT : pe < 0.8 ? 65536u : (uint32_t)rng_range(r, 32768, 65536);
    cfg->leap = rng_chance(r, 0.7);
    cfg->sabella_gamma = q16(rng_chance(r, 0.1) ? (rng_chance(r, 0.5) ? 0.1 : 8.0)
                                                : rng_logu(r, 0.1, 8.0));
    if (cfg->sabella_gamma < 6554) cfg->sabella_gamma = 6554;
    cfg->sabella_tau = q16(rng_chance(r, 0.1) ? (rng_chance(r, 0.5) ? 1e-3 : 1e3)
                                              : rng_logu(r, 1e-3, 1e3));
    if (cfg->sabella_tau < 66) cfg->sabella_tau = 66;
    for (int c = 0; c < 3; c++) cfg->background[c] = (uint16_t)rng_range(r, 0, 65535);

    /* the sample budget: samples per ray <= 2R / (step * smallest spacing) */
    double smin = fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0;
    double R = stress_radius(v);
    if (cfg->integration == QVR_INTEGRATE_UNIFORM && cfg->method != QVR_METHOD_MIP ? 1 : 1) {
        double per_ray = 2 * R / (smin * cfg->step / 65536.0) + 2;
        double pixels = STRESS_SAMPLE_BUDGET / per_ray;
        if (pixels < 1) {
            /* even one pixel is too many samples: take the step that fits */
            double st = 2 * R / (smin * STRESS_SAMPLE_BUDGET) * 65536.0;
            cfg->step = (qvr_q16)fmin(262144, ceil(st));
            pixels = 1;
        }
        while ((double)W * H > pixels) { if (W >= H && W > 1) W--; else if (H > 1) H--; else break; }
    }
    cfg->width = W; cfg->height = H;
    cfg->strip_rows = (uint32_t)rng_range(r, 1, H);
    gen_camera(r, s);
    /* odd sizes put a pixel centre on the optical axis (corner and axis cameras) */
    if ((s->cam_kind == CAM_CORNER || s->cam_kind == CAM_AXIS) && rng_chance(r, 0.7)) {
        if (!(cfg->width & 1u)) cfg->width = cfg->width > 1 ? cfg->width - 1 : 1;
        if (!(cfg->height & 1u)) cfg->height = cfg->height > 1 ? cfg->height - 1 : 1;
        if (cfg->strip_rows > cfg->height) cfg->strip_rows = cfg->height;
    }

    /* empty space that is transparent: whole min-max blocks to leap */
    if ((s->vox_kind == VOX_BLOCK || s->vox_kind == VOX_SPARSE) && s->tf_n > 1 && rng_chance(r, 0.7))
        s->tf[0].a = 0;
    bool const_field = s->vox_kind == VOX_CONSTANT;
    bool const_tf = s->tf_n == 1;
    s->constant_box = cfg->method == QVR_METHOD_SABELLA ? const_field : (const_field || const_tf);
}

void stress_scene_free(stress_scene *s)
{
    free(s->voxels);
    s->voxels = NULL;
}

void stress_scene_print(const stress_scene *s, FILE *f)
{
    const qvr_volume *v = &s->vol;
    const qvr_render_config *c = &s->cfg;
    uint64_t h = stress_fnv(STRESS_FNV_INIT, v->voxels,
                            (size_t)v->nx * v->ny * v->nz * (v->type == QVR_VOXEL_U8 ? 1 : 2));
    fprintf(f, "scene seed=%llu\n", (unsigned long long)s->seed);
    fprintf(f, "  volume %ux%ux%u %s voxels=%s (fnv %016llx) spacing=%.6f,%.6f,%.6f (raw %d,%d,%d)\n",
            v->nx, v->ny, v->nz, v->type == QVR_VOXEL_U8 ? "u8" : "u16",
            stress_vox_kind_name(s->vox_kind), (unsigned long long)h, v->spacing[0] / 65536.0,
            v->spacing[1] / 65536.0, v->spacing[2] / 65536.0, v->spacing[0], v->spacing[1],
            v->spacing[2]);
    size_t count = (size_t)v->nx * v->ny * v->nz;
    fprintf(f, "  voxels[0..%zu):", count < 16 ? count : (size_t)16);
    for (size_t i = 0; i < count && i < 16; i++)
        fprintf(f, " %u", v->type == QVR_VOXEL_U8 ? ((const uint8_t *)v->voxels)[i]
                                                  : ((const uint16_t *)v->voxels)[i]);
    fprintf(f, "\n  tf %s, %zu points (value/256 r g b a /65536):", stress_tf_kind_name(s->tf_kind),
            s->tf_n);
    for (size_t i = 0; i < s->tf_n && i < 24; i++)
        fprintf(f, "%s[%u %u %u %u %u]", i % 4 ? " " : "\n    ", s->tf[i].value, s->tf[i].r,
                s->tf[i].g, s->tf[i].b, s->tf[i].a);
    if (s->tf_n > 24) fprintf(f, " ...");
    const qvr_camera *k = &s->cam;
    fprintf(f, "\n  camera %s %s az=%.6f el=%.6f dist_r=%.6f fov=%.6f vh_r=%.6f (raw %d %d %d %d %d)\n",
            stress_cam_kind_name(s->cam_kind), k->projection == QVR_PERSPECTIVE ? "perspective" : "ortho",
            k->azimuth_deg / 65536.0, k->elevation_deg / 65536.0, k->distance_r / 65536.0,
            k->fov_deg / 65536.0, k->view_height_r / 65536.0, k->azimuth_deg, k->elevation_deg,
            k->distance_r, k->fov_deg, k->view_height_r);
    static const char *const meth[] = {"emission-absorption", "sabella", "mip"};
    fprintf(f, "  config %ux%u strip=%u method=%s integrate=%s order=%s step=%.6f (raw %d) unit=%.4f "
               "ert=%u leap=%d gamma=%.4f tau=%.4f bg=%u,%u,%u\n",
            c->width, c->height, c->strip_rows, meth[c->method],
            c->integration == QVR_INTEGRATE_UNIFORM ? "uniform" : "cell",
            c->order == QVR_ORDER_FRONT_TO_BACK ? "f2b" : "b2f", c->step / 65536.0, c->step,
            c->unit_distance / 65536.0, c->ert, (int)c->leap, c->sabella_gamma / 65536.0,
            c->sabella_tau / 65536.0, c->background[0], c->background[1], c->background[2]);
}
