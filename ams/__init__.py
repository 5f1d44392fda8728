"""ams: an open reproduction of Mrak et al., "Novel Adaptive Magnetic Springs for
Reliable Industrial Variable Stiffness Actuation", Actuators 2023, 12(5), 191.

SI units throughout; angles in radians. The names a user starts from are
re-exported here; each lives in the module named after its concept of the paper:

* Table 1 parameters: :func:`~ams.core.default_setup`, :func:`~ams.core.load_setup`,
  :class:`~ams.core.Setup`;
* spring kinds (Eq. 1, 4, 13): :class:`.NoSpring`, :class:`.SineSpring`,
  :class:`.AdaptiveSpring`, :class:`.PrototypeSpring`, :class:`.FourierSeriesSpring`;
* Fourier units of a wanted torque (Sec. 2.1): :func:`.decompose`;
* the drivetrain (Eq. 5) and its simulator: :class:`.DrivetrainConfig`,
  :func:`~ams.drivetrain.simulate`;
* the co-design OCP (Eq. 7-9): :class:`.OcpConfig`, :class:`.SpeedBounds`,
  :func:`~ams.ocp.solve`, :class:`.OcpResult`;
* paper vs ours: :func:`ams.repro.scorecard.scorecard` (also ``python -m ams scorecard``).
"""

from collections.abc import Callable
from importlib import import_module


def lazy_exports(package: str, exports: dict[str, str]
                 ) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` of a package face whose names, ``{name: submodule}``,
    are imported on first use (PEP 562): importing one module of a sub-package then
    imports none of its siblings, so the cache key of a result covers only the code
    it really uses."""

    def getattr_(name: str) -> object:
        if name in exports:
            return getattr(import_module(f"{package}.{exports[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted(set(vars(import_module(package))) | set(exports))

    return getattr_, dir_


#: Where each re-exported name lives (loaded on first use, see :func:`lazy_exports`).
_EXPORTS = {
    "AdaptiveSpring": "springs.kinds", "DrivetrainConfig": "drivetrain.model",
    "FourierSeriesSpring": "springs.kinds", "NoSpring": "springs.kinds", "OcpConfig": "ocp",
    "OcpResult": "ocp", "PrototypeSpring": "springs.kinds", "Setup": "core.params",
    "SineSpring": "springs.kinds", "SpeedBounds": "ocp", "decompose": "springs.fourier",
    "default_setup": "core.params", "load_setup": "core.params",
    "simulate": "drivetrain.sim", "solve": "ocp",
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__version__ = "0.1.0"

__all__ = [
    "AdaptiveSpring",
    "DrivetrainConfig",
    "FourierSeriesSpring",
    "NoSpring",
    "OcpConfig",
    "OcpResult",
    "PrototypeSpring",
    "Setup",
    "SineSpring",
    "SpeedBounds",
    "decompose",
    "default_setup",
    "load_setup",
    "simulate",
    "solve",
]
