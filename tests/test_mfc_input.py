"""The input of the model-free estimate F_hat = y'' - beta u (eqs. 24, 31) and of ADRC's observer
(its b0 u term): delivered through the nominal motor lag, or commanded, against an independent
integration of the lagged plant."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.integrate import solve_ivp

from mfcbench import make_airframe
from mfcbench.control import layout as L
from mfcbench.control.channel import channel_step, delivered_inputs
from mfcbench.control.config import ChannelGains, ControllerConfig, pack_controller
from mfcbench.control.tuning import derive
from mfcbench.metrics import tidy_rows
from mfcbench.scenario import build_spec, loads_scenario, plan_tasks
from mfcbench.sim.batch import simulate_runs

DATA = Path(__file__).resolve().parent / "data"
KEYS = ["case", "controller", "sample", "channel", "metric"]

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


def _eso_estimates(observer_input: str, n: int) -> np.ndarray:
    """ADRC's disturbance estimate z3 on the roll channel at samples 1..n, the observer started
    at the true state (y'_0, F) so that any departure from F is what the input makes."""
    gains = {
        ch: replace(ChannelGains.from_bandwidth(4.0), observer_bandwidth=60.0)
        for ch in L.CHANNEL_NAMES
    }
    cfg = ControllerConfig(
        "A",
        "adrc",
        gains,
        dt_s=T,
        estimator_input=observer_input,  # type: ignore[arg-type]
    )
    g, ob, _ = pack_controller(cfg, T, 1.0, (1 / BETA, 1 / BETA, 1.0), 9.81, 100.0, 3, TAU)
    cs = np.zeros((6, L.NCS))
    yd = _lagged_rates(n)
    ch = L.CH_PHI
    cs[ch, L.S_BETA_PREV] = BETA
    cs[ch, L.S_Z2] = yd[0]
    cs[ch, L.S_Z3] = F_TRUE
    u_prev = np.array([0.0, U_STEP, 0.0, 0.0])
    out = []
    for k in range(1, n + 1):
        delivered_inputs(cs, ob, u_prev, L.CH_PHI)
        channel_step(
            L.KIND_ADRC, ch, g, cs, np.zeros(3), 0.0, yd[k], 0.0, 0.0, 0.0, 0.0, 0.0, BETA, T, 0.0
        )
        out.append(cs[ch, L.S_Z3])
    return np.array(out)


def test_eso_with_the_delivered_input_carries_no_lag_bias() -> None:
    """With the delivered input the observer's model y'_k = y'_{k-1} + T (z3 + beta u_d) is the
    plant's exact sampled response, so z3 stays at F through the motor transient."""
    z3 = _eso_estimates("delivered", 400)
    assert np.max(np.abs(z3 - F_TRUE)) < 1e-6 * BETA * U_STEP


def test_eso_with_the_commanded_input_absorbs_minus_b0_times_the_lag() -> None:
    """With the command the observer sees the disturbance F - beta (u_c - u_d,k), u_d,k the mean
    delivered input over interval k: -beta U c p^(k-1) from rest (as in the MFC test above). Its
    estimate is a unit-DC-gain filter of that disturbance, so the summed bias equals the summed
    -b0 (u_c - u_d): sum_k beta U c p^(k-1) = beta U c / (1 - p) = beta U tau / T."""
    n = 400
    z3 = _eso_estimates("commanded", n)
    assert np.sum(z3 - F_TRUE) == pytest.approx(-BETA * U_STEP * TAU / T, rel=1e-6)
    assert np.min(z3 - F_TRUE) < -0.3 * F_TRUE  # a large transient bias, not a rounding
    assert abs(z3[-1] - F_TRUE) < 1e-6 * F_TRUE  # gone once the motor has settled


def test_delivered_input_raises_only_the_bandwidths_of_the_laws_that_subtract_it() -> None:
    """The derived-gains rule sees the same input as the kernel: on the F450 the attitude
    bandwidth of the MFC family and of ADRC (its observer's b0 u) rises with the delivered
    input; PID's and SMC's, which subtract no input, do not move."""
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

    for kind in ("pid", "smc"):
        assert w_att(kind, "delivered") == w_att(kind, "commanded")
    for kind in ("ipid", "rmfc", "smc_mfc", "adrc"):
        assert w_att(kind, "delivered") > 1.3 * w_att(kind, "commanded")


def _fly(observer_input: str) -> pd.DataFrame:
    """tests/data/adrc-input.yaml with every ADRC's ``observer.input`` set, its metrics."""
    data = yaml.safe_load((DATA / "adrc-input.yaml").read_text())
    for c in data["controllers"]:
        c["observer"] = {**c.get("observer", {}), "input": observer_input}
    scenario = loads_scenario(yaml.safe_dump(data), "adrc-input.yaml")
    tasks = plan_tasks(scenario)
    results = simulate_runs([build_spec(scenario, t, history=False) for t in tasks])
    rows = [
        (t.case, t.controller, t.sample, ch, m, v)
        for t, r in zip(tasks, results, strict=True)
        for ch, m, v in tidy_rows(r.metrics)
    ]
    return pd.DataFrame(rows, columns=[*KEYS, "value"])


def test_commanded_observer_input_reproduces_the_previous_adrc_numbers() -> None:
    """``observer.input: commanded`` is ADRC as it flew before the choice existed (metrics of
    the same file from that version, derived and given gains): every metric to rtol 1e-9 (atol
    1e-12, as the baselines: the roll input's chattering in the nominal case is rounding noise
    of about 7e-14 that the last bits of the plant's angles move); the delivered input (the
    default) moves them."""
    ref = pd.read_csv(DATA / "adrc-commanded-reference.csv")
    for observer_input, same_expected in (("commanded", True), ("delivered", False)):
        merged = ref.merge(_fly(observer_input), on=KEYS, suffixes=("_ref", "_new"))
        assert len(merged) == len(ref)
        b = merged["value_ref"].to_numpy()
        c = merged["value_new"].to_numpy()
        same = np.isclose(c, b, rtol=1e-9, atol=1e-12) | (np.isnan(b) & np.isnan(c))
        if same_expected:
            assert same.all(), merged[~same].head().to_string()
        else:
            pos = merged["channel"].eq("pos3d") & merged["metric"].eq("rmse")
            assert not same[pos.to_numpy()].any()
