"""Field files of `sphheat run` (issue 9, "outputs cost little"): raw appended VTU read back by
meshio (and by VTK's own reader where the vtk package is installed), `output.precision =
"float32"` equal to the double values rounded to float with T kept double, and every output file
the same bytes for 1 and 2 threads (the background writer only changes when files are written)."""

import shutil
import subprocess
from pathlib import Path

import meshio
import numpy as np
import pytest

SPHHEAT = shutil.which("sphheat")
pytestmark = pytest.mark.skipif(SPHHEAT is None, reason="the sphheat executable is not on PATH (pip install .)")

CASE = """\
[geometry]
type = "box"
dx = 0.25

[initial]
temperature = 1.0

[[boundary]]
patches = "all"
kind = "convection"
alpha = 1.0
ambient = 0.0

[time]
t_end = 0.02
dt = 0.001

[output]
every = 5
probes = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]]
exact = "paper_r"
"""


def run(tmp_path, name, extra="", threads=2):
    case = tmp_path / f"{name}.toml"
    case.write_text(CASE + extra)
    out = tmp_path / name
    r = subprocess.run([SPHHEAT, "run", str(case), "--out", str(out), "--quiet", "--threads", str(threads)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return out


def field_files(out):
    return sorted(out.glob("fields_*.vtu"))


def test_field_files_are_raw_appended_and_read_back(tmp_path):
    out = run(tmp_path, "double")
    files = field_files(out)
    assert [f.name for f in files] == [f"fields_{k:06d}.vtu" for k in (0, 5, 10, 15, 20)]
    head = files[-1].read_bytes()[:4000]
    assert b'<AppendedData encoding="raw">' in head
    assert b'header_type="UInt64"' in head and b'format="binary"' not in head and b'format="appended"' in head
    m = meshio.read(files[-1])
    n = 9**3
    assert m.points.shape == (n, 3) and m.points.dtype == np.float64
    assert [c.type for c in m.cells] == ["vertex"] and len(m.cells[0].data) == n
    for name in ("T", "T_exact", "error"):
        assert m.point_data[name].shape == (n,) and m.point_data[name].dtype == np.float64
    assert m.point_data["q"].shape == (n, 3)
    np.testing.assert_array_equal(m.point_data["error"], m.point_data["T"] - m.point_data["T_exact"])
    assert float(m.field_data["sphheat_time"][0]) == pytest.approx(0.02, abs=1e-15)
    # The probe at the centre sits on a particle: its nearest value is that particle's T.
    rows = [ln for ln in (out / "probes.csv").read_text().splitlines() if not ln.startswith("#")]
    last = dict(zip(rows[0].split(","), rows[-1].split(",")))
    centre = int(np.argmin(np.linalg.norm(m.points, axis=1)))
    assert float(last["p0_nearest"]) == m.point_data["T"][centre]


def test_float32_fields_are_the_doubles_rounded_and_t_stays_double(tmp_path):
    a = run(tmp_path, "double")
    b = run(tmp_path, "single", extra='precision = "float32"\n')
    fa, fb = field_files(a), field_files(b)
    assert [f.name for f in fa] == [f.name for f in fb]
    for x, y in zip(fa, fb):
        assert y.stat().st_size < 0.7 * x.stat().st_size
        ma, mb = meshio.read(x), meshio.read(y)
        # T is kept double (a restart reads it back), so the run itself is the same bits.
        assert mb.point_data["T"].dtype == np.float64
        np.testing.assert_array_equal(mb.point_data["T"], ma.point_data["T"])
        for name in ("T_exact", "error", "q"):
            assert mb.point_data[name].dtype == np.float32
            np.testing.assert_array_equal(mb.point_data[name], ma.point_data[name].astype(np.float32))
        assert mb.points.dtype == np.float32
        np.testing.assert_array_equal(mb.points, ma.points.astype(np.float32))
    for name in ("probes.csv", "errors.csv", "series.pvd"):
        assert (a / name).read_bytes() == (b / name).read_bytes()


def test_a_float32_run_resumes(tmp_path):
    """--resume reads T from a float32 field file: it is kept double, so the resumed run ends
    on the same bits as the uninterrupted one."""
    full = run(tmp_path, "full", extra='precision = "float32"\n')
    part = run(tmp_path, "part", extra='precision = "float32"\n')
    for f in field_files(part)[3:]:
        f.unlink()
    case = tmp_path / "part.toml"
    r = subprocess.run([SPHHEAT, "run", str(case), "--resume", str(part), "--quiet"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    last = field_files(full)[-1].name
    assert (part / last).read_bytes() == (full / last).read_bytes()


def test_outputs_are_the_same_bytes_for_one_and_two_threads(tmp_path):
    one = run(tmp_path, "one", threads=1)
    two = run(tmp_path, "two", threads=2)
    names = sorted(p.name for p in one.iterdir() if p.name != "run.json")
    assert names == sorted(p.name for p in two.iterdir() if p.name != "run.json")
    assert any(n.endswith(".vtu") for n in names)
    for name in names:
        assert (one / name).read_bytes() == (two / name).read_bytes(), name


def test_vtk_reads_the_field_files(tmp_path):
    """VTK's own XML reader (what ParaView uses), where the vtk package is installed."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    for extra in ("", 'precision = "float32"\n'):
        out = run(tmp_path, "vtk32" if extra else "vtk64", extra=extra)
        path = field_files(out)[-1]
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(path))
        reader.Update()
        grid = reader.GetOutput()
        m = meshio.read(path)
        assert grid.GetNumberOfPoints() == 9**3 and grid.GetNumberOfCells() == 9**3
        np.testing.assert_array_equal(vtk_to_numpy(grid.GetPoints().GetData()), m.points)
        for name in ("T", "T_exact", "error", "q", "class"):
            np.testing.assert_array_equal(vtk_to_numpy(grid.GetPointData().GetArray(name)), m.point_data[name])
        assert grid.GetCellType(0) == 1  # VTK_VERTEX


def test_output_benchmark_example(tmp_path, capsys):
    """examples/output_benchmark.py at a small size: the run with outputs writes its field files,
    the bare run nothing but run.json and boundaries.csv's temperature rows (2,531 bytes measured,
    bound 1.5x), and the table and the overhead line are printed."""
    import output_benchmark

    case = tmp_path / "small.toml"
    case.write_text(CASE)
    res = output_benchmark.main(["--case", str(case), "--repeats", "1", "--threads", "1", "--sphheat", SPHHEAT])
    assert res["runs"]["outputs"][0]["fields"] == 5 and res["runs"]["bare"][0]["fields"] == 0
    assert res["medians"]["bare"]["bytes"] < 3800 < res["medians"]["outputs"]["bytes"]
    text = capsys.readouterr().out
    assert "| outputs |" in text and "| bare |" in text and "% (target <= 20 %)" in text
