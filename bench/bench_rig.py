"""Speed of the simulated rig: one closed-loop run of one drive cycle (350 RPM, the
longest, all mismatches), 20 ILC iterations (400 RPM), the whole 6-speed x 4-case
study with its 12 OCPs computed afresh (the cached results in data/results are not
used; the compiled OCP libraries in .cache/ams_jit are, as on any machine after the
first build), and the calibration of the uncertain rig (its OCPs from the cache).
Prints times and their ratio to the goals (ratio <= 1 meets the goal). Not a test:
timings depend on the machine's load. ``python bench/bench_rig.py calibration`` times
the calibration alone."""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from ams import ocp
from ams.results import rig as results
from ams.results.rig import calibrated as rig_cal
from ams.results.rig import ilc as rig_ilc
from ams.rig import calibration, experiment, ilc, model_link, preset
from ams.rig.plant import ALL_MISMATCHES

GOAL_RUN = 0.5  # s, one closed-loop cycle
GOAL_ILC = 15.0  # s, 20 ILC iterations
GOAL_STUDY = 120.0  # s, 6 speeds x 4 cases with their OCPs, 2 cores
GOAL_CALIBRATION = 180.0  # s, the calibration of the uncertain rig, 2 cores


def bench_calibration() -> None:
    pairs = [results.ocp_pair(rpm) for rpm in experiment.EXPERIMENT_RPMS]
    t0 = time.perf_counter()
    c = calibration.calibrate(pairs, np.array(experiment.EXPERIMENT_RPMS),
                              preset.preset_energy(), rig_cal.targets(),
                              rig_cal.CALIBRATION_KEYS)
    wall = time.perf_counter() - t0
    load = os.getloadavg()[0]
    print(f"calibration of the uncertain rig ({c.iterations} Jacobians, {c.rig_runs} rig runs, "
          f"2 workers, load average {load:.1f}): {wall:.1f} s -> ratio to goal "
          f"{wall / GOAL_CALIBRATION:.2f}")


def main() -> None:
    if sys.argv[1:] == ["calibration"]:
        bench_calibration()
        return
    settings = results.rig_settings(ALL_MISMATCHES)
    minimal, ams = results.ocp_pair(350.0)
    experiment.run_case(experiment.CASES[3], minimal, ams, settings)  # warm (compiled step)
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        r, _ = experiment.run_case(experiment.CASES[3], minimal, ams, settings)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    print(f"one closed-loop cycle at 350 RPM ({r.torque.size} samples at 4 kHz, RK4 x 8, "
          f"all mismatches): {wall:.3f} s -> ratio to goal {wall / GOAL_RUN:.2f}")

    inputs, theta = rig_ilc.ilc_inputs(400.0, settings)
    t0 = time.perf_counter()
    h = ilc.run_ilc(inputs.reference, inputs.feedforward, theta, inputs.design, settings,
                    ilc.IlcSettings(iterations=20))
    wall = time.perf_counter() - t0
    print(f"20 ILC iterations at 400 RPM (two lifted models, learning gain, 21 rig runs): "
          f"{wall:.2f} s -> ratio to goal {wall / GOAL_ILC:.2f}; error RMS "
          f"{h.error_rms[0]:.3f} -> {h.error_rms[-1]:.3f} rad/s")

    t0 = time.perf_counter()
    pairs = []
    for rpm in experiment.EXPERIMENT_RPMS:
        pairs.append([ocp.solve(model_link.experiment_ocp_config(rpm, model_link.MINIMAL_SETTING)),
                      ocp.solve(model_link.experiment_ocp_config(rpm), n_jobs=2)])
    t_ocp = time.perf_counter() - t0
    for pair in pairs:
        for case in experiment.CASES:
            experiment.run_case(case, *pair, settings)
    wall = time.perf_counter() - t0
    print(f"study, 6 speeds x 4 cases: {wall:.1f} s (12 OCPs {t_ocp:.1f} s, 24 rig runs "
          f"{wall - t_ocp:.1f} s) -> ratio to goal {wall / GOAL_STUDY:.2f}")
    cached = [results.ocp_pair(rpm)[1].cost for rpm in experiment.EXPERIMENT_RPMS]
    diff = max(abs(p[1].cost - c) / c for p, c in zip(pairs, cached, strict=True))
    print(f"(largest relative co-design cost difference to the cached study: {diff:.1e})")
    bench_calibration()


if __name__ == "__main__":
    main()
