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
    """The issue-9 benchmark at its --quick size prints one table; the NumPy/SciPy implementations
    of the positive scheme (examples/reference_scipy.py) reproduce sphheat's fields with compact and
    with fixed supports: the same Newton solves to 1e-11, every particle on the same support."""
    table = benchmark.main(["--quick"])
    rows = table.sections["rows"]
    assert set(rows) == {"sphheat", "sphheat, jittered", "sphheat, dx = 0.4", "sphheat, fixed", "numpy/scipy, compact",
                         "numpy/scipy, fixed", "scikit-fem"}
    # Measured at dx = 0.2, with the reference starting Newton from the scaled prior as the C++
    # does: 5.55e-16 K (compact) and 2.33e-15 K (fixed; 2.22e-15 with trial 3b4f1b9's polishing step), round-off of fields of order 1 (the
    # scheme's own error is 0.1-0.4 %); bounds 1.5x the measured.
    assert rows["numpy/scipy, compact"]["field_difference"] < 8.4e-16
    assert rows["numpy/scipy, fixed"]["field_difference"] < 3.5e-15
    assert rows["numpy/scipy, compact"]["support_differs"] == [] and rows["numpy/scipy, fixed"]["support_differs"] == []
    assert rows["numpy/scipy, compact"]["nnz"] == rows["sphheat"]["nnz"]
    # Case R at dx = 0.2: measured Re1 0.106 % (sphheat, compact supports) and 0.34 % (scikit-fem,
    # the same with 2 x 2 x 2 Gauss points as with the default 4 x 4 x 4); bounds 1.5x the measured.
    assert rows["sphheat"]["re1"] < 0.0016 and rows["scikit-fem"]["re1"] < 0.0051
    assert [r["n"] for r in table.sections["scaling"]] == [1331, 9261]
    assert "% triad" in capsys.readouterr().out


def test_scipy_reference_on_the_jittered_cube():
    """On the jittered cube, where compact supports grow (radius levels 0 to 4 and the full 2h at
    dx = 0.2), the NumPy/SciPy reference picks every particle's support as sphheat does and builds
    the same operator: measured largest entry difference 3.69e-13 against entries up to 232
    (round-off, 1.6e-15 relative), against the C++ of trial 3b4f1b9 (Newton from the scaled prior
    with one polishing step) and the reference ported to it; bound 1.5x the measured. The bound was
    2.4e-13 (1.5x 1.56e-13, both codes then starting from mu = 0): with the polishing step 2 of
    1,331 particles take one Newton step more in the C++ than in the reference (7 against 6, a
    round-off decision at 1e-3 of the tolerance), 99.85 % the same number."""
    import numpy as np
    import reference_scipy
    import sphheat_core as sh
    s = benchmark.jittered_solver(sh, 0.2, 1.0, 1, "compact")
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    mp, _, mn = s.boundary_membership
    a_ref, _, info = reference_scipy.operator(s.positions, s.volumes, s.h, mp, mn, support="compact")
    a, b = s.semi_discrete_operator()
    assert np.array_equal(s.positive_stencils()["support"] > 0, info["support"] > 0)
    assert np.abs(s.positive_stencils()["support"] - info["support"]).max() < 1e-12
    assert len(info["levels"]) >= 3  # the supports really grow here: several radius levels are taken
    assert a.nnz == a_ref.nnz and abs(a - a_ref).max() < 5.5e-13 and np.abs(b).max() == 0.0


def test_heat_balance_and_long_run_examples(tmp_path):
    """The heat-balance and long-run scripts run on a coarse cube and report finite figures."""
    import heat_balance
    import long_runs
    rows = heat_balance.main(["--dx", "0.25", "--t-end", "0.2"])
    assert len(rows) == 1 and abs(rows[0][1] - 24) < 2  # measured 22.49
    res = long_runs.main(["--dx", "0.25", "--t-end", "0.02", "--samples", "2", "--dt", "1e-3",
                          "--schemes", "positive", "--out", str(tmp_path)])
    assert len(res["positive"]) == 2 and (tmp_path / "long_runs_dx0.25.csv").exists()
