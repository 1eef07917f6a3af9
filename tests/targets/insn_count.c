/*
 * insn_count.c - a QEMU TCG plugin (API version 1) that counts executed guest instructions, for
 * make bench-targets. Each translated block adds its instruction count inline when it starts
 * (exact unless a block is left midway by an exception, which the benchmark images never do
 * inside a frame). Optionally it also counts how often given addresses execute, e.g. the entry of
 * __aeabi_lmul, to count helper calls.
 * Arguments: out=FILE (required: where the counts go at exit), addr=0xHEX (up to 512).
 * Output: "insns N" then "addr 0xHEX N" per address.
 *   qemu-system-arm -plugin libinsn_count.so,out=counts.txt,addr=0x1234 ...
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_v1.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

#define MAX_ADDRS 512
static uint64_t insn_total;
static uint64_t watch_addr[MAX_ADDRS];
static uint64_t watch_count[MAX_ADDRS];
static int n_watch;
static char out_path[1024];

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &insn_total, n);
    for (size_t i = 0; i < n && n_watch; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        uint64_t va = qemu_plugin_insn_vaddr(insn);
        for (int k = 0; k < n_watch; k++)
            if (va == watch_addr[k])
                qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &watch_count[k], 1);
    }
}

static void at_exit(qemu_plugin_id_t id, void *p)
{
    (void)id;
    (void)p;
    FILE *f = fopen(out_path, "w");
    if (!f)
        return;
    fprintf(f, "insns %" PRIu64 "\n", insn_total);
    for (int k = 0; k < n_watch; k++)
        fprintf(f, "addr 0x%" PRIx64 " %" PRIu64 "\n", watch_addr[k], watch_count[k]);
    fclose(f);
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv)
{
    (void)info;
    for (int i = 0; i < argc; i++) {
        if (!strncmp(argv[i], "out=", 4) && strlen(argv[i] + 4) < sizeof out_path)
            strcpy(out_path, argv[i] + 4);
        else if (!strncmp(argv[i], "addr=", 5) && n_watch < MAX_ADDRS) {
            char *end;
            uint64_t a = strtoull(argv[i] + 5, &end, 16);
            if (*end)
                return -1;
            /* Thumb function symbols have bit 0 set; instructions sit at even addresses. */
            watch_addr[n_watch++] = a & ~(uint64_t)1;
        } else
            return -1; /* unknown argument: QEMU refuses to start, so a typo is not silent */
    }
    if (!out_path[0])
        return -1;
    qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
