"""What the Fourier-units chapter shows (Sec. 2.1): the decomposition of a slider-crank's
inertial torque and of the paper's four-bar load into sinusoidal units, a non-uniform
sample with a mean torque, and the pre-set energy of the built spring. Closed forms,
computed on the fly. Torques in N m, energies in J, angles in rad. Fills no scorecard row.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..drivetrain import targets
from ..springs import fourier
from ..springs.kinds import preset_energy

#: The slider-crank example: crank and rod length (m), slider mass (kg), speed (RPM).
SLIDER = {"crank": 0.05, "rod": 0.15, "mass": 2.0, "rpm": 600.0}
#: 360 uniform crank angles (rad).
THETA = np.linspace(0, 2 * np.pi, 360, endpoint=False)


def _omega(rpm: float) -> float:
    return rpm * np.pi / 30


def slider_example() -> dict:
    """The slider-crank target on ``THETA``, its decomposition (12 orders), the units
    ranked by amplitude, their Eq. 6 energies and inertias, and the RMS error left by
    0, 1, 2, ... units, absolute (N m) and relative to the target's RMS (-)."""
    s = SLIDER
    target = targets.slider_crank_inertial_torque(THETA, s["crank"], s["rod"], s["mass"],
                                                  _omega(s["rpm"]))
    dec = fourier.decompose(THETA, target, max_order=12)
    errors = fourier.truncation_error(dec, THETA, target)
    return {"theta": THETA, "target": target, "dec": dec, "rank": fourier.ranked_orders(dec),
            "energies": fourier.unit_energies(dec), "errors": errors,
            "relative_errors": errors / np.sqrt(np.mean(target**2))}


def fourbar_example(rpm: float = 600.0) -> dict:
    """The paper's four-bar load torque at a constant ``rpm`` (Table 1), decomposed up to
    order 20: the decomposition, the ranked orders and the truncation errors (N m)."""
    load = targets.fourbar_load_torque(THETA, _omega(rpm))
    dec = fourier.decompose(THETA, load, max_order=20)
    return {"dec": dec, "rank": fourier.ranked_orders(dec),
            "errors": fourier.truncation_error(dec, THETA, load)}


def nonuniform_example(n: int = 200, mean: float = 2.0, seed: int = 7) -> dict:
    """The slider target at ``n`` random angles plus a constant ``mean`` torque (N m): the
    warning the decomposition raises, the recovered mean (N m), the largest difference of
    the first six amplitudes against the uniform fit (N m) and the three-unit spring
    (its kind, and its ``amplitudes`` in N m)."""
    s = SLIDER
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0, 2 * np.pi, n))
    target = targets.slider_crank_inertial_torque(theta, s["crank"], s["rod"], s["mass"],
                                                  _omega(s["rpm"])) + mean
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        dec = fourier.decompose(theta, target, max_order=12)
    uniform = slider_example()["dec"]
    spring, design = fourier.units(dec, n_units=3)
    return {"warning": str(caught[0].message), "mean": dec.mean,
            "diff": float(np.max(np.abs(dec.amplitudes[:6] - uniform.amplitudes[:6]))),
            "spring": spring, "amplitudes": tuple(float(a) for a in design[0::2])}


def built_spring(n_units: int = 3) -> dict[str, float]:
    """The spring of the first ``n_units`` units of the slider example: its pre-set
    energy (J) against the swing of the slider's kinetic energy over a revolution (J)."""
    s = SLIDER
    spring = fourier.units(slider_example()["dec"], n_units=n_units)
    ratio = targets.slider_crank_velocity_ratio(THETA, s["crank"], s["rod"])
    kinetic = 0.5 * s["mass"] * (ratio * _omega(s["rpm"])) ** 2
    return {"preset": preset_energy(*spring), "kinetic_swing": float(np.ptp(kinetic))}


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No rows: the paper reports no number for the Fourier route."""
    return {}


def reproduce() -> None:
    """Nothing to recompute: everything here is computed on the fly."""
