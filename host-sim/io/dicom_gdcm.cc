/*
 * dicom_gdcm.cc - vio_read_dicom through Debian's GDCM (libgdcm-dev): the only C++ in qvr,
 * behind the C function of vio_source.h. Every C++ exception stops at that boundary.
 *
 * path is either
 *  - one file: a single slice (nz = 1) or a multi-frame image, with GDCM's own spacing, origin
 *    and direction for it (GDCM knows the per-modality places: PixelSpacing, GridFrameOffsetVector
 *    of RT dose, the functional groups of enhanced images); or
 *  - a folder of slices: the files GDCM reads as single-frame images (others are skipped), all of
 *    one series (several SeriesInstanceUIDs are refused with the count), sorted by the position
 *    of ImagePositionPatient along the slice normal (row x column cosines); the slice spacing is
 *    the mean step and a step further than VIO_DICOM_SPACING_TOL from it is refused.
 * The stored samples are kept unmodified (GDCM decodes every transfer syntax it supports: JPEG,
 * JPEG-LS, JPEG 2000, RLE, deflate); RescaleSlope/RescaleIntercept become slope/intercept.
 * Colour (SamplesPerPixel != 1) and 1-bit images are refused.
 */
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <new>
#include <set>
#include <string>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>
#include <sys/stat.h>

#include "gdcmAttribute.h"
#include "gdcmImage.h"
#include "gdcmImageHelper.h"
#include "gdcmImageReader.h"
#include "gdcmReader.h"
#include "gdcmTrace.h"

extern "C" {
#include "io/vio_source.h"
}

namespace {

/* Uneven slice spacing: a step may differ from the mean step by this much, in mm, plus 1% of
 * the mean. ImagePositionPatient is written as decimal strings of at most 16 characters, so
 * real series carry about 1e-4..1e-3 mm of rounding; a missing slice shows as a whole step. */
constexpr double VIO_DICOM_SPACING_TOL_MM = 0.01;
constexpr double VIO_DICOM_SPACING_TOL_REL = 0.01;

struct reader_error {
    std::string msg;
};

[[noreturn]] void fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void fail(const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw reader_error{buf};
}

/* The vio type of a GDCM pixel format with one sample per pixel; throws otherwise. */
vio_sample_type sample_type(const char *what, const gdcm::PixelFormat &pf)
{
    if (pf.GetSamplesPerPixel() != 1)
        fail("%s: SamplesPerPixel is %u: colour images are not supported (qvr reads "
             "single-sample grayscale)", what, (unsigned)pf.GetSamplesPerPixel());
    switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: return VIO_S_U8;
    case gdcm::PixelFormat::INT8: return VIO_S_I8;
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16: return VIO_S_U16;
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16: return VIO_S_I16;
    case gdcm::PixelFormat::UINT32: return VIO_S_U32;
    case gdcm::PixelFormat::INT32: return VIO_S_I32;
    case gdcm::PixelFormat::UINT64: return VIO_S_U64;
    case gdcm::PixelFormat::INT64: return VIO_S_I64;
    case gdcm::PixelFormat::FLOAT32: return VIO_S_F32;
    case gdcm::PixelFormat::FLOAT64: return VIO_S_F64;
    default:
        break;
    }
    fail("%s: BitsAllocated %u, PixelRepresentation %u is not supported (allowed: 8, 16, 32 or "
         "64 bits, signed or unsigned, or float)", what, (unsigned)pf.GetBitsAllocated(),
         (unsigned)pf.GetPixelRepresentation());
}

bool has_tag(const gdcm::DataSet &ds, uint16_t group, uint16_t element)
{
    return ds.FindDataElement(gdcm::Tag(group, element)) &&
           !ds.GetDataElement(gdcm::Tag(group, element)).IsEmpty();
}

std::string string_value(const gdcm::DataSet &ds, uint16_t group, uint16_t element)
{
    if (!has_tag(ds, group, element))
        return std::string();
    const gdcm::ByteValue *bv = ds.GetDataElement(gdcm::Tag(group, element)).GetByteValue();
    if (!bv)
        return std::string();
    std::string s(bv->GetPointer(), bv->GetLength());
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
        s.pop_back();
    return s;
}

void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Unit vectors of rows, columns and the normal from the six direction cosines; false if they
 * are not two (nearly) orthonormal vectors. */
bool axes_from_cosines(const double *c, double dir[3][3])
{
    for (int a = 0; a < 2; a++) {
        double n = std::sqrt(c[3 * a] * c[3 * a] + c[3 * a + 1] * c[3 * a + 1] +
                             c[3 * a + 2] * c[3 * a + 2]);
        if (!(n > 0.5 && n < 1.5) || !std::isfinite(n))
            return false;
        for (int r = 0; r < 3; r++)
            dir[a][r] = c[3 * a + r] / n;
    }
    cross(dir[0], dir[1], dir[2]);
    double n = std::sqrt(dir[2][0] * dir[2][0] + dir[2][1] * dir[2][1] + dir[2][2] * dir[2][2]);
    if (!(n > 0.9))
        return false;
    for (int r = 0; r < 3; r++)
        dir[2][r] /= n;
    return true;
}

/* Copies the decoded (not rescaled) samples of an image into dst, which holds bytes bytes;
 * ds is the image's data set, whose native pixel data must hold the whole image (a second
 * guard after check_pixel_data_length, for elements whose length field is short). */
void copy_buffer(const char *what, const gdcm::DataSet &ds, const gdcm::Image &img, char *dst,
                 size_t bytes)
{
    if (ds.FindDataElement(gdcm::Tag(0x7fe0, 0x0010))) {
        const gdcm::ByteValue *bv = ds.GetDataElement(gdcm::Tag(0x7fe0, 0x0010)).GetByteValue();
        if (bv && bv->GetLength() < bytes)
            fail("%s: the pixel data holds %u bytes, the image needs %zu (truncated file)", what,
                 (unsigned)bv->GetLength(), bytes);
    }
    const unsigned long len = img.GetBufferLength();
    if (len != bytes)
        fail("%s: GDCM decodes %lu bytes of pixel data, the dimensions and type need %zu", what,
             len, bytes);
    if (!img.GetBuffer(dst))
        fail("%s: GDCM cannot decode the pixel data (truncated, or a transfer syntax it does "
             "not support)", what);
}

/* Index of the first non-finite float sample, or -1. */
long long first_nonfinite(const void *data, vio_sample_type t, size_t count)
{
    if (t == VIO_S_F32) {
        const float *p = static_cast<const float *>(data);
        for (size_t i = 0; i < count; i++)
            if (!std::isfinite(p[i]))
                return (long long)i;
    } else if (t == VIO_S_F64) {
        const double *p = static_cast<const double *>(data);
        for (size_t i = 0; i < count; i++)
            if (!std::isfinite(p[i]))
                return (long long)i;
    }
    return -1;
}

/* A malloc'd buffer that frees itself unless released (exceptions pass through the reader). */
struct sample_buffer {
    void *p = nullptr;
    ~sample_buffer() { std::free(p); }
    void *release()
    {
        void *r = p;
        p = nullptr;
        return r;
    }
};

void *allocate(const char *what, size_t bytes)
{
    void *p = std::malloc(bytes ? bytes : 1);
    if (!p)
        fail("%s: out of memory for %zu bytes of samples", what, bytes);
    return p;
}

/* GDCM allocates an element's value from its length field before reading it, so a file of a
 * few hundred bytes whose element claims 900 MB makes it allocate 900 MB (found by the fuzzer:
 * tests/fuzz/regress/dicom/gdcm-element-length-909mb). This walks the file's elements first and
 * refuses any defined length longer than what is left in the file, stepping into sequences and
 * items so that nested lengths are checked too. It only reads tags and lengths; GDCM still
 * parses everything. Returns false if the file is not a DICOM Part 10 file (no "DICM" at byte
 * 128), true if every length fits; throws on the first that
 * does not. */
bool check_element_lengths(const char *what, const char *file)
{
    struct stat st;
    if (stat(file, &st) != 0)
        fail("%s: cannot open", what);
    const uint64_t size = (uint64_t)st.st_size;
    FILE *f = std::fopen(file, "rb");
    if (!f)
        fail("%s: cannot open", what);
    struct closer {
        FILE *f;
        ~closer() { std::fclose(f); }
    } close_f{f};
    auto read_at = [&](uint64_t pos, unsigned char *b, size_t n) {
        return pos + n <= size && std::fseek(f, (long)pos, SEEK_SET) == 0 &&
               std::fread(b, 1, n, f) == n;
    };
    unsigned char b[12];
    uint64_t pos = 0;
    bool meta = false, explicit_vr = true, big = false;
    if (read_at(128, b, 4) && std::memcmp(b, "DICM", 4) == 0) {
        pos = 132;
        meta = true;
    } else {
        /* No Part 10 preamble: GDCM could guess a bare data set, but Debian's GDCM asserts (and
         * aborts the process) on some such guesses (tests/fuzz/regress/dicom/gdcm-assert-4-bytes),
         * so only Part 10 files are read. */
        return false;
    }
    std::string syntax;
    auto u16 = [&](const unsigned char *p, bool be) -> uint32_t {
        return be ? (uint32_t)(p[0] << 8 | p[1]) : (uint32_t)(p[0] | p[1] << 8);
    };
    auto u32 = [&](const unsigned char *p, bool be) -> uint32_t {
        return be ? (u16(p, true) << 16 | u16(p + 2, true)) : (u16(p, false) | u16(p + 2, false) << 16);
    };
    while (pos + 8 <= size) {
        if (!read_at(pos, b, 8))
            return true;
        if (meta && u16(b, false) != 0x0002) {
            /* The file meta group (explicit VR little endian) ends; the data set's syntax. */
            meta = false;
            if (syntax == "1.2.840.10008.1.2")
                explicit_vr = false;
            else if (syntax == "1.2.840.10008.1.2.2")
                big = true;
            else if (syntax == "1.2.840.10008.1.2.1.99")
                return true; /* deflated: the lengths are inside the zlib stream */
        }
        const bool be = big && !meta;
        const bool ex = explicit_vr || meta;
        const uint32_t group = u16(b, be), element = u16(b + 2, be);
        if (group == 0xfffe) { /* item or delimiter: always a 4-byte length, no VR */
            const uint32_t len = u32(b + 4, be);
            pos += 8;
            if (element == 0xe000 && len != 0xffffffffu && len > size - pos)
                fail("%s: a sequence item claims %u bytes, only %llu remain in the file "
                     "(corrupt or truncated)", what, (unsigned)len, (unsigned long long)(size - pos));
            continue; /* step into the item (or past the delimiter) */
        }
        uint32_t len;
        bool sequence = false;
        uint64_t head = 8;
        if (ex) {
            if (!std::isupper(b[4]) || !std::isupper(b[5])) {
                /* The file meta group must be explicit VR; Debian's GDCM asserts (aborting the
                 * process) when it is not (tests/fuzz/regress/dicom/gdcm-abort). */
                if (meta)
                    fail("%s: element (%04x,%04x) of the file meta group has no explicit VR "
                         "(corrupt DICOM header)", what, group, element);
                return true; /* not a VR: GDCM will refuse the file */
            }
            const std::string vr(reinterpret_cast<const char *>(b + 4), 2);
            static const char *const long_vrs[] = {"OB", "OD", "OF", "OL", "OV", "OW",
                                                   "SQ", "UC", "UN", "UR", "UT", "SV", "UV"};
            bool is_long = false;
            for (const char *v : long_vrs)
                is_long |= vr == v;
            if (is_long) {
                if (!read_at(pos, b, 12))
                    fail("%s: the file ends inside the header of element (%04x,%04x)", what,
                         group, element);
                len = u32(b + 8, be);
                head = 12;
            } else {
                len = u16(b + 6, be);
            }
            sequence = vr == "SQ";
        } else {
            len = u32(b + 4, be);
        }
        pos += head;
        if (len == 0xffffffffu)
            continue; /* undefined length (sequence, encapsulated pixel data): step into it */
        if (len > size - pos) {
            if (group == 0x7fe0 && element == 0x0010)
                fail("%s: the pixel data is cut short: the file holds %llu of its %u bytes",
                     what, (unsigned long long)(size - pos), (unsigned)len);
            fail("%s: element (%04x,%04x) claims %u bytes, only %llu remain in the file "
                 "(corrupt or truncated)", what, group, element, (unsigned)len,
                 (unsigned long long)(size - pos));
        }
        if (meta && group == 0x0002 && element == 0x0010 && len <= 64) {
            char uid[65] = "";
            if (read_at(pos, reinterpret_cast<unsigned char *>(uid), len)) {
                syntax.assign(uid, len);
                while (!syntax.empty() && (syntax.back() == '\0' || syntax.back() == ' '))
                    syntax.pop_back();
            }
        }
        /* An implicit-VR sequence is told by its first item tag. */
        unsigned char item[4];
        if (!ex && len >= 8 && read_at(pos, item, 4) && u16(item, be) == 0xfffe &&
            u16(item + 2, be) == 0xe000)
            sequence = true;
        if (!sequence)
            pos += len;
    }
    /* Debian's GDCM asserts (aborting the process) on a stream that ends inside the file meta
     * group or inside an element's header (tests/fuzz/regress/open/dicom-ends-after-preamble). */
    if (meta)
        fail("%s: the file ends inside its DICOM file meta group (truncated)", what);
    if (pos < size)
        fail("%s: the file ends inside the header of an element (truncated)", what);
    return true;
}

/* Debian's GDCM is built with assertions, and ImageHelper::GetSpacingValue asserts (aborts the
 * process) on an RT dose grid whose GridFrameOffsetVector comes without NumberOfFrames (pydicom's
 * rtdose_1frame.dcm). Such a header is refused before GDCM looks at its spacing. */
void refuse_what_gdcm_aborts_on(const char *what, const gdcm::DataSet &ds)
{
    const bool rt_dose = string_value(ds, 0x0008, 0x0016) == "1.2.840.10008.5.1.4.1.1.481.2";
    if ((rt_dose || has_tag(ds, 0x3004, 0x000c)) && !has_tag(ds, 0x0028, 0x0008))
        fail("%s: an RT dose grid (GridFrameOffsetVector) without NumberOfFrames is not "
             "supported (GDCM cannot compute its spacing)", what);
}

/* Reads the header of file up to its PixelData element, skipping the samples (so the stream
 * stands at their first byte); false if it is not a DICOM file GDCM can parse. Every length in
 * the file is checked first (check_element_lengths). */
bool read_header(gdcm::Reader &h, const char *file)
{
    if (!check_element_lengths(file, file))
        return false;
    const gdcm::Tag pixel_data(0x7fe0, 0x0010);
    h.SetFileName(file);
    if (!h.ReadUpToTag(pixel_data, std::set<gdcm::Tag>{pixel_data}))
        return false;
    refuse_what_gdcm_aborts_on(file, h.GetFile().GetDataSet());
    return true;
}

/* GDCM reads native (unencapsulated) pixel data that the file cuts short with a warning only,
 * padding it with zeros; qvr refuses it. h has read the header with read_header, so the stream
 * stands at the first sample and the four bytes before it are the element's 32-bit length (in
 * every VR encoding PixelData can have: implicit, or explicit OB/OW with the long form). */
void check_pixel_data_length(const char *what, const char *file, const gdcm::Reader &h)
{
    const gdcm::TransferSyntax &ts = h.GetFile().GetHeader().GetDataSetTransferSyntax();
    /* GDCM 3.0.21 (Debian 12) scrambles 32- and 64-bit samples of the retired Explicit VR Big
     * Endian syntax (pydicom's rtdose_expb.dcm decodes to other values than rtdose.dcm). */
    const gdcm::PixelFormat pf = gdcm::ImageHelper::GetPixelFormatValue(h.GetFile());
    if (ts == gdcm::TransferSyntax::ExplicitVRBigEndian && pf.GetBitsAllocated() > 16)
        fail("%s: Explicit VR Big Endian with %u-bit samples is not supported (GDCM decodes "
             "it wrongly; allowed: 8 or 16 bits in that syntax, any size in little-endian "
             "syntaxes)",
             what, (unsigned)pf.GetBitsAllocated());
    if (ts.IsEncapsulated() || ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian)
        return; /* fragments (the codec checks them) or a deflated stream (zlib checks it) */
    const uint64_t start = h.GetStreamCurrentPosition();
    const int head = ts.IsExplicit() ? 12 : 8;
    if (start < (uint64_t)head)
        return;
    FILE *f = std::fopen(file, "rb");
    if (!f)
        fail("%s: cannot open", what);
    unsigned char e[12];
    const bool ok = std::fseek(f, (long)(start - head), SEEK_SET) == 0 &&
                    std::fread(e, 1, (size_t)head, f) == (size_t)head &&
                    std::fseek(f, 0, SEEK_END) == 0;
    const long size = ok ? std::ftell(f) : -1;
    std::fclose(f);
    const bool big = ts.GetSwapCode() == gdcm::SwapCode::BigEndian;
    auto u16 = [&](int o) -> uint32_t {
        return big ? (e[o] << 8 | e[o + 1]) : (e[o] | e[o + 1] << 8);
    };
    const uint32_t vl = big ? (u16(head - 4) << 16 | u16(head - 2))
                            : (u16(head - 4) | u16(head - 2) << 16);
    if (!ok || size < 0 || u16(0) != 0x7fe0 || u16(2) != 0x0010 || vl == 0xffffffffu)
        return; /* no native PixelData element here: ImageReader decides */
    if ((uint64_t)size < start + vl)
        fail("%s: the pixel data is cut short: the file holds %llu of its %u bytes", what,
             (unsigned long long)((uint64_t)size > start ? (uint64_t)size - start : 0),
             (unsigned)vl);
}

/* One file: a slice or a multi-frame image, GDCM's geometry for it. */
void read_one_file(const char *path, vio_source *out)
{
    gdcm::ImageReader r;
    r.SetFileName(path);
    /* Before decoding anything: the header's dims against the limits. */
    {
        gdcm::Reader h;
        if (!read_header(h, path))
            fail("%s: not a DICOM file GDCM can read", path);
        const gdcm::DataSet &ds = h.GetFile().GetDataSet();
        if (!has_tag(ds, 0x0028, 0x0010) || !has_tag(ds, 0x0028, 0x0011))
            fail("%s: a DICOM file without an image (no Rows/Columns)", path);
        check_pixel_data_length(path, path, h);
        const vio_sample_type t =
            sample_type(path, gdcm::ImageHelper::GetPixelFormatValue(h.GetFile()));
        std::vector<unsigned int> d = gdcm::ImageHelper::GetDimensionsValue(h.GetFile());
        uint64_t dims[3] = {d.size() > 0 ? d[0] : 0u, d.size() > 1 ? d[1] : 0u,
                            d.size() > 2 && d[2] > 0 ? d[2] : 1u};
        size_t count;
        char err[512];
        if (vio_check_dims(path, dims, t, &count, err, sizeof err) != 0)
            throw reader_error{err};
    }
    if (!r.Read())
        fail("%s: GDCM cannot read it as an image (truncated, not an image, or an unsupported "
             "transfer syntax)", path);
    const gdcm::Image &img = r.GetImage();
    const vio_sample_type t = sample_type(path, img.GetPixelFormat());
    const unsigned nd = img.GetNumberOfDimensions();
    uint64_t dims[3] = {img.GetDimension(0), img.GetDimension(1), nd > 2 ? img.GetDimension(2) : 1};
    size_t count;
    char err[512];
    if (vio_check_dims(path, dims, t, &count, err, sizeof err) != 0)
        throw reader_error{err};
    const size_t bytes = count * vio_sample_bytes(t);
    sample_buffer buf;
    buf.p = allocate(path, bytes);
    copy_buffer(path, r.GetFile().GetDataSet(), img, static_cast<char *>(buf.p), bytes);
    const long long bad = first_nonfinite(buf.p, t, count);
    if (bad >= 0)
        fail("%s: sample %lld is NaN or infinite (float data must be finite)", path, bad);

    const gdcm::DataSet &ds = r.GetFile().GetDataSet();
    out->type = t;
    for (int a = 0; a < 3; a++) {
        out->dims[a] = dims[a];
        const double s = img.GetSpacing(a);
        out->spacing[a] = s > 0 && std::isfinite(s) ? s : 1.0;
    }
    /* One slice has no slice spacing (GDCM guesses one per modality); 1 says "none". */
    if (dims[2] == 1)
        out->spacing[2] = 1.0;
    out->spacing_from_file = has_tag(ds, 0x0028, 0x0030) || has_tag(ds, 0x3004, 0x000c) ||
                             has_tag(ds, 0x5200, 0x9229);
    out->slope = img.GetSlope();
    out->intercept = img.GetIntercept();
    if (!(out->slope != 0.0) || !std::isfinite(out->slope) || !std::isfinite(out->intercept))
        fail("%s: RescaleSlope %g / RescaleIntercept %g are not usable (slope must be finite "
             "and non-zero)", path, out->slope, out->intercept);
    double dir[3][3];
    if ((has_tag(ds, 0x0020, 0x0037) || has_tag(ds, 0x5200, 0x9229)) &&
        axes_from_cosines(img.GetDirectionCosines(), dir)) {
        std::memcpy(out->direction, dir, sizeof dir);
        for (int a = 0; a < 3; a++)
            out->origin[a] = img.GetOrigin(a);
        out->has_orientation = true;
    } else {
        for (int a = 0; a < 3; a++)
            out->direction[a][a] = 1.0;
    }
    std::snprintf(out->note, sizeof out->note, "DICOM file, %u frame%s, transfer syntax %s",
                  (unsigned)dims[2],
                  dims[2] == 1 ? "" : "s",
                  gdcm::TransferSyntax::GetTSString(img.GetTransferSyntax()));
    out->data = buf.release();
}

struct slice_info {
    std::string file;
    std::string name; /* the file name within the folder, for messages */
    std::string series;
    unsigned cols = 0, rows = 0, frames = 1;
    gdcm::PixelFormat pf;
    double ipp[3] = {0, 0, 0};
    double iop[6] = {0, 0, 0, 0, 0, 0};
    bool has_ipp = false, has_iop = false, has_spacing = false;
    double spacing[2] = {1, 1};
    double slope = 1, intercept = 0;
    double along = 0; /* position along the normal */
};

/* The regular files of a folder, sorted by name (for stable messages). */
std::vector<std::string> list_files(const char *dir)
{
    std::vector<std::string> files;
    DIR *d = opendir(dir);
    if (!d)
        fail("%s: cannot open the folder", dir);
    while (struct dirent *e = readdir(d)) {
        if (e->d_name[0] == '.')
            continue;
        std::string f = std::string(dir) + "/" + e->d_name;
        struct stat st;
        if (stat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode))
            files.push_back(f);
    }
    closedir(d);
    std::sort(files.begin(), files.end());
    return files;
}

/* The header of one slice (read up to the pixel data); false if it is not a DICOM image. */
bool read_slice_header(const std::string &file, slice_info &s)
{
    gdcm::Reader h;
    if (!read_header(h, file.c_str()))
        return false;
    const gdcm::File &f = h.GetFile();
    const gdcm::DataSet &ds = f.GetDataSet();
    if (!has_tag(ds, 0x0028, 0x0010) || !has_tag(ds, 0x0028, 0x0011))
        return false;
    check_pixel_data_length(file.c_str(), file.c_str(), h);
    s.file = file;
    s.name = file.substr(file.rfind('/') + 1);
    s.series = string_value(ds, 0x0020, 0x000e);
    std::vector<unsigned int> d = gdcm::ImageHelper::GetDimensionsValue(f);
    s.cols = d.size() > 0 ? d[0] : 0;
    s.rows = d.size() > 1 ? d[1] : 0;
    s.frames = d.size() > 2 && d[2] > 0 ? d[2] : 1;
    s.pf = gdcm::ImageHelper::GetPixelFormatValue(f);
    s.has_ipp = has_tag(ds, 0x0020, 0x0032);
    s.has_iop = has_tag(ds, 0x0020, 0x0037);
    if (s.has_ipp) {
        gdcm::Attribute<0x0020, 0x0032> at;
        at.SetFromDataSet(ds);
        for (int i = 0; i < 3; i++)
            s.ipp[i] = at[i];
    }
    if (s.has_iop) {
        gdcm::Attribute<0x0020, 0x0037> at;
        at.SetFromDataSet(ds);
        for (int i = 0; i < 6; i++)
            s.iop[i] = at[i];
    }
    s.has_spacing = has_tag(ds, 0x0028, 0x0030);
    std::vector<double> sp = gdcm::ImageHelper::GetSpacingValue(f);
    for (int i = 0; i < 2; i++)
        s.spacing[i] = sp.size() > (size_t)i && sp[i] > 0 && std::isfinite(sp[i]) ? sp[i] : 1.0;
    std::vector<double> is = gdcm::ImageHelper::GetRescaleInterceptSlopeValue(f);
    if (is.size() >= 2) {
        s.intercept = is[0];
        s.slope = is[1];
    }
    return true;
}

void read_series(const char *dir, vio_source *out)
{
    std::vector<slice_info> slices;
    for (const std::string &f : list_files(dir)) {
        slice_info s;
        if (read_slice_header(f, s))
            slices.push_back(s);
    }
    if (slices.empty())
        fail("%s: the folder holds no DICOM image GDCM can read", dir);
    std::map<std::string, size_t> series;
    for (const slice_info &s : slices)
        series[s.series]++;
    if (series.size() > 1)
        fail("%s: the folder holds %zu series (SeriesInstanceUID): qvr reads one series per "
             "folder; move the others out", dir, series.size());
    if (slices.size() == 1) {
        read_one_file(slices[0].file.c_str(), out);
        return;
    }
    const slice_info &first = slices[0];
    const vio_sample_type t = sample_type(first.file.c_str(), first.pf);
    double dir3[3][3];
    for (const slice_info &s : slices) {
        if (s.frames != 1)
            fail("%s: %s has %u frames: a folder must hold single-frame slices (open a "
                 "multi-frame file by itself)", dir, s.name.c_str(), s.frames);
        if (!s.has_ipp || !s.has_iop)
            fail("%s: %s has no ImagePositionPatient/ImageOrientationPatient: the slices "
                 "cannot be ordered", dir, s.name.c_str());
        if (s.cols != first.cols || s.rows != first.rows)
            fail("%s: %s is %ux%u, %s is %ux%u: every slice of a series must have the same "
                 "size", dir, first.name.c_str(), first.cols, first.rows, s.name.c_str(), s.cols,
                 s.rows);
        if (sample_type(s.file.c_str(), s.pf) != t)
            fail("%s: %s stores %s, %s stores %s: every slice must have the same pixel type",
                 dir, first.name.c_str(), vio_sample_name(t), s.name.c_str(),
                 vio_sample_name(sample_type(s.file.c_str(), s.pf)));
        for (int i = 0; i < 6; i++)
            if (std::fabs(s.iop[i] - first.iop[i]) > 1e-4)
                fail("%s: %s and %s have different ImageOrientationPatient (slices of one "
                     "volume must be parallel)", dir, first.name.c_str(), s.name.c_str());
        if (s.slope != first.slope || s.intercept != first.intercept)
            fail("%s: %s has rescale %g,%g, %s has %g,%g: qvr needs one RescaleSlope and "
                 "RescaleIntercept for the series", dir, first.name.c_str(), first.slope,
                 first.intercept, s.name.c_str(), s.slope, s.intercept);
    }
    if (!axes_from_cosines(first.iop, dir3))
        fail("%s: ImageOrientationPatient of %s is not two unit vectors", dir,
             first.name.c_str());
    for (slice_info &s : slices)
        s.along = s.ipp[0] * dir3[2][0] + s.ipp[1] * dir3[2][1] + s.ipp[2] * dir3[2][2];
    std::stable_sort(slices.begin(), slices.end(),
                     [](const slice_info &a, const slice_info &b) { return a.along < b.along; });
    const size_t n = slices.size();
    const double step = (slices[n - 1].along - slices[0].along) / (double)(n - 1);
    const double tol = VIO_DICOM_SPACING_TOL_MM + VIO_DICOM_SPACING_TOL_REL * std::fabs(step);
    if (!(step > 0))
        fail("%s: the %zu slices all lie at the same position along the normal (duplicates?)",
             dir, n);
    for (size_t i = 1; i < n; i++) {
        const double d = slices[i].along - slices[i - 1].along;
        if (std::fabs(d - step) > tol)
            fail("%s: uneven slice spacing: %s to %s is %.6g mm, the mean step is %.6g mm "
                 "(allowed difference %.3g mm: %.3g mm + %.0f%%)", dir,
                 slices[i - 1].name.c_str(), slices[i].name.c_str(), d, step, tol,
                 VIO_DICOM_SPACING_TOL_MM, 100 * VIO_DICOM_SPACING_TOL_REL);
    }
    uint64_t dims[3] = {first.cols, first.rows, n};
    size_t count;
    char err[512];
    if (vio_check_dims(dir, dims, t, &count, err, sizeof err) != 0)
        throw reader_error{err};
    const size_t w = vio_sample_bytes(t);
    const size_t slice_bytes = (size_t)first.cols * first.rows * w;
    sample_buffer buf;
    buf.p = allocate(dir, count * w);
    std::string syntax;
    for (size_t k = 0; k < n; k++) {
        gdcm::ImageReader r;
        r.SetFileName(slices[k].file.c_str());
        if (!r.Read())
            fail("%s: GDCM cannot read %s as an image (truncated, or an unsupported transfer "
                 "syntax)", dir, slices[k].name.c_str());
        const gdcm::Image &img = r.GetImage();
        if (img.GetDimension(0) != first.cols || img.GetDimension(1) != first.rows ||
            sample_type(slices[k].file.c_str(), img.GetPixelFormat()) != t)
            fail("%s: %s decodes to a different size or type than its header", dir,
                 slices[k].name.c_str());
        copy_buffer(slices[k].file.c_str(), r.GetFile().GetDataSet(), img,
                    static_cast<char *>(buf.p) + k * slice_bytes,
                    slice_bytes);
        if (k == 0)
            syntax = gdcm::TransferSyntax::GetTSString(img.GetTransferSyntax());
    }
    const long long bad = first_nonfinite(buf.p, t, count);
    if (bad >= 0)
        fail("%s: sample %lld is NaN or infinite (float data must be finite)", dir, bad);
    if (!(first.slope != 0.0) || !std::isfinite(first.slope) || !std::isfinite(first.intercept))
        fail("%s: RescaleSlope %g / RescaleIntercept %g are not usable (slope must be finite "
             "and non-zero)", dir, first.slope, first.intercept);

    out->type = t;
    for (int a = 0; a < 3; a++)
        out->dims[a] = dims[a];
    out->spacing[0] = first.spacing[0];
    out->spacing[1] = first.spacing[1];
    out->spacing[2] = step;
    out->spacing_from_file = first.has_spacing;
    out->slope = first.slope;
    out->intercept = first.intercept;
    std::memcpy(out->direction, dir3, sizeof dir3);
    for (int a = 0; a < 3; a++)
        out->origin[a] = slices[0].ipp[a];
    out->has_orientation = true;
    std::snprintf(out->note, sizeof out->note, "DICOM series, %zu slices, transfer syntax %s",
                  n,
                  syntax.c_str());
    out->data = buf.release();
}

} // namespace

/* The codecs under GDCM (libjpeg, OpenJPEG, CharLS) print their own errors on stderr, which
 * gdcm::Trace does not govern; while the reader runs, file descriptor 2 goes to /dev/null so
 * that qvr prints its one line. (Loading runs before any render thread exists.) */
struct quiet_stderr {
    int saved = -1;
    quiet_stderr()
    {
        std::fflush(stderr);
        saved = dup(2);
        const int null_fd = open("/dev/null", O_WRONLY);
        if (saved >= 0 && null_fd >= 0)
            dup2(null_fd, 2);
        if (null_fd >= 0)
            close(null_fd);
    }
    ~quiet_stderr()
    {
        std::fflush(stderr);
        if (saved >= 0) {
            dup2(saved, 2);
            close(saved);
        }
    }
};

extern "C" int vio_read_dicom(const char *path, vio_source *out, char *err, size_t errlen)
{
    std::memset(out, 0, sizeof *out);
    quiet_stderr quiet;
    /* GDCM reports on std::cerr; qvr prints one line. */
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    gdcm::Trace::DebugOff();
    try {
        struct stat st;
        if (stat(path, &st) != 0)
            fail("%s: cannot open (no such file or folder)", path);
        if (S_ISDIR(st.st_mode))
            read_series(path, out);
        else
            read_one_file(path, out);
        out->format = VIO_FMT_DICOM;
        return 0;
    } catch (const reader_error &e) {
        std::snprintf(err, errlen, "%s", e.msg.c_str());
    } catch (const std::bad_alloc &) {
        std::snprintf(err, errlen, "%s: out of memory while reading the DICOM data", path);
    } catch (const std::exception &e) {
        std::snprintf(err, errlen, "%s: GDCM failed: %s", path, e.what());
    } catch (...) {
        std::snprintf(err, errlen, "%s: GDCM failed with an unknown exception", path);
    }
    std::free(out->data);
    std::memset(out, 0, sizeof *out);
    return -1;
}
