"""Multipliers of the derived-gains rule (control.tuning.scale_rule, docs/tuning.md), one per
channel group: what ``mfcbench tune`` with ``tuning.space: rule`` searches, so that one set
carries across airframes."""

from __future__ import annotations

from pydantic import Field

from .base import Pos, _Model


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
