"""The FEMM export's regions against the geometry (FEMM itself is not installed): every
block label of the script is read back (mm -> m), lies strictly inside one region
(away from every drawn circle and magnet edge), and carries that region's material and
magnetisation as the geometry says at that point; every magnet is labelled, each
ring's magnet edges are drawn across its magnet band, the gap's two air labels and the
rotor's selection circle sit inside the gap."""

from __future__ import annotations

import re

import numpy as np
import pytest

from ams.fem.design import space as dsp
from ams.fem.design.femm_lua import femm_script
from ams.fem.geometry import TWO_PI
from ams.fem.materials import BHCurve

NUM = r"(-?[\d.]+)"


@pytest.fixture(scope="module", params=[0.0, 0.5e-3])
def geometry(request):
    space = dsp.DesignSpace(n_magnets=4, base=0.1, limits=dsp.GeometryLimits(sink=request.param))
    x = dsp.make_vector(space, [[1, 0, 1, 1], [0, 1, 1, 0]], [[0.5, 0.7, 0.6, 0.8],
                                                              [0.9, 0.4, 0.5, 0.6]],
                        [[2e-3, 3e-3, 4e-3, 2.5e-3], [3e-3, 2e-3, 5e-3, 4e-3]],
                        [[0.0, 0.1, -0.1, 0.05], [0.2, 0.0, -0.2, 0.1]])
    assert space.infeasibility(x) == ""
    return dsp.to_geometry(space, x)


def _expected(geom, r: float, a: float) -> tuple[str, str | None]:
    for m in geom.magnets():
        if m.r_in < r < m.r_out and m.contains_angle(np.array([a]))[0]:
            return m.material.name, ("theta" if np.cos(m.direction) > 0 else "theta+180")
    for part in (geom.rotor, geom.stator):
        if part.iron is not None and part.iron_r_in < r < part.iron_r_out:
            return ("M-19 Steel" if isinstance(part.iron, BHCurve) else "Linear iron"), None
    return "Air", None


def test_every_label_is_its_regions(geometry) -> None:
    text = femm_script(geometry, 0.01, np.array([0.0, 0.1]))
    labels = re.findall(rf"mi_addblocklabel\({NUM}, {NUM}\)\nmi_selectlabel\([^)]*\)\n"
                        rf'mi_setblockprop\("([^"]+)", 0, [\d.]+, "", ("[^"]+"|0), (\d), 0\)',
                        text)
    assert len(labels) == text.count("mi_addblocklabel(")
    segs = re.findall(rf"mi_addsegment\({NUM}, {NUM}, {NUM}, {NUM}\)", text)
    radii = np.concatenate([geometry.rotor.breakpoints(), geometry.stator.breakpoints()])
    edges = np.mod([e for m in geometry.magnets() for e in m.edges()], TWO_PI)
    g1, g2 = geometry.gap
    seen = set()
    for x, y, name, magdir, group in labels:
        x, y = 1e-3 * float(x), 1e-3 * float(y)
        r, a = np.hypot(x, y), np.mod(np.arctan2(y, x), TWO_PI)
        assert np.min(np.abs(radii - r)) > 1e-5, (r, name)  # not on a drawn circle
        ring = 1 if r < 0.5 * (g1 + g2) else 2
        assert int(group) == ring
        want, direction = _expected(geometry, r, a)
        assert name == want, (r, a, name, want)
        if direction is None:
            assert magdir == "0"
        else:
            assert magdir == f'"{direction}"'
            d = np.abs(np.mod(edges - a + np.pi, TWO_PI) - np.pi)
            assert np.min(d) > 1e-3  # inside the magnet's sector, off its edges
            seen.add(next(i for i, m in enumerate(geometry.magnets())
                          if m.r_in < r < m.r_out and m.contains_angle(np.array([a]))[0]))
    assert seen == set(range(len(geometry.magnets())))
    # a layer outside its ring's magnet band is one region (its circles are not cut): one label
    bands = [(min(m.r_in for m in p.magnets), max(m.r_out for m in p.magnets))
             for p in (geometry.rotor, geometry.stator)]
    rs = np.array([1e-3 * np.hypot(float(x), float(y)) for x, y, *_ in labels])
    for r in rs:
        if not any(lo < r < hi for lo, hi in bands):
            assert np.sum(np.abs(rs - r) < 1e-8) == 1, r
    # a layer inside a band: one label in each sector between consecutive magnet edges
    for part, (lo, hi) in zip((geometry.rotor, geometry.stator), bands, strict=True):
        cuts = np.unique(np.round(np.mod([e for m in part.magnets for e in m.edges()],
                                          TWO_PI), 12))
        for r in np.unique(np.round(rs[(rs > lo) & (rs < hi)], 8)):
            at = [np.mod(np.arctan2(float(y), float(x)), TWO_PI) for x, y, *_ in labels
                  if abs(1e-3 * np.hypot(float(x), float(y)) - r) < 1e-8]
            sector = np.searchsorted(cuts, at) % cuts.size
            assert len(at) == cuts.size and len(set(sector)) == cuts.size, r
    # radial segments only across a band (a segment elsewhere splits a labelled region)
    for s in segs:
        r0, r1 = (1e-3 * np.hypot(float(s[i]), float(s[i + 1])) for i in (0, 2))
        assert any(lo - 5e-9 <= r0 and r1 <= hi + 5e-9 for lo, hi in bands), (r0, r1)
    # A = 0 on both halves of the rotor's inner and the stator's outer circle
    picks = re.findall(rf"mi_selectarcsegment\({NUM}, {NUM}\)", text)
    for r in (geometry.rotor.r_in, geometry.stator.r_out):
        at = [np.mod(np.arctan2(float(y), float(x)), TWO_PI) for x, y in picks
              if abs(1e-3 * np.hypot(float(x), float(y)) - r) < 1e-8]
        assert len(at) == 2 and sum(0.01 < a < np.pi - 0.01 for a in at) == 1
        assert sum(np.pi + 0.01 < a < TWO_PI - 0.01 for a in at) == 1
    gap_air = [float(np.hypot(float(x), float(y))) * 1e-3 for x, y, n, _, _ in labels
               if g1 < 1e-3 * np.hypot(float(x), float(y)) < g2]
    assert len(gap_air) == 2
    assert min(gap_air) < 0.5 * (g1 + g2) < max(gap_air)
    circle = float(re.search(r"mi_selectcircle\(0, 0, ([\d.]+), 4\)", text)[1]) * 1e-3
    assert g1 < circle < 0.5 * (g1 + g2)
    # each magnet's two edges are radial segments across its ring's magnet band
    for m in geometry.magnets():
        for e in m.edges():
            hits = [s for s in segs
                    if abs(np.mod(np.arctan2(float(s[1]), float(s[0])) - e + np.pi, TWO_PI)
                           - np.pi) < 1e-6]
            inner = min(1e-3 * np.hypot(float(s[0]), float(s[1])) for s in hits)
            outer = max(1e-3 * np.hypot(float(s[2]), float(s[3])) for s in hits)
            assert inner <= m.r_in + 5e-9 and outer >= m.r_out - 5e-9
    # the circles bounding each magnet are cut at its edges: a node at each corner
    nodes = np.array([(1e-3 * float(x), 1e-3 * float(y))
                      for x, y in re.findall(rf"mi_addnode\({NUM}, {NUM}\)", text)])
    for m in geometry.magnets():
        for r in (m.r_in, m.r_out):
            for e in m.edges():
                corner = np.array([r * np.cos(e), r * np.sin(e)])
                assert np.min(np.hypot(*(nodes - corner).T)) < 2e-9
