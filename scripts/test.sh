#!/usr/bin/env bash
# Installs the dependencies, builds rdmesh with its tests (Release) and runs every test with
# ctest; then builds the same suite with AddressSanitizer and UndefinedBehaviorSanitizer
# (RelWithDebInfo, build-asan/) and runs it again, leak detection on, any report fatal.
# Between the two, the Release build's outputs are checked against the committed hashes
# (scripts/output-hashes.sh, about a minute), and the Release build is installed into a
# temporary prefix and used by tests/package_consumer (scripts/package-check.sh, seconds),
# and the Python module is installed into a temporary venv and tested with pytest
# (scripts/python-check.sh: its position-independent build, build-python/, 4 minutes
# from nothing on 2 cores; the tests about 10 seconds).
#
# Measured on the 2-core machine: the Release suite about 2 minutes, the sanitized one
# about 10 (bones in --solid mode, 283k vertices, the slowest test: about 3 minutes
# sanitized); the whole CI run, with the install and both builds, about 30.
# `--no-sanitizers` skips the sanitized pass. Other arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=yes
args=()
for a in "$@"; do
  case "$a" in
    --no-sanitizers) sanitize=none ;;
    *) args+=("$a") ;;
  esac
done
jobs="$(nproc)"
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRDMESH_BUILD_TESTS=ON -DRDMESH_BUILD_BENCHMARKS=ON
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" ${args[@]+"${args[@]}"}
echo "== the output-hash check (the regression outputs, byte for byte, at one and two threads)"
bash scripts/output-hashes.sh --build build
echo "== the C++ package (installed, found by a consumer project, built against and run)"
bash scripts/package-check.sh --build build
echo "== the Python module (pip install --no-build-isolation into a venv, pytest tests/python)"
CMAKE_BUILD_PARALLEL_LEVEL="$jobs" bash scripts/python-check.sh
if [ "$sanitize" != none ]; then
  echo "== the tests again under AddressSanitizer and UndefinedBehaviorSanitizer"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRDMESH_SANITIZE=ON \
    -DRDMESH_BUILD_TESTS=ON -DRDMESH_BUILD_BENCHMARKS=OFF
  cmake --build build-asan -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" ${args[@]+"${args[@]}"}
fi
