"""The FE chapter's rows and bookkeeping, pinned on stand-in solves with hand-known
errors (no FE solve, no committed result), and its declared meshes and cases."""

from __future__ import annotations

import dataclasses
import re
from types import SimpleNamespace

import numpy as np
import pytest

from ams.fem import geometry
from ams.fem.materials import LinearMaterial
from ams.fem.mesh import MeshSpec
from ams.results.fem import verification as v


def test_meshes_are_the_documented_ones():
    """MODERATE: 2-degree cells, 0.5 mm, 6 gap layers; FINE: 4x FAST in each direction;
    LEVELS: four levels, each halving every cell of the one before; the harmonic mesh:
    2-degree cells, 1 mm, 4 gap layers."""
    assert v.MODERATE == MeshSpec(180, 0.5e-3, 0.1, 6)
    assert v.FAST == MeshSpec(180, 1e-3, 0.3, 3)
    assert (v.FINE.n_theta, v.FINE.h_r, v.FINE.n_gap) == (
        4 * v.FAST.n_theta, pytest.approx(v.FAST.h_r / 4), 4 * v.FAST.n_gap)
    assert v.FINE.grading == 0.1
    assert len(v.LEVELS) == 4
    for lv, spec in enumerate(v.LEVELS):
        assert spec == MeshSpec(90 * 2**lv, 2e-3 / 2**lv, 0.2 / 2**lv, 3 * 2**lv)
    assert v.HARMONIC_MESH == MeshSpec(180, 1e-3, 0.1, 4)


def test_angles_and_materials():
    """91 angles in 2-degree steps over [0, 180] degrees; convergence on 4-degree steps to
    90; linear iron mu_r 1000; the air-like 42H keeps its remanence with mu_r = 1."""
    assert v.CURVE_DEG == pytest.approx(np.linspace(0, 180, 91))
    assert v.CONV_DEG == pytest.approx(np.linspace(0, 88, 23))
    assert v.MU_IRON == 1000.0
    m = v.airlike_42h()
    assert m.mu_r == 1.0 and m.br == geometry.magnet_42h().br
    cases = v.exact_cases()
    assert list(cases) == ["ironless", "linear iron"]


def test_harmonic_cases_match_their_labels():
    """Each case's settings are what its label says (pole arc, magnet mu_r, iron, sunk)."""
    assert len(v.HARMONIC_CASES) == 5
    for label, arc, mu_r, iron, sunk in v.HARMONIC_CASES:
        assert arc == pytest.approx(2 / 3 if "2/3" in label else 0.8)
        assert mu_r == (1.0 if "mu_r 1," in label else None)
        assert iron == ("M-19" if "M-19" in label else "linear")
        assert sunk is ("sunk" in label)
        assert re.match(r"pole arc (2/3|0\.8), ", label)


def test_harmonic_amplitudes_by_hand():
    a = np.linspace(0, np.pi, 90, endpoint=False)
    amp = v.harmonic_amplitudes(0.5 + 3.0 * np.cos(2 * a) + 0.2 * np.sin(4 * a))
    assert amp[:3] == pytest.approx([1.0, 3.0, 0.2], abs=1e-12)


def test_observed_orders():
    assert v.observed_orders(np.array([[8.0, 2.0, 1.0]])) == pytest.approx(np.array([[2.0, 1.0]]))


@pytest.fixture
def stand_in(monkeypatch):
    """Exact torque 2 cos 2a (N m/m); the FE's answer set per test by ``fe(geom, spec, a)``."""
    box = SimpleNamespace(fe=None, meshes=[], seconds=np.array([0.3, 0.1, 0.2]))
    monkeypatch.setattr(v, "exact_solution", lambda geom: geom)
    monkeypatch.setattr(v, "exact_torque", lambda sol, angles: 2.0 * np.cos(2 * angles))
    monkeypatch.setattr(v, "build_mesh", lambda geom, spec: box.meshes.append(spec)
                        or (geom, spec))
    monkeypatch.setattr(v, "prepare", lambda mesh: SimpleNamespace(mesh=mesh, n_dof=100))

    def torque_curve(model, angles, progress=False):
        geom, spec = model.mesh
        t = box.fe(geom, spec, angles)
        return SimpleNamespace(torque=t, maxwell=t + 1.0, seconds=box.seconds,
                               iterations=np.full(t.size, 3))

    monkeypatch.setattr(v, "torque_curve", torque_curve)
    return box


def test_exact_comparison_errors_in_percent(stand_in, fake_cache):
    """Ironless: one point off by 0.1 (5 % of the amplitude 2), the peak unchanged;
    linear iron: 10 % too large everywhere."""
    ironless = v.exact_cases()["ironless"]

    def fe(geom, spec, a):
        te = 2.0 * np.cos(2 * a)
        if geom == ironless:
            return te + 0.1 * (np.abs(a - np.pi / 2) < 1e-9)
        return 1.1 * te

    stand_in.fe = fe
    fake_cache.run = True
    c = v.exact_comparison()
    (call,) = fake_cache.calls
    assert call.recompute is False and call.inputs["mesh"] == v.MODERATE
    assert stand_in.meshes == [v.MODERATE] * 2
    assert c.amplitude_error == pytest.approx([0.0, 10.0])
    assert c.pointwise_error == pytest.approx([5.0, 10.0])
    assert c.maxwell == pytest.approx(c.fe + 1.0)
    assert c.n_dof.tolist() == [100, 100] and c.cases == ["ironless", "linear iron"]


def test_convergence_on_stand_in_solves(stand_in, fake_cache):
    """An alternating error of 0.08 / 4^l at level l: RMS, max and amplitude errors all
    4 % / 4^l, second order."""
    def fe(geom, spec, a):
        lv = int(np.log2(spec.n_theta // 90))
        return 2.0 * np.cos(2 * a) + 0.08 / 4**lv * (-1.0) ** np.arange(a.size)

    stand_in.fe = fe
    fake_cache.run = True
    c = v.convergence()
    assert fake_cache.calls[0].recompute is False
    want = np.tile(4.0 / 4.0 ** np.arange(4), (2, 1))
    assert c.rms_error == pytest.approx(want)
    assert c.max_error == pytest.approx(want)
    assert c.amplitude_error == pytest.approx(want)
    assert c.seconds == pytest.approx(np.full((2, 4), 0.2))
    assert c.n_theta.tolist() == [90, 180, 360, 720]
    assert v.observed_orders(c.rms_error) == pytest.approx(np.full((2, 3), 2.0))


def test_radius_study_bookkeeping(monkeypatch):
    mesh = SimpleNamespace(gap_layers=lambda: np.array([1, 2]),
                           radii=np.array([0.0, 1.0, 2.0, 3.0]))
    monkeypatch.setattr(v, "build_mesh", lambda geom, spec: spec)
    monkeypatch.setattr(v, "prepare", lambda spec: SimpleNamespace(mesh=mesh, spec=spec))
    monkeypatch.setattr(v.solver, "solve", lambda model, angle: angle)
    monkeypatch.setattr(v, "arkkio", lambda model, sol, layers=None: 11.5 if layers is None
                        else 10.0 + float(layers[0]))
    monkeypatch.setattr(v, "maxwell", lambda model, sol, r: 10.0 + r + sol)
    monkeypatch.setattr(v, "exact_solution", lambda geom: geom)
    monkeypatch.setattr(v, "exact_torque", lambda sol, angles: np.asarray(angles) * 10)
    r = v.radius_study()
    angle = np.radians(24.0)
    assert r.radii == pytest.approx([1.5, 2.5])
    assert r.arkkio_layers == pytest.approx([11.0, 12.0])
    assert r.maxwell_circles == pytest.approx([11.5 + angle, 12.5 + angle])
    assert r.arkkio_gap == 11.5 and r.exact == pytest.approx(10 * angle)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.exact = 0.0  # type: ignore[misc]


def test_harmonics_geometries_and_orders(monkeypatch, stand_in, fake_cache):
    """Five curves at 90 angles over [0, pi) (2-degree steps, the end excluded), orders
    0, 2, .., 20 (11 amplitudes); mu_r replaced only where the case sets it; linear iron of
    mu_r 1000 or the M-19 curve; the sunk case sunk."""
    made = []
    monkeypatch.setattr(v, "reference_spring", lambda back, pole_arc, magnet, sunk:
                        made.append((back, pole_arc, magnet, sunk)) or len(made))
    stand_in.fe = lambda geom, spec, a: geom * np.cos(2 * a) + 0.1 * np.cos(4 * a)
    fake_cache.run = True
    h = v.harmonics()
    (call,) = fake_cache.calls
    assert call.recompute is False and call.inputs["mesh"] == v.HARMONIC_MESH
    assert call.inputs["angles_deg"] == pytest.approx(np.arange(0.0, 180.0, 2.0))
    assert h.angles == pytest.approx(np.radians(np.arange(0.0, 180.0, 2.0)))
    assert h.amplitudes.shape == (5, 11)
    assert h.amplitudes[:, 1] == pytest.approx([1, 2, 3, 4, 5])
    assert h.amplitudes[:, 2] == pytest.approx(np.full(5, 0.1))
    m42 = geometry.magnet_42h()
    assert [m[2].mu_r for m in made] == [1.0, 1.0, m42.mu_r, m42.mu_r, m42.mu_r]
    assert all(m[2].br == m42.br for m in made)
    assert [isinstance(m[0], LinearMaterial) for m in made] == [True, True, True, False, False]
    assert made[0][0].mu_r == 1000.0
    assert [m[3] for m in made] == [False, False, False, False, True]
    assert [m[1] for m in made] == pytest.approx([2 / 3, 0.8, 2 / 3, 2 / 3, 2 / 3])


def test_nonlinear_spring_is_unsunk_by_default(monkeypatch):
    made = []
    monkeypatch.setattr(v, "reference_spring", lambda back, sunk: made.append(sunk))
    v.nonlinear_spring()
    v.nonlinear_spring(sunk=True)
    assert made == [False, True]


def test_time_nonlinear_on_a_stand_in_solver(monkeypatch, stand_in):
    """Best of three cold solves (3, 2 and 1 s on the stand-in clock), then the curve
    (4 s) and one traced solve."""
    ticks = iter([0.0, 3.0, 10.0, 12.0, 20.0, 21.0, 30.0, 34.0])
    monkeypatch.setattr(v.time, "perf_counter", lambda: float(next(ticks)))
    solves = []
    monkeypatch.setattr(v.solver, "solve", lambda model, angle: solves.append(angle)
                        or SimpleNamespace(iterations=5))
    monkeypatch.setattr(v, "nonlinear_spring", lambda: "geom")
    stand_in.fe = lambda geom, spec, a: np.cos(2 * a)
    out = v.time_nonlinear()
    assert solves == [np.radians(24.0)] * 4
    assert out["cold_seconds"] == 1.0 and out["cold_iterations"] == 5
    assert out["curve_seconds"] == 4.0 and out["n_dof"] == 100


def test_nonlinear_mesh_error(monkeypatch, stand_in, fake_cache):
    """FAST is 0.1 above FINE at 0 degrees (5 % of the peak 2), also its peak error."""
    a = np.radians(v.CURVE_DEG)
    fast = 2.0 * np.cos(2 * a)
    fast[0] += 0.1
    monkeypatch.setattr(v, "nonlinear_spring", lambda: "geom")
    monkeypatch.setattr(v, "time_nonlinear", lambda spec: {
        "torque": fast, "n_dof": 7, "cold_seconds": 0.5, "cold_iterations": 4,
        "curve_seconds": 9.0, "iterations": np.ones(91), "peak_mb": 12.0})
    stand_in.fe = lambda geom, spec, angles: 2.0 * np.cos(2 * angles)
    fake_cache.run = True
    n = v.nonlinear()
    assert fake_cache.calls[0].recompute is False
    assert stand_in.meshes == [v.FINE]
    assert n.torque_fine.size == 46
    assert n.mesh_error == pytest.approx(5.0) and n.amplitude_error == pytest.approx(5.0)
    assert (n.n_dof_fast, n.n_dof_fine, n.cold_seconds, n.curve_seconds) == (7, 100, 0.5, 9.0)


def test_scorecard_rows_on_hand_made_results(monkeypatch):
    cmp_ = SimpleNamespace(cases=["linear iron", "ironless"],
                           amplitude_error=np.array([-0.4, 0.3]),
                           pointwise_error=np.array([0.6, 0.5]))
    conv = SimpleNamespace(rms_error=np.array([[8.0, 2.0, 1.0, 0.5], [16.0, 4.0, 2.0, 0.25]]))
    harm = SimpleNamespace(amplitudes=np.arange(1.0, 56.0).reshape(5, 11))
    nl = SimpleNamespace(mesh_error=0.4, cold_seconds=0.2, curve_seconds=3.0)
    rad = SimpleNamespace(arkkio_layers=np.array([9.9, 10.0]),
                          maxwell_circles=np.array([10.1, 10.05]), exact=-10.0)
    seen = []
    for name, obj in (("exact_comparison", cmp_), ("convergence", conv),
                      ("harmonics", harm), ("nonlinear", nl)):
        monkeypatch.setattr(v, name, lambda recompute=False, _o=obj, _n=name:
                            seen.append((_n, recompute)) or _o)
    monkeypatch.setattr(v, "radius_study", lambda: rad)
    rows = v.scorecard_values()
    assert all(r is False for _, r in seen)
    assert rows == pytest.approx({
        "fem.exact_amplitude_error_ironless": 0.3, "fem.exact_amplitude_error_iron": 0.4,
        "fem.exact_pointwise_error_ironless": 0.5, "fem.exact_pointwise_error_iron": 0.6,
        "fem.convergence_order_ironless": 3.0, "fem.convergence_order_iron": 1.0,
        "fem.radius_spread": 2.0,
        "fem.sixth_harmonic_arc_two_thirds": 200.0,
        "fem.fourth_harmonic_mu_r_present": 100 * 25 / 24,
        "fem.fourth_harmonic_mu_r_small": 100 * 25 / 24,
        "fem.fourth_harmonic_sunk": 100 * 47 / 46,
        "fem.nonlinear_mesh_error": 0.4, "fem.nonlinear_solve_seconds": 0.2,
        "fem.nonlinear_curve_seconds": 3.0})
    seen.clear()
    v.reproduce()
    assert sorted(seen) == sorted((n, True) for n in (
        "exact_comparison", "convergence", "harmonics", "nonlinear"))
