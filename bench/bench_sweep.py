"""Speed of the sweep engine, at full size (10 revolutions), each sweep solved
afresh (a temporary result cache):

* warm against cold starts on four initial angles at 600 RPM (one horizon N, one
  process, adaptive spring);
* the 300-600 RPM sweep (13 points, 25 RPM apart), without spring and with the
  adaptive spring (Eq. 4, A = 10 N m per unit), in 2 parallel tasks: warm (2 chains
  per spring kind, each point warm-started from the previous one) against cold
  (every point its own multistart).

Prints wall and CPU times, IPOPT iterations and their ratios to the goals (ratio
<= 1 meets the goal). Not a test: timings depend on the machine's load."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ams.adaptive import sweep
from ams.core import jit
from ams.ocp import OcpConfig
from ams.springs.kinds import AdaptiveSpring, NoSpring

GOAL_CACHED = 15.0  # s, both cases, compiled solvers cached
GOAL_CLEAN = 40.0  # s, both cases, from a clean cache (solver builds included)
JOBS = 2
RPM = np.arange(300.0, 601.0, 25.0)
THETA = (3.0, 3.3, 3.6, 3.9)


def _libraries() -> int:
    return len(list(jit.jit_dir().glob("*.so"))) if jit.jit_dir().is_dir() else 0


def load() -> str:
    """The 1-minute load average, for the record beside each timing."""
    return f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


_CLEAN = """
import json, sys, tempfile, time
from pathlib import Path
from ams.adaptive import sweep
from ams.ocp import OcpConfig
from ams.springs.kinds import AdaptiveSpring, NoSpring
rpm = [float(r) for r in sys.argv[1].split(",")]
configs = sweep.grid(OcpConfig(spring=AdaptiveSpring()), rpm=rpm,
                     springs=[NoSpring(), AdaptiveSpring()])
with tempfile.TemporaryDirectory() as root:
    t0 = time.perf_counter()
    sweep.run(configs, jobs=int(sys.argv[2]), root=Path(root), progress=False)
    print(json.dumps(time.perf_counter() - t0))
"""


def clean_cache_run() -> float:
    """Wall time (s) of the rpm sweep (both cases, warm chains) in a fresh process
    with an empty compiled-library cache ($AMS_JIT_DIR a new temporary directory) and
    an empty point cache: every C library is compiled and every solver built."""
    with tempfile.TemporaryDirectory() as lib_dir:
        env = {**os.environ, "AMS_JIT_DIR": lib_dir}
        out = subprocess.run([sys.executable, "-c", _CLEAN, ",".join(f"{r}" for r in RPM),
                              str(JOBS)], check=True, capture_output=True, text=True, env=env)
        return float(json.loads(out.stdout.strip().splitlines()[-1]))


def _run(configs: list[OcpConfig], chains: int, label: str,
         jobs: int = JOBS) -> tuple[sweep.Sweep, float]:
    before = _libraries()
    with tempfile.TemporaryDirectory() as root:
        t0 = time.perf_counter()
        result = sweep.run(configs, jobs=jobs, chains=chains, root=Path(root), progress=False)
        wall = time.perf_counter() - t0
    t = result.table
    warm = t.warm_source >= 0
    print(f"{label}: {wall:.2f} s wall ({t.cpu.sum():.1f} s CPU in the workers), "
          f"{result.solved} points solved, {int(t.iterations.sum())} IPOPT iterations "
          f"({int(warm.sum())} points warm: {_mean(t.iterations[warm])} it, "
          f"{_mean(t.wall[warm], 's')} wall, {_mean(t.cpu[warm], 's')} CPU per point; "
          f"{int((~warm).sum())} cold: {_mean(t.iterations[~warm])} it, "
          f"{_mean(t.wall[~warm], 's')} wall, {_mean(t.cpu[~warm], 's')} CPU per point); "
          f"{_libraries() - before} C libraries compiled ({load()}); failed points: "
          f"{int((~t.success).sum())}")
    return result, wall


def _mean(values: np.ndarray, unit: str = "") -> str:
    if values.size == 0:
        return "-"
    return f"{np.mean(values):.2f} {unit}" if unit else f"{np.mean(values):.0f}"


def theta_part() -> None:
    """Warm against cold where every point has the same horizon N (600 RPM, four
    initial angles): the warm start is used today whatever ocp.solve does when N
    changes."""
    configs = sweep.grid(OcpConfig(spring=AdaptiveSpring()), theta_init=THETA)
    print(f"{len(configs)} points: adaptive spring, 600 RPM, theta_init = "
          f"{', '.join(f'{t:.2f}' for t in THETA)} rad (N = {configs[0].n}), 1 task")
    warm, wall_warm = _run(configs, 1, "warm (one chain)", jobs=1)
    cold, wall_cold = _run(configs, len(configs), "cold (a multistart per point)", jobs=1)
    print(f"warm / cold: wall {wall_warm / wall_cold:.2f}, iterations "
          f"{warm.table.iterations.sum() / cold.table.iterations.sum():.2f}, CPU "
          f"{warm.table.cpu.sum() / cold.table.cpu.sum():.2f}; max relative cost difference "
          f"{np.max(np.abs(warm.table.cost / cold.table.cost - 1)):.1e}")


def main() -> None:
    theta_part()
    configs = sweep.grid(OcpConfig(spring=AdaptiveSpring()), rpm=RPM,
                         springs=[NoSpring(), AdaptiveSpring()])
    print(f"{len(configs)} points: {len(RPM)} speeds {RPM[0]:.0f}-{RPM[-1]:.0f} RPM x (no spring,"
          f" adaptive), N = {configs[0].n}-{configs[len(RPM) - 1].n}; {JOBS} tasks on this "
          f"machine (shared with other jobs: timings are upper bounds)")
    cleans = [clean_cache_run() for _ in range(2)]
    clean = float(np.median(cleans))
    print(f"warm, clean caches (fresh process, empty compiled-library and point caches; "
          f"median of {len(cleans)}: {', '.join(f'{c:.1f}' for c in cleans)} s): {clean:.2f} s"
          f" -> ratio to the goal ({GOAL_CLEAN:.0f} s): {clean / GOAL_CLEAN:.2f} ({load()})")
    _run(configs, JOBS, "warm, first run in this process (compiled libraries cached, "
         "fresh worker processes build their solvers)")
    walls = []
    for _ in range(3):
        warm, wall = _run(configs, JOBS, "warm, repeated (solvers built)")
        walls.append(wall)
    wall_warm = float(np.median(walls))
    print(f"  -> median of 3 {wall_warm:.2f} s, ratio to the goal ({GOAL_CACHED:.0f} s): "
          f"{wall_warm / GOAL_CACHED:.2f} ({load()})")
    cold, wall_cold = _run(configs, len(configs), "cold (a multistart per point)")
    print(f"  -> ratio to the goal ({GOAL_CACHED:.0f} s): {wall_cold / GOAL_CACHED:.2f}"
          f" ({load()})")
    it_warm, it_cold = warm.table.iterations.sum(), cold.table.iterations.sum()
    print(f"warm / cold: wall {wall_warm / wall_cold:.2f}, iterations {it_warm / it_cold:.2f}")
    dc = np.abs(warm.table.cost - cold.table.cost) / np.abs(cold.table.cost)
    worse = np.nanmax(np.where(warm.table.cost > cold.table.cost, dc, 0.0))
    print(f"warm vs cold optimum: max relative cost difference {np.nanmax(dc):.1e} "
          f"(warm worse by at most {worse:.1e}; the guard pass catches such points)")


if __name__ == "__main__":
    main()
