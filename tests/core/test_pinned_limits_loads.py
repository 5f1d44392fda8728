"""Plausibility limits, the periodic table load's Fourier series, the figures of merit of
Eq. 9 and the Table 1 loader, on inputs whose answers are known by hand."""

import dataclasses
import warnings

import numpy as np
import pytest

from ams.core import limits, loads, metrics, params


def _sampling(*args, **kwargs):
    limits.check_sampling(*args, **kwargs)


def test_sampling_bounds_and_the_warning_points_at_the_caller():
    assert limits.samples_per_period(600.0, 0.01, 1) == pytest.approx(10.0)
    assert limits.samples_per_period(600.0, 0.01, 2) == pytest.approx(5.0)
    assert (limits.NYQUIST, limits.SAMPLES_PER_PERIOD) == (2, 10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        limits.check_sampling(600.0, 0.01, [("spring order", 1)])  # exactly 10: no warning
        limits.check_sampling(600.0, 0.01, [("order", 5)], margin=False)  # exactly 2: accepted
        limits.check_sampling(600.0, 1.0, [])
    with pytest.raises(ValueError, match=r"1.67 per period of the order 6: below the Nyquist"):
        limits.check_sampling(600.0, 0.01, [("spring order", 1), ("order", 6)])
    with pytest.warns(RuntimeWarning, match="5 per period of the spring order 2") as rec:
        _sampling(600.0, 0.01, [("spring order", 2)])
    assert rec[0].filename == __file__  # stacklevel: the caller of the caller


def test_fit_residual_share_names_the_worst_row():
    y = np.array([0.0, 1.0, 0.0, 1.0])
    limits.check_fit("T", y, y + 0.0625, 1)  # 6 % of the range: accepted
    limits.check_fit("T", np.full(4, 3.0), np.zeros(4), 1)  # a constant column: nothing to fit
    with pytest.raises(ValueError, match=r"misses row 2 \(angle 3.142 rad, value 0\) by 50 %"):
        limits.check_fit("T", y, y + np.array([0.0, 0.1, 0.5, -0.2]), 1)
    with pytest.raises(ValueError, match="misses row 1"):
        limits.check_fit("T", y, y - np.array([0.0, 0.2, 0.0, 0.0]), 1)


def test_polarisation_is_b_minus_mu0_h():
    mu0 = 4e-7 * np.pi
    h = np.array([0.0, 1e6])
    limits.check_polarisation("c", mu0 * h + np.array([0.0, 2.5]), h, mu0)  # J = 2.5 T: ok
    with pytest.raises(ValueError, match=r"point 1 .* polarisation B - mu0 H = 2.6 T"):
        limits.check_polarisation("c", mu0 * h + np.array([0.0, 2.6]), h, mu0)


def test_counts_per_sample_and_the_encoder_bound():
    assert limits.counts_per_sample(-2 * np.pi, 1000, 100.0) == pytest.approx(10.0)
    limits.check_encoder(1, 1.0, 2 * np.pi)  # exactly one count per sample: accepted
    with pytest.raises(ValueError, match=r"gives 0.5 counts .* use cpr >= 200 \(the paper"):
        limits.check_encoder(100, 100.0, np.pi)
    limits.check_count("starts", limits.MAX_STARTS, limits.MAX_STARTS, "why")
    with pytest.raises(ValueError, match="starts = 1001 is above the bound 1000"):
        limits.check_count("starts", 1001, limits.MAX_STARTS, "why")
    assert limits.MAX_TABLE_ROWS == 100_000


def _table(n: int, harmonics: int = 2) -> loads.TableLoad:
    theta = loads.grid(n)
    return loads.TableLoad(inertia=tuple(1.0 + 0.5 * np.cos(theta) + 0.2 * np.sin(2 * theta)),
                           torque=tuple(-3.0 * np.sin(theta) + np.cos(2 * theta)),
                           damping=tuple(0.1 + 0.0 * theta), harmonics=harmonics)


def test_the_table_series_is_exact_for_a_trigonometric_load():
    assert loads.grid(4).tolist() == pytest.approx([0.0, np.pi / 2, np.pi, 1.5 * np.pi])
    assert loads.MIN_SAMPLES == 16
    table = _table(16)
    a0, a, b = loads.fourier_coefficients(table.inertia, 2)
    assert a0 == pytest.approx(1.0) and a == pytest.approx([0.5, 0.0], abs=1e-12)
    assert b == pytest.approx([0.0, 0.2], abs=1e-12)
    theta = np.array([0.3, 1.7, 4.0])
    terms = loads.evaluate(table, theta)
    assert terms.inertia == pytest.approx(1.0 + 0.5 * np.cos(theta) + 0.2 * np.sin(2 * theta))
    assert terms.slope == pytest.approx(-0.5 * np.sin(theta) + 0.4 * np.cos(2 * theta))
    assert terms.torque == pytest.approx(-3.0 * np.sin(theta) + np.cos(2 * theta))
    assert terms.damping == pytest.approx(np.full(3, 0.1))
    third = loads.evaluate(_table(32, 3), theta)  # a third harmonic of zero adds nothing
    assert third.slope == pytest.approx(terms.slope)
    assert _table(16).samples == 16
    with pytest.raises(ValueError, match="need at least 16"):
        _table(15)


def test_coulomb_friction():
    assert loads.coulomb_torque(np.array([1.0, -2.0]), None).tolist() == [0.0, 0.0]
    c = loads.Coulomb(torque=2.0, speed=0.5)
    assert loads.coulomb_torque(np.array([0.5, -1.0]), c) == pytest.approx(
        [-2.0 * np.tanh(1.0), 2.0 * np.tanh(2.0)])


def test_rms_peak_energy_reduction_increase():
    t = np.array([3.0, -4.0])
    assert metrics.rms(t) == pytest.approx(np.sqrt(12.5))
    assert metrics.peak(t) == 4.0
    e = metrics.energy(t, np.array([1.0, 3.0, 5.0]), 0.5, resistance=2.0, torque_constant=0.5,
                       omega_samples="mean")
    assert e.mechanical == pytest.approx(0.5 * (3 * 2 - 4 * 4))
    assert e.electrical == pytest.approx(0.5 * 2.0 / 0.25 * 25.0)
    assert e.total == pytest.approx(e.mechanical + e.electrical)
    left = metrics.energy(t, np.array([1.0, 3.0]), 0.5, 0.0, 1.0)  # N samples of omega
    assert left.mechanical == pytest.approx(0.5 * (3 * 1 - 4 * 3))
    with pytest.raises(ValueError, match="must have N \\+ 1 samples"):
        metrics.energy(t, np.array([1.0, 3.0]), 0.5, 0.0, 1.0, omega_samples="mean")
    assert metrics.reduction(4.0, 3.0) == pytest.approx(25.0)
    assert metrics.increase(4.0, 5.0) == pytest.approx(25.0)
    for f in (metrics.reduction, metrics.increase):
        with pytest.raises(ValueError, match="before = 0"):
            f(0, 1.0)
    assert metrics.increase(-4.0, -5.0) == pytest.approx(25.0)


def test_table1_sections_and_their_rules(tmp_path):
    setup = params.default_setup()
    assert params.SETUP_TOML == params.DATA / "params" / "setup.toml"
    assert setup.linkage.crank_damping >= 0 and setup.table is None and setup.coulomb is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        setup.table = None  # type: ignore[misc]
    zero = dataclasses.replace(setup.linkage, crank_damping=0.0)
    assert zero.crank_damping == 0.0
    with pytest.raises(ValueError, match="linkage.crank_inertia must be positive"):
        dataclasses.replace(setup.linkage, crank_inertia=0.0)
    with pytest.raises(ValueError, match="magnet.utilisation must be at most 1"):
        dataclasses.replace(setup.magnet, utilisation=1.5)
    with pytest.raises(ValueError, match="linkage cannot assemble"):
        params.Linkage(1.0, 2.0, 6.0, 3.0, 1e-3, 0.0)  # longest = sum of the others: flat
    # Grashof: s + l < p + q, strictly; equality folds flat
    with pytest.raises(ValueError, match="not a Grashof linkage"):
        params.Linkage(1.0, 2.0, 2.0, 1.0, 1e-3, 0.0)  # s + l = 3 = p + q
    link = params.Linkage(1.0, 2.5, 3.0, 2.4, 1e-3, 0.0)  # s + l = 4 < p + q = 4.9
    assert link.crank_length == 1.0
    with pytest.raises(ValueError, match="crank is not the shortest"):
        params.Linkage(2.4, 2.5, 3.0, 1.0, 1e-3, 0.0)
    with pytest.raises(TypeError, match="setup.coulomb must be None or a Coulomb"):
        dataclasses.replace(setup, coulomb=1.0)
    assert dataclasses.replace(setup, coulomb=loads.Coulomb(0.0, 1.0)).coulomb.torque == 0.0
    text = params.SETUP_TOML.read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace("crank_damping =", "crank_damping = 0.0 #", 1))
    assert params.load_setup(path).linkage.crank_damping == 0.0
    path.write_text(text.replace("crank_damping =", "surplus = 1.0\ncrank_damping =", 1))
    with pytest.raises(ValueError, match=r"missing keys \[\], unknown keys \['surplus'\]"):
        params.load_setup(path)
    assert params.setup_or_default(None) is setup and params.setup_or_default(setup) is setup
