/*
 * inv3.c - vio_read_inv3: InVesalius 3 projects (.inv3), a gzipped tar (read with libarchive)
 * holding main.plist (an XML property list, read with libplist) and the volume it names, by
 * default matrix.dat, plus masks, surfaces and measurements qvr ignores.
 *
 * What InVesalius writes (invesalius/project.py, SavePlistProject): main.plist has a dict
 * "matrix" with "filename" (the member), "shape" ([z, y, x]) and "dtype" (a numpy dtype name,
 * int16 for every project InVesalius creates), and "spacing" ([sx, sy, sz] in mm). The member is
 * a numpy memmap of that shape in C order, so x varies fastest, then y, then z: qvr's order. The
 * memmap is in the writer's native byte order, little-endian on every platform InVesalius runs
 * on. The project states no patient orientation (InVesalius keeps it in its own axial/coronal/
 * sagittal convention), so the source has none.
 *
 * Members may sit in a folder inside the tar (InVesalius writes them under a temporary folder's
 * name); they are matched by their base name. The tar is read in two passes, the plist first, so
 * that the member order does not matter and the samples are read straight into their buffer.
 */
#include <archive.h>
#include <archive_entry.h>
#include <math.h>
#include <plist/plist.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/vio_source.h"
#include "qvr.h"

/* The largest main.plist qvr reads: InVesalius writes about 2 KB. */
#define INV3_MAX_PLIST_BYTES (1u << 20)

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* Opens the archive; NULL with err set on failure. */
static struct archive *open_archive(const char *path, char *err, size_t errlen)
{
    struct archive *a = archive_read_new();
    if (!a) {
        snprintf(err, errlen, "%s: out of memory for libarchive", path);
        return NULL;
    }
    archive_read_support_filter_gzip(a);
    archive_read_support_filter_none(a);
    archive_read_support_format_tar(a);
    if (archive_read_open_filename(a, path, 65536) != ARCHIVE_OK) {
        snprintf(err, errlen, "%s: cannot read it as an InVesalius project (a gzipped tar): %s",
                 path,
                 archive_error_string(a) ? archive_error_string(a) : "libarchive cannot open it");
        archive_read_free(a);
        return NULL;
    }
    return a;
}

/* Advances a to the member called name (base name); returns 1 found (with its size), 0 not in
 * the archive, -1 on a read error (err set). */
static int find_member(struct archive *a, const char *path, const char *name, int64_t *size,
                       char *err, size_t errlen)
{
    struct archive_entry *e;
    int r;
    while ((r = archive_read_next_header(a, &e)) == ARCHIVE_OK || r == ARCHIVE_WARN) {
        const char *n = archive_entry_pathname(e);
        if (n && archive_entry_filetype(e) == AE_IFREG && strcmp(base_name(n), name) == 0) {
            *size = archive_entry_size_is_set(e) ? archive_entry_size(e) : -1;
            return 1;
        }
    }
    if (r == ARCHIVE_EOF)
        return 0;
    snprintf(err, errlen, "%s: the archive is damaged while looking for %s: %s", path, name,
             archive_error_string(a) ? archive_error_string(a) : "read error");
    return -1;
}

/* Reads exactly want bytes of the current member into buf; returns the count read, or -1 on a
 * read error (err set). */
static int64_t read_member(struct archive *a, const char *path, const char *name, void *buf,
                           size_t want, char *err, size_t errlen)
{
    size_t got = 0;
    while (got < want) {
        la_ssize_t r = archive_read_data(a, (char *)buf + got, want - got);
        if (r < 0) {
            snprintf(err, errlen, "%s: reading %s fails after %zu of %zu bytes: %s", path, name,
                     got, want, archive_error_string(a) ? archive_error_string(a) : "read error");
            return -1;
        }
        if (r == 0)
            break;
        got += (size_t)r;
    }
    return (int64_t)got;
}

/* The numpy dtype names InVesalius may write, little-endian ("<i2" style names included). */
static int dtype_to_type(const char *d, vio_sample_type *t)
{
    static const struct { const char *name; const char *code; vio_sample_type t; } map[] = {
        {"uint8", "|u1", VIO_S_U8},   {"int8", "|i1", VIO_S_I8},    {"uint16", "<u2", VIO_S_U16},
        {"int16", "<i2", VIO_S_I16},  {"uint32", "<u4", VIO_S_U32}, {"int32", "<i4", VIO_S_I32},
        {"uint64", "<u8", VIO_S_U64}, {"int64", "<i8", VIO_S_I64},  {"float32", "<f4", VIO_S_F32},
        {"float64", "<f8", VIO_S_F64},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++) {
        if (!strcmp(d, map[i].name) || !strcmp(d, map[i].code)) {
            *t = map[i].t;
            return 0;
        }
    }
    return -1;
}

/* A number from a plist integer or real node; false if it is neither. */
static bool node_number(plist_t n, double *v)
{
    if (!n)
        return false;
    if (plist_get_node_type(n) == PLIST_UINT) {
        uint64_t u = 0;
        plist_get_uint_val(n, &u);
        /* libplist stores XML <integer>s as PLIST_UINT; negative ones come back two's-complement */
        *v = (double)(int64_t)u;
        return true;
    }
    if (plist_get_node_type(n) == PLIST_REAL) {
        plist_get_real_val(n, v);
        return true;
    }
    return false;
}

typedef struct {
    char member[256];
    uint64_t dims[3];
    vio_sample_type type;
    double spacing[3];
    bool spacing_from_file;
    char dtype[32];
} inv3_matrix;

/* Parses main.plist (len bytes at xml) into m; 0 on success. */
/* A plist string node's text, or NULL if it holds a NUL byte: libplist's plist_get_string_val
 * asserts (aborting the process) on those (tests/fuzz/regress/inv3/plist-assert-string-nul), so
 * the pointer and its length are read instead. The text lives as long as the node. */
static const char *plist_string(plist_t node)
{
    uint64_t len = 0;
    const char *p = plist_get_string_ptr(node, &len);
    if (!p || memchr(p, '\0', (size_t)len))
        return NULL;
    return p;
}

static int parse_main_plist(const char *path, const char *xml, size_t len, inv3_matrix *m,
                            char *err, size_t errlen)
{
    plist_t root = NULL;
    plist_from_xml(xml, (uint32_t)len, &root);
    if (!root || plist_get_node_type(root) != PLIST_DICT) {
        snprintf(err, errlen, "%s: main.plist is not an XML property list holding a dict", path);
        if (root)
            plist_free(root);
        return -1;
    }
    int rc = -1;
    plist_t matrix = plist_dict_get_item(root, "matrix");
    if (!matrix || plist_get_node_type(matrix) != PLIST_DICT) {
        snprintf(err, errlen, "%s: main.plist has no \"matrix\" dict (not an InVesalius 3 "
                 "project, or one without a volume)", path);
        goto done;
    }
    plist_t fname = plist_dict_get_item(matrix, "filename");
    const char *s = NULL;
    if (fname && plist_get_node_type(fname) == PLIST_STRING && !(s = plist_string(fname))) {
        snprintf(err, errlen, "%s: main.plist's matrix filename holds a NUL byte", path);
        goto done;
    }
    snprintf(m->member, sizeof m->member, "%s", s ? base_name(s) : "matrix.dat");
    plist_t dtype = plist_dict_get_item(matrix, "dtype");
    if (!dtype || plist_get_node_type(dtype) != PLIST_STRING) {
        snprintf(err, errlen, "%s: main.plist's matrix has no \"dtype\" string", path);
        goto done;
    }
    if (!(s = plist_string(dtype))) {
        snprintf(err, errlen, "%s: main.plist's matrix dtype holds a NUL byte", path);
        goto done;
    }
    snprintf(m->dtype, sizeof m->dtype, "%s", s);
    if (dtype_to_type(m->dtype, &m->type) != 0) {
        snprintf(err, errlen, "%s: matrix dtype \"%s\" is not supported (allowed: uint8, int8, "
                 "uint16, int16, uint32, int32, uint64, int64, float32, float64, little-endian)",
                 path, m->dtype);
        goto done;
    }
    plist_t shape = plist_dict_get_item(matrix, "shape");
    if (!shape || plist_get_node_type(shape) != PLIST_ARRAY || plist_array_get_size(shape) != 3) {
        snprintf(err, errlen, "%s: main.plist's matrix \"shape\" is not an array of 3 integers "
                 "(z, y, x)", path);
        goto done;
    }
    double zyx[3];
    for (uint32_t i = 0; i < 3; i++) {
        if (!node_number(plist_array_get_item(shape, i), &zyx[i]) || zyx[i] != floor(zyx[i])) {
            snprintf(err, errlen, "%s: matrix shape entry %u is not an integer", path, i);
            goto done;
        }
        if (zyx[i] < 1) {
            snprintf(err, errlen, "%s: matrix shape entry %u (of z,y,x) is %g (each must be "
                     "1..%d)", path, i, zyx[i], QVR_MAX_DIM);
            goto done;
        }
        if (zyx[i] > 1e18) {
            snprintf(err, errlen, "%s: matrix shape entry %u (%g) overflows 64 bits", path, i,
                     zyx[i]);
            goto done;
        }
    }
    m->dims[0] = (uint64_t)zyx[2];
    m->dims[1] = (uint64_t)zyx[1];
    m->dims[2] = (uint64_t)zyx[0];
    for (int a = 0; a < 3; a++)
        m->spacing[a] = 1.0;
    plist_t sp = plist_dict_get_item(root, "spacing");
    if (sp && plist_get_node_type(sp) == PLIST_ARRAY && plist_array_get_size(sp) == 3) {
        double v[3];
        bool ok = true;
        for (uint32_t i = 0; i < 3; i++)
            ok = ok && node_number(plist_array_get_item(sp, i), &v[i]) && v[i] > 0 &&
                 isfinite(v[i]);
        if (!ok) {
            snprintf(err, errlen, "%s: main.plist \"spacing\" must be 3 positive numbers", path);
            goto done;
        }
        memcpy(m->spacing, v, sizeof v);
        m->spacing_from_file = true;
    }
    rc = 0;
done:
    plist_free(root);
    return rc;
}

int vio_read_inv3(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: cannot open (no such regular file)", path);
        return -1;
    }
    /* Pass 1: main.plist. */
    struct archive *a = open_archive(path, err, errlen);
    if (!a)
        return -1;
    int64_t size = 0;
    int f = find_member(a, path, "main.plist", &size, err, errlen);
    if (f <= 0) {
        if (f == 0)
            snprintf(err, errlen, "%s: the archive has no main.plist (not an InVesalius 3 "
                     "project)", path);
        archive_read_free(a);
        return -1;
    }
    if (size < 0 || size > (int64_t)INV3_MAX_PLIST_BYTES) {
        snprintf(err, errlen, "%s: main.plist is %lld bytes (allowed: 1..%u)", path,
                 (long long)size, INV3_MAX_PLIST_BYTES);
        archive_read_free(a);
        return -1;
    }
    char *xml = malloc((size_t)size + 1);
    if (!xml) {
        snprintf(err, errlen, "%s: out of memory", path);
        archive_read_free(a);
        return -1;
    }
    int64_t got = read_member(a, path, "main.plist", xml, (size_t)size, err, errlen);
    archive_read_free(a);
    if (got < 0 || got < size) {
        if (got >= 0)
            snprintf(err, errlen, "%s: main.plist ends after %lld of its %lld bytes (archive cut "
                     "short)", path, (long long)got, (long long)size);
        free(xml);
        return -1;
    }
    xml[size] = '\0';
    inv3_matrix m;
    memset(&m, 0, sizeof m);
    int rc = parse_main_plist(path, xml, (size_t)size, &m, err, errlen);
    free(xml);
    if (rc != 0)
        return -1;
    size_t count = 0;
    if (vio_check_dims(path, m.dims, m.type, &count, err, errlen) != 0)
        return -1;
    const size_t want = count * vio_sample_bytes(m.type);

    /* Pass 2: the matrix member, whose size must be exactly what the shape and dtype say. */
    a = open_archive(path, err, errlen);
    if (!a)
        return -1;
    f = find_member(a, path, m.member, &size, err, errlen);
    if (f <= 0) {
        if (f == 0)
            snprintf(err, errlen, "%s: the archive has no %s, the member main.plist names", path,
                     m.member);
        archive_read_free(a);
        return -1;
    }
    if (size >= 0 && (uint64_t)size != want) {
        snprintf(err, errlen, "%s: %s holds %lld bytes, the shape %llu,%llu,%llu (z,y,x) of %s "
                 "needs %zu", path, m.member, (long long)size, (unsigned long long)m.dims[2],
                 (unsigned long long)m.dims[1], (unsigned long long)m.dims[0], m.dtype, want);
        archive_read_free(a);
        return -1;
    }
    void *data = malloc(want ? want : 1);
    if (!data) {
        snprintf(err, errlen, "%s: out of memory for %zu bytes of samples", path, want);
        archive_read_free(a);
        return -1;
    }
    got = read_member(a, path, m.member, data, want, err, errlen);
    archive_read_free(a);
    if (got < 0 || (uint64_t)got < want) {
        if (got >= 0)
            snprintf(err, errlen, "%s: %s ends after %lld of its %zu bytes (archive cut short)",
                     path, m.member, (long long)got, want);
        free(data);
        return -1;
    }
    if (m.type == VIO_S_F32 || m.type == VIO_S_F64) {
        for (size_t i = 0; i < count; i++) {
            double v = m.type == VIO_S_F32 ? ((const float *)data)[i] : ((const double *)data)[i];
            if (!isfinite(v)) {
                snprintf(err, errlen, "%s: sample %zu is NaN or infinite (float data must be "
                         "finite)", path, i);
                free(data);
                return -1;
            }
        }
    }
    out->data = data;
    out->type = m.type;
    memcpy(out->dims, m.dims, sizeof m.dims);
    memcpy(out->spacing, m.spacing, sizeof m.spacing);
    out->spacing_from_file = m.spacing_from_file;
    out->slope = 1.0;
    out->intercept = 0.0;
    for (int i = 0; i < 3; i++)
        out->direction[i][i] = 1.0;
    out->format = VIO_FMT_INV3;
    snprintf(out->note, sizeof out->note, "InVesalius project, %.32s %.16s, no patient orientation",
             m.member, m.dtype);
    return 0;
}
