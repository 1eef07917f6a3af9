/*
 * test_volumes.h - the volumes the accuracy tests render (tests/test_splat.c, test_shade.c,
 * test_sabella.c, test_vbuffer.c): a built-in demo volume as a qvr_volume, and brainsmall, the
 * MRI head that make test-data fetches. Each test keeps its own scene type (with its TF) and
 * fills its qvr_volume from these.
 */
#ifndef QVR_TEST_VOLUMES_H
#define QVR_TEST_VOLUMES_H

#include "test_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/demo_volumes.h"
#include "io/tf.h"
#include "qvr.h"

/* The demo volume `name` (host-sim/io/demo_volumes.c) into *vol; its voxels are malloc'd and
 * returned (the caller frees them). Spacing rounded to Q16.16; no min-max table. Fails the
 * test for an unknown name. */
static inline void *test_volume_demo(const char *name, qvr_volume *vol)
{
    vio_volume v;
    char err[256] = "";
    if (demo_make(name, &v, err, sizeof err) != 0) fail_msg("demo %s: %s", name, err);
    memset(vol, 0, sizeof *vol);
    vol->voxels = v.voxels;
    vol->type = v.type;
    vol->nx = v.dims[0], vol->ny = v.dims[1], vol->nz = v.dims[2];
    for (int a = 0; a < 3; a++) vol->spacing[a] = (qvr_q16)llround(v.spacing[a] * 65536.0);
    vol->block_minmax = NULL;
    return v.voxels;
}

/* brainsmall (VolPack's MRI head: a 62-byte header, then 128x128x84 u8, unit spacing) from
 * QVR_BRAINSMALL, else build/data/brainsmall.den, into *vol; its voxels are malloc'd and
 * returned. NULL (and a line saying the scene is skipped) when the file is absent and
 * QVR_BRAINSMALL does not ask for it; when QVR_BRAINSMALL names a missing or short file, the
 * test fails (make's test targets set it after fetching the file). */
static inline void *test_volume_brainsmall(qvr_volume *vol)
{
    const char *env = getenv("QVR_BRAINSMALL");
    const char *path = env && *env ? env : "build/data/brainsmall.den";
    const size_t n = (size_t)128 * 128 * 84;
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (env && *env) fail_msg("%s missing: run tests/data/fetch-brainsmall.sh", path);
        printf("    brainsmall: %s not found (tests/data/fetch-brainsmall.sh): scene skipped\n", path);
        return NULL;
    }
    uint8_t *v = malloc(n);
    assert_non_null(v);
    if (fseek(f, 62, SEEK_SET) != 0 || fread(v, 1, n, f) != n) fail_msg("%s: short file", path);
    fclose(f);
    memset(vol, 0, sizeof *vol);
    vol->voxels = v;
    vol->type = QVR_VOXEL_U8;
    vol->nx = 128, vol->ny = 128, vol->nz = 84;
    vol->spacing[0] = vol->spacing[1] = vol->spacing[2] = 65536;
    return v;
}

/* A volume with its TF: the scenes of the tests that take a TF preset (test_splat.c,
 * test_vbuffer.c). */
typedef struct {
    qvr_volume vol;
    void *store;                       /* the voxels (malloc'd) */
    qvr_tf_point tf[QVR_MAX_TF_POINTS];
    size_t tf_n;
    char name[32];
} test_scene;

/* The demo volume `demo` with the TF preset `preset` (host-sim/tf/presets.c). */
static inline void test_scene_demo(test_scene *s, const char *demo, const char *preset)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_demo(demo, &s->vol);
    if (tf_preset(preset, s->vol.type, s->tf, &s->tf_n) != 0) fail_msg("no TF preset %s", preset);
    snprintf(s->name, sizeof s->name, "%s", demo);
}

/* qvr_camera_default() with projection p, azimuth and elevation in degrees (rounded to Q16.16). */
static inline qvr_camera test_camera(qvr_projection p, double az, double el)
{
    qvr_camera c = qvr_camera_default();
    c.projection = p;
    c.azimuth_deg = (qvr_q16)llround(az * 65536.0);
    c.elevation_deg = (qvr_q16)llround(el * 65536.0);
    return c;
}

#endif
