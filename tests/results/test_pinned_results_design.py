"""The component-design chapter's rows, tables and bookkeeping, pinned on hand-made runs
and stand-in field solutions (no FE solve, no NOMAD run, no committed result)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import targets
from ams.fem import fields
from ams.fem.design import cost as dc
from ams.fem.design import space as dsp
from ams.results import component_design as cd
from ams.springs import fourier
from ams.springs import inertia as spring_inertia
from ams.springs.prototype import prototype_torque


def _run(**kw) -> cd.ComponentDesignRun:
    base = dict(optimiser="NOMAD", start="smart", x=np.zeros(8), match=95.0, length=0.02,
                angles=dc.angles(), torque=np.zeros(36), wanted=dc.wanted_sine(10.0, 2),
                history=np.array([80.0, 95.0]), n_evals=12, n_failed=1, eval_seconds=6.0,
                seconds=30.0, n_resumed=2, start_match=80.0, stop="", volume=2.0,
                budget=4.0)
    base.update(kw)
    return cd.ComponentDesignRun(**base)


def test_fe_unit_scales_by_eq12(monkeypatch):
    """Eq. 12: length and inertia scale with the amplitude (20 N m: twice the 10 N m unit)."""
    monkeypatch.setattr(cd, "design", lambda recompute=False: _run(length=0.02))
    monkeypatch.setattr(cd, "rotor_inertia", lambda run=None: {"fe_design": 3e-4})
    assert cd.fe_unit(20.0) == pytest.approx((0.04, 6e-4))
    assert cd.fe_unit(5.0) == pytest.approx((0.01, 1.5e-4))

    def missing(recompute=False):
        raise FileNotFoundError

    monkeypatch.setattr(cd, "design", missing)
    assert all(math.isnan(v) for v in cd.fe_unit(10.0))


def test_the_paper_profile_and_the_two_harmonic_target():
    """10 sin(2 theta) N m; the four-bar target's two largest units at 600 RPM, the larger
    scaled to 10 N m (an independent decomposition on twice as many angles)."""
    assert cd.sine_space()[1] == pytest.approx(dc.wanted_sine(10.0, 2))
    th = np.linspace(0, 2 * np.pi, 1440, endpoint=False)
    dec = fourier.decompose(th, targets.fourbar_load_torque(th, 20 * np.pi), max_order=20)
    kind, p = fourier.units(dec, n_units=2)
    want = 10.0 / max(p[0::2]) * np.asarray(kind.torque(dc.angles(), p))
    got = cd.fourbar_target()
    assert got == pytest.approx(want, rel=1e-6, abs=1e-9)
    assert float(np.max(cd.harmonic_amplitudes(got)[1:])) == pytest.approx(10.0)


def test_harmonic_amplitudes_by_hand():
    th = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    a = cd.harmonic_amplitudes(3.0 + 2.0 * np.cos(2 * th) + 0.5 * np.sin(4 * th))
    assert a[:5] == pytest.approx([6.0, 0.0, 2.0, 0.0, 0.5], abs=1e-12)


def test_plateau_of_a_one_point_history_is_zero():
    assert cd.plateau(_run(history=np.array([90.0]))) == 0.0
    assert cd.plateau(_run(history=np.array([80.0, 90.0, 91.0, 91.5]))) == pytest.approx(0.5)


def test_geometry_without_sinking_by_default():
    space, wanted = cd.sine_space()
    run = _run(x=dc.smart_start(space, wanted), wanted=wanted)
    assert cd.geometry_of(run) == cd.geometry_of(run, 0.0)


def test_rotor_inertia_of_full_rings(monkeypatch):
    """Four quarter-ring magnets make a full ring: J = rho L pi/2 (r_out^4 - r_in^4), the
    same formula as the back-iron ring; Eq. 6's magnet volume is E / (u w)."""
    quarter = SimpleNamespace(arc=np.pi / 2, r_in=0.02, r_out=0.03)
    rotor = SimpleNamespace(magnets=[quarter] * 4, iron_r_in=0.01, iron_r_out=0.02)
    monkeypatch.setattr(cd, "geometry_of", lambda run, sink=0.0: SimpleNamespace(rotor=rotor))
    monkeypatch.setattr(dsp, "magnet_area", lambda g: 1.5e-3)
    out = cd.rotor_inertia(_run(length=0.05))
    ring = np.pi / 2 * 0.05
    mag = cd.magnet_density() * ring * (0.03**4 - 0.02**4)
    iron = cd.iron_density() * ring * (0.02**4 - 0.01**4)
    assert out["magnets"] == pytest.approx(mag, rel=1e-12)
    assert out["iron"] == pytest.approx(iron, rel=1e-12)
    assert out["fe_design"] == pytest.approx(mag + iron, rel=1e-12)
    assert out["magnet_volume"] == pytest.approx(0.05 * 1.5e-3)
    s = default_setup()
    assert out["eq6_unit"] == pytest.approx(float(spring_inertia.rotor_inertia(10.0, 2)))
    assert out["table1"] == s.spring.prototype_rotor_inertia
    assert out["eq6_magnet_volume"] == pytest.approx(
        float(spring_inertia.magnet_energy(10.0, 2))
        / (s.magnet.utilisation * s.magnet.energy_density))


def test_cached_searches_declare_their_inputs(monkeypatch, fake_cache):
    fake_cache.results = {k: k for k in ("design_main", "design_free", "design_fourbar",
                                         "design_sunk")}
    fake_cache.results.update({f"design_cmp_{o}_{s}": (o, s) for o in ("nomad", "scipy")
                               for s in ("smart", "symmetric", "random")})
    assert cd.design() == "design_main"
    assert cd.design_without_budget() == "design_free"
    assert cd.two_harmonic() == "design_fourbar"
    assert cd.sunk() == "design_sunk"
    assert len(cd.comparison()) == 6
    main, free, four, sunk = fake_cache.calls[:4]
    assert all(c.recompute is False for c in fake_cache.calls)
    assert main.inputs["wanted"] == pytest.approx(dc.wanted_sine(10.0, 2))
    assert (main.inputs["optimiser"], main.inputs["start"], main.inputs["evals"],
            main.inputs["seconds"]) == ("NOMAD", "smart", 250, 7200.0)
    assert "budget" not in main.inputs and free.inputs["budget"] == "inf"
    assert (four.inputs["evals"], four.inputs["seconds"]) == (30, 600.0)
    assert sunk.inputs == {"depths_mm": (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0),
                           "ratio": pytest.approx(1.8 / 8.8)}
    cmp_ = fake_cache.calls[4:]
    assert [c.inputs["evals"] for c in cmp_] == [15] * 6
    assert [(c.inputs["optimiser"], c.inputs["start"]) for c in cmp_] == [
        (o, s) for o in ("NOMAD", "SciPy") for s in ("smart", "symmetric", "random")]
    fake_cache.calls.clear()
    monkeypatch.setattr(cd, "design", lambda recompute=False: _run(x=np.arange(8.0)))
    fake_cache.results["design_end_effect"] = "e"
    assert cd.end_effect() == "e"
    (e,) = fake_cache.calls
    assert e.recompute is False and e.inputs["length"] == 0.02
    assert e.inputs["angles"] == pytest.approx((np.pi / 8, np.pi / 4))


def test_comparison_rows(monkeypatch):
    monkeypatch.setattr(cd, "comparison", lambda recompute=False: [
        _run(n_evals=12, eval_seconds=6.0), _run(n_evals=0, eval_seconds=0.0)])
    rows = cd.comparison_rows()
    assert rows[0]["per evaluation"] == pytest.approx(0.5)
    assert rows[1]["per evaluation"] == 0.0
    assert rows[0]["evaluations"] == 12 and rows[0]["failed"] == 1


def test_scorecard_rows_on_hand_made_results(monkeypatch):
    seen = []
    run = _run(match=96.0, history=np.array([90.0, 95.0, 95.5, 96.0]), seconds=30.0,
               n_evals=12, n_resumed=2, volume=2.0, budget=4.0)
    monkeypatch.setattr(cd, "design", lambda recompute=False: seen.append(recompute) or run)
    monkeypatch.setattr(cd, "design_without_budget", lambda recompute=False: _run(match=97.0))
    monkeypatch.setattr(cd, "sunk", lambda recompute=False: SimpleNamespace(
        ratio_at_depth=20.5, series_min=np.array([1.0, -3.5, 2.0]), mesh_error=0.7))
    monkeypatch.setattr(cd, "end_effect", lambda recompute=False: SimpleNamespace(
        factor=0.9, t3d_long=np.array([4.0, 1.0]), t2d=np.array([5.0, 2.0])))
    monkeypatch.setattr(cd, "rotor_inertia", lambda run=None: {"fe_design": 1e-4})
    rows = cd.scorecard_values()
    assert seen == [False]
    assert rows == pytest.approx({
        "design.torque_match": 96.0, "design.torque_match_without_budget": 97.0,
        "design.match_change_last_quarter": 0.5, "design.fourth_order_ratio": 20.5,
        "design.min_setting_peak_fe": 3.5, "design.rotor_inertia": 1e-4,
        "design.seconds": 100.0 * 30.0 / 10, "design.mesh_error": 0.7,
        "design.magnet_volume_ratio": 0.5, "design.end_effect_factor": 0.9,
        "design.end_effect_long_limit": 0.8})
    monkeypatch.setattr(cd, "design", lambda recompute=False: _run(n_evals=3, n_resumed=3))
    assert cd.scorecard_values()["design.seconds"] == pytest.approx(100.0 * 30.0)


def test_reproduce_recomputes_everything(monkeypatch, tmp_path):
    calls = []
    for name in ("design", "design_without_budget", "sunk", "comparison", "two_harmonic",
                 "end_effect"):
        monkeypatch.setattr(cd, name, lambda recompute=False, _n=name: calls.append(
            (_n, recompute)))
    monkeypatch.setattr(cd, "femm_export", lambda run=None: "-- lua")
    (tmp_path / "femm").mkdir()
    monkeypatch.setattr(cd, "FEMM_SCRIPT", tmp_path / "femm" / "unit.lua")
    cd.reproduce()
    assert sorted(calls) == sorted((n, True) for n in (
        "design", "design_without_budget", "sunk", "comparison", "two_harmonic",
        "end_effect"))
    assert (tmp_path / "femm" / "unit.lua").read_text() == "-- lua"


def test_field_picture_bookkeeping(monkeypatch):
    """One solve at the given angle (pi/4 by default) of the given run's geometry."""
    def no_design(recompute=False):
        raise AssertionError("the given run is used")

    solved = []
    geom = SimpleNamespace(rotated=lambda a: ("turned", a))
    monkeypatch.setattr(cd, "design", no_design)
    monkeypatch.setattr(cd, "geometry_of", lambda run, sink=0.0: geom)
    monkeypatch.setattr(cd, "build_mesh", lambda g, spec: (g, spec))
    monkeypatch.setattr(cd, "prepare", lambda mesh: SimpleNamespace(mesh=mesh))
    monkeypatch.setattr(cd, "solve", lambda model, angle: solved.append(angle)
                        or SimpleNamespace(k=7, a="a"))
    monkeypatch.setattr(fields, "element_field", lambda model, sol: SimpleNamespace(
        bx=np.array([3.0]), by=np.array([4.0])))
    monkeypatch.setattr(cd, "global_xy", lambda mesh, k: ("xy", k))
    monkeypatch.setattr(cd, "triangles", lambda mesh, k: ("tri", k))
    out = cd.field_picture(_run())
    assert solved == [np.pi / 4]
    assert out["b"] == pytest.approx([5.0]) and out["geometry"] == ("turned", np.pi / 4)
    assert out["xy"] == ("xy", 7) and out["tri"] == ("tri", 7) and out["a"] == "a"


# --------------------------------------------------------------------- sunk magnets
def _stand_in_fe(monkeypatch, q0: float, slope: float, thickness: float = 4.5e-3):
    """Stand-in solves: at sinking depth d the unit's torque is sin 2θ + q(d) sin 4θ
    + 0.05 sin 3θ (N m/m; the odd order tells a turn by +pi/2 from one by -pi/2),
    q = q0 + slope d; on the 3x finer mesh 2 % more."""
    th = dc.angles()

    def curve(d, theta=th):
        return (np.sin(2 * theta) + (q0 + slope * d) * np.sin(4 * theta)
                + 0.05 * np.sin(3 * theta))

    x = np.tile([0.0, 0.0, 9e-3, 0.0], 2)
    x[6] = thickness
    run = _run(x=x, length=0.05, torque=curve(0.0))
    monkeypatch.setattr(cd, "design", lambda recompute=False: run)
    monkeypatch.setattr(cd, "geometry_of", lambda run, sink=0.0: float(sink))
    monkeypatch.setattr(cd, "build_mesh", lambda geom, spec: (geom, spec))
    monkeypatch.setattr(cd, "prepare", lambda mesh: mesh)

    def torque_curve(model, angles, tol, with_maxwell):
        assert with_maxwell is False and tol == 1e-6
        d, spec = model
        scale = 1.0 if spec == dc.DESIGN_MESH else 1.02
        assert spec in (dc.DESIGN_MESH, dc.DESIGN_MESH.refined(3))
        return SimpleNamespace(torque=scale * curve(d))

    monkeypatch.setattr(cd, "torque_curve", torque_curve)
    return th, curve


def test_sunk_study_on_stand_in_solves(monkeypatch, fake_cache):
    """The 4th-to-2nd ratio 100 q(d) % crosses 100 x 1.8/8.8 where q = 1.8/8.8: with q =
    0.1 + 40 d, at d = (1.8/8.8 - 0.1)/40 m; two units in series at phi = (0, 0) double
    the curve, at (0, pi/2) add the unit turned by pi/2, T(θ) + T(θ + pi/2); the finer
    mesh's 2 % is 1.96 % of its peak."""
    th, curve = _stand_in_fe(monkeypatch, 0.1, 40.0)
    fake_cache.run = True
    s = cd.sunk()
    want_d = (1.8 / 8.8 - 0.1) / 40.0
    assert s.depths == pytest.approx([0, 0.5e-3, 1e-3, 1.5e-3, 2e-3, 3e-3, 4e-3, 4.5e-3])
    assert s.ratio == pytest.approx(100 * (0.1 + 40 * s.depths))
    assert s.depth_for_prototype == pytest.approx(want_d, rel=1e-9)
    assert s.ratio_at_depth == pytest.approx(100 * 1.8 / 8.8, rel=1e-9)
    assert s.series_max == pytest.approx(0.05 * 2 * curve(want_d), abs=1e-12)
    assert s.series_min == pytest.approx(0.05 * (curve(want_d) + curve(want_d, th + np.pi / 2)),
                                         abs=1e-12)
    assert s.mesh_error == pytest.approx(100 * 0.02 / 1.02, rel=1e-9)
    assert s.eq13_max == pytest.approx(prototype_torque(th, 0.0, 0.0))
    assert s.eq13_min == pytest.approx(prototype_torque(th, 0.0, np.pi / 2))


def test_sunk_study_without_a_crossing(monkeypatch, fake_cache):
    """Already above the prototype's ratio unsunk: no depth (NaN), the last curve used."""
    th, curve = _stand_in_fe(monkeypatch, 0.3, 10.0, thickness=1.2e-3)
    fake_cache.run = True
    s = cd.sunk()
    assert s.depths == pytest.approx([0, 0.5e-3, 1e-3, 1.2e-3])
    assert math.isnan(s.depth_for_prototype)
    assert s.ratio_at_depth == pytest.approx(100 * (0.3 + 10 * 1.2e-3))
