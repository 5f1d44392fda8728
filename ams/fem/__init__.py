"""A small 2D magnetostatic finite-element solver for radial-flux magnetic springs (our FEMM).

The paper designs its spring with FEMM (Sec. 4.1); ``ams.fem`` is an open replacement for
the spring's geometry: concentric rotor and stator rings of magnets on back irons.

Pipeline (one concept per module):

* :mod:`~ams.fem.geometry` - rings, magnets (radial, parallel, Halbach-like), validation;
* :mod:`~ams.fem.materials` - air, linear iron, NdFeB 42H, the M-19 B-H curve;
* :mod:`~ams.fem.mesh` - structured polar mesh with exact magnet edges and a sliding band;
* :mod:`~ams.fem.assemble` - vectorised first-order triangle assembly;
* :mod:`~ams.fem.solver` - linear solve, Newton with line search for B-H iron;
* :mod:`~ams.fem.fields` - flux density and stored energy;
* :mod:`~ams.fem.torque` - Arkkio and Maxwell-stress torque per metre of length;
* :mod:`~ams.fem.exact` - exact per-harmonic reference for linear concentric annuli;
* ``ams.fem.design.space`` - the component design's parameters (Table 4) and map;
* ``ams.fem.design.cost`` - its cost (Eq. 10-12), torque match, starts, one evaluation;
* ``ams.fem.design.search`` - NOMAD 4 and SciPy searches with an evaluation log;
* ``ams.fem.design.femm_lua`` - a FEMM 4.2 Lua script of a geometry and its torque sweep;
* ``ams.fem.drawing`` - drawings of a geometry and its field.

Arguments are checked once, at the boundary: the configuration objects (magnets, rings,
geometries, materials, :class:`MeshSpec`, and the design's ``GeometryLimits``,
``DesignSpace``, ``DesignProblem``) validate themselves on construction; the functions
named here and in :mod:`ams.fem.design`, and the file readers, check their arguments
before any work (a ``ValueError`` or ``TypeError`` naming the parameter, its value and
what was expected). Every other function of the sub-modules takes such validated objects
and does not check them again.

Units: SI (m, T, A/m, Wb/m, N m/m); angles in radians.
"""

from .geometry import Magnet, Part, SpringGeometry, pole_magnets, reference_spring
from .materials import AIR, BHCurve, LinearMaterial, MagnetMaterial, linear_iron, load_bh_curve
from .mesh import MeshSpec, build_mesh
from .solver import ConvergenceError, prepare  # the function is ams.fem.solver.solve
from .torque import arkkio, maxwell, scale_to_length, torque_curve

__all__ = [
    "AIR",
    "BHCurve",
    "ConvergenceError",
    "LinearMaterial",
    "Magnet",
    "MagnetMaterial",
    "MeshSpec",
    "Part",
    "SpringGeometry",
    "arkkio",
    "build_mesh",
    "linear_iron",
    "load_bh_curve",
    "maxwell",
    "pole_magnets",
    "prepare",
    "reference_spring",
    "scale_to_length",
    "torque_curve",
]
