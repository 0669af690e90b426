"""Hypothesis strategies of random certified meshes with known properties, for other
people's property tests: the generators of include/rdmesh/testing.h (random spheres,
ellipsoids and tori, disjoint, randomly shaped, rotated, placed and scaled, meshed by rdmesh),
drawn from the same 32-bit words, so they shrink as those do toward the simplest surfaces
(round spheres and fat tori of unit size, whose meshes are the smallest).

    from hypothesis import given
    from rdmesh.testing import certified_meshes

    @given(certified_meshes(components=2, genus=1))
    def test_volume(m):
        assert abs(my_volume(m.vertices, m.faces) - m.volume) <= m.volume_tolerance
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

from . import _rdmesh


@dataclass(frozen=True)
class CertifiedMesh:
    """A mesh made by rdmesh and what is known of it.

    vertices: float64 (n, 3); faces: int32 (m, 3), outward; components: their number;
    genus: the genus of each component, sorted; volume: of the analytic solid;
    volume_tolerance: |volume the mesh encloses - volume| is below it; min_angle: every
    facet angle is at least this, degrees (to 1e-6); ball_bound: every surface Delaunay
    ball radius is at most this; local_feature_size: a lower bound of the surface's.
    """

    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    components: int
    genus: list
    volume: float
    volume_tolerance: float
    min_angle: float
    ball_bound: float
    local_feature_size: float


def certified_meshes(components: int = 1, genus: int = 0, size: float = 0.25):
    """Random certified meshes of `components` disjoint closed surfaces of total `genus`
    (each torus adds one: 0 <= genus <= components), meshed at ε = `size` × the local
    feature size, size in (0, 0.5]. Each example is one run of the mesher (milliseconds at
    the default size)."""
    draws = _rdmesh.surface_draws(int(components), int(genus), float(size))
    words = st.lists(st.integers(min_value=0, max_value=2**32 - 1), min_size=draws,
                     max_size=draws)
    return words.map(lambda w: CertifiedMesh(
        **_rdmesh.certified_mesh(int(components), int(genus), float(size), w)))
