"""Runs every part of the shared corpus (CORPUS, default $SPHHEAT_CORPUS_DIR or ./corpus) at both of its spacings with
surface_cloud (or, with --solver, Solver.from_surface) and the defaults, and counts the results that
match the manifest's expectation. Run: python tests/python/surface_corpus_run.py [--solver] [CORPUS]"""
import json, os, re, sys, time, warnings
import sphheat_core as sh
solver = "--solver" in sys.argv
root = next((a for a in sys.argv[1:] if not a.startswith("--")), os.environ.get("SPHHEAT_CORPUS_DIR", "corpus"))
m = json.load(open(root + "/manifest.json"))
ok = total = 0
for p in m["parts"]:
    for dx in p["dx"]:
        total += 1
        path = root + "/" + p["primary"]
        exp, rx0 = p["expect"][0], p["expect"][1] or "."
        t = time.time()
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            try:
                if solver:
                    sh.Solver.from_surface(path, dx, scale=p["scale"])
                else:
                    sh.surface_cloud(path, dx, scale=p["scale"])
                res, msg = "builds", "; ".join(str(x.message)[:120] for x in w)
            except Exception as e:
                res, msg = "error", str(e)[:300]
        good = False
        if exp.startswith("error"):
            rx = rx0
            good = res == "error" and re.search(rx, msg.replace(path, "")) is not None
        elif exp.startswith("builds with warning") or (exp.startswith("warn")):
            rx = rx0
            good = res == "builds" and re.search(rx, msg) is not None
        else:
            good = res == "builds"
        ok += good
        print(f"{'OK ' if good else 'BAD'} {p['name']:28s} dx={dx:<8g} {res:6s} {time.time()-t:6.2f}s {msg[:250] if not good or res=='error' else ''}")
print(f"{ok}/{total} as expected")
