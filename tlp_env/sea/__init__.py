"""The sea: sea states, wave spectra, random-phase wave components, wave kinematics, current
and wind (the environmental input of the TLP model, Adrezin & Benaroya 1999, sections 7-9,
eqs 92-102), wave drift and the site climate. The modules import numpy, scipy,
:mod:`tlp_env.base` and (``drift_bem`` only, to compute its table) :mod:`tlp_env.params`.

Conventions
-----------
* SI units; angular frequencies in rad/s; wave numbers in rad/m.
* ``x`` is vertical, up from the seabed (``x = 0`` at the seabed, ``x = depth`` at the mean
  water level); ``y`` is horizontal.
* Waves propagate along ``+y``:
  ``eta(y, t) = sum_n a_n cos(k_n y - omega_n t + eps_n)`` (eq 92 summed over components).
* Currents and wind are signed speeds along ``+y`` (collinear with the waves).

``docs/sea.md`` ("Package layout") lists the modules. The model text (equations, sources, what
is neglected) is there too.
"""

from __future__ import annotations

from .common import G_DEFAULT
from .components import WaveComponents, wave_components
from .current import current_profile_parts, current_velocity
from .current_variation import (
    CurrentRamp,
    CurrentVariation,
    check_ramp_within,
    current_ramp,
    current_velocity_at,
    knot_interval,
    ramp_value,
    surface_current,
    surface_current_at_start,
)
from .dispersion import dispersion
from .gusts import (
    GustComponents,
    GustLevels,
    WindProfile,
    gust_components,
    gust_levels,
    gust_spectrum,
    mean_wind_speed,
    point_spectrum,
    profile_mean_speed,
    tail_components,
    variance_above,
    wind_profile,
    wind_speed_at,
)
from .kinematics import (
    STRETCHING_METHODS,
    WaveKinematics,
    depth_factors,
    elevation,
    kinematics,
    pressure_factor,
)
from .spectra import (
    JONSWAP_SIGMA_HIGH,
    JONSWAP_SIGMA_LOW,
    PM_ALPHA,
    PM_B_COEFFICIENT,
    spectral_density,
    spectral_moment0,
)
from .state import CURRENT_PROFILES, SPECTRA, WIND_SPECTRA, SeaState
from .wind import wind_velocity
from .wind_spectra import (
    api_spectrum,
    api_turbulence_intensity,
    npd_averaging_factor,
    npd_mean_profile,
    npd_spectrum,
    npd_turbulence_intensity,
)

__all__ = [
    "CURRENT_PROFILES",
    "G_DEFAULT",
    "JONSWAP_SIGMA_HIGH",
    "JONSWAP_SIGMA_LOW",
    "PM_ALPHA",
    "PM_B_COEFFICIENT",
    "SPECTRA",
    "STRETCHING_METHODS",
    "WIND_SPECTRA",
    "CurrentRamp",
    "CurrentVariation",
    "GustComponents",
    "GustLevels",
    "SeaState",
    "WaveComponents",
    "WaveKinematics",
    "WindProfile",
    "api_spectrum",
    "api_turbulence_intensity",
    "check_ramp_within",
    "current_profile_parts",
    "current_ramp",
    "current_velocity",
    "current_velocity_at",
    "depth_factors",
    "dispersion",
    "elevation",
    "gust_components",
    "gust_levels",
    "gust_spectrum",
    "kinematics",
    "knot_interval",
    "mean_wind_speed",
    "npd_averaging_factor",
    "npd_mean_profile",
    "npd_spectrum",
    "npd_turbulence_intensity",
    "point_spectrum",
    "pressure_factor",
    "profile_mean_speed",
    "ramp_value",
    "spectral_density",
    "spectral_moment0",
    "surface_current",
    "surface_current_at_start",
    "tail_components",
    "variance_above",
    "wave_components",
    "wind_profile",
    "wind_speed_at",
    "wind_velocity",
]
