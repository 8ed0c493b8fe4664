"""Full reference = position reference + yaw profile."""

from __future__ import annotations

from numpy.typing import ArrayLike

from .base import PositionReference, Reference, ReferenceSamples, YawProfile, as_time
from .yaw import ConstantYaw


class Trajectory3D(Reference):
    """Combine a position reference (x_r, y_r, z_r) [m] and a yaw profile psi_r [rad]."""

    def __init__(self, position: PositionReference, yaw: YawProfile | None = None) -> None:
        if not isinstance(position, PositionReference):
            raise TypeError(f"position must be a PositionReference, got {type(position)}")
        if yaw is None:
            yaw = ConstantYaw(0.0)
        if not isinstance(yaw, YawProfile):
            raise TypeError(f"yaw must be a YawProfile, got {type(yaw)}")
        self.position = position
        self.yaw = yaw

    def __repr__(self) -> str:
        return f"Trajectory3D(position={self.position!r}, yaw={self.yaw!r})"

    @property
    def end_time(self) -> float:
        return max(self.position.end_time, self.yaw.end_time)

    def sample(self, t: ArrayLike) -> ReferenceSamples:
        tt = as_time(t)
        p = self.position.derivatives(tt)
        y = self.yaw.derivatives(tt)
        return ReferenceSamples(tt, *p, *y)
