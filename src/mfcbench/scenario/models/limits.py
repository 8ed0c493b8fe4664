"""The outer loop's limits every controller entry carries, built-in or plug-in: the tilt limit
on the attitude references and the thrust range as multiples of the weight."""

from __future__ import annotations

from pydantic import Field, model_validator

from ..errors import RuleError
from .base import NonNeg, Pos, _Model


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
