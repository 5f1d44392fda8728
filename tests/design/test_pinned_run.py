"""The design run's bookkeeping on fake OCP solutions (no OCP solve, no committed result):
``sweep.run``, ``ocp.solve`` and the envelope sizing are replaced by hand-made results
with known RMS, energies and designs, so every column of the :class:`DesignRun` has a
hand-computed value: the per-revolution saving, the pre-set energy ``4 A / n`` and its
break-even time, the unit angles wrapped to one unit period, the repair of a point whose
adaptive solution is worse than its sine solution (started at Eq. 4's inverse of the
sine's resultant, capped at 2A), the sized amplitude at the knee, the failures named."""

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
from ams.drivetrain import linkage as lk
from ams.springs.kinds import NoSpring, SineSpring

A, N = 4.0, 2


@dataclasses.dataclass(frozen=True)
class Fake:
    rms: float
    peak: float
    energy: float
    cost: float
    amplitude: float = np.nan
    phase: float = np.nan
    design: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    torque: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    time: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    omega: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))


def _fake(rms, energy, **kw) -> Fake:
    return Fake(rms=rms, peak=2 * rms, energy=energy, cost=rms, **kw)


NONE = [_fake(10.0, 100.0, torque=np.full(4, 1.0), time=np.linspace(0, 0.2, 5),
              omega=np.full(5, 31.4)),
        _fake(12.0, 120.0, torque=np.full(4, 2.0), time=np.linspace(0, 0.1, 5),
              omega=np.full(5, 62.8))]
SINE = [_fake(5.0, 60.0, amplitude=3.0, phase=0.2, torque=np.full(4, 3.0)),
        _fake(6.0, 70.0, amplitude=9.0, phase=-0.1, torque=np.full(4, 4.0))]
ADAPT = [_fake(5.02, 65.0, design=np.array([0.3, 1.9]), amplitude=2.5, phase=0.1,
               torque=np.full(4, 5.0)),  # within 1 % of the sine's: kept
         _fake(7.0, 80.0, design=np.array([0.0, 0.0]), amplitude=8.0, phase=0.0)]
REPAIRED = _fake(6.0, 72.0, design=np.array([-0.1, -0.1]), amplitude=8.0, phase=-0.1)


def _machine(amplitude: float | None = A) -> Machine:
    return Machine(name="m", description="d", path="m.toml", kind="fourbar",
                   setup=default_setup(), rpm=(300.0, 600.0), theta_init=(0.5,),
                   weights=(1.0, 3.0), revolutions=2.0, tolerance=0.1, sample_time=0.005,
                   torque_limit=50.0, branch=1, direction=1, order=N, sine=True,
                   adaptive=True, unit_amplitude=amplitude, size_candidates=(2.0, 4.0, 6.0))


@pytest.fixture
def fakes(monkeypatch, tmp_path):
    log: dict = {"starts": [], "sizing": [], "sweeps": []}
    none = list(NONE)

    def sweep_run(configs, setup, jobs, root, progress):
        spring = configs[0].spring
        log["sweeps"].append(spring)
        log["root"] = root
        res = (none if isinstance(spring, NoSpring) else
               SINE if isinstance(spring, SineSpring) else ADAPT)
        msg = ["ok" if r is not None else "torque limit" for r in res]
        return types.SimpleNamespace(results=tuple(res), table=types.SimpleNamespace(message=msg))

    def solve(config, setup, warm_start):
        log["starts"].append(warm_start)
        return REPAIRED

    def size_amplitude(points, amplitudes, weights, setup, jobs, root, progress):
        log["sizing"].append((points, weights))
        mean = np.array([9.0, 6.0, 5.98])
        z = np.zeros(3)
        return envelope.EnvelopeSizing(np.array(amplitudes), z, z, z, z, z, mean, mean + 1,
                                       mean / 10, z, z, z, z, 0)

    cache = types.SimpleNamespace(get_or_compute=lambda name, fn, key, kind, root: fn(),
                                  user_cache=lambda: tmp_path)
    monkeypatch.setattr(dr.sweep, "run", sweep_run)
    monkeypatch.setattr(ocp, "solve", solve, raising=False)
    monkeypatch.setattr(dr, "cache", cache)
    monkeypatch.setattr(dr, "fingerprint", lambda r: repr(r.rms))
    monkeypatch.setattr(dr.envelope, "size_amplitude", size_amplitude)
    log["none"] = none
    log["tmp"] = tmp_path
    return log


def test_design_run_columns_by_hand(fakes) -> None:
    m = _machine()
    run, res = dr.run_design(m, fe_unit=lambda a: (0.01 * a, 1e-4 * a), progress=False)
    np.testing.assert_array_equal(run.rpm, [300.0, 600.0])
    np.testing.assert_array_equal(run.theta_init, [0.5, 0.5])
    np.testing.assert_allclose(run.weights, [0.25, 0.75])
    np.testing.assert_allclose(run.none_rms, [10.0, 12.0])
    np.testing.assert_allclose(run.none_peak, [20.0, 24.0])
    np.testing.assert_allclose(run.sine_energy, [60.0, 70.0])
    np.testing.assert_allclose(run.sine_amplitude, [3.0, 9.0])
    np.testing.assert_allclose(run.sine_phase, [0.2, -0.1])
    # point 1's adaptive solution (7 N m) is 17 % worse than the sine's: solved again from
    # Eq. 4's inverse of the sine's resultant, capped at 2A = 8 N m; the cheaper kept
    assert fakes["root"] == fakes["tmp"] / "design"  # the user cache's design folder
    assert len(fakes["starts"]) == 1 and res["adaptive"][1] is REPAIRED
    start = fakes["starts"][0]
    assert start.rms == 6.0  # the sine solution with the unit angles as its design
    kind = envelope.adaptive_spring(A, N)
    c, psi = kind.resultant(start.design)
    assert c == pytest.approx(2 * A) and psi == pytest.approx(-0.1)
    np.testing.assert_allclose(run.adaptive_rms, [5.02, 6.0])
    np.testing.assert_allclose(run.adaptive_energy, [65.0, 72.0])
    # unit angles wrapped to [-pi/n, pi/n)
    np.testing.assert_allclose(run.phi1, [0.3, -0.1])
    np.testing.assert_allclose(run.phi2, [1.9 - np.pi, -0.1])
    np.testing.assert_allclose(run.resultant, [2.5, 8.0])
    # savings per revolution, pre-set energy 4 A / n, break-even over cycles of 60/rpm s
    saving = np.array([(100.0 - 65.0) / 2, (120.0 - 72.0) / 2])
    np.testing.assert_allclose(run.saving_per_rev, saving)
    assert run.preset_energy == pytest.approx(4 * A / N)
    np.testing.assert_allclose(run.breakeven, 4 * A / N / saving * 60.0 / np.array([300, 600]))
    assert run.unit_amplitude == A and not run.sized and run.sizing_amplitudes.size == 0
    assert run.rotor_inertia == pytest.approx(kind.rotor_inertia)
    assert run.fe_length == pytest.approx(0.04) and run.fe_rotor_inertia == pytest.approx(8e-4)
    # the load seen at the crank: J_l r^2 of the four-bar, no load torque
    r = lk.transmission_ratio(run.angle, m.setup.linkage, 1)
    np.testing.assert_allclose(run.load_inertia, m.setup.load.inertia * r**2)
    assert run.angle[0] == 0.0 and run.angle[-1] == pytest.approx(2 * np.pi)
    assert not np.any(run.load_torque)
    # the shown point: the first solved with and without spring
    assert run.show == 0
    np.testing.assert_allclose(run.time, NONE[0].time)
    np.testing.assert_allclose(run.omega, NONE[0].omega)
    np.testing.assert_allclose(run.none_torque, 1.0)
    np.testing.assert_allclose(run.sine_torque, 3.0)
    np.testing.assert_allclose(run.adaptive_torque, 5.0)
    assert run.none_message == ["ok", "ok"] and dr.failures(run) == []
    assert run.none_success.all() and run.adaptive_success.all()


def test_sized_run_and_a_failed_point(fakes) -> None:
    fakes["none"][0] = None  # point 0 cannot be driven without a spring
    m = _machine(None)
    run, _ = dr.run_design(m, progress=False)
    (points, weights), = fakes["sizing"]
    assert [p.rpm for p in points] == [600.0] and weights == [3.0]
    # knee of mean RMS (9, 6, 5.98) within 1 %: 4 N m, the smallest candidate at or above
    assert run.sized and run.unit_amplitude == 4.0
    np.testing.assert_allclose(run.sizing_mean_rms, [9.0, 6.0, 5.98])
    np.testing.assert_allclose(run.sizing_worst_ratio, [0.9, 0.6, 0.598])
    assert np.isnan(run.saving_per_rev[0]) and run.breakeven[0] == np.inf
    assert np.isnan(run.fe_length) and np.isnan(run.fe_rotor_inertia)
    assert run.show == 1 and run.time.size == 5
    np.testing.assert_allclose(run.none_torque, 2.0)
    assert list(run.none_success) == [False, True] and np.isnan(run.none_rms[0])
    lines = dr.failures(run)
    assert len(lines) == 1 and lines[0].startswith("point 0 (rpm = 300") and \
        lines[0].endswith("none: torque limit")


def test_sizing_fallbacks(fakes, monkeypatch) -> None:
    """A sizing with a failed amplitude takes the best mean RMS; none at all, the largest."""
    def partial(points, amplitudes, weights, setup, jobs, root, progress):
        mean = np.array([9.0, 5.0, np.nan])
        z = np.zeros(3)
        return envelope.EnvelopeSizing(np.array(amplitudes), z, z, z, z, z, mean, mean, mean,
                                       z, z, z, z, 0)

    monkeypatch.setattr(dr.envelope, "size_amplitude", partial)
    assert dr.run_design(_machine(None), progress=False)[0].unit_amplitude == 4.0
    fakes["none"][:] = [None, None]
    run = dr.run_design(_machine(None), progress=False)[0]
    assert run.unit_amplitude == 6.0 and run.sizing_amplitudes.size == 0
