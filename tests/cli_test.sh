#!/usr/bin/env bash
# tessera-render from the outside: exit codes, messages, outputs. Usage: cli_test.sh BINARY
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect CODE PATTERN -- ARGS...
  local code=$1 pattern=$2; shift 3
  local err
  err=$("$bin" "$@" 2>&1 >/dev/null); local got=$?
  if [ "$got" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$err"; then
    echo "FAIL: tessera-render $* -> exit $got (want $code), stderr: $err (want /$pattern/)"; fail=1
  else
    echo "ok: tessera-render $* -> $code"
  fi
}
expect 0 "" -- -o "$tmp/demo.png" --width 64 --height 36
[ -s "$tmp/demo.png" ] && [ "$(head -c 8 "$tmp/demo.png" | od -An -tx1 | tr -d ' ')" = "89504e470d0a1a0a" ] \
  || { echo "FAIL: demo.png is not a PNG"; fail=1; }
expect 0 "" -- --sphere 8 --width 32 --height 32 --depth-out "$tmp/d.raw"
[ "$(stat -c %s "$tmp/d.raw")" -eq $((32 * 32 * 4)) ] || { echo "FAIL: depth file size"; fail=1; }
expect 2 "unknown option --bogus" -- --bogus
expect 2 "nothing to do" --
expect 2 "expected flat|gouraud|phong" -- --shading wobbly -o "$tmp/x.png"
expect 2 "expected on|off" -- --normal-maps maybe -o "$tmp/x.png"
expect 2 "expected roughness|off" -- --shininess-map glossy -o "$tmp/x.png"
expect 2 "expected x,y,z" -- --eye 1,2 -o "$tmp/x.png"
expect 2 "--width" -- --width 0 -o "$tmp/x.png"
expect 2 "--width needs a value" -- --width
expect 1 "no such file\|cannot\|not found\|does not exist" -- "$tmp/missing.gltf" -o "$tmp/x.png"
printf 'not a gltf' > "$tmp/bad.gltf"
expect 1 "bad.gltf" -- "$tmp/bad.gltf" -o "$tmp/x.png"
expect 2 "expected best|avx3_dl" -- --isa mmx -o "$tmp/x.png"
expect 2 "power of two" -- --tile 48 -o "$tmp/x.png"
lowest=$("$bin" --help | sed -n 's/.*available here: //p' | tr ',' '\n' | tail -n 1)  # scalar or emu128
expect 0 "" -- --sphere 8 --width 32 --height 32 --isa "$lowest" --tile 8 -o "$tmp/s.png"
expect 0 "" -- --sphere 8 --width 32 --height 32 --path reference -o "$tmp/r.png"
cmp -s "$tmp/s.png" "$tmp/r.png" || { echo "FAIL: fast ($lowest) and reference PNGs differ"; fail=1; }
expect 1 "cannot write PNG" -- --sphere 8 --width 8 --height 8 -o "$tmp/no/such/dir/x.png"
expect 2 "expected planar|cylindrical|spherical" -- --uv-map conical -o "$tmp/x.png"
expect 0 "" -- --sphere 8 --width 32 --height 32 --path reference --uv-map planar -o "$tmp/planar.png"
cmp -s "$tmp/planar.png" "$tmp/r.png" && { echo "FAIL: --uv-map planar changed nothing"; fail=1; }
expect 2 "expected wood|checker" -- --solid-texture marble -o "$tmp/x.png"
expect 0 "" -- --sphere 8 --width 32 --height 32 --path reference --solid-texture wood -o "$tmp/wood.png"
expect 0 "" -- --sphere 8 --width 32 --height 32 --isa "$lowest" --solid-texture wood -o "$tmp/wood-fast.png"
cmp -s "$tmp/wood.png" "$tmp/r.png" && { echo "FAIL: --solid-texture wood changed nothing"; fail=1; }
cmp -s "$tmp/wood.png" "$tmp/wood-fast.png" || { echo "FAIL: --solid-texture: fast and reference PNGs differ"; fail=1; }
out=$("$bin" --sphere 8 --width 32 --height 32 --frames 2)
grep -q '"ms_per_frame_median"' <<<"$out" && grep -q '"triangles":112' <<<"$out" \
  || { echo "FAIL: --frames JSON: $out"; fail=1; }
"$bin" --help | grep -q -- "--shading" || { echo "FAIL: --help"; fail=1; }

# --- --turntable, --jobs, --stats (small images so the suite stays fast) ---------------------
size="--width 64 --height 48"
png_size() { od -An -tx1 -j16 -N8 "$1" | tr -d ' \n'; }  # IHDR width and height, hex
want_size() { printf '%08x%08x' "$1" "$2"; }
check() {  # check DESCRIPTION COMMAND...: a property that must hold
  local what=$1; shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi
}

# Turntable: N numbered files and nothing else, frames differ, frame 0 = the plain render,
# quiet stderr when it is not a terminal.
mkdir "$tmp/tt"
err=$("$bin" --sphere 8 $size --turntable 5 -o "$tmp/tt/spin.png" 2>&1 >/dev/null); code=$?
check "--turntable 5 exits 0 with an empty stderr (not a terminal)" [ "$code" -eq 0 -a -z "$err" ]
check "--turntable 5 writes spin_0000..0004.png and nothing else" \
  [ "$(cd "$tmp/tt" && ls | tr '\n' ' ')" = "spin_0000.png spin_0001.png spin_0002.png spin_0003.png spin_0004.png " ]
check "--turntable frames all differ (72 degrees is no symmetry of the 8-segment sphere)" [ "$(md5sum "$tmp"/tt/spin_*.png | cut -d' ' -f1 | sort -u | wc -l)" -eq 5 ]
"$bin" --sphere 8 $size -o "$tmp/plain.png"
check "--turntable frame 0 equals the plain render" cmp -s "$tmp/tt/spin_0000.png" "$tmp/plain.png"
check "--turntable frames are 64x48" [ "$(png_size "$tmp/tt/spin_0004.png")" = "$(want_size 64 48)" ]
mkdir "$tmp/tt2"
expect 0 "" -- $size --turntable 2 -o "$tmp/tt2/demo" --depth-out "$tmp/tt2/d.raw"
check "--turntable numbers a name without extension and the depth files" \
  [ "$(cd "$tmp/tt2" && ls | tr '\n' ' ')" = "d_0000.raw d_0001.raw demo_0000 demo_0001 " ]
check "--turntable with a terminal draws a progress bar" \
  grep -q "3/3 frames" <(script -qec "'$bin' --sphere 8 $size --turntable 3 -o '$tmp/tt2/bar.png'" /dev/null)
expect 2 "--turntable: expected an integer in 1..100000" -- --turntable 0 -o "$tmp/x.png"
expect 2 "--turntable: expected an integer in 1..100000" -- --turntable 100001 -o "$tmp/x.png"
expect 2 "--turntable needs -o" -- --turntable 3
expect 2 "give one of them" -- --turntable 3 --frames 2 -o "$tmp/x.png"

# A tiny glTF (one triangle, no lights) with a camera, so that each load prints one warning.
tri=$(printf '\x00\x00\x80\xbf\x00\x00\x80\xbf\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x80\xbf\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00' | base64 -w0)
cat > "$tmp/tri.gltf" <<JSON
{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
 "cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1}}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]}]}
JSON
cp "$tmp/tri.gltf" "$tmp/tri with space.gltf"

# Jobs: good lines render (as the same command line would), a bad line reports FILE:LINE and
# exit 1 while the others still render; comments, blank lines, quotes; defaults before --jobs.
mkdir "$tmp/jobs"
cat > "$tmp/jobs.txt" <<JOBS
# line 1: a comment; line 3 is blank

--sphere 8 -o $tmp/jobs/a.png
"$tmp/tri.gltf" --shading flat -o $tmp/jobs/b.png   # a trailing comment
--sphere 8 --shading wobbly -o $tmp/jobs/c.png
$tmp/missing.glb -o $tmp/jobs/d.png
'$tmp/tri with space.gltf' --width 32 --height 16 -o $tmp/jobs/e.png
$tmp/tri.gltf --turntable 2 -o $tmp/jobs/f.png
$tmp/tri.gltf --crease 30 -o $tmp/jobs/g.png
JOBS
err=$("$bin" $size --jobs "$tmp/jobs.txt" 2>&1 >/dev/null); code=$?
check "--jobs with bad lines exits 1" [ "$code" -eq 1 ]
check "--jobs reports the bad option as FILE:5" grep -q "^$tmp/jobs.txt:5: --shading: expected flat|gouraud|phong, got wobbly$" <<<"$err"
check "--jobs reports the missing scene as FILE:6" grep -q "^$tmp/jobs.txt:6: .*missing.glb" <<<"$err"
check "--jobs reports exactly 2 failed lines" [ "$(grep -c "^$tmp/jobs.txt:[0-9]*: [^w]" <<<"$err")" -eq 2 ]
check "--jobs still renders every good line (a b e f_0000 f_0001 g)" \
  [ "$(cd "$tmp/jobs" && ls | tr '\n' ' ')" = "a.png b.png e.png f_0000.png f_0001.png g.png " ]
check "--jobs line 3 equals the same command line" cmp -s "$tmp/jobs/a.png" "$tmp/plain.png"
"$bin" "$tmp/tri.gltf" $size --shading flat -o "$tmp/b.png" 2>/dev/null
check "--jobs line 4 (quoted path, comment) equals the same command line" cmp -s "$tmp/jobs/b.png" "$tmp/b.png"
check "--jobs defaults before --jobs apply (64x48)" [ "$(png_size "$tmp/jobs/b.png")" = "$(want_size 64 48)" ]
check "--jobs a line's own --width wins (32x16)" [ "$(png_size "$tmp/jobs/e.png")" = "$(want_size 32 16)" ]
# tri.gltf on lines 4 and 8 is loaded once (one warning, at line 4); --crease 30 (line 9) and
# the copy with a space (line 7) are other loads.
check "--jobs loads a scene once per path and load options" \
  [ "$(grep -c "cameras are ignored" <<<"$err")" -eq 3 -a "$(grep -c "^$tmp/jobs.txt:4: warning: .*tri.gltf: cameras are ignored" <<<"$err")" -eq 1 ]
rm "$tmp/jobs/a.png"
out=$(printf '# from stdin\n--sphere 8 -o %s\n' "$tmp/jobs/a.png" | "$bin" $size --jobs - 2>&1); code=$?
check "--jobs - reads stdin, exit 0, silent" [ "$code" -eq 0 -a -z "$out" ]
check "--jobs - rendered its line" cmp -s "$tmp/jobs/a.png" "$tmp/plain.png"
err=$(printf -- '--sphere 8 -o %s\n--bogus -o x.png\n' "$tmp/jobs/h.png" | "$bin" $size --jobs - 2>&1 >/dev/null); code=$?
check "--jobs - names stdin in errors and exits 1" [ "$code" -eq 1 ] && check "  (<stdin>:2)" grep -q "^<stdin>:2: unknown option --bogus" <<<"$err"
check "--jobs with a terminal draws a progress bar" \
  grep -q "2/2 jobs" <(script -qec "printf -- '--sphere 8 -o $tmp/jobs/i.png\n\n--grid 2 -o $tmp/jobs/j.png\n' | '$bin' $size --jobs -" /dev/null)
expect 2 "must come last" -- --jobs "$tmp/jobs.txt" --width 8
expect 2 "give -o (and --depth-out) on each line" -- -o "$tmp/x.png" --jobs "$tmp/jobs.txt"
expect 1 "cannot read jobs file" -- --jobs "$tmp/no-such-jobs.txt"

# --stats: valid JSON with every RenderStats field, alone, inside --frames, per turntable frame.
if command -v python3 >/dev/null; then
  stats_ok() {  # stats_ok PATH LINES < JSON lines: checks every line's "stats" object
    python3 -c '
import json, sys
path, lines = sys.argv[1], int(sys.argv[2])
rows = [json.loads(l) for l in sys.stdin if l.strip()]
assert len(rows) == lines, f"{len(rows)} JSON lines, want {lines}"
ints = {"triangles_in", "triangles_culled", "triangles_clipped", "triangles_drawn", "pixels_shaded",
        "tiles_touched", "memory_bytes", "threads"}
for r in rows:
    s = r["stats"]
    assert set(s) == ints | {"milliseconds", "stages", "path", "isa"}, sorted(s)
    assert all(type(s[k]) is int and s[k] >= 0 for k in ints), s
    assert set(s["stages"]) == {"prepare_ms", "geometry_ms", "setup_ms", "raster_ms", "resolve_ms"}, s["stages"]
    assert all(isinstance(v, (int, float)) and v >= 0 for v in list(s["stages"].values()) + [s["milliseconds"]])
    assert s["path"] == path and isinstance(s["isa"], str), s
    assert s["triangles_in"] == 112 and s["pixels_shaded"] > 0 and s["threads"] >= 1, s  # sphere 8
    assert s["triangles_culled"] + s["triangles_clipped"] <= s["triangles_in"], s
    if path == "reference": assert s["isa"] == "none", s
' "$@"
  }
  check "--stats prints one JSON line after a single render" \
    stats_ok fast 1 < <("$bin" --sphere 8 $size --stats -o "$tmp/st.png")
  check "--stats line names the output" grep -q "\"out\":\"$tmp/st.png\"" <("$bin" --sphere 8 $size --stats -o "$tmp/st.png")
  check "--stats without -o is something to do" stats_ok reference 1 < <("$bin" --sphere 8 $size --stats --path reference)
  check "--stats inside the --frames line" stats_ok fast 1 < <("$bin" --sphere 8 $size --stats --frames 2)
  check "--stats per turntable frame" stats_ok fast 3 < <("$bin" --sphere 8 $size --stats --turntable 3 -o "$tmp/tt2/st.png")
  check "--stats per jobs line" stats_ok fast 2 \
    < <(printf -- '--sphere 8 -o %s\n--sphere 8 --frames 1\n' "$tmp/st.png" | "$bin" $size --stats --jobs -)
else
  echo "FAIL: python3 is needed to check --stats JSON (tools/install-deps.sh installs it)"; fail=1
fi
"$bin" --help | grep -q -- "--turntable N" && "$bin" --help | grep -q -- "OUT_0000.png" && "$bin" --help | grep -q -- "--jobs FILE" \
  || { echo "FAIL: --help documents --turntable, its file names and --jobs"; fail=1; }
exit $fail
