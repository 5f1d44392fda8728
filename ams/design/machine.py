"""The machine file of ``python -m ams design``: a TOML description of a user's
machine (mechanism, drive, motor, operating envelope, spring options), validated
into a :class:`Machine` before any expensive work.

Every key, its unit and its rule is in ``SCHEMA`` (documented in the README's
"Design your own machine"). A missing key, an unknown key, a value of the wrong type
or sign, or a value that looks like a unit slip (millimetres for metres, degrees for
radians, percent for a fraction, ...) raises :class:`MachineFileError` naming the
key, the value and the expected unit. A table load (``[mechanism] kind = "table"``)
is read from a CSV file next to the machine file with the header
``angle,inertia,torque,damping`` (rad, kg m^2, N m, N m s/rad) on the uniform grid
``2 pi k / n`` of one revolution (:mod:`ams.core.loads`).
"""

from __future__ import annotations

import dataclasses
import io
import math
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core import limits
from ..core import loads as mech
from ..core.files import UserFileError, read_text
from ..core.params import Linkage, Load, Motor, Setup, default_setup
from ..ocp import OcpConfig, SpeedBounds
from ..springs.kinds import NoSpring, SpringKind

NUM, INT, STR, BOOL, NUMS = "number", "integer", "string", "true or false", "list of numbers"
# key: (type, unit, rule, slip) -- rule: "+" > 0, "0+" >= 0, "frac" in [0, 1), "sign" +-1,
# "any"; slip: (limit above which the value looks like another unit, that unit) or None.
SCHEMA: dict[str, dict[str, tuple]] = {
    "machine": {"name": (STR, "-", "any", None), "description": (STR, "-", "any", None)},
    "mechanism": {
        "kind": (STR, '"fourbar" or "table"', "any", None),
        "crank_length": (NUM, "m", "+", (5.0, "mm")),
        "rocker_length": (NUM, "m", "+", (5.0, "mm")),
        "ground_length": (NUM, "m", "+", (5.0, "mm")),
        "coupler_length": (NUM, "m", "+", (5.0, "mm")),
        "load_inertia": (NUM, "kg m^2", "+", (1e3, "g m^2 or kg cm^2")),
        "load_damping": (NUM, "N m s/rad", "0+", None),
        "branch": (INT, "+1 or -1", "sign", None),
        "direction": (INT, "+1 or -1", "sign", None),
        "table": (STR, "CSV file name, relative to the machine file", "any", None),
        "harmonics": (INT, "-", "+", None),
    },
    "drive": {
        "inertia": (NUM, "kg m^2", "+", (1e3, "g m^2 or kg cm^2")),
        "viscous": (NUM, "N m s/rad", "0+", None),
        "coulomb": (NUM, "N m", "0+", None),
        "coulomb_speed": (NUM, "rad/s", "+", None),
    },
    "motor": {
        "peak_torque": (NUM, "N m", "+", None),
        "nominal_torque": (NUM, "N m", "+", None),
        "torque_constant": (NUM, "N m/A", "+", (100.0, "mN m/A")),
        "resistance": (NUM, "ohm", "+", (1e3, "milliohm")),
        "inertia": (NUM, "kg m^2", "+", (1e2, "g m^2 or kg cm^2")),
    },
    "envelope": {
        "rpm": (NUMS, "RPM (revolutions per minute)", "+", (2e4, "rad/min or a typo")),
        "theta_init": (NUMS, "rad", "any", (2 * math.pi + 1e-9, "degrees")),
        "revolutions": (NUM, "revolutions", "+", None),
        "tolerance": (NUM, "fraction of the mean speed", "frac", None),
        "sample_time": (NUM, "s", "+", (0.05, "ms")),
        "torque_limit": (NUM, "N m", "+", None),
        "weights": (NUMS, "-", "0+", None),
    },
    "spring": {
        "order": (INT, "-", "+", None),
        "sine": (BOOL, "-", "any", None),
        "adaptive": (BOOL, "-", "any", None),
        "unit_amplitude": (NUM, 'N m, or "size"', "+", (1e3, "N mm")),
        "size_candidates": (NUMS, "N m", "+", (1e3, "N mm")),
    },
}
#: Keys that may be left out, with their meaning when they are.
OPTIONAL = {("machine", "description"): "", ("envelope", "weights"): None,
            ("spring", "size_candidates"): None}
MECHANISM_KEYS = {"fourbar": ("kind", "crank_length", "rocker_length", "ground_length",
                              "coupler_length", "load_inertia", "load_damping", "branch",
                              "direction"),
                  "table": ("kind", "table", "harmonics")}


class MachineFileError(ValueError):
    """A machine file breaks the schema; the message names file, key, value and unit."""


class MachineUnsolvable(ValueError):
    """A well-formed machine file whose machine no motor torque within its limit can
    drive (a necessary condition fails; ``python -m ams design`` exits 1)."""


@dataclass(frozen=True)
class Machine:
    """A validated machine file: ``setup`` (the drivetrain's parameters, SI units),
    the envelope ``rpm`` (RPM) x ``theta_init`` (rad) with ``weights``, the OCP
    settings (``revolutions``, ``tolerance``, ``sample_time`` in s, ``torque_limit``
    in N m, ``branch``, ``direction``) and the spring options (``order``, ``sine``,
    ``adaptive``, ``unit_amplitude`` in N m or None to size it over
    ``size_candidates``)."""

    name: str
    description: str
    path: str
    kind: str
    setup: Setup
    rpm: tuple[float, ...]
    theta_init: tuple[float, ...]
    weights: tuple[float, ...]
    revolutions: float
    tolerance: float
    sample_time: float
    torque_limit: float
    branch: int
    direction: int
    order: int
    sine: bool
    adaptive: bool
    unit_amplitude: float | None
    size_candidates: tuple[float, ...]


def _fail(path: Path, section: str, key: str, value: object, expected: str) -> None:
    raise MachineFileError(f"{path.name}: [{section}] {key} = {value!r}: expected {expected}")


def _check_value(path: Path, section: str, key: str, value: Any) -> Any:
    kind, unit, rule, slip = SCHEMA[section][key]
    where = (path, section, key, value)
    if kind == STR:
        if not isinstance(value, str):
            _fail(*where, f"a string ({unit})")
        return value
    if kind == BOOL:
        if not isinstance(value, bool):
            _fail(*where, "true or false")
        return value
    if kind == "number" and key == "unit_amplitude" and value == "size":
        return None
    values = value if kind == NUMS else [value]
    if kind == NUMS and (not isinstance(value, list) or not value):
        _fail(*where, f"a non-empty list of numbers in {unit}")
    for v in values:
        ok_type = isinstance(v, int) if kind == INT else isinstance(v, int | float)
        if isinstance(v, bool) or not ok_type or not math.isfinite(v):
            _fail(*where, f"{'an integer' if kind == INT else 'finite numbers'} in {unit}")
        if (rule == "+" and v <= 0) or (rule == "0+" and v < 0) or (
                rule == "frac" and not 0 <= v < 1) or (rule == "sign" and v not in (1, -1)):
            text = {"+": "> 0", "0+": ">= 0", "frac": "in [0, 1)", "sign": "+1 or -1"}[rule]
            hint = " (a percentage? give the fraction)" if rule == "frac" and v >= 1 else ""
            _fail(*where, f"a value {text} in {unit}{hint}")
        if slip is not None and abs(v) > slip[0]:
            _fail(*where, f"{unit}; {v!r} looks like {slip[1]} (at most {slip[0]:g} expected)")
    return [float(v) for v in values] if kind == NUMS else (
        int(value) if kind == INT else float(value))


def _section(path: Path, raw: dict, section: str, keys: tuple[str, ...]) -> dict:
    if section not in raw or not isinstance(raw[section], dict):
        raise MachineFileError(f"{path.name}: section [{section}] is missing "
                               f"(keys {', '.join(keys)})")
    table = raw[section]
    unknown = sorted(set(table) - set(keys))
    if unknown:
        k = unknown[0]
        raise MachineFileError(f"{path.name}: [{section}] {k} = {table[k]!r}: unknown key; "
                               f"the keys of [{section}] are {', '.join(keys)}")
    out: dict[str, Any] = {}
    for key in keys:
        if key not in table:
            if (section, key) in OPTIONAL:
                out[key] = OPTIONAL[(section, key)]
                continue
            _, unit, _, _ = SCHEMA[section][key]
            raise MachineFileError(f"{path.name}: [{section}] {key} is missing: expected a "
                                   f"value in {unit}")
        out[key] = _check_value(path, section, key, table[key])
    return out


def read_table(path: Path, harmonics: int, shaft_inertia: float = 0.0) -> mech.TableLoad:
    """The table load of a CSV file (header ``angle,inertia,torque,damping``; rad,
    kg m^2, N m, N m s/rad) on the grid ``2 pi k / n`` of one revolution; its Fourier
    fit plus ``shaft_inertia`` (kg m^2, motor and drive shaft) must stay > 0."""
    if not path.is_file():
        raise MachineFileError(f"[mechanism] table = {path.name!r}: no such file next to the "
                               f"machine file ({path})")
    try:
        text = read_text(path, "table file")
    except UserFileError as exc:
        raise MachineFileError(str(exc)) from None
    lines = text.splitlines()
    header = lines[0].strip().replace(" ", "") if lines else ""
    if header != "angle,inertia,torque,damping":
        raise MachineFileError(f"{path.name}: header {header!r}: expected "
                               "'angle,inertia,torque,damping' (rad, kg m^2, N m, N m s/rad)"
                               f"{'; the file is empty' if not text.strip() else ''}")
    if len(lines) - 1 > limits.MAX_TABLE_ROWS:
        raise MachineFileError(f"{path.name}: {len(lines) - 1} rows: at most "
                               f"{limits.MAX_TABLE_ROWS} rows of one revolution accepted (the "
                               "OCP sees only the Fourier fit; resample the table)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty table is reported below
            data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise MachineFileError(f"{path.name}: not a table of numbers ({exc})") from None
    if data.size == 0:
        raise MachineFileError(f"{path.name}: no rows below the header: expected at least "
                               f"{mech.MIN_SAMPLES} rows of 4 numbers")
    bad = np.flatnonzero(~np.all(np.isfinite(data), axis=1) if data.shape[1] == 4
                         else np.zeros(0, dtype=bool))
    if len(bad):
        k = int(bad[0])
        raise MachineFileError(f"{path.name}: row {k + 1} below the header (line {k + 2}) is "
                               f"{data[k].tolist()!r}: expected 4 finite numbers")
    if data.shape[1] != 4 or data.shape[0] < mech.MIN_SAMPLES:
        raise MachineFileError(f"{path.name}: {data.shape[0]} rows of {data.shape[1]} columns: "
                               f"expected at least {mech.MIN_SAMPLES} rows of 4 finite numbers")
    angle = data[:, 0]
    if np.max(np.abs(angle)) > 2 * np.pi + 1e-9:
        raise MachineFileError(f"{path.name}: angle up to {np.max(angle)!r}: expected rad on "
                               "[0, 2 pi); that looks like degrees")
    if np.max(np.abs(angle - mech.grid(angle.size))) > 1e-6:
        raise MachineFileError(f"{path.name}: angle column: expected the uniform grid 2 pi k / "
                               f"n, k = 0..{angle.size - 1} (rad, 2 pi itself left out)")
    for col, name, unit in ((1, "inertia", "kg m^2"), (3, "damping", "N m s/rad")):
        low = float(np.min(data[:, col]))
        if low < 0:
            raise MachineFileError(f"{path.name}: {name} down to {low!r}: expected values "
                                   f">= 0 in {unit}")
    top = float(np.max(np.abs(data[:, 2])))
    if top > limits.MAX_AMPLITUDE:
        raise MachineFileError(f"{path.name}: torque up to {top:g}: "
                               f"expected N m, at most {limits.MAX_AMPLITUDE:g}; that looks "
                               "like N mm or a typo")
    if np.max(data[:, 1]) > 1e3:
        raise MachineFileError(f"{path.name}: inertia up to {np.max(data[:, 1])!r}: "
                               "expected kg m^2; that looks like g m^2 or kg cm^2")
    if harmonics > (angle.size - 1) // 2:
        raise MachineFileError(f"[mechanism] harmonics = {harmonics!r}: expected at most "
                               f"{(angle.size - 1) // 2} for a table of {angle.size} rows")
    try:
        table = mech.TableLoad(tuple(data[:, 1]), tuple(data[:, 2]), tuple(data[:, 3]),
                               harmonics)
    except ValueError as exc:  # the harmonic fit misses the table (rows counted from 0)
        raise MachineFileError(f"{path.name}: {exc} (row 0 is the first below the header)"
                               ) from None
    fine = mech.evaluate(table, mech.grid(8 * angle.size)).inertia + shaft_inertia
    if np.min(fine) <= 0:
        raise MachineFileError(f"{path.name}: the Fourier fit of the inertia with harmonics = "
                               f"{harmonics} plus the motor and drive inertia goes down to "
                               f"{np.min(fine):.3g} kg m^2; use more samples or harmonics")
    return table


def check_drivable(path: Path, machine: Machine) -> None:
    """A necessary condition at every speed of the envelope: over the ``revolutions`` at
    speeds within ``(1 -+ tolerance)`` of the mean, the motor (at most ``torque_limit``)
    must do the work of the Coulomb friction (at least ``T_c tanh(omega_low / omega_s)``
    per rad) and the load's net absorbed work (``-mean(T_load)`` per rad), less the most
    kinetic energy the drivetrain can give up (``J_max omega_high^2 / 2``); a spring
    gives no net work over a revolution. :class:`MachineUnsolvable` when it fails at every
    speed (a point that fails alone is reported by the design run)."""
    from ..drivetrain.model import load_inertia

    s, ocp = machine.setup, configs(machine, NoSpring(machine.order))[0]
    absorbed = 0.0 if s.table is None else max(-float(np.mean(s.table.torque)), 0.0)
    j_max = s.motor.inertia + s.linkage.crank_inertia + float(np.max(
        load_inertia(np.linspace(0.0, 2 * np.pi, 721), ocp.drivetrain(), s)))
    friction = s.coulomb.torque if s.coulomb is not None else 0.0
    angle = 2 * np.pi * machine.revolutions
    short = []
    for rpm in machine.rpm:
        w = 2 * np.pi * rpm / 60.0
        low, high = (1 - machine.tolerance) * w, (1 + machine.tolerance) * w
        lost = friction * (np.tanh(low / s.coulomb.speed) if s.coulomb is not None else 0.0)
        need = (lost + absorbed) * angle - 0.5 * j_max * high**2
        short.append(need > 1.05 * machine.torque_limit * angle)  # 5 % margin, as diagnose
    if all(short):
        raise MachineUnsolvable(
            f"{path.name}: [envelope] torque_limit = {machine.torque_limit:g} N m cannot drive "
            f"the machine at any of its speeds: the Coulomb friction ({friction:g} N m) and the "
            f"load's mean absorbed torque ({absorbed:.4g} N m) need more work over "
            f"{machine.revolutions:g} revolutions than the motor can do at its limit, even "
            "with all the drivetrain's kinetic energy; a spring gives no net work over a "
            "revolution")


def load_machine(path: str | Path) -> Machine:
    """Read and validate a machine file (see the module docstring and ``SCHEMA``)."""
    path = Path(path)
    try:
        raw = tomllib.loads(read_text(path, "machine file"))
    except UserFileError as exc:
        raise MachineFileError(str(exc)) from None
    except tomllib.TOMLDecodeError as exc:
        raise MachineFileError(f"{path.name}: not valid TOML ({exc})") from None
    unknown = sorted(set(raw) - set(SCHEMA))
    if unknown:
        raise MachineFileError(f"{path.name}: unknown section [{unknown[0]}]; the sections "
                               f"are {', '.join(SCHEMA)}")
    meta = _section(path, raw, "machine", tuple(SCHEMA["machine"]))
    for section in SCHEMA:
        if section in raw and not isinstance(raw[section], dict):
            raise MachineFileError(f"{path.name}: {section} = {raw[section]!r}: expected a "
                                   f"section [{section}] (a table of keys)")
    kind = raw.get("mechanism", {}).get("kind")
    if kind not in MECHANISM_KEYS:
        raise MachineFileError(f'{path.name}: [mechanism] kind = {kind!r}: expected "fourbar" '
                               'or "table"')
    mec = _section(path, raw, "mechanism", MECHANISM_KEYS[kind])
    drive = _section(path, raw, "drive", tuple(SCHEMA["drive"]))
    motor = Motor(**_section(path, raw, "motor", tuple(SCHEMA["motor"])))
    env = _section(path, raw, "envelope", tuple(SCHEMA["envelope"]))
    spr = _section(path, raw, "spring", tuple(SCHEMA["spring"]))
    if env["torque_limit"] > motor.peak_torque:
        _fail(path, "envelope", "torque_limit", env["torque_limit"],
              f"at most [motor] peak_torque = {motor.peak_torque:g} N m")
    points = len(env["rpm"]) * len(env["theta_init"])
    weights = env["weights"] or [1.0] * points
    if len(weights) != points or sum(weights) <= 0:
        _fail(path, "envelope", "weights", env["weights"],
              f"{points} values >= 0 (one per rpm x theta_init point, rpm-major) with a "
              "positive sum")
    if spr["adaptive"] and spr["unit_amplitude"] is None and (
            not spr["size_candidates"] or len(spr["size_candidates"]) < 2
            or np.any(np.diff(spr["size_candidates"]) <= 0)):
        _fail(path, "spring", "size_candidates", spr["size_candidates"],
              'at least two increasing amplitudes in N m when unit_amplitude = "size"')
    base = default_setup()
    linkage = base.linkage
    if kind == "fourbar":
        try:
            linkage = Linkage(mec["crank_length"], mec["rocker_length"], mec["ground_length"],
                              mec["coupler_length"], drive["inertia"], drive["viscous"])
        except ValueError as exc:  # a Linkage is a crank-rocker (checked when built)
            raise MachineFileError(f"{path.name}: [mechanism] link lengths (m): {exc}") from None
        load = Load(mec["load_inertia"], mec["load_damping"])
        table = None
    else:
        linkage = dataclasses.replace(linkage, crank_inertia=drive["inertia"],
                                      crank_damping=drive["viscous"])
        load = base.load
        table = read_table(path.parent / mec["table"], mec["harmonics"],
                           motor.inertia + drive["inertia"])
    coulomb = mech.Coulomb(drive["coulomb"], drive["coulomb_speed"]) if drive["coulomb"] else None
    setup = Setup(motor=motor, linkage=linkage, load=load, spring=base.spring, magnet=base.magnet,
                  table=table, coulomb=coulomb)
    try:  # the fastest point samples the harmonics most coarsely
        where = f"{path.name}: [envelope] "
        limits.check_sampling(max(env["rpm"]), env["sample_time"],
                              [("spring order", spr["order"])], where)
        if table is not None:
            limits.check_sampling(max(env["rpm"]), env["sample_time"],
                                  [("highest load harmonic", mec["harmonics"])], where,
                                  margin=False)
    except ValueError as exc:
        raise MachineFileError(str(exc)) from None
    machine = Machine(
        name=meta["name"], description=meta["description"], path=str(path), kind=kind,
        setup=setup, rpm=tuple(env["rpm"]), theta_init=tuple(env["theta_init"]),
        weights=tuple(weights), revolutions=env["revolutions"], tolerance=env["tolerance"],
        sample_time=env["sample_time"], torque_limit=env["torque_limit"],
        branch=mec.get("branch", 1), direction=mec.get("direction", 1), order=spr["order"],
        sine=spr["sine"], adaptive=spr["adaptive"], unit_amplitude=spr["unit_amplitude"],
        size_candidates=tuple(spr["size_candidates"] or ()))
    try:  # the OCPs of the envelope can be built (horizon, bounds), before any work
        configs(machine, NoSpring(machine.order))
    except ValueError as exc:
        raise MachineFileError(f"{path.name}: [envelope]: {exc}") from None
    check_drivable(path, machine)
    return machine


def configs(machine: Machine, spring: SpringKind) -> list[OcpConfig]:
    """The OCPs of the envelope's points (rpm-major) with ``spring``: N = round((revolutions
    + 1/2) (60 / rpm) / sample_time) intervals (the revolutions at the mean speed plus the
    ramps, as Sec. 3.3's N = 2100 at 600 RPM and Ts = 0.5 ms)."""
    out = []
    for rpm in machine.rpm:
        n = int(round((machine.revolutions + 0.5) * 60.0 / rpm / machine.sample_time))
        for th in machine.theta_init:
            out.append(OcpConfig(
                rpm=rpm, theta_init=th, spring=spring, revolutions=machine.revolutions,
                sample_time=machine.sample_time, intervals=n,
                torque_limit=machine.torque_limit,
                bounds=SpeedBounds(tolerance=machine.tolerance), branch=machine.branch,
                direction=machine.direction))
    return out
