/*
 * read_source - test driver for the format readers (host-sim/io/vio_source.h): reads one file
 * with the named reader (or through vio_open's detection with "auto") and prints one line of
 * what the real-file tests compare with values established by an independent reader:
 *   format F type T dims X,Y,Z spacing SX,SY,SZ slope A intercept B min LO max HI fnv1a 0xH
 * (min/max over physical values, %.9g; fnv1a of the stored samples, vio_source_fnv1a), then
 * with --orient a second line: the axis statement of vio_orient and the dims after it.
 * Exit status 0, or 2 with the reader's one-line message on stderr.
 *
 * Usage: read_source auto|nrrd|nifti|meta|vtk|dicom|den|inv3 PATH [--orient]
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/vio_source.h"
#include "io/volume_io.h"

typedef int (*reader_fn)(const char *, vio_source *, char *, size_t);

int main(int argc, char **argv)
{
    static const struct { const char *name; reader_fn fn; } readers[] = {
        {"nrrd", vio_read_nrrd}, {"nifti", vio_read_nifti}, {"meta", vio_read_meta},
        {"vtk", vio_read_vtk},   {"dicom", vio_read_dicom}, {"den", vio_read_den},
        {"inv3", vio_read_inv3},
    };
    if (argc < 3 || argc > 4 || (argc == 4 && strcmp(argv[3], "--orient") != 0)) {
        fprintf(stderr, "usage: read_source auto|nrrd|nifti|meta|vtk|dicom|den|inv3 PATH [--orient]\n");
        return 2;
    }
    char err[512] = "";
    vio_source s;
    memset(&s, 0, sizeof s);
    int rc = -1;
    if (!strcmp(argv[1], "auto")) {
        vio_load_opts o;
        memset(&o, 0, sizeof o);
        rc = vio_open(argv[2], &o, &s, err, sizeof err);
    } else {
        size_t i = 0;
        while (i < sizeof readers / sizeof readers[0] && strcmp(readers[i].name, argv[1]) != 0)
            i++;
        if (i == sizeof readers / sizeof readers[0]) {
            fprintf(stderr, "read_source: unknown reader %s\n", argv[1]);
            return 2;
        }
        rc = readers[i].fn(argv[2], &s, err, sizeof err);
    }
    if (rc != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    const size_t n = (size_t)(s.dims[0] * s.dims[1] * s.dims[2]);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        double v = vio_source_value(&s, i);
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    printf("format %s type %s dims %" PRIu64 ",%" PRIu64 ",%" PRIu64 " spacing %.9g,%.9g,%.9g "
           "slope %.9g intercept %.9g min %.9g max %.9g fnv1a 0x%016" PRIx64 "\n",
           vio_format_name(s.format), vio_sample_name(s.type), s.dims[0], s.dims[1], s.dims[2],
           s.spacing[0], s.spacing[1], s.spacing[2], s.slope, s.intercept, lo, hi,
           vio_source_fnv1a(&s));
    if (argc == 4) {
        char axes[64] = "";
        if (vio_orient(&s, axes, sizeof axes, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            vio_source_free(&s);
            return 2;
        }
        printf("axes %s dims %" PRIu64 ",%" PRIu64 ",%" PRIu64 " spacing %.9g,%.9g,%.9g fnv1a 0x%016" PRIx64 "\n",
               axes, s.dims[0], s.dims[1], s.dims[2], s.spacing[0], s.spacing[1], s.spacing[2],
               vio_source_fnv1a(&s));
    }
    vio_source_free(&s);
    return 0;
}
