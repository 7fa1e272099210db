"""Print the error table (Re1, Re2, paper eq. 17) and probe values of a ``sphheat run`` folder.

Run:  python examples/print_errors.py RUN_DIR
"""

import sys
from pathlib import Path

from paper_figures import read_csv


def main(argv=None) -> None:
    run = Path((argv or sys.argv[1:])[0])
    err, probes = read_csv(run / "errors.csv"), read_csv(run / "probes.csv")
    n = sum(1 for c in probes if c.endswith("_nearest"))
    print(f"{'t':>7} {'Re1 %':>8} {'Re2 %':>8} " + " ".join(f"{'p%d' % k:>9} {'exact':>9}" for k in range(n)))
    for k, t in enumerate(err["t"]):
        if t == 0:
            continue
        row = abs(probes["t"] - t).argmin()
        cells = " ".join(f"{probes[f'p{p}_nearest'][row]:9.5f} {probes[f'p{p}_exact'][row]:9.5f}" for p in range(n))
        print(f"{t:7.3f} {100 * err['Re1'][k]:8.4f} {100 * err['Re2'][k]:8.4f} {cells}")


if __name__ == "__main__":
    main()
