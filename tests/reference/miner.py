"""Independent fatigue reference: ASTM E1049-85 rainflow counting (the ``rainflow``
package, not the library tlp_env uses) and the Palmgren-Miner sum on DNV-RP-C203 (2016)
Table 2-2 curve E in seawater with cathodic protection, written out from the standard.

Imports nothing of tlp_env.
"""

from __future__ import annotations

import rainflow

#: DNV-RP-C203 Table 2-2, curve E, seawater with cathodic protection: N <= 1e6 cycles:
#: m = 3, log10(a) = 11.610; N > 1e6: m = 5, log10(a) = 15.350 (S in MPa).
_M1, _LOG_A1, _M2, _LOG_A2 = 3.0, 11.610, 5.0, 15.350


def cycles_to_failure(stress_range_mpa: float) -> float:
    """N of curve E (seawater, CP) for a stress range [MPa]: the smaller-slope branch when
    the steep branch would give more than 1e6 cycles."""
    n1 = 10.0 ** _LOG_A1 * stress_range_mpa ** -_M1
    if n1 <= 1e6:
        return n1
    return 10.0 ** _LOG_A2 * stress_range_mpa ** -_M2


def miner_damage(tension: list[float], area: float, thickness: float, scf: float) -> float:
    """Miner's damage of the rainflow cycles of a top-tension record [N], with the stress
    ``scf (t / 25 mm)^0.2 T / A`` [Pa] (thickness exponent 0.20 above 25 mm)."""
    factor = scf * max(1.0, thickness / 0.025) ** 0.20 / area / 1e6  # MPa per N
    total = 0.0
    for rng, _mean, count, _i0, _i1 in rainflow.extract_cycles(tension):
        s = rng * factor
        if s > 0.0:
            total += count / cycles_to_failure(s)
    return total
