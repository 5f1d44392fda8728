"""Magnetic springs (Sec. 2 of the paper): the torque, energy and rotor inertia of each
spring, and the Fourier units that make up a wanted torque.

* :mod:`~ams.springs.kinds` - the springs a crank axle can carry, one frozen class per
  kind (no spring, sine unit, adaptive pair, the Eq. 13 prototype, a Fourier series);
* :mod:`~ams.springs.models` - the formulas (Eq. 1-4, 6, 13), on numpy and CasADi alike;
* :mod:`~ams.springs.fourier` - a wanted torque decomposed into sine units (Sec. 2.1).

SI units (N m, J, kg m^2); angles in radians.
"""

from .. import lazy_exports

__all__ = ["AdaptiveSpring", "FourierDecomposition", "FourierSeriesSpring", "NoSpring",
           "PrototypeSpring", "SineSpring", "SpringKind", "decompose"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "AdaptiveSpring": "kinds", "FourierDecomposition": "fourier",
    "FourierSeriesSpring": "kinds", "NoSpring": "kinds", "PrototypeSpring": "kinds",
    "SineSpring": "kinds", "SpringKind": "kinds", "decompose": "fourier",
})
