"""Linearised loop margins of the Fig. 6 cascade, per channel and per control law.

Each loop is linearised about hover (all angles and rates zero, u_z = m g) and analysed in
discrete time at the controller period T, exactly as the closed-loop kernel runs it:

- plant: the double integrator of eq. (22), q'' = beta_q u_q, behind the first-order motor
  (time constant tau [s]: tau Omega' = Omega_cmd - Omega, and T = b Omega^2 lags with the same
  tau about hover), driven through the controller's zero-order hold and an optional input delay
  (computation + actuator latency, a multiple of the simulation step), discretised exactly
  (matrix exponential over each simulation step, so a delay need not be a multiple of T);
- the law of ``control.channel.channel_step`` with its sampled integral (rectangle rule), its
  estimator (first difference of the measured rate plus first-order filter, the Fliess-Join
  window as the FIR filters of ``algebraic_weights``, the oracle, or ADRC's reduced-order ESO on
  the measured rate) and the input the estimator believes acted (for z, phi, theta, psi its own
  previous output, through the nominal motor lag for the MFC family and ADRC's observer with
  ``estimator_input: delivered``, as control.channel.delivered_inputs; eq. 20 at the measured
  attitude, trapezoid over the sample, for x, y);
- the position loop (x, y) contains the closed attitude loop: the command filter of phi_r,
  theta_r (critically damped, w_f = 1 / tau_ref, semi-implicit Euler as in the kernel), the
  attitude law and its plant, and x'' = g theta.

The loop is broken at the controller's output (u_z, u_phi, u_theta, u_psi; u_x for the position
loop): L(z) = -(response of the law's output to a unit plant input), evaluated on the unit
circle z = exp(j w T), 0 < w < pi / T. Phase margin: 180 deg + angle L at every gain crossover
|L| = 1 (the smallest one); gain margin: -20 log10 |L| at every phase crossover above the last
gain crossover. Signals are phasors (complex arrays over the frequency grid), so a sweep costs a
few dozen vector operations; scipy is not needed.

Inside the boundary layer the switching term K_s sat(s / Phi) is the linear gain K_s / Phi on
s; the gyroscopic terms Fbar vanish at hover; iPID's constant alpha enters through the ratio
alpha / beta_nominal (1 at the default, docs/theory.md).

This module closes the loops and reads their margins; the law's phasors are in
:mod:`mfcbench.control.law_phasors`, the plant's in :mod:`mfcbench.control.plant_phasors`, and
the check of a controller's every loop against the thresholds in
:mod:`mfcbench.control.loop_checks`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .law_phasors import CArray, LawModel, acted_input, law_response
from .plant_phasors import channel_plant, plant_response

__all__ = ["LoopMargin", "attitude_loop", "margins_of", "position_loop"]

GRAVITY = 9.81


@dataclass(frozen=True)
class LoopMargin:
    """Phase margin [deg] at the gain crossover w_c [rad/s] and gain margin [dB] (inf: no phase
    crossover above w_c) of one loop."""

    phase_margin_deg: float
    gain_margin_db: float
    crossover_rad_s: float


def _grid(dt: float, n: int = 400) -> NDArray[np.float64]:
    """The frequencies of a sweep [rad/s]: log-spaced from 1e-4 to just below pi / T."""
    nyq = math.pi / dt
    return np.logspace(math.log10(nyq * 1e-4), math.log10(nyq * 0.9999), n)


def attitude_loop(
    law: LawModel,
    dt: float,
    tau: float,
    substeps: int = 1,
    delay_steps: int = 0,
    w: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], CArray]:
    """L(e^{jwT}) of a loop whose law sees its own previous output (z, phi, theta, psi)."""
    w = _grid(dt) if w is None else w
    zi = np.exp(-1j * w * dt)
    a, b = channel_plant(tau)
    x, last = plant_response(a, b, zi, dt, substeps, delay_steps)
    acc = x[:, 2] if tau > 0 else last
    k = law_response(law, zi, dt)
    gain = k.get("y", zi) * x[:, 0] + k.get("yd", zi) * x[:, 1] + k.get("acc", zi) * acc
    # u = gain w + K_ua D u  ->  u / w = gain / (1 - K_ua D), D = acted_input (z^-1: command)
    return w, -gain / (1.0 - k.get("ua", zi) * acted_input(law, zi, dt))


def position_loop(
    law: LawModel,
    inner: LawModel,
    dt: float,
    tau: float,
    ref_filter_tau_s: float,
    substeps: int = 1,
    delay_steps: int = 0,
    w: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], CArray]:
    """L(e^{jwT}) of the x (or y) loop broken at u_x, with the attitude loop closed inside
    (command filter, attitude law ``inner``, motor, x'' = g theta)."""
    w = _grid(dt) if w is None else w
    zi = np.exp(-1j * w * dt)
    g = GRAVITY
    if tau > 0:
        a = np.zeros((5, 5))
        a[0, 1] = 1.0
        a[1, 2] = g
        a[2, 3] = 1.0
        a[3, 4] = 1.0
        a[4, 4] = -1.0 / tau
        b = np.array([0.0, 0.0, 0.0, 0.0, 1.0 / tau])
    else:
        a = np.zeros((4, 4))
        a[0, 1] = 1.0
        a[1, 2] = g
        a[2, 3] = 1.0
        b = np.array([0.0, 0.0, 0.0, 1.0])
    x, last = plant_response(a, b, zi, dt, substeps, delay_steps)  # per unit u_theta
    acc_th = x[:, 4] if tau > 0 else last
    # command filter of theta_r = u_x (kernel: semi-implicit Euler at the controller period)
    wf = 1.0 / ref_filter_tau_s
    c1 = dt / (1.0 - zi)
    rdd = wf**2 / (1.0 + wf**2 * zi * c1**2 + 2.0 * wf * zi * c1)
    rd = c1 * rdd
    rp = c1 * rd
    ki = law_response(inner, zi, dt)
    loop_i = (
        ki.get("y", zi) * x[:, 2]
        + ki.get("yd", zi) * x[:, 3]
        + ki.get("acc", zi) * acc_th
        + ki.get("ua", zi) * acted_input(inner, zi, dt)
    )
    drive = ki.get("r", zi) * rp + ki.get("rd", zi) * rd + ki.get("rdd", zi) * rdd
    u_th = drive / (1.0 - loop_i)  # u_theta per unit u_x
    theta = x[:, 2] * u_th
    ko = law_response(law, zi, dt, beta=g)
    ux = (
        ko.get("y", zi) * x[:, 0] * u_th
        + ko.get("yd", zi) * x[:, 1] * u_th
        + ko.get("acc", zi) * g * theta
        + ko.get("ua", zi) * 0.5 * (1.0 + zi) * theta
    )
    return w, -ux


def margins_of(w: NDArray[np.float64], loop: CArray) -> LoopMargin:
    """Smallest phase margin over the gain crossovers, gain margin above the last crossover."""
    mag = np.abs(loop)
    lm = np.log(mag)
    ph = np.angle(loop)
    pms: list[tuple[float, float]] = []
    idx = np.flatnonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))
    for i in idx:
        f = lm[i] / (lm[i] - lm[i + 1])
        d = np.angle(loop[i + 1] / loop[i])
        phase = ph[i] + f * d
        wc = math.exp(math.log(w[i]) + f * (math.log(w[i + 1]) - math.log(w[i])))
        pm = math.degrees((phase + 2 * math.pi) % (2 * math.pi)) - 180.0
        pms.append((pm, wc))
    if not pms:
        # never crosses: |L| < 1 everywhere (stable, infinite margin) or > 1 up to Nyquist
        if mag[-1] >= 1.0:
            return LoopMargin(-180.0, -math.inf, float(w[-1]))
        return LoopMargin(180.0, math.inf, 0.0)
    pm, wc = min(pms)
    last_wc = max(p[1] for p in pms)
    gm = math.inf
    im = loop.imag
    jdx = np.flatnonzero((np.sign(im[:-1]) != np.sign(im[1:])) & (w[:-1] >= last_wc))
    for j in jdx:
        f = im[j] / (im[j] - im[j + 1])
        re = loop.real[j] + f * (loop.real[j + 1] - loop.real[j])
        if re < 0:
            gm = min(gm, -20.0 * math.log10(-re))
    return LoopMargin(pm, gm, wc)
