"""Physical plausibility limits of the inputs, one set shared by the library's objects
and the file readers (a machine file, a load table, a B-H curve all meet the same rule).

Each check raises ``ValueError`` (or warns) with the physical reason, naming the value,
its unit and the bound:

* **Sampling** (:func:`check_sampling`). A crank at ``rpm`` sampled every ``Ts`` seconds
  has ``60 / (rpm Ts)`` samples per revolution; a harmonic of order ``k`` of the crank
  angle (the spring's order, the load table's highest harmonic) then has ``60 / (rpm Ts
  k)`` samples per period. Fewer than 2 cannot represent it at all (the sampling theorem:
  C. E. Shannon, "Communication in the presence of noise", Proc. IRE 37(1), 1949,
  pp. 10-21; H. Nyquist, "Certain topics in telegraph transmission theory", Trans. AIEE
  47, 1928): refused. Fewer than :data:`SAMPLES_PER_PERIOD` (a stated margin of 5 times
  the Nyquist rate, chosen here: 10 samples per period keep the zero-order-hold torque's
  lag of half a sample at 18 degrees of the harmonic; G. F. Franklin, J. D. Powell,
  M. Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, in their chapter on
  sample-rate selection, advise still faster sampling of a closed loop): a warning.
* **Harmonic fit** (:func:`check_fit`). The OCP sees a load table only through its
  truncated Fourier series; a table the series misses by more than
  :data:`FIT_RESIDUAL_SHARE` of its range (not periodic over the revolution, or with
  detail finer than the harmonics kept) is refused, naming the worst row.
* **Magnetisation** (:data:`MAX_POLARISATION`). A soft iron's polarisation ``J = B -
  mu0 H`` saturates below 2.45 T (iron-cobalt, the highest of any soft magnetic alloy;
  R. M. Bozorth, *Ferromagnetism*, Van Nostrand 1951; J. M. D. Coey, *Magnetism and
  Magnetic Materials*, Cambridge 2010); a B-H curve above 2.5 T is not in tesla, or its
  columns are swapped.
* **Encoder resolution** (:func:`check_encoder`). A drive estimating speed from the
  difference of an incremental encoder's count over one sample (the "M method" of
  speed measurement: T. Ohmae, T. Matsuda, K. Kamiyama, M. Tachikawa, "A
  microprocessor-controlled high-accuracy wide-range speed regulator for motor drives",
  IEEE Trans. Ind. Electron. 29(3), 1982, pp. 207-211) sees ``omega cpr / (2 pi rate)``
  counts per sample at speed ``omega``; its speed step is one count per sample, a share
  ``1 / counts`` of the speed. Below :data:`MIN_COUNTS_PER_SAMPLE` at the run's regime
  speed (its largest reference speed; a run from rest passes through lower speeds on
  its ramps) the step exceeds the speed itself, most samples read zero counts and the
  speed loop acts on quantisation noise: refused.
* **Resources** (:data:`MAX_STARTS`, :data:`MAX_TABLE_ROWS`, :data:`MAX_AMPLITUDE`): bounds
  of what a run can finish in minutes, named in the messages.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

#: Fewest samples per period of the highest harmonic without a warning (5 x Nyquist).
SAMPLES_PER_PERIOD = 10
#: Fewest samples per period of any harmonic at all (the Nyquist rate).
NYQUIST = 2
#: Largest share of its range by which a table's Fourier fit may miss a sample.
FIT_RESIDUAL_SHARE = 0.10
#: Largest saturation polarisation J = B - mu0 H of a soft iron, T.
MAX_POLARISATION = 2.5
#: Fewest encoder counts per controller sample at a run's regime speed (one count: the
#: speed estimate's step no larger than the speed).
MIN_COUNTS_PER_SAMPLE = 1.0
#: Largest multistart count of an OCP (each start is one NLP solve of seconds).
MAX_STARTS = 1000
#: Largest number of rows of a load table (one revolution; the fit costs O(n log n),
#: the OCP only sees the harmonics, so more rows add no information).
MAX_TABLE_ROWS = 100_000
#: Largest spring amplitude, N m (a unit of the paper has 8.8 N m; 1e5 N m is a
#: ship's crankshaft, a larger value is a unit slip).
MAX_AMPLITUDE = 1e5


def samples_per_period(rpm: float, sample_time: float, order: int) -> float:
    """Samples per period of the harmonic ``order`` of a crank at ``rpm`` (RPM) sampled
    every ``sample_time`` s: ``60 / (rpm Ts order)``."""
    return 60.0 / (rpm * sample_time * order)


def check_sampling(rpm: float, sample_time: float, orders: Sequence[tuple[str, int]],
                   where: str = "", margin: bool = True) -> None:
    """Refuse (``ValueError``) a sampling below the Nyquist rate of any harmonic in
    ``orders`` (pairs of what it is and its order, e.g. ``("spring order", 2)``); with
    ``margin``, warn (``RuntimeWarning``) below :data:`SAMPLES_PER_PERIOD` per period (see
    the module text). The margin applies to the spring's order, the harmonic the design
    shapes; a load table's highest kept harmonic (a small correction) need only be below
    the Nyquist rate. ``where`` prefixes the message (a file name)."""
    if not orders:
        return
    what, order = max(orders, key=lambda o: o[1])
    per_period = samples_per_period(rpm, sample_time, order)
    per_rev = 60.0 / (rpm * sample_time)
    text = (f"{where}sample_time = {sample_time:g} s at rpm = {rpm:g} (RPM) gives "
            f"{per_rev:.3g} samples per revolution, {per_period:.3g} per period of the {what} "
            f"{order}")
    if per_period < NYQUIST:
        raise ValueError(f"{text}: below the Nyquist rate of {NYQUIST} per period, the "
                         "harmonic aliases and the answer means nothing; use sample_time < "
                         f"{60.0 / (rpm * order * NYQUIST):.3g} s (<= "
                         f"{60.0 / (rpm * order * SAMPLES_PER_PERIOD):.3g} s for "
                         f"{SAMPLES_PER_PERIOD} samples per period)")
    if margin and per_period < SAMPLES_PER_PERIOD:
        warnings.warn(f"{text}: fewer than {SAMPLES_PER_PERIOD} (5 x Nyquist), the torque "
                      "and the RMS are inaccurate; use sample_time <= "
                      f"{60.0 / (rpm * order * SAMPLES_PER_PERIOD):.3g} s",
                      RuntimeWarning, stacklevel=3)


def check_fit(name: str, samples: np.ndarray, fit: np.ndarray, harmonics: int,
              where: str = "") -> None:
    """Refuse a table column whose Fourier fit ``fit`` (same grid) misses ``samples`` by
    more than :data:`FIT_RESIDUAL_SHARE` of their range, naming the worst row (0-based
    sample index and its angle ``2 pi k / n`` in rad)."""
    y = np.asarray(samples, dtype=float)
    span = float(np.ptp(y))
    if span == 0:
        return
    miss = np.abs(np.asarray(fit, dtype=float) - y)
    k = int(np.argmax(miss))
    share = float(miss[k]) / span
    if share > FIT_RESIDUAL_SHARE:
        raise ValueError(
            f"{where}table {name}: its Fourier fit with harmonics = {harmonics} misses row "
            f"{k} (angle {2 * np.pi * k / y.size:.4g} rad, value {y[k]:.4g}) by "
            f"{100 * share:.0f} % of the column's range (at most "
            f"{100 * FIT_RESIDUAL_SHARE:.0f} % accepted): the load is not periodic over one "
            "revolution (its last row does not lead back to its first) or has detail finer "
            "than the harmonics; the OCP would optimise another load")


def check_polarisation(name: str, b: np.ndarray, h: np.ndarray, mu0: float) -> None:
    """Refuse a B-H curve whose polarisation ``B - mu0 H`` exceeds :data:`MAX_POLARISATION`
    (B in T, H in A/m), naming the point."""
    j = np.asarray(b, dtype=float) - mu0 * np.asarray(h, dtype=float)
    k = int(np.argmax(j))
    if j[k] > MAX_POLARISATION:
        raise ValueError(
            f"B-H curve {name!r}: point {k} (B, H) = ({b[k]:g} T, {h[k]:g} A/m) has a "
            f"polarisation B - mu0 H = {j[k]:.4g} T, above the {MAX_POLARISATION:g} T no soft "
            "iron reaches (Fe-Co saturates at 2.45 T): B is not in tesla, or the columns are "
            "swapped (expected B in T first, then H in A/m)")


def check_count(name: str, value: int, bound: int, why: str) -> None:
    """Refuse a count above ``bound``, naming the bound and ``why`` it exists."""
    if value > bound:
        raise ValueError(f"{name} = {value!r} is above the bound {bound:g} ({why})")


def counts_per_sample(speed: float, cpr: int, rate: float) -> float:
    """Encoder counts per sample at ``speed`` (rad/s) for ``cpr`` counts per revolution
    read at ``rate`` (Hz): ``|omega| cpr / (2 pi rate)``."""
    return abs(speed) * cpr / (2 * np.pi * rate)


def check_encoder(cpr: int, rate: float, speed: float) -> None:
    """Refuse an encoder of ``cpr`` counts per revolution read at ``rate`` Hz that gives
    fewer than :data:`MIN_COUNTS_PER_SAMPLE` counts per sample at the regime ``speed``
    (rad/s; see the module text)."""
    counts = counts_per_sample(speed, cpr, rate)
    if counts < MIN_COUNTS_PER_SAMPLE:
        need = int(np.ceil(MIN_COUNTS_PER_SAMPLE * 2 * np.pi * rate / abs(speed)))
        raise ValueError(
            f"cpr = {cpr!r} (counts per revolution) read at rate = {rate:g} Hz gives "
            f"{counts:.3g} counts per sample at the run's regime speed {abs(speed):.4g} rad/s, "
            f"fewer than {MIN_COUNTS_PER_SAMPLE:g}: the speed estimate's step of one count per "
            "sample is larger than the speed, most samples read no count and the speed loop "
            f"acts on quantisation noise; use cpr >= {need} (the paper's rig: 8192)")
