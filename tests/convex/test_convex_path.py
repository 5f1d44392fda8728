"""Level 2 (the path-coordinate relaxation): the bound holds against the same-grid
IPOPT optimum on every instance, is exact where the relaxation changes nothing,
converges under grid refinement, and tightening keeps it valid."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.convex import feasible_sets as fsets
from ams.convex import path
from ams.convex import periodic as po
from ams.convex.periodic_nlp import path_terms
from ams.core.params import default_setup
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring

SETUP = default_setup()
J_SINE = 1.5e-5
#: the dual objective is a bound up to the solver's tolerance (relative 1e-8)
SOLVER_TOL = 1e-8
K = 200

INSTANCES = {
    "sine 600": po.PeriodicConfig(points=K, spring_inertia=J_SINE),
    "sine 400": po.PeriodicConfig(rpm=400.0, points=K, spring_inertia=J_SINE),
    "sine 600, theta_init 1.0": po.PeriodicConfig(points=K, spring_inertia=J_SINE,
                                                  theta_init=1.0),
    "none 600": po.PeriodicConfig(points=K, spring=NoSpring()),
    "adaptive 600": po.PeriodicConfig(points=K, spring=AdaptiveSpring(2, 5.0)),
    "prototype 600": po.PeriodicConfig(points=K, spring=PrototypeSpring()),
}


def no_damping():
    return dataclasses.replace(
        SETUP, load=dataclasses.replace(SETUP.load, damping=0.0),
        linkage=dataclasses.replace(SETUP.linkage, crank_damping=0.0))


@pytest.mark.parametrize("name", list(INSTANCES))
def test_bound_holds_against_same_grid_ipopt(name: str) -> None:
    cfg = INSTANCES[name]
    ipopt = po.solve_grid(cfg)
    b = path.solve_bound(cfg, fsets.spring_set(cfg.spring, cfg.amplitude_max))
    assert b.status == "Solved"
    assert b.bound <= ipopt.cost * (1 + SOLVER_TOL)
    assert abs(b.primal - b.bound) <= 1e-6 * abs(b.bound)


def test_relaxation_is_exact_without_damping_and_spring() -> None:
    s = no_damping()
    cfg = INSTANCES["none 600"]
    ipopt = po.solve_grid(cfg, s)
    b = path.solve_bound(cfg, fsets.spring_set(cfg.spring), setup=s)
    assert abs(ipopt.cost - b.bound) <= 1e-6 * ipopt.cost
    # and the relaxed speed is the true one: nu = sqrt(beta_bar)
    bbar = 0.5 * (b.beta + np.roll(b.beta, -1))
    np.testing.assert_allclose(b.nu, np.sqrt(bbar), rtol=1e-4)


def test_damping_makes_it_a_relaxation_and_the_free_surrogate_looser() -> None:
    cfg = INSTANCES["sine 600"]
    sset = fsets.spring_set(cfg.spring)
    ipopt = po.solve_grid(cfg)
    shared = path.solve_bound(cfg, sset)
    free = path.solve_bound(cfg, sset, surrogate="free")
    assert free.bound < shared.bound <= ipopt.cost * (1 + SOLVER_TOL)
    assert (ipopt.cost - free.bound) > 5 * (ipopt.cost - shared.bound)


def test_grid_refinement_converges() -> None:
    bounds = []
    for k in (100, 200, 400):
        cfg = dataclasses.replace(INSTANCES["sine 600"], points=k)
        bounds.append(path.solve_bound(cfg, fsets.spring_set(cfg.spring)).bound)
    d1, d2 = abs(bounds[1] - bounds[0]), abs(bounds[2] - bounds[1])
    assert d2 < 0.5 * d1


def test_time_domain_and_grid_problems_agree() -> None:
    """Two discretisations of the same periodic cycle: the costs differ by the
    discretisation error only (well under 1 %)."""
    cfg = dataclasses.replace(INSTANCES["sine 600"], points=400)
    grid, time_domain = po.solve_grid(cfg), po.solve_time_domain(cfg)
    assert abs(grid.cost - time_domain.cost) <= 1e-2 * grid.cost
    assert abs(grid.time[-1] - cfg.cycle_time) <= 1e-9
    assert np.all(grid.omega <= cfg.speed_band()[1] * (1 + 1e-9))


def test_bound_tightening_is_valid_and_tighter() -> None:
    cfg = dataclasses.replace(INSTANCES["sine 600"], points=40)
    sset = fsets.spring_set(cfg.spring)
    ipopt = po.solve_grid(cfg)
    plain = path.solve_bound(cfg, sset)
    lo, hi = path.tighten(cfg, sset, ipopt.cost, margin=1e-3)
    tight = path.solve_bound(cfg, sset, beta_lo=lo, beta_hi=hi)
    assert plain.bound <= tight.bound * (1 + SOLVER_TOL)
    assert tight.bound <= ipopt.cost * (1 + SOLVER_TOL)
    b = ipopt.omega[:-1] ** 2 / cfg.mean_speed ** 2
    assert np.all(b >= lo - 1e-6) and np.all(b <= hi + 1e-6)
    with pytest.raises(ValueError, match="feasible_cost"):
        path.tighten(cfg, sset, -1.0)


def test_bad_inputs_raise() -> None:
    with pytest.raises(ValueError, match="spring_inertia"):
        po.PeriodicConfig()
    with pytest.raises(ValueError, match="points"):
        po.PeriodicConfig(points=3, spring=NoSpring())
    cfg = po.PeriodicConfig(points=50, spring=NoSpring())
    with pytest.raises(ValueError, match="surrogate"):
        path.solve_bound(cfg, fsets.spring_set(NoSpring()), "loose")
    with pytest.raises(TypeError, match="config"):
        path.solve_bound(10, fsets.spring_set(NoSpring()))
    with pytest.raises(ValueError, match="beta_lo"):
        path.solve_bound(cfg, fsets.spring_set(NoSpring()), beta_lo=np.ones(3))


def test_path_terms_are_the_reduced_model() -> None:
    """M, M' and C of the path form give the drivetrain's reduced model: mass and
    ``Q = -C omega - M'/2 omega^2`` without spring, and M' is dM/dtheta."""
    from ams.drivetrain import model as dt

    th = np.linspace(0.0, 2 * np.pi, 37)
    w = np.linspace(50.0, 70.0, 37)
    for theta_init, direction in ((3.3, 1), (1.0, -1)):
        conf = dt.DrivetrainConfig(theta_init=theta_init, direction=direction,
                                   spring=NoSpring())
        mass_ref, q_ref = dt.reduced_terms(th, w, np.zeros(2), conf, SETUP)
        mass, dmass, damp = path_terms(th, theta_init, 0.0, 1, direction, SETUP)
        np.testing.assert_allclose(mass, mass_ref, rtol=1e-12)
        np.testing.assert_allclose(-damp * w - 0.5 * dmass * w * w, q_ref, rtol=1e-10, atol=1e-12)
        h = 1e-6
        fd = (path_terms(th + h, theta_init, 0.0, 1, direction, SETUP)[0]
              - path_terms(th - h, theta_init, 0.0, 1, direction, SETUP)[0]) / (2 * h)
        np.testing.assert_allclose(dmass, fd, rtol=1e-5, atol=1e-9)
