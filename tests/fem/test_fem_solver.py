"""Solver physics: assembly consistency, symmetry, harmonics, virtual work, Newton."""

import numpy as np
import pytest

from ams.fem import assemble
from ams.fem.fields import energy_density, stored_energy
from ams.fem.geometry import Part, SpringGeometry, reference_spring
from ams.fem.materials import MU0, MagnetMaterial, linear_iron, load_bh_curve, reluctivity
from ams.fem.mesh import MeshSpec, build_mesh
from ams.fem.solver import ConvergenceError, prepare, solve, to_dofs
from ams.fem.torque import arkkio, maxwell, scale_to_length, torque_curve

SPEC = MeshSpec(180, 1e-3, 0.1, 4)
CURVE = np.deg2rad(np.arange(0.0, 180.0, 2.0))  # one period of a 2-pole-pair spring


def _harmonics(torque):
    """Amplitudes of the mechanical orders 0, 2, 4, ... of a curve sampled on [0, pi)."""
    return np.abs(np.fft.rfft(torque)) * 2 / torque.size


def test_assembly_reproduces_linear_fields_and_constants():
    # patch test: with uniform reluctivity a linear A has no residual at interior nodes
    mesh = build_mesh(SpringGeometry(Part(0.01, 0.03), Part(0.031, 0.05)), SPEC)
    area, grad = assemble.gradients(mesh.xy, mesh.tri)
    ke = assemble.local_stiffness(area, grad)
    n = mesh.n_nodes
    k = assemble.pattern(mesh.tri, n).matrix(ke)
    assert abs(k - k.T).max() < 1e-12 * abs(k).max()
    interior = np.setdiff1d(np.arange(n), mesh.dirichlet_nodes())
    for a in (np.ones(n), mesh.xy[:, 0], 3 * mesh.xy[:, 1] - mesh.xy[:, 0]):
        assert np.max(np.abs((k @ a)[interior])) < 1e-9 * np.max(np.abs(k).sum(1))
    # energy of a uniform field B = (0, -1) T per unit reluctivity: area / 2 ... exactly
    a = mesh.xy[:, 0]
    assert 0.5 * a @ (k @ a) == pytest.approx(0.5 * area.sum(), rel=1e-12)


def test_torque_is_periodic_with_period_pi_and_odd_under_half_period():
    th = np.deg2rad([10.0, 34.0, 62.0])
    geom = reference_spring(linear_iron(800.0), magnet=MagnetMaterial("m", 1.3, 1.05))
    model = prepare(build_mesh(geom, SPEC))
    t = torque_curve(model, th).torque
    np.testing.assert_allclose(torque_curve(model, th + np.pi).torque, t, rtol=1e-9)
    # a half period (one pole pitch) flips the rotor's poles: the magnet-magnet torque
    # changes sign; the reluctance part (magnets vs air between them, order 4) does not
    t_half = torque_curve(model, th + np.pi / 2).torque
    assert np.max(np.abs(t_half + t)) > 1e-3 * np.max(np.abs(t))
    geom1 = reference_spring(linear_iron(800.0), magnet=MagnetMaterial("m", 1.3, 1.0))
    model1 = prepare(build_mesh(geom1, SPEC))
    t1 = torque_curve(model1, th).torque
    np.testing.assert_allclose(torque_curve(model1, th + np.pi / 2).torque, -t1, rtol=1e-9)


def test_pole_arc_two_thirds_suppresses_sixth_and_mu_r_makes_a_small_fourth():
    def orders(arc, mu_r, iron=None):
        geom = reference_spring(iron, pole_arc=arc, magnet=MagnetMaterial("m", 1.3, mu_r))
        h = _harmonics(torque_curve(prepare(build_mesh(geom, SPEC)), CURVE).torque)
        return h[1], h[2] / h[1], h[3] / h[1]  # T2, T4/T2, T6/T2

    _, four, six = orders(2 / 3, 1.0)
    _, _, six_08 = orders(0.8, 1.0)
    assert six < 1e-6 and six_08 > 0.1  # sin(3 * arc * pi/2) = 0 at arc = 2/3
    assert four < 1e-6  # linear, uniform permeability: only orders 2, 6, 10, ...
    _, four_105, six_105 = orders(2 / 3, 1.05, linear_iron(1000.0))
    assert 1e-3 < four_105 < 0.05  # permeance of the magnets vs air between them
    assert six_105 < 1e-3


def test_sunk_magnets_give_the_papers_fourth_order():
    # Sec. 4.2: magnets sunk into the back iron add a 2 Npp (4th) harmonic, from the
    # always-attractive forces between magnets and iron
    def ratio(sunk):
        geom = reference_spring(load_bh_curve(), sunk=sunk)
        h = _harmonics(torque_curve(prepare(build_mesh(geom, SPEC)), CURVE[::2]).torque)
        return h[2] / h[1]

    flush, sunk = ratio(False), ratio(True)
    assert flush < 0.03 and sunk > 0.1 and sunk > 5 * flush


def test_torque_does_not_depend_on_integration_radius():
    geom = reference_spring(linear_iron(1000.0), magnet=MagnetMaterial("m", 1.3, 1.05))
    model = prepare(build_mesh(geom, MeshSpec(180, 0.5e-3, 0.1, 6)))
    sol = solve(model, np.deg2rad(24.0))
    t = arkkio(model, sol)
    per_layer = [arkkio(model, sol, [ell]) for ell in model.mesh.gap_layers()]
    assert np.ptp(per_layer) < 0.01 * abs(t)
    gap = model.mesh.radii[model.mesh.gap_rings[0]:model.mesh.gap_rings[1] + 1]
    circles = [maxwell(model, sol, r) for r in 0.5 * (gap[1:] + gap[:-1])]
    assert np.max(np.abs(np.asarray(circles) - t)) < 0.015 * abs(t)
    with pytest.raises(ValueError, match="inside an air-gap layer"):
        maxwell(model, sol, 0.02)
    with pytest.raises(ValueError, match="air-gap layers"):
        arkkio(model, sol, [0])


def test_torque_is_minus_the_derivative_of_stored_energy():
    geom = reference_spring(load_bh_curve(), magnet=MagnetMaterial("m", 1.3, 1.05))
    model = prepare(build_mesh(geom, MeshSpec(360, 1e-3, 0.1, 4)))
    d = model.mesh.cell_angle
    for th in np.deg2rad([20.0, 45.0]):
        w = [stored_energy(model, solve(model, th + s * d, tol=1e-10)) for s in (-1, 1)]
        t = arkkio(model, solve(model, th, tol=1e-10))
        assert -(w[1] - w[0]) / (2 * d) == pytest.approx(t, rel=0.02)


def test_stored_energy_of_linear_media_obeys_the_equilibrium_identity():
    # with K a = f:  sum area nu |B - Br|^2 / 2 = sum area nu |Br|^2 / 2 - f.a / 2
    geom = reference_spring(linear_iron(1000.0), magnet=MagnetMaterial("m", 1.3, 1.05))
    model = prepare(build_mesh(geom, SPEC))
    sol = solve(model, np.deg2rad(14.0))
    w = energy_density(model, sol)
    assert np.all(w >= 0)
    remanent = 0.5 * np.sum(model.area * model.nu * np.sum(model.br**2, axis=1))
    fa = model.f @ to_dofs(model, sol.a)
    assert stored_energy(model, sol) == pytest.approx(remanent - 0.5 * fa, rel=1e-9)


def test_weak_magnets_see_the_initial_permeability_of_m19():
    weak = MagnetMaterial("weak", 0.01, 1.05)
    rel = reluctivity(load_bh_curve())
    mu_i = 1.0 / (MU0 * rel(np.zeros(1))[0][0])
    th = np.deg2rad([16.0, 40.0])
    t_nl = torque_curve(prepare(build_mesh(reference_spring(load_bh_curve(), magnet=weak),
                                           SPEC)), th).torque
    t_lin = torque_curve(prepare(build_mesh(reference_spring(linear_iron(mu_i), magnet=weak),
                                            SPEC)), th).torque
    np.testing.assert_allclose(t_nl, t_lin, rtol=2e-3)


def test_newton_converges_and_warm_start_agrees():
    model = prepare(build_mesh(reference_spring(load_bh_curve()), SPEC))
    th = np.deg2rad(30.0)
    cold = solve(model, th, tol=1e-10)
    res = np.asarray(cold.residuals)
    assert res[-1] < 1e-10 and np.all(np.diff(res) < 0)
    assert cold.iterations <= 15 and cold.factorisations < cold.iterations  # chord steps
    warm = solve(model, th, a0=solve(model, th + np.deg2rad(2.0)).a, tol=1e-10)
    assert warm.iterations < cold.iterations
    assert arkkio(model, warm) == pytest.approx(arkkio(model, cold), rel=1e-8)


def test_newton_failure_raises_with_residual_history():
    model = prepare(build_mesh(reference_spring(load_bh_curve()), SPEC))
    with pytest.raises(ConvergenceError, match="did not converge") as info:
        solve(model, 0.0, tol=1e-14, max_iter=2)
    assert len(info.value.residuals) == 3 and info.value.residuals[-1] > 1e-14


def test_scale_to_length():
    assert scale_to_length(400.0, 0.025) == pytest.approx(10.0)
    with pytest.raises(ValueError, match="axial length"):
        scale_to_length(1.0, 0.0)


def test_unrepresentable_angle_raises_before_any_solve():
    model = prepare(build_mesh(reference_spring(), SPEC))
    with pytest.raises(ValueError, match="not a multiple"):
        torque_curve(model, np.deg2rad([0.0, 1.0]))
