"""Convex sets of spring torques in Fourier coefficients, and the way back to a
spring's own design (Sec. 2.1-2.2, Eq. 1, 4, 6, 13).

A spring on the crank axle is written ``T(theta) = sum_n a_n sin(n theta) + b_n cos(n
theta)`` (N m, theta the spring angle in rad); a unit ``A sin(n (theta + phi))`` has
``(a_n, b_n) = A (cos n phi, sin n phi)``. The sets (all convex, all exact):

* ``"zero"`` -- no spring, c = 0.
* ``"orders"`` -- one amplitude bound per order, ``||(a_n, b_n)|| <= A_n``, a second-
  order cone each. A single sine unit of amplitude at most A is the disk of radius A.
  Two units of amplitude A (the adaptive spring, Eq. 4) reach *exactly* the disk of
  radius 2A: every point of it is ``A e^{i n phi1} + A e^{i n phi2}`` for some phases
  (:func:`ams.springs.adaptive.adaptive_phases`). Optionally one magnet-energy budget over all
  orders, ``sum_n E_magnet(||(a_n, b_n)||, n) <= E`` (Eq. 6's ``E_magnet``, linear in A).
* ``"toeplitz"`` -- the prototype of Eq. 13: orders 2 and 4 locked together,
  ``(a_2 + i b_2, a_4 + i b_4) = (8.8 (z1 + z2), 1.8 (z1^2 + z2^2))`` with ``z_j =
  e^{2 i phi_j}``. The set is the sum of two copies of the curve ``(z, z^2)``, so its
  convex hull is twice the hull of that curve, which by the Caratheodory-Toeplitz
  theorem is the set of trigonometric moments ``(m1, m2)`` whose Hermitian Toeplitz
  matrix ``[[1, m1, m2], [m1*, 1, m1], [m2*, m1*, 1]]`` is positive semidefinite. The
  hull is exact (a semidefinite cone); its interior points are not springs, so a
  relaxed optimum is mapped back by :func:`.recover` to the nearest unit phases.

A set carries the spring kind whose design :func:`.recover` returns (None: the
coefficients themselves), and dispatches on that kind's class; :func:`.spring_set` builds
the set of a kind. The sets check their fields when built; :func:`constraints` and
:func:`.recover` take them (and the solver's coefficients) as given.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from scipy.optimize import minimize

from ..core.checks import (
    ArgumentTypeError,
    check_bool,
    check_choice,
    check_instance,
    check_number,
    check_vector,
)
from ..springs.adaptive import adaptive_phases
from ..springs.inertia import DEFAULT_ENERGY_READING, MAGNET_ENERGY_READINGS, magnet_energy
from ..springs.kinds import (
    KINDS_TUPLE,
    AdaptiveSpring,
    FourierSeriesSpring,
    NoSpring,
    PrototypeSpring,
    SineSpring,
    SpringKind,
)
from ..springs.prototype import PROTOTYPE_AMPLITUDES, PROTOTYPE_NPP
from ..springs.sine import check_order

SET_KINDS = ("zero", "orders", "toeplitz")


@dataclass(frozen=True)
class SpringSet:
    """A convex set of coefficient vectors ``c = (a_n1, b_n1, a_n2, b_n2, ...)`` (N m)
    over ``orders``. kind: "zero" (c = 0), "orders" (per-order amplitude bounds
    ``amplitudes`` in N m, None for unbounded, and a magnet-energy ``budget`` in J
    if ``budget`` is True: its value is set at solve time) or "toeplitz" (the hull
    of Eq. 13, orders 2 and 4, unit amplitudes ``amplitudes``). ``spring`` is the
    spring kind whose design :func:`.recover` returns (None: the coefficients c)."""

    kind: str
    orders: tuple[int, ...]
    amplitudes: tuple[float | None, ...]
    spring: SpringKind | None = None
    budget: bool = False
    reading: str = DEFAULT_ENERGY_READING

    def __post_init__(self) -> None:
        check_choice("kind", self.kind, SET_KINDS)
        if self.spring is not None:
            check_instance("spring", self.spring, KINDS_TUPLE)
        check_bool("budget", self.budget)
        check_choice("reading", self.reading, MAGNET_ENERGY_READINGS)
        if not (isinstance(self.orders, tuple | list)
                and isinstance(self.amplitudes, tuple | list)):
            raise ArgumentTypeError(f"orders and amplitudes must be tuples, got {self.orders!r} "
                                    f"and {self.amplitudes!r}")
        for a in self.amplitudes:
            if a is not None:
                check_number("amplitudes (N m)", a, allow_zero=True)
        for n in self.orders:
            check_order(n, "orders")
        if len(self.amplitudes) != len(self.orders):
            raise ValueError(f"amplitudes {self.amplitudes} must match orders {self.orders}")
        if self.kind == "toeplitz" and tuple(self.orders) != (PROTOTYPE_NPP, 2 * PROTOTYPE_NPP):
            raise ValueError(f"the prototype hull has orders (2, 4), got {self.orders}")

    @property
    def size(self) -> int:
        """Length of the coefficient vector c."""
        return 2 * len(self.orders)

    def energy_weights(self) -> np.ndarray:
        """``E_magnet`` per N m of amplitude of each order (J per N m, Eq. 6)."""
        return np.array([float(magnet_energy(1.0, n, self.reading)) for n in self.orders])


def spring_set(spec: SpringKind, amplitude_max: float = 40.0) -> SpringSet:
    """The exact convex set of a spring kind: none -> {0}; sine of order n -> disk of
    radius ``amplitude_max`` (designed by ``(A, phi)``: the kind made polar); adaptive
    -> disk of radius 2 unit_amplitude; prototype -> the Toeplitz hull of Eq. 13; a
    Fourier series -> its orders, unbounded."""
    check_instance("spec", spec, KINDS_TUPLE)
    check_number("amplitude_max (N m)", amplitude_max)
    if isinstance(spec, NoSpring):
        return SpringSet("zero", (), (), spring=spec)
    if isinstance(spec, SineSpring):  # sized by its polar design (A, phi)
        return SpringSet("orders", (spec.order,), (float(amplitude_max),),
                         spring=dataclasses.replace(spec, polar=True))
    if isinstance(spec, AdaptiveSpring):
        return SpringSet("orders", (spec.order,), (2 * spec.unit_amplitude,), spring=spec)
    if isinstance(spec, PrototypeSpring):
        return SpringSet("toeplitz", spec.orders, tuple(float(a) for a in PROTOTYPE_AMPLITUDES),
                         spring=spec)
    return SpringSet("orders", spec.orders, (None,) * len(spec.orders), spring=spec)


def coefficient_basis(theta: np.ndarray, orders: tuple[int, ...]) -> np.ndarray:
    """Matrix B (len(theta), 2 len(orders)) with ``T(theta) = B c``: columns
    ``sin(n theta), cos(n theta)`` per order (theta in rad)."""
    th = np.asarray(theta, dtype=float)[:, None]
    n = np.asarray(orders, dtype=float)[None, :]
    out = np.empty((th.shape[0], 2 * n.shape[1]))
    out[:, 0::2] = np.sin(n * th)
    out[:, 1::2] = np.cos(n * th)
    return out


def constraints(c: cp.Expression, sset: SpringSet, bounds: cp.Parameter | None = None,
                budget: cp.Parameter | None = None) -> list[cp.Constraint]:
    """cvxpy constraints that keep the coefficient vector c in ``sset``. ``bounds``
    (per-order amplitude bounds, N m) and ``budget`` (J) are parameters for the
    "orders" kind (unbounded orders get no cone; their bound entries are ignored)."""
    if c.size != sset.size:
        raise ValueError(f"c must have the {sset.size} coefficients of sset, got {c.size}")
    if sset.kind == "zero":
        return [c == 0] if sset.size else []
    pairs = [cp.hstack([c[2 * j], c[2 * j + 1]]) for j in range(len(sset.orders))]
    if sset.kind == "toeplitz":
        m = cp.Variable((3, 3), hermitian=True)
        a1, a2 = (float(a) for a in sset.amplitudes if a is not None)  # both set
        return [m >> 0, m[0, 0] == 1, m[1, 1] == 1, m[2, 2] == 1, m[0, 1] == m[1, 2],
                c[0] == 2 * a1 * cp.real(m[0, 1]), c[1] == 2 * a1 * cp.imag(m[0, 1]),
                c[2] == 2 * a2 * cp.real(m[0, 2]), c[3] == 2 * a2 * cp.imag(m[0, 2])]
    out = []
    for j, a in enumerate(sset.amplitudes):
        if a is not None:
            out.append(cp.norm(pairs[j], 2) <= (bounds[j] if bounds is not None else a))
    if sset.budget:
        if budget is None:
            raise ValueError("a budgeted set needs the budget parameter")
        w = sset.energy_weights()
        out.append(sum(w[j] * cp.norm(pairs[j], 2) for j in range(len(pairs))) <= budget)
    return out


def _design_size(sset: SpringSet) -> int:
    """Entries of the design :func:`.recover` returns for ``sset``."""
    if sset.spring is None:
        return sset.size
    return 0 if isinstance(sset.spring, NoSpring) else sset.spring.n_design


def design_coefficients(design: np.ndarray, sset: SpringSet) -> np.ndarray:
    """Coefficients c of the design of the set's spring kind (``spring.coefficients``:
    a polar sine ``(A, phi)``, adaptive or prototype ``(phi1, phi2)`` in rad, ...); the
    design of a set without a kind is c already."""
    design = check_vector("design", design, min_size=0)
    want = _design_size(sset)
    if design.size != want:
        raise ValueError(f"design must have {want} entries for a "
                         f"{getattr(sset.spring, 'name', 'fourier')} spring, got {design.size}")
    if sset.spring is None:
        return design.copy()
    return sset.spring.coefficients(design)


def unit_phases_grid(points: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """A grid over the torus of unit phases (phi1, phi2) of the prototype, one period
    of a unit (2 pi / Npp) each, (points^2,) arrays in rad."""
    g = np.linspace(0, 2 * np.pi / PROTOTYPE_NPP, points, endpoint=False)
    p1, p2 = np.meshgrid(g, g, indexing="ij")
    return p1.ravel(), p2.ravel()


def recover(c: np.ndarray, sset: SpringSet, weight: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
    """The design of the set's spring kind nearest to the coefficients c, and its
    coefficients.

    sine: ``(A, phi)`` exactly (c itself in coefficient form); adaptive: (phi1, phi2)
    from Eq. 4's inverse (exact on the disk); prototype: the unit phases minimising
    ``(c(phi) - c)^T W (c(phi) - c)`` (W = ``weight``, identity if None) by a grid over
    the torus polished with BFGS; no spring, a Fourier series or no kind: c itself
    (amplitudes and phases of a polar series). Returns (design, coefficients of the
    design)."""
    c = np.asarray(c, dtype=float)
    spring = sset.spring
    if isinstance(spring, AdaptiveSpring) or (isinstance(spring, SineSpring) and spring.polar):
        n = sset.orders[0]
        amp, phase = float(np.hypot(c[0], c[1])), float(np.arctan2(c[1], c[0]) / n)
        if isinstance(spring, SineSpring):
            design = np.array([amp, phase])
        else:
            unit = spring.unit_amplitude
            design = np.array(adaptive_phases(min(amp, 2 * unit), phase, unit, n))
        return design, spring.coefficients(design)
    if isinstance(spring, FourierSeriesSpring) and spring.polar:
        a, b = c[0::2], c[1::2]
        design = np.ravel(np.column_stack([np.hypot(a, b),
                                           np.arctan2(b, a) / np.asarray(spring.orders)]))
        return design, spring.coefficients(design)
    if not isinstance(spring, PrototypeSpring):
        return c.copy(), c.copy()
    w = np.eye(c.size) if weight is None else np.asarray(weight, float)
    p1, p2 = unit_phases_grid()
    cand = np.stack([spring.coefficients(np.array([a, b])) for a, b in zip(p1, p2, strict=True)])
    diff = cand - c
    start = int(np.argmin(np.einsum("ij,jk,ik->i", diff, w, diff)))

    def misfit(p: np.ndarray) -> float:
        d = spring.coefficients(p) - c
        return float(d @ w @ d)

    best = minimize(misfit, np.array([p1[start], p2[start]]), method="BFGS")
    design = best.x if best.fun <= misfit(np.array([p1[start], p2[start]])) else np.array(
        [p1[start], p2[start]])
    return design, spring.coefficients(design)
