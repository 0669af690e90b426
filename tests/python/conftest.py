"""Shapes for the Python tests, built here with numpy (no file, no mesher)."""

import numpy as np
import pytest


def icosphere(subdivisions=2, radius=1.0):
    """A triangulated sphere: vertices (n, 3) float64 on the sphere, faces (m, 3) int64,
    outward."""
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        middle = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                p = verts[a] + verts[b]
                verts.append(p / np.linalg.norm(p))
                middle[key] = len(verts) - 1
            return middle[key]

        f = [g for a, b, c in f
             for g in ((a, mid(a, b), mid(c, a)), (b, mid(b, c), mid(a, b)),
                       (c, mid(c, a), mid(b, c)), (mid(a, b), mid(b, c), mid(c, a)))]
    return radius * np.array(verts), np.array(f, dtype=np.int64)


def cube():
    """The unit cube [0, 1]^3, 12 outward triangles."""
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def edges_used_twice_once_each_way(faces):
    """Closed and consistently oriented: every directed edge once, its reverse once."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    pairs = {tuple(e) for e in directed.tolist()}
    return len(pairs) == len(directed) and all((b, a) in pairs for a, b in pairs)


def euler_characteristic(faces):
    edges = {tuple(sorted(e)) for t in faces.tolist()
             for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    return len(np.unique(faces)) - len(edges) + len(faces)


def enclosed_volume(vertices, faces):
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)


def min_angle_deg(vertices, faces):
    worst = 180.0
    for i in range(3):
        p, q, r = (vertices[faces[:, (i + k) % 3]] for k in range(3))
        u, w = q - p, r - p
        cos = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        worst = min(worst, float(np.degrees(np.arccos(np.clip(cos, -1, 1))).min()))
    return worst


def components(faces):
    """Edge-connected components of the faces (union-find over shared vertices suffices
    for the manifolds here)."""
    parent = list(range(faces.max() + 1))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b, c in faces.tolist():
        parent[find(a)] = find(b)
        parent[find(b)] = find(c)
    roots = {find(x) for x in np.unique(faces).tolist()}
    return len(roots)


@pytest.fixture
def sphere():
    return icosphere(3)
