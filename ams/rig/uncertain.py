"""The uncertain rig: the few physical effects a real test rig adds to the model of the
OCP, each a parameter with a physical range and the source of that range, and the
statements of Sec. 5.2-5.3 computed from the four cases of Table 5 run on a rig with
those parameters.

The parameters (``PARAMETERS``; the nominal values are those of the uncalibrated
rig, ``ams.rig.plant.ALL_MISMATCHES`` with the 25 Hz speed loop at which the benchmark
saturates, :data:`~ams.rig.run.DEFAULT_BANDWIDTH`):

* ``bandwidth`` -- speed-loop crossover (Hz). The paper gives none. A drive sampling at
  4 kHz places its speed loop one to two decades below the rate; 5-40 Hz.
* ``cutoff`` -- the drive's speed-filter cutoff on the encoder difference (Hz), 50-500 Hz.
* ``coulomb_motor``, ``coulomb_load`` -- dry friction on the crank axle (motor,
  spring rotor bearings, brakes' drag) and on the rocker axle (N m), 0-0.6 N m (a few
  per cent of the 9.55 N m nominal torque; Table 1 has viscous friction only).
* ``viscous`` -- factor on Table 1's two viscous coefficients, 0.5-2.
* ``resistance`` -- the copper resistance at winding temperature over Table 1's
  0.94 ohm, if the energy was measured at the terminals: ``1 + alpha dT`` with alpha =
  3.93e-3 /K of copper and dT = 0-100 K over 20 C; 1-1.39.
* ``unit1``, ``unit2`` -- each unit's amplitude over Eq. 13 (8.8, 1.8 N m); 0.9-1.1
  (Eq. 13 itself sits 12 % below the 10 N m the units were designed for, Sec. 4.2).
* ``phi1_error``, ``phi2_error`` -- each unit's angle off its setting (rad), +-0.05 rad
  (3 degrees: the stator is dragged along by its magnets, then braked).
* ``theta_offset`` -- the true theta_init minus pi (rad), +-0.05 rad (the paper's
  "slight variations in theta_init", Sec. 5.2).

The compliance of the coupling and the torque ripple keep the uncalibrated rig's values.
SI units; angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core import metrics
from ..core.checks import check_vector
from ..ocp import OcpResult
from . import experiment
from .controller import design_gains
from .plant import ALL_MISMATCHES
from .run import DEFAULT_BANDWIDTH, NOMINAL_INERTIA, RigSettings


@dataclass(frozen=True)
class Parameter:
    """One physical parameter of the uncertain rig: nominal value and bounds (in
    ``unit``, SI: Hz, N m, rad, or (-) for a factor), and where the range comes from."""

    name: str
    nominal: float
    low: float
    high: float
    unit: str
    source: str


_M = ALL_MISMATCHES
PARAMETERS = (
    Parameter("bandwidth", DEFAULT_BANDWIDTH, 5.0, 40.0, "Hz",
              "speed loop 1-2 decades below the 4 kHz rate"),
    Parameter("cutoff", 150.0, 50.0, 500.0, "Hz", "drive speed filter, typical range"),
    Parameter("coulomb_motor", _M.coulomb_torque, 0.0, 0.6, "N m",
              "bearings and brake drag, a few % of 9.55 N m"),
    Parameter("coulomb_load", _M.load_coulomb_torque, 0.0, 0.6, "N m",
              "rocker bearings, a few % of 9.55 N m"),
    Parameter("viscous", 1.0, 0.5, 2.0, "-", "Table 1 identified to a factor 2"),
    Parameter("resistance", 1.0, 1.0, 1.39, "-", "copper 20-120 C, alpha 3.93e-3 /K"),
    Parameter("unit1", _M.unit_scale[0], 0.9, 1.1, "-", "Eq. 13 vs FE design: 12 %"),
    Parameter("unit2", _M.unit_scale[1], 0.9, 1.1, "-", "Eq. 13 vs FE design: 12 %"),
    Parameter("phi1_error", 0.0, -0.05, 0.05, "rad", "setting by drag and brake, 3 deg"),
    Parameter("phi2_error", 0.0, -0.05, 0.05, "rad", "setting by drag and brake, 3 deg"),
    Parameter("theta_offset", _M.theta_init_error, -0.05, 0.05, "rad",
              "Sec. 5.2: 'slight variations in theta_init'"),
)
NAMES = tuple(p.name for p in PARAMETERS)
NOMINAL = np.array([p.nominal for p in PARAMETERS])
LOW = np.array([p.low for p in PARAMETERS])
HIGH = np.array([p.high for p in PARAMETERS])


def check_parameters(values: object) -> np.ndarray:
    """``values`` (one per ``PARAMETERS``, in their SI units) as an array,
    ``ValueError`` naming the first outside its physical range."""
    x = check_vector("rig parameters", values, size=len(PARAMETERS))
    for p, v in zip(PARAMETERS, x, strict=True):
        if not p.low - 1e-12 <= v <= p.high + 1e-12:
            raise ValueError(f"{p.name} must be in [{p.low:g}, {p.high:g}] {p.unit} "
                             f"({p.source}), got {v!r}")
    return x


def rig_settings(values: np.ndarray) -> RigSettings:
    """The rig of parameters ``values`` (SI units of ``PARAMETERS``, checked by
    :func:`check_parameters`)."""
    v = dict(zip(NAMES, np.asarray(values, dtype=float).tolist(), strict=True))
    m = replace(ALL_MISMATCHES, coulomb_torque=v["coulomb_motor"],
                load_coulomb_torque=v["coulomb_load"], viscous_scale=v["viscous"],
                unit_scale=(v["unit1"], v["unit2"]),
                phase_error=(v["phi1_error"], v["phi2_error"]),
                theta_init_error=v["theta_offset"])
    return RigSettings(cutoff=v["cutoff"], gains=design_gains(v["bandwidth"], NOMINAL_INERTIA),
                       mismatches=m)


#: Per case and speed: RMS and peak torque (N m), mechanical and electrical terms of
#: Eq. 9 (J, the latter with Table 1's resistance), share of samples outside the band.
FIELDS = ("rms", "peak", "mechanical", "electrical", "violation")


def run_speed(values: np.ndarray, pair: tuple[OcpResult, OcpResult]) -> np.ndarray:
    """The four cases at one speed on the rig of ``values``: (len(FIELDS) + 1, 4) -- the
    :data:`FIELDS` rows, then the cycle's duration (s)."""
    settings = rig_settings(values)
    out = np.zeros((len(FIELDS) + 1, len(experiment.CASES)))
    for i, case in enumerate(experiment.CASES):
        r, inputs = experiment.run_case(case, *pair, settings)
        share, _ = experiment.speed_violation(r, inputs)
        out[:, i] = (r.rms, r.peak, r.energy_mechanical, r.energy_electrical, share,
                     r.time[-1])
    return out


@dataclass(frozen=True)
class Outcome:
    """The experiment on one rig: arrays (4 cases, speeds) of :data:`FIELDS`, the
    energy as measured (J, electrical term at the rig's resistance), the cycle times
    (speeds,) s and the speeds (RPM)."""

    rpm: np.ndarray
    rms: np.ndarray
    peak: np.ndarray
    energy: np.ndarray
    violation: np.ndarray
    duration: np.ndarray


def outcome(values: np.ndarray, per_speed: list[np.ndarray], rpm: np.ndarray) -> Outcome:
    """Assemble :class:`Outcome` from :func:`run_speed`'s arrays at the speeds ``rpm``."""
    a = np.stack(per_speed, axis=-1)  # (fields + 1, cases, speeds)
    k_r = float(values[NAMES.index("resistance")])
    return Outcome(np.asarray(rpm, dtype=float), a[0], a[1], a[2] + k_r * a[3], a[4],
                   a[5, 0])


def _reductions(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    return np.array([metrics.reduction(float(b), float(a)) for b, a in
                     zip(before, after, strict=True)])


def statements(o: Outcome, preset_energy: float) -> dict[str, float]:
    """The Sec. 5.2-5.3 statements as numbers, keyed as the scorecard rows (without
    their prefix): the OCP + AMS reduction ranges against the benchmark and the OCP case
    (%), the benchmark's peak (N m), the smallest and largest per-cycle saving of OCP +
    AMS over OCP (J) and their break-even times (s) for ``preset_energy`` J; and the
    qualitative ones: the benchmark's smallest share of samples outside the speed band
    over the speeds, the growth of the energy reduction against OCP from the lowest to
    the highest speed (pp), and the AMS case's peak minus the OCP case's at the two
    highest speeds (the smaller, N m)."""
    out: dict[str, float] = {}
    metric_of = {"rms": "rms_reduction", "peak": "max_reduction", "energy": "energy_reduction"}
    for vs, row in (("benchmark", 0), ("ocp", 1)):
        for metric, key in metric_of.items():
            red = _reductions(getattr(o, metric)[row], getattr(o, metric)[3])
            out[f"vs_{vs}.{key}_min"] = float(np.min(red))
            out[f"vs_{vs}.{key}_max"] = float(np.max(red))
    out["benchmark_peak_torque"] = float(np.max(o.peak[0]))
    saving = o.energy[1] - o.energy[3]
    lo, hi = int(np.argmin(saving)), int(np.argmax(saving))
    out["energy_saving_low"] = float(saving[lo])
    out["energy_saving_high"] = float(saving[hi])
    for name, j in (("low", lo), ("high", hi)):
        out[f"breakeven_{name}"] = (preset_energy / float(saving[j]) * float(o.duration[j])
                                    if saving[j] > 0 else float("inf"))
    out["benchmark_violation_share"] = float(np.min(o.violation[0]))
    red_ocp = _reductions(o.energy[1], o.energy[3])
    out["energy_reduction_growth"] = float(red_ocp[-1] - red_ocp[0])
    out["ams_minus_ocp_peak"] = float(np.min(o.peak[2, -2:] - o.peak[1, -2:]))
    return out
