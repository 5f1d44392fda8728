"""Cost of the component design (paper Eq. 10-12), its starts, and one FE evaluation.

The wanted torque ``T_w`` (N m) is sampled at ``N_FEM`` rotor angles ``theta_k = 2 pi k /
N_FEM`` over one revolution. A candidate geometry's 2D torque ``T_FEM`` (N m/m) at the same
angles is scaled by the axial length ``l`` that makes the energy contents equal (Eq. 12)::

    l = E(T_w) / E(T_FEM),   E(T) = max U - min U,   U(theta) = -int T d theta,

the energy between the deepest and the highest point of the spring's potential (for
``A sin(n theta)``: ``2 A / n``). The cost (Eq. 10) is the relative mismatch and the
**torque match** its complement, in [0, 100] %::

    mismatch = ||T_w - l T_FEM||_2 / ||T_w||_2,   match = 100 max(0, 1 - mismatch).

A profile taken from a geometry's own FE torque gives that geometry ``l`` = the scale and a
match of 100 %.

**Magnet budget.** Eq. 10 alone rewards every bit of magnet that shapes the curve: left
free, a search fills the geometry limits (the thickest magnets), and the rotor grows far heavier
than the scaling law of Eq. 6 assumes. The paper sizes its nominal geometry by that law
(Sec. 4.1): the magnet volume ``V_b = E_magnet / (eta E_rho)`` (Eq. 6a divided by the
density), with ``E_magnet = A/n`` for ``A sin(n theta)`` (the reading of Eq. 6 that
reproduces the paper's inertia; for any profile half its energy content ``E``). The design
cost adds the relative excess of the magnet volume ``V = l * (magnet cross-section)`` (m^3)
over that budget as an exact penalty::

    cost = mismatch + max(0, V / V_b - 1),

so a design within the budget is scored by its mismatch alone, and 1 % more magnet than
the budget costs as much as 1 % of torque match.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.checks import check_instance, check_number, check_vector
from ...core.params import default_setup
from ...springs.sine import sine_unit_torque
from ..mesh import MeshSpec, mesh_geometry
from ..solver import ConvergenceError, field_model
from ..torque import torque_sweep
from .space import DesignSpace, InfeasibleDesign, magnet_area, make_vector, to_geometry

#: Design mesh: 2.5-degree cells, 1 mm radially at the gap, 3 gap layers (36 angles need
#: a multiple of 36 cells).
DESIGN_MESH = MeshSpec(n_theta=144, h_r=1.0e-3, grading=0.3, n_gap=3)
#: Newton tolerance of the design loop (relative residual; the torque moves by ~1e-5).
DESIGN_TOL = 1e-4
#: Number of rotor angles of the paper's Eq. 10 (one revolution).
N_FEM = 36


def angles(n: int = N_FEM) -> np.ndarray:
    """``n`` rotor angles (rad) over one revolution, ``2 pi k / n``."""
    return np.arange(n) * (2 * np.pi / n)


def potential(torque: np.ndarray, n_fine: int = 1440) -> np.ndarray:
    """``U = -int T d theta`` (J or J/m) on ``n_fine`` angles of one revolution, from the
    trigonometric interpolant of ``torque`` sampled at :func:`angles` (its mean dropped)."""
    t = np.asarray(torque, dtype=float)
    c = np.fft.rfft(t) / t.size
    k = np.arange(c.size)
    u = np.zeros(c.size, dtype=complex)
    u[1:] = -c[1:] / (1j * k[1:])
    if t.size % 2 == 0:
        u[-1] = 0.0  # the Nyquist term has no well-defined antiderivative
    th = np.arange(n_fine) * (2 * np.pi / n_fine)
    return 2 * np.real(np.exp(1j * np.outer(th, k[1:])) @ u[1:])


def energy_content(torque: np.ndarray) -> float:
    """``E = max U - min U`` (J, or J/m for a 2D torque) of a sampled torque (Eq. 12)."""
    return float(np.ptp(potential(torque)))


def axial_length(wanted: np.ndarray, torque_2d: np.ndarray) -> float:
    """Eq. 12: the axial length ``l`` (m) that gives ``l T_FEM`` the energy of ``T_w``."""
    e = energy_content(torque_2d)
    if not e > 0:
        raise InfeasibleDesign("the candidate's torque is zero: no axial length matches")
    return energy_content(wanted) / e


def mismatch(wanted: np.ndarray, torque_2d: np.ndarray) -> tuple[float, float]:
    """Eq. 10 with Eq. 12: ``(||T_w - l T_FEM|| / ||T_w||, l)``."""
    w = np.asarray(wanted, dtype=float)
    length = axial_length(w, torque_2d)
    return float(np.linalg.norm(w - length * np.asarray(torque_2d)) / np.linalg.norm(w)), length


def torque_match(wanted: np.ndarray, torque_2d: np.ndarray) -> float:
    """The torque match in % (module docstring)."""
    return 100.0 * max(0.0, 1.0 - mismatch(wanted, torque_2d)[0])


def magnet_budget(wanted: np.ndarray) -> float:
    """The magnet volume ``V_b`` (m^3) the Eq. 6 scaling law gives the wanted torque (N m):
    ``E / 2 / (eta E_rho)`` with ``E`` its energy content (module docstring)."""
    m = default_setup().magnet
    return 0.5 * energy_content(wanted) / (m.utilisation * m.energy_density)


def design_cost(mis: float, volume: float, budget: float) -> float:
    """``mismatch + max(0, V / V_b - 1)`` (module docstring); volumes in m^3."""
    for name, value in (("mis (-)", mis), ("volume (m^3)", volume)):
        check_number(name, value, allow_zero=True)
    if budget != np.inf:  # inf: no budget
        check_number("budget (m^3)", budget)
    return _penalised(mis, volume, budget)


def _penalised(mis: float, volume: float, budget: float) -> float:
    """:func:`design_cost` of checked numbers."""
    return float(mis + max(0.0, volume / budget - 1.0))


def wanted_sine(amplitude: float = 10.0, order: int = 2, n: int = N_FEM) -> np.ndarray:
    """The paper's wanted profile: ``A sin(n theta)`` (N m) at :func:`angles` (Sec. 4.1)."""
    return np.asarray(sine_unit_torque(angles(n), amplitude, order))


def features(wanted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Zero crossings of the wanted torque (rad): attractors (``dT/dtheta < 0``, stable) and
    repellers (``dT/dtheta > 0``), located on the trigonometric interpolant."""
    th = np.arange(1440) * (2 * np.pi / 1440)
    c = np.fft.rfft(np.asarray(wanted, dtype=float)) / len(wanted)
    k = np.arange(c.size)
    w = np.where((k == 0) | (2 * k == len(wanted)), 1.0, 2.0)
    t = np.real(np.exp(1j * np.outer(th, k)) @ (w * c))
    s = np.sign(t)
    s[s == 0] = 1
    nxt = np.roll(s, -1)
    idx = np.flatnonzero(s != nxt)
    t0, t1 = t[idx], np.roll(t, -1)[idx]
    zero = th[idx] + (2 * np.pi / 1440) * t0 / (t0 - t1)
    return np.mod(zero[t1 < t0], 2 * np.pi), np.mod(zero[t1 > t0], 2 * np.pi)


def space_for(wanted: np.ndarray, **kw: Any) -> DesignSpace:
    """Eq. 11: a design space with ``N_A + N_R`` magnets per ring, nominal centres on the
    wanted profile's first repeller (``kw`` passes on to :class:`.DesignSpace`)."""
    att, rep = features(wanted)
    n = att.size + rep.size
    if n < 2:
        raise ValueError("the wanted profile has fewer than two zero crossings")
    return DesignSpace(n, float(np.min(rep)), **kw)


def smart_start(space: DesignSpace, wanted: np.ndarray) -> np.ndarray:
    """The paper's smart initial guess: magnets at the wanted profile's attractors and
    repellers (shifts onto the zero crossings), alternating polarity on the stator and the
    opposite on the rotor (each pair repels at ``theta = 0``, a repeller), nominal coverage
    0.8 and the largest thickness (the most torque per metre, so the shortest unit by
    Eq. 12; the magnet budget then trims it)."""
    att, rep = features(wanted)
    z = np.sort(np.concatenate([att, rep]))
    nominal = space.base + np.arange(space.n_magnets) * space.pitch
    d = np.mod(z[:, None] - nominal[None, :] + np.pi, 2 * np.pi) - np.pi
    shift = np.clip(d[np.argmin(np.abs(d), axis=0), np.arange(space.n_magnets)] / space.pitch,
                    *space.shift)
    alt = np.arange(space.n_magnets) % 2
    return make_vector(space, np.stack([1 - alt, alt]), 0.8, space.thickness[1],
                       np.stack([shift, shift]))


def symmetric_start(space: DesignSpace) -> np.ndarray:
    """A fully symmetric start, blind to the profile: equal magnets (coverage 0.6, mid
    thickness) evenly spaced from ``base``, alternating polarity on both rings alike."""
    alt = np.arange(space.n_magnets) % 2
    return make_vector(space, alt, 0.6, 0.5 * sum(space.thickness), 0.0)


def random_start(space: DesignSpace, seed: int) -> np.ndarray:
    """A random feasible vector (uniform in the bounds, redrawn until feasible)."""
    rng = np.random.default_rng(seed)
    lo, hi = space.bounds()
    for _ in range(1000):
        x = rng.uniform(lo, hi)
        x[::4] = np.round(x[::4])
        try:
            to_geometry(space, x)
        except InfeasibleDesign:
            continue
        return x
    raise RuntimeError("no feasible random start in 1000 draws")


@dataclass(frozen=True)
class Evaluation:
    """One candidate: its ``mismatch`` (Eq. 10, relative; ``inf`` if infeasible), ``match``
    (%), axial ``length`` (m, Eq. 12), 2D ``torque`` (N m/m), ``reason`` ('' if it ran),
    wall ``seconds``, magnet ``volume`` (m^3, at the length ``l``) and the ``cost`` the
    searches minimise (mismatch plus the magnet-budget penalty; ``inf`` if infeasible)."""

    x: tuple[float, ...]
    mismatch: float
    match: float
    length: float
    torque: tuple[float, ...]
    reason: str
    seconds: float
    volume: float = np.nan
    cost: float = np.inf


@dataclass(frozen=True, eq=False)
class DesignProblem:
    """What every evaluation of a search shares: the design ``space``, the ``wanted`` torque
    (N m) at the rotor angles :func:`angles` (``len(wanted)`` of them), the mesh ``spec``,
    the Newton tolerance ``tol`` (relative residual, -) and the magnet ``budget`` (m^3;
    ``None``: :func:`.magnet_budget`, ``inf``: no budget). Checked on construction;
    ``wanted`` is stored as a float array."""

    space: DesignSpace
    wanted: np.ndarray
    spec: MeshSpec = DESIGN_MESH
    tol: float = DESIGN_TOL
    budget: float | None = None

    def __post_init__(self) -> None:
        for name, value, kind in (("space", self.space, DesignSpace),
                                  ("spec", self.spec, MeshSpec)):
            check_instance(name, value, kind)
        object.__setattr__(self, "wanted", check_vector("wanted (N m)", self.wanted,
                                                        min_size=2))
        check_number("tol (-)", self.tol)
        if self.budget is not None and self.budget != np.inf:
            check_number("budget (m^3)", self.budget)


def evaluate(space: DesignSpace, wanted: np.ndarray, x: np.ndarray,
             spec: MeshSpec = DESIGN_MESH, tol: float = DESIGN_TOL,
             budget: float | None = None) -> Evaluation:
    """Map ``x`` to a geometry, mesh it, solve the ``len(wanted)`` angles warm-started and
    score it; ``budget`` is the magnet volume ``V_b`` (m^3; default :func:`.magnet_budget`,
    ``inf``: no budget). Never raises for a bad candidate: infeasible or failed ones come
    back with ``mismatch = inf`` and the reason (a black box must not throw)."""
    problem = DesignProblem(space, wanted, spec, tol)
    if budget is not None and budget != np.inf:
        check_number("budget (m^3)", budget)
    return evaluate_in(problem, x, budget)


def evaluate_in(problem: DesignProblem, x: np.ndarray,
                budget: float | None = None) -> Evaluation:
    """:func:`~ams.fem.design.evaluate` of the design vector ``x`` (thickness in m, the rest
    fractions or
    integers) in a validated ``problem``, magnet budget ``budget`` (m^3; default
    the problem's, else :func:`.magnet_budget`): the searches' call, without the argument
    checks."""
    space, wanted = problem.space, problem.wanted
    budget = problem.budget if budget is None else budget
    budget = magnet_budget(wanted) if budget is None else float(budget)
    t0 = time.perf_counter()
    xt = tuple(float(v) for v in x)
    try:
        geom = to_geometry(space, np.asarray(x))
        model = field_model(mesh_geometry(geom, problem.spec))
        tc = torque_sweep(model, angles(len(wanted)), problem.tol, with_maxwell=False)
        mis, length = mismatch(wanted, tc.torque)
    except (InfeasibleDesign, ConvergenceError, ValueError) as err:
        # no match for a candidate that was not solved: NaN, never a 0 % that reads as scored
        return Evaluation(xt, np.inf, np.nan, np.nan, (), str(err), time.perf_counter() - t0)
    vol = length * magnet_area(geom)
    return Evaluation(xt, mis, 100.0 * max(0.0, 1.0 - mis), length,
                      tuple(float(v) for v in tc.torque), "", time.perf_counter() - t0,
                      vol, _penalised(mis, vol, budget))


