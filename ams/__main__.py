"""Command line: ``python -m ams scorecard [--json] [--recompute] [--update-reference]
[--check-reference]``, ``python -m ams reproduce [--all] [--prune] [module ...]``, ``python -m ams
sweep ...`` (see :mod:`ams.adaptive.cli`) and ``python -m ams design MACHINE.toml [--out
DIR] [--jobs N]`` (see :mod:`ams.design.cli`)."""

from __future__ import annotations

import argparse
import json
import sys

from .adaptive import cli as sweep_cli
from .design import cli as design_cli
from .repro import reference as ref
from .repro import scorecard as sc
from .repro.reproduce import reproduce


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m ams``."""
    parser = argparse.ArgumentParser(prog="python -m ams", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p_sc = sub.add_parser("scorecard", help="paper vs ours, from the cached results")
    p_sc.add_argument("--json", action="store_true", help="print a JSON list of rows")
    p_sc.add_argument("--recompute", action="store_true", help="recompute every result first")
    p_sc.add_argument("--update-reference", action="store_true",
                      help=f"rewrite {ref.REFERENCE.name} from the computed values")
    p_sc.add_argument("--check-reference", action="store_true",
                      help=f"compare with {ref.REFERENCE.name}; exit 1 if a number changed")
    p_re = sub.add_parser("reproduce", help="compute the missing or stale cached results")
    p_re.add_argument("modules", nargs="*",
                      help="chapter modules under ams.results, e.g. rig.ilc (default: all)")
    p_re.add_argument("--all", action="store_true", dest="everything",
                      help="recompute every result from scratch")
    p_re.add_argument("--prune", action="store_true",
                      help="after a run of every chapter, remove the cached files of "
                      "data/results that no chapter read")
    p_sw = sweep_cli.add_parser(sub)
    p_de = design_cli.add_parser(sub)
    args = parser.parse_args(argv)

    if args.command == "scorecard":
        rows = sc.scorecard(recompute=args.recompute)
        if args.update_reference:
            ref.write_reference(rows)
            print(f"wrote {ref.REFERENCE}", file=sys.stderr)
        if args.check_reference:
            diff = ref.differences(rows, ref.load_reference())
            print("\n".join(diff) or f"all rows match {ref.REFERENCE.name}", file=sys.stderr)
            if diff:
                return 1
        if args.json:
            json.dump(sc.as_dicts(rows), sys.stdout, indent=1)
            print()
        else:
            print(sc.format_table(rows))
        return 0
    if args.command == "sweep":
        return sweep_cli.run_command(args, p_sw)
    if args.command == "design":
        from .results import component_design  # the FE-designed unit the report scales

        return design_cli.run_command(args, p_de, fe_unit=component_design.fe_unit)
    if args.command == "reproduce":
        try:
            reproduce(args.modules, everything=args.everything, prune=args.prune)
        except ValueError as exc:
            parser.error(str(exc))
        return 0
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
