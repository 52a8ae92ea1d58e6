#!/usr/bin/env bash
# Installs the Debian 12 packages tessera needs to build, test and benchmark. Usage:
#   tools/install-deps.sh [clang] [peer] [viewer]
# Idempotent:
# when everything is present it only checks (no apt-get update). Run as root (or with sudo).
set -euo pipefail
packages=(g++ cmake make pkg-config
          libhwy-dev libglm-dev libtbb-dev libtinygltf-dev libstb-dev nlohmann-json3-dev
          libbenchmark-dev libgtest-dev
          python3)  # tests: cli_test checks --stats JSON with python3's json module
# Extras: `clang` for CI's second compiler, `peer` for the llvmpipe comparisons, `viewer` for
# tessera-viewer (SDL2) and its headless check (tools/ci-viewer.sh: Xvfb).
for extra in "$@"; do
  case "$extra" in
    clang) packages+=(clang) ;;
    peer) packages+=(python3 libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri) ;;
    viewer) packages+=(libsdl2-dev xvfb xauth) ;;
    *) echo "install-deps: unknown extra '$extra' (clang, peer, viewer)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep "install ok installed" >/dev/null || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
