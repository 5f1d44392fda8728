"""Parameters of the test setup (Table 1) and of the Eq. 6 scaling law.

The numbers live in ``data/params/setup.toml``; this module only loads them into
frozen dataclasses, so that every model reads Table 1 from one place.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields
from functools import cache
from pathlib import Path
from typing import Any, cast

from .checks import check_instance, check_number
from .loads import Coulomb, TableLoad

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
SETUP_TOML = DATA / "params" / "setup.toml"
#: Fields that may be zero (a frictionless variant); every other number must be positive.
NON_NEGATIVE = frozenset({"crank_damping", "damping"})
#: Fields that are fractions in (0, 1].
FRACTIONS = frozenset({"utilisation"})


class _Section:
    """A section of Table 1 that checks its numbers once, when it is built: finite,
    positive (non-negative for :data:`NON_NEGATIVE`, at most 1 for :data:`FRACTIONS`),
    named ``section.field``."""

    def __post_init__(self) -> None:
        section = "spring" if isinstance(self, SpringHardware) else type(self).__name__.lower()
        for f in fields(cast(Any, self)):
            check_number(f"{section}.{f.name}", getattr(self, f.name),
                         allow_zero=f.name in NON_NEGATIVE,
                         at_most=1.0 if f.name in FRACTIONS else None)


@dataclass(frozen=True)
class Motor(_Section):
    """PMSM of Table 1: torques in N m, torque constant in N m/A, resistance in ohm,
    rotor inertia in kg m^2."""

    peak_torque: float
    nominal_torque: float
    torque_constant: float
    resistance: float
    inertia: float


@dataclass(frozen=True)
class Linkage(_Section):
    """Four-bar crank-rocker of Table 1: lengths in m, crank inertia in kg m^2,
    crank-side viscous friction in N m s/rad. Refused when built (``ValueError`` naming
    the lengths) unless it is a Grashof crank-rocker whose crank is the shortest link
    (Sec. 2.3): ``s + l < p + q`` (strict; equality folds flat), so that the crank turns
    fully while the rocker oscillates."""

    crank_length: float
    rocker_length: float
    ground_length: float
    coupler_length: float
    crank_inertia: float
    crank_damping: float

    def __post_init__(self) -> None:
        super().__post_init__()
        a, b, c, d = self.crank_length, self.coupler_length, self.rocker_length, \
            self.ground_length
        names = f"crank {a} m, coupler {b} m, rocker {c} m, ground {d} m"
        s, p, q, ll = sorted((a, b, c, d))
        if ll >= s + p + q:
            raise ValueError(f"linkage cannot assemble (longest link >= sum of others): {names}")
        if s + ll >= p + q:
            raise ValueError(f"not a Grashof linkage (s + l = {s + ll:g} m >= p + q = "
                             f"{p + q:g} m), no link turns fully: {names}")
        if a != s:
            raise ValueError("Grashof, but the crank is not the shortest link, so this is not "
                             f"a crank-rocker: {names}")


@dataclass(frozen=True)
class Load(_Section):
    """Oscillating load on the rocker: inertia in kg m^2, viscous friction in N m s/rad."""

    inertia: float
    damping: float


@dataclass(frozen=True)
class SpringHardware(_Section):
    """The adaptive-spring prototype: rotor inertia in kg m^2 (Table 1)."""

    prototype_rotor_inertia: float


@dataclass(frozen=True)
class Magnet(_Section):
    """Eq. 6 constants: density in kg/m^3, energy density in J/m^3, utilisation (-)."""

    density: float
    energy_density: float
    utilisation: float


@dataclass(frozen=True)
class Setup:
    """All of Table 1 (and the Eq. 6 constants), SI units.

    ``table``: a general periodic load (:class:`~ams.core.loads.TableLoad`) that takes
    the place of the four-bar and its rocker load in the drivetrain model (then only
    ``linkage.crank_inertia`` and ``linkage.crank_damping``, the drive shaft's own
    inertia and viscous friction, are used of ``linkage``, and ``load`` is not used);
    ``coulomb``: smooth Coulomb friction on the drive shaft
    (:class:`~ams.core.loads.Coulomb`). Both None for the paper's test setup."""

    motor: Motor
    linkage: Linkage
    load: Load
    spring: SpringHardware
    magnet: Magnet
    table: TableLoad | None = None
    coulomb: Coulomb | None = None

    def __post_init__(self) -> None:
        kinds = {"motor": Motor, "linkage": Linkage, "load": Load, "spring": SpringHardware,
                 "magnet": Magnet}
        for name, kind in kinds.items():
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"setup.{name} must be a {kind.__name__}, "
                                f"got {getattr(self, name)!r}")
        for name, kind in (("table", TableLoad), ("coulomb", Coulomb)):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), kind):
                raise TypeError(f"setup.{name} must be None or a {kind.__name__}, "
                                f"got {getattr(self, name)!r}")


def _build(cls: type, table: dict, where: str):
    names = {f.name for f in fields(cls)}
    missing = names - table.keys()
    extra = table.keys() - names
    if missing or extra:
        raise ValueError(
            f"{where}: missing keys {sorted(missing)}, unknown keys {sorted(extra)}"
        )
    values = {}
    for name in names:
        values[name] = check_number(f"{where}.{name}", table[name],
                                    allow_zero=name in NON_NEGATIVE,
                                    at_most=1.0 if name in FRACTIONS else None)
    return cls(**values)


def load_setup(path: str | Path | None = None) -> Setup:
    """Load Table 1 from a TOML file (default ``data/params/setup.toml``).

    Raises ``ValueError`` naming the file, section and key for a missing, unknown,
    non-numeric, non-finite or wrong-sign value (damping may be zero, a fraction must be
    in (0, 1], every other number must be positive).
    """
    path = Path(path) if path is not None else SETUP_TOML
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    sections = {
        "motor": Motor,
        "linkage": Linkage,
        "load": Load,
        "spring": SpringHardware,
        "magnet": Magnet,
    }
    for key in sections:
        if key not in raw:
            raise ValueError(f"{path}: section [{key}] is missing")
    return Setup(**{k: _build(cls, raw[k], f"{path.name} [{k}]")
                    for k, cls in sections.items()})


@cache
def default_setup() -> Setup:
    """Table 1 as shipped in ``data/params/setup.toml`` (loaded once)."""
    return load_setup()


def setup_or_default(setup: Setup | None) -> Setup:
    """``setup`` itself, or Table 1 as shipped (:func:`~ams.core.default_setup`) if it is None."""
    if setup is None:
        return default_setup()
    check_instance("setup", setup, Setup)
    return setup
