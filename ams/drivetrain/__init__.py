"""The drivetrain of the test setup (Sec. 3.1 of the paper): the four-bar's kinematics,
the Eq. 5 model with its spring, one simulator for every model, and the desired spring
torques of a few linkages.

* :mod:`~ams.drivetrain.linkage` - four-bar loop closure (Table 1);
* :mod:`~ams.drivetrain.model` - the model (Eq. 5, Table 2), :class:`DrivetrainConfig`;
* :mod:`~ams.drivetrain.sim` - the zero-order-hold simulator, :func:`simulate`;
* :mod:`~ams.drivetrain.targets` - torques a spring would have to supply (Sec. 2.1).

SI units; angles in radians.
"""

from .. import lazy_exports

__all__ = ["DrivetrainConfig", "Kinematics", "SimResult", "kinematics", "simulate"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "DrivetrainConfig": "model", "Kinematics": "linkage", "SimResult": "sim",
    "kinematics": "linkage", "simulate": "sim",
})
