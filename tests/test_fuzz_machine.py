"""Property test of the design tool's entry points (the load table and Coulomb friction
of the machine file; the machine file itself is checked key by key in
``test_machine_file``, the design CLI end to end in ``test_machine_cli``): bad numbers
give a clear error or a finite result (the rules of an entry are in :mod:`fuzzing`).

The fuzz tables cover the user-facing surface only: the names of the sub-package faces
(``__all__`` of ``ams`` and of each ``ams.<package>``), which check their arguments, and
the configuration objects, which check themselves when built; every other function
takes checked arguments. :func:`test_every_face_of_ams_is_fuzzed` requires an entry (in
one of the tables) or a reason for every function and class of every face.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np
from fuzzing import Entry, entry_id, table_tests

import ams
from ams.core import loads

#: Modules whose every public callable needs an entry here: none (see the faces' test).
MODULES: tuple = ()
#: Face names without an entry in any table, and why.
EXEMPT = {
    "design.cli.add_parser": "argparse plumbing (the CLI is tested end to end in "
                             "test_machine_cli)",
    "design.cli.run_command": "argparse plumbing (tested end to end in test_machine_cli)",
    "design.machine.Machine": "a record built by load_machine(), which checks every key",
    "design.machine.MachineFileError": "an exception class",
    "design.machine.load_machine": "reads a file; every malformed-file case is in "
                                   "test_machine_file",
    "design.run.DesignRun": "a result record built by run_design()",
    "design.run.run_design": "the whole design run of a Machine (built by load_machine, "
                             "every key checked there); tested end to end in "
                             "test_machine_cli",
    "design.report.write_report": "writes a DesignRun's report to a folder (test_machine_cli)",
    "core.loads.LoadTerms": "a result record built by evaluate()",
    "core.metrics.Energy": "a result record built by energy()",
    "core.params.Setup": "its parts are fuzzed field by field (Motor, Linkage, ...)",
    "core.params.load_setup": "reads a file; its numbers are checked in test_infrastructure",
    "drivetrain.linkage.Kinematics": "a result record built by kinematics()",
    "drivetrain.sim.SimResult": "a result record built by simulate()",
    "repro.cache.StaleResult": "an exception class",
    "repro.cache.load_only": "takes only a folder (a context manager)",
    "repro.scorecard.Row": "a record built by scorecard() from a Reference and our value",
    "rig.ilc.IlcHistory": "a result record built by run_ilc()",
    "rig.preset.PresetResult": "a result record built by simulate_preset()",
    "rig.run.RigRun": "a result record built by run_rig()",
}

TABLE_LOAD = loads.TableLoad(
    inertia=tuple(0.01 + 0.002 * np.cos(loads.grid(32))),
    torque=tuple(0.5 * np.sin(2 * loads.grid(32))),
    damping=tuple(np.full(32, 0.01)), harmonics=6)


TABLE: list[Entry] = [
    Entry(loads.TableLoad, {"inertia": TABLE_LOAD.inertia, "torque": TABLE_LOAD.torque,
                            "damping": TABLE_LOAD.damping, "harmonics": 6},
          ("inertia", "inertia[0]", "torque[3]", "damping[1]", "harmonics")),
    Entry(loads.Coulomb, {"torque": 0.2, "speed": 0.5}),
]


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 10)


def faces() -> list[str]:
    """``ams`` and every sub-package of it (their ``__init__`` is the face), but the
    chapters' result modules (``ams.results``: they read and write the committed cache,
    their arguments are fixed operating points and flags)."""
    names = ["ams"]
    for info in pkgutil.walk_packages(ams.__path__, "ams."):
        if info.ispkg and not info.name.startswith("ams.results") \
                and info.name.count(".") == 1:
            names.append(info.name)
    return names


def face_callables(name: str) -> set[str]:
    """Entry ids (:func:`fuzzing.entry_id`) of the functions and classes a face exports."""
    face = importlib.import_module(name)
    out = set()
    for public in getattr(face, "__all__", ()):
        obj = getattr(face, public)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            out.add(entry_id(obj))
    return out


def test_every_face_of_ams_is_fuzzed():
    """Every function and class that a face exports (and the CLI, ``ams.__main__``) has an
    entry in one of the fuzz tables or a reason in one of their EXEMPT tables."""
    import test_fuzz_fem
    import test_fuzz_inputs
    import test_fuzz_models
    import test_fuzz_packages

    tables = (test_fuzz_inputs, test_fuzz_models, test_fuzz_packages, test_fuzz_fem,
              importlib.import_module(__name__))
    known = {e.id for t in tables for e in t.TABLE} | {k for t in tables for k in t.EXEMPT}
    missing = sorted(i for name in faces() for i in face_callables(name) - known)
    assert missing == []
