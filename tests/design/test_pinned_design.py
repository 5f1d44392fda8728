"""The design tool pinned (no OCP solve, no committed result): a load table reads back
equal to its file, torque sign included, and the drivetrain sees that torque; the
report's files carry the design run's numbers in the units their names say."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from ams.core import loads as mech
from ams.design import examples as mex
from ams.design import machine as mc
from ams.design import report
from ams.design.run import CASES, DesignRun
from ams.drivetrain import model
from ams.springs.kinds import NoSpring

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_table_reads_back_equal_to_its_file(tmp_path) -> None:
    n = 32
    th = mech.grid(n)
    table = {"angle": th, "inertia": 0.2 + 0.05 * np.cos(th),
             "torque": -3.0 + 2.0 * np.sin(th) - 0.5 * np.cos(2 * th),
             "damping": 0.01 + 0.004 * np.sin(2 * th)}
    mex.write_table(tmp_path / "t.csv", table)
    t = mc.read_table(tmp_path / "t.csv", harmonics=3)
    for name in ("inertia", "torque", "damping"):
        np.testing.assert_allclose(getattr(t, name), table[name], rtol=1e-11, atol=1e-12)
    ev = mech.evaluate(t, th)  # band-limited columns: the fit passes through the samples
    np.testing.assert_allclose(ev.torque, table["torque"], atol=1e-9)
    np.testing.assert_allclose(ev.inertia, table["inertia"], atol=1e-9)
    np.testing.assert_allclose(ev.slope, -0.05 * np.sin(th), atol=1e-9)
    # the drivetrain at rest feels the table's torque with its sign (theta_init = 0)
    setup = dataclasses.replace(mc.load_machine(EXAMPLES / "press.toml").setup, table=t,
                                coulomb=None)
    config = model.DrivetrainConfig(theta_init=0.0, spring=NoSpring())
    mass, q = model.reduced_terms(th[5], 0.0, np.zeros(2), config, setup)
    assert q == pytest.approx(table["torque"][5], abs=1e-9)
    assert mass == pytest.approx(setup.motor.inertia + setup.linkage.crank_inertia
                                 + table["inertia"][5], abs=1e-9)


def test_shipped_tables_are_their_files() -> None:
    m = mc.load_machine(EXAMPLES / "press.toml")
    data = np.loadtxt(EXAMPLES / "press_load.csv", delimiter=",", skiprows=1)
    for k, name in ((1, "inertia"), (2, "torque"), (3, "damping")):
        np.testing.assert_array_equal(getattr(m.setup.table, name), data[:, k])


def _run(p: int = 2) -> DesignRun:
    rng = np.random.default_rng(3)
    values: dict = {}
    for f in dataclasses.fields(DesignRun):
        if f.name.endswith("_success"):
            values[f.name] = np.array([True, False])
        elif f.name.endswith("_message"):
            values[f.name] = ["", "torque limit"]
        elif f.name in ("unit_amplitude", "rotor_inertia", "preset_energy", "fe_length",
                        "fe_rotor_inertia"):
            values[f.name] = float(rng.uniform(0.001, 2.0))
        elif f.name == "sized":
            values[f.name] = True
        elif f.name == "show":
            values[f.name] = 0
        elif f.name.startswith("sizing_"):
            values[f.name] = np.sort(rng.uniform(1, 10, 3))
        elif f.name in ("angle", "load_inertia", "load_torque", "time", "omega") or \
                f.name.endswith("_torque"):
            values[f.name] = rng.uniform(0.1, 5, 12)
        else:
            values[f.name] = rng.uniform(0.1, 5, p)
    values["weights"] = np.array([0.25, 0.75])
    values["time"] = np.linspace(0.0, 0.1, 13)  # N + 1 instants of the N torques
    return DesignRun(**values)


def test_report_numbers_are_the_runs(tmp_path) -> None:
    m = mc.load_machine(EXAMPLES / "press.toml")
    r = _run()
    paths = report.write_report(m, r, tmp_path)
    data = json.loads(paths["json"].read_text())
    s = data["summary"]
    for c in CASES:
        assert s[f"mean_rms_{c}_Nm"] == pytest.approx(np.sum(r.weights * getattr(r, f"{c}_rms")))
    for key, value in (("unit_amplitude_Nm", r.unit_amplitude),
                       ("rotor_inertia_two_units_kgm2", r.rotor_inertia),
                       ("preset_energy_J", r.preset_energy),
                       ("fe_unit_axial_length_m", r.fe_length),
                       ("fe_rotor_inertia_two_units_kgm2", r.fe_rotor_inertia)):
        assert s[key] == value, key
    assert s["sizing_amplitudes_Nm"] == r.sizing_amplitudes.tolist()
    assert s["sizing_mean_rms_Nm"] == r.sizing_mean_rms.tolist()
    assert s["sizing_worst_rms_Nm"] == r.sizing_worst_rms.tolist()
    assert s["failures"] == [f"point 1 (rpm = {r.rpm[1]:g}, theta_init = {r.theta_init[1]:g} "
                             f"rad), {c}: torque limit" for c in CASES]
    rows = list(csv.DictReader(paths["csv"].open()))
    assert rows == [{k: str(v) for k, v in row.items()} for row in data["points"]]
    for i, row in enumerate(data["points"]):
        assert row["rpm"] == r.rpm[i] and row["theta_init_rad"] == r.theta_init[i]
        for c in CASES:
            assert row[f"{c}_rms_Nm"] == getattr(r, f"{c}_rms")[i]
            assert row[f"{c}_peak_Nm"] == getattr(r, f"{c}_peak")[i]
            assert row[f"{c}_energy_J"] == getattr(r, f"{c}_energy")[i]
        for key, f in (("sine_amplitude_Nm", "sine_amplitude"), ("sine_phase_rad", "sine_phase"),
                       ("unit_angle_1_rad", "phi1"), ("unit_angle_2_rad", "phi2"),
                       ("resultant_Nm", "resultant"), ("resultant_phase_rad", "resultant_phase"),
                       ("saving_per_rev_J", "saving_per_rev"), ("breakeven_s", "breakeven")):
            assert row[key] == getattr(r, f)[i], key
    md = paths["md"].read_text()
    assert f"axial length {r.fe_length * 1e3:.4g} mm per unit" in md
    assert f"rotor inertia {r.fe_rotor_inertia:.4g} kg m² for two" in md
    assert f"unit amplitude A = {r.unit_amplitude:.4g} N m" in md
    assert f"(Eq. 6) {r.rotor_inertia:.4g} kg m²; pre-set energy {r.preset_energy:.4g} J" in md
    assert f"no spring {s['mean_rms_none_Nm']:.4g} N m" in md


@pytest.mark.parametrize(("old", "new", "words"), [
    ("resistance = 0.94 ", "resistance = 1500.0 ", ["resistance", "milliohm"]),
    ("theta_init = [0.0, 1.5708, 3.1416, 4.7124]", "theta_init = [0.0, 6.5]",
     ["theta_init", "degrees"]),
])
def test_unit_slips_just_over_the_guard_are_refused(tmp_path, old, new, words) -> None:
    """1500 ohm (over the 1000 guard: milliohm) and 6.5 rad (over 2 pi: degrees)."""
    text = (EXAMPLES / "press.toml").read_text()
    assert old in text
    (tmp_path / "press_load.csv").write_text((EXAMPLES / "press_load.csv").read_text())
    path = tmp_path / "m.toml"
    path.write_text(text.replace(old, new))
    with pytest.raises(mc.MachineFileError) as err:
        mc.load_machine(path)
    assert all(w in str(err.value) for w in words)
    ok = text.replace(old, old.replace("0.94", "900.0").replace("4.7124", "6.28"))
    path.write_text(ok)
    assert mc.load_machine(path).name


def test_table_harmonics_and_inertia_guards(tmp_path) -> None:
    """32 rows carry at most 15 harmonics; an inertia column over 1000 looks like g m^2."""
    n = 32
    th = mech.grid(n)
    table = {"angle": th, "inertia": 0.2 + 0.05 * np.cos(th), "torque": np.sin(th),
             "damping": np.zeros(n)}
    mex.write_table(tmp_path / "t.csv", table)
    assert mc.read_table(tmp_path / "t.csv", harmonics=15).harmonics == 15
    with pytest.raises(mc.MachineFileError, match="harmonics = 16"):
        mc.read_table(tmp_path / "t.csv", harmonics=16)
    mex.write_table(tmp_path / "g.csv", {**table, "inertia": 1500.0 + 0 * th})
    with pytest.raises(mc.MachineFileError, match="g m\\^2"):
        mc.read_table(tmp_path / "g.csv", harmonics=3)
    mex.write_table(tmp_path / "k.csv", {**table, "inertia": 900.0 + 0 * th})
    assert mc.read_table(tmp_path / "k.csv", harmonics=3).inertia[0] == 900.0
