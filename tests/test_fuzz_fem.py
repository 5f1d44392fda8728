"""Property test of the FE package's entry points (geometry, materials, mesh, solver,
torque, exact solution, cross-check, component design): bad numbers give a clear error
or a finite result, never a NaN, a crash from deep inside numpy/scipy, or a hang (the
rules of an entry are in :mod:`fuzzing`). Every public function or class of
:data:`MODULES` needs an entry in :data:`TABLE` or a reason in :data:`EXEMPT`. Meshes are
coarse (72 angular cells) so that a solve takes milliseconds."""

from __future__ import annotations

import dataclasses
from functools import cache
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from fuzzing import Entry, table_tests  # noqa: E402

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

MODULES = (assemble, crosscheck, design_cost, design_search, design_space, drawing, exact,
           factor, femm_lua, fields, geometry, magnets3d, materials, mesh, solver, torque)
#: Public callables without an entry, and why.
EXEMPT = {
    "fem.assemble.Pattern": "a record built by pattern()",
    "fem.crosscheck.Crosscheck": "a result record built by crosscheck()",
    "fem.design_cost.Evaluation": "a result record built by evaluate()",
    "fem.design_search.SearchResult": "a result record built by run_nomad()/run_scipy()",
    "fem.design_space.InfeasibleDesign": "an exception class",
    "fem.exact.Annuli": "a record built by annuli()",
    "fem.factor.Factor": "a record built by factorise()",
    "fem.factor.FactorCache": "a record built by new_cache()",
    "fem.magnets3d.EndEffect": "a result record built by end_effect()",
    "fem.exact.ExactSpring": "a result record built by exact_solution()",
    "fem.exact.HarmonicSolution": "a result record built by solve_harmonics()",
    "fem.fields.ElementField": "a result record built by element_field()",
    "fem.materials.Reluctivity": "a record built by reluctivity()",
    "fem.materials.load_bh_curve": "reads a file; its rows are checked in "
                                   "test_fem_design_materials",
    "fem.materials.load_magnet": "reads a file; its numbers are checked in "
                                 "test_fem_materials",
    "fem.mesh.PolarMesh": "a record built by build_mesh()",
    "fem.solver.ConvergenceError": "an exception class",
    "fem.solver.Model": "a record built by prepare()",
    "fem.solver.Solution": "a result record built by solve()",
    "fem.torque.TorqueCurve": "a result record built by torque_curve()",
}

COARSE = mesh.MeshSpec(n_theta=72, h_r=2e-3, grading=0.5, n_gap=3)
GEOM = geometry.reference_spring(materials.linear_iron(1000.0))
#: magnets of mu_r = 1, which the exact solution needs for a partial ring
AIRLIKE = geometry.reference_spring(materials.linear_iron(1000.0),
                                    magnet=materials.MagnetMaterial("N42, mu_r = 1", 1.3, 1.0))
MAGNET = GEOM.rotor.magnets[0]
N42 = materials.MagnetMaterial("N42", 1.3, 1.05)
BH = materials.BHCurve("steep", (0.0, 0.65, 0.99, 1.2, 1.5), (0.0, 79.6, 159.0, 318.0, 2000.0))
WANTED = design_cost.wanted_sine(10.0, 2, 12)
TH12 = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
TRI = np.array([[0, 1, 2]])
XY = np.array([[0.0, 0.0], [1e-3, 0.0], [0.0, 1e-3]])
AREA, GRAD = assemble.gradients(XY, TRI)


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


@cache
def exact_spring() -> exact.ExactSpring:
    return exact.exact_solution(AIRLIKE, 60)


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}


def _axes() -> dict[str, Any]:
    return {"ax": plt.figure().add_subplot()}


TABLE: list[Entry] = [
    # geometry and materials
    Entry(geometry.Magnet, _fields(MAGNET), ("center", "arc", "r_in", "r_out", "direction",
                                             "pattern", "twist", "material")),
    Entry(geometry.Part, _fields(GEOM.rotor), ("r_in", "r_out", "magnets", "iron",
                                               "iron_r_in", "iron_r_out")),
    Entry(geometry.SpringGeometry, {"rotor": GEOM.rotor, "stator": GEOM.stator}),
    Entry(geometry.unique_radii, {"r": [0.01, 0.02, 0.02, 0.03]}),
    Entry(geometry.pole_magnets, {"n_pole_pairs": 2, "pole_arc": 0.6, "r_in": 0.02,
                                  "r_out": 0.025, "offset": 0.0, "pattern": "radial"}),
    Entry(geometry.halbach_magnets, {"n_pole_pairs": 2, "segments_per_pole": 3, "r_in": 0.02,
                                     "r_out": 0.025, "outward": True, "offset": 0.0}),
    Entry(geometry.reference_spring, {"n_pole_pairs": 2, "pole_arc": 2 / 3, "sunk": False},
          seconds=20.0),
    Entry(materials.MagnetMaterial, {"name": "N42", "br": 1.3, "mu_r": 1.05, "source": ""},
          names={"br": ("remanence", "br")}),
    Entry(materials.LinearMaterial, {"name": "iron", "mu_r": 1000.0}),
    Entry(materials.BHCurve, _fields(BH), ("b", "h", "b[1]", "h[2]", "name")),
    Entry(materials.linear_iron, {"mu_r": 1000.0}),
    Entry(materials.reluctivity, {"curve": BH}),
    # mesh, assembly, solver, fields, torque
    Entry(mesh.MeshSpec, _fields(COARSE)),
    Entry(mesh.build_mesh, {"geometry": GEOM, "spec": COARSE}, ("geometry", "spec",
                                                               "spec.n_theta", "spec.h_r")),
    Entry(mesh.rotation_steps, lambda: {"mesh": model().mesh, "angle": 2 * np.pi / 24}),
    Entry(mesh.global_xy, lambda: {"mesh": model().mesh, "k": 3}),
    Entry(mesh.triangles, lambda: {"mesh": model().mesh, "k": 3}),
    Entry(assemble.gradients, {"xy": XY, "tri": TRI}),
    Entry(assemble.local_stiffness, {"area": AREA, "grad": GRAD}),
    Entry(assemble.magnet_load, {"area": AREA, "grad": GRAD, "nu": np.array([1e6]),
                                 "br": np.array([[1.2, 0.0]])}),
    Entry(assemble.pattern, {"dofs": TRI, "n_dof": 3}),
    Entry(assemble.scatter, {"dofs": TRI, "fe": np.ones((1, 3)), "n_dof": 3}),
    Entry(solver.prepare, lambda: {"mesh": model().mesh}, seconds=20.0),
    Entry(solver.solve, lambda: {"model": model(), "angle": 2 * np.pi / 72, "a0": None, "tol": 1e-6,
                                 "max_iter": 40}, seconds=20.0),
    Entry(solver.to_dofs, lambda: {"model": model(),
                                   "a_nodes": np.zeros(model().mesh.xy.shape[0])}),
    Entry(fields.element_field, lambda: {"model": model(), "sol": solution()}),
    Entry(fields.energy_density, lambda: {"model": model(), "sol": solution()}),
    Entry(fields.grad_a, lambda: {"model": model(), "sol": solution()}),
    Entry(fields.stored_energy, lambda: {"model": model(), "sol": solution()}),
    Entry(torque.arkkio, lambda: {"model": model(), "sol": solution(), "layers": None}),
    Entry(torque.maxwell, lambda: {"model": model(), "sol": solution(), "radius": 0.0305,
                                   "n_points": None}),
    Entry(torque.scale_to_length, {"torque_per_m": np.array([1.0, 2.0]), "length": 0.02}),
    Entry(torque.torque_curve, lambda: {"model": model(), "angles": np.array([0.0, 2 * np.pi / 24]),
                                        "tol": 1e-6, "with_maxwell": True}, seconds=30.0),
    # the exact solution and the scikit-fem cross-check
    Entry(exact.annuli, {"geometry": AIRLIKE}),
    Entry(exact.exact_solution, {"geometry": AIRLIKE, "n_harmonics": 60}, seconds=20.0),
    Entry(exact.exact_torque, lambda: {"exact": exact_spring(), "angles": TH12[:3],
                                       "radius": None}),
    Entry(exact.exact_flux_density, lambda: {"exact": exact_spring(), "angle": 0.1,
                                             "r": np.array([0.0305]),
                                             "theta": np.array([0.2])}),
    Entry(exact.source_coefficients, {"mags": GEOM.rotor.magnets, "k": np.arange(1, 9)}),
    Entry(exact.solve_harmonics, {"radii": np.array([0.01, 0.02, 0.03]),
                                  "mu_r": np.array([1.0, 1.05]),
                                  "br_k": np.ones((4, 2)) * 0.1 + 0j,
                                  "bt_k": np.zeros((4, 2)) + 0j, "k": np.arange(1, 5)},
          ("radii", "mu_r", "k")),
    Entry(exact.potential_coefficients, lambda: {"sol": exact_spring().rotor, "r": 0.0305}),
    Entry(crosscheck.crosscheck, lambda: {"model": model(), "angles": (0.0,)}, seconds=30.0),
    Entry(crosscheck.element_materials, {"geom": GEOM, "centroid": np.array([[0.02], [0.0]]),
                                         "alpha": 0.0}),
    Entry(crosscheck.remanence, {"geom": GEOM, "x": np.array([[[0.027]], [[0.0]]]),
                                 "mag": np.array([0]), "alpha": 0.0}, ("geom", "x", "alpha")),
    Entry(crosscheck.rel_diff, {"a": 1.0, "b": 1.1}),
    Entry(crosscheck.skfem_problem, lambda: {"mesh": model().mesh, "k": 0}, seconds=20.0),
    # the per-mesh factorisation
    Entry(factor.new_cache, {}),
    Entry(factor.factorise, lambda: {
        "cache": factor.new_cache(), "mesh": model().mesh, "dof": model().dof,
        "n_dof": model().n_dof, "k": 0, "ke": model().ke_linear},
        ("cache", "mesh", "dof", "n_dof", "k", "ke")),
    # the 3D (magpylib) end-effect check, on a coarse subdivision
    Entry(magnets3d.segments, {"magnet": MAGNET, "length": 0.02, "n_sub": 2}),
    Entry(magnets3d.torque_3d, {"geometry": AIRLIKE, "angles": TH12[:2], "length": 0.02,
                                "n_sub": 2, "n_q": 2, "n_z": 2}, seconds=60.0),
    Entry(magnets3d.ironless_2d, {"geometry": AIRLIKE, "angles": TH12[:2], "r_far": 1.0,
                                  "n_harmonics": 60}, seconds=30.0),
    Entry(magnets3d.fit_factor, {"t3d": np.array([1.0, 2.0]), "t2d_scaled": np.array([1.1, 2.1])}),
    # two 3D torque curves per call: its numbers are fuzzed where a bad value is refused
    # before any field is computed (types, signs, shapes), the rest in torque_3d above
    Entry(magnets3d.end_effect, {"geometry": AIRLIKE, "length": 0.02, "angles": TH12[:1],
                                 "long_factor": 100.0, "n_sub": 1},
          ("geometry", "angles"), seconds=120.0),
    # component design
    Entry(design_cost.magnet_budget, {"wanted": WANTED}),
    Entry(design_cost.design_cost, {"mis": 0.05, "volume": 2e-5, "budget": 1.25e-5}),
    Entry(design_space.Envelope, _fields(design_space.Envelope())),
    Entry(design_space.DesignSpace, lambda: {k: v for k, v in _fields(space()).items()},
          ("n_magnets", "base", "envelope", "coverage", "thickness", "shift", "min_gap")),
    # an out-of-bounds entry of x is refused naming its field (e.g. "rotor.polarity[0]")
    Entry(design_space.check_vector, lambda: {"space": space(),
                                              "x": design_cost.symmetric_start(space())},
          names={"x": ("rotor.", "stator.", "design vector")}),
    Entry(design_space.to_geometry, lambda: {"space": space(),
                                             "x": design_cost.symmetric_start(space())},
          names={"x": ("rotor.", "stator.", "design vector")}),
    Entry(design_space.from_geometry, lambda: {
        "space": space(), "geometry": design_space.to_geometry(
            space(), design_cost.symmetric_start(space()))}),
    Entry(design_space.make_vector, lambda: {
        "space": space(), "polarity": np.ones((2, 4)), "coverage": np.full((2, 4), 0.6),
        "thickness": np.full((2, 4), 3e-3), "shift": np.zeros((2, 4))}),
    Entry(design_space.magnet_area, {"geometry": GEOM}),
    Entry(design_cost.angles, {"n": 36}),
    Entry(design_cost.wanted_sine, {"amplitude": 10.0, "order": 2, "n": 36}),
    Entry(design_cost.features, {"wanted": WANTED}),
    Entry(design_cost.potential, {"torque": WANTED, "n_fine": 144}),
    Entry(design_cost.energy_content, {"torque": WANTED}),
    Entry(design_cost.axial_length, {"wanted": WANTED, "torque_2d": 500.0 * WANTED}),
    Entry(design_cost.mismatch, {"wanted": WANTED, "torque_2d": 500.0 * WANTED}),
    Entry(design_cost.torque_match, {"wanted": WANTED, "torque_2d": 500.0 * WANTED}),
    Entry(design_cost.space_for, {"wanted": WANTED}),
    Entry(design_cost.smart_start, lambda: {"space": space(), "wanted": WANTED}),
    Entry(design_cost.symmetric_start, lambda: {"space": space()}),
    Entry(design_cost.random_start, lambda: {"space": space(), "seed": 3}),
    Entry(design_cost.evaluate, lambda: {"space": space(), "wanted": WANTED,
                                         "x": design_cost.smart_start(space(), WANTED),
                                         "spec": COARSE, "tol": 1e-4},
          # an infeasible x is a failed evaluation (with its reason), tested in test_fem_design
          ("space", "wanted", "spec", "tol"), seconds=60.0),
    Entry(design_search.Evaluator, lambda: {"space": space(), "wanted": WANTED, "spec": COARSE,
                                            "tol": 1e-4, "n_jobs": 1, "log": False},
          ("space", "wanted", "spec", "tol", "n_jobs", "log")),
    *[Entry(fn, lambda extra=extra: {"space": space(), "wanted": WANTED,
                                     "x0": design_cost.smart_start(space(), WANTED),
                                     "max_evals": 2, "max_seconds": 60.0, "log": False,
                                     "spec": COARSE, **extra},
            ("space", "wanted", "x0", "max_evals", "max_seconds"),
            {"x0": ("rotor.", "stator.")}, seconds=120.0)
      for fn, extra in ((design_search.run_scipy, {}),
                        (design_search.run_nomad, {"n_jobs": 1}))],
    Entry(femm_lua.femm_script, {"geometry": GEOM, "depth": 0.02, "angles": TH12[:3],
                                 "mesh_size": 5e-4}),
    Entry(drawing.draw_field, lambda: {**_axes(), "picture": {
        "xy": model().mesh.xy, "tri": model().mesh.tri,
        "b": np.ones(model().mesh.tri.shape[0]), "a": np.linspace(0, 1, model().mesh.xy.shape[0]),
        "geometry": GEOM}, "n_lines": 8}, ("picture", "n_lines")),
    Entry(drawing.draw_geometry, lambda: {**_axes(), "geometry": GEOM, "filled": True,
                                          "arrows": True}, ("geometry", "filled", "arrows")),
]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


test_bad_values_at_every_argument, test_random_values_at_every_argument, \
    test_every_public_function_has_an_entry = table_tests(TABLE, MODULES, EXEMPT, 10)
