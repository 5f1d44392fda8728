"""Property test of the FE package's user-facing surface: bad numbers give a clear error
or a finite result, never a NaN, a crash from deep inside numpy/scipy, or a hang (the
rules of an entry are in :mod:`fuzzing`).

The surface is what a user calls: the names of the faces ``ams.fem`` and
``ams.fem.design`` (``__all__``), the configuration dataclasses of the FE modules (those
that validate themselves in ``__post_init__``) and the file readers (``load_*``). Each
needs an entry in :data:`TABLE` or a reason in :data:`EXEMPT`, and the table lists
nothing else: the package's internal functions take validated objects and do not check
them again. Meshes are coarse (72 angular cells) so that a solve takes milliseconds."""

from __future__ import annotations

import dataclasses
import inspect
from functools import cache
from typing import Any

import numpy as np
import pytest
from fuzzing import Entry, entry_id, public_names, table_tests

import ams.fem
import ams.fem.design
from ams.fem import (
    assemble,
    crosscheck,
    drawing,
    exact,
    factor,
    fields,
    geometry,
    magnets3d,
    materials,
    mesh,
    solver,
    torque,
)
from ams.fem.design import cost as design_cost
from ams.fem.design import femm_lua
from ams.fem.design import search as design_search
from ams.fem.design import space as design_space

FACES = (ams.fem, ams.fem.design)
#: Every module of the FE package (where the configuration dataclasses and readers live).
MODULES = (assemble, crosscheck, design_cost, design_search, design_space, drawing, exact,
           factor, femm_lua, fields, geometry, magnets3d, materials, mesh, solver, torque)
#: User-facing callables without an entry, and why.
EXEMPT = {
    "fem.solver.ConvergenceError": "an exception class",
    "fem.design.search.SearchResult": "a result record built by run_nomad()/run_scipy()",
    "fem.materials.load_magnet": "reads a file; its keys and numbers are checked in "
                                 "test_fem_materials",
}

COARSE = mesh.MeshSpec(n_theta=72, h_r=2e-3, grading=0.5, n_gap=3)
GEOM = geometry.reference_spring(materials.linear_iron(1000.0))
MAGNET = GEOM.rotor.magnets[0]
BH = materials.BHCurve("steep", (0.0, 0.65, 0.99, 1.2, 1.5), (0.0, 79.6, 159.0, 318.0, 2000.0))
WANTED = design_cost.wanted_sine(10.0, 2, 12)


@cache
def model() -> solver.Model:
    return solver.prepare(mesh.build_mesh(GEOM, COARSE))


@cache
def solution() -> solver.Solution:
    return solver.solve(model(), 2 * np.pi / 72)


@cache
def space() -> design_space.DesignSpace:
    return design_cost.space_for(WANTED, min_gap=1.5 * 2 * np.pi / COARSE.n_theta,
                                 iron=materials.linear_iron(1000.0))


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def _search_args(**extra: Any) -> dict[str, Any]:
    return {"space": space(), "wanted": WANTED, "x0": design_cost.smart_start(space(), WANTED),
            "max_evals": 2, "max_seconds": 5.0, "log": False, "fresh": False, "spec": COARSE,
            "tol": 1e-4, **extra}


#: the arguments of the searches fuzzed (n_jobs of NOMAD is not: a valid random value
#: would start that many processes)
SEARCH = ("space", "wanted", "x0", "max_evals", "max_seconds", "log", "fresh", "spec", "tol")

TABLE: list[Entry] = [
    # geometry and materials (face ams.fem, configuration dataclasses, readers)
    Entry(geometry.Magnet, _fields(MAGNET), ("center", "arc", "r_in", "r_out", "direction",
                                             "pattern", "twist", "material")),
    Entry(geometry.Part, _fields(GEOM.rotor), ("r_in", "r_out", "magnets", "iron",
                                               "iron_r_in", "iron_r_out")),
    Entry(geometry.SpringGeometry, {"rotor": GEOM.rotor, "stator": GEOM.stator}),
    Entry(geometry.pole_magnets, {"n_pole_pairs": 2, "pole_arc": 0.6, "r_in": 0.02,
                                  "r_out": 0.025, "offset": 0.0, "pattern": "radial",
                                  "material": None}),
    Entry(geometry.reference_spring, {"iron": None, "n_pole_pairs": 2, "pole_arc": 2 / 3,
                                      "magnet": None, "sunk": False}, seconds=20.0),
    Entry(materials.MagnetMaterial, {"name": "N42", "br": 1.3, "mu_r": 1.05, "source": ""},
          names={"br": ("remanence", "br")}),
    Entry(materials.LinearMaterial, {"name": "iron", "mu_r": 1000.0}),
    Entry(materials.BHCurve, _fields(BH), ("b", "h", "b[1]", "h[2]", "name", "source")),
    Entry(materials.linear_iron, {"mu_r": 1000.0}),
    # the file is read as it is; the curve's name is checked by BHCurve
    Entry(materials.load_bh_curve, {"path": materials.MATERIALS / "m19_bh.csv",
                                    "name": "M-19"}, ("name",)),
    # mesh, solver, torque
    Entry(mesh.MeshSpec, _fields(COARSE)),
    Entry(mesh.build_mesh, {"geometry": GEOM, "spec": COARSE}, ("geometry", "spec",
                                                               "spec.n_theta", "spec.h_r")),
    Entry(solver.prepare, lambda: {"mesh": model().mesh}, seconds=20.0),
    Entry(torque.arkkio, lambda: {"model": model(), "sol": solution(), "layers": None}),
    Entry(torque.maxwell, lambda: {"model": model(), "sol": solution(), "radius": 0.0305,
                                   "n_points": None}),
    Entry(torque.scale_to_length, {"torque_per_m": np.array([1.0, 2.0]), "length": 0.02}),
    Entry(torque.torque_curve, lambda: {"model": model(), "angles": np.array([0.0, 2 * np.pi / 24]),
                                        "tol": 1e-6, "progress": False, "with_maxwell": True},
          seconds=30.0),
    # component design (face ams.fem.design, configuration dataclasses)
    Entry(design_space.GeometryLimits, _fields(design_space.GeometryLimits())),
    Entry(design_space.DesignSpace, lambda: _fields(space()),
          ("n_magnets", "base", "limits", "coverage", "thickness", "shift", "min_gap", "iron")),
    Entry(design_cost.DesignProblem, lambda: {"space": space(), "wanted": WANTED,
                                              "spec": COARSE, "tol": 1e-4}),
    Entry(design_cost.design_cost, {"mis": 0.05, "volume": 2e-5, "budget": 1.25e-5}),
    Entry(design_cost.evaluate, lambda: {"space": space(), "wanted": WANTED,
                                         "x": design_cost.smart_start(space(), WANTED),
                                         "spec": COARSE, "tol": 1e-4, "budget": None},
          # an infeasible x is a failed evaluation (with its reason), tested in test_fem_design
          ("space", "wanted", "spec", "tol", "budget"), seconds=60.0),
    # an out-of-bounds entry of x0 is refused naming its field (e.g. "rotor.polarity[0]")
    Entry(design_search.run_scipy, lambda: _search_args(), SEARCH,
          {"x0": ("rotor.", "stator.")}, seconds=120.0),
    Entry(design_search.run_nomad, lambda: _search_args(n_jobs=1, seed=0), (*SEARCH, "seed"),
          {"x0": ("rotor.", "stator.")}, seconds=120.0),
]


def surface() -> set[str]:
    """Ids of the user-facing callables: the faces' names, the configuration dataclasses
    (a ``__post_init__`` of their own) and the file readers of :data:`MODULES`."""
    out = {entry_id(obj) for face in FACES for obj in (getattr(face, n) for n in face.__all__)
           if inspect.isfunction(obj) or inspect.isclass(obj)}
    for module in MODULES:
        for name in public_names(module):
            obj = getattr(module, name)
            if getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isclass(obj) and dataclasses.is_dataclass(obj) \
                    and "__post_init__" in vars(obj):
                out.add(entry_id(obj))
            if inspect.isfunction(obj) and name.startswith("load_"):
                out.add(entry_id(obj))
    return out


@pytest.fixture(autouse=True)
def scratch_log(monkeypatch, tmp_path):
    """A search fuzzed with ``log=True`` writes its evaluation log to a scratch folder."""
    monkeypatch.setattr(design_search, "LOG_DIR", tmp_path)


test_bad_values_at_every_argument, test_random_values_at_every_argument, _ = \
    table_tests(TABLE, (), {}, 10)


def test_every_user_facing_entry_has_an_entry():
    covered = {e.id for e in TABLE}
    public = surface()
    missing = sorted(public - covered - set(EXEMPT))
    assert not missing, f"user-facing callables without a fuzz entry: {missing}"
    internal = sorted(covered - public)
    assert not internal, f"entries of internal functions (not user-facing): {internal}"
    stale = sorted(set(EXEMPT) - public)
    assert not stale, f"exemptions of names that are not user-facing: {stale}"
    both = sorted(set(EXEMPT) & covered)
    assert not both, f"exempt and covered at once: {both}"
