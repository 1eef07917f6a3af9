/*
 * qvr_config.h - compile-time configuration of the qvr core, with documented defaults.
 * Override any of these with -D on the compiler command line (or a qvr_config_user.h included
 * before this file by defining QVR_CONFIG_USER).
 */
#ifndef QVR_CONFIG_H
#define QVR_CONFIG_H

#ifdef QVR_CONFIG_USER
#include "qvr_config_user.h"
#endif

/** Largest volume dimension per axis. Index-space positions are Q16.16, so at most 16384. */
#ifndef QVR_MAX_DIM
#define QVR_MAX_DIM 2048
#endif

/** Largest image width or height. */
#ifndef QVR_MAX_IMAGE_DIM
#define QVR_MAX_IMAGE_DIM 4096
#endif

/** Largest voxel spacing in world units (Q16.16 holds up to 32767). */
#ifndef QVR_MAX_SPACING
#define QVR_MAX_SPACING 10000
#endif

/** Largest ratio of the largest to the smallest voxel spacing (at most 4096). */
#ifndef QVR_MAX_ANISOTROPY
#define QVR_MAX_ANISOTROPY 4096
#endif

/** Most transfer-function control points accepted by qvr_set_tf(). */
#ifndef QVR_MAX_TF_POINTS
#define QVR_MAX_TF_POINTS 256
#endif

/** log2 of the edge of a min-max block in cells (3: blocks of 8^3 cells). 1..5. */
#ifndef QVR_BLOCK_LOG2
#define QVR_BLOCK_LOG2 3
#endif

/** log2 of the number of TF table intervals for u16 volumes (12: 4096 intervals of 16 values). */
#ifndef QVR_TF16_LOG2
#define QVR_TF16_LOG2 12
#endif

/** Largest refinement level (squares of 2^L pixels). */
#ifndef QVR_MAX_REFINE_LEVELS
#define QVR_MAX_REFINE_LEVELS 6
#endif

/* Optional features: 1 = built, 0 = left out (the matching call returns QVR_ERR_PARAM). */
#ifndef QVR_ENABLE_U16
#define QVR_ENABLE_U16 1          /**< u16 volumes */
#endif
#ifndef QVR_ENABLE_CELL
#define QVR_ENABLE_CELL 1         /**< per-cell pre-integrated scheme */
#endif
#ifndef QVR_ENABLE_MIP
#define QVR_ENABLE_MIP 1          /**< maximum intensity projection */
#endif
#ifndef QVR_ENABLE_SABELLA
#define QVR_ENABLE_SABELLA 1      /**< Sabella's model */
#endif
#ifndef QVR_ENABLE_B2F
#define QVR_ENABLE_B2F 1          /**< back-to-front compositing */
#endif
#ifndef QVR_ENABLE_PERSPECTIVE
#define QVR_ENABLE_PERSPECTIVE 1  /**< perspective camera */
#endif
#ifndef QVR_ENABLE_PREINT
#define QVR_ENABLE_PREINT 1       /**< pre-integrated uniform segments (needs QVR_ENABLE_CELL's tables) */
#endif
#ifndef QVR_ENABLE_REFINE
#define QVR_ENABLE_REFINE 1       /**< adaptive image-space refinement */
#endif
#ifndef QVR_ENABLE_BLOCK_BUILD
#define QVR_ENABLE_BLOCK_BUILD 1  /**< qvr_init builds the min-max blocks; 0: every volume must bring
                                       them (qvr_volume.block_minmax, qvr export-c --blocks), which
                                       saves the builder's flash and the table's RAM */
#endif
#ifndef QVR_ENABLE_SPLAT
#define QVR_ENABLE_SPLAT 1        /**< splatting (QVR_METHOD_SPLAT) and its footprint tables */
#endif
#ifndef QVR_ENABLE_HSPLAT
#define QVR_ENABLE_HSPLAT QVR_ENABLE_SPLAT /**< hierarchical splatting (QVR_METHOD_HSPLAT): the
                                       pyramid built by qvr_set_tf; needs QVR_ENABLE_SPLAT, and
                                       follows it unless set */
#endif
#if QVR_ENABLE_HSPLAT && !QVR_ENABLE_SPLAT
#error "QVR_ENABLE_HSPLAT needs QVR_ENABLE_SPLAT"
#endif
#ifndef QVR_ENABLE_SHADE
#define QVR_ENABLE_SHADE 1        /**< gradients, Blinn-Phong shading, scattering with volumetric
                                       shadows (cfg.shade, cfg.scatter, qvr_light_volume) */
#endif
#ifndef QVR_ENABLE_TF2D
#define QVR_ENABLE_TF2D QVR_ENABLE_SHADE /**< 2D TFs on value and gradient magnitude
                                       (qvr_set_tf2d); needs QVR_ENABLE_SHADE's gradients */
#endif
#if QVR_ENABLE_TF2D && !QVR_ENABLE_SHADE
#error "QVR_ENABLE_TF2D needs QVR_ENABLE_SHADE"
#endif
#if QVR_ENABLE_TF2D && QVR_TF16_LOG2 < 8
#error "QVR_ENABLE_TF2D needs QVR_TF16_LOG2 >= 8 (the 2D TF's 256 value intervals refine the 1D table's)"
#endif
#ifndef QVR_ENABLE_SABELLA_MAP
#define QVR_ENABLE_SABELLA_MAP QVR_ENABLE_SABELLA /**< Sabella's per-ray quantities (M, D, C, S, I),
                                       the QVR_PIXEL_SABELLA_Q format and the HSV colour mapping
                                       (cfg.sabella_map, qvr_sabella_remap); needs
                                       QVR_ENABLE_SABELLA, and follows it unless set */
#endif
#if QVR_ENABLE_SABELLA_MAP && !QVR_ENABLE_SABELLA
#error "QVR_ENABLE_SABELLA_MAP needs QVR_ENABLE_SABELLA"
#endif
#ifndef QVR_ENABLE_VBUFFER
#define QVR_ENABLE_VBUFFER QVR_ENABLE_CELL /**< the V-buffer (QVR_METHOD_VBUFFER): cell-order
                                       traversal with per-pixel accumulation; needs
                                       QVR_ENABLE_CELL's in-cell integral */
#endif
#if QVR_ENABLE_VBUFFER && !QVR_ENABLE_CELL
#error "QVR_ENABLE_VBUFFER needs QVR_ENABLE_CELL"
#endif
#ifndef QVR_ENABLE_DITHER
#define QVR_ENABLE_DITHER 1       /**< ordered dithering for RGB565 */
#endif

/**
 * 1 when the target multiplies 32x32->64 in one instruction (Cortex-M3/M4 UMULL, RISC-V MULHU,
 * every 64-bit host). 0 (Cortex-M0) computes the same exact products from 16-bit halves, so no
 * __aeabi_lmul call is made; results are bit-identical either way.
 */
#ifndef QVR_HAVE_MUL64
#if defined(__ARM_ARCH_6M__) || (defined(__ARM_ARCH) && __ARM_ARCH < 7 && !defined(__aarch64__) && defined(__thumb__) && !defined(__thumb2__))
#define QVR_HAVE_MUL64 0
#else
#define QVR_HAVE_MUL64 1
#endif
#endif

#endif /* QVR_CONFIG_H */
