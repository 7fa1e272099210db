"""Writers of triangle surfaces in every format the reader takes (STL binary and ASCII, OBJ, PLY
ASCII and binary both byte orders, OFF) and small test solids, for the surface tests."""

import struct
from pathlib import Path

import numpy as np


def weld(tris):
    """(F, 3, 3) corners -> (V, 3) vertices and (F, 3) ids, merging bit-equal corners."""
    pts = np.asarray(tris, float).reshape(-1, 3)
    v, inv = np.unique(pts, axis=0, return_inverse=True)
    return v, inv.reshape(-1, 3)


def write_stl_binary(path, tris, header=b"sphheat binary STL", trailing=b""):
    tris = np.asarray(tris, float)
    with open(path, "wb") as f:
        f.write(header.ljust(80, b" ")[:80])
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            n = np.cross(t[1] - t[0], t[2] - t[0])
            n = n / max(np.linalg.norm(n), 1e-300)
            f.write(struct.pack("<12fH", *n, *t.ravel(), 0))
        f.write(trailing)


def write_stl_ascii(path, tris, name="part"):
    lines = [f"solid {name}"]
    for t in np.asarray(tris, float):
        n = np.cross(t[1] - t[0], t[2] - t[0])
        n = n / max(np.linalg.norm(n), 1e-300)
        lines += [f" facet normal {n[0]:.17g} {n[1]:.17g} {n[2]:.17g}", "  outer loop"]
        lines += [f"   vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in t]
        lines += ["  endloop", " endfacet"]
    lines.append(f"endsolid {name}")
    Path(path).write_text("\n".join(lines) + "\n")


def write_obj(path, v, f):
    lines = [f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in v]
    lines += ["f " + " ".join(str(int(i) + 1) for i in face) for face in f]
    Path(path).write_text("\n".join(lines) + "\n")


def write_off(path, v, f):
    lines = ["OFF", "# written by the sphheat tests", f"{len(v)} {len(f)} 0"]
    lines += [f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in v]
    lines += [f"{len(face)} " + " ".join(str(int(i)) for i in face) for face in f]
    Path(path).write_text("\n".join(lines) + "\n")


def write_ply(path, v, f, fmt="ascii"):
    """fmt: 'ascii', 'binary_little_endian' or 'binary_big_endian'; faces may be polygons.
    Binary files carry an extra uchar vertex property and int face lists, as exporters write."""
    head = [
        "ply", f"format {fmt} 1.0", "comment sphheat test", f"element vertex {len(v)}",
        "property double x", "property double y", "property double z", "property uchar red",
        f"element face {len(f)}", "property list uchar int vertex_indices", "end_header",
    ]
    with open(path, "wb") as out:
        out.write(("\n".join(head) + "\n").encode())
        if fmt == "ascii":
            body = [f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g} 7" for p in v]
            body += [f"{len(face)} " + " ".join(str(int(i)) for i in face) for face in f]
            out.write(("\n".join(body) + "\n").encode())
        else:
            e = "<" if fmt == "binary_little_endian" else ">"
            for p in v:
                out.write(struct.pack(e + "dddB", *p, 7))
            for face in f:
                out.write(struct.pack(e + "B" + "i" * len(face), len(face), *[int(i) for i in face]))


def box_quads(lo, hi):
    """The 8 corners and 6 outward quads of the box [lo, hi]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    c = np.array([[(hi if (k >> a) & 1 else lo)[a] for a in range(3)] for k in range(8)])
    quads = np.array([(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)])
    return c, quads


def box_tris(lo, hi):
    c, q = box_quads(lo, hi)
    return np.array([c[[f[0], f[i], f[i + 1]]] for f in q for i in (1, 2)])


def manifold_tris(m):
    """(F, 3, 3) corners of a manifold3d.Manifold."""
    mesh = m.to_mesh()
    v = np.asarray(mesh.vert_properties, float)[:, :3]
    return v[np.asarray(mesh.tri_verts, int)]
