"""The envelope's rules pinned on synthetic tables and a fake solver (no OCP solve, no
committed result): the knee rule, the figures of the sizing (weighted mean, worst case,
the guarantee set "better than without a spring at every point") and the ladder's carry
of the best solution to the next amplitude with the same resultant (Eq. 4)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import envelope, sweep
from ams.ocp import OcpConfig
from ams.springs.inertia import magnet_energy


def _sizing(amps, mean) -> envelope.EnvelopeSizing:
    amps, mean = np.asarray(amps, float), np.asarray(mean, float)
    z = np.zeros(amps.size)
    return envelope.EnvelopeSizing(
        amplitudes=amps, rpm=np.array([600.0]), theta_init=np.array([3.3]),
        weights=np.array([1.0]), rms=mean[:, None], rms_none=np.array([20.0]), mean_rms=mean,
        worst_rms=mean, worst_ratio=mean / 20.0, all_better=z > -1, magnet_energy=z,
        rotor_inertia=z, failed=z.astype(int), solves=0)


@pytest.mark.parametrize(("mean", "within", "expected"), [
    # target 1.05 * 5.0 = 5.25 is first met at 6 N m: interpolate between 4 and 6 N m
    ([10.0, 6.0, 5.1, 5.0], 0.05, 4.0 + 2.0 * 0.75 / 0.9),
    # the first amplitude is already within 1 %
    ([5.0, 5.0, 4.99, 4.99], 0.01, 2.0),
    # not monotone: the first amplitude within the target counts, not the best one
    ([6.0, 5.0, 5.3, 5.2], 0.01, 2.0 + 2.0 * (6.0 - 5.05) / (6.0 - 5.0)),
])
def test_knee_by_hand(mean, within, expected) -> None:
    assert envelope.knee(_sizing([2.0, 4.0, 6.0, 8.0], mean), within) == pytest.approx(
        expected, rel=1e-12)


def test_sizing_figures_by_hand(tmp_path, monkeypatch) -> None:
    """Two points (weights 1 and 3), three amplitudes; the second point fails at the
    third. Ratios to no spring: (1.0, 0.95) -- equal is not better --, (0.8, 0.75), and
    a failed point: only the second amplitude is in the guarantee set."""
    points = [OcpConfig(rpm=600.0, revolutions=2.0, starts=1),
              OcpConfig(rpm=900.0, revolutions=2.0, starts=1)]
    amps = [2.0, 4.0, 6.0]
    rms = {600.0: [10.0, 8.0, 7.0], 900.0: [19.0, 15.0, np.nan]}
    none = {600.0: 10.0, 900.0: 20.0}

    def fake_run(configs, **kw):
        return SimpleNamespace(results=[SimpleNamespace(rms=none[c.rpm]) for c in configs],
                               solved=len(configs))

    def fake_climb(point, a, setup, compile, method):
        r = np.array(rms[point.rpm])
        return envelope.AmplitudeLadder(rms=r, cost=r, design=np.zeros((r.size, 2)),
                                        alive=np.ones(r.size, int), restarts=np.zeros(r.size, int),
                                        iterations=np.zeros(r.size, int), solves=3, wall=0.0)

    monkeypatch.setattr(sweep, "run", fake_run)
    monkeypatch.setattr(envelope, "climb", fake_climb)
    s = envelope.size_amplitude(points, amps, weights=[1.0, 3.0], root=tmp_path, progress=False)
    np.testing.assert_allclose(s.weights, [0.25, 0.75])
    np.testing.assert_allclose(s.rms_none, [10.0, 20.0])
    np.testing.assert_allclose(s.mean_rms[:2], [0.25 * 10 + 0.75 * 19, 0.25 * 8 + 0.75 * 15])
    np.testing.assert_allclose(s.worst_rms[:2], [19.0, 15.0])
    np.testing.assert_allclose(s.worst_ratio[:2], [1.0, 0.8])
    assert np.isnan(s.mean_rms[2]) and np.isnan(s.worst_rms[2])
    assert s.all_better.tolist() == [False, True, False]
    assert s.failed.tolist() == [0, 0, 1]
    np.testing.assert_allclose(s.magnet_energy, [2 * float(magnet_energy(a, 2)) for a in amps])
    np.testing.assert_allclose(s.rotor_inertia,
                               [envelope.adaptive_spring(a).rotor_inertia for a in amps])
    assert s.solves == 2 + 2 * 3
    # a second run takes every ladder from the cache (and solves none)
    calls = []
    monkeypatch.setattr(envelope, "climb", lambda *a: calls.append(a) or fake_climb(*a))
    again = envelope.size_amplitude(points, amps, weights=[1.0, 3.0], root=tmp_path,
                                    progress=False)
    assert calls == [] and again.solves == 2
    np.testing.assert_array_equal(again.rms, s.rms)
    # two amplitudes are enough; weights must not be negative
    two = envelope.size_amplitude(points, amps[:2], root=tmp_path / "two", progress=False)
    np.testing.assert_allclose(two.weights, [0.5, 0.5])
    with pytest.raises(ValueError, match="weights"):
        envelope.size_amplitude(points, amps, weights=[-1.0, 2.0], root=tmp_path, progress=False)


@pytest.mark.parametrize("within", [0.0, 1.0, -0.1])
def test_knee_within_is_a_fraction(within: float) -> None:
    with pytest.raises(ValueError, match="within"):
        envelope.knee(_sizing([2.0, 4.0], [5.0, 4.0]), within)


@dataclasses.dataclass
class _Fake:
    design: np.ndarray
    cost: float
    rms: float
    amplitude: float
    phase: float
    iterations: int = 1


TARGET = 7.0  # the resultant amplitude (N m) the fake problem prefers


def _fake_result(config: OcpConfig, design) -> _Fake:
    amp, phase = config.spring.resultant(np.asarray(design, float))
    cost = 1.0 + (amp - TARGET) ** 2
    return _Fake(np.asarray(design, float), cost, cost, float(amp), float(phase))


def test_climb_carries_the_best_solution_with_its_resultant(monkeypatch) -> None:
    """A fake problem whose cost depends only on the resultant (Eq. 4). At A = 4 N m
    the best start has a resultant near 7 N m; at 8 N m each path keeps its unit
    angles (the resultant doubles, worse), so the point's solution must be the best
    of 4 N m carried with the same resultant: its cost, at the same resultant."""
    starts = [np.array([0.0, 0.2]), np.array([0.0, 1.2]), np.array([0.3, 0.9])]
    warm_designs = []

    def fake_solve(config, setup=None, warm_start=None, **kw):
        warm_designs.append(np.asarray(warm_start.design, float))
        return _fake_result(config, warm_start.design)

    def fake_starts(config, setup, compile, designs):
        return [_fake_result(config, d) for d in designs]

    monkeypatch.setattr(ocp, "solve", fake_solve)
    monkeypatch.setattr(ocp, "solve_starts", fake_starts)
    monkeypatch.setattr(envelope, "start_designs", lambda config: starts)
    point = OcpConfig(rpm=600.0, revolutions=2.0, starts=3,
                      spring=envelope.adaptive_spring(4.0))
    lad = envelope.climb(point, [4.0, 8.0])
    # at 8 N m: each start's path carried on with its own unit angles, then the best
    assert len(warm_designs) == len(starts) + 1
    for got, start in zip(warm_designs, starts, strict=False):
        np.testing.assert_array_equal(got, start)
    assert lad.restarts.tolist() == [0, 0]
    small = [_fake_result(dataclasses.replace(point, spring=envelope.adaptive_spring(4.0)), d)
             for d in starts]
    best = min(small, key=lambda r: r.cost)
    assert lad.cost[0] == best.cost and np.array_equal(lad.design[0], best.design)
    large = envelope.adaptive_spring(8.0)
    kept = warm_designs[-1]  # the carry of the best, after the paths
    amp, phase = large.resultant(kept)
    assert amp == pytest.approx(best.amplitude, rel=1e-12)
    assert np.sin(2 * (phase - best.phase)) == pytest.approx(0.0, abs=1e-12)
    assert lad.cost[1] == pytest.approx(best.cost, rel=1e-12)
    np.testing.assert_allclose(lad.design[1], kept)
    assert lad.solves == 3 + 3 + 1 and lad.alive.tolist() == [3, 3]
