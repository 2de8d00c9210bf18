"""Tendon fatigue of ``tlp_env/StationKeeping-v2``: rainflow-counted top-tension cycles and
a DNV-RP-C203 S-N curve, with Palmgren-Miner summation.

* :class:`SNCurve` — a bilinear S-N curve ``log10 N = log10 a - m log10(S)``, stress ranges
  in MPa; :data:`DNV_E_SEAWATER_CP` is DNV-RP-C203 curve E in seawater with cathodic
  protection (Table 2-2: ``m1 = 3, log a1 = 11.610`` for ``N <= 1e6``, ``m2 = 5, log a2 =
  15.350`` above; no fatigue limit in seawater), the class of a tendon pipe's girth butt
  weld welded from both sides (docs/env.md, v2, "Fatigue").
* :class:`TendonFatigue` — the stress of a tendon from its axial tension (``T / A``, times the
  stress concentration factor and DNV-RP-C203's thickness correction ``(t / t_ref)^k``) and
  the damage of each rainflow cycle.
* :class:`RainflowDamage` — counts cycles incrementally over an episode, in windows: the
  counting itself is :func:`fatpack.find_rainflow_cycles` (the four-point method, which
  returns the closed cycles and the residue); the residue carries over to the next window,
  so the cycles counted over the windows are those of the whole series, and the residue
  left at the episode's end is counted as half cycles (the usual closing of a finite
  record, as ASTM E1049-85 does).

Needs ``fatpack`` (the ``env`` extra): a small, maintained, numpy-only library whose
rainflow routine returns the residue, which is what counting window by window needs (the
``rainflow`` package counts a whole series at once; the tests use it as the independent
reference).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["DNV_E_SEAWATER_CP", "RainflowDamage", "SNCurve", "TendonFatigue", "reversals"]


@dataclass(frozen=True)
class SNCurve:
    """A bilinear S-N curve: ``N(S) = a1 S^-m1`` for ``N <= n_knee``, ``a2 S^-m2`` above.

    Attributes
    ----------
    name : str
        What it is (standard, class, environment).
    m1, log_a1 : float
        Slope [-] and ``log10`` intercept (S in MPa) for ``N <= n_knee``.
    m2, log_a2 : float
        The same for ``N > n_knee``.
    n_knee : float
        Cycles at the change of slope [-].
    """

    name: str
    m1: float
    log_a1: float
    m2: float
    log_a2: float
    n_knee: float = 1e6

    @property
    def knee_stress(self) -> float:
        """Stress range at the change of slope [MPa]."""
        return 10.0 ** ((self.log_a1 - math.log10(self.n_knee)) / self.m1)

    def cycles_to_failure(self, stress_range: float) -> float:
        """``N(S)`` [-] of one stress range [MPa] (> 0)."""
        log_s = math.log10(stress_range)
        if stress_range >= self.knee_stress:
            return 10.0 ** (self.log_a1 - self.m1 * log_s)
        return 10.0 ** (self.log_a2 - self.m2 * log_s)

    def damage(self, stress_range: np.ndarray, count: np.ndarray) -> float:
        """Miner's sum ``sum(count / N(stress_range))`` [-] (stress ranges in MPa; a zero
        range does no damage)."""
        s = np.asarray(stress_range, dtype=float)
        c = np.asarray(count, dtype=float)
        ok = s > 0.0
        s, c = s[ok], c[ok]
        if not s.size:
            return 0.0
        log_s = np.log10(s)
        log_n = np.where(s >= self.knee_stress, self.log_a1 - self.m1 * log_s,
                         self.log_a2 - self.m2 * log_s)
        return float(np.sum(c * 10.0 ** (-log_n)))


DNV_E_SEAWATER_CP = SNCurve("DNV-RP-C203 E, seawater with cathodic protection",
                            m1=3.0, log_a1=11.610, m2=5.0, log_a2=15.350)
"""DNV-RP-C203 (2016) Table 2-2, curve E in seawater with cathodic protection."""


@dataclass(frozen=True)
class TendonFatigue:
    """Fatigue of a tendon's girth weld from its axial tension.

    Attributes
    ----------
    area : float
        Steel cross-section ``A`` [m^2] (stress = tension / A).
    thickness : float
        Wall thickness ``t`` [m] (thickness correction ``(t / t_ref)^k`` for ``t > t_ref``).
    curve : SNCurve
        The S-N curve.
    scf : float
        Stress concentration factor [-] (girth-weld misalignment).
    t_ref : float
        Reference thickness [m] (25 mm for welds, DNV-RP-C203 sec. 2.4.3).
    k : float
        Thickness exponent [-] (0.20 for a butt weld made from both sides, DNV-RP-C203
        Table 2-7).
    """

    area: float
    thickness: float
    curve: SNCurve = DNV_E_SEAWATER_CP
    scf: float = 1.0
    t_ref: float = 0.025
    k: float = 0.20

    @property
    def stress_per_newton(self) -> float:
        """Hot-spot stress per newton of tension [MPa/N]: ``SCF (t/t_ref)^k / A / 1e6``."""
        thick = max(1.0, self.thickness / self.t_ref) ** self.k
        return self.scf * thick / self.area / 1e6

    def damage(self, tension_range: np.ndarray, count: np.ndarray) -> float:
        """Miner's damage [-] of ``count`` cycles of tension range ``tension_range`` [N]."""
        return self.curve.damage(np.asarray(tension_range) * self.stress_per_newton, count)

    def damage_of_ranges(self, tension_ranges: Any, count: float = 1.0) -> float:
        """Miner's damage [-] of ``count`` cycles of each tension range [N] (a few: a plain
        loop)."""
        k, curve = self.stress_per_newton, self.curve
        return sum(count / curve.cycles_to_failure(r * k) for r in tension_ranges if r > 0.0)


def reversals(y: Any) -> list[float]:
    """The turning points of the sequence ``y`` (peaks and valleys, exact values), with its
    first and last point: repeated values and points inside a monotonic run are dropped.
    This is the peak-valley filter that precedes counting (fatpack's own
    ``find_reversals`` bins the values into classes first, which would quantise the
    ranges). A plain loop: the windows are a few tens of points."""
    out: list[float] = []
    for v in y:
        v = float(v)
        if not out:
            out.append(v)
        elif v != out[-1]:
            if len(out) >= 2 and (out[-1] - out[-2]) * (v - out[-1]) > 0.0:
                out[-1] = v  # the run goes on: the last point was not a turning point
            else:
                out.append(v)
    return out


class RainflowDamage:
    """Fatigue damage of a tension history counted window by window.

    :meth:`add` appends one sample [N]; every ``window`` samples (and on :meth:`close`) the
    samples since the last count are counted with the carried residue; :meth:`close` also
    counts the residue as half cycles. The damages are :class:`TendonFatigue`'s.

    Parameters
    ----------
    fatigue : TendonFatigue
        The tendon's S-N model.
    window : int
        Samples per count (>= 1).
    """

    def __init__(self, fatigue: TendonFatigue, window: int) -> None:
        import fatpack  # the env extra

        self._count_cycles = fatpack.find_rainflow_cycles
        self.fatigue = fatigue
        self.window = max(1, int(window))
        self.reset(None)

    def reset(self, first: float | None) -> None:
        """Start a history (``first``: its first sample [N], or None)."""
        self._residue: list[float] = []
        self._buffer: list[float] = [] if first is None else [float(first)]
        self._pending = 0
        self._closed_flag = False
        #: Damage of the cycles counted so far [-]: the closed cycles, and after
        #: :meth:`close` the residue's half cycles too (the whole history).
        self.total = 0.0

    def add(self, sample: float) -> float:
        """Append a sample [N]; the damage [-] of the cycles closed by this call (non-zero
        only when a window completes)."""
        if sample == sample:  # a NaN sample (a broken state) is not a tension
            self._buffer.append(float(sample))
        self._pending += 1
        if self._pending >= self.window:
            return self._count()
        return 0.0

    def close(self) -> float:
        """Count what is pending and the residue as half cycles: the damage [-] added by
        this call. Idempotent (0 when called again)."""
        if self._closed_flag:
            return 0.0
        new = self._count()
        r = self._residue
        half = self.fatigue.damage_of_ranges([abs(b - a) for a, b in itertools.pairwise(r)], 0.5)
        self.total += half
        self._closed_flag = True
        return new + half

    def _count(self) -> float:
        self._pending = 0
        if not self._buffer:
            return 0.0
        rev = reversals(self._residue + self._buffer)
        self._buffer = []
        if len(rev) >= 4:
            cycles, residue = self._count_cycles(rev)
            self._residue = residue.tolist()
        else:
            cycles, self._residue = (), rev
        if not len(cycles):
            return 0.0
        new = self.fatigue.damage_of_ranges([abs(b - a) for a, b in cycles])
        self.total += new
        return new
