#!/usr/bin/env python3
"""The corpus table for the docs: per part and spacing, the particles, the patch-test errors (D: T prescribed on
every patch; R: convection with the per-particle ambient that makes T exact), the uniform-flux heat-balance
error, the build time, and the error if the cloud does not build.

Usage: python tests/corpus/run_corpus.py [--corpus DIR]   (default ./corpus) [--parts NAME ...] [--subset] [--spacings 1 2]
                                         [--welded] [--out table.md] [--json rows.json]
--welded runs on bit-exact welded copies of the files instead (corners merged within 1e-7 of the bounding-box
diagonal by tests/corpus/meshcheck.py, written as OBJ with full-precision doubles): it shows what comes after the
reading stage on a build that still merges only bit-equal vertices.
The build time is that of ``Solver.from_surface(path, dx, scale=...)`` with the defaults (cloud, neighbours,
stencils). "balance" is (rise of heat_content - q A t) / (q A t) under a uniform flux (tests/python/test_corpus.py).
"""
import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def exact(X):
    c = X.mean(axis=0)
    L = np.ptp(X, axis=0).max() / 2
    x, y, z = ((X - c) / L).T
    T = x * x + 2 * y * y - 3 * z * z + x * y + 0.5 * y * z + x + 2.0
    g = np.c_[2 * x + y + 1, 4 * y + x + 0.5 * z, -6 * z + 0.5 * y] / L
    return T, g


def patch_error(s, kind):
    """The patch-test error on a built solver: kind "D" (T prescribed on every patch) or "R" (convection with the
    per-particle ambient that makes T exact)."""
    T, g = exact(np.asarray(s.positions))
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    if kind == "D":
        s.set_temperature("all", value=T)
    else:
        part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
        for j, name in enumerate(s.patch_names):
            sel = np.where(patch == j)[0]
            where = {int(i): m for i, m in zip(part[sel], sel)}
            idx = np.asarray(s.patch_particles(name))
            n = normal[[where[int(i)] for i in idx]]
            s.set_convection(name, alpha=1.0, ambient=T[idx] + np.einsum("ij,ij->i", g[idx], n))
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady(linear_solver="direct")
    return np.abs(np.asarray(s.temperature) - T).max() / np.abs(T).max()


def balance_error(s, area):
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_flux("all", q=1.0)
    s.temperature = np.zeros(s.n_particles)
    h0 = s.heat_content()
    dt = 0.5 * s.stable_dt()
    s.advance(s.time + 5 * dt, dt)
    return (s.heat_content() - h0) / (area * 5 * dt) - 1.0


def run_case(sh, path, p, dx):
    row = dict(part=p["name"], features=p["features"], dx=dx, file=Path(path).name)
    t0 = time.time()
    try:
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            s = sh.Solver.from_surface(path, dx, scale=p["scale"])
        row["build_s"] = time.time() - t0
        row["n"] = s.n_particles
        row["warnings"] = [str(x.message) for x in w]
    except ValueError as e:
        row["build_s"] = time.time() - t0
        row["error"] = str(e)
        return row
    for key, fn in (("D", lambda: patch_error(s, "D")), ("R", lambda: patch_error(s, "R")),
                    ("balance", lambda: balance_error(s, p["area"]))):
        try:
            row[key] = fn()
        except Exception as e:  # a solve that fails is a result of the table, not a crash of it
            row[key + "_error"] = f"{type(e).__name__}: {e}"
    return row


def write_welded(meshcheck, src, dst):
    C, _ = meshcheck.read(src)
    V, F = meshcheck.weld(C, 1e-7)
    lines = ["v %r %r %r\n" % tuple(float(x) for x in v) for v in V] + ["f %d %d %d\n" % tuple(f + 1) for f in F]
    Path(dst).write_text("".join(lines))


def short(msg, n=150):
    msg = " ".join(msg.split())
    return msg if len(msg) <= n else msg[:n - 3] + "..."


def table(rows):
    out = ["| part | features | file | dx (m) | particles | D | R | balance | build (s) | expected | outcome |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        f = lambda key: f"{r[key]:.1e}" if key in r else ""
        outcome = ("error: " + short(r["error"])) if "error" in r else (
            "warns: " + short("; ".join(r["warnings"])) if r.get("warnings") else "builds")
        for key in ("D", "R", "balance"):
            if key + "_error" in r:
                outcome += f"; {key}: " + short(r[key + "_error"], 110)
        out.append(f"| {r['part']} | {r['features']} | {r['file']} | {r['dx']:.3g} | {r.get('n', '')} | {f('D')} | "
                   f"{f('R')} | {f('balance')} | {r['build_s']:.2f} | {r['expected']} | {outcome} |")
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--corpus", default="corpus")
    ap.add_argument("--parts", nargs="*")
    ap.add_argument("--subset", action="store_true", help="the CI subset of tests/python/test_corpus.py")
    ap.add_argument("--spacings", nargs="*", type=int, default=[1, 2])
    ap.add_argument("--welded", action="store_true", help="run on bit-exact welded copies (see above)")
    ap.add_argument("--out")
    ap.add_argument("--json", help="also write the rows as JSON here")
    a = ap.parse_args(argv)
    import sphheat_core as sh
    corpus = Path(a.corpus)
    manifest = json.loads((corpus / "manifest.json").read_text())
    parts = [p for p in manifest["parts"]]
    if a.subset:
        sys.path.insert(0, str(HERE.parent / "python"))
        from test_corpus import SUBSET, BROKEN
        parts = [p for p in parts if p["name"] in SUBSET + BROKEN]
    if a.parts:
        parts = [p for p in parts if p["name"] in a.parts]
    rows = []
    tmp = None
    if a.welded:
        import tempfile
        import meshcheck
        tmp = Path(tempfile.mkdtemp(prefix="welded-corpus-"))
    for p in parts:
        kind, rx = p["expect"]
        expected = {"builds": "builds", "warns": f"warns /{rx}/", "error": f"error /{rx}/"}[kind]
        for k in a.spacings:
            path = str(corpus / p["primary"])
            if tmp is not None:
                path = str(tmp / (p["name"] + ".obj"))
                if not Path(path).exists():
                    write_welded(meshcheck, corpus / p["primary"], path)
            r = run_case(sh, path, p, p["dx"][k - 1])
            r["expected"] = expected
            rows.append(r)
            print(f"{p['name']:28s} dx={r['dx']:.3g} N={r.get('n', '-')} D={r.get('D', float('nan')):.1e} "
                  f"R={r.get('R', float('nan')):.1e} bal={r.get('balance', float('nan')):.1e} {r['build_s']:.2f}s "
                  f"{short(r.get('error', '') or r.get('D_error', '') or r.get('R_error', ''), 110)}", file=sys.stderr, flush=True)
    text = table(rows)
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1, default=float) + "\n")


if __name__ == "__main__":
    sys.exit(main())
