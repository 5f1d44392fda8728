"""FE torque against the exact per-harmonic solution (issue 3 verification targets)."""

import numpy as np
import pytest

from ams.fem.exact import (
    annuli,
    exact_flux_density,
    exact_solution,
    exact_torque,
    potential_coefficients,
)
from ams.fem.fields import element_field
from ams.fem.geometry import (
    Magnet,
    Part,
    SpringGeometry,
    halbach_magnets,
    pole_magnets,
    reference_spring,
)
from ams.fem.materials import MagnetMaterial, linear_iron, load_bh_curve
from ams.fem.mesh import MeshSpec, build_mesh
from ams.fem.solver import prepare, solve
from ams.fem.torque import torque_curve

MODERATE = MeshSpec(180, 0.5e-3, 0.1, 6)
AIRLIKE = MagnetMaterial("NdFeB, mu_r = 1", 1.30, 1.0)
ANGLES = np.deg2rad(np.arange(0.0, 181.0, 4.0))


def _compare(geom, spec=MODERATE, angles=ANGLES):
    te = exact_torque(exact_solution(geom), angles)
    tc = torque_curve(prepare(build_mesh(geom, spec)), angles)
    amp = np.max(np.abs(te))
    return tc, te, amp


@pytest.mark.parametrize("iron", [None, linear_iron(1000.0)], ids=["ironless", "linear iron"])
def test_fe_torque_matches_exact_on_moderate_mesh(iron):
    tc, te, amp = _compare(reference_spring(iron, magnet=AIRLIKE))
    assert abs(np.max(np.abs(tc.torque)) / amp - 1) < 0.005  # amplitude within 0.5 %
    assert np.max(np.abs(tc.torque - te)) < 0.01 * amp  # pointwise within 1 % of amplitude
    assert np.max(np.abs(tc.maxwell - te)) < 0.02 * amp  # Maxwell stress: coarser check


def test_exact_torque_is_independent_of_radius_and_harmonic_count():
    geom = reference_spring(linear_iron(1000.0), magnet=AIRLIKE)
    ex = exact_solution(geom)
    t = [exact_torque(ex, ANGLES, r) for r in (0.03001, 0.0305, 0.03099)]
    np.testing.assert_allclose(t[0], t[1], rtol=1e-9, atol=1e-9 * np.max(np.abs(t[1])))
    np.testing.assert_allclose(t[2], t[1], rtol=1e-9, atol=1e-9 * np.max(np.abs(t[1])))
    t300 = exact_torque(exact_solution(geom, 300), ANGLES)
    np.testing.assert_allclose(t300, t[1], atol=1e-6 * np.max(np.abs(t[1])))


def test_exact_potential_satisfies_interface_conditions():
    geom = reference_spring(linear_iron(500.0), magnet=MagnetMaterial("m", 1.3, 1.05),
                            pole_arc=1.0)
    ex = exact_solution(geom)
    ann = annuli(geom)
    for j, r in enumerate(ann.radii[1:-1], start=1):
        a_in, da_in = potential_coefficients(ex.stator, r * (1 - 1e-12))
        a_out, da_out = potential_coefficients(ex.stator, r * (1 + 1e-12))
        np.testing.assert_allclose(a_in, a_out, atol=1e-9 * np.max(np.abs(a_in)))
        # H_theta = -nu (A' + b_theta) is continuous
        nu_in, nu_out = 1 / ann.mu_r[j - 1], 1 / ann.mu_r[j]
        h_in = nu_in * (da_in + ex.stator.bt[:, j - 1])
        h_out = nu_out * (da_out + ex.stator.bt[:, j])
        np.testing.assert_allclose(h_in, h_out, atol=1e-8 * np.max(np.abs(h_in)))
    a0, _ = potential_coefficients(ex.stator, ann.radii[0])
    assert np.max(np.abs(a0)) < 1e-12  # A = 0 on the boundary


def test_fe_flux_density_in_gap_matches_exact():
    geom = reference_spring(linear_iron(1000.0), magnet=AIRLIKE)
    angle = np.deg2rad(20.0)
    model = prepare(build_mesh(geom, MeshSpec(360, 0.5e-3, 0.1, 6)))
    f = element_field(model, solve(model, angle))
    r = np.hypot(f.x, f.y)
    band = (r > 0.0303) & (r < 0.0307)
    th = np.arctan2(f.y[band], f.x[band])
    br, bt = exact_flux_density(exact_solution(geom), angle, np.round(r[band], 12), th)
    scale = np.max(np.abs(br))
    assert scale > 0.3  # a real field: several tenths of a tesla in the gap
    assert np.sqrt(np.mean((f.br[band] - br) ** 2)) < 0.02 * scale
    assert np.sqrt(np.mean((f.bt[band] - bt) ** 2)) < 0.02 * scale


@pytest.mark.parametrize("case", ["parallel", "halbach", "ideal halbach", "diametric"])
def test_other_magnetisation_patterns_match_exact(case):
    m105 = MagnetMaterial("m", 1.3, 1.05)
    angles = np.deg2rad(np.arange(0.0, 91.0, 6.0))
    if case == "diametric":  # a one-piece ring magnetised across: pure k = 1 (A ~ r ln r)
        ring = Magnet(0.0, 2 * np.pi, 0.022, 0.030, 0.0, "parallel", 0.0, m105)
        geom = SpringGeometry(
            Part(0.010, 0.030, (ring,), linear_iron(), 0.010, 0.022),
            Part(0.031, 0.050, pole_magnets(1, 0.6, 0.031, 0.037, 0.0, "radial", AIRLIKE),
                 linear_iron(), 0.037, 0.050))
        angles = np.deg2rad(np.arange(0.0, 361.0, 24.0))
    elif case == "ideal halbach":  # magnetisation angle (1 - p) theta, continuous in a ring
        ring = Magnet(0.0, 2 * np.pi, 0.024, 0.030, 0.0, "halbach", -1.0, m105)
        geom = SpringGeometry(
            Part(0.010, 0.030, (ring,)),
            Part(0.031, 0.050, pole_magnets(2, 0.7, 0.031, 0.037, 0.0, "radial", AIRLIKE),
                 linear_iron(), 0.037, 0.050))
    elif case == "parallel":
        geom = SpringGeometry(
            Part(0.010, 0.030, pole_magnets(2, 2 / 3, 0.024, 0.030, 0.0, "parallel", AIRLIKE),
                 linear_iron(), 0.010, 0.024),
            Part(0.031, 0.050, pole_magnets(2, 0.8, 0.031, 0.037, 0.1, "parallel", AIRLIKE),
                 linear_iron(), 0.037, 0.050))
    else:
        geom = SpringGeometry(
            Part(0.010, 0.030, halbach_magnets(2, 3, 0.024, 0.030, True, 0.0, m105)),
            Part(0.031, 0.050, pole_magnets(2, 1.0, 0.031, 0.037, 0.0, "radial", m105),
                 linear_iron(), 0.037, 0.050))
    tc, te, amp = _compare(geom, MeshSpec(360, 0.5e-3, 0.1, 6), angles)
    assert np.max(np.abs(tc.torque - te)) < 0.01 * amp


def test_exact_solution_refuses_what_it_cannot_solve():
    with pytest.raises(ValueError, match="B-H curve"):
        exact_solution(reference_spring(load_bh_curve()))
    with pytest.raises(ValueError, match="mixes magnets"):
        exact_solution(reference_spring(None, magnet=MagnetMaterial("m", 1.3, 1.05)))


def test_off_grid_magnet_edges_converge_at_second_order():
    # pole arc 0.7: the edges (+-31.5 deg about each centre) are not on the 2-degree grid;
    # the mesh moves nodes onto them, so the error still vanishes as h^2
    geom = reference_spring(linear_iron(1000.0), pole_arc=0.7, magnet=AIRLIKE)
    angles = np.deg2rad(np.arange(0.0, 91.0, 8.0))
    err = []
    for spec in (MODERATE, MODERATE.refined(2)):
        tc, te, amp = _compare(geom, spec, angles)
        err.append(np.max(np.abs(tc.torque - te)) / amp)
    assert err[0] < 0.01
    assert np.log2(err[0] / err[1]) > 1.5
