"""The envelope sizing: the carry-over between amplitudes, the ladder of amplitudes
against cold multistarts, its cache, and the warm starts' iteration limit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import envelope
from ams.ocp import OcpConfig, OcpSolveError
from ams.springs.kinds import NoSpring

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def test_carry_over_keeps_the_resultant() -> None:
    """Carried to larger units, the start design gives the same resultant spring
    torque (Eq. 4: amplitude and phase); carried to the same units, the solution is a
    fixed point (same cost and resultant)."""
    small, large = envelope.adaptive_spring(4.0), envelope.adaptive_spring(8.0)
    config = dataclasses.replace(SMALL, spring=small)
    prev = ocp.solve(config)
    same = envelope.carry_over(config, small, prev)
    assert abs(same.cost / prev.cost - 1) < 1e-8
    assert abs(same.amplitude - prev.amplitude) < 1e-6 * max(1.0, prev.amplitude)
    up = envelope.carry_over(config, large, prev)
    design0 = np.array(up.starts[0]["design0"])
    amp, phase = large.resultant(design0)
    assert abs(amp - prev.amplitude) < 1e-9 * max(1.0, prev.amplitude)
    assert abs(np.sin(2 * (phase - prev.phase))) < 1e-9
    assert up.cost <= prev.cost * (1 + 1e-6) + 1e-3  # the old torque is still reachable


def test_climb_ladder_against_cold_multistarts() -> None:
    """At the first amplitude both methods give the multistart's solution; with
    "multistart" each next amplitude is no worse than a cold multistart there, and the
    ladder (each start carried on, no cold multistart) stays within 0.5 % of it on
    this small case (it can miss an optimum only a cold start finds: by 0.12 % at one
    of 20 amplitudes of such cases, none on the chapter's envelope); with either, the
    RMS does not rise with A by more than the larger rotor inertia costs."""
    amps = [4.0, 8.0, 12.0]
    config = dataclasses.replace(SMALL, spring=envelope.adaptive_spring(amps[0]))
    ladder = envelope.climb(config, amps)
    cold = envelope.climb(config, amps, method="multistart")
    assert ladder.alive.tolist() == [SMALL.starts] * len(amps)
    assert ladder.solves == cold.solves == SMALL.starts * len(amps) + len(amps) - 1
    for k, a in enumerate(amps):
        multi = ocp.solve(dataclasses.replace(SMALL, spring=envelope.adaptive_spring(a)))
        if k == 0:
            assert abs(ladder.cost[0] / multi.cost - 1) < 1e-9
            assert abs(cold.cost[0] / multi.cost - 1) < 1e-9
        assert cold.cost[k] <= multi.cost * (1 + 1e-9)
        assert ladder.cost[k] <= cold.cost[k] * 1.005
    for lad in (ladder, cold):
        assert np.all(np.diff(lad.cost) <= 1e-3 * lad.cost[:-1])
    # the face checks before any solve (and before touching the cache folder)
    with pytest.raises(ValueError, match="amplitudes"):
        envelope.size_amplitude([config], [8.0, 4.0])
    with pytest.raises(ValueError, match="method"):
        envelope.size_amplitude([config], amps, method="cold")


def test_sizing_second_run_solves_nothing(tmp_path) -> None:
    """Every ladder and no-spring point is cached: a second sizing solves nothing and
    gives the same table."""
    points = [dataclasses.replace(SMALL, theta_init=t) for t in (3.3, 0.5)]
    first = envelope.size_amplitude(points, [6.0, 12.0], root=tmp_path, progress=False)
    again = envelope.size_amplitude(points, [6.0, 12.0], root=tmp_path, progress=False)
    assert first.solves == len(points) * (1 + 2 * SMALL.starts + 1) and again.solves == 0
    assert np.array_equal(first.rms, again.rms)


def test_sizing_reports_points_in_the_callers_order(tmp_path) -> None:
    """Solved longest horizon first, the figures come back in the order of the
    points: each point's no-spring RMS is that of its own solve."""
    points = [dataclasses.replace(SMALL, rpm=r, theta_init=t)
              for t in (3.3, 0.5) for r in (600.0, 500.0)]
    sizing = envelope.size_amplitude(points, [6.0, 12.0], root=tmp_path, progress=False)
    assert np.array_equal(sizing.rpm, [p.rpm for p in points])
    for i, p in enumerate(points):
        ref = ocp.solve(dataclasses.replace(p, spring=NoSpring(), design=None))
        assert abs(sizing.rms_none[i] / ref.rms - 1) < 1e-6
    assert np.all(np.isfinite(sizing.rms)) and np.all(sizing.failed == 0)


def test_warm_start_iteration_limit() -> None:
    """A warm start gets at most ``warm_max_iter`` IPOPT iterations (then IPOPT's status
    says so, and callers fall back to the multistart); a bad limit is refused."""
    cold = ocp.solve(SMALL)
    far = dataclasses.replace(SMALL, theta_init=SMALL.theta_init + 2.0)
    with pytest.raises(OcpSolveError, match="Maximum_Iterations_Exceeded"):
        ocp.solve(far, warm_start=cold, warm_max_iter=1)
    assert ocp.solve(far, warm_start=cold).status == "Solve_Succeeded"
    with pytest.raises(ValueError, match="warm_max_iter"):
        ocp.solve(far, warm_start=cold, warm_max_iter=0)
