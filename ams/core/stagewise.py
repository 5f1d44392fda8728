"""A stage-wise NLP with exact sparse derivatives assembled from small per-stage
functions (the fast path of the co-design OCP, Eq. 7).

A multiple-shooting problem is a sum of stages: stage k sees a short local vector
``v_k = w[index[k]]`` of the global decision vector w (its states, control,
neighbour state and the design), a row ``data[:, k]`` of constant numbers and the
global parameters P, and contributes a cost ``l_k`` and constraints ``g_k``:

    f(w) = sum_k l_k(v_k),     g(w) = [g_0(v_0); g_1(v_1); ...].

The Jacobian of g and the Hessian of the Lagrangian are then block-sparse with
blocks that are the *local* Jacobian and Hessian of one stage. We form those as
small SX functions, map them over the horizon and scatter their nonzeros into
the global sparsity pattern with one constant sparse matrix (which also sums the
entries that several stages share, e.g. the design). This is exact (no
approximation), and much cheaper than differentiating the whole expression graph.

A cost that is simple on the whole vector (a quadratic in the controls) can be
given as a global ``objective`` instead: it is evaluated and differentiated on w
directly, which is much cheaper than mapping it stage by stage (a stage cost that is
structurally zero is not evaluated at all).

Compiled to C (:mod:`ams.core.jit`, libraries cached on disk), in two granularities:

* ``"stage"``: the per-stage functions, once per stage structure
  (:func:`structure_key`; the horizon is not part of the key, so one library serves
  every N), mapped over the horizon by CasADi (MX);
* ``"horizon"``: the whole mapped NLP functions (f, g, gradient, Jacobian, Lagrangian
  Hessian) of one horizon, keyed by :func:`horizon_key` (longer to compile, faster to
  evaluate).

:func:`build` checks its arguments; the keys and :func:`compile_horizon_later` take
arguments :func:`build` has accepted.
"""

from __future__ import annotations

import hashlib
import inspect
import sys
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from . import jit
from .checks import check_finite, check_instance, check_integer
from .jit import JIT_DIR as JIT_DIR
from .jit import compile_function

#: Name of the per-horizon library (its file name adds a hash of :func:`horizon_key`).
HORIZON_LIBRARY = "ams_horizon"
_NAMES = ("ams_nlp_f", "ams_nlp_g", "ams_grad_f", "ams_jac_g", "ams_hess_lag")


@dataclass
class StagewiseNlp:
    """The pieces nlpsol needs: the NLP dict and the user derivative functions.

    nlp: ``{"x": w, "p": P, "f": f, "g": g}`` (MX); grad_f: ``(x, p) -> (f, grad_f_x)``;
    jac_g: ``(x, p) -> (0, jac_g_x)`` (the slot of g is zeros, see ``_assemble``);
    hess_lag: ``(x, p, lam_f, lam_g) -> triu(hess)``; n_w, n_g, n_par sizes;
    compiled: ``"none"``, ``"stage"`` or ``"horizon"`` (see the module docstring);
    library: the per-horizon library's path (compiled or not yet).
    """

    nlp: dict
    grad_f: ca.Function
    jac_g: ca.Function
    hess_lag: ca.Function
    n_w: int
    n_g: int
    n_par: int
    compiled: str = "none"
    library: str = ""


def structure_key(stage: ca.Function, n_par: int) -> str:
    """A hash of everything that determines the per-stage functions :func:`build`
    compiles (the stage function's expression graph, the number of parameters, the
    CasADi version and the source of this module): compiled libraries are looked up
    by it without generating their C source first (which takes most of a build). The
    horizon is not part of it: one library serves every N."""
    h = hashlib.sha256()
    for part in (stage.serialize(), ca.__version__,  # type: ignore[attr-defined]
                 inspect.getsource(sys.modules[__name__]),
                 inspect.getsource(jit), f"{n_par}"):
        h.update(part.encode())
    return h.hexdigest()


def horizon_key(stage: ca.Function, index: np.ndarray, n_w: int, data: np.ndarray, n_par: int,
                objective: Callable[[ca.MX, ca.MX], ca.MX] | None = None) -> str:
    """A hash of everything that determines the NLP functions of one horizon (the
    stage structure, the index and data arrays, n_w and the global objective's
    expression graph): the content key of the per-horizon library."""
    h = hashlib.sha256(structure_key(stage, n_par).encode())
    index, data = np.ascontiguousarray(index, dtype=np.int64), np.ascontiguousarray(
        data, dtype=float)
    for arr in (index, data):
        h.update(repr(arr.shape).encode())
        h.update(arr.tobytes())
    h.update(f"n_w={n_w}".encode())
    if objective is not None:
        w, p = ca.MX.sym("w", n_w), ca.MX.sym("P", n_par)
        h.update(ca.Function("obj", [w, p], [objective(w, p)]).serialize().encode())
    return h.hexdigest()


def _scatter(rows: np.ndarray, cols: np.ndarray, keep: np.ndarray, nrow: int, ncol: int
             ) -> tuple[ca.Sparsity, ca.DM]:
    """Global sparsity of the kept triplets and the (nnz x n_triplets) 0/1 matrix
    that sums each triplet's value into its nonzero."""
    kr, kc = rows[keep], cols[keep]
    sp, mapping = ca.Sparsity.triplet(nrow, ncol, kr.tolist(), kc.tolist(), True)
    src = np.flatnonzero(keep)
    summer = ca.DM(ca.Sparsity.triplet(sp.nnz(), rows.size, list(mapping), src.tolist()),
                   np.ones(src.size))
    return sp, summer


def _assemble(stage: ca.Function, index: np.ndarray, n_w: int, data: np.ndarray, n_par: int,
              compile_stage: bool, objective: Callable[[ca.MX, ca.MX], ca.MX] | None
              ) -> tuple[ca.Function, ...]:
    """The five NLP functions of one horizon (named as in ``_NAMES``), the per-stage
    pieces mapped over it (compiled to C per stage structure if ``compile_stage``)."""
    n_stage, n_loc = index.shape
    n_gs = stage.size1_out(1)
    v = ca.SX.sym("v", n_loc)
    d = ca.SX.sym("d", stage.size1_in(1))
    par = ca.SX.sym("P", n_par)
    sigma = ca.SX.sym("sigma")
    lam = ca.SX.sym("lam", n_gs)
    l_k, g_k = stage(v, d, par)
    has_cost = not l_k.is_zero()
    grad = ca.jacobian(l_k, v).T  # structurally sparse (empty for a zero stage cost)
    jac = ca.jacobian(g_k, v)
    hess = ca.hessian(sigma * l_k + ca.dot(lam, g_k), v)[0]
    gsp, jsp, hsp = grad.sparsity(), jac.sparsity(), hess.sparsity()
    nz: Any = ca.vertcat  # of the nonzeros (SXElem) of one matrix
    cse = {"cse": True}  # common subexpressions evaluated once
    f_stage = ca.Function("ams_stage", [v, d, par], [l_k, g_k], cse)
    f_grad = ca.Function("ams_stage_grad", [v, d, par], [nz(*grad.nonzeros())], cse)
    f_jac = ca.Function("ams_stage_jac", [v, d, par], [nz(*jac.nonzeros())], cse)
    f_hess = ca.Function("ams_stage_hess", [v, d, par, sigma, lam],
                         [nz(*hess.nonzeros())], cse)
    if compile_stage:
        key = structure_key(stage, n_par)
        f_stage = compile_function(f_stage, reverse=True, key=key)
        f_grad, f_jac, f_hess = (compile_function(fn, key=key) for fn in (f_grad, f_jac, f_hess))

    # gradient of the cost: entry index[k, j] (summed over the stages that share it)
    gr, _ = (np.asarray(a, dtype=int) for a in gsp.get_triplet())
    g_rows = index[:, gr].ravel()
    grad_sp, grad_sum = _scatter(g_rows, np.zeros_like(g_rows), np.ones(g_rows.size, bool),
                                 n_w, 1)
    # global triplets of the Jacobian: row k*n_gs + i, column index[k, j]
    jr, jc = (np.asarray(a, dtype=int) for a in jsp.get_triplet())
    k = np.arange(n_stage)[:, None]
    j_rows = (k * n_gs + jr[None, :]).ravel()
    j_cols = index[:, jc].ravel()
    jac_sp, jac_sum = _scatter(j_rows, j_cols, np.ones(j_rows.size, bool), n_stage * n_gs, n_w)
    # Hessian: keep the upper triangle of the global matrix (duplicates are summed)
    hr, hc = (np.asarray(a, dtype=int) for a in hsp.get_triplet())
    h_rows = index[:, hr].ravel()
    h_cols = index[:, hc].ravel()
    hess_sp, hess_sum = _scatter(h_rows, h_cols, h_rows <= h_cols, n_w, n_w)

    w = ca.MX.sym("w", n_w)
    p_mx = ca.MX.sym("P", n_par)
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", n_stage * n_gs)
    local = ca.reshape(w[index.ravel().tolist()], n_loc, n_stage)
    dmat = ca.DM(np.asarray(data, dtype=float).reshape(-1, n_stage))
    pars = ca.repmat(p_mx, 1, n_stage)
    l_all, g_all = f_stage.map(n_stage)(local, dmat, pars)
    g = ca.vec(g_all)
    jac_nz = ca.vec(f_jac.map(n_stage)(local, dmat, pars))
    hess_nz = ca.vec(f_hess.map(n_stage)(local, dmat, pars, ca.repmat(lam_f, 1, n_stage),
                                         ca.reshape(lam_g, n_gs, n_stage)))
    hess_total = ca.MX(hess_sp, ca.mtimes(hess_sum, hess_nz))
    f: Any = ca.sum2(l_all) if has_cost else ca.MX(0)
    grad_w: Any = ca.MX.zeros(n_w, 1)
    if gr.size:
        grad_nz = ca.vec(f_grad.map(n_stage)(local, dmat, pars))
        grad_w = ca.densify(ca.MX(grad_sp, ca.mtimes(grad_sum, grad_nz)))
    if objective is not None:
        f_obj = objective(w, p_mx)
        f = f + f_obj
        grad_w = grad_w + ca.gradient(f_obj, w)
        hess_total = hess_total + lam_f * ca.triu(ca.hessian(f_obj, w)[0])
    jac_total = ca.MX(jac_sp, ca.mtimes(jac_sum, jac_nz))
    return (ca.Function(_NAMES[0], [w, p_mx], [f], ["x", "p"], ["f"]),
            ca.Function(_NAMES[1], [w, p_mx], [g], ["x", "p"], ["g"]),
            ca.Function(_NAMES[2], [w, p_mx], [f, ca.densify(grad_w)], ["x", "p"],
                        ["f", "grad_f_x"]),
            # g is not computed here (zeros): CasADi's IPOPT interface asks this function
            # for the Jacobian only and takes g from the g function (the solves are the
            # same to every digit), so computing it again would only cost time
            ca.Function(_NAMES[3], [w, p_mx], [ca.MX.zeros(g.sparsity()), jac_total],
                        ["x", "p"], ["g", "jac_g_x"]),
            ca.Function(_NAMES[4], [w, p_mx, lam_f, lam_g], [hess_total],
                        ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"]))


def build(stage: ca.Function, index: np.ndarray, n_w: int, data: np.ndarray,
          n_par: int, compile: bool | str = False,
          objective: Callable[[ca.MX, ca.MX], ca.MX] | None = None) -> StagewiseNlp:
    """Assemble a stage-wise NLP (the discrete-time problem of Eq. 7) from one
    stage function.

    stage: SX function ``(v[n_loc], d[n_d], P[n_par]) -> (l[1], g[n_gs])``;
    index: integer array ``(N, n_loc)``, the positions of v_k in w; data: array
    ``(n_d, N)`` of per-stage constants; n_w: size of w. ``objective``: optionally a
    global cost ``f(w, P)`` written on MX symbols (for example a quadratic in the
    controls), evaluated and differentiated directly on w instead of stage by stage;
    it is added to the stages' costs. Returns the NLP and its exact sparse ``grad_f``,
    ``jac_g`` and ``hess_lag``.

    ``compile``: False (CasADi's virtual machines), ``"stage"`` (per-stage C,
    mapped), ``"horizon"`` (the whole NLP functions of this horizon in C, compiled
    now unless cached) or True (the horizon's library if it is cached, else
    ``"stage"``). The per-horizon library's evaluation needs no derivative of f or g:
    give nlpsol ``calc_lam_p=False``.
    """
    if compile not in (False, True, "stage", "horizon"):
        raise ValueError(f"compile must be False, True, 'stage' or 'horizon', got {compile!r}")
    check_instance("stage", stage, ca.Function)
    n_w, n_par = check_integer("n_w", n_w, 1, 10**8), check_integer("n_par", n_par, 0, 10**6)
    if n_par != stage.size1_in(2):
        raise ValueError(f"n_par = {n_par} must be the stage's parameter count {stage.size1_in(2)}")
    raw = check_finite("index", index)
    index = raw.astype(int)
    if index.ndim != 2 or index.size == 0 or np.any(index != raw) or index.min() < 0 \
            or index.max() >= n_w or index.shape[1] != stage.size1_in(0):
        raise ValueError(f"index must be an (N, {stage.size1_in(0)}) array of integers in "
                         f"[0, n_w = {n_w}), got {index.shape} entries {raw.ravel()[:4]}...")
    check_finite("data", data)
    library = ""
    fns: Any = None
    if compile in (True, "horizon"):
        key = horizon_key(stage, index, n_w, data, n_par, objective)
        library = str(jit.library_path(HORIZON_LIBRARY, key))
        fns = jit.load_library(Path(library), _NAMES)
        if fns is None and compile == "horizon":
            fns = jit.compile_library(_assemble(stage, index, n_w, data, n_par, False,
                                                objective), HORIZON_LIBRARY, key)
    if fns is not None:
        mode = "horizon"
    else:
        fns = _assemble(stage, index, n_w, data, n_par, compile is not False, objective)
        mode = "none" if compile is False else "stage"
    w, p_mx = ca.MX.sym("w", n_w), ca.MX.sym("P", n_par)
    nlp = {"x": w, "p": p_mx, "f": fns[0](w, p_mx), "g": fns[1](w, p_mx)}
    return StagewiseNlp(nlp=nlp, grad_f=fns[2], jac_g=fns[3], hess_lag=fns[4], n_w=n_w,
                        n_g=fns[1].size1_out(0), n_par=n_par, compiled=mode, library=library)


_BACKGROUND = ThreadPoolExecutor(max_workers=1, thread_name_prefix="ams_horizon")


def compile_horizon_later(stage: ca.Function, index: np.ndarray, n_w: int, data: np.ndarray,
                          n_par: int, objective: Callable[[ca.MX, ca.MX], ca.MX] | None = None
                          ) -> Future:
    """Compile the per-horizon library of :func:`build` (``compile="horizon"``) in a
    background thread (the C compiler runs as its own process, so it overlaps with
    solves in this one). The future's result is the horizon's :class:`StagewiseNlp`,
    or None if another process has claimed that build (:func:`ams.core.jit.claim`; its
    library appears on disk when done) or there is no C compiler."""
    index = np.asarray(index, dtype=int)

    def job() -> StagewiseNlp | None:
        key = horizon_key(stage, index, n_w, data, n_par, objective)
        lib = jit.library_path(HORIZON_LIBRARY, key)
        if not lib.exists():
            if not jit.claim(lib):
                return None
            try:
                jit.compile_library(_assemble(stage, index, n_w, data, n_par, False, objective),
                                    HORIZON_LIBRARY, key)
            finally:
                lib.with_suffix(".claim").unlink(missing_ok=True)
        nlp = build(stage, index, n_w, data, n_par, True, objective)
        return nlp if nlp.compiled == "horizon" else None

    return _BACKGROUND.submit(job)
