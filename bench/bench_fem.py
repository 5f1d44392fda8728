"""Speed of the FE solver against the goals of issue 3 (run with ``make bench``).

On the speed mesh (``ams.results.fem.verification.FAST``), for the M-19 / NdFeB 42H spring:
one cold nonlinear field solve (goal <= 0.2 s) and a 91-angle warm-started torque curve
(goal <= 5 s). Prints time per solve, Newton iterations, peak memory and the ratios to the
goals, and the mesh's torque accuracy against a 4x finer mesh (from the result cache).
"""

from __future__ import annotations

import resource
import sys

from ams.results.fem import verification as fv

GOAL_SOLVE = 0.2  # s per nonlinear solve
GOAL_CURVE = 5.0  # s per 91-angle curve
GOAL_ACCURACY = 0.5  # % torque error of the speed mesh


def main() -> int:
    """Measure, print the ratios to the goals; exit status 1 if a goal is missed."""
    t = fv.time_nonlinear(fv.FAST)
    n = len(fv.CURVE_DEG)
    acc = fv.nonlinear().mesh_error
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"mesh {fv.FAST}: {t['n_dof']} unknowns")
    print(f"one cold nonlinear solve : {t['cold_seconds']:.3f} s, {t['cold_iterations']} Newton "
          f"iterations  -> {t['cold_seconds'] / GOAL_SOLVE:.2f} x goal ({GOAL_SOLVE} s)")
    print(f"{n}-angle torque curve   : {t['curve_seconds']:.2f} s "
          f"({1e3 * t['curve_seconds'] / n:.1f} ms per angle, "
          f"{t['mean_iterations']:.2f} Newton iterations per angle)  "
          f"-> {t['curve_seconds'] / GOAL_CURVE:.2f} x goal ({GOAL_CURVE} s)")
    print(f"peak memory              : {t['peak_mb']:.1f} MB traced in one solve, "
          f"{rss:.0f} MB max RSS of the process")
    print(f"torque accuracy of mesh  : {acc:.3f} % of amplitude vs 4x finer mesh "
          f"-> {acc / GOAL_ACCURACY:.2f} x goal ({GOAL_ACCURACY} %)")
    ok = (t["cold_seconds"] <= GOAL_SOLVE and t["curve_seconds"] <= GOAL_CURVE
          and acc <= GOAL_ACCURACY)
    print("all goals met" if ok else "GOAL MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
