"""``python -m ams design`` end to end on a tiny machine (few points, coarse OCPs):
the report files are written, a second run reads the cache, and a point that cannot
be driven gives a non-zero exit naming the point and the binding limit."""

import json

import numpy as np
import pytest

from ams.__main__ import main
from ams.core import loads as mech
from ams.design import examples as mex

TINY = """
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
rpm = RPMS
theta_init = [0.0, 3.0]
revolutions = 1.0
tolerance = 0.1
sample_time = SAMPLE
torque_limit = LIMIT

[spring]
order = 2
sine = true
adaptive = true
unit_amplitude = "size"
size_candidates = [0.1, 0.2]
"""


def _machine(tmp_path, rpms="[60.0]", limit="5.0", sample="0.01"):
    th = mech.grid(32)
    mex.write_table(tmp_path / "tiny.csv", {
        "angle": th, "inertia": 0.005 * (1 + 0.5 * np.cos(2 * th)),
        "torque": 0.05 * np.sin(th), "damping": np.zeros(32)})
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.replace("RPMS", rpms).replace("LIMIT", limit).replace("SAMPLE", sample))
    return path


@pytest.mark.results  # reads the FE unit design if it is committed
def test_design_cli_writes_the_report(tmp_path, capsys):
    path = _machine(tmp_path)
    out = tmp_path / "report"
    assert main(["design", str(path), "--out", str(out), "--quiet"]) == 0
    for name in ("report.html", "report.md", "points.csv", "design.json", "fig_rms.png"):
        assert (out / name).is_file(), name
    first = json.loads((out / "design.json").read_text())
    assert len(first["points"]) == 2 and not first["summary"]["failures"]
    p = first["points"][0]
    assert p["sine_rms_Nm"] <= p["none_rms_Nm"] + 1e-9
    assert "data:image/png;base64," in (out / "report.html").read_text()
    cached = sorted((out / "cache").rglob("*.json"))
    assert cached
    assert main(["design", str(path), "--out", str(out), "--quiet"]) == 0
    assert sorted((out / "cache").rglob("*.json")) == cached   # nothing new was solved
    assert json.loads((out / "design.json").read_text())["points"] == first["points"]


@pytest.mark.results  # reads the FE unit design if it is committed
def test_design_cli_names_the_point_that_cannot_be_driven(tmp_path, capsys):
    # 2.5 ms: 10 samples per period of the spring order at 1200 RPM (no aliasing warning)
    path = _machine(tmp_path, rpms="[60.0, 1200.0]", limit="0.3", sample="0.0025")
    out = tmp_path / "report"
    assert main(["design", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "rpm = 1200" in err and "torque_limit" in err
    rows = json.loads((out / "design.json").read_text())["points"]
    assert rows[0]["none_success"] and not rows[-1]["none_success"]


def test_design_cli_rejects_a_malformed_file(tmp_path, capsys):
    path = _machine(tmp_path)
    path.write_text(path.read_text().replace("revolutions = 1.0", "revolution = 1.0"))
    assert main(["design", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    assert "revolution = 1.0: unknown key" in capsys.readouterr().err
