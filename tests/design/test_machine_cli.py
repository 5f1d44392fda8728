"""``python -m ams design`` end to end on a tiny machine (few points, coarse OCPs):
the report files are written, a second run reads the cache, and a point that cannot
be driven gives a non-zero exit naming the point and the binding limit."""

import json

import pytest
from tiny_machine import machine_text, write_machine

from ams.__main__ import main


def _machine(tmp_path, rpms="[60.0]", limit="5.0", sample="0.01"):
    text = machine_text(rpm=rpms, theta_init="[0.0, 3.0]", sample_time=sample,
                        torque_limit=limit,
                        amplitude='unit_amplitude = "size"\nsize_candidates = [0.1, 0.2]')
    return write_machine(tmp_path, text)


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
