"""`sphheat run` writes boundaries.csv (per output time and patch: the heat rate into the body, the
patch's area in the scheme's balance, its particles' min / mean / max temperature) and the run's
heat balance into run.json (issue 19, "heat rates a user can read").

Truths: a uniform flux q brings in exactly q a through a patch of scheme area a, and the lattice's
trapezoidal volumes make the areas the true faces (tests/python/test_heat_rates.py); the identity
y^T L = 0 (y the conserved volumes) makes the balance of forward Euler and theta steps close to
round-off; a linear steady slab is reproduced exactly, so its rates are the exact ones; the patch
temperatures are those of the field files, read back with meshio.
"""

import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import meshio
import numpy as np
import pytest

import sphheat_core as sh

ROOT = Path(__file__).resolve().parents[2]
SPHHEAT = shutil.which("sphheat")
pytestmark = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

PATCHES = ["x-", "x+", "y-", "y+", "z-", "z+"]

BOX = """\
[geometry]
type = "box"
lower = [0.0, 0.0, 0.0]
upper = [1.0, 1.0, 1.0]
dx = 0.2
volumes = "trapezoid"

[method]
scheme = "{scheme}"

[material]
rho = 2.0
c = 3.0
conductivity = 1.5

[initial]
temperature = 10.0

{boundaries}

{time}

[output]
every = 5
"""

UNIFORM_FLUX = """\
[[boundary]]
patches = "all"
kind = "flux"
q = 3.0
"""

# Heated through x-, cooled through the others: the temperatures differ across every patch.
MIXED = """\
[[boundary]]
patches = "all"
kind = "convection"
alpha = 2.0
ambient = 0.0

[[boundary]]
patches = ["x-"]
kind = "flux"
q = 50.0
"""


def run_case(tmp_path, text, name="case"):
    case = tmp_path / f"{name}.toml"
    case.write_text(text)
    out = tmp_path / name
    r = subprocess.run([SPHHEAT, "run", str(case), "--out", str(out), "--quiet"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return out, json.loads((out / "run.json").read_text())


def read_boundaries(out):
    """The rows of boundaries.csv as a structured array (patch names as strings)."""
    lines = [ln for ln in (out / "boundaries.csv").read_text().splitlines() if not ln.startswith("#")]
    return np.genfromtxt(io.StringIO("\n".join(lines)), delimiter=",", names=True, dtype=None, encoding="utf-8")


def box_case(boundaries, time, scheme="positive"):
    return BOX.format(scheme=scheme, boundaries=boundaries, time=time)


def test_uniform_flux_rates_are_q_times_the_areas_and_the_balance_closes(tmp_path):
    """q = 3 W/m^2 into every face of the unit box (trapezoidal volumes): each row's rate is q times
    its area, the areas are the faces (1 m^2 each, 6 m^2 in all), and over the run the heat brought
    in (18 W for 0.1 s) equals the change of the conserved heat content. Measured: rate against
    q area 4.4e-16 relative, areas within 4.0e-15 of 1, the balance's difference 4.1e-15 of the
    input with forward Euler; bounds 1e-12 and 1e-10 as the issue asks."""
    out, meta = run_case(tmp_path, box_case(UNIFORM_FLUX, "[time]\nt_end = 0.1\ndt = 0.005\n"))
    b = read_boundaries(out)
    assert b.dtype.names == ("t", "patch", "heat_rate_W", "area_m2", "T_min", "T_mean", "T_max")
    # Step 0, every 5 steps, the last (step 20): five output times, one row per patch each.
    np.testing.assert_allclose(np.unique(b["t"]), [0.0, 0.025, 0.05, 0.075, 0.1], rtol=1e-12)
    assert len(b) == 5 * 6 and list(b["patch"][:6]) == PATCHES
    np.testing.assert_allclose(b["heat_rate_W"], 3.0 * b["area_m2"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(b["area_m2"], 1.0, rtol=1e-12)
    for t in np.unique(b["t"]):
        assert abs(b["area_m2"][b["t"] == t].sum() - 6.0) < 1e-12 * 6.0
    hb = meta["heat_balance"]
    assert hb["available"] and hb["weights"] == "conserved_volumes"
    assert hb["t_start"] == 0.0 and hb["t_end"] == pytest.approx(0.1, rel=1e-12) and hb["steps"] == 20
    assert abs(hb["heat_in_J"] - 18.0 * 0.1) < 1e-10 * 1.8
    assert abs(hb["conserved_heat_change_J"] - hb["heat_in_J"]) < 1e-10 * hb["heat_in_J"]
    assert hb["difference_J"] == pytest.approx(hb["heat_in_J"] - hb["conserved_heat_change_J"], abs=1e-15)
    assert hb["at_end"]["sources_W"] == 0.0
    assert abs(hb["at_end"]["boundaries_W"] - 18.0) < 1e-12 * 18.0
    c = hb["conserved_heat_content_J"]
    assert c["end"] - c["start"] == pytest.approx(hb["conserved_heat_change_J"], rel=1e-15)


@pytest.mark.parametrize("time, bound", [
    # Forward Euler's own rule (left point) and the theta method's (its weighted ends): round-off.
    # Measured relative differences 1.4e-14 (euler; the input is 6 % of the content, so this is
    # 9e-16 of the content) and 1.1e-15 (theta, direct solves); bounds about 1.5x. rk2 takes the
    # trapezoidal rule, second order only: measured 4.6e-4 relative at dt = 0.005, bound 1.5x.
    ("[time]\nt_end = 0.1\ndt = 0.005\n", 2e-14),
    ('[time]\nt_end = 0.1\ndt = 0.01\nintegrator = "theta"\ntheta = 0.5\nlinear_solver = "direct"\n', 2e-15),
    ('[time]\nt_end = 0.1\ndt = 0.005\nintegrator = "rk2"\n', 1.5 * 4.6e-4),
], ids=["euler", "theta", "rk2"])
def test_balance_of_a_convection_run(tmp_path, time, bound):
    """Heat in through x- against the heat lost by convection through the others: the net input
    over the run against the change of the conserved heat content, with the integrator's rule
    stated in run.json."""
    out, meta = run_case(tmp_path, box_case(MIXED, time))
    hb = meta["heat_balance"]
    assert hb["available"]
    print(f"{hb['quadrature']}: heat in {hb['heat_in_J']:.6g} J, difference {hb['difference_J'] / hb['heat_in_J']:.2e} relative")
    assert abs(hb["difference_J"]) < bound * abs(hb["heat_in_J"])
    # The rates in run.json at the end are the last rows' sum.
    b = read_boundaries(out)
    last = b[b["t"] == b["t"].max()]
    assert abs(last["heat_rate_W"].sum() - hb["at_end"]["boundaries_W"]) < 1e-12 * np.abs(last["heat_rate_W"]).sum()


def test_patch_temperatures_are_those_of_the_field_files(tmp_path):
    """T_min, T_mean, T_max of each row against the field file of the same step read with meshio
    and the patches' particles from the Python Solver on the same box: min and max equal
    bit for bit, the mean to 1e-14 relative (another summation order; measured 2.2e-16)."""
    out, _ = run_case(tmp_path, box_case(MIXED, "[time]\nt_end = 0.1\ndt = 0.005\n"))
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, volumes="trapezoid")
    particle, patch, _ = (np.asarray(a) for a in s.boundary_membership)
    members = {name: particle[patch == k] for k, name in enumerate(s.patch_names)}
    b = read_boundaries(out)
    pvd = (out / "series.pvd").read_text()
    series = [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)]
    assert len(series) == 5
    for t, f in series:
        temp = meshio.read(out / f).point_data["T"]
        rows = b[b["t"] == t]
        assert list(rows["patch"]) == PATCHES
        for row in rows:
            tp = temp[members[row["patch"]]]
            assert row["T_min"] == tp.min() and row["T_max"] == tp.max()
            assert abs(row["T_mean"] - tp.mean()) < 1e-14 * abs(tp.mean())
    # The temperatures do differ across the patches (the check is not of a uniform field).
    final = b[b["t"] == 0.1]
    assert (final["T_max"] - final["T_min"]).min() > 0.1


@pytest.mark.parametrize("fixed", [False, True], ids=["flux", "temperature"])
def test_steady_slab_rates_add_to_zero(tmp_path, fixed):
    """Steady slab: into x- either a flux of 2/3 W/m^2 or a prescribed T = 1 (the rate is then the
    reaction of the fixed particles' rows), convection alpha = 2 to 0 out of x+, the rest insulated
    (k = 1): T = 1 - x / 3 exactly (the flux case's level is the same), reproduced by the scheme, so
    the rates are +-2/3 W through 1 m^2. The rows add to zero relative to x-'s rate: measured
    1.7e-16 (flux) and 6.2e-15 (temperature), bound 1e-14 (1.6x the larger)."""
    inlet = ('[[boundary]]\npatches = ["x-"]\nkind = "temperature"\nvalue = 1.0\n' if fixed
             else '[[boundary]]\npatches = ["x-"]\nkind = "flux"\nq = 0.6666666666666666\n')
    text = f"""\
[geometry]
type = "box"
lower = [0.0, 0.0, 0.0]
upper = [1.0, 1.0, 1.0]
dx = 0.2
volumes = "trapezoid"

[material]
rho = 1.0
c = 1.0
conductivity = 1.0

[initial]
temperature = 0.5

{inlet}
[[boundary]]
patches = ["x+"]
kind = "convection"
alpha = 2.0
ambient = 0.0

[steady]
linear_solver = "direct"
"""
    out, meta = run_case(tmp_path, text)
    b = read_boundaries(out)
    assert len(b) == 6 and list(b["patch"]) == PATCHES and (b["t"] == 0.0).all()
    rate = dict(zip(b["patch"], b["heat_rate_W"]))
    assert abs(rate["x-"] - 2 / 3) < 1e-10 and abs(rate["x+"] + 2 / 3) < 1e-10
    print(f"sum of the rates / x-: {b['heat_rate_W'].sum() / rate['x-']:.2e}")
    assert abs(b["heat_rate_W"].sum()) < 1e-14 * rate["x-"]
    row = dict(zip(b["patch"], b))
    # The exact linear profile: x- at T = 1, x+ at T = 1/3 (every particle of a face alike).
    assert abs(row["x-"]["T_min"] - 1.0) < 1e-10 and abs(row["x-"]["T_max"] - 1.0) < 1e-10
    assert abs(row["x+"]["T_mean"] - 1 / 3) < 1e-10
    hb = meta["heat_balance"]
    assert hb["available"] and hb["sources_W"] == 0.0
    assert abs(hb["boundaries_W"] - b["heat_rate_W"].sum()) < 1e-15
    assert abs(hb["net_heat_input_W"] - hb["conserved_heat_rate_W"]) < 1e-12 * rate["x-"]


@pytest.mark.parametrize("scheme, extra, why", [
    ("paper", "", "scheme 'paper' has no boundary areas"),
    ("positive", "heat_rates = false\n", "output.heat_rates = false"),
], ids=["paper", "heat_rates_false"])
def test_temperatures_only_without_rates_and_says_why(tmp_path, scheme, extra, why):
    """The paper scheme has no boundary areas, and output.heat_rates = false skips the conserved
    volumes: boundaries.csv has the temperature columns only, with a comment line saying why, and
    run.json gives the reason instead of a balance; the run completes."""
    out, meta = run_case(tmp_path, box_case(MIXED, "[time]\nt_end = 0.01\ndt = 0.001\n", scheme=scheme) + extra)
    assert meta["status"] == "completed"
    text = (out / "boundaries.csv").read_text()
    assert f"# no heat rates: {why}" in text
    b = read_boundaries(out)
    assert b.dtype.names == ("t", "patch", "T_min", "T_mean", "T_max")
    assert len(b) == 3 * 6  # steps 0, 5 and 10
    hb = meta["heat_balance"]
    assert hb == {"available": False, "reason": hb["reason"]} and why in hb["reason"]


def test_heat_sink_steady_rates_add_to_zero(tmp_path):
    """examples/heat_sink/heat_sink.toml (its fixed supports, 16,926 particles) solved steady through
    the CLI: the base's rate is q times its scheme area, the fins give out what the base brings in,
    and all rows add to zero relative to the base's rate: measured 22.7164 W in (area 1135.82 mm^2
    against the true 1200) and a sum of 3.1e-13 of it (the solve's residual); bound 5e-13 (1.6x).
    run.json's net input and the conserved content's rate of change (both the solve's residual)
    differ by 9.3e-13 of the base's rate; bound 1.4e-12 (1.5x)."""
    example = ROOT / "examples" / "heat_sink"
    text = (example / "heat_sink.toml").read_text()
    text = text.replace('file = "heat_sink.stl"', f'file = "{example / "heat_sink.stl"}"')
    text = re.sub(r"\[time\]\n(?:[^\[\n][^\n]*\n)*", '[steady]\nlinear_solver = "direct"\n\n', text)
    assert "[steady]" in text and "t_end" not in text
    out, meta = run_case(tmp_path, text)
    b = read_boundaries(out)
    base = b[b["patch"] == "base"][0]
    fins = b[np.char.startswith(b["patch"].astype(str), "fins_")]
    assert len(fins) + 1 == len(b) >= 6
    print(f"base {base['heat_rate_W']:.6g} W through {1e6 * base['area_m2']:.6g} mm^2; "
          f"sum / base {b['heat_rate_W'].sum() / base['heat_rate_W']:.2e}")
    assert abs(base["heat_rate_W"] - 2.0e4 * base["area_m2"]) < 1e-12 * base["heat_rate_W"]
    assert abs(base["heat_rate_W"] - 22.7164) < 1e-4
    assert abs(b["heat_rate_W"].sum()) < 5e-13 * base["heat_rate_W"]
    assert abs(base["heat_rate_W"] + fins["heat_rate_W"].sum()) < 5e-13 * base["heat_rate_W"]
    hb = meta["heat_balance"]
    assert abs(hb["net_heat_input_W"] - hb["conserved_heat_rate_W"]) < 1.4e-12 * base["heat_rate_W"]
