"""The options of the commands that simulate (run, tune): where the batches run, with how many
workers, and the dask scheduler's address; one definition so that both commands read them
alike."""

from __future__ import annotations

from enum import Enum
from typing import Annotated

import typer


class ExecutorChoice(str, Enum):
    auto = "auto"
    serial = "serial"
    threads = "threads"
    process = "process"
    dask = "dask"


ExecutorOption = Annotated[
    ExecutorChoice,
    typer.Option(
        help="Where batches run (auto: threads in this process, or local processes when "
        "they pay off; docs/architecture.md)."
    ),
]
WorkersOption = Annotated[
    int | None, typer.Option(min=1, help="Threads or worker processes (default: CPU count).")
]
AddressOption = Annotated[
    str | None, typer.Option(help="Dask scheduler address (default: a LocalCluster).")
]
