"""Controllers of a scenario: kinds, gains, sliding, observer, estimator, limits.

Gains, sliding terms, observer bandwidths and the finite-difference filter may be left out:
they are then derived from the airframe by the documented rule (control.tuning,
docs/tuning.md) when the scenario knows the airframe (``config(airframe)``).
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Annotated, Any, Literal

from pydantic import (
    Discriminator,
    Field,
    Tag,
    ValidationError,
    model_validator,
)

from ...airframe.geometry import Airframe
from ...control import layout as CL
from ...control.config import ChannelGains, ControllerConfig, ControllerConfigError
from ...control.plugin_config import PluginControllerConfig
from ...control.registry import PluginError, load_plugin
from ..errors import Loc, RuleError
from .base import NonNeg, Pos, _Model

#: Channel groups of the gain tables: position (x, y, z), attitude (phi, theta), yaw (psi).
CHANNEL_GROUPS: dict[str, tuple[str, ...]] = {
    "position": ("x", "y", "z"),
    "attitude": ("phi", "theta"),
    "yaw": ("psi",),
}
_GROUP_OF = {ch: group for group, chans in CHANNEL_GROUPS.items() for ch in chans}


# --- controllers -------------------------------------------------------------------------------


class BandwidthGains(_Model):
    """Gains from one bandwidth: closed-loop poles at -w (triple, ChannelGains.from_bandwidth)."""

    bandwidth_rad_s: Pos = Field(description="closed-loop bandwidth w [rad/s]")
    integral: bool = Field(default=True, description="integral action (K_I = w^3)")
    integral_limit: Pos | None = Field(
        default=None, description="anti-windup limit on |int e| [y s]"
    )

    def build(self) -> ChannelGains:
        g = ChannelGains.from_bandwidth(self.bandwidth_rad_s, integral=self.integral)
        return g if self.integral_limit is None else replace(g, integral_limit=self.integral_limit)


class ExplicitGains(_Model):
    """Explicit gains of e'' + K_D e' + K_P e + K_I int e = 0 (eq. 28)."""

    kp: Pos = Field(description="K_P [1/s^2]")
    ki: NonNeg = Field(description="K_I [1/s^3]")
    kd: Pos = Field(description="K_D [1/s]")
    integral_limit: Pos | None = Field(
        default=None, description="anti-windup limit on |int e| [y s]"
    )

    def build(self) -> ChannelGains:
        limit = math.inf if self.integral_limit is None else self.integral_limit
        return ChannelGains(kp=self.kp, ki=self.ki, kd=self.kd, integral_limit=limit)


def _gain_tag(value: Any) -> str:
    """``{bandwidth_rad_s...}`` or ``{kp, ki, kd}``: a mapping with none of kp, ki, kd is taken
    as a bandwidth entry (so that a misspelt bandwidth_rad_s is reported as such)."""
    if isinstance(value, BandwidthGains):
        return "bandwidth"
    if isinstance(value, dict) and not {"kp", "ki", "kd"} & set(value):
        return "bandwidth"
    return "explicit"


GainEntry = Annotated[
    Annotated[BandwidthGains, Tag("bandwidth")] | Annotated[ExplicitGains, Tag("explicit")],
    Discriminator(_gain_tag),
]


class GainsSpec(_Model):
    """Tracking gains per channel: group entries (position = x, y, z; attitude = phi, theta;
    yaw = psi) and per-channel entries, which override their group. Each entry is either
    ``{bandwidth_rad_s}`` or ``{kp, ki, kd}``."""

    position: GainEntry | None = Field(default=None, description="x, y, z")
    attitude: GainEntry | None = Field(default=None, description="phi, theta")
    yaw: GainEntry | None = Field(default=None, description="psi")
    x: GainEntry | None = None
    y: GainEntry | None = None
    z: GainEntry | None = None
    phi: GainEntry | None = None
    theta: GainEntry | None = None
    psi: GainEntry | None = None

    def sources(self) -> dict[str, str]:
        """Channel -> the key its gains come from."""
        out = {}
        for ch in CL.CHANNEL_NAMES:
            if getattr(self, ch) is not None:
                out[ch] = ch
            elif getattr(self, _GROUP_OF[ch]) is not None:
                out[ch] = _GROUP_OF[ch]
        return out

    def resolve(self) -> dict[str, ChannelGains]:
        entries: dict[str, BandwidthGains | ExplicitGains] = {
            ch: getattr(self, key) for ch, key in self.sources().items()
        }
        return {ch: entry.build() for ch, entry in entries.items()}

    @model_validator(mode="after")
    def _check(self) -> GainsSpec:
        missing = [ch for ch in CL.CHANNEL_NAMES if ch not in self.sources()]
        if missing:
            groups = sorted({_GROUP_OF[ch] for ch in missing}, key=list(CHANNEL_GROUPS).index)
            raise RuleError.at(
                (),
                f"no gains for channel(s) {', '.join(missing)} (give {' or '.join(groups)}, "
                "or each channel)",
            )
        return self


class ChannelValues(_Model):
    """One positive value per channel: group values, optionally overridden per channel."""

    position: Pos = Field(description="x, y, z")
    attitude: Pos = Field(description="phi, theta")
    yaw: Pos = Field(description="psi")
    x: Pos | None = None
    y: Pos | None = None
    z: Pos | None = None
    phi: Pos | None = None
    theta: Pos | None = None
    psi: Pos | None = None

    def resolve(self) -> dict[str, tuple[float, str]]:
        """Channel -> (value, key it comes from)."""
        out = {}
        for ch in CL.CHANNEL_NAMES:
            value = getattr(self, ch)
            key = ch if value is not None else _GROUP_OF[ch]
            out[ch] = (float(getattr(self, key)), key)
        return out


class SlidingSpec(_Model):
    """Sliding-mode term K_s sat(s / Phi) (SMC, SMC-MFC)."""

    ks: ChannelValues = Field(description="sliding gain K_s [channel acceleration: m/s^2, rad/s^2]")
    boundary_layer: ChannelValues = Field(
        description="boundary layer Phi [units of the sliding variable: m/s, rad/s]"
    )


#: the input an estimator subtracts (the MFC estimate of F, ADRC's observer): the same choice
InputChoice = Literal["delivered", "commanded"]
_INPUT_DOC = (
    "'delivered', the held command through the nominal airframe's first-order motor lag (exact "
    "zero-order-hold solution over the controller period; the same nominal motor time constant "
    "[s] every law's derived gains use), or 'commanded', the held command itself (docs/tuning.md)"
)


class ObserverSpec(_Model):
    """Linear extended state observer (ADRC), poles at -omega_o, and the input of its b0 u term
    (the same choice as the MFC estimators' ``estimator.input``)."""

    bandwidth_rad_s: ChannelValues | None = Field(
        default=None,
        description="observer bandwidth omega_o [rad/s]; default: 6 x each channel's bandwidth "
        "(docs/tuning.md)",
    )
    input: InputChoice = Field(
        default="delivered",
        description="input u of the observer's prediction y'_k = y'_{k-1} + T (z3 + b0 u): "
        + _INPUT_DOC,
    )


class _EstimatorBase(_Model):
    """What every estimator of F (model-free kinds) shares: the input it subtracts."""

    input: InputChoice = Field(
        default="delivered",
        description="input u of F_hat = y'' - beta u (eqs. 24, 31): " + _INPUT_DOC,
    )


class FiniteDifferenceEstimator(_EstimatorBase):
    """y'' by first difference of the measured rate, first-order low-pass filtered."""

    kind: Literal["finite_difference"]
    filter_tau_s: NonNeg | None = Field(
        default=None,
        description="low-pass time constant [s] (0: none; default: max(0.01 s, 2 x the motor "
        "time constant), docs/tuning.md)",
    )


class AlgebraicEstimator(_EstimatorBase):
    """Fliess-Join windowed algebraic estimator (Simpson quadrature)."""

    kind: Literal["algebraic"]
    window: int = Field(
        default=7, ge=3, le=101, description="window in controller samples (odd) [-]"
    )

    @model_validator(mode="after")
    def _check(self) -> AlgebraicEstimator:
        if self.window % 2 == 0:
            raise RuleError.at(("window",), f"must be odd (Simpson's rule), got {self.window}")
        return self


class ExactEstimator(_EstimatorBase):
    """Oracle: the true acceleration (verification only)."""

    kind: Literal["exact"]


EstimatorSpec = Annotated[
    FiniteDifferenceEstimator | AlgebraicEstimator | ExactEstimator,
    Field(discriminator="kind"),
]


class LimitsSpec(_Model):
    """Outer-loop tilt limit and thrust limits."""

    tilt_max_deg: float = Field(
        default=35.0, gt=0, lt=90, description="limit on |phi_r|, |theta_r| [deg]"
    )
    thrust_min_ratio: NonNeg = Field(default=0.1, description="u_z >= ratio m g [-]")
    thrust_max_ratio: Pos = Field(
        default=2.5, description="u_z <= ratio m g [-] (and the rotors' max)"
    )

    @model_validator(mode="after")
    def _check(self) -> LimitsSpec:
        if self.thrust_min_ratio >= self.thrust_max_ratio:
            raise RuleError.at(
                ("thrust_min_ratio",),
                f"must be < thrust_max_ratio = {self.thrust_max_ratio:g} "
                f"(got {self.thrust_min_ratio:g})",
            )
        return self


class GroupScale(_Model):
    """One multiplier per channel group (position: x, y, z; attitude: phi, theta; yaw: psi)."""

    position: Pos = Field(default=1.0, description="x, y, z [-]")
    attitude: Pos = Field(default=1.0, description="phi, theta [-]")
    yaw: Pos = Field(default=1.0, description="psi [-]")


class RuleScaleSpec(_Model):
    """Multipliers of the derived-gains rule (control.tuning.scale_rule, docs/tuning.md): the
    rule derives each airframe's values, then the bandwidths w are multiplied by ``bandwidth``,
    the rule's sliding and observer parameters are taken at the scaled w and multiplied by
    ``ks``, ``boundary_layer``, ``observer``. One set of multipliers therefore carries across
    airframes whose motor lags, masses and inertias differ (what ``mfcbench tune`` with
    ``tuning.space: rule`` searches). Only for the parts the entry leaves to the rule."""

    bandwidth: GroupScale | None = Field(
        default=None, description="multiplies the derived bandwidths (gains left out)"
    )
    observer: GroupScale | None = Field(
        default=None, description="multiplies w_o = 6 w (adrc, observer bandwidths left out)"
    )
    ks: GroupScale | None = Field(
        default=None, description="multiplies the derived K_s (smc, smc_mfc, sliding left out)"
    )
    boundary_layer: GroupScale | None = Field(
        default=None, description="multiplies the derived Phi (smc, smc_mfc, sliding left out)"
    )

    def factors(self) -> dict[str, dict[str, float]]:
        """part -> group -> multiplier, for the parts given."""
        return {
            part: value.model_dump()
            for part in ("bandwidth", "observer", "ks", "boundary_layer")
            if (value := getattr(self, part)) is not None
        }


_CONTROLLER_WHO = r"^controller .*? \((\w+)\)(?:, channel (\w+))?: (.*)$"


class _ControllerBase(_Model):
    """Fields shared by every controller kind."""

    kind: str
    name: str = Field(min_length=1, description="unique name (legends, run ids)")
    dt_s: Pos = Field(
        default=0.005, description="controller sample time [s], a multiple of sim dt_s"
    )
    gains: GainsSpec | None = Field(
        default=None,
        description="tracking gains (eq. 28); default: derived from the airframe (docs/tuning.md)",
    )
    limits: LimitsSpec = Field(
        default_factory=lambda: LimitsSpec(), description="tilt and thrust limits"
    )
    ref_filter_tau_s: NonNeg = Field(
        default=0.02, description="low-pass time constant of the phi_r, theta_r derivatives [s]"
    )
    rule_scale: RuleScaleSpec | None = Field(
        default=None,
        description="multipliers of the derived-gains rule, per group (docs/tuning.md); only "
        "for the parts left to the rule",
    )

    def _extras(self) -> dict[str, Any]:
        """Per-channel extra gain fields (ks, phi, observer_bandwidth, alpha) that are given."""
        return {}

    def _estimator(self, airframe: Airframe | None = None) -> dict[str, Any]:
        return {}

    def _derived_parts(self) -> dict[str, bool]:
        """Which of sliding / observer the rule must fill in."""
        return {"sliding": False, "observer": False}

    def config(self, airframe: Airframe | None = None) -> ControllerConfig:
        """The kernel's :class:`ControllerConfig`; what the file leaves out is derived from
        ``airframe`` (the nominal airframe the controller believes) by control.tuning.
        Without an airframe, only a complete controller can be built."""
        from ...control import tuning

        gains = self.gains.resolve() if self.gains is not None else {}
        for ch, extra in self._extras().items():
            if ch in gains:
                gains[ch] = replace(gains[ch], **extra)
            else:
                gains[ch] = ChannelGains(kp=0.0, ki=0.0, kd=0.0, **extra)
        cfg = ControllerConfig(
            name=self.name,
            kind=self.kind,  # type: ignore[arg-type]
            gains=gains,
            dt_s=self.dt_s,
            tilt_max_rad=math.radians(self.limits.tilt_max_deg),
            thrust_min_ratio=self.limits.thrust_min_ratio,
            thrust_max_ratio=self.limits.thrust_max_ratio,
            ref_filter_tau_s=self.ref_filter_tau_s,
            **self._estimator(airframe),
        )
        if airframe is None:
            return cfg
        parts = self._derived_parts()
        if self.gains is None:
            cfg = tuning.derive(cfg, airframe, sliding=parts["sliding"], observer=parts["observer"])
        elif any(parts.values()):
            auth = tuning.authority(
                airframe, cfg.tilt_max_rad, cfg.thrust_min_ratio, cfg.thrust_max_ratio
            )
            cfg = tuning.fill_rules(cfg, auth, None, **parts)
        if self.rule_scale is not None:
            cfg = tuning.scale_rule(cfg, airframe, self.rule_scale.factors(), **parts)
        return cfg

    def is_complete(self) -> bool:
        """Everything given: the controller can be built without an airframe."""
        return self.gains is not None and not any(self._derived_parts().values())

    def _rule_checks(self) -> list[tuple[Loc, str]]:
        return []

    def _scale_checks(self) -> list[tuple[Loc, str]]:
        """A multiplier of the rule only for a part this entry leaves to the rule."""
        if self.rule_scale is None:
            return []
        parts = self._derived_parts()
        sliding = self.kind in ("smc", "smc_mfc")
        allowed = {
            "bandwidth": (self.gains is None, "gains are given (scale only derived bandwidths)"),
            "observer": (
                self.kind == "adrc" and parts["observer"],
                "only for adrc with the observer bandwidths left to the rule",
            ),
            "ks": (
                sliding and parts["sliding"],
                "only for smc, smc_mfc with sliding left to the rule",
            ),
            "boundary_layer": (
                sliding and parts["sliding"],
                "only for smc, smc_mfc with sliding left to the rule",
            ),
        }
        return [
            (("rule_scale", part), reason)
            for part in self.rule_scale.factors()
            if not allowed[part][0]
            for reason in (allowed[part][1],)
        ]

    @model_validator(mode="after")
    def _check(self) -> Any:
        problems = self._rule_checks() + self._scale_checks()
        if problems:
            raise RuleError(problems)
        if not self.is_complete():
            return self  # checked by the scenario, which knows the airframe
        try:
            self.config().validate()
        except ControllerConfigError as exc:
            m = re.match(_CONTROLLER_WHO, str(exc))
            if m is None:
                raise RuleError.at(("gains",), str(exc)) from None
            channel, reason = m.group(2), m.group(3)
            if channel is None:
                raise RuleError.at(("gains",), reason) from None
            assert self.gains is not None  # is_complete()
            source = self.gains.sources().get(channel, channel)
            raise RuleError.at(("gains", source), f"channel {channel}: {reason}") from None
        return self


class _MfcMixin(_Model):
    estimator: EstimatorSpec = Field(
        default_factory=lambda: FiniteDifferenceEstimator(kind="finite_difference"),
        description="estimator of y'' (model-free kinds)",
    )

    def _estimator(self, airframe: Airframe | None = None) -> dict[str, Any]:
        from ...control.tuning import FILTER_TAU_MIN_S, derived_filter_tau

        est = self.estimator
        if isinstance(est, FiniteDifferenceEstimator):
            tau = est.filter_tau_s
            if tau is None:
                tau = FILTER_TAU_MIN_S if airframe is None else derived_filter_tau(airframe)
            return {
                "differentiator": "finite_difference",
                "filter_tau_s": tau,
                "estimator_input": est.input,
            }
        if isinstance(est, AlgebraicEstimator):
            return {
                "differentiator": "algebraic",
                "window": est.window,
                "estimator_input": est.input,
            }
        return {"differentiator": "exact", "estimator_input": est.input}


class _SlidingMixin(_Model):
    sliding: SlidingSpec | None = Field(
        default=None,
        description="sliding-mode term (smc, smc_mfc); default: K_s from the channel's "
        "authority, Phi = 3 K_s / w (docs/tuning.md)",
    )

    def _derived_parts(self) -> dict[str, bool]:
        return {"sliding": self.sliding is None, "observer": False}

    def _extras(self) -> dict[str, Any]:
        if self.sliding is None:
            return {}
        ks = self.sliding.ks.resolve()
        phi = self.sliding.boundary_layer.resolve()
        return {ch: {"ks": ks[ch][0], "phi": phi[ch][0]} for ch in CL.CHANNEL_NAMES}


class PidController(_ControllerBase):
    """PID with gravity and reference-acceleration feed-forward (baseline)."""

    kind: Literal["pid"]


class AlphaSpec(_Model):
    """iPID's constant input gain alpha of eq. (23) per channel; a channel left out takes the
    nominal hover value of beta_q (eq. 22): g for x, y, 1/m for z, 1/I for the angles."""

    x: Pos | None = Field(default=None, description="[m/s^2 per unit virtual input]")
    y: Pos | None = Field(default=None, description="[m/s^2 per unit virtual input]")
    z: Pos | None = Field(default=None, description="[1/kg]")
    phi: Pos | None = Field(default=None, description="[1/(kg m^2)]")
    theta: Pos | None = Field(default=None, description="[1/(kg m^2)]")
    psi: Pos | None = Field(default=None, description="[1/(kg m^2)]")


class IpidController(_MfcMixin, _ControllerBase):
    """Intelligent PID: classical model-free control, eqs. (23)-(27), with the paper's constant
    alpha (default: the nominal hover value)."""

    kind: Literal["ipid"]
    alpha: AlphaSpec = Field(
        default_factory=lambda: AlphaSpec(), description="constant alpha of eq. (23)"
    )

    def _extras(self) -> dict[str, Any]:
        return {
            ch: {"alpha": float(getattr(self.alpha, ch))}
            for ch in CL.CHANNEL_NAMES
            if getattr(self.alpha, ch) is not None
        }


class RmfcController(_MfcMixin, _ControllerBase):
    """Revisited model-free control, eqs. (29)-(33)."""

    kind: Literal["rmfc"]


class SmcController(_SlidingMixin, _ControllerBase):
    """Sliding-mode control on the nominal model, with boundary layer."""

    kind: Literal["smc"]


class SmcMfcController(_MfcMixin, _SlidingMixin, _ControllerBase):
    """Revisited MFC with a sliding-mode auxiliary term (the paper's SMC-MFC)."""

    kind: Literal["smc_mfc"]


class AdrcController(_ControllerBase):
    """Linear ESO-based active disturbance rejection control (Gao 2003)."""

    kind: Literal["adrc"]
    observer: ObserverSpec | None = Field(
        default=None,
        description="extended state observer (adrc): bandwidths (default: 6 x each channel's "
        "bandwidth) and input (default: delivered)",
    )

    def _estimator(self, airframe: Airframe | None = None) -> dict[str, Any]:
        return {"estimator_input": "delivered" if self.observer is None else self.observer.input}

    def _derived_parts(self) -> dict[str, bool]:
        return {
            "sliding": False,
            "observer": self.observer is None or self.observer.bandwidth_rad_s is None,
        }

    def _extras(self) -> dict[str, Any]:
        if self.observer is None or self.observer.bandwidth_rad_s is None:
            return {}
        w = self.observer.bandwidth_rad_s.resolve()
        return {ch: {"observer_bandwidth": w[ch][0]} for ch in CL.CHANNEL_NAMES}

    def _rule_checks(self) -> list[tuple[Loc, str]]:
        if self.observer is None or self.observer.bandwidth_rad_s is None:
            return []
        nyquist = math.pi / self.dt_s
        out: list[tuple[Loc, str]] = []
        seen: set[str] = set()
        for value, key in self.observer.bandwidth_rad_s.resolve().values():
            if value >= nyquist and key not in seen:
                seen.add(key)
                out.append(
                    (
                        ("observer", "bandwidth_rad_s", key),
                        f"must be < pi/dt_s = {nyquist:.4g} rad/s (Nyquist rate of dt_s = "
                        f"{self.dt_s:g} s), got {value:g}",
                    )
                )
        return out


class InnerLoopSpec(_Model):
    """The shipped inner loop (attitude channels of the Fig. 6 cascade, PID law) that turns a
    plug-in's thrust and attitude command into u: its gains, as in ``gains`` of the built-in
    laws (attitude = phi, theta; yaw = psi; or per channel)."""

    attitude: GainEntry | None = Field(default=None, description="phi, theta")
    yaw: GainEntry | None = Field(default=None, description="psi")
    phi: GainEntry | None = None
    theta: GainEntry | None = None
    psi: GainEntry | None = None

    def resolve(self) -> dict[str, ChannelGains]:
        out = {}
        for ch in ("phi", "theta", "psi"):
            entry = getattr(self, ch) or getattr(self, _GROUP_OF[ch])
            if entry is not None:
                out[ch] = entry.build()
        return out

    @model_validator(mode="after")
    def _check(self) -> InnerLoopSpec:
        missing = [ch for ch in ("phi", "theta", "psi") if ch not in self.resolve()]
        if missing:
            raise RuleError.at((), f"no gains for channel(s) {', '.join(missing)}")
        for ch, g in self.resolve().items():
            cfg = ChannelGains.from_bandwidth(1.0)
            try:
                ControllerConfig(
                    name="inner", kind="pid", gains={c: cfg for c in CL.CHANNEL_NAMES} | {ch: g}
                ).validate()
            except ControllerConfigError as exc:
                key = ch if getattr(self, ch) is not None else _GROUP_OF[ch]
                reason = str(exc).split(": ", 1)[-1]
                raise RuleError.at((key,), reason) from None
        return self


class PluginController(_Model):
    """A controller plug-in (mfcbench.control.plugin): ``entry`` names it (an entry point of
    the group mfcbench.controllers, e.g. ``se3``, or ``package.module:NAME``), ``params`` are
    checked by the plug-in's own pydantic model (``mfcbench controllers --show NAME``)."""

    kind: Literal["plugin"]
    name: str = Field(min_length=1, description="unique name (legends, run ids)")
    entry: str = Field(
        min_length=1,
        description="entry-point name (mfcbench controllers) or 'package.module:NAME'",
    )
    dt_s: Pos = Field(
        default=0.005, description="controller sample time [s], a multiple of sim dt_s"
    )
    limits: LimitsSpec = Field(
        default_factory=lambda: LimitsSpec(), description="tilt and thrust limits"
    )
    params: dict[str, Any] = Field(
        default_factory=dict, description="the plug-in's parameters (its own schema)"
    )
    inner_loop: InnerLoopSpec | None = Field(
        default=None,
        description="gains of the shipped attitude loop (plug-ins at level thrust_attitude)",
    )

    def config(self, airframe: Airframe | None = None) -> PluginControllerConfig:
        """The controller stage's :class:`PluginControllerConfig` (a plug-in derives nothing
        from ``airframe``: its own ``pack`` sees the nominal model)."""
        return PluginControllerConfig(
            name=self.name,
            entry=self.entry,
            params=dict(self.params),
            dt_s=self.dt_s,
            tilt_max_rad=math.radians(self.limits.tilt_max_deg),
            thrust_min_ratio=self.limits.thrust_min_ratio,
            thrust_max_ratio=self.limits.thrust_max_ratio,
            inner_gains=None if self.inner_loop is None else self.inner_loop.resolve(),
        )

    @model_validator(mode="after")
    def _check(self) -> PluginController:
        try:
            plugin = load_plugin(self.entry)
        except PluginError as exc:
            raise RuleError.at(("entry",), str(exc)) from None
        if plugin.level == "thrust_attitude" and self.inner_loop is None:
            raise RuleError.at(
                (),
                f"plug-in {plugin.name!r} commands thrust and attitude: give inner_loop "
                "(attitude and yaw gains of the shipped attitude loop)",
            )
        try:
            plugin.params.model_validate(self.params)
        except ValidationError as exc:
            raise RuleError(
                [
                    (("params", *e["loc"]), str(e["msg"]).removeprefix("Value error, "))
                    for e in exc.errors(include_url=False)
                ]
            ) from None
        return self


ControllerSpec = Annotated[
    PidController
    | IpidController
    | RmfcController
    | SmcController
    | SmcMfcController
    | AdrcController
    | PluginController,
    Field(discriminator="kind"),
]
