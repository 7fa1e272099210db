"""The heat-sink example (examples/heat_sink) at a small size, through `sphheat run`."""

import shutil

import pytest

from heat_sink import run_heat_sink


@pytest.mark.skipif(shutil.which("sphheat") is None, reason="the sphheat executable is not installed")
def test_heat_sink_keeps_the_heat_that_entered(tmp_path):
    """dx = 1 mm (16,926 particles), t = 0.5 s, 100 steps: convection has removed at most 0.7 %
    (the lumped model's loss, an upper bound as the fins are cooler than the mean) of the
    24 W x 0.5 s that entered, so the mean rise is close to q A t / (rho c V) = 0.4115 K.
    Measured: 2.5 % short (without convection 2.7 % at t = 1 s, against 0.2 % on the plain base
    plate: heat is lost where the fins meet the base; in the scheme's own balance the base's flux
    enters at 0.9465 of its true rate under this fixed support, 1.1086 under compact, see
    tests/python/test_flux_balance.py); the bound is 1.5x the measured deficit."""
    r = run_heat_sink.run(dx_mm=1.0, t_end=0.5, out_dir=tmp_path, picture=False)
    assert r["particles"] == 16926
    deficit = 1 - r["mean_rise"] / r["adiabatic_rise"]
    assert 0 < deficit < 1.5 * 0.025
    assert r["t_min"] >= 20.0 - 1e-9  # heating only: no undershoot (positive scheme)
