"""Speed of the spring models and the Fourier decomposition (foundation issue).

Prints times and the speed-up of the vectorised numpy path over a per-sample
Python loop, and of a compiled CasADi Function over the numpy path; no goal is
set by the issue, so the ratios are for information and regression spotting.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ams.springs import fourier
from ams.springs import prototype as springs


def best_of(fn, repeat: int = 5) -> float:
    """Best wall time in s of ``repeat`` calls of fn()."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    theta = np.linspace(0, 2 * np.pi, 1_000_000)
    t_vec = best_of(lambda: springs.prototype_torque(theta, 0.1, 0.7))
    few = theta[:2000]
    t_loop = best_of(lambda: [springs.prototype_torque(float(t), 0.1, 0.7) for t in few], 2)
    t_loop *= theta.size / few.size
    print(f"prototype torque, 1e6 angles: numpy {1e3 * t_vec:.1f} ms, "
          f"python loop (extrapolated) {t_loop:.2f} s, ratio {t_loop / t_vec:.0f}x")

    th, p1, p2 = ca.MX.sym("th"), ca.MX.sym("p1"), ca.MX.sym("p2")
    f = ca.Function("f", [th, p1, p2], [springs.prototype_torque(th, p1, p2)])
    fmap = f.map(theta.size, "serial")
    t_ca = best_of(lambda: fmap(theta, 0.1, 0.7), 3)
    print(f"same on a mapped CasADi Function: {1e3 * t_ca:.1f} ms "
          f"(ratio to numpy {t_ca / t_vec:.2f})")

    samples = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    torque = springs.prototype_torque(samples, 0.1, 0.7) + 0.1 * np.sin(7 * samples)
    t_dec = best_of(lambda: fourier.decompose(samples, torque, max_order=32), 3)
    print(f"Fourier decomposition, 1e5 samples, 32 orders: {1e3 * t_dec:.1f} ms")


if __name__ == "__main__":
    main()
