/*
 * scenes.h - the golden scene set rendered on all nine targets (tests/targets/target_test.c).
 * Every scene is pure integer data in the core's formats, so each target renders the very same
 * description. Which volume a firmware image carries is chosen at link time (one image per
 * volume, because a Cortex-M0 micro:bit has 256 KiB of flash); scenes name the volume they use.
 */
#ifndef QVR_TARGET_SCENES_H
#define QVR_TARGET_SCENES_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

/* The transfer function families of the scene set (values scaled to the volume's voxel type). */
typedef enum { TF_RAMP = 0, TF_TENT = 1, TF_GRAY = 2 } target_tf;

typedef struct {
    const char *name;      /* also the frame's file name: NAME.raw */
    const char *volume;    /* test_volume_name of the image that renders it */
    uint32_t width, height;
    qvr_pixel_format format;
    qvr_method method;
    qvr_integration integration;
    qvr_order order;
    qvr_projection projection;
    bool dither;
    target_tf tf;
    int32_t azimuth_deg, elevation_deg; /* whole degrees */
    qvr_q16 step;                       /* 0 = the config default */
    uint32_t strip_rows;                /* 0 = 8 */
    /* Splatting (QVR_METHOD_SPLAT, QVR_METHOD_HSPLAT only; all 0 for the ray-casting scenes,
     * which keep the config's defaults): */
    qvr_splat_kernel kernel;            /* cfg.splat_kernel */
    qvr_q16 splat_radius;               /* cfg.splat_radius, Q16.16 voxel steps; 0 = the kernel's default */
    uint32_t splat_rows;                /* cfg.splat_rows, rows per band; 0 = the whole frame */
    qvr_q16 lod_error;                  /* cfg.lod_error (HSPLAT), Q16.16 8-bit LSB; 0 = never */
} target_scene;

extern const target_scene target_scenes[];
extern const size_t target_scene_count;

/* Fills points (room for 8) with the TF family scaled to the voxel type; returns the count. */
size_t target_scene_tf(target_tf tf, qvr_voxel_type type, qvr_tf_point *points);

#endif
