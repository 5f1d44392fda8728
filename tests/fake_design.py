"""A fake black box for the design searches' tests (no FE solve, no committed result): a
quadratic bowl over the continuous entries of a small design space, with a known minimum
``TARGET``, stands in for :func:`~ams.fem.design.cost.evaluate_in`; candidates with a
coverage above a threshold are "infeasible" (a failed evaluation)."""

from __future__ import annotations

import numpy as np

from ams.fem.design import search
from ams.fem.design import space as dsp
from ams.fem.design.cost import DesignProblem, Evaluation
from ams.fem.materials import linear_iron

SPACE = dsp.DesignSpace(n_magnets=2, iron=linear_iron(1000.0))
LO, HI = SPACE.bounds()
CONT = np.array([k == "R" for k in SPACE.kinds()])
X0 = dsp.make_vector(SPACE, 1.0, 0.5, 3.0e-3, 0.0)
TARGET = dsp.make_vector(SPACE, 1.0, [[0.6, 0.7], [0.4, 0.55]], [[2e-3, 4e-3], [5e-3, 3e-3]],
                         [[0.1, -0.1], [0.05, 0.0]])
WANTED = np.sin(2 * np.arange(8) * np.pi / 4)


def bowl(x: np.ndarray) -> float:
    """The fake cost (dimensionless): squared distance to ``TARGET`` in units of the
    bounds' ranges, continuous entries only."""
    z = (np.asarray(x)[CONT] - TARGET[CONT]) / (HI[CONT] - LO[CONT])
    return float(np.sum(z**2))


def install(monkeypatch, tmp_path, too_wide: float) -> list[np.ndarray]:
    """Put the bowl in place of the FE evaluation (and the evaluation log in ``tmp_path``);
    returns the list of candidates it is asked for. A coverage above ``too_wide`` fails."""
    seen: list[np.ndarray] = []

    def fake(problem: DesignProblem, x: np.ndarray) -> Evaluation:
        seen.append(np.array(x))
        x = tuple(map(float, x))
        if max(x[1::4]) > too_wide:
            return Evaluation(x, np.inf, np.nan, np.nan, (), "too wide", 0.25)
        c = bowl(np.array(x))
        return Evaluation(x, c, 100.0 * (1 - c), 0.05, (0.0, 1.0), "", 0.5, 1e-6, c)

    monkeypatch.setattr(search, "evaluate_in", fake)
    monkeypatch.setattr(search, "LOG_DIR", tmp_path)
    return seen
