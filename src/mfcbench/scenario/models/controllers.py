"""Controllers of a scenario: the tagged union of the controller entries, by ``kind``.

The built-in laws live in :mod:`.builtin_controllers` (with their gain tables in
:mod:`.gains`, estimators and observer in :mod:`.estimators`, limits in :mod:`.limits` and
the rule's multipliers in :mod:`.rule_scale`), the plug-in entry in
:mod:`.plugin_controller`. Gains, sliding terms, observer bandwidths and the
finite-difference filter may be left out: they are then derived from the airframe by the
documented rule (control.tuning, docs/tuning.md) when the scenario knows the airframe
(``config(airframe)``).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from .builtin_controllers import (
    AdrcController,
    IpidController,
    PidController,
    RmfcController,
    SmcController,
    SmcMfcController,
)
from .plugin_controller import PluginController

__all__ = ["ControllerSpec"]

ControllerSpec = Annotated[
    PidController
    | IpidController
    | RmfcController
    | SmcController
    | SmcMfcController
    | AdrcController
    | PluginController,
    Field(discriminator="kind"),
]
