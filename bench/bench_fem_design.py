"""Speed of the FE component design against its goals (run with ``make bench``).

* one candidate evaluation (36 angles, nonlinear M-19 / 42H, the design mesh, whose torque
  error is checked pointwise against a three times finer mesh) <= 0.5 s (median of 5);
* a 91-angle nonlinear torque curve of the verification spring with the second-order
  amplitude within 0.05 % of the fine reference <= 1.5 s;
* the NOMAD design run from the smart start <= 180 s wall per 100 evaluations on 2 cores
  (read from the result cache: it is the run that made the cached design; rerun with
  ``python -m ams reproduce component_design``), with FEMM's cost for the same work;
* the converged design: its best match moves by at most ``PLATEAU_PP`` over the last
  quarter of its evaluations (cached; also the run without the magnet budget).

The machine's load (``os.getloadavg``) is printed first: timings on a shared machine are
upper bounds.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from ams.fem.design import cost as dc
from ams.fem.mesh import MeshSpec, build_mesh
from ams.fem.solver import prepare
from ams.fem.torque import torque_curve
from ams.results import component_design as cd
from ams.results.fem import verification as fv

GOAL_EVAL = 0.5  # s per candidate (36 angles; the 0.08 s goal: bench_fem_candidate.py)
GOAL_ACCURACY = 0.5  # % pointwise torque error of the design mesh
GOAL_CURVE = 1.5  # s per 91-angle curve
GOAL_A2 = 0.05  # % error of the second-order amplitude
GOAL_RUN = 180.0  # s per 100 evaluations of the design run
GOAL_PLATEAU = cd.PLATEAU_PP  # pp: the best match moves less over the last quarter
FEMM_SECONDS_PER_ANGLE = (4.1, 4.6)  # xfemm, nonlinear, comparable 2-pole-pair geometry
#: Mesh of the 91-angle goal: the A2 error is angular (180 cells: 0.08 %), so 1-degree
#: cells with the design mesh's radial size.
CURVE_MESH = MeshSpec(n_theta=360, h_r=1.0e-3, grading=0.3, n_gap=3)


def _a2(curve: np.ndarray) -> float:
    return float(fv.harmonic_amplitudes(curve)[1])


def main() -> int:
    """Measure, print the ratios to the goals; exit status 1 if a goal is missed."""
    load = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
          f"{os.cpu_count()} cores")
    space, wanted = cd.sine_space()
    run = cd.design()
    x = run.x
    dc.evaluate(space, wanted, x)  # warm up (imports, B-H interpolant)
    times = [dc.evaluate(space, wanted, x).seconds for _ in range(5)]
    t_eval = float(np.median(times))
    acc = cd.sunk().mesh_error
    print(f"one candidate evaluation : {t_eval:.3f} s ({dc.N_FEM} angles, mesh "
          f"{dc.DESIGN_MESH}) -> {t_eval / GOAL_EVAL:.2f} x goal ({GOAL_EVAL} s)")
    print(f"its torque accuracy      : {acc:.3f} % of amplitude (pointwise) vs a 3x finer mesh "
          f"-> {acc / GOAL_ACCURACY:.2f} x goal ({GOAL_ACCURACY} %)")
    curves = []
    for _ in range(3):
        t0 = time.perf_counter()
        model = prepare(build_mesh(fv.nonlinear_spring(), CURVE_MESH))
        tc = torque_curve(model, np.deg2rad(fv.CURVE_DEG), tol=dc.DESIGN_TOL,
                          with_maxwell=False)
        curves.append(time.perf_counter() - t0)
    t_curve = float(np.median(curves))
    ref = fv.nonlinear().torque_fine  # 4-degree steps over [0, 180] deg
    a2_err = 100 * abs(_a2(tc.torque[:-1]) / _a2(ref[:-1]) - 1)
    print(f"91-angle nonlinear curve : {t_curve:.2f} s (median of 3, meshing included) on "
          f"{CURVE_MESH} "
          f"-> {t_curve / GOAL_CURVE:.2f} x goal ({GOAL_CURVE} s); A2 error {a2_err:.3f} % "
          f"-> {a2_err / GOAL_A2:.2f} x goal ({GOAL_A2} %)")
    new = max(run.n_evals - run.n_resumed, 1)  # the rest came from the evaluation log
    per = run.seconds / new
    femm = [run.n_evals * dc.N_FEM * s / 60 for s in FEMM_SECONDS_PER_ANGLE]
    print(f"NOMAD design run (cached): {run.n_evals} evaluations ({new} solved in the "
          f"session that made the cache) in {run.seconds:.0f} s "
          f"({per:.2f} s per evaluation, 2 processes), match {run.match:.2f} % "
          f"-> {100 * per / GOAL_RUN:.2f} x goal ({GOAL_RUN:.0f} s per 100 evaluations)")
    moved = cd.plateau(run)
    free = cd.design_without_budget()
    print(f"converged design (cached): best match moved {moved:.3f} pp over the last "
          f"{100 * cd.PLATEAU_SHARE:.0f} % of the run -> {moved / GOAL_PLATEAU:.2f} x goal "
          f"({GOAL_PLATEAU} pp); without the budget {free.match:.2f} % after {free.n_evals} "
          f"evaluations (moved {cd.plateau(free):.3f} pp)")
    print(f"the same evaluations with FEMM's solver: {femm[0]:.0f}-{femm[1]:.0f} min of CPU "
          f"({FEMM_SECONDS_PER_ANGLE[0]}-{FEMM_SECONDS_PER_ANGLE[1]} s per nonlinear angle)")
    ok = (t_eval <= GOAL_EVAL and acc <= GOAL_ACCURACY and t_curve <= GOAL_CURVE
          and a2_err <= GOAL_A2 and 100 * per <= GOAL_RUN and moved <= GOAL_PLATEAU)
    print("all goals met" if ok else "GOAL MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
