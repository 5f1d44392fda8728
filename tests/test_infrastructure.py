"""Parameters, cache and scorecard: the plumbing every result goes through."""

import dataclasses
import json
import subprocess
import sys
import types

import numpy as np
import pytest

from ams import cache, params, scorecard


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


@dataclasses.dataclass
class _Result:
    x: np.ndarray
    value: float
    label: str
    info: dict


def test_cache_round_trip_and_invalidation(tmp_path):
    calls = []

    def compute():
        calls.append(1)
        return _Result(x=np.arange(5.0), value=1.5, label="a", info={"n": 3})

    inputs = {"rpm": 600.0, "grid": np.linspace(0, 1, 3)}
    code = (types.ModuleType("fake"),)
    code[0].__name__ = "fake_model"
    r1 = cache.get_or_compute("t", compute, inputs, _Result, root=tmp_path)
    r2 = cache.get_or_compute("t", compute, inputs, _Result, root=tmp_path)
    assert len(calls) == 1
    assert np.array_equal(r1.x, r2.x) and r2.value == 1.5 and r2.info == {"n": 3}
    cache.get_or_compute("t", compute, {**inputs, "rpm": 400.0}, _Result, root=tmp_path)
    assert len(calls) == 2
    cache.get_or_compute("t", compute, inputs, _Result, root=tmp_path, recompute=True)
    assert len(calls) == 3
    # The source of the producing code is part of the key.
    assert cache.cache_key("t", inputs, [params]) != cache.cache_key("t", inputs, [scorecard])


def test_corrupt_cache_is_recomputed_with_warning(tmp_path):
    def compute():
        return _Result(x=np.ones(3), value=2.0, label="b", info={})

    cache.get_or_compute("c", compute, {"a": 1}, _Result, root=tmp_path)
    key = cache.cache_key("c", {"a": 1}, ())
    (tmp_path / "c" / f"{key}.npz").write_bytes(b"not a zip file")
    with pytest.warns(RuntimeWarning, match="corrupt"):
        r = cache.get_or_compute("c", compute, {"a": 1}, _Result, root=tmp_path)
    assert r.value == 2.0
    meta = json.loads((tmp_path / "c" / f"{key}.json").read_text())
    assert meta["inputs"] == {"a": 1}


def test_cache_refuses_object_arrays(tmp_path):
    with pytest.raises(TypeError, match="object"):
        cache.save(_Result(x=np.array([None]), value=1.0, label="", info={}), "o", "k", {},
                   root=tmp_path)


def test_scorecard_status_rules():
    ref = scorecard.Reference("x", "", 10.0, "N m", "", "rel", 0.05, "", "paper")
    assert scorecard.status(ref, 10.4) == "ok"
    assert scorecard.status(ref, 10.6) == "off"
    assert scorecard.status(ref, None) == "missing"
    ge = dataclasses.replace(ref, tol_kind="ge", tol=0.0)
    assert scorecard.status(ge, 10.0) == "ok" and scorecard.status(ge, 9.9) == "off"
    pp = dataclasses.replace(ref, tol_kind="pp", tol=3.0)
    assert scorecard.status(pp, 13.0) == "ok" and scorecard.status(pp, 13.1) == "off"


def test_scorecard_rows_are_well_formed():
    rows = scorecard.scorecard()
    ids = [r.id for r in rows]
    assert len(ids) == len(set(ids))
    assert {"prototype.min_setting_peak", "preset.energy", "eq6.rotor_inertia"} <= set(ids)
    assert all(r.status in {"ok", "off", "missing"} for r in rows)
    # A row is missing exactly when no value is computed.
    assert all((r.ours is None) == (r.status == "missing") for r in rows)


def test_scorecard_cli_json():
    out = subprocess.run([sys.executable, "-m", "ams", "scorecard", "--json"], check=True,
                         capture_output=True, text=True).stdout
    rows = json.loads(out)
    assert {"id", "paper", "ours", "unit", "status"} <= set(rows[0])
    by_id = {r["id"]: r for r in rows}
    assert by_id["preset.energy"]["ours"] == pytest.approx(17.6)
