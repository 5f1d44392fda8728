"""The layer every other sub-package stands on: the test setup's parameters (Table 1),
periodic load tables, the figures of merit (Eq. 9), angle helpers, the numpy/CasADi
switch, argument checks and compiled CasADi functions.

* :mod:`~ams.core.params` - Table 1 and the Eq. 6 scaling law (:func:`default_setup`);
* :mod:`~ams.core.loads` - a periodic load on the drive shaft sampled over one turn;
* :mod:`~ams.core.metrics` - RMS, peak and energy of a drive cycle (Eq. 9);
* :mod:`~ams.core.angles`, :mod:`~ams.core.backend`, :mod:`~ams.core.checks`;
* :mod:`~ams.core.jit`, :mod:`~ams.core.stagewise` - C-compiled CasADi functions.

SI units; angles in radians.
"""

from .. import lazy_exports

__all__ = ["Coulomb", "Energy", "Setup", "TableLoad", "default_setup", "energy", "load_setup",
           "peak", "rms"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "Coulomb": "loads", "Energy": "metrics", "Setup": "params", "TableLoad": "loads",
    "default_setup": "params", "energy": "metrics", "load_setup": "params", "peak": "metrics",
    "rms": "metrics",
})
