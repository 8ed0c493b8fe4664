"""What estimates the unknown part of a channel's dynamics: the model-free kinds' estimator of
y'' (finite difference, Fliess-Join algebraic, or the exact oracle) for F_hat = y'' - beta u
(eqs. 24, 31), ADRC's extended state observer, and the input u both subtract (delivered or
commanded)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from ..errors import RuleError
from .base import NonNeg, _Model
from .gains import ChannelValues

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
