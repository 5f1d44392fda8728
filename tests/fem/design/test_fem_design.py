"""Component design on the FE solver (Sec. 4.1, Table 4, Eq. 10-12): parameter map,
infeasible vectors, Eq. 12 length, self-match, and a small design run end to end."""

import numpy as np
import pytest

from ams.fem.design import cost as dc
from ams.fem.design import search as dsr
from ams.fem.design import space as dsp
from ams.fem.geometry import TWO_PI
from ams.fem.materials import linear_iron
from ams.fem.mesh import MeshSpec, build_mesh
from ams.fem.solver import prepare
from ams.fem.torque import torque_curve

#: A coarse mesh and 12 angles (30-degree steps): seconds for a whole design run.
COARSE = MeshSpec(n_theta=72, h_r=2e-3, grading=0.5, n_gap=3)
N_ANGLES = 12


def small_space(wanted, **kw):
    return dc.space_for(wanted, min_gap=1.5 * TWO_PI / COARSE.n_theta,
                        iron=linear_iron(1000.0), **kw)


@pytest.fixture(scope="module")
def wanted():
    return dc.wanted_sine(10.0, 2, N_ANGLES)


def test_features_and_eq11_magnet_count(wanted):
    att, rep = dc.features(wanted)
    np.testing.assert_allclose(np.sort(att), [np.pi / 2, 3 * np.pi / 2], atol=1e-2)
    np.testing.assert_allclose(np.sort(rep), [0.0, np.pi], atol=1e-2)
    space = small_space(wanted)
    assert space.n_magnets == 4 and space.size == 32  # N_s = N_r = N_A + N_R
    assert len(space.table()) == 9 and space.table()[0]["lower"] == 4


@pytest.mark.parametrize("start", ["smart", "symmetric", "random"])
def test_parameter_map_round_trips(wanted, start):
    space = small_space(wanted)
    x = {"smart": dc.smart_start(space, wanted), "symmetric": dc.symmetric_start(space),
         "random": dc.random_start(space, 3)}[start]
    geom = dsp.to_geometry(space, x)
    np.testing.assert_allclose(dsp.from_geometry(space, geom), x, atol=1e-12)
    # the magnets sit on their back irons and inside their rings
    for m in geom.rotor.magnets:
        assert m.r_in == space.limits.rotor_iron_r and m.r_out <= geom.rotor.r_out
    for m in geom.stator.magnets:
        assert m.r_out == space.limits.stator_iron_r and m.r_in >= geom.stator.r_in


def test_infeasible_vectors_are_rejected_with_a_reason(wanted):
    space = small_space(wanted)
    x = dc.symmetric_start(space)
    cases = []
    bad = x.copy()
    bad[2] = 9e-3  # rotor.thickness[0] beyond the geometry limits' 6 mm
    cases.append((bad, r"rotor.thickness\[0\] = 0.009 outside"))
    bad = x.copy()
    bad[1::4] = 0.95
    bad[3] = 0.25  # rotor magnet 0 shifted into magnet 1
    cases.append((bad, "rotor magnets 0 and 1 are .* deg apart"))
    bad = x.copy()
    bad[0] = 0.5
    cases.append((bad, "must be an integer"))
    bad = x.copy()
    bad[5] = np.nan
    cases.append((bad, "not finite"))
    cases.append((x[:-1], "must have 32 entries"))
    for v, reason in cases:
        with pytest.raises(dsp.InfeasibleDesign, match=reason):
            dsp.to_geometry(space, v)
        ev = dc.evaluate(space, wanted, v, COARSE)  # never raises, never meshes
        assert ev.mismatch == np.inf and np.isnan(ev.match) and ev.reason and ev.seconds < 0.1


def test_eq12_length_matches_the_energies(wanted):
    # E of A sin(n theta) is 2 A / n
    assert dc.energy_content(dc.wanted_sine(7.0, 3, 36)) == pytest.approx(14.0 / 3, rel=1e-9)
    space = small_space(wanted)
    ev = dc.evaluate(space, wanted, dc.smart_start(space, wanted), COARSE)
    t = np.asarray(ev.torque)
    assert ev.length == pytest.approx(dc.energy_content(wanted) / dc.energy_content(t))
    assert dc.energy_content(ev.length * t) == pytest.approx(dc.energy_content(wanted))
    # 2D torque per metre times l: a 10 N m unit a few cm long
    assert 0.003 < ev.length < 0.1


def test_profile_of_a_geometrys_own_torque_matches_it_100_percent(wanted):
    space = small_space(wanted)
    x = dc.random_start(space, 5)
    model = prepare(build_mesh(dsp.to_geometry(space, x), COARSE))
    own = 0.037 * torque_curve(model, dc.angles(N_ANGLES), tol=1e-10).torque
    ev = dc.evaluate(space, own, x, COARSE, tol=1e-10)
    assert ev.match == pytest.approx(100.0, abs=1e-6)
    assert ev.length == pytest.approx(0.037, rel=1e-8)
    assert dc.torque_match(own, -own) == 0.0  # opposite torque: no match at all


def test_smart_start_has_the_profiles_sign_and_beats_the_symmetric_one(wanted):
    space = small_space(wanted)
    smart = dc.evaluate(space, wanted, dc.smart_start(space, wanted), COARSE)
    sym = dc.evaluate(space, wanted, dc.symmetric_start(space), COARSE)
    # stable equilibria of the smart start where the profile's attractors are
    assert smart.match > 80.0
    assert sym.match < smart.match
    t = np.asarray(smart.torque)
    assert np.sign(t[1]) == np.sign(wanted[1]) and np.sign(t[4]) == np.sign(wanted[4])


def test_small_design_problem_end_to_end(wanted, tmp_path, monkeypatch):
    monkeypatch.setattr(dsr, "LOG_DIR", tmp_path)
    space = small_space(wanted)
    x0 = dc.symmetric_start(space)
    r = dsr.run_nomad(space, wanted, x0, max_evals=25, max_seconds=900, n_jobs=1,
                      spec=COARSE)
    start = dc.evaluate(space, wanted, x0, COARSE)
    assert 1 <= r.n_evals <= 26 and r.history.size == r.n_evals
    assert np.all(np.diff(r.costs) <= 0) and r.costs.size == r.n_evals  # never worsens
    assert r.best.cost < start.cost  # NOMAD flips polarities to find the sign
    again = dc.evaluate(space, wanted, np.asarray(r.best.x), COARSE)
    assert again.match == pytest.approx(r.best.match, abs=1e-9)
    # the evaluation log resumes: the same run again solves nothing new
    r2 = dsr.run_nomad(space, wanted, x0, max_evals=25, max_seconds=900, n_jobs=1,
                       spec=COARSE)
    assert r2.n_evals == 0 and r2.n_cached > 0 and r2.best.match == r.best.match
    s = dsr.run_scipy(space, wanted, dc.smart_start(space, wanted), max_evals=6, spec=COARSE,
                      log=False)
    assert s.n_evals == 6 and s.best.cost <= dc.evaluate(
        space, wanted, dc.smart_start(space, wanted), COARSE).cost


def test_magnet_budget_is_eq6_and_the_penalty_charges_only_the_excess(wanted):
    # Eq. 6 with E_magnet = A/n for 10 sin(2 theta): 5 J / (0.6 * 668 kJ/m^3)
    assert dc.magnet_budget(dc.wanted_sine(10.0, 2)) == pytest.approx(5.0 / (0.6 * 668e3),
                                                                       rel=1e-3)
    assert dc.design_cost(0.05, 0.5e-5, 1e-5) == pytest.approx(0.05)  # within the budget
    assert dc.design_cost(0.05, 1.2e-5, 1e-5) == pytest.approx(0.25)  # 20 % over
    space = small_space(wanted)
    x = dc.smart_start(space, wanted)
    ev = dc.evaluate(space, wanted, x, COARSE)
    geom = dsp.to_geometry(space, x)
    assert ev.volume == pytest.approx(ev.length * dsp.magnet_area(geom), rel=1e-12)
    free = dc.evaluate(space, wanted, x, COARSE, budget=np.inf)
    assert free.cost == pytest.approx(free.mismatch) and free.match == ev.match
    tight = dc.evaluate(space, wanted, x, COARSE, budget=0.5 * ev.volume)
    assert tight.cost == pytest.approx(tight.mismatch + 1.0)


def test_the_problems_budget_reaches_the_search_and_its_log(wanted, tmp_path, monkeypatch):
    monkeypatch.setattr(dsr, "LOG_DIR", tmp_path)
    space = small_space(wanted)
    x0 = dc.smart_start(space, wanted)
    tight = 0.5 * dc.evaluate(space, wanted, x0, COARSE).volume
    r = {b: dsr.run_nomad(space, wanted, x0, max_evals=3, n_jobs=1, spec=COARSE, budget=b)
         for b in (np.inf, tight)}
    # no budget: the cost is the mismatch alone; half the start's volume: one more
    assert r[np.inf].costs[0] == pytest.approx(r[np.inf].history[0])
    assert r[tight].costs[0] == pytest.approx(r[tight].history[0] + 1.0)
    assert len(list(tmp_path.glob("*.jsonl"))) == 2  # one log per budget
    with pytest.raises(ValueError, match="budget"):
        dc.DesignProblem(space, wanted, COARSE, budget=-1.0)


def test_plateau_is_the_best_matchs_move_over_the_last_quarter():
    from ams.results import component_design as cd

    run = cd.ComponentDesignRun(
        "NOMAD", "smart", np.zeros(1), 95.0, 0.01, np.zeros(1), np.zeros(1), np.zeros(1),
        np.array([80.0, 90.0, 94.0, 94.5, 95.3, 95.0, 95.0, 95.2]), 8, 0, 1.0, 1.0, 0,
        80.0, "", 1.0, 1.0)
    assert cd.plateau(run) == pytest.approx(0.2)  # from evaluation 6 to 8
    assert cd.plateau(run, 0.5) == pytest.approx(95.3 - 94.5)  # a fall counts too
