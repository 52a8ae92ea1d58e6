#!/usr/bin/python3
"""Markdown report and PNG charts from benchmark JSON files.

Reads any number of JSON files of two kinds (told apart by their content):
  - tools/compare-peer.py results (tessera vs llvmpipe, same scenes, same run);
  - Google Benchmark output of tessera-bench (--benchmark_out=F --benchmark_out_format=json).
Writes OUT_DIR/REPORT.md and, where the data allow, these charts:
  compare_ms.png          ms/frame per scene, tessera and llvmpipe (the headline size and threads)
  compare_speedup.png     speed-up over llvmpipe per scene, geomean and target
  compare_threads.png     thread scaling of both renderers (with two or more thread counts)
  bench_speedup.png       tessera fast path over its reference path, per scene and thread count
  bench_threads.png       tessera thread scaling per scene and size
  bench_stages.png        tessera per-stage time per scene
  bench_sizes.png         tessera ms/frame against the frame size

Uses Debian's python3-matplotlib (hence /usr/bin/python3). Exit status 0, or 2 on bad input.

  /usr/bin/python3 tools/bench-report.py bench/results/compare.json bench/results/frames.json
  /usr/bin/python3 tools/bench-report.py --out-dir /tmp/report --size 640x480 --threads 2 /tmp/*.json
"""
import argparse
import json
import math
import os
import re
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STAGES = ('prepare_ms', 'geometry_ms', 'setup_ms', 'raster_ms', 'resolve_ms')
TO_MS = {'ns': 1e-6, 'us': 1e-3, 'ms': 1.0, 's': 1e3}
# Frame/<scene>/<W>x<H>/<variant>; names from before the size was part of them mean 1920x1080.
FRAME_RE = re.compile(r'^Frame/([^/]+)/(?:(\d+)x(\d+)/)?(reference/scalar|fast/best/threads:(\d+)|fast/([a-z0-9_]+))'
                      r'(?:/real_time)?$')


def die(message):
    print('bench-report: ' + message, file=sys.stderr)
    sys.exit(2)


def geomean(values):
    values = [v for v in values if v and v > 0]
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else None


def parse_size(text):
    m = re.fullmatch(r'(\d+)x(\d+)', text)
    if not m:
        raise argparse.ArgumentTypeError("'%s' is not WxH" % text)
    return int(m.group(1)), int(m.group(2))


# ---------------------------------------------------------------------------------------------
# Loading

def load(paths):
    """-> (compare cases keyed (scene, w, h, threads), compare documents, frame rows, bench contexts)."""
    cases, compare_docs, frames, contexts = {}, [], {}, []
    for path in paths:
        try:
            with open(path) as f:
                doc = json.load(f)
        except OSError as e:
            die('cannot read %s: %s' % (path, e.strerror))
        except ValueError as e:
            die('%s is not JSON: %s' % (path, e))
        if isinstance(doc, dict) and doc.get('tool') == 'compare-peer':
            compare_docs.append((path, doc))
            for r in doc.get('results', []):
                key = (r['scene'], r['width'], r['height'], r['threads'])
                if key in cases:
                    print('bench-report: %s: %s %dx%d threads %d again, the later file wins' % ((path,) + key),
                          file=sys.stderr)
                cases[key] = r
        elif isinstance(doc, dict) and 'benchmarks' in doc and 'context' in doc:
            contexts.append((path, doc['context']))
            load_benchmarks(path, doc['benchmarks'], frames)
        else:
            die('%s is neither a compare-peer result nor Google Benchmark JSON output' % path)
    return cases, compare_docs, frames, contexts


def load_benchmarks(path, benchmarks, frames):
    """Frame benchmarks -> frames[(scene, w, h, variant)] = {ms, counters..., error}. With
    repetitions the median aggregate is used, else the median of the repetitions."""
    by_name = {}
    for b in benchmarks:
        name = b.get('run_name') or b.get('name', '')
        m = FRAME_RE.match(name)
        if not m:
            continue  # kernels and anything else
        scene, w, h, variant = m.group(1), int(m.group(2) or 1920), int(m.group(3) or 1080), m.group(4)
        if variant.startswith('fast/') and not variant.startswith('fast/best'):
            variant = 'isa:' + m.group(6)
        elif variant.startswith('fast/best'):
            variant = 'threads:' + m.group(5)
        else:
            variant = 'reference'
        slot = by_name.setdefault((scene, w, h, variant), {'iterations': [], 'median': None, 'error': None})
        if b.get('error_occurred') or b.get('skipped') or b.get('error_message'):
            slot['error'] = b.get('error_message') or b.get('skip_message') or 'failed'
        elif b.get('run_type') == 'aggregate':
            if b.get('aggregate_name') == 'median':
                slot['median'] = b
        else:
            slot['iterations'].append(b)
    for key, slot in by_name.items():
        if key in frames:
            print('bench-report: %s: %s again, the later file wins' % (path, '/'.join(map(str, key))), file=sys.stderr)
        if slot['median'] is None and not slot['iterations']:
            frames[key] = {'error': slot['error'] or 'no result'}
            continue
        rows = [slot['median']] if slot['median'] else slot['iterations']
        row = {'error': None, 'repetitions': len(slot['iterations']) or 1}
        row['ms'] = statistics.median(r['real_time'] * TO_MS.get(r.get('time_unit', 'ns'), 1e-6) for r in rows)
        for counter in ('triangles', 'pixels_shaded', 'triangles/s', 'pixels/s', 'engine_ms', 'memory_bytes',
                        'peak_rss_bytes', 'threads') + STAGES:
            values = [r[counter] for r in rows if isinstance(r.get(counter), (int, float))]
            row[counter] = statistics.median(values) if values else None
        row['label'] = rows[0].get('label', '')
        frames[key] = row


# ---------------------------------------------------------------------------------------------
# Formatting

def num(v, spec='%.2f', none='–'):
    return spec % v if isinstance(v, (int, float)) and not (isinstance(v, float) and math.isnan(v)) else none


def count(v):
    return '{:,}'.format(int(v)) if isinstance(v, (int, float)) else '–'


def psnr_text(v):
    return '∞' if v == 'inf' else num(v, '%.1f')


def mb(v):
    return num(v / 1048576.0 if isinstance(v, (int, float)) else None, '%.0f')


def table(header, rows):
    out = ['| ' + ' | '.join(header) + ' |', '|' + '|'.join('---' for _ in header) + '|']
    out += ['| ' + ' | '.join(str(c) for c in r) + ' |' for r in rows]
    return '\n'.join(out)


def scene_order(names, preferred):
    known = [s for s in preferred if s in names]
    return known + sorted(set(names) - set(known))


PREFERRED = ['sphere64', 'sphere512', 'grid1000', 'Buggy', 'StanfordBunny', 'DamagedHelmet', 'Duck', 'Avocado',
             'BoxTextured']


# ---------------------------------------------------------------------------------------------
# Charts

class Charts:
    def __init__(self, out_dir, dpi):
        import matplotlib
        matplotlib.use('Agg')  # files only, no display
        import matplotlib.pyplot as plt
        import matplotlib.ticker as ticker
        self.plt, self.ticker, self.out_dir, self.dpi, self.written = plt, ticker, out_dir, dpi, []
        self.colours = {s: 'C%d' % i for i, s in enumerate(PREFERRED)}

    def save(self, fig, name, layout=True):
        if layout:
            fig.tight_layout()
        fig.savefig(os.path.join(self.out_dir, name), dpi=self.dpi)
        self.plt.close(fig)
        self.written.append(name)
        return name

    def grouped_bars(self, name, title, scenes, series, ylabel, log=False, hline=None):
        """series: [(label, [value per scene])]."""
        fig, ax = self.plt.subplots(figsize=(max(6.0, 0.9 * len(scenes) + 2), 4.2))
        width = 0.8 / len(series)
        for i, (label, values) in enumerate(series):
            xs = [j + (i - (len(series) - 1) / 2) * width for j in range(len(scenes))]
            vs = [v if v else 0 for v in values]
            bars = ax.bar(xs, vs, width, label=label)
            for bar, v in zip(bars, values):
                if v:
                    ax.annotate(('%.3g' % v), (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                                ha='center', va='bottom', fontsize=7)
        for value, label, style, colour in hline or []:
            ax.axhline(value, linestyle=style, color=colour, linewidth=1, label=label or None)
        ax.set_xticks(range(len(scenes)))
        ax.set_xticklabels(scenes, rotation=30, ha='right')
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        if log:
            ax.set_yscale('log')
            self.plain_log(ax.yaxis, *ax.get_ylim())
        ax.grid(axis='y', alpha=0.3)
        if len(series) > 1 or any(h[1] for h in hline or []):
            ax.legend(fontsize=8)
        return self.save(fig, name)

    def plain_log(self, axis, lo, hi):
        """Log axis with plain numbers (5, 10, 20) instead of 10^1 and 2x10^0; within less than a
        decade every minor tick gets its number too, else there would be one label or none."""
        ticker = self.ticker
        axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: '%g' % v))
        axis.set_minor_formatter(ticker.FuncFormatter(lambda v, _: '%g' % v) if hi < 10 * lo
                                 else ticker.NullFormatter())

    def lines(self, name, title, panels, xlabel, ylabel, ncols=3, ideal=False, logx=False, logy=False, xticks=None):
        """panels: [(panel title, [(label, xs, ys)])]; xticks: [(value, label)] or None."""
        ncols = min(ncols, len(panels))
        nrows = (len(panels) + ncols - 1) // ncols
        legend_rows = (len({l for _, cs in panels for l, _, _ in cs}) + int(ideal) + 5) // 6
        legend_h = 0.15 + 0.22 * legend_rows  # inches under the panels
        height = 3.3 * nrows + 0.4 + legend_h
        fig, axes = self.plt.subplots(nrows, ncols, figsize=(4.2 * ncols + 0.4, height), squeeze=False)
        labels = {}
        for i, (ptitle, curves) in enumerate(panels):
            ax = axes[i // ncols][i % ncols]
            xmax = 1
            for label, xs, ys in curves:
                (line,) = ax.plot(xs, ys, marker='o', label=label, color=self.colour(label))
                labels.setdefault(label, line)
                xmax = max([xmax] + list(xs))
            if ideal:  # linear in the threads, from the fewest
                x0 = min(xs[0] for _, xs, _ in curves)
                (line,) = ax.plot([x0, xmax], [1, xmax / x0], linestyle=':', color='grey')
                labels.setdefault('ideal', line)
            ax.set_title(ptitle, fontsize=9)
            ax.set_xlabel(xlabel, fontsize=8)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(which='both', labelsize=7)
            if logx:
                ax.set_xscale('log')
                self.plain_log(ax.xaxis, *ax.get_xlim())
            if logy:
                ax.set_yscale('log')
                self.plain_log(ax.yaxis, *ax.get_ylim())
            if xticks:
                ax.set_xticks([v for v, _ in xticks])
                ax.set_xticklabels([t for _, t in xticks])
                ax.xaxis.set_minor_formatter(self.ticker.NullFormatter())
            ax.grid(alpha=0.3)
        for j in range(len(panels), nrows * ncols):
            axes[j // ncols][j % ncols].axis('off')
        fig.suptitle(title, fontsize=10)
        fig.legend(list(labels.values()), list(labels), loc='lower center', ncol=min(6, len(labels)), fontsize=7)
        fig.tight_layout(rect=(0, legend_h / height, 1, 1))
        return self.save(fig, name, layout=False)

    def colour(self, label):
        """One colour per scene across every chart."""
        if label not in self.colours:
            self.colours[label] = 'C%d' % (len(self.colours) % 10)
        return self.colours[label]

    def stacked(self, name, title, scenes, parts, totals):
        """parts: [(label, [ms per scene])]; drawn as shares of each scene's frame time (the
        scenes differ 100-fold in time), the frame's ms written on top."""
        fig, ax = self.plt.subplots(figsize=(max(6.0, 0.9 * len(scenes) + 2), 4.4))
        bottom = [0.0] * len(scenes)
        for label, values in parts:
            shares = [100.0 * (v or 0) / t if t else 0 for v, t in zip(values, totals)]
            ax.bar(range(len(scenes)), shares, 0.6, bottom=bottom, label=label)
            bottom = [b + v for b, v in zip(bottom, shares)]
        for i, t in enumerate(totals):
            ax.annotate('%.3g ms' % t, (i, max(100.0, bottom[i])), ha='center', va='bottom', fontsize=7)
        ax.set_xticks(range(len(scenes)))
        ax.set_xticklabels(scenes, rotation=30, ha='right')
        ax.set_ylabel('% of the frame (real time)')
        ax.set_ylim(0, 112)
        ax.set_title(title, fontsize=10)
        ax.grid(axis='y', alpha=0.3)
        ax.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.0, 1.0))
        return self.save(fig, name)


# ---------------------------------------------------------------------------------------------
# Sections

def compare_section(cases, docs, size, threads, target, charts):
    md = ['## tessera vs llvmpipe', '']
    for path, doc in docs:
        s = doc.get('settings', {})
        md.append('Source `%s` (%s, %s, %s CPUs): %s reps × %s frames after %s warm-up, peer malloc %s%s. '
                  'Threads: %s.' % (os.path.basename(path), doc.get('date', '?'), doc.get('host', {}).get('cpu', '?'),
                                    doc.get('host', {}).get('cpus', '?'), s.get('reps'), s.get('frames'),
                                    s.get('warmup_frames'), s.get('peer_malloc'),
                                    ' (%s)' % s['peer_env'] if s.get('peer_env') else '', s.get('threads_meaning')))
    md.append('Times: median over the runs of each run\'s median ms/frame; speed-up = llvmpipe ms / tessera ms; '
              'PSNR of the two images (RGB, peer_imgdiff).')
    md.append('')
    groups = sorted({(k[1], k[2], k[3]) for k in cases})
    noisy = [k for k, r in cases.items() if max(r.get('tessera_contention_max') or 0,
                                                r.get('llvmpipe_contention_max') or 0) > 0.1]
    if noisy:
        md += ['**Noisy machine**: other processes took more than 10 %% of the CPUs during %d of %d cases '
               '(contention in the JSON); treat these numbers as a smoke test.' % (len(noisy), len(cases)), '']
    headline = None
    for (w, h, n) in groups:
        sel = {k[0]: r for k, r in cases.items() if (k[1], k[2], k[3]) == (w, h, n)}
        names = scene_order(list(sel), PREFERRED)
        rows = []
        for s in names:
            r = sel[s]
            if r.get('error'):
                rows.append([s, '', '', '', 'failed: ' + r['error'].splitlines()[0][:80], '', '', ''])
                continue
            rows.append([s, count(r.get('triangles_tessera')), num(r.get('tessera_ms')), num(r.get('llvmpipe_ms')),
                         num(r.get('speedup'), '%.2f×'), psnr_text(r.get('psnr_db')), num(r.get('max_abs_diff'), '%d'),
                         '%s / %s' % (mb(r.get('tessera_peak_rss_bytes')), mb(r.get('llvmpipe_peak_rss_bytes')))])
        ok = [sel[s] for s in names if sel[s].get('speedup')]
        g = geomean([r['speedup'] for r in ok])
        rows.append(['**geomean**', '', num(geomean([r['tessera_ms'] for r in ok])),
                     num(geomean([r['llvmpipe_ms'] for r in ok])), '**%s**' % num(g, '%.2f×'), '', '', ''])
        md += ['### %d×%d, %d thread%s' % (w, h, n, '' if n == 1 else 's'), '',
               table(['scene', 'triangles', 'tessera ms', 'llvmpipe ms', 'speed-up', 'PSNR dB', 'max diff',
                      'peak RSS MB (tessera / llvmpipe)'], rows), '']
        if (w, h, n) == (size[0], size[1], threads):
            headline = (names, sel, g)
            if g:
                md += ['Target (issue 4): tessera ≥ %.0f× llvmpipe, geomean at %d×%d and %d threads: **%s** (%.2f×).'
                       % (target, w, h, n, 'met' if g >= target else 'not met', g), '']
    if not headline and groups:  # no case at the headline size: chart the largest group
        w, h, n = max(groups, key=lambda g: (sum(1 for k in cases if (k[1], k[2], k[3]) == g), g))
        sel = {k[0]: r for k, r in cases.items() if (k[1], k[2], k[3]) == (w, h, n)}
        names = scene_order(list(sel), PREFERRED)
        headline = (names, sel, geomean([r['speedup'] for r in sel.values() if r.get('speedup')]))
        size, threads = (w, h), n
        md += ['(No case at the headline size and thread count: the charts show %d×%d, %d threads.)' % (w, h, n), '']
    if charts and headline:
        names, sel, g = headline
        names = [s for s in names if sel[s].get('speedup')]
        where = '%d×%d, %d threads' % (size[0], size[1], threads)
        if names:
            f1 = charts.grouped_bars('compare_ms.png', 'ms per frame, %s (lower is better)' % where, names,
                                     [('tessera', [sel[s]['tessera_ms'] for s in names]),
                                      ('llvmpipe', [sel[s]['llvmpipe_ms'] for s in names])], 'ms / frame', log=True)
            lines = [(1.0, 'parity', ':', 'grey'), (target, 'target %g×' % target, '--', 'tab:red')]
            if g:
                lines.append((g, 'geomean %.2f×' % g, '-', 'tab:green'))
            f2 = charts.grouped_bars('compare_speedup.png', 'tessera speed-up over llvmpipe, %s' % where, names,
                                     [('speed-up', [sel[s]['speedup'] for s in names])], '× (llvmpipe ms / tessera ms)',
                                     hline=lines)
            md += ['![ms per frame](%s)' % f1, '', '![speed-up over llvmpipe](%s)' % f2, '']
    # Thread scaling of both renderers: per size with two or more thread counts.
    if charts:
        panels, all_counts = [], set()
        for (w, h) in sorted({(k[1], k[2]) for k in cases}, key=lambda s: s[0] * s[1]):
            counts = sorted({k[3] for k in cases if (k[1], k[2]) == (w, h)})
            if len(counts) < 2:
                continue
            for who in ('tessera', 'llvmpipe'):
                curves = []
                for s in scene_order({k[0] for k in cases if (k[1], k[2]) == (w, h)}, PREFERRED):
                    pts = [(n, cases[(s, w, h, n)].get(who + '_ms')) for n in counts if (s, w, h, n) in cases]
                    pts = [(n, v) for n, v in pts if v]
                    if len(pts) >= 2:
                        curves.append((s, [n for n, _ in pts], [pts[0][1] / v for _, v in pts]))
                if curves:
                    panels.append(('%s, %d×%d' % (who, w, h), curves))
                    all_counts.update(counts)
        if panels:
            f = charts.lines('compare_threads.png', 'thread scaling: speed-up over the fewest threads (%s)'
                             % ', '.join('%d' % n for n in sorted(all_counts)), panels, 'threads', 'speed-up',
                             ncols=2, ideal=True, xticks=[(n, str(n)) for n in sorted(all_counts)])
            md += ['![thread scaling, both renderers](%s)' % f, '']
    return md


def bench_section(frames, contexts, size, threads_headline, charts):
    md = ['## tessera frame benchmarks (tessera-bench)', '']
    for path, c in contexts:
        md.append('Source `%s` (%s, %s, %s hardware threads, ISAs %s; Google Benchmark library built as %s).' % (
            os.path.basename(path), c.get('date', '?'), c.get('cpu', '?'), c.get('hardware_threads', '?'),
            c.get('available_isas', '?'), c.get('library_build_type', '?')))
    md += ['Real time per frame (Google Benchmark; median of the repetitions when there are several). Conventions: '
           'auto camera, light at the eye, phong, forced samplers, no culling, linear colour.', '']
    errors = sorted(k for k, r in frames.items() if r.get('error'))
    ok = {k: r for k, r in frames.items() if not r.get('error')}
    sizes = sorted({(k[1], k[2]) for k in ok}, key=lambda s: s[0] * s[1])
    thread_counts = sorted({int(k[3].split(':')[1]) for k in ok if k[3].startswith('threads:')})
    isas = sorted({k[3][4:] for k in ok if k[3].startswith('isa:')})
    for (w, h) in sizes:
        sel = {k: r for k, r in ok.items() if (k[1], k[2]) == (w, h)}
        names = scene_order({k[0] for k in sel}, PREFERRED)
        counts = [n for n in thread_counts if any(k[3] == 'threads:%d' % n for k in sel)]
        has_ref = any(k[3] == 'reference' for k in sel)
        best_n = max(counts) if counts else None
        header = ['scene', 'triangles'] + (['reference ms'] if has_ref else []) + \
                 ['fast %d thr ms' % n for n in counts] + (['best fast vs ref'] if has_ref and counts else []) + \
                 (['Mtri/s', 'Mpix/s', 'memory MB', 'peak RSS MB'] if counts else [])
        rows = []
        for s in names:
            ref = sel.get((s, w, h, 'reference'))
            fast = [sel.get((s, w, h, 'threads:%d' % n)) for n in counts]
            best = sel.get((s, w, h, 'threads:%d' % best_n)) if best_n else None
            any_row = ref or next((f for f in fast if f), None)
            if not any_row:
                continue
            fastest = min((f['ms'] for f in fast if f), default=None)
            row = [s, count(any_row.get('triangles'))] + ([num(ref['ms'] if ref else None)] if has_ref else [])
            row += [num(f['ms'] if f else None) for f in fast]
            if has_ref and counts:
                row.append(num(ref['ms'] / fastest if ref and fastest else None, '%.2f×'))
            if counts:
                row += [num(best['triangles/s'] / 1e6 if best and best.get('triangles/s') else None, '%.3g'),
                        num(best['pixels/s'] / 1e6 if best and best.get('pixels/s') else None, '%.0f'),
                        mb(best.get('memory_bytes') if best else None), mb(best.get('peak_rss_bytes') if best else None)]
            rows.append(row)
        if rows:
            md += ['### %d×%d' % (w, h), '', table(header, rows), '']
            if counts:
                md += ['Mtri/s, Mpix/s (framebuffer pixels), memory and peak RSS are for the fast path on %d threads. '
                       'Memory is the scratch memory the renderer holds after the frame and peak RSS the process\'s '
                       'high-water mark; neither shrinks within a process, so in a run of several scenes they show '
                       'the largest case run so far (run one case per process for its own).' % best_n, '']
        # Per stage, fast path on the most threads.
        stage_rows = []
        for s in names:
            r = sel.get((s, w, h, 'threads:%d' % best_n)) if best_n else None
            if r and any(r.get(st) for st in STAGES):
                stage_rows.append([s] + [num(r.get(st)) for st in STAGES] + [num(r['ms'])])
        if stage_rows:
            md += ['Per-stage time (ms/frame, fast path, %d threads; RenderStats::stages):' % best_n, '',
                   table(['scene'] + [st[:-3] for st in STAGES] + ['frame'], stage_rows), '']
    if isas:
        w, h = (size if any((k[1], k[2]) == size and k[3].startswith('isa:') for k in ok)
                else next((k[1], k[2]) for k in ok if k[3].startswith('isa:')))
        names = scene_order({k[0] for k in ok if (k[1], k[2]) == (w, h) and k[3].startswith('isa:')}, PREFERRED)
        rows = [[s] + [num(ok[(s, w, h, 'isa:' + i)]['ms'] if (s, w, h, 'isa:' + i) in ok else None) for i in isas]
                for s in names]
        md += ['### Instruction sets, %d×%d, 1 thread (ms/frame)' % (w, h), '', table(['scene'] + isas, rows), '']
    if errors:
        md += ['Not run: ' + '; '.join('%s %dx%d %s (%s)' % (k[0], k[1], k[2], k[3], frames[k]['error'])
                                       for k in errors[:20]) + ('; …' if len(errors) > 20 else ''), '']
    if not charts or not ok:
        return md
    # Speed-up of the fast path over the reference, at the headline size (else the first).
    (w, h) = size if size in sizes else sizes[-1]
    sel = {k: r for k, r in ok.items() if (k[1], k[2]) == (w, h)}
    names = [s for s in scene_order({k[0] for k in sel}, PREFERRED) if (s, w, h, 'reference') in sel]
    counts = [n for n in thread_counts if any(k[3] == 'threads:%d' % n for k in sel)]
    if names and counts:
        series = [('fast, %d thread%s' % (n, '' if n == 1 else 's'),
                   [sel[(s, w, h, 'reference')]['ms'] / sel[(s, w, h, 'threads:%d' % n)]['ms']
                    if (s, w, h, 'threads:%d' % n) in sel else None for s in names]) for n in counts]
        f = charts.grouped_bars('bench_speedup.png', 'tessera fast path speed-up over its reference path, %d×%d'
                                % (w, h), names, series, '× (reference ms / fast ms)', hline=[(1.0, '', ':', 'grey')])
        md += ['![fast over reference](%s)' % f, '']
    if len(thread_counts) >= 2:
        panels = []
        for (pw, ph) in sizes:
            curves = []
            for s in scene_order({k[0] for k in ok if (k[1], k[2]) == (pw, ph)}, PREFERRED):
                pts = [(n, ok[(s, pw, ph, 'threads:%d' % n)]['ms']) for n in thread_counts
                       if (s, pw, ph, 'threads:%d' % n) in ok]
                if len(pts) >= 2:
                    curves.append((s, [n for n, _ in pts], [pts[0][1] / v for _, v in pts]))
            if curves:
                panels.append(('%d×%d' % (pw, ph), curves))
        if panels:
            f = charts.lines('bench_threads.png', 'tessera thread scaling (fast path, speed-up over %d thread%s)'
                             % (thread_counts[0], '' if thread_counts[0] == 1 else 's'), panels, 'threads', 'speed-up',
                             ideal=True, xticks=[(n, str(n)) for n in thread_counts])
            md += ['![thread scaling](%s)' % f, '']
    n = threads_headline if threads_headline in counts else (max(counts) if counts else None)
    if n:
        rows = {s: sel.get((s, w, h, 'threads:%d' % n)) for s in scene_order({k[0] for k in sel}, PREFERRED)}
        rows = {s: r for s, r in rows.items() if r and any(r.get(st) for st in STAGES)}
        if rows:
            f = charts.stacked('bench_stages.png', 'tessera per-stage time, %d×%d, %d threads' % (w, h, n),
                               list(rows), [(st[:-3], [rows[s].get(st) for s in rows]) for st in STAGES] +
                               [('other', [max(0.0, rows[s]['ms'] - sum(rows[s].get(st) or 0 for st in STAGES))
                                           for s in rows])], [rows[s]['ms'] for s in rows])
            md += ['![per-stage time](%s)' % f, '']
        elif any(sel.get((s, w, h, 'threads:%d' % n)) for s in names):
            md += ['(Per-stage times are all 0 in this data: the engine did not fill RenderStats::stages.)', '']
    if len(sizes) >= 2 and counts:
        nmax = max(thread_counts)
        curves = []
        for s in scene_order({k[0] for k in ok}, PREFERRED):
            pts = [(pw * ph / 1e6, ok[(s, pw, ph, 'threads:%d' % nmax)]['ms']) for (pw, ph) in sizes
                   if (s, pw, ph, 'threads:%d' % nmax) in ok]
            if len(pts) >= 2:
                curves.append((s, [p for p, _ in pts], [v for _, v in pts]))
        if curves:
            f = charts.lines('bench_sizes.png', 'tessera ms/frame against frame size (fast path, %d threads)' % nmax,
                             [('', curves)], 'frame size (log: megapixels)', 'ms / frame', logx=True, logy=True,
                             xticks=[(pw * ph / 1e6, '%d×%d' % (pw, ph)) for (pw, ph) in sizes])
            md += ['![frame size](%s)' % f, '']
    return md


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split('\n\n', 1)[1])
    ap.add_argument('json', nargs='+', help='compare-peer and/or tessera-bench JSON files')
    ap.add_argument('--out-dir', default=os.path.join(ROOT, 'bench', 'results'),
                    help='where REPORT.md and the charts go (default bench/results)')
    ap.add_argument('--report', default='REPORT.md', help='report file name inside OUT_DIR (default REPORT.md)')
    ap.add_argument('--size', type=parse_size, default=(1920, 1080), help='headline size (default 1920x1080)')
    ap.add_argument('--threads', type=int, default=2, help='headline thread count (default 2)')
    ap.add_argument('--target', type=float, default=5.0, help='target geomean speed-up over llvmpipe (default 5)')
    ap.add_argument('--dpi', type=int, default=90, help='chart resolution (default 90: small files)')
    ap.add_argument('--no-charts', action='store_true', help='the Markdown only')
    ap.add_argument('--if-exists', action='store_true',
                    help='leave out input files that do not exist (for the bench-report build target)')
    a = ap.parse_args()
    if a.threads < 1 or a.dpi < 30 or a.target <= 0:
        die('--threads >= 1, --dpi >= 30 and --target > 0, please')
    paths = [p for p in a.json if os.path.exists(p)] if a.if_exists else a.json
    if not paths:
        die('none of the input files exists: ' + ', '.join(a.json))
    cases, docs, frames, contexts = load(paths)
    if not cases and not frames:
        die('no compare-peer result and no Frame benchmark in ' + ', '.join(paths))
    charts = None
    if not a.no_charts:
        try:
            charts = Charts(a.out_dir, a.dpi)
        except ImportError:
            die('needs matplotlib: apt-get install python3-matplotlib, and run it with /usr/bin/python3 '
                '(this is %s)' % sys.executable)
    os.makedirs(a.out_dir, exist_ok=True)
    md = ['# tessera benchmark report', '',
          'Made by `tools/bench-report.py` on %s from %s.' % (time.strftime('%Y-%m-%d %H:%M'),
                                                              ', '.join('`%s`' % os.path.basename(p) for p in paths)),
          '']
    if cases:
        md += compare_section(cases, docs, a.size, a.threads, a.target, charts)
    if frames:
        md += bench_section(frames, contexts, a.size, a.threads, charts)
    path = os.path.join(a.out_dir, a.report)
    with open(path, 'w') as f:
        f.write('\n'.join(md).rstrip() + '\n')
    print('bench-report: wrote %s%s' % (path, (' and ' + ', '.join(charts.written)) if charts and charts.written
                                        else ''))
    return 0


if __name__ == '__main__':
    sys.exit(main())
