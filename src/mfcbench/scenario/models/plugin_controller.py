"""A controller plug-in in a scenario (mfcbench.control.plugin): its entry, its parameters
checked by the plug-in's own model, and, for a plug-in that commands thrust and attitude, the
gains of the shipped inner attitude loop."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from ...airframe.geometry import Airframe
from ...control import layout as CL
from ...control.config import ChannelGains, ControllerConfig, ControllerConfigError
from ...control.plugin_config import PluginControllerConfig
from ...control.registry import PluginError, load_plugin
from ..errors import RuleError
from .base import Pos, _Model
from .gains import GROUP_OF, GainEntry
from .limits import LimitsSpec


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
            entry = getattr(self, ch) or getattr(self, GROUP_OF[ch])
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
                key = ch if getattr(self, ch) is not None else GROUP_OF[ch]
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
