"""Geometry of a radial-flux magnetic spring: a rotor ring inside a stator ring (Sec. 4.1).

Each ring (:class:`Part`) is an annulus ``r_in <= r <= r_out`` (m) holding a soft-iron back
iron (an annulus inside the ring) and any number of magnets. A :class:`Magnet` is an
annular sector given by its centre angle and pole arc (rad), its radial extent (m) and its
magnetisation: radial, parallel (diametric) or Halbach-like (the magnetisation angle turns
``twist`` times as fast as the polar angle). Magnets may be sunk into the back iron (a magnet
overrides the iron where they overlap) and need not be symmetric: this is the freedom of the
paper's Table 4 (per-magnet location, thickness, magnetisation and pole coverage).

The rotor is the inner ring and rotates; the air gap lies between ``rotor.r_out`` and
``stator.r_in``; the field problem is posed on ``rotor.r_in <= r <= stator.r_out`` with
``A_z = 0`` on both circles. Angles are in radians in the frame of the ring that holds them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from ..core.checks import check_bool, check_instance, check_integer, check_number, check_sequence
from .materials import AIR as AIR
from .materials import BHCurve, LinearMaterial, MagnetMaterial, Material, load_magnet

PATTERNS = ("radial", "parallel", "halbach")
TWO_PI = 2.0 * np.pi


@functools.cache
def magnet_42h() -> MagnetMaterial:
    """The paper's magnet grade, NdFeB 42H (``data/materials/ndfeb_42h.toml``)."""
    return load_magnet()


@dataclass(frozen=True)
class Magnet:
    """One permanent magnet: an annular sector of a ring.

    ``center`` and ``arc`` (rad) are its centre angle and angular width (``0 < arc <= 2 pi``;
    ``2 pi`` is a full ring); ``r_in < r_out`` its radii (m). The magnetisation angle, measured
    from the x axis of the ring's frame at polar angle ``theta`` inside the magnet, is
    ``center + direction + s * (theta - center)`` with ``s = 1`` (``pattern="radial"``: along
    the radius; ``direction = 0`` points outward, ``pi`` inward), ``s = 0`` (``"parallel"``:
    one fixed direction) or ``s = twist`` (``"halbach"``).
    """

    center: float
    arc: float
    r_in: float
    r_out: float
    direction: float = 0.0
    pattern: str = "radial"
    twist: float = 0.0
    material: MagnetMaterial = field(default_factory=magnet_42h)

    def __post_init__(self) -> None:
        check_instance("material", self.material, MagnetMaterial)
        for name in ("center", "arc", "r_in", "r_out", "direction", "twist"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(
                    value, int | float | np.floating | np.integer) or not np.isfinite(value):
                raise ValueError(f"magnet {name} must be a finite number, got {value!r}")
        if not isinstance(self.pattern, str) or self.pattern not in PATTERNS:
            raise ValueError(f"magnet pattern must be one of {PATTERNS}, got {self.pattern!r}")
        if not (0.0 < self.arc <= TWO_PI * (1 + 1e-12)):
            raise ValueError(f"magnet pole arc must be in (0, 2 pi] rad, got {self.arc}")
        if not (0.0 <= self.r_in < self.r_out):
            raise ValueError(
                f"magnet radii out of order: need 0 <= r_in={self.r_in} m < r_out={self.r_out} m"
            )

    @property
    def slope(self) -> float:
        """``s``: rate of turn of the magnetisation angle with the polar angle (1, 0, twist)."""
        return {"radial": 1.0, "parallel": 0.0, "halbach": float(self.twist)}[self.pattern]

    @property
    def full_ring(self) -> bool:
        """True if the magnet covers the whole circle (no angular edges)."""
        return self.arc >= TWO_PI * (1 - 1e-12)

    def edges(self) -> tuple[float, float]:
        """Angular edges ``(center - arc/2, center + arc/2)`` in rad."""
        return (self.center - 0.5 * self.arc, self.center + 0.5 * self.arc)

    def contains_angle(self, theta: np.ndarray) -> np.ndarray:
        """Boolean mask: polar angles ``theta`` (rad) strictly inside the magnet's arc."""
        if self.full_ring:
            return np.ones(np.shape(theta), dtype=bool)
        d = np.mod(np.asarray(theta) - self.center + np.pi, TWO_PI) - np.pi
        return np.abs(d) < 0.5 * self.arc

    def magnetisation_angle(self, theta: np.ndarray) -> np.ndarray:
        """Direction of the remanence (rad from the x axis) at polar angles ``theta`` (rad)."""
        d = np.mod(np.asarray(theta) - self.center + np.pi, TWO_PI) - np.pi
        return self.center + self.direction + self.slope * d

    def rotated(self, angle: float) -> Magnet:
        """The same magnet turned by ``angle`` (rad) about the axis."""
        return Magnet(self.center + angle, self.arc, self.r_in, self.r_out, self.direction,
                      self.pattern, self.twist, self.material)


@dataclass(frozen=True)
class Part:
    """A ring of the spring (rotor or stator): annulus ``r_in..r_out`` (m).

    ``iron`` fills ``iron_r_in..iron_r_out`` (m, inside the ring; ``None``: no back iron);
    ``magnets`` lie inside the ring and do not overlap one another; a magnet overrides
    the iron where they overlap (a magnet sunk into the back iron). The rest is air.
    """

    r_in: float
    r_out: float
    magnets: tuple[Magnet, ...] = ()
    iron: Material | None = None
    iron_r_in: float = 0.0
    iron_r_out: float = 0.0

    def __post_init__(self) -> None:
        for name in ("r_in", "r_out", "iron_r_in", "iron_r_out"):
            check_number(f"ring {name}", getattr(self, name), allow_zero=True)
        check_sequence("magnets", self.magnets, Magnet, min_size=0)
        if self.iron is not None:
            check_instance("iron", self.iron, (LinearMaterial, BHCurve))
        object.__setattr__(self, "magnets", tuple(self.magnets))
        if not (0.0 < self.r_in < self.r_out):
            raise ValueError(
                f"ring radii out of order: need 0 < r_in={self.r_in} m < r_out={self.r_out} m"
            )
        if self.iron is not None:
            if not (self.r_in <= self.iron_r_in < self.iron_r_out <= self.r_out):
                raise ValueError(
                    f"back iron iron_r_in..iron_r_out = {self.iron_r_in}..{self.iron_r_out} m "
                    "is out of order or "
                    f"outside its ring {self.r_in}..{self.r_out} m"
                )
        for i, m in enumerate(self.magnets):
            if m.r_in < self.r_in - 1e-12 or m.r_out > self.r_out + 1e-12:
                raise ValueError(
                    f"magnet {i} ({m.r_in}..{m.r_out} m) lies outside its ring "
                    f"{self.r_in}..{self.r_out} m"
                )
        for i, a in enumerate(self.magnets):
            for j in range(i + 1, len(self.magnets)):
                if _overlap(a, self.magnets[j]):
                    raise ValueError(f"magnets {i} and {j} overlap")

    def breakpoints(self) -> np.ndarray:
        """Sorted radii (m) of every circle of the ring: ring, iron and magnet boundaries."""
        r = [self.r_in, self.r_out]
        if self.iron is not None:
            r += [self.iron_r_in, self.iron_r_out]
        for m in self.magnets:
            r += [m.r_in, m.r_out]
        return unique_radii(r)

    def edge_angles(self) -> np.ndarray:
        """Angular magnet edges (rad, in [0, 2 pi)) that the mesh must resolve exactly."""
        e = [a for m in self.magnets if not m.full_ring for a in m.edges()]
        return np.mod(np.asarray(e, dtype=float), TWO_PI)


@dataclass(frozen=True)
class SpringGeometry:
    """A rotor ring inside a stator ring with an air gap ``rotor.r_out..stator.r_in`` (m)."""

    rotor: Part
    stator: Part

    def __post_init__(self) -> None:
        for name in ("rotor", "stator"):
            check_instance(name, getattr(self, name), Part)
        if not self.rotor.r_out < self.stator.r_in:
            raise ValueError(
                f"rings overlap: rotor outer radius {self.rotor.r_out} m must be below the "
                f"stator inner radius {self.stator.r_in} m (no air gap)"
            )

    @property
    def gap(self) -> tuple[float, float]:
        """Air-gap radii ``(r1, r2)`` in m."""
        return (self.rotor.r_out, self.stator.r_in)

    def magnets(self) -> tuple[Magnet, ...]:
        """All magnets, rotor first then stator (the numbering of the mesh's magnet ids)."""
        return self.rotor.magnets + self.stator.magnets

    def rotated(self, angle: float) -> SpringGeometry:
        """The geometry with the rotor turned by ``angle`` (rad), e.g. for exact solutions."""
        r = self.rotor
        rot = Part(r.r_in, r.r_out, tuple(m.rotated(angle) for m in r.magnets), r.iron,
                   r.iron_r_in, r.iron_r_out)
        return SpringGeometry(rot, self.stator)


def unique_radii(r: list[float]) -> np.ndarray:
    """The radii (m) ``r`` sorted, with those closer than 1e-12 (relative) merged."""
    radii = np.sort(np.asarray(r, dtype=float))
    keep = np.concatenate([[True], np.diff(radii) > 1e-12 * max(radii[-1], 1.0)])
    return radii[keep]


def _overlap(a: Magnet, b: Magnet) -> bool:
    """Do two magnets share area (radially and angularly overlapping, not just touching)?"""
    eps = 1e-12
    if a.r_out <= b.r_in + eps or b.r_out <= a.r_in + eps:
        return False
    if a.full_ring or b.full_ring:
        return True
    d = abs(np.mod(a.center - b.center + np.pi, TWO_PI) - np.pi)
    return bool(d < 0.5 * (a.arc + b.arc) - 1e-9)


def pole_magnets(
    n_pole_pairs: int,
    pole_arc: float,
    r_in: float,
    r_out: float,
    offset: float = 0.0,
    pattern: str = "radial",
    material: MagnetMaterial | None = None,
) -> tuple[Magnet, ...]:
    """A symmetric ring of ``2 n_pole_pairs`` alternating magnets.

    ``pole_arc`` is the pole coverage as a fraction of the pole pitch ``pi/n_pole_pairs``
    (0 < pole_arc <= 1); magnet ``i`` is centred at ``offset + i pi/n_pole_pairs`` (rad) and
    magnetised outward for even ``i``, inward for odd ``i`` (radially or, with
    ``pattern="parallel"``, along its centre line). The radii, ``pattern`` and ``material``
    are checked by :class:`Magnet`.
    """
    n_pole_pairs = check_integer("n_pole_pairs", n_pole_pairs, low=1, high=1000)
    check_number("pole_arc (fraction of the pole pitch)", pole_arc, at_most=1.0)
    check_number("offset (rad)", offset, positive=False)
    return _pole_ring(n_pole_pairs, pole_arc, r_in, r_out, offset, pattern,
                      material if material is not None else magnet_42h())


def _pole_ring(n_pole_pairs: int, pole_arc: float, r_in: float, r_out: float, offset: float,
               pattern: str, material: MagnetMaterial) -> tuple[Magnet, ...]:
    """:func:`pole_magnets` of checked arguments."""
    pitch = np.pi / n_pole_pairs
    return tuple(
        Magnet(offset + i * pitch, pole_arc * pitch, r_in, r_out, np.pi * (i % 2), pattern,
               0.0, material)
        for i in range(2 * n_pole_pairs)
    )


def halbach_magnets(
    n_pole_pairs: int,
    segments_per_pole: int,
    r_in: float,
    r_out: float,
    outward: bool = True,
    offset: float = 0.0,
    material: MagnetMaterial | None = None,
) -> tuple[Magnet, ...]:
    """A segmented Halbach ring: ``2 n_pole_pairs segments_per_pole`` parallel magnets.

    Segment ``i`` centred at ``t_i`` (rad from ``offset``) is magnetised at the angle
    ``(1 - p) t_i`` (``outward``: the strong field is outside the ring, as a spring's rotor
    needs) or ``(1 + p) t_i`` (inside), ``p = n_pole_pairs``; the segments fill the ring.
    """
    n = 2 * n_pole_pairs * segments_per_pole
    mat = material if material is not None else magnet_42h()
    p = -n_pole_pairs if outward else n_pole_pairs
    width = TWO_PI / n
    mags = []
    for i in range(n):
        t = offset + i * width
        mags.append(Magnet(t, width, r_in, r_out, p * (t - offset), "parallel", 0.0, mat))
    return tuple(mags)


def reference_spring(
    iron: Material | None = None,
    n_pole_pairs: int = 2,
    pole_arc: float = 2.0 / 3.0,
    magnet: MagnetMaterial | None = None,
    sunk: bool = False,
) -> SpringGeometry:
    """The verification spring of ``ams``: a radial-flux unit (2 pole pairs by default) of
    our radii (the paper gives no dimensions of its prototype), of the size of a unit of a
    few N m. Radii in m:

    rotor ring 10-30 mm (back iron 10-24 mm, magnets 24-30 mm), air gap 30-31 mm, stator
    ring 31-50 mm (magnets 31-37 mm, back iron 37-50 mm). ``iron=None`` makes it ironless
    (air instead of iron). ``sunk=True`` sinks the magnets into the back irons: the iron
    then fills the ring up to the air gap between the magnets (iron pole shoes, as in the
    paper's prototype, Sec. 4.2). ``iron`` is checked by :class:`Part`.
    """
    n_pole_pairs = check_integer("n_pole_pairs", n_pole_pairs, low=1, high=1000)
    check_number("pole_arc (fraction of the pole pitch)", pole_arc, at_most=1.0)
    if magnet is not None:
        check_instance("magnet", magnet, MagnetMaterial)
    check_bool("sunk", sunk)
    mat = magnet if magnet is not None else magnet_42h()
    rot_mag = _pole_ring(n_pole_pairs, pole_arc, 0.024, 0.030, 0.0, "radial", mat)
    sta_mag = _pole_ring(n_pole_pairs, pole_arc, 0.031, 0.037, 0.0, "radial", mat)
    if iron is None:
        rotor = Part(0.010, 0.030, rot_mag)
        stator = Part(0.031, 0.050, sta_mag)
    else:
        rotor = Part(0.010, 0.030, rot_mag, iron, 0.010, 0.030 if sunk else 0.024)
        stator = Part(0.031, 0.050, sta_mag, iron, 0.031 if sunk else 0.037, 0.050)
    return SpringGeometry(rotor, stator)


