/*
 * scene.h - the host program's description of one rendering: the volume (as the core sees it,
 * after loading and windowing), the transfer function, the camera and the render configuration,
 * all in the core's integer formats. The fixed-point core and the double-precision reference both
 * render from this one description, so they describe exactly the same scene: the user's decimal
 * options are quantised once, here, and the reference converts the quantised values back to double.
 */
#ifndef QVR_HOST_SCENE_H
#define QVR_HOST_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

typedef struct {
    qvr_volume vol;          /* vol.voxels points at voxel_storage */
    void *voxel_storage;     /* malloc'd, owned by the scene (scene_free) */
    qvr_tf_point tf[QVR_MAX_TF_POINTS];
    size_t tf_n;             /* the 1D TF (with cfg.tf2d unused by the core: --iso's source) */
    qvr_tf2d tf2d;           /* cfg.tf2d: the 2D TF; tf2d.rgba points at tf2d_storage */
    uint16_t *tf2d_storage;  /* malloc'd, owned by the scene (scene_free); NULL without cfg.tf2d */
    qvr_camera cam;
    qvr_render_config cfg;
    qvr_sabella_mapping sabella_mapping; /* with cfg.sabella_map: cfg.sabella_mapping points at
                                the mapping of the scene it was made for (a copy of the scene
                                shares its original's: re-point it to change the mapping) */
    char name[64];           /* demo name or file base name, for messages and bench rows */
} scene_desc;

/* Converts a double to Q16.16 with rounding; 0 on success, -1 if out of range. */
int scene_to_q16(double x, qvr_q16 *out);

/* The bounding-sphere radius R of a volume, in world units, from its quantised spacing
 * (see qvr.h). Used by the host to convert --distance and --view-height to multiples of R. */
double scene_radius(const qvr_volume *vol);

/* Frees what the scene owns; safe on a zeroed scene. */
void scene_free(scene_desc *s);

/* The scene's TF into an initialised context: qvr_set_tf2d with cfg.tf2d, else qvr_set_tf. */
qvr_status scene_set_tf(qvr_context *ctx, const scene_desc *s);

/* With cfg.scatter, the light-attenuation grid for camera cam (qvr_light_volume), after every
 * TF change and, when scene_light_follows_camera(), for every new camera; QVR_OK without
 * scattering. stats (may be NULL) gets the shadow samples. */
qvr_status scene_light(qvr_context *ctx, const scene_desc *s, const qvr_camera *cam,
                       qvr_stats *stats);

/* True if the scene scatters a light fixed to the camera (its grid depends on the camera). */
bool scene_light_follows_camera(const scene_desc *s);

/*
 * Renders the scene with the fixed-point core into out (width*height*qvr_pixel_bytes(format)
 * bytes, rows top-down, tightly packed). Returns QVR_OK or the core's status.
 */
qvr_status scene_render_core(const scene_desc *s, void *out, qvr_stats *stats);

/* How scene_render_run() renders, and what it measured (CLOCK_MONOTONIC). */
typedef struct {
    uint32_t threads;         /* in: workers of the render pool (render_pool.h); 0 = 1 */
    uint32_t repeat;          /* in: frames rendered with the same context; 0 = 1 */
    double setup_ms;          /* out: qvr_init + qvr_set_tf or qvr_set_tf2d (min-max blocks,
                                 precomputed normals, TF tables) + qvr_light_volume (the
                                 light-attenuation grid of --scatter) */
    double render_ms_median;  /* out: the median frame time of the repeat frames */
    double set_tf_ms;         /* out: qvr_set_tf alone (TF tables, transparent-block flags and,
                                 for QVR_METHOD_HSPLAT, the pyramid it rebuilds) */
    size_t mem_bytes;         /* out: qvr_mem_required: the context's working memory (blocks,
                                 TF tables, the hsplat pyramid, one worker's memory); the render
                                 pool's workers have their own on top (render_pool.h) */
} scene_run;

/*
 * scene_render_core with run->threads workers on one shared context, the frame rendered
 * run->repeat times (the image and stats are the last frame's; every frame is the same; the
 * light grid is made once, and stats->shadow_samples counts its shadow samples).
 * run may be NULL (one thread, one frame).
 */
qvr_status scene_render_run(const scene_desc *s, void *out, qvr_stats *stats, scene_run *run);

#endif
