"""Command line: ``python -m ams scorecard [--json] [--recompute] [--update-reference]
[--check-reference]``, ``python -m ams reproduce [module ...]``, ``python -m ams
sweep ...`` (see :mod:`ams.sweep_cli`) and ``python -m ams design MACHINE.toml [--out
DIR] [--jobs N]`` (see :mod:`ams.design_cli`)."""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time

from . import design_cli, sweep_cli
from . import scorecard as sc
from . import scorecard_reference as ref
from .cache import RESULTS

__all__ = [
    "main",
]


def _reproduce(names: list[str]) -> None:
    """Recompute the results of the given ``ams.results`` modules (all if none), then
    delete the cached files that this run did not write again in the result folders it
    wrote to (stale results)."""
    modules = sc.result_modules()
    chosen = [m for m in modules if not names or m.rsplit(".", 1)[-1] in names]
    if names and len(chosen) != len(names):
        known = [m.rsplit(".", 1)[-1] for m in modules]
        raise SystemExit(f"unknown results module in {names}; known: {known}")
    start = time.time() - 1.0
    for name in chosen:
        print(f"== reproduce {name}", flush=True)
        t0 = time.perf_counter()
        importlib.import_module(name).reproduce()
        print(f"   done in {time.perf_counter() - t0:.1f} s", flush=True)
    if RESULTS.is_dir():
        # Stale: older than this run, in a result folder this run wrote to (all folders
        # when every module was reproduced).
        folders = [f for f in RESULTS.iterdir() if f.is_dir()]
        if names:
            folders = [f for f in folders
                       if any(p.stat().st_mtime >= start for p in f.iterdir() if p.is_file())]
        stale = [p for f in folders for p in f.iterdir()
                 if p.is_file() and p.stat().st_mtime < start]
        for path in stale:
            path.unlink()
        if stale:
            print(f"removed {len(stale)} stale cached files")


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
    p_re = sub.add_parser("reproduce", help="recompute cached results from scratch")
    p_re.add_argument("modules", nargs="*", help="names of ams.results modules (default: all)")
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
        return design_cli.run_command(args, p_de)
    if args.command == "reproduce":
        _reproduce(args.modules)
        return 0
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
