"""Export a spring geometry as a FEMM 4.2 Lua script, to check our torque curve with the tool
the paper used (Sec. 4.1).

The script draws the geometry (every circle of each ring as arcs, every magnet edge as a
radial segment across the ring's magnet band), labels each region (air, ``M-19 Steel``
from FEMM's library, or the magnet grade as a linear magnet with ``H_c = Br / (mu0 mu_r)``
and a radial magnetisation direction ``theta`` or ``theta+180``), sets ``A = 0`` on the
inner and outer circles, puts the rotor in group 1, and then turns the rotor through the
given angles, solving each and writing the torque on group 1 (weighted stress tensor,
``mo_blockintegral(22)``, N m for the axial ``depth``) to ``torque.txt``. Lengths in the
script are millimetres (``mi_probdef``), angles degrees, as FEMM expects.
"""

from __future__ import annotations

import numpy as np

from ..geometry import TWO_PI, Part, SpringGeometry
from ..materials import MU0, BHCurve, LinearMaterial


def _pt(r: float, a: float) -> str:
    return f"{1e3 * r * np.cos(a):.6f}, {1e3 * r * np.sin(a):.6f}"


def _ring_regions(part: Part, group: int,
                  lines: list[str]) -> list[tuple[float, float, str, str | None, int]]:
    """Draw one ring; return its region labels (r, angle, material, magdir or None)."""
    radii = list(part.breakpoints())
    mags = [m for m in part.magnets if not m.full_ring]
    band = (min((m.r_in for m in mags), default=part.r_in),
            max((m.r_out for m in mags), default=part.r_in))
    cuts = np.unique(np.round(np.mod([e for m in mags for e in m.edges()], TWO_PI), 12))
    for r in radii:
        inside_band = band[0] - 1e-12 <= r <= band[1] + 1e-12 and cuts.size >= 2
        angles = cuts if inside_band else np.array([0.0, np.pi])
        for a0, a1 in zip(angles, np.roll(angles, -1), strict=True):
            span = np.rad2deg(np.mod(a1 - a0, TWO_PI)) or 360.0
            lines.append(f"mi_addnode({_pt(r, a0)})")
            lines.append(f"mi_addarc({_pt(r, a0)}, {_pt(r, a1)}, {span:.9f}, 1)")
    for a in cuts:
        for r0, r1 in zip(radii[:-1], radii[1:], strict=True):
            if band[0] - 1e-12 <= r0 and r1 <= band[1] + 1e-12:
                lines.append(f"mi_addsegment({_pt(r0, a)}, {_pt(r1, a)})")
    regions = []
    for r0, r1 in zip(radii[:-1], radii[1:], strict=True):
        rm = 0.5 * (r0 + r1)
        in_band = band[0] - 1e-12 <= r0 and r1 <= band[1] + 1e-12 and cuts.size >= 2
        sectors = (zip(cuts, np.roll(cuts, -1), strict=True) if in_band else [(0.0, TWO_PI)])
        for a0, a1 in sectors:
            am = a0 + 0.5 * np.mod(a1 - a0, TWO_PI) if in_band else 0.25 * np.pi
            mat, magdir = "Air", None
            if part.iron is not None and part.iron_r_in < rm < part.iron_r_out:
                mat = "M-19 Steel" if isinstance(part.iron, BHCurve) else "Linear iron"
            for m in part.magnets:
                if m.r_in < rm < m.r_out and m.contains_angle(np.array([am]))[0]:
                    mat = m.material.name
                    magdir = "theta" if np.cos(m.direction) > 0 else "theta+180"
            regions.append((rm, am, mat, magdir, group))
    return regions


def femm_script(geometry: SpringGeometry, depth: float, angles: np.ndarray,
                mesh_size: float = 0.5e-3) -> str:
    """The FEMM Lua script (module docstring) for ``geometry`` at axial ``depth`` (m), rotor
    angles ``angles`` (rad, a non-empty increasing 1D array), mesh size ``mesh_size`` (m) in
    the regions."""
    angles = np.asarray(angles, dtype=float)
    for m in geometry.magnets():
        if m.pattern != "radial":
            raise ValueError("the FEMM export draws radial magnets only")
    mat = geometry.magnets()[0].material
    hc = mat.br / (MU0 * mat.mu_r)
    lines = ["-- FEMM 4.2 script written by ams.fem.design.femm_lua: a radial-flux magnetic spring",
             "newdocument(0)",
             f'mi_probdef(0, "millimeters", "planar", 1e-8, {1e3 * depth:.6f}, 30)',
             'mi_getmaterial("Air")', 'mi_getmaterial("M-19 Steel")',
             f'mi_addmaterial("{mat.name}", {mat.mu_r}, {mat.mu_r}, {hc:.3f}, 0, 0.667)',
             'mi_addboundprop("A0", 0, 0, 0, 0, 0, 0, 0, 0, 0)']
    for part in (geometry.rotor, geometry.stator):
        if isinstance(part.iron, LinearMaterial):
            lines.append(f'mi_addmaterial("Linear iron", {part.iron.mu_r}, {part.iron.mu_r})')
            break
    regions = _ring_regions(geometry.rotor, 1, lines) + _ring_regions(geometry.stator, 2, lines)
    g1, g2 = geometry.gap
    r = 0.5 * (g1 + g2)  # the circle between rotor air and stator air
    lines += [f"mi_addnode({_pt(r, 0.0)})", f"mi_addnode({_pt(r, np.pi)})",
              f"mi_addarc({_pt(r, 0.0)}, {_pt(r, np.pi)}, 180, 1)",
              f"mi_addarc({_pt(r, np.pi)}, {_pt(r, 0.0)}, 180, 1)"]
    regions.append((0.75 * g1 + 0.25 * g2, 0.1, "Air", None, 1))
    regions.append((0.25 * g1 + 0.75 * g2, 0.1, "Air", None, 2))
    for r, a, name, magdir, grp in regions:
        md = f'"{magdir}"' if magdir else "0"
        lines += [f"mi_addblocklabel({_pt(r, a)})", f"mi_selectlabel({_pt(r, a)})",
                  f'mi_setblockprop("{name}", 0, {1e3 * mesh_size:.4f}, "", {md}, {grp}, 0)',
                  "mi_clearselected()"]
    for r, grp in ((geometry.rotor.r_in, 1), (geometry.stator.r_out, 2)):
        for a in (0.5 * np.pi, 1.5 * np.pi):
            lines += [f"mi_selectarcsegment({_pt(r, a)})",
                      f'mi_setarcsegmentprop(1, "A0", 0, {grp})', "mi_clearselected()"]
    # groups of the rotor's drawing: select everything inside the gap's middle circle
    lines += ["mi_selectcircle(0, 0, %.6f, 4)" % (1e3 * 0.5 * (g1 + g2) - 1e-3),
              "mi_setgroup(1)", "mi_clearselected()",
              'mi_saveas("spring.fem")',
              'handle = openfile("torque.txt", "w")',
              "angles = {" + ", ".join(f"{np.rad2deg(a):.9f}" for a in angles) + "}",
              "done = 0",
              "for k = 1, getn(angles) do",
              "  mi_selectgroup(1)",
              "  mi_moverotate(0, 0, angles[k] - done)",
              "  mi_clearselected()",
              "  done = angles[k]",
              "  mi_analyze(1)",
              "  mi_loadsolution()",
              "  mo_groupselectblock(1)",
              "  torque = mo_blockintegral(22)",
              "  mo_clearblock()",
              '  write(handle, angles[k], " ", torque, "\\n")',
              "end",
              "closefile(handle)"]
    return "\n".join(lines) + "\n"


