"""The component design's documented settings (design mesh, Newton tolerance, the searches'
defaults), the bounds' round-off slack, a ring without magnets in the FEMM export, and an
evaluation's own solver time."""

from __future__ import annotations

import inspect
import re
import time

import numpy as np
import pytest

from ams.fem.design import cost as dc
from ams.fem.design import search
from ams.fem.design import space as dsp
from ams.fem.design.cost import Evaluation
from ams.fem.design.femm_lua import femm_script
from ams.fem.geometry import Magnet, Part, SpringGeometry
from ams.fem.materials import linear_iron
from ams.fem.mesh import MeshSpec

NUM = r"(-?[\d.]+)"


def test_design_mesh_and_tolerance_are_the_documented_ones():
    # cost.py's documented settings (shown in the API reference): 2.5-degree cells (the
    # book's "design mesh (2.5 deg cells)", its 1.5-cell gap 3.75 deg), 1 mm radially at the
    # gap, 3 gap layers; Newton to a relative residual of 1e-4
    spec = dc.DESIGN_MESH
    assert 360.0 / spec.n_theta == 2.5 and spec.h_r == 1.0e-3 and spec.n_gap == 3
    assert spec.n_theta % dc.N_FEM == 0  # the 36 angles of Eq. 10 are whole cells
    assert np.rad2deg(dsp.DesignSpace(n_magnets=4).min_gap) == pytest.approx(3.75)
    assert dc.DESIGN_TOL == 1e-4
    assert dc.DesignProblem(dsp.DesignSpace(n_magnets=4), dc.wanted_sine()).tol == 1e-4


def test_the_two_searches_share_one_default_time_budget_and_nomad_uses_blocks_of_two(
        monkeypatch, tmp_path):
    pytest.importorskip("PyNomad")
    import PyNomad

    nomad = inspect.signature(search.run_nomad).parameters
    scipy = inspect.signature(search.run_scipy).parameters
    assert nomad["max_seconds"].default == scipy["max_seconds"].default
    seen: dict[str, list[str]] = {}

    def optimize(block, x0, lo, hi, params):
        seen["params"] = list(params)
        return {"stop_reason": "stub"}

    def fake(problem, x):
        x = tuple(map(float, x))
        return Evaluation(x, 0.5, 50.0, 0.05, (0.0,), "", 0.1, 1e-6, 0.5)

    monkeypatch.setattr(PyNomad, "optimize", optimize)
    monkeypatch.setattr(search, "evaluate_in", fake)
    space = dsp.DesignSpace(n_magnets=2, iron=linear_iron(1000.0))
    x0 = dsp.make_vector(space, 1.0, 0.5, 3.0e-3, 0.0)
    res = search.run_nomad(space, np.sin(np.arange(8)), x0, log=False)
    assert res.stop == "stub" and res.n_evals == 1  # only the start was scored
    # the module docstring: blocks of BB_MAX_BLOCK_SIZE = 2 points for 2 processes
    assert nomad["n_jobs"].default == 2
    assert "BB_MAX_BLOCK_SIZE 2" in seen["params"]
    assert f"MAX_TIME {int(nomad['max_seconds'].default)}" in seen["params"]


def test_the_shift_bounds_are_symmetric_about_the_nominal_place():
    lo, hi = dsp.DesignSpace(n_magnets=4).shift
    assert lo == -hi and 0 < hi < 0.5  # neighbours shifted towards each other never pass


def test_bounds_accept_their_round_off_slack_and_nothing_beyond():
    space = dsp.DesignSpace(n_magnets=2, iron=linear_iron(1000.0))
    lo, hi = space.bounds()
    x = dsp.make_vector(space, 1.0, 0.5, 3.0e-3, 0.0)
    i = 1  # rotor.coverage[0]
    for value, ok in ((hi[i] + 1e-12, True), (lo[i] - 1e-12, True),
                      (hi[i] + 1e-11, False), (lo[i] - 1e-11, False)):
        y = x.copy()
        y[i] = value
        assert (space.infeasibility(y) == "") is ok, value


def test_a_ring_without_magnets_is_drawn_as_two_half_circles():
    rotor = Part(0.010, 0.030, (Magnet(0.0, 1.0, 0.024, 0.030),), linear_iron(), 0.010, 0.024)
    stator = Part(0.031, 0.050, (), linear_iron(), 0.037, 0.050)
    text = femm_script(SpringGeometry(rotor, stator), 0.01, np.array([0.0]))
    arcs = re.findall(rf"mi_addarc\({NUM}, {NUM}, {NUM}, {NUM}, {NUM}, 1\)", text)
    for r in stator.breakpoints():
        on = [a for a in arcs if abs(1e-3 * np.hypot(float(a[0]), float(a[1])) - r) < 1e-8]
        assert len(on) == 2 and all(float(a[4]) == 180.0 for a in on), r


def test_an_evaluation_reports_its_own_solver_time():
    wanted = dc.wanted_sine(10.0, 2, 12)
    space = dc.space_for(wanted, iron=linear_iron(1000.0))
    t0 = time.perf_counter()
    ev = dc.evaluate(space, wanted, dc.symmetric_start(space),
                     spec=MeshSpec(144, 4e-3, 0.5, 3))
    wall = time.perf_counter() - t0
    assert ev.reason == "" and np.isfinite(ev.mismatch)
    assert 0.0 < ev.seconds <= wall


def test_a_magnet_on_an_iron_that_ends_a_round_off_below_it_still_has_its_corner_nodes():
    # the back iron ends 1e-12 m below the magnet: one circle (radii merged to round-off),
    # the magnet band's inner edge within its slack; it is cut at the magnet's edges
    magnet = Magnet(0.0, 1.0, 0.024, 0.030)
    rotor = Part(0.010, 0.030, (magnet,), linear_iron(), 0.010, 0.024 - 1e-12)
    stator = Part(0.031, 0.050, (Magnet(0.3, 1.0, 0.031, 0.037),), linear_iron(), 0.037, 0.050)
    assert rotor.breakpoints().size == 3
    text = femm_script(SpringGeometry(rotor, stator), 0.01, np.array([0.0]))
    nodes = np.array([(1e-3 * float(x), 1e-3 * float(y))
                      for x, y in re.findall(rf"mi_addnode\({NUM}, {NUM}\)", text)])
    for r in (magnet.r_in, magnet.r_out):
        for e in magnet.edges():
            corner = np.array([r * np.cos(e), r * np.sin(e)])
            assert np.min(np.hypot(*(nodes - corner).T)) < 2e-9
