"""What pays for one candidate of the FE component design (run with ``make bench``).

The goal: one candidate evaluation (the design's torque curve at 36 rotor angles, nonlinear
M-19 / 42H) in <= 0.08 s with <= 0.5 % pointwise error (of the amplitude) against a mesh
three times finer. The design loop already warm-starts Newton from the neighbouring angle,
keeps a factorisation while it still cuts the residual five-fold (chord steps) and reuses
the symbolic factorisation (only the numeric LDL^T is redone per angle). This script
measures, on the smart start and two random candidates, what each lever is worth:

* the design loop as it is (36 angles, warm-started, ``DESIGN_TOL``);
* without the warm start (each angle from the linear solve): the warm start's share;
* fewer angles (18, 12) with the 36-angle curve rebuilt by trigonometric interpolation:
  the error that the torque's harmonic content leaves (designs without a two-fold symmetry
  have odd orders and orders up to about 18);
* a ten times looser Newton tolerance;
* the error of the design mesh against the three times finer mesh.

Timings on a shared machine are upper bounds (the load is printed first).
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from ams.fem.design import cost as dc
from ams.fem.design.space import to_geometry
from ams.fem.mesh import mesh_geometry
from ams.fem.solver import field_model, solve
from ams.fem.torque import arkkio, torque_sweep
from ams.results import component_design as cd

GOAL_SECONDS = 0.08  # s per candidate
GOAL_ERROR = 0.5  # % of the amplitude, pointwise


def _trig(t_sub: np.ndarray, n: int) -> np.ndarray:
    """The trigonometric interpolant of ``t_sub`` (uniform over a revolution) at ``n``
    uniform angles."""
    c = np.fft.rfft(t_sub) / t_sub.size
    k = np.arange(c.size)
    w = np.where((k == 0) | (2 * k == t_sub.size), 1.0, 2.0)
    th = np.arange(n) * (2 * np.pi / n)
    return np.real(np.exp(1j * np.outer(th, k)) @ (w * c))


def _timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def _sweep(model, angles: np.ndarray, tol: float) -> np.ndarray:
    """The design loop's curve: warm-started Newton, Arkkio torque (N m/m)."""
    return torque_sweep(model, angles, tol, with_maxwell=False).torque


def _cold(model, angles: np.ndarray, tol: float) -> np.ndarray:
    """The same curve with every angle started from the linear solve."""
    return np.array([arkkio(model, solve(model, float(a), tol=tol)) for a in angles])


def main() -> int:
    """Measure and print each lever and whether the goal is met (exit status 0 either way:
    this is a measurement of levers, not a gate of ``make bench``)."""
    load = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
          f"{os.cpu_count()} cores")
    space, wanted = cd.sine_space()
    cands = {"smart start": dc.smart_start(space, wanted),
             "random 1": dc.random_start(space, 1), "random 2": dc.random_start(space, 2)}
    th = dc.angles()
    best = np.inf
    for name, x in cands.items():
        geom = to_geometry(space, x)
        model = field_model(mesh_geometry(geom, dc.DESIGN_MESH))
        torque_sweep(model, th[:2], dc.DESIGN_TOL, with_maxwell=False)  # warm up
        base, t_base = _timed(_sweep, model, th, dc.DESIGN_TOL)
        amp = float(np.max(np.abs(base)))
        cold, t_cold = _timed(_cold, model, th, dc.DESIGN_TOL)
        loose, t_loose = _timed(_sweep, model, th, 10 * dc.DESIGN_TOL)
        fine_model = field_model(mesh_geometry(geom, dc.DESIGN_MESH.refined(3)))
        fine = _sweep(fine_model, th, dc.DESIGN_TOL)
        err = 100 * float(np.max(np.abs(base - fine))) / float(np.max(np.abs(fine)))
        print(f"{name}: 36 angles warm-started {t_base:.3f} s (goal {GOAL_SECONDS} s, "
              f"{t_base / GOAL_SECONDS:.1f} x), design-mesh error {err:.3f} % "
              f"(goal {GOAL_ERROR} %)")
        print(f"  without the warm start {t_cold:.3f} s ({t_cold / t_base:.2f} x; torque "
              f"moves {100 * np.max(np.abs(cold - base)) / amp:.4f} %)")
        print(f"  Newton tolerance x10   {t_loose:.3f} s ({t_loose / t_base:.2f} x; torque "
              f"moves {100 * np.max(np.abs(loose - base)) / amp:.4f} %)")
        for m in (18, 12):
            sub, t_sub = _timed(_sweep, model, dc.angles(m), dc.DESIGN_TOL)
            e = 100 * float(np.max(np.abs(_trig(sub, th.size) - base))) / amp
            print(f"  {m} angles + trigonometric interpolation {t_sub:.3f} s "
                  f"({t_sub / t_base:.2f} x), pointwise error {e:.2f} %")
        if err <= GOAL_ERROR:
            best = min(best, t_base)
    ok = best <= GOAL_SECONDS
    print("goal met" if ok else "GOAL MISSED: the design loop as it is does not reach 0.08 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
