"""Results of the convex-sizing chapter, Level 1: spring sizing for a fixed motion on
the co-design OCP's motions, the adaptive and prototype sets, the free-shape spring
and its budget trade-off, and the alternation (Level 2, the certified bound, is in
:mod:`ams.results.convex.bound`).

Every result is cached (``ams.repro.cache``) keyed by its inputs and the source of the
modules it depends on.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ... import ocp
from ...convex import alternation, feasible_sets, fixed_motion
from ...convex import periodic as periodic_ocp
from ...core import metrics, stagewise
from ...drivetrain import linkage
from ...drivetrain import model as drivetrain
from ...repro import cache
from ...springs import kinds as springs
from ...springs.kinds import AdaptiveSpring, PrototypeSpring, SineSpring, SpringKind
from .. import fixed_spring

MODEL = (drivetrain, linkage, springs, metrics, periodic_ocp, stagewise, feasible_sets,
         fixed_motion)
OCP_CODE = (*MODEL, ocp)
#: Orders of the free-shape spring.
FREE_ORDERS = (1, 2, 3, 4, 5, 6)
BUDGETS = tuple(float(b) for b in np.linspace(0.0, 20.0, 21))


# ------------------------------------------------------------------ Level 1
@dataclass
class Level1Row:
    """Level-1 sizing on one OCP motion beside the OCP's own spring (N m, rad, J, s)."""

    label: str
    objective: str
    amplitude: float
    phase: float
    rms: float
    peak: float
    energy: float
    cost: float
    solve_time: float
    nlp_amplitude: float
    nlp_phase: float
    nlp_rms: float
    nlp_peak: float
    nlp_energy: float
    nlp_cost: float
    nlp_time: float


def level1_rows(recompute: bool = False) -> list[Level1Row]:
    """Level 1 (sine, inertia held at the NLP's) on the 600 and 400 RPM co-design
    motions with each objective, and on the 600 RPM no-spring motion."""
    def compute(label: str, objective: str, motion_of: ocp.OcpResult, ref: ocp.OcpResult
                ) -> Level1Row:
        sset = feasible_sets.spring_set(SineSpring(polar=True))
        fixed_motion.size_spring(fixed_motion.motion_of(motion_of), sset,
                                 inertia=ref.spring_inertia, objective=objective)  # compile
        r = fixed_motion.size_spring(fixed_motion.motion_of(motion_of), sset,
                                     inertia=ref.spring_inertia, objective=objective)
        return Level1Row(label, objective, r.amplitude, r.phase, r.rms, r.peak, r.energy,
                         r.cost, r.solve_time, ref.amplitude, ref.phase, ref.rms, ref.peak,
                         ref.energy, ref.cost, ref.solve_time)

    n6, s6 = fixed_spring.table3()
    _, s4, _ = fixed_spring.rpm400()
    cases = [("600 RPM, co-design motion", o, s6, s6) for o in fixed_motion.OBJECTIVES]
    cases += [("400 RPM, co-design motion", "rms", s4, s4),
              ("600 RPM, no-spring motion", "rms", n6, s6)]
    return [cache.get_or_compute(
        "convex_level1", functools.partial(compute, *c),
        {"label": c[0], "objective": c[1], "motion": c[2].config, "ref": c[3].config},
        Level1Row, code=OCP_CODE, recompute=recompute) for c in cases]


@dataclass
class SetRow:
    """Relaxed, nearest and best recovered Level-1 cost (N^2 m^2 s) of a spring set
    on the 600 RPM no-spring motion, with the recovered design and RMS (N m)."""

    label: str
    relaxed_cost: float
    nearest_cost: float
    cost: float
    rms: float
    design: list
    coefficients: list


def set_rows(recompute: bool = False) -> list[SetRow]:
    """The adaptive spring's disk and the prototype's hull on the no-spring motion."""
    n6, _ = fixed_spring.table3()
    j = float(n6.spring_inertia) or 5.18e-5

    def compute(label: str, spec: SpringKind) -> SetRow:
        r = fixed_motion.size_spring(fixed_motion.motion_of(n6), feasible_sets.spring_set(spec),
                                     inertia=j)
        return SetRow(label, r.relaxed_cost, r.nearest_cost, r.cost, r.rms,
                      [float(x) for x in r.design], [float(x) for x in r.design_coefficients])

    cases: list[tuple[str, SpringKind]] = [
        ("adaptive, 2 x 10 N m (disk, exact)", AdaptiveSpring(2, 10.0)),
        ("adaptive, 2 x 2 N m (disk, bound active)", AdaptiveSpring(2, 2.0)),
        ("prototype, Eq. 13 (Toeplitz hull)", PrototypeSpring())]
    return [cache.get_or_compute("convex_sets", functools.partial(compute, *c),
                                 {"label": c[0], "spec": c[1], "motion": n6.config},
                                 SetRow, code=OCP_CODE, recompute=recompute) for c in cases]


@dataclass
class TradeOff:
    """Budget (J) -> RMS torque (N m) on the 600 RPM no-spring motion, for the free
    shape (orders ``orders``) and the order-2 unit alone; the rotor inertia held at
    ``inertia`` (kg m^2, the Table 3 spring's) for the whole curve, so that it is one
    parametrised problem per set; ``coefficients`` (budgets, 2 len(orders)) of the
    free shape; ``resolve_time`` (s) per budget."""

    budget: np.ndarray
    rms_free: np.ndarray
    rms_order2: np.ndarray
    coefficients: np.ndarray
    orders: list
    resolve_time: np.ndarray
    inertia: float


def trade_off(recompute: bool = False) -> TradeOff:
    """The budget trade-off curve from one parametrised problem per set."""
    n6, s6 = fixed_spring.table3()
    motion = fixed_motion.motion_of(n6)
    j = float(s6.spring_inertia)

    def compute() -> TradeOff:
        free = feasible_sets.SpringSet("orders", FREE_ORDERS, (None,) * len(FREE_ORDERS),
                                       budget=True)
        only2 = feasible_sets.SpringSet("orders", (2,), (None,), budget=True)
        rf, r2, coef, times = [], [], [], []
        for b in BUDGETS:
            a = fixed_motion.size_spring(motion, free, inertia=j, budget=b)
            c = fixed_motion.size_spring(motion, only2, inertia=j, budget=b)
            rf.append(a.rms)
            r2.append(c.rms)
            coef.append(a.coefficients)
            times.append(a.solve_time)
        return TradeOff(np.array(BUDGETS), np.array(rf), np.array(r2), np.array(coef),
                        list(FREE_ORDERS), np.array(times), j)

    return cache.get_or_compute("convex_tradeoff", compute,
                                {"budgets": BUDGETS, "orders": FREE_ORDERS, "motion": n6.config,
                                 "inertia": j},
                                TradeOff, code=OCP_CODE, recompute=recompute)


def alternation_result(recompute: bool = False) -> alternation.AlternationResult:
    """The alternation at 600 RPM from the no-spring motion."""
    n6, _ = fixed_spring.table3()
    cfg = fixed_spring.main_config()
    return cache.get_or_compute(
        "convex_alternation", lambda: alternation.alternate(cfg, start=n6),
        {"config": cfg, "start": n6.config}, alternation.AlternationResult,
        code=(*OCP_CODE, alternation), recompute=recompute)


# ------------------------------------------------------------------ scorecard
def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the Level-1 ``convex.*`` rows of ``data/verification_targets.toml``."""
    main = level1_rows(recompute)[0]
    dphi = (main.phase - main.nlp_phase + np.pi / 2) % np.pi - np.pi / 2
    return {
        "convex.level1_amplitude_error": 100 * abs(main.amplitude / main.nlp_amplitude - 1),
        "convex.level1_phase_error": abs(float(dphi)),
    }


def reproduce() -> None:
    """Recompute every cached Level-1 result of this chapter."""
    level1_rows(recompute=True)
    set_rows(recompute=True)
    trade_off(recompute=True)
    alternation_result(recompute=True)
