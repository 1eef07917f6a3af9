/*
 * demo_volumes.c - the built-in demo volumes (definitions in demo_volumes.h).
 */
#include "io/demo_volumes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const demo_blob demo_blobs[] = {
    {{0.0, 0.0, 0.0}, 6.0, 0.75},
    {{18.0, -14.0, 8.0}, 3.0, 1.0},
    {{-15.0, 12.0, -10.0}, 4.0, 0.5},
};
const size_t demo_blobs_count = sizeof demo_blobs / sizeof demo_blobs[0];

double demo_ml_rho(double x, double y, double z)
{
    /* Marschner & Lobb 1994: rho = (1 - sin(pi z / 2) + alpha (1 + rho_r(r))) / (2 (1 + alpha)),
     * rho_r(r) = cos(2 pi fM cos(pi r / 2)), r = sqrt(x^2 + y^2). */
    const double fm = 6.0, alpha = 0.25;
    double r = sqrt(x * x + y * y);
    double rho_r = cos(2.0 * M_PI * fm * cos(M_PI * r / 2.0));
    return (1.0 - sin(M_PI * z / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
}

double demo_blobs_field(double x, double y, double z)
{
    double f = 0.0;
    for (size_t k = 0; k < demo_blobs_count; k++) {
        const demo_blob *b = &demo_blobs[k];
        double dx = x - b->centre[0], dy = y - b->centre[1], dz = z - b->centre[2];
        f += b->amplitude * exp(-(dx * dx + dy * dy + dz * dz) / (2.0 * b->width * b->width));
    }
    return f > 1.0 ? 1.0 : f;
}

/* floor(m x + 0.5) clamped to [0, m]: round half up. */
static double quantise(double x, double m)
{
    double q = floor(m * x + 0.5);
    return q < 0.0 ? 0.0 : (q > m ? m : q);
}

static int make_ml(uint32_t n, vio_volume *out)
{
    uint8_t *v = malloc((size_t)n * n * n);
    if (!v)
        return -1;
    for (uint32_t k = 0; k < n; k++)
        for (uint32_t j = 0; j < n; j++)
            for (uint32_t i = 0; i < n; i++) {
                double x = -1.0 + 2.0 * i / (n - 1), y = -1.0 + 2.0 * j / (n - 1),
                       z = -1.0 + 2.0 * k / (n - 1);
                v[i + (size_t)n * (j + (size_t)n * k)] = (uint8_t)quantise(demo_ml_rho(x, y, z), 255.0);
            }
    out->voxels = v;
    out->type = QVR_VOXEL_U8;
    out->dims[0] = out->dims[1] = out->dims[2] = n;
    return 0;
}

static int make_blobs(bool u16, vio_volume *out)
{
    const uint32_t n = DEMO_BLOBS_DIM;
    const size_t count = (size_t)n * n * n;
    void *v = malloc(count * (u16 ? 2 : 1));
    if (!v)
        return -1;
    const double half = (n - 1) / 2.0;
    for (uint32_t k = 0; k < n; k++)
        for (uint32_t j = 0; j < n; j++)
            for (uint32_t i = 0; i < n; i++) {
                double f = demo_blobs_field(i - half, j - half, k - half);
                size_t idx = i + (size_t)n * (j + (size_t)n * k);
                if (u16)
                    ((uint16_t *)v)[idx] = (uint16_t)quantise(f, 65535.0);
                else
                    ((uint8_t *)v)[idx] = (uint8_t)quantise(f, 255.0);
            }
    out->voxels = v;
    out->type = u16 ? QVR_VOXEL_U16 : QVR_VOXEL_U8;
    out->dims[0] = out->dims[1] = out->dims[2] = n;
    return 0;
}

int demo_make(const char *name, vio_volume *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    out->spacing[0] = out->spacing[1] = out->spacing[2] = 1.0;
    int rc;
    if (strcmp(name, "ml41") == 0)
        rc = make_ml(41, out);
    else if (strcmp(name, "ml128") == 0)
        rc = make_ml(128, out);
    else if (strcmp(name, "blobs") == 0)
        rc = make_blobs(false, out);
    else if (strcmp(name, "blobs16") == 0)
        rc = make_blobs(true, out);
    else {
        snprintf(err, errlen, "--demo %s: unknown demo volume (known: %s)", name, DEMO_NAMES);
        return -1;
    }
    if (rc != 0)
        snprintf(err, errlen, "--demo %s: out of memory", name);
    return rc;
}
