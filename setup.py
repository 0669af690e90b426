"""Builds the extension rdmesh._rdmesh with the project's CMake (target _rdmesh, option
RDMESH_BUILD_PYTHON), for `pip install --no-build-isolation .`; nothing is downloaded.

Environment: RDMESH_PYTHON_BUILD_DIR, the CMake build folder (default build-python/cmake in
the source tree, kept between installs so that a rebuild is incremental);
CMAKE_BUILD_PARALLEL_LEVEL, the compile jobs (default: the cores). ccache is used when it is
on PATH.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("RDMESH_PYTHON_BUILD_DIR", ROOT / "build-python" / "cmake"))
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build_dir),
            "-DCMAKE_BUILD_TYPE=Release",
            "-DRDMESH_BUILD_PYTHON=ON", "-DRDMESH_BUILD_TESTS=OFF",
            "-DRDMESH_BUILD_BENCHMARKS=OFF",
            # The interpreter running pip, never the first python3 on PATH.
            f"-DPython_EXECUTABLE={sys.executable}",
        ]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "_rdmesh", "-j", jobs],
                       check=True)
        built = next((build_dir / "python").glob("_rdmesh*.so"))
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


# egg_info writes there (the folder is gitignored, as build-* is).
(ROOT / "build-python").mkdir(exist_ok=True)

setup(
    ext_modules=[Extension("rdmesh._rdmesh", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # setuptools' own build folder, away from the C++ build/ that scripts/test.sh makes.
    options={"build": {"build_base": "build-python/setuptools"},
             "egg_info": {"egg_base": "build-python"}},
)
