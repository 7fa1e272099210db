"""The locality benchmark (examples/locality_benchmark.py) at a small size: the particle order
changes only the order of summation, so the fields of the four orders agree to round-off, and the
curve and cell orders bring each row's columns back near its own index."""

import locality_benchmark


def test_locality_benchmark_orders_agree(capsys):
    rows = locality_benchmark.main(["--dx", "0.2", "--steps", "3", "--repeats", "1"])
    assert set(rows) == {"lattice", "shuffled", "morton", "cells", "lattice+inside", "shuffled+inside"}
    ref = rows["lattice"]["back"]
    for name, r in rows.items():
        # Measured 1.1e-15 K (shuffled, morton) and 1.0e-15 K (cells) after 3 steps from T = 1;
        # bound 1.5x the largest, rounded up.
        assert abs(r["back"] - ref).max() < 1.7e-15, name
        assert r["nnz"] == rows["lattice"]["nnz"]
    # Mean abs(i - j) / N: measured 0.329 shuffled against 0.109 (morton) and 0.110 (cells).
    assert rows["shuffled"]["reach"] > 2.5 * rows["morton"]["reach"]
    assert rows["shuffled"]["reach"] > 2.5 * rows["cells"]["reach"]
    assert "| order |" in capsys.readouterr().out


def test_morton_order_equals_the_numpy_reference():
    """sphheat_core.morton_order against the NumPy interleaving in the example (an independent
    implementation of the same curve, ties by index), on a random cloud with repeated cells."""
    import numpy as np
    import pytest

    import sphheat_core as sh
    x = np.random.default_rng(5).uniform(-1.0, 3.0, (2000, 3))
    for cell in (0.05, 0.3, 10.0):
        p = np.asarray(sh.morton_order(x, cell))
        assert np.array_equal(np.sort(p), np.arange(len(x)))
        assert np.array_equal(p, locality_benchmark.morton_order(x, cell))
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="cell size"):
            sh.morton_order(x, bad)
    with pytest.raises(ValueError, match="2\\^21"):
        sh.morton_order(x, 1e-7)
