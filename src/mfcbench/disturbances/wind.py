"""Wind models sampled on a time grid: constant, steps, 1-cos gust, Dryden turbulence, and
their sum.

Every model has ``sample(t, rng, *, airspeed_m_s, altitude_m) -> (N, 3)``: the wind velocity in
the Earth frame (Z_E up) [m/s] at the instants ``t`` [s]; the kernel holds it constant over each
sample. ``airspeed_m_s`` [m/s] and ``altitude_m`` [m] are scalars or arrays shaped like ``t``;
only the Dryden model uses them.

The parts: the contract (:mod:`mfcbench.disturbances.wind_model`), the deterministic models
(:mod:`mfcbench.disturbances.deterministic_wind`), the Dryden specification
(:mod:`mfcbench.disturbances.dryden_spectra`), its filters
(:mod:`mfcbench.disturbances.dryden_discretisation`) and model
(:mod:`mfcbench.disturbances.dryden`), their public names re-exported by the package; this
module sums models (:class:`CompositeWind`) and prepares the sum on one grid
(:class:`PreparedWind`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .deterministic_wind import ConstantWind, OneMinusCosineGust, WindSteps
from .dryden import DrydenFilters, DrydenTurbulence
from .wind_model import FloatArray, WindModel, _time_grid

__all__ = ["CompositeWind", "PreparedWind"]


@dataclass(frozen=True)
class CompositeWind:
    """Sum of several wind models. Parts draw from the same ``rng`` one after the other, in
    order, so the result is deterministic for a given seed (and part order)."""

    parts: Sequence[WindModel]

    def __post_init__(self) -> None:
        object.__setattr__(self, "parts", tuple(self.parts))

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        total = np.zeros((_time_grid(t).size, 3))
        for part in self.parts:
            total += part.sample(t, rng, airspeed_m_s=airspeed_m_s, altitude_m=altitude_m)
        return total

    def prepare(
        self, t: ArrayLike, *, airspeed_m_s: ArrayLike, altitude_m: ArrayLike
    ) -> PreparedWind:
        """The parts on the grid ``t`` for this airspeed and altitude, computed once: the
        deterministic models (constant, steps, 1-cos gust) sampled, the Dryden filters made
        (:meth:`DrydenTurbulence.prepare`); any other model is sampled at draw time.
        :meth:`PreparedWind.sample` with a generator gives what ``sample`` gives with it."""
        kw = {"airspeed_m_s": airspeed_m_s, "altitude_m": altitude_m}
        parts: list[FloatArray | DrydenFilters | WindModel] = []
        for part in self.parts:
            if isinstance(part, DrydenTurbulence):
                parts.append(part.prepare(t, **kw))
            elif isinstance(part, ConstantWind | WindSteps | OneMinusCosineGust):
                parts.append(part.sample(t, np.random.default_rng(0), **kw))  # draws nothing
            else:
                parts.append(part)
        return PreparedWind(np.asarray(t), airspeed_m_s, altitude_m, tuple(parts))


@dataclass(frozen=True)
class PreparedWind:
    """A :class:`CompositeWind` prepared on one grid (:meth:`CompositeWind.prepare`)."""

    t: FloatArray
    airspeed_m_s: ArrayLike
    altitude_m: ArrayLike
    parts: tuple[FloatArray | DrydenFilters | WindModel, ...]

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """Wind velocity in the Earth frame [m/s], (N, 3): the parts summed in order, each
        drawing from ``rng`` in turn (as :meth:`CompositeWind.sample`)."""
        total = np.zeros((_time_grid(self.t).size, 3))
        for part in self.parts:
            if isinstance(part, np.ndarray):
                total += part
            elif isinstance(part, DrydenFilters):
                total += part.sample(rng)
            else:
                total += part.sample(
                    self.t, rng, airspeed_m_s=self.airspeed_m_s, altitude_m=self.altitude_m
                )
        return total
