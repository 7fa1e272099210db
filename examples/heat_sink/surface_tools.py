"""Small tools to write closed triangle surfaces: STL (ASCII with named solids, or binary) and
OBJ writers, a 12-triangle box, an icosphere, and a prism extruded from a simple polygon.

Used by the heat-sink example and by the tests (tests/python/test_surface*.py).
Triangles are arrays of shape (F, 3, 3): F triangles, 3 corners, xyz; wound counter-clockwise
seen from outside.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np


def write_stl_ascii(path, groups: dict[str, np.ndarray]) -> None:
    """Writes one ``solid NAME`` block per entry of ``groups`` (name -> (F, 3, 3) triangles)."""
    lines = []
    for name, tris in groups.items():
        lines.append(f"solid {name}")
        for t in np.asarray(tris, dtype=float):
            n = np.cross(t[1] - t[0], t[2] - t[0])
            n = n / np.linalg.norm(n)
            lines.append(f"  facet normal {n[0]:.17g} {n[1]:.17g} {n[2]:.17g}")
            lines.append("    outer loop")
            for p in t:
                lines.append(f"      vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
            lines.append("    endloop")
            lines.append("  endfacet")
        lines.append(f"endsolid {name}")
    Path(path).write_text("\n".join(lines) + "\n")


def write_stl_binary(path, tris: np.ndarray) -> None:
    """Writes (F, 3, 3) triangles as a binary STL (single precision, as the format stores)."""
    tris = np.asarray(tris, dtype=float)
    with open(path, "wb") as f:
        f.write(b"sphheat binary STL".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            n = np.cross(t[1] - t[0], t[2] - t[0])
            n = n / np.linalg.norm(n)
            f.write(struct.pack("<12fH", *n, *t.ravel(), 0))


def write_obj(path, vertices: np.ndarray, groups: dict[str, np.ndarray]) -> None:
    """Writes vertices (V, 3) and, per group name, faces (F, k) of 0-based vertex ids."""
    lines = [f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in np.asarray(vertices, dtype=float)]
    for name, faces in groups.items():
        lines.append(f"g {name}")
        lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in faces]
    Path(path).write_text("\n".join(lines) + "\n")


def box_triangles(lower, upper) -> np.ndarray:
    """The 12 outward triangles of the box [lower, upper]."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    c = np.array([[(hi if (k >> a) & 1 else lo)[a] for a in range(3)] for k in range(8)])
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return np.array([c[[q[0], q[i], q[i + 1]]] for q in quads for i in (1, 2)])


def icosphere(radius: float, level: int, center=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and outward faces (F, 3) of an icosahedron subdivided ``level`` times,
    vertices on the sphere; F = 20 * 4**level."""
    t = (1.0 + 5.0**0.5) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(level):
        cache: dict[tuple[int, int], int] = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        f = [g for a, b, c in f for g in ((a, mid(a, b), mid(c, a)), (b, mid(b, c), mid(a, b)),
                                          (c, mid(c, a), mid(b, c)), (mid(a, b), mid(b, c), mid(c, a)))]
    return radius * np.array(verts) + np.asarray(center, float), np.array(f)


def _ear_clip(poly: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangulates a simple counter-clockwise polygon (K, 2) by ear clipping."""
    idx = list(range(len(poly)))
    out = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    while len(idx) > 3:
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 1e-14:
                continue
            if any(cross(a, b, poly[j]) >= 0 and cross(b, c, poly[j]) >= 0 and cross(c, a, poly[j]) >= 0
                   for j in idx if j not in (i0, i1, i2)):
                continue
            out.append((i0, i1, i2))
            del idx[k]
            break
        else:
            raise ValueError("polygon is not simple or not counter-clockwise")
    out.append(tuple(idx))
    return out


def extrude_profile(profile, y0: float, y1: float) -> np.ndarray:
    """Outward triangles of the prism {(x, y, z): (x, z) in profile, y0 <= y <= y1}.

    ``profile`` is a simple polygon (K, 2) of (x, z) points with positive signed area
    sum x_k z_{k+1} - x_{k+1} z_k (counter-clockwise in the (x, z) axes).
    """
    p = np.asarray(profile, float)
    area = np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    if area <= 0:
        raise ValueError("profile must be counter-clockwise (positive signed area in x, z)")
    k = len(p)
    lo = np.column_stack([p[:, 0], np.full(k, y0), p[:, 1]])
    hi = np.column_stack([p[:, 0], np.full(k, y1), p[:, 1]])
    tris = []
    for i in range(k):
        j = (i + 1) % k
        # Side quad of edge i -> j; its outward normal is (dz, 0, -dx) for a counter-clockwise profile.
        tris += [(lo[i], hi[j], lo[j]), (lo[i], hi[i], hi[j])]
    for a, b, c in _ear_clip(p):
        # x cross z = -y: a counter-clockwise (x, z) triangle faces -y, as the cap at y0 must.
        tris += [(lo[a], lo[b], lo[c]), (hi[a], hi[c], hi[b])]
    return np.array(tris)


def signed_volume(tris: np.ndarray) -> float:
    """Enclosed volume of outward triangles (F, 3, 3)."""
    t = np.asarray(tris, float)
    return float(np.sum(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2]))) / 6.0)
