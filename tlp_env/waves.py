"""Sea states, wave spectra, random-phase wave components, wave kinematics, current and wind.

This module is the environmental input of the TLP model (Adrezin & Benaroya 1999, sections 7-9,
eqs 92-102). It imports only numpy and the standard library.

Conventions
-----------
* SI units; angular frequencies in rad/s; wave numbers in rad/m.
* ``x`` is vertical, up from the seabed (``x = 0`` at the seabed, ``x = depth`` at the mean
  water level); ``y`` is horizontal.
* Waves propagate along ``+y``:
  ``eta(y, t) = sum_n a_n cos(k_n y - omega_n t + eps_n)`` (eq 92 summed over components).
* Currents and wind are signed speeds along ``+y``.

Contents
--------
``SeaState``
    Frozen, validated description of waves, current and wind.
``dispersion``
    Exact linear dispersion relation ``omega^2 = g k tanh(k d)`` (eq 98).
``spectral_density``, ``spectral_moment0``
    One-sided Pierson-Moskowitz (one- and two-parameter) and JONSWAP spectra.
``wave_components``, ``WaveComponents``
    Borgman equal-energy partition of the spectrum into ``N`` cosines (eqs 96-97, corrected).
``depth_factors``, ``pressure_factor``, ``elevation``, ``kinematics``
    Vectorised numpy reference implementation of linear (Airy) wave kinematics (eqs 99-100)
    with optional Wheeler stretching.
``current_velocity``, ``wind_velocity``
    Current profile (eq 102) and wind profile (eq 101).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CURRENT_PROFILES",
    "G_DEFAULT",
    "JONSWAP_SIGMA_HIGH",
    "JONSWAP_SIGMA_LOW",
    "PM_ALPHA",
    "PM_B_COEFFICIENT",
    "SPECTRA",
    "STRETCHING_METHODS",
    "SeaState",
    "WaveComponents",
    "WaveKinematics",
    "current_velocity",
    "depth_factors",
    "dispersion",
    "elevation",
    "kinematics",
    "pressure_factor",
    "spectral_density",
    "spectral_moment0",
    "wave_components",
    "wind_velocity",
]

G_DEFAULT = 9.81
"""Default gravitational acceleration [m/s^2]."""

PM_ALPHA = 0.0081
"""Phillips constant of the one-parameter Pierson-Moskowitz spectrum, ``A0 = PM_ALPHA g^2``
(eq 94) [-]."""

PM_B_COEFFICIENT = 3.11
"""Numerator of ``B = 3.11 / Hs^2`` (eq 95) [m^2/s^4]."""

JONSWAP_SIGMA_LOW = 0.07
"""JONSWAP peak width below the peak frequency [-]."""

JONSWAP_SIGMA_HIGH = 0.09
"""JONSWAP peak width above the peak frequency [-]."""

SPECTRA = ("pm", "jonswap")
"""Allowed values of ``SeaState.spectrum``."""

CURRENT_PROFILES = ("power", "uniform")
"""Allowed values of ``SeaState.current_profile``."""

STRETCHING_METHODS = ("wheeler", "none")
"""Allowed values of the ``stretching`` argument of :func:`kinematics`."""

_MAX_COMPONENTS = 10_000
_CDF_GRID_POINTS = 20_001  # minimum grid size for the numerical (JONSWAP) cumulative energy


# --------------------------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------------------------
def _scalar_or_array(a: NDArray[np.float64]) -> float | NDArray[np.float64]:
    """Return a 0-d array as a numpy scalar and any other array unchanged."""
    return a[()] if a.ndim == 0 else a


def _positive_finite(name: str, value: Any, unit: str) -> float:
    """Check that ``value`` is a finite real number > 0 (not a bool) and return it as a float."""
    if not (
        isinstance(value, numbers.Real)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value > 0.0
    ):
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return float(value)


def _check_depth(depth: Any, *, allow_inf: bool = False) -> NDArray[np.float64]:
    """Validate a water depth (scalar or array) and return it as a float array."""
    d = np.asarray(depth, dtype=float)
    bad = np.isnan(d) | (d <= 0.0)
    if not allow_inf:
        bad |= np.isinf(d)
    if np.any(bad):
        rng = "> 0 m" if allow_inf else "finite and > 0 m"
        raise ValueError(f"depth must be {rng}, got {depth!r}")
    return d


# --------------------------------------------------------------------------------------------
# dispersion
# --------------------------------------------------------------------------------------------
def dispersion(
    omega: ArrayLike, depth: ArrayLike, g: float = G_DEFAULT
) -> float | NDArray[np.float64]:
    """Wave number from the exact linear dispersion relation ``omega^2 = g k tanh(k d)`` (eq 98).

    Newton iteration on ``X tanh X = omega^2 d / g`` (``X = k d``) from Fenton & McKee's (1990)
    explicit approximation ``X0 = K0 d (tanh((K0 d)^(3/4)))^(-2/3)``, ``K0 = omega^2 / g``,
    iterated until the relative Newton step is below ``1e-14`` (the result is then accurate
    to about machine precision, well inside ``1e-12`` relative). Where ``K0 d > 20``,
    ``tanh(k d)`` is 1 in double precision and the deep-water value ``K0`` is returned exactly.

    Parameters
    ----------
    omega : float or array_like
        Angular frequency [rad/s], ``>= 0``. ``omega = 0`` gives ``k = 0``.
    depth : float or array_like
        Water depth ``d`` [m], ``> 0``; ``numpy.inf`` means deep water. Broadcast with
        ``omega``.
    g : float, optional
        Gravitational acceleration [m/s^2], ``> 0``.

    Returns
    -------
    float or ndarray
        Wave number ``k`` [rad/m], the broadcast shape of ``omega`` and ``depth``.

    Raises
    ------
    ValueError
        If any ``omega`` is negative or not finite, any ``depth`` is not positive, or ``g`` is
        not a positive finite number.
    """
    g = _positive_finite("g", g, "[m/s^2]")
    w = np.asarray(omega, dtype=float)
    if np.any(~np.isfinite(w)) or np.any(w < 0.0):
        raise ValueError(f"omega must be finite and >= 0 rad/s, got {omega!r}")
    d = _check_depth(depth, allow_inf=True)
    w, d = np.broadcast_arrays(w, d)
    k0 = w * w / g
    k = np.array(k0, dtype=float)  # exact where omega = 0 or the water is deep
    with np.errstate(invalid="ignore"):  # inf * 0 for omega = 0 in infinite depth
        alpha = k0 * d
    finite = (w > 0.0) & (alpha <= 20.0)
    if np.any(finite):
        a = alpha[finite]
        x = a / np.tanh(a**0.75) ** (2.0 / 3.0)
        for _ in range(50):
            t = np.tanh(x)
            step = (x * t - a) / (t + x * (1.0 - t * t))
            x = x - step
            if np.all(np.abs(step) <= 1e-14 * x):
                break
        else:  # pragma: no cover - Newton from Fenton's guess converges in < 6 steps
            raise RuntimeError("dispersion: Newton iteration did not converge")
        k[finite] = x / d[finite]
    return _scalar_or_array(k)


# --------------------------------------------------------------------------------------------
# sea state
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class SeaState:
    """Waves, current and wind acting on the platform (frozen, keyword-only, validated).

    All fields are SI. Signed speeds are positive along ``+y`` (the wave direction).

    Attributes
    ----------
    hs : float
        Significant wave height ``Hs`` [m], ``>= 0``; 0 means no waves.
    tp : float or None
        Peak period ``Tp`` [s], ``> 0``. ``None`` (default): with ``spectrum="pm"`` the paper's
        one-parameter Pierson-Moskowitz spectrum ``S = A0 / w^5 exp(-B / w^4)``,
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
        (eq 97), ``> omega_p``. ``None`` (default) means ``3 omega_p``.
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
        seed gives bit-identical components; different seeds give different phases.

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

    # --- validation ------------------------------------------------------------------------
    def __post_init__(self) -> None:
        for name, (allowed, ok) in _REAL_FIELD_RULES.items():
            value = getattr(self, name)
            if value is None and name in _OPTIONAL_FIELDS:
                continue
            is_real = isinstance(value, numbers.Real) and not isinstance(value, bool)
            if not (is_real and math.isfinite(value) and ok(float(value))):
                kind = "" if is_real else f" of type {type(value).__name__}"
                raise ValueError(f"SeaState.{name} must be {allowed}, got {value!r}{kind}")
            object.__setattr__(self, name, float(value))
        for name, (allowed, ok) in _INT_FIELD_RULES.items():
            value = getattr(self, name)
            is_int = isinstance(value, numbers.Integral) and not isinstance(value, bool)
            if not (is_int and ok(int(value))):
                kind = "" if is_int else f" of type {type(value).__name__}"
                raise ValueError(f"SeaState.{name} must be {allowed}, got {value!r}{kind}")
            object.__setattr__(self, name, int(value))
        for name, allowed_values in _CHOICE_FIELD_RULES.items():
            value = getattr(self, name)
            if not isinstance(value, str) or value not in allowed_values:
                raise ValueError(
                    f"SeaState.{name} must be one of {list(allowed_values)}, got {value!r}"
                )
        wp = self.peak_frequency
        if self.cutoff is not None and math.isfinite(wp) and self.cutoff <= wp:
            raise ValueError(
                f"SeaState.cutoff must be > the peak frequency omega_p = {wp!r} rad/s or None, "
                f"got {self.cutoff!r}"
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
_OPTIONAL_FIELDS = frozenset({"tp", "cutoff"})
# field: (allowed range as written in error messages, test of a finite value)
_REAL_FIELD_RULES: dict[str, tuple[str, Callable[[float], bool]]] = {
    "hs": (">= 0 m", lambda v: v >= 0.0),
    "tp": ("> 0 s or None", lambda v: v > 0.0),
    "gamma": ("in [1, 10]", lambda v: 1.0 <= v <= 10.0),
    "cutoff": ("> 0 rad/s (and > omega_p) or None", lambda v: v > 0.0),
    "current_tidal": ("a finite speed [m/s]", lambda v: True),
    "current_wind": ("a finite speed [m/s]", lambda v: True),
    "wind_speed": ("a finite speed [m/s]", lambda v: True),
    "wind_reference_height": ("> 0 m", lambda v: v > 0.0),
    "wind_exponent": ("> 0", lambda v: v > 0.0),
}
_INT_FIELD_RULES: dict[str, tuple[str, Callable[[int], bool]]] = {
    "n_components": (f"an int in [1, {_MAX_COMPONENTS}]", lambda v: 1 <= v <= _MAX_COMPONENTS),
    "seed": ("an int >= 0", lambda v: v >= 0),
}
_CHOICE_FIELD_RULES: dict[str, tuple[str, ...]] = {
    "spectrum": SPECTRA,
    "current_profile": CURRENT_PROFILES,
}


# --------------------------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------------------------
def _pm_coefficients(sea: SeaState, g: float) -> tuple[float, float]:
    """Return ``(A, B)`` of the PM form ``A / w^5 exp(-B / w^4)`` underlying ``sea`` (hs > 0).

    One-parameter PM (``spectrum="pm"``, ``tp`` None): ``A = 0.0081 g^2``, ``B = 3.11/hs^2``.
    Otherwise the two-parameter PM with the sea's peak frequency (for JONSWAP, before the
    peak enhancement): ``A = 5/16 hs^2 wp^4``, ``B = 5/4 wp^4``.
    """
    if sea.spectrum == "pm" and sea.tp is None:
        return PM_ALPHA * g * g, PM_B_COEFFICIENT / sea.hs**2
    wp4 = sea.peak_frequency**4
    return 5.0 / 16.0 * sea.hs**2 * wp4, 1.25 * wp4


def _jonswap_enhancement(ratio: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
    """Peak enhancement ``gamma^r``, ``r = exp(-(w/wp - 1)^2 / (2 sigma^2))``, of ``w/wp``."""
    sigma = np.where(ratio <= 1.0, JONSWAP_SIGMA_LOW, JONSWAP_SIGMA_HIGH)
    return gamma ** np.exp(-((ratio - 1.0) ** 2) / (2.0 * sigma * sigma))


def _ratio_from_cdf(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``w / wp`` at the two-parameter PM cumulative energy fraction ``q = exp(-5/4 (wp/w)^4)``."""
    with np.errstate(divide="ignore"):
        return (1.25 / -np.log(q)) ** 0.25


@lru_cache(maxsize=64)
def _jonswap_norm(gamma: float) -> float:
    """Return ``I(gamma) = int_0^1 gamma^r dq``, the unnormalised JONSWAP variance / (Hs^2/16).

    With ``q = exp(-B / w^4)`` the PM variance element is ``(Hs^2/16) dq``, so the integrand
    is smooth on each side of the peak ``q_p = exp(-5/4)``; composite 20-point Gauss-Legendre
    on 2 x 40 panels gives ``I`` to about machine precision.
    """
    nodes, weights = np.polynomial.legendre.leggauss(20)
    q_p = math.exp(-1.25)
    edges = np.concatenate([np.linspace(0.0, q_p, 41), np.linspace(q_p, 1.0, 41)[1:]])
    lo, hi = edges[:-1, None], edges[1:, None]
    q = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
    f = _jonswap_enhancement(_ratio_from_cdf(q), gamma)
    return float(np.sum(0.5 * (hi - lo) * weights * f))


def spectral_density(
    sea: SeaState, omega: ArrayLike, g: float = G_DEFAULT
) -> float | NDArray[np.float64]:
    """One-sided wave elevation spectrum ``S(omega)`` of the sea state (untruncated).

    ``"pm"`` with ``tp`` None: eq 93-95; ``"pm"`` with ``tp``: two-parameter PM;
    ``"jonswap"``: two-parameter PM times ``gamma^r``, normalised to variance ``Hs^2/16``.
    The cutoff is not applied here (it only limits the partition in :func:`wave_components`).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    omega : float or array_like
        Angular frequency [rad/s]; ``S = 0`` for ``omega <= 0``.
    g : float, optional
        Gravitational acceleration [m/s^2] (enters the one-parameter PM through ``A0``).

    Returns
    -------
    float or ndarray
        Spectral density [m^2 s/rad], same shape as ``omega``; zeros if ``hs == 0``.
    """
    g = _positive_finite("g", g, "[m/s^2]")
    w = np.asarray(omega, dtype=float)
    s = np.zeros(w.shape)
    pos = w > 0.0
    if sea.has_waves and np.any(pos):
        a, b = _pm_coefficients(sea, g)
        wpos = w[pos]
        # A exp(-B/w^4 - 5 ln w): no overflow of w^-5 for tiny w (w^4 may underflow to 0)
        with np.errstate(divide="ignore", over="ignore"):
            s_pos = a * np.exp(-b / wpos**4 - 5.0 * np.log(wpos))
        if sea.spectrum == "jonswap":
            ratio = wpos / sea.peak_frequency
            s_pos *= _jonswap_enhancement(ratio, sea.gamma) / _jonswap_norm(sea.gamma)
        s[pos] = s_pos
    return _scalar_or_array(s)


def spectral_moment0(sea: SeaState, g: float = G_DEFAULT) -> float:
    """Total variance ``m0 = int_0^inf S d omega`` of the untruncated spectrum [m^2].

    Closed form ``A / (4 B)`` for the PM forms (``= 0.0081 g^2 Hs^2 / 12.44`` for the
    one-parameter PM, i.e. ``4 sqrt(m0) = 1.0013 Hs`` for ``g = 9.81``; ``Hs^2/16`` for the
    two-parameter PM); ``Hs^2 / 16`` for JONSWAP (by normalisation).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    float
        Zeroth spectral moment [m^2]; 0 if ``hs == 0``.
    """
    g = _positive_finite("g", g, "[m/s^2]")
    if not sea.has_waves:
        return 0.0
    if sea.spectrum == "jonswap":
        return sea.hs**2 / 16.0
    a, b = _pm_coefficients(sea, g)
    return a / (4.0 * b)


# --------------------------------------------------------------------------------------------
# wave components
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True, eq=False)
class WaveComponents:
    """A finite sum of linear wave components, ``eta = sum a_n cos(k_n y - omega_n t + eps_n)``.

    The arrays are stored as read-only, 1-D, contiguous float64 copies of equal length ``N``
    (``N = 0`` means calm water).

    Attributes
    ----------
    omega : ndarray
        Angular frequencies ``omega_n`` [rad/s], ``> 0``.
    k : ndarray
        Wave numbers ``k_n`` [rad/m], ``> 0`` (from :func:`dispersion` at ``depth``).
    amplitude : ndarray
        Amplitudes ``a_n`` [m], ``>= 0``.
    phase : ndarray
        Phases ``eps_n`` [rad].
    depth : float
        Water depth ``d`` [m], finite and ``> 0``.
    g : float
        Gravitational acceleration [m/s^2] used for the dispersion relation.
    """

    omega: NDArray[np.float64]
    k: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    phase: NDArray[np.float64]
    depth: float
    g: float = G_DEFAULT

    def __post_init__(self) -> None:
        n = None
        for name in ("omega", "k", "amplitude", "phase"):
            arr = np.array(getattr(self, name), dtype=np.float64, copy=True, order="C")
            if arr.ndim != 1:
                raise ValueError(f"WaveComponents.{name} must be 1-D, got shape {arr.shape}")
            if n is not None and arr.size != n:
                raise ValueError(
                    f"WaveComponents arrays must have equal lengths, {name} has {arr.size} "
                    f"instead of {n}"
                )
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"WaveComponents.{name} must be finite")
            n = arr.size
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.omega <= 0.0) or np.any(self.k <= 0.0):
            raise ValueError("WaveComponents.omega and .k must be > 0")
        if np.any(self.amplitude < 0.0):
            raise ValueError("WaveComponents.amplitude must be >= 0 m")
        object.__setattr__(self, "depth", float(_check_depth(self.depth)))
        object.__setattr__(self, "g", _positive_finite("WaveComponents.g", self.g, "[m/s^2]"))

    @property
    def n_components(self) -> int:
        """Number of components ``N``."""
        return int(self.omega.size)

    @property
    def variance(self) -> float:
        """Variance of the elevation, ``sum a_n^2 / 2`` [m^2]."""
        return float(0.5 * np.sum(self.amplitude**2))

    @property
    def significant_height(self) -> float:
        """Spectral significant wave height ``4 sqrt(variance)`` [m]."""
        return 4.0 * math.sqrt(self.variance)


def wave_components(sea: SeaState, depth: float, g: float = G_DEFAULT) -> WaveComponents:
    """Random-phase wave components of a sea state by Borgman's equal-energy partition (eq 97).

    The spectrum, truncated at the terminal frequency ``F`` (``sea.cutoff_frequency``), is cut
    into ``N`` bands of equal energy. Each component sits at the **energy midpoint** of its
    band, i.e. where the cumulative energy of the truncated spectrum is ``(n - 1/2) / N`` of
    its total, ``n = 1..N``. For the PM forms ``A / w^5 exp(-B / w^4)`` this is the closed form

        ``omega_n = [B / (ln(N / (n - 1/2)) + B / F^4)]^(1/4)``.

    (The paper's eq 97 uses ``n``, the upper band edge, which puts the last component exactly
    at ``F``; the midpoint is the usual, unbiased choice.) For JONSWAP the cumulative energy is
    computed numerically, by the trapezoidal rule on a grid of at least 20001 points uniform in
    the two-parameter PM cumulative fraction ``q = exp(-B / w^4)`` on ``[0, exp(-B / F^4)]``
    (the variance per unit ``q`` is smooth and bounded, so the grid resolves the peak for any
    ``F``, and the result is exact for ``gamma = 1``), and inverted by linear interpolation.

    Every component has the amplitude ``sqrt(2 m0 / N)``, where ``m0`` is the variance of the
    **untruncated** spectrum (:func:`spectral_moment0`), so that ``sum a^2 / 2 = m0`` and
    ``4 std(eta) = 4 sqrt(m0)`` (``= Hs`` for JONSWAP and the two-parameter PM, ``1.0013 Hs``
    for the paper's one-parameter PM). This corrects the paper's eq 96, whose amplitude is
    ``sqrt(2)`` too small (MODEL_NOTES erratum 3).

    Phases are uniform in ``[0, 2 pi)`` from ``numpy.random.default_rng(sea.seed)``
    (``rng.uniform(0, 2 pi, N)``), so the same sea state gives bit-identical components.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    depth : float
        Water depth ``d`` [m], finite and ``> 0``.
    g : float, optional
        Gravitational acceleration [m/s^2].

    Returns
    -------
    WaveComponents
        ``N = sea.n_components`` components with increasing frequencies below ``F``; zero
        components (arrays of length 0) if ``hs == 0``.
    """
    g = _positive_finite("g", g, "[m/s^2]")
    depth = float(_check_depth(depth))
    if not sea.has_waves:
        empty = np.zeros(0)
        return WaveComponents(omega=empty, k=empty, amplitude=empty, phase=empty, depth=depth, g=g)
    n = sea.n_components
    fraction = (np.arange(1, n + 1) - 0.5) / n  # cumulative energy at the band midpoints
    f = sea.cutoff_frequency
    _, b = _pm_coefficients(sea, g)
    if sea.spectrum == "pm":
        omega = (b / (np.log(1.0 / fraction) + b / f**4)) ** 0.25
    else:
        q_f = math.exp(-b / f**4)
        q = np.linspace(0.0, q_f, max(_CDF_GRID_POINTS, 20 * n + 1))
        dens = _jonswap_enhancement(_ratio_from_cdf(q), sea.gamma)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(q))])
        q_n = np.interp(fraction * cum[-1], cum, q)
        omega = sea.peak_frequency * _ratio_from_cdf(q_n)
    m0 = spectral_moment0(sea, g)
    amplitude = np.full(n, math.sqrt(2.0 * m0 / n))
    phase = np.random.default_rng(sea.seed).uniform(0.0, 2.0 * math.pi, n)
    k = np.asarray(dispersion(omega, depth, g))
    return WaveComponents(omega=omega, k=k, amplitude=amplitude, phase=phase, depth=depth, g=g)


# --------------------------------------------------------------------------------------------
# kinematics
# --------------------------------------------------------------------------------------------
def depth_factors(
    k: ArrayLike, x: ArrayLike, depth: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Velocity depth factors ``cosh(k x) / sinh(k d)`` and ``sinh(k x) / sinh(k d)``.

    Evaluated as ``e^{k(x - d)} (1 +- e^{-2 k x}) / (1 - e^{-2 k d})`` (with ``expm1``), which
    neither overflows for large ``k d`` nor loses precision for small ``k x`` or ``k d``.

    Parameters
    ----------
    k : float or array_like
        Wave number [rad/m], ``> 0``.
    x : float or array_like
        Height above the seabed [m] (``x = depth`` is the mean water level).
    depth : float or array_like
        Water depth ``d`` [m], finite and ``> 0``.

    Returns
    -------
    fc, fs : ndarray
        ``cosh(k x) / sinh(k d)`` and ``sinh(k x) / sinh(k d)`` [-], broadcast shape of the
        inputs.
    """
    k = np.asarray(k, dtype=float)
    if np.any(~(k > 0.0)):
        raise ValueError("depth_factors: k must be > 0 rad/m")
    d = _check_depth(depth)
    x = np.asarray(x, dtype=float)
    top = np.exp(k * (x - d))
    denom = -np.expm1(-2.0 * k * d)
    e2x = np.exp(-2.0 * k * x)
    fc = top * (1.0 + e2x) / denom
    fs = -top * np.expm1(-2.0 * k * x) / denom
    return fc, fs


def pressure_factor(k: ArrayLike, x: ArrayLike, depth: ArrayLike) -> NDArray[np.float64]:
    """Dynamic pressure depth factor ``cosh(k x) / cosh(k d)`` (overflow-free).

    Parameters
    ----------
    k : float or array_like
        Wave number [rad/m], ``>= 0``.
    x : float or array_like
        Height above the seabed [m].
    depth : float or array_like
        Water depth ``d`` [m], finite and ``> 0``.

    Returns
    -------
    ndarray
        ``cosh(k x) / cosh(k d)`` [-], broadcast shape of the inputs (1 at ``x = d``).
    """
    k = np.asarray(k, dtype=float)
    if np.any(~(k >= 0.0)):
        raise ValueError("pressure_factor: k must be >= 0 rad/m")
    d = _check_depth(depth)
    x = np.asarray(x, dtype=float)
    return np.exp(k * (x - d)) * (1.0 + np.exp(-2.0 * k * x)) / (1.0 + np.exp(-2.0 * k * d))


def _phase_angles(comps: WaveComponents, y: NDArray, t: NDArray) -> NDArray[np.float64]:
    """``theta = k y - omega t + eps`` with a trailing component axis."""
    return comps.k * y[..., None] - comps.omega * t[..., None] + comps.phase


def elevation(comps: WaveComponents, y: ArrayLike, t: ArrayLike) -> float | NDArray[np.float64]:
    """Free-surface elevation ``eta(y, t) = sum a cos(k y - omega t + eps)`` (eq 92).

    Parameters
    ----------
    comps : WaveComponents
        The wave components.
    y : float or array_like
        Horizontal position [m].
    t : float or array_like
        Time [s]; broadcast with ``y``.

    Returns
    -------
    float or ndarray
        Elevation above the mean water level [m], broadcast shape of ``y`` and ``t``.
    """
    y, t = np.broadcast_arrays(np.asarray(y, dtype=float), np.asarray(t, dtype=float))
    eta = np.cos(_phase_angles(comps, y, t)) @ comps.amplitude
    return _scalar_or_array(np.asarray(eta, dtype=float))


class WaveKinematics(NamedTuple):
    """Wave particle kinematics at a set of points (unpacks as ``u, w, du_dt, dw_dt``)."""

    u: NDArray[np.float64]
    """Horizontal velocity [m/s] (along ``+y``)."""
    w: NDArray[np.float64]
    """Vertical velocity [m/s] (along ``+x``, up)."""
    du_dt: NDArray[np.float64]
    """Local horizontal acceleration ``du/dt`` [m/s^2]."""
    dw_dt: NDArray[np.float64]
    """Local vertical acceleration ``dw/dt`` [m/s^2]."""


def kinematics(
    comps: WaveComponents,
    x: ArrayLike,
    y: ArrayLike,
    t: ArrayLike,
    *,
    stretching: str = "wheeler",
    eta: ArrayLike | None = None,
) -> WaveKinematics:
    """Linear-wave particle velocities and local accelerations (eqs 99-100), vectorised.

    With ``theta = k y - omega t + eps`` and ``(fc, fs)`` from :func:`depth_factors`:
    ``u = sum a w fc cos(theta)``, ``w = sum a w fs sin(theta)``,
    ``du/dt = sum a w^2 fc sin(theta)``, ``dw/dt = -sum a w^2 fs cos(theta)``.

    Stretching
    ----------
    ``"wheeler"`` (default)
        The depth factors are evaluated at ``x' = d x / (d + eta)``, which maps the
        instantaneous surface ``x = d + eta`` to the mean water level and the seabed to itself.
    ``"none"``
        Plain linear theory: the depth factors at ``x`` itself. Linear theory is defined only
        up to the mean water level, so points with ``x > d`` get zero kinematics (as well as
        points above the instantaneous surface in a trough).

    In both cases points above the instantaneous surface (``x > d + eta``) get zero
    kinematics. Memory is ``O(points x N)``: this is the numpy reference, not a hot kernel.

    Parameters
    ----------
    comps : WaveComponents
        The wave components (their ``depth`` is the water depth ``d``).
    x : float or array_like
        Height above the seabed [m], ``>= 0``.
    y : float or array_like
        Horizontal position [m].
    t : float or array_like
        Time [s]. ``x``, ``y`` and ``t`` are broadcast together.
    stretching : {"wheeler", "none"}, optional
        Treatment of the kinematics near the free surface (above).
    eta : float or array_like, optional
        Free-surface elevation [m] at ``(y, t)``, broadcastable to the output shape, if
        already known; by default it is computed with :func:`elevation`.

    Returns
    -------
    WaveKinematics
        ``(u, w, du_dt, dw_dt)`` [m/s, m/s, m/s^2, m/s^2], each of the broadcast shape of
        ``x``, ``y`` and ``t``.

    Raises
    ------
    ValueError
        On an unknown ``stretching`` or a negative (or NaN) ``x``.
    """
    if stretching not in STRETCHING_METHODS:
        raise ValueError(
            f"stretching must be one of {list(STRETCHING_METHODS)}, got {stretching!r}"
        )
    x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, t)))
    if np.any(~(x >= 0.0)):
        raise ValueError("kinematics: x (height above the seabed) must be >= 0 m")
    d = comps.depth
    theta = _phase_angles(comps, y, t)
    if eta is None:
        eta_arr = np.cos(theta) @ comps.amplitude
    else:
        eta_arr = np.broadcast_to(np.asarray(eta, dtype=float), x.shape)
    surface = d + eta_arr
    wet = (x <= surface) & (surface > 0.0)
    if stretching == "wheeler":
        with np.errstate(divide="ignore", invalid="ignore"):
            x_eval = np.where(wet, d * x / surface, 0.0)
    else:
        wet &= x <= d
        x_eval = np.where(wet, x, 0.0)
    fc, fs = depth_factors(comps.k, x_eval[..., None], d)
    fc *= wet[..., None]
    fs *= wet[..., None]
    c, s = np.cos(theta), np.sin(theta)
    aw = comps.amplitude * comps.omega
    aw2 = aw * comps.omega
    return WaveKinematics(
        u=_scalar_or_array((fc * c) @ aw),
        w=_scalar_or_array((fs * s) @ aw),
        du_dt=_scalar_or_array((fc * s) @ aw2),
        dw_dt=_scalar_or_array(-((fs * c) @ aw2)),
    )


# --------------------------------------------------------------------------------------------
# current and wind
# --------------------------------------------------------------------------------------------
def current_velocity(sea: SeaState, x: ArrayLike, depth: float) -> float | NDArray[np.float64]:
    """Steady current speed at heights ``x`` above the seabed.

    ``"power"`` profile (eq 102): ``u_c(x) = (x/d)^(1/7) u_t + (x/d) u_w``;
    ``"uniform"``: ``u_t + u_w``. The current is constant above the mean water level:
    ``x > d`` takes the surface value ``u_t + u_w``.

    Parameters
    ----------
    sea : SeaState
        Supplies ``current_tidal`` ``u_t``, ``current_wind`` ``u_w`` [m/s] and
        ``current_profile``.
    x : float or array_like
        Height above the seabed [m], ``>= 0``.
    depth : float
        Water depth ``d`` [m], finite and ``> 0``.

    Returns
    -------
    float or ndarray
        Current speed [m/s], signed along ``+y``, same shape as ``x``.

    Raises
    ------
    ValueError
        If any ``x`` is negative or NaN, or ``depth`` is invalid.
    """
    d = float(_check_depth(depth))
    x = np.asarray(x, dtype=float)
    if np.any(~(x >= 0.0)):
        raise ValueError("current_velocity: x (height above the seabed) must be >= 0 m")
    if sea.current_profile == "uniform":
        u = np.full(x.shape, sea.current_tidal + sea.current_wind)
    else:
        xi = np.minimum(x / d, 1.0)
        u = xi ** (1.0 / 7.0) * sea.current_tidal + xi * sea.current_wind
    return _scalar_or_array(u)


def wind_velocity(sea: SeaState, z: ArrayLike) -> float | NDArray[np.float64]:
    """Mean wind speed at heights ``z`` above the mean water level (eq 101).

    ``U(z) = (z / h)^(1/n) U(h)`` with ``h = sea.wind_reference_height``,
    ``n = sea.wind_exponent`` and ``U(h) = sea.wind_speed``; ``U = 0`` for ``z <= 0``.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m].

    Returns
    -------
    float or ndarray
        Wind speed [m/s], signed along ``+y``, same shape as ``z``.
    """
    z = np.asarray(z, dtype=float)
    if np.any(np.isnan(z)):
        raise ValueError("wind_velocity: z must not be NaN")
    zpos = np.maximum(z, 0.0)
    u = (zpos / sea.wind_reference_height) ** (1.0 / sea.wind_exponent) * sea.wind_speed
    return _scalar_or_array(np.where(z > 0.0, u, 0.0))
