"""The environment's observation: a table of instrument readings, scaled.

Each entry of :data:`OBSERVATION` names a quantity of the physics table
(:data:`tlp_env.physics.quantities.QUANTITIES`) and how it is scaled,
``(value - offset) / scale``; the observation space, the observation itself, the
documentation tables and the baselines' lookups (:data:`INDEX`) all come from it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..physics import quantities
from .settings import OBS_CLIP, EnvSettings

__all__ = ["INDEX", "INDEX_V1", "OBSERVATION", "OBSERVATION_V1", "ObservationEntry", "Observer",
           "markdown_table", "observation_table"]

#: Scaling references that depend on the episode or the settings.
_REFERENCES = ("watch_circle", "tension_top_still", "stroke_scale")


@dataclass(frozen=True)
class ObservationEntry:
    """One entry of the observation vector.

    Attributes
    ----------
    name : str
        The quantity (a name of :data:`~tlp_env.physics.quantities.QUANTITIES`).
    description : str
        What the instrument measures.
    scaling : str
        The scaling in words (for the documentation).
    scale : float or str
        Divisor: a number, or one of ``"watch_circle"``, ``"tension_top_still"``,
        ``"stroke_scale"`` (of :class:`~tlp_env.env.settings.EnvSettings`).
    offset : float or str
        Subtracted before scaling: a number, or ``"tension_top_still"`` /
        ``"tension_bottom_still"``.
    noise : float
        Standard deviation of the instrument's noise in scaled units [-] (the observation's
        own units), applied with ``sensor_noise`` (its multiplier; 0 by default).
    average : float
        > 0: the entry is the running mean of the quantity over this window [s] (of the
        readings since the episode's start while fewer are available); 0: instantaneous.
    key : str or None
        The entry's name in :data:`INDEX` / :data:`INDEX_V1` (default: ``name``).
    """

    name: str
    description: str
    scaling: str
    scale: float | str = 1.0
    offset: float | str = 0.0
    noise: float = 0.0
    average: float = 0.0
    key: str | None = None

    @property
    def label(self) -> str:
        """The entry's name in the index (``key``, or the quantity's name)."""
        return self.key or self.name

    @property
    def unit(self) -> str:
        """SI unit of the unscaled quantity."""
        return quantities.QUANTITIES[quantities.INDEX[self.name]].unit

    def __iter__(self):
        return iter((self.name, self.description, self.unit, self.scaling))


OBSERVATION: tuple[ObservationEntry, ...] = (
    ObservationEntry("surge", "hull surge (keel pin) from the wellhead, along +y",
                     "/ watch_circle", scale="watch_circle", noise=0.02),
    ObservationEntry("surge_velocity", "hull surge velocity", "/ 1 m/s", noise=0.02),
    ObservationEntry("pitch", "hull pitch, towards +y", "/ 1e-3 rad", scale=1e-3, noise=0.2),
    ObservationEntry("pitch_rate", "hull pitch rate", "/ 1e-3 rad/s", scale=1e-3,
                     noise=0.02),
    ObservationEntry("tension_top", "axial tendon tension at the keel (load cell)",
                     "(T - T0) / T0, T0 the still-water top tension",
                     scale="tension_top_still", offset="tension_top_still", noise=0.005),
    ObservationEntry("tension_bottom", "axial tendon tension at the anchor (load cell)",
                     "(T - Tb0) / T0, Tb0 the still-water bottom tension",
                     scale="tension_top_still", offset="tension_bottom_still", noise=0.005),
    ObservationEntry("stroke", "tensioner stroke, > 0 pulls the tendon in",
                     "/ max(|stroke limits|)", scale="stroke_scale", noise=0.003),
    ObservationEntry("stroke_command", "commanded stroke (the last action in metres)",
                     "/ max(|stroke limits|)", scale="stroke_scale"),
    ObservationEntry("setdown", "set-down l - L, hull lowered (includes the stroke)",
                     "/ 1 m", noise=0.02),
    ObservationEntry("wave_elevation", "wave elevation at the hull (wave staff)", "/ 10 m",
                     scale=10.0, noise=0.01),
    ObservationEntry("flow_hull", "current meter at mid-draft, instantaneous (current + wave "
                     "orbital)", "/ 2 m/s", scale=2.0, noise=0.025),
    ObservationEntry("current_hull", "current meter at mid-draft, averaged (the steady "
                     "current)", "/ 2 m/s", scale=2.0, noise=0.025),
)
"""Observation entries of ``tlp_env/StationKeeping-v0`` and ``tlp_env/Passive-v0``. Every
entry is clipped to ``[-OBS_CLIP, OBS_CLIP]`` after scaling."""

#: Name -> position in the observation vector.
INDEX: dict[str, int] = {e.label: i for i, e in enumerate(OBSERVATION)}

#: The anemometer's averaging window [s]: the 10-minute mean wind of offshore practice
#: (WMO; DNV-RP-C205 sec. 2.3.2).
WIND_AVERAGE = 600.0

OBSERVATION_V1: tuple[ObservationEntry, ...] = (
    *OBSERVATION,
    ObservationEntry("wind_speed", "anemometer at the reference height, instantaneous "
                     "(mean + gust), along +y", "/ 20 m/s", scale=20.0, noise=0.025),
    ObservationEntry("wind_speed", "anemometer, running 10-minute mean (of the readings "
                     "since the start while fewer)", "/ 20 m/s", scale=20.0, noise=0.025,
                     average=WIND_AVERAGE, key="wind_mean"),
)
"""Observation entries of ``tlp_env/StationKeeping-v1`` and ``tlp_env/Passive-v1``: those
of v0, then the anemometer."""

#: Name -> position in the v1 observation vector.
INDEX_V1: dict[str, int] = {e.label: i for i, e in enumerate(OBSERVATION_V1)}


def observation_table(task: str) -> tuple[ObservationEntry, ...]:
    """The observation entries of ``task`` (``"v0"`` or ``"v1"``)."""
    return OBSERVATION_V1 if task == "v1" else OBSERVATION


def markdown_table(entries: tuple[ObservationEntry, ...] = OBSERVATION) -> str:
    """The observation table in Markdown (Num, Observation, Unit, Scaling, Noise: the
    standard deviation in observation units at ``sensor_noise=1``, and the averaging window
    of a running mean)."""
    lines = ["| Num | Observation | Unit | Scaling | Noise |",
             "|-----|-------------|------|---------|-------|"]
    for i, e in enumerate(entries):
        noise = f"{e.noise:g}" if e.noise else "none"
        if e.average:
            noise += f"; mean over {e.average:g} s"
        lines.append(f"| {i} | {e.description} | {e.unit} | {e.scaling} | {noise} |")
    return "\n".join(lines)


class Observer:
    """Scales the physics quantities of a state into the observation vector, with the
    optional running means, sensor noise and sensor delay of the settings.

    Parameters
    ----------
    settings : EnvSettings
        The environment's settings (scaling references, ``sensor_noise``, ``sensor_delay``,
        ``control_dt``).
    entries : tuple of ObservationEntry
        The observation table.
    """

    def __init__(self, settings: EnvSettings,
                 entries: tuple[ObservationEntry, ...] = OBSERVATION) -> None:
        refs = {"watch_circle": settings.watch_circle,
                "tension_top_still": settings.tension_top_still,
                "tension_bottom_still": settings.tension_bottom_still,
                "stroke_scale": settings.stroke_scale}

        def value(v: float | str) -> float:
            return float(refs[v]) if isinstance(v, str) else float(v)

        self.entries = entries
        self.index = np.array([quantities.INDEX[e.name] for e in entries], dtype=np.intp)
        self.offset = np.array([value(e.offset) for e in entries])
        self.scale = np.array([value(e.scale) for e in entries])
        self.size = len(entries)
        self.clip = OBS_CLIP
        self.noise = settings.sensor_noise * np.array([e.noise for e in entries])
        #: Whether the readings carry noise.
        self.noisy = bool(self.noise.any())
        self._averaged = [(k, max(1, round(e.average / settings.control_dt)))
                          for k, e in enumerate(entries) if e.average > 0.0]
        self._delay = settings.delay_steps
        self._rings: list[deque[float]] = []
        self._sums: list[float] = []
        self._past: deque[tuple[np.ndarray, bool]] = deque()
        self._rng: np.random.Generator | None = None

    def noise_seed(self, rng: np.random.Generator) -> int | None:
        """The seed of an episode's noise, drawn from ``rng`` (the environment's
        ``np_random``, after the sea state); None (nothing drawn) without noise."""
        return int(rng.integers(0, 2**63 - 1)) if self.noisy else None

    def reset(self, values: np.ndarray, seed: int | None) -> tuple[np.ndarray, bool]:
        """Start an episode: clear the running means and the delay line, seed the noise
        (:meth:`noise_seed`), and return the first observation."""
        self._rings = [deque(maxlen=n) for _, n in self._averaged]
        self._sums = [0.0 for _ in self._averaged]
        self._past = deque(maxlen=self._delay + 1)
        self._rng = None if seed is None else np.random.default_rng(seed)
        out = self.observe(values)
        for _ in range(self._delay):
            self._past.append(self._past[-1])
        return out

    def observe(self, values: np.ndarray) -> tuple[np.ndarray, bool]:
        """The float32 observation of the quantity values ``values`` (table order) and
        whether the raw readings were finite (non-finite entries become 0); with a sensor
        delay of ``d`` steps, the observation of ``d`` calls ago."""
        raw = values[self.index]
        finite = math.isfinite(raw.sum())  # inf or NaN anywhere
        for j, ((k, _), ring) in enumerate(zip(self._averaged, self._rings, strict=True)):
            v = float(raw[k])
            if math.isfinite(v):
                if ring.maxlen == len(ring):
                    self._sums[j] -= ring[0]
                ring.append(v)
                self._sums[j] += v
            raw[k] = self._sums[j] / len(ring) if ring else 0.0
        obs = (raw - self.offset) / self.scale
        if not finite:
            np.nan_to_num(obs, copy=False, nan=0.0)
        if self._rng is not None:  # seeded by reset() when the readings are noisy
            obs += self.noise * self._rng.standard_normal(self.size)
        obs.clip(-self.clip, self.clip, out=obs)  # in float64: the float32 cast cannot overflow
        out = obs.astype(np.float32), finite
        if self._delay:
            self._past.append(out)
            return self._past[0]
        return out
