#!/usr/bin/env bash
# tessera-viewer under a virtual X server: its first frames, read back from the window, equal
# what tessera-render writes for the same scene and size, pixel for pixel (decoded PNGs).
# Usage: viewer_test.sh VIEWER RENDER [SHARED_DIR]   (needs xvfb-run, xauth and python3)
set -u
viewer=$1 render=$2 shared=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0 passed=0

# Decodes two 8-bit RGB/RGBA PNGs with the standard library only and compares their pixels;
# prints "WxH, N lit pixels" or where they first differ. Exit 0 only when equal.
png_equal() {
  python3 - "$1" "$2" <<'EOF'
import struct, sys, zlib

def decode(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat = 8, b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                sys.exit(f"{path}: only 8-bit RGB/RGBA, non-interlaced PNGs are handled")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    bpp = 4 if ctype == 6 else 3
    raw, stride, out, prev = zlib.decompress(idat), w * bpp, bytearray(), bytearray(w * bpp)
    for y in range(h):
        f, row = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):  # undo the row filter (PNG spec, section 9)
            a = row[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: row[i] = (row[i] + a) & 255
            elif f == 2: row[i] = (row[i] + b) & 255
            elif f == 3: row[i] = (row[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += row
        prev = row
    if bpp == 3:  # compare as RGBA
        out = bytearray(b for i in range(0, len(out), 3) for b in out[i:i + 3] + b"\xff")
    return w, h, bytes(out)

(wa, ha, pa), (wb, hb, pb) = decode(sys.argv[1]), decode(sys.argv[2])
if (wa, ha) != (wb, hb):
    sys.exit(f"sizes differ: {wa}x{ha} vs {wb}x{hb}")
if pa != pb:
    i = next(i for i in range(len(pa)) if pa[i] != pb[i]) // 4
    n = sum(pa[j:j + 4] != pb[j:j + 4] for j in range(0, len(pa), 4))
    sys.exit(f"{n} pixels differ, first at ({i % wa},{i // wa}): {tuple(pa[4*i:4*i+4])} vs {tuple(pb[4*i:4*i+4])}")
lit = sum(pa[j:j + 3] != b"\0\0\0" for j in range(0, len(pa), 4))
if lit == 0:
    sys.exit("both images are entirely black: nothing was drawn")
print(f"{wa}x{ha}, {lit} lit pixels")
EOF
}

# same NAME W H [SCENE]: the viewer's screenshot after 3 frames equals tessera-render's image.
same() {
  local name=$1 w=$2 h=$3; shift 3
  local err msg
  if ! err=$(xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" "$@" --width "$w" --height "$h" --frames 3 \
               --screenshot "$tmp/$name-viewer.png" 2>&1); then
    echo "FAIL: $name: tessera-viewer $* exited non-zero: $err"; fail=$((fail + 1)); return
  fi
  if ! "$render" "$@" --width "$w" --height "$h" -o "$tmp/$name-render.png" 2>/dev/null; then
    echo "FAIL: $name: tessera-render $* failed"; fail=$((fail + 1)); return
  fi
  if msg=$(png_equal "$tmp/$name-viewer.png" "$tmp/$name-render.png" 2>&1); then
    echo "ok: $name: viewer screenshot == tessera-render ($msg)"; passed=$((passed + 1))
  else
    echo "FAIL: $name: viewer screenshot != tessera-render: $msg"; fail=$((fail + 1))
  fi
}

# A small glTF made here, so the auto camera (frameScene) and the headlight are always tested:
# an asymmetric pyramid, no normals (generated), no indices, no lights, buffer as a data URI.
python3 - "$tmp/pyramid.gltf" <<'EOF'
import base64, json, struct, sys
apex, base = (0.2, 1.3, 0.1), [(-1, 0, -0.8), (1.2, 0, -1), (0.9, 0, 1), (-1.1, 0, 0.7)]
tris = [(base[i], base[(i + 1) % 4], apex) for i in range(4)] + [(base[0], base[2], base[1]), (base[0], base[3], base[2])]
pos = [v for t in tris for v in t]
blob = b"".join(struct.pack("<3f", *v) for v in pos)
gltf = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteLength": len(blob)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": [min(v[i] for v in pos) for i in range(3)], "max": [max(v[i] for v in pos) for i in range(3)]}]}
json.dump(gltf, open(sys.argv[1], "w"))
EOF

same demo 160 120
# The comparison itself must catch a difference: flat shading is not the viewer's phong.
"$render" --width 160 --height 120 --shading flat -o "$tmp/demo-flat.png" 2>/dev/null
if [ -f "$tmp/demo-viewer.png" ] && ! png_equal "$tmp/demo-viewer.png" "$tmp/demo-flat.png" >/dev/null 2>&1; then
  echo "ok: the comparison tells phong from flat"; passed=$((passed + 1))
else
  echo "FAIL: the comparison did not tell the viewer's phong frame from a flat one"; fail=$((fail + 1))
fi
same pyramid 97 61 "$tmp/pyramid.gltf"
duck=$shared/assets/Duck/glTF-Binary/Duck.glb
if [ -n "$shared" ] && [ -f "$duck" ]; then
  same duck 128 96 "$duck"
else
  echo "skip: duck: no shared assets (${shared:-no SHARED_DIR given})"
fi

# Bad input: a clear message and a non-zero exit, before any window opens.
expect() {  # expect CODE PATTERN ARGS...
  local code=$1 pattern=$2; shift 2
  local err; err=$("$viewer" "$@" 2>&1 >/dev/null); local got=$?
  if [ "$got" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$err"; then
    echo "FAIL: tessera-viewer $* -> exit $got (want $code), stderr: $err"; fail=$((fail + 1))
  else
    echo "ok: tessera-viewer $* -> $code"; passed=$((passed + 1))
  fi
}
expect 2 "unknown option --bogus" --bogus
expect 2 "--width: expected" --width 0
expect 2 "--frames: expected" --frames x
expect 1 "missing.glb" "$tmp/missing.glb" --frames 1

echo "viewer_test: $passed passed, $fail failed"
[ "$fail" -eq 0 ]
