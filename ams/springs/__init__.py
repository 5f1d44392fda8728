"""Magnetic springs (Sec. 2 of the paper): the torque, energy and rotor inertia of each
spring, and the Fourier units that make up a wanted torque.

* :mod:`~ams.springs.kinds` - the springs a crank axle can carry, one frozen class per
  kind (no spring, sine unit, adaptive pair, the Eq. 13 prototype, a Fourier series);
* the formulas, each written once on numpy and CasADi alike, beside the kind that
  uses them: :mod:`~ams.springs.sine` (Eq. 1-3), :mod:`~ams.springs.adaptive`
  (Eq. 4), :mod:`~ams.springs.prototype` (Eq. 13), :mod:`~ams.springs.series` (a sum
  of units) and :mod:`~ams.springs.inertia` (Eq. 6);
* :mod:`~ams.springs.fourier` - a wanted torque decomposed into sine units (Sec. 2.1).

SI units (N m, J, kg m^2); angles in radians.
"""

from .. import lazy_exports

__all__ = ["AdaptiveSpring", "FourierDecomposition", "FourierSeriesSpring", "NoSpring",
           "PrototypeSpring", "SineSpring", "SpringKind", "decompose"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "AdaptiveSpring": "adaptive", "FourierDecomposition": "fourier",
    "FourierSeriesSpring": "series", "NoSpring": "kinds", "PrototypeSpring": "prototype",
    "SineSpring": "kinds", "SpringKind": "kinds", "decompose": "fourier",
})
