/*
 * tf_auto_phantom.c - writes the synthetic CT head of tests/host/test-tf-auto.sh: a 64^3 raw
 * i16le volume (x fastest), spacing 1, centre c = (31.5, 31.5, 31.5), of two nested spheres
 * with smooth (Gaussian-blurred) edges, values in Hounsfield units:
 *   f(r) = AIR + (SKIN - AIR) Phi((R_SKIN - r) / S) + (BONE - SKIN) Phi((R_BONE - r) / S)
 * with Phi the standard normal CDF, r = |p - c| in voxels, AIR = -1000, SKIN = 40,
 * BONE = 1000, R_SKIN = 26, R_BONE = 14, S = 1.5 (the blur's standard deviation: Kindlmann's
 * boundary thickness sigma), rounded to the nearest integer. This is exactly the boundary model
 * of tf/tf_auto.h (a step blurred by a Gaussian) along every radius; the two edges are
 * 12 voxels = 8 S apart, so each one's tail at the other is below Phi(-8) ~ 6e-16.
 * Expected boundaries: air/skin at the midpoint (AIR + SKIN) / 2 = -480 HU, skin/bone at
 * (SKIN + BONE) / 2 = 520 HU, each with sigma_b = 1.5.
 *
 * `tf_auto_phantom --blob OUT.raw` writes instead the largest blob of the blobs demo alone
 * (io/demo_volumes.h: A = 0.75, w = 6) on the same 65^3 grid, centred, quantised as blobs16:
 * u16le = floor(65535 f + 0.5), f = A exp(-r^2 / (2 w^2)), r in voxels from voxel (32,32,32).
 * Along a radius f' = f r / w^2 and f'' = f (r^2 / w^2 - 1) / w^2, so the only upward zero
 * crossing of f'' (p = 0, the largest f') is at r = w, the value 65535 A exp(-1/2) = 29811.5
 * (the central second difference moves it to r = 6.014, 29743). u16 rather than u8: on a u8
 * grid the voxels of one lattice shell (equal r^2) share their rounding error by symmetry, so
 * h(v) sees about one independent rounding noise of 0.7 per shell and the crossing wanders by
 * a few u8 values; at u16 the rounding is 257 times smaller.
 *
 * `tf_auto_phantom --range OUT.raw` writes a u8 volume that spans only part of 0..255, as the
 * MRI head does (its maximum is 202): 33^3 voxels, u8 = floor(10 + 192 exp(-r^2 / 128) + 0.5)
 * (a Gaussian of width 8 voxels around voxel (16,16,16)), so values 10 (the corners, where the
 * Gaussian is e^-6 = 0.0025) .. 202 (the centre), for --window auto.
 * Usage: tf_auto_phantom [--blob | --range] OUT.raw
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define N 64

static double phi(double x)
{
    return 0.5 * erfc(-x / sqrt(2.0));
}

static int write_blob(const char *path)
{
    const int n = 65; /* DEMO_BLOBS_DIM */
    const double a = 0.75, w = 6.0, c = (n - 1) / 2.0;
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "tf_auto_phantom: cannot create %s\n", path);
        return 2;
    }
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                const double rr = (i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c);
                const uint16_t q = (uint16_t)floor(65535.0 * a * exp(-rr / (2.0 * w * w)) + 0.5);
                const uint8_t le[2] = {(uint8_t)(q & 0xff), (uint8_t)(q >> 8)};
                fwrite(le, 1, 2, f);
            }
    if (fclose(f) != 0) {
        fprintf(stderr, "tf_auto_phantom: cannot write %s\n", path);
        return 2;
    }
    return 0;
}

static int write_range(const char *path)
{
    const int n = 33;
    const double c = (n - 1) / 2.0;
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "tf_auto_phantom: cannot create %s\n", path);
        return 2;
    }
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                const double rr = (i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c);
                fputc((int)floor(10.0 + 192.0 * exp(-rr / 128.0) + 0.5), f);
            }
    if (fclose(f) != 0) {
        fprintf(stderr, "tf_auto_phantom: cannot write %s\n", path);
        return 2;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--blob"))
        return write_blob(argv[2]);
    if (argc == 3 && !strcmp(argv[1], "--range"))
        return write_range(argv[2]);
    if (argc != 2) {
        fprintf(stderr, "usage: tf_auto_phantom [--blob | --range] OUT.raw\n");
        return 2;
    }
    const double air = -1000.0, skin = 40.0, bone = 1000.0, r_skin = 26.0, r_bone = 14.0,
                 s = 1.5, c = (N - 1) / 2.0;
    FILE *f = fopen(argv[1], "wb");
    if (!f) {
        fprintf(stderr, "tf_auto_phantom: cannot create %s\n", argv[1]);
        return 2;
    }
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                const double r = sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
                const double v = air + (skin - air) * phi((r_skin - r) / s) +
                                 (bone - skin) * phi((r_bone - r) / s);
                const int16_t q = (int16_t)lround(v);
                const uint8_t le[2] = {(uint8_t)((uint16_t)q & 0xff), (uint8_t)((uint16_t)q >> 8)};
                fwrite(le, 1, 2, f);
            }
    if (fclose(f) != 0) {
        fprintf(stderr, "tf_auto_phantom: cannot write %s\n", argv[1]);
        return 2;
    }
    return 0;
}
