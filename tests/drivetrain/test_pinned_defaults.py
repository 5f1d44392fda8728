"""The drivetrain's default initial crank angle is the paper's theta_init (Sec. 3.3,
3.3 rad): it sets the linkage angle at t = 0, hence the load inertia the motor sees then;
and the model's CasADi functions, built once and shared, cannot be changed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.drivetrain import model
from ams.ocp import OcpConfig
from ams.repro.scorecard import paper_value
from ams.springs.kinds import NoSpring

THETA_INIT = paper_value("ocp.theta_init")  # Sec. 3.3: "initial linkage angle 3.3 rad"


def test_default_theta_init_is_the_papers():
    assert model.DrivetrainConfig().theta_init == THETA_INIT
    assert OcpConfig().theta_init == THETA_INIT
    assert OcpConfig().drivetrain().theta_init == THETA_INIT
    assert model.linkage_angle(0.0, model.DrivetrainConfig()) == THETA_INIT


def test_the_default_sets_the_inertia_at_the_start():
    p = np.zeros(0)  # no spring: no design
    default = model.DrivetrainConfig(spring=NoSpring())
    papers = model.DrivetrainConfig(theta_init=THETA_INIT, spring=NoSpring())
    other = model.DrivetrainConfig(theta_init=2 * THETA_INIT, spring=NoSpring())
    mass = [float(model.reduced_terms(0.0, 0.0, p, c)[0]) for c in (default, papers, other)]
    assert mass[0] == mass[1]
    assert mass[2] != pytest.approx(mass[1], rel=1e-3)  # the angle matters


def test_the_shared_model_functions_are_frozen():
    config = model.DrivetrainConfig(spring=NoSpring())
    fn = model.model_functions(config)
    assert model.model_functions(model.DrivetrainConfig(spring=NoSpring())) is fn  # shared
    with pytest.raises(dataclasses.FrozenInstanceError):
        fn.f_red = fn.f_ode
