"""The built-in control laws of a scenario (pid, ipid, rmfc, smc, smc_mfc, adrc): their shared
fields and the kernel configuration they build, with what the file leaves out (gains, sliding
terms, observer bandwidths, the finite-difference filter) derived from the nominal airframe by
the documented rule (control.tuning, docs/tuning.md); and each law's own part (the sliding
term, iPID's alpha, ADRC's observer, the model-free estimators)."""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Any, Literal

from pydantic import Field, model_validator

from ...airframe.geometry import Airframe
from ...control import layout as CL
from ...control.config import ChannelGains, ControllerConfig, ControllerConfigError
from ..errors import Loc, RuleError
from .base import NonNeg, Pos, _Model
from .estimators import (
    AlgebraicEstimator,
    EstimatorSpec,
    FiniteDifferenceEstimator,
    ObserverSpec,
)
from .gains import ChannelValues, GainsSpec
from .limits import LimitsSpec
from .rule_scale import RuleScaleSpec


class SlidingSpec(_Model):
    """Sliding-mode term K_s sat(s / Phi) (SMC, SMC-MFC)."""

    ks: ChannelValues = Field(description="sliding gain K_s [channel acceleration: m/s^2, rad/s^2]")
    boundary_layer: ChannelValues = Field(
        description="boundary layer Phi [units of the sliding variable: m/s, rad/s]"
    )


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
