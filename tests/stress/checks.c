/*
 * checks.c - the invariants asserted on every scene of the campaign (README.md lists them with
 * their tolerances and why).
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "qvr_internal.h"
#include "ref/reference.h"
#include "stress.h"

enum {
    INV_STATUS = 0, INV_PROTOCOL, INV_RANGE_PREMUL, INV_ZERO_TF, INV_MISS_EMPTY, INV_SABELLA_GREY,
    INV_CLOSED_FORM, INV_REFERENCE, INV_STRIPS, INV_ORDER, INV_LEAP, INV_ERT, INV_ERT_MONOTONE,
    INV_FORMAT8, INV_STATS, INV_REF_STATUS, INV_REF_CLOSED_FORM, INV_RAY_ENDS, INV_PRECISION, INV_SAB_CLAMP, INV_DS_ZERO, INV_VBUFFER, INV_COUNT
};

static const char *const inv_names[INV_COUNT] = {
    "status", "strip-protocol", "premultiplied<=alpha", "zero-tf-black", "miss-is-empty",
    "sabella-grey=alpha/tau", "closed-form", "reference", "strip-height/uninitialised-memory", "f2b=b2f", "leap=noleap",
    "ert-residual", "ert-monotone(transmittance never rises)", "8bit-formats", "stats",
    "reference-status", "reference-closed-form", "ray-end-points(1/256 voxel)",
    "step-length precision (relative error of ds or k <= 2^-8)",
    "sabella: reference/closed form where tau*rho^gamma > 16 ln 2 (core clamps sigma)",
    "ds = 0: image depends on uninitialised memory (per-step alpha table never built)",
    "vbuffer = cell ray caster (byte for byte, whole frame or in bands)"};

/* Short keys for --known (stress_set_known): invariants listed there are reported as KNOWN and
 * not counted as failures. */
static const char *const inv_keys[INV_COUNT] = {
    "status", "protocol", "premul", "zero-tf", "miss", "sabella-grey", "closed-form", "reference",
    "strips", "order", "leap", "ert", "ert-monotone", "formats", "stats", "ref-status",
    "ref-closed-form", "ray-ends", "precision", "sabella-clamp", "ds-zero", "vbuffer"};
static bool inv_known[INV_COUNT];

int stress_set_known(const char *list)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", list);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        int k = 0;
        while (k < INV_COUNT && strcmp(inv_keys[k], tok) != 0) k++;
        if (k == INV_COUNT) { fprintf(stderr, "stress: unknown invariant key '%s' in --known\n", tok); return -1; }
        inv_known[k] = true;
    }
    return 0;
}

bool stress_invariant_known(int id) { return id >= 0 && id < INV_COUNT && inv_known[id]; }

const char *stress_invariant_name(int id) { return id >= 0 && id < INV_COUNT ? inv_names[id] : "?"; }

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct {
    const stress_scene *s;
    const stress_options *o;
    stress_totals *t;
    int reported;
    bool printed_scene;
    int violations;
    double sigma_max_exact;   /* Sabella attribution: tau * max(rho)^gamma of the data */
    bool ds_zero;             /* uniform scheme with ds = step/unit = 0 in UQ16.16 */
} ctx_t;

static void violation(ctx_t *c, int inv, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void violation(ctx_t *c, int inv, const char *fmt, ...)
{
    /* attribute the two known core defects precisely, so they can be listed apart */
    const stress_scene *s = c->s;
    (void)s;
    /* with ds = 0 the per-step opacities are whatever the working memory held: every image
     * check can fail, for that one reason */
    if (c->ds_zero && inv != INV_STATUS && inv != INV_PROTOCOL && inv != INV_RAY_ENDS &&
        inv != INV_PRECISION && inv != INV_STATS && inv != INV_REF_STATUS && inv != INV_REF_CLOSED_FORM)
        inv = INV_DS_ZERO;
    c->t->by_invariant[inv]++;
    if (inv_known[inv]) { c->t->known++; return; }
    c->violations++;
    if (c->reported >= c->o->max_reports) return;
    c->reported++;
    if (!c->printed_scene) {
        static const char *const fam[3] = {"SEED", "BOX", "LEAP"};
        printf("VIOLATION in scene seed=%llu (replay: make stress %s=%llu)\n",
               (unsigned long long)c->s->seed, fam[c->s->family], (unsigned long long)c->s->seed);
        stress_scene_print(c->s, stdout);
        c->printed_scene = true;
    }
    printf("  [%s] ", inv_names[inv]);
    va_list ap;
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    printf("\n");
}

static uint16_t *render(ctx_t *c, const qvr_render_config *cfg, const char *what, qvr_stats *st,
                        uint64_t *hash)
{
    size_t bytes = (size_t)cfg->width * cfg->height * qvr_pixel_bytes(cfg->format);
    uint16_t *img = malloc(bytes ? bytes : 1);
    memset(img, 0xA5, bytes);   /* a pixel the core never writes shows as garbage */
    double t0 = now_s();
    stress_core_result r = stress_render_core(&c->s->vol, c->s->tf, c->s->tf_n, &c->s->cam, cfg, img);
    c->t->core_seconds += now_s() - t0;
    if (r.status != c->s->expect_status) {
        violation(c, INV_STATUS, "%s: qvr returned %d (%s), expected %d (%s)", what, (int)r.status,
                  qvr_status_str(r.status), (int)c->s->expect_status, qvr_status_str(c->s->expect_status));
        free(img);
        return NULL;
    }
    if (r.status != QVR_OK) { free(img); return NULL; }
    if (r.protocol_errors)
        violation(c, INV_PROTOCOL, "%s: %d sink protocol errors, first: %s", what, r.protocol_errors,
                  r.protocol_msg);
    if (st) *st = r.stats;
    if (hash) *hash = stress_fnv(*hash, img, bytes);
    return img;
}

/* The core's own rays (qvr_internal.h: qvr__frame_setup, qvr__ray_setup), one per pixel:
 * rays[p] valid where ok[p]. Returns false if the frame cannot be set up. */
static bool core_rays(const stress_scene *s, qvr_ray *rays, bool *ok)
{
    size_t need = qvr_mem_required(&s->vol, &s->cfg);
    if (!need) return false;
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(need);
    bool good = qvr_init(ctx, mem, need, &s->vol, &s->cfg) == QVR_OK;
    qvr_frame fr;
    if (good) good = qvr__frame_setup(ctx, &s->cam, &fr) == QVR_OK;
    if (good)
        for (uint32_t py = 0; py < s->cfg.height; py++)
            for (uint32_t px = 0; px < s->cfg.width; px++) {
                size_t p = (size_t)py * s->cfg.width + px;
                bool in = (int32_t)py >= fr.py0 && (int32_t)py <= fr.py1 && (int32_t)px >= fr.px0 &&
                          (int32_t)px <= fr.px1;
                ok[p] = in && qvr__ray_setup(&fr, px, py, s->cfg.width, s->cfg.height, &rays[p]);
            }
    free(mem);
    free(ctx);
    return good;
}

/* largest |a - b| over the four channels of one pixel, in 16-bit LSB */
static int pixel_diff(const uint16_t *a, const uint16_t *b)
{
    int m = 0;
    for (int ch = 0; ch < 4; ch++) {
        int d = abs((int)a[ch] - (int)b[ch]);
        if (d > m) m = d;
    }
    return m;
}

static double lsb16(double x) { return x * 65535.0; }

/* 8-bit outputs against the composited RGBA16 (qvr.h: x = C + bg (1 - A), min 1 for Sabella;
 * 8-bit = round(255 x)). The RGBA16 values are themselves rounded (+-0.5/65535 each), so a
 * value within 1/65535 of a rounding boundary can go either way: +-1 is allowed. */
static void check_formats(ctx_t *c, const uint16_t *rgba, uint64_t *hash)
{
    const qvr_render_config *base = &c->s->cfg;
    uint32_t W = base->width, H = base->height;
    static const qvr_pixel_format fmts[3] = {QVR_PIXEL_RGB888, QVR_PIXEL_GRAY8, QVR_PIXEL_RGB565};
    for (int f = 0; f < 3; f++) {
        qvr_render_config cfg = *base;
        cfg.format = fmts[f];
        cfg.dither = false;
        uint16_t *img = render(c, &cfg, f == 0 ? "rgb888" : f == 1 ? "gray8" : "rgb565", NULL, hash);
        if (!img) continue;
        const uint8_t *b8 = (const uint8_t *)img;
        for (uint32_t p = 0; p < W * H; p++) {
            const uint16_t *q = rgba + 4 * p;
            double A = q[3] / 65535.0, x[3];
            for (int ch = 0; ch < 3; ch++) {
                x[ch] = q[ch] / 65535.0 + base->background[ch] / 65535.0 * (1 - A);
                if (x[ch] > 1) x[ch] = 1;
            }
            int want[3], got[3], nch = 3, scale[3] = {255, 255, 255};
            if (f == 0) for (int ch = 0; ch < 3; ch++) got[ch] = b8[3 * p + ch];
            else if (f == 1) {
                nch = 1;
                x[0] = 0.299 * x[0] + 0.587 * x[1] + 0.114 * x[2];
                got[0] = b8[p];
            } else {
                uint16_t v = img[p];
                got[0] = v >> 11; got[1] = (v >> 5) & 63; got[2] = v & 31;
                scale[0] = 31; scale[1] = 63; scale[2] = 31;
            }
            for (int ch = 0; ch < nch; ch++) {
                want[ch] = (int)floor(x[ch] * scale[ch] + 0.5);
                if (abs(want[ch] - got[ch]) > 1) {
                    violation(c, INV_FORMAT8, "%s pixel (%u,%u) ch %d: got %d, composited RGBA16 gives %d "
                              "(x=%.6f)", f == 0 ? "rgb888" : f == 1 ? "gray8" : "rgb565", p % W, p / W,
                              ch, got[ch], want[ch], x[ch]);
                    break;
                }
            }
        }
        free(img);
    }
}

int stress_check_scene(const stress_scene *s, const stress_options *o, stress_totals *t)
{
    ctx_t c = {s, o, t, 0, false, 0, 0.0, false};
    {
        uint32_t unit = s->cfg.unit_distance ? (uint32_t)s->cfg.unit_distance : 65536u;
        c.ds_zero = s->cfg.integration == QVR_INTEGRATE_UNIFORM && s->cfg.method != QVR_METHOD_MIP &&
                    (((uint64_t)(uint32_t)s->cfg.step << 16) / unit) == 0;
        if (s->cfg.method == QVR_METHOD_SABELLA) {
            uint32_t vmax = 0;
            size_t nv = (size_t)s->vol.nx * s->vol.ny * s->vol.nz;
            for (size_t k = 0; k < nv; k++) {
                uint32_t x = s->vol.type == QVR_VOXEL_U8 ? ((const uint8_t *)s->vol.voxels)[k]
                                                         : ((const uint16_t *)s->vol.voxels)[k];
                if (x > vmax) vmax = x;
            }
            c.sigma_max_exact = stress_sigma_at(s, vmax);
        }
    }
    const qvr_render_config *cfg = &s->cfg;
    uint32_t W = cfg->width, H = cfg->height, np = W * H;
    uint64_t hash = stress_fnv(STRESS_FNV_INIT, &s->seed, sizeof s->seed);
    t->scenes++;
    t->pixels += np;
    if (o->verbose) stress_scene_print(s, stdout);

    qvr_stats st_main;
    uint16_t *img = render(&c, cfg, "main", &st_main, &hash);
    if (!img) {
        if (s->expect_status != QVR_OK && o->with_reference) {
            /* the reference must refuse the same scene with the same status (reference.h) */
            double *rr = malloc(sizeof(double) * 4 * np);
            qvr_status rs = ref_render(&s->vol, s->tf, s->tf_n, &s->cam, cfg, rr, NULL);
            if (rs != s->expect_status)
                violation(&c, INV_REF_STATUS, "reference returned %d (%s) where the core refuses with %d (%s)",
                          (int)rs, qvr_status_str(rs), (int)s->expect_status, qvr_status_str(s->expect_status));
            free(rr);
        }
        t->violations += c.violations;
        return c.violations;
    }

    /* variants: strip height, ert off (f2b), b2f, leap toggled */
    qvr_render_config v_strip = *cfg;
    v_strip.strip_rows = cfg->strip_rows == H ? (H > 1 ? 1 : H) : H;
    qvr_render_config v_f2b = *cfg;
    v_f2b.order = QVR_ORDER_FRONT_TO_BACK;
    v_f2b.ert = 65536;
    qvr_render_config v_b2f = v_f2b;
    v_b2f.order = QVR_ORDER_BACK_TO_FRONT;
    qvr_render_config v_leap = v_f2b;
    v_leap.leap = !cfg->leap;
    qvr_stats st_f2b, st_b2f, st_leap;
    stress_poison = 0x5A;   /* the strip variant also runs on differently poisoned memory */
    uint16_t *i_strip = render(&c, &v_strip, "strip-variant", NULL, &hash);
    stress_poison = 0xA5;
    uint16_t *i_f2b = render(&c, &v_f2b, "f2b-no-ert", &st_f2b, &hash);
    uint16_t *i_b2f = render(&c, &v_b2f, "b2f", &st_b2f, &hash);
    uint16_t *i_leap = render(&c, &v_leap, "leap-toggled", &st_leap, &hash);
#if QVR_ENABLE_VBUFFER
    /* The V-buffer (issue 14) integrates the cell scheme's segments in cell order: its frame must
     * be the cell ray caster's byte for byte, whole or in bands (every third scene: bands of a
     * random height). Not hashed: the campaign's image hash stays the ray caster's. */
    if (cfg->method == QVR_METHOD_EMISSION_ABSORPTION && cfg->integration == QVR_INTEGRATE_CELL && !cfg->shade &&
        !cfg->scatter && !cfg->tf2d && cfg->refine_tol == 0) {
        qvr_render_config v_vb = *cfg, v_twin = *cfg;
        v_vb.method = QVR_METHOD_VBUFFER;
        v_vb.step = v_twin.step = QVR_Q16_ONE;            /* the V-buffer has no step */
        v_vb.vbuffer_rows = (s->seed % 3) == 0 ? 1u + (uint32_t)(s->seed / 3 % H) : 0u;
        uint16_t *i_vb = render(&c, &v_vb, "vbuffer", NULL, NULL);
        uint16_t *i_twin = cfg->step == QVR_Q16_ONE ? img : render(&c, &v_twin, "cell step 1", NULL, NULL);
        const size_t bytes = (size_t)np * qvr_pixel_bytes(cfg->format);
        if (i_vb && i_twin) t->vbuffer_scenes++;
        if (i_vb && i_twin && memcmp(i_vb, i_twin, bytes) != 0) {
            size_t k = 0;
            while (((const uint8_t *)i_vb)[k] == ((const uint8_t *)i_twin)[k]) k++;
            const size_t px = k / qvr_pixel_bytes(cfg->format);
            violation(&c, INV_VBUFFER, "pixel (%zu,%zu): the V-buffer's frame (bands of %u rows) differs from the "
                      "cell ray caster's", px % W, px / W, v_vb.vbuffer_rows);
        }
        if (i_twin != img) free(i_twin);
        free(i_vb);
    }
#endif
    bool do_formats = (s->seed % 4) == 0;
    if (do_formats) check_formats(&c, img, &hash);
    t->image_hash += hash;   /* order-independent over scenes (workers split them) */
    if (st_main.blocks_leapt) t->leap_scenes++;

    if (o->hash_only) goto done;

    /* stats */
    if (st_main.rays_cast > np || (uint64_t)st_main.rays_cast + st_main.pixels_skipped > np)
        violation(&c, INV_STATS, "rays_cast %u + pixels_skipped %u > %u pixels", st_main.rays_cast,
                  st_main.pixels_skipped, np);
    if (!cfg->leap && st_main.blocks_leapt)
        violation(&c, INV_STATS, "leap off but blocks_leapt = %llu", (unsigned long long)st_main.blocks_leapt);
    if (st_f2b.rays_terminated_early || st_b2f.rays_terminated_early)
        violation(&c, INV_STATS, "ert = 1 or b2f but rays_terminated_early = %u / %u",
                  st_f2b.rays_terminated_early, st_b2f.rays_terminated_early);

    stress_bounds b;
    bool need_bounds = true;
    if (need_bounds) stress_bounds_init(&b, s);
    double *ref = NULL;
    if (o->with_reference) {
        ref = malloc(sizeof(double) * 4 * np);
        ref_options ro = {o->ref_tolerance, 0, 0};
        double t0 = now_s();
        qvr_status rs = ref_render(&s->vol, s->tf, s->tf_n, &s->cam, cfg, ref, &ro);
        t->ref_seconds += now_s() - t0;
        if (rs != QVR_OK) {
            violation(&c, INV_REF_STATUS, "reference returned %d (%s)", (int)rs, qvr_status_str(rs));
            free(ref);
            ref = NULL;
        }
    }
    double tau_sab = cfg->sabella_tau / 65536.0;
    qvr_ray *crays = malloc(sizeof(qvr_ray) * np);
    bool *cok = calloc(np, sizeof(bool));
    bool have_crays = core_rays(s, crays, cok);
    double sigma_const = 0, col_const[3] = {0, 0, 0}, alpha_const = 0;
    if (s->constant_box) {
        double f0 = stress_voxel(&s->vol, 0, 0, 0);
        sigma_const = stress_sigma_at(s, f0);
        alpha_const = stress_tf_channel(s, f0, 3);
        for (int ch = 0; ch < 3; ch++) col_const[ch] = stress_tf_channel(s, f0, ch);
    }

    /* The length of every step enters its optical depth: the uniform scheme's ds = step/unit
     * (UQ16.16) and the cell scheme's k (UQ16.16 unit distances per index length) must be
     * precise to 2^-8 relative, or every sample is off by that much (up to 2^-8/e = 94 LSB16,
     * 0.37 LSB8, whatever the ray length; ds = 0 renders nothing at all). */
    if (cfg->method != QVR_METHOD_MIP && cfg->integration == QVR_INTEGRATE_UNIFORM && b.ds_rel_err > 1.0 / 256) {
        uint32_t unit = cfg->unit_distance ? (uint32_t)cfg->unit_distance : 65536u;
        violation(&c, INV_PRECISION, "ds = step/unit = %u/%u in UQ32.32 = %llu raw: relative error %.3g",
                  (unsigned)cfg->step, unit, (unsigned long long)(((uint64_t)(uint32_t)cfg->step << 32) / unit),
                  b.ds_rel_err);
    }
    bool k_reported = false;
    for (uint32_t p = 0; p < np; p++) {
        uint32_t px = p % W, py = p / W;
        const uint16_t *q = img + 4 * p;
        stress_ray ray;
        stress_pixel_ray(&s->vol, &s->cam, cfg, px, py, &ray);
        stress_tol tol = stress_pixel_tolerance(s, &b, &ray);
        double ara = lsb16(tol.arith_a), arc = lsb16(tol.arith_c);
        double ar16 = fmax(ara, arc);

        /* range: premultiplied colour <= alpha (EA, MIP), exactly: the core keeps C <= 1 - T in
         * UQ1.31 by construction (qvr_raycast.c: w = T alpha floored, C += w c with c <= 1; b2f:
         * floored products of C <= A) and the output rounding is monotone.
         * Sabella: grey = round(65535 min(1, A31/tau)); from the rounded alpha it is within
         * 0.5 + 0.5/tau LSB16 (+0.5 for the floor of the division). */
        if (cfg->method != QVR_METHOD_SABELLA) {
            for (int ch = 0; ch < 3; ch++)
                if (q[ch] > q[3]) {
                    violation(&c, INV_RANGE_PREMUL, "pixel (%u,%u) ch %d = %u > alpha %u", px, py, ch, q[ch], q[3]);
                    break;
                }
            if (s->tf_kind == TF_ZERO && (q[0] | q[1] | q[2] | q[3]))
                violation(&c, INV_ZERO_TF, "pixel (%u,%u) = %u %u %u %u with an all-zero opacity TF",
                          px, py, q[0], q[1], q[2], q[3]);
        } else {
            if (q[0] != q[1] || q[1] != q[2])
                violation(&c, INV_SABELLA_GREY, "pixel (%u,%u) not grey: %u %u %u", px, py, q[0], q[1], q[2]);
            double want = fmin(1.0, q[3] / 65535.0 / tau_sab) * 65535.0;
            double tl = 1.0 + 0.5 / tau_sab;
            if (fabs(q[0] - want) > tl)
                violation(&c, INV_SABELLA_GREY, "pixel (%u,%u) grey %u, min(1, alpha/tau) = %.2f (tol %.2f LSB16)",
                          px, py, q[0], want, tl);
        }
        if (!k_reported && cfg->method != QVR_METHOD_MIP && cfg->integration == QVR_INTEGRATE_CELL &&
            have_crays && cok[p] && crays[p].k.m < 256) {
            violation(&c, INV_PRECISION, "pixel (%u,%u): k = %u * 2^-%d (unit distances per index length): relative error up to %.3g",
                      px, py, crays[p].k.m, (int)crays[p].k.e, 1.0 / fmax(1.0, crays[p].k.m));
            k_reported = true;
        }
        /* the core's ray against the exact one: entry p_in and end p_in + t_len dir within 1/256
         * voxel of the exact entry and exit, where the ray is well conditioned (its chord moves
         * by less than 1/1024 voxel under the core's position error, stress_pixel_ray) */
        if (have_crays && ray.len_ud > 0) {
            double dl_idx = ray.dlen_ud / ray.ud_per_index;
            if (!cok[p] && dl_idx < 1.0 / 1024 && ray.len_ud / ray.ud_per_index > 1.0 / 1024)
                violation(&c, INV_RAY_ENDS, "pixel (%u,%u): the core casts no ray, the exact one has a chord of %.6g voxel",
                          px, py, ray.len_ud / ray.ud_per_index);
            if (cok[p] && dl_idx < 1.0 / 1024) {
                const qvr_ray *cr = &crays[p];
                double ein = 0, eout = 0;
                for (int a = 0; a < 3; a++) {
                    double pin = cr->p_in[a] / 65536.0, d = cr->dir[a] / 1073741824.0;
                    double pout = pin + (cr->t_len / 65536.0) * d;
                    double xin = ray.o[a] + ray.t0 * ray.d[a], xout = ray.o[a] + ray.t1 * ray.d[a];
                    ein = fmax(ein, fabs(pin - xin));
                    eout = fmax(eout, fabs(pout - xout));
                }
                /* allowance for far cameras: the camera's fixed-point formats (Q2.30 basis
                 * from 3-LSB sin/cos, G_a = R/s_a, IX = Q40.24 origins) place the ray to about
                 * 2^-25.5 of the eye's distance (measured worst case); allowed: 2^-24 of the
                 * index-space distance from the ray's origin to its entry, on top of 1/256 */
                double dR = fabs(ray.t0);
                double lim = 1.0 / 256 + dR / 16777216.0;
                if (ein > lim || eout > lim)
                    violation(&c, INV_RAY_ENDS, "pixel (%u,%u): core ray entry %.3g / end %.3g voxel from the exact ones (limit %.3g, origin %.4g voxels away) "
                              "(core p_in %d,%d,%d dir %d,%d,%d t_len %d; exact entry %.5f,%.5f,%.5f exit %.5f,%.5f,%.5f)",
                              px, py, ein, eout, lim, dR, cr->p_in[0], cr->p_in[1], cr->p_in[2], cr->dir[0], cr->dir[1],
                              cr->dir[2], cr->t_len, ray.o[0] + ray.t0 * ray.d[0], ray.o[1] + ray.t0 * ray.d[1],
                              ray.o[2] + ray.t0 * ray.d[2], ray.o[0] + ray.t1 * ray.d[0],
                              ray.o[1] + ray.t1 * ray.d[1], ray.o[2] + ray.t1 * ray.d[2]);
            }
        }
        /* a ray that misses the domain (with margin) gives exactly nothing */
        if (ray.len_ud == 0 && ray.dlen_ud == 0 && (q[0] | q[1] | q[2] | q[3]))
            violation(&c, INV_MISS_EMPTY, "pixel (%u,%u) misses the domain but = %u %u %u %u", px, py,
                      q[0], q[1], q[2], q[3]);

        /* closed form: constant extinction along the chord */
        if (s->constant_box) {
            double want[4];
            double L = ray.len_ud;
            if (cfg->method == QVR_METHOD_MIP) {
                double a = L > 0 ? alpha_const : 0;
                for (int ch = 0; ch < 3; ch++) want[ch] = col_const[ch] * a;
                want[3] = a;
            } else {
                double A = -expm1(-sigma_const * L);
                want[3] = A;
                for (int ch = 0; ch < 3; ch++)
                    want[ch] = cfg->method == QVR_METHOD_SABELLA ? fmin(1.0, A / tau_sab) : col_const[ch] * A;
            }
            /* tolerance: arithmetic + the table's resampling at this one value + geometry */
            /* tolerance: arithmetic + the table at this one value + the chord's sensitivity
             * (no discretisation: the integrand is constant along the chord) */
            double ka = 1.0, kc = cfg->method == QVR_METHOD_SABELLA ? 1.0 / tau_sab : 4.0;
            double dt = L * (b.table_sigma_err + b.alpha_lerp_err) + b.sigma_max * ray.dlen_ud;
            double tla, tlc;
            if (cfg->method == QVR_METHOD_MIP) {
                double g = (ray.dlen_ud >= 0.5 * L && ray.dlen_ud > 0) ? 1 : 0;
                tla = tol.arith_a + fmin(1.0, b.table_alp_err + g);
                tlc = tol.arith_c + fmin(1.0, b.table_col_err + g);
            } else {
                tla = tol.arith_a + fmin(1.0, ka * dt);
                tlc = tol.arith_c + fmin(1.0, kc * dt + (cfg->method == QVR_METHOD_SABELLA ? 0 : b.table_col_err));
            }
            double resid = (cfg->order == QVR_ORDER_FRONT_TO_BACK || cfg->method == QVR_METHOD_MIP) && cfg->ert < 65536
                         ? (65536 - cfg->ert) / 65536.0 : 0.0;
            if (cfg->method == QVR_METHOD_SABELLA) resid /= fmin(1.0, tau_sab);
            tla += 0.5 / 65535 + resid;
            tlc += 0.5 / 65535 + resid;
            for (int ch = 0; ch < 4; ch++) {
                double tl = ch == 3 ? tla : tlc;
                double e = fabs(q[ch] / 65535.0 - want[ch]);
                if (e > tl) {
                    violation(&c, INV_CLOSED_FORM, "pixel (%u,%u) ch %d: got %u, closed form %.2f, |err| %.2f > tol %.2f LSB16 "
                              "(chord %.6g ud, dchord %.3g, sigma %.6g)", px, py, ch, q[ch], want[ch] * 65535,
                              e * 65535, tl * 65535, L, ray.dlen_ud, sigma_const);
                    break;
                }
                if (ref && fabs(ref[4 * p + ch] - want[ch]) > 4 * o->ref_tolerance + 1e-9 + (ray.dlen_ud > 0 ? 1 : 0)) {
                    violation(&c, INV_REF_CLOSED_FORM, "pixel (%u,%u) ch %d: reference %.6f, closed form %.6f",
                              px, py, ch, ref[4 * p + ch], want[ch]);
                    break;
                }
            }
        }

        if (ref) {
            /* + the reference's own stated accuracy (its tolerance, twice for safety) */
            /* + the final rounding (0.5 LSB16) + the reference's own stated accuracy, twice */
            /* early termination (f2b, ert < 1) neglects at most 1 - ert of light and opacity */
            double resid = (cfg->order == QVR_ORDER_FRONT_TO_BACK || cfg->method == QVR_METHOD_MIP) && cfg->ert < 65536
                         ? (65536 - cfg->ert) / 65536.0 : 0.0;
            if (cfg->method == QVR_METHOD_SABELLA) resid /= fmin(1.0, tau_sab);
            double tla = tol.total_a + resid + 0.5 / 65535 + 2 * o->ref_tolerance;
            double tlc = tol.total_c + resid + 0.5 / 65535 + 2 * o->ref_tolerance;
            double tl = fmax(tla, tlc);
            if (tla < 1 || tlc < 1) {
                t->ref_checked_pixels++;
                t->checked_by_tf[s->tf_kind]++;
                if (tla < 257.0 / 65535) t->tight_by_tf[s->tf_kind]++;
                for (int ch = 0; ch < 4; ch++) {
                    tl = ch == 3 ? tla : tlc;
                    if (tl >= 1) continue;
                    double e = fabs(q[ch] / 65535.0 - ref[4 * p + ch]);
                    if (e / tl > t->max_err_over_tol) t->max_err_over_tol = e / tl;
                    if (e > tl) {
                        violation(&c, INV_REFERENCE, "pixel (%u,%u) ch %d: core %u, reference %.2f, |err| %.2f > tol %.2f LSB16 "
                                  "(arith %.2f disc %.2f table %.2f geom %.2f; chord %.4g ud, %.4g cells)",
                                  px, py, ch, q[ch], ref[4 * p + ch] * 65535, e * 65535, tl * 65535,
                                  (ch == 3 ? tol.arith_a : tol.arith_c) * 65535, tol.disc * 65535, tol.table * 65535, tol.geom * 65535,
                                  ray.len_ud, ray.cells);
                        break;
                    }
                }
            } else {
                t->ref_vacuous_pixels++;
                t->vacuous_by_tf[s->tf_kind]++;
            }
            if (o->verbose)
                printf("  px(%2u,%2u) core %5u %5u %5u %5u  ref %8.1f %8.1f %8.1f %8.1f  tol %.1f (a %.1f d %.1f t %.1f g %.1f) chord %.4g\n",
                       px, py, q[0], q[1], q[2], q[3], ref[4 * p] * 65535, ref[4 * p + 1] * 65535,
                       ref[4 * p + 2] * 65535, ref[4 * p + 3] * 65535, tl * 65535, ar16,
                       tol.disc * 65535, tol.table * 65535, tol.geom * 65535, ray.len_ud);
        }

        /* strip height: byte-identical (and, since the variant's working memory was poisoned
         * with another byte, no uninitialised memory read) */
        if (i_strip && memcmp(i_strip + 4 * p, q, 8) != 0)
            violation(&c, INV_STRIPS, "pixel (%u,%u) differs with strip_rows %u vs %u: %u %u %u %u vs %u %u %u %u",
                      px, py, v_strip.strip_rows, cfg->strip_rows, i_strip[4 * p], i_strip[4 * p + 1],
                      i_strip[4 * p + 2], i_strip[4 * p + 3], q[0], q[1], q[2], q[3]);
        /* f2b vs b2f: the back-to-front walk starts its uniform samples at the exit point, so
         * they sit elsewhere than the front-to-back ones: each image is within arith + disc +
         * table of the exact integral (the chord is the same one), so they are within twice that
         * of each other (+1 for the two output roundings) */
        double ord_tol = 2 * lsb16(fmax(tol.total_a, tol.total_c)) + 1;
        if (i_f2b && i_b2f) {
            int d = pixel_diff(i_f2b + 4 * p, i_b2f + 4 * p);
            if (d > ord_tol)
                violation(&c, INV_ORDER, "pixel (%u,%u): f2b %u %u %u %u vs b2f %u %u %u %u (%d > %.1f LSB16)",
                          px, py, i_f2b[4 * p], i_f2b[4 * p + 1], i_f2b[4 * p + 2], i_f2b[4 * p + 3],
                          i_b2f[4 * p], i_b2f[4 * p + 1], i_b2f[4 * p + 2], i_b2f[4 * p + 3], d, ord_tol);
        }
        /* leaping skips only blocks whose opacity is 0 everywhere, and the core re-synchronises
         * its samples to exactly the positions stepping reaches (qvr_raycast.c, qvr_blocks.c:
         * "exactly the same result as walking it"): identical images required */
        if (i_f2b && i_leap) {
            int d = pixel_diff(i_f2b + 4 * p, i_leap + 4 * p);
            if (d > 0)
                violation(&c, INV_LEAP, "pixel (%u,%u): leap=%d %u %u %u %u vs leap=%d %u %u %u %u (%d > %.1f LSB16)",
                          px, py, (int)cfg->leap, i_f2b[4 * p], i_f2b[4 * p + 1], i_f2b[4 * p + 2],
                          i_f2b[4 * p + 3], (int)!cfg->leap, i_leap[4 * p], i_leap[4 * p + 1],
                          i_leap[4 * p + 2], i_leap[4 * p + 3], d, 0.0);
        }
        /* early termination at threshold E neglects at most the remaining transmittance 1 - E of
         * light, in alpha and in colour; and stopping early can only lower alpha (transmittance
         * never rises along the ray) */
        if (i_f2b && cfg->order == QVR_ORDER_FRONT_TO_BACK && cfg->ert < 65536) {
            const uint16_t *f = i_f2b + 4 * p;
            double resid = (65536 - cfg->ert) / 65536.0 * 65535.0;
            int d = pixel_diff(f, q);
            if (d > resid + 2 * ar16 + 1)
                violation(&c, INV_ERT, "pixel (%u,%u): ert %u gives %u %u %u %u, no ert %u %u %u %u (%d > %.1f LSB16)",
                          px, py, cfg->ert, q[0], q[1], q[2], q[3], f[0], f[1], f[2], f[3], d,
                          resid + 2 * ar16 + 1);
            if (q[3] > f[3] + 2 * ar16 + 1)
                violation(&c, INV_ERT_MONOTONE, "pixel (%u,%u): alpha with ert %u = %u > alpha without %u",
                          px, py, cfg->ert, q[3], f[3]);
            double thr = cfg->ert / 65536.0 * 65535.0;
            if (f[3] >= thr + 2 * ar16 + 1 && q[3] + 2 * ar16 + 1 < thr)
                violation(&c, INV_ERT_MONOTONE, "pixel (%u,%u): full alpha %u >= threshold %.0f but the ert ray stopped at %u",
                          px, py, f[3], thr, q[3]);
        }
    }
    free(ref);
    free(crays);
    free(cok);
    if (need_bounds) stress_bounds_free(&b);
done:
    free(img); free(i_strip); free(i_f2b); free(i_b2f); free(i_leap);
    t->violations += c.violations;
    return c.violations;
}
