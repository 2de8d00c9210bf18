"""The sea state: a frozen, validated description of waves, current and wind.

Adrezin & Benaroya (1999), sections 7-9 (eqs 92-102). Every field is checked with
:mod:`tlp_env.base.validation`, so that a bad value gives a ``ValueError`` naming the field and its
allowed range. Besides sign and finiteness the wave fields have physical bounds (issue 11:
``hs``, ``tp``, ``cutoff``; the constants below) that refuse values describing no sea on Earth
and that would overflow in the spectrum or the dispersion relation; ``docs/sea.md``
("Physical bounds of the wave fields") gives their reasons. Standard library and numpy only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..base.validation import check_choice, check_int, check_real
from .common import PM_B_COEFFICIENT

__all__ = [
    "CURRENT_PROFILES",
    "CURRENT_STD_MAX",
    "CURRENT_TIMESCALE_LIMITS",
    "CUTOFF_MAX_RATIO",
    "HS_MAX",
    "HS_MIN",
    "MAX_COMPONENTS",
    "MAX_WIND_COMPONENTS",
    "SPECTRA",
    "TP_MAX",
    "TP_MIN",
    "WIND_FREQUENCY_LIMITS",
    "WIND_SPECTRA",
    "SeaState",
]

SPECTRA = ("pm", "jonswap")
"""Allowed values of ``SeaState.spectrum``."""

CURRENT_PROFILES = ("power", "uniform")
"""Allowed values of ``SeaState.current_profile``."""

WIND_SPECTRA = ("steady", "npd", "api")
"""Allowed values of ``SeaState.wind_spectrum``."""

MAX_WIND_COMPONENTS = 10_000
"""Largest number of gust components ``SeaState.wind_components`` [-]."""

WIND_FREQUENCY_LIMITS = (1e-5, 10.0)
"""Lowest and highest gust frequency allowed for the band limits [Hz]."""

CURRENT_TIMESCALE_LIMITS = (10.0, 1e7)
"""Allowed range of ``SeaState.current_timescale`` [s] (see its description)."""

CURRENT_STD_MAX = 5.0
"""Largest standard deviation of the slowly varying tidal current [m/s]."""

MAX_COMPONENTS = 10_000
"""Largest number of wave components ``SeaState.n_components`` [-]."""

HS_MIN = 1e-3
"""Smallest non-zero significant wave height [m]: below it the PM peak period is capillary."""

HS_MAX = 30.0
"""Largest significant wave height [m] (the largest measured is about 19 m)."""

TP_MIN = 0.05
"""Smallest peak period [s]: half that of the shortest gravity wave (about 0.1 s)."""

TP_MAX = 40.0
"""Largest peak period [s] (the longest ocean swells: 25-30 s)."""

CUTOFF_MAX_RATIO = 10.0
"""Largest terminal frequency of the partition, in units of the peak frequency [-] (the PM
spectrum holds 0.0125 % of its energy above ``10 omega_p``)."""

_CUTOFF_MAX = CUTOFF_MAX_RATIO * 2.0 * math.pi / TP_MIN  # [rad/s], when omega_p is undefined
_SPEED = "a finite speed [m/s]"


@dataclass(frozen=True, kw_only=True)
class SeaState:
    """Waves, current and wind acting on the platform (frozen, keyword-only, validated).

    All fields are SI. Signed speeds are positive along ``+y`` (the wave direction).

    Attributes
    ----------
    hs : float
        Significant wave height ``Hs`` [m], 0 (no waves) or in ``[0.001, 30]``.
    tp : float or None
        Peak period ``Tp`` [s], in ``[0.05, 40]``. ``None`` (default): with ``spectrum="pm"``
        the paper's one-parameter Pierson-Moskowitz spectrum ``S = A0 / w^5 exp(-B / w^4)``,
        ``A0 = 0.0081 g^2``, ``B = 3.11 / Hs^2`` (eqs 93-95), whose peak period is
        ``2 pi / (4 B / 5)^(1/4) = 5.003 sqrt(Hs)`` [s]; with ``spectrum="jonswap"`` the same
        ``Tp(Hs)`` relation. With ``tp`` given, ``"pm"`` is the two-parameter
        (Bretschneider / ISSC) form ``S = 5/16 Hs^2 wp^4 / w^5 exp(-5/4 (wp / w)^4)``.
    spectrum : {"pm", "jonswap"}
        Spectrum family.
    gamma : float
        JONSWAP peak enhancement factor [-], ``1 <= gamma <= 10`` (ignored for ``"pm"``).
        Peak widths 0.07 below and 0.09 above the peak; the spectrum is normalised so that
        its untruncated variance is exactly ``Hs^2 / 16``. ``gamma = 1`` is the two-parameter
        PM spectrum.
    n_components : int
        Number ``N`` of wave components of the equal-energy partition, ``1 <= N <= 10000``.
    cutoff : float or None
        Terminal frequency ``F`` [rad/s] at which the spectrum is truncated for the partition
        (eq 97), in ``(omega_p, 10 omega_p]``. ``None`` (default) means ``3 omega_p``.
    current_tidal : float
        Tidal current at the surface ``u_t(0)`` [m/s], signed along ``+y``.
    current_wind : float
        Wind-stress current at the surface ``u_w(0)`` [m/s], signed along ``+y``.
    current_profile : {"power", "uniform"}
        ``"power"``: eq 102, ``u_c(x) = (x/d)^(1/7) u_t + (x/d) u_w``;
        ``"uniform"``: ``u_t + u_w`` at every depth.
    wind_speed : float
        Mean wind speed ``U(h)`` at the reference height [m/s], signed along ``+y``.
    wind_reference_height : float
        Reference height ``h`` above the mean water level [m], ``> 0``.
    wind_exponent : float
        The ``n`` of eq 101, ``U(z) = (z/h)^(1/n) U(h)`` [-], ``> 0``: 7-8 for sustained winds
        over the open sea, 12-13 for gusts, 7/3 for rough coastal areas.
    seed : int
        Seed of ``numpy.random.default_rng`` for the random wave phases, ``>= 0``. The same
        seed gives bit-identical components; different seeds give different phases. The gusts
        and the current variation draw from their own streams of the same seed
        (``numpy.random.SeedSequence(seed, spawn_key=(1,))`` and ``(2, block)``), so that
        changing one of them (e.g. ``n_components``) never changes the others.
    wind_spectrum : {"steady", "npd", "api"}
        Gusts (:mod:`tlp_env.sea.gusts`). ``"steady"`` (default): no gusts, the eq 101 power
        law above. ``"npd"``: the NPD (Froya) spectrum and logarithmic mean profile of
        ISO 19901-1 / DNV-RP-C205 sec. 2.3; ``"api"``: the API RP 2A spectrum with its 1/8
        power-law profile. ``wind_speed`` stays the 1-hour mean at ``wind_reference_height``.
    wind_components : int
        Number of random-phase gust components, ``1 <= N <= 10000`` (default 200, unused for
        ``"steady"``).
    wind_frequency_min, wind_frequency_max : float
        Band of the gust components [Hz], ``1e-5 <= min < max <= 10``. Defaults: 1/3600 Hz
        (the spectra describe fluctuations about the 1-hour mean, so slower variations belong
        to the mean) and 0.5 Hz (gusts shorter than ``U / f`` = 40 m at 20 m/s are smaller than
        the hull and average out over it; the surge and pitch resonances lie far below).
    current_std : float
        Standard deviation ``sigma`` of the slowly varying tidal current [m/s], in ``[0, 5]``
        (:mod:`tlp_env.sea.current_variation`); 0 (default) means a steady current.
    current_timescale : float
        Correlation time ``tau`` of that variation [s], in ``[10, 1e7]`` (default 3600 s:
        tidal and eddy fluctuations evolve over tens of minutes to hours, far slower than the
        surge period of about 100 s). Below 10 s it would be turbulence, not current.
    current_ramp_to : float or None
        Surface tidal current [m/s] reached at the end of an eddy onset/decay ramp (signed
        along ``+y``); ``None`` (default): no ramp.
    current_ramp_start : float
        Start time of the ramp [s], ``>= 0`` (default 0).
    current_ramp_duration : float
        Duration of the half-cosine ramp [s], ``>= 0`` (default 600 s; 0 is a step).

    Raises
    ------
    ValueError
        On construction (or :meth:`replace`, :meth:`from_dict`) if a field has the wrong
        type, is NaN or infinite, or is outside its range; the message names the field and
        the allowed range or values.

    Examples
    --------
    >>> sea = SeaState(hs=9.0, current_tidal=1.0)
    >>> round(sea.peak_period, 2)
    15.01
    >>> sea.replace(spectrum="jonswap", gamma=3.3).spectrum
    'jonswap'
    """

    hs: float = 0.0
    tp: float | None = None
    spectrum: str = "pm"
    gamma: float = 3.3
    n_components: int = 100
    cutoff: float | None = None
    current_tidal: float = 0.0
    current_wind: float = 0.0
    current_profile: str = "power"
    wind_speed: float = 0.0
    wind_reference_height: float = 10.0
    wind_exponent: float = 7.5
    seed: int = 0
    wind_spectrum: str = "steady"
    wind_components: int = 200
    wind_frequency_min: float = 1.0 / 3600.0
    wind_frequency_max: float = 0.5
    current_std: float = 0.0
    current_timescale: float = 3600.0
    current_ramp_to: float | None = None
    current_ramp_start: float = 0.0
    current_ramp_duration: float = 600.0

    # --- validation ------------------------------------------------------------------------
    def __post_init__(self) -> None:
        def real(name: str, **bounds: Any) -> None:
            object.__setattr__(self, name, check_real(f"SeaState.{name}", getattr(self, name),
                                                      **bounds))

        real("hs", ge=0.0, unit="m")
        if self.hs != 0.0:
            real("hs", ge=HS_MIN, le=HS_MAX, rule=f"0 (calm) or in [{HS_MIN:g}, {HS_MAX:g}] m")
        real("tp", ge=TP_MIN, le=TP_MAX, unit="s", allow_none=True)
        real("gamma", ge=1.0, le=10.0)
        real("cutoff", gt=0.0, allow_none=True,
             rule=f"> 0 rad/s (and in (omega_p, {CUTOFF_MAX_RATIO:g} omega_p]) or None")
        for name in ("current_tidal", "current_wind", "wind_speed"):
            real(name, rule=_SPEED)
        real("wind_reference_height", gt=0.0, unit="m")
        real("wind_exponent", gt=0.0)
        f_lo, f_hi = WIND_FREQUENCY_LIMITS
        real("wind_frequency_min", ge=f_lo, lt=f_hi, unit="Hz")
        real("wind_frequency_max", gt=self.wind_frequency_min, le=f_hi, unit="Hz",
             rule=f"in (wind_frequency_min = {self.wind_frequency_min:g}, {f_hi:g}] Hz")
        real("current_std", ge=0.0, le=CURRENT_STD_MAX, unit="m/s")
        real("current_timescale", ge=CURRENT_TIMESCALE_LIMITS[0],
             le=CURRENT_TIMESCALE_LIMITS[1], unit="s")
        real("current_ramp_to", allow_none=True, rule="a finite speed [m/s] or None")
        real("current_ramp_start", ge=0.0, unit="s")
        real("current_ramp_duration", ge=0.0, unit="s")
        object.__setattr__(self, "n_components", check_int(
            "SeaState.n_components", self.n_components, lo=1, hi=MAX_COMPONENTS))
        object.__setattr__(self, "seed", check_int("SeaState.seed", self.seed, lo=0))
        object.__setattr__(self, "wind_components", check_int(
            "SeaState.wind_components", self.wind_components, lo=1, hi=MAX_WIND_COMPONENTS))
        check_choice("SeaState.spectrum", self.spectrum, SPECTRA)
        check_choice("SeaState.current_profile", self.current_profile, CURRENT_PROFILES)
        check_choice("SeaState.wind_spectrum", self.wind_spectrum, WIND_SPECTRA)
        self._check_cutoff()

    def _check_cutoff(self) -> None:
        """``cutoff`` against the peak frequency: in ``(omega_p, 10 omega_p]``."""
        if self.cutoff is None:
            return
        wp = self.peak_frequency
        if math.isfinite(wp) and self.cutoff <= wp:
            raise ValueError(
                f"SeaState.cutoff must be > the peak frequency omega_p = {wp!r} rad/s or None, "
                f"got {self.cutoff!r}"
            )
        top = CUTOFF_MAX_RATIO * wp if math.isfinite(wp) else _CUTOFF_MAX
        if self.cutoff > top:
            where = (f"{CUTOFF_MAX_RATIO:g} omega_p = {top:.6g} rad/s" if math.isfinite(wp)
                     else f"{top:.6g} rad/s ({CUTOFF_MAX_RATIO:g} x 2 pi / {TP_MIN:g} s)")
            raise ValueError(
                f"SeaState.cutoff must be <= {where} (the spectral tail above holds < 0.02 % "
                f"of the energy) or None, got {self.cutoff!r}"
            )

    # --- derived quantities ----------------------------------------------------------------
    @property
    def has_waves(self) -> bool:
        """True if there are waves (``hs > 0``)."""
        return self.hs > 0.0

    @property
    def peak_frequency(self) -> float:
        """Spectral peak angular frequency ``omega_p`` [rad/s].

        ``2 pi / tp`` if ``tp`` is given, else the one-parameter PM value
        ``(4 B / 5)^(1/4)`` with ``B = 3.11 / hs^2``; ``nan`` if ``hs == 0`` and ``tp`` is None.
        """
        if self.tp is not None:
            return 2.0 * math.pi / self.tp
        if self.hs > 0.0:
            return (0.8 * PM_B_COEFFICIENT / self.hs**2) ** 0.25
        return float("nan")

    @property
    def peak_period(self) -> float:
        """Spectral peak period ``Tp`` [s] (``nan`` if ``hs == 0`` and ``tp`` is None)."""
        if self.tp is not None:
            return self.tp
        return 2.0 * math.pi / self.peak_frequency

    @property
    def has_gusts(self) -> bool:
        """True if the wind has gusts (``wind_spectrum != "steady"`` and ``wind_speed != 0``)."""
        return self.wind_spectrum != "steady" and self.wind_speed != 0.0

    @property
    def has_current_variation(self) -> bool:
        """True if the tidal current varies in time (``current_std > 0`` or a ramp)."""
        return self.current_std > 0.0 or self.current_ramp_to is not None

    @property
    def cutoff_frequency(self) -> float:
        """Terminal frequency ``F`` actually used [rad/s]: ``cutoff`` or ``3 omega_p``."""
        return self.cutoff if self.cutoff is not None else 3.0 * self.peak_frequency

    # --- copies and (de)serialisation -------------------------------------------------------
    def replace(self, **changes: Any) -> SeaState:
        """Return a validated copy with some fields changed.

        Parameters
        ----------
        **changes
            New field values (same units as the fields).

        Returns
        -------
        SeaState
            The new sea state.

        Raises
        ------
        ValueError
            On an unknown field name or an invalid value.
        """
        unknown = sorted(set(changes) - _SEA_STATE_FIELDS)
        if unknown:
            raise ValueError(
                f"SeaState has no field(s) {unknown}; fields are {sorted(_SEA_STATE_FIELDS)}"
            )
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as a JSON-safe dict of plain Python ``float``/``int``/``str``/None."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SeaState:
        """Build a validated sea state from a mapping such as the output of :meth:`to_dict`.

        Parameters
        ----------
        d : Mapping[str, Any]
            Field values; missing fields take their defaults.

        Returns
        -------
        SeaState
            The sea state.

        Raises
        ------
        ValueError
            If ``d`` is not a mapping, has a key that is not a field (named in the message),
            or a value is invalid.
        """
        if not isinstance(d, Mapping):
            raise ValueError(
                f"SeaState.from_dict expects a mapping, got {type(d).__name__}"
            )
        unknown = sorted(set(d) - _SEA_STATE_FIELDS)
        if unknown:
            raise ValueError(
                f"SeaState.from_dict: unknown key(s) {unknown}; "
                f"fields are {sorted(_SEA_STATE_FIELDS)}"
            )
        return cls(**d)


_SEA_STATE_FIELDS = frozenset(f.name for f in dataclasses.fields(SeaState))
