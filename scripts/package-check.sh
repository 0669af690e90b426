#!/usr/bin/env bash
# The C++ package check: installs a build (`cmake --install`) into a temporary prefix,
# checks that every public header, library, the tool and the CMake package are there and
# that no installed header includes one that is not installed, moves the prefix (the
# package must not remember where it was installed), then configures, builds and runs
# tests/package_consumer against it with CMAKE_PREFIX_PATH, as a user's project would:
# find_package(rdmesh CONFIG REQUIRED), rdmesh::rdmesh, a sphere and a box meshed and
# checked. Any failure exits non-zero. About 5 seconds on 2 cores.
#
# Usage: scripts/package-check.sh [--build DIR]   (a build without RDMESH_SANITIZE)
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift ;;
    *) echo "package-check: unknown argument '$1'" >&2; exit 1 ;;
  esac
  shift
done
fail() { echo "package-check: $*" >&2; exit 1; }
[ -f "$build/CMakeCache.txt" ] || fail "$build is not a configured build"
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
[ "$(cache RDMESH_SANITIZE)" != ON ] || fail "$build is sanitized; its libraries need -fsanitize to link"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
start=$SECONDS

cmake --install "$build" --prefix "$tmp/staged" > "$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install failed"; }
mv "$tmp/staged" "$tmp/prefix"
prefix="$tmp/prefix"

missing=()
for h in include/rdmesh/*.h; do [ -f "$prefix/$h" ] || missing+=("$h"); done
for lib in core oracle_common oracle_embree oracle_aabb oracle_solid oracle_implicit verify \
           tetgen pipeline; do
  [ -f "$prefix/lib/librdmesh_$lib.a" ] || missing+=("lib/librdmesh_$lib.a")
done
for f in bin/rdmesh lib/cmake/rdmesh/rdmeshConfig.cmake lib/cmake/rdmesh/rdmeshConfigVersion.cmake \
         lib/cmake/rdmesh/rdmeshTargets.cmake; do
  [ -e "$prefix/$f" ] || missing+=("$f")
done
[ ${#missing[@]} -eq 0 ] || fail "not installed: ${missing[*]}"
# Quoted includes of installed headers name installed headers only (no src/ header leaks).
leaks="$(cd "$prefix/include" &&
  grep -Hn '^#include "' rdmesh/*.h | while IFS= read -r line; do
    inc="${line#*#include \"}"; inc="${inc%%\"*}"
    [ -f "$inc" ] || echo "$line"
  done)"
[ -z "$leaks" ] || fail "installed headers include headers that are not installed:
$leaks"
"$prefix/bin/rdmesh" --version > /dev/null || fail "the installed tool does not run"

# The consumer with the build's compiler (and its launcher, ccache when used).
consumer_args=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix"
               -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_CXX_COMPILER="$(cache CMAKE_CXX_COMPILER)")
launcher="$(cache CMAKE_CXX_COMPILER_LAUNCHER)"
[ -z "$launcher" ] || consumer_args+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")
cmake -S tests/package_consumer -B "$tmp/consumer" "${consumer_args[@]}" > "$tmp/configure.log" 2>&1 ||
  { cat "$tmp/configure.log" >&2; fail "the consumer does not configure against the package"; }
found="$(sed -n 's/^rdmesh_DIR:PATH=//p' "$tmp/consumer/CMakeCache.txt")"
[ "$found" = "$prefix/lib/cmake/rdmesh" ] || fail "the consumer found rdmesh at '$found', not in $prefix"
cmake --build "$tmp/consumer" -j"$(nproc)" > "$tmp/build.log" 2>&1 ||
  { cat "$tmp/build.log" >&2; fail "the consumer does not build against the package"; }
"$tmp/consumer/rdmesh_package_consumer" || fail "the consumer's checks failed"
echo "package-check: installed, found, built against and run in $((SECONDS - start)) s"
