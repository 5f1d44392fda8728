"""What the FE-solver chapter shows beyond the cached verification results of
:mod:`ams.results.fem.verification`: the materials, the mesh's regions and the field of
the realistic spring at one rotor angle, the scikit-fem cross-check of the assembly
(:func:`ams.fem.crosscheck.crosscheck`), harmonic ratios and the torque of a slice.
Computed on the fly (each takes well under a second). Lengths in m, flux density in T,
torque per metre in N m/m, angles in rad. Fills no scorecard row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...fem import materials
from ...fem.crosscheck import Crosscheck, crosscheck
from ...fem.fields import element_field
from ...fem.geometry import SpringGeometry, reference_spring
from ...fem.materials import MU0, linear_iron
from ...fem.mesh import IRON, MAGNET, MeshSpec, build_mesh, global_xy, triangles
from ...fem.solver import prepare, solve
from ...fem.torque import scale_to_length
from . import verification as fv

#: The scikit-fem cross-check of the chapter: linear-iron spring, 4-degree cells.
CROSSCHECK_MESH = MeshSpec(90, 2e-3, 0.2, 3)
CROSSCHECK_ANGLES_DEG = (0.0, 36.0)


def material_rows() -> list[tuple[str, float | None, float, str]]:
    """(name, remanence T or None, relative permeability (initial for B-H iron), source)
    of the paper's magnet and back-iron materials (Sec. 4.1)."""
    mag = materials.load_magnet()
    m19 = materials.load_bh_curve()
    rel = materials.reluctivity(m19)
    source = m19.source[m19.source.index("Source:") + 8:].split(",")[0]
    return [(mag.name, mag.br, mag.mu_r, mag.source),
            (m19.name, None, 1 / (MU0 * rel(np.zeros(1))[0][0]), source)]


@dataclass(frozen=True)
class Field:
    """The realistic spring (42H on M-19, the ``FAST`` mesh of
    :mod:`ams.results.fem.verification`) at the rotor angle ``angle`` (rad): node
    coordinates ``xy`` (mm), triangles, region code per triangle (0 air, 1 iron, 2 magnet
    outward, 3 magnet inward), ``|B|`` per triangle (T), nodal ``a`` (Wb/m), Newton
    iterations, LU factorisations, residuals, peak ``|B|`` (T), the cell angle (rad) and
    the geometry."""

    angle: float
    xy: np.ndarray
    tri: np.ndarray
    region: np.ndarray
    bmag: np.ndarray
    a: np.ndarray
    iterations: int
    factorisations: int
    residuals: list[float]
    peak_b: float
    cell_angle: float
    geometry: SpringGeometry


def field(angle_deg: float = fv.FIELD_DEG) -> Field:
    """Solve the realistic spring at ``angle_deg`` (degrees, a whole number of cells)."""
    geom = fv.nonlinear_spring()
    mesh = build_mesh(geom, fv.FAST)
    model = prepare(mesh)
    angle = np.deg2rad(angle_deg)
    k = round(angle / mesh.cell_angle)
    sol = solve(model, angle)
    f = element_field(model, sol)
    bmag = np.hypot(f.bx, f.by)
    outward = np.array([np.cos(m.direction) > 0 for m in geom.magnets()])
    region = np.where(mesh.region == IRON, 1, 0)
    region[mesh.region == MAGNET] = np.where(outward[mesh.magnet[mesh.region == MAGNET]], 2, 3)
    return Field(float(angle), global_xy(mesh, k) * 1e3, triangles(mesh, k), region, bmag,
                 sol.a, sol.iterations, sol.factorisations, list(sol.residuals),
                 float(bmag.max()), mesh.cell_angle, geom)


def skfem_crosscheck() -> list[Crosscheck]:
    """The chapter's scikit-fem cross-check: the linear-iron spring (42H magnets, iron
    mu_r = ``MU_IRON`` of :mod:`ams.results.fem.verification`) on
    :data:`CROSSCHECK_MESH` at two rotor angles."""
    model = prepare(build_mesh(reference_spring(linear_iron(fv.MU_IRON)), CROSSCHECK_MESH))
    return crosscheck(model, tuple(np.deg2rad(CROSSCHECK_ANGLES_DEG)))


def harmonic_ratios(orders: tuple[int, ...] = (4, 6, 10)) -> list[tuple[str, float, list]]:
    """Per harmonic case: (case, 2nd-order amplitude N m/m, [amplitude of each mechanical
    order in ``orders`` / 2nd order, %])."""
    harm = fv.harmonics()
    return [(c, float(harm.amplitudes[i, 1]),
             [float(100 * harm.amplitudes[i, m // 2] / harm.amplitudes[i, 1]) for m in orders])
            for i, c in enumerate(harm.cases)]


def slice_torque(target: float = 10.0) -> dict[str, float]:
    """The realistic spring's 2nd-order amplitude (N m/m), the torque of a 1 mm slice
    (N m, Eq. 11) and the axial length (mm) for the paper's ``target`` amplitude (N m)."""
    t2 = float(fv.harmonic_amplitudes(fv.nonlinear().torque_fast[:-1])[1])
    return {"per_metre": t2, "slice": float(scale_to_length(t2, 1e-3)),
            "length_mm": 1e3 * target / t2}


def femm_m19_tables() -> dict[str, materials.BHCurve]:
    """FEMM's two M-19 tables, as FEMM's library gives them: "M-19 Steel" (47 points, the
    package's back iron) and the Metals Handbook "M-19" (33 points, ending in segments of
    slope mu0), and "M-19 Steel" at 0.1 T steps (its every second point, 24 points)."""
    steel = materials.load_bh_curve()
    return {"M-19 Steel (47 points)": steel,
            "Metals Handbook M-19 (33 points)": materials.load_bh_curve(
                materials.MATERIALS / "m19_metals_handbook_bh.csv", "M-19 (Metals Handbook)"),
            "M-19 Steel at 0.1 T (24 points)": materials.BHCurve(
                "M-19 Steel, 0.1 T steps", steel.b[::2], steel.h[::2], steel.source)}


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No rows: the FE rows are filled by :mod:`ams.results.fem.verification`."""
    return {}


def reproduce() -> None:
    """Nothing to recompute: everything here is computed on the fly."""
