"""Property test of the design tool's entry points (the load table, Coulomb friction, the
example load generators, the operating points of a machine): bad numbers give a clear
error or a finite result (the rules of an entry are in :mod:`fuzzing`). Every public
function or class of :data:`MODULES` needs an entry in :data:`TABLE` or a reason in
:data:`EXEMPT`. The machine file itself is checked key by key in ``test_machine_file``."""

from __future__ import annotations

from functools import cache

import numpy as np
from fuzzing import Entry, table_tests, uncovered

from ams.core import loads as mechanism
from ams.core.params import default_setup
from ams.design import cli as design_cli
from ams.design import examples as machine_examples
from ams.design import machine
from ams.design import report as design_report
from ams.design import run as design_run
from ams.springs.kinds import SineSpring

MODULES = (design_cli, design_report, design_run, machine, machine_examples, mechanism)
#: Public callables without an entry, and why.
EXEMPT = {
    "design_cli.add_parser": "argparse plumbing (the CLI is tested end to end in "
                             "test_machine_cli)",
    "design_cli.run_command": "argparse plumbing (tested end to end in test_machine_cli)",
    "design_report.figures": "draws a DesignRun (a record built by run_design); no numbers "
                             "of its own",
    "design_report.point_rows": "formats a DesignRun; no numbers of its own",
    "design_report.summary": "formats a Machine and a DesignRun; no numbers of its own",
    "design_report.write_report": "writes a DesignRun's report to a folder (test_machine_cli)",
    "design_run.DesignRun": "a result record built by run_design()",
    "design_run.run_design": "the whole design run of a Machine (built by load_machine, "
                             "every key checked there); tested end to end in "
                             "test_machine_cli",
    "design_run.failures": "lists a DesignRun's failed points; no numbers of its own",
    "design_run.fe_unit": "reads the cached FE design; NaN by design when it is not cached",
    "machine.Machine": "a record built by load_machine(), which checks every key",
    "machine.MachineFileError": "an exception class",
    "machine.load_machine": "reads a file; every malformed-file case is in "
                            "test_machine_file",
    "machine.read_table": "reads a CSV; its malformed cases are in test_machine_file",
    "machine_examples.write_table": "writes a table to a CSV file",
    "mechanism.LoadTerms": "a result record built by evaluate()",
}

TABLE_LOAD = mechanism.TableLoad(
    inertia=tuple(0.01 + 0.002 * np.cos(mechanism.grid(32))),
    torque=tuple(0.5 * np.sin(2 * mechanism.grid(32))),
    damping=tuple(np.full(32, 0.01)), harmonics=6)


@cache
def press() -> machine.Machine:
    return machine.load_machine("examples/press.toml")


TABLE: list[Entry] = [
    Entry(mechanism.grid, {"n": 32}),
    Entry(mechanism.TableLoad, {"inertia": TABLE_LOAD.inertia, "torque": TABLE_LOAD.torque,
                                "damping": TABLE_LOAD.damping, "harmonics": 6},
          ("inertia", "inertia[0]", "torque[3]", "damping[1]", "harmonics")),
    Entry(mechanism.Coulomb, {"torque": 0.2, "speed": 0.5}),
    Entry(mechanism.coulomb_torque, {"omega": np.array([1.0, -2.0]),
                                     "friction": mechanism.Coulomb(0.2, 0.5)}),
    Entry(mechanism.evaluate, {"table": TABLE_LOAD, "theta": np.linspace(0.0, 6.0, 5)}),
    Entry(mechanism.fourier_coefficients, {"samples": np.sin(mechanism.grid(16)),
                                           "harmonics": 3}),
    Entry(machine_examples.slider_crank_table, {"n": 72, "crank": 0.05, "rod": 0.2,
                                                "mass": 20.0, "force": 800.0,
                                                "press_angle": 0.5}),
    Entry(machine_examples.cam_table, {"n": 72, "arm_inertia": 0.05, "stroke": 1.2,
                                       "stiffness": 2.0, "bearing": 0.01,
                                       "cam_inertia": 0.002}),
    Entry(machine_examples.fourbar_table, {"setup": default_setup(), "n": 64, "branch": 1},
          ("setup", "n", "branch", "setup.load.inertia")),
    Entry(machine.configs, lambda: {"machine": press(), "spring": SineSpring(order=1)},
          ("machine", "spring")),
]


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 10)


def test_every_module_of_ams_is_fuzzed():
    """Every module with public callables is in the MODULES of one fuzz table; the
    chapters' result modules (``ams.results``: they read and write the committed cache,
    their arguments are fixed operating points and flags) and ``ams.__main__`` are not."""
    import importlib
    import pkgutil

    import test_fuzz_fem
    import test_fuzz_inputs
    import test_fuzz_models
    import test_fuzz_packages

    import ams

    fuzzed = {m.__name__ for t in (test_fuzz_inputs, test_fuzz_models, test_fuzz_packages,
                                   test_fuzz_fem) for m in t.MODULES}
    fuzzed |= {m.__name__ for m in MODULES}
    missing = []
    for info in pkgutil.walk_packages(ams.__path__, "ams."):
        if info.name.startswith("ams.results") or info.name == "ams.__main__":
            continue
        mod = importlib.import_module(info.name)
        if uncovered((mod,), [], {}) and info.name not in fuzzed:
            missing.append(info.name)
    assert missing == []
