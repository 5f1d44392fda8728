"""The design run's edge cases on fake OCP solutions (no OCP solve, no committed result):
drivable points of zero total weight are not sized (the largest candidate is taken), a
sizing whose smallest amplitude is already the best takes that one, a repaired point of
equal cost keeps the first solution, and a run without the adaptive case repairs
nothing."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import envelope
from ams.core.params import default_setup
from ams.design import run as dr
from ams.design.machine import Machine
from ams.springs.kinds import NoSpring, SineSpring


@dataclasses.dataclass(frozen=True)
class Fake:
    rms: float
    cost: float
    energy: float = 50.0
    peak: float = 1.0
    amplitude: float = 1.0
    phase: float = 0.0
    design: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    torque: np.ndarray = dataclasses.field(default_factory=lambda: np.ones(4))
    time: np.ndarray = dataclasses.field(default_factory=lambda: np.linspace(0, 0.1, 5))
    omega: np.ndarray = dataclasses.field(default_factory=lambda: np.ones(5))


def _machine(**kw) -> Machine:
    base = dict(name="m", description="d", path="m.toml", kind="fourbar", setup=default_setup(),
                rpm=(300.0, 600.0), theta_init=(0.5,), weights=(1.0, 3.0), revolutions=2.0,
                tolerance=0.1, sample_time=0.005, torque_limit=50.0, branch=1, direction=1,
                order=2, sine=True, adaptive=True, unit_amplitude=None,
                size_candidates=(2.0, 4.0, 6.0))
    return Machine(**{**base, **kw})


@pytest.fixture
def fakes(monkeypatch, tmp_path):
    log: dict = {"none": [Fake(10.0, 10.0), Fake(12.0, 12.0)], "sine": [Fake(5.0, 5.0)] * 2,
                 "adaptive": [Fake(5.0, 5.0), Fake(7.0, 7.0)], "repaired": Fake(6.0, 7.0),
                 "mean": np.array([9.0, 6.0, 5.98]), "sized": [], "solved": 0}

    def sweep_run(configs, setup, jobs, root, progress):
        spring = configs[0].spring
        res = log["none" if isinstance(spring, NoSpring) else
                  "sine" if isinstance(spring, SineSpring) else "adaptive"]
        msg = ["ok" if r is not None else "torque limit" for r in res]
        return types.SimpleNamespace(results=tuple(res), table=types.SimpleNamespace(message=msg))

    def solve(config, setup, warm_start):
        log["solved"] += 1
        return log["repaired"]

    def size_amplitude(points, amplitudes, weights, setup, jobs, root, progress):
        log["sized"].append(weights)
        mean, z = log["mean"], np.zeros(3)
        return envelope.EnvelopeSizing(np.array(amplitudes), z, z, z, z, z, mean, mean, mean,
                                       z, z, z, z, 0)

    cache = types.SimpleNamespace(get_or_compute=lambda name, fn, key, kind, root: fn(),
                                  user_cache=lambda: tmp_path)
    monkeypatch.setattr(dr.sweep, "run", sweep_run)
    monkeypatch.setattr(ocp, "solve", solve, raising=False)
    monkeypatch.setattr(dr, "cache", cache)
    monkeypatch.setattr(dr, "fingerprint", lambda r: repr(r.rms))
    monkeypatch.setattr(dr.envelope, "size_amplitude", size_amplitude)
    return log


def test_drivable_points_of_zero_weight_are_not_sized(fakes) -> None:
    fakes["none"][1] = None  # only point 0 can be driven, and it weighs nothing
    run, _ = dr.run_design(_machine(weights=(0.0, 1.0)), progress=False)
    assert fakes["sized"] == [] and run.unit_amplitude == 6.0 and run.sized
    assert run.sizing_amplitudes.size == 0


def test_a_best_smallest_amplitude_is_taken_itself(fakes) -> None:
    fakes["mean"] = np.array([5.0, 6.0, 7.0])  # the knee is the first candidate, 2 N m
    run, _ = dr.run_design(_machine(), progress=False)
    assert fakes["sized"] == [[1.0, 3.0]] and run.unit_amplitude == 2.0


def test_a_repair_of_equal_cost_keeps_the_first_solution(fakes) -> None:
    run, res = dr.run_design(_machine(unit_amplitude=4.0), progress=False)
    assert fakes["solved"] == 1  # point 1: 7 N m against the sine's 5 N m
    assert res["adaptive"][1] is fakes["adaptive"][1] and run.adaptive_rms[1] == 7.0
    fakes["repaired"] = Fake(6.0, 6.999)
    run, res = dr.run_design(_machine(unit_amplitude=4.0), progress=False)
    assert res["adaptive"][1] is fakes["repaired"] and run.adaptive_rms[1] == 6.0


def test_without_the_adaptive_case_nothing_is_repaired(fakes) -> None:
    run, res = dr.run_design(_machine(adaptive=False, unit_amplitude=4.0), progress=False)
    assert fakes["solved"] == 0 and res["adaptive"] == [None, None]
    assert not run.adaptive_success.any() and np.isnan(run.preset_energy)
    assert run.adaptive_message == ["not asked for"] * 2 and dr.failures(run) == []
    np.testing.assert_allclose(run.sine_rms, [5.0, 5.0])
