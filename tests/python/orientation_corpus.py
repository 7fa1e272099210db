"""Orientation stage on a folder of surface parts (issue 17): how many pass before and after.

Usage: python tests/python/orientation_corpus.py CORPUS   (a directory made by tests/corpus/make_corpus.py --out CORPUS)

Each part of the corpus manifest that is not deliberately broken runs at its two spacings (dx1,
dx2: about 4,500 and 18,000 particles) with h = dx (the default), from its binary STL with
near-duplicate vertices welded here. For each it reports:
- old: the check before issue 17, n . mean(x_j - x_i) > 1e-9 h at some membership (neighbours
  within 2h), evaluated here with its own formula on the cloud of sh.surface_cloud;
- gen: Solver.from_surface (a generated cloud, oriented by construction);
- user: the same arrays through the general constructor, whose normals are checked.
"ok" means past the orientation stage: a later error (a stencil) is given as its first words.
A file refused before the cloud exists (reading, thin walls) is listed as "cloud refused".
"""

import os
import sys
from pathlib import Path

import numpy as np

import sphheat_core as sh


def old_check_refuses(c, h):
    x = c["positions"]
    off, idx = sh.find_neighbours(x, 2 * h)
    counts = np.diff(off)
    sums = np.zeros_like(x)
    nz = counts > 0
    sums[nz] = np.add.reduceat(x[idx], off[:-1][nz], axis=0)
    mean = sums / np.maximum(counts, 1)[:, None] - x
    p = np.asarray(c["boundary_particle"])
    side = np.einsum("ij,ij->i", c["boundary_normal"], mean[p])
    return bool(np.any(side > 1e-9 * h))


def stage(build):
    try:
        build()
        return "ok"
    except ValueError as e:
        if "points into the solid" in str(e):
            return "REFUSED: normal"
        return "ok (later: " + " ".join(str(e).split(": ")[-1].split()[:6]) + ")"


def welded_stl(src, dst):
    """The binary STL `src` with vertices within 1e-7 of the bounding-box diagonal merged (the
    corpus moves every copy of a vertex by up to 1e-9 of it), written to `dst` as ASCII STL, so
    that this branch's reader, which merges only bit-equal vertices, takes it."""
    from scipy.spatial import cKDTree

    from heat_sink.surface_tools import write_stl_ascii

    raw = Path(src).read_bytes()
    n = int(np.frombuffer(raw[80:84], "<u4")[0])
    rec = np.frombuffer(raw[84:84 + 50 * n], np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    v = rec["v"].reshape(-1, 3).astype(float)
    tol = 1e-7 * np.linalg.norm(v.max(0) - v.min(0))
    parent = np.arange(len(v))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in cKDTree(v).query_pairs(tol, output_type="ndarray"):
        a, b = find(i), find(j)
        if a != b:
            parent[max(a, b)] = min(a, b)
    root = np.array([find(i) for i in range(len(v))])
    write_stl_ascii(dst, {"surface": v[root].reshape(-1, 3, 3)})
    return str(dst)


def main():
    import json
    import tempfile

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
    args = sys.argv[1:]
    root = Path(args[0]) if args else Path(os.environ.get("SPHHEAT_CORPUS_DIR", "corpus"))
    parts = json.loads((root / "manifest.json").read_text())["parts"]
    tmp = Path(tempfile.mkdtemp())
    tally = {"old": 0, "gen": 0, "user": 0, "runs": 0, "refused": 0}
    print("| part | dx (m) | particles | old check | from_surface | general constructor |")
    print("| --- | --- | --- | --- | --- | --- |")
    for part in parts:
        if part["broken"]:
            continue
        path = welded_stl(root / part["files"]["stl"], tmp / (part["name"] + ".stl"))
        for dx in part["dx"]:
            try:
                c = sh.surface_cloud(path, dx, scale=part["scale"])
            except ValueError as e:
                tally["refused"] += 1
                print(f"| {part['name']} | {dx:.3g} | - | cloud refused: {str(e).split(': ', 1)[-1][:60]} | | |")
                continue
            tally["runs"] += 1
            old = "REFUSED: normal" if old_check_refuses(c, dx) else "ok"
            gen = stage(lambda: sh.Solver.from_surface(path, dx, scale=part["scale"]))
            user = stage(lambda: sh.Solver(c["positions"], c["volumes"], dx, c["boundary_particle"], c["boundary_patch"],
                                           c["boundary_normal"], c["patch_names"]))
            for k, v in (("old", old), ("gen", gen), ("user", user)):
                tally[k] += v.startswith("ok")
            print(f"| {part['name']} | {dx:.3g} | {len(c['positions'])} | {old} | {gen} | {user} |", flush=True)
    print(f"\n{tally['runs']} clouds built ({tally['refused']} refused before the orientation stage); past the orientation "
          f"stage: old check {tally['old']}, from_surface {tally['gen']}, general constructor {tally['user']}")


if __name__ == "__main__":
    main()
