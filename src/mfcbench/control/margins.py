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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from .config import ControllerConfig

__all__ = [
    "GAIN_MARGIN_MIN_DB",
    "PHASE_MARGIN_MIN_DEG",
    "LawModel",
    "LoopCheck",
    "LoopMargin",
    "attitude_loop",
    "check_loops",
    "loop_margin",
    "margins_of",
    "position_loop",
    "refusals",
]

GRAVITY = 9.81
CArray = NDArray[np.complex128]


@dataclass(frozen=True)
class LawModel:
    """One channel's law, linearised: kind (control.layout.KIND_NAMES), gains K_P [1/s^2],
    K_I [1/s^3], K_D [1/s], the boundary-layer slope K_s / Phi [1/s^2 per unit of s],
    ADRC observer bandwidth w_o [rad/s], iPID's alpha / beta_nominal [-], the estimator
    (``finite_difference`` with filter_tau_s, ``algebraic`` with its (2, N) weights, ``exact``),
    and input_tau_s [s], the motor time constant through which the estimator sees its own
    previous output (0: the command itself)."""

    kind: str
    kp: float
    ki: float
    kd: float
    ks_over_phi: float = 0.0
    observer_bandwidth: float = 0.0
    alpha_ratio: float = 1.0
    differentiator: str = "finite_difference"
    filter_tau_s: float = 0.0
    weights: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    input_tau_s: float = 0.0


@dataclass(frozen=True)
class LoopMargin:
    """Phase margin [deg] at the gain crossover w_c [rad/s] and gain margin [dB] (inf: no phase
    crossover above w_c) of one loop."""

    phase_margin_deg: float
    gain_margin_db: float
    crossover_rad_s: float


# --- phasor algebra ------------------------------------------------------------------------------

_INPUTS = ("y", "yd", "acc", "r", "rd", "rdd", "ua")


class _Lin:
    """A signal as a linear combination of the law's inputs, coefficients complex per frequency."""

    def __init__(self, terms: dict[str, CArray | complex | float]) -> None:
        self.t = dict(terms)

    def __add__(self, other: _Lin) -> _Lin:
        out = dict(self.t)
        for k, v in other.t.items():
            out[k] = out[k] + v if k in out else v
        return _Lin(out)

    def __sub__(self, other: _Lin) -> _Lin:
        return self + other * -1.0

    def __mul__(self, c: CArray | complex | float) -> _Lin:
        return _Lin({k: v * c for k, v in self.t.items()})

    __rmul__ = __mul__

    def get(self, k: str, like: CArray) -> CArray:
        return np.asarray(self.t.get(k, 0.0) * np.ones_like(like))


def _fir(w: tuple[float, ...], zi: CArray) -> CArray:
    """sum_j w[j] z^-(N-1-j) (Horner): the window's newest sample is the last slot."""
    out = np.zeros_like(zi)
    for wj in w:
        out = out * zi + wj
    return out


@lru_cache(maxsize=512)
def _eso_reduced(omega_o: float, dt: float) -> NDArray[np.float64]:
    """Reduced-order ESO on the measured rate (same matrices as control.config)."""
    from .config import eso_matrices

    return eso_matrices(omega_o, dt)


def law_response(law: LawModel, zi: CArray, dt: float, beta: float = 1.0) -> _Lin:
    """The law's output u = sum_k K_k(z) input_k, inputs: measured y, y', oracle acceleration,
    reference r, r', r'' and the input ``ua`` that acted over the last sample (so that the
    estimator term is -beta_c ua, beta_c = alpha for iPID, beta otherwise). Mirrors
    control.channel.channel_step."""
    one = np.ones_like(zi)
    integ = dt / (1.0 - zi)  # ie_k = ie_{k-1} + e_k dt
    e = _Lin({"r": one, "y": -one})
    ed = _Lin({"rd": one, "yd": -one})
    ie = e * integ
    pid = law.kp * e + law.ki * ie + law.kd * ed
    rdd = _Lin({"rdd": one})
    beta_c = beta * (law.alpha_ratio if law.kind == "ipid" else 1.0)
    v = _Lin({"ua": beta_c * one})
    num = rdd + pid
    if law.kind in ("ipid", "rmfc", "smc_mfc"):
        if law.differentiator == "algebraic" and law.weights is not None:
            f_hat = _Lin({"yd": _fir(law.weights[0], zi)}) - v * _fir(law.weights[1], zi)
        else:
            ydd = (
                _Lin({"acc": one})
                if law.differentiator == "exact"
                else _Lin({"yd": (1.0 - zi) / dt})
            )
            a = dt / (law.filter_tau_s + dt)
            f_hat = (ydd - v) * (a / (1.0 - (1.0 - a) * zi))
        num = num - f_hat
    if law.kind in ("smc", "smc_mfc"):
        slide = ed + law.kd * e + law.kp * ie + law.ki * (ie * integ)
        num = num + law.ks_over_phi * slide
    if law.kind == "adrc":
        m = _eso_reduced(law.observer_bandwidth, dt)
        ad = m[0:4].reshape(2, 2)
        bv, by = m[4:6], m[6:8]
        # Z_k = Ad Z_{k-1} + Bv v_k + By y'_k  ->  Z = (I - Ad z^-1)^-1 (Bv V + By Y')
        a11 = 1.0 - ad[0, 0] * zi
        a12 = -ad[0, 1] * zi
        a21 = -ad[1, 0] * zi
        a22 = 1.0 - ad[1, 1] * zi
        det = a11 * a22 - a12 * a21
        # second row of the inverse: (-a21, a11) / det
        z3 = (v * bv[0] + _Lin({"yd": by[0] * one})) * (-a21 / det) + (
            v * bv[1] + _Lin({"yd": by[1] * one})
        ) * (a11 / det)
        num = num - z3
    return num * (1.0 / beta_c)


def acted_input(law: LawModel, zi: CArray, dt: float) -> CArray:
    """The input ``ua`` the law's estimator takes as acted over the last sample, per unit of its
    own output u: z^-1 for the command itself; with the nominal motor (input_tau_s > 0) the mean
    of the exact ZOH response over the interval (control.channel.delivered_inputs):
    a_k = p a_{k-1} + (1 - p) u_{k-1}, ua_k = (1 - c) u_{k-1} + c a_{k-1}, p = exp(-T / tau),
    c = (tau / T)(1 - p), so ua / u = z^-1 [(1 - c) + c (1 - p) z^-1 / (1 - p z^-1)]."""
    if law.input_tau_s <= 0:
        return zi
    p = math.exp(-dt / law.input_tau_s)
    c = law.input_tau_s / dt * (1.0 - p)
    return zi * ((1.0 - c) + c * (1.0 - p) * zi / (1.0 - p * zi))


# --- plants --------------------------------------------------------------------------------------


def _expm_small(a: NDArray[np.float64], t: float) -> NDArray[np.float64]:
    """Matrix exponential of a small matrix (scaling and squaring of a Taylor series)."""
    n = a.shape[0]
    norm = float(np.max(np.sum(np.abs(a), axis=1))) * t
    s = max(0, math.ceil(math.log2(norm)) + 1) if norm > 0.5 else 0
    m = a * (t / 2**s)
    out = np.eye(n)
    term = np.eye(n)
    for k in range(1, 20):
        term = term @ m / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


#: plant_response's results by their inputs: the derived-gains search and the margin check ask
#: for the same few plants (one per channel model, period and delay) hundreds of times.
_PLANT_RESPONSES: dict[tuple[object, ...], tuple[CArray, CArray]] = {}


def plant_response(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    zi: CArray,
    dt: float,
    substeps: int,
    delay_steps: int,
) -> tuple[CArray, CArray]:
    """Sampled states X(z) per unit held input (X: (F, n)) of x' = A x + b w under a ZOH at
    dt = substeps h, the input delayed by delay_steps simulation steps h; and the input that
    acts just before each sample, as a phasor (the oracle acceleration of a lag-free plant).
    Memoised on the inputs' bytes; the arrays returned are read-only."""
    key = (a.shape, a.tobytes(), b.tobytes(), zi.tobytes(), float(dt), int(substeps),
           int(delay_steps))  # fmt: skip
    found = _PLANT_RESPONSES.get(key)
    if found is None:
        if len(_PLANT_RESPONSES) >= 256:
            _PLANT_RESPONSES.clear()
        x, last = _plant_response(a, b, zi, dt, substeps, delay_steps)
        x.setflags(write=False)
        last.setflags(write=False)
        found = _PLANT_RESPONSES[key] = (x, last)
    return found


def _plant_response(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    zi: CArray,
    dt: float,
    substeps: int,
    delay_steps: int,
) -> tuple[CArray, CArray]:
    n = a.shape[0]
    h = dt / substeps
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = a
    big[:n, n] = b

    def held(span: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(e^{A T}, int_0^T e^{A s} b ds) for T = span (Van Loan's block exponential)."""
        e = _expm_small(big, span)
        return e[:n, :n], e[:n, n]

    # The input of sub-interval j (j h .. (j+1) h) is the sample lags[j] controller periods old,
    # lags[j] = ceil((D - j) / S) = D // S + (j < D % S): two runs of equal lag at most. A run
    # [j0, j1) adds z^-lag e^{A (S - j1) h} int_0^{(j1 - j0) h} e^{A s} b ds (the sum over its
    # sub-intervals in closed form, whatever the number of simulation steps per sample).
    whole, rest = divmod(delay_steps, substeps)
    runs = [(0, rest, whole + 1), (rest, substeps, whole)]
    acc_b = np.zeros((zi.size, n), dtype=complex)
    for j0, j1, lag in runs:
        if j1 > j0:
            after, _ = held((substeps - j1) * h)
            _, gain = held((j1 - j0) * h)
            acc_b += np.outer(zi**lag, after @ gain)
    ad, _ = held(dt)
    lags_last = whole
    z = 1.0 / zi
    mats = z[:, None, None] * np.eye(n)[None] - ad[None]
    x = np.linalg.solve(mats, acc_b[:, :, None])[:, :, 0]
    last_input: CArray = zi ** (1 + lags_last)
    return x.astype(np.complex128), last_input


def _channel_plant(tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """y'' = a, tau a' = w - a (states y, y', a); tau = 0: y'' = w (states y, y')."""
    if tau > 0:
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0 / tau]])
        return a, np.array([0.0, 0.0, 1.0 / tau])
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, 1.0])


# --- loops ---------------------------------------------------------------------------------------


def _grid(dt: float, n: int = 400) -> NDArray[np.float64]:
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
    a, b = _channel_plant(tau)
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


# --- a controller's loops --------------------------------------------------------------------

#: Refuse a loop below these margins (docs/tuning.md: why an error, not a warning).
PHASE_MARGIN_MIN_DEG = 30.0
GAIN_MARGIN_MIN_DB = 4.0

#: (group, channel) of every loop, inner loops first (x contains theta's loop, y phi's)
LOOPS: tuple[tuple[str, str], ...] = (
    ("attitude", "phi"),
    ("attitude", "theta"),
    ("yaw", "psi"),
    ("position", "z"),
    ("position", "x"),
    ("position", "y"),
)


@dataclass(frozen=True)
class LoopCheck:
    """The margins of one loop of a controller and whether they pass the thresholds."""

    group: str
    channel: str
    margin: LoopMargin

    @property
    def ok(self) -> bool:
        return (
            self.margin.phase_margin_deg >= PHASE_MARGIN_MIN_DEG
            and self.margin.gain_margin_db >= GAIN_MARGIN_MIN_DB
        )


@lru_cache(maxsize=64)
def _weight_tuples(window: int, dt: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """control.config.algebraic_weights as tuples of floats (rows y', v)."""
    from .config import algebraic_weights

    wts = algebraic_weights(window, dt)
    return tuple(float(v) for v in wts[0]), tuple(float(v) for v in wts[1])


def law_model(
    cfg: ControllerConfig, channel: str, alpha_ratio: float = 1.0, motor_tau_s: float = 0.0
) -> LawModel:
    """The linearised law of one channel of ``cfg`` (K_s / Phi inside the boundary layer);
    motor_tau_s [s]: the nominal motor of the estimator's delivered input (channels z, phi,
    theta, psi of the MFC family and ADRC with ``estimator_input: delivered``;
    control.config.sees_delivered_input)."""
    from .config import sees_delivered_input

    g = cfg.gains[channel]
    weights = None
    if cfg.differentiator == "algebraic":
        weights = _weight_tuples(cfg.window, cfg.dt_s)
    return LawModel(
        kind=cfg.kind,
        kp=g.kp,
        ki=g.ki,
        kd=g.kd,
        ks_over_phi=g.ks / g.phi if cfg.kind in ("smc", "smc_mfc") and g.phi > 0 else 0.0,
        observer_bandwidth=g.observer_bandwidth,
        alpha_ratio=alpha_ratio,
        differentiator=cfg.differentiator,
        filter_tau_s=cfg.filter_tau_s,
        weights=weights,
        input_tau_s=(
            motor_tau_s if sees_delivered_input(cfg) and channel not in ("x", "y") else 0.0
        ),
    )


def loop_margin(
    cfg: ControllerConfig,
    channel: str,
    tau_motor_s: float,
    *,
    substeps: int = 1,
    delay_steps: int = 0,
    alpha_ratios: dict[str, float] | None = None,
    model_tau_s: float | None = None,
) -> LoopMargin:
    """Margins of the loop of ``channel`` (x and y contain their attitude loop); model_tau_s:
    the nominal motor time constant of the delivered input of the MFC estimators and ADRC's
    observer (None: the plant's
    tau_motor_s, as the kernel takes it from the nominal airframe)."""
    ratios = alpha_ratios or {}
    tau_m = tau_motor_s if model_tau_s is None else model_tau_s
    inner = {"x": "theta", "y": "phi"}.get(channel)
    law = law_model(cfg, channel, ratios.get(channel, 1.0), tau_m)
    if inner is None:
        w, loop = attitude_loop(law, cfg.dt_s, tau_motor_s, substeps, delay_steps)
    else:
        w, loop = position_loop(
            law,
            law_model(cfg, inner, ratios.get(inner, 1.0), tau_m),
            cfg.dt_s,
            tau_motor_s,
            cfg.ref_filter_tau_s,
            substeps,
            delay_steps,
        )
    return margins_of(w, loop)


def check_loops(
    cfg: ControllerConfig,
    tau_motor_s: float,
    *,
    substeps: int = 1,
    delay_steps: int = 0,
    alpha_ratios: dict[str, float] | None = None,
) -> list[LoopCheck]:
    """Every loop of ``cfg`` (attitude phi, theta; yaw; z; x and y with their inner loop)."""
    out = []
    for group, ch in LOOPS:
        m = loop_margin(
            cfg,
            ch,
            tau_motor_s,
            substeps=substeps,
            delay_steps=delay_steps,
            alpha_ratios=alpha_ratios,
        )
        out.append(LoopCheck(group, ch, m))
    return out


_GROUP_CHANNELS = {"position": ("x", "y", "z"), "attitude": ("phi", "theta"), "yaw": ("psi",)}


def _with_bandwidth(cfg: ControllerConfig, group: str, w: float) -> ControllerConfig:
    from dataclasses import replace

    from .config import ChannelGains

    new = ChannelGains.from_bandwidth(w)
    gains = dict(cfg.gains)
    for ch in _GROUP_CHANNELS[group]:
        gains[ch] = replace(gains[ch], kp=new.kp, ki=new.ki, kd=new.kd)
    return replace(cfg, gains=gains)


def refusals(
    cfg: ControllerConfig,
    tau_motor_s: float,
    *,
    substeps: int = 1,
    delay_steps: int = 0,
    alpha_ratios: dict[str, float] | None = None,
) -> list[tuple[str, str]]:
    """(group, one-line reason) for every loop of ``cfg`` below the thresholds, e.g.
    ``attitude loop (theta): phase margin 12 deg with the 72 ms motor lag (needs >= 30 deg,
    gain margin >= 4 dB); lower attitude.bandwidth_rad_s to <= 6.1``; the bound is found by
    bisection on the group's bandwidth (triple pole, the rest of cfg unchanged)."""

    def margin(c: ControllerConfig, ch: str) -> LoopMargin:
        return loop_margin(
            c,
            ch,
            tau_motor_s,
            substeps=substeps,
            delay_steps=delay_steps,
            alpha_ratios=alpha_ratios,
        )

    lag = f"the {tau_motor_s * 1e3:.3g} ms motor lag" if tau_motor_s > 0 else "an ideal motor"
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
    checks = check_loops(
        cfg, tau_motor_s, substeps=substeps, delay_steps=delay_steps, alpha_ratios=alpha_ratios
    )
    for check in checks:
        inner_bad = "attitude" in seen and check.channel in ("x", "y")
        if check.ok or check.group in seen or inner_bad:
            continue  # an x, y loop around a failing attitude loop says nothing more
        seen.add(check.group)
        m = check.margin
        group, ch = check.group, check.channel

        def passes(w: float, group: str = group, ch: str = ch) -> bool:
            return LoopCheck(group, ch, margin(_with_bandwidth(cfg, group, w), ch)).ok

        current = cfg.gains[ch].kd / 3.0
        lo, hi = current * 1e-3, current
        if passes(lo):
            for _ in range(14):
                mid = math.sqrt(lo * hi)
                if passes(mid):
                    lo = mid
                else:
                    hi = mid
            e = math.floor(math.log10(lo)) - 1
            bound = math.floor(lo / 10.0**e) * 10.0**e
            fix = f"lower {group}.bandwidth_rad_s to <= {bound:.2g}"
        else:
            fix = (
                f"no {group} bandwidth reaches it with this {cfg.kind} estimator and period: "
                "use a slower estimator (longer window or filter) or a shorter dt_s"
            )
        gm = "inf" if math.isinf(m.gain_margin_db) else f"{m.gain_margin_db:.1f}"
        out.append(
            (
                group,
                f"{group} loop ({ch}): phase margin {m.phase_margin_deg:.0f} deg, gain margin "
                f"{gm} dB with {lag} (needs >= {PHASE_MARGIN_MIN_DEG:g} deg and "
                f">= {GAIN_MARGIN_MIN_DB:g} dB); {fix}",
            )
        )
    return out
