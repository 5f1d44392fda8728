"""The envelope's carry-over and ladder on a fake solver (no OCP solve, no committed
result): the default keeps the resultant (capped at what two units reach), the cold
multistart restarts every start at every amplitude, a one-point envelope, and its
progress bar counts points."""

from __future__ import annotations

import dataclasses
import re
from types import SimpleNamespace

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import envelope, sweep
from ams.ocp import OcpConfig
from ams.springs.adaptive import adaptive_phases
from ams.springs.inertia import magnet_energy

POINT = OcpConfig(rpm=600.0, revolutions=2.0, starts=3)


def _prev(amplitude: float, phase: float, design=(0.1, 0.5)):
    return ocp.OcpResult(
        config={}, time=np.zeros(2), theta=np.zeros(2), omega=np.zeros(2),
        omega_lb=np.zeros(2), omega_ub=np.zeros(2), torque=np.zeros(1),
        spring_torque=np.zeros(2), design=np.array(design), amplitude=amplitude, phase=phase,
        spring_inertia=0.0, rms=1.0, peak=1.0, energy=1.0, energy_mechanical=1.0,
        energy_electrical=0.0, cost=1.0, status="Solve_Succeeded", iterations=1,
        solve_time=0.0, timing={}, starts=[])


@pytest.fixture
def warm(monkeypatch) -> list[np.ndarray]:
    designs: list[np.ndarray] = []

    def fake_solve(config, setup=None, warm_start=None, **kw):
        designs.append(np.asarray(warm_start.design, float))
        return warm_start

    monkeypatch.setattr(ocp, "solve", fake_solve)
    return designs


def test_carry_over_keeps_the_resultant_by_default(warm) -> None:
    kind = envelope.adaptive_spring(8.0)
    assert envelope.carry_over(POINT, kind, _prev(7.0, 0.3)) is not None
    np.testing.assert_allclose(warm[-1], adaptive_phases(7.0, 0.3, 8.0, 2), atol=1e-15)
    envelope.carry_over(POINT, kind, _prev(7.0, 0.3), keep=False)
    np.testing.assert_allclose(warm[-1], [0.1, 0.5])  # the previous unit angles


def test_a_resultant_beyond_two_units_is_carried_as_the_aligned_units(warm) -> None:
    # 25 N m from a larger spring: two 10 N m units reach at most 20 N m, both at the phase
    kind = envelope.adaptive_spring(10.0)
    assert envelope.carry_over(POINT, kind, _prev(25.0, 0.4)) is not None
    np.testing.assert_allclose(warm[-1], [0.4, 0.4], atol=1e-12)
    amp, phase = kind.resultant(warm[-1])
    assert amp == pytest.approx(20.0) and phase == pytest.approx(0.4)


@dataclasses.dataclass
class _Fake:
    design: np.ndarray
    cost: float
    rms: float
    amplitude: float
    phase: float
    iterations: int = 1


def test_the_cold_multistart_restarts_every_start_at_every_amplitude(monkeypatch) -> None:
    starts = [np.array([0.0, 0.2]), np.array([0.0, 1.2]), np.array([0.3, 0.9])]
    cold: list[int] = []

    def fake_result(config, design):
        amp, phase = config.spring.resultant(np.asarray(design, float))
        cost = 1.0 + (amp - 7.0) ** 2
        return _Fake(np.asarray(design, float), cost, cost, float(amp), float(phase))

    def fake_starts(config, setup, compile, designs):
        cold.append(len(designs))
        return [fake_result(config, d) for d in designs]

    def fake_solve(config, setup=None, warm_start=None, **kw):
        return fake_result(config, warm_start.design)

    monkeypatch.setattr(ocp, "solve", fake_solve)
    monkeypatch.setattr(ocp, "solve_starts", fake_starts)
    monkeypatch.setattr(envelope, "start_designs", lambda config: starts)
    lad = envelope.climb(POINT, [4.0, 6.0, 8.0], method="multistart")
    assert cold == [3, 3, 3]  # every start, cold, at each amplitude
    assert lad.restarts.tolist() == [0, 3, 3] and lad.solves == 3 * 3 + 2


def _ladder(r):
    r = np.asarray(r, float)
    return envelope.AmplitudeLadder(rms=r, cost=r, design=np.zeros((r.size, 2)),
                                    alive=np.ones(r.size, int), restarts=np.zeros(r.size, int),
                                    iterations=np.zeros(r.size, int), solves=2, wall=0.0)


def test_a_one_point_envelope_and_its_progress_bar(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(sweep, "run", lambda configs, **kw: SimpleNamespace(
        results=[SimpleNamespace(rms=10.0) for _ in configs], solved=len(configs)))
    monkeypatch.setattr(envelope, "climb", lambda point, a, setup, compile, method: _ladder(
        [9.0, 8.0]))
    third = dataclasses.replace(POINT, spring=envelope.adaptive_spring(4.0, order=3))
    one = envelope.size_amplitude([third], [2.0, 4.0], root=tmp_path, progress=False)
    np.testing.assert_allclose(one.mean_rms, [9.0, 8.0])
    assert one.worst_ratio.tolist() == [0.9, 0.8]
    # the units' order is the point's (3): their magnets and rotors by Eq. 6 of order 3
    np.testing.assert_allclose(one.magnet_energy, [2 * float(magnet_energy(a, 3))
                                                   for a in (2.0, 4.0)])
    assert one.rotor_inertia.tolist() == [envelope.adaptive_spring(a, 3).rotor_inertia
                                          for a in (2.0, 4.0)]
    points = [POINT, OcpConfig(rpm=450.0, revolutions=2.0, starts=3)]
    for _ in range(2):  # solved, then every ladder from the cache: the bar counts 2 of 2
        envelope.size_amplitude(points, [2.0, 4.0], root=tmp_path / "two", progress=True)
        counts = re.findall(r"envelope points: .*?(\d+)/(\d+)", capsys.readouterr().err)
        assert counts and all(int(a) <= int(b) == 2 for a, b in counts)
        assert counts[-1] == ("2", "2")
