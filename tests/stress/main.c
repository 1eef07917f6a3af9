/*
 * main.c - the stress campaign's driver (make stress, make test-stress, make stress-san).
 *
 *   stress [--count N] [--seed S] [--jobs J] [--no-ref] [--hash] [--ref-tol X] [--no-special]
 *          [--quick]                 a campaign of N scenes with seeds S .. S+N-1
 *   stress --replay SEED             one scene, printed, with every pixel and check
 *   stress --replay-box SEED | --replay-leap SEED   the same for the fixed tests' scenes
 *   stress --growth DIR [--quick]    the error-growth measurement (table, data for gnuplot)
 *
 * Exit status: 0 when every invariant held, 1 on any violation, 2 on a usage error.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "stress.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int usage(const char *msg)
{
    fprintf(stderr, "stress: %s (see tests/stress/README.md)\n", msg);
    return 2;
}

static bool parse_u64(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 0);
    if (errno || end == s || *end) return false;
    *out = v;
    return true;
}

/* Runs scenes seed0 + i for i = w, w + J, ... (worker w of J). */
static void run_range(uint64_t seed0, uint64_t count, int w, int jobs, const stress_options *o,
                      stress_totals *t)
{
    for (uint64_t i = (uint64_t)w; i < count; i += (uint64_t)jobs) {
        stress_scene s;
        stress_generate(&s, seed0 + i);
        stress_check_scene(&s, o, t);
        stress_scene_free(&s);
        fflush(stdout);
    }
}

int main(int argc, char **argv)
{
    uint64_t count = 1000, seed = 1, replay = 0, jobs = 2;
    bool have_replay = false, special = true, quick = false;
    int family = 0;
    const char *growth_dir = NULL;
    stress_options o = {true, false, false, 1e-5, 3};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--count") && v) { if (!parse_u64(v, &count)) return usage("--count needs a number"); i++; }
        else if (!strcmp(a, "--seed") && v) { if (!parse_u64(v, &seed)) return usage("--seed needs a number"); i++; }
        else if (!strcmp(a, "--jobs") && v) { if (!parse_u64(v, &jobs) || jobs < 1 || jobs > 64) return usage("--jobs needs 1..64"); i++; }
        else if (!strcmp(a, "--replay") && v) { if (!parse_u64(v, &replay)) return usage("--replay needs a seed"); have_replay = true; i++; }
        else if (!strcmp(a, "--replay-box") && v) { if (!parse_u64(v, &replay)) return usage("--replay-box needs a seed"); have_replay = true; family = 1; i++; }
        else if (!strcmp(a, "--replay-leap") && v) { if (!parse_u64(v, &replay)) return usage("--replay-leap needs a seed"); have_replay = true; family = 2; i++; }
        else if (!strcmp(a, "--ref-tol") && v) { o.ref_tolerance = strtod(v, NULL); if (!(o.ref_tolerance > 0)) return usage("--ref-tol needs a positive number"); i++; }
        else if (!strcmp(a, "--growth") && v) { growth_dir = v; i++; }
        else if (!strcmp(a, "--known") && v) { if (stress_set_known(v)) return 2; i++; }
        else if (!strcmp(a, "--no-ref")) o.with_reference = false;
        else if (!strcmp(a, "--hash")) { o.hash_only = true; o.with_reference = false; }
        else if (!strcmp(a, "--no-special")) special = false;
        else if (!strcmp(a, "--quick")) quick = true;
        else if (!strcmp(a, "--verbose")) o.verbose = true;
        else return usage(a);
    }
    if (growth_dir) return stress_growth(growth_dir, quick) ? 1 : 0;

    if (have_replay) {
        stress_scene s;
        if (family == 1) stress_box_scene(&s, replay);
        else if (family == 2) stress_leap_scene(&s, replay);
        else stress_generate(&s, replay);
        stress_totals t;
        memset(&t, 0, sizeof t);
        o.verbose = true;
        o.max_reports = 1000;
        int v = stress_check_scene(&s, &o, &t);
        stress_scene_free(&s);
        printf("replay seed=%llu: %d violation(s); image hash %016llx\n", (unsigned long long)replay, v,
               (unsigned long long)t.image_hash);
        return v ? 1 : 0;
    }

    double t0 = now_s();
    int special_fail = 0;
    if (special && !o.hash_only) {
        special_fail += stress_test_api(false);
        special_fail += stress_test_exp(!quick, false);
        special_fail += stress_test_dda_long(false);
        special_fail += stress_test_dda_random(seed, quick ? 2000 : 20000, false);
        special_fail += stress_test_boxes(seed, quick ? 200 : 2000, false);
        special_fail += stress_test_leap(seed, quick ? 100 : 1000, false);
        fflush(stdout);
    }

    /* the campaign, split over workers (fork; each sends its totals back through a pipe) */
    stress_totals total;
    memset(&total, 0, sizeof total);
    if (jobs == 1) {
        run_range(seed, count, 0, 1, &o, &total);
    } else {
        int fds[64][2];
        pid_t pids[64];
        for (int w = 0; w < (int)jobs; w++) {
            if (pipe(fds[w]) != 0) { perror("stress: pipe"); return 2; }
            pids[w] = fork();
            if (pids[w] < 0) { perror("stress: fork"); return 2; }
            if (pids[w] == 0) {
                close(fds[w][0]);
                stress_totals t;
                memset(&t, 0, sizeof t);
                run_range(seed, count, w, (int)jobs, &o, &t);
                ssize_t n = write(fds[w][1], &t, sizeof t);
                _exit(n == (ssize_t)sizeof t ? 0 : 3);
            }
            close(fds[w][1]);
        }
        for (int w = 0; w < (int)jobs; w++) {
            stress_totals t;
            ssize_t n = read(fds[w][0], &t, sizeof t);
            int st = 0;
            waitpid(pids[w], &st, 0);
            close(fds[w][0]);
            if (n != (ssize_t)sizeof t || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
                printf("stress: worker %d died (status %d) -- a crash in the core or the harness; "
                       "replay the last seed it printed\n", w, st);
                total.violations++;
                continue;
            }
            total.scenes += t.scenes; total.pixels += t.pixels;
            total.ref_checked_pixels += t.ref_checked_pixels;
            total.ref_vacuous_pixels += t.ref_vacuous_pixels;
            total.violations += t.violations;
            total.known += t.known;
            total.leap_scenes += t.leap_scenes;
            total.vbuffer_scenes += t.vbuffer_scenes;
            for (int k = 0; k < TF_KIND_COUNT; k++) {
                total.checked_by_tf[k] += t.checked_by_tf[k];
                total.vacuous_by_tf[k] += t.vacuous_by_tf[k];
                total.tight_by_tf[k] += t.tight_by_tf[k];
            }
            for (int k = 0; k < 32; k++) total.by_invariant[k] += t.by_invariant[k];
            if (t.max_err_over_tol > total.max_err_over_tol) total.max_err_over_tol = t.max_err_over_tol;
            total.image_hash += t.image_hash;
            total.ref_seconds += t.ref_seconds;
            total.core_seconds += t.core_seconds;
        }
    }
    double el = now_s() - t0;
    struct rusage ru_self, ru_kids;
    getrusage(RUSAGE_SELF, &ru_self);
    getrusage(RUSAGE_CHILDREN, &ru_kids);
    double cpu = ru_self.ru_utime.tv_sec + ru_self.ru_utime.tv_usec * 1e-6 + ru_self.ru_stime.tv_sec +
                 ru_kids.ru_utime.tv_sec + ru_kids.ru_utime.tv_usec * 1e-6 + ru_kids.ru_stime.tv_sec;
    if (o.hash_only) {
        printf("stress-hash %016llx scenes=%ld seed=%llu\n", (unsigned long long)total.image_hash,
               total.scenes, (unsigned long long)seed);
        return total.violations ? 1 : 0;
    }
    printf("stress: %ld scenes (seeds %llu..%llu), %ld pixels, %.1f s wall with %llu jobs, %.1f s CPU "
           "(core renders %.1f s, reference %.1f s)\n",
           total.scenes, (unsigned long long)seed, (unsigned long long)(seed + count - 1), total.pixels,
           el, (unsigned long long)jobs, cpu, total.core_seconds, total.ref_seconds);
    if (o.with_reference)
        printf("stress: reference compared on %ld pixels (%.1f%%), bound vacuous (>= 1) on %ld; "
               "largest error/tolerance %.3f\n", total.ref_checked_pixels,
               100.0 * total.ref_checked_pixels / (total.pixels ? total.pixels : 1),
               total.ref_vacuous_pixels, total.max_err_over_tol);
    if (o.with_reference)
        for (int k = 0; k < TF_KIND_COUNT; k++)
            if (total.checked_by_tf[k] + total.vacuous_by_tf[k])
                printf("stress:   TF %-14s %7ld pixels compared (%5.1f%% with an alpha tolerance < 1 LSB8), %6ld vacuous\n",
                       stress_tf_kind_name((stress_tf_kind)k), total.checked_by_tf[k],
                       total.checked_by_tf[k] ? 100.0 * total.tight_by_tf[k] / total.checked_by_tf[k] : 0.0,
                       total.vacuous_by_tf[k]);
    for (int k = 0; k < 32; k++)
        if (total.by_invariant[k])
            printf("stress:   %ld violation(s) of %s%s\n", total.by_invariant[k], stress_invariant_name(k),
                   stress_invariant_known(k) ? "  [KNOWN core bug: listed in --known, not counted]" : "");
    printf("stress: %ld scenes leapt transparent blocks in their main render\n", total.leap_scenes);
    printf("stress: %ld scenes also rendered by the V-buffer, each compared byte for byte with the cell ray caster\n",
           total.vbuffer_scenes);
    printf("stress: image hash %016llx\n", (unsigned long long)total.image_hash);
    long bad = total.violations + special_fail;
    printf("stress: %s: %ld scene violation(s), %d in the fixed tests\n", bad ? "FAIL" : "PASS",
           total.violations, special_fail);
    return bad ? 1 : 0;
}
