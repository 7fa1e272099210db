"""The default smoothing length follows the support (issue 9, set-up cost): h = dx for the positive
scheme on compact supports, whose stencils grow up to 2h only where they must, and the paper's
h = 1.5 dx for fixed supports and the paper and damped schemes. A given h_over_dx always wins;
a bad one is an error naming the key. Checked on every constructor, paper_solver, the case file
and `sphheat paper`."""

import json
import shutil
import subprocess

import numpy as np
import pytest

import sphheat_core as sh
from sphheat_core.paper import paper_solver
from heat_sink.surface_tools import box_triangles, write_stl_ascii

BOX = dict(lower=(-1, -1, -1), upper=(1, 1, 1))
SPHHEAT = shutil.which("sphheat")
# (support, scheme) -> the default h / dx
DEFAULTS = [("compact", "positive", 1.0), ("fixed", "positive", 1.5), ("compact", "paper", 1.5),
            ("compact", "damped", 1.5)]


def constructors(tmp_path):
    stl = tmp_path / "cube.stl"
    write_stl_ascii(stl, {"cube": box_triangles([-1, -1, -1], [1, 1, 1])})
    return {
        "box": (lambda **k: sh.Solver.box(**BOX, dx=0.25, **k), 0.25),
        "from_shape": (lambda **k: sh.Solver.from_shape(sh.shapes.Box((0, 0, 0), (1, 1, 2)), 0.25, **k), 0.25),
        "sphere": (lambda **k: sh.Solver.sphere((0, 0, 0), 1.0, 0.25, **k), 0.25),
        "cylinder": (lambda **k: sh.Solver.cylinder((0, 0, 0), 1.0, 2.0, 0.25, **k), 0.25),
        "from_surface": (lambda **k: sh.Solver.from_surface(str(stl), 0.25, **k), 0.25),
        "paper_solver": (lambda **k: paper_solver("R", dx=0.25, **k), 0.25),
    }


@pytest.mark.parametrize("support, scheme, expected", DEFAULTS)
def test_default_h_follows_the_support_on_every_constructor(tmp_path, support, scheme, expected):
    for name, (make, dx) in constructors(tmp_path).items():
        if scheme != "positive" and name in ("sphere", "cylinder", "from_surface", "from_shape"):
            continue  # the paper's schemes on curved or surface clouds are not the point here
        s = make(support=support, scheme=scheme)
        assert s.h == pytest.approx(expected * dx, rel=1e-15), name
        assert make(support=support, scheme=scheme, h_over_dx=None).h == s.h, name


@pytest.mark.parametrize("h_over_dx", [1.25, 1.5, 2.0])
@pytest.mark.parametrize("support", ["compact", "fixed"])
def test_a_given_h_over_dx_is_honoured(tmp_path, support, h_over_dx):
    for name, (make, dx) in constructors(tmp_path).items():
        assert make(support=support, h_over_dx=h_over_dx).h == pytest.approx(h_over_dx * dx, rel=1e-15), name


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_h_over_dx_is_an_error_naming_it(tmp_path, bad):
    for name, (make, _) in constructors(tmp_path).items():
        with pytest.raises(ValueError, match="h_over_dx"):
            make(h_over_dx=bad)


def test_compact_stencils_at_the_default_h_equal_those_of_1_5_on_the_lattice():
    """On the lattice, for uniform conductivity, every compact stencil is the 7-point one
    (h_i = 0.6 dx), far inside 2 dx: the default changes nothing there but the neighbour search.
    (A varying conductivity enters through div lambda, a kernel sum at h, so its weights differ:
    docs/performance.md, "The default h".)"""
    a = sh.Solver.box(**BOX, dx=0.2)
    b = sh.Solver.box(**BOX, dx=0.2, h_over_dx=1.5)
    for s in (a, b):
        s.set_convection("all", alpha=1.0, ambient=0.0)
    wa, wb = a.positive_stencils(), b.positive_stencils()
    assert (wa["weights"] != wb["weights"]).nnz == 0
    np.testing.assert_array_equal(wa["beta"], wb["beta"])
    np.testing.assert_array_equal(wa["support"], wb["support"])


def test_a_cloud_too_irregular_for_2_dx_takes_a_grown_support():
    """Jitter of 0.45 dx on a coarse cube (as test_positive_scheme's strong-jitter test, seed 5): at
    h = dx face particle 686 has no non-negative stencil within 2 dx (residual 0.50 after 200
    Newton steps, measured before the fallbacks). Its stencil now comes from a support grown past
    2h (route "grown", measured h_686 = 1.25 dx, the first growth step of 1.25), quadratic-exact
    (residual 2.7e-16); the other 728 take the regular routes. At h = 1.1 dx no stencil needs a
    fallback."""
    b = sh.Solver.box(**BOX, dx=0.25)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    step = np.random.default_rng(5).uniform(-0.45 * 0.25, 0.45 * 0.25, x.shape)
    step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
    s = sh.Solver(x + step, b.volumes, b.h, p, patch, normal, b.patch_names)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    st = s.positive_stencils()
    assert st["route_counts"] == {"compact": 713, "full_2h": 15, "lp": 0, "wedge": 0, "grown": 1, "first_order": 0}
    assert st["route"][686] == 4  # grown
    assert abs(st["support"][686] / 0.25 - 1.25) < 1e-12
    assert st["residual"][686] < 1e-12
    t = sh.Solver(x + step, b.volumes, 1.1 * 0.25, p, patch, normal, b.patch_names)
    t.set_convection("all", alpha=1.0, ambient=0.0)
    # h_i <= 1.1 dx by construction; measured: the largest is 1.0848 dx (the same at h = 1.5 dx),
    # so no stencil needs the cap. Asserted to 1e-3 dx.
    support = t.positive_stencils()["support"] / 0.25
    assert abs(support.max() - 1.0848) < 1e-3, support.max()
    assert (support < 1.1 - 1e-9).all()


CASE = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = 0.25
{method}
[time]
t_end = 0.01
dt = 0.001
"""


SHAPE_GEOMETRY = """\
[geometry]
type = "shape"
dx = 0.25
csg = "plate"

[geometry.parts.plate]
kind = "box"
lower = [-1.0, -1.0, -0.5]
upper = [1.0, 1.0, 0.5]
"""

SURFACE_GEOMETRY = """\
[geometry]
type = "surface"
file = "cube.stl"
dx = 0.25
"""


def check_h(tmp_path, method, geometry=None):
    path = tmp_path / "case.toml"
    text = CASE.format(method=method)
    if geometry is not None:  # the shape and surface paths of run.cpp instead of the box
        text = geometry + text[text.index("dx = 0.25\n") + len("dx = 0.25\n"):]
        write_stl_ascii(tmp_path / "cube.stl", {"cube": box_triangles([-1, -1, -1], [1, 1, 1])})
    path.write_text(text)
    r = subprocess.run([SPHHEAT, "run", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads((tmp_path / "out" / "run.json").read_text())["h"]


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")
def test_case_file_default_h_follows_the_support(tmp_path):
    assert check_h(tmp_path, "") == pytest.approx(0.25)
    assert check_h(tmp_path, '[method]\nsupport = "compact"\n') == pytest.approx(0.25)
    assert check_h(tmp_path, '[method]\nsupport = "fixed"\n') == pytest.approx(0.375)
    assert check_h(tmp_path, '[method]\nscheme = "damped"\n') == pytest.approx(0.375)
    assert check_h(tmp_path, '[method]\nsupport = "fixed"\nh_over_dx = 1.2\n') == pytest.approx(0.3)
    assert check_h(tmp_path, '[method]\nh_over_dx = 2.0\n') == pytest.approx(0.5)
    assert check_h(tmp_path, '[method]\nh = 0.3\n') == pytest.approx(0.3)
    for geometry in (SHAPE_GEOMETRY, SURFACE_GEOMETRY):
        assert check_h(tmp_path, "", geometry) == pytest.approx(0.25), geometry
        assert check_h(tmp_path, '[method]\nsupport = "fixed"\n', geometry) == pytest.approx(0.375), geometry
        assert check_h(tmp_path, '[method]\nh_over_dx = 1.2\n', geometry) == pytest.approx(0.3), geometry
    path = tmp_path / "bad.toml"
    path.write_text(CASE.format(method="[method]\nh_over_dx = -1.0\n"))
    r = subprocess.run([SPHHEAT, "check", str(path)], capture_output=True, text=True, timeout=600)
    assert r.returncode != 0 and "h_over_dx" in r.stderr and "bad.toml:" in r.stderr, r.stderr


@pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")
@pytest.mark.parametrize("flags, h", [([], 0.25), (["--support", "fixed"], 0.375), (["--scheme", "damped"], 0.375),
                                      (["--h-over-dx", "1.2"], 0.3)])
def test_sphheat_paper_default_h(flags, h):
    r = subprocess.run([SPHHEAT, "paper", "R", "--dx", "0.25", "--t-end", "0.002", "--dt", "0.001", *flags],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert f"h = {h:g}," in r.stdout, r.stdout
