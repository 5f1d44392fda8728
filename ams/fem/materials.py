"""Magnetic materials of the spring: air, linear iron, NdFeB magnets and the M-19 B-H curve.

Constitutive laws (SI units, B in T, H in A/m):

* linear material: ``B = mu0 * mu_r * H``;
* permanent magnet (linear recoil line): ``B = mu0 * mu_r * H + Br * m`` with ``m`` the
  unit magnetisation direction;
* soft iron: ``H = nu(|B|^2) * B`` with ``nu = H(B) / B`` (m/H). The curve is read as a
  monotone interpolant of the iron's polarisation ``J(H) = B - mu0 H`` (T): PCHIP through the
  table's ``(H_i, J_i)``, extended to negative ``H`` as an odd function. Every table whose
  secant slopes are at least ``mu0`` has non-decreasing ``J_i``, so ``dB/dH = mu0 + J'(H)``
  is at least ``mu0`` everywhere (no undershoot, however steep the knee or however many
  segments of slope exactly ``mu0`` the table ends with), ``B(H)`` increases strictly and
  passes through every point. ``H(B)``, which the Newton iteration needs, is the cubic
  Hermite interpolant of this ``B(H)`` on :data:`SUBDIVISIONS` nodes per table segment
  with the exact slopes ``dH/dB = 1/(mu0 + J')`` (through the points, slope bound kept to
  round-off). Above the last point the curve continues as a straight line of slope ``mu0``
  (saturated iron never becomes less permeable than vacuum).

FEMM (``fkn/matprop.cpp``, ``CMaterialProp::GetSlopes``/``GetH``) interpolates ``H(B)`` by
a cubic spline through the points; where a segment of the spline is not monotone it
replaces the table by 3-point moving averages until it is; above the last point it
continues linearly with the spline's end slope; for a material with lamination fill below
1 it mixes ``fill * B/H + (1 - fill) mu0``. ``ams.fem`` keeps the points as given (no
smoothing), ends in ``mu0`` and takes solid iron (fill 1).

The paper's materials (Sec. 4.1): magnets NdFeB 42H, back iron M-19. Their data live in
``data/materials`` with their source named in the file.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

from ..core.checks import check_instance, check_number, check_vector
from ..core.files import read_text
from ..core.limits import check_polarisation
from ..core.params import DATA

MU0 = 4e-7 * np.pi  # vacuum permeability, H/m (the classical value; FEMM uses the same)
MATERIALS = DATA / "materials"
#: Hermite nodes of ``H(B)`` per segment of the table (8: the slope bound holds to round-off
#: and ``H(B)`` is within 0.02 % of the exact inverse of ``B(H)`` for FEMM's M-19 tables).
SUBDIVISIONS = 8


@dataclass(frozen=True)
class LinearMaterial:
    """A linear, isotropic material of relative permeability ``mu_r`` (dimensionless)."""

    name: str
    mu_r: float

    def __post_init__(self) -> None:
        check_instance("name", self.name, str)
        check_number("mu_r (-)", self.mu_r)


@dataclass(frozen=True)
class MagnetMaterial:
    """A permanent magnet on its linear recoil line: remanence ``br`` (T), recoil ``mu_r``."""

    name: str
    br: float
    mu_r: float
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("name", "source"):
            check_instance(name, getattr(self, name), str)
        check_number("br (remanence, T)", self.br, allow_zero=True)
        if self.br > 3.0:
            raise ValueError(f"br (remanence) = {self.br!r} is not in tesla (no magnet "
                             "exceeds 3 T)")
        check_number("mu_r (-)", self.mu_r)


@dataclass(frozen=True)
class BHCurve:
    """A soft-magnetic material given by its anhysteretic B-H curve.

    ``b`` (T) and ``h`` (A/m) are the measured points, starting at (0, 0), both strictly
    increasing, with incremental slope ``dB/dH >= mu0`` between points and polarisation
    ``B - mu0 H`` at most :data:`~ams.core.limits.MAX_POLARISATION` (no soft iron
    saturates higher; else ``ValueError``).
    """

    name: str
    b: tuple[float, ...]
    h: tuple[float, ...]
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("name", "source"):
            check_instance(name, getattr(self, name), str)
        b = check_vector("b (T)", self.b, min_size=3, non_negative=True)
        h = check_vector("h (A/m)", self.h, size=b.size, non_negative=True)
        if b[0] != 0.0 or h[0] != 0.0:
            raise ValueError(f"B-H curve {self.name!r}: the first point must be (0, 0)")
        if np.any(np.diff(b) <= 0) or np.any(np.diff(h) <= 0):
            bad = int(np.flatnonzero((np.diff(b) <= 0) | (np.diff(h) <= 0))[0])
            raise ValueError(
                f"B-H curve {self.name!r} is not monotone (b and h must increase) between points "
                f"{bad} and {bad + 1}: "
                f"(B, H) = ({b[bad]}, {h[bad]}) -> ({b[bad + 1]}, {h[bad + 1]})"
            )
        check_polarisation(self.name, b, h, MU0)
        slope = np.diff(b) / np.diff(h)
        if np.any(slope < MU0 * (1 - 1e-9)):
            bad = int(np.flatnonzero(slope < MU0 * (1 - 1e-9))[0])
            raise ValueError(
                f"B-H curve {self.name!r}: slope dB/dH = {slope[bad]:.4g} H/m between points "
                f"{bad} and {bad + 1} is below mu0 (unphysical)"
            )


Material = LinearMaterial | BHCurve

AIR = LinearMaterial("air", 1.0)


def linear_iron(mu_r: float = 1000.0) -> LinearMaterial:
    """A linear soft iron of relative permeability ``mu_r`` (default 1000)."""
    check_number("mu_r (-)", mu_r)
    return LinearMaterial(f"linear iron (mu_r={mu_r:g})", float(mu_r))


def load_magnet(path: str | Path = MATERIALS / "ndfeb_42h.toml") -> MagnetMaterial:
    """Read a magnet grade (remanence ``br`` in T, recoil ``mu_r``) from a TOML file.

    Default: NdFeB 42H, the paper's magnet grade (Sec. 4.1).
    """
    try:
        raw = tomllib.loads(read_text(path, "magnet file"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    for key in ("name", "br", "mu_r", "source"):
        if key not in raw:
            raise ValueError(f"{path}: missing key {key!r}")
    return MagnetMaterial(str(raw["name"]), float(raw["br"]), float(raw["mu_r"]),
                          str(raw["source"]))


def load_bh_curve(path: str | Path = MATERIALS / "m19_bh.csv", name: str = "M-19") -> BHCurve:
    """Read a B-H curve from a CSV file (columns B in T, H in A/m; '#' lines are comments).

    Default: M-19 electrical steel, the paper's back iron (Sec. 4.1). The file's comment
    lines (which name its source) become ``source``.
    """
    path = Path(path)
    lines = read_text(path, "B-H curve file").splitlines()
    source = " ".join(ln.lstrip("# ").strip() for ln in lines if ln.startswith("#"))
    data = _read_csv(lines, path)
    return BHCurve(name, tuple(data[:, 0]), tuple(data[:, 1]), source)


def _read_csv(lines: list[str], path: Path | str = "<csv>") -> np.ndarray:
    """Rows ``B, H`` of a B-H CSV file. Blank and '#' lines are skipped; the first other line
    may be a header (it has no number); any later row that is not two finite numbers raises
    ``ValueError`` naming the file, the line number and the line."""
    rows: list[list[float]] = []
    header_seen = False
    for no, raw in enumerate(lines, start=1):
        ln = raw.strip()
        if not ln or ln.startswith("#"):
            continue
        cells = [c.strip() for c in ln.split(",")]
        try:
            vals = [float(v) for v in cells]
        except ValueError:
            if not rows and not header_seen and not any(_is_number(c) for c in cells):
                header_seen = True
                continue
            raise ValueError(
                f"{path}: line {no} {ln!r} is not a row 'B_T,H_A_per_m' of two numbers"
            ) from None
        if len(vals) != 2 or not np.all(np.isfinite(vals)):
            raise ValueError(
                f"{path}: line {no} {ln!r} must hold exactly two finite numbers (B in T, "
                f"H in A/m)"
            )
        rows.append(vals)
    if not rows:
        raise ValueError(f"{path}: no (B, H) rows found")
    return np.asarray(rows, dtype=float)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Reluctivity:
    """``nu(b2)`` (m/H) and ``d nu / d b2`` of a B-H curve, with ``b2 = |B|^2`` in T^2.

    Built by :func:`reluctivity` from ``h_spline``, the monotone interpolant ``H(B)``
    (A/m) of the curve's points; call it with an array of ``b2``.
    """

    curve: BHCurve
    h_spline: CubicHermiteSpline
    b_max: float
    h_max: float

    @property
    def b2_max(self) -> float:
        """Square of the last measured flux density (T^2)."""
        return self.b_max * self.b_max

    def __call__(self, b2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(nu, dnu_db2)`` at ``b2 = |B|^2`` (T^2): m/H and m/(H T^2).

        ``nu = H(B)/B`` and ``dnu/db2 = (dH/dB - nu) / (2 B^2)`` (0 at ``B = 0``, where the
        Newton tangent multiplies it by ``B^2``).
        """
        b2 = np.asarray(b2, dtype=float)
        b = np.sqrt(np.maximum(b2, 0.0))
        inside = b <= self.b_max
        h = np.empty_like(b)
        dh = np.empty_like(b)
        h[inside] = self.h_spline(b[inside])
        dh[inside] = self.h_spline(b[inside], 1)
        # H = h_max + (B - b_max)/mu0 above the last point
        h[~inside] = self.h_max + (b[~inside] - self.b_max) / MU0
        dh[~inside] = 1.0 / MU0
        zero = b <= 0.0
        bs = np.where(zero, 1.0, b)
        nu = np.where(zero, self.h_spline(0.0, 1), h / bs)
        dnu = np.where(zero, 0.0, (dh - nu) / (2.0 * bs * bs))
        return nu, dnu

    def energy_density(self, b2: np.ndarray) -> np.ndarray:
        """Stored energy density ``w = int_0^B H dB`` (J/m^3) at ``b2 = |B|^2`` (T^2)."""
        b = np.sqrt(np.maximum(np.asarray(b2, dtype=float), 0.0))
        anti = self.h_spline.antiderivative()
        w0 = float(anti(0.0))
        inside = b <= self.b_max
        w = np.empty_like(b)
        w[inside] = anti(b[inside]) - w0
        d = b[~inside] - self.b_max
        w[~inside] = float(anti(self.b_max)) - w0 + self.h_max * d + d * d / (2.0 * MU0)
        return w

    def h_of_b(self, b: np.ndarray) -> np.ndarray:
        """The interpolated curve ``H(B) = nu(B^2) B`` in A/m for ``B`` in T."""
        b = np.asarray(b, dtype=float)
        return self(b * b)[0] * b


def reluctivity(curve: BHCurve) -> Reluctivity:
    """Monotone interpolation of a B-H curve, ``nu(|B|^2) = H(B)/B`` (Sec. 4.1 back iron).

    PCHIP of the polarisation ``J = B - mu0 H`` over ``H`` through the points and their
    mirror images (an odd curve, so the slope at the origin is the initial permeability),
    then ``H(B)`` as the cubic Hermite interpolant of the inverse on :data:`SUBDIVISIONS`
    nodes per segment with the exact slopes (module docstring). Every table that
    :class:`BHCurve` accepts (increasing, secant slopes at least ``mu0``) is accepted; the
    result is still checked on a fine grid (``H(B)`` increasing, ``dB/dH >= mu0`` to
    round-off), else ``ValueError``.
    """
    b = np.asarray(curve.b, dtype=float)
    h = np.asarray(curve.h, dtype=float)
    # J_i is non-decreasing up to round-off where a secant slope equals mu0
    j = np.maximum.accumulate(np.maximum(b - MU0 * h, 0.0))
    j_of_h = PchipInterpolator(np.concatenate([-h[:0:-1], h]), np.concatenate([-j[:0:-1], j]))
    t = np.arange(SUBDIVISIONS) / SUBDIVISIONS
    hn = np.concatenate([(h[:-1, None] + np.diff(h)[:, None] * t).ravel(), h[-1:]])
    bn = MU0 * hn + j_of_h(hn)
    bn[SUBDIVISIONS::SUBDIVISIONS] = b[1:]  # through the table's points exactly
    slope = 1.0 / (MU0 + j_of_h(hn, 1))
    spline = CubicHermiteSpline(np.concatenate([-bn[:0:-1], bn]),
                                np.concatenate([-hn[:0:-1], hn]),
                                np.concatenate([slope[:0:-1], slope]))
    rel = Reluctivity(curve, spline, float(b[-1]), float(h[-1]))
    bb = np.linspace(0.0, b[-1], 8001)
    dh_db = spline(bb, 1)
    if np.any(dh_db <= 0):
        raise ValueError(f"B-H curve {curve.name!r}: interpolated H(B) is not monotone")
    if np.any(dh_db * MU0 > 1.0 + 1e-9):
        worst = float(bb[np.argmax(dh_db)])
        raise ValueError(
            f"B-H curve {curve.name!r}: interpolated slope dB/dH falls below mu0 "
            f"near B={worst:.3f} T"
        )
    return rel
