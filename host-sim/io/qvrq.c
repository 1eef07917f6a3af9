/*
 * qvrq.c - the quantity file (see qvrq.h for the format).
 */
#include "io/qvrq.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#include "common/err_line.h"
#include "render/scene.h"

#define BAD(...) do { err_set(err, errlen, __VA_ARGS__); return -1; } while (0)

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }

/* zlib's crc32 takes at most UINT_MAX bytes per call; a file is at most 68 + 16 * 4096^2. */
static uint32_t crc_of(const uint8_t *data, size_t len)
{
    uLong crc = crc32(0L, Z_NULL, 0);
    while (len > 0) {
        const uInt n = len > 0x40000000u ? 0x40000000u : (uInt)len;
        crc = crc32(crc, data, n);
        data += n;
        len -= n;
    }
    return (uint32_t)crc;
}

qvrq_header qvrq_header_of(const qvr_volume *vol, const qvr_render_config *cfg, uint32_t origin)
{
    qvrq_header h;
    memset(&h, 0, sizeof h);
    h.width = cfg->width;
    h.height = cfg->height;
    h.voxel_type = vol->type;
    h.sabella_gamma = cfg->sabella_gamma;
    h.sabella_tau = cfg->sabella_tau;
    h.unit_distance = cfg->unit_distance ? cfg->unit_distance : 65536;
    h.integration = cfg->integration;
    h.order = cfg->order;
    h.stop_all = cfg->sabella_stop_all;
    qvr_q16 smin = vol->spacing[0];
    for (int a = 1; a < 3; a++)
        smin = vol->spacing[a] < smin ? vol->spacing[a] : smin;
    const double unit = (double)h.unit_distance / 65536.0 * ((double)smin / 65536.0);
    h.two_r = unit > 0.0 ? 2.0 * scene_radius(vol) / unit : 0.0;
    h.origin = origin;
    return h;
}

int qvrq_encode(const qvrq_header *h, const qvr_sabella_q *records, uint8_t **data, size_t *len,
                char *err, size_t errlen)
{
    const size_t n = (size_t)h->width * h->height;
    const size_t body = QVRQ_HEADER_BYTES + n * QVRQ_RECORD_BYTES;
    uint8_t *b = calloc(body + 4, 1);
    *data = NULL;
    *len = 0;
    if (!b)
        BAD("out of memory for the quantity file (%zu bytes)", body + 4);
    memcpy(b, "QVRQ", 4);
    put32(b + 4, QVRQ_VERSION);
    put32(b + 8, h->width);
    put32(b + 12, h->height);
    put32(b + 16, QVRQ_RECORD_BYTES);
    put32(b + 20, (uint32_t)h->voxel_type);
    put32(b + 24, (uint32_t)h->sabella_gamma);
    put32(b + 28, (uint32_t)h->sabella_tau);
    put32(b + 32, (uint32_t)h->unit_distance);
    put32(b + 36, (uint32_t)h->integration);
    put32(b + 40, (uint32_t)h->order);
    put32(b + 44, h->stop_all ? 1u : 0u);
    uint64_t bits;
    memcpy(&bits, &h->two_r, sizeof bits);
    put32(b + 48, (uint32_t)bits);
    put32(b + 52, (uint32_t)(bits >> 32));
    put32(b + 56, h->origin);
    /* bytes 60..63: reserved, 0 */
    for (size_t k = 0; k < n; k++) {
        uint8_t *r = b + QVRQ_HEADER_BYTES + k * QVRQ_RECORD_BYTES;
        put16(r, records[k].m);
        put16(r + 2, records[k].d);
        put16(r + 4, records[k].c);
        put16(r + 6, records[k].flags);
        put32(r + 8, records[k].s);
        put32(r + 12, records[k].a);
    }
    put32(b + body, crc_of(b, body));
    *data = b;
    *len = body + 4;
    return 0;
}

int qvrq_prepare(out_pending *p, const char *path, const qvrq_header *h,
                 const qvr_sabella_q *records, char *err, size_t errlen)
{
    uint8_t *data;
    size_t len;
    if (qvrq_encode(h, records, &data, &len, err, errlen) != 0)
        return -1;
    const int rc = out_bytes_prepare(p, path, data, len, err, errlen);
    free(data);
    return rc;
}

int qvrq_decode(const uint8_t *data, size_t len, const char *name, qvrq_header *h,
                qvr_sabella_q **records, char *err, size_t errlen)
{
    if (records)
        *records = NULL;
    memset(h, 0, sizeof *h);
    if (len < 8)
        BAD("%s: %zu bytes: too short for a quantity file (a .qvrq file starts with a %u-byte "
            "header)", name, len, QVRQ_HEADER_BYTES);
    if (memcmp(data, "QVRQ", 4) != 0)
        BAD("%s: not a quantity file (its first 4 bytes are not the magic QVRQ)", name);
    const uint32_t version = get32(data + 4);
    if (version != QVRQ_VERSION)
        BAD("%s: quantity file format version %u; this qvr reads version %u", name, version,
            QVRQ_VERSION);
    if (len < QVRQ_HEADER_BYTES + 4)
        BAD("%s: %zu bytes: truncated (the header alone is %u bytes, the CRC 4)", name, len,
            QVRQ_HEADER_BYTES);
    const uint32_t w = get32(data + 8), ht = get32(data + 12), rb = get32(data + 16);
    if (rb != QVRQ_RECORD_BYTES)
        BAD("%s: record size %u bytes; version %u records are %u bytes", name, rb, QVRQ_VERSION,
            QVRQ_RECORD_BYTES);
    if (w < 1 || w > QVR_MAX_IMAGE_DIM || ht < 1 || ht > QVR_MAX_IMAGE_DIM)
        BAD("%s: image %ux%u; each dimension must be in 1..%d (QVR_MAX_IMAGE_DIM)", name, w, ht,
            QVR_MAX_IMAGE_DIM);
    const size_t n = (size_t)w * ht;
    const size_t body = QVRQ_HEADER_BYTES + n * QVRQ_RECORD_BYTES;
    if (len != body + 4)
        BAD("%s: %zu bytes, but a %ux%u quantity file is exactly %zu (%s)", name, len, w, ht,
            body + 4, len < body + 4 ? "truncated" : "data after its CRC");
    const uint32_t crc = get32(data + body), want = crc_of(data, body);
    if (crc != want)
        BAD("%s: CRC-32 mismatch (stored %08x, computed %08x): the file is damaged", name, crc,
            want);
    h->width = w;
    h->height = ht;
    const uint32_t type = get32(data + 20);
    h->sabella_gamma = (qvr_q16)get32(data + 24);
    h->sabella_tau = (qvr_q16)get32(data + 28);
    h->unit_distance = (qvr_q16)get32(data + 32);
    const uint32_t integ = get32(data + 36), order = get32(data + 40), stop = get32(data + 44);
    const uint64_t bits = (uint64_t)get32(data + 48) | (uint64_t)get32(data + 52) << 32;
    memcpy(&h->two_r, &bits, sizeof h->two_r);
    h->origin = get32(data + 56);
    const uint32_t reserved = get32(data + 60);
    /* The ranges qvr_init accepts (src/qvr_context.c), so a re-map never meets a value the
     * renderer could not have written. */
    if (type > QVR_VOXEL_U16)
        BAD("%s: voxel type %u; expected 0 (u8) or 1 (u16)", name, type);
    h->voxel_type = (qvr_voxel_type)type;
    if (h->sabella_gamma < 6554 || h->sabella_gamma > 8 * 65536)
        BAD("%s: gamma %g (Q16.16 %d) outside the core's [0.1, 8]", name,
            h->sabella_gamma / 65536.0, h->sabella_gamma);
    if (h->sabella_tau < 66 || h->sabella_tau > 1000 * 65536)
        BAD("%s: tau %g (Q16.16 %d) outside the core's [0.001, 1000]", name,
            h->sabella_tau / 65536.0, h->sabella_tau);
    if (h->unit_distance < 4096 || h->unit_distance > 1024 * 65536)
        BAD("%s: unit distance %g (Q16.16 %d) outside [1/16, 1024]", name,
            h->unit_distance / 65536.0, h->unit_distance);
    if (integ > QVR_INTEGRATE_PREINT)
        BAD("%s: integration %u; expected 0 (uniform), 1 (cell) or 2 (preint)", name, integ);
    if (order > QVR_ORDER_BACK_TO_FRONT)
        BAD("%s: order %u; expected 0 (f2b) or 1 (b2f)", name, order);
    if (stop > 1)
        BAD("%s: stop_all %u; expected 0 or 1", name, stop);
    if (!(h->two_r >= 0.0) || h->two_r > 1e12)
        BAD("%s: 2R = %g unit distances; expected a finite number in [0, 1e12]", name, h->two_r);
    if (h->origin > QVRQ_ORIGIN_REFERENCE)
        BAD("%s: origin %u; expected 0 (qvr render) or 1 (qvr reference)", name, h->origin);
    if (reserved != 0)
        BAD("%s: reserved header field is %u; version %u writes 0", name, reserved, QVRQ_VERSION);
    h->integration = (qvr_integration)integ;
    h->order = (qvr_order)order;
    h->stop_all = stop != 0;
    const uint16_t known = QVR_SABELLA_Q_DENSITY | QVR_SABELLA_Q_STOPPED;
    for (size_t k = 0; k < n; k++) {
        const uint16_t f = get16(data + QVRQ_HEADER_BYTES + k * QVRQ_RECORD_BYTES + 6);
        if ((f & ~known) || ((f & QVR_SABELLA_Q_STOPPED) && !(f & QVR_SABELLA_Q_DENSITY)))
            BAD("%s: pixel %zu,%zu has flags 0x%04x; expected a combination of 1 (density) and "
                "2 (stopped, only with density)", name, k % w, k / w, f);
    }
    if (!records)
        return 0;
    qvr_sabella_q *r = malloc(n * sizeof *r);
    if (!r)
        BAD("%s: out of memory for %ux%u quantity records", name, w, ht);
    for (size_t k = 0; k < n; k++) {
        const uint8_t *p = data + QVRQ_HEADER_BYTES + k * QVRQ_RECORD_BYTES;
        r[k].m = get16(p);
        r[k].d = get16(p + 2);
        r[k].c = get16(p + 4);
        r[k].flags = get16(p + 6);
        r[k].s = get32(p + 8);
        r[k].a = get32(p + 12);
    }
    *records = r;
    return 0;
}

int qvrq_load(const char *path, qvrq_header *h, qvr_sabella_q **records, char *err,
              size_t errlen)
{
    if (records)
        *records = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        BAD("%s: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        BAD("%s: not a regular file (a quantity file is one)", path);
    }
    /* Only the largest valid file is read whole: a bigger one is refused by its size below
     * without reading it. */
    const size_t largest = QVRQ_HEADER_BYTES + 4 +
                           (size_t)QVR_MAX_IMAGE_DIM * QVR_MAX_IMAGE_DIM * QVRQ_RECORD_BYTES;
    const size_t len = (size_t)st.st_size;
    const size_t take = len > largest ? QVRQ_HEADER_BYTES : len;
    uint8_t *data = malloc(take ? take : 1);
    if (!data) {
        fclose(f);
        BAD("%s: out of memory for %zu bytes", path, take);
    }
    const size_t got = fread(data, 1, take, f);
    const int rerr = ferror(f);
    fclose(f);
    if (got != take || rerr) {
        free(data);
        BAD("%s: read error after %zu of %zu bytes", path, got, take);
    }
    int rc;
    if (take < len) {
        /* Too big for any image: the header's own checks first (magic, version, dims), then
         * the size. */
        qvrq_header scratch;
        rc = qvrq_decode(data, take, path, &scratch, NULL, err, errlen);
        if (rc == 0 || strstr(err, "truncated"))
            err_set(err, errlen, "%s: %zu bytes: larger than any quantity file (at most %zu)",
                    path, len, largest);
        rc = -1;
    } else {
        rc = qvrq_decode(data, len, path, h, records, err, errlen);
    }
    free(data);
    return rc;
}
