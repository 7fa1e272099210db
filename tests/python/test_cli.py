"""The `sphheat` command: case files, outputs read back by real clients (meshio, numpy, json),
bit-for-bit agreement with the Python Solver, bad case files, and clean interruption."""

import io
import json
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

import sphheat_core as sh
from sphheat_core.paper import paper_solver

ROOT = Path(__file__).resolve().parents[2]
SPHHEAT = shutil.which("sphheat")
pytestmark = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

SMALL = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = 0.2

[material]
rho = 1.0
c = 1.0
conductivity = 1.0

[initial]
temperature = 1.0

[[boundary]]
patches = "all"
kind = "convection"
alpha = 1.0
ambient = 0.0

[time]
t_end = 0.05
dt = 0.001

[output]
every = 10
times = [0.001, 0.025]
probes = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5], [1.0, 1.0, 1.0]]
exact = "paper_r"
"""


def run_cli(*args, **kw):
    return subprocess.run([SPHHEAT, *map(str, args)], capture_output=True, text=True, timeout=600, **kw)


def read_csv(path):
    # numpy takes field names from the first line even when it is a comment: drop comments first.
    lines = [ln for ln in Path(path).read_text().splitlines() if not ln.startswith("#")]
    return np.genfromtxt(io.StringIO("\n".join(lines)), delimiter=",", names=True)


@pytest.fixture
def small_case(tmp_path):
    case = tmp_path / "small.toml"
    case.write_text(SMALL)
    return case


def test_outputs_read_back_by_real_clients(small_case, tmp_path):
    """The .pvd/.vtu series opens in meshio with the solver's point count, temperatures and classes;
    probes.csv and errors.csv load in numpy; run.json in json."""
    out = tmp_path / "out"
    r = run_cli("run", small_case, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    s = paper_solver("R", dx=0.2)
    s.advance(t_end=0.05, dt=1e-3)
    files = re.findall(r'file="([^"]+)"', (out / "series.pvd").read_text())
    # Step 0, the listed times (steps 1 and 25), every 10 steps, and the last step.
    assert files == [f"fields_{k:06d}.vtu" for k in (0, 1, 10, 20, 25, 30, 40, 50)]
    last = meshio.read(out / files[-1])
    assert last.points.shape == (s.n_particles, 3)
    np.testing.assert_array_equal(last.points, s.positions)
    np.testing.assert_array_equal(last.point_data["T"], s.temperature)
    np.testing.assert_array_equal(last.point_data["class"], s.particle_class)
    np.testing.assert_array_equal(last.point_data["q"], s.flux())
    np.testing.assert_array_equal(last.point_data["T_exact"], sh.exact.case_r(s.positions, 0.05))
    probes = read_csv(out / "probes.csv")
    assert len(probes) == 51 and probes["t"][-1] == 0.05
    assert probes["p2_nearest"][-1] == s.temperature[-1]  # C = (1, 1, 1) is the last particle
    # The interpolation at a probe that sits on a particle agrees with it to the method's accuracy.
    assert abs(probes["p0_interp"][-1] - probes["p0_nearest"][-1]) < 1e-2
    errors = read_csv(out / "errors.csv")
    re1, re2, _ = sh.error_measures(s.temperature, sh.exact.case_r(s.positions, 0.05))
    assert errors["Re1"][-1] == pytest.approx(re1, rel=1e-15) and errors["Re2"][-1] == pytest.approx(re2, rel=1e-15)
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == 50
    assert meta["particles"]["total"] == s.n_particles and meta["particles"]["type_ii"] == 12 * 9 + 8
    assert meta["case"] == SMALL and meta["threads"] >= 1
    assert meta["wall_time_s"]["setup"] > 0
    assert meta["scheme"] == "positive" and 0 <= meta["stencil_residual_max"] < 1e-6


def test_paper_case_equals_python_solver_bit_for_bit(tmp_path):
    """examples/cases/paper_r.toml through the CLI gives exactly the temperatures of the Python
    Solver on the same case (same operators, same step schedule, float64 written losslessly)."""
    out = tmp_path / "r"
    r = run_cli("run", ROOT / "examples/cases/paper_r.toml", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    s = paper_solver("R", dx=0.05)  # the default compact supports, as the case file states
    # The case file keeps the paper's dt = 1e-3 with integrator = "rkl2" (above the compact
    # stencils' Euler limit, about dx^2/6).
    s.advance(t_end=0.2, dt=1e-3, integrator="rkl2")
    files = re.findall(r'file="([^"]+)"', (out / "series.pvd").read_text())
    np.testing.assert_array_equal(meshio.read(out / files[-1]).point_data["T"], s.temperature)


def test_check_reports_counts_and_limit(small_case):
    """`sphheat check` prints the class counts, neighbour statistics and stability limit."""
    r = run_cli("check", small_case)
    assert r.returncode == 0, r.stderr
    assert "1331 particles (interior 729, dirichlet 0, type_i 486, type_ii 116)" in r.stdout
    assert "neighbours within 2h" in r.stdout and "explicit stability limit" in r.stdout


def test_help_and_version():
    """--help describes the commands; --version prints the version."""
    assert "sphheat run CASE.toml" in run_cli("--help").stdout
    assert run_cli("--version").stdout.strip() == f"sphheat {sh.__version__}"


BAD = [
    ("syntax", lambda s: s.replace("dx = 0.2", "dx = = 0.2"), r"small\.toml:5: TOML syntax error"),
    ("unknown key", lambda s: s.replace("dx = 0.2", "dx = 0.2\nspacing = 3"), r"small\.toml:6: unknown key 'geometry\.spacing'"),
    ("wrong type", lambda s: s.replace("rho = 1.0", 'rho = "one"'), r"small\.toml:\d+: material\.rho: expected a number, found a string"),
    ("negative dt", lambda s: s.replace("dt = 0.001", "dt = -0.001"), r"small\.toml:\d+: time\.dt: must be > 0, is -0\.001"),
    ("missing key", lambda s: s.replace("t_end = 0.05\n", ""), r"small\.toml:\d+: time\.t_end: required key is missing"),
    ("unknown face", lambda s: s.replace('patches = "all"', 'patches = ["x+", "top"]'), r"small\.toml:15: boundary: unknown patch 'top'"),
    ("probe outside", lambda s: s.replace("[1.0, 1.0, 1.0]]", "[1.0, 1.0, 1.5]]"), r"small\.toml:\d+: output\.probes: probe 2 at \(1, 1, 1\.5\) is outside"),
    ("dt too large", lambda s: s.replace("dt = 0.001", "dt = 0.5"), r"time\.dt = 0\.5 exceeds the forward Euler stability limit"),
    ("dt neither number nor auto", lambda s: s.replace("dt = 0.001", 'dt = "fast"'),
     r"small\.toml:\d+: time\.dt: expected a number or \"auto\", found \"fast\""),
    ("rtol without auto", lambda s: s.replace("dt = 0.001", "dt = 0.001\nrtol = 1e-3"),
     r"small\.toml:\d+: time\.rtol: applies only to adaptive steps: set time\.dt = \"auto\""),
    ("negative rtol", lambda s: s.replace("dt = 0.001", 'dt = "auto"\nrtol = -1.0'), r"small\.toml:\d+: time\.rtol: must be >= 0"),
    ("zero tolerances", lambda s: s.replace("dt = 0.001", 'dt = "auto"\nrtol = 0.0\natol = 0.0'),
     r"time\.rtol: rtol and atol must not both be 0"),
    ("negative dt_max", lambda s: s.replace("dt = 0.001", 'dt = "auto"\ndt_max = -1.0'), r"time\.dt_max: must be > 0, is -1"),
]


@pytest.mark.parametrize("name, edit, message", BAD, ids=[b[0] for b in BAD])
def test_bad_case_files(tmp_path, name, edit, message):
    """Each bad case file gives a one-line error naming the problem, and a non-zero exit."""
    case = tmp_path / "small.toml"
    case.write_text(edit(SMALL))
    r = run_cli("run", case, "--out", tmp_path / "out", "--quiet")
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert re.search(message, lines[0]), lines[0]


def test_unwritable_output_folder(small_case, tmp_path):
    """An output folder that cannot be created is named in a one-line error."""
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = run_cli("run", small_case, "--out", blocker / "sub", "--quiet")
    assert r.returncode != 0
    assert re.search(r"output folder .*file/sub cannot be created", r.stderr.strip())


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_run_stops_cleanly(tmp_path, sig, code):
    """SIGINT/SIGTERM stop the run after the current step: exit 128 + signal, run.json says
    'interrupted', and every file written so far is whole and readable."""
    case = tmp_path / "long.toml"
    case.write_text(SMALL.replace("t_end = 0.05", "t_end = 1000.0").replace("every = 10", "every = 200"))
    out = tmp_path / "out"
    p = subprocess.Popen([SPHHEAT, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "fields_000200.vtu").exists():
        assert time.time() < deadline and p.poll() is None, "the run did not get going"
        time.sleep(0.05)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, err
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "interrupted" and 200 <= meta["steps"] < 1_000_000
    for name in re.findall(r'file="([^"]+)"', (out / "series.pvd").read_text()):
        assert meshio.read(out / name).points.shape == (1331, 3)
    probes = read_csv(out / "probes.csv")
    assert len(probes) == meta["steps"] + 1 and probes["t"][-1] == pytest.approx(meta["time"], rel=1e-15)
    assert not list(out.glob("*.tmp*")), "a temporary file was left behind"


def test_failed_output_on_the_stop_path_keeps_the_signal_exit_code(tmp_path):
    """A file that cannot be written while the run stops on SIGTERM (here probes.csv, which the stop
    rewrites, replaced by a folder) is reported on stderr, and the exit code stays 128 + 15."""
    case = tmp_path / "long.toml"
    # No field output and no output times: after the initial outputs only the stop writes a file.
    case.write_text(SMALL.replace("t_end = 0.05", "t_end = 1000.0").replace("every = 10", "every = 0")
                    .replace("times = [0.001, 0.025]", "times = []"))
    out = tmp_path / "out"
    p = subprocess.Popen([SPHHEAT, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    probes = out / "probes.csv"
    deadline = time.time() + 120
    while not probes.exists():  # the initial outputs are on disk (probes.csv is queued last)
        assert time.time() < deadline and p.poll() is None, "the run did not get going"
        time.sleep(0.05)
    probes.unlink()
    probes.mkdir()  # the rename of the stop's probes.csv onto it fails
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 143, err
    assert re.search(r"while stopping \(signal 15\): cannot write .*probes\.csv: Is a directory", err), err
    assert json.loads((out / "run.json").read_text())["status"] == "interrupted"


@pytest.mark.parametrize("cloud", ["cloud.csv", "cloud_ascii.vtu", "cloud_binary.vtu"])
def test_particle_file_geometry(tmp_path, cloud):
    """A cloud given as files (positions and volumes as CSV, or as a .vtu with point data
    'volume' written by meshio in ascii or binary; memberships with patch names and normals as
    CSV) runs like the same cloud given to the Python general constructor."""
    box = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.125)
    p, patch, normal = box.boundary_membership
    with open(tmp_path / "cloud.csv", "w") as f:
        f.write("# a unit cube lattice\nx,y,z,volume\n")
        for x, v in zip(box.positions, box.volumes):
            f.write(f"{x[0]:.17g},{x[1]:.17g},{x[2]:.17g},{v:.17g}\n")
    mesh = meshio.Mesh(box.positions, [("vertex", np.arange(box.n_particles)[:, None])],
                       point_data={"volume": box.volumes})
    meshio.vtu.write(tmp_path / "cloud_ascii.vtu", mesh, binary=False)
    meshio.vtu.write(tmp_path / "cloud_binary.vtu", mesh, binary=True, compression=None)
    with open(tmp_path / "faces.csv", "w") as f:
        f.write("particle,patch,nx,ny,nz\n")
        for i, k, n in zip(p, patch, normal):
            f.write(f"{i},{box.patch_names[k]},{n[0]:.17g},{n[1]:.17g},{n[2]:.17g}\n")
    case = tmp_path / "cloud.toml"
    case.write_text(f"""
[geometry]
type = "particles"
particles = "{cloud}"
boundary = "faces.csv"
[method]
h = {1.5 * 0.125!r}
[initial]
temperature = 0.0
[[boundary]]
patches = "z-"
kind = "temperature"
value = 1.0
[[boundary]]
patches = ["x+", "y+"]
kind = "flux"
q = 2.0
[time]
t_end = 0.01
dt = 0.0005
[output]
probes = [[0.5, 0.5, 0.5]]
""")
    out = tmp_path / "out"
    r = run_cli("run", case, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    s = sh.Solver(box.positions, box.volumes, 1.5 * 0.125, p, patch, normal, box.patch_names)
    s.set_temperature("z-", value=1.0)
    s.set_flux(["x+", "y+"], q=2.0)
    s.temperature = np.zeros(s.n_particles)
    s.advance(t_end=0.01, dt=0.0005)
    files = re.findall(r'file="([^"]+)"', (out / "series.pvd").read_text())
    np.testing.assert_array_equal(meshio.read(out / files[-1]).point_data["T"], s.temperature)
    bad = tmp_path / "faces.csv"
    bad.write_text(bad.read_text().replace(f"\n3,", "\n3x,", 1))
    r = run_cli("check", case)
    assert r.returncode != 0 and re.search(r"faces\.csv:\d+: '3x' is not a finite number", r.stderr)


def test_adaptive_case_equals_python_solver_bit_for_bit(tmp_path):
    """time.dt = "auto" in a case file takes the steps of Solver.advance(t_end, "auto", ...) with
    the same tolerances: the same accepted and rejected counts, the same temperatures bit for
    bit (rkl2 and backward Euler with ILUT, whose steps lie on the ladder)."""
    for integrator, extra, kw in [("rkl2", "", {}),
                                  ("theta", 'linear_solver = "bicgstab_ilut"', dict(linear_solver="bicgstab_ilut"))]:
        text = SMALL.replace("dt = 0.001", f'dt = "auto"\nrtol = 1e-4\natol = 1e-8\nintegrator = "{integrator}"\n{extra}')
        text = text.replace("t_end = 0.05", "t_end = 0.5")
        case = tmp_path / f"{integrator}.toml"
        case.write_text(text)
        out = tmp_path / integrator
        r = run_cli("run", case, "--out", out, "--quiet", "--threads", "1")
        assert r.returncode == 0, r.stderr
        meta = json.loads((out / "run.json").read_text())
        s = paper_solver("R", dx=0.2, threads=1)
        s.temperature = 1.0
        rep = s.advance(0.5, "auto", integrator=integrator, rtol=1e-4, atol=1e-8, **kw)
        assert meta["adaptive"]["accepted"] == rep["accepted"] == s.steps_taken == meta["steps"]
        assert meta["adaptive"]["rejected"] == rep["rejected"]
        last = max(out.glob("fields_*.vtu"))
        np.testing.assert_array_equal(meshio.read(last).point_data["T"], s.temperature)
