"""Rigid body (eqs. 1-4), forces and moments (5-10), simplified model (19), RK4 kernels."""

from .plant import (
    Effects,
    Plant,
    Trajectory,
    initial_state,
    pack_plant,
    simulate,
    state_derivative,
)

__all__ = [
    "Effects",
    "Plant",
    "Trajectory",
    "initial_state",
    "pack_plant",
    "simulate",
    "state_derivative",
]
