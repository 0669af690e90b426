"""The API: inputs of every kind give the C++ result; outputs, report, writers, verify, tet."""

import json
import os

import numpy as np
import pytest

import rdmesh
from conftest import (cube, edges_used_twice_once_each_way, enclosed_volume, euler_characteristic,
                      icosphere, min_angle_deg)


def test_mesh_sphere_is_a_certified_sphere(sphere):
    v, f = sphere
    r = rdmesh.mesh(v, f, size=0.05)
    assert r.status == "converged" and r.converged
    assert r.vertices.dtype == np.float64 and r.vertices.shape[1] == 3
    assert r.faces.dtype in (np.int32, np.int64) and r.faces.shape[1] == 3
    assert 0 <= r.faces.min() and r.faces.max() < len(r.vertices)
    assert edges_used_twice_once_each_way(r.faces)
    assert euler_characteristic(r.faces) == 2
    assert min_angle_deg(r.vertices, r.faces) >= 30 - 1e-6
    # Every vertex on the input (inside the unit sphere, near it).
    radii = np.linalg.norm(r.vertices, axis=1)
    assert radii.max() <= 1 + 1e-9 and radii.min() > 0.97
    assert enclosed_volume(r.vertices, r.faces) > 0
    rep = r.report
    assert rep["status"] == "converged"
    assert rep["output"]["vertices"] == len(r.vertices)
    assert rep["output"]["facets"] == len(r.faces)
    assert rep["input"]["source"] == "memory"
    assert rep["guarantees"]["facet_angle"]["holds"]
    assert rep["criteria"]["facet_size"] == pytest.approx(0.05 * rep["input"]["bbox_diagonal"])
    assert r.patches is None  # a smooth input has no feature


def test_outputs_are_read_only_views(sphere):
    r = rdmesh.mesh(*sphere, size=0.1)
    with pytest.raises(ValueError):
        r.vertices[0, 0] = 5.0
    v, f = r  # unpacks like a pair
    assert v is not None and f.shape == r.faces.shape


@pytest.mark.parametrize("convert", [
    lambda v, f: (np.asfortranarray(v), np.asfortranarray(f)),
    lambda v, f: (v.tolist(), f.tolist()),
    lambda v, f: (v, f.astype(np.int16)),
    lambda v, f: (v, f.astype(np.uint64)),
    lambda v, f: (v, f.astype(np.uint8) if f.max() < 256 else f.astype(np.uint32)),
    lambda v, f: (v.astype(">f8"), f.astype(">i4")),
    lambda v, f: (np.repeat(v, 2, axis=1)[:, ::2], np.repeat(f, 2, axis=0)[::2]),  # strided views
    lambda v, f: (v.T.copy().T, f),
], ids=["fortran", "lists", "int16", "uint64", "small-uints", "big-endian", "strided",
        "transposed"])
def test_any_array_like_gives_the_same_bytes(convert):
    v, f = icosphere(1)
    reference = rdmesh.mesh(v, f, size=0.1)
    r = rdmesh.mesh(*convert(v, f), size=0.1)
    assert np.array_equal(r.vertices, reference.vertices)
    assert np.array_equal(r.faces, reference.faces)


def test_float32_is_read_as_its_values():
    v, f = icosphere(1)
    v32 = v.astype(np.float32)
    a = rdmesh.mesh(v32, f, size=0.1)
    b = rdmesh.mesh(v32.astype(np.float64), f, size=0.1)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_seed_and_threads():
    v, f = icosphere(2)
    one = rdmesh.mesh(v, f, size=0.05, threads=1)
    two = rdmesh.mesh(v, f, size=0.05, threads=2)
    assert np.array_equal(one.vertices, two.vertices)  # no output depends on the threads
    other = rdmesh.mesh(v, f, size=0.05, seed=3)
    assert not (len(other.vertices) == len(one.vertices)
                and np.array_equal(other.vertices, one.vertices))


def test_vertex_budget_is_a_status():
    # The estimate (area / (2.6 size²), 930 here) is below the budget, the run is not (1586).
    r = rdmesh.implicit("torus", size=0.02, max_vertices=1000)
    assert r.status == "vertex limit reached" and not r.converged
    assert len(r.vertices) <= 1100
    with pytest.raises(rdmesh.CriteriaError, match="budget"):
        rdmesh.implicit("torus", size=0.02, max_vertices=500)


def test_implicit_surfaces():
    assert set(rdmesh.implicit_names()) >= {"torus", "sphere", "ellipsoid", "two-spheres"}
    torus = rdmesh.implicit("torus", size=0.03)
    assert torus.converged and euler_characteristic(torus.faces) == 0
    assert torus.report["input"]["source"] == "implicit:torus"
    two = rdmesh.implicit("two-spheres", size=0.03)
    assert euler_characteristic(two.faces) == 4
    with pytest.raises(ValueError, match="unknown analytic surface"):
        rdmesh.implicit("klein-bottle")


def test_features_give_patch_ids():
    v, f = cube()
    r = rdmesh.mesh(v, f, size=0.1)
    assert r.patches is not None and r.patches.shape == (len(r.faces),)
    assert sorted(set(r.patches.tolist())) == list(range(6))
    # Every corner of the cube is an output vertex.
    for corner in v:
        assert np.min(np.linalg.norm(r.vertices - corner, axis=1)) == 0.0
    assert r.report["features"]["patches"] == 6 and len(r.curves) == 12
    smooth = rdmesh.mesh(v, f, size=0.1, features=None)
    assert smooth.patches is None
    assert smooth.report["features"] is None or not smooth.report.get("features")


def test_file_and_writers_round_trip(tmp_path, sphere):
    v, f = sphere
    src = tmp_path / "in.off"
    rdmesh.write(src, v, f)
    from_file = rdmesh.mesh_file(src, size=0.05)
    in_memory = rdmesh.mesh(v, f, size=0.05)
    assert np.array_equal(from_file.vertices, in_memory.vertices)
    assert from_file.report["input"]["source"] == str(src)
    for ext in ("off", "obj", "ply", "stl", "poly", "smesh", "mesh", "vtp", "msh"):
        out = tmp_path / f"out.{ext}"
        rdmesh.write(out, in_memory)
        assert out.stat().st_size > 0, ext
    again = rdmesh.mesh_file(tmp_path / "out.off", size=0.05)
    assert again.report["input"]["vertices"] == len(in_memory.vertices)
    with pytest.raises(OSError):
        rdmesh.write(tmp_path / "out.xyz", in_memory)
    with pytest.raises(OSError):
        rdmesh.mesh_file(tmp_path / "missing.off")


def test_meshio_in_and_out(tmp_path, sphere):
    meshio = pytest.importorskip("meshio")
    m = meshio.Mesh(sphere[0], [("triangle", sphere[1])])
    r = rdmesh.mesh(m, size=0.05)
    out = r.to_meshio()
    assert isinstance(out, meshio.Mesh)
    assert np.array_equal(out.points, r.vertices)
    assert np.array_equal(out.cells_dict["triangle"], r.faces)
    assert np.array_equal(rdmesh.mesh(out, size=0.2).vertices, rdmesh.mesh(r, size=0.2).vertices)
    with pytest.raises(ValueError, match="triangle cells only"):
        rdmesh.mesh(meshio.Mesh(sphere[0], [("quad", np.array([[0, 1, 2, 3]]))]))
    boxed = rdmesh.mesh(*cube(), size=0.2).to_meshio()
    assert "patch" in boxed.cell_data
    rdmesh.write(tmp_path / "cube.msh", boxed)
    assert b"patch_6" in (tmp_path / "cube.msh").read_bytes()


def test_verify_passes_and_fails(sphere):
    v, f = sphere
    r = rdmesh.mesh(v, f, size=0.05, verify=True)
    assert r.report["verify"]["passed"], r.report["verify"]["failed"]
    verdict = rdmesh.verify((v, f), r, size=0.05, hausdorff=False)
    assert verdict.passed and bool(verdict)
    assert "restricted_delaunay" in verdict.checks
    holed = (r.vertices, r.faces[1:])
    bad = rdmesh.verify((v, f), holed, size=0.05, hausdorff=False)
    assert not bad.passed and "closed_oriented_manifold" in bad.failed
    # A tighter bound than the mesh was made with fails its ball radius check.
    tight = rdmesh.verify((v, f), r, size=0.01, hausdorff=False)
    assert "ball_radius" in tight.failed
    torus = rdmesh.implicit("torus", size=0.05)
    assert rdmesh.verify("implicit:torus", torus, size=0.05, hausdorff=False).passed
    assert not rdmesh.verify("implicit:sphere", torus, size=0.05, hausdorff=False).passed


def test_tet_fills_the_solid(tmp_path):
    r = rdmesh.tet(*icosphere(3), size=0.1)
    assert r.tetrahedra.shape[1] == 4 and len(r.tetrahedra) > 0
    assert set(r.regions.tolist()) == {1}
    p = r.vertices[r.tetrahedra]
    volumes = np.einsum("ij,ij->i", p[:, 1] - p[:, 0],
                        np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6
    assert volumes.min() > 0
    surface = r.surface
    enclosed = enclosed_volume(surface.vertices, surface.faces)
    assert volumes.sum() == pytest.approx(enclosed, rel=1e-9)
    assert r.report["tetgen"]["boundary_preserved"]
    for ext in ("mesh", "vtu", "node"):
        rdmesh.write(tmp_path / f"t.{ext}", r)
    assert (tmp_path / "t.ele").exists() and (tmp_path / "t.face").exists()
    with pytest.raises(ValueError):
        rdmesh.tet(*icosphere(2), switches="pY; rm -rf")


def test_progress_is_called_from_the_calling_thread():
    import threading
    seen = []
    rdmesh.implicit("torus", size=0.004,
                    progress=lambda p: seen.append((threading.get_ident(), p.vertices)))
    assert seen, "no progress reported"
    assert {t for t, _ in seen} == {threading.get_ident()}
    counts = [n for _, n in seen]
    assert counts == sorted(counts)


def test_an_exception_in_progress_stops_the_run():
    class Stop(Exception):
        pass

    def progress(p):
        raise Stop

    with pytest.raises(Stop):
        rdmesh.implicit("torus", size=0.004, progress=progress)


def test_verify_piecewise(tmp_path):
    v, f = cube()
    r = rdmesh.mesh(v, f, size=0.1)
    piecewise = rdmesh.verify((v, f), r, size=0.1, features=60, hausdorff=False)
    assert piecewise.passed, piecewise.failed
    assert "feature_curves_kept" in piecewise.checks
    smooth = rdmesh.verify((v, f), r, size=0.1, hausdorff=False)
    assert "feature_curves_kept" not in smooth.checks
    with pytest.raises(ValueError, match="feature_file needs features"):
        rdmesh.verify((v, f), r, feature_file=tmp_path / "x.txt")
    with pytest.raises(ValueError, match="analytic"):
        rdmesh.verify("implicit:torus", r, features=60)


def test_lfs_grades_by_the_local_feature_size(sphere):
    # A sphere's lfs is its radius: F x lfs = 0.3 under the cap 0.2 x diagonal (0.69).
    v, f = sphere
    r = rdmesh.mesh(v, f, lfs=0.3, size=0.2)
    assert r.converged
    lfs = r.report["criteria"]["size_field"]["lfs"]
    assert lfs["factor"] == 0.3
    assert 0.9 < lfs["lfs_min"] <= lfs["lfs_max"] <= 1 + 1e-9
    assert r.report["guarantees"]["facet_size"]["holds"]
    assert rdmesh.verify((v, f), r, lfs=0.3, size=0.2).passed
    # A mesh at the cap is too coarse for 0.3 x lfs.
    assert not rdmesh.verify((v, f), rdmesh.mesh(v, f, size=0.2), lfs=0.3, size=0.2,
                             hausdorff=False).passed
    with pytest.raises(ValueError, match="--lfs"):
        rdmesh.mesh(v, f, lfs=0.0)


def test_hausdorff_target_is_met_and_verified(sphere):
    v, f = sphere
    r = rdmesh.mesh(v, f, hausdorff=0.004, features=None)
    assert r.converged
    h = r.report["hausdorff"]
    assert h["met"] and h["lower"] <= h["upper"] <= h["target"]
    assert rdmesh.verify((v, f), r, hausdorff_target=0.004).passed
    # The default mesh (balls of 0.01 of the diagonal, no target) is farther than that.
    coarse = rdmesh.mesh(v, f, size=0.05, features=None)
    assert not rdmesh.verify((v, f), coarse, hausdorff_target=0.0005).passed
    with pytest.raises(ValueError, match="Hausdorff target"):
        rdmesh.mesh(v, f, hausdorff=-1.0)
    with pytest.raises(ValueError, match="not two different"):
        rdmesh.verify((v, f), r, hausdorff_target=0.004, max_hausdorff=0.01)


def test_size_field_file_reproduces_a_constant_size(tmp_path, sphere):
    v, f = sphere
    field = tmp_path / "sizes.txt"
    field.write_text("\n".join(["0.3"] * len(v)) + "\n")
    uniform = rdmesh.mesh(v, f, size=0.3, relative=False, features=None)
    graded = rdmesh.mesh(v, f, size=None, size_field=field, relative=False, features=None)
    assert np.array_equal(uniform.vertices, graded.vertices)
    assert np.array_equal(uniform.faces, graded.faces)
    assert rdmesh.verify((v, f), graded, size=None, size_field=field, relative=False).passed
    field.write_text("0.3\n")  # one size for every vertex but the first
    with pytest.raises(ValueError):
        rdmesh.mesh(v, f, size_field=field, relative=False)
