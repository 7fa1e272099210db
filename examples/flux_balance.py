"""Where an imposed flux goes: the positive scheme's own heat balance, on a box and under refinement.

    python examples/flux_balance.py [--dx 0.2 0.1 0.05] [--h-over-dx 1.5]

The positive scheme's rate at particle i is ``(rho c)_i dT_i/dt = sum_j w_ij (T_j - T_i) +
sum_m beta_m kappa_m``: a pointwise approximation of ``div(k grad T)``, exact for quadratics, in
which the particle volumes do not appear. Its stencils are not symmetric, so ``sum_i V_i (A T +
b)_i`` is not the boundary integral of the flux. What is conserved is ``sum_i y_i (rho c)_i T_i``
with ``y`` the left null vector of the conduction matrix ``L`` (``L_ij = w_ij``, ``L_ii = -sum_j
w_ij``): ``y^T L = 0`` exists, is positive and unique up to scale (Perron-Frobenius: ``L`` is
irreducible with non-negative off-diagonal and zero row sums). Then

    d/dt sum_i y_i (rho c)_i T_i = sum_m a_m q_m,   a_m = y_i beta_m / k,

so ``y`` is the scheme's volume of each particle and ``a_m`` the area its membership carries. For a
quadratic ``u`` the rows give ``sum_i y_i div(k grad u)(x_i) = sum_m a_m k n_m . grad u(x_i)``: a
discrete divergence theorem. With ``u = x`` and ``u = x^2/2`` on a box ``[0, L]^3`` it fixes the
discrete area of each face to ``sum y / L`` exactly: normalised to the box's volume, every face has
its true area, for any quadratic-exact stencil (compact or fixed).

The script imposes q = 1 W/m^2 on the face x- of the unit cube (1 W in, every other face insulated)
and prints, per support and dx:

* ``V.b``: ``sum_i V_i (rho c)_i b_i`` with the solver's (uniform) volumes, the figure the steady
  solver's message used to quote (2.88 W compact, 1.99 W fixed at dx = 0.2);
* ``y.b``: the same with the scheme's conserved volumes ``y`` scaled to the box's volume (W);
* ``drift``: ``y.b / sum y (rho c)``, the exact rate at which the scheme's mean temperature rises
  (K/s, want 1);
* ``|y - trap|``: the largest difference between ``y`` and the trapezoidal volumes (both summing
  to 1), relative to ``dx^3``.

With ``--heat-sink DX_MM ...`` it also takes the heat sink of examples/heat_sink (24 W through the
base, every other face insulated here) and prints the scheme's base area and the rate at which
its mean temperature rises, both against the true ones (1200 mm^2; 24 W / (rho c V) =
0.8230 K/s): the flux on the base alone is not the normal derivative of a quadratic, so there
the discrete measure is not exact.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import sphheat_core as sh


def conserved_volumes(s: sh.Solver, total: float | None = None) -> np.ndarray:
    """The left null vector y of the conduction matrix of the positive scheme, y^T L = 0, scaled
    so that sum(y) = total (default: the sum of the solver's volumes). Every particle must carry
    a stencil (no temperature boundaries)."""
    w = s.positive_stencils()["weights"].tocsr()
    n = w.shape[0]
    lap = (w - sp.diags(np.asarray(w.sum(axis=1)).ravel())).T.tolil()
    # L^T y = 0 has a one-dimensional solution set; replace one equation by sum(y) = total.
    lap[0, :] = np.ones(n)
    rhs = np.zeros(n)
    rhs[0] = s.volumes.sum() if total is None else total
    y = spla.spsolve(lap.tocsc(), rhs)
    return y


def membership_areas(s: sh.Solver, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The area a_m = y_i beta_m / k that each boundary membership carries (isotropic, uniform
    conductivity k), and each membership's patch id."""
    beta = s.positive_stencils()["beta"]
    part, patch, _ = s.boundary_membership
    part = np.asarray(part)
    k = np.asarray(s.conductivity).reshape(-1)[0]
    return y[part] * beta / k, np.asarray(patch)


def box_face_figures(dx: float, support: str, h_over_dx: float = 1.5) -> dict:
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=dx, support=support, h_over_dx=h_over_dx)
    s.set_flux("x-", 1.0)
    _, b = s.semi_discrete_operator()
    rc = s.rho * s.c
    y = conserved_volumes(s, total=1.0)
    trap = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=dx, volumes="trapezoid").volumes
    a, patch = membership_areas(s, y)
    names = list(s.patch_names)
    area = {names[p]: float(a[patch == p].sum()) for p in range(len(names))}
    return {
        "dx": dx, "support": support, "n": s.n_particles,
        "v_dot_b": float(s.volumes @ (rc * b)),
        "y_dot_b": float(y @ (rc * b)),
        "drift": float(y @ (rc * b) / (y @ rc)),
        "y_vs_trap": float(np.abs(y - trap).max() / dx**3),
        "area_x-": area["x-"], "area_y-": area["y-"],
    }


def heat_sink_figures(dx_mm: float, support: str, h_over_dx: float = 1.5) -> dict:
    """The heat sink (examples/heat_sink/make_heat_sink.py, in mm) with q = 2e4 W/m^2 on the base
    (24 W) and every other face insulated: the scheme's base area and mean-rise rate against the
    true ones, and the ratio y / V of the conserved to the particle volumes in the base plate
    (z < 5 mm) and in the fins (z > 5 mm)."""
    import tempfile
    from pathlib import Path

    from heat_sink import make_heat_sink

    with tempfile.TemporaryDirectory() as tmp:
        stl = make_heat_sink.write(Path(tmp) / "heat_sink.stl")
        s = sh.Solver.from_surface(str(stl), dx_mm * 1e-3, scale=1e-3, feature_angle=30, support=support,
                                   h_over_dx=h_over_dx)
    rho, c, k, q = 2700.0, 900.0, 200.0, 2.0e4
    s.set_material(rho, c, k)
    s.set_flux(["base"], q)
    _, b = s.semi_discrete_operator()
    y = conserved_volumes(s)
    a, patch = membership_areas(s, y)
    base = list(s.patch_names).index("base")
    z = s.positions[:, 2]
    true_rate = q * 1.2e-3 / (rho * c * 1.2e-5)
    return {"dx_mm": dx_mm, "support": support, "n": s.n_particles, "volume_mm3": 1e9 * s.volumes.sum(),
            "base_area_mm2": 1e6 * float(a[patch == base].sum()),
            "rate_ratio": float(y @ b / y.sum() / true_rate),
            "v_rate_ratio": float(s.volumes @ b / s.volumes.sum() / true_rate),
            "y_over_v_plate": float(y[z < 5e-3 - 1e-9].sum() / s.volumes[z < 5e-3 - 1e-9].sum()),
            "y_over_v_fins": float(y[z > 5e-3 + 1e-9].sum() / s.volumes[z > 5e-3 + 1e-9].sum())}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.2, 0.1, 0.05])
    ap.add_argument("--h-over-dx", type=float, default=1.5)
    ap.add_argument("--support", nargs="+", default=["compact", "fixed"])
    ap.add_argument("--heat-sink", type=float, nargs="*", default=[], metavar="DX_MM")
    args = ap.parse_args(argv)
    print(f"unit cube, q = 1 W/m^2 on x- (1 W), h = {args.h_over_dx} dx")
    print(f"{'support':>8} {'dx':>6} {'N':>6} {'V.b W':>8} {'y.b W':>18} {'drift K/s':>18} {'|y-trap|/dx^3':>14} {'area x-':>18}")
    rows = []
    for support in args.support:
        for dx in args.dx:
            r = box_face_figures(dx, support, args.h_over_dx)
            rows.append(r)
            print(f"{support:>8} {dx:6g} {r['n']:6d} {r['v_dot_b']:8.4f} {r['y_dot_b']:18.15f} {r['drift']:18.15f} "
                  f"{r['y_vs_trap']:14.3g} {r['area_x-']:18.15f}")
    if args.heat_sink:
        print("heat sink, 24 W through the base (1200 mm^2), other faces insulated; true rise 0.8230 K/s")
        print(f"{'support':>8} {'dx mm':>6} {'N':>7} {'base area mm^2':>15} {'rise/true':>10} {'V.b/true':>9} "
              f"{'y/V plate':>10} {'y/V fins':>9}")
    for dx_mm in args.heat_sink:
        for support in args.support:
            r = heat_sink_figures(dx_mm, support, args.h_over_dx)
            rows.append(r)
            print(f"{support:>8} {dx_mm:6g} {r['n']:7d} {r['base_area_mm2']:15.2f} {r['rate_ratio']:10.5f} "
                  f"{r['v_rate_ratio']:9.5f} {r['y_over_v_plate']:10.4f} {r['y_over_v_fins']:9.4f}")
    return rows


if __name__ == "__main__":
    main()
