"""Results of the spring-model chapter (Sec. 2, 3.1, 4.2, 5.3): cheap closed forms,
computed on the fly (nothing here needs the cache)."""

from __future__ import annotations

import numpy as np

from ..repro.scorecard import paper_value
from ..springs.inertia import MAGNET_ENERGY_READINGS, magnet_energy, rotor_inertia
from ..springs.kinds import preset_energy
from ..springs.prototype import (
    PROTOTYPE_AMPLITUDES,
    prototype_harmonics,
    prototype_reachable,
    prototype_torque,
)
from ..springs.series import FourierSeriesSpring

#: Optimised sinusoidal spring of Sec. 3.3, used to check the Eq. 6 law on its own.
PAPER_SINE_AMPLITUDE = 18.7  # N m
PAPER_SINE_ORDER = 2
#: Speed the paper uses to size the setting time (Sec. 5.3), RPM.
SETTING_RPM = 500.0


def inertia_readings(amplitude: float = PAPER_SINE_AMPLITUDE, order: int = PAPER_SINE_ORDER
                     ) -> dict[str, dict[str, float]]:
    """Eq. 6 under each reading of ``E_magnet``: energy in J and inertia in kg m^2."""
    return {
        reading: {
            "energy": float(magnet_energy(amplitude, order, reading)),
            "inertia": float(rotor_inertia(amplitude, order, reading)),
        }
        for reading in MAGNET_ENERGY_READINGS
    }


def prototype_settings() -> dict[str, dict[str, float]]:
    """Peak torque (N m) and pre-set energy (J) of the prototype (Eq. 13) in its
    maximal setting phi = (0, 0) and minimal setting phi = (0, pi/2) (Figure 12)."""
    out = {}
    for name, (p1, p2) in {"max": (0.0, 0.0), "min": (0.0, np.pi / 2)}.items():
        theta = np.linspace(0.0, 2 * np.pi, 7201)
        torque = prototype_torque(theta, p1, p2)
        out[name] = {
            "peak": float(np.max(np.abs(torque))),
            "preset_energy": preset_energy(*prototype_harmonics(p1, p2)),
        }
    return out


def single_unit_preset_energy() -> float:
    """Pre-set energy in J of moving one prototype unit alone (Sec. 5.3's 50 % case)."""
    (a2, a4) = PROTOTYPE_AMPLITUDES
    return preset_energy(FourierSeriesSpring((2, 4), polar=True), (a2, 0.0, a4, 0.0))


def setting_time(periods: float, rpm: float = SETTING_RPM) -> float:
    """Time in s to set the spring, ``periods`` times the period of the motion at
    ``rpm`` (Sec. 5.3: 2-4 periods)."""
    return periods * 60.0 / rpm


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the scorecard rows of this chapter."""
    settings = prototype_settings()
    return {
        "eq6.rotor_inertia": float(
            rotor_inertia(PAPER_SINE_AMPLITUDE, PAPER_SINE_ORDER)
        ),
        "prototype.min_setting_peak": settings["min"]["peak"],
        "preset.energy": settings["max"]["preset_energy"],
        "preset.setting_time_low": setting_time(2),
        "preset.setting_time_high": setting_time(4),
    }


def reproduce() -> None:
    """Nothing to recompute: every value of this chapter is a closed form."""


# ------------------------------------------------------------- what the chapter shows
def inertia_table() -> list[tuple[str, float, float, float]]:
    """Eq. 6 under each reading of ``E_magnet`` at the paper's optimum: (reading, energy
    J, inertia kg m^2, deviation from the paper's inertia %)."""
    paper = paper_value("eq6.rotor_inertia")
    return [(k, v["energy"], v["inertia"], 100 * (v["inertia"] / paper - 1))
            for k, v in inertia_readings().items()]


def prototype_summary() -> dict[str, float]:
    """The prototype's peaks (N m): minimal and maximal setting, the minimal one against
    the paper's, and the bound ``2 (A_1 + A_2)`` the maximal peak stays under."""
    s = prototype_settings()
    paper = paper_value("prototype.min_setting_peak")
    return {"min_peak": s["min"]["peak"], "paper_min": paper,
            "min_gap": s["min"]["peak"] - paper, "max_peak": s["max"]["peak"],
            "bound": 2 * sum(PROTOTYPE_AMPLITUDES)}


def reachable(n: int = 181) -> dict[str, np.ndarray | float]:
    """What the prototype can reach over phase differences ``d`` in [0, pi/2] (rad): the
    2nd- and 4th-order amplitudes and the peak (N m), and the smallest peak and its d."""
    d = np.linspace(0, np.pi / 2, n)
    reach = prototype_reachable(d)
    i = int(np.argmin(reach["peak"]))
    return {"d": d, **reach, "min_peak": float(reach["peak"][i]), "d_min": float(d[i])}


def preset_summary() -> dict[str, float]:
    """Pre-set energy (J) of the aligned prototype against the paper's (%), the barrier of
    its two 2nd-order terms (J), one unit alone (J) and the setting times (s)."""
    e = prototype_settings()["max"]["preset_energy"]
    paper = paper_value("preset.energy")
    return {"aligned": e, "paper": paper, "gap": 100 * (e / paper - 1),
            "barrier": 2 * PROTOTYPE_AMPLITUDES[0],
            "single": single_unit_preset_energy(),
            "time_low": setting_time(2), "time_high": setting_time(4)}
