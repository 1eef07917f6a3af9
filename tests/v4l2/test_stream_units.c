/*
 * test_stream_units.c - host unit tests (cmocka) for the parts of `qvr stream` that need no
 * device: the BT.601 YUYV conversion, the other stream formats, the animations, and the V4L2
 * output's refusal of things that are not output devices.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "video/animate.h"
#include "io/tf.h"
#include "video/v4l2_out.h"
#include "video/yuv.h"

/* Every 24-bit colour: Y, Cb, Cr within 1 LSB of the exact BT.601 limited-range values.
 * Tolerance: the 1/256 integer coefficients are off the exact ones by at most 0.5/256 each
 * (about 0.5 LSB at full scale together) and the result is rounded once (0.5 LSB); measured
 * maxima are 0.76 LSB (Y) and 0.99 LSB (chroma), see yuv.h. */
static void yuyv_matches_bt601_for_every_colour(void **state)
{
    (void)state;
    double worst_y = 0, worst_c = 0;
    for (int r = 0; r < 256; r++)
        for (int g = 0; g < 256; g++)
            for (int b = 0; b < 256; b++) {
                const uint8_t p[3] = {(uint8_t)r, (uint8_t)g, (uint8_t)b};
                uint8_t o[4];
                yuv_pair_to_yuyv(p, p, o);
                double y = 0.299 * r + 0.587 * g + 0.114 * b;
                double ey = 16 + 219 * y / 255, ecb = 128 + 224 * (b - y) / (1.772 * 255),
                       ecr = 128 + 224 * (r - y) / (1.402 * 255);
                worst_y = fmax(worst_y, fmax(fabs(o[0] - ey), fabs(o[2] - ey)));
                worst_c = fmax(worst_c, fmax(fabs(o[1] - ecb), fabs(o[3] - ecr)));
            }
    printf("yuyv: worst error Y %.3f LSB, Cb/Cr %.3f LSB\n", worst_y, worst_c);
    assert_true(worst_y <= 1.0);
    assert_true(worst_c <= 1.0);
}

/* Fixed points of the limited range, exactly: black, white, grey, pure primaries' luma. */
static void yuyv_known_values(void **state)
{
    (void)state;
    const uint8_t black[3] = {0, 0, 0}, white[3] = {255, 255, 255}, red[3] = {255, 0, 0},
                  blue[3] = {0, 0, 255};
    uint8_t o[4];
    yuv_pair_to_yuyv(black, black, o);
    assert_memory_equal(o, ((uint8_t[]){16, 128, 16, 128}), 4);
    yuv_pair_to_yuyv(white, white, o);
    assert_memory_equal(o, ((uint8_t[]){235, 128, 235, 128}), 4);
    yuv_pair_to_yuyv(red, red, o);
    assert_int_equal(o[0], 82);  /* 16 + 0.299*219 = 81.5 -> 82 (half up) */
    assert_int_equal(o[3], 240); /* Cr of pure red is the top of the chroma range */
    yuv_pair_to_yuyv(blue, blue, o);
    assert_int_equal(o[1], 240); /* Cb of pure blue likewise */
    /* A pair shares the chroma of its mean colour: black + white = mid grey chroma 128, and
     * each pixel keeps its own luma. */
    yuv_pair_to_yuyv(black, white, o);
    assert_memory_equal(o, ((uint8_t[]){16, 128, 235, 128}), 4);
}

static void formats_and_sizes(void **state)
{
    (void)state;
    char err[256];
    assert_int_equal(yuv_check_size(YUV_PIX_YUYV, 63, 48, err, sizeof err), -1);
    assert_non_null(strstr(err, "even width"));
    assert_int_equal(yuv_check_size(YUV_PIX_YUYV, 64, 48, err, sizeof err), 0);
    assert_int_equal(yuv_check_size(YUV_PIX_RGB24, 63, 48, err, sizeof err), 0);
    assert_int_equal(yuv_check_size(YUV_PIX_GREY, 0, 48, err, sizeof err), -1);
    yuv_pix p;
    assert_int_equal(yuv_pix_parse("gray", &p), 0);
    assert_int_equal(p, YUV_PIX_GREY);
    assert_int_equal(yuv_pix_parse("bgr4", &p), -1);
    /* RGB565 is little-endian in V4L2, whatever the host's byte order. */
    const uint16_t px[2] = {0xF800, 0x001F};
    uint8_t out[4];
    yuv_convert(YUV_PIX_RGB565, px, 2, 1, out);
    assert_memory_equal(out, ((uint8_t[]){0x00, 0xF8, 0x1F, 0x00}), 4);
    /* A YUYV row of 4 pixels is 2 independent pairs. */
    const uint8_t rgb[12] = {255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 0, 0};
    uint8_t yuyv[8];
    yuv_convert(YUV_PIX_YUYV, rgb, 4, 1, yuyv);
    assert_memory_equal(yuyv, ((uint8_t[]){235, 128, 235, 128, 16, 128, 16, 128}), 8);
}

static scene_desc small_scene(void)
{
    scene_desc s;
    memset(&s, 0, sizeof s);
    s.vol.type = QVR_VOXEL_U8;
    s.vol.nx = s.vol.ny = 2;
    s.vol.nz = 8;
    s.voxel_storage = malloc(32);
    memset(s.voxel_storage, 200, 32);
    s.vol.voxels = s.voxel_storage;
    assert_int_equal(tf_preset("vtk-ramp", QVR_VOXEL_U8, s.tf, &s.tf_n), 0);
    s.cam.azimuth_deg = 10 * 65536;
    return s;
}

static void orbit_advances_360_over_period(void **state)
{
    (void)state;
    scene_desc s = small_scene(), f;
    anim_state a;
    char err[128];
    assert_int_equal(anim_init(&a, &s, ANIM_ORBIT, 24, err, sizeof err), 0);
    for (uint64_t k = 0; k < 50; k++) {
        anim_frame(&a, &s, k, &f);
        /* 360/24 = 15 degrees per frame, exactly representable: */
        assert_int_equal(f.cam.azimuth_deg, (qvr_q16)((10 + 15 * (k % 24)) % 360 * 65536));
        assert_null(f.voxel_storage);
    }
    anim_free(&a);
    scene_free(&s);
}

/* TF'(v) = TF(v - shift): at each original point moved inside the range, TF' has that point's
 * colour; at 0 and at the top it has the interpolated TF; outside [first, last] it is constant. */
static void tf_shift_is_exact(void **state)
{
    (void)state;
    scene_desc s = small_scene();
    qvr_tf_point out[QVR_MAX_TF_POINTS + 2];
    /* No shift: the TF restricted to [0, 255] is the TF itself plus its end values. */
    size_t n = anim_shift_tf(s.tf, s.tf_n, 0, 255, out);
    for (size_t i = 1; i + 1 < n; i++) {
        assert_true(out[i].value > out[i - 1].value || out[i].value == out[i - 1].value);
    }
    assert_int_equal(out[0].value, 0);
    assert_int_equal(out[n - 1].value, 255 * 256);
    /* Shift by +40: vtk-ramp's alpha is 0 up to 80, so TF' alpha is 0 up to 120 and the point
     * at 160 (alpha 0.3) moves to 200. */
    n = anim_shift_tf(s.tf, s.tf_n, 40 * 256, 255, out);
    int found = 0;
    for (size_t i = 0; i < n; i++) {
        if (out[i].value == 200 * 256) {
            assert_int_equal(out[i].a, (uint32_t)floor(0.3 * 65536 + 0.5));
            found = 1;
        }
        if (out[i].value <= 120 * 256)
            assert_int_equal(out[i].a, 0);
        if (i)
            assert_true(out[i].value >= out[i - 1].value);
    }
    assert_true(found);
    /* At the top, TF'(255) = TF(215): on the segment 160 (0.3) .. 255 (0.8) of vtk-ramp. */
    double expect = 0.3 + (0.8 - 0.3) * (215.0 - 160.0) / (255.0 - 160.0);
    assert_true(fabs(out[n - 1].a / 65536.0 - expect) <= 1.0 / 65536);
    scene_free(&s);
}

static void slice_moves_a_slab(void **state)
{
    (void)state;
    scene_desc s = small_scene(), f;
    anim_state a;
    char err[128];
    assert_int_equal(anim_init(&a, &s, ANIM_SLICE, 7, err, sizeof err), 0);
    /* nz = 8: slab of 2 layers, first layer floor(7 p / 7) = p, p = 0..6. */
    for (uint64_t k = 0; k < 7; k++) {
        anim_frame(&a, &s, k, &f);
        const uint8_t *v = f.vol.voxels;
        for (uint32_t z = 0; z < 8; z++)
            for (int i = 0; i < 4; i++)
                assert_int_equal(v[z * 4 + i], (z >= k && z < k + 2) ? 200 : 0);
    }
    anim_free(&a);
    scene_free(&s);
}

static void v4l2_refuses_non_devices(void **state)
{
    (void)state;
    v4l2o_device d;
    char err[512];
    assert_int_equal(v4l2o_open(&d, "/nonexistent/video9", V4L2O_IO_AUTO, 0, 64, 48, 128, 30, 100, err,
                                sizeof err), V4L2O_ERR_OPEN);
    assert_non_null(strstr(err, "no such device"));
    assert_int_equal(v4l2o_open(&d, "/dev/null", V4L2O_IO_AUTO, 0, 64, 48, 128, 30, 100, err, sizeof err),
                     V4L2O_ERR_NOT_OUTPUT);
    assert_non_null(strstr(err, "not a V4L2 device"));
    char tmpl[] = "/tmp/qvr-v4l2-test-XXXXXX";
    int fd = mkstemp(tmpl);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(v4l2o_open(&d, tmpl, V4L2O_IO_AUTO, 0, 64, 48, 128, 30, 100, err, sizeof err),
                     V4L2O_ERR_NOT_OUTPUT);
    unlink(tmpl);
    assert_non_null(strstr(v4l2o_strerror(ENODEV), "gone"));
    assert_non_null(strstr(v4l2o_strerror(EIO), "removed"));
    assert_non_null(strstr(v4l2o_strerror(EBUSY), "busy"));
    assert_non_null(strstr(v4l2o_strerror(EPIPE), "consumer"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(yuyv_matches_bt601_for_every_colour),
        cmocka_unit_test(yuyv_known_values),
        cmocka_unit_test(formats_and_sizes),
        cmocka_unit_test(orbit_advances_360_over_period),
        cmocka_unit_test(tf_shift_is_exact),
        cmocka_unit_test(slice_moves_a_slab),
        cmocka_unit_test(v4l2_refuses_non_devices),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
