"""Bad input raises ValueError / OSError subclasses with the tool's messages, never a crash."""

import numpy as np
import pytest

import rdmesh
from conftest import cube, icosphere


def test_exception_hierarchy():
    assert issubclass(rdmesh.InvalidInputError, ValueError)
    assert issubclass(rdmesh.CriteriaError, ValueError)
    assert issubclass(rdmesh.IoError, OSError)
    assert issubclass(rdmesh.TetgenError, RuntimeError)


@pytest.mark.parametrize("value, word",
                         [(np.nan, "NaN"), (np.inf, "infinite"), (-np.inf, "infinite")])
def test_non_finite_coordinates(value, word):
    v, f = icosphere(1)
    v[7, 1] = value
    with pytest.raises(rdmesh.InvalidInputError, match=f"vertex 7 has an? {word} coordinate"):
        rdmesh.mesh(v, f)


@pytest.mark.parametrize("index", [42, -1, 2**40])
def test_out_of_range_indices(index):
    v, f = icosphere(1)
    f[3, 2] = index
    with pytest.raises(rdmesh.InvalidInputError, match=f"face 3 uses vertex {index}.*out of range"):
        rdmesh.mesh(v, f)


def test_open_input_without_features():
    v, f = cube()
    with pytest.raises(rdmesh.InvalidInputError, match="border"):
        rdmesh.mesh(v, f[1:], features=None)


def test_crossing_input_suggests_solid():
    v, f = cube()
    v2 = np.concatenate([v, v + 0.5])
    f2 = np.concatenate([f, f + 8])
    with pytest.raises(rdmesh.InvalidInputError, match="solid"):
        rdmesh.mesh(v2, f2, size=0.1)
    # ... and the solid mode meshes it.
    assert rdmesh.mesh(v2, f2, size=0.1, solid=True).converged


@pytest.mark.parametrize("kwargs, match", [
    ({"size": -1.0}, "size"), ({"size": 0.0}, "size"), ({"angle": 40.0}, "30"),
    ({"features": 200.0}, "feature angle"), ({"threads": -2}, "threads"),
    ({"max_vertices": 0}, "max_vertices"),
])
def test_bad_criteria(kwargs, match):
    with pytest.raises(rdmesh.CriteriaError, match=match):
        rdmesh.mesh(*icosphere(1), **kwargs)


def test_bad_shapes_and_types():
    v, f = icosphere(1)
    with pytest.raises(ValueError, match="shape"):
        rdmesh.mesh(v[:, :2], f)
    with pytest.raises(ValueError, match="shape"):
        rdmesh.mesh(v.ravel(), f)
    with pytest.raises(TypeError, match="integers"):
        rdmesh.mesh(v, f.astype(float))
    with pytest.raises(TypeError, match="real numbers"):
        rdmesh.mesh(v.astype(str), f)
    with pytest.raises(rdmesh.InvalidInputError, match="empty"):
        rdmesh.mesh(v, np.zeros((0, 3), int))


def test_files():
    with pytest.raises(rdmesh.IoError):
        rdmesh.mesh_file("/nonexistent/in.off")
    with pytest.raises(OSError, match="polylines file"):
        rdmesh.mesh(*cube(), feature_file="/nonexistent/lines.txt")
    with pytest.raises(rdmesh.InvalidInputError, match="feature file needs features"):
        rdmesh.mesh(*cube(), features=None, feature_file="x.txt")
