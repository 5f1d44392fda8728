"""Solver fixes for the design loop: monotone B-H interpolation of any monotone table, the
traceable M-19 table, strict CSV parsing and finite magnet angles."""

import numpy as np
import pytest

from ams.fem.geometry import Magnet, Part
from ams.fem.materials import MATERIALS, MU0, BHCurve, load_bh_curve, reluctivity

#: A FEMM-like table with a steep knee and few points (H in multiples of 1 Oe = 79.6 A/m).
STEEP_B = (0.0, 0.65, 0.99, 1.2, 1.33, 1.43, 1.5, 1.57, 1.65, 1.74, 1.85, 1.98)
STEEP_H = (0.0, 79.6, 159.0, 318.0, 477.0, 637.0, 795.0, 1591.0, 3183.0, 6366.0, 15915.0,
           31831.0)


@pytest.mark.parametrize("curve", [
    BHCurve("steep knee", STEEP_B, STEEP_H),
    load_bh_curve(MATERIALS / "m19_metals_handbook_bh.csv", "M-19 (Metals Handbook)"),
    load_bh_curve(),
], ids=["steep", "metals-handbook", "m19-steel"])
def test_any_monotone_table_gives_a_monotone_curve_through_its_points(curve):
    rel = reluctivity(curve)  # the old nu(B^2) interpolation refused the steep table
    b = np.asarray(curve.b)
    np.testing.assert_allclose(rel.h_of_b(b[1:]), curve.h[1:], rtol=1e-12)
    bb = np.linspace(1e-5, 1.5 * b[-1], 30001)
    h = rel.h_of_b(bb)
    assert np.all(np.diff(h) > 0)
    assert np.all(np.diff(bb) / np.diff(h) >= MU0 * (1 - 1e-9))
    # Newton's tangent: d nu/d b2 is the derivative of nu(b2) (central differences)
    b2 = np.array([0.01, 0.3, 0.9, 1.7, 2.5, 3.5, 5.0]) * b[-1] ** 2 / 4
    step = 1e-6 * b2
    fd = (rel(b2 + step)[0] - rel(b2 - step)[0]) / (2 * step)
    np.testing.assert_allclose(rel(b2)[1], fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(fd)))
    # energy density is int H dB
    w_trap = np.concatenate([[0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * np.diff(bb))])
    w = rel.energy_density(bb * bb) - rel.energy_density(bb[:1] ** 2)
    np.testing.assert_allclose(w[::3000], w_trap[::3000], rtol=1e-5, atol=1e-3)


def test_m19_table_is_femm_m19_steel_cited_exactly():
    curve = load_bh_curve()
    assert len(curve.b) == 47 and curve.b[-1] == 2.3
    assert "cenit/FEMM" in curve.source and "bin/matlib.dat" in curve.source
    assert "65aa5d529e4f541cb9bb316301499006f615cb9f" in curve.source
    # FEMM's 'M-19 Steel' at 1.5 T (the library's digits)
    assert curve.h[curve.b.index(1.5)] == 1108.325569


def test_unparseable_csv_row_raises(tmp_path):
    good = "# x\nB_T,H_A_per_m\n0,0\n1.0,100\n1.5,1000\n"
    p = tmp_path / "ok.csv"
    p.write_text(good)
    assert load_bh_curve(p).b == (0.0, 1.0, 1.5)
    for bad, what in [(good + "2.0;5000\n", "line 6"), (good + "2.0,abc\n", "line 6"),
                      (good + "2.0,5000,7\n", "exactly two"), (good + "nan,5000\n", "finite"),
                      ("0,0\nB,H\n1,100\n", "line 2")]:
        p.write_text(bad)
        with pytest.raises(ValueError, match=what):
            load_bh_curve(p)


@pytest.mark.parametrize("field", ["center", "arc", "direction", "twist", "r_out"])
def test_magnet_angles_and_radii_must_be_finite(field):
    kw = {"center": 0.0, "arc": 1.0, "r_in": 0.02, "r_out": 0.03, "direction": 0.0,
          "twist": 0.0}
    kw[field] = float("nan")
    with pytest.raises(ValueError, match=f"magnet {field} must be a finite"):
        Magnet(**kw)
    with pytest.raises(ValueError, match="ring r_out must be finite"):
        Part(0.01, float("inf"))
