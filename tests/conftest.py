"""Shared fixtures."""

from __future__ import annotations

import pytest

from mfcbench.airframe import PRESETS


@pytest.fixture(params=sorted(PRESETS))
def preset_name(request: pytest.FixtureRequest) -> str:
    return str(request.param)
