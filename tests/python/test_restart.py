"""`sphheat run CASE --resume DIR`: a run stopped at any step (SIGTERM, or killed hard after a
field output) and resumed ends equal, bit for bit, to the uninterrupted run: the last field file,
probes.csv, errors.csv and series.pvd. A changed case file, or a field file of another h, is refused naming both values; a missing
or empty folder is refused clearly."""

import json
import random
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

SPHHEAT = shutil.which("sphheat")
pytestmark = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

# The paper's case R on [-1, 1]^3 (so errors.csv is written too), with an output time between
# field steps so that the restart must not write it twice.
CASE = """\
[geometry]
type = "box"
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
dx = {dx}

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
t_end = {t_end}
dt = {dt}
{integrator}

[output]
every = {every}
times = [{t_mid}]
probes = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5], [1.0, 1.0, 1.0]]
exact = "paper_r"
"""

INTEGRATORS = {
    "euler": 'integrator = "euler"',
    "theta": 'integrator = "theta"\ntheta = 0.5\nlinear_solver = "bicgstab"',
    "rkl2": 'integrator = "rkl2"',
}


def case_text(integrator, dx=0.25, dt=0.001, steps=150, every=7):
    return CASE.format(dx=dx, dt=dt, t_end=steps * dt, every=every, t_mid=0.3456 * steps * dt,
                       integrator=INTEGRATORS[integrator])


def run_cli(*args):
    return subprocess.run([SPHHEAT, *map(str, args)], capture_output=True, text=True, timeout=600)


def field_steps(out):
    return sorted(int(m.group(1)) for p in out.glob("fields_*.vtu") if (m := re.fullmatch(r"fields_(\d+)\.vtu", p.name)))


def assert_same_run(full, resumed):
    """The resumed folder holds, byte for byte, what the uninterrupted run wrote."""
    last = max(field_steps(full))
    assert field_steps(resumed) == field_steps(full)
    a = meshio.read(full / f"fields_{last:06d}.vtu").point_data["T"]
    b = meshio.read(resumed / f"fields_{last:06d}.vtu").point_data["T"]
    assert a.dtype == np.float64 and np.array_equal(a, b), f"largest difference {np.max(np.abs(a - b))}"
    for name in ["probes.csv", "errors.csv", "boundaries.csv", "series.pvd"] + [p.name for p in full.glob("fields_*.vtu")]:
        assert (full / name).read_bytes() == (resumed / name).read_bytes(), name
    ja, jb = (json.loads((d / "run.json").read_text()) for d in (full, resumed))
    assert jb["status"] == "completed" and jb["steps"] == ja["steps"] and jb["time"] == ja["time"]
    assert jb["case_hash"] == ja["case_hash"] and "resumed_from" in jb


@pytest.fixture(scope="module")
def full_runs(tmp_path_factory):
    """Uninterrupted runs of the small case (dx = 0.25, 150 steps, fields every 7 steps)."""
    runs = {}
    for name in INTEGRATORS:
        d = tmp_path_factory.mktemp(f"full_{name}")
        (d / "case.toml").write_text(case_text(name))
        r = run_cli("run", d / "case.toml", "--out", d / "out", "--quiet")
        assert r.returncode == 0, r.stderr
        runs[name] = d
    return runs


@pytest.mark.parametrize("integrator", list(INTEGRATORS))
@pytest.mark.parametrize("keep", [0, 3, 9, 21])
def test_killed_after_a_field_output_resumes_bit_for_bit(tmp_path, full_runs, integrator, keep):
    """A run killed hard right after its field output number `keep` (its folder then holds the
    outputs up to there: fields, probes.csv, errors.csv and series.pvd as they were written then)
    and resumed ends as the uninterrupted run, byte for byte."""
    full = full_runs[integrator] / "out"
    case = full_runs[integrator] / "case.toml"
    steps = field_steps(full)
    stop = steps[keep]
    part = tmp_path / "out"
    shutil.copytree(full, part)
    for s in steps[keep + 1:]:
        (part / f"fields_{s:06d}.vtu").unlink()
    # The outputs as the run had written them at that step: probes.csv one row per step so far,
    # errors.csv and series.pvd one entry per field output so far.
    stop_t = float(meshio.read(full / f"fields_{stop:06d}.vtu").field_data["sphheat_time"][0])
    lines = (full / "probes.csv").read_text().splitlines(keepends=True)
    head = [line for line in lines if line.startswith("#")] + [next(line for line in lines if not line.startswith("#"))]
    rows = lines[len(head):]
    (part / "probes.csv").write_text("".join(head + rows[:stop + 1]))
    errors = (full / "errors.csv").read_text().splitlines(keepends=True)
    (part / "errors.csv").write_text("".join(e for e in errors if e[0] in "#t" or float(e.split(",")[0]) <= stop_t))
    bounds = (full / "boundaries.csv").read_text().splitlines(keepends=True)
    (part / "boundaries.csv").write_text("".join(e for e in bounds if e[0] in "#t" or float(e.split(",")[0]) <= stop_t))
    pvd = (full / "series.pvd").read_text()
    (part / "series.pvd").write_text(re.sub(r'    <DataSet timestep="([^"]+)"[^\n]*\n',
                                            lambda m: m.group(0) if float(m.group(1)) <= stop_t else "", pvd))
    (part / "run.json").unlink()
    r = run_cli("run", case, "--resume", part, "--quiet")
    assert r.returncode == 0, r.stderr
    assert_same_run(full, part)


@pytest.mark.parametrize("integrator", ["euler", "theta"])
def test_sigterm_at_a_random_step_then_resume(tmp_path, integrator):
    """SIGTERM at a random moment (after a randomly chosen number of field outputs exist) stops
    the run after its current step; --resume continues from the last field output and ends equal,
    bit for bit, to the uninterrupted run. dx = 0.2 (1331 particles), 1000 steps, so that the run
    lasts long enough (about a second) to be caught mid-way."""
    case = tmp_path / "case.toml"
    case.write_text(case_text(integrator, dx=0.2, dt=2e-4, steps=1000, every=25))
    full = tmp_path / "full"
    r = run_cli("run", case, "--out", full, "--quiet")
    assert r.returncode == 0, r.stderr
    rng = random.Random(f"restart-{integrator}")
    wanted = rng.randint(3, 40)
    part = tmp_path / "part"
    p = subprocess.Popen([SPHHEAT, "run", str(case), "--out", str(part), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while len(list(part.glob("fields_*.vtu"))) < wanted and p.poll() is None:
        assert time.time() < deadline, "the run did not get going"
        time.sleep(0.002)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    if p.returncode == 0:
        pytest.skip("the run ended before the signal arrived (machine too fast for this case)")
    assert p.returncode == 128 + signal.SIGTERM, err
    meta = json.loads((part / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["steps"] < 1000
    print(f"{integrator}: stopped at step {meta['steps']} with {len(field_steps(part))} field files")
    r = run_cli("run", case, "--resume", part, "--quiet")
    assert r.returncode == 0, r.stderr
    assert_same_run(full, part)


def test_changed_case_file_is_refused_naming_both_hashes(tmp_path, full_runs):
    """After an edit of the case file the restart is refused; the error names the hash in the field
    file and that of the edited case, and nothing in the folder is touched."""
    part = tmp_path / "out"
    shutil.copytree(full_runs["euler"] / "out", part)
    before = {p.name: p.read_bytes() for p in part.iterdir()}
    old = json.loads((part / "run.json").read_text())["case_hash"]
    case = tmp_path / "case.toml"
    case.write_text((full_runs["euler"] / "case.toml").read_text().replace("alpha = 1.0", "alpha = 2.0"))
    r = run_cli("run", case, "--resume", part, "--quiet")
    assert r.returncode == 1
    m = re.search(r"case file changed: .*fields_000150\.vtu was written by a case file with hash ([0-9a-f]{16}), "
                  r".*case\.toml has hash ([0-9a-f]{16})", r.stderr)
    assert m, r.stderr
    assert m.group(1) == old and m.group(2) != old
    assert {p.name: p.read_bytes() for p in part.iterdir()} == before


H_FIELD = re.compile(rb'(<DataArray type="Float64" Name="sphheat_h" NumberOfTuples="1" format="ascii">)([^<]*)(</DataArray>\n?)')


def test_field_files_store_h_and_another_h_is_refused(tmp_path, full_runs):
    """The field files store the run's smoothing length (run.json's h, 17 digits): the case file
    alone does not fix h, since the default h_over_dx changed between versions. A field file
    written at another h (as by an sphheat with the old default 1.5 dx) is refused naming both
    values, and one without the stored h (an sphheat before it) is refused too; the folder is
    left untouched."""
    out = full_runs["euler"] / "out"
    h = json.loads((out / "run.json").read_text())["h"]
    assert h == 0.25  # dx = 0.25, positive scheme with compact supports: h_over_dx 1.0 by default
    for f in out.glob("fields_*.vtu"):
        m = H_FIELD.search(f.read_bytes())
        assert m and float(m.group(2)) == h, f.name
    case = full_runs["euler"] / "case.toml"
    for edit, pattern in [(lambda m: m.group(1) + b"0.375" + m.group(3),
                           r"fields_000150\.vtu was written with smoothing length h = 0\.375, this run has h = 0\.25 "),
                          (lambda m: b"", r"fields_000150\.vtu does not store the smoothing length \(field data sphheat_h")]:
        part = tmp_path / f"out{len(pattern)}"
        shutil.copytree(out, part)
        for f in part.glob("fields_*.vtu"):
            f.write_bytes(H_FIELD.sub(edit, f.read_bytes()))
        before = {p.name: p.read_bytes() for p in part.iterdir()}
        r = run_cli("run", case, "--resume", part, "--quiet")
        assert r.returncode == 1 and re.search(pattern, r.stderr), r.stderr
        assert "start a fresh run without --resume" in r.stderr
        assert {p.name: p.read_bytes() for p in part.iterdir()} == before


def test_missing_or_empty_folder_is_refused(tmp_path, full_runs):
    case = full_runs["euler"] / "case.toml"
    r = run_cli("run", case, "--resume", tmp_path / "nothere", "--quiet")
    assert r.returncode == 1 and "--resume" in r.stderr and "nothere: no such folder" in r.stderr
    assert not (tmp_path / "nothere").exists()
    (tmp_path / "empty").mkdir()
    r = run_cli("run", case, "--resume", tmp_path / "empty", "--quiet")
    assert r.returncode == 1 and re.search(r"empty: no field output \(fields_NNNNNN\.vtu\) to continue from", r.stderr)
    r = run_cli("run", case, "--resume", tmp_path / "empty", "--out", tmp_path / "other")
    assert r.returncode == 1 and "leave out --out" in r.stderr


def test_truncated_latest_field_file_falls_back(tmp_path, full_runs):
    """A field file that cannot be read (a disk filled mid-write, outside sphheat's atomic
    writes) is passed over for the one before, and the run still ends as the uninterrupted one."""
    full = full_runs["euler"] / "out"
    part = tmp_path / "out"
    shutil.copytree(full, part)
    for s in field_steps(full)[4:]:
        (part / f"fields_{s:06d}.vtu").unlink()
    last = part / f"fields_{field_steps(full)[3]:06d}.vtu"
    last.write_bytes(last.read_bytes()[:2000])
    r = run_cli("run", full_runs["euler"] / "case.toml", "--resume", part)
    assert r.returncode == 0, r.stderr
    assert f"resuming from {part}/fields_{field_steps(full)[2]:06d}.vtu" in r.stdout
    assert_same_run(full, part)


# Adaptive steps (time.dt = "auto"): the field files carry the controller's state (the dt it tries
# next, the rejections so far), so a resumed run takes the very steps of the uninterrupted one.
ADAPTIVE = {
    "euler": 'integrator = "euler"\nrtol = {rtol}\natol = 1e-9',
    # ILUT: a factorising solver, so the steps lie on the ladder and reuse cached factorisations,
    # which a resumed run rebuilds.
    "theta": 'integrator = "theta"\nlinear_solver = "bicgstab_ilut"\nrtol = {rtol}\natol = 1e-9',
    "crank_nicolson": 'integrator = "theta"\ntheta = 0.5\nlinear_solver = "bicgstab"\nrtol = {rtol}\natol = 1e-9',
    "rkl2": 'integrator = "rkl2"\nrtol = {rtol}\natol = 1e-9',
}


def adaptive_case_text(integrator, dx, t_end, every, rtol):
    return CASE.format(dx=dx, dt='"auto"', t_end=t_end, every=every, t_mid=0.3456 * t_end,
                       integrator=ADAPTIVE[integrator].format(rtol=rtol))


def copy_as_written_at(full, part, stop):
    """`part` as the run had written it right after the field output of step `stop`."""
    steps = field_steps(full)
    shutil.copytree(full, part)
    for s in steps:
        if s > stop:
            (part / f"fields_{s:06d}.vtu").unlink()
    stop_t = float(meshio.read(full / f"fields_{stop:06d}.vtu").field_data["sphheat_time"][0])
    lines = (full / "probes.csv").read_text().splitlines(keepends=True)
    head = [line for line in lines if line.startswith("#")] + [next(line for line in lines if not line.startswith("#"))]
    (part / "probes.csv").write_text("".join(head + lines[len(head):][:stop + 1]))
    errors = (full / "errors.csv").read_text().splitlines(keepends=True)
    (part / "errors.csv").write_text("".join(e for e in errors if e[0] in "#t" or float(e.split(",")[0]) <= stop_t))
    pvd = (full / "series.pvd").read_text()
    (part / "series.pvd").write_text(re.sub(r'    <DataSet timestep="([^"]+)"[^\n]*\n',
                                            lambda m: m.group(0) if float(m.group(1)) <= stop_t else "", pvd))
    (part / "run.json").unlink()


@pytest.mark.parametrize("integrator", list(ADAPTIVE))
def test_adaptive_run_killed_after_a_field_output_resumes_bit_for_bit(tmp_path, integrator):
    """dt = "auto" on the small case (dx = 0.25): killed hard after field outputs 0, 2 and 5 and
    resumed, the run ends as the uninterrupted one byte for byte, rejections included; the
    summary and run.json count accepted and rejected steps."""
    case = tmp_path / "case.toml"
    case.write_text(adaptive_case_text(integrator, dx=0.25, t_end=0.5, every=3, rtol=1e-4))
    full = tmp_path / "full"
    r = run_cli("run", case, "--out", full)
    assert r.returncode == 0, r.stderr
    meta = json.loads((full / "run.json").read_text())
    a = meta["adaptive"]
    assert meta["dt"] == "auto" and a["accepted"] == meta["steps"] >= 10 and a["last_dt"] > 0
    assert re.search(rf"done: {meta['steps']} steps accepted \({a['rejected']} rejected, last dt ", r.stdout), r.stdout
    assert re.search(r"step \d+  t = \S+ \(\d+ %\)  dt = \S+  rejected \d+", r.stdout), r.stdout
    last = meshio.read(full / f"fields_{max(field_steps(full)):06d}.vtu").field_data
    assert float(last["sphheat_time"][0]) == 0.5 and int(last["sphheat_rejected"][0]) == a["rejected"]
    for keep in (0, 2, 5):
        part = tmp_path / f"part{keep}"
        copy_as_written_at(full, part, field_steps(full)[keep])
        r = run_cli("run", case, "--resume", part, "--quiet")
        assert r.returncode == 0, r.stderr
        assert_same_run(full, part)
        assert json.loads((part / "run.json").read_text())["adaptive"] == a


@pytest.mark.parametrize("integrator", ["euler", "theta"])
def test_adaptive_sigterm_at_a_random_step_then_resume(tmp_path, integrator):
    """As test_sigterm_at_a_random_step_then_resume with dt = "auto": SIGTERM after a random number
    of field outputs, --resume, and the run ends equal bit for bit to the uninterrupted one. dx =
    0.2, tolerances that take several hundred accepted steps."""
    rtol = {"euler": 1e-6, "theta": 1e-6}[integrator]
    case = tmp_path / "case.toml"
    case.write_text(adaptive_case_text(integrator, dx=0.2, t_end=0.5, every=10, rtol=rtol))
    full = tmp_path / "full"
    r = run_cli("run", case, "--out", full, "--quiet")
    assert r.returncode == 0, r.stderr
    total = json.loads((full / "run.json").read_text())["steps"]
    assert total >= 300, total
    rng = random.Random(f"adaptive-restart-{integrator}")
    wanted = rng.randint(3, total // 10 - 3)
    part = tmp_path / "part"
    p = subprocess.Popen([SPHHEAT, "run", str(case), "--out", str(part), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while len(list(part.glob("fields_*.vtu"))) < wanted and p.poll() is None:
        assert time.time() < deadline, "the run did not get going"
        time.sleep(0.002)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    if p.returncode == 0:
        pytest.skip("the run ended before the signal arrived (machine too fast for this case)")
    assert p.returncode == 128 + signal.SIGTERM, err
    meta = json.loads((part / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["steps"] < total
    print(f"{integrator}: stopped at step {meta['steps']} of {total} with {len(field_steps(part))} field files")
    r = run_cli("run", case, "--resume", part, "--quiet")
    assert r.returncode == 0, r.stderr
    assert_same_run(full, part)
