"""Co-design OCP: small problems solved here (2 revolutions), the full-size results
read from the cache; every optimal control is re-simulated with scipy."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import ocp
from ams.core import metrics
from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.ocp import (
    OcpConfig,
    OcpSolveError,
    Resimulation,
    SpeedBounds,
    diagnose,
    guess,
    resimulate,
    transcription,
)
from ams.ocp import bounds as ocp_bounds
from ams.ocp import solver as ocp_solver
from ams.results import fixed_spring
from ams.springs import fourier
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring

SETUP = default_setup()
SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


@pytest.fixture(scope="module")
def small_pair() -> tuple[ocp.OcpResult, ocp.OcpResult]:
    return (ocp.solve(dataclasses.replace(SMALL, spring=NoSpring())),
            ocp.solve(SMALL))


def _check_constraints(r: ocp.OcpResult, tol: float = 1e-6) -> None:
    cfg = ocp.config_from_dict(r.config)
    assert r.torque.size == cfg.n and r.omega.size == cfg.n + 1
    assert np.all(r.omega >= r.omega_lb - tol) and np.all(r.omega <= r.omega_ub + tol)
    assert np.max(np.abs(r.torque)) <= cfg.torque_limit + tol
    assert r.theta[0] == 0.0 and r.omega[0] == 0.0
    assert abs(r.theta[-1] - 2 * np.pi * cfg.revolutions) < tol
    # the trapezoid step holds along the solution
    p, dconf = r.design, cfg.drivetrain()
    x = np.vstack([r.theta, r.omega])
    f0 = drivetrain.reduced_rhs(x[:, :-1], r.torque, p, dconf, SETUP)
    f1 = drivetrain.reduced_rhs(x[:, 1:], r.torque, p, dconf, SETUP)
    defect = np.diff(x, axis=1) - cfg.sample_time / 2 * (f0 + f1)
    assert np.max(np.abs(defect)) < 1e-7


def _check_resimulation(r: ocp.OcpResult, sim: Resimulation) -> None:
    mean_speed = ocp.config_from_dict(r.config).mean_speed
    assert sim.torque_defect < 0.005  # < 0.5 % of the RMS torque
    assert sim.max_bound_violation < 0.005 * mean_speed
    assert sim.max_speed_deviation < 0.01
    assert sim.energy_balance_error < 1e-8


def test_small_ocp_constraints_and_resimulation(small_pair) -> None:
    for r in small_pair:
        assert r.status == "Solve_Succeeded"
        _check_constraints(r)
        _check_resimulation(r, resimulate(r))


def test_codesign_never_worse_than_no_spring(small_pair) -> None:
    """No spring (A = 0) is a feasible design of the co-design problem, so the
    co-design optimum must cost no more; the spring must do work."""
    none, spring = small_pair
    assert spring.cost <= none.cost * (1 + 1e-6)
    assert spring.amplitude > 1.0
    assert np.ptp(spring.spring_torque) > 2.0
    assert np.all(none.spring_torque == 0.0) and none.spring_inertia == 0.0


def test_multistart_reports_every_start(small_pair) -> None:
    _, spring = small_pair
    assert len(spring.starts) == SMALL.starts
    for s in spring.starts:
        assert {"design0", "status", "success"} <= set(s)
    assert spring.cost == min(s["cost"] for s in spring.starts if s["success"])


def test_mechanical_energy_equals_dissipation(small_pair) -> None:
    """Over a rest-to-rest cycle the motor's mechanical work is the viscous loss plus
    the spring's net energy change (Eq. 9, first term)."""
    for r in small_pair:
        cfg = ocp.config_from_dict(r.config)
        dconf = cfg.drivetrain()
        work = metrics.energy(r.torque, r.omega, cfg.sample_time, 1.0, 1.0, "mean").mechanical
        power = drivetrain.dissipated_power(np.vstack([r.theta, r.omega]), dconf, SETUP)
        loss = np.sum(0.5 * (power[:-1] + power[1:])) * cfg.sample_time
        du = (dconf.spring.energy(r.theta[-1], r.design)
              - dconf.spring.energy(r.theta[0], r.design))
        assert abs(work - loss - du) < 2e-3 * abs(work)


def test_fixed_design_through_bounds_and_warm_start(small_pair) -> None:
    _, spring = small_pair
    fixed = dataclasses.replace(SMALL, design=(10.0, 0.2))
    r = ocp.solve(fixed)
    np.testing.assert_allclose(r.design, [10.0, 0.2])
    assert len(r.starts) == 1
    warm = ocp.solve(SMALL, warm_start=spring)
    assert abs(warm.cost - spring.cost) < 1e-6 * spring.cost
    assert warm.iterations < min(s["iterations"] for s in spring.starts)


def test_solver_is_built_once_per_structure() -> None:
    a = ocp_solver.solver_for(SMALL)
    b = ocp_solver.solver_for(dataclasses.replace(SMALL, spring=NoSpring(), theta_init=1.0,
                                           alpha=0.0, design=None))
    assert a is b
    # speed bounds in crank angle are extra constraint rows: another structure, one
    # solver for both lower-bound readings
    zero = ocp_solver.solver_for(dataclasses.replace(SMALL, bounds=SpeedBounds(basis="angle")))
    tube = ocp_solver.solver_for(dataclasses.replace(SMALL, bounds=SpeedBounds("period", "tube",
                                                                       basis="angle")))
    assert zero is tube and zero is not a
    with pytest.raises(ValueError, match="does not match"):
        a.solve(dataclasses.replace(SMALL, bounds=SpeedBounds(basis="angle")),
                guess.inverse_dynamics_guess(SMALL, np.zeros(2)))
    other = dataclasses.replace(SMALL, spring=PrototypeSpring())
    with pytest.raises(ValueError, match="does not match"):
        a.solve(other, guess.inverse_dynamics_guess(other, np.zeros(2)))


@pytest.mark.parametrize("spec", [AdaptiveSpring(2, unit_amplitude=10.0),
                                  PrototypeSpring()])
def test_two_unit_springs(spec, small_pair) -> None:
    """The two-unit springs (Eq. 4, Eq. 13) hold the constraints, stay within their
    reachable amplitude, carry Table 1's rotor inertia and, being able to cancel to
    nearly nothing, lower the cost of the no-spring optimum by a clear margin."""
    none, _ = small_pair
    r = ocp.solve(dataclasses.replace(SMALL, spring=spec))
    _check_constraints(r)
    unit = spec.unit_amplitude if spec.name == "adaptive" else 8.8
    assert 0.0 <= r.amplitude <= 2 * unit + 1e-9
    assert r.spring_inertia == SETUP.spring.prototype_rotor_inertia
    assert r.cost < 0.8 * none.cost
    assert r.rms < none.rms
    # the reported resultant is the spring's own main order
    theta = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    fit = fourier.decompose(theta, spec.torque(theta, r.design), max_order=4)
    main = list(fit.orders).index(spec.main_order)
    assert abs(fit.amplitudes[main] - r.amplitude) < 1e-9 * max(1.0, r.amplitude)


def test_binding_torque_limit(small_pair) -> None:
    """With the torque limit (Eq. 8c) at 90 % of the unconstrained optimum's peak the
    bound must bind: the peak sits exactly on the limit, on both signs where the
    free optimum used both, and the cost rises."""
    none, _ = small_pair
    limit = 0.9 * none.peak
    r = ocp.solve(dataclasses.replace(SMALL, spring=NoSpring(), torque_limit=limit))
    _check_constraints(r)
    assert abs(r.peak - limit) < 1e-6 * limit
    for sign in (1, -1):
        if np.max(sign * none.torque) > limit:
            assert np.max(sign * r.torque) > limit * (1 - 1e-6)
    assert r.cost > none.cost * (1 + 1e-6)


def test_infeasible_torque_limit_is_found_before_solving() -> None:
    """A torque limit that cannot bring the drivetrain up to speed within the ramp is
    refused at once, naming the limit, without running IPOPT."""
    import time

    t0 = time.perf_counter()
    with pytest.raises(ocp.OcpInfeasibleError, match="torque_limit") as info:
        ocp.solve(dataclasses.replace(SMALL, torque_limit=0.5, spring=NoSpring()))
    assert time.perf_counter() - t0 < 0.5
    assert info.value.setting == "torque_limit"


def test_infeasible_problem_raises_with_ipopt_status() -> None:
    """A limit that passes the pre-checks but still cannot follow the speed band:
    IPOPT reports failure, the error carries its status and names the likely limits."""
    cfg = dataclasses.replace(SMALL, torque_limit=8.0, spring=NoSpring())
    diagnose.refuse_infeasible(cfg)  # not provably infeasible before solving
    with pytest.raises(OcpSolveError) as info:
        ocp.solve(cfg)
    assert info.value.status and info.value.status != "Solve_Succeeded"
    assert info.value.status in str(info.value)
    # the limit the last iterate points at is named, with its evidence
    assert "likely binding: torque_limit = 8 N m (the last iterate holds" in str(info.value)


def test_bad_inputs_raise() -> None:
    with pytest.raises(ValueError, match="ramp"):
        ocp.SpeedBounds(ramp="linear")
    with pytest.raises(ValueError, match="basis"):
        ocp.SpeedBounds(basis="distance")
    with pytest.raises(ValueError, match="theta"):
        ocp_bounds.speed_bounds(OcpConfig(bounds=SpeedBounds(basis="angle")))
    with pytest.raises(ValueError, match="rpm"):
        OcpConfig(rpm=0.0)
    with pytest.raises(ValueError, match="alpha"):
        OcpConfig(alpha=-1.0)
    with pytest.raises(ValueError, match="intervals"):
        OcpConfig(intervals=30.0)
    # the face checks its arguments before any solve
    with pytest.raises(ValueError, match="n_jobs"):
        ocp.solve(SMALL, n_jobs=0)
    with pytest.raises(ValueError, match=r"designs\[0\]"):
        ocp.solve_starts(SMALL, designs=[np.zeros(3)])
    with pytest.raises(ValueError, match="designs"):
        ocp.solve_starts(SMALL, designs=[])
    with pytest.raises(TypeError, match="result"):
        resimulate("x")


def test_speed_bounds_shape() -> None:
    cfg = OcpConfig()
    assert cfg.n == 2100  # the paper's horizon at 600 RPM
    lb, ub = ocp_bounds.speed_bounds(cfg)
    w = cfg.mean_speed
    assert lb[0] == ub[0] == 0.0 and ub[-1] == 0.0
    mid = cfg.n // 2
    assert np.isclose(ub[mid], 1.1 * w) and np.isclose(lb[mid], 0.9 * w)
    ramp = int(round(np.pi / w / cfg.sample_time))  # half a period at the mean speed
    assert np.isclose(ub[ramp], 1.1 * w) and ub[ramp - 1] < 1.1 * w
    assert np.all(lb[:ramp] == 0.0)
    assert OcpConfig(rpm=400.0).n == 3150


def test_metrics() -> None:
    t = np.array([1.0, -1.0, 2.0, -2.0])
    assert metrics.rms(t) == pytest.approx(np.sqrt(2.5))
    assert metrics.peak(t) == 2.0
    e = metrics.energy(np.full(4, 2.0), np.full(5, 10.0), 0.5, 0.94, 1.19)
    assert e.mechanical == pytest.approx(40.0)
    assert e.electrical == pytest.approx(0.5 * 0.94 / 1.19**2 * 16.0)
    assert e.total == pytest.approx(e.mechanical + e.electrical)
    assert metrics.reduction(10.0, 4.0) == pytest.approx(60.0)
    assert metrics.increase(2.0, 5.0) == pytest.approx(150.0)
    with pytest.raises(ValueError):
        metrics.energy(t, np.ones(2), 0.5, 1.0, 1.0)


@pytest.mark.results
def test_full_size_results_from_cache() -> None:
    """The paper-size results (N = 2100 and 3150) hold their constraints and agree
    with an independent re-simulation."""
    results = [*fixed_spring.table3(), *fixed_spring.rpm400()]
    for r in results:
        _check_constraints(r)
        _check_resimulation(r, fixed_spring.resimulation(r))


@pytest.mark.parametrize("basis", ["time", "angle"])
@pytest.mark.parametrize("compile_c", [False, "stage", "horizon"])
def test_stagewise_derivatives_equal_casadi_ad(compile_c: bool | str, basis: str) -> None:
    """The scattered per-stage Jacobian and Hessian, with the directly differentiated
    quadratic cost, equal CasADi's AD of the assembled NLP (which checks the index
    bookkeeping and the summation of entries shared by several stages), with and
    without the speed-bound rows of the angle basis; and the cost is Eq. 8a times Ts
    written out independently."""
    import casadi as ca

    from ams.core import stagewise

    n = 12
    layout = transcription.Layout(n)
    cfg = dataclasses.replace(SMALL, intervals=n, bounds=SpeedBounds(basis=basis))
    dconf = dataclasses.replace(cfg.drivetrain(), theta_init=0.0)
    stage = transcription.stage_function(dconf, SETUP, cfg.sample_time, basis)
    n_par = stage.size1_in(2)
    rows = ocp_bounds.N_ANGLE_ROWS if basis == "angle" else 0
    assert stage.size1_out(1) == ocp_bounds.N_TRAPEZOID_ROWS + rows
    data = np.zeros((1, n))
    cost = transcription.objective(layout, cfg.sample_time)
    nlp = stagewise.build(stage, layout.stage_index(), layout.n_w, data, n_par,
                          compile=compile_c, objective=cost)
    sym = stagewise.build(stage, layout.stage_index(), layout.n_w, data, n_par, compile=False,
                          objective=cost)
    w, par = sym.nlp["x"], sym.nlp["p"]
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", sym.n_g)
    lag = lam_f * sym.nlp["f"] + ca.dot(lam_g, sym.nlp["g"])
    ref = ca.Function("ref", [w, par, lam_f, lam_g],
                      [ca.gradient(sym.nlp["f"], w), ca.jacobian(sym.nlp["g"], w),
                       ca.triu(ca.hessian(lag, w)[0]), sym.nlp["f"], sym.nlp["g"]])
    fg = ca.Function("fg", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["f"], nlp.nlp["g"]])
    rng = np.random.default_rng(1)
    wv = rng.normal(size=layout.n_w)
    wv[:2] = (12.0, 0.3)
    if basis == "angle":
        # angles spread over the whole cycle so that every piece of the rows is hit
        wv[layout.theta()] = np.linspace(0.0, 2 * np.pi * cfg.revolutions, n + 1) + 0.01
        wv[layout.omega()] = rng.uniform(0.0, 1.2 * cfg.mean_speed, n + 1)
    pv = np.array(transcription.nlp_parameters(dataclasses.replace(cfg, alpha=1e-3)))
    assert pv.size == n_par
    lf, lg = 0.7, rng.normal(size=nlp.n_g)
    grad_ref, jac_ref, hess_ref, f_ref, g_ref = (np.asarray(ca.densify(m))
                                                 for m in ref(wv, pv, lf, lg))
    f_val, g_val = fg(wv, pv)
    np.testing.assert_allclose(float(f_val), f_ref.item(), rtol=1e-12)
    u = wv[layout.torque()]
    ts = cfg.sample_time
    eq8a = ts * np.sum(u**2) + 1e-3 * ts * np.sum((np.diff(u) / ts) ** 2)
    np.testing.assert_allclose(float(f_val), eq8a, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(g_val).ravel(), g_ref.ravel(), rtol=1e-12, atol=1e-12)
    grad = np.asarray(nlp.grad_f(wv, pv)[1]).ravel()
    jac = np.asarray(ca.densify(nlp.jac_g(wv, pv)[1]))
    hess = np.asarray(ca.densify(nlp.hess_lag(wv, pv, lf, lg)))
    np.testing.assert_allclose(grad, grad_ref.ravel(), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(jac, jac_ref, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(hess, hess_ref, rtol=1e-9, atol=1e-8)


def test_solve_with_our_derivatives_equals_casadi_ad() -> None:
    """IPOPT with the stage-wise derivative functions (whose Jacobian function leaves
    the slot of g at zero) takes the same iterations to the same optimum as IPOPT
    with CasADi's own derivatives of the same NLP: the slot is never read."""
    import casadi as ca


    cfg = SMALL
    solver = ocp_solver.solver_for(cfg, SETUP, compile=False)
    opts = {k: v for k, v in ocp_solver.IPOPT_OPTIONS.items() if k != "no_nlp_grad"}
    ref = ca.nlpsol("ref", "ipopt", solver.nlp.nlp, opts)
    layout = transcription.Layout(cfg.n)
    lbw, ubw = transcription.variable_bounds(cfg, layout)
    lbg, ubg = ocp_bounds.constraint_bounds(cfg)
    w0 = np.clip(guess.inverse_dynamics_guess(cfg, guess.start_designs(cfg)[0], SETUP), lbw, ubw)
    sol = ref(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, p=transcription.nlp_parameters(cfg))
    w, stats = solver.solve(cfg, w0)
    assert ref.stats()["success"] and stats["iter_count"] == ref.stats()["iter_count"]
    np.testing.assert_allclose(w, np.asarray(sol["x"]).ravel(), rtol=1e-7, atol=1e-7)
    assert not np.any(np.asarray(solver.nlp.jac_g(w, transcription.nlp_parameters(cfg))[0]))


# ------------------------------------------------------- speed bounds in crank angle
def _angle_envelope(cfg: OcpConfig, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The angle-basis bounds of Eq. 8b written out independently of ams.ocp: ramps of
    constant acceleration over the first and last ramp angle of crank angle, +-tol
    between; "zero": the lower bound (1 - tol) omega_mean holds between the ramps
    and is 0 in them (a step, which ams imposes one sample of angle early)."""
    w, b = cfg.mean_speed, cfg.bounds
    r, end = b.ramp_angle, 2 * np.pi * cfg.revolutions
    shape = np.sqrt(np.clip(np.minimum(np.minimum(theta / r, (end - theta) / r), 1.0), 0, None))
    ub = (1 + b.tolerance) * w * shape
    if b.lower == "tube":
        lb = (1 - b.tolerance) * w * shape
    else:
        lb = np.where((theta >= r) & (theta <= end - r), (1 - b.tolerance) * w, 0.0)
    return lb, ub


def _open_loop(r: ocp.OcpResult) -> tuple[np.ndarray, np.ndarray]:
    """The package simulator's run from rest with the zero-order-hold torque of
    ``r``: theta, omega at the nodes (rad, rad/s)."""
    cfg = ocp.config_from_dict(r.config)
    states = drivetrain.simulate_reduced(r.torque, r.design, cfg.drivetrain(), cfg.sample_time,
                                         SETUP)
    return states[:, 0], states[:, 1]


@pytest.mark.parametrize("lower", ["zero", "tube"])
def test_angle_bounds_hold_on_solution_and_resimulation(lower: str) -> None:
    """Speed bounds as functions of crank angle (Eq. 8b as path constraints): they
    hold at every node of the solution, they shape it (a ramp bound is
    active), and an independent scipy run of the optimal torque stays within
    them to a small fraction of the mean speed."""
    cfg = dataclasses.replace(SMALL, bounds=SpeedBounds("period", lower, basis="angle"))
    for c in (dataclasses.replace(cfg, spring=NoSpring()), cfg):
        r = ocp.solve(c)
        _check_constraints(r, tol=1e-4)
        w = c.mean_speed
        lb, ub = _angle_envelope(c, r.theta)
        assert np.all(r.omega >= lb - 1e-4) and np.all(r.omega <= ub + 1e-4)
        np.testing.assert_allclose(r.omega_ub, ub, atol=1e-12)
        # the bounds in crank angle shape the solution: inside the ramps some node sits
        # on a bound that differs from the envelope 0 <= omega <= (1 + tol) omega_mean
        ramp = (r.theta > 0) & ((r.theta < c.bounds.ramp_angle + 2 * ocp_bounds.angle_step(c))
                                | (r.theta > 2 * np.pi * c.revolutions - c.bounds.ramp_angle))
        on_ub = np.abs(r.omega - r.omega_ub) < 1e-3 * w
        on_lb = (np.abs(r.omega - r.omega_lb) < 1e-3 * w) & (r.omega_lb > 0)
        assert np.any(ramp[:-1] & (on_ub | on_lb)[:-1])
        _check_resimulation(r, resimulate(r, open_loop=False))
        theta_sim, omega_sim = _open_loop(r)
        lb_sim, ub_sim = _angle_envelope(c, theta_sim)
        # near theta = 0 and E the ramp bounds go like sqrt, whose slope diverges, so a
        # tiny angle error there is a large speed error: compare squares (2 omega_mean
        # d omega), bounded in theta, i.e. 0.5 % of the mean speed at full speed
        assert np.max(omega_sim**2 - ub_sim**2) < 0.01 * w**2
        if lower == "tube":
            assert np.max(lb_sim**2 - omega_sim**2) < 0.01 * w**2
        else:
            # a step is not robust to tiny angle errors at the step itself: check it
            # away from the nodes within two samples of angle of the step
            end = 2 * np.pi * c.revolutions
            near = np.minimum(np.abs(theta_sim - c.bounds.ramp_angle),
                              np.abs(theta_sim - (end - c.bounds.ramp_angle)))
            far = near > 2 * ocp_bounds.angle_step(c)
            assert np.max(np.maximum(lb_sim - omega_sim, 0.0)[far]) < 0.005 * w
        assert abs(theta_sim[-1] - 2 * np.pi * c.revolutions) < 0.005 * 2 * np.pi


def test_infeasible_angle_bounds_are_found_before_solving() -> None:
    """Ramps of half a rotation of crank angle with 2 revolutions: even along the
    upper bound the crank needs (E + 2 r) / U s, more than the horizon N Ts, so the
    problem is infeasible, which is said at once, naming the speed bounds."""
    cfg = dataclasses.replace(SMALL, spring=NoSpring(),
                              bounds=SpeedBounds("angle", "zero", basis="angle"))
    end, r = 2 * np.pi * cfg.revolutions, cfg.bounds.ramp_angle
    fastest = (end + 2 * r) / ((1 + cfg.bounds.tolerance) * cfg.mean_speed)
    assert fastest > cfg.n * cfg.sample_time
    with pytest.raises(ocp.OcpInfeasibleError, match="speed bounds"):
        ocp.solve(cfg)
    # a horizon too short for the revolutions in the time basis likewise
    with pytest.raises(ocp.OcpInfeasibleError, match="speed bounds"):
        ocp.solve(dataclasses.replace(SMALL, intervals=300))


def test_compiled_library_key_follows_the_structure() -> None:
    """The compiled-library cache is keyed by the stage's structure: rebuilt
    identically the key is the same (so the library is reused, for every horizon N),
    any change of the stage function (sample time, speed-bound rows) gives another
    key."""
    from ams.core import stagewise

    dconf = dataclasses.replace(SMALL.drivetrain(), theta_init=0.0)

    def key(ts: float = SMALL.sample_time, basis: str = "time") -> str:
        stage = transcription.stage_function(dconf, SETUP, ts, basis)
        return stagewise.structure_key(stage, stage.size1_in(2))

    assert key() == key()
    assert len({key(), key(ts=1e-3), key(basis="angle")}) == 3


@pytest.mark.parametrize("rpm", [375.0, 400.0, 500.0])
def test_plateau_edge_decided_on_node_indices(rpm: float) -> None:
    """At these speeds the time-basis ramp lasts a whole number of samples, 60000 /
    rpm (the ramp of half a period at Ts = 1/2000 s): the plateau's lower bound starts
    exactly at that node and ends exactly that many nodes before the end, whatever
    the floating-point ramp fraction."""
    cfg = OcpConfig(rpm=rpm)
    lb, ub = ocp_bounds.speed_bounds(cfg)
    steps, n, w = int(round(60000.0 / rpm)), cfg.n, cfg.mean_speed
    assert abs(ocp_bounds.ramp_steps(cfg) - steps) < 1e-9
    for k in (steps, n - steps):
        assert lb[k] == pytest.approx(0.9 * w, rel=1e-15) and ub[k] == pytest.approx(1.1 * w)
    assert lb[steps - 1] == 0.0 and lb[n - steps + 1] == 0.0
    assert np.all(lb[steps:n - steps + 1] > 0) and np.count_nonzero(lb) == n - 2 * steps + 1


def test_warm_start_onto_another_horizon(small_pair) -> None:
    """A solution at 600 RPM (N = 500) warm-starts the 500 RPM problem (N = 600): the
    trajectories are interpolated onto the new grid, and the solve reaches the cold
    multistart's optimum in fewer iterations."""
    _, spring = small_pair
    cfg = dataclasses.replace(SMALL, rpm=500.0)
    assert cfg.n != SMALL.n
    cold = ocp.solve(cfg)
    warm = ocp.solve(cfg, warm_start=spring)
    assert len(warm.starts) == 1
    assert abs(warm.cost - cold.cost) < 1e-6 * cold.cost
    assert warm.iterations < sum(s["iterations"] for s in cold.starts)
