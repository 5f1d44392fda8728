"""Speed of the adaptive-spring chapter's computations: the 64-point theta_init sweep
at 600 RPM (no spring and adaptive spring, 2 tasks) from clean caches (a fresh
process with an empty compiled-library cache, $AMS_JIT_DIR, and an empty point
cache: every solver build included), warm (chains) against cold (a multistart per
point), and the envelope sizing of the chapter (its amplitudes x points, plus the
no-spring points; compiled libraries cached). Prints wall times, ratios to the goals
(ratio <= 1 meets the goal) and the machine's load. Not a test: timings depend on
the load."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ams import ocp
from ams.adaptive import envelope
from ams.results import adaptive_spring as ad

GOAL_THETA = 40.0  # s, both cases, clean cache (solver builds included)
GOAL_ENVELOPE = 180.0  # s


def load() -> str:
    """The 1-minute load average, for the record beside each timing."""
    return f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


_THETA = """
import json, sys, tempfile, time
from pathlib import Path
from ams.adaptive import sweep
from ams.results import adaptive_spring as ad
chains = None if sys.argv[1] == "warm" else len(ad.THETAS)
configs = [ad.base_config(600.0, th) for th in ad.THETAS]
none = [c.without_spring() for c in configs]
with tempfile.TemporaryDirectory() as root:
    t0 = time.perf_counter()
    for group in (none, configs):
        sweep.run(group, jobs=ad.JOBS, chains=chains, root=Path(root), progress=False)
    print(json.dumps(time.perf_counter() - t0))
"""


def theta_sweep(mode: str) -> float:
    """Wall time (s) of the theta_init sweep, both cases, ``mode`` "warm" (chains) or
    "cold" (a multistart per point), from clean caches in a fresh process."""
    with tempfile.TemporaryDirectory() as lib_dir:
        env = {**os.environ, "AMS_JIT_DIR": lib_dir}
        out = subprocess.run([sys.executable, "-c", _THETA, mode], check=True,
                             capture_output=True, text=True, env=env)
        return float(json.loads(out.stdout.strip().splitlines()[-1]))


def main() -> None:
    warm = theta_sweep("warm")
    cold = theta_sweep("cold")
    print(f"theta_init sweep, {len(ad.THETAS)} points x (no spring, adaptive), warm chains, "
          f"clean caches (solver builds and C compiles included): {warm:.1f} s -> ratio to "
          f"goal ({GOAL_THETA:.0f} s) {warm / GOAL_THETA:.2f}; cold start (a multistart per "
          f"point, no warm start): {cold:.1f} s (warm / cold {warm / cold:.2f}) ({load()})")
    points = [ad.base_config(r, t) for t in ad.ENVELOPE_THETAS for r in ad.ENVELOPE_RPMS]
    with tempfile.TemporaryDirectory() as root:
        t0 = time.perf_counter()
        sizing = envelope.size_amplitude(points, ad.ENVELOPE_AMPLITUDES, jobs=ad.JOBS,
                                         root=Path(root), progress=False)
        wall = time.perf_counter() - t0
    rpms = "-".join(f"{r:.0f}" for r in (min(ad.ENVELOPE_RPMS), max(ad.ENVELOPE_RPMS)))
    print(f"envelope sizing, {len(ad.ENVELOPE_AMPLITUDES)} amplitudes x {len(points)} points "
          f"({rpms} RPM x {len(ad.ENVELOPE_THETAS)} theta_init; {sizing.solves} solves, "
          f"{int(sizing.failed.sum())} failed): {wall:.1f} s -> ratio to goal "
          f"({GOAL_ENVELOPE:.0f} s) {wall / GOAL_ENVELOPE:.2f} ({load()})")


def fatrop_robustness(amplitudes: tuple[float, ...] = (ad.ENVELOPE_AMPLITUDES[0],
                                                      ad.ENVELOPE_AMPLITUDES[-1]),
                      points: list | None = None) -> None:
    """The envelope's cold starts (every point, the multistart's starts, at the
    smallest and the largest unit amplitude) solved by IPOPT and by fatrop: how many
    reach the point's best (cost within 1e-6, relative, of the best of both), how
    many fail, at how many points a solver's multistart misses the best, and the wall
    time of each solver (``python bench/bench_adaptive.py fatrop``; not part of ``make
    bench``: some 20 min on a quiet machine)."""
    if points is None:
        points = [ad.base_config(r, t) for t in ad.ENVELOPE_THETAS for r in ad.ENVELOPE_RPMS]
    tally = {name: {"best": 0, "failed": 0, "missed": 0, "wall": 0.0}
             for name in ("ipopt", "fatrop")}
    starts = 0
    for a in amplitudes:
        kind = envelope.adaptive_spring(float(a))
        for point in points:
            config = dataclasses.replace(point, spring=kind, design=None)
            out = {}
            for name in tally:
                t0 = time.perf_counter()
                out[name] = ocp.solve_starts(config, solver=name)
                tally[name]["wall"] += time.perf_counter() - t0
            best = min(r.cost for rs in out.values() for r in rs if r is not None)
            for name, rs in out.items():
                tally[name]["failed"] += sum(r is None for r in rs)
                own = min((r.cost for r in rs if r is not None), default=np.inf)
                tally[name]["missed"] += own > best * (1 + 1e-6)
                tally[name]["best"] += sum(r is not None and r.cost <= best * (1 + 1e-6)
                                           for r in rs)
            starts += len(out["ipopt"])
    for name, t in tally.items():
        print(f"envelope's cold starts ({starts}: {len(points)} points x "
              f"{ad.base_config().starts} starts x A = {amplitudes} N m), {name}: "
              f"{t['best']} reach the point's best, {t['failed']} fail, the multistart "
              f"misses the best at {t['missed']} of {len(points) * len(amplitudes)}, "
              f"{t['wall']:.1f} s ({load()})")
    print(f"fatrop / IPOPT wall time over these starts: "
          f"{tally['fatrop']['wall'] / tally['ipopt']['wall']:.2f}")


if __name__ == "__main__":
    if sys.argv[1:] == ["fatrop"]:
        fatrop_robustness()
    else:
        main()
