"""The rig's guards at their exact boundaries (no OCP, runs of a few samples): the ILC's
counts, the divergence rule's strict comparisons, the encoder refused below one count
per sample of the regime speed, the RK4 substep rule at 1.2 times the reference's
largest speed plus 1 rad/s, and the uncertain rig's physical ranges as documented."""

from __future__ import annotations

import numpy as np
import pytest

from ams.rig import ilc, uncertain
from ams.rig.model_link import MINIMAL_SETTING
from ams.rig.run import RigSettings, run_rig


def test_ilc_settings_limits() -> None:
    assert ilc.IlcSettings(iterations=10**4, block=10**6, margin=0.99).iterations == 10**4
    for kw, name in (({"iterations": 10**4 + 1}, "iterations"), ({"block": 10**6 + 1}, "block"),
                     ({"iterations": 0}, "iterations"), ({"margin": 0.995}, "margin")):
        with pytest.raises(ValueError, match=name):
            ilc.IlcSettings(**kw)


def test_divergence_needs_strict_rises_and_strict_excess() -> None:
    assert ilc.diverging([1.0, 0.5, 1.2, 1.5])  # two rises, above trial 0
    assert not ilc.diverging([1.0, 1.2, 1.2, 1.5])  # a tie is not a rise
    assert not ilc.diverging([1.0, 0.5, 1.5, 1.5])
    assert not ilc.diverging([1.0, 0.6, 0.8, 1.0])  # equal to trial 0, below 2 x best
    assert not ilc.diverging([2.0, 0.5, 0.7, 1.0])  # equal to 2 x best, below trial 0
    assert ilc.diverging([2.0, 0.5, 0.7, 1.01])


def test_encoder_refused_below_one_count_per_sample() -> None:
    """8192 counts at 4 kHz: one count per sample at 2 pi 4000 / 8192 = 3.068 rad/s."""
    st = RigSettings()
    one_count = 2 * np.pi * st.rate / st.cpr
    n = 4
    run_rig(np.full(n, 1.001 * one_count), np.zeros(n), MINIMAL_SETTING, st)
    for speed in (0.999 * one_count, 0.5):
        with pytest.raises(ValueError, match="cpr"):
            run_rig(np.full(n, speed), np.zeros(n), MINIMAL_SETTING, st)
    run_rig(np.zeros(n), np.zeros(n), MINIMAL_SETTING, st)  # held at rest: no speed to read
    run_rig(np.full(n, 0.5), np.zeros(n), MINIMAL_SETTING, st, feedback=False)  # open loop


def test_substep_rule_at_its_boundary() -> None:
    """Rigid plant: h_max = 0.3 / (8 w) with w = 1.2 max|ref| + 1 rad/s; the rig's RK4
    step 1 / (4000 x 8) s meets it up to max|ref| = (1200 - 1) / 1.2 = 999.17 rad/s."""
    st = RigSettings()
    edge = (0.3 / (8 * st.sample_time / st.substeps) - 1.0) / 1.2
    assert edge == pytest.approx(999.1667, abs=1e-3)
    n = 3
    r = run_rig(np.full(n, 0.9999 * edge), np.zeros(n), MINIMAL_SETTING, st, feedback=False)
    assert r.time.size == n + 1
    with pytest.raises(ValueError, match="substeps"):
        run_rig(np.full(n, 1.0001 * edge), np.zeros(n), MINIMAL_SETTING, st, feedback=False)


#: The module text's physical ranges (SI units of each parameter).
RANGES = {"bandwidth": (5.0, 40.0), "cutoff": (50.0, 500.0), "coulomb_motor": (0.0, 0.6),
          "coulomb_load": (0.0, 0.6), "viscous": (0.5, 2.0), "resistance": (1.0, 1.39),
          "unit1": (0.9, 1.1), "unit2": (0.9, 1.1), "phi1_error": (-0.05, 0.05),
          "phi2_error": (-0.05, 0.05), "theta_offset": (-0.05, 0.05)}


def test_uncertain_ranges_are_the_documented_ones() -> None:
    assert uncertain.NAMES == tuple(RANGES)
    np.testing.assert_array_equal(uncertain.LOW, [lo for lo, _ in RANGES.values()])
    np.testing.assert_array_equal(uncertain.HIGH, [hi for _, hi in RANGES.values()])
    assert 1 + 3.93e-3 * 100 == pytest.approx(RANGES["resistance"][1], abs=5e-3)  # 20-120 C
    for i, (name, (lo, hi)) in enumerate(RANGES.items()):
        for value in (lo, hi):
            x = uncertain.NOMINAL.copy()
            x[i] = value
            uncertain.check_parameters(x)
        for value in (lo - 0.01, hi + 0.01):
            x = uncertain.NOMINAL.copy()
            x[i] = value
            with pytest.raises(ValueError, match=name):
                uncertain.check_parameters(x)


def test_outcome_takes_each_field_from_its_row() -> None:
    """Two speeds; rows rms, peak, mechanical, electrical, violation, duration."""
    per = [np.array([[1.0, 2, 3, 4], [11, 12, 13, 14], [21, 22, 23, 24], [31, 32, 33, 34],
                     [0.1, 0.2, 0.3, 0.4], [1.5, 1.5, 1.5, 1.5]]) + s for s in (0.0, 100.0)]
    x = uncertain.NOMINAL.copy()
    x[uncertain.NAMES.index("resistance")] = 1.1
    o = uncertain.outcome(x, per, np.array([400.0, 500.0]))
    stacked = np.stack(per, axis=-1)
    np.testing.assert_array_equal(o.rms, stacked[0])
    np.testing.assert_array_equal(o.peak, stacked[1])
    np.testing.assert_allclose(o.energy, stacked[2] + 1.1 * stacked[3], rtol=1e-15)
    np.testing.assert_array_equal(o.violation, stacked[4])
    np.testing.assert_array_equal(o.duration, [1.5, 101.5])
    np.testing.assert_array_equal(o.rpm, [400.0, 500.0])
