/*
 * qvr_blocks.c - the min-max block structure and its transparent-block flags.
 *
 * Block (bx,by,bz) holds the cells [bx*B, bx*B+B) x ... (B = 2^QVR_BLOCK_LOG2), so it spans the
 * voxels [bx*B, bx*B+B] on each axis (clipped to the volume): every trilinear sample taken inside
 * one of its cells lies within [min, max] of those voxels. A block is transparent when the
 * transfer function's extinction is zero over all of [min, max]; then no sample in it can add
 * anything, and a ray leaps the whole block at once, with exactly the same result as walking it.
 */
#include "qvr_internal.h"

#if QVR_ENABLE_BLOCK_BUILD
/* Fills mm (2 entries per block, the layout documented at qvr_volume.block_minmax). */
void qvr__blocks_build(const qvr_context *ctx, uint16_t *mm)
{
    const qvr_volume *v = &ctx->vol;
    const uint32_t n[3] = {v->nx, v->ny, v->nz};
    size_t b = 0;
    for (uint32_t bz = 0; bz < ctx->nblk[2]; bz++)
        for (uint32_t by = 0; by < ctx->nblk[1]; by++)
            for (uint32_t bx = 0; bx < ctx->nblk[0]; bx++, b++) {
                const uint32_t lo[3] = {bx << QVR_BLOCK_LOG2, by << QVR_BLOCK_LOG2,
                                        bz << QVR_BLOCK_LOG2};
                uint32_t hi[3];
                for (int a = 0; a < 3; a++) {
                    hi[a] = lo[a] + QVR__BLOCK;
                    if (hi[a] > n[a] - 1) hi[a] = n[a] - 1;
                }
                uint32_t vmin = 0xFFFFu, vmax = 0;
                for (uint32_t z = lo[2]; z <= hi[2]; z++)
                    for (uint32_t y = lo[1]; y <= hi[1]; y++) {
                        size_t row = ((size_t)z * n[1] + y) * n[0];
                        for (uint32_t x = lo[0]; x <= hi[0]; x++) {
                            uint32_t val = qvr__voxel_at(v->voxels, row + x, v->type == QVR_VOXEL_U8);
                            if (val < vmin) vmin = val;
                            if (val > vmax) vmax = val;
                        }
                    }
                mm[2 * b] = (uint16_t)vmin;
                mm[2 * b + 1] = (uint16_t)vmax;
            }
}
#endif

/* Chebyshev distance transform over the block grid: two raster passes with the 13 neighbours
 * that precede (then follow) a block in raster order, which is exact for the chessboard metric.
 * dist holds 0 for blocks that may add light and QVR__DIST_MAX for the others on entry. */
static void qvr__blocks_distance(uint8_t *dist, const uint32_t nb[3])
{
    const int32_t nx = (int32_t)nb[0], ny = (int32_t)nb[1], nz = (int32_t)nb[2];
    for (int pass = 0; pass < 2; pass++) {
        const int32_t dir = pass == 0 ? -1 : 1; /* neighbours already visited lie this way */
        for (int32_t zi = 0; zi < nz; zi++) {
            const int32_t z = pass == 0 ? zi : nz - 1 - zi;
            for (int32_t yi = 0; yi < ny; yi++) {
                const int32_t y = pass == 0 ? yi : ny - 1 - yi;
                for (int32_t xi = 0; xi < nx; xi++) {
                    const int32_t x = pass == 0 ? xi : nx - 1 - xi;
                    uint8_t *d = dist + ((size_t)z * (size_t)ny + (size_t)y) * (size_t)nx + (size_t)x;
                    if (*d == 0) continue;
                    uint32_t best = *d;
                    /* the 13 visited neighbours: (dz = dir, any dy, dx), (dz = 0, dy = dir, any dx),
                     * (dz = 0, dy = 0, dx = dir) */
                    for (int32_t dz = dir; dz != -dir; dz -= dir)
                        for (int32_t dy = -1; dy <= 1; dy++)
                            for (int32_t dx = -1; dx <= 1; dx++) {
                                if (dz == 0 && (dy == -dir || (dy == 0 && dx != dir))) continue;
                                const int32_t X = x + dx, Y = y + dy, Z = z + dz;
                                if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
                                uint32_t v = dist[((size_t)Z * (size_t)ny + (size_t)Y) * (size_t)nx + (size_t)X] + 1u;
                                if (v < best) best = v;
                            }
                    *d = (uint8_t)best;
                }
            }
        }
    }
}

void qvr__blocks_classify(qvr_context *ctx)
{
    /* nonzero_prefix[i] = number of table entries j < i with sigma_j > 0. The TF is linear
     * between entries, so sigma is zero over [min, max] iff the entries from floor(min) to
     * ceil(max) (table positions) are all zero. */
    const uint32_t entries = (1u << ctx->tf_log2) + 1u;
    uint32_t *pre = ctx->nonzero_prefix;
    pre[0] = 0;
    /* Sabella's quantities: every entry with rho > 0 (tf_alpha, qvr_tf.c) counts too */
    const bool rho = QVR_ENABLE_SABELLA_MAP && ctx->cfg.method == QVR_METHOD_SABELLA;
    for (uint32_t i = 0; i < entries; i++)
        pre[i + 1] = pre[i] + (ctx->tf_sigma[i] != 0 || (rho && ctx->tf_alpha[i] != 0));
    uint32_t box_lo[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX}, box_hi[3] = {0, 0, 0};
    size_t b = 0;
    for (uint32_t bz = 0; bz < ctx->nblk[2]; bz++)
        for (uint32_t by = 0; by < ctx->nblk[1]; by++)
            for (uint32_t bx = 0; bx < ctx->nblk[0]; bx++, b++) {
                const bool empty = qvr__range_transparent(ctx, ctx->block_minmax[2 * b], ctx->block_minmax[2 * b + 1]);
                ctx->block_dist[b] = empty ? QVR__DIST_MAX : 0;
                if (empty) continue;
                const uint32_t bb[3] = {bx, by, bz};
                for (int a = 0; a < 3; a++) {
                    if (bb[a] < box_lo[a]) box_lo[a] = bb[a];
                    if (bb[a] > box_hi[a]) box_hi[a] = bb[a];
                }
            }
    /* The box of blocks that can add anything: a ray's samples outside it add nothing, so the
     * uniform scheme starts and stops its samples at the box (qvr_raycast.c). */
    ctx->content_any = box_lo[0] != UINT32_MAX;
    for (int a = 0; a < 3; a++) {
        ctx->content_blk_lo[a] = ctx->content_any ? box_lo[a] : 0;
        ctx->content_blk_hi[a] = ctx->content_any ? box_hi[a] : 0;
    }
    if (ctx->content_any) qvr__blocks_distance(ctx->block_dist, ctx->nblk);
}
