"""Results of the fixed-spring chapter (Sec. 3.3-3.4): Table 3 and Figure 5 (600 RPM),
the 400 RPM counter-example and Figure 6, the re-simulation check, and the
sensitivity of the headline numbers to every modelling choice the paper leaves open.

Every result is cached (``ams.repro.cache``) keyed by its inputs and the source of the
model modules; the book and the scorecard read them through these functions.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ... import ocp
from ...core import angles, metrics
from ...core.params import Setup, default_setup, setup_or_default
from ...ocp import OcpConfig, OcpResult, Resimulation, SpeedBounds, resimulate
from ...repro import cache
from ...springs.kinds import SineSpring

#: The paper's operating points (Sec. 3.3-3.4).
RPM_MAIN = 600.0
RPM_LOW = 400.0
#: Worker processes for the multistart.
N_JOBS = 2


def main_config(rpm: float = RPM_MAIN, **changes) -> OcpConfig:
    """The default co-design OCP (sinusoidal spring, n = 2) at ``rpm``, with changes."""
    return dataclasses.replace(OcpConfig(rpm=rpm), **changes)


def no_spring(config: OcpConfig) -> OcpConfig:
    """The same OCP without a spring."""
    return config.without_spring()


def cached_solve(config: OcpConfig, setup: Setup | None = None, recompute: bool = False
                 ) -> OcpResult:
    """The cached solution of one OCP (computed with a multistart if missing)."""
    s = setup_or_default(setup)
    return cache.get_or_compute(
        "fixed_spring_ocp", lambda: ocp.solve(config, s, n_jobs=N_JOBS),
        {"config": config, "setup": s}, OcpResult, recompute=recompute)


def table3(recompute: bool = False) -> tuple[OcpResult, OcpResult]:
    """Table 3 / Figure 5: 600 RPM, theta_init = 3.3 rad, without and with spring."""
    cfg = main_config()
    return (cached_solve(no_spring(cfg), recompute=recompute),
            cached_solve(cfg, recompute=recompute))


def rpm400(recompute: bool = False) -> tuple[OcpResult, OcpResult, OcpResult]:
    """Sec. 3.4 / Figure 6 at 400 RPM: no spring, spring optimised for 400 RPM, and
    the spring optimised for 600 RPM (design fixed)."""
    _, best600 = table3()
    cfg = main_config(RPM_LOW)
    fixed = dataclasses.replace(cfg, design=tuple(float(x) for x in best600.design))
    return (cached_solve(no_spring(cfg), recompute=recompute),
            cached_solve(cfg, recompute=recompute), cached_solve(fixed, recompute=recompute))


def resimulation(result: OcpResult, recompute: bool = False) -> Resimulation:
    """Cached re-simulation of an OCP result with scipy (see :mod:`ams.ocp.resimulation`)."""
    return cache.get_or_compute(
        "fixed_spring_resim", lambda: resimulate(result),
        {"config": result.config, "design": result.design,
         "torque_sha256": hashlib.sha256(np.ascontiguousarray(result.torque).tobytes()
                                         ).hexdigest()},
        Resimulation, recompute=recompute)


# --------------------------------------------------------------------- sensitivity
@dataclass
class CaseSummary:
    """Headline numbers of one no-spring / spring pair (N m, J, %, rad)."""

    label: str
    group: str
    rms_none: float
    rms_spring: float
    peak_none: float
    peak_spring: float
    energy_none: float
    energy_spring: float
    mech_none: float
    mech_spring: float
    elec_none: float
    elec_spring: float
    amplitude: float
    phase: float
    rms_reduction: float
    peak_reduction: float
    energy_reduction: float


def summarise(label: str, group: str, none: OcpResult, spring: OcpResult) -> CaseSummary:
    """Summarise a pair of results."""
    return CaseSummary(
        label=label, group=group, rms_none=none.rms, rms_spring=spring.rms,
        peak_none=none.peak, peak_spring=spring.peak, energy_none=none.energy,
        energy_spring=spring.energy, mech_none=none.energy_mechanical,
        mech_spring=spring.energy_mechanical, elec_none=none.energy_electrical,
        elec_spring=spring.energy_electrical, amplitude=spring.amplitude, phase=spring.phase,
        rms_reduction=metrics.reduction(none.rms, spring.rms),
        peak_reduction=metrics.reduction(none.peak, spring.peak),
        energy_reduction=metrics.reduction(none.energy, spring.energy),
    )


def _scaled_setup(load_damping: float = 1.0, crank_damping: float = 1.0) -> Setup:
    s = default_setup()
    return dataclasses.replace(
        s, load=dataclasses.replace(s.load, damping=s.load.damping * load_damping),
        linkage=dataclasses.replace(s.linkage, crank_damping=s.linkage.crank_damping
                                    * crank_damping))


def sensitivity_cases() -> list[tuple[str, str, OcpConfig, Setup]]:
    """(label, group, spring OCP, setup) of every reading in the sensitivity table."""
    base = main_config()
    if not isinstance(base.spring, SineSpring):
        raise TypeError(f"the sensitivity cases vary a sine spring, not {base.spring!r}")
    sine = base.spring
    s0 = default_setup()
    cases = [("default: ramp half a period, lower bound 0 in ramps", "default", base, s0)]
    for ramp, lower in (("period", "tube"), ("angle", "zero"), ("angle", "tube")):
        cases.append((f"bounds: ramp '{ramp}', lower '{lower}'", "speed bounds",
                      dataclasses.replace(base, bounds=SpeedBounds(ramp, lower)), s0))
    for ramp, lower in ANGLE_BOUNDS:
        cases.append((angle_label(ramp, lower), "speed bounds",
                      dataclasses.replace(base, bounds=SpeedBounds(ramp, lower, basis="angle")),
                      s0))
    for label, th, br, di in (
        ("theta_init = 3.3, direction -1", 3.3, 1, -1),
        ("theta_init = 3.3 - pi (measured from O4 side)", 3.3 - np.pi, 1, 1),
        ("theta_init = pi (the experiments' value)", np.pi, 1, 1),
        ("branch -1 (rocker below ground line)", 3.3, -1, 1),
        ("branch -1, direction -1, theta_init = -3.3 (mirror)", -3.3, -1, -1),
    ):
        cases.append((label, "theta_init / branch / direction",
                       dataclasses.replace(base, theta_init=th, branch=br, direction=di), s0))
    for alpha in (0.0, 1e-8, 1e-6, 1e-5):
        cases.append((f"alpha = {alpha:g} s^2", "alpha",
                      dataclasses.replace(base, alpha=alpha), s0))
    for reading in ("2A/n", "2nA"):
        spec = dataclasses.replace(sine, energy_reading=reading)
        cases.append((f"E_magnet = {reading}", "E_magnet reading",
                      dataclasses.replace(base, spring=spec), s0))
    low = main_config(RPM_LOW)
    cases.append(("400 RPM, N = 3150 (default: 2100 x 600/400)", "horizon", low, s0))
    for n in (3000, 3300):
        cases.append((f"400 RPM, N = {n}", "horizon", dataclasses.replace(low, intervals=n), s0))
    cases.append(("hypothesis: load damping x 2", "energy hypotheses", base,
                  _scaled_setup(load_damping=2.0)))
    cases.append(("hypothesis: crank damping x 2", "energy hypotheses", base,
                  _scaled_setup(crank_damping=2.0)))
    return cases


#: The speed-bound readings in crank angle (Eq. 8b as path constraints): ramp over
#: half a rotation ("angle") or a quarter ("period") of crank angle, lower bound
#: 0 in the ramps or following them.
ANGLE_BOUNDS = (("angle", "zero"), ("angle", "tube"), ("period", "zero"), ("period", "tube"))


def angle_label(ramp: str, lower: str) -> str:
    """Label of the sensitivity case with speed bounds in crank angle."""
    return f"bounds in crank angle: ramp '{ramp}', lower '{lower}'"


def angle_bounds_pairs(recompute: bool = False) -> dict[tuple[str, str], tuple[OcpResult,
                                                                            OcpResult]]:
    """The 600 RPM no-spring / spring solutions (trajectories) under every reading of
    the speed bounds in crank angle, keyed by (ramp, lower)."""
    out = {}
    for ramp, lower in ANGLE_BOUNDS:
        cfg = main_config(bounds=SpeedBounds(ramp, lower, basis="angle"))
        out[ramp, lower] = (cached_solve(no_spring(cfg), recompute=recompute),
                            cached_solve(cfg, recompute=recompute))
    return out


def case_summary(label: str, group: str, config: OcpConfig, setup: Setup,
                 recompute: bool = False) -> CaseSummary:
    """Cached summary of one sensitivity case (solves both OCPs if needed; only the
    headline numbers are stored, not the trajectories, except for the speed bounds
    in crank angle, whose cached solutions :func:`angle_bounds_pairs` also plots)."""
    def compute() -> CaseSummary:
        if config.bounds.basis == "angle":
            return summarise(label, group, cached_solve(no_spring(config), setup),
                             cached_solve(config, setup))
        return summarise(label, group, ocp.solve(no_spring(config), setup, n_jobs=N_JOBS),
                         ocp.solve(config, setup, n_jobs=N_JOBS))

    return cache.get_or_compute(
        "fixed_spring_case", compute,
        {"label": label, "group": group, "config": config, "setup": setup}, CaseSummary,
        recompute=recompute)


def sensitivity(recompute: bool = False, progress: bool = False) -> list[CaseSummary]:
    """The sensitivity table: every case of :func:`sensitivity_cases`."""
    cases = sensitivity_cases()
    it = tqdm(cases, desc="sensitivity") if progress else cases
    return [case_summary(label, group, config, setup, recompute=recompute)
            for label, group, config, setup in it]


@dataclass(frozen=True)
class EnergyReading:
    """Eq. 9 energy (J) of the default pair under one reading of the energy terms."""

    label: str
    energy_none: float
    energy_spring: float
    reduction: float


def energy_readings(recompute: bool = False) -> list[EnergyReading]:
    """Readings of Eq. 9 that need no re-solve: as printed; speed at interval
    midpoints; copper loss of a 3-phase machine with per-phase R (3/2 R I^2); no
    regeneration (negative electrical power is lost)."""
    s = default_setup()
    none, spring = table3(recompute)
    res, k = s.motor.resistance, s.motor.torque_constant

    def evaluate(r: OcpResult, how: str) -> float:
        ts = r.config["sample_time"]
        if how == "mean":
            return metrics.energy(r.torque, r.omega, ts, res, k, "mean").total
        e = metrics.energy(r.torque, r.omega, ts, res, k)
        if how == "3phase":
            return e.mechanical + 1.5 * e.electrical
        if how == "noregen":
            p = r.torque * r.omega[:-1] + res / k**2 * r.torque**2
            return float(ts * np.sum(np.maximum(p, 0.0)))
        return e.total

    out = []
    for label, how in (("Eq. 9 as printed (omega_k at interval start)", "left"),
                       ("omega at interval midpoints", "mean"),
                       ("3-phase copper loss, 3/2 R I^2", "3phase"),
                       ("no regeneration (negative power lost)", "noregen")):
        e0, e1 = evaluate(none, how), evaluate(spring, how)
        out.append(EnergyReading(label, e0, e1, metrics.reduction(e0, e1)))
    return out


# ----------------------------------------------------------------------- scorecard
def paper_phase(result: OcpResult) -> float:
    """Our phase in the convention we compare with the paper's: the electrical phase
    of Eq. 1 as printed, ``T = A sin(n theta + phi_e)``, with theta counted in the
    opposite sense to our crank rotation, i.e. ``phi_e = -n phi`` (rad); see the
    book for why, and for every other convention."""
    return -result.config["spring"]["order"] * result.phase


def phase_conventions(result: OcpResult) -> list[tuple[str, float]]:
    """The phase of an optimised sine spring written in each convention the paper
    could mean (rad): mechanical ``sin(n(theta + phi))`` or electrical (Eq. 1 as
    printed) ``sin(n theta + phi_e)``; angle counted in our rotation sense or the
    opposite one; on the motor or on the linkage angle; spring torque as the torque
    on the shaft or its reaction. Mechanical phases wrap to one period ``2 pi / n``,
    electrical ones to ``2 pi``."""
    n = int(result.config["spring"]["order"])
    phi = float(result.phase)
    th0 = float(result.config["theta_init"])
    mech, elec = 2 * np.pi / n, 2 * np.pi
    return [
        ("mechanical, motor angle, our sense (ams)", angles.wrap(phi, mech)),
        ("electrical, motor angle, our sense", angles.wrap(n * phi, elec)),
        ("mechanical, motor angle, opposite sense", angles.wrap(-phi, mech)),
        ("electrical, motor angle, opposite sense (compared)", angles.wrap(-n * phi, elec)),
        ("mechanical, linkage angle", angles.wrap(phi - th0, mech)),
        ("electrical, linkage angle", angles.wrap(n * (phi - th0), elec)),
        ("mechanical, reaction torque (sign flipped)", angles.wrap(phi + np.pi / n, mech)),
        ("electrical, reaction torque (sign flipped)", angles.wrap(n * phi + np.pi, elec)),
    ]


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the Table 3 and 400 RPM rows of ``data/paper_values.toml``."""
    n6, s6 = table3(recompute)
    n4, s4, f4 = rpm400(recompute)
    return {
        "table3.rms_no_spring": n6.rms,
        "table3.rms_spring": s6.rms,
        "table3.rms_reduction": metrics.reduction(n6.rms, s6.rms),
        "table3.max_no_spring": n6.peak,
        "table3.max_spring": s6.peak,
        "table3.max_reduction": metrics.reduction(n6.peak, s6.peak),
        "table3.energy_no_spring": n6.energy,
        "table3.energy_spring": s6.energy,
        "table3.energy_reduction": metrics.reduction(n6.energy, s6.energy),
        "table3.amplitude": s6.amplitude,
        "table3.phase": paper_phase(s6),
        "rpm400.amplitude": s4.amplitude,
        "rpm400.phase": paper_phase(s4),
        "rpm400.rms_reduction": metrics.reduction(n4.rms, s4.rms),
        "rpm400.max_reduction": metrics.reduction(n4.peak, s4.peak),
        "rpm400.rms_increase_600_spring": metrics.increase(n4.rms, f4.rms),
    }


def reproduce() -> None:
    """Recompute every cached result of this chapter from scratch."""
    main = [*table3(recompute=True), *rpm400(recompute=True)]
    for r in tqdm(main, desc="re-simulation"):
        resimulation(r, recompute=True)
    angle = angle_bounds_pairs(recompute=True)
    for r in tqdm([r for pair in angle.values() for r in pair], desc="re-simulation (angle)"):
        resimulation(r, recompute=True)
    sensitivity(recompute=True, progress=True)
