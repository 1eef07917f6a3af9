/*
 * scenes.h - the golden scene set rendered on all nine targets (tests/targets/target_test.c).
 * Every scene is pure integer data in the core's formats, so each target renders the very same
 * description. Which volume a firmware image carries is chosen at link time (one image per
 * volume, because a Cortex-M0 micro:bit has 256 KiB of flash); scenes name the volume they use,
 * and each image's table holds only its volume's scenes (mk/ports.mk compiles scenes.c once per
 * volume with -DTARGET_SCENES_ONLY -DTARGET_SCENES_<volume>; without them, every scene).
 */
#ifndef QVR_TARGET_SCENES_H
#define QVR_TARGET_SCENES_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

/* The transfer function families of the scene set (values scaled to the volume's voxel type). */
typedef enum { TF_RAMP = 0, TF_TENT = 1, TF_GRAY = 2 } target_tf;

/* Shading, scattering and 2D TFs (issue 12; QVR_ENABLE_SHADE, QVR_ENABLE_TF2D; emission-absorption
 * by ray casting only). tests/targets/target_test.c turns each into the configuration below. */
typedef enum {
    SHADING_NONE = 0,    /* the config's defaults: no shading */
    SHADING_CENTRAL_FLY, /* cfg.shade, central differences on the fly, the default lighting (one
                            headlight, ka 0.1, kd 0.9, ks 0.2, shininess 10) */
    SHADING_SOBEL_PRE,   /* cfg.shade, Sobel gradients precomputed by qvr_init into working memory
                            (QVR_NORMAL_BYTES per voxel), two camera lights (0,0 and 45,30) */
    SHADING_SCATTER,     /* cfg.scatter without shading: one world light (60,40), albedo 0.75,
                            the light grid every 4 voxels (qvr_light_volume) */
    SHADING_TF2D         /* cfg.tf2d (qvr_set_tf2d with target_scene_tf2d's table) and cfg.shade
                            with other lighting (ka 0.2, kd 0.7, ks 0.5, shininess 24) */
} target_shading;

/* Sabella's per-ray quantities and colour mapping (issue 13; QVR_ENABLE_SABELLA_MAP; method
 * QVR_METHOD_SABELLA). tests/targets/target_test.c turns each into the configuration below. */
typedef enum {
    SABELLA_NONE = 0,      /* no quantities: the Sabella method's grey image, or another method */
    SABELLA_RECORDS,       /* the scene's format is QVR_PIXEL_SABELLA_Q: the frame is the records
                              themselves (16 bytes per pixel, every field compared) */
    SABELLA_MDI,           /* cfg.sabella_map MDI with the default mapping (sabella_mapping NULL) */
    SABELLA_MCI_CURVES,    /* cfg.sabella_map MCI with target_sabella_curves (ranges and curves) */
    SABELLA_MCI_REMAP_STRIP, /* SABELLA_MCI_CURVES, but rendered as QVR_PIXEL_SABELLA_Q strips that
                              the sink re-maps one by one (qvr_sabella_remap) into one strip of
                              pixels: a board with RAM for a strip of records, not a frame */
    SABELLA_MDI_REMAP_FRAME  /* SABELLA_MDI, but the whole frame's records are kept in working
                              memory (width x height x 16 bytes) and then re-mapped strip by strip:
                              a re-colouring without casting a ray (bench mode: the re-map alone) */
} target_sabella;

/* Enumerations are stored as uint8_t and sizes as 16-bit fields: the table is part of every
 * firmware image, and the micro:bit's 256 KiB of flash also holds the brain64 volume. */
typedef struct {
    const char *name;      /* also the frame's file name: NAME.raw */
    const char *volume;    /* test_volume_name of the image that renders it */
    uint16_t width, height;
    uint8_t format;        /* qvr_pixel_format */
    uint8_t method;        /* qvr_method */
    uint8_t integration;   /* qvr_integration */
    uint8_t order;         /* qvr_order */
    uint8_t projection;    /* qvr_projection */
    bool dither;
    uint8_t tf;            /* target_tf */
    int16_t azimuth_deg, elevation_deg; /* whole degrees */
    qvr_q16 step;                       /* 0 = the config default */
    uint16_t strip_rows;                /* 0 = 8 */
    /* Splatting (QVR_METHOD_SPLAT, QVR_METHOD_HSPLAT only; all 0 for the ray-casting scenes,
     * which keep the config's defaults): */
    uint8_t kernel;                     /* cfg.splat_kernel (qvr_splat_kernel) */
    qvr_q16 splat_radius;               /* cfg.splat_radius, Q16.16 voxel steps; 0 = the kernel's default */
    uint16_t band_rows;                 /* rows per band of the object-order methods: cfg.splat_rows
                                           (splatting) or cfg.vbuffer_rows (QVR_METHOD_VBUFFER); 0 =
                                           the whole frame; 0 for the ray-casting scenes */
    qvr_q16 lod_error;                  /* cfg.lod_error (HSPLAT), Q16.16 8-bit LSB; 0 = never */
    uint8_t shading;                    /* target_shading: SHADING_NONE for every scene but the
                                           shaded ones */
    uint8_t sabella;                    /* target_sabella: SABELLA_NONE for every scene but those
                                           of Sabella's quantities */
} target_scene;

extern const target_scene target_scenes[];
extern const size_t target_scene_count;

/* The custom mapping of the SABELLA_MCI_* scenes: every channel with its own input range, an
 * output range (hue running from violet to orange, saturation not reaching 0, value from a floor)
 * and a curve of 3 or 4 points. Const data: a board may keep its mapping in flash. */
extern const qvr_sabella_mapping target_sabella_curves;

/* Fills points (room for 8) with the TF family scaled to the voxel type; returns the count. */
size_t target_scene_tf(target_tf tf, qvr_voxel_type type, qvr_tf_point *points);

/* The 2D TF of the SHADING_TF2D scenes: bytes of its table (4 x QVR_TF2D_VALUE_NODES x
 * QVR_TF2D_GRAD_NODES uint16_t, 67,848 B; built in working memory, since 66 KiB of const table
 * would not fit the micro:bit's flash beside its volume). */
#define TARGET_TF2D_TABLE_BYTES (4u * QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES * 2u)
size_t target_scene_tf2d_bytes(void);
/* Builds the 2D TF into rgba (target_scene_tf2d_bytes() bytes) and fills *tf: the 1D family's
 * colour and opacity at each value node, the opacity weighted by min(1, j/8) along the gradient
 * nodes j (Levoy's boundary emphasis: homogeneous regions fade) and the blue channel raised by
 * j/128 (so the gradient axis's colour interpolation shows in the frame); |g| of the last
 * gradient node 48 value units per spacing for u8 volumes, 48 x 257 for u16. Integer only. */
void target_scene_tf2d(target_tf tf, qvr_voxel_type type, uint16_t *rgba, qvr_tf2d *out);

#endif
