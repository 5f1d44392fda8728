"""A design tool for a user's own machine (beyond the paper): a TOML machine file with
its load table, the envelope solved without a spring, with a sine spring and with an
adaptive spring, and an HTML report.

* :mod:`~ams.design.machine` - the machine file (:func:`load_machine`);
* :mod:`~ams.design.examples` - load tables of the shipped example machines;
* :mod:`~ams.design.run` - the design run (:func:`run_design`);
* :mod:`~ams.design.report` - the HTML report (:func:`write_report`);
* :mod:`~ams.design.cli` - ``python -m ams design MACHINE.toml``.
"""

from .. import lazy_exports

__all__ = ["DesignRun", "Machine", "MachineFileError", "load_machine", "run_design",
           "write_report"]

__getattr__, __dir__ = lazy_exports(__name__, {
    "DesignRun": "run", "Machine": "machine", "MachineFileError": "machine",
    "load_machine": "machine", "run_design": "run", "write_report": "report",
})
