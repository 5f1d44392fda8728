"""Materials of the FE solver: data files, B-H interpolation, bad input."""

import numpy as np
import pytest

from ams.fem.materials import (
    MU0,
    BHCurve,
    LinearMaterial,
    MagnetMaterial,
    load_bh_curve,
    load_magnet,
    reluctivity,
)


def test_magnet_data_is_42h_with_source():
    m = load_magnet()
    assert "42H" in m.name and m.source
    assert 1.28 <= m.br <= 1.32 and 1.0 < m.mu_r < 1.1
    # the recoil line's coercivity Br/(mu0 mu_r) is at least the grade's guaranteed Hcb
    assert m.br / (MU0 * m.mu_r) >= 955e3


def test_m19_curve_is_interpolated_through_its_points_monotonically():
    curve = load_bh_curve()
    assert "FEMM" in curve.source and len(curve.b) == 47
    rel = reluctivity(curve)
    b = np.asarray(curve.b[1:])
    np.testing.assert_allclose(rel.h_of_b(b), curve.h[1:], rtol=1e-10)
    bb = np.linspace(1e-4, 4.0, 20001)
    h = rel.h_of_b(bb)
    slope = np.diff(bb) / np.diff(h)
    assert np.all(np.diff(h) > 0)
    assert np.all(slope >= MU0 * (1 - 1e-6))  # never less permeable than vacuum
    # saturated: the slope tends to mu0 above the last measured point
    assert slope[-1] == pytest.approx(MU0, rel=1e-6)


def test_reluctivity_derivative_matches_finite_difference():
    rel = reluctivity(load_bh_curve())
    b2 = np.array([0.013, 0.51, 1.03, 2.07, 2.93, 4.11, 6.0, 9.0])
    h = 1e-4 * b2
    fd = (rel(b2 + h)[0] - rel(b2 - h)[0]) / (2 * h)
    np.testing.assert_allclose(rel(b2)[1], fd, rtol=1e-4, atol=1e-3)


def test_energy_density_is_the_integral_of_h_db():
    rel = reluctivity(load_bh_curve())
    b = np.linspace(0.0, 2.8, 28001)
    h = rel.h_of_b(b)
    w_trap = np.concatenate([[0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * np.diff(b))])
    np.testing.assert_allclose(rel.energy_density(b * b)[::1000], w_trap[::1000], rtol=1e-5,
                               atol=1e-6)


@pytest.mark.parametrize(
    "b, h, match",
    [
        ((0.0, 0.5, 0.4, 1.0), (0.0, 10.0, 20.0, 30.0), "not monotone"),
        ((0.0, 0.5, 1.0, 1.5), (0.0, 10.0, 5.0, 30.0), "not monotone"),
        ((0.0, 1.0, 1.1, 1.2), (0.0, 100.0, 1e6, 2e6), "below mu0"),
        ((0.1, 1.0, 1.5), (1.0, 100.0, 1000.0), "first point"),
    ],
)
def test_bad_bh_curve_raises(b, h, match):
    with pytest.raises(ValueError, match=match):
        BHCurve("bad", b, h)


def test_non_positive_permeability_raises():
    with pytest.raises(ValueError, match="mu_r .* must be positive"):
        LinearMaterial("x", 0.0)
    with pytest.raises(ValueError, match="mu_r .* must be positive"):
        MagnetMaterial("x", 1.2, -1.05)
