/*
 * test_sabella.c - Sabella's per-ray quantities (M, D, C, S, I), the quantity records
 * (QVR_PIXEL_SABELLA_Q) and the HSV colour mapping (issue 13), through the public API, against
 * the double-precision yardstick host-sim/ref/sabella_ref.c and closed forms:
 *   a. records: the core's records of blobs (u8), blobs16 (u16), ml41 and brainsmall (when
 *      present), uniform steps 1 and 0.25, cell, pre-integration (step 1), and gamma = 2 on
 *      uniform 0.25 and cell, front to back and back to front, orthographic and perspective,
 *      against ref_sabella_quantities, each pixel against a bound derived from the field along
 *      its ray (below). Max and RMS error per quantity in record LSB: the lines starting
 *      "fig a". On the way front to back against back to front (test_a_orders): M, D, S, C
 *      identical for the uniform walk and pre-integration (integer sums of the same samples),
 *      within the moved segment ends' bound for the cell scheme (its backward walk is a DDA of
 *      its own), I within its UQ1.31 rounding.
 *   b. closed forms: an isotropic Gaussian blob on a u16 grid, a ray through its centre.
 *   c. HSV -> RGB of qvr_sabella_remap against ref_sabella_map / ref_hsv_to_rgb ("fig c").
 *   d. re-map equals render, byte for byte (MDI, MCI, default and custom mappings, every
 *      format, dither, a background), also over row ranges, strips and re-mapped slices.
 *   e. early termination: M, D, S, C untouched without sabella_stop_all; with it, the STOPPED
 *      flag on the terminated rays and the other rays untouched ("fig e").
 *   f. argument checks: qvr_sabella_mapping_check and qvr_init's refusals.
 * Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
 *
 * THE BOUNDS of (a). The quantities are each scheme's discretisation of the continuous field
 * (qvr.h); per ray the reference gives the exact values and the field's profile rho(t) (sampled
 * every 1/16 of the smallest spacing), from which:
 *   V1 = the total variation of rho' along the ray (per unit distance, the jumps at the cell
 *        faces included), V2 = that of (t rho)' (t in unit distances).
 *   S: the midpoint rule's error on a step of length h is int (rho(x) - rho(m)) dx, and
 *      |rho(x) - rho(m) - rho'(m)(x - m)| <= V_step |x - m|, so |E| <= h^2/4 V1 over the ray;
 *      the trapezoid rule (rho linear between points: pre-integration, the cell scheme) has
 *      |E| <= h^2 V1 by the same argument (its two terms each <= V h^2/2). The cell scheme's h
 *      is the longest cell segment, the cell diagonal. Plus the core's fixed point (EPS_* below).
 *   C: the first moment has the same bounds with V2; C = moment / S then moves by at most
 *      (|d moment| + C |d S|) / S (checked where S >= 1e-3 unit distances, where C means
 *      something).
 *   I: tau I = 1 - T and |d(1 - T)| <= T |d tau_opt| <= tau |d S| (gamma = 1); gamma = 2: the
 *      same rules on rho^2 (V3 = the total variation of (rho^2)').
 *   The core's own fixed point adds: each sample's error (sample_eps: the UQ0.11 fractions), over
 *   the chord; the short last interval's weight, rounded to h/256 (h/512 times its rho); the
 *   rounding of the ray's entry and exit to Q16.16 index coordinates (clip_u: what it does to
 *   the chord, times rho there); the records' rounding.
 *   M: the scheme's points lie within w = h/2 of any t (a midpoint sample within h/2 of every
 *      point of its step; segment ends within half a segment), so the core's peak is at least
 *      the field's minimum within w of the true peak's t, and at most the true peak.
 *   D: ill-conditioned where the peak is flat; checked instead by the reference field at the
 *      core's D, which must lie within the same bound of the true peak.
 */
#include "test_render_util.h"
#include "test_volumes.h"

#include <math.h>

#include "ref/reference.h"
#include "ref/sabella_ref.h"

#define Q16(x) ((qvr_q16)llround((x) * 65536.0))
/* The core's fixed point beyond the discretisation and the sample error (sample_eps), in the
 * quantities' own units: M: 1 LSB of UQ0.16, the record's half LSB plus the Q.11 value's own
 * conversion to it; S per step: the step's weight times rho rounded to 2^-16 (twice, to be
 * safe) plus the record's half LSB. */
#define EPS_M (1.0 / 65535.0)
#define EPS_S_PER_STEP (2.0 / 65536.0)
/* The reference's tolerance on tau I = 1 - T (its only non-exact quantity). */
#define REF_TOL 1e-9
/* tau of the frame comparisons: 1/16, so the rays' tau S stays around 1 (tau I neither 0 nor
 * saturated; ml41's chords carry S up to ~40). */
#define TAU_RAW 4096

/* ---- scenes -------------------------------------------------------------------------------- */

typedef struct {
    qvr_volume vol;
    void *store;
    const char *name;
} sscene;

static void scene_demo(sscene *s, const char *demo)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_demo(demo, &s->vol);
    s->name = demo;
}

/* brainsmall; false when absent (test_volume_brainsmall). */
static bool scene_brainsmall(sscene *s)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_brainsmall(&s->vol);
    s->name = "brainsmall";
    return s->store != NULL;
}

static qvr_camera mkcam(qvr_projection p, double az, double el)
{
    qvr_camera c = qvr_camera_default();
    c.projection = p;
    c.azimuth_deg = Q16(az);
    c.elevation_deg = Q16(el);
    return c;
}

static qvr_render_config sab_cfg(uint32_t w, uint32_t h)
{
    qvr_render_config c = qvr_config_default(w, h);
    c.method = QVR_METHOD_SABELLA;
    c.format = QVR_PIXEL_SABELLA_Q;
    c.sabella_tau = TAU_RAW;
    c.ert = 65536;
    return c;
}

/* The core's frame (the TF is not read by Sabella; one point satisfies qvr_set_tf). */
static const qvr_tf_point tf_dummy[1] = {{0, 0, 0, 0, 0}};

static qvr_status core_frame(const qvr_volume *vol, const qvr_render_config *cfg, const qvr_camera *cam,
                             void **out)
{
    return test_render(vol, tf_dummy, 1, cam, cfg, out, NULL);
}

static qvr_sabella_q *core_records(const qvr_volume *vol, const qvr_render_config *cfg, const qvr_camera *cam,
                                   const char *what)
{
    void *img = NULL;
    assert_int_equal(qvr_pixel_bytes(QVR_PIXEL_SABELLA_Q), sizeof(qvr_sabella_q));
    qvr_status st = core_frame(vol, cfg, cam, &img);
    if (st != QVR_OK) fail_msg("core %s: %s", what, qvr_status_str(st));
    return img;
}

static double smin_world(const qvr_volume *v)
{
    return fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0;
}
static double smax_world(const qvr_volume *v)
{
    return fmax(v->spacing[0], fmax(v->spacing[1], v->spacing[2])) / 65536.0;
}

/* ---- (a) records against the reference ------------------------------------------------------ */

/* The most the core's trilinear sample of rho can differ from the field at the exact point:
 * the core truncates each axis' fraction to UQ0.11 (the point moves by less than 2^-11 of a
 * voxel per axis, towards the cell's corner), and the trilinear field's partial derivative
 * along an axis never exceeds the largest difference of neighbouring voxels along it; its three
 * lerps each truncate the Q.11 value by less than 2^-11 of a voxel unit. So
 * |d rho| < 2^-11 (sum_a max |dv_a| + 3) / f_max. */
static double sample_eps(const qvr_volume *v)
{
    const uint8_t *v8 = v->type == QVR_VOXEL_U8 ? v->voxels : NULL;
    const uint16_t *v16 = v->type == QVR_VOXEL_U16 ? v->voxels : NULL;
    size_t st[3] = {1, v->nx, (size_t)v->nx * v->ny}, n = st[2] * v->nz;
    uint32_t dims[3] = {v->nx, v->ny, v->nz};
    double g = 0.0;
    for (int a = 0; a < 3; a++) {
        double m = 0.0;
        for (size_t i = 0; i < n; i++) {
            size_t coord = (i / st[a]) % dims[a];
            if (coord + 1 >= dims[a]) continue;
            double x = v8 ? v8[i] : v16[i], y = v8 ? v8[i + st[a]] : v16[i + st[a]];
            m = fmax(m, fabs(y - x));
        }
        g += m;
    }
    return (g + 3.0) / 2048.0 / (v8 ? 255.0 : 65535.0);
}

/* Per pixel: the reference and the bounds' ingredients (the field's profile). */
#define NWIN 3
typedef struct {
    ref_sabella_q q;
    double v1, v2, v3;    /* total variations of rho', (t rho)' and (rho^2)', unit distances */
    double i_g2;          /* the reference's I for gamma = 2 */
    double slope;         /* max |rho'| along the ray, per unit distance */
    double chord_u;       /* chord, unit distances */
    double minwin[NWIN];  /* min of rho within win_u[w] of the true peak's t */
    double clip_u;        /* how far the core's rounded entry and exit may move along the ray */
    bool hit;
} pix_ref;

typedef struct {
    const char *label;
    qvr_integration integ;
    double step;  /* smallest spacings */
    int win;      /* index into the windows */
    double rule;  /* c of |E| <= c h^2 V */
    double gamma; /* Sabella's gamma: 1, or 2 (then I is checked against V3) */
} scheme;

static void profile_refs(const sscene *s, const qvr_camera *cam, const qvr_render_config *cfg, const double *win_u,
                         pix_ref *pr)
{
    size_t npix = (size_t)cfg->width * cfg->height;
    ref_sabella_q *q = calloc(npix, sizeof *q);
    assert_non_null(q);
    qvr_status st = ref_sabella_quantities(&s->vol, cam, cfg, REF_TOL, q);
    if (st != QVR_OK) fail_msg("reference %s: %s", s->name, qvr_status_str(st));
    double unit = smin_world(&s->vol), dt = unit / 16.0, dt_u = dt / unit;
    size_t cap = (size_t)(4.0 * vol_radius(&s->vol) / dt) + 8;
    double *rho = malloc(cap * sizeof *rho);
    assert_non_null(rho);
    ref_camera k;
    ref_camera_setup(&s->vol, cam, cfg, &k);
    for (uint32_t py = 0; py < cfg->height; py++)
        for (uint32_t px = 0; px < cfg->width; px++) {
            pix_ref *p = &pr[(size_t)py * cfg->width + px];
            memset(p, 0, sizeof *p);
            p->q = q[(size_t)py * cfg->width + px];
            double chord;
            size_t n = ref_sabella_profile(&s->vol, cam, cfg, px, py, dt, cap, rho, &chord);
            p->hit = n > 0;
            p->chord_u = chord / unit;
            /* The core's chord: its ends are Q16.16 index lengths truncated, the entry point is
             * rounded to Q16.16 index coordinates and clamped onto the box, and its ray is offset
             * sideways from the double one (a Q.24 origin re-centred at up to ~4R); each moves an
             * end by about (its index-space error) / |e_a| for the axis a whose face the end lies
             * on (e the unit index-space direction). 2^-12 / min |e_a| bounds their sum: the
             * largest measured, on ml41's corner rays (chords of 0.05 voxel, min |e_a| ~ 0.26),
             * is 2.6e-4 index lengths, 0.27 of it. */
            {
                double o[3], d[3], e[3], len = 0.0, wl = 0.0, emin = 1.0;
                ref_camera_ray(&k, px, py, o, d);
                for (int a = 0; a < 3; a++) {
                    e[a] = d[a] / (s->vol.spacing[a] / 65536.0);
                    len += e[a] * e[a];
                    wl += d[a] * d[a];
                }
                for (int a = 0; a < 3; a++)
                    if (e[a] != 0.0) emin = fmin(emin, fabs(e[a]) / sqrt(len));
                p->clip_u = 0x1.0p-12 / emin * sqrt(wl) / sqrt(len) / unit;
            }
            double prev1 = 0.0, prev2 = 0.0, prev3 = 0.0;
            for (size_t i = 0; i + 1 < n; i++) {
                double t0 = (double)i * dt_u, t1 = t0 + dt_u;
                double s1 = (rho[i + 1] - rho[i]) / dt_u;
                double s2 = (t1 * rho[i + 1] - t0 * rho[i]) / dt_u;
                double s3 = (rho[i + 1] * rho[i + 1] - rho[i] * rho[i]) / dt_u;
                if (i > 0) {
                    p->v1 += fabs(s1 - prev1);
                    p->v2 += fabs(s2 - prev2);
                    p->v3 += fabs(s3 - prev3);
                }
                p->slope = fmax(p->slope, fabs(s1));
                prev1 = s1, prev2 = s2, prev3 = s3;
            }
            double dpk = p->q.d * 2.0 * vol_radius(&s->vol) / unit; /* peak t, unit distances */
            for (int w = 0; w < NWIN; w++) {
                double m = p->q.m;
                for (size_t i = 0; i < n; i++)
                    if (fabs((double)i * dt_u - dpk) <= win_u[w] + dt_u) m = fmin(m, rho[i]);
                /* and the window's ends (clamped to the chord), which the profile's grid may miss */
                for (int e = -1; e <= 1; e += 2) {
                    double t = fmin(fmax(dpk + e * win_u[w], 0.0), p->chord_u), v;
                    if (n && ref_sabella_rho_at(&s->vol, cam, cfg, px, py, t * unit / (2.0 * vol_radius(&s->vol)), &v))
                        m = fmin(m, v);
                }
                p->minwin[w] = m;
            }
        }
    /* I for gamma = 2 */
    qvr_render_config c2 = *cfg;
    c2.sabella_gamma = 2 * 65536;
    st = ref_sabella_quantities(&s->vol, cam, &c2, REF_TOL, q);
    if (st != QVR_OK) fail_msg("reference %s gamma 2: %s", s->name, qvr_status_str(st));
    for (size_t p = 0; p < npix; p++) pr[p].i_g2 = q[p].i;
    free(rho);
    free(q);
}

typedef struct {
    double max, sum2;
    size_t n;
} errstat;
static void es_add(errstat *e, double x)
{
    e->max = fmax(e->max, fabs(x));
    e->sum2 += x * x;
    e->n++;
}
static double es_rms(const errstat *e) { return e->n ? sqrt(e->sum2 / (double)e->n) : 0.0; }

/* test_a_records' count of front-to-back / back-to-front cases that differ, asserted by
 * test_a_orders (a separate test, so that the accuracy result and the order result each
 * show); -1 until test_a_records has run. */
static int g_order_violations = -1;

static void test_a_records(void **state)
{
    (void)state;
    sscene scenes[4];
    int ns = 0;
    scene_demo(&scenes[ns++], "blobs");
    scene_demo(&scenes[ns++], "blobs16");
    scene_demo(&scenes[ns++], "ml41");
    if (scene_brainsmall(&scenes[ns])) ns++;
    const scheme schemes[] = {
        {"uni 1", QVR_INTEGRATE_UNIFORM, 1.0, 0, 0.25, 1.0},
        {"uni 0.25", QVR_INTEGRATE_UNIFORM, 0.25, 1, 0.25, 1.0},
        {"cell", QVR_INTEGRATE_CELL, 1.0, 2, 1.0, 1.0},
        {"preint 1", QVR_INTEGRATE_PREINT, 1.0, 0, 1.0, 1.0},
        {"u.25 g2", QVR_INTEGRATE_UNIFORM, 0.25, 1, 0.25, 2.0},
        {"cell g2", QVR_INTEGRATE_CELL, 1.0, 2, 1.0, 2.0},
    };
    const uint32_t W = 40, H = 40;
    int violations = 0, order_violations = 0, b2f_cases = 0, b2f_same = 0;
    double b2f_a_max = 0.0;
    printf("fig a  max and RMS error per quantity in record LSB (M: 1/65535; D-check: M - rho(core D), 1/65535; S: "
           "2^-16 unit distances; C: 2^-16 of 2R; I: tau I in 2^-16); worst = largest error/bound; b2f shown "
           "where it differs from f2b\n");
    printf("fig a  %-10s %-5s %-8s %-3s | %-13s | %-9s | %-13s | %-13s | %-13s | %s\n", "scene", "proj", "scheme",
           "ord", "M max/rms", "D-check", "S max/rms", "C max/rms", "I(a16)max/rms", "worst/bound");
    for (int si = 0; si < ns; si++) {
        sscene *s = &scenes[si];
        double unit = smin_world(&s->vol);
        double cell_u = sqrt(3.0) * smax_world(&s->vol) / unit;
        double win_u[NWIN] = {0.5, 0.125, 0.5 * cell_u};
        double two_r_u = 2.0 * vol_radius(&s->vol) / unit;
        double eps_f = sample_eps(&s->vol);
        for (int proj = 0; proj < 2; proj++) {
            qvr_camera cam = proj ? mkcam(QVR_PERSPECTIVE, -35, 15) : mkcam(QVR_ORTHOGRAPHIC, 30, 20);
            qvr_render_config cfg = sab_cfg(W, H);
            pix_ref *pr = malloc((size_t)W * H * sizeof *pr);
            assert_non_null(pr);
            profile_refs(s, &cam, &cfg, win_u, pr);
            double tau = cfg.sabella_tau / 65536.0;
            for (size_t ci = 0; ci < sizeof schemes / sizeof schemes[0]; ci++) {
                const scheme *sc = &schemes[ci];
                qvr_sabella_q *rec[2];
                char stats[2][160];
                for (int ord = 0; ord < 2; ord++) {
                    cfg.integration = sc->integ;
                    cfg.sabella_gamma = Q16(sc->gamma);
                    cfg.step = Q16(sc->step);
                    cfg.order = ord ? QVR_ORDER_BACK_TO_FRONT : QVR_ORDER_FRONT_TO_BACK;
                    char what[96];
                    snprintf(what, sizeof what, "%s %s %s %s", s->name, proj ? "persp" : "ortho", sc->label,
                             ord ? "b2f" : "f2b");
                    rec[ord] = core_records(&s->vol, &cfg, &cam, what);
                    double h = sc->integ == QVR_INTEGRATE_CELL ? cell_u : sc->step;
                    errstat eM = {0}, eD = {0}, eS = {0}, eC = {0}, eI = {0};
                    int case_viol = 0;
                    double worst = 0.0; /* largest error / bound over the quantities */
                    const char *worst_q = "-";
                    for (uint32_t py = 0; py < H; py++)
                        for (uint32_t px = 0; px < W; px++) {
                            size_t p = (size_t)py * W + px;
                            const pix_ref *r = &pr[p];
                            const qvr_sabella_q *c = &rec[ord][p];
                            double steps = r->chord_u / h + 2.0;
                            double epsS = EPS_S_PER_STEP * steps + 0.5 / 65536.0;
                            /* the short last interval's weight is rounded to h/256 (uniform, pre-
                             * integration): at most h/512 times its rho (<= the peak) */
                            double tail = sc->integ == QVR_INTEGRATE_CELL ? 0.0 : sc->step / 512.0 * (r->q.m + eps_f);
                            double bS = sc->rule * h * h * r->v1 + r->chord_u * eps_f + epsS + tail +
                                        r->clip_u * (r->q.m + eps_f);
                            /* M */
                            double Mc = c->m / 65535.0;
                            double mlo = r->minwin[sc->win] - eps_f - EPS_M, mhi = r->q.m + eps_f + EPS_M;
                            double eMv = Mc - r->q.m;
                            es_add(&eM, eMv * 65535.0);
                            double gM = Mc < mlo ? (mlo - Mc) / (r->q.m - mlo) + 1.0
                                       : Mc > r->q.m ? (Mc - r->q.m) / (mhi - r->q.m) : fabs(eMv) / (r->q.m - mlo);
                            if (gM > worst) worst = gM, worst_q = "M";
                            if (Mc < mlo || Mc > mhi) {
                                if (case_viol++ < 3)
                                    printf("    VIOLATION %s px %u,%u: M core %.6f ref %.6f window min %.6f\n", what,
                                           px, py, Mc, r->q.m, r->minwin[sc->win]);
                            }
                            /* D, by the field there */
                            if (c->flags & QVR_SABELLA_Q_DENSITY) {
                                double rho_at;
                                double Dc = c->d / 65536.0;
                                /* the record's D is rounded to 2R/65536: the field moves by at most
                                 * the largest slope times half of that */
                                double slack = r->slope * 0.5 * two_r_u / 65536.0;
                                int ok = ref_sabella_rho_at(&s->vol, &cam, &cfg, px, py, Dc, &rho_at);
                                double dres = r->q.m - rho_at;
                                es_add(&eD, dres * 65535.0);
                                if (!ok || rho_at < mlo - slack || rho_at > mhi + slack) {
                                    if (case_viol++ < 3)
                                        printf("    VIOLATION %s px %u,%u: D core %.6f: field there %.6f, ref M "
                                               "%.6f at D %.6f, window min %.6f\n",
                                               what, px, py, Dc, rho_at, r->q.m, r->q.d, r->minwin[sc->win]);
                                }
                            }
                            /* S */
                            double Sc = c->s / 65536.0, dS = Sc - r->q.s;
                            es_add(&eS, dS * 65536.0);
                            if (bS > 0 && fabs(dS) / bS > worst) worst = fabs(dS) / bS, worst_q = "S";
                            if (fabs(dS) > bS && case_viol++ < 3)
                                printf("    VIOLATION %s px %u,%u: S core %.6f ref %.6f bound %.3g\n", what, px,
                                       py, Sc, r->q.s, bS);
                            /* C */
                            if (r->q.s >= 1e-3) {
                                double Cref_u = r->q.c * two_r_u;
                                double bMom = sc->rule * h * h * r->v2 + (epsS + tail) * r->chord_u +
                                              0.5 * r->chord_u * r->chord_u * eps_f;
                                double bC = (bMom + Cref_u * bS) / r->q.s / two_r_u + 1.0 / 65536.0;
                                double dC = c->c / 65536.0 - r->q.c;
                                es_add(&eC, dC * 65536.0);
                                if (fabs(dC) / bC > worst) worst = fabs(dC) / bC, worst_q = "C";
                                if (fabs(dC) > bC && case_viol++ < 3)
                                    printf("    VIOLATION %s px %u,%u: C core %.6f ref %.6f bound %.3g\n", what,
                                           px, py, c->c / 65536.0, r->q.c, bC);
                            }
                            /* I, as tau I = 1 - T */
                            double g2 = sc->gamma != 1.0;
                            double ac = c->a / 4294967296.0, aref = (g2 ? r->i_g2 : r->q.i) * tau, dA = ac - aref;
                            /* tau I moves by at most tau times the optical depth's error: gamma 1
                             * that of S; gamma 2 the same rule on rho^2 (V3), its samples' error
                             * 2 eps_f, and the extinction table's: linear between entries at most
                             * 1/255 apart, (1/255)^2 / 4 for rho^2, plus rho's rounding to 2^-16
                             * before the logarithm, twice (d rho^2 = 2 rho d rho) */
                            double bG = g2 ? sc->rule * h * h * r->v3 +
                                                 r->chord_u * (2.0 * eps_f + 0.25 / (255.0 * 255.0) + 0x1.0p-15) +
                                                 epsS + tail + r->clip_u * (r->q.m + eps_f)
                                           : bS;
                            double bA = tau * bG + REF_TOL + 1.0 / 65536.0;
                            es_add(&eI, dA * 65536.0);
                            if (fabs(dA) / bA > worst) worst = fabs(dA) / bA, worst_q = "I";
                            if (fabs(dA) > bA && case_viol++ < 3)
                                printf("    VIOLATION %s px %u,%u: tau I core %.8f ref %.8f bound %.3g\n", what,
                                       px, py, ac, aref, bA);
                        }
                    /* back to front prints only when its figures differ from front to back's */
                    snprintf(stats[ord], sizeof stats[ord],
                             "%6.1f %6.2f | %9.1f | %6.1f %6.2f | %6.1f %6.2f | %6.1f %6.2f | %.2f %s", eM.max,
                             es_rms(&eM), eD.max, eS.max, es_rms(&eS), eC.max, es_rms(&eC), eI.max, es_rms(&eI),
                             worst, worst_q);
                    if (ord == 0 || strcmp(stats[0], stats[1]) != 0)
                        printf("fig a  %-10s %-5s %-8s %-3s | %s\n", s->name, proj ? "persp" : "ortho", sc->label,
                               ord ? "b2f" : "f2b", stats[ord]);
                    if (case_viol) printf("    %d pixels out of their bounds in this case\n", case_viol);
                    violations += case_viol;
                }
                /* front to back against back to front. The uniform walk and pre-integration
                 * visit the same points in either order: M, D, S, C are the same integer sums,
                 * identical. The cell scheme's back-to-front walk is another DDA, started at the
                 * exit point (rounded to Q16.16 per axis and clamped): a line up to 2^-16 per
                 * axis off the forward walk's, whose crossing with a plane of a grazed axis
                 * moves along the ray by as much as the rounded entry and exit do (clip_u, the
                 * reference's bound of that) plus the evaluation positions' own 2^-16 per axis
                 * (times sqrt 3, rounded up to 2^-14 of the largest spacing), so every segment
                 * end may move by eps_u: M by slope eps_u; S by (the
                 * moved ends, at most 2 per segment, <= 3 segments per unit distance along any
                 * ray, + 2) eps_u times the peak, plus the chord times slope eps_u (the values
                 * at the moved ends); C by (chord dS + 2 S eps_u) / S. D is ill-conditioned
                 * where two ends hold almost the same peak value; each order's D passed the
                 * field check against the reference above, which is what D means. I differs by
                 * the two accumulations' rounding (and, cell, by the moved ends like S). */
                const bool cell_walk = sc->integ == QVR_INTEGRATE_CELL;
                const double eps_pos_u = 0x1.0p-14 * smax_world(&s->vol) / unit;
                size_t nd[5] = {0, 0, 0, 0, 0};
                double md[4] = {0, 0, 0, 0}, case_a = 0.0, cell_worst = 0.0;
                for (size_t p = 0; p < (size_t)W * H; p++) {
                    const qvr_sabella_q *f = &rec[0][p], *b = &rec[1][p];
                    const double fv[4] = {f->m, f->d, f->s, f->c}, bv[4] = {b->m, b->d, b->s, b->c};
                    if (cell_walk) {
                        const pix_ref *r = &pr[p];
                        const double eps_u = eps_pos_u + r->clip_u;
                        const double nseg = 3.0 * r->chord_u + 2.0;
                        const double bS_u = (2.0 * nseg + 2.0) * eps_u * r->q.m + r->chord_u * r->slope * eps_u;
                        const double bnd[4] = {(r->slope * eps_u + EPS_M) * 65535.0 + 1.0, INFINITY,
                                               bS_u * 65536.0 + 2.0,
                                               r->q.s >= 1e-3 ? (r->chord_u * bS_u + 2.0 * r->q.s * eps_u) / r->q.s /
                                                                        two_r_u * 65536.0 + 2.0
                                                              : INFINITY};
                        for (int k = 0; k < 4; k++) {
                            const double dv = fabs(fv[k] - bv[k]);
                            md[k] = fmax(md[k], dv);
                            if (isfinite(bnd[k])) cell_worst = fmax(cell_worst, dv / bnd[k]);
                            if (dv > bnd[k]) nd[k]++;
                        }
                        if ((f->flags & QVR_SABELLA_Q_DENSITY) != (b->flags & QVR_SABELLA_Q_DENSITY)) nd[4]++;
                        const double a_cell = tau * bS_u * 65536.0;
                        case_a = fmax(case_a, fabs((double)f->a - (double)b->a) / 65536.0 - a_cell);
                        continue;
                    }
                    for (int k = 0; k < 4; k++)
                        if (fv[k] != bv[k]) nd[k]++, md[k] = fmax(md[k], fabs(fv[k] - bv[k]));
                    if ((f->flags & QVR_SABELLA_Q_DENSITY) != (b->flags & QVR_SABELLA_Q_DENSITY)) nd[4]++;
                    case_a = fmax(case_a, fabs((double)f->a - (double)b->a) / 65536.0);
                }
                /* I: both orders compute in UQ1.31 (front to back T -= T alpha, back to front
                 * A = A (1 - alpha) + alpha), each step rounding twice by at most 2^-31, over at
                 * most 2R / h + 2 steps, plus the record's rounding: in LSB16 of tau I */
                double hh = sc->integ == QVR_INTEGRATE_CELL ? 1.0 / sqrt(3.0) : sc->step; /* cells: >= 1 per 1/sqrt3 */
                double a_bound = ((two_r_u / hh + 2.0) * 0x1.0p-30 + 0x1.0p-32) * 65536.0;
                b2f_cases++;
                if (case_a > a_bound) nd[4]++;
                if (cell_walk)
                    printf("fig a  %-10s %-5s %-8s f2b vs b2f (cell: two DDA walks): max |diff| M %.0f D %.0f S %.0f "
                           "C %.0f LSB, worst diff/bound %.2f\n",
                           s->name, proj ? "persp" : "ortho", sc->label, md[0], md[1], md[2], md[3], cell_worst);
                if (nd[0] + nd[1] + nd[2] + nd[3] + nd[4] == 0) b2f_same++, b2f_a_max = fmax(b2f_a_max, case_a);
                if (nd[0] + nd[1] + nd[2] + nd[3] + nd[4]) {
                    order_violations++;
                    printf("    VIOLATION f2b != b2f %s %s %s: pixels (max |diff| LSB) M %zu (%.0f) D %zu (%.0f) "
                           "S %zu (%.0f) C %zu (%.0f); density flag or tau I out of bound: %zu (tau I max %.2f "
                           "LSB16, bound %.3f)\n",
                           s->name, proj ? "persp" : "ortho", sc->label, nd[0], md[0], nd[1], md[1], nd[2], md[2],
                           nd[3], md[3], nd[4], case_a, a_bound);
                }
                free(rec[0]);
                free(rec[1]);
            }
            free(pr);
        }
        free(s->store);
    }
    printf("fig a  f2b vs b2f: %d of %d cases with M D S C identical (cell: within the moved ends' bound) and "
           "tau I within its bound (their max |diff| %.3f LSB16)\n",
           b2f_same, b2f_cases, b2f_a_max);
    g_order_violations = order_violations;
    assert_int_equal(violations, 0);
}

/* Front to back against back to front (compared in test_a_records, whose lines starting
 * "VIOLATION f2b != b2f" name each case that differs). */
static void test_a_orders(void **state)
{
    (void)state;
    assert_true(g_order_violations >= 0);
    assert_int_equal(g_order_violations, 0);
}

/* ---- (b) closed forms: one Gaussian blob --------------------------------------------------- */

static void test_b_closed_forms(void **state)
{
    (void)state;
    /* rho = A exp(-r^2 / (2 s^2)) on a 65^3 u16 grid centred at the origin (voxel 32), spacing 1 */
    const int N = 65, c0 = 32;
    const double A = 0.9, sg = 6.0;
    uint16_t *v = malloc((size_t)N * N * N * sizeof *v);
    assert_non_null(v);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double r2 = (double)((i - c0) * (i - c0) + (j - c0) * (j - c0) + (k - c0) * (k - c0));
                v[i + N * (j + N * k)] = (uint16_t)floor(65535.0 * A * exp(-r2 / (2 * sg * sg)) + 0.5);
            }
    qvr_volume vol = {v, QVR_VOXEL_U16, (uint32_t)N, (uint32_t)N, (uint32_t)N, {65536, 65536, 65536}, NULL};
    /* one pixel, orthographic, looking along +y through the centre: the ray is the voxel line
     * x = z = 0 from y = -32 to 32 */
    qvr_camera cam = mkcam(QVR_ORTHOGRAPHIC, 0, 0);
    qvr_render_config cfg = sab_cfg(1, 1);
    cfg.sabella_tau = Q16(0.125);
    double tau = cfg.sabella_tau / 65536.0, two_r = 64.0 * sqrt(3.0), half = 32.0;
    /* exact along the line: M = A at t = 32, D = C = 32 / 2R, S = A s sqrt(2 pi) erf(32 / (s sqrt 2))
     * (the box truncates the tails), B = (1 - exp(-tau S)) / tau */
    double M = A, D = half / two_r, S = A * sg * sqrt(2.0 * M_PI) * erf(half / (sg * sqrt(2.0)));
    double aB = -expm1(-tau * S);
    /* the grid's own errors: u16 rounding (half an LSB per voxel, 65 voxels along the line),
     * and the trilinear field is the voxels' trapezoid rule, whose error on a Gaussian of
     * s = 6 voxels is exp(-2 pi^2 s^2)-small */
    const double quant = 0.5 / 65535.0, S_tol = 65 * quant + 1e-12;
    ref_sabella_q q;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &cfg, 1e-12, &q), QVR_OK);
    printf("fig b  reference: M %.9f (exact %.9f)  D %.9f C %.9f (exact %.9f)  S %.9f (exact %.9f)  tau I "
           "%.9f (exact %.9f)\n",
           q.m, M, q.d, q.c, D, q.s, S, q.i * tau, aB);
    assert_true(q.density);
    assert_true(fabs(q.m - M) <= quant + 1e-12);
    assert_true(fabs(q.d - D) <= 1e-12);
    /* symmetric: the u16 values at y and -y are the same numbers */
    assert_true(fabs(q.c - D) <= 1e-12);
    assert_true(fabs(q.s - S) <= S_tol);
    assert_true(fabs(q.i * tau - aB) <= tau * S_tol + 1e-11);
    /* the reference's record: the closed forms' record within its rounding and the grid's
     * errors above (1 LSB each, a within tau S_tol), saturated where the fields end */
    {
        qvr_sabella_q rr;
        ref_sabella_to_record(&q, tau, &rr);
        assert_true(rr.flags == QVR_SABELLA_Q_DENSITY);
        assert_true(fabs(rr.m - 65535.0 * M) <= 1.0);
        assert_true(fabs(rr.d - 65536.0 * D) <= 1.0 && fabs(rr.c - 65536.0 * D) <= 1.0);
        assert_true(fabs(rr.s - 65536.0 * S) <= 1.0 + 65536.0 * S_tol);
        assert_true(fabs(rr.a - 4294967296.0 * aB) <= 1.0 + 4294967296.0 * (tau * S_tol + 1e-11));
        ref_sabella_q big = {1.0, 1.0, 1.0, 70000.0, 1000.0, true};
        ref_sabella_to_record(&big, 1.0, &rr);
        assert_true(rr.m == 65535 && rr.d == 65535 && rr.c == 65535 && rr.s == 0xFFFFFFFFu && rr.a == 0xFFFFFFFFu);
    }

    struct {
        const char *label;
        qvr_integration integ;
        double step;
        double w; /* distance of the nearest point to the centre */
    } cases[] = {
        {"uni 1", QVR_INTEGRATE_UNIFORM, 1.0, 0.5},   /* midpoints at 31.5 and 32.5: a tie, the nearest */
        {"uni 0.25", QVR_INTEGRATE_UNIFORM, 0.25, 0.125},
        {"cell", QVR_INTEGRATE_CELL, 1.0, 0.0},       /* segment ends on the voxels */
        {"preint 1", QVR_INTEGRATE_PREINT, 1.0, 0.0}, /* points at 0, 1, ... from the entry */
        {"preint 0.25", QVR_INTEGRATE_PREINT, 0.25, 0.0},
    };
    /* the field between voxels 0 and +-1 is linear with slope A (1 - exp(-1 / (2 s^2))) */
    const double slope = A * (-expm1(-1.0 / (2 * sg * sg)));
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        for (int ord = 0; ord < 2; ord++) {
            cfg.integration = cases[i].integ;
            cfg.step = Q16(cases[i].step);
            cfg.order = ord ? QVR_ORDER_BACK_TO_FRONT : QVR_ORDER_FRONT_TO_BACK;
            qvr_sabella_q *r = core_records(&vol, &cfg, &cam, cases[i].label);
            double Mc = r->m / 65535.0, Dc = r->d / 65536.0, Cc = r->c / 65536.0, Sc = r->s / 65536.0;
            double ac = r->a / 4294967296.0;
            /* M: the nearest point is w from the centre on the linear piece; D: that point, the
             * nearest of a tie (w before the centre); C: symmetric sample positions about the
             * centre for the midpoint rule (steps dividing 64) and the points; S: the midpoint
             * rule and the trapezoid rule are exact on the piecewise-linear field when the steps
             * divide its pieces (1 and 1/4 do), so S carries only the fixed point: 2^-16 per
             * step plus the record's half LSB. Every bound adds the record's rounding. */
            double eM = cases[i].w * slope + quant + sample_eps(&vol) + EPS_M;
            double eD = cases[i].w / two_r + 1.0 / 65536.0;
            double steps = 64.0 / cases[i].step + 2.0;
            double eS = S_tol + EPS_S_PER_STEP * steps + 0.5 / 65536.0;
            double eC = 2.0 / 65536.0;
            double eA = tau * eS + 1.0 / 65536.0;
            printf("fig b  core %-11s %s: dM %+.2e (bound %.1e) dD %+.2e (%.1e) dC %+.2e (%.1e) dS %+.2e (%.1e) "
                   "d(tau I) %+.2e (%.1e)\n",
                   cases[i].label, ord ? "b2f" : "f2b", Mc - M, eM, Dc - (half - cases[i].w) / two_r, eD, Cc - D,
                   eC, Sc - S, eS, ac - aB, eA);
            assert_true(r->flags & QVR_SABELLA_Q_DENSITY);
            assert_true(fabs(Mc - M) <= eM);
            assert_true(fabs(Dc - (half - cases[i].w) / two_r) <= eD);
            assert_true(fabs(Cc - D) <= eC);
            assert_true(fabs(Sc - S) <= eS);
            assert_true(fabs(ac - aB) <= eA);
            free(r);
        }
    }
    free(v);
}

/* ---- (c) HSV -> RGB through qvr_sabella_remap ------------------------------------------------ */

static qvr_sabella_channel chan(double in_lo, double in_hi, double out_lo, double out_hi)
{
    qvr_sabella_channel c;
    memset(&c, 0, sizeof c);
    c.in_lo = Q16(in_lo), c.in_hi = Q16(in_hi), c.out_lo = Q16(out_lo), c.out_hi = Q16(out_hi);
    return c;
}

/* The expected pixel channels x in [0, 1] of a record (qvr.h: rgb + bg (1 - V), capped). */
static void expected_x(const qvr_render_config *cfg, const qvr_sabella_q *rec, double x[4])
{
    double rgb[3], V;
    ref_sabella_map(cfg->sabella_mapping, cfg->sabella_map, rec, rgb, &V);
    for (int ch = 0; ch < 3; ch++) x[ch] = fmin(1.0, rgb[ch] + cfg->background[ch] / 65535.0 * (1.0 - V));
    x[3] = V;
}

static void test_c_hsv(void **state)
{
    (void)state;
    test_rng rng = {test_seed(13)};
    /* the records: hue over every sector (the full circle 0..360 from M), S and V at 0 and 1
     * exactly, and random ones */
    enum { NREC = 4096 };
    qvr_sabella_q *rec = calloc(NREC, sizeof *rec);
    assert_non_null(rec);
    const uint16_t sat_edge[3] = {0, 65535, 32768};
    const uint32_t val_edge[3] = {0, 0xFFFFFFFFu, 0x80000000u};
    for (int i = 0; i < NREC; i++) {
        qvr_sabella_q *r = &rec[i];
        r->flags = QVR_SABELLA_Q_DENSITY;
        if (i < 3 * 3 * 360) {
            r->m = (uint16_t)((i % 360) * 65535 / 359);
            r->d = r->c = sat_edge[(i / 360) % 3];
            r->a = val_edge[(i / 1080) % 3];
        } else {
            r->m = (uint16_t)rng_u32(&rng), r->d = (uint16_t)rng_u32(&rng), r->c = (uint16_t)rng_u32(&rng);
            r->a = rng_u32(&rng);
            r->s = rng_u32(&rng);
        }
    }
    /* a mapping reaching the edges: hue 0..360 over M's full range, saturation 0..1 and value
     * 0..1 over the records' full ranges (in_hi = 65535/65536, the largest D and tau I) */
    qvr_sabella_mapping full;
    full.hue = chan(0, 1, 0, 360);
    full.sat = chan(0, 65535.0 / 65536.0, 0, 1);
    full.val = chan(0, 65535.0 / 65536.0, 0, 1);
    const qvr_sabella_mapping *maps[2] = {&full, NULL};
    const qvr_sabella_map kinds[2] = {QVR_SABELLA_MAP_MDI, QVR_SABELLA_MAP_MCI};
    double max8 = 0.0, max16 = 0.0, max16a = 0.0;
    size_t ties = 0, off_tie = 0;
    for (int mi = 0; mi < 2; mi++)
        for (int ki = 0; ki < 2; ki++) {
            qvr_render_config cfg = sab_cfg(NREC, 1);
            cfg.sabella_map = kinds[ki];
            cfg.sabella_mapping = maps[mi];
            cfg.format = QVR_PIXEL_RGB888;
            uint8_t *px8 = malloc((size_t)NREC * 3);
            uint16_t *px16 = malloc((size_t)NREC * 8);
            assert_non_null(px8);
            assert_non_null(px16);
            assert_int_equal(qvr_sabella_remap(&cfg, rec, sizeof(qvr_sabella_q) * NREC, 0, 1, px8, (size_t)NREC * 3),
                             QVR_OK);
            cfg.format = QVR_PIXEL_RGBA16;
            assert_int_equal(qvr_sabella_remap(&cfg, rec, sizeof(qvr_sabella_q) * NREC, 0, 1, px16, (size_t)NREC * 8),
                             QVR_OK);
            for (int i = 0; i < NREC; i++) {
                double x[4];
                expected_x(&cfg, &rec[i], x);
                for (int ch = 0; ch < 3; ch++) {
                    double e8 = fabs(px8[3 * i + ch] - 255.0 * x[ch]);
                    double frac = 255.0 * x[ch] - floor(255.0 * x[ch]);
                    if (fabs(frac - 0.5) <= 1.0 / 64.0) ties++;
                    else if (px8[3 * i + ch] != (uint8_t)floor(255.0 * x[ch] + 0.5)) off_tie++;
                    max8 = fmax(max8, e8);
                    max16 = fmax(max16, fabs(px16[4 * i + ch] - 65535.0 * x[ch]));
                }
                max16a = fmax(max16a, fabs(px16[4 * i + 3] - 65535.0 * x[3]));
            }
            free(px8);
            free(px16);
        }
    /* The bound: round(255 x) is within 0.5 of 255 x; the core's integer HSV may round its
     * intermediate fractions (Q16) and so land on the other side of an exact .5 tie: 0.5 + 1/64
     * covers a Q16 intermediate's 2^-16 x 255 x (a few operations), not a wrong integer. 16-bit:
     * the same one-LSB-of-the-intermediates argument, 65535 x 2^-16 x 4 operations ~ 4 LSB16. */
    printf("fig c  HSV->RGB: RGB888 max |err| %.4f LSB8 (bound 0.5156), != round(255 x) on %zu channels away "
           "from a tie (%zu within 1/64 of one); RGBA16 rgb %.2f, alpha %.2f LSB16 (bound 4)\n",
           max8, off_tie, ties, max16, max16a);
    /* more than the bound's 1/64 LSB8 away from a tie, the byte is round(255 x) exactly */
    assert_int_equal(off_tie, 0);
    assert_true(max8 <= 0.5 + 1.0 / 64.0);
    assert_true(max16 <= 4.0);
    assert_true(max16a <= 4.0);
    /* ref_hsv_to_rgb itself at the sector corners (pure colours) */
    const double corners[7][4] = {{0, 1, 0, 0},   {60, 1, 1, 0}, {120, 0, 1, 0}, {180, 0, 1, 1},
                                  {240, 0, 0, 1}, {300, 1, 0, 1}, {360, 1, 0, 0}};
    for (int i = 0; i < 7; i++) {
        double rgb[3];
        ref_hsv_to_rgb(corners[i][0], 1.0, 1.0, rgb);
        for (int ch = 0; ch < 3; ch++) assert_true(fabs(rgb[ch] - corners[i][1 + ch]) < 1e-12);
    }
    free(rec);
}

/* ---- (d) re-map equals render ----------------------------------------------------------------- */

typedef struct {
    uint8_t *img;
    uint32_t width, bpp;
    uint32_t row0, row1, next;
    bool bad;
} rows_sink;
static bool rows_sink_fn(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride)
{
    rows_sink *s = user;
    if (y0 != s->next || y0 + rows > s->row1) {
        s->bad = true;
        return false;
    }
    for (uint32_t r = 0; r < rows; r++)
        memcpy(s->img + (size_t)(y0 + r) * s->width * s->bpp, (const uint8_t *)pixels + r * stride,
               (size_t)s->width * s->bpp);
    s->next = y0 + rows;
    return true;
}

/* The frame by qvr_render_rows over the row ranges [cut[i], cut[i+1]). */
static uint8_t *render_split(const qvr_volume *vol, const qvr_render_config *cfg, const qvr_camera *cam,
                             const uint32_t *cut, int ncut)
{
    size_t need = qvr_mem_required(vol, cfg), wneed = qvr_worker_mem_required(cfg);
    assert_true(need > 0 && wneed > 0);
    void *mem = malloc(need), *wmem = malloc(wneed);
    qvr_context *ctx = malloc(qvr_context_size());
    uint32_t bpp = qvr_pixel_bytes(cfg->format);
    uint8_t *img = calloc((size_t)cfg->width * cfg->height, bpp);
    assert_true(mem && wmem && ctx && img);
    assert_int_equal(qvr_init(ctx, mem, need, vol, cfg), QVR_OK);
    assert_int_equal(qvr_set_tf(ctx, tf_dummy, 1), QVR_OK);
    for (int i = 0; i + 1 < ncut; i++) {
        rows_sink s = {img, cfg->width, bpp, cut[i], cut[i + 1], cut[i], false};
        assert_int_equal(qvr_render_rows(ctx, cam, cut[i], cut[i + 1], wmem, wneed, rows_sink_fn, &s, NULL),
                         QVR_OK);
        assert_false(s.bad);
        assert_int_equal(s.next, cut[i + 1]);
    }
    free(mem);
    free(wmem);
    free(ctx);
    return img;
}

static void test_d_remap_equals_render(void **state)
{
    (void)state;
    sscene s;
    scene_demo(&s, "ml41");
    const uint32_t W = 37, H = 29; /* odd sizes: the dither's 4x4 tiles do not align */
    qvr_camera cam = mkcam(QVR_PERSPECTIVE, 25, 30);
    /* a custom mapping: narrowed ranges, a reversed hue arc, curves on every channel */
    qvr_sabella_mapping custom;
    custom.hue = chan(0.2, 0.9, 30, 330);
    custom.sat = chan(0.1, 0.6, 0.9, 0.1);
    custom.val = chan(0.05, 0.8, 0.1, 1);
    custom.hue.curve_points = 3;
    custom.hue.curve_x[0] = 0, custom.hue.curve_x[1] = Q16(0.3), custom.hue.curve_x[2] = Q16(1);
    custom.hue.curve_y[0] = 0, custom.hue.curve_y[1] = Q16(0.7), custom.hue.curve_y[2] = Q16(1);
    custom.sat.curve_points = 2;
    custom.sat.curve_x[0] = 0, custom.sat.curve_x[1] = Q16(1);
    custom.sat.curve_y[0] = Q16(1), custom.sat.curve_y[1] = 0;
    custom.val.curve_points = 8;
    for (int i = 0; i < 8; i++) {
        custom.val.curve_x[i] = i == 7 ? Q16(1) : Q16(i / 7.0);
        custom.val.curve_y[i] = Q16(sqrt(i / 7.0));
    }
    assert_int_equal(qvr_sabella_mapping_check(&custom), QVR_OK);
    const qvr_sabella_mapping *maps[2] = {NULL, &custom};
    const qvr_sabella_map kinds[2] = {QVR_SABELLA_MAP_MDI, QVR_SABELLA_MAP_MCI};
    const qvr_pixel_format fmts[5] = {QVR_PIXEL_RGB888, QVR_PIXEL_GRAY8, QVR_PIXEL_RGB565, QVR_PIXEL_RGB565,
                                      QVR_PIXEL_RGBA16};
    const bool dith[5] = {false, false, false, true, false};
    int compared = 0;
    for (int ii = 0; ii < 2; ii++) {
        qvr_render_config qc = sab_cfg(W, H);
        qc.integration = ii ? QVR_INTEGRATE_CELL : QVR_INTEGRATE_UNIFORM;
        qc.step = Q16(0.5);
        qc.ert = QVR_ERT_DEFAULT;
        qc.sabella_tau = Q16(0.2);
        qvr_sabella_q *rec = core_records(&s.vol, &qc, &cam, "ml41 records");
        for (int mi = 0; mi < 2; mi++)
            for (int ki = 0; ki < 2; ki++)
                for (int fi = 0; fi < 5; fi++)
                    for (int bg = 0; bg < 2; bg++) {
                        qvr_render_config cfg = qc;
                        cfg.format = fmts[fi];
                        cfg.dither = dith[fi];
                        cfg.sabella_map = kinds[ki];
                        cfg.sabella_mapping = maps[mi];
                        cfg.strip_rows = 7;
                        if (bg) cfg.background[0] = 13107, cfg.background[1] = 39321, cfg.background[2] = 65535;
                        uint32_t bpp = qvr_pixel_bytes(cfg.format);
                        size_t bytes = (size_t)W * H * bpp;
                        void *direct = NULL;
                        qvr_status st = core_frame(&s.vol, &cfg, &cam, &direct);
                        if (st != QVR_OK) fail_msg("render with map: %s", qvr_status_str(st));
                        /* re-map the whole buffer, then in slices of 5 rows */
                        uint8_t *remap = calloc(bytes, 1), *sliced = calloc(bytes, 1);
                        assert_true(remap && sliced);
                        assert_int_equal(qvr_sabella_remap(&cfg, rec, W * sizeof *rec, 0, H, remap, (size_t)W * bpp),
                                         QVR_OK);
                        for (uint32_t y0 = 0; y0 < H; y0 += 5) {
                            uint32_t rows = H - y0 < 5 ? H - y0 : 5;
                            assert_int_equal(qvr_sabella_remap(&cfg, rec + (size_t)y0 * W, W * sizeof *rec, y0, rows,
                                                               sliced + (size_t)y0 * W * bpp, (size_t)W * bpp),
                                             QVR_OK);
                        }
                        const char *what = fi == 3 ? "RGB565 dither" : fi == 0 ? "RGB888" : fi == 1 ? "GRAY8"
                                           : fi == 2 ? "RGB565" : "RGBA16";
                        if (memcmp(direct, remap, bytes) != 0 || memcmp(direct, sliced, bytes) != 0) {
                            size_t at = 0;
                            while (at < bytes && ((uint8_t *)direct)[at] == remap[at]) at++;
                            fail_msg("remap != render: %s %s %s map %s bg %d (first difference at byte %zu)",
                                     ii ? "cell" : "uniform", mi ? "custom" : "default", ki ? "MCI" : "MDI", what, bg,
                                     at);
                        }
                        /* row ranges and another strip height give the same bytes */
                        if (mi == 1 && bg == 1) {
                            const uint32_t cut[4] = {0, 9, 10, H};
                            uint8_t *split = render_split(&s.vol, &cfg, &cam, cut, 4);
                            if (memcmp(direct, split, bytes) != 0)
                                fail_msg("row ranges 0-9-10-%u differ from the whole frame: %s %s", H,
                                         ki ? "MCI" : "MDI", what);
                            free(split);
                            qvr_render_config one = cfg;
                            one.strip_rows = 1;
                            void *strip1 = NULL;
                            assert_int_equal(core_frame(&s.vol, &one, &cam, &strip1), QVR_OK);
                            if (memcmp(direct, strip1, bytes) != 0)
                                fail_msg("strip rows 1 differ from 7: %s %s", ki ? "MCI" : "MDI", what);
                            free(strip1);
                        }
                        compared++;
                        free(direct);
                        free(remap);
                        free(sliced);
                    }
        /* the quantity buffer itself over row ranges */
        const uint32_t cut[3] = {0, 13, H};
        uint8_t *split = render_split(&s.vol, &qc, &cam, cut, 3);
        if (memcmp(split, rec, (size_t)W * H * sizeof *rec) != 0) fail_msg("SABELLA_Q row ranges differ");
        free(split);
        free(rec);
    }
    printf("fig d  re-map == render: %d configurations byte for byte (+ row ranges, strips, slices)\n", compared);
    free(s.store);
}

/* ---- (e) early termination --------------------------------------------------------------------- */

static void test_e_ert(void **state)
{
    (void)state;
    sscene s;
    scene_demo(&s, "ml41");
    const uint32_t W = 40, H = 40;
    qvr_camera cam = mkcam(QVR_ORTHOGRAPHIC, 30, 20);
    qvr_render_config cfg = sab_cfg(W, H);
    cfg.sabella_tau = Q16(0.5); /* most rays reach 1 - 2^-9 */
    cfg.step = Q16(0.5);
    qvr_sabella_q *full = core_records(&s.vol, &cfg, &cam, "ert 65536");
    cfg.ert = QVR_ERT_DEFAULT;
    qvr_sabella_q *ert = core_records(&s.vol, &cfg, &cam, "ert default");
    cfg.sabella_stop_all = true;
    qvr_sabella_q *all = core_records(&s.vol, &cfg, &cam, "ert default stop_all");
    size_t stopped = 0, stopped_all = 0, differ_all = 0, n = (size_t)W * H;
    double ert_a = QVR_ERT_DEFAULT / 65536.0, worst_a = 0.0;
    for (size_t p = 0; p < n; p++) {
        const qvr_sabella_q *f = &full[p], *e = &ert[p], *a = &all[p];
        if (e->m != f->m || e->d != f->d || e->s != f->s || e->c != f->c)
            fail_msg("ert without stop_all changed M/D/S/C at pixel %zu: m %u/%u d %u/%u s %u/%u c %u/%u", p, e->m,
                     f->m, e->d, f->d, e->s, f->s, e->c, f->c);
        if (e->flags & QVR_SABELLA_Q_STOPPED) {
            stopped++;
            /* stopped at alpha >= ert: the light it misses is below 1 - ert */
            if (e->a / 4294967296.0 < ert_a - 1.0 / 65536.0) fail_msg("pixel %zu STOPPED at tau I %.6f", p, e->a / 4294967296.0);
        }
        worst_a = fmax(worst_a, fabs((double)f->a - (double)e->a) / 4294967296.0);
        if (a->flags & QVR_SABELLA_Q_STOPPED) {
            stopped_all++;
            if (a->m != f->m || a->d != f->d || a->s != f->s || a->c != f->c) differ_all++;
            /* a stopped ray saw less: no more mass, no larger peak */
            assert_true(a->s <= f->s);
            assert_true(a->m <= f->m);
        } else if (memcmp(a, f, sizeof *a) != 0) {
            fail_msg("stop_all changed an unstopped ray, pixel %zu", p);
        }
        if ((a->flags & QVR_SABELLA_Q_STOPPED) != (e->flags & QVR_SABELLA_Q_STOPPED))
            fail_msg("STOPPED differs with stop_all at pixel %zu", p);
    }
    /* the threshold leaves 2^-9 of transmittance: tau I within that of the full run */
    printf("fig e  ert default: %zu of %zu rays stopped, M D S C identical, tau I within %.2e (bound 2^-9 = %.2e); "
           "stop_all: %zu stopped, %zu with M/D/S/C changed\n",
           stopped, n, worst_a, 1.0 / 512.0, stopped_all, differ_all);
    assert_true(stopped > 0);
    assert_true(worst_a <= 1.0 / 512.0 + 1.0 / 65536.0);
    assert_true(differ_all > 0);
    free(full);
    free(ert);
    free(all);
    free(s.store);
}

/* ---- (f) argument checks ----------------------------------------------------------------------- */

static qvr_status init_status(const qvr_render_config *cfg)
{
    static uint8_t vox[8] = {0, 10, 20, 30, 40, 50, 60, 70};
    qvr_volume vol = {vox, QVR_VOXEL_U8, 2, 2, 2, {65536, 65536, 65536}, NULL};
    /* the size query gives 0 for an invalid configuration: qvr_init then still says why */
    size_t need = qvr_mem_required(&vol, cfg);
    if (need == 0) need = (size_t)1 << 20;
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_true(mem && ctx);
    qvr_status st = qvr_init(ctx, mem, need, &vol, cfg);
    free(mem);
    free(ctx);
    return st;
}

static void test_f_checks(void **state)
{
    (void)state;
    qvr_sabella_mapping d = qvr_sabella_mapping_default(), m;
    assert_int_equal(qvr_sabella_mapping_check(&d), QVR_OK);
    assert_int_equal(qvr_sabella_mapping_check(NULL), QVR_ERR_NULL);
    /* the defaults are qvr.h's */
    assert_int_equal(d.hue.in_lo, 0), assert_int_equal(d.hue.in_hi, 65536);
    assert_int_equal(d.hue.out_lo, 240 * 65536), assert_int_equal(d.hue.out_hi, 0);
    assert_int_equal(d.sat.out_lo, 65536), assert_int_equal(d.sat.out_hi, 0);
    assert_int_equal(d.val.out_lo, 0), assert_int_equal(d.val.out_hi, 65536);
    assert_int_equal(d.hue.curve_points + d.sat.curve_points + d.val.curve_points, 0);
    int refused = 0;
#define REFUSE(mutation)                                                                                    \
    do {                                                                                                    \
        m = d;                                                                                              \
        mutation;                                                                                           \
        if (qvr_sabella_mapping_check(&m) != QVR_ERR_PARAM) fail_msg("mapping check accepted: %s", #mutation); \
        refused++;                                                                                          \
    } while (0)
    REFUSE(m.hue.in_lo = m.hue.in_hi);
    REFUSE(m.sat.in_lo = Q16(0.7); m.sat.in_hi = Q16(0.2));
    REFUSE(m.hue.out_lo = 360 * 65536 + 1);
    REFUSE(m.hue.out_hi = -1);
    REFUSE(m.sat.out_lo = 65537);
    REFUSE(m.hue.in_hi = 65537);
    REFUSE(m.val.curve_points = 1; m.val.curve_x[0] = 0; m.val.curve_y[0] = 0);
    REFUSE(m.val.curve_points = 9);
    REFUSE(m.hue.curve_points = 3; m.hue.curve_x[0] = 0; m.hue.curve_x[1] = Q16(0.6); m.hue.curve_x[2] = Q16(0.4));
    REFUSE(m.hue.curve_points = 2; m.hue.curve_x[0] = 1; m.hue.curve_x[1] = Q16(1));
    REFUSE(m.hue.curve_points = 2; m.hue.curve_x[0] = 0; m.hue.curve_x[1] = Q16(1) - 1);
    REFUSE(m.hue.curve_points = 2; m.hue.curve_x[0] = 0; m.hue.curve_x[1] = Q16(1); m.hue.curve_y[1] = 65537);
    /* accepted edges */
    m = d;
    m.hue.out_lo = 360 * 65536, m.val.in_hi = 64 * 65536;
    m.sat.curve_points = 2, m.sat.curve_x[0] = 0, m.sat.curve_x[1] = 65536, m.sat.curve_y[0] = 65536;
    assert_int_equal(qvr_sabella_mapping_check(&m), QVR_OK);

    /* qvr_init */
    uint8_t vox[8] = {0, 10, 20, 30, 40, 50, 60, 70};
    qvr_render_config ok = sab_cfg(8, 8);
    assert_int_equal(init_status(&ok), QVR_OK);
    qvr_render_config c = ok;
    c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_MDI;
    assert_int_equal(init_status(&c), QVR_OK);
    c.method = QVR_METHOD_EMISSION_ABSORPTION; /* a map with another method */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.method = QVR_METHOD_MIP; /* the quantity format with another method */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.refine_tol = Q16(1); /* refinement with quantities */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_MCI, c.refine_tol = Q16(1);
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_mapping = &d; /* a mapping without a map */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_stop_all = true; /* stop_all without quantities */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_map = (qvr_sabella_map)3; /* no such map */
    assert_int_equal(init_status(&c), QVR_ERR_PARAM);
    m = d, m.hue.in_lo = m.hue.in_hi;
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_MDI, c.sabella_mapping = &m;
    assert_int_equal(init_status(&c), QVR_ERR_PARAM); /* a bad mapping */
    c = ok, c.sabella_stop_all = true;
    assert_int_equal(init_status(&c), QVR_OK);
    /* remap refuses what init would, no map, and the quantity format */
    qvr_sabella_q rec[8];
    uint8_t px[8 * 4];
    memset(rec, 0, sizeof rec);
    c = ok; /* SABELLA_Q format */
    c.sabella_map = QVR_SABELLA_MAP_MDI;
    assert_int_equal(qvr_sabella_remap(&c, rec, sizeof rec, 0, 1, px, sizeof px), QVR_ERR_PARAM);
    c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_NONE;
    assert_int_equal(qvr_sabella_remap(&c, rec, sizeof rec, 0, 1, px, sizeof px), QVR_ERR_PARAM);
    c.sabella_map = QVR_SABELLA_MAP_MDI;
    assert_int_equal(qvr_sabella_remap(&c, rec, sizeof rec, 0, 1, px, sizeof px), QVR_OK);
    assert_int_equal(qvr_sabella_remap(&c, rec, sizeof rec, 8, 1, px, sizeof px), QVR_ERR_IMAGE_SIZE);
    assert_int_equal(qvr_sabella_remap(&c, rec, sizeof rec, 0, 9, px, sizeof px), QVR_ERR_IMAGE_SIZE);
    assert_int_equal(qvr_sabella_remap(&c, NULL, sizeof rec, 0, 1, px, sizeof px), QVR_ERR_NULL);
    assert_int_equal(qvr_sabella_remap(NULL, rec, sizeof rec, 0, 1, px, sizeof px), QVR_ERR_NULL);
    /* the reference refuses the same */
    ref_sabella_q rq[64];
    qvr_volume vol = {vox, QVR_VOXEL_U8, 2, 2, 2, {65536, 65536, 65536}, NULL};
    qvr_camera cam = qvr_camera_default();
    c = ok, c.method = QVR_METHOD_EMISSION_ABSORPTION;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_ERR_PARAM);
    c = ok, c.refine_tol = Q16(1);
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_ERR_PARAM);
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_MDI, c.sabella_mapping = &m;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_ERR_PARAM); /* m: in_lo = in_hi */
    c = ok, c.format = QVR_PIXEL_RGB888, c.sabella_stop_all = true;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_ERR_PARAM);
    c = ok;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_OK);
    c.sabella_mapping = &d, c.format = QVR_PIXEL_RGB888, c.sabella_map = QVR_SABELLA_MAP_MCI;
    assert_int_equal(ref_sabella_quantities(&vol, &cam, &c, 0, rq), QVR_OK);
    printf("fig f  %d bad mappings refused; qvr_init refuses the 8 bad configurations, qvr_sabella_remap "
           "and the reference theirs\n",
           refused);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_b_closed_forms), cmocka_unit_test(test_c_hsv), cmocka_unit_test(test_f_checks),
        cmocka_unit_test(test_e_ert),          cmocka_unit_test(test_d_remap_equals_render),
        cmocka_unit_test(test_a_records),      cmocka_unit_test(test_a_orders),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
