"""The field solver on small problems: weakly permeable linear iron against the exact
solution, and Newton's residual history of a warm start on saturating M-19."""

import numpy as np
import pytest

from ams.fem.exact import exact_solution, exact_torque
from ams.fem.geometry import reference_spring
from ams.fem.materials import MagnetMaterial, linear_iron, load_bh_curve
from ams.fem.mesh import MeshSpec, build_mesh
from ams.fem.solver import prepare, solve
from ams.fem.torque import torque_curve

AIRLIKE = MagnetMaterial("NdFeB, mu_r = 1", 1.3, 1.0)
COARSE = MeshSpec(72, 1e-3, 0.2, 4)


@pytest.mark.parametrize("mu_r", [3.0, 10.0])
def test_weakly_permeable_linear_iron_matches_the_exact_torque(mu_r):
    # with mu_r of a few the iron's permeability sets the torque (mu_r 3 -> 1.5 takes a
    # third off it); a coarse mesh is within 1 % of the exact per-harmonic solution
    geom = reference_spring(linear_iron(mu_r), magnet=AIRLIKE)
    angles = np.deg2rad([20.0, 40.0])
    exact = exact_torque(exact_solution(geom), angles)
    fe = torque_curve(prepare(build_mesh(geom, COARSE)), angles).torque
    assert np.max(np.abs(fe - exact)) < 0.015 * np.max(np.abs(exact))


@pytest.mark.parametrize("br", [1.0, 1.3])
def test_a_warm_started_newton_never_accepts_a_step_that_raises_the_residual(br):
    # sunk magnets on M-19, warm-started from the solution 9 cells (45 degrees) away: the
    # kept (chord) factorisation fails on the second step; the solver refactorises and
    # retries instead of accepting the rise
    geom = reference_spring(load_bh_curve(), magnet=MagnetMaterial("m", br, 1.05), sunk=True)
    model = prepare(build_mesh(geom, MeshSpec(72, 2e-3, 0.5, 3)))
    start = solve(model, 0.0)
    sol = solve(model, 9 * model.mesh.cell_angle, a0=start.a)
    history = np.asarray(sol.residuals)
    assert history[0] > 10.0 and history[-1] < 1e-6  # a real warm start, converged
    assert np.all(np.diff(history) < 0)
    assert sol.iterations > history.size - 1  # the retry took a pass of its own
