/* PLACEHOLDER (replaced by its owner before the session ends): vio_read_nifti. */
#include <stdio.h>

#include "io/vio_source.h"

int vio_read_nifti(const char *path, vio_source *out, char *err, size_t errlen)
{
    (void)out;
    snprintf(err, errlen, "%s: the nifti reader is not written yet", path);
    return -1;
}
