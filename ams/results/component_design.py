"""Results of the component-design chapter (paper Sec. 4.1-4.2, Table 4, Figures 10, 12):
the FE design of one rotor-stator unit with NOMAD, the optimiser comparison, the sunk-magnet
harmonic, two FE units in series, the rotor inertia, a two-harmonic target and the 3D
end-effect cross-check of the optimised unit's magnets (magpylib).

Searches are cached through :func:`~ams.repro.get_or_compute` (``data/results/design_*``);
their timings are those of the machine that made the cache. Torques: N m (2D ones N m/m),
angles rad, lengths m, times s.
"""

from __future__ import annotations

import sys
import tomllib
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ..core.params import default_setup
from ..drivetrain import targets
from ..fem import fields
from ..fem import magnets3d as m3d
from ..fem.design import cost as dc
from ..fem.design import search as dsr
from ..fem.design import space as dsp
from ..fem.materials import MATERIALS
from ..fem.mesh import build_mesh, global_xy, triangles
from ..fem.solver import prepare, solve
from ..fem.torque import torque_curve
from ..repro import cache
from ..springs import fourier
from ..springs import inertia as spring_inertia
from ..springs import prototype as springs

CODE = dsr.CODE + (dsr, fourier, springs, targets, sys.modules[__name__])
CODE_3D = CODE + (m3d,)
END_ANGLES = (np.pi / 8, np.pi / 4)  # rotor angles (rad) of the 3D cross-check
AMPLITUDE = 10.0  # N m, one unit (Sec. 4.1)
MAIN_EVALS, MAIN_SECONDS = 250, 7200.0  # the NOMAD runs from the smart start (a time cap
#: for safety only: the budget is in evaluations, so the result does not depend on the load)
#: Share of the evaluations at the end of a run over which its best match must not move
#: (by more than PLATEAU_PP percentage points) to count as converged.
PLATEAU_SHARE, PLATEAU_PP = 0.25, 0.05
CMP_EVALS, CMP_SECONDS = 15, 600.0  # each run of the optimiser comparison
SINK_MM = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0)  # sinking depths (mm), Sec. 4.2 sweep:
#: those below the thinnest magnet, and the thinnest magnet
PROTOTYPE_RATIO = 1.8 / 8.8  # Eq. 13: 4th over 2nd order of the prototype


def fe_unit(amplitude: float) -> tuple[float, float]:
    """(axial length in m, rotor inertia in kg m^2) of one unit of ``amplitude`` N m
    scaled by Eq. 12 from the cached FE design of the 10 N m unit; NaNs if that
    design is not in the cache (nothing is computed)."""
    try:
        with cache.load_only():
            run = design()
            inertia = rotor_inertia(run)["fe_design"]
    except Exception:  # noqa: BLE001 - any missing piece means "not available"
        return float("nan"), float("nan")
    scale = amplitude / AMPLITUDE
    return float(run.length * scale), float(inertia * scale)


def iron_density() -> float:
    """Density of the M-19 back iron (kg/m^3, ``data/materials/m19.toml``)."""
    with open(MATERIALS / "m19.toml", "rb") as fh:
        return float(tomllib.load(fh)["density"])


def magnet_density() -> float:
    """Density of NdFeB 42H (kg/m^3, ``data/materials/ndfeb_42h.toml``)."""
    with open(MATERIALS / "ndfeb_42h.toml", "rb") as fh:
        return float(tomllib.load(fh)["density"])


def sine_space() -> tuple[dsp.DesignSpace, np.ndarray]:
    """Table 4 for the paper's profile ``10 sin(2 theta)`` N m, and that profile."""
    w = dc.wanted_sine(AMPLITUDE, 2)
    return dc.space_for(w), w


def fourbar_target() -> np.ndarray:
    """Two-harmonic profile (N m at :func:`ams.fem.design.cost.angles`): the two largest
    units of the four-bar load torque at 600 RPM (Fourier chapter), scaled so that the
    larger unit has the amplitude of one spring unit, 10 N m."""
    th = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    dec = fourier.decompose(th, targets.fourbar_load_torque(th, 600 * np.pi / 30), max_order=20)
    kind, p = fourier.units(dec, n_units=2)
    scale = AMPLITUDE / max(p[0::2])
    return scale * np.asarray(kind.torque(dc.angles(), p))


def starts(space: dsp.DesignSpace, wanted: np.ndarray) -> dict[str, np.ndarray]:
    """The three starts of the comparison: smart, symmetric, random (seed 1), as design
    vectors of ``space`` (m and rad) for the ``wanted`` torque (N m)."""
    return {"smart": dc.smart_start(space, wanted), "symmetric": dc.symmetric_start(space),
            "random": dc.random_start(space, 1)}


@dataclass
class ComponentDesignRun:
    """One search: best vector ``x``, ``match`` (%), axial ``length`` (m, Eq. 12), 2D
    ``torque`` (N m/m) and ``wanted`` (N m) at ``angles``, best-so-far ``history``
    (match % per distinct candidate), ``n_evals`` distinct candidates (``n_failed`` of
    them infeasible or failed), ``eval_seconds`` their summed solver time, ``seconds`` the
    wall time of the session that finished the run (less than the run's if it resumed
    from the evaluation log: ``n_resumed`` candidates came from it), ``stop``; the best
    design's magnet ``volume`` and the scaling law's ``budget`` (m^3, Eq. 6)."""

    optimiser: str
    start: str
    x: np.ndarray
    match: float
    length: float
    angles: np.ndarray
    torque: np.ndarray
    wanted: np.ndarray
    history: np.ndarray
    n_evals: int
    n_failed: int
    eval_seconds: float
    seconds: float
    n_resumed: int
    start_match: float
    stop: str
    volume: float
    budget: float


def _run(name: str, wanted: np.ndarray, start: str, evals: int, seconds: float,
         fresh: bool, budget: float | None = None) -> ComponentDesignRun:
    space = dc.space_for(wanted)
    x0 = starts(space, wanted)[start]
    fn = dsr.run_nomad if name == "NOMAD" else dsr.run_scipy
    r = fn(space, wanted, x0, max_evals=evals, max_seconds=seconds, fresh=fresh,
           progress=f"{name} from the {start} start", budget=budget)
    start_ev = dc.evaluate(space, wanted, x0)
    b = r.best
    return ComponentDesignRun(r.optimiser, start, np.asarray(b.x), b.match, b.length,
                              dc.angles(), np.asarray(b.torque), wanted,
                              100 * np.maximum(0, 1 - r.history), r.n_distinct, r.n_failed,
                              r.eval_seconds, r.seconds, r.n_cached, start_ev.match, r.stop,
                              b.volume, dc.magnet_budget(wanted))


def _cached_run(key: str, wanted, optimiser, start, evals, seconds,
                recompute, budget: float | None = None) -> ComponentDesignRun:
    inputs = {"wanted": wanted, "optimiser": optimiser, "start": start, "evals": evals,
              "seconds": seconds, "mesh": dc.DESIGN_MESH, "tol": dc.DESIGN_TOL}
    if budget is not None:
        inputs["budget"] = repr(budget)
    # the evaluation log is keyed by everything an evaluation depends on, so a recompute
    # resumes from it (n_resumed) instead of solving the same candidates again
    return cache.get_or_compute(
        key, lambda: _run(optimiser, wanted, start, evals, seconds, False, budget),
        inputs, ComponentDesignRun, code=CODE, recompute=recompute)


def design(recompute: bool = False) -> ComponentDesignRun:
    """The paper's design (Figure 10): NOMAD from the smart start, 10 sin(2 theta) N m,
    with the magnet budget, ``MAIN_EVALS`` evaluations."""
    return _cached_run("design_main", sine_space()[1], "NOMAD", "smart", MAIN_EVALS,
                       MAIN_SECONDS, recompute)


def design_without_budget(recompute: bool = False) -> ComponentDesignRun:
    """:func:`design` without the magnet budget (Eq. 10 alone)."""
    return _cached_run("design_free", sine_space()[1], "NOMAD", "smart", MAIN_EVALS,
                       MAIN_SECONDS, recompute, budget=np.inf)


def plateau(run: ComponentDesignRun, share: float = PLATEAU_SHARE) -> float:
    """How far (percentage points) the match of the best point moved over the last
    ``share`` of the run's evaluations (its range there, from the evaluation before that
    share on; the best point is the lowest cost, so with the magnet budget its match may
    also fall): at most :data:`PLATEAU_PP`, the run has converged."""
    h = np.asarray(run.history)
    k = max(int(np.floor((1.0 - share) * h.size)) - 1, 0)
    return float(np.ptp(h[k:]))


def comparison(recompute: bool = False) -> list[ComponentDesignRun]:
    """NOMAD and SciPy Powell from each start, equal budgets (``CMP_EVALS``)."""
    w = sine_space()[1]
    return [_cached_run(f"design_cmp_{o.split()[0].lower()}_{s}", w, o, s, CMP_EVALS,
                        CMP_SECONDS, recompute)
            for o in ("NOMAD", "SciPy") for s in ("smart", "symmetric", "random")]


def two_harmonic(recompute: bool = False) -> ComponentDesignRun:
    """NOMAD from the smart start on :func:`fourbar_target`."""
    return _cached_run("design_fourbar", fourbar_target(), "NOMAD", "smart", 2 * CMP_EVALS,
                       CMP_SECONDS, recompute)


def geometry_of(run: ComponentDesignRun, sink: float = 0.0):
    """The geometry of a run's best vector, magnets sunk ``sink`` m into the back irons."""
    space = dc.space_for(run.wanted, limits=dsp.GeometryLimits(sink=sink))
    return dsp.to_geometry(space, run.x)


def harmonic_amplitudes(torque: np.ndarray) -> np.ndarray:
    """Amplitudes (N m) of the mechanical orders 0, 1, 2, ... of a torque (N m) sampled
    uniformly over one revolution."""
    return np.abs(np.fft.rfft(torque)) * 2.0 / len(torque)


@dataclass
class Sunk:
    """Sec. 4.2 on the optimised unit: 2D torque (N m/m) per sinking depth (m), ratio of the
    4th to the 2nd order (%), the depth where it equals the prototype's 1.8/8.8 and the
    ratio recomputed at that depth; two units in series (N m, axial length of the design)
    at phi = (0, 0) and (0, pi/2) from the FE, beside Eq. 13; the design mesh's pointwise
    error (% of amplitude) against a three times finer mesh."""

    depths: np.ndarray
    torque: np.ndarray
    ratio: np.ndarray
    depth_for_prototype: float
    ratio_at_depth: float
    series_max: np.ndarray
    series_min: np.ndarray
    eq13_max: np.ndarray
    eq13_min: np.ndarray
    mesh_error: float


def _curve(geom, spec=dc.DESIGN_MESH) -> np.ndarray:
    model = prepare(build_mesh(geom, spec))
    return torque_curve(model, dc.angles(), tol=1e-6, with_maxwell=False).torque


def _sunk() -> Sunk:
    run = design()
    t_min = float(np.min(run.x.reshape(-1, 4)[:, 2]))
    depths = np.array(SINK_MM) * 1e-3
    depths = np.append(depths[depths < t_min], t_min)
    curves = np.array([_curve(geometry_of(run, d)) for d in tqdm(depths, desc="sinking")])
    amps = np.array([harmonic_amplitudes(c) for c in curves])
    ratio = 100 * amps[:, 4] / amps[:, 2]
    target = 100 * PROTOTYPE_RATIO
    above = np.flatnonzero(ratio >= target)
    if above.size and above[0] > 0:
        i = above[0]
        d = float(np.interp(target, ratio[i - 1:i + 1], depths[i - 1:i + 1]))
    else:
        d = float("nan")
    at = _curve(geometry_of(run, d)) if np.isfinite(d) else curves[-1]
    a = harmonic_amplitudes(at)
    k = len(at) // 4  # pi/2 in samples
    series = [run.length * (at + np.roll(at, -s)) for s in (0, k)]
    fine = _curve(geometry_of(run), dc.DESIGN_MESH.refined(3))
    err = 100 * np.max(np.abs(run.torque - fine)) / np.max(np.abs(fine))
    th = dc.angles()
    return Sunk(depths, curves, ratio, d, float(100 * a[4] / a[2]), series[0], series[1],
                np.asarray(springs.prototype_torque(th, 0.0, 0.0)),
                np.asarray(springs.prototype_torque(th, 0.0, np.pi / 2)), float(err))


def sunk(recompute: bool = False) -> Sunk:
    """The sunk-magnet study and Figure 12 from the field solution (cached)."""
    return cache.get_or_compute("design_sunk", _sunk, {"depths_mm": SINK_MM,
                                                       "ratio": PROTOTYPE_RATIO},
                                Sunk, code=CODE, recompute=recompute)


def rotor_inertia(run: ComponentDesignRun | None = None) -> dict[str, float]:
    """Inertia (kg m^2) of the optimised rotor (magnets and back iron, the axial length of
    Eq. 12), beside Eq. 6 for one 10 N m unit and Table 1's prototype value."""
    run = run if run is not None else design()
    g = geometry_of(run)
    r = g.rotor
    j_mag = sum(magnet_density() * m.arc / 4 * (m.r_out**4 - m.r_in**4) for m in r.magnets)
    j_iron = iron_density() * np.pi / 2 * (r.iron_r_out**4 - r.iron_r_in**4)
    setup = default_setup()
    return {"fe_design": float(run.length * (j_mag + j_iron)),
            "magnets": float(run.length * j_mag), "iron": float(run.length * j_iron),
            "eq6_unit": float(spring_inertia.rotor_inertia(AMPLITUDE, 2)),
            "table1": float(setup.spring.prototype_rotor_inertia),
            "magnet_volume": float(run.length * dsp.magnet_area(g)),
            "eq6_magnet_volume": float(spring_inertia.magnet_energy(AMPLITUDE, 2)
                                       / (setup.magnet.utilisation
                                          * setup.magnet.energy_density))}


def end_effect(recompute: bool = False) -> m3d.EndEffect:
    """The optimised unit's magnets without iron in 3D (magpylib) at the design's axial
    length, against the 2D ironless torque times that length, at ``END_ANGLES`` (rad),
    with the long-spring check (cached)."""
    run = design()
    return cache.get_or_compute(
        "design_end_effect", lambda: m3d.end_effect(geometry_of(run), run.length,
                                                    np.asarray(END_ANGLES)),
        {"x": run.x, "length": run.length, "angles": END_ANGLES}, m3d.EndEffect,
        code=CODE_3D, recompute=recompute)


FEMM_SCRIPT = cache.RESULTS.parent / "femm" / "optimised_unit.lua"  # written by reproduce


def femm_export(run: ComponentDesignRun | None = None) -> str:
    """The optimised unit as a FEMM 4.2 Lua script (:mod:`ams.fem.design.femm_lua`): its axial
    length (m) as FEMM's depth, the 36 rotor angles (rad) of the design, 0.5 mm mesh."""
    from ..fem.design.femm_lua import femm_script

    run = run if run is not None else design()
    return femm_script(geometry_of(run), run.length, run.angles)


def field_picture(run: ComponentDesignRun | None = None, angle: float = np.pi / 4) -> dict:
    """One field solve of the optimised unit at rotor ``angle`` (rad) on the design mesh,
    for a picture: node ``xy`` (m, global), ``tri``, per-triangle ``b`` (``|B|``, T), nodal
    potential ``a`` (Wb/m) and the geometry."""
    run = run if run is not None else design()
    geom = geometry_of(run)
    model = prepare(build_mesh(geom, dc.DESIGN_MESH))
    sol = solve(model, angle)
    f = fields.element_field(model, sol)
    k = sol.k
    return {"xy": global_xy(model.mesh, k), "tri": triangles(model.mesh, k),
            "b": np.hypot(f.bx, f.by), "a": sol.a, "geometry": geom.rotated(angle)}


def table4() -> list[dict]:
    """Table 4 of the paper's profile's design space (rows of names, sizes, bounds)."""
    return sine_space()[0].table()


def comparison_rows(recompute: bool = False) -> list[dict]:
    """The optimiser comparison: per run, optimiser, start, match at the start and reached
    (%), new evaluations (failed ones), wall time (s) and time per evaluation (s)."""
    return [{"optimiser": r.optimiser, "start": r.start, "start match": r.start_match,
             "match": r.match, "evaluations": r.n_evals, "failed": r.n_failed,
             "seconds": r.seconds, "per evaluation": r.eval_seconds / max(r.n_evals, 1)}
            for r in comparison(recompute)]


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values of the ``design.*`` rows."""
    run = design(recompute)
    free = design_without_budget(recompute)
    s = sunk(recompute)
    e = end_effect(recompute)
    return {"design.torque_match": run.match,
            "design.torque_match_without_budget": free.match,
            "design.match_change_last_quarter": plateau(run),
            "design.fourth_order_ratio": s.ratio_at_depth,
            "design.min_setting_peak_fe": float(np.max(np.abs(s.series_min))),
            "design.rotor_inertia": rotor_inertia(run)["fe_design"],
            "design.seconds": 100.0 * run.seconds / max(run.n_evals - run.n_resumed, 1),
            "design.mesh_error": s.mesh_error,
            "design.magnet_volume_ratio": run.volume / run.budget,
            "design.end_effect_factor": e.factor,
            "design.end_effect_long_limit": float(e.t3d_long[0] / e.t2d[0])}


def reproduce() -> None:
    """Recompute every design result from scratch (about 10 min on 2 cores)."""
    design(recompute=True)
    design_without_budget(recompute=True)
    sunk(recompute=True)
    comparison(recompute=True)
    two_harmonic(recompute=True)
    end_effect(recompute=True)
    FEMM_SCRIPT.parent.mkdir(parents=True, exist_ok=True)
    FEMM_SCRIPT.write_text(femm_export())


