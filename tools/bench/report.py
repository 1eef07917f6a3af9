#!/usr/bin/python3
"""report.py OUTDIR README - the bench's report (owner: bench): from OUTDIR/results.csv and
OUTDIR/scaling.csv it writes
  OUTDIR/plot-<scene>.png   time per frame against RMSE, one panel per image size, every
                            measurement as a point and each renderer's Pareto front as a line
                            (gnuplot; the data files it plots are OUTDIR/plot/*.dat);
  OUTDIR/plot-scaling.png   time against image size and against volume size;
  OUTDIR/summary.md         the summary table (also printed);
and rewrites the part of README between the lines <!-- bench:begin --> and <!-- bench:end -->
with that table (nothing else in README is touched; without the markers README is left alone).
"""
import csv
import os
import subprocess
import sys

SCENES = ['ml41', 'ml128', 'blobs', 'brainsmall', 'cthead', 'ch2bet']
# The rows of the summary: each renderer at its default setting (qvr: qvr.h defaults, step 1;
# VTK: sample distance 1 voxel as the issue prescribes; VolPack: exact compositing).
DEFAULTS = [
    ('qvr-raycast-uniform', 'step=1;ert=0.998;leap=1'),
    ('qvr-raycast-cell', 'ert=0.998;leap=1'),
    ('vtk-fp', 'step=1'),
    ('volpack', 'mode=classified;ert=1;minop=0'),
]
MIP_DEFAULTS = [('qvr-mip-uniform', 'step=1;ert=1;leap=1'), ('vtk-fp', 'mip;step=1')]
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
        renderers = sorted({r['renderer'] for r in srows})
        panels = []
        for w, h in sizes:
            series = []
            for ren in renderers:
                pts = [(float(r['time_ms_median']), max(float(r['rmse']), 1e-3))
                       for r in srows if r['renderer'] == ren and int(r['width']) == w and int(r['height']) == h]
                if not pts:
                    continue
                base = os.path.join(pdir, '%s-%dx%d-%s' % (scene, w, h, ren.replace(' (mip)', '-mip')))
                with open(base + '.dat', 'w') as f:
                    f.writelines('%g %g\n' % p for p in pts)
                with open(base + '.front', 'w') as f:
                    f.writelines('%g %g\n' % p for p in pareto(pts))
                series.append((ren, base))
            panels.append(((w, h), series))
        png = os.path.join(out, 'plot-%s.png' % scene)
        gp = ['set terminal pngcairo size %d,480 font ",9"' % (400 * len(panels)),
              "set output '%s.tmp'" % png,
              'set multiplot layout 1,%d title "%s: time per frame against RMSE vs qvr reference '
              '(8-bit LSB), lines: Pareto fronts"' % (len(panels), scene),
              'set logscale xy', 'set grid', 'set xlabel "time per frame (ms, median)"',
              'set ylabel "RMSE (8-bit LSB)"', 'set key below horizontal maxrows 2']
        colours = {'qvr-raycast-uniform': '#0060c0', 'qvr-raycast-cell': '#00a060', 'qvr-mip-uniform': '#8040c0',
                   'vtk-fp': '#d04000', 'vtk-fp (mip)': '#ff8080', 'volpack': '#a0a000'}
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


def summary(rows, srows):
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
                         and float(r['rmse']) <= float(vtk['rmse'])]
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
    table = summary(rows, srows)
    with open(os.path.join(out, 'summary.md'), 'w') as f:
        f.write(table)
    sys.stdout.write(table)
    for p in made + ([sc] if sc else []):
        sys.stderr.write('report: wrote %s\n' % p)
    if rewrite_readme(readme, table):
        sys.stderr.write('report: README table updated\n')


if __name__ == '__main__':
    main()
