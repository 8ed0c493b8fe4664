"""What the tuning procedure raises for a scenario it cannot tune."""

from __future__ import annotations


class TuneError(ValueError):
    """A scenario that cannot be tuned (no tuning block, nothing to tune...)."""
