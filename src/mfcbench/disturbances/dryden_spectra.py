"""The low-altitude Dryden turbulence of MIL-F-8785C sec. 3.7 (MIL-HDBK-1797 app. A): its
scale lengths, intensities and spectra.

The standard's definitions (h in ft, clamped to its validity range 10-1000 ft; W20 the wind
speed at 20 ft for the light/moderate/severe intensities), in SI units at the interface. The
shaping filters that realise these spectra are :mod:`mfcbench.disturbances.dryden_discretisation`,
the turbulence model that runs them :mod:`mfcbench.disturbances.dryden`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .wind_model import FloatArray

__all__ = [
    "FT",
    "KT",
    "MAX_ALTITUDE_M",
    "MIN_AIRSPEED_M_S",
    "MIN_ALTITUDE_M",
    "W20_BY_INTENSITY",
    "Intensity",
    "dryden_length_scales",
    "dryden_psd",
    "dryden_sigmas",
]

Intensity = Literal["light", "moderate", "severe"]

#: Foot [m] and knot [m/s].
FT = 0.3048
KT = 1852.0 / 3600.0
#: Wind speed at 20 ft W20 [m/s] per intensity (MIL-F-8785C sec. 3.7.2.3: 15, 30, 45 kt).
W20_BY_INTENSITY: dict[str, float] = {
    "light": 15.0 * KT,
    "moderate": 30.0 * KT,
    "severe": 45.0 * KT,
}
#: Validity range of the low-altitude model, 10 ft <= h <= 1000 ft; altitudes are clamped to it.
MIN_ALTITUDE_M = 10.0 * FT
MAX_ALTITUDE_M = 1000.0 * FT
#: Airspeeds below this are raised to it (the Dryden filters have time constants L/V).
MIN_AIRSPEED_M_S = 0.5


def _altitude_ft(altitude_m: ArrayLike) -> FloatArray:
    return np.clip(np.asarray(altitude_m, dtype=np.float64) / FT, 10.0, 1000.0)


def dryden_length_scales(altitude_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Low-altitude scale lengths (L_u, L_v, L_w) [m], MIL-F-8785C sec. 3.7.2.3 (MIL-HDBK-1797
    app. A): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, h in ft clamped to [10, 1000] ft."""
    h = _altitude_ft(altitude_m)
    l_u = h / (0.177 + 0.000823 * h) ** 1.2 * FT
    return l_u, l_u.copy(), h * FT


def dryden_sigmas(
    altitude_m: ArrayLike, wind_speed_20ft_m_s: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Low-altitude intensities (sigma_u, sigma_v, sigma_w) [m/s], MIL-F-8785C sec. 3.7.2.3:
    sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h [ft], clamped)."""
    h = _altitude_ft(altitude_m)
    sigma_w = np.full_like(h, 0.1 * wind_speed_20ft_m_s)
    sigma_u = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    return sigma_u, sigma_u.copy(), sigma_w


def dryden_psd(
    omega_rad_s: ArrayLike,
    *,
    altitude_m: float,
    airspeed_m_s: float,
    wind_speed_20ft_m_s: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Dryden spectra (Phi_u, Phi_v, Phi_w) [(m/s)^2/(rad/s)] in temporal frequency omega [rad/s],
    one-sided (int_0^inf Phi d omega = sigma^2), MIL-F-8785C sec. 3.7.2.2:
    Phi_u = sigma_u^2 2 L_u/(pi V) / (1 + (L_u omega/V)^2),
    Phi_{v,w} = sigma^2 L/(pi V) (1 + 3 (L omega/V)^2) / (1 + (L omega/V)^2)^2."""
    omega = np.asarray(omega_rad_s, dtype=np.float64)
    v = max(float(airspeed_m_s), MIN_AIRSPEED_M_S)
    l_u, l_v, l_w = (float(x) for x in dryden_length_scales(altitude_m))
    s_u, s_v, s_w = (float(x) for x in dryden_sigmas(altitude_m, wind_speed_20ft_m_s))

    def lateral(sigma: float, length: float) -> FloatArray:
        x2 = (length * omega / v) ** 2
        return sigma**2 * length / (np.pi * v) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2

    phi_u = s_u**2 * 2.0 * l_u / (np.pi * v) / (1.0 + (l_u * omega / v) ** 2)
    return phi_u, lateral(s_v, l_v), lateral(s_w, l_w)
