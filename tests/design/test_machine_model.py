"""The general table load of the drivetrain model (ams.core.loads, ams.drivetrain.model):
the paper's Table 3 through the machine file, a table sampled from the four-bar's
kinematics against the four-bar model, and the energy balance of a simulated
trajectory (which a wrong sign of the J' omega^2 / 2 term breaks)."""

import dataclasses
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ams import ocp
from ams.core import loads as mech
from ams.core.params import default_setup
from ams.design import examples as mex
from ams.design import machine as mc
from ams.design import report as design_report
from ams.design import run as design_run
from ams.drivetrain import model as dt
from ams.drivetrain import sim
from ams.repro.reference import REFERENCE
from ams.results import fixed_spring
from ams.springs.kinds import SineSpring

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _table(columns: dict, harmonics: int) -> mech.TableLoad:
    return mech.TableLoad(tuple(columns["inertia"]), tuple(columns["torque"]),
                          tuple(columns["damping"]), harmonics)


def test_fourier_fit_exact_on_a_trigonometric_polynomial():
    th = mech.grid(64)
    y = 1.0 + 0.3 * np.cos(2 * th) - 0.2 * np.sin(5 * th)
    table = mech.TableLoad(tuple(y), tuple(0 * y), tuple(0 * y), 8)
    x = np.linspace(-1, 8, 101)
    ev = mech.evaluate(table, x)
    assert np.allclose(ev.inertia, 1.0 + 0.3 * np.cos(2 * x) - 0.2 * np.sin(5 * x), atol=1e-12)
    assert np.allclose(ev.slope, -0.6 * np.sin(2 * x) - 1.0 * np.cos(5 * x), atol=1e-11)
    sym = ca.SX.sym("t")
    f = ca.Function("f", [sym], [mech.evaluate(table, sym).slope])
    assert abs(float(f(0.7)) - float(ev.slope[0] * 0 + mech.evaluate(table, 0.7).slope)) < 1e-12


@pytest.mark.results  # the report reads the FE unit design if it is committed
def test_table3_through_the_machine_file(tmp_path):
    """The paper's four-bar via examples/paper_fourbar.toml: the design run's report
    gives our Table 3 (no spring and sine spring at 600 RPM, theta_init = 3.3 rad; the
    committed values of data/scorecard_reference.json) to 1e-6, and the adaptive
    spring's RMS against the sine spring's as the adaptive-spring chapter states it."""
    m = mc.load_machine(EXAMPLES / "paper_fourbar.toml")
    (cfg,) = mc.configs(m, SineSpring())
    book = fixed_spring.main_config()
    assert m.setup == default_setup()
    assert cfg.n == book.n and dataclasses.replace(cfg, intervals=None) == book
    result, _ = design_run.run_design(m, root=tmp_path / "cache", progress=False)
    design_report.write_report(m, result, tmp_path)
    (p,) = json.loads((tmp_path / "design.json").read_text())["points"]
    ref = json.loads(REFERENCE.read_text())["rows"]
    ours = {"rms_no_spring": p["none_rms_Nm"], "rms_spring": p["sine_rms_Nm"],
            "max_no_spring": p["none_peak_Nm"], "max_spring": p["sine_peak_Nm"],
            "energy_no_spring": p["none_energy_J"], "energy_spring": p["sine_energy_J"],
            "amplitude": p["sine_amplitude_Nm"]}
    for key, value in ours.items():
        assert value == pytest.approx(ref[f"table3.{key}"], rel=1e-6), key
    gap = abs(100 * (p["adaptive_rms_Nm"] / p["sine_rms_Nm"] - 1))
    assert gap == pytest.approx(ref["adaptive.rms_vs_sine_600"], abs=1e-3)


def test_table_sampled_from_the_fourbar_gives_the_same_optimum():
    s = default_setup()
    table = _table(mex.fourbar_table(s, 256), 60)
    st = dataclasses.replace(s, table=table)
    cfg = ocp.OcpConfig(rpm=600, revolutions=2, intervals=500, starts=2)
    x = np.linspace(0, 7, 41)
    w = np.linspace(0, 60, 41)
    m1, q1 = dt.reduced_terms(x, w, np.array([3.0, 1.0]), cfg.drivetrain(), s)
    m2, q2 = dt.reduced_terms(x, w, np.array([3.0, 1.0]), cfg.drivetrain(), st)
    assert np.max(np.abs(m1 - m2)) < 1e-9 and np.max(np.abs(q1 - q2)) < 1e-7
    a, b = ocp.solve(cfg, s), ocp.solve(cfg, st)
    assert b.cost == pytest.approx(a.cost, rel=1e-4)
    assert b.rms == pytest.approx(a.rms, rel=1e-4)
    assert np.allclose(b.design, a.design, atol=1e-4 * np.abs(a.design).max())


def _press_setup():
    m = mc.load_machine(EXAMPLES / "press.toml")
    return m.setup


def _energy_residual(rhs: ca.Function, setup, config, design, ts=5e-4, steps=1200):
    """(work of motor + spring + load - dKE - dissipation) / work of the motor on an
    RK4-simulated trajectory of the press with a made-up motor torque."""
    t = np.arange(steps) * ts
    u = 6.0 + 4.0 * np.sin(3.0 * t)
    run = sim.simulate(rhs, (0.0, 0.5), ts, u[:, None], design, substeps=4,
                       compile=False)
    th, om = run.states[:, 0], run.states[:, 1]
    w_motor = float(np.sum(u * np.diff(th)))          # zero-order hold: exact
    spring = config.spring
    w_spring = float(spring.energy(th[0], design) - spring.energy(th[-1], design))
    fine = np.linspace(th[0], th[-1], 200001)
    t_load = mech.evaluate(setup.table, dt.linkage_angle(fine, config)).torque
    w_load = float(np.trapezoid(t_load, fine))
    loss = dt.dissipated_power(np.vstack([th, om]), config, setup)
    w_loss = float(np.trapezoid(loss, dx=ts))
    ke = dt.kinetic_energy(np.vstack([th, om]), design, config, setup)
    d_ke = float(ke[-1] - ke[0])
    return (w_motor + w_spring + w_load - d_ke - w_loss) / abs(w_motor)


def test_energy_balance_of_the_table_load():
    setup = _press_setup()
    config = dt.DrivetrainConfig(theta_init=0.4, spring=SineSpring(order=1))
    design = np.array([3.0, -2.0])
    rhs = dt.model_functions(config, setup).f_red
    residual = _energy_residual(rhs, setup, config, design)
    assert abs(residual) < 1e-5, residual


def test_energy_balance_detects_a_wrong_sign_of_the_inertia_slope_term():
    setup = _press_setup()
    config = dt.DrivetrainConfig(theta_init=0.4, spring=SineSpring(order=1))
    design = np.array([3.0, -2.0])
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 2)
    mass, q = dt.reduced_terms(x[0], x[1], p, config, setup)
    slope = mech.evaluate(setup.table, dt.linkage_angle(x[0], config)).slope
    wrong = q + config.direction * slope * x[1] ** 2   # -J'w^2/2 turned into +J'w^2/2
    rhs = ca.Function("wrong", [x, u, p], [ca.vertcat(x[1], (u + wrong) / mass)])
    residual = _energy_residual(rhs, setup, config, design)
    assert abs(residual) > 1e-2, residual
