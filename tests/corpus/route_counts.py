"""Prints the positive scheme's stencil routes per corpus part and spacing, as a Markdown table.

Usage: python tests/corpus/route_counts.py CORPUS   (a directory made by tests/corpus/make_corpus.py --out CORPUS)
"""
from pathlib import Path
import json, sys, time, warnings, numpy as np, sphheat_core as sh
warnings.simplefilter("ignore")
M = json.load(open(str(Path(__file__).resolve().parent / "manifest.json")))
rows = []
print("| part | spacing | particles | compact | full_2h | lp | wedge | grown | first_order | s |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for p in M["parts"]:
    if p["broken"]: continue
    for k, dx in enumerate(p["dx"]):
        t0 = time.perf_counter()
        try:
            s = sh.Solver.from_surface(str(Path(sys.argv[1]) / p["primary"]), dx, scale=p["scale"])
            s.set_material(rho=1.0, c=1.0, conductivity=1.0)
            st = s.positive_stencils()
            rc = st["route_counts"]
            rows.append((p["name"], k + 1, s.n_particles, rc, time.perf_counter() - t0))
        except Exception as e:
            rows.append((p["name"], k + 1, 0, str(e)[:60], time.perf_counter() - t0))
        r = rows[-1]
        print(f"| {r[0]} | dx{r[1]} | {r[2]} | " + (" | ".join(str(r[3][x]) for x in ["compact","full_2h","lp","wedge","grown","first_order"]) if isinstance(r[3], dict) else r[3]) + f" | {r[4]:.1f} |", flush=True)
