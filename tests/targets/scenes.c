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
#define VB QVR_METHOD_VBUFFER
#define SPLAT QVR_METHOD_SPLAT
#define HSPLAT QVR_METHOD_HSPLAT
#define GAUSS QVR_KERNEL_GAUSS
#define CONE QVR_KERNEL_CONE
/* The splatting fields of a ray-casting scene (the config's defaults), and no shading: */
#define NO_SPLAT GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_NONE
#define SABQ QVR_PIXEL_SABELLA_Q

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
    SPLAT_SCENES_FOR(vol, tfam, az, el),                                                         \
    SHADE_SCENES_FOR(vol, tfam, az, el),                                                         \
    SABELLA_SCENES_FOR(vol, tfam, az, el),                                                       \
    VBUFFER_SCENES_FOR(vol, tfam, az, el)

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
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_NONE},                                                 \
    {vol "-c64-splat-cone", vol, 64, 48, RGB565, SPLAT, UNI, F2B, PERSP, false, tfam, az + 135, el - 30, 0, 2, \
     CONE, 0, 2, 0, SHADING_NONE, SABELLA_NONE},                                                  \
    {vol "-g64-hsplat-e4", vol, 64, 64, GRAY8, HSPLAT, UNI, F2B, PERSP, false, tfam, az + 60, el + 15, 0, 8, \
     GAUSS, 0, 0, Q16(4), SHADING_NONE, SABELLA_NONE},                                            \
    {vol "-c160-splat-band1", vol, 160, 120, RGB565, SPLAT, UNI, F2B, ORTHO, false, tfam, az - 40, el + 5, 0, 1, \
     GAUSS, Q16(2.4), 1, 0, SHADING_NONE, SABELLA_NONE}

/* Shading (issue 12), the same volumes and TFs, uniform steps (shading is ray casting only):
 * the headlight with central differences on the fly, RGBA16 (every bit of the shaded colour is
 * compared); Sobel gradients precomputed into working memory with two camera lights, under
 * perspective, back to front; single scattering with a world light and the light grid every 4
 * voxels; a 2D TF (value x gradient magnitude, built by target_scene_tf2d) with other lighting.
 * On the micro:bit (about 14 KB free) the u8 volumes' on-the-fly scene fits (its 48x48 RGBA16
 * strip of 8 rows is 3 KB; shading on the fly needs no more working memory: qvr_mem_required 8.9
 * KB) and so does ml41's scattering (its light grid every 4 voxels, 11^3 x 2 B; 9.0 KB in all);
 * the precomputed normals (4 B per voxel: 276-688 KB), the 2D TF (its 68 KB table and the core's
 * 119 KB of tables per node), brain64's light grid (14.5 KB in all) and every ml41u16 scene (its
 * u16 TF tables) do not, and are skipped by the NEED > HAVE check (SKIP in run.sh). */
#define SHADE_SCENES_FOR(vol, tfam, az, el)                                                      \
    {vol "-rgba16-shade", vol, 48, 48, RGBA16, EA, UNI, F2B, ORTHO, false, tfam, az, el, 0, 8,     \
     GAUSS, 0, 0, 0, SHADING_CENTRAL_FLY, SABELLA_NONE},                                          \
    {vol "-c64-shade-sobel-pre", vol, 64, 48, RGB565, EA, UNI, B2F, PERSP, false, tfam, az + 60, el + 15, 0, 4, \
     GAUSS, 0, 0, 0, SHADING_SOBEL_PRE, SABELLA_NONE},                                            \
    {vol "-g64-scatter", vol, 64, 64, GRAY8, EA, UNI, F2B, ORTHO, false, tfam, az - 40, el + 5, 0, 8, \
     GAUSS, 0, 0, 0, SHADING_SCATTER, SABELLA_NONE},                                              \
    {vol "-rgb888-tf2d", vol, 48, 40, RGB888, EA, UNI, F2B, ORTHO, false, tfam, az + 135, el - 30, 0, 3, \
     GAUSS, 0, 0, 0, SHADING_TF2D, SABELLA_NONE}

/* Sabella's quantities and colour mapping (issue 13), the same volumes (Sabella reads the voxel
 * value, not the TF): the records themselves (QVR_PIXEL_SABELLA_Q, 16 bytes per pixel, every field
 * compared) with the uniform scheme front to back and with the cell scheme back to front under
 * perspective; the MDI mapping with the defaults (RGB888) and MCI with target_sabella_curves
 * (RGB565, dithered); and the same two frames through qvr_sabella_remap: per strip (the sink
 * re-maps each strip of records into one strip of pixels) and from a whole frame of records. A
 * re-mapped scene's bytes must equal those of the mapped scene of the same name without "-remap"
 * (target_test.c renders that frame too and compares the hashes on the board itself); the strip
 * scene's strips are 2 rows, its twin's 4, so the bytes are also shown not to depend on them.
 * q-uni, rgb888-mdi and rgb888-mdi-remap share a geometry (64x48, uniform, front to back, strips of
 * 4 rows): make bench-targets counts a quantity render, a mapped render and a re-map of the same
 * frame there (BENCH_KINDS). On the micro:bit (about 14 KB free) a strip of 4 rows of 64 records
 * (4 KB) fits and so does every mapped scene; the strip re-map holds two strips of records (the
 * context's and qvr_render_rows' worker memory), so its strips are 2 rows (2 x 2 KB); a whole
 * frame of records (64x48x16 = 48 KB) does not fit, and that scene is skipped by the NEED > HAVE
 * check (SKIP in run.sh), as is the cell scheme's (its pre-integration tables). */
#define SABELLA_SCENES_FOR(vol, tfam, az, el)                                                    \
    {vol "-q-uni", vol, 64, 48, SABQ, SAB, UNI, F2B, ORTHO, false, tfam, az, el, 0, 4,            \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_RECORDS},                                              \
    {vol "-q-cell-b2f", vol, 40, 40, SABQ, SAB, CELL, B2F, PERSP, false, tfam, az + 60, el + 15, 0, 3, \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_RECORDS},                                              \
    {vol "-rgb888-mdi", vol, 64, 48, RGB888, SAB, UNI, F2B, ORTHO, false, tfam, az, el, 0, 4,     \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_MDI},                                                  \
    {vol "-c64-mci", vol, 64, 48, RGB565, SAB, UNI, F2B, PERSP, true, tfam, az + 135, el - 30, Q16(0.5), 4, \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_MCI_CURVES},                                           \
    {vol "-c64-mci-remap", vol, 64, 48, RGB565, SAB, UNI, F2B, PERSP, true, tfam, az + 135, el - 30, Q16(0.5), 2, \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_MCI_REMAP_STRIP},                                      \
    {vol "-rgb888-mdi-remap", vol, 64, 48, RGB888, SAB, UNI, F2B, ORTHO, false, tfam, az, el, 0, 4, \
     GAUSS, 0, 0, 0, SHADING_NONE, SABELLA_MDI_REMAP_FRAME}

/* The V-buffer (issue 14), the same volumes and TFs. Its defining property is checked on every
 * target: target_test.c also renders each V-buffer scene with the cell-scheme ray caster (method
 * QVR_METHOD_EMISSION_ABSORPTION, integration QVR_INTEGRATE_CELL, every other setting the same)
 * and fails the scene unless the two frames hash the same; and the frame itself is compared with
 * the x86-64 host's like every other. g64-vb and c160-vb are g64-cell and c160-cell (orthographic
 * GRAY8 and perspective RGB565, front to back) rendered by the V-buffer, the whole frame in one
 * band: make bench-targets counts both methods on the same frames; g64-vb-band4 is g64-vb in bands
 * of 4 rows (each band visits the blocks and cells whose projection reaches it). Then the other
 * options once each: RGB565 dithered (orthographic, strips of 4 rows), back to front under
 * perspective into RGB888 (strips of 3), and back to front under perspective in bands of one row
 * into RGBA16 (every bit of the accumulated colour compared; strips of 8 rows, so a strip spans 8
 * bands). Every scene keeps the default early termination and block leaping. A band pixel costs
 * QVR_VBUFFER_PIXEL_BYTES (112) of working memory on top of the cell scheme's tables (64x64 in
 * one band: 448 KiB; 160x120: 2.1 MB; a band of one 40-pixel row: 4.4 KB): every board but the
 * micro:bit has megabytes, and the micro:bit (about 11.8 KB free) cannot hold the cell scheme's
 * tables alone (the cell scenes need 16.6-17.6 KB), so it skips all of them for RAM, whatever the
 * band. ml41u16's scenes run in the tf16-8 configuration too (make test-targets). */
#define VBUFFER_SCENES_FOR(vol, tfam, az, el)                                                    \
    {vol "-g64-vb", vol, 64, 64, GRAY8, VB, CELL, F2B, ORTHO, false, tfam, az, el, 0, 0, NO_SPLAT},        \
    {vol "-c160-vb", vol, 160, 120, RGB565, VB, CELL, F2B, PERSP, false, tfam, az, el, 0, 0, NO_SPLAT},    \
    {vol "-g64-vb-band4", vol, 64, 64, GRAY8, VB, CELL, F2B, ORTHO, false, tfam, az, el, 0, 0,             \
     GAUSS, 0, 4, 0, SHADING_NONE, SABELLA_NONE},                                                 \
    {vol "-c64-vb-dither", vol, 64, 48, RGB565, VB, CELL, F2B, ORTHO, true, tfam, az + 60, el + 25, 0, 4, NO_SPLAT}, \
    {vol "-rgb888-vb-b2f", vol, 48, 40, RGB888, VB, CELL, B2F, PERSP, false, tfam, az + 135, el - 30, 0, 3, NO_SPLAT}, \
    {vol "-rgba16-vb-b2f-band1", vol, 40, 40, RGBA16, VB, CELL, B2F, PERSP, false, tfam, az - 40, el + 5, 0, 8, \
     GAUSS, 0, 1, 0, SHADING_NONE, SABELLA_NONE}

/* Hue 270 (violet) -> 20 (orange) over M in [0.05, 0.95], bent towards the dense end; saturation
 * 1 -> 0.15 over C in [0.2, 0.8] of 2R with a shoulder; value 0.05 -> 1 over tau I in [0, 0.9],
 * brightening the faint rays. */
const qvr_sabella_mapping target_sabella_curves = {
    {Q16(0.05), Q16(0.95), Q16(270), Q16(20), 3, {0, Q16(0.5), Q16(1)}, {0, Q16(0.7), Q16(1)}},
    {Q16(0.2), Q16(0.8), Q16(1), Q16(0.15), 4, {0, Q16(0.3), Q16(0.6), Q16(1)}, {0, Q16(0.1), Q16(0.8), Q16(1)}},
    {0, Q16(0.9), Q16(0.05), Q16(1), 3, {0, Q16(0.25), Q16(1)}, {0, Q16(0.5), Q16(1)}},
};

/* Only this image's volume (scenes.h): a third of the table in each firmware image. */
#if !defined(TARGET_SCENES_ONLY) || defined(TARGET_SCENES_ml41) || defined(TARGET_SCENES_ml41u16) || \
    defined(TARGET_SCENES_brain64)
#else
#error "TARGET_SCENES_ONLY needs TARGET_SCENES_ml41, _ml41u16 or _brain64"
#endif
const target_scene target_scenes[] = {
#if !defined(TARGET_SCENES_ONLY) || defined(TARGET_SCENES_ml41)
    SCENES_FOR("ml41", TF_RAMP, 30, 20),
#endif
#if !defined(TARGET_SCENES_ONLY) || defined(TARGET_SCENES_ml41u16)
    SCENES_FOR("ml41u16", TF_TENT, 210, -15),
#endif
#if !defined(TARGET_SCENES_ONLY) || defined(TARGET_SCENES_brain64)
    SCENES_FOR("brain64", TF_GRAY, 90, 10),
#endif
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

size_t target_scene_tf2d_bytes(void)
{
    return TARGET_TF2D_TABLE_BYTES;
}

/* UQ16.16 channel (65536 = 1.0) -> UQ0.16 (65535 = 1.0), rounded to nearest. */
static uint16_t to_uq16(uint32_t v)
{
    if (v >= 65536u)
        return 65535u;
    return (uint16_t)(((uint64_t)v * 65535u + 32768u) >> 16);
}

void target_scene_tf2d(target_tf tf, qvr_voxel_type type, uint16_t *rgba, qvr_tf2d *out)
{
    qvr_tf_point p[8];
    const size_t n = target_scene_tf(tf, type, p);
    for (uint32_t i = 0; i < QVR_TF2D_VALUE_NODES; i++) {
        /* value node i: voxel value i (u8) or i * 256 (u16), UQ24.8 like the TF points */
        const uint32_t x = (type == QVR_VOXEL_U16 ? i * 256u : i) << 8;
        uint32_t c[4];
        size_t k = 0;
        while (k + 1 < n && p[k + 1].value <= x)
            k++;
        const qvr_tf_point *a = &p[k], *b = &p[k + 1 < n ? k + 1 : k];
        const uint32_t span = b->value - a->value, t = x > a->value ? x - a->value : 0;
        const uint32_t ca[4] = {a->r, a->g, a->b, a->a}, cb[4] = {b->r, b->g, b->b, b->a};
        for (int ch = 0; ch < 4; ch++) { /* linear between the points, constant beyond the ends */
            if (span == 0 || x >= b->value)
                c[ch] = x >= b->value ? cb[ch] : ca[ch];
            else
                c[ch] = (uint32_t)(((int64_t)ca[ch] * (span - t) + (int64_t)cb[ch] * t + span / 2) / span);
        }
        for (uint32_t j = 0; j < QVR_TF2D_GRAD_NODES; j++) {
            uint16_t *node = rgba + 4u * ((size_t)j * QVR_TF2D_VALUE_NODES + i);
            const uint32_t blue = c[2] + j * 512u; /* + j/128 */
            node[0] = to_uq16(c[0]);
            node[1] = to_uq16(c[1]);
            node[2] = to_uq16(blue);
            node[3] = to_uq16(j >= 8 ? c[3] : c[3] * j / 8u);
        }
    }
    out->rgba = rgba;
    out->gmag_max = (type == QVR_VOXEL_U16 ? 48u * 257u : 48u) << 8;
}
