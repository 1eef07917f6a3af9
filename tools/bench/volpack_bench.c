/*
 * volpack_bench.c - renders a bench scene with VolPack (Lacroute's shear-warp, Debian
 * libvolpack1-dev) under qvr's conventions and times it.
 *
 *   volpack-bench SCENE.scene --size WxH [--azimuth A] [--elevation E] [--view-height-r H]
 *                 [--reps N] [--max-ray-opacity T] [--min-voxel-opacity M] [--mode classified|octree]
 *                 [--shade [--face-normals]] [-o OUT.f32]
 * Prints one line: "prep_ms=<classification or octree build> time_ms_median=<per frame> reps=N",
 * with --shade also "normals_ms=<vpVolumeNormals> shade_table_ms=<vpShadeTable>".
 * Orthographic only (VolPack 1.0 has parallel projection only).
 *
 * Mapping qvr's scene onto VolPack:
 *  - VolPack's object space puts voxel i of an axis of n voxels at (i - n/2)/maxdim (its
 *    prematrix scales the volume into the unit cube, corners at voxel edges); qvr puts it at
 *    (i - (n-1)/2)*s. The model matrix maps one onto the other: scale s*maxdim, shift s/2.
 *  - The view matrix has rows right, up, -forward (VolPack's eye looks down -Z), the projection is
 *    vpWindow(VP_PARALLEL) with qvr's orthographic view height and the image's aspect ratio.
 *  - Classification: one u8 field; opacity table = qvr's TF alpha, colour lookup table = the TF
 *    colour indexed by the same field (unshaded, one material). VolPack corrects each voxel's
 *    opacity by its own slab thickness sqrt(1 + shear_i^2 + shear_j^2) in voxel index units; qvr's
 *    alpha is per unit distance (the smallest spacing). The table is therefore raised to the power
 *    L/t, L = the world length of the ray per slice in unit distances, t = VolPack's thickness, so
 *    that after VolPack's own correction each slice gets qvr's opacity. For the isotropic scenes
 *    L/t = 1 (the table is qvr's alpha unchanged); it only differs for anisotropic spacing.
 *  - Output: VP_RGBA, 8 bits per channel, premultiplied colour (VolPack's documented compositing
 *    is colour + C*(1 - alpha)); rows are stored bottom-up and flipped here.
 *  - --shade: qvr's Blinn-Phong (qvr.h; the qvr_config_default parameters ka 0.1, kd 0.9, ks 0.2,
 *    shininess 10, one headlight) with VolPack's own shading: vpVolumeNormals puts a 13-bit
 *    normal index (central differences in index space, quantised to VP_NORM_MAX+1 = 7924
 *    directions; 0 = no normal, at the volume's faces and where the gradient is 0) into field 0
 *    in place of the colour index, vpShadeTable fills the lookup table per normal index and
 *    material, and each voxel's colour is sum_m weight_m(value) * table[normal][m]. Four
 *    materials give qvr's c' = ka c + kd D c + ks S: materials 0..2 carry ka and kd in one colour
 *    channel each (weights r(v), g(v), b(v) of the TF), material 3 the white specular ks (weight
 *    1). Two-sided lighting (VP_LIGHT_BOTH_SIDES: |N.L|, |N.H|) with the light along the view is
 *    qvr's normal turned to face the viewer. vpShadeTable takes the viewer at +z of the model
 *    matrix current when it runs, and vpSetLight a direction in the object space of the model
 *    matrix current at its call; both run under a rotation whose third row is the direction to
 *    the eye, so that L = V = H is exactly the headlight (our model matrix scales and shifts,
 *    which would tilt both), then the model matrix is restored. The shade table depends on the
 *    view (a headlight moves with the camera): its time is reported apart from the frame time,
 *    like the classification, which is the peer's most favourable reading.
 *  - --face-normals (analysis, not a bench row): after vpVolumeNormals, the voxels on the volume's
 *    faces, which VolPack leaves without a normal (ambient only), get one from qvr's clamped
 *    central differences (the border voxel repeats) through vpNormalIndex; the difference to the
 *    plain --shade image is the part of VolPack's error that its faces explain
 *    (tools/bench/README.md, "Shaded rows").
 */
#include "bench_common.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <volpack.h>

typedef struct {
    uint16_t colour_index; /* unshaded: the voxel value, indexes the colour lookup table;
                              --shade: VolPack's normal index (vpVolumeNormals) */
    uint8_t density;       /* = the voxel value, indexes the opacity table (and the weights) */
    uint8_t pad;
} vp_voxel;

/* --shade: qvr_config_default's lighting (src/qvr.h), the same in the shaded reference. */
#define SHADE_KA 0.1
#define SHADE_KD 0.9
#define SHADE_KS 0.2
#define SHADE_N 10.0
#define SHADE_MATERIALS 4

static int usage(const char *msg)
{
    fprintf(stderr, "volpack-bench: %s\n", msg);
    fprintf(stderr, "usage: volpack-bench SCENE --size WxH [--azimuth A] [--elevation E] [--view-height-r H] "
                    "[--reps N] [--max-ray-opacity T] [--min-voxel-opacity M] [--mode classified|octree] "
                    "[--shade [--face-normals]] [-o OUT.f32]\n");
    return 2;
}

/* --face-normals: VolPack's normal index for the voxels on the volume's faces, from qvr's central
 * differences with the indices clamped to the grid (src/qvr.h), in index space as VolPack's. */
static void face_normals(vp_voxel *vv, const uint8_t *vox, int nx, int ny, int nz)
{
#define V(i, j, k) ((int)vox[(size_t)(i) + (size_t)nx * ((size_t)(j) + (size_t)ny * (size_t)(k))])
#define CL(a, n) ((a) < 0 ? 0 : (a) >= (n) ? (n) - 1 : (a))
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                if (i > 0 && j > 0 && k > 0 && i < nx - 1 && j < ny - 1 && k < nz - 1)
                    continue; /* an inner voxel: vpVolumeNormals computed the same differences */
                double gx = V(CL(i + 1, nx), j, k) - V(CL(i - 1, nx), j, k);
                double gy = V(i, CL(j + 1, ny), k) - V(i, CL(j - 1, ny), k);
                double gz = V(i, j, CL(k + 1, nz)) - V(i, j, CL(k - 1, nz));
                double m = sqrt(gx * gx + gy * gy + gz * gz);
                vv[(size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k)].colour_index =
                    m > 0 ? (uint16_t)vpNormalIndex(gx / m, gy / m, gz / m) : 0;
            }
#undef V
#undef CL
}

static int vp_check(vpContext *vpc, vpResult r, const char *what)
{
    if (r != VP_OK) {
        fprintf(stderr, "volpack-bench: %s: %s\n", what, vpGetErrorString(vpGetError(vpc)));
        return -1;
    }
    return 0;
}

/* The TF evaluated at an integer voxel value: piecewise linear, constant beyond the ends. */
static bench_tf_point tf_eval(const bench_scene *s, double v)
{
    const bench_tf_point *p = s->tf;
    size_t n = s->tf_n;
    if (v <= p[0].value)
        return p[0];
    if (v >= p[n - 1].value)
        return p[n - 1];
    size_t i = 0;
    while (i + 1 < n && p[i + 1].value < v)
        i++;
    double span = p[i + 1].value - p[i].value;
    double t = span > 0 ? (v - p[i].value) / span : 1.0;
    bench_tf_point o;
    o.value = v;
    o.r = p[i].r + t * (p[i + 1].r - p[i].r);
    o.g = p[i].g + t * (p[i + 1].g - p[i].g);
    o.b = p[i].b + t * (p[i + 1].b - p[i].b);
    o.a = p[i].a + t * (p[i + 1].a - p[i].a);
    return o;
}

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *out_path = NULL, *mode = "classified";
    unsigned w = 0, h = 0;
    int reps = 5, shade = 0, faces = 0;
    double max_ray_opacity = 1.0, min_voxel_opacity = 0.0;
    bench_camera cam = {0};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (a[0] != '-') {
            scene_path = a;
            continue;
        }
        if (!strcmp(a, "--shade")) {
            shade = 1;
            continue;
        }
        if (!strcmp(a, "--face-normals")) {
            faces = 1;
            continue;
        }
        if (!v)
            return usage("option needs a value");
        i++;
        if (!strcmp(a, "--size")) {
            if (sscanf(v, "%ux%u", &w, &h) != 2 || w < 1 || h < 1 || w > 4096 || h > 4096)
                return usage("--size must be WxH, 1..4096");
        } else if (!strcmp(a, "--azimuth")) {
            cam.azimuth_deg = atof(v);
        } else if (!strcmp(a, "--elevation")) {
            cam.elevation_deg = atof(v);
        } else if (!strcmp(a, "--view-height-r")) {
            cam.view_height_r = atof(v);
        } else if (!strcmp(a, "--reps")) {
            reps = atoi(v);
            if (reps < 1 || reps > BENCH_MAX_REPS)
                return usage("--reps must be 1..BENCH_MAX_REPS (1000)");
        } else if (!strcmp(a, "--max-ray-opacity")) {
            max_ray_opacity = atof(v);
            if (!(max_ray_opacity > 0 && max_ray_opacity <= 1))
                return usage("--max-ray-opacity must be in (0,1]");
        } else if (!strcmp(a, "--min-voxel-opacity")) {
            min_voxel_opacity = atof(v);
            if (!(min_voxel_opacity >= 0 && min_voxel_opacity < 1))
                return usage("--min-voxel-opacity must be in [0,1)");
        } else if (!strcmp(a, "--mode")) {
            mode = v;
            if (strcmp(mode, "classified") && strcmp(mode, "octree"))
                return usage("--mode must be classified or octree");
        } else if (!strcmp(a, "-o")) {
            out_path = v;
        } else {
            return usage("unknown option");
        }
    }
    if (!scene_path || !w)
        return usage("needs a scene file and --size");
    if (shade && strcmp(mode, "classified"))
        return usage("--shade needs --mode classified");
    if (faces && !shade)
        return usage("--face-normals needs --shade");

    bench_scene s;
    if (bench_scene_read(scene_path, &s) != 0)
        return 2;
    uint8_t *vox = bench_scene_voxels(&s);
    if (!vox)
        return 2;
    const int nx = (int)s.dims[0], ny = (int)s.dims[1], nz = (int)s.dims[2];
    bench_view view;
    bench_view_compute(&cam, s.dims, s.spacing, &view);

    vpContext *vpc = vpCreateContext();
    int bad = 0;
    bad |= vp_check(vpc, vpSetVolumeSize(vpc, nx, ny, nz), "vpSetVolumeSize");
    /* VolPack's lookup shader needs a 2-byte colour index field: each voxel carries the value
     * twice, as the colour index (shade field 0) and as the classified density (field 1). */
    size_t nvox = (size_t)nx * ny * nz;
    vp_voxel *vv = malloc(nvox * sizeof *vv);
    if (!vv) {
        fprintf(stderr, "volpack-bench: out of memory\n");
        return 1;
    }
    for (size_t i = 0; i < nvox; i++)
        vv[i].colour_index = vox[i], vv[i].density = vox[i], vv[i].pad = 0;
    /* Shaded, the density is a shading field too (it indexes the material weights). */
    bad |= vp_check(vpc, vpSetVoxelSize(vpc, sizeof(vp_voxel), 2, shade ? 2 : 1, 1), "vpSetVoxelSize");
    bad |= vp_check(vpc, vpSetVoxelField(vpc, 0, 2, offsetof(vp_voxel, colour_index), shade ? VP_NORM_MAX : 255),
                    "vpSetVoxelField");
    bad |= vp_check(vpc, vpSetVoxelField(vpc, 1, 1, offsetof(vp_voxel, density), 255), "vpSetVoxelField");
    bad |= vp_check(vpc, vpSetRawVoxels(vpc, vv, (int)(nvox * sizeof *vv), sizeof *vv, nx * (int)sizeof *vv,
                                        nx * ny * (int)sizeof *vv), "vpSetRawVoxels");
    double normals_ms = 0;
    if (shade && !bad) {
        double tn = bench_now();
        bad |= vp_check(vpc, vpVolumeNormals(vpc, vox, (int)nvox, 1, VP_SKIP_FIELD, 0), "vpVolumeNormals");
        normals_ms = (bench_now() - tn) * 1e3;
        if (faces && !bad)
            face_normals(vv, vox, nx, ny, nz);
    }

    /* Model: VolPack object space -> qvr world (see the top comment). */
    int maxdim = nx > ny ? (nx > nz ? nx : nz) : (ny > nz ? ny : nz);
    vpMatrix4 model = {{0}}, viewm = {{0}};
    for (int a = 0; a < 3; a++) {
        model[a][a] = s.spacing[a] * maxdim;
        model[a][3] = 0.5 * s.spacing[a];
    }
    model[3][3] = 1;
    for (int c = 0; c < 3; c++) {
        viewm[0][c] = view.right[c];
        viewm[1][c] = view.up[c];
        viewm[2][c] = view.forward[c]; /* see below */
    }
    viewm[3][3] = 1;
    bad |= vp_check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "vpCurrentMatrix");
    bad |= vp_check(vpc, vpSetMatrix(vpc, model), "vpSetMatrix(model)");
    bad |= vp_check(vpc, vpCurrentMatrix(vpc, VP_VIEW), "vpCurrentMatrix");
    bad |= vp_check(vpc, vpSetMatrix(vpc, viewm), "vpSetMatrix(view)");
    bad |= vp_check(vpc, vpCurrentMatrix(vpc, VP_PROJECT), "vpCurrentMatrix");
    bad |= vp_check(vpc, vpIdentityMatrix(vpc), "vpIdentityMatrix");
    /* VolPack samples image pixel (i, j) at window position left + i*pixel_width (a pixel's
     * corner), qvr at its centre: shifting the window by half a pixel makes them coincide.
     * The depth row of the view matrix is +forward rather than -forward because VolPack's
     * vpWindow maps near to -1 without OpenGL's negation, so -forward composited the slices
     * back to front (the far faces showed through); the image plane rows are unaffected. */
    double hh = view.view_height / 2, hw = hh * w / h;
    double half_px = hw / w, half_py = hh / h;
    if (getenv("QVR_VP_NO_SHIFT"))
        half_px = half_py = 0;
    bad |= vp_check(vpc, vpWindow(vpc, VP_PARALLEL, -hw + half_px, hw + half_px, -hh + half_py, hh + half_py,
                                  -2 * view.radius - 1, 2 * view.radius + 1),
                    "vpWindow");
    bad |= vp_check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "vpCurrentMatrix");

    /* Opacity exponent L/t (see the top comment): the principal axis is the one along which the
     * ray direction in index space is largest, as in VolPack's FactorAffineView. */
    double dind[3], dmax = 0, dlen2 = 0, smin = s.spacing[0];
    int k = 0;
    for (int a = 0; a < 3; a++) {
        dind[a] = view.forward[a] / s.spacing[a];
        dlen2 += dind[a] * dind[a];
        if (s.spacing[a] < smin)
            smin = s.spacing[a];
    }
    for (int a = 0; a < 3; a++)
        if (fabs(dind[a]) / sqrt(dlen2) > dmax)
            dmax = fabs(dind[a]) / sqrt(dlen2), k = a;
    double t_volpack = sqrt(dlen2) / fabs(dind[k]);           /* index units per slice */
    double l_world = s.spacing[k] / fabs(view.forward[k]) / smin; /* unit distances per slice */
    double expo = l_world / t_volpack;

    static float opacity[256];
    static float colour[256][1][3];
    for (int v = 0; v < 256; v++) {
        bench_tf_point p = tf_eval(&s, v);
        double a = p.a > 1 - 1.0 / 65536 ? 1 - 1.0 / 65536 : p.a; /* qvr.h's clamp */
        opacity[v] = (float)(1.0 - pow(1.0 - a, expo));
        colour[v][0][0] = (float)(255.0 * p.r); /* VolPack colours are 0..255 */
        colour[v][0][1] = (float)(255.0 * p.g);
        colour[v][0][2] = (float)(255.0 * p.b);
    }
    bad |= vp_check(vpc, vpSetClassifierTable(vpc, 0, 1, opacity, sizeof opacity), "vpSetClassifierTable");
    static float shade_table[VP_NORM_MAX + 1][SHADE_MATERIALS][3];
    static float weights[256][SHADE_MATERIALS];
    double shade_table_ms = 0;
    if (!shade) {
        bad |= vp_check(vpc, vpSetLookupShader(vpc, 3, 1, 0, &colour[0][0][0], sizeof colour, 0, NULL, 0),
                        "vpSetLookupShader");
    } else {
        for (int v = 0; v < 256; v++) { /* material c's weight: the TF colour's channel c */
            for (int c = 0; c < 3; c++)
                weights[v][c] = colour[v][0][c] / 255.0f;
            weights[v][3] = 1.0f;
        }
        bad |= vp_check(vpc, vpSetLookupShader(vpc, 3, SHADE_MATERIALS, 0, &shade_table[0][0][0], sizeof shade_table, 1,
                                               &weights[0][0], sizeof weights),
                        "vpSetLookupShader");
        for (int m = 0; m < SHADE_MATERIALS; m++) {
            double e[3] = {m == 0, m == 1, m == 2}, spec = m == 3 ? SHADE_KS : 0;
            bad |= vp_check(vpc, vpSetMaterial(vpc, VP_MATERIAL0 + m, VP_AMBIENT, VP_BOTH_SIDES, SHADE_KA * e[0],
                                               SHADE_KA * e[1], SHADE_KA * e[2]), "vpSetMaterial");
            bad |= vp_check(vpc, vpSetMaterial(vpc, VP_MATERIAL0 + m, VP_DIFFUSE, VP_BOTH_SIDES, SHADE_KD * e[0],
                                               SHADE_KD * e[1], SHADE_KD * e[2]), "vpSetMaterial");
            bad |= vp_check(vpc, vpSetMaterial(vpc, VP_MATERIAL0 + m, VP_SPECULAR, VP_BOTH_SIDES, spec, spec, spec),
                            "vpSetMaterial");
            bad |= vp_check(vpc, vpSetMaterial(vpc, VP_MATERIAL0 + m, VP_SHINYNESS, VP_BOTH_SIDES, SHADE_N, 0, 0),
                            "vpSetMaterial");
        }
        bad |= vp_check(vpc, vpEnable(vpc, VP_LIGHT_BOTH_SIDES, 1), "VP_LIGHT_BOTH_SIDES");
        bad |= vp_check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_COLOR, 1, 1, 1), "vpSetLight");
        bad |= vp_check(vpc, vpEnable(vpc, VP_LIGHT0, 1), "vpEnable(VP_LIGHT0)");
        /* The headlight (see the top comment): under a rotation whose third row is the direction
         * to the eye, VolPack's viewer (+z) and the light given in object space coincide. */
        vpMatrix4 towards_eye = {{0}};
        for (int c = 0; c < 3; c++) {
            towards_eye[0][c] = view.right[c];
            towards_eye[1][c] = view.up[c];
            towards_eye[2][c] = -view.forward[c];
        }
        towards_eye[3][3] = 1;
        double ts = bench_now();
        bad |= vp_check(vpc, vpSetMatrix(vpc, towards_eye), "vpSetMatrix(shading)");
        bad |= vp_check(vpc, vpSetLight(vpc, VP_LIGHT0, VP_DIRECTION, -view.forward[0], -view.forward[1],
                                        -view.forward[2]), "vpSetLight");
        bad |= vp_check(vpc, vpShadeTable(vpc), "vpShadeTable");
        shade_table_ms = (bench_now() - ts) * 1e3;
        bad |= vp_check(vpc, vpSetMatrix(vpc, model), "vpSetMatrix(model)");
    }
    bad |= vp_check(vpc, vpSetd(vpc, VP_MIN_VOXEL_OPACITY, min_voxel_opacity), "VP_MIN_VOXEL_OPACITY");
    bad |= vp_check(vpc, vpSetd(vpc, VP_MAX_RAY_OPACITY, max_ray_opacity), "VP_MAX_RAY_OPACITY");
    unsigned char *img = calloc((size_t)w * h, 4);
    if (!img)
        bad = -1;
    else
        bad |= vp_check(vpc, vpSetImage(vpc, img, (int)w, (int)h, (int)w * 4, VP_RGBA), "vpSetImage");
    if (bad)
        return 1;

    /* Preprocessing, reported apart from the per-frame time. */
    double t0 = bench_now();
    int classified = !strcmp(mode, "classified");
    if (classified) {
        if (vp_check(vpc, vpClassifyVolume(vpc), "vpClassifyVolume"))
            return 1;
    } else {
        if (vp_check(vpc, vpMinMaxOctreeThreshold(vpc, 0, 4), "vpMinMaxOctreeThreshold") ||
            vp_check(vpc, vpCreateMinMaxOctree(vpc, 0, 4), "vpCreateMinMaxOctree"))
            return 1;
    }
    double prep_ms = (bench_now() - t0) * 1e3;

    /* At least reps frames and BENCH_MIN_SECONDS of them (short frames get more samples). */
    double *times = malloc(sizeof(double) * BENCH_MAX_REPS);
    int done = 0;
    double spent = 0;
    for (int r = -1; r < BENCH_MAX_REPS && (r < reps || spent < BENCH_MIN_SECONDS); r++) { /* -1: warm-up */
        double t1 = bench_now();
        vpResult res = classified ? vpRenderClassifiedVolume(vpc) : vpRenderRawVolume(vpc);
        double dt = bench_now() - t1;
        if (vp_check(vpc, res, classified ? "vpRenderClassifiedVolume" : "vpRenderRawVolume"))
            return 1;
        if (r >= 0)
            times[done++] = dt * 1e3, spent += dt;
    }
    double med = bench_median(times, (size_t)done);
    if (shade)
        printf("prep_ms=%.3f time_ms_median=%.3f reps=%d normals_ms=%.3f shade_table_ms=%.3f\n", prep_ms, med, done,
               normals_ms, shade_table_ms);
    else
        printf("prep_ms=%.3f time_ms_median=%.3f reps=%d\n", prep_ms, med, done);

    if (out_path) {
        float *f = malloc(sizeof(float) * 4 * w * h);
        for (unsigned y = 0; y < h; y++) {
            const unsigned char *row = img + (size_t)(h - 1 - y) * w * 4; /* bottom-up -> top-down */
            for (unsigned x = 0; x < 4 * w; x++)
                f[(size_t)y * w * 4 + x] = row[x] / 255.0f;
        }
        if (bench_image_write(out_path, f, w, h) != 0)
            return 1;
        free(f);
    }
    free(times);
    free(img);
    vpDestroyContext(vpc);
    free(vv);
    free(vox);
    return 0;
}
