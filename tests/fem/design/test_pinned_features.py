"""The wanted profile's zero crossings (attractors and repellers, on its trigonometric
interpolant) by hand for profiles with a mean and a Nyquist term; the smart start's
shifts onto the nearest crossing; the geometry limits' and the searches' guards at
their bounds."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.fem.design import cost as dc
from ams.fem.design import search
from ams.fem.design import space as dsp
from ams.fem.materials import linear_iron


def _sorted(a: np.ndarray) -> np.ndarray:
    return np.sort(np.mod(a, 2 * np.pi))


def test_crossings_of_a_profile_with_a_mean() -> None:
    """T = sin(theta) + 0.5: zeros at 7 pi/6 (T falls: attractor) and 11 pi/6 (repeller)."""
    th = dc.angles(36)
    att, rep = dc.features(np.sin(th) + 0.5)
    np.testing.assert_allclose(att, [7 * np.pi / 6], atol=1e-4)
    np.testing.assert_allclose(rep, [11 * np.pi / 6], atol=1e-4)


def test_crossings_with_a_nyquist_term() -> None:
    """8 samples of 0.5 + cos(4 theta) = 0.5 + (-1)^k: the interpolant is 0.5 + cos(4 theta)
    (the Nyquist term counted once), zeros where cos(4 theta) = -1/2."""
    k = np.arange(8)
    att, rep = dc.features(0.5 + (-1.0) ** k)
    quarter = np.arange(4) * np.pi / 2
    np.testing.assert_allclose(_sorted(att), np.pi / 6 + quarter, atol=1e-4)
    np.testing.assert_allclose(_sorted(rep), np.pi / 3 + quarter, atol=1e-4)


def test_smart_start_shifts_onto_the_nearest_crossing() -> None:
    th = dc.angles(36)
    wanted = 10 * np.sin(2 * th) + 4.0  # uneven crossings: 4 of them
    att, rep = dc.features(wanted)
    space = dc.space_for(wanted, iron=linear_iron(1000.0))
    assert space.n_magnets == 4 and space.base == pytest.approx(np.min(rep))
    x = dc.smart_start(space, wanted).reshape(2, 4, 4)
    zeros = np.concatenate([att, rep])
    for i in range(4):
        nominal = space.base + i * space.pitch
        d = [np.mod(z - nominal + np.pi, 2 * np.pi) - np.pi for z in zeros]
        want = np.clip(d[int(np.argmin(np.abs(d)))] / space.pitch, *space.shift)
        assert x[0, i, 3] == pytest.approx(want) and x[1, i, 3] == pytest.approx(want)
    assert len(set(np.round(x[0, :, 3], 9))) > 1  # not all the same shift


def test_limits_and_search_guards_at_their_bounds(monkeypatch) -> None:
    def no_fe(problem, x):
        raise RuntimeError("no FE solve in this test")

    monkeypatch.setattr(search, "evaluate_in", no_fe)
    with pytest.raises(ValueError, match="must increase"):
        dsp.GeometryLimits(rotor_iron_r=dsp.GeometryLimits().rotor_r_out)
    # a sink as deep as the thinnest magnet is allowed (the magnet flush inside the iron)
    lim = dsp.GeometryLimits(sink=1e-3)
    space = dsp.DesignSpace(n_magnets=4, limits=lim, iron=linear_iron(1000.0))
    dsp.to_geometry(space, dsp.make_vector(space, 1.0, 0.5, 1e-3, 0.0))
    x0 = dsp.make_vector(space, 1.0, 0.5, 2e-3, 0.0)
    w = np.sin(2 * dc.angles(8))
    for kw, word in (({"max_seconds": 1.5e6}, "max_seconds"), ({"n_jobs": 1025}, "n_jobs")):
        with pytest.raises(ValueError, match=word):
            search.run_nomad(space, w, x0, log=False, **kw)
    with pytest.raises(ValueError, match="max_seconds"):
        search.run_scipy(space, w, x0, max_seconds=1.5e6, log=False)


def test_search_result_is_frozen() -> None:
    ev = dc.Evaluation((0.0,), 0.1, 90.0, 0.05, (), "", 1.0, 1e-6, 0.1)
    res = search.SearchResult("x", ev, np.zeros(1), 1, 0, 0, 1.0, 1.0, "done", np.zeros(1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.stop = "y"  # type: ignore[misc]
