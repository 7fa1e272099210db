"""Cloud generation time of the analytic shapes: median of 3 runs per part, 1 and 2 threads.

Run: python examples/shape_benchmark.py [--quick]
Prints one row per (part, dx): particles, median seconds at 1 and 2 threads, their ratio.
"""

import statistics
import sys
import time

import sphheat_core as sh

S = sh.shapes


def parts(quick):
    plate = S.Box((0, 0, 0), (2, 1, 0.4)) - S.Cylinder((1, 0.5, 0.2), 0.25, 1.0).renamed("hole.")
    yield "sphere r 0.5", S.Sphere((0, 0, 0), 0.5), 0.02 if quick else 0.01
    yield "cylinder r 0.5 l 1", S.Cylinder((0, 0, 0), 0.5, 1.0), 0.02 if quick else 0.01
    yield "plate with a hole", plate, 0.05 if quick else 0.02


def median_time(shape, dx, threads):
    times = []
    for _ in range(3):
        t = time.perf_counter()
        c = shape.cloud(dx, threads=threads)
        times.append(time.perf_counter() - t)
    return len(c["volumes"]), statistics.median(times)


def main():
    quick = "--quick" in sys.argv
    print(f"{'part':22s} {'dx':>6s} {'particles':>10s} {'1 thread s':>11s} {'2 threads s':>12s} {'ratio':>6s}")
    for name, shape, dx in parts(quick):
        n, t1 = median_time(shape, dx, 1)
        _, t2 = median_time(shape, dx, 2)
        print(f"{name:22s} {dx:6.3f} {n:10d} {t1:11.2f} {t2:12.2f} {t1 / t2:6.2f}")


if __name__ == "__main__":
    main()
