"""The test-part corpus of issues 17 (geometry) and 18 (stencils, conservation), at two spacings per part.

The corpus (tests/corpus/make_corpus.py, listed in tests/corpus/manifest.json) is generated once per checkout
into pytest's cache and checked against itself first, with an independent NumPy reader (tests/corpus/meshcheck.py).
Then, per (part, spacing), with the defaults of ``Solver.from_surface(path, dx, scale=...)``:

(a) the cloud builds (with the warnings the manifest expects and no other), or a broken file raises ValueError
    naming the true reason;
(b) the patch test of the issues: the harmonic quadratic T = x^2 + 2y^2 - 3z^2 + xy + yz/2 + x + 2 (coordinates
    centred on the cloud and scaled by its half-extent) is the exact steady state of a quadratic-exact scheme,
    once with T prescribed on every patch (D) and once with convection (alpha = 1) on every patch with the
    per-particle ambient T + grad T . n that makes T exact (R); ``solve_steady`` must return T to <= 1e-8
    relative (the issues' target);
(c) heat balance: a uniform flux q on every patch, forward Euler from T = 0; the rise of ``heat_content()`` must
    equal q A t, A the area of the tessellated surface (manifest, computed by manifold3d on the union), to
    1e-3 relative (issue 18: sum a_k = A within 0.1 %, and the rise = sum q a_k t to 1e-10). Where the solver
    has ``boundary_areas`` (issue 18 adds it) the two parts are asserted separately; until then that part is
    skipped by feature detection (``hasattr``).

A representative subset (SUBSET, both spacings) runs by default; the whole corpus is marked ``slow``. Cases
that fail on today's main are marked xfail(strict) in KNOWN_FAILURES with the cause, so that each flips to a
failure once fixed and the mark is removed.
"""
import hashlib
import json
import os
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import sphheat_core as sh
from patch_field import harmonic_quadratic

CORPUS_SRC = Path(__file__).resolve().parents[1] / "corpus"
sys.path.insert(0, str(CORPUS_SRC))
import make_corpus  # noqa: E402  (tests/corpus)
import meshcheck  # noqa: E402
from known_failures import KNOWN_FAILURES  # noqa: E402  (test, part, spacing index) -> cause

MANIFEST = json.loads((CORPUS_SRC / "manifest.json").read_text())
PARTS = {p["name"]: p for p in MANIFEST["parts"]}

# The CI subset: every class of the issues once (concave corner, rod, nut, curved cut, smooth, text, holes 2-6 dx,
# thin wall, fillets, chamfers, tip, cavity, bodies apart / overlapping), in all three formats.
SUBSET = ["cube_octant_removed", "plain_rod", "hex_nut", "sphere_minus_cube", "torus", "spur_gear",
          "l_bracket_rib_hole", "plate_through_holes", "cup_wall_1dx", "calibration_cube_letters",
          "occ_filleted_box", "occ_bushing_chamfered", "pencil_tip", "box_with_cavity", "two_boxes_apart",
          "plate_pegs_interference"]
BROKEN = [n for n, p in PARTS.items() if p["broken"]]


def _cases(test, parts=None, spacings=(0, 1)):
    out = []
    for name in (parts or PARTS):
        p = PARTS[name]
        for k in spacings:
            marks = [] if name in SUBSET or name in BROKEN else [pytest.mark.slow]
            cause = KNOWN_FAILURES.get((test, name, k))
            if cause:
                marks.append(pytest.mark.xfail(strict=True, reason=cause))
            out.append(pytest.param(name, k, marks=marks, id=f"{name}-dx{k + 1}"))
    return out


@pytest.fixture(scope="session")
def corpus(request, tmp_path_factory):
    """The generated corpus directory, in pytest's cache (.pytest_cache/d/sphheat-corpus/KEY), regenerated when
    make_corpus.py changes; in a temporary directory when the cache is off (-p no:cacheprovider); or the
    directory SPHHEAT_CORPUS_DIR names."""
    if os.environ.get("SPHHEAT_CORPUS_DIR"):  # a corpus generated beforehand (make_corpus.py --out DIR)
        return Path(os.environ["SPHHEAT_CORPUS_DIR"])
    key = hashlib.sha256((CORPUS_SRC / "make_corpus.py").read_bytes()).hexdigest()[:16]
    cache = getattr(request.config, "cache", None)
    out = (Path(cache.mkdir("sphheat-corpus")) if cache else tmp_path_factory.mktemp("corpus")) / key
    if not (out / "manifest.json").exists():
        pytest.importorskip("manifold3d")  # the test extra has both
        pytest.importorskip("gmsh")
        make_corpus.generate(out)
    return out


def _path(corpus, name, fmt=None):
    p = PARTS[name]
    return str(corpus / (p["files"][fmt] if fmt else p["primary"]))


# ---------------------------------------------------------------------------------------------------------------
# The corpus itself

def test_generated_manifest_matches_the_committed_one(corpus):
    """Determinism and no drift: the generated manifest lists the same parts, files, spacings and expectations
    as tests/corpus/manifest.json; areas and volumes agree to 1e-6 (the tessellation is deterministic; 1e-6
    leaves room for a different gmsh build's round-off)."""
    gen = {p["name"]: p for p in json.loads((corpus / "manifest.json").read_text())["parts"]}
    assert list(gen) == list(PARTS)
    for name, p in PARTS.items():
        g = gen[name]
        for key in ("files", "primary", "dx", "scale", "expect", "may_warn", "bodies", "broken"):
            assert g[key] == p[key], (name, key)
        assert g["area"] == pytest.approx(p["area"], rel=1e-6) and g["volume"] == pytest.approx(p["volume"], rel=1e-6)
    parts = [p for p in PARTS.values() if not p["broken"]]
    assert len(parts) >= 40
    assert sum(f.stat().st_size for f in corpus.iterdir()) < 30e6


@pytest.mark.parametrize("name,fmt", [(n, f) for n, p in PARTS.items() for f in p["files"]],
                         ids=[f"{n}-{f}" for n, p in PARTS.items() for f in p["files"]])
def test_corpus_file_is_what_the_manifest_says(corpus, name, fmt):
    """An independent reader: corners welded within 1e-7 of the bounding-box diagonal (the issue's default) make a
    closed, manifold, consistently wound surface of the manifest's volume (1e-6 relative: the corner noise is
    <= 1e-7 of the diagonal), and the file has near-duplicate corners (more distinct corners bit for bit than
    after welding). Each broken file has the defect it is named after."""
    p = PARTS[name]
    C, _ = meshcheck.read(_path(corpus, name, fmt))
    V0, _ = meshcheck.weld(C, 0.0)
    V, F = meshcheck.weld(C, 1e-7)
    assert len(V0) > len(V)
    rep = meshcheck.edge_report(F)
    vol = meshcheck.signed_volume(V, F) * p["scale"] ** 3
    if name == "broken_open":
        assert rep["open"] > 0 and rep["nonmanifold"] == 0
    elif name == "broken_nonmanifold_edge":
        assert rep["nonmanifold"] == 1 and rep["open"] == 0
    elif name == "broken_one_flipped":
        assert rep["inconsistent"] == 3 and rep["open"] == 0 and rep["nonmanifold"] == 0
    elif name == "degenerate_and_duplicate":
        assert rep["nonmanifold"] > 0  # the 3 duplicates (and the collinear sliver) until dropped
    else:
        assert rep == dict(open=0, nonmanifold=0, inconsistent=0)
        if name == "inward_wound":
            vol = -vol
        if p["bodies"] == 1 or p["expect"][0] == "builds":  # no overlap: the shells' volumes add up
            assert vol == pytest.approx(p["volume"], rel=1e-6)


# ---------------------------------------------------------------------------------------------------------------
# The solver on the corpus

def _build(path, p, dx):
    """Solver.from_surface with the defaults, recording warnings; returns (solver, warning messages)."""
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        s = sh.Solver.from_surface(path, dx, scale=p["scale"])
    return s, [str(x.message) for x in w]


@pytest.fixture(scope="module")
def built():
    """One solver per (part, spacing) at a time: the tests of a case reuse it (each sets all its conditions)."""
    cache = {}

    def get(corpus, name, k):
        key = (name, k)
        if key not in cache:
            cache.clear()
            p = PARTS[name]
            try:
                cache[key] = (*_build(_path(corpus, name), p, p["dx"][k]), None)
            except ValueError as e:
                cache[key] = (None, [], e)
        return cache[key]
    return get


@pytest.mark.parametrize("name,k", _cases("build"))
def test_cloud_builds_or_names_the_reason(corpus, built, name, k):
    """Expected-to-build parts build with the defaults, with the warnings the manifest requires and no others
    (beyond those it allows); broken files raise ValueError matching the reason."""
    p = PARTS[name]
    kind, rx = p["expect"]
    s, msgs, err = built(corpus, name, k)
    if kind == "error":
        assert err is not None, f"{name} built; expected an error matching /{rx}/"
        reason = str(err).replace(_path(corpus, name), "FILE")  # the file's name must not supply the reason
        assert re.search(rx, reason, re.I), f"wrong reason: {err}"
        return
    assert err is None, f"{name} at dx = {p['dx'][k]:g}: {err}"
    assert s.n_particles > 0
    if kind == "warns":
        assert any(re.search(rx, m, re.I) for m in msgs), f"no warning matching /{rx}/ in {msgs}"
    allowed = "|".join(x for x in (rx if kind == "warns" else "", p["may_warn"]) if x)
    extra = [m for m in msgs if not (allowed and re.search(allowed, m, re.I))]
    assert not extra, f"unexpected warnings: {extra}"


@pytest.mark.parametrize("name,fmt", [pytest.param(n, f, marks=[pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[
    (f"build_{f}", n, 0)])] if (f"build_{f}", n, 0) in KNOWN_FAILURES else [], id=f"{n}-{f}")
    for n, p in PARTS.items() for f in p["files"] if f in ("ply", "off")])
def test_ply_and_off_files_build(corpus, name, fmt):
    """PLY and OFF (issue 17's reading list): the part's .ply / .off copy builds at dx1 like its primary file,
    with no warning beyond those the manifest allows."""
    p = PARTS[name]
    s, msgs = _build(_path(corpus, name, fmt), p, p["dx"][0])
    assert s.n_particles > 0
    allowed = "|".join(x for x in (p["expect"][1] if p["expect"][0] == "warns" else "", p["may_warn"]) if x)
    assert all(allowed and re.search(allowed, m, re.I) for m in msgs), msgs


def _solver_or_fail(corpus, built, name, k):
    s, _, err = built(corpus, name, k)
    if err is not None:
        pytest.fail(f"the cloud did not build: {err}")
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    return s


BUILDING = [n for n, p in PARTS.items() if p["expect"][0] != "error"]


@pytest.mark.parametrize("name,k", _cases("patch_D", BUILDING))
def test_patch_test_dirichlet(corpus, built, name, k):
    """T prescribed on every patch: solve_steady returns the harmonic quadratic to <= 1e-8 relative."""
    s = _solver_or_fail(corpus, built, name, k)
    T, _ = harmonic_quadratic(np.asarray(s.positions))
    s.set_temperature("all", value=T)
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady(linear_solver="direct")
    err = np.abs(np.asarray(s.temperature) - T).max() / np.abs(T).max()
    assert err <= 1e-8


@pytest.mark.parametrize("name,k", _cases("patch_R", BUILDING))
def test_patch_test_convection(corpus, built, name, k):
    """Convection (alpha = 1) on every patch with the per-particle ambient T + grad T . n (n the particle's
    outward normal on that patch): solve_steady returns T to <= 1e-8 relative."""
    s = _solver_or_fail(corpus, built, name, k)
    T, g = harmonic_quadratic(np.asarray(s.positions))
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    for j, pname in enumerate(s.patch_names):
        sel = np.where(patch == j)[0]
        where = {int(i): m for i, m in zip(part[sel], sel)}
        idx = np.asarray(s.patch_particles(pname))
        n = normal[[where[int(i)] for i in idx]]
        s.set_convection(pname, alpha=1.0, ambient=T[idx] + np.einsum("ij,ij->i", g[idx], n))
    s.temperature = np.zeros(s.n_particles)
    s.solve_steady(linear_solver="direct")
    err = np.abs(np.asarray(s.temperature) - T).max() / np.abs(T).max()
    assert err <= 1e-8


@pytest.mark.parametrize("name,k", _cases("balance", BUILDING))
def test_uniform_flux_heat_balance(corpus, built, name, k):
    """A uniform flux q = 1 W/m^2 on every patch, 5 forward Euler steps of half the stable step from T = 0
    (rho c = 1, k = 1): the heat content rises by q A t, A the tessellated surface's area (the union's), to 1e-3
    relative (issue 18's 0.1 % on sum a_k plus its 1e-10 on the balance). With ``boundary_areas``: sum a_k = A
    within 1e-3, and the rise = q sum(a_k) t to 1e-10."""
    s = _solver_or_fail(corpus, built, name, k)
    p = PARTS[name]
    q = 1.0
    s.set_flux("all", q=q)
    s.temperature = np.zeros(s.n_particles)
    h0 = s.heat_content()
    dt = 0.5 * s.stable_dt()
    t_end = s.time + 5 * dt
    s.advance(t_end, dt)
    rise = s.heat_content() - h0
    t = 5 * dt
    if hasattr(s, "boundary_areas"):
        a = float(np.sum(s.boundary_areas))
        assert a == pytest.approx(p["area"], rel=1e-3)
        assert rise == pytest.approx(q * a * t, rel=1e-10)
    assert rise == pytest.approx(q * p["area"] * t, rel=1e-3)


@pytest.mark.parametrize("name,k", [("occ_sensor_housing", 0)])
def test_edge_closures_stay_bounded_at_near_right_edges(corpus, built, name, k):
    """The housing's faces meet 3.8e-10 off a right angle: counted as two nearly parallel dropped directions they
    gave edge-closure gammas of +-1e9, per-membership areas up to 1e9 dx^2 and sum a_k = -1200 A (main before the
    fix; docs/developer/boundary-areas.md). Measured after: sum a_k / A - 1 = +1.14 % (the scheme's consistency gap,
    asserted within 1.5x), the largest abs(a_k) 18.1 dx^2 (1.0e9 before), asserted below 27 dx^2 (1.5x)."""
    s = _solver_or_fail(corpus, built, name, k)
    a = np.asarray(s.boundary_areas)
    dx = PARTS[name]["dx"][k]
    assert abs(a.sum() / PARTS[name]["area"] - 1) < 1.5 * 0.0114
    assert np.abs(a).max() < 27 * dx * dx
