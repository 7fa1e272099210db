"""Heat balance of the paper's case N: unit flux into all six faces (area 24) of [-1, 1]^3.

    python examples/heat_balance.py [--scheme positive] [--support compact] [--dx 0.2 0.1 0.05]

Prints the heat gained per unit time, (sum V T(t) - sum V T(0)) / t, against the 24 entering. The
solver is the default one (uniform volumes dx^3, compact supports; ``--support fixed`` takes the
fixed 2h support of the positive scheme); the heat is weighted with trapezoidal volumes, the
cube's true cell volumes (half cells on faces), which the uniform ones over-count at the walls.
"""

import argparse

from sphheat_core.paper import paper_solver


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scheme", default="positive", choices=["positive", "paper", "damped"])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.2, 0.1, 0.05])
    ap.add_argument("--support", default="compact", choices=["compact", "fixed"])
    ap.add_argument("--t-end", type=float, default=0.2)
    args = ap.parse_args(argv)
    print(f"{'dx':>6} {'gain rate':>10} {'gap':>10}  ({args.scheme} scheme, {args.support} support, t = {args.t_end}, want 24)")
    rows = []
    for dx in args.dx:
        s = paper_solver("N", dx=dx, scheme=args.scheme, support=args.support)
        v = paper_solver("N", dx=dx, volumes="trapezoid", scheme="paper").volumes
        h0 = v @ s.temperature
        # dt = 1e-3 is within the fixed support's Euler limit at every dx here; the compact one's
        # limit is lower at dx = 0.05 (gershgorin_dt = 4.2e-4), so it takes its own there.
        dt = 1e-3 if args.support == "fixed" else min(1e-3, s.gershgorin_dt())
        s.advance(t_end=args.t_end, dt=dt)
        rate = (v @ s.temperature - h0) / args.t_end
        rows.append((dx, rate))
        print(f"{dx:6g} {rate:10.4f} {abs(rate - 24):10.3g}")
    return rows


if __name__ == "__main__":
    main()
