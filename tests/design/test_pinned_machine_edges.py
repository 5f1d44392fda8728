"""The machine file's inclusive limits (no OCP): a table of exactly MIN_SAMPLES rows, a
torque limit equal to the motor's peak, a load harmonic sampled above Nyquist but without
the spring's 10-samples margin (no warning; the spring's order does warn), and the
drivability check exactly at its 5 % margin (drivable; one ulp lower limit, not)."""

from __future__ import annotations

import dataclasses
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from ams.core import loads as mech
from ams.design import examples as mex
from ams.design import machine as mc
from ams.drivetrain.model import load_inertia
from ams.springs.kinds import NoSpring

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_a_table_of_exactly_the_minimum_rows_is_read(tmp_path) -> None:
    for n in (mech.MIN_SAMPLES, mech.MIN_SAMPLES - 1):
        th = mech.grid(n)
        mex.write_table(tmp_path / "t.csv", {"angle": th, "inertia": 0.1 + 0 * th,
                                             "torque": np.cos(th), "damping": 0 * th})
        if n == mech.MIN_SAMPLES:
            assert len(mc.read_table(tmp_path / "t.csv", harmonics=3).torque) == n
        else:
            with pytest.raises(mc.MachineFileError, match=f"at least {mech.MIN_SAMPLES} rows"):
                mc.read_table(tmp_path / "t.csv", harmonics=3)


def _edited(tmp_path: Path, name: str, old: str, new: str) -> Path:
    for f in EXAMPLES.glob("*.csv"):
        shutil.copy(f, tmp_path / f.name)
    text = (EXAMPLES / f"{name}.toml").read_text()
    assert old in text
    path = tmp_path / f"{name}.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_torque_limit_may_equal_the_peak_torque(tmp_path) -> None:
    path = _edited(tmp_path, "paper_fourbar", "torque_limit = 20.0", "torque_limit = 28.7")
    assert mc.load_machine(path).torque_limit == mc.load_machine(path).setup.motor.peak_torque
    path.write_text(path.read_text().replace("torque_limit = 28.7", "torque_limit = 28.71"))
    with pytest.raises(mc.MachineFileError, match="peak_torque"):
        mc.load_machine(path)


def test_the_sampling_margin_is_the_springs_not_the_loads(tmp_path) -> None:
    """The press at 120 RPM and 5 ms: 100 samples per revolution, 4.2 per period of its
    24th load harmonic (above Nyquist's 2, below the margin's 10): read without a
    warning; a spring of order 24 there is warned about."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        m = mc.load_machine(EXAMPLES / "press.toml")
    assert max(m.rpm) == 120.0 and m.sample_time == 0.005 and m.setup.table.harmonics == 24
    path = _edited(tmp_path, "press", "order = 1", "order = 24")
    with pytest.warns(RuntimeWarning, match="spring order 24"):
        mc.load_machine(path)


def test_drivable_exactly_at_the_margin() -> None:
    """One speed; the torque limit L at which the motor's work with the 5 % margin,
    1.05 L 2 pi revolutions, equals the work needed to the last bit."""
    base = mc.load_machine(EXAMPLES / "press.toml")
    s = dataclasses.replace(base.setup, coulomb=mech.Coulomb(torque=3.0, speed=20.0))
    m = dataclasses.replace(base, setup=s, rpm=(30.0,), theta_init=(0.0,), weights=(1.0,),
                            revolutions=4.0, tolerance=0.2)
    drive = mc.configs(m, NoSpring(m.order))[0].drivetrain()
    absorbed = max(-float(np.mean(s.table.torque)), 0.0)
    j_max = s.motor.inertia + s.linkage.crank_inertia + float(np.max(
        load_inertia(np.linspace(0.0, 2 * np.pi, 721), drive, s)))
    angle = 2 * np.pi * m.revolutions
    w = 2 * np.pi * 30.0 / 60.0
    lost = 3.0 * np.tanh((1 - m.tolerance) * w / 20.0)
    need = (lost + absorbed) * angle - 0.5 * j_max * ((1 + m.tolerance) * w) ** 2
    assert need > 0
    limit = need / (1.05 * angle)
    exact = [x for x in (limit, np.nextafter(limit, 0.0), np.nextafter(limit, 1e9))
             if 1.05 * x * angle == need]
    assert exact, "no torque limit meets the margin to the bit"
    mc.check_drivable(Path("m.toml"), dataclasses.replace(m, torque_limit=float(exact[0])))
    lower = float(np.nextafter(exact[0], 0.0))
    assert 1.05 * lower * angle < need
    with pytest.raises(mc.MachineUnsolvable, match="any of its speeds"):
        mc.check_drivable(Path("m.toml"), dataclasses.replace(m, torque_limit=lower))
