"""Fields from Python: Solver.write_fields (one .vtu) and Solver.write_series (a .pvd series
written as advance runs), read back by meshio (the reader ParaView's own format is checked
against here: VTK XML UnstructuredGrid, vertex cells)."""

import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import sphheat_core as sh


def small():
    s = sh.Solver.box(lower=(0, 0, 0), upper=(1, 1, 1), dx=0.25)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    s.set_temperature("z-", 2.0)
    s.temperature = 1.0
    return s


def test_write_fields_holds_t_q_classes_and_one_membership_per_patch(tmp_path):
    """Truth: the solver's own arrays (T, flux, particle_class, patch_particles) bit for bit."""
    s = small()
    s.advance(t_end=0.01)
    path = tmp_path / "state.vtu"
    s.write_fields(str(path))
    m = meshio.read(path)
    np.testing.assert_array_equal(m.points, s.positions)
    assert m.cells[0].type == "vertex" and len(m.cells[0].data) == s.n_particles
    np.testing.assert_array_equal(m.point_data["T"], s.temperature)
    np.testing.assert_array_equal(m.point_data["q"], s.flux())
    np.testing.assert_array_equal(m.point_data["class"], s.particle_class)
    for name in s.patch_names:
        on = np.zeros(s.n_particles, np.uint8)
        on[s.patch_particles(name)] = 1
        np.testing.assert_array_equal(m.point_data["patch:" + name], on, err_msg=name)
    assert sorted(k for k in m.point_data if k.startswith("patch:")) == sorted("patch:" + n for n in s.patch_names)


def test_write_fields_names_an_unwritable_path(tmp_path):
    with pytest.raises(RuntimeError, match="no_such_dir"):
        small().write_fields(str(tmp_path / "no_such_dir" / "x.vtu"))


def pvd_entries(path):
    return [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]


def test_write_series_every_has_the_case_files_output_every_meaning(tmp_path):
    """output.every = 3 in a case file writes steps 0, 3, 6, 9 and the last: so does every=3
    across two advances (steps counted by steps_taken); each file holds that step's T."""
    s = small()
    dt = s.gershgorin_dt()
    series = s.write_series(str(tmp_path), every=3)
    seen = {}
    s.advance(t_end=5 * dt, dt=dt, after_step=lambda k, t: seen.setdefault(k, s.temperature.copy()) is not None)
    s.advance(t_end=11 * dt, dt=dt, after_step=lambda k, t: seen.setdefault(k, s.temperature.copy()) is not None)
    steps = [0, 3, 5, 6, 9, 11]  # 5 and 11: the last step of each advance
    names = [f"fields_{k:06d}.vtu" for k in steps]
    entries = pvd_entries(tmp_path / "series.pvd")
    assert [f for _, f in entries] == names
    assert [f for _, f in series.files] == names
    np.testing.assert_allclose([t for t, _ in entries], [k * dt for k in steps], rtol=1e-12)
    for k, name in zip(steps[1:], names[1:]):
        m = meshio.read(tmp_path / name)
        np.testing.assert_array_equal(m.point_data["T"], seen[k], err_msg=name)
    # every=0: only the state at the call and each advance's last step.
    s.write_series(str(tmp_path / "zero"), every=0)
    s.advance(t_end=15 * dt, dt=dt)
    assert [f for _, f in pvd_entries(tmp_path / "zero" / "series.pvd")] == ["fields_000011.vtu", "fields_000015.vtu"]
    # None stops the series.
    s.write_series(None)
    s.advance(t_end=16 * dt, dt=dt)
    assert not (tmp_path / "zero" / "fields_000016.vtu").exists()


def test_write_series_refuses_a_negative_every(tmp_path):
    with pytest.raises(ValueError, match="every = -1"):
        small().write_series(str(tmp_path), every=-1)
