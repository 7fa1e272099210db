#!/usr/bin/env python3
"""The test-part corpus of the geometry and stencil issues (17, 18): CAD-like closed parts, and broken files.

Every part is built with manifold3d (CSG) or with gmsh's OpenCASCADE kernel (fillets, chamfers), then written as
CAD exporters write it: binary STL (float32), ASCII STL and OBJ, with unwelded or partly welded corners that
differ by a relative noise of 1e-16 to 1e-9 of the bounding box (never bit-equal), and -0.0 where a coordinate
is zero. The broken files each carry the reason they must be refused for (or the warning they must build with).

Usage: python make_corpus.py [--out DIR]   (default ./corpus) [--only NAME ...] [--manifest tests/corpus/manifest.json]
Writes the part files, manifest.json and README.md into --out. Deterministic: the same files on every run.
Each manifest entry gives the part's name, kernel, features, unit and the scale to read it with, its files, the
primary file the tests use, two spacings dx (in metres, after scale) aimed at about 3,500 and 13,000 particles
(dx^3 = V / N), the tessellated surface's area and volume (m^2, m^3), and the expected outcome.
"""
import argparse
import json
import math
import struct
import sys
import time
import zlib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
N_LOW, N_HIGH = 3500, 13000  # target particle counts of the two spacings (dx^3 = V / N)
SEG = 40                      # circular segments of manifold cylinders


# ----------------------------------------------------------------------------------------------------------------
# Mesh helpers (V: (n, 3) float64, F: (m, 3) int, outward unless said otherwise)

def signed_volume(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def area(V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())


def orient(V, F):
    """Winds every connected shell consistently (breadth-first over shared edges) and outward (positive
    signed volume). Only for shells that are not nested; gmsh's surface triangles follow each face's
    parametrisation, not the solid's outside."""
    F = F.copy()
    m = len(F)
    edges = {}
    for t in range(m):
        for k in range(3):
            a, b = int(F[t, k]), int(F[t, (k + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append(t)
    seen = np.zeros(m, bool)
    for start in range(m):
        if seen[start]:
            continue
        comp, stack = [start], [start]
        seen[start] = True
        while stack:
            t = stack.pop()
            for k in range(3):
                a, b = int(F[t, k]), int(F[t, (k + 1) % 3])
                for u in edges[(min(a, b), max(a, b))]:
                    if u == t or seen[u]:
                        continue
                    # u must run the shared edge b -> a
                    fu = [int(x) for x in F[u]]
                    i = fu.index(a)
                    if fu[(i + 1) % 3] == b:
                        F[u] = F[u][::-1]
                    seen[u] = True
                    comp.append(u)
                    stack.append(u)
        if signed_volume(V, F[comp]) < 0:
            F[comp] = F[comp][:, ::-1]
    return F


def box_mesh(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    V = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return V, orient(V, F)


# ----------------------------------------------------------------------------------------------------------------
# manifold3d parts

def M():
    import manifold3d
    return manifold3d


def mf_mesh(solid):
    mesh = solid.to_mesh64()
    V = np.asarray(mesh.vert_properties, float)[:, :3].copy()
    F = np.asarray(mesh.tri_verts, np.int64).copy()
    return V, F


def cube(lo, hi):
    lo = np.asarray(lo, float); hi = np.asarray(hi, float)
    return M().Manifold.cube(tuple(hi - lo)).translate(tuple(lo))


def cyl(r, h, at=(0, 0, 0), r2=None, seg=SEG, axis="z"):
    c = M().Manifold.cylinder(h, r, -1.0 if r2 is None else r2, seg)
    if axis == "x":
        c = c.rotate((0, 90, 0))
    elif axis == "y":
        c = c.rotate((-90, 0, 0))
    return c.translate(tuple(float(v) for v in at))


def sphere(r, at=(0, 0, 0), seg=48):
    return M().Manifold.sphere(r, seg).translate(tuple(float(v) for v in at))


def prism(poly, h, z0=0.0):
    mm = M()
    return mm.Manifold.extrude(mm.CrossSection([np.asarray(poly, float)]), h).translate((0, 0, z0))


def union(parts):
    out = parts[0]
    for p in parts[1:]:
        out = out + p
    return out


def bar(x0, y0, x1, y1, w, z0, h):
    """A stroke of a letter: a box of width w from (x0, y0) to (x1, y1) in the plane, z0 to z0 + h."""
    d = np.array([x1 - x0, y1 - y0], float); L = np.linalg.norm(d); u = d / L; n = np.array([-u[1], u[0]]) * w / 2
    p0 = np.array([x0, y0]) - u * w / 2; p1 = np.array([x1, y1]) + u * w / 2
    return prism([p0 - n, p1 - n, p1 + n, p0 + n], h, z0)


LETTERS = {  # strokes on a unit cell [0, 1] x [0, 1.4]
    "X": [(0, 0, 1, 1.4), (0, 1.4, 1, 0)], "Y": [(0, 1.4, 0.5, 0.7), (1, 1.4, 0.5, 0.7), (0.5, 0.7, 0.5, 0)],
    "Z": [(0, 1.4, 1, 1.4), (1, 1.4, 0, 0), (0, 0, 1, 0)], "S": [(1, 1.4, 0, 1.4), (0, 1.4, 0, 0.7), (0, 0.7, 1, 0.7),
                                                                 (1, 0.7, 1, 0), (1, 0, 0, 0)],
    "P": [(0, 0, 0, 1.4), (0, 1.4, 1, 1.4), (1, 1.4, 1, 0.7), (1, 0.7, 0, 0.7)],
    "H": [(0, 0, 0, 1.4), (1, 0, 1, 1.4), (0, 0.7, 1, 0.7)],
}


def text(word, size, w, z0, h, origin=(0, 0)):
    """Raised letters made of strokes (no font engine in manifold3d or gmsh): cell width `size`."""
    parts = []
    for i, ch in enumerate(word):
        ox = origin[0] + i * 1.6 * size
        for (a, b, c, d) in LETTERS[ch]:
            parts.append(bar(ox + a * size, origin[1] + b * size, ox + c * size, origin[1] + d * size, w, z0, h))
    return union(parts)


def hex_poly(across_flats):
    r = across_flats / math.sqrt(3)
    return [(r * math.cos(math.pi / 3 * k), r * math.sin(math.pi / 3 * k)) for k in range(6)]


def gear_poly(teeth, r_root, r_tip, pts=6):
    poly = []
    for k in range(teeth):
        a0 = 2 * math.pi * k / teeth; da = 2 * math.pi / teeth
        for j in range(pts):  # root land
            a = a0 + da * (0.0 + 0.35 * j / (pts - 1)); poly.append((r_root * math.cos(a), r_root * math.sin(a)))
        for j in range(pts):  # tip land (flanks are the straight segments between)
            a = a0 + da * (0.5 + 0.25 * j / (pts - 1)); poly.append((r_tip * math.cos(a), r_tip * math.sin(a)))
    return poly


def mf_single(solid):
    return [mf_mesh(solid)]


def mf_bodies(solids):
    return [mf_mesh(s) for s in solids]


# Each builder returns a list of bodies (V, F) in file units; several bodies are written into one file as
# separate shells, not united (as assemblies are exported).
PARTS = {}


def part(name, kernel, unit, features, expect=("builds", ""), dx=None, may_warn=""):
    def deco(fn):
        PARTS[name] = dict(name=name, kernel=kernel, unit=unit, features=features, build=fn,
                           expect=expect, dx=dx, may_warn=may_warn)
        return fn
    return deco


WARN_UNION = "overlap|touch|unit"
WARN_DROP = "dropp"


@part("flange_bolt_holes", "manifold", "mm", "disc with a boss, a bore and six bolt holes; concave circular edge")
def _():
    disc = cyl(25, 5); boss = cyl(10, 8, (0, 0, 5)); bore = cyl(5, 20, (0, 0, -1))
    holes = [cyl(2.5, 10, (18 * math.cos(k * math.pi / 3), 18 * math.sin(k * math.pi / 3), -1)) for k in range(6)]
    return mf_single(union([disc, boss]) - union([bore] + holes))


@part("spur_gear", "manifold", "mm", "18-tooth spur gear with a bore and a keyway")
def _():
    g = prism(gear_poly(18, 15.5, 19.5), 8) - cyl(5, 12, (0, 0, -1)) - cube((-1.5, 4, -1), (1.5, 7, 10))
    return mf_single(g)


@part("l_bracket_rib_hole", "manifold", "mm", "L-bracket with a 45-degree gusset rib and a hole in each leg")
def _():
    base = cube((0, 0, 0), (40, 30, 4)); wall = cube((0, 0, 0), (4, 30, 40))
    rib = prism([(4, 4), (30, 4), (4, 30)], 4).rotate((90, 0, 0)).translate((0, 17, 0))
    h1 = cyl(3, 10, (26, 8, -1)); h2 = cyl(3, 10, (-1, 8, 26), axis="x")
    return mf_single(union([base, wall, rib]) - h1 - h2)


@part("sphere_minus_cube", "manifold", "m", "sphere with a cube cut out at one octant: concave corner on a curved part")
def _():
    return mf_single(sphere(0.5, seg=64) - cube((0, 0, 0), (0.6, 0.6, 0.6)))


@part("torus", "manifold", "m", "torus (no edges)")
def _():
    mm = M()
    return mf_single(mm.Manifold.revolve(mm.CrossSection.circle(0.3, 32).translate((1.0, 0)), 64))


@part("cube_octant_removed", "manifold", "m", "unit cube with one octant removed: three concave edges meeting at a concave corner")
def _():
    return mf_single(cube((0, 0, 0), (1, 1, 1)) - cube((0.5, 0.5, 0.5), (1.5, 1.5, 1.5)))


@part("hex_nut", "manifold", "mm", "hex nut (24 across flats, 10 thick) with a bore and 30-degree chamfers on both faces")
def _():
    body = prism(hex_poly(24), 10)
    r_out = 24 / math.sqrt(3)
    # double cone chamfer: a cone 30 degrees from the faces, trimming the hexagon's corners
    c1 = cyl(r_out + 5 * math.sqrt(3), 10, (0, 0, 0), r2=r_out + 5 * math.sqrt(3) - 10 * math.sqrt(3), seg=48)
    cone_lo = cyl(r_out - 1.0, 10, (0, 0, 0), r2=r_out - 1.0 + 10 / math.tan(math.radians(30)), seg=48)
    cone_hi = cyl(r_out - 1.0 + 10 / math.tan(math.radians(30)), 10, (0, 0, 0), r2=r_out - 1.0, seg=48)
    del c1
    bore = cyl(6, 14, (0, 0, -2)); cham = cyl(6, 1.2, (0, 0, -0.2), r2=7.2) + cyl(7.2, 1.2, (0, 0, 9.0), r2=6)
    return mf_single(((body ^ cone_lo) ^ cone_hi) - bore - cham)


@part("plain_rod", "manifold", "mm", "plain rod: cylinder 8 mm across, 80 mm long")
def _():
    return mf_single(cyl(4, 80, (0, 0, -40), seg=48))


@part("plate_through_holes", "manifold", "mm", "plate 4 thick with through holes 2, 3, 4, 5 and 6 dx across", dx=1.0e-3)
def _():
    p = cube((0, 0, 0), (56, 22, 4))
    return mf_single(p - union([cyl(d / 2, 6, (6 + 10 * k + d / 2, 11, -1)) for k, d in enumerate([2, 3, 4, 5, 6])]))


@part("block_blind_holes", "manifold", "mm", "block with blind holes 2-6 dx across, 5 deep", dx=1.0e-3)
def _():
    b = cube((0, 0, 0), (36, 18, 7))
    return mf_single(b - union([cyl(d / 2, 6, (4 + 7 * k + d / 2, 9, 2)) for k, d in enumerate([2, 3, 4, 5, 6])]))


@part("block_pocket_slot", "manifold", "mm", "block with a rectangular pocket and a through slot 3 dx wide", dx=1.0e-3)
def _():
    b = cube((0, 0, 0), (40, 24, 6))
    return mf_single(b - cube((4, 4, 3), (20, 14, 7)) - cube((24, 5, -1), (27, 19, 7)))


@part("plate_bosses", "manifold", "mm", "plate with three cylindrical bosses: concave circular edges")
def _():
    return mf_single(cube((0, 0, 0), (40, 30, 3)) + union([cyl(4, 5, (x, 15, 3)) for x in (8, 20, 32)]))


@part("plate_ribs", "manifold", "mm", "plate with three ribs 3 dx thick: concave straight edges", dx=1.0e-3)
def _():
    return mf_single(cube((0, 0, 0), (40, 30, 3)) + union([cube((x, 2, 3), (x + 3, 28, 9)) for x in (6, 18.5, 31)]))


@part("plate_slanted_rib", "manifold", "mm", "plate with a rib leaning at 45 degrees: acute concave junction")
def _():
    rib = cube((0, 0, 0), (3, 26, 14)).rotate((0, 45, 0)).translate((12, 2, 2.5))
    return mf_single(cube((0, 0, 0), (40, 30, 3)) + (rib ^ cube((0, 0, 0), (40, 30, 20))))


for _t in (1, 2, 3):
    def _cup(t=_t):
        return mf_single(cube((0, 0, 0), (24, 24, 12)) - cube((t, t, 3), (24 - t, 24 - t, 13)))
    part(f"cup_wall_{_t}dx", "manifold", "mm", f"open box whose walls are {_t} dx thick, floor 3 dx", dx=1.0e-3,
         may_warn=WARN_DROP)(_cup)


@part("thin_sheet_2dx", "manifold", "mm", "a sheet 2 dx thick with a hole", dx=1.0e-3)
def _():
    return mf_single(cube((0, 0, 0), (48, 40, 2)) - cyl(5, 4, (24, 20, -1)))


@part("calibration_cube_letters", "manifold", "mm", "16 mm cube with raised letters X, Y, Z (strokes 1.5 dx wide, 1 dx high) on three faces", dx=1.0e-3)
def _():
    c = cube((0, 0, 0), (16, 16, 16))
    lz = text("Z", 8, 1.5, 16, 1.0, (4, 2.4))
    lx = text("X", 8, 1.5, 16, 1.0, (4, 2.4)).rotate((0, 90, 0)).rotate((90, 0, 0))
    lx = lx.translate(tuple(-np.array(lx.bounding_box()[:3]) + np.array([16, 4, 2.4])))
    ly = text("Y", 8, 1.5, 16, 1.0, (4, 2.4)).rotate((-90, 0, 0))
    ly = ly.translate(tuple(-np.array(ly.bounding_box()[:3]) + np.array([4, 16, 2.4])))
    return mf_single(union([c, lx, ly, lz]))


@part("embossed_text_plate", "manifold", "mm", "plate with the raised text 'SPH' (strokes 1.5 dx wide, 1.5 dx high)", dx=1.0e-3)
def _():
    return mf_single(cube((0, 0, 0), (44, 22, 4)) + text("SPH", 9, 1.5, 4, 1.5, (4, 4.5)))


@part("pencil_tip", "manifold", "mm", "rod with a conical tip tapering to a point", may_warn=WARN_DROP)
def _():
    return mf_single(cyl(5, 40, (0, 0, -28), seg=48) + cyl(5, 16, (0, 0, 12), r2=0.0, seg=48))


@part("knife_wedge", "manifold", "mm", "block tapering to a knife edge (a wedge)", may_warn=WARN_DROP)
def _():
    return mf_single(prism([(0, 0), (40, 0), (40, 10), (0, 2), ], 16).rotate((90, 0, 0)).translate((0, 16, 0))
                     + cube((40, 0, 0), (48, 16, 10)))


@part("square_pyramid", "manifold", "m", "square pyramid: four edges meeting at a tip", may_warn=WARN_DROP)
def _():
    mm = M()
    return mf_single(mm.Manifold.extrude(mm.CrossSection.square((1, 1), True), 0.8, 0, 0.0, (0.0, 0.0)))


@part("stair_block", "manifold", "mm", "four steps: parallel concave edges")
def _():
    return mf_single(union([cube((0, 0, 0), (10 * (4 - k), 20, 5 * (k + 1))) for k in range(4)]))


@part("jack_cross", "manifold", "m", "three orthogonal bars: concave edges and concave corners")
def _():
    a, b = 0.5, 0.15
    return mf_single(union([cube((-a, -b, -b), (a, b, b)), cube((-b, -a, -b), (b, a, b)), cube((-b, -b, -a), (b, b, a))]))


@part("t_slot_block", "manifold", "mm", "block with a T-slot: re-entrant concave corners")
def _():
    b = cube((0, 0, 0), (30, 40, 16))
    return mf_single(b - cube((11, -1, 10), (19, 41, 17)) - cube((7, -1, 5), (23, 41, 10)))


@part("hollow_sphere", "manifold", "m", "sphere with a concentric spherical cavity (nested shell)")
def _():
    return mf_single(sphere(1.0) - sphere(0.6))


@part("box_with_cavity", "manifold", "mm", "box with a box-shaped cavity inside (nested shell)")
def _():
    return mf_single(cube((0, 0, 0), (30, 30, 20)) - cube((7, 7, 6), (23, 23, 14)))


@part("two_boxes_apart", "manifold", "mm", "two boxes 5 mm apart in one file", may_warn="bod")
def _():
    return mf_bodies([cube((0, 0, 0), (20, 20, 8)), cube((25, 0, 0), (45, 20, 8))])


@part("three_bodies_apart", "manifold", "m", "a sphere, a box and a cylinder apart in one file", may_warn="bod")
def _():
    return mf_bodies([sphere(0.3, (0, 0, 0)), cube((0.5, -0.3, -0.3), (1.1, 0.3, 0.3)), cyl(0.25, 0.6, (1.6, 0, -0.3))])


@part("two_boxes_touching", "manifold", "mm", "two boxes sharing part of a face (touching, no overlap)", expect=("warns", WARN_UNION))
def _():
    return mf_bodies([cube((0, 0, 0), (20, 20, 10)), cube((20, 5, 2), (36, 15, 8))])


@part("three_cubes_stacked", "manifold", "m", "three cubes stacked, each touching the next over a full face", expect=("warns", WARN_UNION))
def _():
    return mf_bodies([cube((0, 0, 0), (0.4, 0.4, 0.4)), cube((0.05, 0.05, 0.4), (0.35, 0.35, 0.7)),
                      cube((0.1, 0.1, 0.7), (0.3, 0.3, 0.9))])


@part("plate_pegs_interference", "manifold", "mm", "plate with five pegs sunk 0.5 mm into it (assembly interference)", expect=("warns", WARN_UNION))
def _():
    return mf_bodies([cube((0, 0, 0), (40, 16, 4))] + [cyl(2, 8, (5 + 7.5 * k, 8, 3.5), seg=32) for k in range(5)])


@part("boxes_sliver_interference", "manifold", "mm", "a row of eight boxes, each overlapping the next by a 0.02 mm sliver", expect=("warns", WARN_UNION))
def _():
    return mf_bodies([cube((6 * k - 0.02 * (k > 0), 0, 0), (6 * k + 6, 8, 8)) for k in range(8)])


@part("two_spheres_overlap", "manifold", "m", "two overlapping spheres as two shells", expect=("warns", WARN_UNION))
def _():
    return mf_bodies([sphere(0.5, (0, 0, 0), 40), sphere(0.4, (0.6, 0, 0), 40)])


@part("fifteen_boxes_overlap", "manifold", "m", "fifteen rotated boxes overlapping in a cluster (15 shells)", expect=("warns", WARN_UNION))
def _():
    rng = np.random.default_rng(15)
    out = []
    for k in range(15):
        c = rng.uniform(-0.4, 0.4, 3); s = rng.uniform(0.3, 0.6, 3)
        out.append(cube(-s / 2, s / 2).rotate(tuple(float(a) for a in rng.uniform(0, 90, 3))).translate(tuple(c)))
    return mf_bodies(out)


@part("micro_pin_m", "manifold", "m", "a pin 1 mm long with a head, modelled in metres (bounding box ~1e-3 m)")
def _():
    return mf_single(cyl(1.5e-4, 8e-4, seg=32) + cyl(3e-4, 2e-4, (0, 0, 8e-4), seg=32))


@part("small_washer_mm", "manifold", "mm", "a washer 3 mm across, 0.6 mm thick (bounding box ~3e-3 m)")
def _():
    return mf_single(cyl(1.5, 0.6, seg=48) - cyl(0.6, 1.0, (0, 0, -0.2), seg=32))


@part("large_slab_m", "manifold", "m", "a slab 100 m x 40 m x 10 m with three shafts (bounding box ~1e2 m)")
def _():
    return mf_single(cube((0, 0, 0), (100, 40, 10)) - union([cyl(4, 12, (25 * k + 25, 20, -1)) for k in range(3)]))


# ----------------------------------------------------------------------------------------------------------------
# gmsh OpenCASCADE parts

def G():
    import gmsh
    return gmsh


def occ_part(name, kernel, unit, features, size, expect=("builds", ""), dx=None, may_warn=""):
    """Registers a gmsh OCC builder: fn(occ) builds the solid(s) in the current model; they are meshed on
    the surface with elements of about `size` (finer on curvature)."""
    def deco(fn):
        def build():
            gmsh = G()
            gmsh.model.add(name)
            fn(gmsh.model.occ)
            gmsh.model.occ.removeAllDuplicates()
            gmsh.model.occ.synchronize()
            gmsh.option.setNumber("Mesh.MeshSizeMax", size)
            gmsh.option.setNumber("Mesh.MeshSizeMin", size / 6)
            gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 10)
            gmsh.option.setNumber("Mesh.Algorithm", 5)
            gmsh.model.mesh.generate(2)
            tags, xyz, _ = gmsh.model.mesh.getNodes()
            index = {int(t): i for i, t in enumerate(tags)}
            V = np.asarray(xyz, float).reshape(-1, 3)
            bodies = []
            for (_, vol) in gmsh.model.getEntities(3):
                tris = []
                for (_, surf) in gmsh.model.getBoundary([(3, vol)], oriented=False):
                    types, _, nodes = gmsh.model.mesh.getElements(2, abs(surf))
                    for ty, nd in zip(types, nodes):
                        if ty == 2:
                            tris.append(np.asarray(nd, np.int64).reshape(-1, 3))
                F = np.vectorize(index.get)(np.concatenate(tris))
                used = np.unique(F)
                remap = -np.ones(len(V), np.int64); remap[used] = np.arange(len(used))
                bodies.append((V[used].copy(), orient(V[used], remap[F])))
            gmsh.model.remove()
            return bodies
        PARTS[name] = dict(name=name, kernel=kernel, unit=unit, features=features, build=build, expect=expect,
                           dx=dx, may_warn=may_warn)
        return fn
    return deco


def edges_of(occ, dim_tags):
    import gmsh
    gmsh.model.occ.synchronize()
    return [abs(t) for (_, t) in gmsh.model.getBoundary(gmsh.model.getBoundary(dim_tags, combined=False), combined=False, oriented=False)]


@occ_part("occ_filleted_box", "gmsh-occ", "mm", "box with every edge filleted (r = 2.5)", 2.5)
def _(occ):
    b = occ.addBox(0, 0, 0, 30, 20, 12)
    occ.fillet([b], edges_of(occ, [(3, b)]), [2.5])


@occ_part("occ_chamfered_box", "gmsh-occ", "mm", "box with every edge chamfered (1.5)", 3.0)
def _(occ):
    b = occ.addBox(0, 0, 0, 30, 20, 12)
    import gmsh
    gmsh.model.occ.synchronize()
    faces = [t for (_, t) in gmsh.model.getBoundary([(3, b)], oriented=False)]
    ed = edges_of(occ, [(3, b)])
    # each edge needs one of its faces
    efaces = []
    for e in sorted(set(ed)):
        up, _ = gmsh.model.getAdjacencies(1, e)
        efaces.append(int([f for f in up if f in faces][0]))
    occ.chamfer([b], sorted(set(ed)), efaces, [1.5])


@occ_part("occ_sensor_housing", "gmsh-occ", "mm", "housing: filleted box with an open pocket (walls 3 mm), a side hole, inner fillets", 2.5, may_warn=WARN_DROP)
def _(occ):
    import gmsh
    b = occ.addBox(0, 0, 0, 40, 30, 20)
    occ.synchronize()
    vert = [e for e in edges_of(occ, [(3, b)]) if abs(gmsh.model.occ.getBoundingBox(1, e)[5] - gmsh.model.occ.getBoundingBox(1, e)[2]) > 10]
    occ.fillet([b], sorted(set(vert)), [5.0])
    p = occ.addBox(3, 3, 4, 34, 24, 20)
    out, _ = occ.cut([(3, 1)], [(3, p)])
    h = occ.addCylinder(-1, 15, 12, 5, 0, 0, 3.0)
    occ.cut(out, [(1 * 3, h)])


@occ_part("occ_plate_holes_fillets", "gmsh-occ", "mm", "plate with four corner holes, rounded corners and a chamfered top", 2.5)
def _(occ):
    import gmsh
    b = occ.addBox(0, 0, 0, 50, 30, 6)
    occ.synchronize()
    vert = [e for e in set(edges_of(occ, [(3, b)])) if abs(gmsh.model.occ.getBoundingBox(1, e)[5] - gmsh.model.occ.getBoundingBox(1, e)[2]) > 3]
    out = occ.fillet([b], sorted(vert), [5.0])
    holes = [(3, occ.addCylinder(x, y, -1, 0, 0, 8, 2.5)) for x in (7, 43) for y in (7, 23)]
    occ.cut(out, holes)


@occ_part("occ_bushing_chamfered", "gmsh-occ", "mm", "bushing: tube with a bore, all four circular edges chamfered", 2.0)
def _(occ):
    import gmsh
    o = occ.addCylinder(0, 0, 0, 0, 0, 30, 10)
    i = occ.addCylinder(0, 0, -1, 0, 0, 32, 4)
    out, _ = occ.cut([(3, o)], [(3, i)])
    occ.synchronize()
    vol = out[0][1]
    faces = [t for (_, t) in gmsh.model.getBoundary([(3, vol)], oriented=False)]
    ed, ef = [], []
    for e in sorted(set(edges_of(occ, [(3, vol)]))):
        up, _ = gmsh.model.getAdjacencies(1, e)
        bb = gmsh.model.occ.getBoundingBox(1, e)
        if abs(bb[5] - bb[2]) < 1e-6:  # the circles
            ed.append(e); ef.append(int([f for f in up if f in faces][0]))
    occ.chamfer([vol], ed, ef, [1.0])


@occ_part("occ_fan_disk", "gmsh-occ", "mm", "fan disk: hub with a bore and eight blades fused on a disc", 2.0, may_warn=WARN_DROP)
def _(occ):
    disc = occ.addCylinder(0, 0, 0, 0, 0, 4, 20)
    hub = occ.addCylinder(0, 0, 0, 0, 0, 10, 6)
    blades = []
    for k in range(8):
        bl = occ.addBox(5, -1.25, 4, 14, 2.5, 6)
        occ.rotate([(3, bl)], 0, 0, 0, 0, 0, 1, 2 * math.pi * k / 8)
        blades.append((3, bl))
    out, _ = occ.fuse([(3, disc)], [(3, hub)] + blades)
    bore = occ.addCylinder(0, 0, -1, 0, 0, 12, 2.5)
    occ.cut(out, [(3, bore)])


@occ_part("occ_knob_fillet", "gmsh-occ", "mm", "knob: cylinder with a filleted top and a filleted concave edge to a base disc", 2.0)
def _(occ):
    import gmsh
    a = occ.addCylinder(0, 0, 0, 0, 0, 4, 16)
    b = occ.addCylinder(0, 0, 4, 0, 0, 10, 9)
    out, _ = occ.fuse([(3, a)], [(3, b)])
    occ.synchronize()
    vol = out[0][1]
    ed = []
    for e in sorted(set(edges_of(occ, [(3, vol)]))):
        bb = gmsh.model.occ.getBoundingBox(1, e)
        r = (bb[3] - bb[0]) / 2
        if abs(bb[2] - 14) < 1e-6 and abs(r - 9) < 1e-3:
            ed.append(e)  # top rim
        if abs(bb[2] - 4) < 1e-6 and abs(r - 9) < 1e-3:
            ed.append(e)  # concave junction
    occ.fillet([vol], ed, [2.0])


@occ_part("occ_wedge_tip", "gmsh-occ", "m", "gmsh wedge tapering to a knife edge", 0.08, may_warn=WARN_DROP)
def _(occ):
    occ.addWedge(0, 0, 0, 1.0, 0.5, 0.6, ltx=0.0)


@occ_part("occ_cone_tip", "gmsh-occ", "mm", "cylinder with a cone to a point on top", 2.0, may_warn=WARN_DROP)
def _(occ):
    a = occ.addCylinder(0, 0, 0, 0, 0, 20, 8)
    b = occ.addCone(0, 0, 20, 0, 0, 16, 8, 0)
    occ.fuse([(3, a)], [(3, b)])


@occ_part("occ_filleted_l_bracket", "gmsh-occ", "mm", "L-bracket with a filleted inner (concave) edge and rounded outer edge", 2.5)
def _(occ):
    import gmsh
    a = occ.addBox(0, 0, 0, 40, 24, 5)
    b = occ.addBox(0, 0, 0, 5, 24, 35)
    out, _ = occ.fuse([(3, a)], [(3, b)])
    occ.synchronize()
    vol = out[0][1]
    ed = []
    for e in sorted(set(edges_of(occ, [(3, vol)]))):
        bb = gmsh.model.occ.getBoundingBox(1, e)
        if abs(bb[4] - bb[1]) > 20 and ((abs(bb[0] - 5) < 1e-6 and abs(bb[2] - 5) < 1e-6) or (bb[0] < 1e-6 and bb[2] < 1e-6)):
            ed.append(e)
    occ.fillet([vol], ed, [4.0])


@occ_part("occ_pipe_tee", "gmsh-occ", "mm", "solid tee of two cylinders with a filleted saddle junction", 2.0)
def _(occ):
    import gmsh
    a = occ.addCylinder(-25, 0, 0, 50, 0, 0, 6)
    b = occ.addCylinder(0, 0, 0, 0, 0, 22, 5)
    out, _ = occ.fuse([(3, a)], [(3, b)])
    occ.synchronize()
    vol = out[0][1]
    ed = [e for e in sorted(set(edges_of(occ, [(3, vol)])))
          if 0.5 < gmsh.model.occ.getBoundingBox(1, e)[5] < 7 and gmsh.model.occ.getBoundingBox(1, e)[0] > -7
          and gmsh.model.occ.getBoundingBox(1, e)[3] < 7]
    occ.fillet([vol], ed, [1.5])


@occ_part("occ_blind_holes_chamfered", "gmsh-occ", "mm", "block with three blind holes whose entrances are chamfered", 2.0)
def _(occ):
    import gmsh
    b = occ.addBox(0, 0, 0, 36, 16, 10)
    holes = [(3, occ.addCylinder(x, 8, 4, 0, 0, 7, r)) for x, r in ((7, 2.0), (18, 2.5), (29, 3.0))]
    out, _ = occ.cut([(3, b)], holes)
    occ.synchronize()
    vol = out[0][1]
    faces = [t for (_, t) in gmsh.model.getBoundary([(3, vol)], oriented=False)]
    ed, ef = [], []
    for e in sorted(set(edges_of(occ, [(3, vol)]))):
        bb = gmsh.model.occ.getBoundingBox(1, e)
        if abs(bb[2] - 10) < 1e-6 and abs(bb[5] - 10) < 1e-6 and (bb[3] - bb[0]) < 7:
            up, _ = gmsh.model.getAdjacencies(1, e)
            ed.append(e); ef.append(int([f for f in up if f in faces][0]))
    occ.chamfer([vol], ed, ef, [0.8])


@occ_part("occ_rounded_slot_plate", "gmsh-occ", "m", "plate with a round-ended slot and a filleted pocket floor", 0.1)
def _(occ):
    import gmsh
    b = occ.addBox(0, 0, 0, 2.0, 1.2, 0.3)
    slot = occ.addBox(0.4, 0.5, -0.1, 0.6, 0.2, 0.5)
    c1 = occ.addCylinder(0.4, 0.6, -0.1, 0, 0, 0.5, 0.1)
    c2 = occ.addCylinder(1.0, 0.6, -0.1, 0, 0, 0.5, 0.1)
    pocket = occ.addBox(1.3, 0.3, 0.15, 0.5, 0.6, 0.3)
    out, _ = occ.cut([(3, b)], [(3, slot), (3, c1), (3, c2), (3, pocket)])
    occ.synchronize()
    vol = out[0][1]
    ed = [e for e in sorted(set(edges_of(occ, [(3, vol)])))
          if abs(gmsh.model.occ.getBoundingBox(1, e)[2] - 0.15) < 1e-6 and abs(gmsh.model.occ.getBoundingBox(1, e)[5] - 0.15) < 1e-6]
    occ.fillet([vol], ed, [0.05])


# ----------------------------------------------------------------------------------------------------------------
# Exporters (CAD-like: per-facet or per-chunk corners, noise, float32, -0.0)

def perturb(P, Z, rng, L, float32):
    """CAD-like copies of the points P (k, 3) whose exact coordinates are Z. Doubles: moved by a relative noise
    log-uniform in [1e-16, 1e-9] of L (the bounding-box diagonal). Float32: rounded, then a third of the copies
    one ulp up in one coordinate (doubles that differed by such noise round to neighbouring floats), where that
    ulp is below 1e-7 L (the weld tolerance the issue states). Exact zeros become -0.0 half the time."""
    if float32:
        Q = P.astype(np.float32)
        axis = rng.integers(0, 3, len(Q))
        rows = np.where(rng.random(len(Q)) < 1 / 3)[0]
        q = Q[rows, axis[rows]]
        nq = np.nextafter(q, np.float32(np.inf))
        ok = (nq.astype(float) - q.astype(float)) < 1e-7 * L
        Q[rows[ok], axis[rows[ok]]] = nq[ok]
        Q = Q.astype(float)
        keep = Z == 0.0
        Q[keep] = np.where(rng.random(keep.sum()) < 0.5, -0.0, Q[keep])
        return Q
    eps = 10.0 ** rng.uniform(-16, -9, size=(len(P), 1))
    Q = P + eps * L * rng.uniform(-1, 1, size=P.shape)
    zero = Z == 0.0
    Q[zero] = np.where(rng.random(zero.sum()) < 0.5, -0.0, 0.0)
    return Q


def noisy_corners(V, F, rng, L, chunk=None, float32=False):
    """Corner coordinates (m, 3, 3) written per facet (chunk None), or a vertex list and faces written per
    chunk of `chunk` triangles with a vertex list of its own (OBJ), each copy perturbed as `perturb` says."""
    m = len(F)
    if chunk is None:
        P = V[F].reshape(-1, 3)
        return perturb(P, P, rng, L, float32).reshape(m, 3, 3), None
    verts, faces, base = [], [], 0
    for s in range(0, m, chunk):
        used, inv = np.unique(F[s:s + chunk], return_inverse=True)
        verts.append(perturb(V[used], V[used], rng, L, float32)); faces.append(inv.reshape(-1, 3) + base)
        base += len(used)
    return np.concatenate(verts), np.concatenate(faces)


def facet_normals(P):
    n = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True); ln[ln == 0] = 1
    return n / ln


def write_stl_binary(path, P, header=b"", trailing=b""):
    P32 = P.astype(np.float32)
    n = facet_normals(P32.astype(float)).astype(np.float32)
    rec = np.zeros(len(P), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["n"] = n; rec["v"] = P32
    head = (header or b"binary STL written by sphheat tests/corpus/make_corpus.py").ljust(80, b" ")[:80]
    with open(path, "wb") as f:
        f.write(head); f.write(struct.pack("<I", len(P))); f.write(rec.tobytes()); f.write(trailing)


def fmt(x):
    return repr(float(x))


def write_stl_ascii(path, P, groups, names, float32=False):
    """One `solid NAME` block per group (bodies), doubles at full precision or float32 values."""
    if float32:
        f9 = lambda x: "%.9g" % x if x != 0 or math.copysign(1, x) > 0 else "-0"
    else:
        f9 = fmt
    n = facet_normals(P)
    out = []
    for g, nm in enumerate(names):
        out.append(f"solid {nm}\n")
        for t in np.where(groups == g)[0]:
            out.append("  facet normal %.6e %.6e %.6e\n    outer loop\n" % tuple(n[t]))
            for k in range(3):
                out.append("      vertex %s %s %s\n" % tuple(f9(v) for v in P[t, k]))
            out.append("    endloop\n  endfacet\n")
        out.append(f"endsolid {nm}\n")
    Path(path).write_text("".join(out))


def write_obj(path, Vw, Fw, groups, names, normals=True):
    lines = ["# OBJ written by sphheat tests/corpus/make_corpus.py (per-chunk vertex lists, as CAD exporters write faces)\n"]
    lines += ["v %s %s %s\n" % tuple(repr(float(v)) for v in p) for p in Vw]
    if normals:
        nn = facet_normals(Vw[Fw])
        lines += ["vn %.6f %.6f %.6f\n" % tuple(v) for v in nn]
    for g, nm in enumerate(names):
        lines.append(f"o {nm}\n")
        for t in np.where(groups == g)[0]:
            a, b, c = Fw[t] + 1
            lines.append(f"f {a}//{t + 1} {b}//{t + 1} {c}//{t + 1}\n" if normals else f"f {a} {b} {c}\n")
    Path(path).write_text("".join(lines))


def write_all(out, name, bodies, rng, formats=("stl", "ascii.stl", "obj")):
    """Writes the bodies as separate shells into each format; returns the file names."""
    V = np.concatenate([b[0] for b in bodies])
    offs = np.cumsum([0] + [len(b[0]) for b in bodies])
    F = np.concatenate([b[1] + o for b, o in zip(bodies, offs)])
    groups = np.concatenate([np.full(len(b[1]), k) for k, b in enumerate(bodies)])
    names = [f"body{k + 1}" for k in range(len(bodies))] if len(bodies) > 1 else [name]
    L = float(np.linalg.norm(np.ptp(V, axis=0)))
    files = {}
    if "stl" in formats:
        P, _ = noisy_corners(V, F, rng, L, float32=True)
        write_stl_binary(out / f"{name}.stl", P); files["stl"] = f"{name}.stl"
    if "ascii.stl" in formats:
        f32 = bool(rng.random() < 0.5)
        P, _ = noisy_corners(V, F, rng, L, float32=f32)
        write_stl_ascii(out / f"{name}.ascii.stl", P, groups, names, float32=f32)
        files["ascii.stl"] = f"{name}.ascii.stl"
    if "obj" in formats:
        Vw, Fw = noisy_corners(V, F, rng, L, chunk=max(4, min(int(rng.integers(40, 200)), min(len(b[1]) for b in bodies) // 3)))
        write_obj(out / f"{name}.obj", Vw, Fw, groups, names, normals=bool(rng.random() < 0.5))
        files["obj"] = f"{name}.obj"
    if name in EXTRA_FORMATS:  # PLY and OFF (issue 17 asks for them too), with their own noise stream
        rng2 = np.random.default_rng(zlib.crc32((name + ".ply").encode()))
        Vw, Fw = noisy_corners(V, F, rng2, L, chunk=max(4, min(len(b[1]) for b in bodies) // 3), float32=True)
        write_ply(out / f"{name}.ply", Vw, Fw); files["ply"] = f"{name}.ply"
        Vw, Fw = noisy_corners(V, F, rng2, L, chunk=max(4, min(len(b[1]) for b in bodies) // 3))
        write_off(out / f"{name}.off", Vw, Fw); files["off"] = f"{name}.off"
    return files


EXTRA_FORMATS = ["torus", "hex_nut", "occ_filleted_box", "two_boxes_apart"]


def write_ply(path, Vw, Fw):
    """Binary little-endian PLY, float32 vertices, uchar-int face lists (as mesh tools write it)."""
    head = ("ply\nformat binary_little_endian 1.0\ncomment written by sphheat tests/corpus/make_corpus.py\n"
            f"element vertex {len(Vw)}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {len(Fw)}\nproperty list uchar int vertex_indices\nend_header\n").encode()
    faces = np.zeros(len(Fw), dtype=[("n", "u1"), ("v", "<i4", 3)])
    faces["n"] = 3; faces["v"] = Fw
    Path(path).write_bytes(head + Vw.astype("<f4").tobytes() + faces.tobytes())


def write_off(path, Vw, Fw):
    lines = ["OFF\n", f"{len(Vw)} {len(Fw)} 0\n"] + ["%r %r %r\n" % tuple(float(x) for x in v) for v in Vw]
    lines += ["3 %d %d %d\n" % tuple(f) for f in Fw]
    Path(path).write_text("".join(lines))


# ----------------------------------------------------------------------------------------------------------------
# Broken files (and files that must build despite a quirk)

def grid_box(n=4, size=1.0):
    """A closed box surface whose faces are n x n grids (so single vertices can be moved)."""
    import manifold3d as mm
    c = mm.Manifold.cube((size, size, size)).refine(n)
    return mf_mesh(c)


def broken_files(out, rng):
    rows = []
    Vb, Fb = box_mesh((0, 0, 0), (20, 12, 8))
    L = float(np.linalg.norm(np.ptp(Vb, axis=0)))

    def stl(name, V, F, features, expect, may_warn="", **kw):
        P, _ = noisy_corners(V, F, rng, L, float32=True)
        write_stl_binary(out / f"{name}.stl", P, **kw)
        rows.append(dict(name=name, kernel="numpy", unit="mm", features=features, files={"stl": f"{name}.stl"},
                         primary=f"{name}.stl", expect=list(expect), broken=True, bodies=1, V=V, F=F, may_warn=may_warn))

    sub = M().Manifold.cube((20, 12, 8)).refine(3)
    Vs, Fs = mf_mesh(sub)
    stl("broken_open", Vs, Fs[2:], "box with two triangles missing (a hole in the surface)",
        ("error", r"open|one triangle only"))
    # self-intersecting single shell: a refined box whose top-centre vertex is pushed through the bottom
    Vx = Vs.copy()
    top = np.where(np.isclose(Vx[:, 2], 8))[0]
    mid = top[np.argmin(np.linalg.norm(Vx[top, :2] - [10, 6], axis=1))]
    Vx[mid, 2] = -4.0
    stl("broken_self_intersecting", Vx, Fs, "one closed, consistently wound shell with a vertex pushed through the opposite face",
        ("error", r"intersect"))
    V2 = np.concatenate([Vb, Vb + [20, 12, 0]]); F2 = np.concatenate([Fb, Fb + 8])
    stl("broken_nonmanifold_edge", V2, F2, "two boxes sharing one edge (an edge on four triangles)",
        ("error", r"non-manifold|more than two triangles"))
    Ff = Fs.copy(); Ff[5] = Ff[5][::-1]
    stl("broken_one_flipped", Vs, Ff, "box with one triangle wound the wrong way", ("error", r"inconsistent|wound|orientation"))
    stl("inward_wound", Vs, Fs[:, ::-1], "box wound inward everywhere (every normal points in)",
        ("warns", r"inward|flip"))
    stl("trailing_bytes", Vs, Fs, "binary STL followed by 37 trailing bytes", ("builds", ""), may_warn="trailing|bytes", trailing=b"\x00" * 17 + b"exporter trailer\n\x00\x00\x00")
    stl("header_solid", Vs, Fs, "binary STL whose 80-byte header begins with 'solid'", ("builds", ""),
        header=b"solid part exported by a CAD system (binary)")
    # zero-area (repeated corner; collinear corners on an edge) and duplicate triangles
    e0 = Fs[0]
    midp = (Vs[e0[0]] + Vs[e0[1]]) / 2
    Vz = np.concatenate([Vs, [midp]])
    extra = np.array([[e0[0], e0[0], e0[1]], [e0[0], len(Vs), e0[1]]])
    Fz = np.concatenate([Fs, extra, Fs[[3, 7, 11]]])
    stl("degenerate_and_duplicate", Vz, Fz, "box with 2 zero-area triangles (a repeated corner; three collinear corners) and 3 duplicated triangles",
        ("builds", ""), may_warn="zero-area|degenerate|duplicate|dropp")
    return rows


# ----------------------------------------------------------------------------------------------------------------

def round2(x):
    e = math.floor(math.log10(x))
    return round(x / 10 ** e, 1) * 10 ** e


def spacings(volume_m3, dx_given):
    if dx_given:
        return [dx_given, round2(dx_given / (N_HIGH / N_LOW) ** (1 / 3))]
    return [round2((volume_m3 / N_LOW) ** (1 / 3)), round2((volume_m3 / N_HIGH) ** (1 / 3))]


def solid_figures(bodies, scale):
    """Area and volume (m^2, m^3) of the solid the bodies make (their union when they overlap or touch)."""
    mm = M()
    try:
        sol = None
        for V, F in bodies:
            m = mm.Manifold(mm.Mesh64(np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.uint64)))
            sol = m if sol is None else sol + m
        if sol.status() == mm.Error.NoError and not sol.is_empty():
            return sol.surface_area() * scale ** 2, sol.volume() * scale ** 3
    except Exception:
        pass
    return sum(area(V, F) for V, F in bodies) * scale ** 2, sum(signed_volume(V, F) for V, F in bodies) * scale ** 3


def generate(out, only=None):
    out = Path(out); out.mkdir(parents=True, exist_ok=True)
    gm = None
    rows = []
    t0 = time.time()
    names = [n for n in PARTS if not only or n in only]
    for i, name in enumerate(names):
        p = PARTS[name]
        if p["kernel"] == "gmsh-occ" and gm is None:
            gm = G(); gm.initialize(["-noenv"], readConfigFiles=False); gm.option.setNumber("General.Terminal", 0)
            gm.option.setNumber("General.NumThreads", 1)
        bodies = p["build"]()
        scale = 1e-3 if p["unit"] == "mm" else 1.0
        rng = np.random.default_rng(zlib.crc32(name.encode()))
        files = write_all(out, name, bodies, rng)
        a, v = solid_figures(bodies, scale)
        fmts = list(files)
        primary = files[fmts[i % 3]]
        rows.append(dict(name=name, kernel=p["kernel"], unit=p["unit"], scale=scale, features=p["features"],
                         files=files, primary=primary, bodies=len(bodies), n_triangles=int(sum(len(b[1]) for b in bodies)),
                         area=a, volume=v, dx=spacings(v, p["dx"]), expect=list(p["expect"]), may_warn=p["may_warn"],
                         broken=False))
    if gm is not None:
        gm.finalize()
    if not only or any(n not in PARTS for n in only):
        rng = np.random.default_rng(17)
        for r in broken_files(out, rng):
            V, F = r.pop("V"), r.pop("F")
            if only and r["name"] not in only:
                continue
            r.update(scale=1e-3, n_triangles=int(len(F)), area=area(V, F) * 1e-6, volume=abs(signed_volume(V, F)) * 1e-9)
            r["dx"] = spacings(r["volume"], None)
            rows.append(r)
    for r in rows:
        r["area"] = float("%.6e" % r["area"]); r["volume"] = float("%.6e" % r["volume"])
        r["dx"] = [float("%.3g" % d) for d in r["dx"]]
    manifest = dict(generator="tests/corpus/make_corpus.py", n_low=N_LOW, n_high=N_HIGH, parts=rows)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    write_readme(out, rows)
    return manifest, time.time() - t0


def write_readme(out, rows):
    total = sum((out / f).stat().st_size for r in rows for f in r["files"].values())
    lines = ["# sphheat test-part corpus (issues 17 and 18)\n\n",
             "Generated by `tests/corpus/make_corpus.py` (deterministic; `python tests/corpus/make_corpus.py --out DIR`). "
             "Do not edit: regenerate.\n\n",
             "Each part is written three times: `NAME.stl` (binary, float32), `NAME.ascii.stl` (ASCII; doubles at full "
             "precision or float32 values) and `NAME.obj` (per-chunk vertex lists, with or without `vn`); "
             f"{', '.join(EXTRA_FORMATS)} also as `NAME.ply` (binary, float32) and `NAME.off`. Every copy of "
             "a vertex is moved by a relative noise of 1e-16 to 1e-9 of the bounding-box diagonal (near-duplicates, "
             "never bit-equal, as CAD exporters write them) and exact zeros are written as -0.0 half the time. "
             "Several bodies in one file are separate shells (one `solid`/`o` block each), not united.\n\n",
             "Read a part with `Solver.from_surface(path, dx, scale=SCALE)`; dx is in metres (after scale). "
             f"dx1 aims at about {N_LOW:,} particles and dx2 at about {N_HIGH:,} (dx^3 = V / N). "
             "`primary` is the file the tests use for that part. `manifest.json` holds the same table for the tests, "
             "with areas and volumes (m^2, m^3) of the tessellated solid (the union, for shells that overlap or touch).\n\n",
             "Expected: `builds`; `builds with warning: /regex/`; `error: /regex/` (a ValueError whose message matches). "
             "`may warn` lists warnings allowed but not required (dropped tips under refinement; bodies listed).\n\n",
             f"{len(rows)} parts, {sum(len(r['files']) for r in rows)} files, {total / 1e6:.1f} MB.\n\n",
             "In the dx columns, ~N is V / dx^3, the particle count the spacing aims at (a lattice fill gives about that; "
             "`baseline.txt` has the counts measured on main where the cloud builds).\n\n",
             "| part | kernel | features | unit | scale | bodies | triangles | primary | dx1 (m) | dx2 (m) | expected |\n",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"]
    for r in rows:
        kind, rx = r["expect"]
        exp = {"builds": "builds", "warns": f"builds with warning: /{rx}/", "error": f"error: /{rx}/"}[kind]
        if r.get("may_warn"):
            exp += f" (may warn: /{r['may_warn']}/)"
        lines.append(f"| {r['name']} | {r['kernel']} | {r['features']} | {r['unit']} | {r['scale']:g} | {r['bodies']} | "
                     f"{r['n_triangles']} | {r['primary']} | {r['dx'][0]:.3g} (~{r['volume'] / r['dx'][0] ** 3:,.0f}) | "
                     f"{r['dx'][1]:.3g} (~{r['volume'] / r['dx'][1] ** 3:,.0f}) | {exp} |\n")
    (out / "README.md").write_text("".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="corpus")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--manifest", help="also write the manifest JSON here (tests/corpus/manifest.json)")
    a = ap.parse_args(argv)
    manifest, sec = generate(a.out, a.only)
    if a.manifest:
        Path(a.manifest).write_text(json.dumps(manifest, indent=1) + "\n")
    print(f"{len(manifest['parts'])} parts written to {a.out} in {sec:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
