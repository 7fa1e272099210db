"""The solver's internal particle order (``order="morton"``, issue 9) is invisible at the API: every
accessor of a "morton" solver equals the "given" solver's (bit for bit where only the order of
storage changes, to round-off where sums run in another order), on the lattice, a shuffled lattice
and a sphere, with fixed and compact supports; and the stencils themselves no longer depend on the
numbering of the cloud (each sums over its neighbours in an order fixed by the geometry)."""

import numpy as np
import pytest
import scipy.sparse as sp

import sphheat_core as sh


def cloud_of(s):
    """The cloud of solver s: positions, volumes, memberships (particle, patch, normal), names."""
    p, patch, normal = s.boundary_membership
    return (s.positions.copy(), s.volumes.copy(), np.asarray(p), np.asarray(patch), np.asarray(normal),
            list(s.patch_names))


def permuted(cloud, perm):
    """The cloud with particle k of the result being particle perm[k] of the input."""
    x, vol, p, patch, normal, names = cloud
    inverse = np.empty_like(perm)
    inverse[perm] = np.arange(len(perm))
    return x[perm], vol[perm], inverse[p], patch, normal, names


def solver(cloud, h, **kw):
    x, vol, p, patch, normal, names = cloud
    return sh.Solver(x, vol, h, p, patch, normal, names, **kw)


def lattice(dx=0.25):
    return cloud_of(sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=dx)), 1.5 * dx


def shuffled(dx=0.25, seed=3):
    c, h = lattice(dx)
    return permuted(c, np.random.default_rng(seed).permutation(len(c[0]))), h


def sphere():
    return cloud_of(sh.Solver.sphere(center=(0, 0, 0), radius=1.0, dx=0.25)), 1.5 * 0.25


CLOUDS = {"lattice": lattice, "shuffled": shuffled, "sphere": sphere}


def back(a, perm):
    """Matrix a of a cloud permuted by perm, renumbered into the unpermuted cloud's ids."""
    n = a.shape[0]
    p = sp.csr_matrix((np.ones(n), (perm, np.arange(n))), shape=(n, n))
    return (p @ a @ p.T).tocsr()


def same_bits(a, b):
    a, b = sp.csr_matrix(a), sp.csr_matrix(b)
    a.sort_indices()
    b.sort_indices()
    return (a.shape == b.shape and np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices)
            and np.array_equal(a.data, b.data))


@pytest.mark.parametrize("support", ["fixed", "compact"])
def test_stencils_do_not_depend_on_the_numbering(support):
    """A shuffled lattice gives the lattice's stencils bit for bit: the weight of every (particle,
    neighbour) pair, the ghosts' beta and the supports (before, 4 of 68,921 compact supports
    changed with the order of the sums, docs/performance.md)."""
    base, h = lattice(0.2)
    perm = np.random.default_rng(17).permutation(len(base[0]))
    ref = solver(base, h, support=support)
    shuf = solver(permuted(base, perm), h, support=support)
    for s in (ref, shuf):
        s.set_convection("all", alpha=2.0, ambient=0.5)
    a, b = ref.positive_stencils(), shuf.positive_stencils()
    assert same_bits(back(b["weights"], perm), a["weights"])
    assert np.array_equal(b["support"], a["support"][perm])
    assert np.array_equal(b["residual"], a["residual"][perm])
    # Memberships follow their particles; beta of a membership is the same bits.
    pa, ka, _ = ref.boundary_membership
    pb, kb, _ = shuf.boundary_membership
    inverse = np.empty_like(perm)
    inverse[perm] = np.arange(len(perm))
    ia = {(int(i), int(k)): m for m, (i, k) in enumerate(zip(pa, ka))}
    assert all(b["beta"][m] == a["beta"][ia[(int(perm[i]), int(k))]] for m, (i, k) in enumerate(zip(pb, kb)))
    if support == "compact":
        assert len(np.unique(a["support"][a["support"] > 0])) > 1  # the choice of support is exercised


def pair(cloud, h, **kw):
    """A "given" and a "morton" solver on one cloud, with per-particle material, source and
    boundary data, convection on some patches, a temperature patch and a flux patch."""
    out = []
    x = cloud[0]
    n = len(x)
    for order in ("given", "morton"):
        s = solver(cloud, h, order=order, **kw)
        assert s.order == order
        s.set_material(rho=1.0 + 0.1 * x[:, 0] ** 2, c=2.0 + 0.0 * x[:, 1], conductivity=1.0)
        s.set_source(0.3 + x[:, 2])
        names = list(s.patch_names)
        if len(names) == 1:
            s.set_convection(names, alpha=1.0 + 0.5 * (x[:, 0] > 0), ambient=0.25)
        else:
            s.set_convection(["x-", "x+", "y-"], alpha=1.5, ambient=0.0)
            s.set_temperature("z-", 1.0)
            members = s.patch_particles("z+")
            s.set_flux("z+", 0.5 + x[members, 0] * 0.0 + 0.1 * np.arange(len(members)) / len(members))
        s.temperature = 1.0 + 0.2 * x[:, 0] - 0.1 * x[:, 1] ** 2
        out.append(s)
    assert out[1].n_particles == n
    return out


ACCESSORS = ["positions", "volumes", "rho", "c", "conductivity", "source", "temperature", "particle_class",
             "neighbour_counts"]


@pytest.mark.parametrize("support", ["fixed", "compact"])
@pytest.mark.parametrize("name", list(CLOUDS))
def test_every_accessor_equals_the_given_solver(name, support):
    cloud, h = CLOUDS[name]()
    g, m = pair(cloud, h, support=support)
    for attr in ACCESSORS:
        assert np.array_equal(getattr(m, attr), getattr(g, attr)), attr
    for a, b in zip(m.boundary_membership, g.boundary_membership):
        assert np.array_equal(a, b)
    for pn in g.patch_names:
        assert np.array_equal(m.patch_particles(pn), g.patch_particles(pn))
    for a, b in zip(m.neighbours(), g.neighbours()):
        assert np.array_equal(a, b)
    assert np.array_equal(m.kappa(), g.kappa())
    assert np.array_equal(m.constraint_normal(), g.constraint_normal())
    sm, sg = m.positive_stencils(), g.positive_stencils()
    for key in ("weights",):
        assert same_bits(sm[key], sg[key]), key
    for key in ("beta", "residual", "support", "iterations"):
        assert np.array_equal(sm[key], sg[key]), key
    # The operator: its off-diagonal entries are the stencil weights times 1/(rho c), the same bits;
    # the diagonal sums the row in column order, which the permutation changes: round-off.
    am, bm = m.semi_discrete_operator()
    ag, bg = g.semi_discrete_operator()
    assert np.array_equal(am.indptr, ag.indptr) and np.array_equal(am.indices, ag.indices)
    scale = abs(ag).max()
    # Measured at most 7.5e-16 of the largest entry over the six cases (the diagonal's sums); bound 1.5x.
    assert abs(am - ag).max() <= 1.1e-15 * scale
    # b: the edge rows' slope of per-particle face data sums over neighbours in index order.
    # Measured at most 3.8e-16 of max abs(b); bound 1.5x.
    assert abs(bm - bg).max() <= 5.6e-16 * abs(bg).max()
    # The limits: measured relative differences up to 2.2e-16 (Gershgorin) and 8.9e-16 (power
    # iteration, from the same start vector in the cloud's order); bounds 1.5x.
    assert abs(m.gershgorin_dt() / g.gershgorin_dt() - 1) <= 3.4e-16
    assert abs(m.stable_dt() / g.stable_dt() - 1) <= 1.4e-15
    assert np.array_equal(m.kappa(), g.kappa())
    assert m.heat_content() == g.heat_content()  # summed in the cloud's order
    # Row-wise assembly (constant data per patch only): rows named in the cloud's ids.
    rows = [0, 3, g.n_particles - 1, 7]
    g2, m2 = (solver(cloud, h, order=o, support=support) for o in ("given", "morton"))
    for s in (g2, m2):
        s.set_convection("all", alpha=1.5, ambient=0.25)
    rm, rg = m2.operator_rows(rows), g2.operator_rows(rows)
    assert rm["halo"] == rg["halo"]
    assert same_bits(rm["weights"], rg["weights"]) and np.array_equal(rm["b"], rg["b"])
    assert abs(rm["a"] - rg["a"]).max() <= 1.8e-15 * scale  # measured 1.2e-15 at most; 1.5x
    # Stepping: every product sums in another order; the fields agree to round-off.
    dt = 0.5 * g.gershgorin_dt()
    for s in (g, m):
        s.advance(t_end=20 * dt, dt=dt)
    t_scale = abs(g.temperature).max()
    err = abs(m.temperature - g.temperature).max() / t_scale
    # Measured up to 1.16e-15 of max abs(T) after 20 steps (sphere, fixed); bound 1.5x.
    assert err <= 1.8e-15, err
    qg = g.flux()
    assert abs(m.flux() - qg).max() <= 2.5e-15 * abs(qg).max()  # measured 1.66e-15 at most; 1.5x
    assert np.array_equal(m.particle_class, g.particle_class)


def test_paper_scheme_operators_come_back_in_the_clouds_order():
    """The paper scheme's operators (plain and boundary gradients, type II interpolation, A) of a
    "morton" solver equal the "given" solver's to round-off, relative to their largest entry
    (measured on the shuffled lattice, dx = 0.25: 9.1e-16, 5.7e-15 and 4.9e-15 (g, k), 5.6e-15,
    2.1e-15; bounds 1.5x), and so do a class override and the field after 10 steps (3.3e-16 K)."""
    cloud, h = shuffled(0.25)
    g, m = (solver(cloud, h, scheme="paper", order=o) for o in ("given", "morton"))
    for s in (g, m):
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)

    def rel(a, b):
        return abs(a - b).max() / abs(b).max()

    assert rel(m.plain_gradient_operator(), g.plain_gradient_operator()) <= 1.4e-15
    (gm, km), (gg, kg) = m.gradient_operator(), g.gradient_operator()
    assert rel(gm, gg) <= 8.6e-15 and rel(km, kg) <= 7.4e-15
    assert rel(m.type_ii_interpolation(), g.type_ii_interpolation()) <= 8.4e-15
    assert rel(m.semi_discrete_operator()[0], g.semi_discrete_operator()[0]) <= 3.1e-15
    m.override_class([0], "type_ii")
    g.override_class([0], "type_ii")
    assert np.array_equal(m.particle_class, g.particle_class)
    for s in (g, m):
        s.advance(t_end=0.01, dt=1e-3)
    assert abs(m.temperature - g.temperature).max() <= 5e-16


@pytest.mark.parametrize("support", ["fixed", "compact"])
def test_one_and_two_threads_identical(support):
    cloud, h = shuffled(0.2)
    out = []
    for threads in (1, 2):
        s = solver(cloud, h, order="morton", threads=threads, support=support)
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)
        s.advance(t_end=10 * s.gershgorin_dt(), dt=s.gershgorin_dt())
        out.append((s.temperature, s.flux(), s.semi_discrete_operator()[0], s.stable_dt()))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
    assert same_bits(out[0][2], out[1][2]) and out[0][3] == out[1][3]


def test_messages_name_the_clouds_particles():
    cloud, h = shuffled(0.25)
    s = solver(cloud, h, order="morton")
    rho = np.ones(s.n_particles)
    rho[5] = -1.0
    with pytest.raises(ValueError, match=r"entry 5 is -1"):
        s.set_material(rho=rho, c=1.0, conductivity=1.0)
    # Found inside (in the internal order), named in the cloud's.
    x, vol, p, patch, normal, names = cloud
    x = x.copy()
    x[300] = x[5]
    with pytest.raises(ValueError, match=r"particles (5 and 300|300 and 5) coincide"):
        solver((x, vol, p, patch, normal, names), h, order="morton")
    with pytest.raises(ValueError, match="unknown particle order 'hilbert'"):
        solver(cloud, h, order="hilbert")
    interior = int(np.flatnonzero(s.particle_class == 0)[0])
    s2 = solver(cloud, h, order="morton", scheme="paper")
    with pytest.raises(ValueError, match=f"particle {interior} at"):
        s2.override_class([interior], "type_ii")



CASE = """\
[geometry]
type = "particles"
particles = "cloud.csv"
boundary = "faces.csv"
[method]
h = {h!r}
order = "{order}"
[initial]
temperature = 1.0
[[boundary]]
patches = "z-"
kind = "temperature"
value = 0.0
[[boundary]]
patches = ["x+", "y+"]
kind = "convection"
alpha = 2.0
ambient = 0.5
[time]
t_end = 0.02
dt = 0.001
[output]
every = 10
probes = [[0.0, 0.0, 0.0], [0.5, 0.25, -0.5]]
"""


# Measured (shuffled lattice, dx = 0.2, 20 steps from T = 1): T differs by 8.9e-16 K at step 10 and
# 1.2e-15 K at step 20, q by 8.6e-16 of its largest value, the probes by 4.4e-16 K; bounds 1.5x
# the largest (the probes share the fields' bound).
TBOUND, QBOUND = 1.8e-15, 1.3e-15


def test_case_file_with_morton_order_writes_the_same_fields(tmp_path):
    """A shuffled cloud from files, run with order = "morton" and "given": the same points, T, q and
    classes in every field file (in the cloud's order), the same probes; and a resumed "morton"
    run ends on the uninterrupted one's bits."""
    import re
    import shutil
    import subprocess

    meshio = pytest.importorskip("meshio")
    exe = shutil.which("sphheat")
    if exe is None:
        pytest.skip("the sphheat executable is not on PATH (pip install .)")
    (x, vol, p, patch, normal, names), h = shuffled(0.2, seed=8)
    with open(tmp_path / "cloud.csv", "w") as f:
        f.write("x,y,z,volume\n")
        for xi, v in zip(x, vol):
            f.write(f"{xi[0]:.17g},{xi[1]:.17g},{xi[2]:.17g},{v:.17g}\n")
    with open(tmp_path / "faces.csv", "w") as f:
        f.write("particle,patch,nx,ny,nz\n")
        for i, k, nrm in zip(p, patch, normal):
            f.write(f"{i},{names[k]},{nrm[0]:.17g},{nrm[1]:.17g},{nrm[2]:.17g}\n")
    out = {}
    for order in ("given", "morton"):
        case = tmp_path / f"{order}.toml"
        case.write_text(CASE.format(h=h, order=order))
        r = subprocess.run([exe, "run", str(case), "--out", str(tmp_path / order), "--quiet"], capture_output=True,
                           text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        out[order] = tmp_path / order
    files = re.findall(r'file="([^"]+)"', (out["given"] / "series.pvd").read_text())
    assert files == re.findall(r'file="([^"]+)"', (out["morton"] / "series.pvd").read_text()) and len(files) == 3
    for name in files:
        g, m = meshio.read(out["given"] / name), meshio.read(out["morton"] / name)
        assert np.array_equal(g.points, m.points) and np.array_equal(g.points, x)
        assert np.array_equal(g.point_data["class"], m.point_data["class"])
        t = g.point_data["T"]
        assert abs(m.point_data["T"] - t).max() <= TBOUND
        assert abs(m.point_data["q"] - g.point_data["q"]).max() <= QBOUND * abs(g.point_data["q"]).max()
    pg = (out["given"] / "probes.csv").read_text().splitlines()
    pm = (out["morton"] / "probes.csv").read_text().splitlines()
    assert [ln for ln in pg if ln.startswith("#")] == [ln for ln in pm if ln.startswith("#")]  # nearest particles
    vg = np.genfromtxt([ln for ln in pg if not ln.startswith("#")][1:], delimiter=",")
    vm = np.genfromtxt([ln for ln in pm if not ln.startswith("#")][1:], delimiter=",")
    assert abs(vg - vm).max() <= TBOUND
    import json
    assert json.loads((out["morton"] / "run.json").read_text())["order"] == "morton"
    # A run killed after its step-10 field output and resumed ends on the bits of the
    # uninterrupted "morton" run (its temperatures read back in the cloud's order).
    full, part = out["morton"], tmp_path / "resumed"
    shutil.copytree(full, part)
    (part / files[-1]).unlink()
    lines = (full / "probes.csv").read_text().splitlines(keepends=True)
    head = [ln for ln in lines if ln.startswith("#")] + [next(ln for ln in lines if not ln.startswith("#"))]
    (part / "probes.csv").write_text("".join(head + lines[len(head):len(head) + 11]))
    pvd = (full / "series.pvd").read_text()
    (part / "series.pvd").write_text(re.sub(r'    <DataSet timestep="([^"]+)"[^\n]*\n',
                                            lambda mt: mt.group(0) if float(mt.group(1)) <= 0.0105 else "", pvd))
    (part / "run.json").unlink()
    r = subprocess.run([exe, "run", str(tmp_path / "morton.toml"), "--resume", str(part), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    for name in (files[-1], "probes.csv"):
        assert (part / name).read_bytes() == (full / name).read_bytes(), name


def test_row_and_radiation_messages_name_the_clouds_particles():
    cloud, h = shuffled(0.25)
    s = solver(cloud, h, order="morton")
    s.set_convection("all", alpha=1.0, ambient=0.0)
    with pytest.raises(ValueError, match="particle 11 is listed twice"):
        s.operator_rows([11, 2, 11])
    s.set_radiation("all", emissivity=0.5, ambient=300.0)
    t = np.full(s.n_particles, 300.0)
    boundary = int(np.flatnonzero(s.particle_class != 0)[3])
    t[boundary] = -1.0
    s.temperature = t
    with pytest.raises((ValueError, RuntimeError), match=f"K of particle {boundary} at"):
        s.advance(t_end=1e-4, dt=1e-4)


def test_views_of_a_morton_solver_stay_valid():
    """The arrays `temperature` and `source` hand out stay valid memory after the next access or
    step (review of the merge: the caches were refilled by a move, which freed the buffer a
    NumPy view still pointed at)."""
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.2, order="morton")
    q = np.arange(s.n_particles) + 1.0
    s.set_source(q)
    a = s.source
    b = s.source
    np.testing.assert_array_equal(a, q)
    np.testing.assert_array_equal(b, q)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.temperature = 1.0 + s.positions[:, 0]
    t0 = s.temperature
    s.step(0.5 * s.gershgorin_dt())
    t1 = s.temperature
    # Views alias the solver's cache (as the "given" solver's alias its field): both show the
    # current field, never freed memory.
    np.testing.assert_array_equal(t0, t1)
    assert np.all(np.isfinite(t1)) and t1.min() > 0.0


def test_rkl2_stage_count_does_not_depend_on_the_order():
    """rkl2 takes its stage count from a power iteration; its start vector is laid out in the
    cloud's order, so both orders take the same stages (review: 8 against 9 stages at this dt,
    fields 1.2e-3 K apart, when the start was laid out in the internal order)."""
    out = []
    for order in ("given", "morton"):
        s = sh.Solver.box(lower=(-1, -1, -1), upper=(1, 1, 1), dx=0.1, order=order)
        s.set_convection("all", alpha=1.0, ambient=0.0)
        s.temperature = np.ones(s.n_particles)
        dt = 18.376 * s.gershgorin_dt()
        s.advance(t_end=dt, dt=dt, integrator="rkl2")
        out.append(s.temperature.copy())
    assert np.abs(out[0] - out[1]).max() < 1e-13  # round-off from the order of the sums


def test_all_flux_steady_solve_pins_the_clouds_particle_zero():
    """An all-flux steady solve drops one particle's equation; it is the cloud's particle 0 in
    either order, so the result and its message are the same (review: drifts of -0.284 and
    -0.376 K/s were reported for one problem). The source has zero input weighed by the particle
    volumes but not by the heat the scheme conserves (the left null vector y of its matrix), so
    the existence test now refuses it, naming the scheme's mean rise: 1.57367e-4 K/s in both
    orders, equal to y . b / sum y from SciPy's null vector (examples/flux_balance.py) to the
    message's 6 digits."""
    from flux_balance import conserved_volumes

    msgs = []
    for order in ("given", "morton"):
        s = sh.Solver.sphere(center=(0, 0, 0), radius=1.0, dx=0.2, order=order)
        x = s.positions
        q = x[:, 0] - np.average(x[:, 0], weights=s.volumes)
        s.set_source(q)
        s.set_flux("all", 0.0)
        with pytest.raises(ValueError, match="no steady state exists") as e:
            s.solve_steady(reference=0.0)
        msgs.append(str(e.value))
        _, b = s.semi_discrete_operator()
        y = conserved_volumes(s)
        said = float(msgs[-1].split("rises by ")[1].split(" K/s")[0])
        assert said == pytest.approx(y @ b / y.sum(), rel=5e-6)
    assert msgs[0] == msgs[1]
    assert "the inputs balance when weighed by the particle volumes" in msgs[0]
