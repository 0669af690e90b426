#!/usr/bin/env bash
# Installs the dependencies, builds rdmesh (Release) and meshes the built-in torus,
# printing the JSON report. Extra arguments go to `rdmesh mesh`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRDMESH_BUILD_TESTS=OFF -DRDMESH_BUILD_BENCHMARKS=OFF
cmake --build build -j"$(nproc)" --target rdmesh
build/rdmesh mesh --size 0.02 --relative -o build/torus.off --report - "$@"
