"""The grid of a sweep: operating points, which points may warm-start which, the
warm-start chains and each point's neighbours (SI units, angles in rad)."""

from __future__ import annotations

import dataclasses
import itertools
import json
from collections.abc import Sequence

import numpy as np

from ..core.checks import ArgumentTypeError, check_instance
from ..ocp import OcpConfig
from ..ocp.guess import start_designs
from ..ocp.problem import as_dict
from ..repro.cache import canonical
from ..springs.kinds import SpringKind

#: Two speeds (RPM) or angles (rad) closer than this are the same grid value.
SAME = 1e-9


def grid(base: OcpConfig, rpm: Sequence[float] | None = None,
         theta_init: Sequence[float] | None = None,
         springs: Sequence[SpringKind] | None = None) -> list[OcpConfig]:
    """The operating points ``base`` with every combination of the given rpm (RPM),
    theta_init (rad) and spring kinds (None: ``base``'s): springs outermost, rpm
    innermost, the rpm running down on every second theta_init (a serpentine), so
    that each point of the list is a grid neighbour of the one before it."""
    check_instance("base", base, OcpConfig)
    for name, values in (("rpm", rpm), ("theta_init", theta_init), ("springs", springs)):
        if values is not None and not isinstance(values, list | tuple | np.ndarray):
            raise ArgumentTypeError(f"{name} must be a list or tuple, got {values!r}")
    rpm = [base.rpm] if rpm is None else [float(x) for x in rpm]
    theta = [base.theta_init] if theta_init is None else [float(x) for x in theta_init]
    kinds = [base.spring] if springs is None else list(springs)
    for name, values in (("rpm", rpm), ("theta_init", theta), ("springs", kinds)):
        if not values:
            raise ValueError(f"{name} must hold at least one value, got {values!r}")
    return [dataclasses.replace(base, spring=k, theta_init=t, rpm=r)
            for k in kinds for row, t in enumerate(theta)
            for r in (rpm if row % 2 == 0 else rpm[::-1])]


def compatible(a: OcpConfig, b: OcpConfig) -> bool:
    """True if a solution of ``a`` can warm-start ``b``: the same spring kind and both
    designs free (or both fixed)."""
    return a.spring == b.spring and (a.design is None) == (b.design is None)


def split_chains(configs: Sequence[OcpConfig], count: int) -> list[list[int]]:
    """The chains of point indices: the list is cut where a point cannot warm-start
    the next (:func:`compatible`), and each such run of points into ``count``
    contiguous, nearly equal chains (so that ``count`` tasks share each kind's work)."""
    runs: list[list[int]] = []
    for i in range(len(configs)):
        if runs and compatible(configs[runs[-1][-1]], configs[i]):
            runs[-1].append(i)
        else:
            runs.append([i])
    return [[int(i) for i in piece] for run in runs
            for piece in np.array_split(np.array(run), min(count, len(run)))]


def chain_tasks(configs: Sequence[OcpConfig], solved: Sequence[bool],
                missing: Sequence[bool], count: int) -> list[tuple[int | None, list[int]]]:
    """The work of a sweep: for each chain of :func:`split_chains` with a ``missing``
    point, the points from its first missing one to its end (each is solved, if
    missing, warm-started from the last ``solved`` point before it in the chain) and
    the seed, the last solved point before them (None: the first is solved cold).
    The largest tasks come first (points times multistart designs), so that parallel
    workers finish together; the order does not change any result."""
    tasks = []
    for chain in split_chains(configs, count):
        first = next((k for k, i in enumerate(chain) if missing[i]), None)
        if first is None:
            continue
        seed = next((i for i in reversed(chain[:first]) if solved[i]), None)
        tasks.append((seed, chain[first:]))
    work = [len(todo) * len(start_designs(configs[todo[0]])) for _, todo in tasks]
    return [t for _, t in sorted(zip(work, tasks, strict=True), key=lambda wt: -wt[0])]


def _rest(config: OcpConfig) -> str:
    """Everything of a point but its rpm and theta_init, as a hashable key."""
    other = {k: v for k, v in as_dict(config).items() if k not in ("rpm", "theta_init")}
    return json.dumps(canonical(other), sort_keys=True)


def _line_neighbours(members: list[int], values: np.ndarray, periodic: bool) -> list[tuple]:
    """Pairs of consecutive values along one grid line (a ring if ``periodic`` and
    the values go round the circle evenly enough: the wrap-around gap at most 1.5
    times the largest other gap)."""
    order = sorted(members, key=lambda i: values[i])
    pairs = list(itertools.pairwise(order))
    if periodic and len(order) > 2:
        gaps = np.diff(values[order])
        wrap = values[order[0]] + 2 * np.pi - values[order[-1]]
        if wrap <= 1.5 * gaps.max():
            pairs.append((order[-1], order[0]))
    return pairs


def neighbours(configs: Sequence[OcpConfig]) -> list[list[int]]:
    """For each point the indices of its neighbours: the points equal to it but in
    rpm or in theta_init, the next value up and down along that line of the grid
    (theta_init wrapped to one turn, closing the ring when the values go round it),
    that it can warm-start (:func:`compatible`)."""
    rpm = np.array([c.rpm for c in configs], float)
    theta = np.mod(np.array([c.theta_init for c in configs], float), 2 * np.pi)
    rest = [_rest(c) for c in configs]
    lines: dict = {}
    for i in range(len(configs)):
        lines.setdefault(("rpm", rest[i], round(theta[i] / SAME)), []).append(i)
        lines.setdefault(("theta", rest[i], round(rpm[i] / SAME)), []).append(i)
    near: list[set[int]] = [set() for _ in configs]
    for (axis, *_), members in lines.items():
        values = rpm if axis == "rpm" else theta
        for a, b in _line_neighbours(members, values, periodic=axis == "theta"):
            if abs(values[a] - values[b]) > SAME and compatible(configs[a], configs[b]):
                near[a].add(b)
                near[b].add(a)
    return [sorted(n) for n in near]
