"""Iterative learning control of the feed-forward torque on the rig (the future work
of Sec. 6), in the lifted (trial-domain) form of Bristow, Tharayil and Alleyne
(IEEE Control Systems Magazine 2006).

The feed-forward of trial j is the OCP torque plus a learned correction ``du_j``,
held over blocks of ``block`` controller samples (N blocks). The measured speed
error at the end of each block, ``e_j = omega_ref - omega_meas`` (N,), obeys to
first order ``e_j = e_0 - P du_j`` with P (N x N, lower triangular) the lifted
closed loop (plant + encoder filter + PI) from the correction to the measured
speed, linearised along the reference motion of the nominal (OCP) model.

Norm-optimal ILC (Amann, Owens and Rogers 1996; Bristow et al., Sec. "Norm-optimal
ILC") picks the next correction to minimise
``||e_{j+1}||^2 + s ||du_{j+1} - du_j||^2``, which gives

    du_{j+1} = du_j + L e_j,      L = (P^T P + s I)^{-1} P^T,

with Q = I (no input weight). With the model, ``e_{j+1} = (I - P L) e_j`` and
``I - P L = s (P P^T + s I)^{-1}`` has singular values ``s / (sigma_i^2 + s) < 1``:
the error decreases monotonically in the 2-norm. On the true rig the condition
is ``||I - P_true L||_2 < 1`` (:func:`convergence_factor`), checked with the lifted
matrix of the plant with its mismatches. ``s`` is set relative to the largest
singular value of P, ``s = weight * sigma_max(P)^2``. After every update the
feed-forward is projected onto the torque limit (minus a margin for the PI),
so the learned input never asks for more than the motor has.

Before the first learning trial the condition is evaluated on the model (and, as the
simulated rig knows it, on the plant with its mismatches); a factor >= 1 gives a
``RuntimeWarning``: the learning may not converge. During learning, an error RMS that
grew on each of the last two trials and exceeds the trial without learning (trial 0)
or twice the best trial so far stops the learning: it diverges (a noise-level wobble
after convergence, a few per cent, never trips it). The history says so in
``status`` ("completed" or "diverged") and holds the trials run.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np
from scipy.signal import lfilter
from scipy.sparse.linalg import LinearOperator, svds

from ..core.checks import check_instance, check_integer, check_number, check_vector
from ..core.params import Setup, default_setup
from ..drivetrain import sim
from . import plant
from .plant import Mismatches
from .run import MAX_SPEED, MAX_TORQUE, RigSettings, run_rig


@dataclass(frozen=True)
class IlcSettings:
    """``block``: controller samples per learned value; ``weight``: s / sigma_max(P)^2;
    ``iterations``: trials after the first; ``margin``: fraction of the torque limit
    kept free for the PI; ``q_cutoff``: cutoff (Hz) of the zero-phase Q-filter."""

    block: int = 8
    weight: float = 0.05
    iterations: int = 20
    margin: float = 0.05
    q_cutoff: float = 50.0

    def __post_init__(self) -> None:
        for name, count, high in (("block (samples)", self.block, 10**6),
                                  ("iterations", self.iterations, 10**4)):
            check_integer(name, count, low=1, high=high)
        for name, value, allow_zero, at_most in (
                ("weight (-)", self.weight, False, None),
                ("margin (fraction)", self.margin, True, 0.99),
                ("q_cutoff (Hz)", self.q_cutoff, False, None)):
            check_number(name, value, allow_zero=allow_zero, at_most=at_most)


def _jacobians(rhs: ca.Function, ts: float, substeps: int) -> ca.Function:
    step = sim.step_function(rhs, ts, substeps)
    x, u, p = (ca.SX.sym(n, step.numel_in(i)) for i, n in enumerate("xup"))
    xf = step(x, u, p)
    return ca.Function("rig_step_jac", [x, u, p], [ca.jacobian(xf, x), ca.jacobian(xf, u)])


def lifted_model(theta: np.ndarray, omega: np.ndarray, torque: np.ndarray,
                 design: tuple[float, float], settings: RigSettings, block: int,
                 mismatches: Mismatches | None = None, setup: Setup | None = None,
                 substeps: int = 2) -> np.ndarray:
    """Lifted matrix P (N x N) from the block-held correction (N m) to the measured
    speed (rad/s) at the last sample of each block, for the closed loop (plant
    linearised along ``theta``, ``omega``, ``torque`` at the n controller samples;
    encoder without quantisation; speed filter; PI without saturation).
    ``mismatches``: the plant to linearise (default: none, the OCP's model);
    ``substeps``: RK4 substeps per sample of the linearised step (2, i.e. 1/8000 s,
    is ample for a learning model and four times cheaper than the rig's 8). Called by
    :func:`.run_ilc` with its checked arguments (vectors of n samples, ``block <= n``)."""
    s = setup if setup is not None else default_setup()
    m = mismatches if mismatches is not None else Mismatches()
    n = torque.size
    nb = n // block  # a last partial block is not learned
    rhs = plant.plant_rhs(m.compliance, s)
    par = plant.plant_parameters(design, m)
    nx = rhs.numel_in(0)
    xs = np.zeros((n, nx))
    xs[:, 0], xs[:, 1] = theta[:n], omega[:n]
    if m.compliance:
        xs[:, 2], xs[:, 3] = theta[:n], omega[:n]
    jac = _jacobians(rhs, settings.sample_time, substeps).map(n)
    a_all, b_all = jac(xs.T, torque[None, :], np.repeat(par[:, None], n, axis=1))
    nm = nx - 2  # mechanical states (work and loss do not feed back)
    a_all = np.asarray(a_all).reshape(nx, n, nx)[:nm, :, :nm]
    b_all = np.asarray(b_all).reshape(nx, n)[:nm]
    est = settings.cutoff
    gain = 1.0 - np.exp(-2 * np.pi * est * settings.sample_time)
    ts, kp, ki = settings.sample_time, settings.gains.kp, settings.gains.ki
    # perturbation states for every column: mechanical (nm), last angle, filter, integral
    x = np.zeros((nm, nb))
    last, wf, integ = np.zeros(nb), np.zeros(nb), np.zeros(nb)
    out = np.zeros((nb, nb))
    cols = np.arange(nb)
    for k in range(n):
        wf = wf + gain * ((x[0] - last) / ts - wf)
        last = x[0].copy()
        e = -wf
        u = kp * e + integ + (cols == k // block)
        integ = integ + ts * ki * e
        x = a_all[:, k, :] @ x + np.outer(b_all[:, k], u)
        if k % block == block - 1 and k // block < nb:
            out[k // block] = wf
    return out


def spectral_norm(matvec: Callable[[np.ndarray], np.ndarray],
                  rmatvec: Callable[[np.ndarray], np.ndarray], size: int) -> float:
    """Largest singular value of a square operator given by its products (ARPACK),
    in the units of the operator (dimensionless for the ILC's error maps)."""
    op = LinearOperator((size, size), matvec=matvec, rmatvec=rmatvec, dtype=float)
    return float(svds(op, k=1, return_singular_vectors=False, tol=1e-6,
                      random_state=0)[0])


def learning_gain(p: np.ndarray, weight: float) -> np.ndarray:
    """Norm-optimal learning matrix ``L = (P^T P + s I)^{-1} P^T`` with
    ``s = weight sigma_max(P)^2``."""
    sigma = spectral_norm(lambda v: p @ v, lambda v: p.T @ v, p.shape[0])
    return np.linalg.solve(p.T @ p + weight * sigma**2 * np.eye(p.shape[1]), p.T)


@dataclass(frozen=True)
class ZeroPhaseFilter:
    """The Q-filter: a first-order low-pass of ``cutoff`` Hz on a grid of
    ``sample_time`` s run forward and then backward, ``Q = F^T F`` (symmetric, so
    zero phase; gain <= 1); an infinite cutoff is Q = I. Built by :func:`.run_ilc` from
    checked settings."""

    cutoff: float
    sample_time: float


    @property
    def coefficient(self) -> float:
        """Pole of the discrete low-pass, ``exp(-2 pi f_c Ts)``."""
        return float(np.exp(-2 * np.pi * self.cutoff * self.sample_time))

    def __call__(self, v: np.ndarray) -> np.ndarray:
        a = self.coefficient
        forward = lfilter([1 - a], [1, -a], v)
        return lfilter([1 - a], [1, -a], forward[::-1])[::-1]


def convergence_factor(p_true: np.ndarray, gain: np.ndarray, q: ZeroPhaseFilter) -> float:
    """``||Q (I - L P_true)||_2`` (dimensionless): below 1, the learned input converges
    monotonically in the 2-norm on the plant ``P_true`` (Bristow et al. 2006,
    lifted-system condition; Q symmetric, so the adjoint applies Q first)."""
    def mv(v: np.ndarray) -> np.ndarray:
        return q(v - gain @ (p_true @ v))

    def rmv(v: np.ndarray) -> np.ndarray:
        w = q(v)
        return w - p_true.T @ (gain.T @ w)

    return spectral_norm(mv, rmv, p_true.shape[0])


@dataclass
class IlcHistory:
    """Trials 0..J: speed-error RMS and peak (rad/s, measured, at all samples),
    measured RMS and peak torque (N m), Eq. 9 energy (J); the measured speed error
    (n,) of the first and the last trial (rad/s) and the last feed-forward (n,) in
    N m; the model's and the true plant's convergence factors, and the true plant's
    without the Q-filter (Q = I); ``status``: "completed" (every trial run) or
    "diverged" (stopped early, see the module text; the arrays hold the trials run)."""

    error_rms: np.ndarray
    error_peak: np.ndarray
    rms: np.ndarray
    peak: np.ndarray
    energy: np.ndarray
    error_first: np.ndarray
    error_last: np.ndarray
    feedforward: np.ndarray
    factor_model: float
    factor_true: float
    factor_true_without_q: float
    status: str = "completed"


#: Statuses of a learning run.
STATUSES = ("completed", "diverged")
#: Growth over the best trial's error RMS that, rising on two trials, means divergence.
DIVERGENCE_RATIO = 2.0


def diverging(error_rms: list[float]) -> bool:
    """True when the error RMS (rad/s, one per trial) rose on each of the last two trials
    and its last value exceeds the trial without learning (the first) or
    :data:`DIVERGENCE_RATIO` times the best so far."""
    if len(error_rms) < 3:
        return False
    a, b, c = error_rms[-3:]
    return b > a and c > b and (c > error_rms[0] or c > DIVERGENCE_RATIO * min(error_rms))


def run_ilc(reference: np.ndarray, feedforward: np.ndarray, theta: np.ndarray,
            design: tuple[float, float], settings: RigSettings,
            ilc: IlcSettings | None = None, setup: Setup | None = None) -> IlcHistory:
    """Learn the feed-forward over ``ilc.iterations`` trials on the rig of
    ``settings`` (module doc; the torque noise is drawn anew every trial).
    ``reference``, ``feedforward``: the OCP's speed and torque at the controller
    rate; ``theta``: its crank angle there (rad)."""
    reference = check_vector("reference (rad/s)", reference, bound=MAX_SPEED)
    feedforward = check_vector("feedforward (N m)", feedforward, size=reference.size,
                               bound=MAX_TORQUE)
    theta = check_vector("theta (rad)", theta, size=reference.size)
    design = tuple(check_vector("design (rad)", design, size=2))
    for name, value, kind in (("settings", settings, RigSettings), ("ilc", ilc, IlcSettings),
                              ("setup", setup, Setup)):
        if value is not None or name == "settings":
            check_instance(name, value, kind)
    c = ilc if ilc is not None else IlcSettings()
    n = reference.size
    if c.block > n:
        raise ValueError(f"ilc.block = {c.block} must be at most the {n} samples of reference")
    nb = n // c.block
    n_used = nb * c.block
    p_model = lifted_model(theta, reference, feedforward, design, settings, c.block, None,
                           setup)
    p_true = lifted_model(theta, reference, feedforward, design, settings, c.block,
                          settings.mismatches, setup)
    gain = learning_gain(p_model, c.weight)
    q = ZeroPhaseFilter(c.q_cutoff, c.block * settings.sample_time)
    factors = (convergence_factor(p_model, gain, q), convergence_factor(p_true, gain, q),
               convergence_factor(p_true, gain, ZeroPhaseFilter(np.inf, q.sample_time)))
    for what, factor in (("the model", factors[0]), ("the plant with its mismatches",
                                                     factors[1])):
        if factor >= 1.0:
            warnings.warn(f"ILC convergence condition ||Q (I - L P)||_2 < 1 fails on {what} "
                          f"(factor {factor:.3g}): the learning may diverge; raise "
                          "ilc.weight or lower ilc.q_cutoff", RuntimeWarning, stacklevel=2)
    limit = (1 - c.margin) * settings.torque_limit
    base = feedforward[:n_used].reshape(nb, c.block)
    lo = np.minimum(-limit - base.min(axis=1), 0.0)
    hi = np.maximum(limit - base.max(axis=1), 0.0)
    correction = np.zeros(nb)
    stats: dict[str, list[float]] = {k: [] for k in ("er", "ep", "rms", "peak", "energy")}
    ff = feedforward.copy()
    errors = []
    status = "completed"
    for trial in range(c.iterations + 1):
        noise = replace(settings.mismatches, seed=settings.mismatches.seed + trial)
        run = run_rig(reference, ff, design, replace(settings, mismatches=noise), setup)
        err = reference - run.omega_meas
        errors.append(err)
        stats["er"].append(float(np.sqrt(np.mean(err**2))))
        stats["ep"].append(float(np.max(np.abs(err))))
        stats["rms"].append(run.rms)
        stats["peak"].append(run.peak)
        stats["energy"].append(run.energy)
        if diverging(stats["er"]):
            status = "diverged"
            warnings.warn(f"ILC stopped at trial {trial}: the speed-error RMS grew on two "
                          f"trials to {stats['er'][-1]:.3g} rad/s (trial 0: "
                          f"{stats['er'][0]:.3g} rad/s); the learning diverges",
                          RuntimeWarning, stacklevel=2)
            break
        if trial == c.iterations:
            break  # the last trial learns nothing more
        # learn, then project onto the torque limit (block by block)
        e_blocks = err[:n_used].reshape(nb, c.block)[:, -1]
        correction = np.clip(q(correction + gain @ e_blocks), lo, hi)
        ff = feedforward.copy()
        ff[:n_used] += np.repeat(correction, c.block)
    return IlcHistory(np.array(stats["er"]), np.array(stats["ep"]), np.array(stats["rms"]),
                      np.array(stats["peak"]), np.array(stats["energy"]), errors[0], errors[-1],
                      run.feedforward, *factors, status=status)
