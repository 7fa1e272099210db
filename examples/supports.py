"""Which stencil support is fastest at equal accuracy: the positive scheme's compact supports (the
smallest feasible stencil per particle) against fixed supports of 2h, on three bodies.

Problem: rho = c = lambda = 1, T(0) = 1, convection alpha = 1, Ta = 0 on the whole surface, to
t = 0.2, forward Euler at the provable step gershgorin_dt().
- ``lattice``: the cube [-1, 1]^3, spacing dx; exact solution sphheat_core.exact.case_r.
- ``jittered``: the same cube, every coordinate not on a face moved by up to 0.2 dx (seed 7).
- ``sphere``: the unit ball: lattice points with |x| < 1 - dx/2, Fibonacci points on the sphere
  at spacing about dx (volume dx^3/2 each, radial normals). Biot number alpha R / lambda = 1, so
  the roots of 1 - mu cot mu = Bi are mu_n = (n - 1/2) pi and the exact solution is
  T = sum_n C_n exp(-mu_n^2 t) sin(mu_n r) / (mu_n r), C_n = 2 (-1)^(n+1) / mu_n.

Prints, per body and support: set-up (construction + operator), the step, steps to t = 0.2, the
total, Re1/Re2 (paper eq. 17), non-zeros a row and the support used (median and largest h_i / dx).

Run:  python examples/supports.py [--dx 0.05] [--threads 2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import sphheat_core as sh

T_END = 0.2
BOX = dict(lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0))


def sphere_cloud(dx: float, h_over_dx: float, threads: int = 0, support: str = "compact") -> sh.Solver:
    """The unit ball: interior lattice points (|x| < 1 - dx/2) and Fibonacci points on the surface,
    one patch "surface" with outward radial normals."""
    g = np.arange(-1.0, 1.0 + 1e-9, dx)
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    x = x[np.linalg.norm(x, axis=1) < 1.0 - 0.5 * dx]
    m = int(round(4.0 * np.pi / dx**2))
    k = np.arange(m) + 0.5
    z = 1.0 - 2.0 * k / m
    phi = np.pi * (1.0 + 5.0**0.5) * k
    rho = np.sqrt(1.0 - z**2)
    surf = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    pos = np.concatenate([x, surf])
    vol = np.concatenate([np.full(len(x), dx**3), np.full(m, 0.5 * dx**3)])
    member = np.arange(len(x), len(pos))
    return sh.Solver(pos, vol, h_over_dx * dx, member, np.zeros(m, dtype=int), surf, ["surface"], threads=threads,
                     support=support)


def sphere_exact(x: np.ndarray, t: float, terms: int = 200) -> np.ndarray:
    """Exact T of the unit ball cooling at Bi = 1 from T = 1 (see the module docstring)."""
    r = np.linalg.norm(x, axis=1)
    out = np.zeros(len(x))
    for n in range(1, terms + 1):
        mu = (n - 0.5) * np.pi
        c = 2.0 * (-1) ** (n + 1) / mu
        out += c * np.exp(-mu * mu * t) * np.sinc(mu * r / np.pi)
    return out


def jittered_cube(dx, h_over_dx, threads=0, support="compact", jitter=0.2, seed=7):
    b = sh.Solver.box(**BOX, dx=dx, h_over_dx=h_over_dx)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    return sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names, threads=threads, support=support)


def build(body, dx, h_over_dx, threads, support):
    if body == "lattice":
        return sh.Solver.box(**BOX, dx=dx, h_over_dx=h_over_dx, threads=threads, support=support)
    if body == "jittered":
        return jittered_cube(dx, h_over_dx, threads, support)
    return sphere_cloud(dx, h_over_dx, threads, support)


def measure(body, dx, h_over_dx, threads, support) -> dict:
    t0 = time.perf_counter()
    s = build(body, dx, h_over_dx, threads, support)
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = np.ones(s.n_particles)
    dt = s.gershgorin_dt()
    setup = time.perf_counter() - t0
    n = int(np.ceil(T_END / dt - 1e-9))
    t1 = time.perf_counter()
    s.advance(T_END, T_END / n)
    run = time.perf_counter() - t1
    exact = sphere_exact(s.positions, T_END) if body == "sphere" else sh.exact.case_r(s.positions, T_END)
    re1, re2, _ = sh.error_measures(s.temperature, exact)
    a, _ = s.semi_discrete_operator()
    sup = s.positive_stencils()["support"]
    return dict(body=body, support=support, h_over_dx=h_over_dx, n=s.n_particles, setup=setup, step=run / n, steps=n,
                total=setup + run, re1=re1, re2=re2, nnz=a.nnz / a.shape[0], h_median=float(np.median(sup[sup > 0]) / dx), h_max=float(sup.max() / dx))


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--bodies", nargs="+", default=["lattice", "jittered", "sphere"])
    ap.add_argument("--configs", nargs="+", default=["compact:1.0", "fixed:1.0", "fixed:1.5"],
                    help="support:h_over_dx pairs (the defaults are compact:1.0 and fixed:1.5)")
    args = ap.parse_args(argv)
    rows = []
    print(f"dx = {args.dx}, {args.threads} threads, to t = {T_END} at dt = gershgorin_dt")
    print(f"{'body':<9} {'support':<8} {'h/dx':>5} {'N':>8} {'set-up s':>9} {'step ms':>8} {'steps':>6} {'total s':>8} "
          f"{'Re1 %':>8} {'Re2 %':>8} {'nnz/row':>7} {'median h_i/dx':>13} {'max h_i/dx':>10}")
    for body in args.bodies:
        for cfg in args.configs:
            support, h = cfg.split(":")
            r = measure(body, args.dx, float(h), args.threads, support)
            rows.append(r)
            print(f"{body:<9} {support:<8} {r['h_over_dx']:5.2f} {r['n']:8d} {r['setup']:9.3f} {1e3 * r['step']:8.3f} "
                  f"{r['steps']:6d} {r['total']:8.3f} {100 * r['re1']:8.4f} {100 * r['re2']:8.4f} {r['nnz']:7.1f} "
                  f"{r['h_median']:13.2f} {r['h_max']:10.2f}")
    return rows


if __name__ == "__main__":
    main()
