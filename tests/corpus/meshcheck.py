"""An independent reader and checker of the corpus files (NumPy/SciPy only), to test the corpus itself.

read(path) -> corners (m, 3, 3) float64, groups (m,) int; weld(corners, rel) -> V, F merging corners within
rel * bounding-box diagonal (union-find over a k-d tree's pairs); edge_report(F) -> counts of open,
non-manifold and inconsistently wound edges.
"""
import struct
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


def read_stl(path):
    data = Path(path).read_bytes()
    ascii = data.lstrip().startswith(b"solid") and b"facet" in data[:1000] and b"endsolid" in data[-300:]
    if not ascii:
        n = struct.unpack("<I", data[80:84])[0]
        if 84 + 50 * n <= len(data):
            rec = np.frombuffer(data, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")], count=n, offset=84)
            return rec["v"].astype(float), np.zeros(n, int)
    corners, groups, g = [], [], -1
    for line in data.decode().splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "solid":
            g += 1
        elif w[0] == "vertex":
            corners.append([float(x) for x in w[1:4]]); groups.append(g)
    return np.asarray(corners).reshape(-1, 3, 3), np.asarray(groups[::3])


def read_obj(path):
    V, F, G, g = [], [], [], 0
    for line in Path(path).read_text().splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            V.append([float(x) for x in w[1:4]])
        elif w[0] in ("o", "g"):
            g += 1
        elif w[0] == "f":
            F.append([int(x.split("/")[0]) - 1 for x in w[1:4]]); G.append(g)
    V = np.asarray(V); F = np.asarray(F)
    return V[F], np.asarray(G)


def read_ply(path):
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    head = data[:end].decode().split("\n")
    nv = int(next(l for l in head if l.startswith("element vertex")).split()[-1])
    nf = int(next(l for l in head if l.startswith("element face")).split()[-1])
    V = np.frombuffer(data, "<f4", 3 * nv, end).reshape(-1, 3).astype(float)
    F = np.frombuffer(data, dtype=[("n", "u1"), ("v", "<i4", 3)], count=nf, offset=end + 12 * nv)["v"]
    return V[F], np.zeros(nf, int)


def read_off(path):
    w = Path(path).read_text().split()
    nv, nf = int(w[1]), int(w[2])
    V = np.asarray(w[4:4 + 3 * nv], float).reshape(-1, 3)
    F = np.asarray(w[4 + 3 * nv:4 + 3 * nv + 4 * nf], int).reshape(-1, 4)[:, 1:]
    return V[F], np.zeros(nf, int)


def read(path):
    ext = str(path).rsplit(".", 1)[-1]
    return {"obj": read_obj, "ply": read_ply, "off": read_off}.get(ext, read_stl)(path)


def weld(corners, rel=1e-7):
    P = corners.reshape(-1, 3)
    tol = rel * float(np.linalg.norm(np.ptp(P, axis=0)))
    pairs = cKDTree(P).query_pairs(tol, output_type="ndarray")
    n = len(P)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)) if len(pairs) else coo_matrix((n, n))
    _, label = connected_components(g, directed=False)
    first = np.full(label.max() + 1, -1)
    for i in range(n - 1, -1, -1):
        first[label[i]] = i
    return P[first], label.reshape(-1, 3)


def edge_report(F):
    """Drops zero-index-area triangles (repeated vertices); returns open, non-manifold, inconsistent edge counts."""
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    d = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    und = np.sort(d, axis=1)
    key, cnt = np.unique(und, axis=0, return_counts=True)
    dkey, dcnt = np.unique(d, axis=0, return_counts=True)
    inconsistent = int((dcnt > 1).sum())
    return dict(open=int((cnt == 1).sum()), nonmanifold=int((cnt > 2).sum()), inconsistent=inconsistent)


def signed_volume(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
