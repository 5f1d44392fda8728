"""Speed of the component design's optimiser benchmark against its goal (``make bench``).

Goal: the whole benchmark (5 methods x 5 seeds x 300 evaluations, 2 processes) <= 6 min.
Read from the result cache (the runs that made the cached benchmark; rerun with
``python -m ams reproduce design_benchmark``): its cold wall time on 2 processes is the
solver time of every run's candidates, halved, and the time of one candidate is timed
here too. Exit status 0 either way: the goal waits for a faster candidate
(``bench_fem_candidate.py``), and this line says by how much.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from ams.fem.design import cost as dc
from ams.results import component_design as cd
from ams.results import design_benchmark as db


def main() -> int:
    load = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
          f"{os.cpu_count()} cores")
    s = db.summary()
    rs = db.runs()
    n = sum(r.n_distinct for r in rs)
    space, wanted = cd.sine_space()
    x = dc.smart_start(space, wanted)
    dc.evaluate(space, wanted, x)  # warm up
    t_eval = float(np.median([dc.evaluate(space, wanted, x).seconds for _ in range(3)]))
    print(f"benchmark, cold on {db.N_PROCESSES} processes: {s.seconds:.0f} s for {n} candidates "
          f"(goal {db.GOAL_SECONDS:.0f} s, ratio {s.seconds / db.GOAL_SECONDS:.2f}); "
          f"{2 * s.seconds / n:.3f} s per candidate in the cache, {t_eval:.3f} s here; "
          f"the goal needs {db.N_PROCESSES * db.GOAL_SECONDS / n:.3f} s per candidate")
    for k in db.CHECKPOINTS:
        print(f"  after {k:3d} evaluations: smart start minus the best other median "
              f"{s.smart_advantage(k):+.2f} pp")
    return 0


if __name__ == "__main__":
    sys.exit(main())
