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

Probes (the probe interpolation radius is 2h) are measured through the CLI: see
docs/performance.md, "The default h".

Run:  python examples/h_default_effects.py [--dx 0.1 0.05]
"""

from __future__ import annotations

import argparse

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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.1, 0.05])
    ap.add_argument("--skip", nargs="*", default=[], choices=["slab", "cube", "flux", "cosine"])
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


if __name__ == "__main__":
    main()
