/*
 * qvr_dda.h - 3D DDA cell traversal (internal, but tested directly).
 *
 * After the seed's "cell traversal" slides: for a direction, Dx, Dy, Dz are the ray-parameter
 * distances between successive crossings of the planes perpendicular to X, Y, Z; for the start
 * point, Lx, Ly, Lz are the parameters of the next crossing on each axis; every step advances the
 * axis whose crossing comes first. Here the "L" values are kept as absolute crossing parameters
 * in Q16.32 (int64) and advanced by exact 64-bit additions of D, so they never drift: after n
 * crossings on an axis the parameter is exactly L0 + n*D, and D's own rounding (below 2^-32 per
 * crossing) would take 2^24 crossings to reach one Q16.16 LSB.
 *
 * Index space: cell (i,j,k) is the cube [i,i+1] x [j,j+1] x [k,k+1] between voxel centres;
 * cells exist for 0 <= i < nx-1 etc. The ray is p(t) = p_in + t*dir for t in [0, t_len],
 * with p_in inside the domain [0,nx-1] x [0,ny-1] x [0,nz-1] (Q16.16) and dir a unit vector in
 * index space (Q2.30), so t is index-space length in Q16.16.
 */
#ifndef QVR_DDA_H
#define QVR_DDA_H

#include <stdbool.h>
#include <stdint.h>

/** One piece of a ray inside one cell: t0 < t1, Q16.16. */
typedef struct {
    int32_t cell[3];
    int32_t t0, t1;
} qvr_dda_segment;

typedef struct {
    int32_t cell[3];      /**< current cell */
    int32_t step[3];      /**< +1, -1, or 0 when the ray is parallel to the axis's planes */
    int32_t last[3];      /**< index of the last cell on each axis (n-2); -1 if none */
    int64_t t_next[3];    /**< Q16.32 parameter of the next plane crossing per axis */
    int64_t t_delta[3];   /**< Q16.32 parameter between crossings (D); INT64_MAX if parallel */
    int64_t t_cur;        /**< Q16.32 parameter where the current cell was entered */
    int64_t t_end;        /**< Q16.32 end of the ray (t_len) */
    bool done;
} qvr_dda;

/** Largest Q16.32 parameter: plane crossings at or beyond it never happen. */
#define QVR_DDA_T_NEVER ((int64_t)INT64_MAX / 4)

/**
 * Starts a traversal. p_in: Q16.16 index coordinates inside the domain; dir: Q2.30 unit vector;
 * t_len: Q16.16 length (>= 0); n: the volume's dims. A zero-length ray or a volume with fewer
 * than 2 voxels on an axis yields no segment. Set-up cost: one 64-bit division per non-parallel
 * axis, none per step.
 */
void qvr_dda_init(qvr_dda *d, const int32_t p_in[3], const int32_t dir[3], int32_t t_len,
                  const uint32_t n[3]);

/**
 * The next segment with positive length; false after the last one. Segments are contiguous
 * (each t0 is the previous t1), the first starts at 0 and the last ends exactly at t_len, so
 * their lengths add up to t_len exactly. The caller passes the ray's chord through the domain
 * (clipped, as qvr_camera.c does): the cell where the walk would step out of the grid is the
 * last one and is extended to t_len, absorbing the rounding of the final plane crossing.
 */
bool qvr_dda_next(qvr_dda *d, qvr_dda_segment *seg);

/**
 * Leaps the walk out of the cube of blocks (edge 2^block_log2 cells) within Chebyshev distance
 * radius - 1 of the block holding the current cell (radius >= 1; 1 = just that block): the same
 * plane crossings, in the same exact arithmetic, as stepping cell by cell, so the walk goes on
 * exactly where it would have been. Marks the walk done when the ray ends inside the cube or
 * leaves the grid. Cost: one 64-bit division per axis whose crossings it skips.
 */
void qvr_dda_leap(qvr_dda *d, unsigned block_log2, uint32_t radius);

#endif /* QVR_DDA_H */
