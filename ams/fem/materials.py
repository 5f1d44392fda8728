"""Magnetic materials of the spring: air, linear iron, NdFeB magnets and the M-19 B-H curve.

Constitutive laws (SI units, B in T, H in A/m):

* linear material: ``B = mu0 * mu_r * H``;
* permanent magnet (linear recoil line): ``B = mu0 * mu_r * H + Br * m`` with ``m`` the
  unit magnetisation direction;
* soft iron: ``H = nu(|B|^2) * B``, a reluctivity ``nu`` (m/H) interpolated monotonically
  from a measured B-H curve (PCHIP on ``nu`` versus ``B^2``, which keeps ``H(B)`` smooth at
  ``B = 0`` and gives the Newton iteration an exact derivative), continued above the last
  measured point by a straight line of slope ``mu0`` (saturated iron never becomes less
  permeable than vacuum).

The paper's materials (Sec. 4.1): magnets NdFeB 42H, back iron M-19. Their data live in
``data/materials`` with their source named in the file.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..params import DATA

MU0 = 4e-7 * np.pi  # vacuum permeability, H/m (the classical value; FEMM uses the same)
MATERIALS = DATA / "materials"


@dataclass(frozen=True)
class LinearMaterial:
    """A linear, isotropic material of relative permeability ``mu_r`` (dimensionless)."""

    name: str
    mu_r: float

    def __post_init__(self) -> None:
        if not np.isfinite(self.mu_r) or self.mu_r <= 0:
            raise ValueError(f"material {self.name!r}: non-positive permeability mu_r={self.mu_r}")


@dataclass(frozen=True)
class MagnetMaterial:
    """A permanent magnet on its linear recoil line: remanence ``br`` (T), recoil ``mu_r``."""

    name: str
    br: float
    mu_r: float
    source: str = ""

    def __post_init__(self) -> None:
        if not np.isfinite(self.mu_r) or self.mu_r <= 0:
            raise ValueError(f"magnet {self.name!r}: non-positive permeability mu_r={self.mu_r}")
        if not np.isfinite(self.br) or self.br < 0:
            raise ValueError(f"magnet {self.name!r}: remanence must be >= 0 T, got {self.br}")


@dataclass(frozen=True)
class BHCurve:
    """A soft-magnetic material given by its anhysteretic B-H curve.

    ``b`` (T) and ``h`` (A/m) are the measured points, starting at (0, 0), both strictly
    increasing, with incremental slope ``dB/dH >= mu0`` between points (else ``ValueError``).
    """

    name: str
    b: tuple[float, ...]
    h: tuple[float, ...]
    source: str = ""

    def __post_init__(self) -> None:
        b = np.asarray(self.b, dtype=float)
        h = np.asarray(self.h, dtype=float)
        if b.ndim != 1 or b.shape != h.shape or b.size < 3:
            raise ValueError(f"B-H curve {self.name!r}: need >= 3 matching (B, H) points")
        if b[0] != 0.0 or h[0] != 0.0:
            raise ValueError(f"B-H curve {self.name!r}: the first point must be (0, 0)")
        if np.any(np.diff(b) <= 0) or np.any(np.diff(h) <= 0):
            bad = int(np.flatnonzero((np.diff(b) <= 0) | (np.diff(h) <= 0))[0])
            raise ValueError(
                f"B-H curve {self.name!r} is not monotone between points {bad} and {bad + 1}: "
                f"(B, H) = ({b[bad]}, {h[bad]}) -> ({b[bad + 1]}, {h[bad + 1]})"
            )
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
    return LinearMaterial(f"linear iron (mu_r={mu_r:g})", float(mu_r))


def load_magnet(path: str | Path = MATERIALS / "ndfeb_42h.toml") -> MagnetMaterial:
    """Read a magnet grade (remanence ``br`` in T, recoil ``mu_r``) from a TOML file.

    Default: NdFeB 42H, the paper's magnet grade (Sec. 4.1).
    """
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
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
    lines = path.read_text().splitlines()
    source = " ".join(ln.lstrip("# ").strip() for ln in lines if ln.startswith("#"))
    data = _read_csv(lines)
    return BHCurve(name, tuple(data[:, 0]), tuple(data[:, 1]), source)


def _read_csv(lines: list[str]) -> np.ndarray:
    rows = []
    for ln in lines:
        ln = ln.strip()
        if not ln or ln.startswith("#"):
            continue
        try:
            rows.append([float(v) for v in ln.split(",")[:2]])
        except ValueError:
            continue  # the header row
    return np.asarray(rows, dtype=float)


@dataclass(frozen=True)
class Reluctivity:
    """``nu(b2)`` (m/H) and ``d nu / d b2`` of a B-H curve, with ``b2 = |B|^2`` in T^2.

    Built by :func:`reluctivity`; call it with an array of ``b2``.
    """

    curve: BHCurve
    pchip: PchipInterpolator
    b2_max: float
    b_max: float
    h_max: float

    def __call__(self, b2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(nu, dnu_db2)`` at ``b2 = |B|^2`` (T^2): m/H and m/(H T^2)."""
        b2 = np.asarray(b2, dtype=float)
        inside = b2 <= self.b2_max
        nu = np.empty_like(b2)
        dnu = np.empty_like(b2)
        bi = b2[inside]
        nu[inside] = self.pchip(bi)
        dnu[inside] = self.pchip(bi, 1)
        bo = np.sqrt(b2[~inside])
        # H = h_max + (B - b_max)/mu0  =>  nu = H/B, dnu/db2 = (dH/dB - nu)/(2 B^2)
        h_out = self.h_max + (bo - self.b_max) / MU0
        nu_out = h_out / bo
        nu[~inside] = nu_out
        dnu[~inside] = (1.0 / MU0 - nu_out) / (2.0 * bo * bo)
        return nu, dnu

    def energy_density(self, b2: np.ndarray) -> np.ndarray:
        """Stored energy density ``w = int_0^B H dB = 1/2 int_0^{B^2} nu ds`` (J/m^3)."""
        b2 = np.asarray(b2, dtype=float)
        anti = self.pchip.antiderivative()
        w = np.empty_like(b2)
        inside = b2 <= self.b2_max
        w[inside] = 0.5 * anti(b2[inside])
        d = np.sqrt(b2[~inside]) - self.b_max
        w[~inside] = 0.5 * anti(self.b2_max) + self.h_max * d + d * d / (2.0 * MU0)
        return w

    def h_of_b(self, b: np.ndarray) -> np.ndarray:
        """The interpolated curve ``H(B) = nu(B^2) B`` in A/m for ``B`` in T."""
        b = np.asarray(b, dtype=float)
        return self(b * b)[0] * b


def reluctivity(curve: BHCurve) -> Reluctivity:
    """Monotone interpolation of a B-H curve as ``nu(|B|^2)`` (Sec. 4.1 back iron).

    PCHIP through the points ``(B_i^2, H_i / B_i)``; at ``B = 0`` the initial reluctivity
    is the slope of the first segment. The interpolant is checked on a fine grid: ``H(B)``
    must increase and its slope ``dB/dH`` must stay at or above ``mu0``; else ``ValueError``.
    """
    b = np.asarray(curve.b, dtype=float)
    h = np.asarray(curve.h, dtype=float)
    nu_pts = np.empty_like(b)
    nu_pts[1:] = h[1:] / b[1:]
    nu_pts[0] = nu_pts[1]
    rel = Reluctivity(curve, PchipInterpolator(b * b, nu_pts), float(b[-1] ** 2),
                      float(b[-1]), float(h[-1]))
    bb = np.linspace(0.0, 1.5 * b[-1], 4001)[1:]
    nu, dnu = rel(bb * bb)
    dh_db = nu + 2.0 * bb * bb * dnu
    if np.any(dh_db <= 0):
        raise ValueError(f"B-H curve {curve.name!r}: interpolated H(B) is not monotone")
    if np.any(dh_db > (1.0 / MU0) * (1 + 1e-6)):
        worst = float(bb[np.argmax(dh_db)])
        raise ValueError(
            f"B-H curve {curve.name!r}: interpolated slope dB/dH falls below mu0 "
            f"near B={worst:.3f} T"
        )
    return rel
