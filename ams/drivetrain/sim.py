"""One fixed-step zero-order-hold simulator for every model of the package.

A model is a CasADi function ``rhs(x[nx], u[nu], p[np]) -> dx[nx]`` (SI units of
the model; the drivetrain's reduced ODE of Eq. 5a is ``drivetrain.model_functions
(...).f_red``). The control ``u_k`` is held constant over ``[k Ts, (k+1) Ts)``
(zero-order hold, as the drive applies it and as the OCP of Eq. 7 assumes); inside
a sample the state is advanced by the classical fourth-order Runge-Kutta method
with ``substeps`` equal substeps (local error O(h^5), global O(h^4) with
``h = Ts / substeps``).

Two ways to drive it:

* open loop -- a given control sequence (steps, nu): the one-sample map is
  unrolled over the horizon by CasADi's ``mapaccum`` and evaluated in one call;
* closed loop -- ``controller(k, y_k)`` is called at every sample with the
  measurement ``y_k = measure(x_k)`` (default: the state itself) and returns
  ``u_k``; this is how a digital controller running at the sample rate sees a
  continuous plant.

The one-sample map is built once per (rhs, Ts, substeps, method) and cached.
"""

from __future__ import annotations

import ctypes
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..core import jit
from ..core.checks import check_instance, check_integer, check_number, check_vector

METHODS = ("rk4",)
#: Most RK4 substeps per sample (the one-sample map is unrolled; beyond this, use a
#: shorter sample time).
MAX_SUBSTEPS = 64

#: The cached one-sample maps, keyed by (id(rhs), Ts, substeps, method, compiled);
#: each entry keeps its rhs alive so that the id cannot be reused.
_STEPS: dict[tuple, tuple[ca.Function, ca.Function]] = {}
_ACCUMULATED: dict[tuple, ca.Function] = {}


@dataclass(frozen=True)
class SimResult:
    """A simulation on the sample grid: ``time`` (steps+1,) in s, ``states``
    (steps+1, nx) at the sample instants, ``controls`` (steps,) for a single input
    or (steps, nu), the zero-order-hold inputs, and ``measurements`` (steps, ny),
    what the controller saw at ``t_k`` (the states for open loop without
    ``measure``)."""

    time: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    measurements: np.ndarray

    @property
    def steps(self) -> int:
        """Number of samples simulated."""
        return int(self.controls.shape[0])


# ------------------------------------------------------------------ one sample
def _diverged(states: np.ndarray, ts: float, substeps: int) -> None:
    """ValueError if the integration blew up (the sample is too coarse for the model)."""
    finite = np.all(np.isfinite(states), axis=1)
    if not np.all(finite):
        k = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"the simulation diverged at sample {k}: sample_time = {ts!r} s with "
                         f"{substeps} substeps is too coarse for this model (use a shorter "
                         f"sample_time or more substeps)")


def _sizes(rhs: ca.Function) -> tuple[int, int, int]:
    """(nx, nu, np) of a model ``rhs(x, u[, p]) -> dx``; ValueError for another shape."""
    if rhs.n_in() not in (2, 3) or rhs.n_out() < 1:
        raise ValueError(f"rhs must map (x, u[, p]) -> dx, got {rhs.n_in()} inputs")
    nx = rhs.numel_in(0)
    if rhs.numel_out(0) != nx:
        raise ValueError(f"rhs returns {rhs.numel_out(0)} derivatives for {nx} states")
    return nx, rhs.numel_in(1), rhs.numel_in(2) if rhs.n_in() == 3 else 0


def step_function(rhs: ca.Function, sample_time: float, substeps: int = 8,
                  method: str = "rk4", compile: bool = False) -> ca.Function:
    """The one-sample map ``F(x, u, p) -> x(t + Ts)`` of ``rhs`` with u held constant,
    by ``substeps`` classical RK4 steps of ``Ts / substeps`` s. Built once per
    (rhs, Ts, substeps, method, compile), then cached; ``compile=True`` returns the
    same map compiled to C (:func:`ams.core.jit.compile_function`; the CasADi map if
    no C compiler is found)."""
    check_instance("rhs", rhs, ca.Function)
    ts = check_number("sample_time (s)", sample_time)
    m = check_integer("substeps", substeps, 1, MAX_SUBSTEPS)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    return _step(rhs, ts, m, method, bool(compile))


def _step(rhs: ca.Function, ts: float, m: int, method: str = "rk4",
          compile: bool = False) -> ca.Function:
    """:func:`step_function` of checked arguments."""
    nx, nu, npar = _sizes(rhs)
    key = (id(rhs), ts, m, method, compile)
    if key in _STEPS:
        return _STEPS[key][1]
    if compile:
        step = jit.compile_function(_step(rhs, ts, m, method))
        _STEPS[key] = (rhs, step)
        return step
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", nu)
    p = ca.SX.sym("p", npar)

    def f(xs: ca.SX) -> ca.SX:
        return rhs(xs, u, p) if rhs.n_in() == 3 else rhs(xs, u)

    h = ts / m
    xs = x
    for _ in range(m):
        k1 = f(xs)
        k2 = f(xs + h / 2 * k1)
        k3 = f(xs + h / 2 * k2)
        k4 = f(xs + h * k3)
        xs = xs + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    step = ca.Function(f"zoh_{rhs.name()}_{m}", [x, u, p], [xs], ["x", "u", "p"], ["xf"])
    _STEPS[key] = (rhs, step)
    return step


def _accumulated(step: ca.Function, steps: int) -> ca.Function:
    key = (id(step), steps)
    if key not in _ACCUMULATED:
        _ACCUMULATED[key] = step.mapaccum(f"{step.name()}_acc", steps)
    return _ACCUMULATED[key]


# ------------------------------------------------------- compiled one-sample map
class CompiledStep:
    """The one-sample map compiled to C and called through ctypes with fixed
    buffers, without CasADi's call overhead: set ``x``, ``u``, ``p`` in place, call
    :meth:`advance`, read ``x`` (overwritten with the state one sample later)."""

    def __init__(self, step: ca.Function, library: Path) -> None:
        self.library = library
        self._lib = ctypes.CDLL(str(library))
        self._fn = getattr(self._lib, step.name())
        dptr = ctypes.POINTER(ctypes.c_double)
        self._fn.argtypes = [ctypes.POINTER(dptr), ctypes.POINTER(dptr),
                             ctypes.POINTER(ctypes.c_longlong), dptr, ctypes.c_int]
        self._fn.restype = ctypes.c_int
        self.x = np.zeros(step.numel_in(0))
        self.u = np.zeros(step.numel_in(1))
        self.p = np.zeros(step.numel_in(2))
        self._out = np.zeros(step.numel_out(0))
        self._w = np.zeros(max(step.sz_w(), 1))
        self._iw = np.zeros(max(step.sz_iw(), 1), dtype=np.int64)
        args = (dptr * max(step.sz_arg(), 3))()
        for i, buf in enumerate((self.x, self.u, self.p)):
            args[i] = buf.ctypes.data_as(dptr)
        res = (dptr * max(step.sz_res(), 1))()
        res[0] = self._out.ctypes.data_as(dptr)
        self._call = (args, res, self._iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)),
                      self._w.ctypes.data_as(dptr), 0)

    def advance(self) -> np.ndarray:
        """Advance ``x`` by one sample with the current ``u`` and ``p``; returns ``x``."""
        if self._fn(*self._call):
            raise RuntimeError(f"compiled step {self.library.name} failed")
        self.x[:] = self._out
        return self.x


_COMPILED: dict[int, tuple[ca.Function, CompiledStep | None]] = {}


def compiled_step(step: ca.Function) -> CompiledStep | None:
    """:class:`CompiledStep` of a one-sample map, compiled once by
    :func:`ams.core.jit.function_library` (cached on disk by a hash of its C source);
    None if there is no C compiler."""
    if id(step) not in _COMPILED:
        lib = jit.function_library(step)
        _COMPILED[id(step)] = (step, CompiledStep(step, lib) if lib is not None else None)
    return _COMPILED[id(step)][1]


# ------------------------------------------------------------------ simulation
def simulate(rhs: ca.Function, x0: object, sample_time: float,
             controls: np.ndarray | None = None, p: object = (), *, steps: int | None = None,
             controller: Callable[[int, np.ndarray], float | np.ndarray] | None = None,
             substeps: int = 8, measure: Callable[[np.ndarray], np.ndarray] | None = None,
             compile: bool = True) -> SimResult:
    """Simulate ``rhs`` from ``x0`` over samples of ``sample_time`` s with
    zero-order-hold inputs (module doc).

    Open loop: ``controls`` (steps,) or (steps, nu), evaluated in one ``mapaccum``
    call. Closed loop: ``controller(k, y_k) -> u_k`` with ``y_k = measure(x_k)``
    (the state if ``measure`` is None) for ``steps`` samples; the state passed to
    ``measure`` is a buffer that is overwritten at the next sample (copy it to keep
    it). ``p``: the constant parameter vector of ``rhs``. Give exactly one of
    ``controls`` and ``controller``. ``compile``: evaluate the one-sample map in C
    (:func:`.compiled_step`; a new model compiles once, then the library is reused
    from disk).
    """
    plain = step_function(rhs, sample_time, substeps)
    nx, nu, npar = _sizes(rhs)
    ts, substeps = float(sample_time), int(substeps)
    x, pv = (check_vector(name, value, size=size, min_size=0)
             for name, value, size in (("x0", x0, nx), ("p", p, npar)))
    if (controls is None) == (controller is None):
        raise ValueError("give exactly one of controls (open loop) and controller (closed loop)")
    if controls is not None:
        u = np.asarray(controls, dtype=float)
        if u.ndim == 1 and nu == 1:
            u = u[:, None]
        if u.ndim != 2 or u.shape[1] != nu or u.shape[0] < 1:
            raise ValueError(f"controls must have shape (steps, {nu}), got {np.shape(controls)}")
        if steps is not None and steps != u.shape[0]:
            raise ValueError(f"steps = {steps!r} does not match the {u.shape[0]} controls")
        if not np.all(np.isfinite(u)):
            raise ValueError("controls must be finite")
        n = u.shape[0]
        acc = _accumulated(_step(rhs, ts, substeps, compile=bool(compile)), n)
        xs = np.asarray(acc(x, u.T, np.repeat(pv[:, None], n, axis=1))).reshape(nx, n).T
        states = np.vstack([x, xs])
        _diverged(states, ts, substeps)
        seen = (np.array([np.atleast_1d(measure(s)) for s in states[:-1]])
                if measure is not None else states[:-1].copy())
        return SimResult(np.arange(n + 1) * ts, states, u[:, 0] if nu == 1 else u, seen)
    if isinstance(steps, bool) or not isinstance(steps, numbers.Integral) or steps < 1:
        raise ValueError(f"steps must be an integer >= 1 for a closed loop, got {steps!r}")
    if not callable(controller):
        raise ValueError(f"controller must be callable (k, measurement) -> u, got {controller!r}")
    n = int(steps)
    fast = compiled_step(plain) if compile else None
    if fast is None:
        fast = _CasadiStep(plain)
    fast.x[:], fast.p[:] = x, pv
    states = np.empty((n + 1, nx))
    states[0] = x
    u = np.empty((n, nu))
    ys: list[np.ndarray] = []
    for k in range(n):
        y = np.atleast_1d(measure(fast.x)) if measure is not None else fast.x.copy()
        ys.append(y)
        uk = controller(k, y)
        if isinstance(uk, float) and nu == 1:
            fast.u[0] = uk
        else:
            arr = np.asarray(uk, dtype=float).ravel()
            if arr.size != nu:
                raise ValueError(f"controller returned {uk!r} at sample {k}; expected {nu} "
                                 "value(s)")
            fast.u[:] = arr
        u[k] = fast.u
        states[k + 1] = fast.advance()
    if not np.all(np.isfinite(u)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(u), axis=1))[0])
        raise ValueError(f"controller returned a non-finite input at sample {bad}: {u[bad]}")
    _diverged(states, ts, substeps)
    return SimResult(np.arange(n + 1) * ts, states, u[:, 0] if nu == 1 else u, np.array(ys))


class _CasadiStep:
    """The interface of :class:`CompiledStep` on a CasADi function (no compiler)."""

    def __init__(self, step: ca.Function) -> None:
        self._step = step
        self.x = np.zeros(step.numel_in(0))
        self.u = np.zeros(step.numel_in(1))
        self.p = np.zeros(step.numel_in(2))

    def advance(self) -> np.ndarray:
        self.x[:] = np.asarray(self._step(self.x, self.u, self.p)).ravel()
        return self.x
