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
import hashlib
import numbers
import os
import shutil
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..core.stagewise import JIT_DIR

__all__ = ["MAX_SUBSTEPS", "METHODS", "CompiledStep", "SimResult", "compiled_step", "simulate",
           "step_function"]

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


# ------------------------------------------------------------------ validation
def _check_sample_time(sample_time: float) -> float:
    if isinstance(sample_time, bool) or not isinstance(sample_time, numbers.Real):
        raise ValueError(f"sample_time must be a positive number of seconds, got {sample_time!r}")
    ts = float(sample_time)
    if not (np.isfinite(ts) and ts > 0):
        raise ValueError(f"sample_time must be positive and finite (s), got {sample_time!r}")
    return ts


def _check_substeps(substeps: int) -> int:
    if (isinstance(substeps, bool) or not isinstance(substeps, numbers.Integral)
            or not 1 <= substeps <= MAX_SUBSTEPS):
        raise ValueError(f"substeps must be an integer in [1, {MAX_SUBSTEPS}], got {substeps!r}")
    return int(substeps)


def _check_diverged(states: np.ndarray, ts: float, substeps: int) -> None:
    """ValueError if the integration blew up (the sample is too coarse for the model)."""
    finite = np.all(np.isfinite(states), axis=1)
    if not np.all(finite):
        k = int(np.flatnonzero(~finite)[0])
        raise ValueError(f"the simulation diverged at sample {k}: sample_time = {ts!r} s with "
                         f"{substeps} substeps is too coarse for this model (use a shorter "
                         f"sample_time or more substeps)")


def _check_rhs(rhs: ca.Function) -> tuple[int, int, int]:
    if not isinstance(rhs, ca.Function):
        raise ValueError(f"rhs must be a casadi.Function (x, u, p) -> dx, got {type(rhs)!r}")
    if rhs.n_in() not in (2, 3) or rhs.n_out() < 1:
        raise ValueError(f"rhs must map (x, u[, p]) -> dx, got {rhs.n_in()} inputs")
    nx = rhs.numel_in(0)
    if rhs.numel_out(0) != nx:
        raise ValueError(f"rhs returns {rhs.numel_out(0)} derivatives for {nx} states")
    return nx, rhs.numel_in(1), rhs.numel_in(2) if rhs.n_in() == 3 else 0


def _vector(value: object, size: int, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a vector of {size} numbers, got {value!r}") from exc
    if v.size != size:
        raise ValueError(f"{name} must have {size} entries, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


# ------------------------------------------------------------------ one sample
def step_function(rhs: ca.Function, sample_time: float, substeps: int = 8,
                  method: str = "rk4", compile: bool = False) -> ca.Function:
    """The one-sample map ``F(x, u, p) -> x(t + Ts)`` of ``rhs`` with u held constant,
    by ``substeps`` classical RK4 steps of ``Ts / substeps`` s. Built once per
    (rhs, Ts, substeps, method, compile), then cached; ``compile=True`` returns the
    same map compiled to C (:func:`compiled_step`; the CasADi map if no C compiler
    is found)."""
    ts = _check_sample_time(sample_time)
    m = _check_substeps(substeps)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    nx, nu, npar = _check_rhs(rhs)
    key = (id(rhs), ts, m, method, bool(compile))
    if key in _STEPS:
        return _STEPS[key][1]
    if compile:
        plain = step_function(rhs, ts, m, method)
        fast = compiled_step(plain)
        step = ca.external(plain.name(), str(fast.library)) if fast is not None else plain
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
    buffers (a CasADi call from Python costs some 20-50 us, this about 2 us): set
    ``x``, ``u``, ``p`` in place, call :meth:`advance`, read ``x`` (overwritten
    with the state one sample later)."""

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
    """:class:`CompiledStep` of a one-sample map (C source generated by CasADi,
    compiled once with the system C compiler, cached under ``.cache/ams_jit`` by a
    hash of the source); None if there is no C compiler."""
    if id(step) in _COMPILED:
        return _COMPILED[id(step)][1]
    cc = shutil.which("gcc") or shutil.which("cc")
    compiled = None
    if cc is not None:
        cg = ca.CodeGenerator(f"{step.name()}.c", {"with_header": False})
        cg.add(step)
        source = cg.dump()
        digest = hashlib.sha256(source.encode()).hexdigest()[:16]
        JIT_DIR.mkdir(parents=True, exist_ok=True)
        lib = JIT_DIR / f"{step.name()}_{digest}.so"
        if not lib.exists():
            src = lib.with_suffix(f".{os.getpid()}.c")
            src.write_text(source)
            tmp = lib.with_suffix(f".{os.getpid()}.tmp")
            subprocess.run([cc, "-O2", "-fPIC", "-shared", str(src), "-o", str(tmp), "-lm"],
                           check=True, capture_output=True)
            tmp.replace(lib)
            src.unlink()
        compiled = CompiledStep(step, lib)
    _COMPILED[id(step)] = (step, compiled)
    return compiled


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
    (:func:`compiled_step`; a new model compiles once, in a second or two, then
    the library is reused from disk).
    """
    nx, nu, npar = _check_rhs(rhs)
    ts = _check_sample_time(sample_time)
    plain = step_function(rhs, ts, substeps)
    x = _vector(x0, nx, "x0")
    pv = _vector(p, npar, "p")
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
        acc = _accumulated(step_function(rhs, ts, substeps, compile=compile), n)
        xs = np.asarray(acc(x, u.T, np.repeat(pv[:, None], n, axis=1))).reshape(nx, n).T
        states = np.vstack([x, xs])
        _check_diverged(states, ts, substeps)
        ys = (np.array([np.atleast_1d(measure(s)) for s in states[:-1]])
              if measure is not None else states[:-1].copy())
        return SimResult(np.arange(n + 1) * ts, states, u[:, 0] if nu == 1 else u, ys)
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
    _check_diverged(states, ts, substeps)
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
