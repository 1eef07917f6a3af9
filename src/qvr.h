/*
 * qvr.h - public API of the qvr fixed-point direct volume rendering core.
 *
 * Freestanding C99: only <stdint.h>, <stddef.h>, <stdbool.h>. Integer arithmetic only, no
 * allocation (the caller hands in working memory, sized by qvr_mem_required()), no I/O.
 *
 * Fixed-point notation (CMSIS style): Qm.n is a signed value with m integer bits (sign included)
 * and n fraction bits; UQm.n is unsigned. A Q16.16 value x stands for x / 65536.
 *
 * Coordinate conventions (shared with the host program and the double-precision reference):
 *  - World space: voxel (i,j,k) has its centre at ((i-(nx-1)/2)*sx, (j-(ny-1)/2)*sy,
 *    (k-(nz-1)/2)*sz). The field is the trilinear interpolant of the voxel centres; the domain is
 *    the box spanned by the voxel centres; outside it the volume is empty.
 *  - R, the bounding-sphere radius, is 0.5*sqrt(sum(((n_a-1)*s_a)^2)); when that is 0 (a single
 *    voxel) R = 0.5*max(s_a). Camera distances and view heights are given in multiples of R so that
 *    any volume size fits the fixed-point camera formats.
 *  - Orbit camera: target at the origin, up = +Z, eye = d*(cos e sin a, -cos e cos a, sin e).
 *    forward = -eye/|eye|, right = normalize(forward x Z) (at e = +-90: (cos a, sin a, 0)),
 *    up = right x forward. Pixel (px,py), (0,0) top-left: u = 2(px+0.5)/W - 1, v = 1 - 2(py+0.5)/H.
 *    Orthographic: ray origin eye + u*(Hv*W/H)/2*right + v*(Hv/2)*up, direction forward.
 *    Perspective: origin eye, direction forward + u*tan(fov/2)*(W/H)*right + v*tan(fov/2)*up.
 *  - Emission-absorption: sigma(s) = -ln(1 - alpha_TF(f(s))) / unit_distance, emitted colour
 *    c_TF * sigma (premultiplied); I = int c sigma exp(-int sigma) ds + bg * exp(-tau_total).
 *    alpha_TF is clamped to at most 1 - 2^-16 (sigma <= 16 ln 2 per unit distance), in the core and
 *    in the reference alike. Distances s are in unit distances (cfg.unit_distance times the
 *    smallest spacing).
 *  - Sabella: rho = f / f_max (f_max = 255 for u8, 65535 for u16), g = rho^gamma, extinction
 *    sigma = min(tau*g, 16 ln 2) per unit distance (the same clamp as above), emission sigma/tau,
 *    so B = int (sigma/tau) exp(-int sigma) ds = (1 - T)/tau, T = exp(-int sigma): Sabella's
 *    B = int g exp(-tau int g) ds wherever tau*g <= 16 ln 2. Output: grey premultiplied colour
 *    min(B, 1) in r, g and b, alpha = 1 - T; composited as min(1, grey + bg*T).
 *  - MIP: m = max of f along the ray inside the domain; output colour c_TF(m)*a_TF(m), alpha
 *    a_TF(m) (no length correction); rays that miss the domain give 0.
 *  - Composited output x = C + bg*(1 - A) per channel; 8-bit output is round(255 x).
 *  - A volume with a single voxel along an axis has no cells (the domain has no interior):
 *    every method renders it empty, in the core and the reference alike.
 *  - TF: a repeated control-point value is a step; at that value the later point counts. The
 *    alpha clamp (1 - 2^-16) applies to MIP output too.
 *  - Sabella exposure E (cfg.sabella_exposure, default 1): the grey output is min(E*B, 1).
 *  - Shading (cfg.shade, QVR_ENABLE_SHADE; emission-absorption by ray casting only). Voxel
 *    gradients, indices clamped to the grid per axis (the border voxel repeats):
 *      central: D_x(i,j,k) = v(i+1,j,k) - v(i-1,j,k), gradient D/2 per index step;
 *      Sobel:   D_x = sum_{b,c in -1..1} w_b w_c (v(i+1,j+b,k+c) - v(i-1,j+b,k+c)), w = (1,2,1),
 *               gradient D/32 per index step (a linear field gives the central difference);
 *    y and z alike. The gradient at a point is the trilinear interpolant of the voxel gradients
 *    (same cell and fractions as the value, clamped alike). World gradient, in value units per
 *    smallest spacing: g_a = grad_a * s_min / s_a. Precomputed normals (QVR_NORMALS_PRECOMPUTED)
 *    store per voxel m = round(255 |g| / g_max) and n = round(127 g / |g|) per component (g_max
 *    the largest |g| of the volume) and interpolate the stored n*m*g_max/(255*127) instead.
 *    Normal N = g/|g|, turned to face the viewer (N.V >= 0; V the unit vector from the sample to
 *    the eye: -forward orthographic, minus the ray's direction in perspective). Light l with
 *    direction L_l (unit, towards the light): world light (cos e sin a, -cos e cos a, sin e);
 *    camera light cos e sin a right + sin e up - cos e cos a forward (0,0 = the headlight).
 *    H_l = (L_l + V)/|L_l + V|. D_l = max(0, N.L_l), S_l = max(0, N.H_l)^n where N.L_l > 0,
 *    else 0; |g| = 0: D_l = S_l = 0. The TF colour c becomes, per channel,
 *      c' = min(1, ka c + sum_l T_l (kd D_l c + ks S_l))
 *    with T_l = 1 without scattering. A sample is shaded where its colour is evaluated: the
 *    midpoint sample of a uniform step, the midpoint of a cell segment or pre-integrated step.
 *  - Scattering (cfg.scatter, QVR_ENABLE_SHADE): extinction sigma_t = sigma = sigma_a + sigma_s,
 *    sigma_s = a sigma_t (albedo a = cfg.albedo). T_l(x) = exp(-int_0^inf sigma(x + s L_l) ds)
 *    (s in unit distances, the volume empty outside its domain). The colour becomes
 *      shaded:   c' = min(1, ka c + sum_l ((1-a) + a T_l) (kd D_l c + ks S_l))
 *      unshaded: c' = min(1, c ((1-a) + a sum_l T_l))
 *    (the unscattered part keeps the light unattenuated; a = 1 is pure single scattering with
 *    volumetric shadows). The core reads T_l from a light-attenuation grid (qvr_light_volume():
 *    one shadow ray per grid point every 2^cfg.light_grid_log2 voxels, interpolated trilinearly).
 *  - Sabella's per-ray quantities (cfg.sabella_map or the QVR_PIXEL_SABELLA_Q format,
 *    QVR_ENABLE_SABELLA_MAP; method QVR_METHOD_SABELLA, ray casting). Along a ray, t is the
 *    distance from the ray's entry into the domain (front end, whatever the compositing order)
 *    and rho the density of the Sabella model above. Each scheme's own discretisation of rho
 *    gives the quantities: the uniform scheme its midpoint samples (weight = the sample's step,
 *    the last one shorter), pre-integration and the cell scheme rho linear between their points
 *    (segment ends). Then
 *      M = the largest rho (a sample, or a segment end), D = its t (ties: the nearest),
 *      S = int rho ds (mass, unit distances), C = int t rho ds / S (0 when S = 0),
 *      I = B of the model above (tau I = 1 - T).
 *    Early termination (cfg.ert, front to back) ends I's accumulation only: M, D, S and C still
 *    cover the whole ray unless cfg.sabella_stop_all, which stops the whole ray (they then
 *    describe only its part before the stop). Transparent blocks are those with rho = 0, so
 *    leaping never changes a quantity. A pixel's record is qvr_sabella_q.
 *  - Sabella's colour mapping (cfg.sabella_map MDI: (M, D, I) -> (H, S, V); MCI: (M, C, I)).
 *    Per channel (qvr_sabella_channel): x the channel's input (hue: M; saturation: D or C as a
 *    fraction of 2R; value: tau I), u = clamp((x - in_lo) / (in_hi - in_lo), 0, 1),
 *    y = curve(u) (piecewise linear through the curve's points; identity without points),
 *    out = out_lo + (out_hi - out_lo) y. Defaults (qvr_sabella_mapping_default): hue from 240
 *    (blue) at M = 0 to 0 (red) at M = 1; saturation 1 at D = 0 down to 0 at D = 2R ("white
 *    fog"); value tau I (0..1). HSV -> RGB (hue in degrees, h = H/60, i = floor(h) mod 6,
 *    f = h - floor(h); p = V(1-S), q = V(1-Sf), t = V(1-S(1-f)); (V,t,p), (q,V,p), (p,V,t),
 *    (p,q,V), (t,p,V), (V,p,q) for i = 0..5). The pixel is x = rgb + bg (1 - V) per channel
 *    (capped at 1), then the format's conversion; RGBA16 keeps rgb with alpha V.
 *  - 2D TF (cfg.tf2d, QVR_ENABLE_TF2D; qvr_set_tf2d instead of qvr_set_tf): opacity and colour
 *    are bilinear in (value, |g|) between the table's nodes (qvr_tf2d), constant beyond the last
 *    node of each axis; |g| is the world gradient magnitude above (same operator and normals).
 */
#ifndef QVR_H
#define QVR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "qvr_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Q16.16 signed fixed point: value = raw / 65536. */
typedef int32_t qvr_q16;
#define QVR_Q16_ONE ((qvr_q16)65536)

/** Status codes, returned by every function that can fail (the queries and constructors
 *  qvr_config_default, qvr_camera_default, qvr_mem_required, qvr_context_size,
 *  qvr_worker_mem_required, qvr_row_granule, qvr_pixel_bytes and qvr_status_str return their
 *  value; the size queries return 0 for invalid arguments); QVR_OK is 0. */
typedef enum {
    QVR_OK = 0,
    QVR_ERR_NULL,       /**< a required pointer argument is NULL */
    QVR_ERR_DIMS,       /**< a volume dimension is 0 or above QVR_MAX_DIM */
    QVR_ERR_SPACING,    /**< a voxel spacing is not in (0, QVR_MAX_SPACING] */
    QVR_ERR_VOXEL_TYPE, /**< unknown voxel type */
    QVR_ERR_IMAGE_SIZE, /**< image width or height is 0 or above QVR_MAX_IMAGE_DIM */
    QVR_ERR_STRIP,      /**< strip height is 0 or taller than the image */
    QVR_ERR_FORMAT,     /**< unknown pixel format */
    QVR_ERR_CAMERA,     /**< degenerate camera: fov not in [1,170] degrees, view height <= 0 */
    QVR_ERR_TF,         /**< transfer function: no points, values not ascending, channel > 1 */
    QVR_ERR_PARAM,      /**< other parameter out of range (step, ert, gamma, tau, method...) */
    QVR_ERR_MEM,        /**< working memory too small */
    QVR_ERR_STATE,      /**< call order: render before init or before a transfer function */
    QVR_ERR_SINK_ABORT  /**< the sink returned false; rendering stopped */
} qvr_status;

/** Voxel storage types. u16 voxels are in the target's native byte order. */
typedef enum { QVR_VOXEL_U8 = 0, QVR_VOXEL_U16 = 1 } qvr_voxel_type;

/**
 * A volume in caller memory: voxel (i,j,k) is at index i + nx*(j + ny*k).
 * spacing[]: world units per voxel step along x, y, z, Q16.16, in (0, QVR_MAX_SPACING], with
 * largest / smallest <= QVR_MAX_ANISOTROPY.
 */
typedef struct {
    const void *voxels;
    qvr_voxel_type type;
    uint32_t nx, ny, nz;   /**< 1..QVR_MAX_DIM each */
    qvr_q16 spacing[3];
    /**
     * Optional: the min-max blocks precomputed (`qvr export-c --blocks` writes them as a const
     * array beside the voxels, so firmware keeps them in flash): for each block in raster order
     * (x fastest; ceil((n-1)/2^QVR_BLOCK_LOG2) blocks per axis, at least 1) the minimum and
     * maximum voxel value over the voxels [b*B, b*B+B] of its cells, clipped to the volume
     * (B = 2^QVR_BLOCK_LOG2). NULL (the default of every initialiser that omits it): qvr_init
     * builds them in working memory. Trusted like the voxels: a table that does not match them
     * gives a wrong image, never an access outside the tables.
     */
    const uint16_t *block_minmax;
} qvr_volume;

/**
 * One transfer-function control point. The TF is piecewise linear between points (ascending by
 * value) and constant beyond the end points.
 * value: voxel value as the core sees it, UQ24.8 (0..255 for u8, 0..65535 for u16, times 256).
 * r, g, b, a: UQ16.16 in [0, 65536] (65536 = 1.0). a is opacity per unit distance.
 */
typedef struct {
    uint32_t value;
    uint32_t r, g, b, a;
} qvr_tf_point;

typedef enum { QVR_ORTHOGRAPHIC = 0, QVR_PERSPECTIVE = 1 } qvr_projection;

/**
 * Orbit camera, all Q16.16.
 * azimuth_deg, elevation_deg: degrees, any value (reduced modulo 360).
 * distance_r: eye distance from the target in multiples of R; 0 = default
 *   (perspective: 1/sin(fov/2), so the bounding sphere just fits; orthographic: 2).
 *   Must be in (0, 32767] otherwise (an eye exactly at the target is QVR_ERR_CAMERA).
 * fov_deg: perspective vertical field of view in [1, 170]; 0 = default 30.
 * view_height_r: orthographic view height in multiples of R, (0, 1024]; 0 = default 2 (the
 *   sphere's diameter).
 */
typedef struct {
    qvr_projection projection;
    qvr_q16 azimuth_deg;
    qvr_q16 elevation_deg;
    qvr_q16 distance_r;
    qvr_q16 fov_deg;
    qvr_q16 view_height_r;
} qvr_camera;

typedef enum {
    QVR_METHOD_EMISSION_ABSORPTION = 0, /**< Levoy classification + emission-absorption */
    QVR_METHOD_SABELLA = 1,             /**< Sabella: B = int rho^g exp(-tau int rho^g) */
    QVR_METHOD_MIP = 2,                 /**< maximum intensity projection through the TF */
    QVR_METHOD_SPLAT = 3,               /**< splatting (Westover): the emission-absorption model
                                             of method 0, in object order, one footprint per
                                             voxel, composited in sheets (QVR_ENABLE_SPLAT) */
    QVR_METHOD_HSPLAT = 4,              /**< hierarchical splatting (Laur and Hanrahan): a
                                             pyramid of mean classified nodes, a node drawn as one
                                             footprint where its error allows (QVR_ENABLE_HSPLAT) */
    QVR_METHOD_VBUFFER = 5              /**< the V-buffer (Upson and Keeler): the emission-
                                             absorption model of method 0 with the cell scheme's
                                             in-cell integral (integration QVR_INTEGRATE_CELL),
                                             the cells visited once each in visibility order and
                                             every pixel ray's segment in a cell integrated there
                                             into a per-pixel accumulator: the cell-scheme ray
                                             caster's image, byte for byte (QVR_ENABLE_VBUFFER) */
} qvr_method;

/** Splatting reconstruction kernels, isotropic in index space (voxel steps), radius R. */
typedef enum {
    QVR_KERNEL_GAUSS = 0, /**< Gaussian of standard deviation R/3, truncated at R (renormalised) */
    QVR_KERNEL_CONE = 1   /**< cone (radial tent) 1 - r/R for r < R */
} qvr_splat_kernel;

typedef enum {
    QVR_INTEGRATE_UNIFORM = 0, /**< uniform steps, trilinear samples, midpoint rule */
    QVR_INTEGRATE_CELL = 1,    /**< per DDA cell segment, pre-integrated linear interpolant */
    QVR_INTEGRATE_PREINT = 2   /**< uniform steps between trilinear samples, each segment
                                    pre-integrated with the field linear between its ends */
} qvr_integration;

typedef enum { QVR_ORDER_FRONT_TO_BACK = 0, QVR_ORDER_BACK_TO_FRONT = 1 } qvr_order;

/** Gradient operators (shading, 2D TFs): see the conventions at the top. */
typedef enum {
    QVR_GRADIENT_CENTRAL = 0, /**< central differences (6 neighbours per voxel) */
    QVR_GRADIENT_SOBEL = 1    /**< 3x3x3 Sobel (smoother; 18 neighbours per component) */
} qvr_gradient;

/** Where gradients come from. */
typedef enum {
    QVR_NORMALS_ON_THE_FLY = 0, /**< computed at each sample from the voxels around its cell */
    QVR_NORMALS_PRECOMPUTED = 1 /**< per voxel by qvr_init into working memory, quantised
                                     (QVR_NORMAL_BYTES per voxel: 3 x int8 normal, u8 magnitude) */
} qvr_normals;
#define QVR_NORMAL_BYTES 4u

/** A directional light (shading and scattering). */
typedef struct {
    qvr_q16 azimuth_deg;   /**< degrees, any value */
    qvr_q16 elevation_deg; /**< degrees, [-90, 90] */
    bool world;            /**< fixed to the world (the orbit camera's convention: the light
                                stands where a camera at this azimuth and elevation would);
                                false: fixed to the camera (0,0 = from the eye) */
} qvr_light;
#define QVR_MAX_LIGHTS 2u
#define QVR_SHININESS_MAX ((qvr_q16)(128 * 65536))
#define QVR_LIGHT_GRID_LOG2_MAX 3u

/**
 * A 2D transfer function on (value, gradient magnitude), in caller memory (may be const flash):
 * QVR_TF2D_VALUE_NODES x QVR_TF2D_GRAD_NODES nodes, value fastest, each r, g, b, a in UQ0.16
 * (65535 = 1.0; a is opacity per unit distance, clamped to 1 - 2^-16 like the 1D TF's). Value
 * node i is at voxel value i (u8) or i * 256 (u16); gradient node j at |g| = j * gmag_max / 32.
 */
#define QVR_TF2D_VALUE_NODES 257u
#define QVR_TF2D_GRAD_NODES 33u
typedef struct {
    const uint16_t *rgba;  /**< 4 * QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES values */
    uint32_t gmag_max;     /**< |g| of the last gradient node, UQ24.8 value units per smallest
                                spacing, (0, 65536 * 256] */
} qvr_tf2d;

typedef enum {
    QVR_PIXEL_GRAY8 = 0,  /**< 1 byte: round(255 * Y), Y = BT.601 luma of the composited colour */
    QVR_PIXEL_RGB565 = 1, /**< uint16_t, native endian: R5 G6 B5, round(31r) round(63g) round(31b) */
    QVR_PIXEL_RGB888 = 2, /**< 3 bytes R, G, B: round(255 x) */
    QVR_PIXEL_RGBA16 = 3, /**< 4 x uint16_t native endian, premultiplied volume colour and alpha
                               (no background), round(65535 x) */
    QVR_PIXEL_SABELLA_Q = 4 /**< one qvr_sabella_q record (16 bytes) per pixel: Sabella's per-ray
                               quantities, to be coloured later by qvr_sabella_remap
                               (QVR_ENABLE_SABELLA_MAP, method QVR_METHOD_SABELLA only) */
} qvr_pixel_format;

/**
 * Sabella's per-ray quantities of one pixel (qvr.h's conventions; QVR_PIXEL_SABELLA_Q), native
 * endian. Every field is rounded to nearest and saturates at its largest value. A ray that
 * misses the volume, or meets no density, is all zero.
 */
typedef struct {
    uint16_t m;      /**< M: peak density rho, UQ0.16 (65535 = 1) */
    uint16_t d;      /**< D: t of the peak, as a fraction of 2R (the longest chord), UQ0.16 */
    uint16_t c;      /**< C: centroid int t rho / int rho, fraction of 2R, UQ0.16 */
    uint16_t flags;  /**< QVR_SABELLA_Q_DENSITY, QVR_SABELLA_Q_STOPPED */
    uint32_t s;      /**< S: mass int rho ds, unit distances, UQ16.16 */
    uint32_t a;      /**< tau I = 1 - T, UQ0.32 (so I = a 2^-32 / tau, unit distances) */
} qvr_sabella_q;
#define QVR_SABELLA_Q_DENSITY 1u /**< the ray met rho > 0 */
#define QVR_SABELLA_Q_STOPPED 2u /**< early termination ended I (front to back) */

/** Sabella's colour mappings (qvr.h's conventions). */
typedef enum {
    QVR_SABELLA_MAP_NONE = 0, /**< grey min(E B, 1) (the method's plain output) */
    QVR_SABELLA_MAP_MDI = 1,  /**< (M, D, I) -> (H, S, V) */
    QVR_SABELLA_MAP_MCI = 2   /**< (M, C, I) -> (H, S, V) */
} qvr_sabella_map;

#define QVR_SABELLA_CURVE_POINTS 8u
#define QVR_SABELLA_HUE_MAX ((qvr_q16)(360 * 65536))
/**
 * One channel of the mapping, all Q16.16. in_lo < in_hi, each in [0, 1] (value: tau I, may
 * reach 64); out_lo, out_hi in [0, 360] degrees (hue) or [0, 1] (saturation, value);
 * curve_points 0 (linear) or 2..QVR_SABELLA_CURVE_POINTS, x ascending from exactly 0 to exactly
 * 1, y in [0, 1].
 */
typedef struct {
    qvr_q16 in_lo, in_hi;
    qvr_q16 out_lo, out_hi;
    uint32_t curve_points;
    qvr_q16 curve_x[QVR_SABELLA_CURVE_POINTS];
    qvr_q16 curve_y[QVR_SABELLA_CURVE_POINTS];
} qvr_sabella_channel;

typedef struct {
    qvr_sabella_channel hue, sat, val;
} qvr_sabella_mapping;

/** Render configuration. Defaults: qvr_config_default(). */
typedef struct {
    uint32_t width, height;     /**< 1..QVR_MAX_IMAGE_DIM */
    uint32_t strip_rows;        /**< rows per strip handed to the sink, 1..height */
    qvr_pixel_format format;
    bool dither;                /**< ordered 4x4 dithering, RGB565 only: a channel x quantised
                                     to M levels (31 or 63) becomes
                                     min(M, floor(M x + (2 B[py&3][px&3] + 1)/32)), Bayer
                                     B = {{0,8,2,10},{12,4,14,6},{3,11,1,9},{15,7,13,5}} */
    uint16_t background[3];     /**< background colour, UQ0.16 with 65535 = 1.0 */
    qvr_method method;
    qvr_integration integration;
    qvr_order order;
    qvr_q16 step;               /**< uniform sample spacing in units of the smallest voxel
                                     spacing, [1/1024, 4] (raw [64, 262144]) */
    qvr_q16 unit_distance;      /**< opacity unit distance in multiples of the smallest spacing,
                                     [1/16, 1024]; 0 = default 1 */
    uint32_t ert;               /**< early ray termination: stop once accumulated opacity >= ert,
                                     UQ16.16 in (0, 65536]; 65536 = never stop early.
                                     Default QVR_ERT_DEFAULT. Front-to-back only. */
    bool leap;                  /**< leap whole transparent blocks (default true) */
    qvr_q16 sabella_gamma;      /**< Sabella exponent gamma, [0.1, 8] */
    qvr_q16 sabella_tau;        /**< Sabella extinction tau per unit distance, [1e-3, 1e3] */
    qvr_q16 refine_tol;         /**< adaptive image-space refinement (Levoy 1990): a square of
                                     2^refine_levels pixels whose corner rays differ by at most
                                     this much (premultiplied RGBA, 8-bit LSB, Q16.16 in
                                     [0, 255]) and agree on silhouette is filled by bilinear
                                     interpolation; 0 (default) casts every ray */
    uint32_t refine_levels;     /**< log2 of the coarsest refinement square, 1..QVR_MAX_REFINE_LEVELS
                                     (default 3); used only when refine_tol > 0 */
    /* Splatting (methods QVR_METHOD_SPLAT and QVR_METHOD_HSPLAT; must keep their defaults for
     * the ray-casting methods, and the splatting methods need integration UNIFORM, step 1 and
     * refine_tol 0: they have no step and no rays. A core built without QVR_ENABLE_SPLAT does
     * not read them) */
    qvr_splat_kernel splat_kernel; /**< default QVR_KERNEL_GAUSS */
    qvr_q16 splat_radius;       /**< kernel radius R in voxel steps, Q16.16 in
                                     [QVR_SPLAT_RADIUS_MIN, QVR_SPLAT_RADIUS_MAX]; 0 = the
                                     kernel's default (QVR_SPLAT_RADIUS_GAUSS, _CONE) */
    uint32_t splat_rows;        /**< image rows per object-order pass (a band): each band
                                     traverses the voxels whose footprints reach it; 0 (default)
                                     = the whole row range in one pass. Working memory grows
                                     with it (QVR_SPLAT_PIXEL_BYTES per band pixel) */
    qvr_q16 lod_error;          /**< HSPLAT: a node of 2^L voxels per axis whose RMS error (of
                                     its voxels' classified TF RGBA against the node's mean, in
                                     8-bit LSB) times 2^L (the depth over which a ray accumulates
                                     it) is below this (Q16.16 in [0, 255]) is drawn whole;
                                     0 (default) = never (the flat splatter's image, byte for
                                     byte) */
    qvr_q16 lod_pixels;         /**< HSPLAT: a node whose projected footprint diameter is below
                                     this many pixels (Q16.16 in [0, 64]) is drawn whole;
                                     0 (default) = never */
    qvr_q16 sabella_exposure;   /**< Sabella: scale of B before the clamp, Q16.16 in
                                     [1/1024, 1024] (raw [64, 2^26]); 0 = default 1 */
    /* Shading, scattering and 2D TFs (QVR_ENABLE_SHADE, QVR_ENABLE_TF2D; emission-absorption by
     * ray casting only; the other methods need the defaults). A core built without
     * QVR_ENABLE_SHADE refuses shade, scatter and tf2d (QVR_ERR_PARAM) and reads none of the
     * others, nor sabella_exposure without QVR_ENABLE_SABELLA (as the splatting fields without
     * QVR_ENABLE_SPLAT); qvr_set_tf2d and qvr_light_volume then return QVR_ERR_PARAM. */
    bool shade;                 /**< Blinn-Phong shading of every sample (default false) */
    qvr_gradient gradient;      /**< default QVR_GRADIENT_CENTRAL */
    qvr_normals normals;        /**< default QVR_NORMALS_ON_THE_FLY */
    uint32_t light_count;       /**< lights used, 1..QVR_MAX_LIGHTS (default 1) */
    qvr_light lights[QVR_MAX_LIGHTS]; /**< default: camera lights at 0,0 (headlights) */
    qvr_q16 ambient, diffuse, specular; /**< ka, kd, ks, Q16.16 in [0, 1]; defaults 0.1, 0.9,
                                     0.2 (3D Slicer's presets) */
    qvr_q16 shininess;          /**< specular exponent n, Q16.16 in [1, 128]; default 10 */
    bool scatter;               /**< single scattering with volumetric shadows (needs
                                     qvr_light_volume() after qvr_set_tf/qvr_set_tf2d) */
    qvr_q16 albedo;             /**< a = sigma_s / sigma_t, Q16.16 in [0, 1]; default 0.9 */
    uint32_t light_grid_log2;   /**< light-attenuation grid spacing 2^L voxels, 0..3; default 0
                                     (a shadow ray per voxel; 1..3: 8^L times fewer, coarser
                                     shadows) */
    bool tf2d;                  /**< the TF is 2D (qvr_set_tf2d); not with pre-integration */
    /* Sabella's quantities and colour mapping (QVR_ENABLE_SABELLA_MAP; method
     * QVR_METHOD_SABELLA, no refinement; other methods need the defaults). A core with
     * QVR_ENABLE_SABELLA but without the switch refuses a map, a mapping, sabella_stop_all and
     * the SABELLA_Q format (QVR_ERR_PARAM); one without Sabella at all refuses the method and
     * does not read these fields (as the splatting fields without QVR_ENABLE_SPLAT). Without
     * the switch qvr_sabella_remap and qvr_sabella_mapping_check return QVR_ERR_PARAM. */
    qvr_sabella_map sabella_map; /**< default QVR_SABELLA_MAP_NONE */
    const qvr_sabella_mapping *sabella_mapping; /**< the map's ranges and curves (caller memory,
                                     read at every frame; may be const flash); NULL = the
                                     defaults; must be NULL without a map */
    bool sabella_stop_all;      /**< early termination also ends M, D, S and C (default false:
                                     they cover the whole ray); needs quantities (a map or the
                                     SABELLA_Q format) */
    /* The V-buffer (method QVR_METHOD_VBUFFER; must be 0 for the other methods; a core built
     * without QVR_ENABLE_VBUFFER refuses the method and does not read it) */
    uint32_t vbuffer_rows;      /**< image rows per pass over the cells (a band): each band
                                     visits the cells whose projection reaches it; 0 (default)
                                     = the whole row range in one pass. Working memory grows
                                     with it (QVR_VBUFFER_PIXEL_BYTES per band pixel) */
} qvr_render_config;

/** Splatting kernel radius limits and defaults, Q16.16 voxel steps. */
#define QVR_SPLAT_RADIUS_MIN ((qvr_q16)32768)       /* 0.5 */
#define QVR_SPLAT_RADIUS_MAX ((qvr_q16)(4 * 65536)) /* 4 */
#define QVR_SPLAT_RADIUS_GAUSS ((qvr_q16)117965)    /* 1.8: sigma 0.6 */
#define QVR_SPLAT_RADIUS_CONE ((qvr_q16)(65536 + 32768)) /* 1.5 */
/** Working-memory bytes per pixel of a V-buffer band: the pixel ray's DDA start (its first
 *  plane crossings, their spacings, start cell and point, direction, length and scale) and its
 *  accumulator. */
#define QVR_VBUFFER_PIXEL_BYTES 112u
/** Working-memory bytes per pixel of a splatting band (image accumulator and sheet). */
#define QVR_SPLAT_PIXEL_BYTES 32u

/**
 * Default early-termination threshold: 1 - 2^-9 (UQ16.16 65408). The light it neglects is
 * below the remaining transmittance 2^-9 < 1/510, half an 8-bit LSB. VTK's 0.992 leaves up to
 * 0.008 = 2 LSB.
 */
#define QVR_ERT_DEFAULT ((uint32_t)(65536 - 128))

/** Render statistics, filled by qvr_render() (counts for the whole frame). */
typedef struct {
    uint32_t rays_cast;        /**< rays that entered the volume's box */
    uint32_t pixels_skipped;   /**< pixels outside the projected bounding box: no ray cast */
    uint64_t samples;          /**< uniform samples (points, with pre-integration) or cell
                                    segments evaluated */
    uint64_t cells_visited;    /**< cell scheme: DDA cells entered (including those of empty
                                    blocks walked); 0 for the uniform walks, which do not count
                                    cells per sample */
    uint64_t blocks_leapt;     /**< transparent blocks crossed without visiting their cells */
    uint32_t rays_terminated_early;
    uint32_t pixels_interpolated; /**< pixels filled by refinement instead of a ray */
    /* splatting (not written by a core built without QVR_ENABLE_SPLAT) */
    uint64_t splats;           /**< footprints drawn (voxels, and pyramid nodes drawn whole) */
    uint64_t splat_pixels;     /**< footprint pixels evaluated */
    uint64_t nodes_visited;    /**< HSPLAT: pyramid nodes visited (above the voxels) */
    uint64_t voxels_skipped;   /**< voxels never visited: in transparent blocks or nodes, or
                                    outside the band's reach (counted once per band) */
    uint32_t sheets;           /**< sheets composited into the image (summed over bands) */
    uint32_t bands;            /**< object-order passes (bands) */
    /* shading and 2D TFs (not written by a core built without QVR_ENABLE_SHADE) */
    uint64_t gradients;        /**< gradients evaluated at samples (shading, 2D TFs) */
    uint64_t shadow_samples;   /**< qvr_light_volume: samples of its shadow rays */
    /* the V-buffer (not written by a core built without QVR_ENABLE_VBUFFER). It also counts
     * rays_cast (pixel rays set up), samples (pixel-segments integrated), cells_visited (cells
     * projected: those of the blocks whose projection reaches a band, once per such band),
     * blocks_leapt (transparent blocks skipped, per band), rays_terminated_early (pixels whose
     * opacity reached ert) and, with QVR_ENABLE_SPLAT, bands. */
    uint64_t pixel_tests;      /**< (cell, pixel) pairs examined: pixels of the cells'
                                    projected rectangles in the band */
    uint32_t fallback_rays;    /**< pixels whose ray does not follow the frame's cell order
                                    (perspective, a ray grazing the plane through the eye):
                                    ray cast instead, the same result */
} qvr_stats;

/**
 * The sink receives each finished strip: rows [y0, y0+rows) of the image, pixels in the
 * configured format, stride_bytes between rows. Return false to abort the frame.
 */
typedef bool (*qvr_sink_fn)(void *user, uint32_t y0, uint32_t rows, const void *pixels,
                            size_t stride_bytes);

/**
 * Rendering context. The caller owns its storage (a static or a stack variable); its fields are
 * private to the core and are set by qvr_init() and qvr_set_tf(). The large data (min-max
 * blocks, TF tables, strip buffer) live in the caller's working memory, not here.
 */
typedef struct qvr_context {
    uint32_t magic;                /* QVR__MAGIC after a successful qvr_init */
    bool tf_ready;
    qvr_volume vol;
    uint32_t nblk[3];              /* min-max blocks per axis */
    const uint16_t *block_minmax;  /* min, max voxel value per block (voxels of its cells): the
                                      volume's own table, or built in working memory */
    uint8_t *block_dist;           /* per block: 0 = may add light; d >= 1 = transparent, and so
                                      is every block within Chebyshev distance d - 1 of it */
    bool content_any;              /* some block is not transparent */
    uint32_t content_blk_lo[3];    /* inclusive block range of the non-transparent blocks */
    uint32_t content_blk_hi[3];
    uint32_t tf_log2;              /* log2 of the TF table's intervals: 8 (u8) or QVR_TF16_LOG2 */
    uint32_t value_shift;          /* voxel value >> value_shift = table position */
    uint32_t *tf_sigma;            /* extinction per unit distance, UQ4.28, N+1 entries */
    uint16_t *tf_color;            /* r, g, b per entry, UQ1.15 */
    uint16_t *tf_alpha;            /* TF opacity per entry, UQ0.16 (MIP output) */
    uint64_t *tf_sigma_int;        /* integral of sigma over table positions, UQ36.28 (cell) */
    uint64_t *tf_color_int;        /* integral of c*sigma, 3 per entry, UQ36.28 (cell) */
    uint32_t *tf_color_sigma;      /* c*sigma, 3 per entry, UQ4.28 (cell) */
    uint32_t *tf_alpha_step;       /* opacity of one full uniform step per entry, UQ1.31 */
    uint64_t uniform_ds_q32;       /* unit distances per full uniform step, UQ32.32 */
    uint32_t uniform_ds_m;         /* the same as m * 2^-e, m normalised (qvr__len) */
    int32_t uniform_ds_e;
    void *worker_mem;              /* qvr_render()'s own worker memory (strip buffer, ...) */
    size_t worker_mem_size;
    uint32_t *nonzero_prefix;      /* scratch for qvr_set_tf: prefix counts of sigma > 0 */
    void *lod_nodes;               /* HSPLAT: the pyramid's nodes, levels 1..lod_levels */
    uint32_t lod_levels;           /* levels above the voxels (node edge 2^L voxels) */
    uint32_t lod_first[15];        /* index of level L's first node (L = 1..lod_levels) */
    /* shading (QVR_ENABLE_SHADE) and 2D TFs (QVR_ENABLE_TF2D) */
    uint32_t *normals;             /* precomputed: per voxel int8 nx, ny, nz and u8 magnitude */
    uint32_t grad_gmax_q8;         /* precomputed: g_max of the quantisation, UQ24.8 */
    uint64_t grad_nscale;          /* precomputed: round(g_max 2^20 / (127 * 255)) */
    int32_t grad_weight_q30[3];    /* s_min / s_a per axis, Q2.30 */
    uint32_t *tf2d_alpha_step;     /* 2D TF: opacity of one full uniform step per node, UQ1.31 */
    uint32_t *tf2d_sigma;          /* 2D TF: extinction per node, UQ4.28 */
    uint16_t *tf2d_color;          /* 2D TF: r, g, b per node, UQ1.15 */
    uint32_t tf2d_gmag_max_q8;     /* 2D TF: |g| of the last gradient node, UQ24.8 */
    uint16_t *light_grid;          /* scattering: T_l per grid point and light, UQ1.15 */
    uint32_t light_dims[3];        /* grid points per axis */
    bool light_ready;              /* the grid matches the TF (and light_cam) */
    qvr_camera light_cam;          /* the camera of the grid (camera lights) */
    qvr_render_config cfg;
} qvr_context;

/** A config with documented defaults for a width x height image. */
qvr_render_config qvr_config_default(uint32_t width, uint32_t height);

/** A camera with documented defaults (orthographic, azimuth 0, elevation 0). */
qvr_camera qvr_camera_default(void);

/** Checks a volume description: QVR_OK or the first problem found. */
qvr_status qvr_volume_check(const qvr_volume *vol);

/**
 * Bytes of working memory qvr_init() needs for this volume and configuration (min-max blocks,
 * transfer-function tables, strip buffer). Returns 0 if the arguments are invalid.
 */
size_t qvr_mem_required(const qvr_volume *vol, const qvr_render_config *cfg);

/** Size of qvr_context, for callers that place it in raw memory. */
size_t qvr_context_size(void);

/**
 * Prepares a context: checks the volume and configuration, lays out mem (which must stay valid
 * and untouched while the context is used) and builds the min-max block structure.
 */
qvr_status qvr_init(qvr_context *ctx, void *mem, size_t mem_size, const qvr_volume *vol,
                    const qvr_render_config *cfg);

/**
 * Sets the transfer function: builds the lookup and pre-integration tables and the
 * transparent-block flags. n points, 1..QVR_MAX_TF_POINTS, ascending values.
 */
qvr_status qvr_set_tf(qvr_context *ctx, const qvr_tf_point *points, size_t n);

/**
 * Sets a 2D transfer function (cfg.tf2d): builds its tables (opacity per step, extinction and
 * colour per node) and the transparent-block flags from its largest opacity per value.
 * QVR_ERR_TF for a NULL table or gmag_max out of range; QVR_ERR_STATE when cfg.tf2d is off.
 */
qvr_status qvr_set_tf2d(qvr_context *ctx, const qvr_tf2d *tf);

/**
 * Scattering (cfg.scatter): computes the light-attenuation grid for the lights (camera lights
 * with this camera) from the current TF: one shadow ray per grid point, through the ray
 * caster's own walk and leaping. Call it after every TF change and, with a camera light, for
 * every new camera; qvr_render refuses (QVR_ERR_STATE) a frame whose grid is missing or was
 * made for another camera. stats (may be NULL) counts the shadow samples.
 */
qvr_status qvr_light_volume(qvr_context *ctx, const qvr_camera *cam, qvr_stats *stats);

/**
 * Renders one frame with the camera; calls sink once per strip, top strip first.
 * stats may be NULL. Uses the strip buffer inside the context's working memory, so one context
 * renders one frame at a time; for several workers on one context use qvr_render_rows().
 */
qvr_status qvr_render(const qvr_context *ctx, const qvr_camera *cam, qvr_sink_fn sink, void *user,
                      qvr_stats *stats);

/**
 * Bytes of per-worker memory qvr_render_rows() needs for this configuration: the strip buffer
 * and, with refinement on, the refinement band. Returns 0 for an invalid configuration.
 */
size_t qvr_worker_mem_required(const qvr_render_config *cfg);

/**
 * Rows a row range should start at a multiple of, for the least repeated work: 2^refine_levels
 * with refinement on, else 1. Any split gives the same bytes; a split off this grid re-casts the
 * shared refinement rows.
 */
uint32_t qvr_row_granule(const qvr_render_config *cfg);

/**
 * Renders the image rows [row0, row1) of the frame (0 <= row0 < row1 <= height): the same
 * bytes as those rows of qvr_render(), handed to the sink in strips of cfg.strip_rows rows
 * (the last one of the range may be shorter). The context is only read, and worker_mem
 * (qvr_worker_mem_required() bytes) is the worker's own: several threads may render disjoint
 * row ranges of one frame with one context at once. stats (may be NULL) counts this range.
 */
qvr_status qvr_render_rows(const qvr_context *ctx, const qvr_camera *cam, uint32_t row0,
                           uint32_t row1, void *worker_mem, size_t worker_mem_size,
                           qvr_sink_fn sink, void *user, qvr_stats *stats);

/** The default mapping (qvr.h's conventions): hue 240 -> 0 over M in [0, 1], saturation
 *  1 -> 0 over D or C in [0, 1] (of 2R), value 0 -> 1 over tau I in [0, 1], no curves. */
qvr_sabella_mapping qvr_sabella_mapping_default(void);

/** Checks a mapping: QVR_OK or QVR_ERR_PARAM (QVR_ERR_NULL for NULL). */
qvr_status qvr_sabella_mapping_check(const qvr_sabella_mapping *m);

/**
 * Colours rows of Sabella quantities without a volume or a ray: rows [y0, y0 + rows) of a
 * cfg->width wide image, q pointing at row y0's records (q_stride bytes between rows), into
 * pixels of cfg->format (not QVR_PIXEL_SABELLA_Q) at dst (stride bytes between rows), with
 * cfg->sabella_map (MDI or MCI), cfg->sabella_mapping, background and dither. The bytes equal
 * those qvr_render writes with the same configuration for rays that gave these records.
 * QVR_ERR_PARAM for a configuration qvr_init would refuse (or no map, or the SABELLA_Q format,
 * or a core without QVR_ENABLE_SABELLA_MAP); QVR_ERR_NULL, QVR_ERR_IMAGE_SIZE (rows outside the
 * image).
 */
qvr_status qvr_sabella_remap(const qvr_render_config *cfg, const qvr_sabella_q *q, size_t q_stride,
                             uint32_t y0, uint32_t rows, void *dst, size_t stride);

/** Bytes per pixel of a format (0 for an unknown one). */
uint32_t qvr_pixel_bytes(qvr_pixel_format format);

/** A short English name of a status, for messages. */
const char *qvr_status_str(qvr_status s);

#ifdef __cplusplus
}
#endif

#endif /* QVR_H */
