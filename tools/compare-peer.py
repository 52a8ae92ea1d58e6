#!/usr/bin/env python3
"""tessera against the llvmpipe peer (../shared/peer): speed and image agreement.

For every size and thread count, repetition after repetition, scene after scene, it runs
peer_llvmpipe and tessera-render back to back (their order alternating, so that drifts in
machine load hit both alike) on the same scene with the same camera, light and Phong terms,
at the same size and thread count, each timing K frames after 2 warm-up frames. It prints one
row per scene (median over the repetitions of each run's median ms/frame, the speed-up
llvmpipe ms / tessera ms, and the PSNR between the two images) and the geometric mean of the
speed-ups, and writes everything (every run, its command, environment, peak RSS, contention)
to a JSON file that tools/bench-report.py turns into tables and charts.

Settings (the peer's defaults, which tessera-render takes as flags):
  camera and light   the peer's auto camera and its light at the eye, read from a probe run of
                     the peer and passed to both as --eye --target --up --fovy --near --far
                     --light, so both get the very same numbers
  Phong              --ka 0.1 --kd 0.8 --ks 0.5 --shininess 32 --shading phong, to both
  tessera only       --samplers forced --cull none --linear --crease 180 --normal-maps off (the
                     peer: trilinear + REPEAT everywhere, no culling, no colour conversion,
                     smooth normals, no normal maps)
  threads N          llvmpipe: LP_NUM_THREADS=N (N rasterizer threads plus the application
                     thread, which runs its whole front end); tessera: --threads N (N threads
                     in all, the calling thread included)
  malloc             the peer runs with MALLOC_MMAP_THRESHOLD_=33554432
                     MALLOC_TRIM_THRESHOLD_=4294967296 (its README: llvmpipe at its best);
                     --peer-malloc default runs it untuned. tessera runs untuned either way.

Skips with a message (exit 0) when the peer is absent or cannot be built or run.
Exit status: 0 done (or skipped), 1 a render or comparison failed, 2 bad arguments.

  tools/compare-peer.py --build build                      # the issue's matrix: 1920x1080, 2 threads
  tools/compare-peer.py --build build --quick              # smoke test: small, 1 repetition
  tools/compare-peer.py --build build --scenes Duck,sphere64 --threads 1,2 --sizes 640x480,1920x1080 \\
      --reps 5 --frames 20 --json bench/results/compare.json
"""
import argparse
import filecmp
import json
import math
import os
import re
import shlex
import shutil
import stat
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name -> scene arguments, shared by both CLIs; an asset path is relative to shared/assets.
SCENES = {
    'sphere64': ['--sphere', '64'],
    'sphere512': ['--sphere', '512'],
    'grid1000': ['--grid', '1000'],
    'Buggy': 'Buggy/glTF-derived-from-Draco/Buggy.gltf',
    'StanfordBunny': 'StanfordBunny/glTF/StanfordBunny.gltf',
    'DamagedHelmet': 'DamagedHelmet/glTF-Binary/DamagedHelmet.glb',
    'Duck': 'Duck/glTF-Binary/Duck.glb',
    'Avocado': 'Avocado/glTF/Avocado.gltf',
    'BoxTextured': 'BoxTextured/glTF-Binary/BoxTextured.glb',
}
DEFAULT_SCENES = list(SCENES)
PEER_MALLOC = {'MALLOC_MMAP_THRESHOLD_': '33554432', 'MALLOC_TRIM_THRESHOLD_': '4294967296'}
PHONG = {'ka': 0.1, 'kd': 0.8, 'ks': 0.5, 'shininess': 32}


def die(message, status=2):
    print('compare-peer: ' + message, file=sys.stderr)
    sys.exit(status)


def skip(message):
    print('compare-peer: skipping: ' + message)
    sys.exit(0)


def log(message):
    print(message, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------------
# Arguments

def parse_sizes(text):
    sizes = []
    for item in text.split(','):
        m = re.fullmatch(r'(\d+)x(\d+)', item.strip())
        if not m or not (1 <= int(m.group(1)) <= 16384 and 1 <= int(m.group(2)) <= 16384):
            raise argparse.ArgumentTypeError("'%s' is not WxH with W, H in 1..16384 (e.g. 1920x1080)" % item)
        sizes.append((int(m.group(1)), int(m.group(2))))
    return sizes


def parse_threads(text):
    try:
        threads = [int(t) for t in text.split(',')]
    except ValueError:
        raise argparse.ArgumentTypeError("'%s' is not a list of thread counts (e.g. 1,2)" % text)
    if any(t < 1 or t > 1024 for t in threads):
        raise argparse.ArgumentTypeError('thread counts are 1..1024 (0, "all", would differ between the two)')
    return threads


def positive(text):
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError("'%s' is not a positive integer" % text)
    return v


def resolve_scene(name, assets):
    """Scene name -> (arguments for both CLIs, None) or (None, why it is unavailable)."""
    spec = SCENES.get(name)
    if spec is None:
        m = re.fullmatch(r'(sphere|grid)(\d+)', name)
        if m:
            spec = ['--' + m.group(1), m.group(2)]
        elif name.endswith(('.gltf', '.glb')):
            spec = os.path.abspath(name)
        else:  # any other asset folder of shared/assets
            for rel in ('%s/glTF-Binary/%s.glb' % (name, name), '%s/glTF/%s.gltf' % (name, name)):
                if os.path.exists(os.path.join(assets, rel)):
                    spec = rel
                    break
            else:
                die("unknown scene '%s': give one of %s, sphereN, gridN, an asset folder of %s or a "
                    ".gltf/.glb path" % (name, ', '.join(SCENES), assets))
    if isinstance(spec, list):
        return spec, None
    path = spec if os.path.isabs(spec) else os.path.join(assets, spec)
    if not os.path.exists(path):
        return None, 'asset not present: ' + path
    return [path], None


def scene_name(entry):
    return os.path.splitext(os.path.basename(entry))[0] if entry.endswith(('.gltf', '.glb')) else entry


# ---------------------------------------------------------------------------------------------
# Running

def cpu_jiffies():
    with open('/proc/stat') as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return sum(v[:8]), v[3] + v[4]  # total (user..steal), idle + iowait


def wait_idle(threshold, timeout):
    """Waits (up to timeout s) until the CPUs are at least `threshold` idle: the machine is shared."""
    if threshold <= 0:
        return 0.0
    start = time.time()
    while time.time() - start < timeout:
        t0, i0 = cpu_jiffies()
        time.sleep(0.5)
        t1, i1 = cpu_jiffies()
        if (i1 - i0) / max(1, t1 - t0) >= threshold:
            break
    return round(time.time() - start, 2)


def run(cmd, env):
    """Runs cmd; returns (exit code, stdout, stderr, facts). facts: wall time, the child's own
    peak RSS and CPU time (wait4, this child only) and the share of the CPUs others used."""
    tick = os.sysconf('SC_CLK_TCK')
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0, i0 = cpu_jiffies()
        w0 = time.time()
        p = subprocess.Popen(cmd, env=env, stdout=out, stderr=err)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.time() - w0
        t1, i1 = cpu_jiffies()
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read().decode(errors='replace'), err.read().decode(errors='replace')
    own = (ru.ru_utime + ru.ru_stime) * tick
    busy, total = (t1 - t0) - (i1 - i0), max(1, t1 - t0)
    facts = {'wall_s': round(wall, 3), 'peak_rss_bytes': ru.ru_maxrss * 1024,
             'cpu_user_s': round(ru.ru_utime, 3), 'cpu_sys_s': round(ru.ru_stime, 3),
             'minor_faults': ru.ru_minflt, 'contention': round(max(0.0, busy - own) / total, 3)}
    return p.returncode, stdout, stderr, facts


def json_line(stdout):
    lines = [l for l in stdout.splitlines() if l.startswith('{')]
    if not lines:
        raise ValueError('no JSON line in its output')
    return json.loads(lines[-1])


def env_text(env_add):
    return ' '.join('%s=%s' % kv for kv in sorted(env_add.items()))


def build_peer(shared, peer_dir):
    """The peer's binaries, built in peer_dir from a copy of shared/peer when missing or stale."""
    src = os.path.join(shared, 'peer')
    if not os.path.isdir(src):
        skip('no peer at %s (set TESSERA_SHARED_DIR or --shared)' % src)
    binary = os.path.join(peer_dir, 'build', 'peer_llvmpipe')
    diff = os.path.join(peer_dir, 'build', 'peer_imgdiff')
    fresh = os.path.exists(binary) and os.path.exists(diff)
    if fresh:  # the copy must be of the current sources
        srcs = sorted(os.listdir(os.path.join(src, 'src')))
        _, mismatch, errors = filecmp.cmpfiles(os.path.join(src, 'src'), os.path.join(peer_dir, 'src'), srcs,
                                               shallow=False)
        fresh = not mismatch and not errors and filecmp.cmp(os.path.join(src, 'Makefile'),
                                                            os.path.join(peer_dir, 'Makefile'), shallow=False)
    if not fresh:
        log('compare-peer: building the peer in %s' % peer_dir)
        shutil.rmtree(peer_dir, ignore_errors=True)
        shutil.copytree(src, peer_dir)
        for dirpath, _, files in os.walk(peer_dir):  # the copy of a read-only tree must be writable
            for path in [dirpath] + [os.path.join(dirpath, f) for f in files]:
                os.chmod(path, os.stat(path).st_mode | stat.S_IWUSR)
        r = subprocess.run(['make', '-C', peer_dir, '-j2'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
        if r.returncode != 0:
            skip('the peer did not build (its packages: sh %s/tools/install_deps.sh):\n%s'
                 % (src, r.stdout.strip()[-1500:]))
    return binary, diff


def fmt(v):
    return '%.9g' % v


def vec(v):
    return ','.join(fmt(x) for x in v)


def view_args(peer):
    """Camera, light and Phong flags with the peer's values, the same text for both CLIs."""
    c = peer['camera']
    ph = peer['phong']
    return ['--eye', vec(c['eye']), '--target', vec(c['target']), '--up', vec(c['up']), '--fovy', fmt(c['fovy']),
            '--near', fmt(c['near']), '--far', fmt(c['far']), '--light', vec(peer['light']),
            '--ka', fmt(ph['ka']), '--kd', fmt(ph['kd']), '--ks', fmt(ph['ks']), '--shininess', fmt(ph['shininess']),
            '--shading', 'phong', '--cull', 'none']


def same_camera(a, b):
    for key in ('eye', 'target', 'up'):
        if any(not math.isclose(x, y, rel_tol=1e-6, abs_tol=1e-6) for x, y in zip(a[key], b[key])):
            return False
    return all(math.isclose(a[k], b[k], rel_tol=1e-6, abs_tol=1e-9) for k in ('fovy', 'near', 'far'))


def geomean(values):
    values = [v for v in values if v and v > 0]
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else None


def median(values):
    return statistics.median(values) if values else None


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog='scenes: ' + ', '.join(SCENES) + ' (default: all of them), or sphereN, '
                                        'gridN, an asset folder name, a .gltf/.glb path')
    ap.add_argument('--build', default=os.path.join(ROOT, 'build'),
                    help='tessera build directory holding samples/tessera-render (default: build)')
    ap.add_argument('--tessera-render', help='the tessera-render binary (default: BUILD/samples/tessera-render)')
    ap.add_argument('--shared', default=os.environ.get('TESSERA_SHARED_DIR', os.path.join(ROOT, '..', 'shared')),
                    help='the shared folder with peer/ and assets/ (default: $TESSERA_SHARED_DIR or ../shared)')
    ap.add_argument('--peer-build', default=os.environ.get('PEER_BUILD', '/tmp/peer'),
                    help='where the peer is copied and built (default: $PEER_BUILD or /tmp/peer)')
    ap.add_argument('--scenes', help='comma-separated scene names (default: all)')
    ap.add_argument('--sizes', type=parse_sizes, help='WxH[,WxH...] (default 1920x1080)')
    ap.add_argument('--threads', type=parse_threads, help='thread counts N[,N...] (default 2)')
    ap.add_argument('--reps', type=positive, help='runs of each renderer per case (default 3)')
    ap.add_argument('--frames', type=positive, help='timed frames per run (default 10)')
    ap.add_argument('--peer-malloc', choices=['tuned', 'default'], default='tuned',
                    help="the peer's glibc malloc settings (default tuned, see its README)")
    ap.add_argument('--wait-idle', type=float, default=None, metavar='FRACTION',
                    help='before each run wait (up to 60 s) for the CPUs to be this idle; 0 = never '
                         '(default 0.9, --quick 0)')
    ap.add_argument('--tolerance', type=int, default=2, help='peer_imgdiff --tolerance (default 2)')
    ap.add_argument('--flags', default='', help='extra flags for both renderers, which both CLIs take alike '
                                                '(one string, e.g. "--shading gouraud --cull back")')
    ap.add_argument('--tessera-flags', default='', help='extra tessera-render flags (one string, e.g. "--tile 32")')
    ap.add_argument('--peer-flags', default='', help='extra peer_llvmpipe flags (one string)')
    ap.add_argument('--out-dir', default='/tmp/tessera-compare', help='images go here (default /tmp/tessera-compare)')
    ap.add_argument('--json', help='results file (default OUT_DIR/compare.json)')
    ap.add_argument('--quick', action='store_true',
                    help='smoke test: 640x480, 1 repetition, 3 frames, no idle wait (explicit options win)')
    a = ap.parse_args()

    sizes = a.sizes or ([(640, 480)] if a.quick else [(1920, 1080)])
    threads = a.threads or [2]
    reps = a.reps or (1 if a.quick else 3)
    frames = a.frames or (3 if a.quick else 10)
    idle = a.wait_idle if a.wait_idle is not None else (0.0 if a.quick else 0.9)
    if not 0 <= idle < 1:
        die('--wait-idle wants a fraction in [0, 1)')
    if not 0 <= a.tolerance <= 255:
        die('--tolerance wants 0..255')
    try:
        common = shlex.split(a.flags)
        tessera_extra, peer_extra = common + shlex.split(a.tessera_flags), common + shlex.split(a.peer_flags)
    except ValueError as e:
        die('--flags / --tessera-flags / --peer-flags: %s' % e)
    assets = os.path.join(a.shared, 'assets')
    names = [s.strip() for s in a.scenes.split(',')] if a.scenes else DEFAULT_SCENES
    if not all(names) or len(set(names)) != len(names):
        die('--scenes: empty or repeated name in %r' % a.scenes)
    render = os.path.abspath(a.tessera_render or os.path.join(a.build, 'samples', 'tessera-render'))
    if not os.access(render, os.X_OK):
        die('no tessera-render at %s: build it (cmake --build %s --target tessera-render) or give --build / '
            '--tessera-render' % (render, a.build))
    peer_bin, imgdiff = build_peer(a.shared, a.peer_build)
    scenes = []  # (name, args) of the scenes present
    for entry in names:
        args, why = resolve_scene(entry, assets)
        if why:
            log('compare-peer: %s: skipped, %s' % (entry, why))
        else:
            scenes.append((scene_name(entry), args))
    if not scenes:
        skip('none of the scenes is present')

    peer_env_add = dict(PEER_MALLOC) if a.peer_malloc == 'tuned' else {}
    base_env = {k: v for k, v in os.environ.items() if k not in PEER_MALLOC and k != 'LP_NUM_THREADS'}
    code, out, err, _ = run([peer_bin, '--sphere', '3', '--width', '8', '--height', '8', '--frames', '1',
                             '--warmup', '0'], dict(base_env))
    if code != 0:
        skip('peer_llvmpipe does not run here (exit %d): %s' % (code, err.strip()[-800:]))
    peer_renderer = json_line(out).get('renderer', '?')
    with_stats = '--stats' in subprocess.run([render, '--help'], stdout=subprocess.PIPE, text=True).stdout
    os.makedirs(a.out_dir, exist_ok=True)
    json_path = a.json or os.path.join(a.out_dir, 'compare.json')

    # The peer's camera and light per scene, from one probe frame (they do not depend on the
    # image size: the aspect ratio enters only the projection, which each renderer builds itself).
    views = {}
    for name, args in scenes:
        code, out, err, _ = run([peer_bin] + args + ['--width', '64', '--height', '36', '--frames', '1',
                                                     '--warmup', '0'] + peer_extra, dict(base_env, **peer_env_add))
        if code != 0:
            die('peer_llvmpipe failed on %s (exit %d): %s' % (name, code, err.strip()[-800:]), 1)
        views[name] = view_args(json_line(out))

    cases = {}  # (name, w, h, threads) -> record
    failures = []
    total = len(sizes) * len(threads) * reps * len(scenes)
    done = 0
    for (w, h) in sizes:
        for n in threads:
            for rep in range(reps):
                for index, (name, args) in enumerate(scenes):
                    key = (name, w, h, n)
                    rec = cases.setdefault(key, {'scene': name, 'width': w, 'height': h, 'threads': n,
                                                 'runs': {'tessera': [], 'llvmpipe': []}})
                    if rec.get('error'):
                        continue
                    # Images once per scene and size: every thread count gives the same bytes.
                    first = rep == 0 and n == threads[0]
                    png = {r: os.path.join(a.out_dir, '%s_%dx%d_%s.png' % (name, w, h, r))
                           for r in ('tessera', 'llvmpipe')}
                    size = ['--width', str(w), '--height', str(h), '--frames', str(frames)]
                    cmds = {
                        'llvmpipe': ([peer_bin] + args + size + views[name] + peer_extra +
                                     (['--out', png['llvmpipe']] if first else []),
                                     dict(peer_env_add, LP_NUM_THREADS=str(n))),
                        'tessera': ([render] + args + size + views[name] +
                                    ['--samplers', 'forced', '--linear', '--crease', '180', '--normal-maps', 'off', '--threads', str(n)] +
                                    (['--stats'] if with_stats else []) + tessera_extra +
                                    (['-o', png['tessera']] if first else []), {}),
                    }
                    order = ('llvmpipe', 'tessera') if (rep + index) % 2 == 0 else ('tessera', 'llvmpipe')
                    for who in order:
                        cmd, env_add = cmds[who]
                        waited = wait_idle(idle, 60)
                        code, out, err, facts = run(cmd, dict(base_env, **env_add))
                        command = (env_text(env_add) + ' ' if env_add else '') + ' '.join(shlex.quote(c) for c in cmd)
                        if code != 0:
                            rec['error'] = '%s failed (exit %d): %s\n  %s' % (who, code, err.strip()[-800:], command)
                            break
                        try:
                            j = json_line(out)
                        except ValueError as e:
                            rec['error'] = '%s: %s\n  %s' % (who, e, command)
                            break
                        run_rec = {'rep': rep, 'ms_per_frame_median': j['ms_per_frame_median'],
                                   'ms_per_frame_min': j['ms_per_frame_min'], 'threads_reported': j.get('threads'),
                                   'waited_for_idle_s': waited, 'command': command, **facts}
                        if who == 'tessera' and 'stats' in j:
                            run_rec['stats'] = j['stats']
                        rec['runs'][who].append(run_rec)
                        rec.setdefault('triangles_' + who, j.get('triangles'))
                        rec.setdefault('camera_' + who, j.get('camera'))
                        if who == 'tessera':
                            rec.setdefault('isa', j.get('isa'))
                    done += 1
                    if rec.get('error'):
                        log('compare-peer: %s %dx%d threads %d: %s' % (name, w, h, n, rec['error']))
                        failures.append(key)
                        continue
                    ms = {r: rec['runs'][r][-1]['ms_per_frame_median'] for r in order}
                    log('[%d/%d] %s %dx%d threads %d rep %d: tessera %.2f ms, llvmpipe %.2f ms'
                        % (done, total, name, w, h, n, rep + 1, ms['tessera'], ms['llvmpipe']))

    # Per case: medians over the runs, the speed-up, the checks, the image difference.
    results = []
    for key, rec in cases.items():
        name, w, h, n = key
        if not rec.get('error'):
            ct, cp = rec.get('camera_tessera'), rec.get('camera_llvmpipe')
            if ct and cp and not same_camera(ct, cp):
                rec['error'] = 'the two renderers report different cameras: %s vs %s' % (ct, cp)
            elif rec.get('triangles_tessera') != rec.get('triangles_llvmpipe'):
                rec['warning'] = 'triangle counts differ: tessera %s, llvmpipe %s' % (
                    rec.get('triangles_tessera'), rec.get('triangles_llvmpipe'))
                log('compare-peer: %s: %s' % (name, rec['warning']))
        for r in ('tessera', 'llvmpipe'):
            runs = rec['runs'][r]
            rec[r + '_ms'] = median([x['ms_per_frame_median'] for x in runs])
            rec[r + '_ms_min'] = min([x['ms_per_frame_min'] for x in runs], default=None)
            rec[r + '_peak_rss_bytes'] = max([x['peak_rss_bytes'] for x in runs], default=None)
            rec[r + '_contention_max'] = max([x['contention'] for x in runs], default=None)
        rec['speedup'] = (rec['llvmpipe_ms'] / rec['tessera_ms']
                          if rec.get('tessera_ms') and rec.get('llvmpipe_ms') and not rec.get('error') else None)
        png_t = os.path.join(a.out_dir, '%s_%dx%d_tessera.png' % (name, w, h))
        png_p = os.path.join(a.out_dir, '%s_%dx%d_llvmpipe.png' % (name, w, h))
        if rec['speedup'] and os.path.exists(png_t) and os.path.exists(png_p):
            diff_png = os.path.join(a.out_dir, '%s_%dx%d_diff.png' % (name, w, h))
            r = subprocess.run([imgdiff, png_p, png_t, '--tolerance', str(a.tolerance), '--diff-out', diff_png],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                d = json_line(r.stdout)
                rec['psnr_db'] = d['psnr_db']  # a number, or the string "inf" for identical images
                rec['max_abs_diff'] = d['max_abs_diff']
                rec['fraction_over_tolerance'] = d['fraction_over_tolerance']
            except (ValueError, KeyError):
                rec['error'] = 'peer_imgdiff failed: %s %s' % (r.stdout.strip(), r.stderr.strip())
        if rec.get('error') and key not in failures:
            failures.append(key)
            log('compare-peer: %s %dx%d threads %d: %s' % (name, w, h, n, rec['error']))
        results.append(rec)

    groups = []
    for (w, h) in sizes:
        for n in threads:
            sel = [r for r in results if r['width'] == w and r['height'] == h and r['threads'] == n and r['speedup']]
            groups.append({'width': w, 'height': h, 'threads': n, 'scenes': len(sel),
                           'speedup_geomean': geomean([r['speedup'] for r in sel]),
                           'tessera_ms_geomean': geomean([r['tessera_ms'] for r in sel]),
                           'llvmpipe_ms_geomean': geomean([r['llvmpipe_ms'] for r in sel])})

    doc = {
        'tool': 'compare-peer', 'version': 1, 'date': time.strftime('%Y-%m-%dT%H:%M:%S%z'),
        'host': {'cpu': cpu_model(), 'cpus': os.cpu_count(), 'kernel': os.uname().release},
        'settings': {'sizes': ['%dx%d' % s for s in sizes], 'threads': threads, 'reps': reps, 'frames': frames,
                     'warmup_frames': 2, 'scenes': [s for s, _ in scenes], 'peer_malloc': a.peer_malloc,
                     'peer_env': env_text(peer_env_add), 'wait_idle': idle, 'tolerance': a.tolerance,
                     'tessera_flags': ' '.join(['--samplers forced --linear --crease 180 --normal-maps off --threads N'] + tessera_extra),
                     'peer_flags': ' '.join(peer_extra), 'peer_renderer': peer_renderer,
                     'threads_meaning': 'llvmpipe: LP_NUM_THREADS=N rasterizer threads + the application thread; '
                                        'tessera: --threads N threads in all',
                     'timing': 'median over the runs of each run\'s median ms/frame; speedup = llvmpipe / tessera'},
        'results': results, 'geomean': groups,
    }
    with open(json_path, 'w') as f:
        json.dump(doc, f, indent=1)
        f.write('\n')

    print_table(results, groups)
    print('\nJSON: %s   images: %s' % (json_path, a.out_dir))
    if failures:
        print('compare-peer: %d case(s) failed, see above' % len(failures), file=sys.stderr)
        return 1
    return 0


def cpu_model():
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return 'unknown'


def print_table(results, groups):
    def num(v, spec):
        return (spec % v) if isinstance(v, (int, float)) else str(v if v is not None else '-')
    sw = max([14] + [len(r['scene']) for r in results])
    row = '%-{0}s %10s %7s %9s %12s %12s %8s %9s'.format(sw)
    head = row % ('scene', 'size', 'threads', 'triangles', 'tessera ms', 'llvmpipe ms', 'ratio', 'PSNR dB')
    print(head)
    print('-' * len(head))
    for g in groups:
        size = '%dx%d' % (g['width'], g['height'])
        for r in results:
            if (r['width'], r['height'], r['threads']) != (g['width'], g['height'], g['threads']):
                continue
            if r.get('error'):
                print(('%-{0}s %10s %7d  failed: %s'.format(sw)) % (r['scene'], size, r['threads'],
                                                                     r['error'].splitlines()[0][:70]))
                continue
            print(row % (r['scene'], size, r['threads'], num(r.get('triangles_tessera'), '%d'),
                         num(r['tessera_ms'], '%.2f'), num(r['llvmpipe_ms'], '%.2f'), num(r['speedup'], '%.2fx'),
                         num(r.get('psnr_db'), '%.1f')))
        print(row % ('geomean', size, g['threads'], '%d sc.' % g['scenes'], num(g['tessera_ms_geomean'], '%.2f'),
                     num(g['llvmpipe_ms_geomean'], '%.2f'), num(g['speedup_geomean'], '%.2fx'), ''))
        print()


if __name__ == '__main__':
    sys.exit(main())
