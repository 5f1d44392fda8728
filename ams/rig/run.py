"""One run of the simulated rig: plant (:mod:`ams.rig.plant`) + encoder + the 4 kHz
controller (:mod:`ams.rig.controller`), through the package's zero-order-hold
simulator (:mod:`ams.drivetrain.sim`), and the measurements as on the rig (Sec. 5.2): the
measured torque (feed-forward + feedback, after saturation), the measured speed
(the drive's estimate), and the energy of Eq. 9,

    E = Ts sum_k T_k omega_k + Ts (R / K^2) sum_k T_k^2,

with T_k the measured torque and omega_k the mean speed over sample k from the
logged encoder counts, ``(c_{k+1} - c_k) 2 pi / (CPR Ts)``, so that the first
term is the work of the held torque, ``sum_k T_k (theta_{k+1} - theta_k)``, to
one count. (The drive's filtered estimate lags; with it the mechanical term of a
benchmark cycle comes out about 5 % low.)

The plant also integrates its true motor work and losses, so every run carries
its own energy-balance check. SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core import limits, metrics
from ..core.checks import check_bool, check_instance, check_integer, check_number, check_vector
from ..core.params import Setup, default_setup
from ..drivetrain import sim
from . import plant
from .controller import PIGains, SpeedController, design_gains
from .encoder import Encoder
from .model_link import EXPERIMENT_TORQUE_LIMIT
from .plant import Mismatches

#: Speed-loop crossover (Hz) and the inertia it is designed for (kg m^2): motor +
#: crank + spring rotor + the load at a mid transmission ratio (r^2 ~ 0.15). The paper
#: gives no bandwidth but says the benchmark's peak torque reaches the motor's 28.7 N m
#: at the higher speeds (Sec. 5.2); 25 Hz is the smallest crossover on a 5 Hz grid at
#: which the benchmark at 600 RPM saturates on the rig with its mismatches (at 20 Hz its
#: peak stays near 27 N m; pinned by tests/rig/test_rig_defaults.py).
DEFAULT_BANDWIDTH = 25.0
NOMINAL_INERTIA = 0.012


#: Largest speed (rad/s, about 95,000 RPM) a reference may ask of the rig: far above any
#: drive of this kind; a larger value is a unit slip (RPM or deg/s given as rad/s).
MAX_SPEED = 1e4
#: Largest torque (N m) a feed-forward or linearisation torque may have: a unit slip
#: guard far above the drive (28.7 N m peak).
MAX_TORQUE = 1e4


@dataclass(frozen=True)
class RigSettings:
    """Controller and sampling of the rig: ``rate`` (Hz, Sec. 2.3: 4000), RK4
    ``substeps`` per sample, encoder ``cpr`` (8192), speed-filter ``cutoff`` (Hz),
    the PI ``gains``, the drive's ``torque_limit`` (N m, 28.7) and the plant
    ``mismatches``; checked when built (the cutoff below the Nyquist frequency)."""

    rate: float = 4000.0
    substeps: int = 8
    cpr: int = 8192
    cutoff: float = 150.0
    gains: PIGains = field(default_factory=lambda: design_gains(DEFAULT_BANDWIDTH,
                                                                NOMINAL_INERTIA))
    torque_limit: float = EXPERIMENT_TORQUE_LIMIT
    mismatches: Mismatches = field(default_factory=Mismatches)

    def __post_init__(self) -> None:
        for name, value in (("rate (Hz)", self.rate), ("cutoff (Hz)", self.cutoff),
                            ("torque_limit (N m)", self.torque_limit)):
            check_number(name, value)
        for name, count, high in (("substeps", self.substeps, 1024),
                                  ("cpr (counts per revolution)", self.cpr, 2**31)):
            check_integer(name, count, low=1, high=high)
        parts: tuple[tuple[str, object, type], ...] = (
            ("gains", self.gains, PIGains), ("mismatches", self.mismatches, Mismatches))
        for name, part, kind in parts:
            check_instance(name, part, kind)
        if not self.cutoff < 0.5 * self.rate:
            raise ValueError(f"cutoff must be in (0, Nyquist = 0.5 rate = "
                             f"{0.5 / self.sample_time} Hz), got {self.cutoff!r} (rate = "
                             f"{self.rate!r} Hz)")

    @property
    def sample_time(self) -> float:
        """Controller sample time in s."""
        return 1.0 / self.rate


@dataclass
class RigRun:
    """Measurements of one run: ``time`` (n+1,) s; ``omega_ref``, ``omega_meas``
    (estimate), ``torque`` (measured command), ``feedforward`` (n,) at the samples;
    ``omega_true`` (n+1,) the motor's true speed; figures of merit (N m, J):
    ``rms``, ``peak``, ``energy`` (Eq. 9 from the measurements) and its terms;
    ``work_true`` (the plant's motor work, J) and ``balance_error`` (its energy
    balance, fraction of the work); ``saturation_fraction`` (share of samples at
    the torque limit)."""

    time: np.ndarray
    omega_ref: np.ndarray
    omega_meas: np.ndarray
    omega_true: np.ndarray
    torque: np.ndarray
    feedforward: np.ndarray
    rms: float
    peak: float
    energy: float
    energy_mechanical: float
    energy_electrical: float
    work_true: float
    balance_error: float
    saturation_fraction: float


def run_rig(reference: np.ndarray, feedforward: np.ndarray, design: tuple[float, float],
            settings: RigSettings | None = None, setup: Setup | None = None,
            feedback: bool = True) -> RigRun:
    """Run the rig once: speed ``reference`` (rad/s) and ``feedforward`` torque (N m)
    at the controller rate, spring unit angles ``design`` (rad); ``feedback=False``
    applies the feed-forward alone (open loop, still saturated)."""
    reference = check_vector("reference (rad/s)", reference, bound=MAX_SPEED)
    feedforward = check_vector("feedforward (N m)", feedforward, size=reference.size,
                               bound=MAX_TORQUE)
    design = tuple(check_vector("design (rad)", design, size=2))
    for name, value, kind in (("settings", settings, RigSettings), ("setup", setup, Setup)):
        if value is not None:
            check_instance(name, value, kind)
    check_bool("feedback", feedback)
    st = settings if settings is not None else RigSettings()
    regime = float(np.max(np.abs(reference)))
    if feedback and regime > 0:  # the speed loop reads the encoder (a held reference: no speed)
        limits.check_encoder(st.cpr, st.rate, regime)
    s = setup if setup is not None else default_setup()
    ref = np.asarray(reference, dtype=float)
    ff = np.asarray(feedforward, dtype=float)
    n = ref.size
    ts = st.sample_time
    m = st.mismatches
    h_max = plant.max_substep(m, float(np.max(np.abs(ref))) * 1.2 + 1.0, s)
    if ts / st.substeps > h_max:
        raise ValueError(f"rate = {st.rate} Hz with {st.substeps} substeps gives an RK4 step of "
                         f"{ts / st.substeps:.3g} s; at the reference's largest speed "
                         f"({np.max(np.abs(ref)):.3g} rad/s) the plant needs <= {h_max:.3g} s: "
                         "lower the reference or raise the rate or the substeps")
    gains = st.gains if feedback else PIGains(0.0, 0.0, st.gains.tracking_time)
    ctrl = SpeedController(gains, ref, ff, ts, st.torque_limit, Encoder(st.cpr), st.cutoff)
    enc = ctrl.estimator.encoder
    noise = (np.random.default_rng(m.seed).normal(0.0, m.noise_std, n).tolist() if m.ripple
             else [0.0] * n)

    def drive(k: int, y: np.ndarray) -> float:
        return ctrl(k, y) + noise[k]

    def measure(x: np.ndarray) -> np.ndarray:
        return np.array([enc.count(x[0])])

    par = plant.plant_parameters(design, m)
    rhs = plant.plant_rhs(m.compliance, s)
    x0 = plant.initial_state(m.compliance)
    out = sim.simulate(rhs, x0, ts, p=par, steps=n, controller=drive, measure=measure,
                       substeps=st.substeps)
    x = out.states
    work, loss = x[-1, -2], x[-1, -1]
    stored = plant.stored_energy(x[[0, -1], :-2], par, s)
    balance = abs(work - loss - (stored[1] - stored[0])) / max(abs(work), 1e-12)
    counts = enc.counts(x[:, 0])
    omega_counts = np.diff(counts) * enc.resolution / ts
    en = metrics.energy(ctrl.torque, omega_counts, ts, s.motor.resistance,
                        s.motor.torque_constant)
    return RigRun(
        time=out.time, omega_ref=ref, omega_meas=ctrl.speed.copy(), omega_true=x[:, 1].copy(),
        torque=ctrl.torque.copy(), feedforward=ff, rms=metrics.rms(ctrl.torque),
        peak=metrics.peak(ctrl.torque), energy=en.total, energy_mechanical=en.mechanical,
        energy_electrical=en.electrical, work_true=float(work), balance_error=float(balance),
        saturation_fraction=float(np.mean(ctrl.saturated)))
