/*
 * test_export_blocks.c - the min-max blocks `qvr export-c --blocks` precomputes equal what the
 * core builds: links the core and one generated file (-DEXPORT_HEADER='"x.h"'
 * -DEXPORT_NAME=sym), runs qvr_init on the exported volume and compares ctx.nblk with
 * NAME_NBLK_X/Y/Z and ctx.block_minmax with NAME_block_minmax, entry by entry. The exported
 * NAME points at its table (qvr_volume.block_minmax), which qvr_init would use as it is, so the
 * blocks are built from a copy of NAME without it. Prints the block count; exit 1 with the
 * first difference.
 */
#include <stdio.h>
#include <stdlib.h>

#include "qvr.h"
#include EXPORT_HEADER

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define SYM(suffix) CAT(EXPORT_NAME, suffix)

int main(void)
{
    if (EXPORT_NAME.block_minmax != SYM(_block_minmax)) {
        printf("NAME.block_minmax does not point at NAME_block_minmax\n");
        return 1;
    }
    qvr_volume copy = EXPORT_NAME;
    copy.block_minmax = NULL; /* qvr_init builds the blocks itself */
    const qvr_volume *v = &copy;
    qvr_render_config cfg = qvr_config_default(16, 16);
    size_t need = qvr_mem_required(v, &cfg);
    void *mem = need ? malloc(need) : NULL;
    qvr_context ctx;
    qvr_status st = mem ? qvr_init(&ctx, mem, need, v, &cfg) : QVR_ERR_MEM;
    if (st != QVR_OK || ctx.block_minmax == SYM(_block_minmax)) {
        printf("qvr_init failed or did not build the blocks: %s\n", qvr_status_str(st));
        return 1;
    }
    const unsigned exported[3] = {SYM(_NBLK_X), SYM(_NBLK_Y), SYM(_NBLK_Z)};
    for (int a = 0; a < 3; a++)
        if (ctx.nblk[a] != exported[a]) {
            printf("nblk[%d]: core %u, exported %u\n", a, (unsigned)ctx.nblk[a], exported[a]);
            return 1;
        }
    const size_t n = 2 * (size_t)SYM(_NBLK);
    if (sizeof SYM(_block_minmax) / sizeof SYM(_block_minmax)[0] != n) {
        printf("NAME_block_minmax has %zu entries, expected %zu\n",
               sizeof SYM(_block_minmax) / sizeof SYM(_block_minmax)[0], n);
        return 1;
    }
    for (size_t i = 0; i < n; i++)
        if (ctx.block_minmax[i] != SYM(_block_minmax)[i]) {
            printf("block %zu %s: core %u, exported %u\n", i / 2, i % 2 ? "max" : "min",
                   (unsigned)ctx.block_minmax[i], (unsigned)SYM(_block_minmax)[i]);
            return 1;
        }
    /* the exported volume itself: qvr_init takes the table in place and needs less memory */
    size_t need_own = qvr_mem_required(&EXPORT_NAME, &cfg);
    void *mem_own = need_own ? malloc(need_own) : NULL;
    qvr_context ctx_own;
    st = mem_own ? qvr_init(&ctx_own, mem_own, need_own, &EXPORT_NAME, &cfg) : QVR_ERR_MEM;
    if (st != QVR_OK || ctx_own.block_minmax != SYM(_block_minmax) || need_own + 2 * n > need) {
        printf("with its own blocks: qvr_init %s, table %s, memory %zu (built: %zu)\n",
               qvr_status_str(st), ctx_own.block_minmax == SYM(_block_minmax) ? "used" : "NOT used",
               need_own, need);
        return 1;
    }
    free(mem_own);
    printf("working memory %zu bytes with the exported blocks, %zu without\n", need_own, need);
    printf("blocks %u x %u x %u = %zu, all equal\n", (unsigned)ctx.nblk[0], (unsigned)ctx.nblk[1],
           (unsigned)ctx.nblk[2], n / 2);
    free(mem);
    return 0;
}
