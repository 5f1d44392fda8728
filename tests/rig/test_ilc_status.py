"""Learning that diverges stops and says so: the convergence condition is checked on the
model before the first learning trial (a warning when it fails), the learning stops when
the error grows over two trials, and the history carries the status. A small constant-
speed case (0.1 s at 4 kHz) keeps it fast."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ams.rig import ilc
from ams.rig.model_link import MINIMAL_SETTING
from ams.rig.run import RigSettings

# The committed 550 RPM study's error RMS (rad/s): converged at trial 3, then a noise-level
# wobble that rises on two trials in a row more than once; it must not stop.
CONVERGED = [0.6263, 0.2722, 0.2415, 0.2362, 0.2421, 0.2388, 0.2407, 0.2422, 0.2391, 0.2387,
             0.2392, 0.2351, 0.2332, 0.2377, 0.2316, 0.2364, 0.2396, 0.2401, 0.246, 0.2391]


def test_divergence_rule():
    assert not any(ilc.diverging(CONVERGED[:k]) for k in range(1, len(CONVERGED) + 1))
    assert not ilc.diverging([0.6, 0.3, 0.5])  # one rise
    assert ilc.diverging([0.6, 0.3, 0.5, 0.9])  # two rises, above the trial without learning
    assert ilc.diverging([0.6, 0.1, 0.15, 0.25])  # two rises, 2.5 x the best


def _case(n: int = 400):
    settings = RigSettings()
    omega = np.full(n, 2 * np.pi * 5.0)  # 300 RPM
    theta = np.arange(n) * omega[0] / settings.rate
    return omega, np.full(n, 0.5), theta, settings


def test_a_learning_that_diverges_stops_with_a_status(monkeypatch):
    reference, feedforward, theta, settings = _case()
    good = ilc.learning_gain
    # a learning gain of the wrong sign: the condition fails and each trial doubles the error
    monkeypatch.setattr(ilc, "learning_gain", lambda p, w: -3.0 * good(p, w))
    c = ilc.IlcSettings(iterations=12, q_cutoff=1e6)
    with pytest.warns(RuntimeWarning) as record:
        h = ilc.run_ilc(reference, feedforward, theta, MINIMAL_SETTING, settings, c)
    text = " ".join(str(w.message) for w in record)
    assert "fails on the model" in text and "stopped at trial" in text
    assert h.factor_model >= 1.0
    assert h.status == "diverged" and h.error_rms.size < c.iterations + 1
    assert h.error_rms[-1] > h.error_rms[-2] > h.error_rms[-3]
    assert h.error_rms.size == h.rms.size == h.peak.size == h.energy.size


def test_a_converging_learning_completes_without_warning():
    reference, feedforward, theta, settings = _case()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        h = ilc.run_ilc(reference, feedforward, theta, MINIMAL_SETTING, settings,
                        ilc.IlcSettings(iterations=3))
    assert h.status == "completed" and h.error_rms.size == 4
    assert h.factor_model < 1.0
