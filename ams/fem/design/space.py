"""The design space of the spring's component design (paper Sec. 4.1, Table 4, Eq. 11).

A design vector ``x`` holds, for every magnet of the rotor ring and then of the stator ring
(``N_r = N_s = N_A + N_R`` magnets each, Eq. 11, from the attractors and repellers of the
wanted torque profile), four entries:

* ``polarity`` (integer 0 or 1): magnetised radially outward (0) or inward (1);
* ``coverage`` (-): the magnet's arc as a fraction of the pole pitch ``2 pi / N``;
* ``thickness`` (m): radial size; rotor magnets sit on the rotor back iron (from
  ``GeometryLimits.rotor_iron_r`` outward), stator magnets under the stator back iron
  (inward from ``GeometryLimits.stator_iron_r``);
* ``shift`` (-): the centre angle's offset from its nominal place ``base + i 2 pi / N``,
  as a fraction of the pitch.

The geometry limits (radii, air gap, back irons) are fixed (:class:`GeometryLimits`); the
axial length is not a design variable (Eq. 12, :mod:`ams.fem.design.cost`).
:meth:`.infeasibility` says why a vector is not a design of the space (a bound,
its length, a non-integer polarity); :func:`to_geometry` maps a vector to an
:class:`~ams.fem.geometry.SpringGeometry` or raises :class:`InfeasibleDesign` with the
reason (also overlapping magnets, magnets closer than the mesh can resolve), before
anything is meshed; :func:`from_geometry` is its inverse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.checks import check_instance, check_integer, check_number, check_vector
from ..geometry import TWO_PI, Magnet, Part, SpringGeometry
from ..materials import BHCurve, LinearMaterial, Material, load_bh_curve

FIELDS = ("polarity", "coverage", "thickness", "shift")
UNITS = {"polarity": "- (0 out, 1 in)", "coverage": "- (of the pitch)", "thickness": "m",
         "shift": "- (of the pitch)"}
KINDS = {"polarity": "I", "coverage": "R", "thickness": "R", "shift": "R"}


class InfeasibleDesign(ValueError):
    """A design vector that does not describe a buildable geometry; ``reason`` says why."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class GeometryLimits:
    """Fixed radii (m) of the spring unit, those of the verification spring
    (:func:`.reference_spring`): rotor ring ``rotor_r_in..rotor_r_out`` with
    its back iron up to ``rotor_iron_r``; stator ring ``stator_r_in..stator_r_out`` with its
    back iron from ``stator_iron_r``. The mechanical air gap is ``rotor_r_out..stator_r_in``.
    ``sink`` (m) raises the iron between the magnets by that depth (magnets sunk into the
    back iron, Sec. 4.2)."""

    rotor_r_in: float = 0.010
    rotor_iron_r: float = 0.024
    rotor_r_out: float = 0.030
    stator_r_in: float = 0.031
    stator_iron_r: float = 0.037
    stator_r_out: float = 0.050
    sink: float = 0.0

    def __post_init__(self) -> None:
        for name in ("rotor_r_in", "rotor_iron_r", "rotor_r_out", "stator_r_in", "stator_iron_r",
                     "stator_r_out"):
            check_number(f"{name} (m)", getattr(self, name))
        check_number("sink (m)", self.sink, allow_zero=True)
        r = (self.rotor_r_in, self.rotor_iron_r, self.rotor_r_out, self.stator_r_in,
             self.stator_iron_r, self.stator_r_out)
        if not all(a < b for a, b in zip(r[:-1], r[1:], strict=True)):
            raise ValueError(f"geometry limits' radii must increase, rotor_r_in < rotor_iron_r "
                             f"< rotor_r_out < stator_r_in < stator_iron_r < stator_r_out (m), "
                             f"got {r}")

    @property
    def max_thickness(self) -> float:
        """Largest magnet thickness (m) both rings allow."""
        return min(self.rotor_r_out - self.rotor_iron_r, self.stator_iron_r - self.stator_r_in)


@dataclass(frozen=True)
class DesignSpace:
    """Table 4: ``n_magnets`` magnets per ring (Eq. 11), nominal centres at
    ``base + i 2 pi / n_magnets`` (rad), bounds per field, ``min_gap`` (rad) the smallest
    angular distance between neighbouring magnets (1.5 cells of the design mesh), and the
    back iron (``iron``: a B-H curve or a linear material; default FEMM's M-19) inside the
    fixed radii ``limits``."""

    n_magnets: int
    base: float = 0.0
    limits: GeometryLimits = GeometryLimits()
    coverage: tuple[float, float] = (0.3, 0.95)
    thickness: tuple[float, float] = (1.0e-3, 6.0e-3)
    shift: tuple[float, float] = (-0.25, 0.25)
    min_gap: float = 1.5 * TWO_PI / 144
    iron: Material | None = None

    def __post_init__(self) -> None:
        check_integer("n_magnets", self.n_magnets, low=2, high=1000)
        check_number("base (rad)", self.base, positive=False)
        check_instance("limits", self.limits, GeometryLimits)
        for name in ("coverage", "thickness", "shift"):
            lo, hi = check_vector(f"{name} (bounds)", getattr(self, name), size=2)
            if not lo <= hi:
                raise ValueError(f"{name} must be (lower, upper) with lower <= upper, got "
                                 f"{getattr(self, name)!r}")
        check_number("min_gap (rad)", self.min_gap, allow_zero=True)
        if self.thickness[1] > self.limits.max_thickness + 1e-12:
            raise ValueError(f"thickness bound {self.thickness[1]} m exceeds the geometry "
                             f"limits' {self.limits.max_thickness} m")
        if self.iron is not None:
            check_instance("iron", self.iron, (LinearMaterial, BHCurve))
        else:
            object.__setattr__(self, "iron", load_bh_curve())

    @property
    def pitch(self) -> float:
        """Pole pitch ``2 pi / n_magnets`` (rad)."""
        return TWO_PI / self.n_magnets

    @property
    def size(self) -> int:
        """Length of the design vector: 4 entries per magnet, 2 rings."""
        return 2 * 4 * self.n_magnets

    def names(self) -> list[str]:
        """Entry names, e.g. ``rotor.coverage[2]``."""
        return [f"{ring}.{f}[{i}]" for ring in ("rotor", "stator")
                for i in range(self.n_magnets) for f in FIELDS]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of every entry (units of ``UNITS``)."""
        b = {"polarity": (0.0, 1.0), "coverage": self.coverage, "thickness": self.thickness,
             "shift": self.shift}
        lo = np.array([b[f][0] for _ in range(2 * self.n_magnets) for f in FIELDS])
        hi = np.array([b[f][1] for _ in range(2 * self.n_magnets) for f in FIELDS])
        return lo, hi

    def kinds(self) -> list[str]:
        """NOMAD input types per entry: ``I`` integer, ``R`` real."""
        return [KINDS[f] for _ in range(2 * self.n_magnets) for f in FIELDS]

    def table(self) -> list[dict]:
        """Table 4 rows: parameter, size, bounds, unit, type."""
        lo, hi = self.bounds()
        rows = [{"parameter": "number of magnets N_r = N_s", "size": "1 (Eq. 11, fixed)",
                 "lower": self.n_magnets, "upper": self.n_magnets, "unit": "-",
                 "type": "integer"}]
        for ring in ("rotor", "stator"):
            for j, f in enumerate(FIELDS):
                rows.append({"parameter": f"{f} ({ring})", "size": f"N = {self.n_magnets}",
                             "lower": lo[j], "upper": hi[j], "unit": UNITS[f],
                             "type": "integer" if KINDS[f] == "I" else "real"})
        return rows

    def infeasibility(self, x: np.ndarray) -> str:
        """Why ``x`` is not a design vector of the space (entries in the units of
        ``UNITS``: thickness in m, the others fractions (-) or integers), naming the
        first bad entry; ``''`` if it is one."""
        try:
            x = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            return f"design vector must be an array of numbers, got {x!r}"
        if x.shape != (self.size,):
            return f"design vector must have {self.size} entries, got shape {x.shape}"
        names = self.names()
        lo, hi = self.bounds()
        for i in range(self.size):
            if not np.isfinite(x[i]):
                return f"{names[i]} = {x[i]} is not finite"
            if x[i] < lo[i] - 1e-12 or x[i] > hi[i] + 1e-12:
                return f"{names[i]} = {x[i]:.6g} outside [{lo[i]:.6g}, {hi[i]:.6g}]"
            if self.kinds()[i] == "I" and x[i] != round(x[i]):
                return f"{names[i]} = {x[i]} must be an integer"
        return ""


def _fields(space: DesignSpace, x: np.ndarray) -> dict[str, np.ndarray]:
    """The vector as arrays (2, n_magnets) per field (row 0 rotor, row 1 stator)."""
    v = x.reshape(2, space.n_magnets, 4)
    return {f: v[:, :, j] for j, f in enumerate(FIELDS)}


def to_geometry(space: DesignSpace, x: np.ndarray) -> SpringGeometry:
    """The spring geometry (radii in m, angles in rad) of design vector ``x`` (module
    docstring; thickness in m, coverage and shift as fractions (-) of the pitch).

    Raises :class:`InfeasibleDesign` (with the reason) for a vector that is not a design of
    the space (:meth:`.infeasibility`), for overlapping neighbours, or for
    neighbours closer than ``space.min_gap``.
    """
    reason = space.infeasibility(x)
    if reason:
        raise InfeasibleDesign(reason)
    fv = _fields(space, np.asarray(x, dtype=float))
    env = space.limits
    n, pitch = space.n_magnets, space.pitch
    rings = []
    for k, ring in enumerate(("rotor", "stator")):
        centres = space.base + (np.arange(n) + fv["shift"][k]) * pitch
        arcs = fv["coverage"][k] * pitch
        for i in range(n):
            j = (i + 1) % n
            gap = (centres[j] - centres[i]) % TWO_PI - 0.5 * (arcs[i] + arcs[j])
            if gap < space.min_gap:
                raise InfeasibleDesign(
                    f"{ring} magnets {i} and {j} are {np.rad2deg(gap):.2f} deg apart (edge to "
                    f"edge); need >= {np.rad2deg(space.min_gap):.2f} deg (no overlap, and "
                    f"1.5 cells of the design mesh)")
        mags = []
        for i in range(n):
            t = fv["thickness"][k, i]
            r0, r1 = ((env.rotor_iron_r, env.rotor_iron_r + t) if k == 0
                      else (env.stator_iron_r - t, env.stator_iron_r))
            mags.append(Magnet(float(centres[i]), float(arcs[i]), r0, r1,
                               float(np.pi * fv["polarity"][k, i])))
        rings.append(mags)
    s = env.sink
    if s > np.min(fv["thickness"]) + 1e-12:
        raise InfeasibleDesign(f"sink depth {s} m exceeds the thinnest magnet "
                               f"{np.min(fv['thickness'])} m")
    rotor = Part(env.rotor_r_in, env.rotor_r_out, tuple(rings[0]), space.iron, env.rotor_r_in,
                 env.rotor_iron_r + s)
    stator = Part(env.stator_r_in, env.stator_r_out, tuple(rings[1]), space.iron,
                  env.stator_iron_r - s, env.stator_r_out)
    return SpringGeometry(rotor, stator)


def from_geometry(space: DesignSpace, geometry: SpringGeometry) -> np.ndarray:
    """The design vector of a geometry made by :func:`to_geometry` (its inverse): thickness
    in m, coverage and shift as fractions (-) of the pitch, polarity 0 or 1; each ring
    holds ``space.n_magnets`` magnets."""
    out = []
    for part in (geometry.rotor, geometry.stator):
        for i, m in enumerate(part.magnets):
            pol = round(float(np.mod(m.direction, TWO_PI)) / np.pi) % 2
            shift = np.mod(m.center - space.base - i * space.pitch + np.pi, TWO_PI) - np.pi
            out += [float(pol), m.arc / space.pitch, m.r_out - m.r_in, shift / space.pitch]
    return np.asarray(out)


def make_vector(space: DesignSpace, polarity: np.ndarray | float, coverage: np.ndarray | float,
                thickness: np.ndarray | float, shift: np.ndarray | float) -> np.ndarray:
    """A design vector from per-field values (polarity 0 or 1, coverage and shift fractions
    (-) of the pitch, thickness in m), each a scalar, a (N,) array for both rings or a
    (2, N) array (row 0 rotor, row 1 stator)."""
    n = space.n_magnets
    v = np.empty((2, n, 4))
    for j, val in enumerate((polarity, coverage, thickness, shift)):
        v[:, :, j] = np.broadcast_to(np.asarray(val, dtype=float), (2, n))
    return v.ravel()


def magnet_area(geometry: SpringGeometry) -> float:
    """Cross-section of all magnets (m^2)."""
    return float(sum(0.5 * m.arc * (m.r_out**2 - m.r_in**2) for m in geometry.magnets()))


