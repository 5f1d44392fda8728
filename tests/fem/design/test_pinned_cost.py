"""The FE design's cost by hand (no FE solve, no committed result): the potential and
energy content of a sine (Eq. 12), the axial length, the mismatch of Eq. 10, the torque
match, the magnet budget of Eq. 6 and the penalty of the design cost."""

from __future__ import annotations

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.fem.design import cost as dc
from ams.fem.design.space import InfeasibleDesign

TH = dc.angles(36)


def test_angles_and_wanted_sine() -> None:
    np.testing.assert_allclose(TH, np.arange(36) * np.pi / 18)
    np.testing.assert_allclose(dc.wanted_sine(10.0, 2, 36), 10.0 * np.sin(2 * TH), atol=1e-12)


def test_potential_and_energy_of_a_sine() -> None:
    """T = A sin(n theta) + c: U = (A / n) cos(n theta) (the mean dropped), E = 2 A / n."""
    t = 6.0 * np.sin(3 * TH) + 1.5
    u = dc.potential(t, n_fine=72)
    th = np.arange(72) * (2 * np.pi / 72)
    np.testing.assert_allclose(u, 2.0 * np.cos(3 * th), atol=1e-12)
    assert dc.energy_content(t) == pytest.approx(4.0, rel=1e-9)
    assert dc.energy_content(10.0 * np.sin(2 * TH)) == pytest.approx(10.0, rel=1e-6)


def test_length_mismatch_match_budget_and_cost() -> None:
    w = 10.0 * np.sin(2 * TH)
    assert dc.axial_length(w, w / 0.05) == pytest.approx(0.05, rel=1e-9)
    mis, length = dc.mismatch(w, w / 0.05)
    assert mis == pytest.approx(0.0, abs=1e-9) and length == pytest.approx(0.05)
    assert dc.torque_match(w, w / 0.05) == pytest.approx(100.0)
    # the same energy in another shape: 10 sin(2 theta) against 2.5 sin(theta) (E 5 J/m)
    other = 2.5 * np.sin(TH)
    mis, length = dc.mismatch(w, other)
    assert length == pytest.approx(2.0, rel=1e-6)
    assert mis == pytest.approx(np.sqrt(1.25), rel=1e-6)  # orthogonal: sqrt(10^2 + 5^2) / 10
    assert dc.torque_match(w, other) == 0.0  # clipped at 0
    half = w / 0.05 + 0.1 * np.linalg.norm(w / 0.05) / np.linalg.norm(np.cos(4 * TH)) * np.cos(
        4 * TH)
    mis, _ = dc.mismatch(w, half)
    assert dc.torque_match(w, half) == pytest.approx(100.0 * (1 - mis))
    m = default_setup().magnet
    assert dc.magnet_budget(w) == pytest.approx(0.5 * 10.0 / (m.utilisation * m.energy_density),
                                                rel=1e-6)
    assert dc.design_cost(0.1, 2.0, 1.0) == pytest.approx(1.1)
    assert dc.design_cost(0.1, 0.5, 1.0) == pytest.approx(0.1)
    assert dc.design_cost(0.1, 5.0, np.inf) == pytest.approx(0.1)
    with pytest.raises(InfeasibleDesign, match="zero"):
        dc.axial_length(w, np.zeros(36))
    with pytest.raises(ValueError, match="volume"):
        dc.design_cost(0.1, -1.0, 1.0)


def test_nyquist_term_and_a_weak_candidate() -> None:
    """An even sample count: the alternating (Nyquist) part has no antiderivative and
    is dropped; a weak candidate (E = 0.1 J/m) still gets its Eq. 12 length."""
    th = dc.angles(34)
    alternating = np.cos(17 * th)
    np.testing.assert_allclose(dc.potential(alternating, n_fine=68), 0.0, atol=1e-12)
    w = 10.0 * np.sin(2 * th)
    assert dc.axial_length(w, 0.1 * np.sin(2 * th)) == pytest.approx(100.0, rel=1e-9)
