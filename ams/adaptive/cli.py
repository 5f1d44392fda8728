"""``python -m ams sweep``: a sweep of operating points from the command line.

For example ``python -m ams sweep --rpm 300:600:25 --theta-init 3.3 --spring adaptive
--jobs 2`` solves 13 points, prints the summary table and writes ``sweep.csv`` and
``sweep.json`` to ``--out``. Value flags take one number, a comma list, or a range:
``--rpm a:b:step`` (RPM, b included), ``--theta-init a:b:n`` (n angles in rad from a
to b, b excluded: angles are periodic); a number may be written with ``pi``
(``2pi``, ``pi/2``).
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path
from typing import Any

from ..core.files import check_output_folder, worker_count
from ..ocp import OcpConfig
from ..repro.cache import CACHE_DIR_ENV, user_cache
from ..springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring, SineSpring, SpringKind
from . import sweep

#: Spring kinds by their flag value.
SPRINGS = ("none", "sine", "adaptive", "prototype")
_PI = re.compile(r"^([+-]?[0-9.eE+-]*)\*?pi(?:/([0-9.eE+-]+))?$")


def _number(text: str) -> float:
    text = text.strip()
    match = _PI.match(text)
    try:
        if match:
            factor = float(match.group(1)) if match.group(1) not in ("", "+", "-") else float(
                match.group(1) + "1")
            divisor = float(match.group(2)) if match.group(2) else 1.0
            if divisor == 0:
                raise argparse.ArgumentTypeError(f"{text!r} divides by zero")
            value = factor * math.pi / divisor
        else:
            value = float(text)
    except (ValueError, OverflowError):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def parse_values(text: str, range_kind: str) -> list[float]:
    """The values of a flag: ``x``, ``x,y,...`` or ``a:b:c``; for ``range_kind``
    ``"step"`` c is the step (b included), for ``"count"`` the number of values (b
    excluded). Raises ``argparse.ArgumentTypeError`` (argparse names the flag)."""
    parts = text.split(":")
    if len(parts) == 1:
        values = [_number(t) for t in text.split(",") if t.strip()]
        if not values:
            raise argparse.ArgumentTypeError("no value given")
        return values
    if len(parts) != 3:
        last = "step" if range_kind == "step" else "n"
        raise argparse.ArgumentTypeError(f"a range is a:b:{last}, got {text!r}")
    a, b, c = (_number(t) for t in parts)
    if range_kind == "step":
        if c <= 0 or b < a:
            raise argparse.ArgumentTypeError(
                f"a:b:step needs a <= b and step > 0, got {text!r}")
        count = int(math.floor((b - a) / c + 1e-9)) + 1
        return [a + k * c for k in range(count)]
    if c < 1 or c != int(c):
        raise argparse.ArgumentTypeError(f"a:b:n needs an integer n >= 1, got {text!r}")
    return [a + (b - a) * k / int(c) for k in range(int(c))]


def _positive_int():
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
        return value
    return parse


def positive():
    """An argparse type: any number > 0 (its unit, N m, s or revolutions, is the option's),
    written as the CLI reads numbers (``2pi``, ``1e-3``)."""
    def parse(text: str) -> float:
        value = _number(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
        return value
    return parse


def _springs(text: str) -> list[str]:
    names = [t.strip() for t in text.split(",") if t.strip()]
    bad = [n for n in names if n not in SPRINGS]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"expected a comma list of {'|'.join(SPRINGS)}, got {text!r}")
    return names


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``sweep`` subcommand to ``sub`` (what ``add_subparsers`` returned)."""
    p = sub.add_parser("sweep", help="solve a grid of operating points", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)

    def rpm(text: str) -> list[float]:
        values = parse_values(text, "step")
        if min(values) <= 0:
            raise argparse.ArgumentTypeError(f"speeds must be > 0 RPM, got {text!r}")
        return values

    p.add_argument("--rpm", type=rpm, default=[600.0],
                   help="mean crank speed(s) in RPM: x, x,y or a:b:step (default 600)")
    p.add_argument("--theta-init", type=lambda t: parse_values(t, "count"),
                   default=[3.3], help="initial crank angle(s) in rad: x, x,y or a:b:n "
                   "(b excluded; default 3.3)")
    p.add_argument("--spring", type=_springs, default=["adaptive"],
                   help=f"spring kind(s), comma list of {'|'.join(SPRINGS)} (default adaptive)")
    p.add_argument("--unit-amplitude", type=positive(), default=None,
                   help="amplitude of each adaptive unit in N m (default 10)")
    p.add_argument("--revolutions", type=positive(), default=10.0,
                   help="crank revolutions of the horizon (default 10)")
    p.add_argument("--starts", type=_positive_int(), default=5,
                   help="multistart count of a cold point (default 5)")
    p.add_argument("--torque-limit", type=positive(), default=20.0,
                   help="motor torque limit in N m (default 20)")
    p.add_argument("--jobs", type=_positive_int(), default=1,
                   help="parallel tasks (default 1)")
    p.add_argument("--chains", type=_positive_int(), default=None,
                   help="warm-start chains per spring kind (default: --jobs)")
    p.add_argument("--guard", action="store_true",
                   help="re-solve each point from its neighbours' solutions, keep the best")
    p.add_argument("--out", type=Path, default=Path("."),
                   help="folder for sweep.csv and sweep.json (default .)")
    p.add_argument("--cache", type=Path, default=None,
                   help=f"cache folder (default ${CACHE_DIR_ENV} or .cache/ams beside data; "
                   "never data/results, which holds the book's results)")
    p.add_argument("--recompute", action="store_true", help="solve every point again")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def run_command(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    """Run ``python -m ams sweep`` with parsed ``args`` (errors through ``parser``)."""
    if args.unit_amplitude is not None and "adaptive" not in args.spring:
        parser.error("--unit-amplitude applies only to --spring adaptive")
    cache_root = user_cache() if args.cache is None else args.cache
    try:
        check_output_folder("--out", args.out)
        check_output_folder("--cache", cache_root)
    except ValueError as exc:
        parser.error(str(exc))
    jobs = worker_count("--jobs", args.jobs)
    unit = 10.0 if args.unit_amplitude is None else args.unit_amplitude
    kinds: dict[str, SpringKind] = {"none": NoSpring(), "sine": SineSpring(),
                                    "prototype": PrototypeSpring(),
                                    "adaptive": AdaptiveSpring(unit_amplitude=unit)}
    try:
        base = OcpConfig(revolutions=args.revolutions, starts=args.starts,
                         torque_limit=args.torque_limit)
        configs = sweep.grid(base, rpm=args.rpm, theta_init=args.theta_init,
                             springs=[kinds[n] for n in args.spring])
    except ValueError as exc:
        parser.error(str(exc))
    result = sweep.run(configs, jobs=jobs, chains=args.chains or args.jobs, guard=args.guard,
                       recompute=args.recompute, root=cache_root, progress=not args.quiet)
    print(result.table.format())
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path = result.table.to_csv(args.out / "sweep.csv")
    json_path = result.table.to_json(args.out / "sweep.json")
    failed = int((~result.table.success).sum())
    print(f"{len(configs)} points ({result.solved} solved, {len(configs) - result.solved} "
          f"from the cache, {failed} failed) in {result.wall:.1f} s; wrote {csv_path} and "
          f"{json_path}")
    return 0
