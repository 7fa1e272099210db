"""Boundary areas, conserved volumes and heat rates of the positive scheme (issue 18, "boundary
areas, defined once" and "conservation"; issue 19, "heat rates").

Truths: the identity y^T L = 0 (y the conserved volumes, L the insulated conduction matrix), which
makes every heat balance below close to round-off whatever the cloud; the box's exact face areas
(on the lattice the conserved volumes are the trapezoidal cell volumes, so each membership's area
is its cell's face); the exact solution of a slab under convection; the heat sink's 24 W.
"""

import numpy as np
import pytest

import sphheat_core as sh

S = sh.shapes


def areas_by_patch(s):
    _, patch, _ = (np.asarray(a) for a in s.boundary_membership)
    a = np.asarray(s.boundary_areas)
    return {name: float(a[patch == k].sum()) for k, name in enumerate(s.patch_names)}


def test_box_areas_and_uniform_flux_enter_exactly():
    """Unit box with the true (trapezoidal) cell volumes, compact supports: every face's areas add
    up to 1 m^2 (the lattice's conserved volumes are the trapezoidal ones, so this is exact), a
    uniform flux of 3 W/m^2 on every face brings in 18 W, and the conserved heat content rises at
    that rate (stepped). The conserved volumes are scaled to the cloud's sum of volumes: with the
    box's default uniform volumes (dx^3 each, 1.728 m^3 at dx = 0.2) the areas are 1.728 x too."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, volumes="trapezoid")
    s.set_material(rho=2.0, c=3.0, conductivity=1.5)
    for name, area in areas_by_patch(s).items():
        assert abs(area - 1.0) < 1e-12, name
    s.set_flux("all", 3.0)
    r = s.boundary_heat_rate("all")
    assert abs(r["total"] - 18.0) < 1e-11 * 18
    np.testing.assert_allclose(r["rate"], 3.0, rtol=1e-12)
    y = np.asarray(s.conserved_volumes)
    assert abs(y.sum() - np.asarray(s.volumes).sum()) < 1e-12 * y.sum()
    rc = 2.0 * 3.0
    before = rc * y @ s.temperature
    s.advance(0.1, 1e-3, integrator="theta", linear_solver="direct")
    gained = rc * y @ s.temperature - before
    assert abs(gained - 18.0 * 0.1) < 1e-10 * 1.8


def test_heat_rate_names_groups_and_patches():
    """A group name selects NAME_1, NAME_2, ...; 'all' every patch; an unknown name is an error."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25, volumes="trapezoid")
    s.set_flux("x-", 2.0)
    r = s.boundary_heat_rate(["x-", "x+"])
    assert r["patches"] == ["x-", "x+"]
    assert abs(r["rate"][0] - 2.0) < 1e-12 and abs(r["rate"][1]) < 1e-15
    with pytest.raises(ValueError, match="unknown patch 'fins'"):
        s.boundary_heat_rate("fins")


def test_convection_steady_state_heat_rates_against_the_exact_slab():
    """Slab 0 <= x <= 1 (insulated sides): T = 1 at x- (prescribed), convection alpha = 2 to 0 at x+.
    Exact: T = 1 - B x / (1 + B) with B = alpha L / k = 2 (k = 1): the heat through the slab is
    k B / (1 + B) = 2/3 W/m^2, in at x- and out at x+ over 1 m^2 each. The linear T is reproduced
    by the scheme, so the rates are exact; and they add up to zero (the balance closes)."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, volumes="trapezoid")
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_temperature("x-", 1.0)
    s.set_convection("x+", alpha=2.0, ambient=0.0)
    rep = s.solve_steady(linear_solver="direct")
    r = s.boundary_heat_rate(["x-", "x+", "y-", "y+", "z-", "z+"])
    np.testing.assert_allclose(r["rate"][:2], [2 / 3, -2 / 3], rtol=1e-10)
    assert np.abs(r["rate"][2:]).max() < 1e-12
    assert abs(r["total"]) < 1e-12
    assert abs(rep["net_heat_input"] - rep["heat_balance"]) < 1e-12
    assert abs(rep["net_heat_input"]) < 1e-12


@pytest.mark.parametrize("make, area", [
    (lambda: sh.Solver.sphere((0, 0, 0), 1.0, 0.2), 4 * np.pi),
    (lambda: sh.Solver.from_shape(S.Sphere((0, 0, 0), 1.0) - S.Box((0, 0, 0), (2, 2, 2)), 0.25), 4.25 * np.pi),
])
def test_uniform_flux_balance_closes_on_curved_and_csg_parts(make, area):
    """A uniform flux on every patch: the heat rate is q sum a_k exactly and the conserved heat
    content rises by it (stepped, backward Euler); sum a_k against the true area is printed for
    the record (docs/verification/heat-balance.md)."""
    s = make()
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_flux("all", 1.0)
    a = np.asarray(s.boundary_areas).sum()
    r = s.boundary_heat_rate("all")
    assert abs(r["total"] - a) < 1e-12 * a
    y = np.asarray(s.conserved_volumes)
    before = y @ s.temperature
    s.advance(0.05, 5e-3, integrator="theta", linear_solver="direct")
    assert abs((y @ s.temperature - before) - 0.05 * a) < 1e-10 * 0.05 * a
    print(f"sum a_k / area - 1 = {a / area - 1:.3e}")


def test_heat_sink_steady_rates_add_to_zero(tmp_path):
    """The heat sink of examples/heat_sink (dx = 1 mm, compact supports): 2e4 W/m^2 into the base,
    convection alpha = 100 to 20 C on the fins (the group "fins"), other faces insulated. At the
    steady state the patches' rates add up to zero (the identity y^T L = 0, to the solve's
    residual), the fins give out what the base brings in, and the base brings in q sum a_k: the
    scheme's base area, 1330.3 mm^2 against the true 1200 mm^2 (+10.9 %, the gap of
    docs/verification/heat-balance.md: candidate (i) is exact in its own measure only)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[2] / "examples"))
    from heat_sink import make_heat_sink

    stl = make_heat_sink.write(tmp_path / "heat_sink.stl")
    s = sh.Solver.from_surface(str(stl), 1e-3, scale=1e-3, feature_angle=30)
    s.set_material(2700.0, 900.0, 200.0)
    s.set_flux("base", 2.0e4)
    fins = [p for p in s.patch_names if p.startswith("fins_")]
    s.set_convection("fins", alpha=100.0, ambient=20.0)  # the group, as in case files
    rep = s.solve_steady(linear_solver="direct")
    base = s.boundary_heat_rate("base")["total"]
    out = s.boundary_heat_rate("fins")
    assert out["patches"] == fins
    total = s.boundary_heat_rate("all")["total"]
    assert abs(total) < 1e-9 * base
    assert abs(base + out["total"]) < 1e-9 * base
    _, patch, _ = (np.asarray(q) for q in s.boundary_membership)
    area = np.asarray(s.boundary_areas)[patch == list(s.patch_names).index("base")].sum()
    assert abs(base - 2.0e4 * area) < 1e-12 * base
    assert abs(area / 1.2e-3 - 1.10858) < 2e-4
    assert abs(rep["net_heat_input"] - rep["heat_balance"]) < 1e-9 * base
