#!/usr/bin/env bash
# Installs exactly the Debian packages rdmesh builds and tests with (Debian 12).
set -euo pipefail
packages=(
  build-essential cmake
  libcgal-dev libgmp-dev libmpfr-dev   # CGAL 5.5 (header-only) and its number types
  libembree-dev                        # Embree 3: the ray-casting oracle
  libeigen3-dev                        # Eigen 3.4 (CGAL's linear algebra)
  libtbb-dev                           # oneTBB: parallel phases, Embree's BVH build
  libcli11-dev nlohmann-json3-dev      # command line and JSON report
  libfast-float-dev                    # fast_float (header-only): the mesh readers' numbers
  libtet1.5-dev                        # TetGen 1.5 library: rdmesh tet
  tetgen                               # TetGen executable: the tests feed it rdmesh's surfaces
  libgtest-dev librapidcheck-dev       # tests
  libbenchmark-dev                     # benchmarks
  python3-dev pybind11-dev python3-pybind11  # the Python module (python/, setup.py)
  python3-venv python3-pip python3-setuptools python3-wheel  # pip install --no-build-isolation
  python3-numpy python3-pytest python3-hypothesis python3-meshio  # its API and tests
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
