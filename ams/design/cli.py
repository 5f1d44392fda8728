"""``python -m ams design MACHINE.toml [--out DIR] [--jobs N] [--cache C]``: size the
adaptive spring for a machine described by a machine file (:mod:`ams.design.machine`), run
the design over its envelope (:mod:`ams.design.run`, points cached under ``DIR/cache`` or
``C``, so a second run only reads) and write the report (:mod:`ams.design.report`) into ``DIR``.

Exit status 0 when every point was solved; 1 when some point cannot be driven within
its limits (each such point and its binding limit is printed, and the report of the
other points is written); 2 for a malformed machine file or bad arguments.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..core.files import check_output_folder, worker_count
from .machine import MachineFileError, MachineUnsolvable, load_machine
from .report import write_report
from .run import failures, run_design


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``design`` subcommand to ``sub`` (what ``add_subparsers`` returned);
    dimensionless, no numbers."""
    p = sub.add_parser("design", help="size the adaptive spring for your machine",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("machine", type=Path, help="the machine file (TOML)")
    p.add_argument("--out", type=Path, default=None,
                   help="report folder (default: design_<machine file name> beside it)")
    p.add_argument("--jobs", type=int, default=1, help="parallel processes (default 1)")
    p.add_argument("--cache", type=Path, default=None,
                   help="cache folder of the solved points (default: DIR/cache, beside the "
                   "report; never data/results)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    return p


def run_command(args: argparse.Namespace, parser: argparse.ArgumentParser,
                fe_unit: Callable[[float], tuple[float, float]] | None = None) -> int:
    """Run ``python -m ams design`` with parsed ``args``; returns the exit status (no
    units). ``fe_unit`` sizes an FE-designed unit (see :func:`.run_design`)."""
    if args.jobs < 1:
        parser.error(f"--jobs must be an integer >= 1, got {args.jobs!r}")
    out = args.out or args.machine.resolve().parent / f"design_{args.machine.stem}"
    cache_root = args.cache if args.cache is not None else out / "cache"
    try:
        check_output_folder("--out", out)
        check_output_folder("--cache", cache_root)
    except ValueError as exc:
        parser.error(str(exc))
    try:
        machine = load_machine(args.machine)
    except MachineUnsolvable as exc:  # well-formed, but nothing can drive it
        print(f"cannot be driven: {exc}", file=sys.stderr)
        return 1
    except (MachineFileError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    jobs = worker_count("--jobs", args.jobs)
    try:
        result, _ = run_design(machine, jobs=jobs, root=cache_root,
                               progress=not args.quiet, fe_unit=fe_unit)
    except ValueError as exc:  # a well-formed file whose values the model refuses
        print(f"error: {args.machine.name}: {exc}", file=sys.stderr)
        return 2
    paths = write_report(machine, result, out)
    print(f"report: {paths['html']} (also {paths['md'].name}, {paths['csv'].name}, "
          f"{paths['json'].name})")
    bad = failures(result)
    for line in bad:
        print(f"cannot be driven: {line}", file=sys.stderr)
    return 1 if bad else 0
