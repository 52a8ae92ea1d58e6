#!/usr/bin/env bash
# Renders scenes with the llvmpipe peer (../shared/peer) and with tessera under the peer's
# conventions (forced samplers, no culling, linear colour, auto camera, light at the eye)
# and prints the PSNR between the two images per scene.
#
#   tools/compare-peer.sh [build-dir] [out-dir] [extra tessera-render flags...]
# Needs the peer's packages (tools/install-deps.sh peer). Skips with a message without it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=${2:-/tmp/tessera-peer-compare}
shift $(( $# > 2 ? 2 : $# )) || true
shared=${TESSERA_SHARED_DIR:-$root/../shared}
if [ ! -d "$shared/peer" ]; then echo "compare-peer: no peer at $shared/peer, skipping"; exit 0; fi
peer_build=${PEER_BUILD:-/tmp/tessera-peer-build}
if [ ! -x "$peer_build/build/peer_llvmpipe" ]; then
  rm -rf "$peer_build" && cp -r "$shared/peer" "$peer_build" && chmod -R u+w "$peer_build"
  make -C "$peer_build" -j2 >/dev/null
fi
mkdir -p "$out"
a="$shared/assets"
scenes=(
  "Duck=$a/Duck/glTF-Binary/Duck.glb"
  "DamagedHelmet=$a/DamagedHelmet/glTF-Binary/DamagedHelmet.glb"
  "BoxTextured=$a/BoxTextured/glTF-Binary/BoxTextured.glb"
  "TextureCoordinateTest=$a/TextureCoordinateTest/glTF/TextureCoordinateTest.gltf"
  "TextureSettingsTest=$a/TextureSettingsTest/glTF/TextureSettingsTest.gltf"
  "Avocado=$a/Avocado/glTF/Avocado.gltf"
  "sphere64=--sphere 64"
  "grid100=--grid 100"
)
printf '%-24s %10s %14s %10s\n' scene psnr_db max_abs_diff frac_over2
for entry in "${scenes[@]}"; do
  name=${entry%%=*}
  src=${entry#*=}
  # shellcheck disable=SC2086
  "$peer_build/build/peer_llvmpipe" $src --frames 1 --warmup 0 --out "$out/$name-llvmpipe.png" >/dev/null
  # shellcheck disable=SC2086
  "$build/samples/tessera-render" $src --samplers forced --cull none --linear "$@" -o "$out/$name-tessera.png"
  json=$("$peer_build/build/peer_imgdiff" "$out/$name-llvmpipe.png" "$out/$name-tessera.png" --tolerance 2 --diff-out "$out/$name-diff.png")
  psnr=$(echo "$json" | sed -n 's/.*"psnr_db":\([^,]*\).*/\1/p')
  maxd=$(echo "$json" | sed -n 's/.*"max_abs_diff":\([^,]*\).*/\1/p')
  frac=$(echo "$json" | sed -n 's/.*"fraction_over_tolerance":\([^,}]*\).*/\1/p')
  printf '%-24s %10s %14s %10s\n' "$name" "$psnr" "$maxd" "$frac"
done
