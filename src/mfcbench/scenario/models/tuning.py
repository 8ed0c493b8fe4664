"""The tuning procedure of a scenario (``mfcbench tune``): objective, budget, train and held-out
sets, search bounds. One procedure, applied identically to every controller (docs/tuning.md)."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from ...control.tuning import BANDWIDTH_BOUNDS_RAD_S
from ..errors import Loc, RuleError
from .base import NonNeg, Pos, _Model

_GROUPS = {"position": ("x", "y", "z"), "attitude": ("phi", "theta"), "yaw": ("psi",)}


def _per_key(
    prefix: str, suffix: str, bounds: dict[str, tuple[float, float]]
) -> dict[str, tuple[float, float]]:
    """Bounds of a per-group value for the group key and for each of its channels."""
    out: dict[str, tuple[float, float]] = {}
    for group, chans in _GROUPS.items():
        for key in (group, *chans):
            out[f"{prefix}.{key}{suffix}"] = bounds[group]
    return out


#: Default search bounds [lo, hi] of every tunable parameter, by its path in a controller's
#: entry; the same for every controller that has the parameter (docs/tuning.md). Searched on a
#: log scale (all are positive scales), the estimator window on odd integers.
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    **_per_key("gains", ".bandwidth_rad_s", BANDWIDTH_BOUNDS_RAD_S),
    **_per_key(
        "sliding.ks", "", {"position": (0.01, 10.0), "attitude": (0.05, 50.0), "yaw": (0.01, 10.0)}
    ),
    **_per_key(
        "sliding.boundary_layer",
        "",
        {"position": (0.01, 10.0), "attitude": (0.01, 10.0), "yaw": (0.01, 10.0)},
    ),
    **_per_key(
        "observer.bandwidth_rad_s",
        "",
        {"position": (1.0, 100.0), "attitude": (5.0, 400.0), "yaw": (2.0, 200.0)},
    ),
    "estimator.window": (3.0, 41.0),
    "estimator.filter_tau_s": (0.0005, 0.1),
    # multipliers of the derived-gains rule (``space: rule``), per group: a factor 4 each way
    # for the bandwidths (the loop check refuses what breaks the margins; a wider range above
    # only adds refused candidates, below only loops slower than the slowest sensible one)
    **{f"rule_scale.bandwidth.{g}": (0.25, 4.0) for g in _GROUPS},
    **{f"rule_scale.observer.{g}": (0.1, 5.0) for g in _GROUPS},
    **{f"rule_scale.ks.{g}": (0.02, 20.0) for g in _GROUPS},
    **{f"rule_scale.boundary_layer.{g}": (0.02, 20.0) for g in _GROUPS},
}
#: what ``space`` may be: ``absolute`` (the values themselves) or ``rule`` (multipliers of
#: the derived-gains rule, shared by every airframe of the study)
SPACES = ("absolute", "rule")
#: explicit gains kp, ki, kd: searched within [value / RELATIVE_SPAN, value x RELATIVE_SPAN]
RELATIVE_SPAN = 10.0


def known_bound_key(key: str) -> bool:
    """A path ``bounds`` may name: a default one, an explicit gain gains.<key>.kp|ki|kd, or
    alpha.<channel>."""
    if key in DEFAULT_BOUNDS:
        return True
    parts = key.split(".")
    keys = {*_GROUPS, *(c for chans in _GROUPS.values() for c in chans)}
    channels = {c for chans in _GROUPS.values() for c in chans}
    if len(parts) == 2 and parts[0] == "alpha" and parts[1] in channels:
        return True
    return (
        len(parts) == 3
        and parts[0] == "gains"
        and parts[1] in keys
        and parts[2]
        in (
            "kp",
            "ki",
            "kd",
        )
    )


def _finite_pair(pair: list[float]) -> bool:
    return len(pair) == 2 and all(math.isfinite(v) for v in pair) and 0 < pair[0] < pair[1]


#: the message for a bounds key no built-in law has
UNKNOWN_BOUND = (
    "unknown parameter (known: gains.<group or channel>.bandwidth_rad_s, "
    "gains.<key>.kp|ki|kd, sliding.ks.<key>, sliding.boundary_layer.<key>, "
    "observer.bandwidth_rad_s.<key>, estimator.window, "
    "estimator.filter_tau_s, alpha.<channel>, "
    "rule_scale.<bandwidth|observer|ks|boundary_layer>.<group>)"
)


def pair_problem(pair: list[float], log: bool = True) -> str | None:
    """Why ``[lo, hi]`` is refused as search bounds (None: accepted); > 0 on a log axis."""
    ok = len(pair) == 2 and all(math.isfinite(v) for v in pair) and pair[0] < pair[1]
    if not ok or (log and not pair[0] > 0):
        need = "0 < lo < hi" if log else "lo < hi, finite"
        return f"must be [lo, hi] with {need} (got {pair})"
    return None


#: how the per-run costs of a candidate are combined over the training runs
AGGREGATES = ("mean", "median", "geomean")


class PenaltySpec(_Model):
    """weight x value of a metric, added to the objective of every run."""

    metric: str = Field(description="channel.metric, e.g. run.saturation_fraction")
    weight: NonNeg = Field(description="weight [objective units per metric unit]")


class ObjectiveSpec(_Model):
    """Cost of one candidate: the aggregate over the training runs of metric + penalties; a
    diverged run costs ``diverged_cost``."""

    metric: str = Field(default="pos3d.rmse_ss", description="channel.metric minimised")
    penalties: list[PenaltySpec] = Field(default_factory=list, description="added per run")
    aggregate: str = Field(
        default="mean",
        description="mean, median or geomean (geometric mean: every training run weighs by "
        "its relative change, whatever its scale) over the training runs",
    )
    diverged_cost: Pos | None = Field(
        default=None,
        description="cost of a diverged run (default: simulation.divergence_position_m, the "
        "error at which a run is declared diverged)",
    )

    @model_validator(mode="after")
    def _check(self) -> ObjectiveSpec:
        if self.aggregate not in AGGREGATES:
            raise RuleError.at(
                ("aggregate",),
                f"must be {', '.join(AGGREGATES[:-1])} or {AGGREGATES[-1]} "
                f"(got {self.aggregate!r})",
            )
        return self


class SampleSetSpec(_Model):
    """Cases and Monte Carlo samples of a training or held-out set."""

    cases: list[str] | None = Field(default=None, description="case names (default: every case)")
    samples: int = Field(default=1, ge=1, description="samples per case [-]")
    seed: int = Field(ge=0, description="base seed of the set's samples [-]")


class TuningSpec(_Model):
    """Differential evolution (scipy) on every tunable parameter of every controller, with the
    same objective, budget, population and training set for each."""

    objective: ObjectiveSpec = Field(
        default_factory=lambda: ObjectiveSpec(), description="what is minimised"
    )
    budget: int = Field(default=64, ge=2, description="evaluations per controller [-]")
    population: int = Field(default=8, ge=5, description="candidates per generation [-]")
    train: SampleSetSpec = Field(description="cases and samples the tuning sees")
    holdout: SampleSetSpec = Field(description="cases and samples of the verdict")
    seed: int = Field(default=0, ge=0, description="seed of the optimiser [-]")
    bounds: dict[str, list[float]] = Field(
        default_factory=dict,
        description="search bounds [lo, hi] by parameter path (e.g. "
        "gains.position.bandwidth_rad_s), replacing the defaults for every controller",
    )
    controller_bounds: dict[str, dict[str, list[float]]] = Field(
        default_factory=dict,
        description="search bounds [lo, hi] of one controller, by controller name then "
        "parameter path (a plug-in's: params.<its declared path>, or params.<path>.<i> for one "
        "element of a list), replacing bounds and the defaults for that controller",
    )
    controllers: list[str] | None = Field(
        default=None, description="controllers tuned (default: every one)"
    )
    space: str = Field(
        default="absolute",
        description="what is searched for the parts a controller leaves to the derived-gains "
        "rule: 'absolute', their values on the first training case's airframe; 'rule', "
        "per-group multipliers of the rule (rule_scale: bandwidths, observer, K_s, Phi), one "
        "set for every airframe of the study, each airframe keeping its own derived values "
        "scaled alike (docs/tuning.md)",
    )

    @model_validator(mode="after")
    def _check(self) -> TuningSpec:
        problems: list[tuple[Loc, str]] = []
        if self.space not in SPACES:
            problems.append((("space",), f"must be absolute or rule (got {self.space!r})"))
        if self.budget < 2 * self.population:
            problems.append(
                (
                    ("budget",),
                    f"must be >= 2 x population = {2 * self.population} (one initial "
                    f"population and one generation; got {self.budget})",
                )
            )
        if self.holdout.seed == self.train.seed:
            problems.append(
                (
                    ("holdout", "seed"),
                    f"must differ from train.seed = {self.train.seed}: held-out samples are "
                    "other samples",
                )
            )
        for key, pair in self.bounds.items():
            if not known_bound_key(key):
                problems.append((("bounds", key), UNKNOWN_BOUND))
            elif not _finite_pair(pair):
                problems.append(
                    (("bounds", key), f"must be [lo, hi] with 0 < lo < hi (got {pair})")
                )
        for name, per in self.controller_bounds.items():  # names and axes: Scenario checks
            for key, pair in per.items():
                problem = pair_problem(pair, log=False)
                if problem:
                    problems.append((("controller_bounds", name, key), problem))
        if problems:
            raise RuleError(problems)
        return self
