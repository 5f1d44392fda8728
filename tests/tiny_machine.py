"""A tiny machine file for the design-tool tests: a light periodic load given as a table of
32 angles, coarse OCP settings, and a small spring search (few points, fast solves)."""

from pathlib import Path

import numpy as np

from ams.core import loads as mech
from ams.design import examples as mex

TEMPLATE = """
[machine]
name = "tiny"
description = "a light periodic load"

[mechanism]
kind = "table"
table = "tiny.csv"
harmonics = 4

[drive]
inertia = 5.0e-3
viscous = 0.005
coulomb = 0.02
coulomb_speed = 0.5

[motor]
peak_torque = 28.7
nominal_torque = 9.55
torque_constant = 1.19
resistance = 0.94
inertia = 2.78e-3

[envelope]
rpm = {rpm}
theta_init = {theta_init}
revolutions = 1.0
tolerance = 0.1
sample_time = {sample_time}
torque_limit = {torque_limit}

[spring]
order = 2
sine = true
adaptive = true
{amplitude}
"""


def machine_text(rpm: str = "[60.0]", theta_init: str = "[0.0]", sample_time: str = "0.01",
                 torque_limit: str = "5.0", amplitude: str = "unit_amplitude = 0.2") -> str:
    """The machine file's text with the given TOML values (as written in the file)."""
    return TEMPLATE.format(rpm=rpm, theta_init=theta_init, sample_time=sample_time,
                           torque_limit=torque_limit, amplitude=amplitude)


def write_machine(folder: Path, text: str, torque: np.ndarray | None = None) -> Path:
    """Write ``text`` as ``tiny.toml`` and its load table ``tiny.csv`` (inertia
    0.005 (1 + 0.5 cos 2 theta) kg m^2, torque 0.05 sin theta N m unless given) into
    ``folder``; returns the machine file's path."""
    th = mech.grid(32)
    mex.write_table(folder / "tiny.csv", {
        "angle": th, "inertia": 0.005 * (1 + 0.5 * np.cos(2 * th)),
        "torque": 0.05 * np.sin(th) if torque is None else torque, "damping": np.zeros(32)})
    path = folder / "tiny.toml"
    path.write_text(text)
    return path
