"""The input of the model-free estimate F_hat = y'' - beta u (eqs. 24, 31): delivered through the
nominal motor lag, or commanded, against an independent integration of the lagged plant."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mfcbench import make_airframe
from mfcbench.control import layout as L
from mfcbench.control.channel import channel_step, delivered_inputs
from mfcbench.control.config import ChannelGains, ControllerConfig, pack_controller
from mfcbench.control.tuning import derive

TAU = 0.02  # motor time constant [s]
T = 0.005  # controller period [s]
BETA = 1.0 / 6.228e-3  # roll channel of the OS4, 1 / I_x [1/(kg m^2)]
F_TRUE = 3.0  # constant disturbance [rad/s^2]
U_STEP = 0.02  # held roll moment command from k = 0 [N m]


def _lagged_rates(n: int) -> np.ndarray:
    """y'(k T), k = 0..n, of y'' = F + beta a, tau a' = u - a, a(0) = 0, u = U_STEP held (scipy
    at tight tolerance: an independent reference)."""
    sol = solve_ivp(
        lambda t, s: [F_TRUE + BETA * s[1], (U_STEP - s[1]) / TAU],
        (0.0, n * T),
        [0.0, 0.0],
        t_eval=np.arange(n + 1) * T,
        rtol=1e-12,
        atol=1e-14,
        method="DOP853",
    )
    return sol.y[0]


def _estimates(estimator_input: str, n: int) -> np.ndarray:
    """F_hat_delta of R-MFC's roll channel (first difference, no filter) at samples 1..n."""
    gains = {ch: ChannelGains.from_bandwidth(4.0) for ch in L.CHANNEL_NAMES}
    cfg = ControllerConfig(
        "R",
        "rmfc",
        gains,
        dt_s=T,
        filter_tau_s=0.0,
        estimator_input=estimator_input,  # type: ignore[arg-type]
    )
    g, ob, _ = pack_controller(cfg, T, 1.0, (1 / BETA, 1 / BETA, 1.0), 9.81, 100.0, 3, TAU)
    cs = np.zeros((6, L.NCS))
    est = np.zeros(3)
    yd = _lagged_rates(n)
    ch = L.CH_PHI
    cs[ch, L.S_BETA_PREV] = BETA
    cs[ch, L.S_YD_PREV] = yd[0]
    u_prev = np.array([0.0, U_STEP, 0.0, 0.0])
    out = []
    for k in range(1, n + 1):
        delivered_inputs(cs, ob, u_prev, L.CH_PHI)
        channel_step(L.KIND_RMFC, ch, g, cs, est, 0.0, yd[k], 0.0, 0.0, 0.0, 0.0, 0.0, BETA, T, 0.0)
        out.append(cs[ch, L.S_FHAT])
    return np.array(out)


def test_delivered_input_recovers_the_constant_disturbance_at_once() -> None:
    """With the lagged input the first difference of the rate equals F + beta x (mean lagged
    input over the interval) exactly: F_hat = F from the first sample on."""
    f_hat = _estimates("delivered", 40)
    assert np.max(np.abs(f_hat - F_TRUE)) < 1e-6 * BETA * U_STEP


def test_commanded_input_is_biased_by_the_motor_transient() -> None:
    """With the command, F_hat_k - F = beta (mean of a over [t_{k-1}, t_k] - U): for a step from
    rest a(t) = U (1 - exp(-t / tau)), so the bias is -beta U c p^(k-1), p = exp(-T / tau),
    c = (tau / T)(1 - p): 0.85 beta U at the first sample (2.7 rad/s^2 against F = 3), decaying
    with the motor."""
    n = 40
    f_hat = _estimates("commanded", n)
    p = math.exp(-T / TAU)
    c = TAU / T * (1.0 - p)
    bias = -BETA * U_STEP * c * p ** np.arange(n)
    assert f_hat - F_TRUE == pytest.approx(bias, abs=1e-6 * BETA * U_STEP)
    assert abs(bias[0]) > 0.5 * F_TRUE  # not a small effect
    assert abs(f_hat[-1] - F_TRUE) < 0.01 * abs(bias[0])  # it converges with the motor


def test_delivered_input_raises_only_the_model_free_bandwidths() -> None:
    """The derived-gains rule sees the same input as the kernel: on the F450 the MFC family's
    attitude bandwidth rises with the delivered input; PID's, SMC's and ADRC's do not move."""
    af = make_airframe("X4", "f450")
    empty = {ch: ChannelGains(0.0, 0.0, 0.0) for ch in L.CHANNEL_NAMES}

    def w_att(kind: str, estimator_input: str) -> float:
        cfg = ControllerConfig(
            "c",
            kind,
            empty,
            dt_s=T,
            filter_tau_s=0.03,
            estimator_input=estimator_input,  # type: ignore[arg-type]
        )
        return derive(replace(cfg), af).gains["phi"].kd / 3.0

    for kind in ("pid", "smc", "adrc"):
        assert w_att(kind, "delivered") == w_att(kind, "commanded")
    for kind in ("ipid", "rmfc", "smc_mfc"):
        assert w_att(kind, "delivered") > 1.3 * w_att(kind, "commanded")
