#!/usr/bin/env bash
# Installs the dependencies, builds rdmesh with its tests (Release) and runs every test with
# ctest; then builds the same suite with AddressSanitizer and UndefinedBehaviorSanitizer
# (RelWithDebInfo, build-asan/) and runs it again, leak detection on, any report fatal.
#
# The sanitized pass leaves out the two parametrised real-mesh suites (MeshReal: 23
# certification runs at 2%, 1% and 0.5% of the diagonal; TetgenShared: 11 TetGen hand-offs),
# which take about twenty times longer under the sanitizers than in Release (cheese alone
# over four minutes) and would put CI past its limit; the engine code they run is run
# sanitized by the e2e, CLI and property tests on smaller inputs. `--sanitizers-full` runs
# them too; `--no-sanitizers` skips the sanitized pass. Other arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=partial
args=()
for a in "$@"; do
  case "$a" in
    --no-sanitizers) sanitize=none ;;
    --sanitizers-full) sanitize=full ;;
    --sanitizers) sanitize=partial ;;
    *) args+=("$a") ;;
  esac
done
jobs="$(nproc)"
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRDMESH_BUILD_TESTS=ON -DRDMESH_BUILD_BENCHMARKS=ON
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" ${args[@]+"${args[@]}"}
if [ "$sanitize" != none ]; then
  echo "== the tests again under AddressSanitizer and UndefinedBehaviorSanitizer"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRDMESH_SANITIZE=ON \
    -DRDMESH_BUILD_TESTS=ON -DRDMESH_BUILD_BENCHMARKS=OFF
  cmake --build build-asan -j"$jobs"
  exclude=()
  if [ "$sanitize" = partial ]; then exclude=(-E 'MeshReal|TetgenShared'); fi
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" ${exclude[@]+"${exclude[@]}"} \
      ${args[@]+"${args[@]}"}
fi
