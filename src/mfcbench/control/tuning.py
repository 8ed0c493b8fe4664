"""Gains derived from the airframe and the controller: the one documented rule (docs/tuning.md).

When a controller gives no gains, its bandwidths come from what limits them physically, the
same rule for every kind (fairness: every law gets the same robustness, not the same number):

1. attitude w_att: the largest bandwidth whose linearised attitude loop (control.margins: motor
   lag, zero-order hold, the law's estimator or observer, the PID polynomial) keeps a phase
   margin >= DESIGN_PHASE_MARGIN_DEG and a gain margin >= DESIGN_GAIN_MARGIN_DB, and at most
   sqrt(alpha_max / (3 tilt_max)) so that the proportional action on a full-tilt attitude error,
   K_P tilt_max = 3 w^2 tilt_max, stays within the angular-acceleration authority alpha_max of
   the rotors about hover;
2. position w_pos (x, y, z): at most w_att / POSITION_RATIO (time-scale separation of the
   cascade), at most sqrt(a_max / (3 e_ref)) with a_max the smaller of g tan(tilt_max) and the
   vertical authority of the thrust limits, e_ref = E_REF_POSITION_M (K_P e_ref within a_max),
   and lowered until the x, y loops (attitude loop inside) and the z loop meet the margins;
3. yaw w_yaw = w_att / YAW_RATIO, lowered until the yaw loop meets the margins (yaw gives way
   first in the allocation, so its authority sets no bound);
4. gains K_D = 3 w, K_P = 3 w^2, K_I = w^3 (ChannelGains.from_bandwidth); sliding gain
   K_s = KS_FRACTION of the channel's authority, boundary layer Phi = PHI_FACTOR K_s / w;
   ADRC observer w_o = OBSERVER_RATIO w; the finite-difference filter of the model-free laws,
   when not given, tau_f = max(FILTER_TAU_MIN_S, FILTER_MOTOR_RATIO tau_motor) (the estimate is
   kept slower than the motor it cannot see).

Bandwidths are rounded down to two significant digits (the same numbers on every machine).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..airframe.allocation import Mixer
from ..airframe.geometry import GRAVITY, Airframe
from . import layout as L
from .config import ChannelGains, ControllerConfig, hover_alpha
from .loop_checks import loop_margin

__all__ = [
    "BANDWIDTH_BOUNDS_RAD_S",
    "Authority",
    "Design",
    "TuningError",
    "authority",
    "derive",
    "derived_filter_tau",
    "fill_rules",
    "scale_rule",
]

DESIGN_PHASE_MARGIN_DEG = 35.0
DESIGN_GAIN_MARGIN_DB = 6.0
POSITION_RATIO = 5.0
YAW_RATIO = 2.0
OBSERVER_RATIO = 6.0
KS_FRACTION = {"position": 0.1, "attitude": 0.0125, "yaw": 0.1}
PHI_FACTOR = 3.0
E_REF_POSITION_M = 0.5
FILTER_TAU_MIN_S = 0.01
FILTER_MOTOR_RATIO = 2.0
W_MIN_RAD_S = 0.05
W_MAX_RAD_S = 200.0

#: the bounds [rad/s] within which ``mfcbench tune`` searches a bandwidth of each group, for
#: every law that has it (built-in laws and plug-ins that state bandwidths): wide enough to
#: hold every derived bandwidth of the shipped airframes (position <= attitude / 5 <= 8)
BANDWIDTH_BOUNDS_RAD_S: dict[str, tuple[float, float]] = {
    "position": (0.5, 8.0),
    "attitude": (3.0, 40.0),
    "yaw": (1.0, 20.0),
}

GROUP_OF = {"x": "position", "y": "position", "z": "position", "phi": "attitude",
            "theta": "attitude", "psi": "yaw"}  # fmt: skip


class TuningError(ValueError):
    """No bandwidth meets the design margins (the message names the loop and the cause)."""


@dataclass(frozen=True)
class Authority:
    """Control authority about hover: horizontal and vertical accelerations [m/s^2] (tilt and
    thrust limits), angular accelerations about X_B, Y_B, Z_B [rad/s^2] (rotor speed limits)."""

    horizontal_m_s2: float
    vertical_m_s2: float
    roll_rad_s2: float
    pitch_rad_s2: float
    yaw_rad_s2: float

    def of_group(self, group: str) -> float:
        if group == "position":
            return min(self.horizontal_m_s2, self.vertical_m_s2)
        if group == "attitude":
            return min(self.roll_rad_s2, self.pitch_rad_s2)
        return self.yaw_rad_s2


def authority(
    airframe: Airframe, tilt_max_rad: float, thrust_min_ratio: float, thrust_max_ratio: float
) -> Authority:
    """Authority about hover. A moment u_k alone is allocated as Omega^2 = Omega_h^2 + Theta^+ e_k
    u_k (eq. 18); its largest value keeps every rotor within [omega_min, omega_max]."""
    mix = Mixer(airframe)
    w = airframe.weight_n
    sigma_h = mix.pinv @ np.array([w, 0.0, 0.0, 0.0])
    lo, hi = mix.sigma_lo, mix.sigma_hi
    head = np.minimum(hi - sigma_h, sigma_h - lo)

    def u_max(k: int) -> float:
        col = np.abs(mix.pinv[:, k])
        used = col > 1e-12 * col.max()
        return float(np.min(np.maximum(head[used], 0.0) / col[used]))

    ix, iy, iz = airframe.inertia_kgm2
    rotor_max = float(np.sum(mix.theta[0] * hi)) / w
    vertical = min(thrust_max_ratio, rotor_max) - 1.0
    vertical = min(vertical, 1.0 - thrust_min_ratio) * GRAVITY
    return Authority(
        horizontal_m_s2=GRAVITY * math.tan(tilt_max_rad),
        vertical_m_s2=max(vertical, 0.0),
        roll_rad_s2=u_max(1) / ix,
        pitch_rad_s2=u_max(2) / iy,
        yaw_rad_s2=u_max(3) / iz,
    )


@dataclass(frozen=True)
class Design:
    """Derived bandwidths [rad/s] of the position, attitude and yaw groups."""

    position: float
    attitude: float
    yaw: float


def derived_filter_tau(airframe: Airframe) -> float:
    """Default low-pass time constant [s] of the finite-difference estimator."""
    return max(FILTER_TAU_MIN_S, FILTER_MOTOR_RATIO * airframe.motor_time_constant_s)


def _floor2(w: float) -> float:
    """Round down to two significant digits."""
    if w <= 0:
        return 0.0
    e = math.floor(math.log10(w)) - 1
    return math.floor(w / 10.0**e + 1e-9) * 10.0**e


def fill_rules(
    cfg: ControllerConfig,
    auth: Authority,
    bandwidths: dict[str, float] | None = None,
    *,
    sliding: bool = True,
    observer: bool = True,
) -> ControllerConfig:
    """``cfg`` with its missing parts from the rule: gains of the channels in ``bandwidths``
    (group -> w), and, when ``sliding`` / ``observer``, K_s, Phi (SMC kinds) and w_o (ADRC)
    from each channel's bandwidth w = K_D / 3."""
    gains = dict(cfg.gains)
    for ch in L.CHANNEL_NAMES:
        group = GROUP_OF[ch]
        if bandwidths is not None and group in bandwidths:
            old = gains.get(ch)
            new = ChannelGains.from_bandwidth(bandwidths[group])
            if old is not None:
                new = replace(old, kp=new.kp, ki=new.ki, kd=new.kd)
            gains[ch] = new
        g = gains[ch]
        w = g.kd / 3.0
        if sliding and cfg.kind in ("smc", "smc_mfc"):
            ks = KS_FRACTION[group] * auth.of_group(group)
            g = replace(g, ks=ks, phi=PHI_FACTOR * ks / w)
        if observer and cfg.kind == "adrc":
            g = replace(g, observer_bandwidth=min(OBSERVER_RATIO * w, 0.9 * math.pi / cfg.dt_s))
        gains[ch] = g
    return replace(cfg, gains=gains)


def scale_rule(
    cfg: ControllerConfig,
    airframe: Airframe,
    factors: dict[str, dict[str, float]],
    *,
    sliding: bool = True,
    observer: bool = True,
) -> ControllerConfig:
    """``cfg`` (gains from the rule, :func:`derive` / :func:`fill_rules`) with the rule's values
    multiplied per group: ``factors["bandwidth"][group]`` multiplies w = K_D / 3 (gains rebuilt
    by the triple pole, eq. 28); the sliding and observer parameters left to the rule
    (``sliding``, ``observer``) are then the rule's at the scaled w (K_s from the authority,
    Phi = PHI_FACTOR K_s / w, w_o = OBSERVER_RATIO w) times ``factors["ks"]``,
    ``["boundary_layer"]``, ``["observer"]`` (w_o kept below 0.9 pi / T as the rule does).
    Missing groups or parts keep factor 1. One set of factors gives every airframe its own
    derived values, scaled alike (``rule_scale:`` of a controller, ``tuning.space: rule``)."""
    auth = authority(airframe, cfg.tilt_max_rad, cfg.thrust_min_ratio, cfg.thrust_max_ratio)
    bw = factors.get("bandwidth")
    if bw is not None:
        widths = {grp: cfg.gains[ch].kd / 3.0 * bw[grp] for grp, ch in _GROUP_CHANNEL.items()}
        cfg = fill_rules(cfg, auth, widths, sliding=sliding, observer=observer)
    gains = dict(cfg.gains)
    cap = 0.9 * math.pi / cfg.dt_s
    for ch, g in gains.items():
        grp = GROUP_OF[ch]
        ks = g.ks * factors.get("ks", {}).get(grp, 1.0)
        phi = g.phi * factors.get("boundary_layer", {}).get(grp, 1.0)
        w_o = min(g.observer_bandwidth * factors.get("observer", {}).get(grp, 1.0), cap)
        gains[ch] = replace(g, ks=ks, phi=phi, observer_bandwidth=w_o)
    return replace(cfg, gains=gains)


#: the channel whose value stands for its group (the rule gives one value per group)
_GROUP_CHANNEL = {"position": "x", "attitude": "phi", "yaw": "psi"}


def _largest(ok, lo: float, hi: float, iters: int = 12) -> float | None:
    """Largest w in [lo, hi] with ok(w) (ok assumed to hold below its bound), log bisection."""
    if ok(hi):
        return hi
    if not ok(lo):
        return None
    for _ in range(iters):
        mid = math.sqrt(lo * hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _meets(cfg: ControllerConfig, channel: str, tau: float, ratios: dict[str, float]) -> bool:
    m = loop_margin(cfg, channel, tau, alpha_ratios=ratios)
    return (
        m.phase_margin_deg >= DESIGN_PHASE_MARGIN_DEG and m.gain_margin_db >= DESIGN_GAIN_MARGIN_DB
    )


def alpha_ratios(cfg: ControllerConfig, airframe: Airframe) -> dict[str, float]:
    """iPID's alpha over the nominal hover beta, per channel (1 at the default)."""
    if cfg.kind != "ipid":
        return {}
    out = {}
    for ch, g in cfg.gains.items():
        if g.alpha > 0:
            out[ch] = g.alpha / hover_alpha(ch, airframe.mass_kg, airframe.inertia_kgm2, GRAVITY)
    return out


def derive(
    cfg: ControllerConfig,
    airframe: Airframe,
    groups: tuple[str, ...] = ("position", "attitude", "yaw"),
    *,
    sliding: bool = True,
    observer: bool = True,
) -> ControllerConfig:
    """``cfg`` with the bandwidths of ``groups`` derived (docstring of this module) and its
    sliding and observer parameters from the rule when asked. Groups not derived keep cfg's
    gains (and bound nothing). Raises TuningError when no bandwidth meets the margins."""
    key = repr((cfg, airframe, groups, sliding, observer))
    if key not in _CACHE:
        if len(_CACHE) > 256:
            _CACHE.clear()
        _CACHE[key] = _derive(cfg, airframe, groups, sliding, observer)
    return _CACHE[key]


_CACHE: dict[str, ControllerConfig] = {}
_LIMITED: dict[str, float] = {}


def _derive(
    cfg: ControllerConfig,
    airframe: Airframe,
    groups: tuple[str, ...],
    sliding: bool,
    observer: bool,
) -> ControllerConfig:
    tau = airframe.motor_time_constant_s
    auth = authority(airframe, cfg.tilt_max_rad, cfg.thrust_min_ratio, cfg.thrust_max_ratio)
    ratios = alpha_ratios(cfg, airframe)
    lag = f"the {tau * 1e3:.3g} ms motor lag" if tau > 0 else "an ideal motor"
    base = {g: 1.0 for g in ("position", "attitude", "yaw")}
    for ch, g in cfg.gains.items():
        if g.kd > 0:
            base[GROUP_OF[ch]] = g.kd / 3.0
    chosen = {g: base[g] for g in ("position", "attitude", "yaw") if g not in groups}

    def at(**bw: float) -> ControllerConfig:
        return fill_rules(cfg, auth, {**base, **chosen, **bw}, sliding=sliding, observer=observer)

    def fail(group: str) -> TuningError:
        return TuningError(
            f"{group} loop: no bandwidth in [{W_MIN_RAD_S:g}, {W_MAX_RAD_S:g}] rad/s meets "
            f"phase margin >= {DESIGN_PHASE_MARGIN_DEG:g} deg and gain margin >= "
            f"{DESIGN_GAIN_MARGIN_DB:g} dB with {lag} ({cfg.kind}, dt_s = {cfg.dt_s:g} s); "
            "a slower estimator (longer window or filter) or a shorter controller period helps"
        )

    # the margins depend on the law, its period, estimator and the motor, not on the authority:
    # the margin-limited bandwidth is cached on those, then capped per airframe. The law
    # includes what the rule does not fill in and the gains keep (an ADRC observer or K_s, Phi
    # given in the file, ``observer`` / ``sliding`` False): two laws differing only there must
    # not share a bound
    law_key = repr(
        (cfg.kind, cfg.dt_s, cfg.differentiator, cfg.filter_tau_s, cfg.window,
         cfg.estimator_input, cfg.ref_filter_tau_s, tau, sorted(ratios.items()),
         sliding, observer, sorted(cfg.gains.items()))
    )  # fmt: skip

    def limited(group: str, channels: tuple[str, ...], hi: float, **fixed: float) -> float:
        key = repr((law_key, group, sorted(fixed.items()), hi))
        if key not in _LIMITED:
            w = _largest(
                lambda w: all(
                    _meets(at(**fixed, **{group: w}), ch, tau, ratios) for ch in channels
                ),
                W_MIN_RAD_S,
                hi,
            )
            if w is None:
                raise fail(group)
            _LIMITED[key] = w
        return _LIMITED[key]

    if "attitude" in groups:
        cap = math.sqrt(auth.of_group("attitude") / (3.0 * cfg.tilt_max_rad))
        w = limited("attitude", ("theta", "phi"), W_MAX_RAD_S)
        chosen["attitude"] = _floor2(min(w, cap))
    if "yaw" in groups:
        hi = chosen["attitude"] / YAW_RATIO
        chosen["yaw"] = _floor2(limited("yaw", ("psi",), hi))
    if "position" in groups:
        cap = math.sqrt(auth.of_group("position") / (3.0 * E_REF_POSITION_M))
        hi = chosen["attitude"] / POSITION_RATIO
        w = limited("position", ("z", "x", "y"), hi, attitude=chosen["attitude"])
        chosen["position"] = _floor2(min(w, cap))
    return at()
