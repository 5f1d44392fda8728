"""Speed of the co-design OCP: one solve at 600 RPM (N = 2100) with the horizon's
compiled NLP library (the solver built) and with the per-stage functions mapped by
CasADi (what a first solve at a new N uses), the multistart's starts solved by fatrop
beside IPOPT (:mod:`ams.ocp.fatrop`, ratio to IPOPT against its goal), and a 5-start
multistart in 2 processes
(the first call of a fresh process included). Prints times and their ratio to the
goals (ratio <= 1 meets the goal) and the machine's load (1-minute average). Not a
test: timings depend on the machine's load."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from ams import ocp
from ams.ocp import bounds as ocp_bounds
from ams.ocp import fatrop, guess, transcription
from ams.ocp import solver as ocp_solver
from ams.springs.kinds import NoSpring

GOAL_SOLVE = 0.23  # s, one co-design solve (solver built)
GOAL_MULTISTART = 1.5  # s, 5 starts in 2 processes, repeated call
GOAL_FATROP = 0.4  # fatrop solve / IPOPT solve (same start, side by side in one process)
#: The structure-exploiting solver's goals: 5 starts in 2 processes (repeated call) and
#: the envelope sizing (timed by bench/bench_adaptive.py, not here).
GOAL_MULTISTART_FAST = 0.4  # s
GOAL_ENVELOPE_FAST = 90.0  # s


def load() -> str:
    """The 1-minute load average, for the record beside each timing."""
    return f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


def _split(stats: dict) -> tuple[float, float]:
    evals = sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_"))
    return evals, stats["wall"] - evals


#: Solves of each start: the figure is the median over the starts of each start's
#: fastest solve (the convention of Python's ``timeit``: on a shared machine other
#: processes only add time, so the fastest repeat is the best estimate of the code's
#: speed); the median of all solves is printed beside it.
REPEATS = 3


def _starts(cfg: ocp.OcpConfig, solver: ocp_solver.OcpSolver, label: str) -> float:
    """Solve the multistart's starts one by one, each :data:`REPEATS` times; print them;
    return the median over the starts of each start's fastest wall time."""
    best, walls, iters, cpus = [], [], [], []
    for d0 in guess.start_designs(cfg):
        w0 = guess.inverse_dynamics_guess(cfg, d0)
        runs = []
        for _ in range(REPEATS):
            c0 = time.process_time()
            w, stats = solver.solve(cfg, w0)
            cpus.append(time.process_time() - c0)
            runs.append(stats["wall"])
        walls += runs
        best.append(min(runs))
        iters.append(stats["iter_count"])
        evals, rest = _split(stats)
        print(f"  start p0 = ({d0[0]:.2f}, {d0[1]:.2f}): fastest of {REPEATS} "
              f"{min(runs):.3f} s (slowest {max(runs):.3f} s), {stats['iter_count']} it, "
              f"function evaluations {evals:.3f} s, IPOPT + linear solver {rest:.3f} s, "
              f"cost {stats['cost']:.12f}")
    med = float(np.median(best))
    print(f"co-design solve, {label} (median over {len(best)} starts of the fastest of "
          f"{REPEATS}): {med:.3f} s wall (median of all {len(walls)} solves "
          f"{np.median(walls):.3f} s, {np.median(cpus):.3f} s CPU), {np.median(iters):.0f} it"
          f" -> ratio to goal {med / GOAL_SOLVE:.2f} ({load()})")
    return med


def _fatrop_split(stats: dict) -> tuple[float, float]:
    """fatrop's function evaluations and search direction (its Riccati recursion), s."""
    times = stats["fatrop"]
    evals = sum(v for k, v in times.items() if k.startswith("eval_") and k.endswith("_time"))
    return evals, times["compute_sd_time"]


def _ipopt_split(cfg: ocp.OcpConfig, solver: ocp_solver.OcpSolver, w0: np.ndarray
                 ) -> tuple[float, float, float]:
    """IPOPT's own timing statistics of one solve from w0 (wall s): function
    evaluations, linear algebra (its primal-dual system solves: MUMPS' factorisations
    and back-solves) and the rest of the algorithm."""
    assert solver.nlp is not None
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "ipopt.txt"
        timed = ca.nlpsol("ams_ocp_timed", "ipopt", solver.nlp.nlp, dict(
            ocp_solver.IPOPT_OPTIONS, grad_f=solver.nlp.grad_f, jac_g=solver.nlp.jac_g,
            hess_lag=solver.nlp.hess_lag, **{"ipopt.output_file": str(out),
                                             "ipopt.file_print_level": 3,
                                             "ipopt.print_timing_statistics": "yes"}))
        lbw, ubw = transcription.variable_bounds(cfg, solver.layout)
        lbg, ubg = ocp_bounds.constraint_bounds(cfg)
        timed(x0=np.clip(w0, lbw, ubw), lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg,
              p=transcription.nlp_parameters(cfg))
        text = out.read_text()

    def wall(label: str) -> float:
        found = re.search(rf"{label}\.*:.*wall:\s*([0-9.]+)\)", text)
        return float(found.group(1)) if found else float("nan")

    total, evals, linear = (wall(k) for k in ("OverallAlgorithm", "Function Evaluations",
                                              "PDSystemSolverTotal"))
    return evals, linear, total - evals - linear


def side_by_side(cfg: ocp.OcpConfig, ipopt: ocp_solver.OcpSolver) -> float:
    """The multistart's starts solved by IPOPT and by fatrop in turn (:data:`REPEATS`
    times each, interleaved, so that both see the same load); print both solvers'
    time split, iterations and optima; return the ratio of the medians of each
    start's fastest solve (fatrop / IPOPT)."""
    t0 = time.perf_counter()
    fat = fatrop.fatrop_solver_for(cfg)
    print(f"fatrop solver build: {time.perf_counter() - t0:.1f} s (library compiled once per "
          f"horizon and cached; CasADi's fatrop set-up of the {cfg.n} stages is paid per "
          f"process) ({load()})")
    best: dict[str, list[float]] = {"ipopt": [], "fatrop": []}
    for d0 in guess.start_designs(cfg):
        w0 = guess.inverse_dynamics_guess(cfg, d0)
        runs: dict[str, list[tuple[float, np.ndarray, dict]]] = {"ipopt": [], "fatrop": []}
        for _ in range(REPEATS):
            for name, solver in (("ipopt", ipopt), ("fatrop", fat)):
                w, stats = solver.solve(cfg, w0)
                runs[name].append((stats["wall"], w, stats))
        (t_i, w_i, s_i), (t_f, w_f, s_f) = (min(runs[n], key=lambda r: r[0]) for n in best)
        best["ipopt"].append(t_i)
        best["fatrop"].append(t_f)
        ev_i, la_i, other_i = _ipopt_split(cfg, ipopt, w0)
        ev_f, sd_f = _fatrop_split(s_f)
        other_f = s_f["wall"] - ev_f - sd_f
        d_rel = np.max(np.abs(w_f[:2] - w_i[:2]) / np.abs(w_i[:2]))
        print(f"  start p0 = ({d0[0]:.2f}, {d0[1]:.2f}): IPOPT {t_i:.3f} s, "
              f"{s_i['iter_count']} it (one more solve: evaluations {ev_i:.3f} s, linear algebra "
              f"{la_i:.3f} s, other {other_i:.3f} s)"
              f" | fatrop {t_f:.3f} s, {s_f['iter_count']} it (evaluations "
              f"{ev_f:.3f} s, search direction {sd_f:.3f} s, other {other_f:.3f} s) | cost "
              f"rel. diff {abs(s_f['cost'] / s_i['cost'] - 1):.1e}, design {d_rel:.1e}")
    ratio = float(np.median(best["fatrop"]) / np.median(best["ipopt"]))
    print(f"co-design solve, fatrop vs IPOPT side by side (median over the starts of the "
          f"fastest of {REPEATS}): {np.median(best['fatrop']):.3f} s vs "
          f"{np.median(best['ipopt']):.3f} s, ratio {ratio:.2f} -> ratio to goal "
          f"({GOAL_FATROP}) {ratio / GOAL_FATROP:.2f} ({load()})")
    return ratio


def main() -> None:
    cfg = ocp.OcpConfig()
    dconf = dataclasses.replace(cfg.drivetrain(), theta_init=0.0)
    t0 = time.perf_counter()
    solver = ocp_solver.build_solver(cfg.n, cfg.sample_time, dconf, None, "horizon")
    print(f"build with the horizon's library: {time.perf_counter() - t0:.3f} s (N = {cfg.n},"
          f" {solver.layout.n_w} variables; compiled once per horizon and stage structure,"
          f" about 1.5 s, then loaded from .cache/ams_jit)")
    _starts(cfg, solver, "horizon's compiled library")
    side_by_side(cfg, solver)
    none = dataclasses.replace(cfg, spring=NoSpring())
    w, stats = solver.solve(none, guess.inverse_dynamics_guess(none, np.zeros(2)))
    print(f"no-spring solve (same solver, design fixed by bounds): {stats['wall']:.3f} s,"
          f" {stats['iter_count']} it")
    mapped = ocp_solver.build_solver(cfg.n, cfg.sample_time, dconf, None, "stage")
    _starts(cfg, mapped, "per-stage library mapped over N (a first solve at a new N)")

    # The first multistart of a process pays for everything: this process builds its
    # solver while the worker process starts, imports ams and builds its own (see
    # ams.ocp._multistart_shared). Measured in a fresh interpreter, so that nothing
    # built above is reused; imports (before the clock starts) are not part of it.
    firsts, repeats = zip(*(_fresh_multistart() for _ in range(3)), strict=True)
    for label, wall in (("first call in a fresh process, solver build + worker start-up"
                         " included", float(np.median(firsts))),
                        ("repeated call in that process, solvers and worker warm",
                         float(np.median(repeats)))):
        print(f"5-start multistart, 2 processes ({label}; median of 3): {wall:.3f} s"
              f" -> ratio to goal {wall / GOAL_MULTISTART:.2f}, to the structure-exploiting"
              f" goal ({GOAL_MULTISTART_FAST} s) {wall / GOAL_MULTISTART_FAST:.2f} ({load()})")
    t0 = time.perf_counter()
    ocp.solve(cfg, n_jobs=1)
    wall = time.perf_counter() - t0
    print(f"5-start multistart, 1 process: {wall:.3f} s -> ratio {wall / GOAL_MULTISTART:.2f}"
          f" ({load()})")
    print(f"envelope sizing: goal {GOAL_ENVELOPE_FAST:.0f} s with a structure-exploiting solver;"
          f" not run here (bench/bench_adaptive.py times it, with IPOPT, against its own goal)")


_FRESH = """
import json, time
from ams import ocp
cfg = ocp.OcpConfig()
t0 = time.perf_counter()
ocp.solve(cfg, n_jobs=2)
t1 = time.perf_counter()
ocp.solve(cfg, n_jobs=2)
t2 = time.perf_counter()
print(json.dumps([t1 - t0, t2 - t1]))
"""


def _fresh_multistart() -> tuple[float, float]:
    """Wall times (s) of the first and the second 2-process multistart in a new
    Python process."""
    out = subprocess.run([sys.executable, "-c", _FRESH], check=True, capture_output=True,
                         text=True)
    first, repeat = json.loads(out.stdout.strip().splitlines()[-1])
    return float(first), float(repeat)


if __name__ == "__main__":
    main()
