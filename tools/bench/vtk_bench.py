#!/usr/bin/python3
"""vtk_bench.py - renders bench scenes with VTK 9.1's vtkFixedPointVolumeRayCastMapper under
qvr's conventions, times them and writes their exact images.

Run with /usr/bin/python3 (Debian's python3-vtk9) under Xvfb (this VTK build has only an X
window class):  xvfb-run -a /usr/bin/python3 vtk_bench.py JOBS
JOBS (a file, or - for stdin): one job per line,
"SCENE W H AZIMUTH ELEVATION VIEW_HEIGHT_R STEP REPS OUT.f32 TAG [BLEND [THREADS]]"
(VIEW_HEIGHT_R 0 = qvr's default 2, the bounding sphere's diameter; BLEND ea, the default,
for emission-absorption compositing, shade for the same with ShadeOn (below), or mip for maximum
intensity projection; THREADS, default 1,
the mapper's SetNumberOfThreads, 1..MAX_THREADS). For every job one line on stdout:
"TAG first_ms=<first render of this scene, which builds gradients and the min-max volume; -1 if
the scene was already warm in this blend mode; shading's first render also builds the encoded
normals> time_ms_median=<median GetTimeToDraw of at least REPS renders, and of
at least MIN_SECONDS of them, after a warm-up> cpu_per_wall=<process CPU time / wall time over
the timed renders: about 1 on one thread, up to THREADS with more>". A bad job line is one
message on stderr and exit status 2.

Mapping qvr's scene (src/qvr.h) onto VTK:
 - vtkImageData origin -(n-1)/2*s per axis, so voxel centres are at qvr's world positions.
 - vtkCamera: focal point 0, position = qvr's eye, view up +Z, parallel projection with
   parallel scale = half of qvr's view height; the viewport is the whole W x H window.
 - TF: vtkColorTransferFunction (RGB space) and vtkPiecewiseFunction with the same control
   points; scalar-opacity unit distance = the smallest spacing (qvr's default unit distance).
 - MIP: SetBlendModeToMaximumIntensity; VTK maps the ray's maximum through the colour and
   opacity functions and premultiplies, as qvr.h's MIP (colour c(m)*a(m), alpha a(m)).
 - Linear interpolation, unshaded, sample distance STEP x smallest spacing,
   AutoAdjustSampleDistancesOff, image sample distance 1, THREADS threads (default one): the
   global thread cap (vtkMultiThreader.SetGlobalMaximumNumberOfThreads) is MAX_THREADS, and each
   job sets the mapper's own thread count (its vtkMultiThreader, which splits the image rows);
   cpu_per_wall in the reply shows that a one-thread job really ran on one core.
 - shade: vtkVolumeProperty ShadeOn with qvr_config_default's lighting (ambient 0.1, diffuse
   0.9, specular 0.2, specular power 10: SHADE below) and one light, a headlight of intensity 1
   with white ambient, diffuse and specular colours (vtkLight SetLightTypeToHeadlight; the
   renderer's automatic light is switched off), two-sided lighting on (VTK then flips a normal
   that points away from the viewer, which is qvr's normal turned to face the viewer). VTK's
   own model beyond that: per-voxel gradients by central differences, encoded as a direction
   index and a magnitude byte (vtkFixedPointVolumeRayCastMapper's gradient tables), a shading
   table per direction index (vtkEncodedGradientShader, rebuilt per render), and at each sample
   the diffuse and specular table entries of the cell's eight voxels interpolated trilinearly.
 - The image is the mapper's own ray-cast image (GetRayCastImage: premultiplied RGBA,
   0..32767 = 0..1, rows bottom-up, placed at its image origin in the viewport), not the window's
   8-bit pixels, which went through a linearly filtered textured quad.
"""
import ctypes
import math
import os
import re
import struct
import sys
import time

import vtkmodules.all as vtk

MIN_SECONDS, MAX_REPS = 0.2, 1000  # as BENCH_MIN_SECONDS, BENCH_MAX_REPS in bench_common.h
MAX_THREADS = 2  # the machine's cores; one-thread jobs set the mapper to 1
SHADE = dict(ambient=0.1, diffuse=0.9, specular=0.2, power=10.0)  # qvr_config_default's (src/qvr.h)


def fail(msg):
    sys.stderr.write("vtk_bench: %s\n" % msg)
    sys.exit(2)


def read_tf(path):
    pts = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split('#', 1)[0].split()
            if not line:
                continue
            if len(line) != 5:
                fail("%s:%d: expected 'value r g b alpha'" % (path, n))
            pts.append([float(x) for x in line])
    if not pts:
        fail("%s: no control points" % path)
    return pts


def read_scene(path):
    d = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if len(w) >= 2:
                d[w[0]] = w[1:]
    try:
        base = os.path.dirname(path)
        raw = d['raw'][0]
        tf = d['tf'][0]
        return {
            'raw': raw if raw.startswith('/') else os.path.join(base, raw),
            'dims': [int(x) for x in d['dims'][:3]],
            'spacing': [float(x) for x in d['spacing'][:3]],
            'tf': read_tf(tf if tf.startswith('/') else os.path.join(base, tf)),
        }
    except (KeyError, ValueError, IndexError):
        fail("%s: needs raw, dims, spacing and tf lines" % path)


class Scene:
    def __init__(self, path):
        s = read_scene(path)
        self.s = s
        nx, ny, nz = s['dims']
        if os.path.getsize(s['raw']) != nx * ny * nz:
            fail("%s: expected %d bytes" % (s['raw'], nx * ny * nz))
        rd = vtk.vtkImageReader2()
        rd.SetFileName(s['raw'])
        rd.SetDataScalarTypeToUnsignedChar()
        rd.SetFileDimensionality(3)
        rd.SetDataExtent(0, nx - 1, 0, ny - 1, 0, nz - 1)
        rd.SetDataSpacing(*s['spacing'])
        rd.SetDataOrigin(*[-(n - 1) / 2.0 * sp for n, sp in zip(s['dims'], s['spacing'])])
        rd.SetFileLowerLeft(True)  # x fastest, then y, then z: no row flip
        rd.Update()
        self.reader = rd
        self.smin = min(s['spacing'])
        m = vtk.vtkFixedPointVolumeRayCastMapper()
        m.SetInputConnection(rd.GetOutputPort())
        m.SetNumberOfThreads(1)
        m.AutoAdjustSampleDistancesOff()
        m.SetImageSampleDistance(1.0)
        m.SetSampleDistance(self.smin)
        self.mapper = m
        prop = vtk.vtkVolumeProperty()
        prop.SetInterpolationTypeToLinear()
        prop.ShadeOff()
        prop.SetScalarOpacityUnitDistance(self.smin)
        ctf = vtk.vtkColorTransferFunction()
        ctf.SetColorSpaceToRGB()
        otf = vtk.vtkPiecewiseFunction()
        for v, r, g, b, a in s['tf']:
            ctf.AddRGBPoint(v, r, g, b)
            otf.AddPoint(v, min(a, 1.0 - 1.0 / 65536))  # qvr.h clamps alpha the same way
        prop.SetColor(ctf)
        prop.SetScalarOpacity(otf)
        prop.SetAmbient(SHADE['ambient'])
        prop.SetDiffuse(SHADE['diffuse'])
        prop.SetSpecular(SHADE['specular'])
        prop.SetSpecularPower(SHADE['power'])
        self.prop = prop
        vol = vtk.vtkVolume()
        vol.SetMapper(m)
        vol.SetProperty(prop)
        ren = vtk.vtkRenderer()
        ren.AddVolume(vol)
        ren.SetBackground(0, 0, 0)
        # One headlight, as qvr's default camera light at 0,0 (used by the shade jobs only).
        ren.AutomaticLightCreationOff()
        light = vtk.vtkLight()
        light.SetLightTypeToHeadlight()
        light.SetIntensity(1.0)
        light.SetAmbientColor(1, 1, 1)
        light.SetDiffuseColor(1, 1, 1)
        light.SetSpecularColor(1, 1, 1)
        ren.AddLight(light)
        ren.TwoSidedLightingOn()
        rw = vtk.vtkRenderWindow()
        rw.SetOffScreenRendering(1)
        rw.AddRenderer(ren)
        self.ren, self.rw, self.warm = ren, rw, set()  # the blend modes rendered once
        sq = sum(((n - 1) * sp) ** 2 for n, sp in zip(s['dims'], s['spacing']))
        self.radius = 0.5 * math.sqrt(sq) if sq > 0 else 0.5 * max(s['spacing'])

    def setup(self, w, h, az, el, vh_r, step, blend, threads):
        self.rw.SetSize(w, h)
        self.mapper.SetNumberOfThreads(threads)
        if blend == 'mip':
            self.mapper.SetBlendModeToMaximumIntensity()
        else:
            self.mapper.SetBlendModeToComposite()
        self.prop.SetShade(1 if blend == 'shade' else 0)
        self.mapper.SetSampleDistance(step * self.smin)
        a, e = math.radians(az), math.radians(el)
        d = 2.0 * self.radius  # qvr's default orthographic distance (2R)
        cam = self.ren.GetActiveCamera()
        cam.SetFocalPoint(0, 0, 0)
        cam.SetPosition(d * math.cos(e) * math.sin(a), -d * math.cos(e) * math.cos(a), d * math.sin(e))
        cam.SetViewUp(0, 0, 1)
        cam.ParallelProjectionOn()
        cam.SetParallelScale((vh_r if vh_r > 0 else 2.0) * self.radius / 2.0)
        cam.SetClippingRange(0.01 * self.radius, 4.0 * self.radius)  # the whole sphere, eye at 2R

    def image(self, w, h):
        """The ray-cast image as a top-down list of w*h*4 floats in [0,1]."""
        img = self.mapper.GetRayCastImage()
        ptr = img.GetImage()
        out = [0.0] * (w * h * 4)
        if not ptr:
            return out
        m = re.match(r'_([0-9a-fA-F]+)_p_', ptr)
        if not m:
            fail("cannot read the ray-cast image pointer %r" % ptr)
        mem_w, mem_h = img.GetImageMemorySize()
        use_w, use_h = img.GetImageInUseSize()
        ox, oy = img.GetImageOrigin()
        buf = (ctypes.c_ushort * (mem_w * mem_h * 4)).from_address(int(m.group(1), 16))
        data = list(buf)
        for j in range(use_h):
            y = h - 1 - (oy + j)  # bottom-up -> top-down
            if y < 0 or y >= h:
                continue
            for i in range(use_w):
                x = ox + i
                if x < 0 or x >= w:
                    continue
                src = 4 * (j * mem_w + i)
                dst = 4 * (y * w + x)
                for c in range(4):
                    out[dst + c] = data[src + c] / 32767.0
        return out


def main():
    if len(sys.argv) != 2:
        fail("usage: vtk_bench.py JOBS")
    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(MAX_THREADS)
    vtk.vtkObject.GlobalWarningDisplayOff()
    scenes = {}
    # JOBS "-": read jobs from stdin one line at a time and answer each at once (run_bench.sh
    # keeps one VTK process as a coprocess and interleaves its jobs with qvr's and VolPack's, so
    # that the machine's load drifts as little as possible between the renderers compared).
    job_src = sys.stdin if sys.argv[1] == '-' else open(sys.argv[1])
    for line in iter(job_src.readline, ''):
        job = line.split()
        if not job or job[0].startswith('#'):
            continue
        if len(job) == 10:
            job.append('ea')
        if len(job) == 11:
            job.append('1')
        if len(job) != 12 or job[10] not in ('ea', 'shade', 'mip'):
            fail("bad job line: %s" % ' '.join(job))
        path, w, h, az, el, vh, step, reps, out, tag, blend, threads = job
        try:
            w, h, reps, threads = int(w), int(h), int(reps), int(threads)
            az, el, vh, step = float(az), float(el), float(vh), float(step)
        except ValueError:
            fail("bad job line: %s" % ' '.join(job))
        if not 1 <= threads <= MAX_THREADS:
            fail("bad thread count %d (1..%d): %s" % (threads, MAX_THREADS, ' '.join(job)))
        if path not in scenes:
            scenes[path] = Scene(path)
        sc = scenes[path]
        sc.setup(w, h, az, el, vh, step, blend, threads)
        first_ms = -1.0
        sc.rw.Render()  # warm-up; the scene's first render also builds gradients and min-max
        if blend not in sc.warm:
            first_ms = sc.mapper.GetTimeToDraw() * 1e3
            sc.warm.add(blend)
            sc.rw.Render()
        times = []  # at least REPS frames and MIN_SECONDS of them, as bench_common.h
        cpu0, wall0 = time.process_time(), time.perf_counter()
        while len(times) < MAX_REPS and (len(times) < reps or sum(times) < 1e3 * MIN_SECONDS):
            sc.rw.Render()
            times.append(sc.mapper.GetTimeToDraw() * 1e3)
        cpu_per_wall = (time.process_time() - cpu0) / max(time.perf_counter() - wall0, 1e-9)
        times.sort()
        n = len(times)
        med = times[n // 2] if n % 2 else 0.5 * (times[n // 2 - 1] + times[n // 2])
        pix = sc.image(w, h)
        tmp = out + '.tmp'
        with open(tmp, 'wb') as f:
            f.write(struct.pack('<%df' % len(pix), *pix))
        os.replace(tmp, out)
        print("%s first_ms=%.3f time_ms_median=%.3f cpu_per_wall=%.2f" % (tag, first_ms, med, cpu_per_wall),
              flush=True)


if __name__ == '__main__':
    main()
