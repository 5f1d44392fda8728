"""The machine file's guards at their thresholds (no OCP): every unit-slip limit refuses a
value 0.1 % over it and names the unit the value looks like; the load table's row limit,
its first non-finite row, its angle and torque limits at their exact values; the
paper's four-bar table is the drivetrain's own reflected load on the default branch."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from ams.core import limits
from ams.core import loads as mech
from ams.core.params import default_setup
from ams.design import examples as mex
from ams.design import machine as mc
from ams.drivetrain import model as dt

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

#: (section, key, new value, the unit the refused value looks like): the slip limits of
#: the module (lengths 5 m, inertias 1000 kg m^2 and the motor's 100, 100 N m/A, 1000
#: ohm, 2e4 RPM, 2 pi rad, 50 ms, 1000 N m), each exceeded by 0.1 %.
SLIPS = [
    ("mechanism", "crank_length", 5.005, "mm"),
    ("mechanism", "rocker_length", 5.005, "mm"),
    ("mechanism", "ground_length", 5.005, "mm"),
    ("mechanism", "coupler_length", 5.005, "mm"),
    ("mechanism", "load_inertia", 1001.0, "g m^2"),
    ("drive", "inertia", 1001.0, "g m^2"),
    ("motor", "torque_constant", 100.1, "mN m/A"),
    ("motor", "resistance", 1001.0, "milliohm"),
    ("motor", "inertia", 100.1, "g m^2"),
    ("envelope", "rpm", [600.0, 20020.0], "rad/min"),
    ("envelope", "theta_init", [3.3, 1.001 * 2 * np.pi], "degrees"),
    ("envelope", "sample_time", 0.05005, "ms"),
    ("spring", "unit_amplitude", 1001.0, "N mm"),
    ("spring", "size_candidates", [5.0, 1001.0], "N mm"),
]


def _dump(raw: dict) -> str:
    """A machine dict as TOML (sections of strings, numbers, booleans and lists)."""
    return "\n".join(f"[{sec}]\n" + "\n".join(f"{k} = {json.dumps(v)}" for k, v in tab.items())
                     for sec, tab in raw.items()) + "\n"


def _paper(tmp_path: Path, section: str, key: str, value) -> Path:
    raw = tomllib.loads((EXAMPLES / "paper_fourbar.toml").read_text())
    raw[section][key] = value
    if key == "size_candidates":
        raw["spring"]["unit_amplitude"] = "size"
    path = tmp_path / "m.toml"
    path.write_text(_dump(raw))
    return path


def test_the_dumped_paper_file_loads_as_the_example(tmp_path) -> None:
    path = _paper(tmp_path, "machine", "name", "Paper four-bar")
    assert mc.load_machine(path).setup == mc.load_machine(EXAMPLES / "paper_fourbar.toml").setup
    for section, key, value in (("motor", "torque_constant", 100.0),
                                ("motor", "resistance", 1000.0), ("motor", "inertia", 100.0)):
        assert mc.load_machine(_paper(tmp_path, section, key, value)).name  # at the limit


@pytest.mark.parametrize(("section", "key", "value", "looks"), SLIPS)
def test_each_slip_limit_refuses_just_over_it(tmp_path, section, key, value, looks) -> None:
    with pytest.raises(mc.MachineFileError) as err:
        mc.load_machine(_paper(tmp_path, section, key, value))
    text = str(err.value)
    assert f"[{section}] {key} = " in text and f"looks like {looks}" in text, text


def _table(tmp_path: Path, n: int = 32, **columns) -> Path:
    th = mech.grid(n)
    table = {"angle": th, "inertia": 0.2 + 0.05 * np.cos(th), "torque": np.sin(th),
             "damping": np.zeros(n), **columns}
    mex.write_table(tmp_path / "t.csv", table)
    return tmp_path / "t.csv"


def test_row_limit_is_inclusive(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(limits, "MAX_TABLE_ROWS", 40)
    assert mc.read_table(_table(tmp_path, 40), harmonics=3).harmonics == 3
    with pytest.raises(mc.MachineFileError, match="41 rows: at most 40"):
        mc.read_table(_table(tmp_path, 41), harmonics=3)


def test_first_non_finite_row_is_named(tmp_path) -> None:
    path = _table(tmp_path)
    lines = path.read_text().splitlines()
    lines[4] = lines[4].split(",")[0] + ",0.2,nan,0"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(mc.MachineFileError, match=r"row 4 below the header \(line 5\)"):
        mc.read_table(path, harmonics=3)


def test_angle_and_torque_limits_at_their_values(tmp_path) -> None:
    """An angle of exactly 2 pi + 1e-9 is not taken for degrees (it fails the grid
    instead); a torque of exactly MAX_AMPLITUDE N m is accepted, 1 ppm more is not."""
    path = _table(tmp_path)
    lines = path.read_text().splitlines()
    lines[-1] = repr(2 * np.pi + 1e-9) + "," + lines[-1].split(",", 1)[1]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(mc.MachineFileError, match="uniform grid"):
        mc.read_table(path, harmonics=3)
    top = limits.MAX_AMPLITUDE
    t = mc.read_table(_table(tmp_path, torque=np.full(32, -top)), harmonics=3)
    assert np.min(t.torque) == -top
    with pytest.raises(mc.MachineFileError, match="N mm"):
        mc.read_table(_table(tmp_path, torque=np.full(32, -top * (1 + 1e-6))), harmonics=3)


def test_fourbar_table_is_the_drivetrains_reflected_load() -> None:
    s = default_setup()
    t = mex.fourbar_table(s, 64)
    config = dt.DrivetrainConfig(theta_init=0.0)  # the linkage angle is the table's angle
    np.testing.assert_allclose(t["inertia"], dt.load_inertia(t["angle"], config, s),
                               rtol=1e-12)
    assert not np.any(t["torque"])
    np.testing.assert_allclose(t["damping"], s.load.damping / s.load.inertia * t["inertia"],
                               rtol=1e-12)


def test_a_table_with_no_inertia_at_all_is_refused(tmp_path) -> None:
    """Zero reflected inertia and no shaft inertia: the fit is exactly 0 kg m^2, and a
    drivetrain of no inertia cannot be integrated; any shaft inertia makes it usable."""
    path = _table(tmp_path, inertia=np.zeros(32))
    with pytest.raises(mc.MachineFileError, match="goes down to 0 kg m"):
        mc.read_table(path, harmonics=3)
    assert mc.read_table(path, harmonics=3, shaft_inertia=1e-3).inertia == (0.0,) * 32
