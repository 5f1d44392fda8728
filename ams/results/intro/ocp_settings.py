"""The OCP settings the paper states (Sec. 3.3), as the code's defaults: the scorecard
compares them with the paper so that a changed default shows."""

from __future__ import annotations

from ...ocp import OcpConfig
from ...springs.kinds import AdaptiveSpring


def ocp_inputs() -> dict[str, float]:
    """Default OCP settings of :class:`ams.ocp.OcpConfig` (and the adaptive spring's unit
    amplitude, N m) by scorecard row id (SI units; the speed tolerance in %)."""
    cfg = OcpConfig()
    return {
        "ocp.sample_time": cfg.sample_time,
        "ocp.intervals": float(cfg.n),
        "ocp.torque_limit": cfg.torque_limit,
        "ocp.revolutions": cfg.revolutions,
        "ocp.theta_init": cfg.theta_init,
        "ocp.speed_tolerance": 100.0 * cfg.bounds.tolerance,
        "design.unit_amplitude": AdaptiveSpring().unit_amplitude,
    }


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the OCP-input rows."""
    return ocp_inputs()


def reproduce() -> None:
    """Nothing to recompute: these are inputs."""
