"""Examples are tests: each runs here at a small size and is checked on one number."""

import paper_cases
import paper_step_cost
import benchmark


def test_paper_cases_example(tmp_path):
    """The main job's script at dx = 0.2: tables, CSVs (and plots when matplotlib is present)."""
    results = paper_cases.main(["--dx", "0.2", "--out", str(tmp_path)])
    r = {res["case"]: res for res in results}
    final_r = r["R"]["rows"][-1]
    assert abs(final_r["t"] - 0.2) < 1e-12
    # Measured 0.00343 at dx = 0.2 (coarse: 11 particles a side) with the defaults, compact
    # supports stepped by rkl2 at dt = 1e-3 (0.0209 with the fixed support of 2h and forward
    # Euler); bound 1.5x the measurement.
    assert final_r["Re1"] < 1.5 * 0.00343
    assert (tmp_path / "errors_R.csv").exists() and (tmp_path / "errors_N.csv").exists()


def test_paper_step_cost_example():
    """The support / integrator comparison for the paper's case R at dx = 0.2: the compact rows
    are more accurate than the old default. Measured Re1 1.0925 % (fixed, euler, 1e-3), 0.3435 %
    (compact, rkl2, 1e-3), 0.3266 % (compact, euler, 2.5e-4); bounds 1.5x those."""
    rows = paper_step_cost.main(["--dx", "0.2", "--repeats", "1"])
    assert [r["re1"] < 1.5 * m for r, m in zip(rows, (0.010925, 0.003435, 0.003266))] == [True] * 3
    assert rows[1]["re1"] < rows[0]["re1"] and rows[2]["re1"] < rows[0]["re1"]


def test_benchmark_example(capsys):
    """The benchmark prints a row per scheme and thread count with ratios against the first."""
    rows = benchmark.main(["--dx", "0.2", "--threads", "1", "2", "--steps", "5", "--repeats", "1"])
    assert [(r["scheme"], r["threads"]) for r in rows] == [("positive", 1), ("positive", 2), ("paper", 1), ("paper", 2)]
    assert "ratio" in capsys.readouterr().out


def test_benchmark_quick_table(capsys):
    """The issue-9 benchmark at its --quick size prints one table; the NumPy/SciPy implementation
    of the positive scheme reproduces sphheat's field (measured difference 5e-15 K at dx = 0.2: the
    same Newton solve to 1e-11, so agreement far below the scheme's 0.7 % error; bound 1e-9)."""
    table = benchmark.main(["--quick"])
    rows = table.sections["rows"]
    assert set(rows) == {"sphheat", "sphheat, jittered", "sphheat, dx = 0.4", "sphheat, fixed", "numpy/scipy, fixed",
                         "scikit-fem"}
    assert rows["numpy/scipy, fixed"]["field_difference"] < 1e-9
    # Case R at dx = 0.2: measured Re1 0.101 % (sphheat, compact supports) and 0.34 % (scikit-fem);
    # bounds 1.5x the measured.
    assert rows["sphheat"]["re1"] < 0.0015 and rows["scikit-fem"]["re1"] < 0.0051
    assert [r["n"] for r in table.sections["scaling"]] == [1331, 9261]
    assert "% triad" in capsys.readouterr().out


def test_heat_balance_and_long_run_examples(tmp_path):
    """The heat-balance and long-run scripts run on a coarse cube and report finite figures."""
    import heat_balance
    import long_runs
    rows = heat_balance.main(["--dx", "0.25", "--t-end", "0.2"])
    assert len(rows) == 1 and abs(rows[0][1] - 24) < 2  # measured 22.49
    res = long_runs.main(["--dx", "0.25", "--t-end", "0.02", "--samples", "2", "--dt", "1e-3",
                          "--schemes", "positive", "--out", str(tmp_path)])
    assert len(res["positive"]) == 2 and (tmp_path / "long_runs_dx0.25.csv").exists()
