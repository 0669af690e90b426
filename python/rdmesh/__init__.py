"""rdmesh: restricted-Delaunay surface meshing with measured guarantees.

    import rdmesh
    r = rdmesh.mesh(vertices, faces, size=0.01)   # any (n, 3) reals, (m, 3) integers
    r.vertices, r.faces, r.status, r.report["quality"]
    rdmesh.write("out.mesh", r)

Every call runs the C++ library (rdmesh::run_mesh_job) as the command-line tool does; the
report is the tool's `--report` JSON as a dict. See docs/python.md.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Optional

import numpy as np

from . import _rdmesh
from ._rdmesh import (  # noqa: F401  (the public exception hierarchy)
    CriteriaError,
    InternalError,
    InvalidInputError,
    IoError,
    OracleError,
    Progress,
)

__all__ = [
    "mesh", "mesh_file", "implicit", "tet", "verify", "write", "implicit_names",
    "MeshResult", "TetResult", "VerifyResult", "Progress", "InvalidInputError",
    "CriteriaError", "IoError", "OracleError", "InternalError", "TetgenError",
]


class TetgenError(RuntimeError):
    """TetGen failed, changed the boundary, or the surface was not TetGen-ready (the tool's
    exit 9). `report` holds the run's report, with its `tetgen` section."""

    def __init__(self, message: str, report: dict):
        super().__init__(message)
        self.report = report


def implicit_names() -> list:
    """The analytic surfaces `implicit` knows by name."""
    return list(_rdmesh.implicit_names())


class MeshResult:
    """A surface mesh made by rdmesh.

    vertices: float64 (n, 3); faces: int32 (m, 3), counter-clockwise seen from outside;
    patches: int32 (m,) the smooth patch of each face when features were kept, else None;
    curves: the feature curves as lists of vertex ids; status: "converged", "vertex limit
    reached" or "not a closed manifold"; report: the tool's JSON report as a dict.
    The arrays are read-only views of the C++ result (copy them to change them).
    """

    def __init__(self, run):
        self._run = run
        self._report = None

    vertices = property(lambda self: self._run.vertices)
    faces = property(lambda self: self._run.faces)
    patches = property(lambda self: self._run.patches)
    curves = property(lambda self: self._run.curves)
    status = property(lambda self: self._run.status)
    warnings = property(lambda self: list(self._run.warnings))

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def report(self) -> dict:
        if self._report is None:
            self._report = json.loads(self._run.report_json)
        return self._report

    def to_meshio(self):
        """The mesh as a meshio.Mesh (cell data `patch` when features were kept)."""
        import meshio

        cell_data = {} if self.patches is None else {"patch": [np.array(self.patches)]}
        return meshio.Mesh(np.array(self.vertices), [("triangle", np.array(self.faces))],
                           cell_data=cell_data)

    def __iter__(self):  # v, f = rdmesh.mesh(...)
        return iter((self.vertices, self.faces))

    def __repr__(self):
        return (f"MeshResult({self.status}: {len(self.vertices)} vertices, "
                f"{len(self.faces)} faces)")


class TetResult:
    """A tetrahedral mesh by TetGen of an rdmesh surface.

    vertices: float64 (n, 3); tetrahedra: int32 (t, 4); regions: int32 (t,) region number
    (1, 2, ...); boundary_faces: int32 (b, 3), boundary_markers: int32 (b,) (component + 1,
    or patch + 1 with features); surface: the MeshResult TetGen filled; report: with the
    `tetgen_ready` and `tetgen` sections.
    """

    def __init__(self, run):
        self._run = run
        self.surface = MeshResult(run)

    vertices = property(lambda self: self._run.tet_vertices)
    tetrahedra = property(lambda self: self._run.tetrahedra)
    regions = property(lambda self: self._run.tet_regions)
    boundary_faces = property(lambda self: self._run.boundary_faces)
    boundary_markers = property(lambda self: self._run.boundary_markers)
    report = property(lambda self: self.surface.report)
    status = property(lambda self: self.surface.status)

    def to_meshio(self):
        """The tetrahedra as a meshio.Mesh, cell data `region`."""
        import meshio

        return meshio.Mesh(np.array(self.vertices), [("tetra", np.array(self.tetrahedra))],
                           cell_data={"region": [np.array(self.regions)]})

    def __repr__(self):
        return f"TetResult({len(self.vertices)} vertices, {len(self.tetrahedra)} tetrahedra)"


class VerifyResult:
    """The verdicts of `verify`: passed, failed (names), checks ({name: {...}}), report."""

    def __init__(self, report: dict):
        self.report = report
        self.passed = bool(report["passed"])
        self.failed = list(report["failed"])
        self.checks = report["checks"]

    def __bool__(self):
        return self.passed

    def __repr__(self):
        return "VerifyResult(passed)" if self.passed else f"VerifyResult(failed: {self.failed})"


def _arrays(surface, faces=None):
    """(vertices, faces) from arrays, a meshio.Mesh, a MeshResult or a (v, f) pair. Arrays
    are passed as they are (any dtype and order: the C++ side reads their strides)."""
    if faces is not None:
        return np.asarray(surface), np.asarray(faces)
    if isinstance(surface, (MeshResult, TetResult)):
        surface = surface if isinstance(surface, MeshResult) else surface.surface
        return surface.vertices, surface.faces
    if hasattr(surface, "points") and hasattr(surface, "cells"):  # meshio.Mesh
        triangles = [c.data for c in surface.cells if c.type == "triangle"]
        others = sorted({c.type for c in surface.cells if c.type != "triangle"})
        if others or not triangles:
            raise InvalidInputError(
                "a meshio mesh to mesh needs triangle cells only, not "
                + (", ".join(others) if others else "none"))
        return np.asarray(surface.points), np.concatenate([np.asarray(t) for t in triangles])
    if isinstance(surface, (tuple, list)) and len(surface) == 2:
        return np.asarray(surface[0]), np.asarray(surface[1])
    raise TypeError("expected vertices and faces, a (vertices, faces) pair, a meshio.Mesh or "
                    "a MeshResult")


def _job(size, relative, angle, distance, features, feature_file, solid, threads, seed,
         max_vertices, force, lfs=None, min_size=None, gradation=None, hausdorff=None,
         size_field=None):
    a = _rdmesh.Job()
    a.lfs = None if lfs is None else float(lfs)
    a.hausdorff = None if hausdorff is None else float(hausdorff)
    a.size_field = "" if size_field is None else os.fspath(size_field)
    a.min_size = None if min_size is None else float(min_size)
    a.gradation = None if gradation is None else float(gradation)
    a.size = None if size is None else float(size)
    a.relative = bool(relative)
    a.angle_deg = float(angle)
    a.distance = None if distance is None else float(distance)
    a.features_angle_deg = None if features is None or features is False else float(features)
    if feature_file is not None and a.features_angle_deg is None:
        raise InvalidInputError("a feature file needs features on (it cannot go with no "
                                "features)")
    a.feature_file = "" if feature_file is None else os.fspath(feature_file)
    a.solid = bool(solid)
    if int(threads) < 0:
        raise CriteriaError("threads must be >= 0 (0 = all cores)")
    a.threads = int(threads)
    a.seed = int(seed)
    if max_vertices is not None and int(max_vertices) <= 0:
        raise CriteriaError("max_vertices must be positive")
    a.max_vertices = None if max_vertices is None else int(max_vertices)
    a.force = bool(force)
    return a


def _finish(run, tetgen):
    if run.cancelled:  # a cancel not from Ctrl-C (the C++ side raises that one)
        raise KeyboardInterrupt
    if tetgen is None:
        return MeshResult(run)
    if not run.has_tets or run.tet_error:
        raise TetgenError(run.tet_error, json.loads(run.report_json))
    return TetResult(run)


_DOC_OPTIONS = """
    size: ε, the largest surface Delaunay ball radius; a fraction of the bounding-box
        diagonal when `relative` (the default), else a length. None: 0.01 of the diagonal.
    angle: α, the smallest facet angle in degrees, 0-30 (0 = off; above 30 needs force).
    distance: δ, the largest circumcentre-to-ball-centre distance (relative like size).
    features: keep the input's sharp edges (normals more than this many degrees apart),
        border and non-manifold edges as feature curves (default 60); None: mesh the input
        as one smooth closed surface (the tool's --no-features).
    feature_file: more feature polylines (CGAL's format), each point on the input.
    solid: mesh the boundary of the solid the input encloses (for overlapping input).
    threads: threads for the parallel phases, 0 = all; the output does not depend on it.
    seed: seed of the initial sample (same seed, same output).
    max_vertices: vertex budget (None: the tool's default); reaching it is a status.
    verify: check the result as `rdmesh verify` does; the verdict is report["verify"].
    progress: called from the calling thread about every 0.1 s with a Progress.
    lfs: F, a size graded by the local feature size: every ball's radius <= F x lfs at its
        centre, lfs estimated from the input (the tool's --lfs; mesh inputs only); size is
        then the upper bound (None: 0.01 of the diagonal). Suggested 0.3-0.5.
    size_field: a file of sizes at the input's vertices (Medit .sol, or one number a line),
        interpolated on its triangles (the tool's --size-field); size is then its upper bound.
    min_size: the lower bound of the size field (relative like size; None: none, with lfs
        1/20 of the upper).
    gradation: G, sizes grow by at most G per unit length along the input's edges.
    hausdorff: H, refine until the two-sided Hausdorff distance between the output and the
        input is at most H (relative like size), measured on the output (report["hausdorff"]
        gives the bracket); size is then the largest ball (None: 0.03 of the diagonal).
        Not met within the budget: the status says so (report["hausdorff"]["met"]).
    Raises InvalidInputError / CriteriaError (ValueError), IoError (OSError), and
    KeyboardInterrupt on Ctrl-C (the run stops).
"""


def mesh(vertices, faces=None, size: Optional[float] = None, relative: bool = True,
         angle: float = 30.0, distance: Optional[float] = None, solid: bool = False,
         threads: int = 0, seed: int = 0, max_vertices: Optional[int] = None,
         verify: bool = False, progress: Optional[Callable[[Progress], Any]] = None,
         features: Optional[float] = 60.0, feature_file=None, force: bool = False,
         lfs: Optional[float] = None, min_size: Optional[float] = None,
         gradation: Optional[float] = None, hausdorff: Optional[float] = None,
         size_field=None
         ) -> MeshResult:
    """Mesh a triangle mesh given in memory: `vertices` (n, 3) reals and `faces` (m, 3)
    integers (any array-like, any dtype, C or Fortran order), or a meshio.Mesh, a
    (vertices, faces) pair or a MeshResult as the one argument.
    """
    v, f = _arrays(vertices, faces)
    args = _job(size, relative, angle, distance, features, feature_file, solid, threads,
                seed, max_vertices, force, lfs, min_size, gradation, hausdorff, size_field)
    return _finish(_rdmesh.mesh_arrays(v, f, args, bool(verify), None, progress), None)


def mesh_file(path, size: Optional[float] = None, relative: bool = True, angle: float = 30.0,
              distance: Optional[float] = None, solid: bool = False, threads: int = 0,
              seed: int = 0, max_vertices: Optional[int] = None, verify: bool = False,
              progress: Optional[Callable[[Progress], Any]] = None,
              features: Optional[float] = 60.0, feature_file=None, force: bool = False,
              lfs: Optional[float] = None, min_size: Optional[float] = None,
              gradation: Optional[float] = None, hausdorff: Optional[float] = None,
              size_field=None
              ) -> MeshResult:
    """Mesh a triangle mesh file (.off .obj .ply .stl), as `rdmesh mesh PATH` does."""
    args = _job(size, relative, angle, distance, features, feature_file, solid, threads,
                seed, max_vertices, force, lfs, min_size, gradation, hausdorff, size_field)
    return _finish(_rdmesh.mesh_source(os.fspath(path), "", args, bool(verify), None,
                                       progress), None)


def implicit(name: str = "torus", size: Optional[float] = None, relative: bool = True,
             angle: float = 30.0, distance: Optional[float] = None, threads: int = 0,
             seed: int = 0, max_vertices: Optional[int] = None, verify: bool = False,
             progress: Optional[Callable[[Progress], Any]] = None, force: bool = False,
             hausdorff: Optional[float] = None
             ) -> MeshResult:
    """Mesh an analytic surface by name (implicit_names(): torus, sphere, ellipsoid,
    two-spheres), as `rdmesh mesh --implicit NAME` does."""
    args = _job(size, relative, angle, distance, 60.0, None, False, threads, seed,
                max_vertices, force, hausdorff=hausdorff)
    return _finish(_rdmesh.mesh_source("", str(name), args, bool(verify), None, progress),
                   None)


def tet(vertices, faces=None, switches: str = "q1.414", size: Optional[float] = None,
        relative: bool = True, angle: float = 30.0, distance: Optional[float] = None,
        solid: bool = False, threads: int = 0, seed: int = 0,
        max_vertices: Optional[int] = None,
        progress: Optional[Callable[[Progress], Any]] = None,
        features: Optional[float] = 60.0, feature_file=None, force: bool = False,
        lfs: Optional[float] = None, min_size: Optional[float] = None,
        gradation: Optional[float] = None, hausdorff: Optional[float] = None,
        size_field=None
        ) -> TetResult:
    """Mesh the surface, then fill the solid it bounds with tetrahedra by TetGen (switches
    pY + `switches` + Q), as `rdmesh tet` does. `vertices` may also be a path (str or
    os.PathLike). Raises TetgenError when TetGen fails or the surface is not TetGen-ready.
    """
    args = _job(size, relative, angle, distance, features, feature_file, solid, threads,
                seed, max_vertices, force, lfs, min_size, gradation, hausdorff, size_field)
    if faces is None and isinstance(vertices, (str, os.PathLike)):
        run = _rdmesh.mesh_source(os.fspath(vertices), "", args, False, str(switches), progress)
    else:
        v, f = _arrays(vertices, faces)
        run = _rdmesh.mesh_arrays(v, f, args, False, str(switches), progress)
    return _finish(run, switches)


for _f in (mesh, mesh_file, implicit, tet):
    _f.__doc__ += _DOC_OPTIONS


def verify(surface, mesh, size: Optional[float] = None, relative: bool = True,
           angle: float = 30.0, features: Optional[float] = None, feature_file=None,
           solid: bool = False, hausdorff: bool = True, max_hausdorff: Optional[float] = None,
           threads: int = 0, lfs: Optional[float] = None, min_size: Optional[float] = None,
           gradation: Optional[float] = None, size_field=None,
           hausdorff_target: Optional[float] = None) -> VerifyResult:
    """Check `mesh` against the surface it should represent, as `rdmesh verify` does,
    trusting nothing else: closed oriented manifold, no self-intersection, angles, empty
    surface Delaunay balls of radius <= size, completeness, vertices on the surface,
    topology, Hausdorff distance (reported; a failure only above max_hausdorff).

    surface: a file path, an analytic surface as "implicit:NAME", or a mesh (arrays pair,
    meshio.Mesh, MeshResult); mesh: a (vertices, faces) pair, meshio.Mesh or MeshResult.
    features: the piecewise checks of `mesh --features DEG` (None: the smooth ones).
    lfs, min_size, gradation: check every ball against F x the local feature size at its
    centre, estimated afresh from the surface as `mesh(..., lfs=F)` does (give the same
    size, min_size, gradation, relative and features).
    size_field: check every ball against the size field of this file at its centre (as
    `mesh(..., size_field=...)`, with the same size, min_size and gradation).
    hausdorff_target: check a mesh made with `mesh(..., hausdorff=H)`: fails above H, and
    size defaults to that run's (0.03 of the diagonal), as `rdmesh verify --hausdorff H`.
    """
    if hausdorff_target is not None:
        if max_hausdorff is not None and float(max_hausdorff) != float(hausdorff_target):
            raise CriteriaError("give max_hausdorff or hausdorff_target, not two different "
                                "values")
        max_hausdorff = hausdorff_target
    # As `rdmesh verify`: the surface is prepared as the mesher's default (features on,
    # so an open one is taken), and `features` picks the piecewise certificate.
    piecewise = features is not None and features is not False
    if feature_file is not None and not piecewise:
        raise InvalidInputError("feature_file needs features=DEG (the piecewise checks)")
    args = _job(size, relative, angle, None, features if piecewise else 60.0, feature_file,
                solid, threads, 0, None, False, lfs, min_size, gradation, hausdorff_target,
                size_field)
    path, name, sv, sf = "", "", None, None
    if isinstance(surface, (str, os.PathLike)):
        text = os.fspath(surface)
        if text.startswith("implicit:"):
            name = text[len("implicit:"):]
            if name not in implicit_names():
                raise InvalidInputError(f"unknown analytic surface '{name}' (choose "
                                        + ", ".join(implicit_names()) + ")")
        else:
            path = text
    else:
        sv, sf = _arrays(surface)
    if piecewise and not (path or sv is not None):
        raise InvalidInputError("features need a mesh surface (an analytic surface has none)")
    if piecewise and solid:
        raise InvalidInputError("features cannot go with solid (features are kept on the "
                                "input's own surface)")
    mv, mf = _arrays(mesh)
    report = json.loads(_rdmesh.verify(sv, sf, path, name, mv, mf, args, piecewise, bool(hausdorff),
                                       None if max_hausdorff is None else float(max_hausdorff)))
    return VerifyResult(report)


def write(path, result, faces=None) -> None:
    """Write a result by the extension of `path`: a surface (MeshResult, meshio.Mesh or
    vertices and faces) to .off .obj .ply .stl, or .poly .smesh .mesh .vtp .msh with its
    patches and curves; a TetResult to .mesh .vtu .node .ele. Written through a temporary
    file and a rename, as the tool writes."""
    path = os.fspath(path)
    if isinstance(result, TetResult):
        _rdmesh.write_tets(path, result._run)
    elif isinstance(result, MeshResult) and faces is None:
        _rdmesh.write_run(path, result._run)
    else:
        patches = None
        if faces is None and hasattr(result, "cell_data") and "patch" in result.cell_data:
            patches = np.concatenate([np.asarray(p) for p in result.cell_data["patch"]])
        v, f = _arrays(result, faces)
        _rdmesh.write_arrays(path, v, f, patches)
