"""Parameters, cache and scorecard: the plumbing every result goes through."""

import dataclasses
import json
import os
import subprocess
import sys

import pytest

from ams.core import params
from ams.repro import cache, scorecard


def test_table1_loads():
    s = params.default_setup()
    assert s.linkage.crank_length == 0.05
    assert s.motor.torque_constant == 1.19
    assert s.load.inertia == pytest.approx(2.17e-2)


def test_bad_setup_file(tmp_path):
    bad = tmp_path / "setup.toml"
    bad.write_text(params.SETUP_TOML.read_text().replace("resistance = 0.94", 'resistance = "x"'))
    with pytest.raises(ValueError, match="resistance"):
        params.load_setup(bad)
    bad.write_text("[motor]\npeak_torque = 1.0\n")
    with pytest.raises(ValueError, match="missing"):
        params.load_setup(bad)


def test_scorecard_status_rules():
    ref = scorecard.Reference("x", "", 10.0, "N m", "", "rel", 0.05, "", "paper")
    assert scorecard.status(ref, 10.4) == "ok"
    assert scorecard.status(ref, 10.6) == "off"
    assert scorecard.status(ref, None) == "missing"
    ge = dataclasses.replace(ref, tol_kind="ge", tol=0.0)
    assert scorecard.status(ge, 10.0) == "ok" and scorecard.status(ge, 9.9) == "off"
    pp = dataclasses.replace(ref, tol_kind="pp", tol=3.0)
    assert scorecard.status(pp, 13.0) == "ok" and scorecard.status(pp, 13.1) == "off"


@pytest.mark.results
def test_scorecard_rows_are_well_formed():
    rows = scorecard.scorecard()
    ids = [r.id for r in rows]
    assert len(ids) == len(set(ids))
    assert {"prototype.min_setting_peak", "preset.energy", "eq6.rotor_inertia"} <= set(ids)
    assert all(r.status in {"ok", "off", "missing"} for r in rows)
    # A row is missing exactly when no value is computed.
    assert all((r.ours is None) == (r.status == "missing") for r in rows)


@pytest.mark.results
def test_scorecard_cli_json():
    env = {**os.environ, cache.LOAD_ONLY_ENV: "1"}
    out = subprocess.run([sys.executable, "-m", "ams", "scorecard", "--json"], check=True,
                         capture_output=True, text=True, env=env).stdout
    rows = json.loads(out)
    assert {"id", "paper", "ours", "unit", "status"} <= set(rows[0])
    by_id = {r["id"]: r for r in rows}
    assert by_id["preset.energy"]["ours"] == pytest.approx(17.6)


def test_gitignore_lists_no_tracked_file():
    out = subprocess.run(["git", "ls-files", "-ci", "--exclude-standard"], cwd=params.ROOT,
                         capture_output=True, text=True, check=True).stdout
    assert out == "", f".gitignore ignores tracked files: {out.split()}"


def test_make_clean_keeps_out_of_the_venv(tmp_path):
    (tmp_path / "Makefile").write_text((params.ROOT / "Makefile").read_text())
    kept = tmp_path / ".venv" / "lib" / "__pycache__"
    gone = tmp_path / "ams" / "__pycache__"
    for folder in (kept, gone):
        folder.mkdir(parents=True)
        (folder / "m.cpython-311.pyc").write_bytes(b"")
    subprocess.run(["make", "-s", "clean"], cwd=tmp_path, check=True, capture_output=True)
    assert kept.is_dir() and not gone.exists()


@pytest.mark.parametrize("value, expected", [
    ("nan", "resistance must be finite"), ("inf", "resistance must be finite"),
    ("-0.94", "resistance must be positive"), ("0.0", "resistance must be positive"),
    ("true", "resistance must be a number")])
def test_setup_file_numbers_are_checked(tmp_path, value, expected):
    bad = tmp_path / "setup.toml"
    bad.write_text(params.SETUP_TOML.read_text().replace("resistance = 0.94",
                                                         f"resistance = {value}"))
    with pytest.raises(ValueError, match=rf"setup.toml \[motor\]\.{expected}"):
        params.load_setup(bad)


def test_parameter_dataclasses_check_their_numbers():
    s = params.default_setup()
    with pytest.raises(ValueError, match="spring.prototype_rotor_inertia must be positive"):
        dataclasses.replace(s.spring, prototype_rotor_inertia=-1e-5)
    with pytest.raises(ValueError, match="linkage.coupler_length must be finite"):
        dataclasses.replace(s.linkage, coupler_length=float("nan"))
    with pytest.raises(ValueError, match="magnet.utilisation must be at most 1"):
        dataclasses.replace(s.magnet, utilisation=60.0)
    assert dataclasses.replace(s.load, damping=0.0).damping == 0.0  # frictionless is fine
    with pytest.raises(TypeError, match="setup.motor"):
        dataclasses.replace(s, motor=None)


def test_test_file_names_are_unique():
    """The test folders are not packages, so pytest imports test files by their base
    name: two files of one name in two folders fail the collection of both."""
    from collections import Counter

    names = Counter(p.name for p in (params.ROOT / "tests").rglob("test_*.py"))
    assert not [n for n, k in names.items() if k > 1]
