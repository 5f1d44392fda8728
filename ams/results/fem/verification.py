"""Results of the FE-solver chapter: verification of :mod:`ams.fem` against the
exact per-harmonic solution, mesh convergence, independence of the integration radius,
harmonic content, the nonlinear (M-19) spring and timing.

Everything the chapter ``book/fem.md`` and the scorecard rows ``fem.*`` show comes from
the functions here; those that take more than a second go through
:func:`~ams.repro.get_or_compute` (``data/results/fem_*``). Torques are per metre of axial
length (N m/m), angles in rad, times in s.
"""

from __future__ import annotations

import time
import tracemalloc
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ...fem import geometry, solver
from ...fem.exact import exact_solution, exact_torque
from ...fem.geometry import reference_spring
from ...fem.materials import MagnetMaterial, linear_iron, load_bh_curve
from ...fem.mesh import MeshSpec, build_mesh
from ...fem.solver import prepare
from ...fem.torque import arkkio, maxwell, torque_curve
from ...repro import cache

#: The moderate mesh of the verification targets: 2-degree cells, 0.5 mm radially next to
#: the gap, 6 layers across the 1 mm gap.
MODERATE = MeshSpec(n_theta=180, h_r=0.5e-3, grading=0.1, n_gap=6)
#: The mesh of the speed targets (nonlinear iron): good to 0.5 % in torque.
FAST = MeshSpec(n_theta=180, h_r=1.0e-3, grading=0.3, n_gap=3)
#: The nonlinear reference mesh (4x finer than FAST in each direction).
FINE = MeshSpec(n_theta=720, h_r=0.25e-3, grading=0.1, n_gap=12)
#: Meshes of the convergence study: level l halves every cell of level l - 1 (90 * 2^l
#: cells round, radial size (2 mm + 0.2 * distance from the gap) / 2^l, 3 * 2^l gap layers).
LEVELS = tuple(MeshSpec(90, 2e-3, 0.2, 3).refined(2**lv) for lv in range(4))
#: Linear iron of the verification cases.
MU_IRON = 1000.0
#: One period of a 2-pole-pair spring in 2-degree steps (91 angles, both ends).
CURVE_DEG = np.arange(0.0, 181.0, 2.0)
#: Angles of the convergence study (multiples of the coarsest cell, 4 degrees).
CONV_DEG = np.arange(0.0, 91.0, 4.0)
#: Angle of the field plots and the radius study.
FIELD_DEG = 24.0


def airlike_42h() -> MagnetMaterial:
    """NdFeB 42H remanence with ``mu_r = 1``: the exact reference needs one permeability per
    annulus, so the verification magnets have that of the air between them."""
    m = geometry.magnet_42h()
    return MagnetMaterial(m.name + " (mu_r = 1)", m.br, 1.0, m.source)


def exact_cases() -> dict[str, geometry.SpringGeometry]:
    """The exact-solvable verification springs: ironless and with linear iron (mu_r 1000)."""
    mag = airlike_42h()
    return {
        "ironless": reference_spring(None, magnet=mag),
        "linear iron": reference_spring(linear_iron(MU_IRON), magnet=mag),
    }


def nonlinear_spring(sunk: bool = False) -> geometry.SpringGeometry:
    """The realistic spring: NdFeB 42H magnets (mu_r 1.05) on M-19 back irons."""
    return reference_spring(load_bh_curve(), sunk=sunk)


def harmonic_amplitudes(curve: np.ndarray) -> np.ndarray:
    """Amplitudes (same unit as ``curve``, N m for a torque) of the mechanical orders 0, 2,
    4, ... of a torque
    sampled at ``n`` equal steps over one period ``[0, pi)`` (end point excluded)."""
    return np.abs(np.fft.rfft(curve)) * 2.0 / curve.size


# --------------------------------------------------------------------------- exact vs FE
@dataclass
class ExactComparison:
    """FE (Arkkio, Maxwell) vs exact torque (N m/m) on the moderate mesh, per case."""

    cases: list
    angles: np.ndarray
    exact: np.ndarray
    fe: np.ndarray
    maxwell: np.ndarray
    amplitude_error: np.ndarray  # %
    pointwise_error: np.ndarray  # % of the exact amplitude
    n_dof: np.ndarray


def _exact_comparison() -> ExactComparison:
    angles = np.deg2rad(CURVE_DEG)
    ex, fe, mx, amp_err, pt_err, ndof = [], [], [], [], [], []
    for geom in tqdm(exact_cases().values(), desc="FE vs exact"):
        te = exact_torque(exact_solution(geom), angles)
        model = prepare(build_mesh(geom, MODERATE))
        tc = torque_curve(model, angles)
        amp = np.max(np.abs(te))
        ex.append(te)
        fe.append(tc.torque)
        mx.append(tc.maxwell)
        amp_err.append(100 * (np.max(np.abs(tc.torque)) / amp - 1))
        pt_err.append(100 * np.max(np.abs(tc.torque - te)) / amp)
        ndof.append(model.n_dof)
    return ExactComparison(list(exact_cases()), angles, np.array(ex), np.array(fe),
                           np.array(mx), np.array(amp_err), np.array(pt_err), np.array(ndof))


def exact_comparison(recompute: bool = False) -> ExactComparison:
    """FE vs exact torque curves (91 angles over ``[0, pi]``) on :data:`MODERATE`."""
    return cache.get_or_compute(
        "fem_exact_comparison", _exact_comparison,
        {"mesh": MODERATE, "angles_deg": CURVE_DEG, "cases": list(exact_cases())},
        ExactComparison, recompute=recompute)


# --------------------------------------------------------------------------- convergence
@dataclass
class Convergence:
    """Mesh convergence vs the exact solution: per case (rows) and level (columns) the
    torque errors in % of the amplitude (RMS over the curve, maximum, amplitude), the
    number of unknowns and the time per linear solve (s)."""

    cases: list
    n_theta: np.ndarray
    h_r: np.ndarray
    n_dof: np.ndarray
    rms_error: np.ndarray
    max_error: np.ndarray
    amplitude_error: np.ndarray
    seconds: np.ndarray


def _convergence() -> Convergence:
    angles = np.deg2rad(CONV_DEG)
    shape = (len(exact_cases()), len(LEVELS))
    ndof, rms, mx, amp_e, secs = (np.zeros(shape) for _ in range(5))
    for i, geom in enumerate(exact_cases().values()):
        te = exact_torque(exact_solution(geom), angles)
        amp = np.max(np.abs(te))
        for j, spec in enumerate(tqdm(LEVELS, desc=f"convergence {i + 1}/{shape[0]}")):
            model = prepare(build_mesh(geom, spec))
            tc = torque_curve(model, angles)
            err = tc.torque - te
            ndof[i, j] = model.n_dof
            rms[i, j] = 100 * np.sqrt(np.mean(err**2)) / amp
            mx[i, j] = 100 * np.max(np.abs(err)) / amp
            amp_e[i, j] = 100 * (np.max(np.abs(tc.torque)) / amp - 1)
            secs[i, j] = np.median(tc.seconds)
    return Convergence(list(exact_cases()), np.array([s.n_theta for s in LEVELS]),
                       np.array([s.h_r for s in LEVELS]), ndof, rms, mx, amp_e, secs)


def convergence(recompute: bool = False) -> Convergence:
    """The convergence study on :data:`LEVELS` (each level halves every cell)."""
    return cache.get_or_compute(
        "fem_convergence", _convergence,
        {"levels": list(LEVELS), "angles_deg": CONV_DEG, "cases": list(exact_cases())},
        Convergence, recompute=recompute)


def observed_orders(errors: np.ndarray) -> np.ndarray:
    """Observed convergence orders ``log2(e_l / e_{l+1})`` between successive levels
    (dimensionless, from errors in any one unit)."""
    e = np.asarray(errors, dtype=float)
    return np.log2(e[..., :-1] / e[..., 1:])


# --------------------------------------------------------------------------- radius
@dataclass(frozen=True)
class RadiusStudy:
    """Torque (N m/m) at one angle by Arkkio per gap layer and over the whole gap, by the
    Maxwell stress on the mid-layer circles (``radii``, m), and exact."""

    radii: np.ndarray
    arkkio_layers: np.ndarray
    maxwell_circles: np.ndarray
    arkkio_gap: float
    exact: float


def radius_study() -> RadiusStudy:
    """Independence of the torque from the integration radius (linear-iron case, one solve
    on :data:`MODERATE` at :data:`FIELD_DEG`; cheap, computed on the fly)."""
    geom = exact_cases()["linear iron"]
    model = prepare(build_mesh(geom, MODERATE))
    angle = np.deg2rad(FIELD_DEG)
    sol = solver.solve(model, angle)
    m = model.mesh
    layers = m.gap_layers()
    radii = 0.5 * (m.radii[layers] + m.radii[layers + 1])
    return RadiusStudy(
        radii,
        np.array([arkkio(model, sol, np.array([ell])) for ell in layers]),
        np.array([maxwell(model, sol, r) for r in radii]),
        arkkio(model, sol),
        float(exact_torque(exact_solution(geom), np.array([angle]))[0]),
    )


# --------------------------------------------------------------------------- harmonics
#: Cases of the harmonic study: (label, pole arc, magnet mu_r or None for 42H, iron, sunk).
HARMONIC_CASES = (
    ("pole arc 2/3, mu_r 1, linear iron", 2 / 3, 1.0, "linear", False),
    ("pole arc 0.8, mu_r 1, linear iron", 0.8, 1.0, "linear", False),
    ("pole arc 2/3, 42H (mu_r 1.05), linear iron", 2 / 3, None, "linear", False),
    ("pole arc 2/3, 42H, M-19", 2 / 3, None, "M-19", False),
    ("pole arc 2/3, 42H sunk into M-19", 2 / 3, None, "M-19", True),
)


@dataclass
class Harmonics:
    """Torque curves (N m/m) over one period (90 angles in ``[0, pi)``) on
    :data:`HARMONIC_MESH`, and their amplitudes of the orders 0, 2, 4, ..., 20."""

    cases: list
    angles: np.ndarray
    torque: np.ndarray
    amplitudes: np.ndarray


#: Mesh of the harmonic study (2-degree cells, 1 mm radially, 4 gap layers).
HARMONIC_MESH = MeshSpec(n_theta=180, h_r=1e-3, grading=0.1, n_gap=4)


def _harmonic_geometry(arc: float, mu_r: float | None, iron: str, sunk: bool):
    mag = geometry.magnet_42h()
    if mu_r is not None:
        mag = MagnetMaterial(mag.name + f" (mu_r = {mu_r:g})", mag.br, mu_r, mag.source)
    back = linear_iron(MU_IRON) if iron == "linear" else load_bh_curve()
    return reference_spring(back, pole_arc=arc, magnet=mag, sunk=sunk)


def _harmonics() -> Harmonics:
    angles = np.deg2rad(CURVE_DEG[:-1])
    curves = []
    for _, arc, mu, iron, sunk in tqdm(HARMONIC_CASES, desc="harmonics"):
        model = prepare(build_mesh(_harmonic_geometry(arc, mu, iron, sunk), HARMONIC_MESH))
        curves.append(torque_curve(model, angles).torque)
    t = np.array(curves)
    return Harmonics([c[0] for c in HARMONIC_CASES], angles, t,
                     np.array([harmonic_amplitudes(c)[:11] for c in t]))


def harmonics(recompute: bool = False) -> Harmonics:
    """Harmonic content of the torque for :data:`HARMONIC_CASES`."""
    return cache.get_or_compute(
        "fem_harmonics", _harmonics,
        {"cases": [list(c) for c in HARMONIC_CASES], "mesh": HARMONIC_MESH,
         "angles_deg": CURVE_DEG[:-1]},
        Harmonics, recompute=recompute)


# --------------------------------------------------------------------------- nonlinear
@dataclass
class Nonlinear:
    """The M-19 / 42H spring: torque curve (N m/m) on :data:`FAST` at 91 angles and on
    :data:`FINE` at every other angle, mesh error (% of amplitude), and timing (s) of one
    cold nonlinear solve and of the 91-angle curve, Newton iterations, peak memory (MB)."""

    angles: np.ndarray
    torque_fast: np.ndarray
    torque_fine: np.ndarray
    n_dof_fast: int
    n_dof_fine: int
    mesh_error: float
    amplitude_error: float
    cold_seconds: float
    cold_iterations: int
    curve_seconds: float
    curve_iterations: np.ndarray
    peak_mb: float
    machine_note: str


def time_nonlinear(spec: MeshSpec = FAST, repeats: int = 3) -> dict:
    """Time (s) of one cold nonlinear solve (best of ``repeats``) and of the 91-angle
    warm-started torque curve on ``spec``; Newton iterations; peak traced memory (MB)."""
    geom = nonlinear_spring()
    model = prepare(build_mesh(geom, spec))
    best, its = np.inf, 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        sol = solver.solve(model, np.deg2rad(FIELD_DEG))
        best = min(best, time.perf_counter() - t0)
        its = sol.iterations
    t0 = time.perf_counter()
    tc = torque_curve(model, np.deg2rad(CURVE_DEG))
    curve_s = time.perf_counter() - t0
    tracemalloc.start()
    solver.solve(model, np.deg2rad(FIELD_DEG))
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return {"cold_seconds": best, "cold_iterations": its, "curve_seconds": curve_s,
            "mean_iterations": float(np.mean(tc.iterations)), "peak_mb": peak,
            "n_dof": model.n_dof, "torque": tc.torque, "iterations": tc.iterations}


def _nonlinear() -> Nonlinear:
    geom = nonlinear_spring()
    timing = time_nonlinear(FAST)
    fine_deg = CURVE_DEG[::2]
    fine_model = prepare(build_mesh(geom, FINE))
    t_fine = torque_curve(fine_model, np.deg2rad(fine_deg), progress=True).torque
    t_fast = timing["torque"]
    amp = np.max(np.abs(t_fine))
    err = 100 * np.max(np.abs(t_fast[::2] - t_fine)) / amp
    amp_err = 100 * (np.max(np.abs(t_fast)) / amp - 1)
    return Nonlinear(
        np.deg2rad(CURVE_DEG), t_fast, t_fine, int(timing["n_dof"]), fine_model.n_dof,
        float(err), float(amp_err), float(timing["cold_seconds"]),
        int(timing["cold_iterations"]), float(timing["curve_seconds"]), timing["iterations"],
        float(timing["peak_mb"]),
        time.strftime("measured %Y-%m-%d on the machine that made the cache"))


def nonlinear(recompute: bool = False) -> Nonlinear:
    """The nonlinear spring study (cached; its timings are those of the caching machine)."""
    return cache.get_or_compute(
        "fem_nonlinear", _nonlinear,
        {"fast": FAST, "fine": FINE, "angles_deg": CURVE_DEG, "field_deg": FIELD_DEG},
        Nonlinear, recompute=recompute)


# --------------------------------------------------------------------------- scorecard
def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values of the ``fem.*`` rows of ``data/verification_targets.toml``."""
    cmp_ = exact_comparison(recompute)
    conv = convergence(recompute)
    harm = harmonics(recompute)
    nl = nonlinear(recompute)
    rad = radius_study()
    orders = observed_orders(conv.rms_error)
    i_less, i_iron = cmp_.cases.index("ironless"), cmp_.cases.index("linear iron")
    a = harm.amplitudes
    spread = np.ptp(np.concatenate([rad.arkkio_layers, rad.maxwell_circles]))
    return {
        "fem.exact_amplitude_error_ironless": abs(cmp_.amplitude_error[i_less]),
        "fem.exact_amplitude_error_iron": abs(cmp_.amplitude_error[i_iron]),
        "fem.exact_pointwise_error_ironless": cmp_.pointwise_error[i_less],
        "fem.exact_pointwise_error_iron": cmp_.pointwise_error[i_iron],
        "fem.convergence_order_ironless": orders[i_less, -1],
        "fem.convergence_order_iron": orders[i_iron, -1],
        "fem.radius_spread": 100 * spread / abs(rad.exact),
        "fem.sixth_harmonic_arc_two_thirds": 100 * a[0, 3] / a[0, 1],
        "fem.fourth_harmonic_mu_r_present": 100 * a[2, 2] / a[2, 1],
        "fem.fourth_harmonic_mu_r_small": 100 * a[2, 2] / a[2, 1],
        "fem.fourth_harmonic_sunk": 100 * a[4, 2] / a[4, 1],
        "fem.nonlinear_mesh_error": nl.mesh_error,
        "fem.nonlinear_solve_seconds": nl.cold_seconds,
        "fem.nonlinear_curve_seconds": nl.curve_seconds,
    }


def reproduce() -> None:
    """Recompute every cached FE result from scratch."""
    for fn in tqdm((exact_comparison, convergence, harmonics, nonlinear), desc="fem results"):
        fn(recompute=True)
