"""The results folder: layout, atomic writes, and a reader for tables and reports.

    <run dir>/
      manifest.json          schema version, versions, scenario text and hash, seeds, runs, timings
      metrics.csv            tidy: case, controller, sample, channel, metric, value
      parts/<run_id>.json    per-run metric rows, written as each batch finishes (for --resume)
      histories/<run_id>.npz columnar time histories (one array per column, decimated)

Every file is written to a temporary name in the same folder and renamed (``os.replace`` is
atomic on POSIX), so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

SCHEMA_VERSION = 1
_UMASK = os.umask(0)
os.umask(_UMASK)
METRIC_COLUMNS = ["case", "controller", "sample", "channel", "metric", "value"]

__all__ = [
    "METRIC_COLUMNS",
    "SCHEMA_VERSION",
    "RunDir",
    "atomic_write",
    "write_history",
    "write_json",
]


@contextmanager
def atomic_write(path: Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Write to a temporary file beside ``path`` and rename it into place on success."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path: Path, data: Any) -> None:
    with atomic_write(path) as fh:
        json.dump(data, fh, indent=2, sort_keys=True, allow_nan=True)
        fh.write("\n")


def write_history(path: Path, columns: list[str], history: NDArray[np.float64]) -> None:
    """One .npz with one array per column (columnar, loads lazily by column)."""
    with atomic_write(path, "wb") as fh:
        arrays: dict[str, Any] = {c: history[:, i] for i, c in enumerate(columns)}
        np.savez_compressed(fh, **arrays)


def write_metrics_csv(path: Path, frame: pd.DataFrame) -> None:
    with atomic_write(path) as fh:
        frame.to_csv(fh, index=False, float_format="%.17g", lineterminator="\n")


@dataclass
class RunDir:
    """Read access to a results folder (for tables, comparisons and reports)."""

    path: Path

    def __post_init__(self) -> None:
        self.path = Path(self.path)

    @property
    def manifest(self) -> dict[str, Any]:
        with open(self.path / "manifest.json") as fh:
            data: dict[str, Any] = json.load(fh)
        return data

    @property
    def metrics(self) -> pd.DataFrame:
        """Tidy metrics, value NaN for diverged runs (their flag rows keep 1.0 and the time)."""
        return pd.read_csv(self.path / "metrics.csv", dtype={"case": str, "controller": str})

    def history(self, run_id: str) -> pd.DataFrame:
        """Time history of one run (columns as in mfcbench.sim.batch.history_columns)."""
        with np.load(self.path / "histories" / f"{run_id}.npz") as data:
            return pd.DataFrame({k: data[k] for k in data.files})

    def runs(self) -> pd.DataFrame:
        """One row per run: run_id, case, controller, sample, seed, diverged, history."""
        return pd.DataFrame(self.manifest["runs"])

    def complete(self) -> bool:
        return (self.path / "metrics.csv").exists() and (self.path / "manifest.json").exists()
