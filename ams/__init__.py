"""ams: an open reproduction of Mrak et al., "Novel Adaptive Magnetic Springs for
Reliable Industrial Variable Stiffness Actuation", Actuators 2023, 12(5), 191.

SI units throughout; angles in radians.
"""

__version__ = "0.1.0"
