"""Controller configurations: per-channel gains, validation rules, and packing into kernel arrays.

Rules checked, each error naming the controller, the channel and the rule:
- the closed-loop polynomial s^3 + K_D s^2 + K_P s + K_I of eq. (28) must be Hurwitz
  (Routh: K_D > 0, K_P > 0, K_I >= 0, K_D K_P > K_I; paper footnote 2);
- sliding gains K_s and boundary layers Phi must be > 0 (SMC, SMC-MFC);
- ADRC observer bandwidth omega_o must be > 0 and below the Nyquist rate pi / dt;
- iPID's constant gain alpha (eq. 23) must be > 0 when given (0: the nominal hover value).

Gains left out are derived from the airframe by :mod:`mfcbench.control.tuning`; every loop is
checked for its margins by :mod:`mfcbench.control.loop_checks` (docs/tuning.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..sim.contracts import LEVEL_U
from . import layout as L

Kind = Literal["pid", "ipid", "rmfc", "smc", "smc_mfc", "adrc"]
Differentiator = Literal["finite_difference", "algebraic", "exact"]
EstimatorInput = Literal["delivered", "commanded"]

#: the laws whose estimate of F subtracts the input that acted (eqs. 24, 31)
MFC_KINDS = ("ipid", "rmfc", "smc_mfc")
#: the laws whose estimator subtracts an input: the MFC estimate of F (eqs. 24, 31) and ADRC's
#: extended state observer (its b0 u term, Gao 2003); the same choice ``estimator_input``
#: applies to all of them (docs/tuning.md, "The input of the model-free estimate")
INPUT_KINDS = (*MFC_KINDS, "adrc")

__all__ = [
    "INPUT_KINDS",
    "MFC_KINDS",
    "ChannelGains",
    "ControllerConfig",
    "ControllerConfigError",
    "algebraic_weights",
    "delivered_lag",
    "eso_matrices",
    "hover_alpha",
    "pack_controller",
    "sees_delivered_input",
]


class ControllerConfigError(ValueError):
    """A controller whose gains break a stability or sampling rule."""


@dataclass(frozen=True)
class ChannelGains:
    """Gains of one channel: K_P [1/s^2], K_I [1/s^3], K_D [1/s]; sliding gain K_s [channel
    acceleration units] and boundary layer Phi; ADRC observer bandwidth omega_o [rad/s];
    anti-windup limit on |int e|; iPID's constant input gain alpha of eq. (23) [channel
    acceleration per unit input; 0: the nominal hover value, :func:`hover_alpha`]."""

    kp: float
    ki: float
    kd: float
    ks: float = 0.0
    phi: float = 0.0
    observer_bandwidth: float = 0.0
    integral_limit: float = math.inf
    alpha: float = 0.0

    @staticmethod
    def from_bandwidth(omega_rad_s: float, *, integral: bool = True) -> ChannelGains:
        """Poles at -omega (triple; double with integral=False): the one tuning rule of the
        study, the same for every controller, ADRC included (K_D = 3w, K_P = 3w^2, K_I = w^3)."""
        w = omega_rad_s
        if integral:
            return ChannelGains(kp=3 * w * w, ki=w**3, kd=3 * w)
        return ChannelGains(kp=w * w, ki=0.0, kd=2 * w)


@dataclass(frozen=True)
class ControllerConfig:
    """One controller variant: a kind, its channel gains, sample time dt_s [s] and options.

    ``gains`` maps channel name (x, y, z, phi, theta, psi) to :class:`ChannelGains`.
    ``differentiator`` selects the estimate of y'' of the MFC family; ``filter_tau_s`` is the
    low-pass time constant of the finite difference; ``window`` the algebraic window in samples;
    ``estimator_input`` the input the MFC estimate of F and ADRC's observer subtract
    (:data:`INPUT_KINDS`): ``delivered`` (the held command through the nominal first-order motor
    lag, control.channel.delivered_inputs) or ``commanded`` (the held command itself, eq. 24 read
    literally; ADRC's b0 u with u the command, as in Gao 2003).
    """

    name: str
    kind: Kind
    gains: dict[str, ChannelGains]
    dt_s: float = 0.01
    differentiator: Differentiator = "finite_difference"
    filter_tau_s: float = 0.0
    window: int = 5
    estimator_input: EstimatorInput = "delivered"
    tilt_max_rad: float = math.radians(35.0)
    thrust_min_ratio: float = 0.1  # u_z >= ratio * m g
    thrust_max_ratio: float = 2.5  # u_z <= ratio * m g (also limited by the rotors)
    ref_filter_tau_s: float = 0.02
    extra: dict[str, float] = field(default_factory=dict)

    def with_gains(self, **channels: ChannelGains) -> ControllerConfig:
        return replace(self, gains={**self.gains, **channels})

    def validate(self, sim_dt_s: float | None = None) -> None:
        """Raise ControllerConfigError naming the controller, channel and rule broken."""
        who = f"controller {self.name!r} ({self.kind})"
        if self.kind not in L.KIND_NAMES:
            raise ControllerConfigError(f"{who}: unknown kind (known: {', '.join(L.KIND_NAMES)})")
        if not self.dt_s > 0:
            raise ControllerConfigError(f"{who}: dt_s must be > 0 (got {self.dt_s})")
        if sim_dt_s is not None:
            ratio = self.dt_s / sim_dt_s
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ControllerConfigError(
                    f"{who}: dt_s = {self.dt_s} s must be a multiple of the simulation step "
                    f"{sim_dt_s} s"
                )
        if self.differentiator == "algebraic" and (self.window < 3 or self.window % 2 == 0):
            raise ControllerConfigError(
                f"{who}: algebraic window must be an odd number of samples >= 3 (Simpson), "
                f"got {self.window}"
            )
        missing = [c for c in L.CHANNEL_NAMES if c not in self.gains]
        if missing:
            raise ControllerConfigError(f"{who}: no gains for channel(s) {', '.join(missing)}")
        for ch in L.CHANNEL_NAMES:
            g = self.gains[ch]
            where = f"{who}, channel {ch}"
            if not (g.kd > 0 and g.kp > 0 and g.ki >= 0):
                raise ControllerConfigError(
                    f"{where}: s^3 + K_D s^2 + K_P s + K_I is not Hurwitz: need K_D > 0, K_P > 0, "
                    f"K_I >= 0 (got K_P={g.kp}, K_I={g.ki}, K_D={g.kd})"
                )
            if g.kd * g.kp <= g.ki:
                raise ControllerConfigError(
                    f"{where}: s^3 + K_D s^2 + K_P s + K_I is not Hurwitz: need K_D K_P > K_I "
                    f"(got {g.kd} * {g.kp} = {g.kd * g.kp:g} <= {g.ki})"
                )
            if self.kind in ("smc", "smc_mfc"):
                if not g.ks > 0:
                    raise ControllerConfigError(
                        f"{where}: sliding gain K_s must be > 0 (got {g.ks})"
                    )
                if not g.phi > 0:
                    raise ControllerConfigError(
                        f"{where}: boundary layer Phi must be > 0 (got {g.phi})"
                    )
            if self.kind == "ipid" and g.alpha < 0:
                raise ControllerConfigError(f"{where}: alpha must be > 0 (got {g.alpha})")
            if self.kind == "adrc":
                nyquist = math.pi / self.dt_s
                if not 0 < g.observer_bandwidth < nyquist:
                    raise ControllerConfigError(
                        f"{where}: observer bandwidth must be in (0, pi/dt = {nyquist:.4g}) rad/s "
                        f"(Nyquist rate of dt = {self.dt_s} s), got {g.observer_bandwidth}"
                    )


def eso_matrices(omega_o: float, dt: float) -> NDArray[np.float64]:
    """ADRC's reduced-order extended state observer on the measured rate, in discrete time.

    For y'' = F + v with y' measured (every law uses the measured rate, docs/theory.md), the
    extended state (z2, z3) estimates (y', F). Under the controller's zero-order hold the
    sampled model is exact: y'_k = y'_{k-1} + dt (F + v), v the input held over the last
    sample. The observer is the current estimator of that model (Franklin, Powell and Workman,
    *Digital Control of Dynamic Systems*, 3rd ed., 1998, sec. 8.2): predict with it, correct
    with the fresh y'_k by K = (1 - p^2, (1 - p)^2 / dt), which places both error poles at
    p = exp(-w_o dt), the image of the continuous double pole -w_o (Gao 2003's bandwidth
    parameterisation). Exact for constant F whatever the inputs (no discretisation bias).
    Returned as 8 numbers: Ad (2x2 row major), Bv (2), By (2), with
    (z2, z3)_k = Ad (z2, z3)_{k-1} + Bv v + By y'_k."""
    p = math.exp(-omega_o * dt)
    gain = np.array([1.0 - p * p, (1.0 - p) ** 2 / dt])
    a = np.array([[1.0, dt], [0.0, 1.0]])
    b = np.array([dt, 0.0])
    correct = np.eye(2) - np.outer(gain, [1.0, 0.0])
    return np.concatenate([(correct @ a).ravel(), correct @ b, gain])


def hover_alpha(
    channel: str, mass_kg: float, inertia: tuple[float, float, float], gravity: float
) -> float:
    """iPID's default constant alpha: beta_q of eq. (22) at the nominal hover (u_z = m g, level):
    x, y: g [m/s^2 per unit virtual input]; z: 1/m [1/kg]; phi, theta, psi: 1/I [1/(kg m^2)]."""
    ix, iy, iz = inertia
    return {
        "x": gravity,
        "y": gravity,
        "z": 1.0 / mass_kg,
        "phi": 1.0 / ix,
        "theta": 1.0 / iy,
        "psi": 1.0 / iz,
    }[channel]


def algebraic_weights(window: int, dt: float) -> NDArray[np.float64]:
    """(2, window) weights of the Fliess-Join estimate (:func:`_algebraic_weights`, memoised:
    the same window and period come back for every controller and margin check), a copy."""
    return _algebraic_weights(int(window), float(dt)).copy()


@lru_cache(maxsize=64)
def _algebraic_weights(window: int, dt: float) -> NDArray[np.float64]:
    """(2, window) weights of the Fliess-Join estimate over T = (window - 1) dt, oldest first.

    The estimate of y'' = F + v (model-notes) is integrated by parts once, with K1 = s (T - s)
    (T - 2 s), K1(0) = K1(T) = 0:

        F_hat = -(60/T^5) int_0^T K1(s) y'(s) ds - (30/T^5) int_0^T s^2 (T - s)^2 v(s) ds,

    so it uses the measured rate y'. Under a held input y' is linear between samples: row 0
    integrates K1 against that piecewise-linear y' exactly (3-point Gauss-Legendre per interval,
    exact to degree 5), row 1 integrates the input kernel exactly over each interval, slot j
    holding the input applied over [s_{j-1}, s_j]. Simpson's rule on y instead is not exact
    for held inputs and its error, proportional to the input steps, destabilises the loop."""
    h = dt
    big_t = (window - 1) * h
    c5 = 60.0 / big_t**5
    gauss_x, gauss_w = np.polynomial.legendre.leggauss(3)
    wy = np.zeros(window)
    for j in range(window - 1):
        nodes = j * h + 0.5 * h * (gauss_x + 1.0)
        k1 = nodes * (big_t - nodes) * (big_t - 2.0 * nodes)
        frac = (nodes - j * h) / h  # hat functions of the samples j and j + 1
        wq = 0.5 * h * gauss_w
        wy[j] -= c5 * np.sum(wq * k1 * (1.0 - frac))
        wy[j + 1] -= c5 * np.sum(wq * k1 * frac)
    s = np.arange(window) * h
    anti = big_t**2 * s**3 / 3 - big_t * s**4 / 2 + s**5 / 5  # int_0^s r^2 (T - r)^2 dr
    wv = np.zeros(window)
    wv[1:] = 30.0 / big_t**5 * np.diff(anti)
    return np.stack([wy, wv])


def sees_delivered_input(cfg: ControllerConfig) -> bool:
    """Whether the law's estimator subtracts the delivered input (the nominal motor's output,
    control.channel.delivered_inputs) rather than the command: the MFC estimate of F and ADRC's
    observer (:data:`INPUT_KINDS`) with ``estimator_input: delivered``. The kernel (through
    :func:`delivered_lag`) and the loop margins (control.loop_checks.law_model) both ask this."""
    return cfg.kind in INPUT_KINDS and cfg.estimator_input == "delivered"


def delivered_lag(cfg: ControllerConfig, motor_tau_s: float, dtc: float) -> tuple[float, float]:
    """(p, c) of the nominal motor over one controller period dtc [s] for the input of the MFC
    estimate and of ADRC's observer (control.channel.delivered_inputs): p = exp(-dtc / tau_m),
    c = (tau_m / dtc)(1 - p); (0, 0), the command itself, for ``estimator_input: commanded``, a
    lag-free motor and the laws whose estimator subtracts no input
    (:func:`sees_delivered_input`)."""
    if not sees_delivered_input(cfg) or motor_tau_s <= 0:
        return 0.0, 0.0
    p = math.exp(-dtc / motor_tau_s)
    return p, motor_tau_s / dtc * (1.0 - p)


def pack_controller(
    cfg: ControllerConfig,
    sim_dt_s: float,
    mass_kg: float,
    inertia: tuple[float, float, float],
    gravity: float,
    max_thrust_n: float,
    window_slots: int,
    motor_tau_s: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """gains (6, NG), opts (NO,), algebraic weights (2, window_slots) for the kernel.

    mass_kg, inertia, gravity: the nominal model the controller believes (eq. 19); motor_tau_s:
    the nominal motor time constant [s] of the plant it commands (0: no motor lag, e.g. the
    simplified model fed u directly), for the delivered input of the MFC estimators."""
    cfg.validate(sim_dt_s)
    steps = round(cfg.dt_s / sim_dt_s)
    dtc = steps * sim_dt_s
    gains = np.zeros((L.N_CHANNELS, L.NG))
    diff = L.DIFF_NAMES.index(cfg.differentiator)
    for i, ch in enumerate(L.CHANNEL_NAMES):
        g = cfg.gains[ch]
        gains[i, L.G_KP] = g.kp
        gains[i, L.G_KI] = g.ki
        gains[i, L.G_KD] = g.kd
        gains[i, L.G_KS] = g.ks
        gains[i, L.G_PHI] = g.phi if g.phi > 0 else 1.0
        gains[i, L.G_ILIM] = g.integral_limit if math.isfinite(g.integral_limit) else 1e300
        gains[i, L.G_DIFF] = diff
        gains[i, L.G_FILTER_TAU] = cfg.filter_tau_s
        if cfg.kind == "adrc":
            gains[i, L.G_ESO : L.G_ESO + 8] = eso_matrices(g.observer_bandwidth, dtc)
        alpha = g.alpha if g.alpha > 0 else hover_alpha(ch, mass_kg, inertia, gravity)
        gains[i, L.G_ALPHA] = alpha
    opts = np.zeros(L.NO)
    opts[L.O_KIND] = L.KIND_NAMES.index(cfg.kind)
    opts[L.O_CTRL_STEPS] = steps
    opts[L.O_TILT_MAX] = cfg.tilt_max_rad
    weight = mass_kg * gravity
    opts[L.O_THRUST_MIN] = cfg.thrust_min_ratio * weight
    opts[L.O_THRUST_MAX] = min(cfg.thrust_max_ratio * weight, max_thrust_n)
    opts[L.O_WINDOW] = cfg.window
    opts[L.O_REF_FILTER_TAU] = cfg.ref_filter_tau_s
    opts[L.O_MASS] = mass_kg
    opts[L.O_IX], opts[L.O_IY], opts[L.O_IZ] = inertia
    opts[L.O_G] = gravity
    opts[L.O_LEVEL_OUT] = LEVEL_U
    opts[L.O_LAG_P], opts[L.O_LAG_C] = delivered_lag(cfg, motor_tau_s, dtc)
    w = np.zeros((2, window_slots))
    if cfg.differentiator == "algebraic":
        w = np.zeros((2, window_slots))
        w[:, : cfg.window] = algebraic_weights(cfg.window, dtc)
    return gains, opts, w
