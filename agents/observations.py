"""Where the classical controllers find their readings in each env version's observation.

One table, :data:`LAYOUTS`: for ``"v0"``, ``"v1"`` and ``"v2"`` the observation's size, the
positions of the four readings the controllers use (surge, surge velocity, stroke and the
averaged current) and the SI value of one observation unit of each, as the env of that
version scales them with its default settings, plus the standard deviation of each
reading's instrument noise at the version's default ``sensor_noise`` (0 for v0 and v1,
whose sensors are ideal by default; v2's :data:`tlp_env.env.sensors.SENSORS_V2`). The
controllers of :mod:`agents.baselines`, :mod:`agents.controllers` and :mod:`agents.lqg`
take a layout instead of hard-coding one table's indices.

=========  =====================  =====  ==========================================
version    observation table      size   the current reading
=========  =====================  =====  ==========================================
``v0``     ``OBSERVATION``        12     ``current_hull``: the averaged current meter
``v1``     ``OBSERVATION_V1``     14     ``current_hull`` (v0's first 12, then wind)
``v2``     ``OBSERVATION_V2``     13     ``adcp_current``: ADCP, 2-minute ensemble mean
=========  =====================  =====  ==========================================

This module imports numpy and :mod:`tlp_env.env` (the tables and settings; no gymnasium).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["LAYOUTS", "READINGS", "ObservationLayout", "as_layout", "batch", "layout",
           "restart"]

#: The readings a layout locates: name in the layout -> label in the observation index,
#: per version (the current is ``adcp_current`` in v2).
READINGS: dict[str, dict[str, str]] = {
    version: {"surge": "surge", "surge_velocity": "surge_velocity", "stroke": "stroke",
              "current": "adcp_current" if version == "v2" else "current_hull"}
    for version in ("v0", "v1", "v2")}


@dataclass(frozen=True)
class ObservationLayout:
    """The observation of one env version, as the controllers read it.

    Attributes
    ----------
    version : str
        ``"v0"``, ``"v1"`` or ``"v2"``.
    size : int
        Entries of the observation vector.
    index : dict of str to int
        Position of ``"surge"``, ``"surge_velocity"``, ``"stroke"``, ``"current"``.
    unit : dict of str to float
        SI value of one observation unit of each reading (``value = obs x unit``): surge
        [m], surge velocity [m/s], stroke [m], current [m/s].
    sigma : dict of str to float
        Standard deviation of each reading's instrument noise [SI] at the version's default
        ``sensor_noise`` (v0, v1: 0).
    watch_circle : float
        The default env's watch circle [m] (5 % of the 450 m depth).
    """

    version: str
    size: int
    index: dict[str, int]
    unit: dict[str, float]
    sigma: dict[str, float]
    watch_circle: float

    def si(self, arr: np.ndarray, reading: str) -> np.ndarray:
        """The reading ``reading`` of a batch ``(n, size)`` of observations in SI units."""
        return arr[:, self.index[reading]] * self.unit[reading]


@functools.cache
def layout(version: str) -> ObservationLayout:
    """The :class:`ObservationLayout` of ``version`` (``"v0"``, ``"v1"``, ``"v2"``), built
    from the env's own table and default settings (once).

    :raises ValueError: another version.
    """
    from tlp_env.env.observation import OBSERVATION, OBSERVATION_V1, Observer
    from tlp_env.env.settings import EnvSettings

    if version not in READINGS:
        raise ValueError(f"observation layout must be one of {list(READINGS)}, got "
                         f"{version!r}")
    if version == "v2":
        from tlp_env.env.sensors import SENSORS_V2, ObserverV2
        from tlp_env.env.v2 import V2_EPISODE_SECONDS, v2_platform

        settings = EnvSettings.from_kwargs(task="v2", config=v2_platform(), sensor_noise=1.0,
                                           episode_seconds=V2_EPISODE_SECONDS)
        observer: Observer = ObserverV2(settings)
        sigmas = [s.sigma * settings.sensor_noise for s in SENSORS_V2]
    else:
        from tlp_env.env.v1 import v1_kwargs

        kwargs = v1_kwargs() if version == "v1" else {}
        kwargs.pop("sea_distribution", None)  # the scaling does not depend on it
        settings = EnvSettings.from_kwargs(**kwargs)
        observer = Observer(settings, OBSERVATION_V1 if version == "v1" else OBSERVATION)
        sigmas = list(observer.noise * np.abs(observer.scale))
    labels = [e.label for e in observer.entries]
    index = {k: labels.index(label) for k, label in READINGS[version].items()}
    return ObservationLayout(
        version=version, size=observer.size, index=index,
        unit={k: float(observer.scale[i]) for k, i in index.items()},
        sigma={k: float(sigmas[i]) for k, i in index.items()},
        watch_circle=float(settings.watch_circle))


def as_layout(value: str | ObservationLayout) -> ObservationLayout:
    """``value`` as a layout (a version name is looked up by :func:`layout`)."""
    return value if isinstance(value, ObservationLayout) else layout(value)


#: The versions with a layout (the keys of :func:`layout`).
LAYOUTS: tuple[str, ...] = tuple(READINGS)


def batch(obs: Any, lay: ObservationLayout, *, check_size: bool = True
          ) -> tuple[np.ndarray, bool]:
    """Observations as an ``(n, lay.size)`` float array and whether the input was one.

    :raises ValueError: another shape (naming the version's size; any number of entries
        if not ``check_size``).
    """
    arr = np.asarray(obs, dtype=np.float64)
    if arr.ndim == 1:
        arr, single = arr[None, :], True
    elif arr.ndim == 2:
        single = False
    else:
        raise ValueError(f"observations must have shape ({lay.size},) or (n, {lay.size}), "
                         f"got {arr.shape}")
    if check_size and arr.shape[1] != lay.size:
        raise ValueError(f"{lay.version} observations have {lay.size} entries, got "
                         f"{arr.shape[1]}")
    return arr, single


def restart(state: Any, fresh: np.ndarray, episode_start: Any) -> np.ndarray:
    """The filter state: ``fresh`` where there is no state or an episode starts."""
    if state is None:
        return fresh.copy()
    st = np.array(state, dtype=np.float64)
    if st.shape != fresh.shape:
        raise ValueError(f"state must have shape {fresh.shape}, got {st.shape}")
    if episode_start is not None:
        start = np.asarray(episode_start, dtype=bool).reshape(-1)
        st = np.where(start[:, None] if st.ndim == 2 else start, fresh, st)
    return st
