"""Speed of the convex sizing: a Level-1 re-solve (sine spring on the 600 RPM
co-design motion, N = 2100) after the first solve has compiled the problem, and a
Level-2 relaxation at K = 2000 crank-angle points with CLARABEL (compiled once,
then re-solved). Prints times and their ratio to the goals (ratio <= 1 meets the
goal). Not a test: timings depend on the machine's load."""

from __future__ import annotations

import time

from ams.convex import feasible_sets, fixed_motion, path
from ams.convex import periodic as periodic_ocp
from ams.results import fixed_spring
from ams.springs.kinds import SineSpring

GOAL_LEVEL1 = 0.05  # s, one Level-1 re-solve
GOAL_LEVEL2 = 1.0  # s, one Level-2 solve at 2000 points


def main() -> None:
    _, spring = fixed_spring.table3()
    motion = fixed_motion.motion_of(spring)
    sset = feasible_sets.spring_set(SineSpring(polar=True))
    t0 = time.perf_counter()
    fixed_motion.size_spring(motion, sset, inertia=spring.spring_inertia)
    first = time.perf_counter() - t0
    times, solver = [], []
    for limit in (20.0, 19.0, 18.0, 17.0, 16.0):
        t0 = time.perf_counter()
        r = fixed_motion.size_spring(motion, sset, inertia=spring.spring_inertia,
                                     torque_limit=limit)
        times.append(time.perf_counter() - t0)
        solver.append(r.solve_time)
    best = min(times)
    print(f"Level 1, N = {motion.n}: first solve (compile) {first:.3f} s; re-solve best "
          f"{best:.4f} s (CLARABEL inside cvxpy {min(solver):.4f} s), goal {GOAL_LEVEL1} s, "
          f"ratio {best / GOAL_LEVEL1:.2f}")

    cfg = periodic_ocp.PeriodicConfig(points=2000, spring_inertia=spring.spring_inertia)
    sset = feasible_sets.spring_set(cfg.spring)
    t0 = time.perf_counter()
    path.solve_bound(cfg, sset)
    first = time.perf_counter() - t0
    again = []
    for _ in range(3):
        again.append(path.solve_bound(cfg, sset).solve_time)
    best = min(again)
    print(f"Level 2, K = 2000: build and first solve {first:.2f} s; re-solve best {best:.3f} s,"
          f" goal {GOAL_LEVEL2} s, ratio {best / GOAL_LEVEL2:.2f}")


if __name__ == "__main__":
    main()
