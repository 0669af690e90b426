"""rdmesh.testing: the strategies' meshes have the properties they claim, and shrink."""

import numpy as np
from hypothesis import given, settings, find, HealthCheck

from rdmesh.testing import certified_meshes
from conftest import (components, edges_used_twice_once_each_way, enclosed_volume,
                      euler_characteristic, min_angle_deg)

FAST = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(certified_meshes(components=2, genus=1))
def test_known_properties_hold(m):
    assert m.components == 2 and sorted(m.genus) == [0, 1]
    assert m.vertices.dtype == np.float64 and m.faces.shape[1] == 3
    assert edges_used_twice_once_each_way(m.faces)
    assert components(m.faces) == m.components
    assert euler_characteristic(m.faces) == sum(2 - 2 * g for g in m.genus)
    assert abs(enclosed_volume(m.vertices, m.faces) - m.volume) <= m.volume_tolerance
    assert min_angle_deg(m.vertices, m.faces) >= m.min_angle - 1e-6
    assert 0 < m.ball_bound <= 0.25 * m.local_feature_size * (1 + 1e-12)


@FAST
@given(certified_meshes(components=1, genus=1, size=0.4))
def test_a_torus(m):
    assert m.genus == [1] and euler_characteristic(m.faces) == 0


def test_shrinks_toward_a_round_sphere():
    # The simplest example hypothesis can find of any one-component genus-0 mesh.
    m = find(certified_meshes(), lambda m: True, settings=settings(database=None))
    # The sphere through the vertices (least squares: |p|² = 2 p·c + (r² − |c|²)).
    p = m.vertices
    solution = np.linalg.lstsq(np.c_[2 * p, np.ones(len(p))], (p * p).sum(axis=1), rcond=None)[0]
    radii = np.linalg.norm(p - solution[:3], axis=1)
    assert radii.max() - radii.min() < 1e-6 * radii.max()  # round
    assert abs(m.volume - 4 / 3 * np.pi * radii.max() ** 3) < 1e-6 * m.volume
