"""Speed of the zero-order-hold simulator (ams.drivetrain.sim): 5,000 samples at 4 kHz of the
reduced drivetrain with the prototype spring (RK4, 8 substeps per sample), closed
loop through the C-compiled step with a Python controller, and open loop in one
mapaccum call. Prints times and their ratio to the goal (ratio <= 1 meets it). Not
a test: timings depend on the machine's load."""

from __future__ import annotations

import time

import numpy as np

from ams.drivetrain import model as drivetrain
from ams.drivetrain import sim
from ams.drivetrain.model import DrivetrainConfig
from ams.springs.kinds import PrototypeSpring

GOAL_CLOSED = 0.5  # s, one closed-loop rig cycle of 5,000 samples
STEPS = 5000
TS = 1.0 / 4000.0


def main() -> None:
    rhs = drivetrain.model_functions(DrivetrainConfig(theta_init=np.pi,
                                              spring=PrototypeSpring())).f_red
    p = np.array([0.05, 0.25])
    t0 = time.perf_counter()
    sim.simulate(rhs, [0.0, 0.0], TS, p=p, steps=10, controller=lambda k, y: 0.0)
    print(f"first use (build + C compile or load of the step): {time.perf_counter() - t0:.3f} s")

    def pi(k: int, y: np.ndarray) -> float:
        return float(min(max(2.0 * (50.0 - y[1]), -28.7), 28.7))

    for label, kwargs in (("closed loop, compiled step", {"controller": pi, "steps": STEPS}),
                          ("closed loop, CasADi call per step",
                           {"controller": pi, "steps": STEPS, "compile": False})):
        t0 = time.perf_counter()
        sim.simulate(rhs, [0.0, 0.0], TS, p=p, **kwargs)
        wall = time.perf_counter() - t0
        print(f"{STEPS} samples, {label}: {wall:.3f} s -> ratio to goal {wall / GOAL_CLOSED:.2f}")
    u = np.full(STEPS, 5.0)
    t0 = time.perf_counter()
    sim.simulate(rhs, [0.0, 0.0], TS, u, p)
    wall = time.perf_counter() - t0
    print(f"{STEPS} samples, open loop (mapaccum): {wall:.3f} s -> ratio {wall / GOAL_CLOSED:.2f}")


if __name__ == "__main__":
    main()
