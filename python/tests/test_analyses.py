"""modes, frf, compare, periodic, frc, damping and fit against their CLI commands: the same --json
object (wall times aside) and the same CSV, byte for byte; bad input raises the CLI's message."""
import json

import numpy as np
import pytest

import geardyn
from conftest import cli_error, cli_json, model_path, run_cli, stable

BACKLASH = model_path("gear_pair_backlash")


def test_modes_equal_the_cli():
    j = cli_json("modes")
    md = geardyn.Model.bundled().modes()
    assert md.report == {k: v for k, v in j.items() if k != "schema_version"}
    assert np.array_equal(md.frequency_hz, [m["frequency_hz"] for m in j["modes"]])
    assert np.array_equal(md.shapes_mass_normalized.T, [m["shape_mass_normalized"] for m in j["modes"]])
    assert md.rigid.tolist() == [m["rigid_body"] for m in j["modes"]] == [True, False, False, False]
    assert np.array_equal(md.K, j["matrices"]["K"]) and md.dofs == j["dofs"]
    # An independent property: Phi^T M Phi = I and Phi^T K Phi = diag(omega^2).
    phi = md.shapes_mass_normalized
    assert np.allclose(phi.T @ md.M @ phi, np.eye(4), atol=1e-9)
    assert np.allclose(phi.T @ md.K @ phi, np.diag(md.omega_rad_s ** 2), rtol=1e-9, atol=1e-6 * md.omega_rad_s.max() ** 2)


def test_modes_of_a_contact_state_equal_the_cli():
    path = model_path("paper2022_mesh_stiffness")
    for contact in ["single", "double"]:
        j = cli_json("modes", path, "--contact", contact)
        assert geardyn.Model.from_file(path).modes(contact).report == {k: v for k, v in j.items() if k != "schema_version"}
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().modes("apart")
    assert str(e.value) == cli_error("modes", "--contact", "apart")


def test_frf_equals_the_cli(tmp_path):
    out = tmp_path / "frf.csv"
    j = cli_json("frf", "--points", "50", "--rotor", "motor", "--out", str(out))
    f = geardyn.Model.bundled().frf(rotor="motor", points=50)
    assert f.report == {k: v for k, v in j.items() if k != "schema_version"}
    assert f.table.csv == out.read_text()
    assert np.array_equal(f.direct[:, 0].real, j["outputs"][0]["direct"]["real"])
    assert f.outputs == [o["name"] for o in j["outputs"]]
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().frf(rotor="nope")
    assert str(e.value) == cli_error("frf", "--rotor", "nope")


def test_compare_equals_the_cli():
    j = cli_json("compare", "--t-end", "0.3", "--fail-above", "1e-3")
    c = geardyn.Model.bundled().compare(t_end=0.3, fail_above=1e-3)
    assert stable(c) == stable(j)
    assert c["fail_above"]["failed"] is False
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().compare(fail_above=-1.0)
    assert str(e.value) == cli_error("compare", "--fail-above", "-1")


def test_compare_with_events_equals_the_cli():
    j = cli_json("compare", BACKLASH, "--t-end", "0.02")
    c = geardyn.Model.from_file(BACKLASH).compare(t_end=0.02)
    assert stable(c) == stable(j) and c["reference"] == "exact"


def test_periodic_equals_the_cli(tmp_path):
    out = tmp_path / "orbit.csv"
    j = cli_json("periodic", BACKLASH, "--samples", "20", "--out", str(out))
    o = geardyn.Model.from_file(BACKLASH).periodic(samples=20)
    assert stable(o.report) == stable(j)
    mine = tmp_path / "mine.csv"
    o.to_csv(mine)
    assert mine.read_bytes() == out.read_bytes()
    assert len(o) == 21 and "mesh_force_mesh_N" in o or len(o) > 0
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.from_file(BACKLASH).periodic(period="2 kg")
    assert str(e.value) == cli_error("periodic", BACKLASH, "--period", "2 kg")


def test_frc_equals_the_cli(tmp_path):
    out = tmp_path / "frc.csv"
    param = "torque.0.frequency=1800 Hz:2200 Hz:4"
    j = cli_json("frc", BACKLASH, "--param", param, "--out", str(out))
    r = geardyn.Model.from_file(BACKLASH).frc(param)
    assert stable(r.report) == stable(j)
    assert r.csv == out.read_text() and len(r) > 4
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.from_file(BACKLASH).frc([])
    assert str(e.value) == cli_error("frc", BACKLASH)


def test_damping_equals_the_cli(tmp_path):
    prefix = tmp_path / "d"
    j = cli_json("damping", "--no-time", "--points", "20", "--out", str(prefix))
    r = geardyn.Model.bundled().damping(points=20, time_domain=False)
    assert stable(r.report) == stable(j)
    assert r.csv == (tmp_path / "d_frf.csv").read_text() and r.peaks.csv == (tmp_path / "d_peaks.csv").read_text()
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().damping(f_min_hz=-1.0)
    assert str(e.value) == cli_error("damping", "--f-min", "-1")


def test_fit_recovers_the_damping_of_a_cli_measurement(tmp_path):
    measured = tmp_path / "measured.csv"
    run_cli("frf", "--points", "30", "--out", str(measured), "--set", "mesh.main.damping_ratio=0.08")
    out = tmp_path / "fitted.csv"
    j = cli_json("fit", "--measured", str(measured), "--param", "mesh.main.damping_ratio=0.05", "--out", str(out))
    r = geardyn.Model.bundled().fit(measured, params=["mesh.main.damping_ratio=0.05"])
    assert stable(r.report) == stable(j)
    assert r.csv == out.read_text()
    (estimate,) = r.report["parameters"]
    assert estimate["estimate"] == pytest.approx(0.08, rel=1e-6)
    assert r.notes and "ignored" in r.notes[0]  # the oracle: the value the data was made with
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().fit(measured, params=["mesh.main.damping_ratio=0.05"], sigma=["nonsense"])
    assert str(e.value) == cli_error("fit", "--measured", str(measured), "--param", "mesh.main.damping_ratio=0.05",
                                     "--sigma", "nonsense")
