"""The gain tables of a controller entry: per channel either ``{bandwidth_rad_s}`` (triple pole
at -w) or ``{kp, ki, kd}`` (eq. 28), given per channel group (position = x, y, z; attitude =
phi, theta; yaw = psi) and optionally overridden per channel; and the same group-then-channel
table of plain positive values (sliding gains, boundary layers, observer bandwidths)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Annotated, Any

from pydantic import Discriminator, Field, Tag, model_validator

from ...control import layout as CL
from ...control.config import ChannelGains
from ..errors import RuleError
from .base import NonNeg, Pos, _Model

CHANNEL_GROUPS: dict[str, tuple[str, ...]] = {
    "position": ("x", "y", "z"),
    "attitude": ("phi", "theta"),
    "yaw": ("psi",),
}
GROUP_OF = {ch: group for group, chans in CHANNEL_GROUPS.items() for ch in chans}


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
            elif getattr(self, GROUP_OF[ch]) is not None:
                out[ch] = GROUP_OF[ch]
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
            groups = sorted({GROUP_OF[ch] for ch in missing}, key=list(CHANNEL_GROUPS).index)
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
            key = ch if value is not None else GROUP_OF[ch]
            out[ch] = (float(getattr(self, key)), key)
        return out
