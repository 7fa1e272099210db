"""Per corpus case (PART:K, K the spacing index of tests/corpus/manifest.json): sum of boundary_areas over the
manifest's area, and the convection patch test of tests/python/test_corpus.py (its max relative error), with the
stencil route counts. ``python examples/corpus_areas.py occ_sensor_housing:0 ... [--corpus /tmp/corpus]``
(docs/developer/boundary-areas.md)."""
import argparse
import sys, json, warnings
import numpy as np
import sphheat_core as sh
M=json.load(open('tests/corpus/manifest.json'))
P={p['name']:p for p in M['parts']}
def _exact(X):
    c = X.mean(axis=0); L = np.ptp(X, axis=0).max() / 2
    x, y, z = ((X - c) / L).T
    T = x * x + 2 * y * y - 3 * z * z + x * y + 0.5 * y * z + x + 2.0
    g = np.c_[2 * x + y + 1, 4 * y + x + 0.5 * z, -6 * z + 0.5 * y] / L
    return T, g
ap = argparse.ArgumentParser()
ap.add_argument("cases", nargs="+")
ap.add_argument("--corpus", default="/tmp/corpus")
a = ap.parse_args()
for arg in a.cases:
    name,k=arg.split(':'); k=int(k); p=P[name]
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        s=sh.Solver.from_surface(f"{a.corpus}/{p['primary']}",p['dx'][k],scale=p['scale'])
    s.set_material(rho=1.0,c=1.0,conductivity=1.0)
    ar=np.asarray(s.boundary_areas)
    rc=s.positive_stencils()['route_counts']
    T, g = _exact(np.asarray(s.positions))
    part, patch, normal = (np.asarray(a_) for a_ in s.boundary_membership)
    for j, pname in enumerate(s.patch_names):
        sel = np.where(patch == j)[0]
        where = {int(i): m for i, m in zip(part[sel], sel)}
        idx = np.asarray(s.patch_particles(pname))
        n = normal[[where[int(i)] for i in idx]]
        s.set_convection(pname, alpha=1.0, ambient=T[idx] + np.einsum("ij,ij->i", g[idx], n))
    s.temperature = np.zeros(s.n_particles)
    try:
        s.solve_steady(linear_solver="direct")
        err = np.abs(np.asarray(s.temperature) - T).max() / np.abs(T).max()
    except Exception as e: err=str(e)[:80]
    print(f"{name}:{k} area {ar.sum()/p['area']-1:+.4%} patchR {err} routes {[v for v in rc.values()]}", flush=True)
