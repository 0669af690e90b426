"""The Python call's overhead over the C++ call it wraps, on a 1M-triangle input.

Input: a torus (radii 1 and 0.4) sampled on a 1000 × 500 grid, 500,000 vertices and
1,000,000 triangles, float64 vertices and int64 faces (numpy's defaults, so the faces are
converted to the library's 32-bit ids on the way in). Each repetition times, in one process:

- python_s: `rdmesh.mesh(v, f, ...)` plus copying its vertices and faces out into new numpy
  arrays (np.array) and reading the report dict: what a caller pays from arrays to arrays;
- library_s: the same call's `rdmesh::run_mesh_job` alone, timed in C++ around it (the
  C++ caller's call, with its TriangleMesh already built).

overhead = python_s − library_s: reading the arrays into a TriangleMesh, the worker thread,
the JSON report, the outputs. Run from any folder with the module installed:

    /usr/bin/python3 benchmarks/python_overhead.py --json benchmarks/results/python_overhead.json
"""

import argparse
import json
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import rdmesh


def torus_grid(nu=1000, nv=500, major=1.0, minor=0.4):
    u = np.linspace(0, 2 * np.pi, nu, endpoint=False)
    w = np.linspace(0, 2 * np.pi, nv, endpoint=False)
    uu, ww = np.meshgrid(u, w, indexing="ij")
    r = major + minor * np.cos(ww)
    v = np.stack([r * np.cos(uu), r * np.sin(uu), minor * np.sin(ww)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    f = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                        np.stack([a, c, d], -1).reshape(-1, 3)])
    return v, f.astype(np.int64)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", type=float, default=0.01, help="relative size (default 0.01)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    v, f = torus_grid()
    runs = []
    for k in range(args.repeat):
        t = time.perf_counter()
        r = rdmesh.mesh(v, f, size=args.size, threads=args.threads)
        vertices, faces, report = np.array(r.vertices), np.array(r.faces), r.report
        python_s = time.perf_counter() - t
        library_s = r._run.library_s
        runs.append({"python_s": python_s, "library_s": library_s,
                     "overhead_s": python_s - library_s,
                     "overhead_percent": 100 * (python_s - library_s) / library_s,
                     "output_vertices": len(vertices), "output_faces": len(faces),
                     "status": report["status"]})
        print(f"run {k + 1}: python {python_s:.3f} s, library {library_s:.3f} s, overhead "
              f"{python_s - library_s:.3f} s ({runs[-1]['overhead_percent']:.2f}%), "
              f"{len(vertices)} vertices out")
    median = statistics.median(x["overhead_percent"] for x in runs)
    print(f"median overhead {median:.2f}% of the library call")
    if args.json:
        try:
            commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                    text=True, cwd=Path(__file__).parent).stdout.strip()
        except OSError:
            commit = ""
        result = {"benchmark": "python_overhead", "commit": commit,
                  "machine": platform.processor() or platform.machine(),
                  "input": {"vertices": len(v), "triangles": len(f), "vertices_dtype": str(v.dtype),
                            "faces_dtype": str(f.dtype)},
                  "size_relative": args.size, "threads": args.threads, "runs": runs,
                  "median_overhead_percent": median,
                  "median_overhead_s": statistics.median(x["overhead_s"] for x in runs)}
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
