#!/usr/bin/env bash
# Packaging check: installs tessera from a build directory into a temporary prefix, then
# builds samples/embed out of tree against it — with CMake (find_package: shared and static)
# and with pkg-config (the Makefile; and libtessera.a with --static) — runs all eight
# programs and checks that their PNGs exist and are byte-identical (C and C++ draw the same
# scene). Also compiles every installed header on its own (C++17; tessera.h, export.h: C11).
#
#   tools/ci-embed.sh BUILD_DIR        (a configured tessera build; its libraries are built here)
set -euo pipefail  # (so no `| grep -q` below: its early exit would SIGPIPE ldd)

build=${1:?usage: tools/ci-embed.sh BUILD_DIR}
build=$(cd "$build" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/tessera-ci-embed.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
jobs=${CI_EMBED_JOBS:-2}

step() { printf '\n== %s\n' "$*"; }
fail() { printf 'ci-embed: FAIL: %s\n' "$*" >&2; exit 1; }

step "build and install tessera into $prefix"
cmake --build "$build" --target tessera_shared tessera_static -j"$jobs" >/dev/null
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
pcfile=$(find "$prefix" -name tessera.pc | head -n 1)
[ -n "$pcfile" ] || fail "tessera.pc was not installed"
libdir=$(cd "$(dirname "$pcfile")/.." && pwd)
for f in "$libdir/libtessera.a" "$libdir/libtessera.so" "$libdir/cmake/tessera/tesseraConfig.cmake" \
         "$libdir/cmake/tessera/tesseraConfigVersion.cmake" "$prefix/include/tessera/tessera.h" \
         "$prefix/include/tessera/renderer.h"; do
  [ -e "$f" ] || fail "$f was not installed"
done
echo "installed: $(cd "$prefix" && find . -type f -o -type l | sort | tr '\n' ' ')"

step "every installed header compiles on its own"
for h in "$prefix"/include/tessera/*.h; do
  name=$(basename "$h")
  printf '#include <tessera/%s>\n' "$name" >"$work/h.cpp"
  c++ -std=c++17 -Wall -Wextra -Werror -fsyntax-only -I"$prefix/include" "$work/h.cpp" ||
    fail "$name does not compile alone as C++17"
done
for name in tessera.h export.h; do
  printf '#include <tessera/%s>\ntypedef int not_empty;\n' "$name" >"$work/h.c"
  cc -std=c11 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -I"$prefix/include" "$work/h.c" ||
    fail "$name does not compile alone as C11"
done
echo "ok"

step "CMake consumer: find_package(tessera) -> tessera::tessera (libtessera.so)"
cmake -S "$src/samples/embed" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/cmake" -j"$jobs" >/dev/null
ldd "$work/cmake/tessera-embed-c" | grep "$libdir/libtessera.so" >/dev/null ||
  fail "tessera-embed-c does not load libtessera.so from the prefix"

step "CMake consumer: tessera::tessera_static (libtessera.a)"
cmake -S "$src/samples/embed" -B "$work/cmake-static" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
      -DEMBED_STATIC=ON >/dev/null
cmake --build "$work/cmake-static" -j"$jobs" >/dev/null
if ldd "$work/cmake-static/tessera-embed-c" | grep libtessera >/dev/null; then
  fail "the static build still loads libtessera.so"
fi

step "pkg-config consumer: $(PKG_CONFIG_PATH=$(dirname "$pcfile") pkg-config --cflags --libs tessera)"
mkdir -p "$work/pkg"
PKG_CONFIG_PATH=$(dirname "$pcfile") make -s -C "$work/pkg" -f "$src/samples/embed/Makefile"

step "pkg-config consumer, static: libtessera.a + \$(pkg-config --static --libs tessera)"
mkdir -p "$work/pkg-static"
static_libs=$(PKG_CONFIG_PATH=$(dirname "$pcfile") pkg-config --static --libs tessera)
static_libs=${static_libs/-ltessera/$libdir/libtessera.a}
cflags=$(PKG_CONFIG_PATH=$(dirname "$pcfile") pkg-config --cflags tessera)
# shellcheck disable=SC2086
cc -std=c11 -O2 $cflags "$src/samples/embed/embed.c" -o "$work/pkg-static/tessera-embed-c" $static_libs
# shellcheck disable=SC2086
c++ -std=c++17 -O2 $cflags "$src/samples/embed/embed.cpp" -o "$work/pkg-static/tessera-embed-cpp" $static_libs
if ldd "$work/pkg-static/tessera-embed-c" | grep libtessera >/dev/null; then
  fail "the static pkg-config build still loads libtessera.so"
fi

step "run all eight and compare their images"
pngs=()
for dir in cmake cmake-static pkg pkg-static; do
  for prog in tessera-embed-cpp tessera-embed-c; do
    out=$work/$dir-$prog.png
    "$work/$dir/$prog" "$out"
    [ -s "$out" ] || fail "$dir/$prog wrote no PNG"
    pngs+=("$out")
  done
done
for p in "${pngs[@]}"; do
  cmp -s "${pngs[0]}" "$p" || fail "$(basename "$p") differs from $(basename "${pngs[0]}")"
done
echo "ci-embed: ok — ${#pngs[@]} identical PNGs ($(stat -c %s "${pngs[0]}") bytes each)"
