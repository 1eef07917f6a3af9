/*
 * tf_auto.c - Kindlmann-Durkin semi-automatic transfer functions and moment statistics (the
 * model, the bins and every threshold are stated in tf_auto.h).
 */
#include "tf/tf_auto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/err_line.h"

const double tf_auto_pcts[TF_AUTO_NPCT] = {0.5, 1, 5, 25, 50, 75, 95, 99, 99.5};

#define NV TF_AUTO_VALUE_BINS
#define NG TF_AUTO_G_BINS
#define NH TF_AUTO_H_BINS
#define HALF_H (NH / 2)
_Static_assert(NH % 2 == 1, "f'' = 0 must be a bin centre");
_Static_assert(NV <= QVR_MAX_TF_POINTS, "one TF point per value bin");

double tf_auto_bin_centre(const tf_auto_result *r, int k)
{
    return r->bin_width == 1.0 ? (double)k : r->bin_width * k + (r->bin_width - 1.0) / 2.0;
}

void tf_auto_palette(size_t i, double rgb[3])
{
    /* distinct hues, the first ones the classic skin / bone / vessel colours */
    static const double pal[][3] = {
        {0.90, 0.55, 0.40}, {1.00, 0.97, 0.88}, {0.35, 0.60, 1.00}, {0.45, 0.90, 0.45},
        {0.95, 0.35, 0.60}, {0.95, 0.90, 0.30}, {0.55, 0.40, 0.95}, {0.30, 0.90, 0.90},
    };
    const size_t n = sizeof pal / sizeof pal[0];
    memcpy(rgb, pal[i % n], sizeof pal[0]);
}

static double voxel_at(const vio_volume *v, size_t idx)
{
    return v->type == QVR_VOXEL_U8 ? (double)((const uint8_t *)v->voxels)[idx]
                                   : (double)((const uint16_t *)v->voxels)[idx];
}

/* f' and f'' at interior voxel (i,j,k) (tf_auto.h's central differences). */
static void derivatives(const vio_volume *v, uint32_t i, uint32_t j, uint32_t k, double *fp,
                        double *fpp)
{
    const size_t sx = 1, sy = v->dims[0], sz = (size_t)v->dims[0] * v->dims[1];
    const size_t c = i + sy * j + sz * k;
    const size_t step[3] = {sx, sy, sz};
    const double f0 = voxel_at(v, c);
    double g[3], h[3][3];
    for (int a = 0; a < 3; a++) {
        const double fpl = voxel_at(v, c + step[a]), fmi = voxel_at(v, c - step[a]);
        g[a] = (fpl - fmi) / (2.0 * v->spacing[a]);
        h[a][a] = (fpl - 2.0 * f0 + fmi) / (v->spacing[a] * v->spacing[a]);
    }
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++) {
            const double d = voxel_at(v, c + step[a] + step[b]) - voxel_at(v, c + step[a] - step[b]) -
                             voxel_at(v, c - step[a] + step[b]) + voxel_at(v, c - step[a] - step[b]);
            h[a][b] = h[b][a] = d / (4.0 * v->spacing[a] * v->spacing[b]);
        }
    const double gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    *fp = sqrt(gg);
    double q = 0.0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            q += g[a] * h[a][b] * g[b];
    *fpp = gg > 0.0 ? q / gg : 0.0;
}

static int value_bin(const tf_auto_result *r, double f)
{
    return r->bin_width == 1.0 ? (int)f : (int)f >> 8;
}

/* Moments and percentiles from the exact value counts. */
static int moments(const vio_volume *v, tf_auto_result *r, char *err, size_t errlen)
{
    const size_t nvals = v->type == QVR_VOXEL_U8 ? 256 : 65536;
    uint64_t *cnt = calloc(nvals, sizeof *cnt);
    if (!cnt) {
        err_set(err, errlen, "tf auto: out of memory");
        return -1;
    }
    for (uint64_t n = 0; n < r->voxels; n++)
        cnt[(size_t)voxel_at(v, (size_t)n)]++;
    double s1 = 0.0;
    r->min = -1.0;
    for (size_t q = 0; q < nvals; q++)
        if (cnt[q]) {
            if (r->min < 0.0)
                r->min = (double)q;
            r->max = (double)q;
            s1 += (double)cnt[q] * (double)q;
        }
    const double nn = (double)r->voxels;
    r->mean = s1 / nn;
    double m2 = 0.0, m3 = 0.0, m4 = 0.0;
    for (size_t q = 0; q < nvals; q++)
        if (cnt[q]) {
            const double d = (double)q - r->mean, w = (double)cnt[q] / nn;
            m2 += w * d * d;
            m3 += w * d * d * d;
            m4 += w * d * d * d * d;
        }
    r->variance = m2;
    r->skewness = m2 > 0.0 ? m3 / pow(m2, 1.5) : 0.0;
    r->kurtosis = m2 > 0.0 ? m4 / (m2 * m2) : 0.0;
    for (int t = 0; t < TF_AUTO_NPCT; t++) {
        /* nearest rank: the value of rank max(1, ceil(P/100 N)) */
        double rank = ceil(tf_auto_pcts[t] / 100.0 * nn);
        rank = rank < 1.0 ? 1.0 : rank;
        uint64_t seen = 0;
        for (size_t q = 0; q < nvals; q++) {
            seen += cnt[q];
            if ((double)seen >= rank) {
                r->pct[t] = (double)q;
                break;
            }
        }
    }
    free(cnt);
    return 0;
}

/* The boundaries: upward zero crossings of h between adjacent defined bins, with lobes. */
static void find_boundaries(tf_auto_result *r)
{
    const double sqrt_e = exp(0.5);
    tf_auto_boundary found[NV];
    size_t nf = 0;
    for (int a = 0; a + 1 < NV; a++) {
        const int b = a + 1;
        if (isnan(r->p[a]) || isnan(r->p[b]) || !(r->h[a] > 0.0 && r->h[b] <= 0.0))
            continue;
        /* each lobe's extreme: the nearest peak of |h| (this boundary's own, not that of a
         * steeper structure further along the same run of one sign) */
        double lobe_lo = 0.0, lobe_hi = 0.0;
        for (int k = a; k >= 0 && !isnan(r->p[k]) && r->h[k] > 0.0 && r->h[k] >= lobe_lo; k--)
            lobe_lo = r->h[k];
        for (int k = b; k < NV && !isnan(r->p[k]) && r->h[k] <= 0.0 && -r->h[k] >= lobe_hi; k++)
            lobe_hi = -r->h[k];
        if (lobe_lo < TF_AUTO_LOBE_FRAC * r->h_max || lobe_hi < TF_AUTO_LOBE_FRAC * r->h_max)
            continue;
        const double ca = tf_auto_bin_centre(r, a), cb = tf_auto_bin_centre(r, b);
        const double t = r->h[a] / (r->h[a] - r->h[b]);
        tf_auto_boundary *x = &found[nf++];
        memset(x, 0, sizeof *x);
        x->value = ca + t * (cb - ca);
        x->g = r->g[a] + t * (r->g[b] - r->g[a]);
        x->sigma = x->g / (sqrt_e * (lobe_lo + lobe_hi) / 2.0);
        const double half = x->g * x->sigma * sqrt(2.0 * M_PI) / 2.0;
        x->lo = fmax(0.0, x->value - half);
        x->hi = fmin(r->full_scale, x->value + half);
    }
    /* keep the strongest (largest g0) when there are too many */
    while (nf > TF_AUTO_MAX_BOUNDARIES) {
        size_t weakest = 0;
        for (size_t k = 1; k < nf; k++)
            weakest = found[k].g < found[weakest].g ? k : weakest;
        memmove(&found[weakest], &found[weakest + 1], (nf - weakest - 1) * sizeof found[0]);
        nf--;
    }
    memcpy(r->b, found, nf * sizeof found[0]);
    r->nb = nf;
}

int tf_auto_analyse(const vio_volume *v, const tf_auto_params *p, tf_auto_result *r, char *err,
                    size_t errlen)
{
    memset(r, 0, sizeof *r);
    for (int a = 0; a < 3; a++)
        if (v->dims[a] < 3) {
            err_set(err, errlen, "tf auto: the volume has %u voxels along %c; central "
                    "differences need at least 3 along each axis", v->dims[a], "xyz"[a]);
            return -1;
        }
    r->type = v->type;
    r->full_scale = v->type == QVR_VOXEL_U8 ? 255.0 : 65535.0;
    r->bin_width = v->type == QVR_VOXEL_U8 ? 1.0 : 256.0;
    r->voxels = (uint64_t)v->dims[0] * v->dims[1] * v->dims[2];
    r->interior = (uint64_t)(v->dims[0] - 2) * (v->dims[1] - 2) * (v->dims[2] - 2);
    if (moments(v, r, err, errlen) != 0)
        return -1;

    /* pass 1: the ranges of the histogram volume's derivative axes */
    double gmax = 0.0, hmax = 0.0;
    for (uint32_t k = 1; k + 1 < v->dims[2]; k++)
        for (uint32_t j = 1; j + 1 < v->dims[1]; j++)
            for (uint32_t i = 1; i + 1 < v->dims[0]; i++) {
                double fp, fpp;
                derivatives(v, i, j, k, &fp, &fpp);
                gmax = fp > gmax ? fp : gmax;
                hmax = fabs(fpp) > hmax ? fabs(fpp) : hmax;
            }
    r->g_axis = gmax > 0.0 ? gmax : 1.0;
    r->h_axis = hmax > 0.0 ? hmax : 1.0;

    /* pass 2: the histogram volume */
    r->hist = calloc((size_t)NV * NG * NH, sizeof *r->hist);
    if (!r->hist) {
        err_set(err, errlen, "tf auto: out of memory for the histogram volume");
        return -1;
    }
    for (uint32_t k = 1; k + 1 < v->dims[2]; k++)
        for (uint32_t j = 1; j + 1 < v->dims[1]; j++)
            for (uint32_t i = 1; i + 1 < v->dims[0]; i++) {
                double fp, fpp;
                derivatives(v, i, j, k, &fp, &fpp);
                const size_t c = i + (size_t)v->dims[0] * (j + (size_t)v->dims[1] * k);
                const int bv = value_bin(r, voxel_at(v, c));
                int bg = (int)floor(fp / r->g_axis * (NG - 1) + 0.5);
                int bh = (int)floor(fpp / r->h_axis * HALF_H + 0.5) + HALF_H;
                bg = bg < 0 ? 0 : (bg > NG - 1 ? NG - 1 : bg);
                bh = bh < 0 ? 0 : (bh > NH - 1 ? NH - 1 : bh);
                r->hist[((size_t)bv * NG + (size_t)bg) * NH + (size_t)bh]++;
            }

    /* g(v), h(v): the means over each value slice, at the bin centres */
    double raw_g[NV], raw_h[NV];
    for (int bv = 0; bv < NV; bv++) {
        double n = 0.0, sg = 0.0, sh = 0.0;
        for (int bg = 0; bg < NG; bg++)
            for (int bh = 0; bh < NH; bh++) {
                const double c = r->hist[((size_t)bv * NG + (size_t)bg) * NH + (size_t)bh];
                if (c == 0.0)
                    continue;
                n += c;
                sg += c * r->g_axis * bg / (NG - 1);
                sh += c * r->h_axis * (bh - HALF_H) / HALF_H;
            }
        r->count[bv] = n;
        raw_g[bv] = sg;
        raw_h[bv] = sh;
    }
    /* smoothed along the value axis: the sums of TF_AUTO_SMOOTH bins either side, Gaussian
     * weights (the voxels of neighbouring values pooled, so that a bin of a few voxels does not
     * make a crossing of its own) */
    for (int bv = 0; bv < NV; bv++) {
        double n = 0.0, sg = 0.0, sh = 0.0;
        for (int d = -3 * TF_AUTO_SMOOTH; d <= 3 * TF_AUTO_SMOOTH; d++) {
            const int u = bv + d;
            if (u < 0 || u >= NV)
                continue;
            const double w = exp(-0.5 * d * d / (double)(TF_AUTO_SMOOTH * TF_AUTO_SMOOTH));
            n += w * r->count[u];
            sg += w * raw_g[u];
            sh += w * raw_h[u];
        }
        r->pooled[bv] = n;
        r->g[bv] = n > 0.0 ? sg / n : 0.0;
        r->h[bv] = n > 0.0 ? sh / n : 0.0;
    }
    for (int bv = 0; bv < NV; bv++)
        if (r->pooled[bv] >= TF_AUTO_MIN_COUNT) {
            r->g_max = r->g[bv] > r->g_max ? r->g[bv] : r->g_max;
            r->h_max = fabs(r->h[bv]) > r->h_max ? fabs(r->h[bv]) : r->h_max;
        }
    r->sigma_estimate = r->h_max > 0.0 ? r->g_max / (exp(0.5) * r->h_max) : 0.0;
    r->sigma_given = p->sigma > 0.0;
    r->sigma = r->sigma_given ? p->sigma : r->sigma_estimate;

    for (int bv = 0; bv < NV; bv++) {
        const bool defined = r->pooled[bv] >= TF_AUTO_MIN_COUNT && r->g_max > 0.0 &&
                             r->g[bv] >= TF_AUTO_G_FRAC * r->g_max && r->g[bv] > 0.0;
        r->p[bv] = defined ? -r->sigma * r->sigma * r->h[bv] / r->g[bv] : NAN;
    }
    if (r->h_max > 0.0)
        find_boundaries(r);

    /* keep the --boundaries N strongest */
    for (size_t a = 0; a < r->nb; a++) {
        size_t stronger = 0;
        for (size_t b = 0; b < r->nb; b++)
            stronger += r->b[b].g > r->b[a].g || (r->b[b].g == r->b[a].g && b < a);
        r->b[a].kept = p->max_boundaries == 0 || stronger < p->max_boundaries;
        r->nkept += r->b[a].kept;
    }

    /* opacity: the tent of p(v) for the bins whose nearest boundary is kept */
    for (size_t a = 0; a < r->nb; a++) {
        r->b[a].from = INFINITY;
        r->b[a].to = -INFINITY;
    }
    for (int bv = 0; bv < NV; bv++) {
        r->owner[bv] = -1;
        r->alpha[bv] = 0.0;
        const double c = tf_auto_bin_centre(r, bv);
        int best = -1;
        for (size_t a = 0; a < r->nb; a++)
            if (best < 0 || fabs(r->b[a].value - c) < fabs(r->b[best].value - c))
                best = (int)a;
        int nearest_kept = -1;
        for (size_t a = 0; a < r->nb; a++)
            if (r->b[a].kept &&
                (nearest_kept < 0 || fabs(r->b[a].value - c) < fabs(r->b[nearest_kept].value - c)))
                nearest_kept = (int)a;
        r->owner[bv] = nearest_kept;
        if (best < 0 || !r->b[best].kept || isnan(r->p[bv]) || !(r->sigma > 0.0))
            continue;
        const double tent = 1.0 - fabs(r->p[bv]) / r->sigma;
        if (tent <= 0.0)
            continue;
        r->alpha[bv] = TF_AUTO_ALPHA * tent;
        tf_auto_boundary *x = &r->b[best];
        x->from = c < x->from ? c : x->from;
        x->to = c > x->to ? c : x->to;
    }
    for (size_t a = 0; a < r->nb; a++)
        if (r->b[a].from > r->b[a].to) /* no bin emphasised (dropped, or too thin a span) */
            r->b[a].from = r->b[a].to = r->b[a].value;
    return 0;
}

void tf_auto_free(tf_auto_result *r)
{
    free(r->hist);
    r->hist = NULL;
}

size_t tf_auto_points(const tf_auto_result *r, tf_auto_point *pts)
{
    tf_auto_point all[NV];
    for (int bv = 0; bv < NV; bv++) {
        tf_auto_point *q = &all[bv];
        q->value = tf_auto_bin_centre(r, bv);
        double rgb[3] = {0.5, 0.5, 0.5};
        if (r->owner[bv] >= 0) {
            size_t rank = 0; /* the owner's place among the kept boundaries, ascending */
            for (int a = 0; a < r->owner[bv]; a++)
                rank += r->b[a].kept;
            tf_auto_palette(rank, rgb);
        }
        q->r = rgb[0];
        q->g = rgb[1];
        q->b = rgb[2];
        q->a = r->alpha[bv];
    }
    size_t n = 0;
    for (int bv = 0; bv < NV; bv++) {
        const bool same_prev = bv > 0 && all[bv].r == all[bv - 1].r && all[bv].g == all[bv - 1].g &&
                               all[bv].b == all[bv - 1].b && all[bv].a == all[bv - 1].a;
        const bool same_next = bv + 1 < NV && all[bv].r == all[bv + 1].r &&
                               all[bv].g == all[bv + 1].g && all[bv].b == all[bv + 1].b &&
                               all[bv].a == all[bv + 1].a;
        if (same_prev && same_next)
            continue; /* inside a run of equal points: the TF is constant there anyway */
        pts[n++] = all[bv];
    }
    return n;
}

int tf_auto_write(const char *path, const tf_auto_result *r, const char *source,
                  double (*phys)(const void *ctx, double core), const void *ctx, char *err,
                  size_t errlen)
{
    char tmp[4096];
    const char *slash = strrchr(path, '/');
    const int dirlen = slash ? (int)(slash - path) : 1;
    if (snprintf(tmp, sizeof tmp, "%.*s/.qvr-tf.XXXXXX", dirlen, slash ? path : ".") >=
        (int)sizeof tmp) {
        err_set(err, errlen, "-o %s: path too long", path);
        return -1;
    }
    const int fd = mkstemp(tmp);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        if (fd >= 0) {
            close(fd);
            unlink(tmp);
        }
        err_set(err, errlen, "-o %s: cannot create a file in its folder", path);
        return -1;
    }
    fprintf(f, "# qvr tf auto: boundary emphasis after Kindlmann and Durkin (1998) for %s\n",
            source);
    fprintf(f, "# value as the core sees the voxel (%s 0..%.0f); r g b alpha in [0,1]\n",
            r->type == QVR_VOXEL_U8 ? "u8" : "u16", r->full_scale);
    fprintf(f, "# sigma %.6g world units (%s); alpha = %g max(0, 1 - |p(v)|/sigma), "
            "p(v) = -sigma^2 h(v)/g(v)\n", r->sigma,
            r->sigma_given ? "--sigma" : "estimated: g_max / (sqrt(e) h_max)", TF_AUTO_ALPHA);
    fprintf(f, "# %zu boundaries found, %zu kept (iso-value core, physical; materials either "
            "side; g; sigma_b):\n", r->nb, r->nkept);
    for (size_t a = 0; a < r->nb; a++) {
        const tf_auto_boundary *x = &r->b[a];
        fprintf(f, "#   %s %.6g (physical %.6g): %.6g .. %.6g (physical %.6g .. %.6g), g %.6g, "
                "sigma_b %.6g\n", x->kept ? "kept   " : "dropped", x->value, phys(ctx, x->value),
                x->lo, x->hi, phys(ctx, x->lo), phys(ctx, x->hi), x->g, x->sigma);
    }
    tf_auto_point pts[NV];
    const size_t n = tf_auto_points(r, pts);
    for (size_t k = 0; k < n; k++)
        fprintf(f, "%.6g %.4f %.4f %.4f %.6f\n", pts[k].value, pts[k].r, pts[k].g, pts[k].b,
                pts[k].a);
    const bool bad = ferror(f) != 0;
    if (fclose(f) != 0 || bad) {
        unlink(tmp);
        err_set(err, errlen, "-o %s: cannot write the file", path);
        return -1;
    }
    const mode_t mask = umask(0);
    umask(mask);
    if (chmod(tmp, 0666 & ~mask) != 0 || rename(tmp, path) != 0) {
        unlink(tmp);
        err_set(err, errlen, "-o %s: cannot write the file", path);
        return -1;
    }
    return 0;
}
