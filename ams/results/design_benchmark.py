"""Results of the component-design chapter's optimiser benchmark (beyond the paper; it
tests the paper's Sec. 4.1 claim that the smart start beats a symmetric and a random one):
every method of :data:`ams.fem.design.benchmark.METHODS` on the design of Figure 10
(10 sin(2 theta) N m, the magnet budget of Eq. 6) for :data:`SEEDS` seeds and
:data:`EVALS` distinct evaluations, each run cached on its own
(``data/results/design_bench``), then summarised: the best-so-far curves, their median and
spread over the seeds, and Moré and Wild's performance and data profiles
(:mod:`ams.fem.design.profiles`).

A "problem" of the profiles is a seed; its reference cost ``f0`` is that of the seed's
random start (the start an uninformed method begins from), so a method that starts lower
gets the credit for its start. Costs: the design cost (dimensionless); matches %;
times s.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from ..fem.design import benchmark as bench
from ..fem.design import cost as dc
from ..fem.design import profiles
from ..repro import cache
from . import component_design as cd

CODE = cd.CODE + (bench, profiles, sys.modules[__name__])
#: The seeds every method runs with (each a problem of the profiles).
SEEDS = (0, 1, 2, 3, 4)
#: The budget of distinct evaluations of every run.
EVALS = 300
#: Evaluation counts of the summary table.
CHECKPOINTS = (50, 100, 300)
#: Moré-Wild tolerance: a run has solved a problem once its best cost is within this share
#: of the gap between the random start's cost and the best cost any run found (0.1: it has
#: closed 90 % of the gap).
TAU = 0.1
#: Goal for the whole benchmark on 2 cores (s).
GOAL_SECONDS = 360.0
#: Processes that evaluate candidates in every run (NOMAD's blocks, DE's and CMA-ES's
#: populations).
N_PROCESSES = 2


@dataclass
class BenchmarkRun:
    """One run: ``method``, ``seed``, best cost ``costs`` and best ``matches`` (%) after
    each distinct evaluation (``EVALS`` of them; a run that stopped early keeps its last
    value), ``x`` the best design vector (m and rad, as the space's), ``n_distinct`` the
    distinct candidates asked for, ``n_new`` evaluations solved in this run (the rest came
    from the log),
    ``n_failed`` candidates that could not be scored, wall ``seconds`` of the run and the
    summed solver time ``eval_seconds`` of its candidates, ``stop`` the stopping reason."""

    method: str
    seed: int
    costs: np.ndarray
    matches: np.ndarray
    x: np.ndarray
    n_distinct: int
    n_new: int
    n_failed: int
    seconds: float
    eval_seconds: float
    stop: str


def _run(method: str, seed: int) -> BenchmarkRun:
    space, wanted = cd.sine_space()
    r = bench.run_method(method, space, wanted, seed, EVALS, n_jobs=N_PROCESSES,
                         progress=f"{method}, seed {seed}")
    matches = 100 * np.maximum(0, 1 - np.asarray(r.history))
    return BenchmarkRun(method, seed, bench.padded(r.costs, EVALS),
                        np.concatenate([matches, np.full(EVALS - matches.size, matches[-1])])
                        if matches.size < EVALS else matches[:EVALS], np.asarray(r.best.x),
                        r.n_distinct, r.n_evals, r.n_failed, r.seconds, r.eval_seconds, r.stop)


def run(method: str, seed: int, recompute: bool = False) -> BenchmarkRun:
    """The cached run of ``method`` with ``seed``."""
    inputs = {"method": method, "seed": seed, "evals": EVALS, "mesh": dc.DESIGN_MESH,
              "tol": dc.DESIGN_TOL}
    return cache.get_or_compute("design_bench", lambda: _run(method, seed), inputs,
                                BenchmarkRun, code=CODE, recompute=recompute)


def runs(recompute: bool = False) -> list[BenchmarkRun]:
    """Every run, by method then seed."""
    return [run(m, s, recompute) for m in bench.METHODS for s in SEEDS]


@dataclass(frozen=True)
class Summary:
    """The benchmark summarised: ``methods``; ``costs[m, s, k]`` and ``matches`` as in
    :class:`BenchmarkRun`; ``f0[s]`` the cost of seed ``s``'s random start; ``solve[s, m]``
    the Moré-Wild evaluations to solve problem ``s`` (``inf``: never); ``alphas`` and
    ``performance[m, i]``, ``kappas`` and ``data[m, i]`` the profiles; ``seconds`` the
    benchmark's wall time from cold on 2 processes (the solver time of every run's
    candidates, summed, halved: runs that resume from the log take less)."""

    methods: tuple[str, ...]
    costs: np.ndarray
    matches: np.ndarray
    f0: np.ndarray
    solve: np.ndarray
    alphas: np.ndarray
    performance: np.ndarray
    kappas: np.ndarray
    data: np.ndarray
    seconds: float

    def median_match(self, method: str, evals: int) -> float:
        """Median over the seeds of the best match (%) after ``evals`` evaluations."""
        return float(np.median(self.matches[self.methods.index(method), :, evals - 1]))

    def spread(self, method: str, evals: int) -> tuple[float, float]:
        """(lowest, highest) best match (%) over the seeds after ``evals`` evaluations."""
        m = self.matches[self.methods.index(method), :, evals - 1]
        return float(np.min(m)), float(np.max(m))

    def smart_advantage(self, evals: int) -> float:
        """NOMAD-smart's median match minus the best other method's median (pp) after
        ``evals`` evaluations: > 0, the smart start wins on the median."""
        others = [self.median_match(m, evals) for m in self.methods if m != "NOMAD smart"]
        return self.median_match("NOMAD smart", evals) - max(others)

    def smart_wins(self, evals: int) -> float:
        """Share of seeds on which NOMAD-smart's best cost after ``evals`` evaluations is
        at most every other method's on the same seed."""
        c = self.costs[:, :, evals - 1]
        i = self.methods.index("NOMAD smart")
        return float(np.mean(np.all(c[i] <= c, axis=0)))


def summary(recompute: bool = False) -> Summary:
    """The benchmark's summary (:class:`Summary`) from the cached runs."""
    rs = runs(recompute)
    methods = tuple(bench.METHODS)
    costs = np.array([[r.costs for r in rs if r.method == m] for m in methods])
    matches = np.array([[r.matches for r in rs if r.method == m] for m in methods])
    random = costs[methods.index("NOMAD random")]
    f0 = random[:, 0]  # the random start is NOMAD's first evaluation
    worst = np.max(np.where(np.isfinite(costs), costs, -np.inf), axis=(0, 2))
    f0 = np.where(np.isfinite(f0), f0, worst)  # a start that failed: the worst cost scored
    t = profiles.solve_times(np.transpose(costs, (1, 0, 2)), f0, TAU)
    alphas = np.array([1.0, 1.5, 2.0, 3.0, 5.0, 10.0])
    kappas = np.array([1.0, 2.0, 3.0, 5.0, EVALS / 33.0])
    space = cd.sine_space()[0]
    return Summary(methods, costs, matches, f0, t, alphas,
                   profiles.performance_profile(t, alphas), kappas,
                   profiles.data_profile(t, space.size, kappas),
                   float(sum(r.eval_seconds for r in rs)) / N_PROCESSES)


def table(s: Summary) -> list[dict]:
    """Per method: median (lowest-highest) best match (%) at :data:`CHECKPOINTS`, and the
    share of seeds solved to :data:`TAU`."""
    out = []
    for i, m in enumerate(s.methods):
        row: dict = {"method": m}
        for k in CHECKPOINTS:
            lo, hi = s.spread(m, k)
            row[f"{k}"] = (s.median_match(m, k), lo, hi)
        row["solved"] = float(np.mean(np.isfinite(s.solve[:, i])))
        out.append(row)
    return out


def verdict(s: Summary, evals: int = 100) -> str:
    """The answer to the paper's claim after ``evals`` evaluations, a clause that follows
    "the smart start" (match differences in percentage points)."""
    adv = s.smart_advantage(evals)
    other = max((m for m in s.methods if m != "NOMAD smart"),
                key=lambda m: s.median_match(m, evals))
    seeds = s.costs.shape[1]
    wins = round(seeds * s.smart_wins(evals))
    if adv >= 0 and wins > seeds / 2:
        head = "wins, as the paper says"
    elif adv >= 0:
        head = "wins on the median but not on most seeds"
    else:
        head = "does not win on our solver"
    return (f"{head}: its median match is {abs(adv):.2f} "
            f"percentage points {'above' if adv >= 0 else 'below'} the best other method's "
            f"({other}), and it has the lowest cost on {wins} of {seeds} seeds")


def solved_text(s: Summary) -> str:
    """The profiles in one clause: how many seeds each method solves to :data:`TAU` within
    the budget, and which methods solve every seed at their first evaluation (their
    start); counts of seeds, no units."""
    n = s.costs.shape[1]
    parts = ", ".join(f"{m} {int(np.sum(np.isfinite(s.solve[:, i])))} of {n}"
                      for i, m in enumerate(s.methods))
    text = f"seeds solved to τ = {TAU:g} within {s.costs.shape[2]} evaluations: {parts}"
    first = [m for i, m in enumerate(s.methods) if np.all(s.solve[:, i] == 1)]
    if first:
        text += f"; {' and '.join(first)} already at the first evaluation (the start)"
    return text


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values of the benchmark's ``design.bench_*`` rows."""
    s = summary(recompute)
    return {"design.bench_smart_advantage_100": s.smart_advantage(100),
            "design.bench_smart_advantage_300": s.smart_advantage(EVALS),
            "design.bench_smart_wins_100": 100.0 * s.smart_wins(100),
            "design.bench_seconds": s.seconds}


def off_reasons() -> dict[str, tuple[str, str]]:
    """Why a benchmark row is off, from the runs: row id -> (reason, section label)."""
    try:
        s = summary()
    except cache.StaleResult:
        return {}
    out = {}
    for k in (100, EVALS):
        other = max((m for m in s.methods if m != "NOMAD smart"),
                    key=lambda m: s.median_match(m, k))
        lo, hi = s.spread(other, k)
        out[f"design.bench_smart_advantage_{k}"] = (
            f"after {k} evaluations {other} reaches a median {s.median_match(other, k):.2f} % "
            f"({lo:.2f}-{hi:.2f} %) against the smart start's "
            f"{s.median_match('NOMAD smart', k):.2f} %", "design-benchmark")
    c = s.costs[:, :, 99]
    best = [s.methods[i] for i in np.argmin(c, axis=0)]
    counts = {m: best.count(m) for m in s.methods if best.count(m)}
    out["design.bench_smart_wins_100"] = (
        "lowest cost after 100 evaluations, seeds won: "
        + ", ".join(f"{m} {n}" for m, n in counts.items()), "design-benchmark")
    rs = runs()
    n = sum(r.n_distinct for r in rs)
    per = sum(r.eval_seconds for r in rs) / max(n, 1)
    out["design.bench_seconds"] = (
        f"{n} candidates at {per:.2f} s each on {N_PROCESSES} processes; the goal needs "
        f"{N_PROCESSES * GOAL_SECONDS / n:.3f} s per candidate", "design-benchmark")
    return out


def reproduce() -> None:
    """Recompute every run of the benchmark (about 25 min on 2 cores at 0.35 s per
    evaluation; runs resume from the evaluation log)."""
    runs(recompute=True)
