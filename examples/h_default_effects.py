"""What the default h (h_over_dx = 1.0 under compact supports, issue 9) changes besides the stencils.

At uniform conductivity the positive scheme's compact stencils on the lattice are those of
h = 1.5 dx, but several other outputs take h directly. This script measures, at h = 1.0 dx and
h = 1.5 dx (positive scheme, compact supports), each against an exact solution derived here:

1. variable conductivity (div lambda enters the stencils through a kernel sum at h):
   a. slab [0, 1] x [0, 0.5]^2, lambda = 1 + 0.5 x^2, T = 0 on x-, lambda dT/dx = q = 1 on x+,
      insulated elsewhere. Steady: lambda T' = q, so T = q sqrt(2) atan(x / sqrt(2)).
   b. cube [-1, 1]^3, lambda = 1 + 0.5 x^2, manufactured steady T = cos(0.7 x) cos(0.5 y) cos(0.3 z)
      with the source Q = -div(lambda grad T) = -(x T_x + lambda lap T), convection alpha = 2 on
      every face with the ambient Ta = T + lambda dT/dn / alpha that makes T exact.
   Max error over all particles relative to max abs(T).
2. flux() at Dirichlet particles: cube [-1, 1]^3 held at T = cos x cos y cos z on every face, the
   field set to it; max over the Dirichlet particles of abs(q - grad T) (lambda = 1), and on the
   interior for comparison.
3. the steady cosine-flux face of tests/python/test_varying_data.py (COSINE_ERRORS) at both h
   and both supports.

4. probes (interpolation over the particles within 2h of the point): `sphheat run` of case R
   (paper_r exact, dx = 0.2, euler, dt = 1e-3 to t = 0.05) with 40 probes at random points of
   the cube (seed 3), method.h_over_dx = 1.0 and 1.5; max abs(pk_interp - pk_exact) and
   abs(pk_nearest - pk_exact) in the last row. On the lattice at uniform conductivity T is the
   same at both h, so the difference is the interpolation's alone.

Run:  python examples/h_default_effects.py [--dx 0.1 0.05]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import sphheat_core as sh

R2 = np.sqrt(2.0)


def slab_variable(dx, h_over_dx):
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 0.5, 0.5), dx=dx, h_over_dx=h_over_dx, threads=1)
    x = s.positions[:, 0]
    s.set_material(rho=1.0, c=1.0, conductivity=1.0 + 0.5 * x**2)
    s.set_temperature("x-", 0.0)
    s.set_flux("x+", 1.0)
    s.solve_steady(tol=1e-13)
    exact = R2 * np.arctan(x / R2)
    return np.abs(s.temperature - exact).max() / np.abs(exact).max()


K = np.array([0.7, 0.5, 0.3])


def mms(x):
    c = np.cos(K * x)
    sn = np.sin(K * x)
    t = c.prod(axis=1)
    grad = np.stack([-K[0] * sn[:, 0] * c[:, 1] * c[:, 2], -K[1] * c[:, 0] * sn[:, 1] * c[:, 2],
                     -K[2] * c[:, 0] * c[:, 1] * sn[:, 2]], axis=1)
    lap = -(K**2).sum() * t
    return t, grad, lap


def cube_variable(dx, h_over_dx, alpha=2.0):
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=h_over_dx, threads=1)
    x = s.positions
    lam = 1.0 + 0.5 * x[:, 0] ** 2
    s.set_material(rho=1.0, c=1.0, conductivity=lam)
    t, grad, lap = mms(x)
    s.set_source(-(x[:, 0] * grad[:, 0] + lam * lap))
    for d, axis in enumerate("xyz"):
        for sign in (-1, 1):
            name = f"{axis}{'-' if sign < 0 else '+'}"
            p = s.patch_particles(name)
            # lambda dT/dn = alpha (Ta - T)  =>  Ta = T + lambda dT/dn / alpha
            s.set_convection(name, alpha, t[p] + lam[p] * sign * grad[p, d] / alpha)
    s.solve_steady(tol=1e-13)
    return np.abs(s.temperature - t).max() / np.abs(t).max()


def dirichlet_flux(dx, h_over_dx):
    s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx, h_over_dx=h_over_dx, threads=1)
    x = s.positions
    t = np.cos(x).prod(axis=1)
    grad = -np.sin(x) * np.cos(x[:, [1, 2, 0]]) * np.cos(x[:, [2, 0, 1]])
    for name in s.patch_names:
        p = s.patch_particles(name)
        s.set_temperature(name, t[p])
    s.temperature = t
    err = np.abs(s.flux() - grad).max(axis=1)
    fixed = np.asarray(s.particle_class) == 1
    return err[fixed].max(), err[~fixed].max()


def cosine_face(dx, h_over_dx, support):
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 0.5), dx=dx, h_over_dx=h_over_dx, threads=1, support=support)
    y = s.positions[s.patch_particles("x-"), 1]
    s.set_flux("x-", q=np.cos(np.pi * y))
    s.set_temperature("x+", value=0.0)
    s.solve_steady(tol=1e-12)
    k = np.pi
    x = s.positions
    exact = 1.0 / k * np.sinh(k * (1.0 - x[:, 0])) / np.cosh(k) * np.cos(k * x[:, 1])
    return np.abs(s.temperature - exact).max() / np.abs(exact).max()


PROBE_CASE = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = 0.2

[method]
h_over_dx = {h}

[[boundary]]
patches = "all"
kind = "convection"
alpha = 1.0
ambient = 0.0

[initial]
temperature = 1.0

[time]
t_end = 0.05
dt = 0.001

[output]
every = 1000
probes = [{probes}]
exact = "paper_r"
"""


def probes(h_over_dx, n=40, seed=3):
    pts = np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 3))
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "case.toml"
        case.write_text(PROBE_CASE.format(h=h_over_dx, probes=", ".join(f"[{x:.6f}, {y:.6f}, {z:.6f}]" for x, y, z in pts)))
        subprocess.run([shutil.which("sphheat"), "run", str(case), "--out", str(Path(tmp) / "out"), "--quiet"], check=True)
        lines = [line for line in (Path(tmp) / "out" / "probes.csv").read_text().splitlines() if line and line[0] != "#"]
    head = lines[0].split(",")
    last = dict(zip(head, map(float, lines[-1].split(","))))
    interp = np.array([last[f"p{k}_interp"] - last[f"p{k}_exact"] for k in range(n)])
    nearest = np.array([last[f"p{k}_nearest"] - last[f"p{k}_exact"] for k in range(n)])
    return np.abs(interp).max(), np.abs(interp).mean(), np.abs(nearest).max(), last["t"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.1, 0.05])
    ap.add_argument("--skip", nargs="*", default=[], choices=["slab", "cube", "flux", "cosine", "probes"])
    a = ap.parse_args()
    hs = (1.0, 1.5)
    for name, f in (("slab", slab_variable), ("cube", cube_variable)):
        if name in a.skip:
            continue
        errs = {(dx, h): f(dx, h) for dx in a.dx for h in hs}
        for h in hs:
            row = ", ".join(f"dx {dx:g}: {errs[dx, h]:.4e}" for dx in a.dx)
            rate = np.log(errs[a.dx[0], h] / errs[a.dx[-1], h]) / np.log(a.dx[0] / a.dx[-1]) if len(a.dx) > 1 else float("nan")
            print(f"variable lambda, {name}, h = {h:g} dx: max rel error {row}; order {rate:.2f}", flush=True)
    if "flux" not in a.skip:
        for dx in a.dx:
            for h in hs:
                fd, fi = dirichlet_flux(dx, h)
                print(f"flux() vs grad T, cube all Dirichlet, dx {dx:g}, h = {h:g} dx: Dirichlet max {fd:.4f}, "
                      f"other particles max {fi:.4f}", flush=True)
    if "cosine" not in a.skip:
        for support in ("compact", "fixed"):
            for h in hs:
                e = [cosine_face(dx, h, support) for dx in (0.1, 0.05)]
                print(f"cosine face, {support}, h = {h:g} dx: dx 0.1 {e[0]:.4e}, dx 0.05 {e[1]:.4e}, "
                      f"order {np.log2(e[0] / e[1]):.2f}", flush=True)


    if "probes" not in a.skip:
        for h in hs:
            worst, mean, near, t = probes(h)
            print(f"probes, case R dx 0.2, t = {t:g}, h = {h:g} dx: interpolated max {worst:.3e}, mean {mean:.3e}; "
                  f"nearest particle max {near:.3e}", flush=True)


if __name__ == "__main__":
    main()
