"""The locality benchmark (examples/locality_benchmark.py) at a small size: the particle order
changes only the order of summation, so the fields of the four orders agree to round-off, and the
curve and cell orders bring each row's columns back near its own index."""

import locality_benchmark


def test_locality_benchmark_orders_agree(capsys):
    rows = locality_benchmark.main(["--dx", "0.2", "--steps", "3", "--repeats", "1"])
    assert set(rows) == {"lattice", "shuffled", "morton", "cells"}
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
