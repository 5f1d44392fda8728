"""Materials of the FE solver: data files, B-H interpolation, bad input."""

import numpy as np
import pytest

from ams.fem.materials import (
    MATERIALS,
    MU0,
    BHCurve,
    LinearMaterial,
    MagnetMaterial,
    linear_iron,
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


def _femm_tables() -> dict[str, BHCurve]:
    """FEMM's two M-19 tables (47-point 'M-19 Steel', 33-point Metals Handbook 'M-19', whose
    last two segments have slope mu0 exactly) and 'M-19 Steel' at 0.1 T steps (24 points)."""
    m19 = load_bh_curve()
    return {"47": m19,
            "33": load_bh_curve(MATERIALS / "m19_metals_handbook_bh.csv", "M-19 (MH)"),
            "24": BHCurve("M-19 Steel, 0.1 T", m19.b[::2], m19.h[::2], m19.source)}


@pytest.mark.parametrize("key", ["47", "33", "24"])
def test_femm_tables_are_read_monotone_with_slope_at_least_mu0(key):
    curve = _femm_tables()[key]
    b = np.asarray(curve.b)
    assert np.any(np.isclose(np.diff(b) / np.diff(curve.h), MU0, rtol=1e-12)) == (key == "33")
    rel = reluctivity(curve)
    np.testing.assert_allclose(rel.h_of_b(b[1:]), curve.h[1:], rtol=1e-12)
    bb = np.linspace(1e-6, 1.3 * b[-1], 200001)
    h = rel.h_of_b(bb)
    assert np.all(np.diff(h) > 0)
    # never less permeable than vacuum, not even between the table's mu0 segments
    assert np.all(np.diff(bb) / np.diff(h) >= MU0 * (1 - 1e-9))
    # the mu0 tail above the last point, and exactly linear along the table's mu0 segments
    top = bb > b[-1]
    np.testing.assert_allclose(np.diff(h[top]), np.diff(bb[top]) / MU0, rtol=1e-9)
    if key == "33":
        seg = (bb > b[-3]) & (bb < b[-1])
        np.testing.assert_allclose(np.diff(h[seg]), np.diff(bb[seg]) / MU0, rtol=1e-6)


def test_concentric_spring_with_femm_tables_matches_the_exact_linear_limit():
    # three pole pairs of parallel magnets on thick back irons (no other test uses it): the
    # iron stays far below its knee, so any M-19 table must give the infinitely permeable
    # limit, which the exact per-harmonic solution gives for linear iron of mu_r = 1e5
    from ams.fem.exact import exact_solution, exact_torque
    from ams.fem.geometry import Part, SpringGeometry, pole_magnets
    from ams.fem.mesh import MeshSpec, build_mesh
    from ams.fem.solver import prepare
    from ams.fem.torque import torque_curve

    mag = MagnetMaterial("bonded", 0.7, 1.0)

    def geometry(iron):
        rot = pole_magnets(3, 0.8, 0.026, 0.030, 0.0, "parallel", mag)
        sta = pole_magnets(3, 0.8, 0.031, 0.035, 0.0, "parallel", mag)
        return SpringGeometry(Part(0.012, 0.030, rot, iron, 0.012, 0.026),
                              Part(0.031, 0.048, sta, iron, 0.035, 0.048))

    angles = np.deg2rad([21.0, 48.0])
    spec = MeshSpec(240, 0.5e-3, 0.1, 6)
    exact = exact_torque(exact_solution(geometry(linear_iron(1e5))), angles)
    tables = _femm_tables()
    t = {k: torque_curve(prepare(build_mesh(geometry(tables[k]), spec)), angles).torque
         for k in ("47", "33", "24")}
    for k in ("33", "24"):
        np.testing.assert_allclose(t[k], t["47"], rtol=5e-3)
    for k in ("47", "33", "24"):
        np.testing.assert_allclose(t[k], exact, rtol=5e-3)
