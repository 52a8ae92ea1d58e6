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
out=$("$bin" --sphere 8 --width 32 --height 32 --frames 2)
grep -q '"ms_per_frame_median"' <<<"$out" && grep -q '"triangles":112' <<<"$out" \
  || { echo "FAIL: --frames JSON: $out"; fail=1; }
"$bin" --help | grep -q -- "--shading" || { echo "FAIL: --help"; fail=1; }
exit $fail
