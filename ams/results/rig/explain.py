"""Why the rig's scorecard rows are off, computed from the calibration study
(:mod:`ams.results.rig.calibrated`): for each Sec. 5 statement, whether a physically
bounded rig can reach the paper's value (a linearised reach from the Jacobian at the
fit), and what the calibrated rig gives for the uncalibrated rig's rows. Kept apart
from the cached study so that the wording does not touch its cache key."""

from __future__ import annotations

from functools import cache as memo

import numpy as np

from ...repro import cache, scorecard
from ...rig import calibration, uncertain
from .calibrated import PREFIX, study, uncalibrated_row


def reach(c: calibration.Calibration, key: str) -> tuple[float, float, str]:
    """Linearised reach of the fitted rig towards the paper's value of ``key``: the
    change needed (paper - fit), the largest change all parameters together can make in
    that direction within their ranges (Jacobian at the fit), and the parameter that
    contributes most."""
    i = c.keys.index(key)
    need = float(c.paper[i] - c.at_fit[i])
    z = (c.fitted - c.low) / (c.high - c.low)
    row = c.jac_fit[i]
    room = np.where(row * need > 0, 1.0 - z, z)
    parts = np.abs(row) * room
    return need, float(np.sum(parts)), c.names[int(np.argmax(parts))]


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def off_reasons() -> dict[str, tuple[str, str]]:
    """Why each rig row that is off is off, from the calibration study: row id ->
    (reason, section label)."""
    return _reasons()


@memo
def _reasons() -> dict[str, tuple[str, str]]:
    try:
        c = study()
    except cache.StaleResult:
        return {}
    refs = {r.id: r for r in scorecard.references()}
    fitted = [j for j in range(len(c.names)) if c.fitted_mask[j]]
    units = [uncertain.PARAMETERS[j].unit for j in fitted]
    nominal = ", ".join(f"{c.names[j]} {_fmt(c.nominal[j])} {u}" for j, u in zip(fitted, units,
                                                                                  strict=True))
    changes = ", ".join(f"{c.names[j]} {_fmt(c.fitted[j])} {u}" for j, u in zip(fitted, units,
                                                                                strict=True))
    out = {}
    for i, key in enumerate(c.keys):
        cal_id = PREFIX + key
        need, can, top = reach(c, key)
        ref = refs[cal_id]
        cal_ok = scorecard.status(ref, float(c.at_fit[i])) == "ok"
        if can < abs(need):
            why = (f"no physical setting reaches it: every parameter at its helpful bound "
                   f"moves it by {_fmt(can)} of the {_fmt(abs(need))} {ref.unit} needed "
                   f"(linearised; mostly {top})")
        else:
            why = (f"within the parameters' reach ({_fmt(can)} {ref.unit} for "
                   f"{_fmt(abs(need))} needed, mostly {top}), not at the setting that "
                   "explains the calibration statements")
        out[cal_id] = (why, "rig-calibration")
        un_id = uncalibrated_row(key)
        if un_id in refs:
            fit = (f"calibrated ({changes}) the rig gives {_fmt(float(c.at_fit[i]))} "
                   f"{ref.unit}")
            out[un_id] = (f"the uncalibrated rig: {nominal}; {fit}"
                          + (", within tolerance" if cal_ok else f", still off: {why}"),
                          "rig-calibration")
    return out


