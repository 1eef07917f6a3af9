#!/usr/bin/python3
"""report.py OUTDIR README - the bench's report (owner: bench): from OUTDIR/results.csv and
OUTDIR/scaling.csv it writes
  OUTDIR/plot-<scene>.png   time per frame against RMSE, one panel per image size, every
                            measurement as a point and each renderer's Pareto front as a line
                            (gnuplot; the data files it plots are OUTDIR/plot/*.dat);
  OUTDIR/plot-scaling.png   time against image size and against volume size;
  OUTDIR/summary.md         the summary table and the bar's headline table (also printed);
  OUTDIR/bar.txt            the bar, every peer setting, as plain text (also printed, last);
and rewrites the part of README between the lines <!-- bench:begin --> and <!-- bench:end -->
with summary.md (nothing else in README is touched; without the markers README is left alone;
README "-" leaves every README alone, as bench-smoke does).

The bar (issue 9), per scene and size (64x64 and 256x256; one thread, orthographic), against
the qvr settings measured on one thread (renderers qvr-raycast-uniform, -cell, -preint; every
setting without threads=N):
  VTK bar      for each one-thread VTK row (step=S; the headline is step=1): the fastest qvr
               setting whose max error AND RMSE are both <= VTK's; met if VTK ms / qvr ms >= 2.
  VolPack bar  for each VolPack row (headline: mode=classified;ert=1;minop=0): the fastest qvr
               setting with max and RMSE both <= VolPack's; met if VolPack ms / qvr ms >= 1.
  RMSE bar     qvr's default setting (uniform step 1, ert 0.998, leap, no refinement): met if
               VTK step 1's RMSE / qvr's RMSE >= 2.
Times compared are frame times only: VolPack's excludes vpClassifyVolume (volpack_bench.c,
"Preprocessing, reported apart"), qvr's excludes qvr_init and qvr_set_tf (qvr_bench.c,
run_setting: prep_ms, before the timed loop), VTK's is GetTimeToDraw of warm renders.
"bar: N of M met" counts the three headline bars of every scene and size.

Splatting (issue 11; renderers qvr-splat-gauss, -cone, -bandN and qvr-hsplat-eE) is not a bar
candidate (the bar is the ray caster's); its rows are points in the plots (one per setting: the
Gaussian at radii 1.5, 1.8, 2.4; one each for the cone, the bands and the error bounds) and have
their own table (64x64 and 256x256): per renderer time and RMSE, and the time of the fastest
one-thread ray-casting setting whose RMSE is at most the splat's over the splat's (equal or lower
error), next to qvr's default ray caster; and the pyramid's set-up (prep_ms from stats.csv:
qvr_init + qvr_set_tf) for hsplat.

Shading (issue 12; renderers qvr-shade-fly and qvr-shade-pre, normals on the fly and precomputed,
setting "...;gradient=central|sobel"; vtk-fp-shade, VTK ShadeOn; volpack-shade, VolPack's lookup
shading), each against the shaded reference of its gradient operator (the peers: central), is not
a bar candidate either; its rows are series in the plots and have their own table (64x64 and
256x256): each renderer's ms, max and RMSE, the peers' unshaded RMSE beside their shaded one (what
shading adds to their error), and the peer's time over the fastest qvr central shaded setting
whose max error and RMSE are both at most the peer's (equal or lower error, as the bar), and
shading's cost in qvr (qvr-shade-fly step 1 over the unshaded default).

Sabella's quantities (issue 13; OUTDIR/sabella.csv, from the qvr program, one thread, every size):
per scene and size the mapped render (qvr render --method sabella --map mdi, median frame), the
records' render of the same frame (--save-quantities: the cast without the mapping), a re-map of
those records (qvr remap --map mdi --time N: the mean of N, no ray cast), the re-map's time over
the mapped render's and over the records' render's, all measured seconds apart in the same run;
the run has checked that the re-mapped image equals the render's byte for byte. Not a bar
candidate and not in the plots (no reference error: the mapping is not emission-absorption).
"""
import csv
import os
import subprocess
import sys

SCENES = ['ml41', 'ml128', 'blobs', 'brainsmall', 'cthead', 'cthead-bone', 'ch2bet']
QVR_EA = ('qvr-raycast-uniform', 'qvr-raycast-cell', 'qvr-raycast-preint')
QVR_DEFAULT = ('qvr-raycast-uniform', 'step=1;ert=0.998;leap=1')
VOLPACK_HEADLINE = 'mode=classified;ert=1;minop=0'
BAR_SIZES = ((64, 64), (256, 256))
# The rows of the summary: each renderer at its default setting (qvr: qvr.h defaults, step 1;
# VTK: sample distance 1 voxel as the issue prescribes; VolPack: exact compositing).
DEFAULTS = [
    ('qvr-raycast-uniform', 'step=1;ert=0.998;leap=1'),
    ('qvr-raycast-cell', 'ert=0.998;leap=1'),
    ('vtk-fp', 'step=1'),
    ('volpack', 'mode=classified;ert=1;minop=0'),
]
MIP_DEFAULTS = [('qvr-mip-uniform', 'step=1;ert=1;leap=1'), ('vtk-fp', 'mip;step=1')]


def is_splat(renderer):
    return renderer.startswith('qvr-splat-') or renderer.startswith('qvr-hsplat-')


def is_shade(renderer):
    return renderer.startswith('qvr-shade-') or renderer in ('vtk-fp-shade', 'volpack-shade')
BEGIN, END = '<!-- bench:begin -->', '<!-- bench:end -->'


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def pareto(points):
    """Points (time, err) not beaten by a faster-or-equal one with lower-or-equal error."""
    front, best = [], float('inf')
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def threads_of(setting):
    """N of a ";threads=N" setting field (1 without one)."""
    for f in setting.split(';'):
        if f.startswith('threads='):
            try:
                return int(f[8:])
            except ValueError:
                return 1
    return 1


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def plots(out, rows):
    pdir = os.path.join(out, 'plot')
    os.makedirs(pdir, exist_ok=True)
    made = []
    for scene in SCENES:
        srows = [dict(r) for r in rows if r['scene'] == scene and fnum(r['rmse']) is not None]
        if not srows:
            continue
        sizes = sorted({(int(r['width']), int(r['height'])) for r in srows}, key=lambda s: s[0] * s[1])
        # MIP rows are a different picture (their own reference): their own series.
        for r in srows:
            if r['setting'].startswith('mip;') and not r['renderer'].endswith('(mip)'):
                r['renderer'] += ' (mip)'
            if threads_of(r['setting']) > 1:  # not on the one-thread fronts
                r['renderer'] += ' (%d threads)' % threads_of(r['setting'])
        renderers = sorted({r['renderer'] for r in srows})
        panels = []
        for w, h in sizes:
            series = []
            for ren in renderers:
                pts = [(float(r['time_ms_median']), max(float(r['rmse']), 1e-3))
                       for r in srows if r['renderer'] == ren and int(r['width']) == w and int(r['height']) == h]
                if not pts:
                    continue
                base = os.path.join(pdir, '%s-%dx%d-%s' % (scene, w, h, ren.replace(' (mip)', '-mip')
                                                            .replace(' (', '-').replace(' threads)', 't')))
                with open(base + '.dat', 'w') as f:
                    f.writelines('%g %g\n' % p for p in pts)
                with open(base + '.front', 'w') as f:
                    f.writelines('%g %g\n' % p for p in pareto(pts))
                series.append((ren, base))
            panels.append(((w, h), series))
        png = os.path.join(out, 'plot-%s.png' % scene)
        # The key lists every series below each panel, one per line when the panel is narrow: make
        # room for it (more series since splatting's rows).
        nser = max(len(series) for _, series in panels) if panels else 0
        gp = ['set terminal pngcairo size %d,%d font ",9"' % (400 * len(panels), 300 + 14 * max(nser, 6)),
              "set output '%s.tmp'" % png,
              'set multiplot layout 1,%d title "%s: time per frame against RMSE vs qvr reference '
              '(8-bit LSB), lines: Pareto fronts"' % (len(panels), scene),
              'set logscale xy', 'set grid', 'set xlabel "time per frame (ms, median)"',
              'set ylabel "RMSE (8-bit LSB)"', 'set key below horizontal maxrows 2']
        colours = {'qvr-raycast-uniform': '#0060c0', 'qvr-raycast-cell': '#00a060', 'qvr-raycast-preint': '#00c0c0',
                   'qvr-mip-uniform': '#8040c0', 'vtk-fp': '#d04000', 'vtk-fp (mip)': '#ff8080',
                   'volpack': '#a0a000', 'qvr-raycast-uniform (2 threads)': '#80b0ff',
                   'vtk-fp (2 threads)': '#ffb080',
                   'qvr-vbuffer': '#008060',
                   'qvr-splat-gauss': '#c000c0', 'qvr-splat-cone': '#ff40a0', 'qvr-splat-band1': '#804060',
                   'qvr-hsplat-e2': '#606000', 'qvr-hsplat-e8': '#c08000', 'qvr-hsplat-e0': '#408080',
                   'qvr-shade-fly': '#003080', 'qvr-shade-pre': '#006040', 'vtk-fp-shade': '#802000',
                   'volpack-shade': '#606020'}
        for (w, h), series in panels:
            gp.append('set title "%dx%d"' % (w, h))
            parts = []
            for ren, base in series:
                c = colours.get(ren, '#404040')
                parts.append("'%s.dat' with points pt 7 ps 0.8 lc rgb '%s' title '%s'" % (base, c, ren))
                parts.append("'%s.front' with lines lw 1.5 lc rgb '%s' notitle" % (base, c))
            gp.append('plot ' + ', '.join(parts))
        gp.append('unset multiplot')
        if run_gnuplot(gp):
            os.replace(png + '.tmp', png)
            made.append(png)
    return made


def run_gnuplot(lines):
    try:
        subprocess.run(['gnuplot'], input='\n'.join(lines) + '\n', text=True, check=True,
                       capture_output=True)
        return True
    except (OSError, subprocess.CalledProcessError) as e:
        sys.stderr.write('report: gnuplot failed: %s\n' % getattr(e, 'stderr', e))
        return False


def scaling_plot(out, srows):
    if not srows:
        return None
    pdir = os.path.join(out, 'plot')
    gp = ['set terminal pngcairo size 1000,560 font ",9"', "set output '%s/plot-scaling.png.tmp'" % out,
          'set multiplot layout 1,2 title "scaling (median ms per frame, one thread)"', 'set logscale xy', 'set grid',
          'set ylabel "time per frame (ms)"', 'set key below vertical']
    for kind, xlabel in (('image', 'image pixels (ml128, square images)'),
                         ('volume', 'voxels (64^3 ML block in an empty N^3 volume, 256x256)')):
        rows = [r for r in srows if r['kind'] == kind]
        keys = sorted({(r['renderer'], r['setting']) for r in rows})
        parts = []
        for i, (ren, st) in enumerate(keys):
            pts = []
            for r in rows:
                if (r['renderer'], r['setting']) != (ren, st):
                    continue
                if kind == 'image':
                    x = int(r['width']) * int(r['height'])
                else:
                    n = int(r['volume'].replace('embed', ''))
                    x = n ** 3
                pts.append((x, float(r['time_ms_median'])))
            f = os.path.join(pdir, 'scaling-%s-%d.dat' % (kind, i))
            with open(f, 'w') as fh:
                fh.writelines('%g %g\n' % p for p in sorted(pts))
            parts.append("'%s' with linespoints pt 7 title '%s %s'" % (f, ren, st.replace('_', '-')))
        gp += ['set xlabel "%s"' % xlabel, 'set title "%s"' % kind, 'plot ' + ', '.join(parts)]
    gp.append('unset multiplot')
    if run_gnuplot(gp):
        os.replace('%s/plot-scaling.png.tmp' % out, '%s/plot-scaling.png' % out)
        return '%s/plot-scaling.png' % out
    return None


def find(rows, scene, w, h, ren, st):
    for r in rows:
        if (r['scene'], int(r['width']), int(r['height']), r['renderer'], r['setting']) == (scene, w, h, ren, st):
            return r
    return None


# The splatting table's columns: (renderer, setting prefix); the Gaussian at its default radius
# (1.5 and 2.4 are in the plots and results.csv).
SPLAT_COLUMNS = [('qvr-splat-gauss', 'kernel=gauss;radius=1.8;'), ('qvr-splat-cone', 'kernel=cone;'),
                 ('qvr-splat-band1', 'kernel=gauss;radius=1.8;'), ('qvr-hsplat-e2', 'kernel=gauss;radius=1.8;'),
                 ('qvr-hsplat-e8', 'kernel=gauss;radius=1.8;')]


def splat_markdown(rows, stats):
    """The splatting table: per scene and size, each splatting row next to the ray caster."""
    srows = [r for r in rows if is_splat(r['renderer']) and fnum(r['rmse']) is not None
             and fnum(r['time_ms_median']) and threads_of(r['setting']) == 1]
    if not srows:
        return []
    prep = {(r['scene'], r['width'], r['height'], r['renderer'], r['setting']): r.get('prep_ms') for r in stats}
    lines = ['', 'Splatting (issue 11; one thread, the same scenes, views and reference as above; not part of '
             'the bar). Each cell: ms per frame, RMSE (8-bit LSB), and in brackets the time of the fastest '
             'one-thread ray-casting setting whose RMSE is at most this one\'s divided by this time (> 1: '
             'splatting is faster at equal or lower error; "-": no ray-casting setting is that coarse). '
             'gauss: radius 1.8 (radii 1.5 and 2.4 are in the plots); band1: gauss in bands of one row; '
             'hsplat-eE: the hierarchy at lod_error E, whose pyramid build (qvr_set_tf) is the set-up '
             'column, apart from the frame time.', '',
             '| scene | size | ray caster default: ms, RMSE | %s | hsplat set-up ms |' % ' | '.join(
                 r.replace('qvr-', '') for r, _ in SPLAT_COLUMNS),
             '|---|---|---:|%s---:|' % ('---:|' * len(SPLAT_COLUMNS))]
    for scene in SCENES:
        for w, h in BAR_SIZES:
            here = [r for r in srows if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h]
            if not here:
                continue
            qd = find(rows, scene, w, h, *QVR_DEFAULT)
            cands = qvr_one_thread(rows, scene, w, h)
            cells, setup = [], []
            for ren, prefix in SPLAT_COLUMNS:
                r = next((x for x in here if x['renderer'] == ren and x['setting'].startswith(prefix)), None)
                if not r:
                    cells.append('-')
                    continue
                t = float(r['time_ms_median'])
                eq = [c for c in cands if float(c['rmse']) <= float(r['rmse'])]
                best = min(eq, key=lambda c: float(c['time_ms_median'])) if eq else None
                cells.append('%.3g, %.2f (%s)' % (t, float(r['rmse']),
                                                  '%.2f' % (float(best['time_ms_median']) / t) if best else '-'))
                pm = fnum(prep.get((r['scene'], r['width'], r['height'], r['renderer'], r['setting'])))
                if ren.startswith('qvr-hsplat') and pm is not None:
                    setup.append(pm)
            lines.append('| %s | %dx%d | %s | %s | %s |' % (
                scene, w, h, '%.3g, %.2f' % (float(qd['time_ms_median']), float(qd['rmse'])) if qd else '-',
                ' | '.join(cells), '%.3g' % max(setup) if setup else '-'))
    return lines


# The V-buffer table's columns: (renderer, setting), all compared with the cell ray caster's row of
# the same ert and leap (the frames are equal byte for byte: qvr-bench checks every one).
VBUFFER_COLUMNS = [('qvr-vbuffer', 'ert=0.998;leap=1'), ('qvr-vbuffer', 'ert=1;leap=1'),
                   ('qvr-vbuffer', 'ert=0.998;leap=0'), ('qvr-vbuffer-band16', 'ert=0.998;leap=1;rows=16'),
                   ('qvr-vbuffer-band1', 'ert=0.998;leap=1;rows=1')]


def vbuffer_markdown(rows, stats):
    """The V-buffer table: per scene and size, the V-buffer's time against the cell ray caster's."""
    here_all = [r for r in rows if r['renderer'].startswith('qvr-vbuffer') and fnum(r['time_ms_median'])]
    if not here_all:
        return []
    st = {(r['scene'], r['width'], r['height'], r['renderer'], r['setting']): r for r in stats}
    lines = ['', 'The V-buffer (issue 14; one thread, the same scenes and views): cell order with per-pixel '
             'accumulation, whose frame equals the cell-scheme ray caster\'s byte for byte (checked on every '
             'row; so its error is the cell column\'s). Each cell: ms per frame and, in brackets, the cell ray '
             'caster\'s time with the same ert and leap over it (> 1: the V-buffer is faster). band16 / band1: '
             'bands of 16 rows / one row (the cells projected again per band). The last column: pixel tests '
             'per pixel-segment integrated (the scan conversion\'s overhead).', '',
             '| scene | size | cell ray caster ms | V-buffer | ert 1 | no leap | band16 | band1 | tests / segment |',
             '|---|---|---:|---:|---:|---:|---:|---:|---:|']
    for scene in SCENES:
        for w, h in BAR_SIZES + ((512, 512),):
            here = [r for r in here_all if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h]
            if not here:
                continue
            base = find(rows, scene, w, h, 'qvr-raycast-cell', 'ert=0.998;leap=1')
            cells = []
            for ren, setting in VBUFFER_COLUMNS:
                r = find(rows, scene, w, h, ren, setting)
                ert_leap = ';'.join(setting.split(';')[:2])
                twin = find(rows, scene, w, h, 'qvr-raycast-cell', ert_leap)
                if not r:
                    cells.append('-')
                    continue
                t = float(r['time_ms_median'])
                cells.append('%.3g (%s)' % (t, '%.2f' % (float(twin['time_ms_median']) / t) if twin and t > 0 else '-'))
            s0 = st.get((scene, str(w), str(h), 'qvr-vbuffer', 'ert=0.998;leap=1'))
            tps = '-'
            if s0 and fnum(s0.get('samples')) and fnum(s0.get('pixel_tests')):
                tps = '%.2f' % (float(s0['pixel_tests']) / float(s0['samples']))
            lines.append('| %s | %dx%d | %s | %s | %s |' % (
                scene, w, h, '%.3g' % float(base['time_ms_median']) if base else '-', ' | '.join(cells), tps))
    return lines


def shade_markdown(rows):
    """The shading table: per scene and size, qvr's shaded rows next to the peers' shaded ones."""
    here_all = [r for r in rows if is_shade(r['renderer']) and fnum(r['rmse']) is not None
                and fnum(r['time_ms_median']) and threads_of(r['setting']) == 1]
    if not here_all:
        return []
    lines = ['', 'Shading (issue 12; one thread, the same scenes and views; Blinn-Phong with ka 0.1, kd 0.9, '
             'ks 0.2, shininess 10 and one headlight in qvr, in the reference and in both peers; errors against '
             '`qvr reference --shade` with the gradient operator of the row: central for the peers, whose '
             'gradients are central differences; not part of the bar). Each cell: ms, max LSB, RMSE. fly / pre: '
             'normals on the fly / precomputed (qvr_init quantises them, 4 bytes per voxel; that set-up is not '
             'in the frame time, like VolPack\'s normals and classification and VTK\'s first render); the '
             'peers\' unshaded RMSE (same scene, unshaded reference) in brackets; "peer / qvr": the peer\'s '
             'time over the fastest qvr central shaded setting whose max and RMSE are both at most the '
             'peer\'s ("-": none that coarse); "cost": qvr-shade-fly step 1 over the unshaded default (same '
             'frame otherwise).', '',
             '| scene | size | qvr fly | qvr pre | qvr fly Sobel | VTK ShadeOn step 1 | VTK / qvr | VolPack shaded '
             '| VolPack / qvr | cost |',
             '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|']

    def cell(r):
        return '%.3g, %.1f, %.2f' % (float(r['time_ms_median']), float(r['max_lsb']), float(r['rmse'])) if r else '-'

    for scene in SCENES:
        for w, h in BAR_SIZES:
            here = [r for r in here_all if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h]
            if not here:
                continue
            fly = find(here, scene, w, h, 'qvr-shade-fly', 'step=1;ert=0.998;leap=1;gradient=central')
            pre = find(here, scene, w, h, 'qvr-shade-pre', 'step=1;ert=0.998;leap=1;gradient=central')
            sob = find(here, scene, w, h, 'qvr-shade-fly', 'step=1;ert=0.998;leap=1;gradient=sobel')
            vtk = find(here, scene, w, h, 'vtk-fp-shade', 'step=1')
            vp = find(here, scene, w, h, 'volpack-shade', VOLPACK_HEADLINE)
            cands = [r for r in here if r['renderer'].startswith('qvr-shade-') and r['setting'].endswith('gradient=central')
                     and fnum(r['max_lsb']) is not None]
            ratios = []
            for p in (vtk, vp):
                q = fastest_at(cands, p) if p else None
                ratios.append('%.2f' % (float(p['time_ms_median']) / float(q['time_ms_median'])) if q else '-')
            vtk0 = find(rows, scene, w, h, 'vtk-fp', 'step=1')
            vp0 = find(rows, scene, w, h, 'volpack', VOLPACK_HEADLINE)
            qd = find(rows, scene, w, h, *QVR_DEFAULT)
            cost = '%.2f' % (float(fly['time_ms_median']) / float(qd['time_ms_median'])) if fly and qd else '-'
            lines.append('| %s | %dx%d | %s | %s | %s | %s%s | %s | %s%s | %s | %s |' % (
                scene, w, h, cell(fly), cell(pre), cell(sob), cell(vtk),
                ' (%.2f)' % float(vtk0['rmse']) if vtk and vtk0 else '', ratios[0], cell(vp),
                ' (%.2f)' % float(vp0['rmse']) if vp and vp0 else '', ratios[1], cost))
    return lines


def sabella_markdown(sabrows):
    """Sabella's table: a re-map of the kept records against the renders of the same frame."""
    if not sabrows:
        return []
    lines = ['', 'Sabella\'s quantities (qvr only, one thread, MDI mapping with the defaults; "mapped render": '
             '`qvr render --method sabella --map mdi`, median frame; "records": the same frame cast into '
             'QVR_PIXEL_SABELLA_Q records, `--save-quantities`; "re-map": `qvr remap Q.qvrq --map mdi --time N`, '
             'the mean of N re-maps of those records, no ray cast, byte for byte the mapped render\'s image; '
             'measured in the same run):', '',
             '| scene | size | mapped render ms | records ms | re-map ms (N) | re-map / mapped render | '
             're-map / records |',
             '|---|---|---:|---:|---:|---:|---:|']
    order = {s: i for i, s in enumerate(SCENES)}
    for r in sorted(sabrows, key=lambda r: (order.get(r['scene'], len(SCENES)), r['scene'],
                                          int(r['width']) * int(r['height']))):
        ren, rec, rem = fnum(r['render_ms_median']), fnum(r['records_ms_median']), fnum(r['remap_ms_mean'])
        def share(a, b):
            return '%.1f %%' % (100.0 * a / b) if a is not None and b else '-'
        lines.append('| %s | %sx%s | %s | %s | %s (%s) | %s | %s |' % (
            r['scene'], r['width'], r['height'], '%.3g' % ren if ren is not None else '-',
            '%.3g' % rec if rec is not None else '-', '%.3g' % rem if rem is not None else '-', r['remaps'],
            share(rem, ren), share(rem, rec)))
    return lines


def summary(rows, srows, skipped=(), stats=(), sabrows=()):
    lines = ['Measured by `make bench` (one thread, orthographic, azimuth 30, elevation 20; '
             'median of at least 5 frames, and of at least 0.2 s of frames, after a warm-up; '
             'renderers interleaved per scene and size; errors against `qvr reference` over the four '
             'premultiplied RGBA channels, in 8-bit LSB; "vs VTK" = VTK\'s time / this time, '
             'measured in the same run). The machine is shared and noisy: the ratios are the '
             'claim, absolute times are context. "qvr best" is the fastest qvr setting whose '
             'RMSE is at most VTK\'s.', '',
             '| scene | size | renderer | setting | ms | vs VTK | max LSB | RMSE | PSNR dB |',
             '|---|---|---|---|---:|---:|---:|---:|---:|']
    for scene in SCENES:
        for w, h in ((64, 64), (256, 256)):
            vtk = find(rows, scene, w, h, 'vtk-fp', 'step=1')
            vt = fnum(vtk['time_ms_median']) if vtk else None
            picked = [find(rows, scene, w, h, ren, st) for ren, st in DEFAULTS]
            if vtk:
                cands = [r for r in rows if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h
                         and r['renderer'].startswith('qvr-raycast') and fnum(r['rmse']) is not None
                         and threads_of(r['setting']) == 1 and float(r['rmse']) <= float(vtk['rmse'])]
                if cands:
                    best = min(cands, key=lambda r: float(r['time_ms_median']))
                    if best not in picked:
                        picked.append(dict(best, renderer=best['renderer'] + ' (qvr best)'))
            for r in picked:
                if not r:
                    continue
                t = float(r['time_ms_median'])
                ratio = '%.2f' % (vt / t) if vt and t > 0 else '-'
                lines.append('| %s | %dx%d | %s | %s | %.3g | %s | %.1f | %.2f | %.1f |' % (
                    scene, w, h, r['renderer'], r['setting'], t, ratio, float(r['max_lsb']), float(r['rmse']),
                    float(r['psnr_db'])))
    lines += bar_markdown(bar(rows), rows, skipped)
    lines += splat_markdown(rows, stats)
    lines += vbuffer_markdown(rows, stats)
    lines += shade_markdown(rows)
    lines += sabella_markdown(sabrows)
    lines += ['', 'Maximum intensity projection (against the MIP reference; VolPack has none):', '',
              '| scene | size | renderer | setting | ms | vs VTK | max LSB | RMSE | PSNR dB |',
              '|---|---|---|---|---:|---:|---:|---:|---:|']
    for scene in SCENES:
        for w, h in ((64, 64), (256, 256)):
            vtk = find(rows, scene, w, h, 'vtk-fp', 'mip;step=1')
            vt = fnum(vtk['time_ms_median']) if vtk else None
            for r in [find(rows, scene, w, h, ren, st) for ren, st in MIP_DEFAULTS]:
                if not r:
                    continue
                t = float(r['time_ms_median'])
                ratio = '%.2f' % (vt / t) if vt and t > 0 else '-'
                lines.append('| %s | %dx%d | %s | %s | %.3g | %s | %.1f | %.2f | %.1f |' % (
                    scene, w, h, r['renderer'], r['setting'], t, ratio, float(r['max_lsb']), float(r['rmse']),
                    float(r['psnr_db'])))
    if srows:
        lines += ['', 'Scaling (ms per frame): image size for ml128; volume size at fixed visible '
                  'content (a 64^3 Marschner-Lobb block in the centre of an empty N^3 volume, '
                  'camera framing the block, 256x256).', '']
        for kind in ('image', 'volume'):
            rows_k = [r for r in srows if r['kind'] == kind]
            cols = sorted({(r['volume'], int(r['width']), int(r['height'])) for r in rows_k},
                          key=lambda c: (int(c[0].replace('embed', '') or 0) if c[0].startswith('embed') else 0,
                                         c[1] * c[2]))
            keys = sorted({(r['renderer'], r['setting']) for r in rows_k})
            head = ['%s %dx%d' % (v.replace('embed', 'N='), w, h) if kind == 'volume' else '%dx%d' % (w, h)
                    for v, w, h in cols]
            lines.append('| %s | %s |' % ('renderer, setting', ' | '.join(head)))
            lines.append('|---|%s|' % '|'.join(['---:'] * len(cols)))
            for ren, st in keys:
                vals = []
                for v, w, h in cols:
                    m = [r for r in rows_k if (r['renderer'], r['setting'], r['volume'], int(r['width']),
                                                int(r['height'])) == (ren, st, v, w, h)]
                    vals.append('%.3g' % float(m[0]['time_ms_median']) if m else '-')
                lines.append('| %s %s | %s |' % (ren, st, ' | '.join(vals)))
            lines.append('')
    return '\n'.join(lines).rstrip() + '\n'


def qvr_one_thread(rows, scene, w, h):
    return [r for r in rows if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h
            and r['renderer'] in QVR_EA and threads_of(r['setting']) == 1
            and fnum(r['rmse']) is not None and fnum(r['max_lsb']) is not None and fnum(r['time_ms_median'])]


def fastest_at(cands, peer):
    """The fastest qvr row whose max error and RMSE are both <= the peer's."""
    ok = [r for r in cands if float(r['max_lsb']) <= float(peer['max_lsb']) and float(r['rmse']) <= float(peer['rmse'])]
    return min(ok, key=lambda r: float(r['time_ms_median'])) if ok else None


def bar(rows):
    """Every bar item: dicts with scene, size, kind (vtk, volpack, rmse), peer row, qvr row,
    ratio, need, met, headline."""
    items = []
    for scene in SCENES:
        for w, h in BAR_SIZES:
            cands = qvr_one_thread(rows, scene, w, h)
            here = [r for r in rows if r['scene'] == scene and int(r['width']) == w and int(r['height']) == h
                    and fnum(r['rmse']) is not None]
            vtks = sorted([r for r in here if r['renderer'] == 'vtk-fp' and not r['setting'].startswith('mip')
                           and threads_of(r['setting']) == 1], key=lambda r: float(r['setting'].split('=')[1]))
            vps = [r for r in here if r['renderer'] == 'volpack']
            for kind, peers, need, head in (('vtk', vtks, 2.0, 'step=1'), ('volpack', vps, 1.0, VOLPACK_HEADLINE)):
                for p in peers:
                    q = fastest_at(cands, p)
                    ratio = float(p['time_ms_median']) / float(q['time_ms_median']) if q else None
                    items.append(dict(scene=scene, w=w, h=h, kind=kind, peer=p, qvr=q, ratio=ratio, need=need,
                                      met=ratio is not None and ratio >= need, headline=p['setting'] == head))
            vtk1 = find(rows, scene, w, h, 'vtk-fp', 'step=1')
            qd = find(rows, scene, w, h, *QVR_DEFAULT)
            if vtk1 and qd and fnum(qd['rmse']) is not None and fnum(vtk1['rmse']) is not None:
                ratio = float(vtk1['rmse']) / float(qd['rmse']) if float(qd['rmse']) > 0 else float('inf')
                items.append(dict(scene=scene, w=w, h=h, kind='rmse', peer=vtk1, qvr=qd, ratio=ratio, need=2.0,
                                  met=ratio >= 2.0, headline=True))
    return items


def short(r):
    return '%s %s' % (r['renderer'].replace('qvr-raycast-', ''), r['setting'])


def bar_markdown(items, rows, skipped=()):
    lines = ['', 'The bar, at equal or lower error (one thread; the qvr setting is the fastest one-thread '
             'qvr setting whose max error and RMSE are both at most the peer\'s; VTK bar: VTK step 1 '
             'time / qvr time >= 2; VolPack bar: VolPack (classified, exact) time / qvr time >= 1; '
             'RMSE bar: at qvr\'s default setting, VTK step 1 RMSE / qvr RMSE >= 2):', '',
             '| scene | size | bar | peer: setting, ms, max, RMSE | qvr: setting, ms, max, RMSE | ratio | result |',
             '|---|---|---|---|---|---:|---|']
    names = {'vtk': 'VTK >= 2x', 'volpack': 'VolPack >= 1x', 'rmse': 'RMSE >= 2x'}
    for it in items:
        if not it['headline']:
            continue
        p, q = it['peer'], it['qvr']
        ps = '%s %s, %.3g, %.1f, %.2f' % (p['renderer'], p['setting'], float(p['time_ms_median']),
                                         float(p['max_lsb']), float(p['rmse']))
        qs = ('%s, %.3g, %.1f, %.2f' % (short(q), float(q['time_ms_median']), float(q['max_lsb']), float(q['rmse']))
              if q else 'none at that error')
        lines.append('| %s | %dx%d | %s | %s | %s | %s | %s |' % (
            it['scene'], it['w'], it['h'], names[it['kind']], ps, qs,
            '%.2f' % it['ratio'] if it['ratio'] is not None else '-', 'PASS' if it['met'] else 'MISS'))
    head = [it for it in items if it['headline']]
    every = [it for it in items if it['kind'] != 'rmse']
    lines += ['', '**bar: %d of %d met** (headline bars); at every VTK step and VolPack setting: %d of %d.' % (
        sum(it['met'] for it in head), len(head), sum(it['met'] for it in every), len(every))]
    if skipped:
        lines += ['', 'qvr settings refused by the core and skipped: ' + ', '.join(
            sorted({'%s %s (%s)' % (r['renderer'], r['setting'], r['status']) for r in skipped})) + '.']
    # Two threads, for context (not part of the bar): qvr's default setting against VTK step 1.
    thr = []
    for scene in SCENES:
        for w, h in BAR_SIZES:
            q2 = find(rows, scene, w, h, QVR_DEFAULT[0], QVR_DEFAULT[1] + ';threads=2')
            v2 = find(rows, scene, w, h, 'vtk-fp', 'step=1;threads=2')
            if q2 and v2:
                thr.append('%s %dx%d %.2f' % (scene, w, h, float(v2['time_ms_median']) / float(q2['time_ms_median'])))
    if thr:
        lines += ['', 'Two threads (context, not the bar): VTK step 1 on 2 threads / qvr default on 2 threads: ' +
                  ', '.join(thr) + '.']
    return lines


def bar_text(items, skipped):
    out = ['', 'bar: qvr against the peers at equal or lower error (one thread, orthographic)']
    for it in items:
        p, q = it['peer'], it['qvr']
        tag = 'PASS' if it['met'] else 'MISS'
        where = '%s %dx%d' % (it['scene'], it['w'], it['h'])
        if it['kind'] == 'rmse':
            out.append('%s %-22s RMSE  at qvr default: VTK step=1 RMSE %.3f / qvr %.3f = %.2f (need >= 2)' % (
                tag, where, float(p['rmse']), float(q['rmse']), it['ratio']))
            continue
        peer = '%s %s' % ('VTK' if it['kind'] == 'vtk' else 'VolPack', p['setting'])
        pe = '%.3g ms, max %.1f, rmse %.2f' % (float(p['time_ms_median']), float(p['max_lsb']), float(p['rmse']))
        if not q:
            out.append('%s %-22s %s (%s): no one-thread qvr setting at that error' % (tag, where, peer, pe))
            continue
        out.append('%s %-22s %s (%s) / %s (%.3g ms, max %.1f, rmse %.2f) = %.2f (need >= %g)%s' % (
            tag, where, peer, pe, short(q), float(q['time_ms_median']), float(q['max_lsb']), float(q['rmse']),
            it['ratio'], it['need'], '' if it['headline'] else '  [not headline]'))
    head = [it for it in items if it['headline']]
    every = [it for it in items if it['kind'] != 'rmse']
    if skipped:
        out.append('settings refused by the core and skipped: ' +
                   ', '.join(sorted({'%s %s (%s)' % (r['renderer'], r['setting'], r['status']) for r in skipped})))
    out.append('bar (every VTK step and VolPack setting): %d of %d met' % (
        sum(it['met'] for it in every), len(every)))
    out.append('bar: %d of %d met' % (sum(it['met'] for it in head), len(head)))
    return '\n'.join(out) + '\n'


def rewrite_readme(readme, table):
    try:
        with open(readme) as f:
            text = f.read()
    except OSError:
        sys.stderr.write('report: no %s: table not inserted\n' % readme)
        return False
    b, e = text.find(BEGIN), text.find(END)
    if b < 0 or e < b:
        sys.stderr.write('report: %s has no %s ... %s markers: table not inserted\n' % (readme, BEGIN, END))
        return False
    new = text[:b + len(BEGIN)] + '\n' + table + text[e:]
    tmp = readme + '.tmp'
    with open(tmp, 'w') as f:
        f.write(new)
    os.replace(tmp, readme)
    return True


def main():
    if len(sys.argv) != 3:
        sys.stderr.write('usage: report.py OUTDIR README\n')
        sys.exit(2)
    out, readme = sys.argv[1], sys.argv[2]
    rows = load(os.path.join(out, 'results.csv'))
    sp = os.path.join(out, 'scaling.csv')
    srows = load(sp) if os.path.exists(sp) else []
    made = plots(out, rows)
    sc = scaling_plot(out, srows)
    kp = os.path.join(out, 'skipped.csv')
    skipped = load(kp) if os.path.exists(kp) else []
    tp = os.path.join(out, 'stats.csv')
    stats = load(tp) if os.path.exists(tp) else []
    bp = os.path.join(out, 'sabella.csv')
    sabrows = load(bp) if os.path.exists(bp) else []
    table = summary(rows, srows, skipped, stats, sabrows)
    with open(os.path.join(out, 'summary.md'), 'w') as f:
        f.write(table)
    text = bar_text(bar(rows), skipped)
    with open(os.path.join(out, 'bar.txt'), 'w') as f:
        f.write(text)
    sys.stdout.write(table)
    sys.stdout.write(text)
    for p in made + ([sc] if sc else []):
        sys.stderr.write('report: wrote %s\n' % p)
    if readme != '-' and rewrite_readme(readme, table):
        sys.stderr.write('report: README table updated\n')


if __name__ == '__main__':
    main()
