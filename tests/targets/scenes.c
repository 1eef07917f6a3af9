/* scenes.c - the golden scene set (see scenes.h). Add a method's scenes here when it lands. */
#include "scenes.h"

#define Q16(x) ((qvr_q16)((x) * 65536))
#define EA QVR_METHOD_EMISSION_ABSORPTION
#define SAB QVR_METHOD_SABELLA
#define MIP QVR_METHOD_MIP
#define UNI QVR_INTEGRATE_UNIFORM
#define CELL QVR_INTEGRATE_CELL
#define F2B QVR_ORDER_FRONT_TO_BACK
#define B2F QVR_ORDER_BACK_TO_FRONT
#define ORTHO QVR_ORTHOGRAPHIC
#define PERSP QVR_PERSPECTIVE
#define GRAY8 QVR_PIXEL_GRAY8
#define RGB565 QVR_PIXEL_RGB565
#define RGB888 QVR_PIXEL_RGB888
#define RGBA16 QVR_PIXEL_RGBA16
#define SPLAT QVR_METHOD_SPLAT
#define HSPLAT QVR_METHOD_HSPLAT
#define GAUSS QVR_KERNEL_GAUSS
#define CONE QVR_KERNEL_CONE
/* The splatting fields of a ray-casting scene: the config's defaults. */
#define NO_SPLAT GAUSS, 0, 0, 0

/* The set for one volume: 64x64 GRAY8 and 160x120 RGB565, both integration schemes and MIP, plus
 * the other options once each (perspective, back to front, dithering, RGB888, RGBA16, Sabella).
 * Strip heights vary (1, 3, 4, 8 and the whole frame) to cover the strip logic; they are chosen so
 * that every u8 ray-casting scene but the cell scheme's fits the micro:bit's 16 KiB RAM. */
#define SCENES_FOR(vol, tfam, az, el)                                                            \
    {vol "-g64-uni", vol, 64, 64, GRAY8, EA, UNI, F2B, ORTHO, false, tfam, az, el, 0, 0, NO_SPLAT},         \
    {vol "-g64-cell", vol, 64, 64, GRAY8, EA, CELL, F2B, ORTHO, false, tfam, az, el, 0, 0, NO_SPLAT},       \
    {vol "-g64-mip", vol, 64, 64, GRAY8, MIP, UNI, F2B, ORTHO, false, tfam, az, el, 0, 64, NO_SPLAT},       \
    {vol "-c160-uni", vol, 160, 120, RGB565, EA, UNI, F2B, PERSP, false, tfam, az, el, 0, 0, NO_SPLAT},     \
    {vol "-c160-cell", vol, 160, 120, RGB565, EA, CELL, F2B, PERSP, false, tfam, az, el, 0, 0, NO_SPLAT},   \
    {vol "-c160-mip", vol, 160, 120, RGB565, MIP, UNI, F2B, PERSP, false, tfam, az, el, 0, 0, NO_SPLAT},    \
    {vol "-c160-b2f", vol, 160, 120, RGB565, EA, UNI, B2F, ORTHO, false, tfam, az + 60, el, 0, 4, NO_SPLAT}, \
    {vol "-c160-dither", vol, 160, 120, RGB565, EA, UNI, F2B, ORTHO, true, tfam, az, el + 25, 0, 1, NO_SPLAT},  \
    {vol "-rgb888-half", vol, 48, 40, RGB888, EA, UNI, F2B, PERSP, false, tfam, az + 135, el - 30, Q16(0.5), 3, NO_SPLAT}, \
    {vol "-rgba16", vol, 40, 40, RGBA16, EA, UNI, F2B, ORTHO, false, tfam, az, el, 0, 8, NO_SPLAT},        \
    {vol "-g64-sabella", vol, 64, 64, GRAY8, SAB, UNI, F2B, ORTHO, false, tfam, az, el, 0, 0, NO_SPLAT}, \
    SPLAT_SCENES_FOR(vol, tfam, az, el)

/* Splatting (issue 11), the same volumes and TFs: the flat splatter with the Gaussian kernel,
 * orthographic, the whole frame in one band (RGBA16: every bit of the accumulated colour is
 * compared); the cone kernel under perspective in bands of 2 rows; the hierarchy at lod_error 4
 * LSB under perspective; and a board with one strip of RAM: 160x120 RGB565 in 120 bands of one row
 * (every band re-traverses the voxels that reach it), with a non-default radius (2.4 voxels).
 * Band memory is QVR_SPLAT_PIXEL_BYTES (32) per band pixel: the full 64x64 frame needs 128 KiB and
 * the hierarchy its pyramid (260-600 KB for these volumes), so on the micro:bit (about 14 KB free)
 * those two are skipped by the NEED > HAVE check (SKIP in run.sh); the 2-row 64x48 band (4 KB,
 * qvr_mem_required 9.1-10.4 KB for the u8 volumes) and the one-row 160-pixel band (5 KB, 10.2-11.5
 * KB) are sized to run there. Splatting has no step and no integration scheme: step 0 (the
 * default) and UNI. */
#define SPLAT_SCENES_FOR(vol, tfam, az, el)                                                      \
    {vol "-rgba16-splat-gauss", vol, 64, 64, RGBA16, SPLAT, UNI, F2B, ORTHO, false, tfam, az, el, 0, 8,  \
     GAUSS, 0, 0, 0},                                                                             \
    {vol "-c64-splat-cone", vol, 64, 48, RGB565, SPLAT, UNI, F2B, PERSP, false, tfam, az + 135, el - 30, 0, 2, \
     CONE, 0, 2, 0},                                                                              \
    {vol "-g64-hsplat-e4", vol, 64, 64, GRAY8, HSPLAT, UNI, F2B, PERSP, false, tfam, az + 60, el + 15, 0, 8, \
     GAUSS, 0, 0, Q16(4)},                                                                        \
    {vol "-c160-splat-band1", vol, 160, 120, RGB565, SPLAT, UNI, F2B, ORTHO, false, tfam, az - 40, el + 5, 0, 1, \
     GAUSS, Q16(2.4), 1, 0}

const target_scene target_scenes[] = {
    SCENES_FOR("ml41", TF_RAMP, 30, 20),
    SCENES_FOR("ml41u16", TF_TENT, 210, -15),
    SCENES_FOR("brain64", TF_GRAY, 90, 10),
};
const size_t target_scene_count = sizeof target_scenes / sizeof target_scenes[0];

size_t target_scene_tf(target_tf tf, qvr_voxel_type type, qvr_tf_point *p)
{
    /* Control points for u8 values; u16 volumes (u8 * 257) get the values times 257. */
    static const qvr_tf_point ramp[] = {
        /* vtk-ramp: blue at 0, green at 128, red at 255; alpha 0 up to 80, 0.3 at 160, 0.8 at 255 */
        {0, 0, 0, 65536, 0},
        {80, 0, 40960, 24576, 0},
        {128, 0, 65536, 0, 9830},
        {160, 16384, 49152, 0, 19661},
        {255, 65536, 0, 0, 52429},
    };
    static const qvr_tf_point tent[] = {
        /* vtk-tent: alpha 0 at 100, 0.5 at 128, 0 at 156, colours as above */
        {0, 0, 0, 65536, 0},
        {100, 0, 51200, 14336, 0},
        {128, 0, 65536, 0, 32768},
        {156, 14336, 51200, 0, 0},
        {255, 65536, 0, 0, 0},
    };
    static const qvr_tf_point gray[] = {
        /* an MRI-like grey ramp: air transparent, tissue faint, bright structures denser */
        {0, 0, 0, 0, 0},
        {40, 13107, 13107, 13107, 0},
        {90, 39322, 36045, 32768, 3277},
        {200, 65536, 62259, 58982, 26214},
        {255, 65536, 65536, 65536, 39322},
    };
    const qvr_tf_point *src = tf == TF_RAMP ? ramp : tf == TF_TENT ? tent : gray;
    size_t n = 5;
    for (size_t i = 0; i < n; i++) {
        p[i] = src[i];
        uint32_t v = src[i].value * (type == QVR_VOXEL_U16 ? 257u : 1u);
        p[i].value = v << 8; /* UQ24.8 */
    }
    return n;
}
