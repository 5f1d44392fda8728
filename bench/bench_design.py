"""Speed of the machine design tool: ``python -m ams design examples/press.toml --jobs 2``
from a clean point cache (a temporary folder): the slider-crank press, 4 stroke rates x
4 initial crank angles, each point solved without spring, with the sinusoidal spring
and with the adaptive spring at 3 candidate unit amplitudes (the envelope sizing,
with its carry-over re-solves), then the report. The load: a 20 kg ram on a 50 mm
crank with its weight and an 800 N forming pulse, N = 250-500 intervals per OCP.

Prints the wall time, the goal and their ratio (<= 1 meets the goal). Not a test:
timings depend on the machine's load; compiled solver libraries in the JIT cache
are reused if present (they are not part of the point cache)."""

from __future__ import annotations

import tempfile
import time

from ams.__main__ import main
from ams.core.params import ROOT

GOAL = 60.0  # s, 2 cores, clean point cache
JOBS = 2

if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        code = main(["design", str(ROOT / "examples" / "press.toml"), "--out", tmp,
                     "--jobs", str(JOBS), "--quiet"])
        wall = time.perf_counter() - t0
        t1 = time.perf_counter()
        main(["design", str(ROOT / "examples" / "press.toml"), "--out", tmp, "--quiet"])
        again = time.perf_counter() - t1
    print(f"design run, press 4 x 4 points, {JOBS} jobs, clean cache: {wall:.1f} s "
          f"(goal {GOAL:.0f} s, ratio {wall / GOAL:.2f}); exit status {code}")
    print(f"design run again, cached points: {again:.1f} s (goal 5 s, ratio {again / 5:.2f})")

