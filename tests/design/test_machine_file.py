"""The machine file (ams.design.machine): the shipped examples load, and every malformed
file gets an error naming the key, the value and the expected unit."""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.design import machine as mc
from ams.springs.kinds import SineSpring

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_examples_load():
    for name in ("paper_fourbar", "press", "pick_and_place"):
        m = mc.load_machine(EXAMPLES / f"{name}.toml")
        assert len(mc.configs(m, SineSpring(m.order))) == len(m.rpm) * len(m.theta_init)
    press = mc.load_machine(EXAMPLES / "press.toml")
    assert press.setup.table is not None and press.setup.coulomb is not None
    assert len(press.rpm) * len(press.theta_init) == 16


def test_paper_file_is_table1():
    m = mc.load_machine(EXAMPLES / "paper_fourbar.toml")
    assert m.setup == default_setup()
    (cfg,) = mc.configs(m, SineSpring())
    assert cfg.n == 2100 and cfg.torque_limit == 20.0 and cfg.theta_init == 3.3


def _edit(tmp_path: Path, old: str, new: str, name: str = "press") -> Path:
    for f in EXAMPLES.glob("*.csv"):
        shutil.copy(f, tmp_path / f.name)
    text = (EXAMPLES / f"{name}.toml").read_text()
    assert old in text, old
    path = tmp_path / f"{name}.toml"
    path.write_text(text.replace(old, new, 1))
    return path


CASES = [  # (old text, new text, words the message must hold)
    ("harmonics = 24", "harmonics = 24\nstroke = 0.1", ["stroke", "unknown key"]),
    ("revolutions = 2.0\n", "", ["revolutions", "missing", "revolutions"]),
    ("sample_time = 0.005", 'sample_time = "4 ms"', ["sample_time", "'4 ms'", "s"]),
    ("inertia = 1.0e-2", "inertia = -1.0e-2", ["inertia", "-0.01", "> 0", "kg m^2"]),
    ("sample_time = 0.005", "sample_time = 4.0", ["sample_time", "4.0", "ms"]),
    ("tolerance = 0.1", "tolerance = 10.0", ["tolerance", "10.0", "percentage"]),
    ("theta_init = [0.0, 1.5708, 3.1416, 4.7124]", "theta_init = [0.0, 90.0]",
     ["theta_init", "degrees", "rad"]),
    ("torque_limit = 25.0", "torque_limit = 40.0", ["torque_limit", "40.0", "peak_torque"]),
    ('unit_amplitude = "size"', 'unit_amplitude = "big"', ["unit_amplitude", "'big'", "N m"]),
    ("order = 1", "order = 1.5", ["order", "1.5", "integer"]),
    ("sine = true", "sine = 1", ["sine", "1", "true or false"]),
    ("[spring]", "[springs]\nx = 1\n[spring]", ["springs", "unknown section"]),
    ('table = "press_load.csv"', 'table = "nowhere.csv"', ["nowhere.csv", "no such file"]),
    ('kind = "table"', 'kind = "gearbox"', ["kind", "'gearbox'", "fourbar"]),
    ("rpm = [60.0, 80.0, 100.0, 120.0]", "rpm = []", ["rpm", "non-empty", "RPM"]),
    ("harmonics = 24", "harmonics = 500", ["harmonics", "500", "at most"]),
]


@pytest.mark.parametrize(("old", "new", "words"), CASES)
def test_malformed(tmp_path, old, new, words):
    path = _edit(tmp_path, old, new)
    with pytest.raises(mc.MachineFileError) as err:
        mc.load_machine(path)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_fourbar_lengths_in_mm(tmp_path):
    path = _edit(tmp_path, "crank_length = 0.05 ", "crank_length = 50.0 ", "paper_fourbar")
    with pytest.raises(mc.MachineFileError, match=r"crank_length = 50.0.*m.*mm"):
        mc.load_machine(path)


def test_fourbar_cannot_assemble(tmp_path):
    path = _edit(tmp_path, "ground_length = 0.3 ", "ground_length = 0.9 ", "paper_fourbar")
    with pytest.raises(mc.MachineFileError, match="link lengths"):
        mc.load_machine(path)


@pytest.mark.parametrize(("edit", "words"), [
    (lambda t: t.replace("angle,inertia", "theta,inertia"), ["header", "angle,inertia"]),
    (lambda t: "\n".join(t.splitlines()[:10]), ["rows", "at least"]),
    (lambda t: re.sub(r"^0\.0174532925199,", "0.5,", t, flags=re.M), ["uniform grid"]),
    (lambda t: t.replace("\n1,", "\n-1,", 1) if "\n1," in t else t.replace(
        "0.0174532925199,2.37944604846e-05", "0.0174532925199,-1.0"), ["inertia", "-1.0", ">= 0"]),
])
def test_bad_table(tmp_path, edit, words):
    path = _edit(tmp_path, "harmonics = 24", "harmonics = 4")
    csv = tmp_path / "press_load.csv"
    csv.write_text(edit(csv.read_text()))
    with pytest.raises(mc.MachineFileError) as err:
        mc.load_machine(path)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_table_in_degrees(tmp_path):
    path = _edit(tmp_path, "harmonics = 24", "harmonics = 4")
    csv = tmp_path / "press_load.csv"
    lines = csv.read_text().splitlines()
    rows = [lines[0]] + [",".join([str(float(r.split(",")[0]) * 57.29578)] + r.split(",")[1:])
                         for r in lines[1:]]
    csv.write_text("\n".join(rows))
    with pytest.raises(mc.MachineFileError, match="degrees"):
        mc.load_machine(path)


def test_example_tables_are_the_generators():
    """examples/*.csv are what examples/make_tables.py (ams.design.examples) writes."""
    from ams.design import examples as mex

    for name, table in (("press_load", mex.slider_crank_table()),
                        ("pick_and_place_load", mex.cam_table())):
        data = np.loadtxt(EXAMPLES / f"{name}.csv", delimiter=",", skiprows=1)
        for k, col in enumerate(("angle", "inertia", "torque", "damping")):
            assert np.allclose(data[:, k], table[col], rtol=1e-10, atol=1e-12), (name, col)


def test_every_key_is_documented_in_the_readme():
    readme = (EXAMPLES.parent / "README.md").read_text()
    section = readme[readme.index("## Design your own machine"):]
    for sec, keys in mc.SCHEMA.items():
        assert f"`[{sec}]`" in section, sec
        for key in keys:
            assert f"`{key}`" in section, (sec, key)
