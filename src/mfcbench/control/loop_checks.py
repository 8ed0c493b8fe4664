"""The loop check of a controller: every loop of its cascade (attitude phi, theta; yaw; z; x
and y with their attitude loop inside) linearised on the channel's law and plant, its margins
against the thresholds, and for each loop refused the one-line reason with the largest
bandwidth of its group that passes (what the scenario reports and the derived-gains rule
searches, docs/tuning.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

from .law_phasors import LawModel
from .margins import LoopMargin, attitude_loop, margins_of, position_loop

if TYPE_CHECKING:
    from .config import ControllerConfig

__all__ = [
    "GAIN_MARGIN_MIN_DB",
    "PHASE_MARGIN_MIN_DEG",
    "LoopCheck",
    "check_loops",
    "law_model",
    "loop_margin",
    "refusals",
]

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
        """Both margins at or above the thresholds."""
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
    """``cfg`` with the gains of ``group`` at bandwidth ``w`` (triple pole), all else kept."""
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
