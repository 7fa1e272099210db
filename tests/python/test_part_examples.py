"""The manual's part and settings examples run and give what the pages quote:
examples/part_figures.py (the gallery's three parts), examples/settings_costs.py (Choosing
settings) and examples/long_runs.py with each scheme's own step (--dt 0)."""

import numpy as np
import pytest

import long_runs
import part_figures
import settings_costs


def test_bracket_drops_the_one_dimensional_conduction_estimate(tmp_path):
    """Truth: 1-D conduction along the bracket's centre line, P L / (k A) with P = 5 W, L = 37.5 mm
    of foot + 27.5 mm of upright, k = 200 W/m K, A = 20 x 5 mm: 16.25 K. The corner is a
    shortcut, so the part drops a little less; measured 15.65 K at dx = 1 mm (bound: within 10 %
    of the estimate, and within 0.5 K of the measured value)."""
    (row,) = part_figures.main(["--parts", "bracket", "--out", str(tmp_path)])
    drop = row["T_max"] - 20.0
    estimate = 5.0 * 0.065 / (200.0 * 0.02 * 0.005)
    assert abs(drop - estimate) < 0.1 * estimate
    assert abs(drop - 15.65) < 0.5
    assert row["T_min"] == pytest.approx(20.0, abs=1e-9)  # the top is held at 20 C
    assert (tmp_path / "bracket_field.png").stat().st_size < 200_000


def test_settings_costs_default_row_is_the_convergence_figure(capsys):
    """The defaults' row at dx = 0.2 is docs/verification/convergence.md's Re1 0.10638 % (the
    same run: forward Euler at gershgorin_dt to t = 0.2); the other rows run and stay near the
    exact solution."""
    rows = settings_costs.main(["--dx", "0.2"])
    default = rows[0]
    assert default["label"].startswith("euler at gershgorin_dt") and default["steps"] > 0
    assert default["re1"] == pytest.approx(0.0010638, rel=1e-3)
    assert all(r["re1"] < 0.05 for r in rows)
    assert "CPU seconds" in capsys.readouterr().out


def test_long_runs_with_each_schemes_own_step(tmp_path):
    """--dt 0 steps the positive scheme at its gershgorin_dt (8.33e-3 at dx = 0.25) and lands on
    the sample times; Re1 against the exact solution at t = 0.2 measured 0.165 % (bound 1.5x)."""
    res = long_runs.main(["--dx", "0.25", "--t-end", "0.2", "--samples", "2", "--dt", "0", "--schemes", "positive",
                          "--out", str(tmp_path)])
    t, re1, re2 = res["positive"][-1]
    assert t == pytest.approx(0.2) and np.isfinite(re1) and re1 < 1.5 * 0.00165
