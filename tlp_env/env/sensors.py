"""The instruments of ``tlp_env/StationKeeping-v2``: what each observation entry reads, its
noise in SI units and where that noise level comes from.

v0 and v1 give the noise of each entry in observation units and switch it off by default;
v2 reads its platform as the platform reads itself, with every instrument's noise on
(``sensor_noise=1``) and the current from an ADCP averaged over :data:`ADCP_WINDOW`.
``sensor_noise=0`` gives the ideal sensors (no noise, and the exact, lag-free current at
mid-draft in place of the ADCP), the v1 readings of the same quantities.

:data:`SENSORS_V2` is the one table: the observation entries, the documentation table
(:func:`sensor_table`) and the noise (:class:`ObserverV2`) all come from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .observation import WIND_AVERAGE, ObservationEntry, Observer
from .settings import EnvSettings

__all__ = ["ADCP_WINDOW", "INDEX_V2", "OBSERVATION_V2", "OBSERVATION_V2_IDEAL", "SENSORS_V2",
           "ObserverV2", "Sensor", "sensor_table"]

ADCP_WINDOW = 120.0
"""Averaging window of the ADCP's current reading [s]: a 2-minute ensemble of 1 Hz pings,
long against the 7-12 s waves (their orbital velocity averages out to a few per cent),
short against the 10-40 min eddy ramps."""


@dataclass(frozen=True)
class Sensor:
    """One instrument reading in the v2 observation.

    Attributes
    ----------
    entry : ObservationEntry
        The observation entry (its ``noise`` is unused: see ``sigma``).
    sigma : float
        Standard deviation of the reading's noise [SI unit of the quantity] at
        ``sensor_noise=1``.
    instrument : str
        The instrument class.
    source : str
        Where ``sigma`` comes from.
    ideal : ObservationEntry or None
        The entry read instead with ``sensor_noise=0`` (None: the same entry).
    """

    entry: ObservationEntry
    sigma: float
    instrument: str
    source: str
    ideal: ObservationEntry | None = None


_GNSS = ("GNSS with a precise-point-positioning correction service (Fugro Starfix, Veripos "
         "Apex class): about 0.1 m horizontal, 0.2 m vertical (95 %), plus the lever arm "
         "from the deck antenna to the keel corrected with the MRU's pitch")
SENSORS_V2: tuple[Sensor, ...] = (
    Sensor(ObservationEntry("surge", "hull surge (keel pin) from the wellhead, along +y "
                            "(GNSS)", "/ 22.5 m", scale=22.5), 0.10, "GNSS (PPP)", _GNSS),
    Sensor(ObservationEntry("surge_velocity", "hull surge velocity (GNSS Doppler)",
                            "/ 1 m/s"), 0.02, "GNSS Doppler velocity",
           "receiver data sheets give 0.02-0.05 m/s RMS for Doppler velocity"),
    Sensor(ObservationEntry("pitch", "hull pitch, towards +y (MRU)", "/ 1e-3 rad",
                            scale=1e-3), 3.5e-4, "motion reference unit",
           "Kongsberg Seatex MRU 5 class: roll and pitch 0.02 deg RMS (3.5e-4 rad)"),
    Sensor(ObservationEntry("pitch_rate", "hull pitch rate (MRU)", "/ 1e-3 rad/s",
                            scale=1e-3), 3.5e-4, "motion reference unit",
           "MRU angular-rate output, about 0.02 deg/s RMS"),
    Sensor(ObservationEntry("tension_top", "axial tendon tension at the keel (load cell)",
                            "(T - T0) / T0", scale="tension_top_still",
                            offset="tension_top_still"), 0.17e6, "tendon load cell",
           "tendon tension monitoring: +/-1 % of the 2 T0 rating (95 %), 0.5 % of T0 "
           "(0.17 MN) standard deviation"),
    Sensor(ObservationEntry("tension_bottom", "axial tendon tension at the anchor (load "
                            "cell)", "(T - Tb0) / T0", scale="tension_top_still",
                            offset="tension_bottom_still"), 0.17e6, "tendon load cell",
           "as the top load cell"),
    Sensor(ObservationEntry("stroke", "tensioner stroke, > 0 pulls the tendon in (encoder)",
                            "/ max(|stroke limits|)", scale="stroke_scale"), 0.001,
           "cylinder position transducer",
           "magnetostrictive position sensors (MTS Temposonics class): linearity 0.01 % "
           "of full stroke; 1 mm standard deviation covers the mounting"),
    Sensor(ObservationEntry("stroke_command", "commanded stroke (the last action in metres)",
                            "/ max(|stroke limits|)", scale="stroke_scale"), 0.0,
           "the controller's own command", "exact"),
    Sensor(ObservationEntry("setdown", "set-down l - L, hull lowered (GNSS height)",
                            "/ 1 m"), 0.10, "GNSS (PPP) height", _GNSS),
    Sensor(ObservationEntry("wave_elevation", "wave elevation at the hull (wave radar)",
                            "/ 10 m", scale=10.0), 0.05, "downward-looking wave radar",
           "Miros / Rosemount WaveRadar class: a few cm of accuracy; 0.05 m with the "
           "platform's own motion removed"),
    Sensor(ObservationEntry("flow_hull", "ADCP current at mid-draft, 2-minute ensemble mean "
                            "(current + what the waves leave)", "/ 2 m/s", scale=2.0,
                            average=ADCP_WINDOW, key="adcp_current"), 0.01,
           "hull-mounted ADCP (300 kHz)",
           "Teledyne RDI Workhorse class: single-ping 2-3 cm/s in 4 m cells, +/-0.5 % +/-0.5 "
           "cm/s accuracy; the 2-minute mean's error is dominated by the motion "
           "correction, 1 cm/s",
           ideal=ObservationEntry("current_hull", "current at mid-draft, exact (ideal "
                                  "sensors)", "/ 2 m/s", scale=2.0, key="adcp_current")),
    Sensor(ObservationEntry("wind_speed", "anemometer at the reference height, "
                            "instantaneous (mean + gust), along +y", "/ 20 m/s", scale=20.0),
           0.3, "ultrasonic anemometer",
           "Gill WindObserver class: +/-2 % at 12 m/s; 0.3 m/s with the mast's flow "
           "distortion"),
    Sensor(ObservationEntry("wind_speed", "anemometer, running 10-minute mean", "/ 20 m/s",
                            scale=20.0, average=WIND_AVERAGE, key="wind_mean"), 0.2,
           "ultrasonic anemometer", "the 10-minute mean keeps the calibration error "
           "(about 2 %), not the gust noise"),
)
"""The v2 instruments, in observation order."""

OBSERVATION_V2: tuple[ObservationEntry, ...] = tuple(s.entry for s in SENSORS_V2)
"""Observation entries of ``tlp_env/StationKeeping-v2`` (default, realistic sensors)."""
OBSERVATION_V2_IDEAL: tuple[ObservationEntry, ...] = tuple(s.ideal or s.entry
                                                           for s in SENSORS_V2)
"""Observation entries of v2 with ``sensor_noise=0`` (ideal sensors)."""
#: Name -> position in the v2 observation vector (both tables).
INDEX_V2: dict[str, int] = {e.label: i for i, e in enumerate(OBSERVATION_V2)}


def sensor_table() -> str:
    """The v2 observation and noise table in Markdown (docs/env.md, v2)."""
    lines = ["| Num | Observation | Unit | Scaling | Instrument | Noise (1 sigma) | Source |",
             "|---|---|---|---|---|---|---|"]
    for i, s in enumerate(SENSORS_V2):
        e = s.entry
        noise = f"{s.sigma:g} {e.unit}" if s.sigma else "none"
        if e.average:
            noise += f"; mean over {e.average:g} s"
        lines.append(f"| {i} | {e.description} | {e.unit} | {e.scaling} | {s.instrument} | "
                     f"{noise} | {s.source} |")
    return "\n".join(lines)


class ObserverV2(Observer):
    """The :class:`~tlp_env.env.observation.Observer` of v2: the noise of each entry is
    :attr:`Sensor.sigma` (SI) divided by the entry's scale, times ``sensor_noise``; with
    ``sensor_noise=0`` the ideal table (:data:`OBSERVATION_V2_IDEAL`)."""

    def __init__(self, settings: EnvSettings) -> None:
        ideal = settings.sensor_noise == 0.0
        super().__init__(settings, OBSERVATION_V2_IDEAL if ideal else OBSERVATION_V2)
        sigma = np.array([s.sigma for s in SENSORS_V2])
        self.noise = settings.sensor_noise * sigma / np.abs(self.scale)
        self.noisy = bool(self.noise.any())
