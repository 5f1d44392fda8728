"""A simulated test rig of the four-bar drivetrain (Sec. 2.3, 5): plant with the
mismatches of a real rig, encoder, 4 kHz PI + feed-forward controller, the
experiment of Table 5 and iterative learning control.

The names a user starts from (each checks its arguments; the modules' other functions
take checked ones):

* settings: :class:`RigSettings`, :class:`Mismatches`, :class:`PIGains` (or
  :func:`design_gains`), :class:`DriveCycle`, :class:`IlcSettings`,
  :class:`PresetManoeuvre`;
* one run of the rig: :func:`run_rig` -> :class:`RigRun`;
* the experiment of Table 5: :func:`experiment_ocp_config` (the OCPs to solve),
  ``CASES`` of :class:`Case`, :func:`run_case`;
* iterative learning control: :func:`run_ilc` -> :class:`IlcHistory`;
* pre-setting the spring (Sec. 5.3): :func:`simulate_preset` -> :class:`PresetResult`,
  :func:`breakeven_time`, :func:`preset_energy`.

SI units; angles in radians.
"""

from .. import lazy_exports

__all__ = ["CASES", "Case", "DriveCycle", "IlcHistory", "IlcSettings", "Mismatches", "PIGains",
           "PresetManoeuvre", "PresetResult", "RigRun", "RigSettings", "breakeven_time",
           "design_gains", "experiment_ocp_config", "preset_energy", "run_case", "run_ilc",
           "run_rig", "simulate_preset"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "CASES": "experiment", "Case": "experiment", "DriveCycle": "cycle", "IlcHistory": "ilc",
    "IlcSettings": "ilc", "Mismatches": "plant", "PIGains": "controller",
    "PresetManoeuvre": "preset", "PresetResult": "preset", "RigRun": "run",
    "RigSettings": "run", "breakeven_time": "preset", "design_gains": "controller",
    "experiment_ocp_config": "model_link", "preset_energy": "preset", "run_case": "experiment",
    "run_ilc": "ilc", "run_rig": "run", "simulate_preset": "preset",
})
