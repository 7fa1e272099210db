"""Rightmost eigenvalues of the paper scheme's semi-discrete operator: where it grows, and how fast.

The scheme of Xiao, Zhang & Ping (2014), as implemented, is the linear ODE ``dT/dt = A T + b``
(``s.semi_discrete_operator()``). The heat equation it approximates is dissipative: on the cube
``[-1, 1]^3`` (``rho = c = lambda = 1``) its rightmost eigenvalue is

- case N (flux on every face; ``A`` is the same as for an insulated body, the flux only enters
  ``b``): ``0``, the constant mode; every other eigenvalue is negative;
- case R (convection ``alpha = 1``, Biot 1, on every face): ``-3 mu_1^2 = -2.2205`` with
  ``mu_1 tan mu_1 = 1``, ``mu_1 = 0.86033``.

The discrete ``A`` has eigenvalues with *positive* real part: growing modes. This script measures
them and does not hide them. For each ``dx``, case (R, N) and type II treatment (``known``, the
paper's, and ``all``) it computes the rightmost eigenvalues of ``A``

- densely (``numpy.linalg.eig``) when ``N <= --dense-max`` (2000: ``dx = 0.2``, 1,331 particles),
  which also counts the eigenvalues with ``Re > 1e-9 rho(A)``;
- otherwise with ARPACK, ``scipy.sparse.linalg.eigs(A, k=6, which="LR")`` (``--ncv``, ``--tol``,
  ``--maxiter``), from a fixed random start vector;

and checks every returned eigenpair by its relative residual ``||A v - lambda v|| / (|lambda| ||v||)``.
For the rightmost one it reports where the mode lives: the share of ``|v|^2`` on each particle
class (interior, Dirichlet, type I = faces, type II = edges and corners) and on the particles
within ``2 dx`` of an edge (at least two coordinates with ``|x_k| >= 1 - 2 dx``), next to the share
of particles that zone holds (what a mode spread evenly would give), and the position of the
particle with the largest ``|v|``. The leading eigenvalues come in clusters of cube-symmetric
copies (often 2 or 3 equal to round-off), so that position is one of several equivalent images.
``e^{0.2 Re}`` is the growth factor of the mode over the paper's ``t_end = 0.2``.

Run:   python examples/stability.py [--dx 0.2 0.1 0.05] [--cases R N] [--type-ii known all]
                                    [--ncv 80] [--tol 1e-8] [--json stability.json]
Cost:  dx = 0.2 and 0.1 take about 3 minutes in all; each dx = 0.05 row takes 2-5 minutes
       (68,921 particles; A has 42M nonzeros with ``known``, 68M with ``all``; assembly 10-100 s,
       ARPACK 50-190 s, 600-2,200 products A v). The whole default run took 13 minutes on 2
       shared cores; one dx = 0.05 row alone peaks at 3.4 GB resident (``known``) and 10 GB
       (``all``, in the assembly).

Expected (measured; residuals <= 1e-8, leading eigenvalues all real; exact: R -2.2205, N 0):

    dx    N       case R known / all    case N known / all    e^{0.2 Re}
    0.2   1,331   +0.341 / +0.332       +0.345 / +0.486       1.07 - 1.10   (dense)
    0.1   9,261   +1.392 / +1.383       +1.396 / +1.869       1.32 - 1.45   (ARPACK)
    0.05  68,921  +5.616 / +5.620       +5.603 / +7.469       3.07 - 4.45   (ARPACK)

The growth rate scales like 1/dx^2 (Re dx^2 = 0.014 for R and N ``known``, 0.019 for N ``all``).
Dense at dx = 0.2 counts 214-464 of the 1,331 eigenvalues with Re > 0. The rightmost modes
carry 85-99.9 % of |v|^2 within 2 dx of an edge (a zone holding 57 %, 20 %, 6 % of the particles
at dx = 0.2, 0.1, 0.05).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
import scipy.sparse.linalg as sla
from scipy.optimize import brentq

import sphheat_core as sh

CLASS_NAMES = ("interior", "dirichlet", "type_i", "type_ii")
T_END = 0.2  # the paper's final time, for the growth factor e^{T_END Re(lambda)}


def exact_rightmost(case: str) -> float:
    """Rightmost eigenvalue of the exact operator on the cube: 0 (case N), -3 mu_1^2 (case R)."""
    if case == "N":
        return 0.0
    mu1 = brentq(lambda m: m * math.tan(m) - 1.0, 1e-6, math.pi / 2 - 1e-9)
    return -3.0 * mu1 ** 2


def near_edge_mask(x: np.ndarray, dx: float) -> np.ndarray:
    """Particles within 2 dx of an edge of [-1, 1]^3: two or more coordinates with |x_k| >= 1 - 2 dx."""
    return (np.abs(x) >= 1.0 - 2.0 * dx - 1e-9).sum(axis=1) >= 2


def residual(A, lam: complex, v: np.ndarray) -> float:
    """||A v - lambda v|| / (|lambda| ||v||)."""
    return float(np.linalg.norm(A @ v - lam * v) / (abs(lam) * np.linalg.norm(v)))


def dense_rightmost(A):
    """All eigenvalues of A (dense); returns (eigenvalues, eigenvectors, info)."""
    w, V = np.linalg.eig(A.toarray())
    return w, V, {"method": "dense"}


def arpack_rightmost(A, k: int, ncv: int, tol: float, maxiter: int, seed: int):
    """The k rightmost eigenvalues of A by ARPACK (which='LR'); partial results on non-convergence."""
    n = A.shape[0]
    count = [0]

    def matvec(x):
        count[0] += 1
        return A @ x

    op = sla.LinearOperator(A.shape, matvec=matvec, dtype=A.dtype)
    v0 = np.random.default_rng(seed).standard_normal(n)
    info = {"method": "arpack", "k": k, "ncv": ncv, "tol": tol, "maxiter": maxiter}
    try:
        w, V = sla.eigs(op, k=k, which="LR", ncv=min(ncv, n - 1), tol=tol, maxiter=maxiter, v0=v0)
        info["converged"] = len(w)
    except sla.ArpackNoConvergence as e:  # keep what did converge, and say so
        w, V = e.eigenvalues, e.eigenvectors
        info["converged"] = len(w)
    info["matvecs"] = count[0]
    return w, V, info


def analyse(case: str, dx: float, type_ii: str, args) -> dict:
    t0 = time.perf_counter()
    s = sh.paper_solver(case, dx=dx, type_ii=type_ii, scheme=args.scheme)
    A, _ = s.semi_discrete_operator()
    t_asm = time.perf_counter() - t0
    x = s.positions.copy()
    cls = np.asarray(s.particle_class).copy()
    rho_est = 2.0 / s.stable_dt()  # power-iteration estimate of rho(A)
    n = s.n_particles
    del s

    t0 = time.perf_counter()
    if n <= args.dense_max:
        w, V, info = dense_rightmost(A)
        rho = float(np.max(np.abs(w)))
        info["n_positive"] = int(np.sum(w.real > 1e-9 * rho))
    else:
        w, V, info = arpack_rightmost(A, args.k, args.ncv, args.tol, args.maxiter, args.seed)
        rho = rho_est
        info["n_positive"] = None
    t_eig = time.perf_counter() - t0

    row = {"dx": dx, "case": case, "type_ii": type_ii, "n": n, "nnz": int(A.nnz), "rho": rho,
           "rho_from": "eigvals" if info["method"] == "dense" else "2/stable_dt", "rho_power": rho_est,
           "exact_rightmost": exact_rightmost(case), "t_assemble": t_asm, "t_eig": t_eig, **info}
    if len(w) == 0:
        row.update(max_re=None, im=None)
        return row
    order = np.argsort(-w.real)
    top = order[: args.k]
    row["leading"] = [[float(w[i].real), float(w[i].imag), residual(A, w[i], V[:, i])] for i in top]
    i = order[0]
    v = V[:, i]
    p = np.abs(v) ** 2
    p /= p.sum()
    edge = near_edge_mask(x, dx)
    row.update(
        max_re=float(w[i].real), im=float(w[i].imag), residual=row["leading"][0][2],
        max_residual=max(r[2] for r in row["leading"]),
        growth_t_end=math.exp(T_END * w[i].real),
        fraction={name: float(p[cls == c].sum()) for c, name in enumerate(CLASS_NAMES)},
        fraction_near_edge=float(p[edge].sum()), share_near_edge=float(edge.mean()),
        argmax_position=[float(c) for c in x[np.argmax(p)]],
    )
    return row


HEADER = (f"{'dx':>5} {'case':>4} {'type_ii':>7} {'N':>6} {'nnz(A)':>9} {'method':>6} {'max Re':>9} "
          f"{'Im':>8} {'#Re>0':>6} {'exact':>7} {'rho(A)':>8} {'resid':>8} {'e^0.2Re':>7} "
          f"{'f_int':>6} {'f_I':>6} {'f_II':>6} {'f_edge':>6} {'(share)':>7} {'argmax|v|':>18} "
          f"{'t_asm s':>7} {'t_eig s':>7}")


def format_row(r: dict) -> str:
    if r.get("max_re") is None:
        return (f"{r['dx']:5.3g} {r['case']:>4} {r['type_ii']:>7} {r['n']:6d} {r['nnz']:9d} "
                f"{r['method']:>6}  nothing converged ({r.get('matvecs')} matvecs)  "
                f"t_asm {r['t_assemble']:.1f} s, t_eig {r['t_eig']:.1f} s")
    if r["n_positive"] is not None:
        npos = f"{r['n_positive']:6d}"
    else:  # ARPACK: only k were computed; say how many of them grow
        npos = f"{'>=' + str(sum(lead[0] > 0 for lead in r['leading'])):>6}"
    f = r["fraction"]
    pos = "(" + ",".join(f"{c:+.2f}" for c in r["argmax_position"]) + ")"
    return (f"{r['dx']:5.3g} {r['case']:>4} {r['type_ii']:>7} {r['n']:6d} {r['nnz']:9d} {r['method']:>6} "
            f"{r['max_re']:+9.4f} {r['im']:+8.1e} {npos} {r['exact_rightmost']:+7.4f} {r['rho']:8.2f} "
            f"{r['residual']:8.1e} {r['growth_t_end']:7.3f} {f['interior']:6.3f} {f['type_i']:6.3f} "
            f"{f['type_ii']:6.3f} {r['fraction_near_edge']:6.3f} {r['share_near_edge']:7.3f} {pos:>18} "
            f"{r['t_assemble']:7.1f} {r['t_eig']:7.1f}")


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.2, 0.1, 0.05])
    ap.add_argument("--cases", nargs="+", default=["R", "N"], choices=["R", "N"])
    ap.add_argument("--type-ii", nargs="+", default=["known", "all"], choices=["known", "all"])
    ap.add_argument("--scheme", default="paper", choices=["positive", "paper", "damped"])
    ap.add_argument("--dense-max", type=int, default=2000, help="dense eig up to this many particles")
    ap.add_argument("--k", type=int, default=6, help="ARPACK: number of eigenvalues")
    ap.add_argument("--ncv", type=int, default=80, help="ARPACK: Krylov basis size")
    ap.add_argument("--tol", type=float, default=1e-8, help="ARPACK: relative accuracy of Ritz values")
    ap.add_argument("--maxiter", type=int, default=3000, help="ARPACK: maximum restarts")
    ap.add_argument("--seed", type=int, default=0, help="ARPACK: seed of the start vector")
    ap.add_argument("--json", metavar="PATH", help="write the rows as JSON")
    args = ap.parse_args(argv)

    # h follows the scheme's default (1.0 dx for positive with compact supports, 1.5 dx otherwise):
    # read it from a coarse solver of the same scheme rather than assuming it.
    s = sh.paper_solver(args.cases[0], dx=0.5, scheme=args.scheme)
    h_over_dx = s.h / 0.5
    del s
    print(f"Rightmost eigenvalues of A in dT/dt = A T + b ({args.scheme} scheme, cube [-1,1]^3, h = {h_over_dx:g} dx)")
    print(f"exact rightmost: case R {exact_rightmost('R'):+.4f} (-3 mu_1^2, mu_1 tan mu_1 = 1), "
          f"case N {exact_rightmost('N'):+.4f} (constant mode)")
    print("#Re>0: eigenvalues with Re > 1e-9 rho(A) (dense; '>=m' for ARPACK: m of the k returned); "
          "rho(A): max|eig| (dense) or 2/stable_dt (ARPACK rows)")
    print("f_*: share of |v|^2 on interior, type I, type II particles; f_edge: within 2 dx of an edge, "
          "(share): fraction of particles there")
    print("resid: ||A v - lam v|| / (|lam| ||v||) of the rightmost pair\n")
    print(HEADER, flush=True)
    rows = []
    for dx in args.dx:
        for case in args.cases:
            for type_ii in args.type_ii:
                r = analyse(case, dx, type_ii, args)
                rows.append(r)
                print(format_row(r), flush=True)
    print("\nleading eigenvalues (Re, Im, residual) and ARPACK statistics:")
    for r in rows:
        extra = (f"; ARPACK {r['converged']}/{r['k']} converged, {r['matvecs']} matvecs, ncv {r['ncv']}, "
                 f"tol {r['tol']:g}" if r["method"] == "arpack" else "")
        lead = ", ".join(f"{a:+.5f}{b:+.0e}j ({c:.0e})" for a, b, c in r.get("leading", []))
        print(f"  dx {r['dx']:g} {r['case']} {r['type_ii']:>5}: {lead}{extra}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
        print(f"\nwrote {args.json}")
    return rows


if __name__ == "__main__":
    main()
