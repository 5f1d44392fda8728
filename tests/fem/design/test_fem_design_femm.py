"""The FEMM Lua export: the script's text structure (FEMM itself is not installed here)."""

import re

import numpy as np
import pytest

from ams.fem.design import cost as dc
from ams.fem.design import space as dsp
from ams.fem.design.femm_lua import femm_script
from ams.fem.materials import MU0


@pytest.fixture(scope="module")
def design():
    w = dc.wanted_sine()
    space = dc.space_for(w)
    x = dc.random_start(space, 2)
    return space, dsp.to_geometry(space, x)


def test_script_draws_labels_and_sweeps(design):
    space, geom = design
    angles = dc.angles()
    text = femm_script(geom, 0.0123, angles)
    assert text.startswith("-- FEMM 4.2 script")
    assert 'mi_probdef(0, "millimeters", "planar", 1e-8, 12.300000, 30)' in text
    assert 'mi_getmaterial("M-19 Steel")' in text
    mag = geom.magnets()[0].material
    hc = float(re.search(r'mi_addmaterial\("NdFeB 42H", [\d.]+, [\d.]+, ([\d.]+)', text)[1])
    assert hc == pytest.approx(mag.br / (MU0 * mag.mu_r), rel=1e-6)
    # one block label per region; every magnet is labelled once, with its radial direction
    labels = text.count("mi_addblocklabel(")
    assert labels == text.count("mi_setblockprop(") == text.count("mi_selectlabel(")
    mags = re.findall(r'mi_setblockprop\("NdFeB 42H", 0, [\d.]+, "", "(theta(?:\+180)?)"', text)
    assert len(mags) >= len(geom.magnets())
    outward = sum(np.cos(m.direction) > 0 for m in geom.magnets())
    assert mags.count("theta") >= outward and mags.count("theta+180") >= len(
        geom.magnets()) - outward
    # magnet edges are radial segments; A = 0 on the two boundary circles
    assert text.count("mi_addsegment(") >= 2 * len(geom.magnets())
    assert text.count('mi_setarcsegmentprop(1, "A0"') == 4
    # the sweep: all angles, each solved and integrated, the loop closed
    sweep = re.search(r"angles = \{([^}]*)\}", text)[1].split(",")
    np.testing.assert_allclose([float(a) for a in sweep], np.rad2deg(angles), atol=1e-8)
    for call in ("mi_moverotate(0, 0, angles[k] - done)", "mi_analyze(1)",
                 "mo_blockintegral(22)", "closefile(handle)"):
        assert call in text
    assert len(re.findall(r"^\s*for .* do$", text, re.M)) == len(
        re.findall(r"^\s*end$", text, re.M)) == 1
