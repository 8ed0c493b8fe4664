"""The results folder: layout, atomic writes, and a reader for tables and reports.

    <run dir>/
      manifest.json          schema version, versions, scenario text and hash, seeds, runs, timings
      metrics.csv            tidy: case, controller, sample, channel, metric, value
                             (or metrics.csv.gz, gzip-compressed: baselines)
      parts/<run_id>.json    per-run metric rows, written as each batch finishes (for --resume)
      histories/<run_id>.npz columnar time histories (one array per column, decimated)

Every file is written to a temporary name in the same folder and renamed (``os.replace`` is
atomic on POSIX), so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from json.encoder import encode_basestring_ascii
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import pandas as pd

SCHEMA_VERSION = 1
_UMASK = os.umask(0)
os.umask(_UMASK)
METRIC_COLUMNS = ["case", "controller", "sample", "channel", "metric", "value"]

__all__ = [
    "METRIC_COLUMNS",
    "SCHEMA_VERSION",
    "ResultsError",
    "RunDir",
    "atomic_write",
    "write_history",
    "write_json",
]


class ResultsError(ValueError):
    """A results folder (or one of its files) that mfcbench cannot read: the message names the
    file and the reason, on one line."""


#: Largest manifest or metrics file read [bytes] (a 10^5-run study writes about 40 MB of CSV).
MAX_RESULT_FILE_BYTES = 1 << 30
_MANIFEST_TYPES: dict[str, type | tuple[type, ...]] = {
    "scenario": dict,
    "runs": list,
    "cases": list,
    "controllers": list,
}
_RUN_KEYS = ("run_id", "case", "controller", "sample")


def _bad(path: Path, reason: str) -> ResultsError:
    return ResultsError(f"{path}: {' '.join(reason.split())}")


def check_manifest(data: Any, path: Path) -> dict[str, Any]:
    """``data`` if it has the shape of an mfcbench manifest, else ResultsError naming the field."""
    if not isinstance(data, dict):
        raise _bad(path, f"not an mfcbench manifest (a JSON {type(data).__name__}, not an object)")
    for key, kind in _MANIFEST_TYPES.items():
        if key not in data:
            raise _bad(path, f"not an mfcbench manifest (no {key!r})")
        if not isinstance(data[key], kind):
            raise _bad(path, f"{key}: must be a JSON {'object' if kind is dict else 'list'}")
    sha = data["scenario"].get("sha256")
    if not isinstance(sha, str):
        raise _bad(path, "scenario.sha256: must be a string")
    for i, run in enumerate(data["runs"]):
        if not isinstance(run, dict) or any(k not in run for k in _RUN_KEYS):
            raise _bad(path, f"runs[{i}]: must be an object with {', '.join(_RUN_KEYS)}")
        if not isinstance(run["sample"], int) or isinstance(run["sample"], bool):
            raise _bad(path, f"runs[{i}].sample: must be an integer")
        for key in ("run_id", "case", "controller"):
            if not isinstance(run[key], str):
                raise _bad(path, f"runs[{i}].{key}: must be a string")
    for i, c in enumerate(data["controllers"]):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str):
            raise _bad(path, f"controllers[{i}]: must be an object with a string name")
    if not all(isinstance(c, str) for c in data["cases"]):
        raise _bad(path, "cases: must be a list of strings")
    for key in ("samples", "seed"):
        if key in data and (not isinstance(data[key], int) or isinstance(data[key], bool)):
            raise _bad(path, f"{key}: must be an integer")
    return data


def read_json_file(path: Path, limit: int = MAX_RESULT_FILE_BYTES) -> Any:
    """Parsed JSON of a regular file, or ResultsError (missing, not a file, too big, not JSON)."""
    try:
        if not path.is_file():
            raise _bad(path, "missing" if not path.exists() else "not a regular file")
        if path.stat().st_size > limit:
            raise _bad(path, f"larger than {limit} bytes")
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except OSError as exc:
        raise _bad(path, f"cannot read ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise _bad(path, f"not valid JSON ({str(exc).splitlines()[0][:80]})") from None


def check_metrics(frame: pd.DataFrame, path: Path) -> pd.DataFrame:
    """``frame`` if it is a tidy metrics table (the columns of METRIC_COLUMNS, integer samples,
    numeric values), else ResultsError naming the column and the first bad row."""
    import pandas as pd

    missing = [c for c in METRIC_COLUMNS if c not in frame.columns]
    if missing:
        raise _bad(path, f"not a metrics table (no column {', '.join(missing)})")
    if frame.empty:
        raise _bad(path, "no metric rows")
    for col in ("case", "controller", "channel", "metric"):
        bad = frame[col].isna()
        if bad.any():
            raise _bad(path, f"line {int(bad.to_numpy().argmax()) + 2}: {col} is empty")
    for col, kind in (("sample", "an integer"), ("value", "a number")):
        num = pd.to_numeric(frame[col], errors="coerce")
        bad = num.isna() & frame[col].notna() if col == "value" else num.isna()
        if col == "sample":
            bad |= num.notna() & ((num % 1 != 0) | (num < 0))
        if bad.any():
            i = int(bad.to_numpy().argmax())
            raise _bad(path, f"line {i + 2}: {col} must be {kind} (got {frame[col].iloc[i]!r})")
        frame[col] = num.astype(int) if col == "sample" else num.astype(float)
    return frame


def check_part(data: Any, n_metrics: int) -> list[float] | None:
    """The metric vector of a part file's JSON, or None when the part is damaged: wrong shape,
    a non-number, a diverged flag other than 0 or 1, or a non-finite metric in a run that did
    not diverge (a diverged run keeps NaN metrics; its flag and time are finite). The settling
    time may be +inf in a run that did not diverge: a step that never settled."""
    from ..metrics import M_DIVERGED, M_DIVERGED_AT, M_SETTLING

    if not isinstance(data, dict) or not isinstance(data.get("metrics"), list):
        return None
    m = data["metrics"]
    if len(m) != n_metrics or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in m
    ):
        return None
    values = [float(v) for v in m]
    flag = values[M_DIVERGED]
    if flag not in (0.0, 1.0):
        return None
    if flag == 1.0:
        return values if math.isfinite(values[M_DIVERGED_AT]) else None
    if values[M_SETTLING] != math.inf and not math.isfinite(values[M_SETTLING]):
        return None
    others = [v for i, v in enumerate(values) if i not in (M_DIVERGED_AT, M_SETTLING)]
    return values if all(math.isfinite(v) for v in others) else None


def history_ok(path: Path) -> bool:
    """A history file that is a readable zip of arrays (checked before --resume trusts it)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return bool(zf.namelist()) and zf.testzip() is None
    except (OSError, zipfile.BadZipFile, EOFError, ValueError):
        return False


@contextmanager
def atomic_write(path: Path, mode: str = "w", *, durable: bool = True) -> Iterator[IO[Any]]:
    """Write to a temporary file beside ``path`` and rename it into place on success.
    ``durable``: flush it to the disk first (fsync), so that it survives a power loss too; a
    run's parts and histories skip it (thousands of fsyncs in a Monte Carlo study): a killed
    command loses nothing without it, and ``--resume`` recomputes a part or history that a
    power loss left damaged."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path: Path, data: Any, *, durable: bool = True) -> None:
    """``data`` as JSON (indent 2, sorted keys, NaN and infinities as JavaScript writes them),
    atomically; a run's part goes through :func:`_part_text` (the same text, faster)."""
    text = _part_text(data)
    if text is None:
        # dumps, then one write: json.dump writes the same text in thousands of small pieces
        text = json.dumps(data, indent=2, sort_keys=True, allow_nan=True)
    with atomic_write(path, durable=durable) as fh:
        fh.write(text + "\n")


def _json_float(v: float) -> str:
    """A float as the json module writes it (allow_nan=True)."""
    if v != v:
        return "NaN"
    if v == math.inf:
        return "Infinity"
    if v == -math.inf:
        return "-Infinity"
    return float.__repr__(v)


def _part_text(data: Any) -> str | None:
    """``json.dumps(data, indent=2, sort_keys=True, allow_nan=True)`` of a run's part
    ({"metrics": [floats], "failure": str or absent}) without the json module's pure-Python
    indenting encoder (about 8 times faster); None for anything else."""
    if type(data) is not dict or not 1 <= len(data) <= 2 or type(data.get("metrics")) is not list:
        return None
    failure = data.get("failure")
    if len(data) == 2 and type(failure) is not str:
        return None
    metrics = data["metrics"]
    if not all(type(v) is float for v in metrics):
        return None
    values = "[\n    " + ",\n    ".join(map(_json_float, metrics)) + "\n  ]" if metrics else "[]"
    head = "" if failure is None else f'  "failure": {encode_basestring_ascii(failure)},\n'
    return f'{{\n{head}  "metrics": {values}\n}}'


def write_history(
    path: Path, columns: list[str], history: NDArray[np.float64], *, durable: bool = True
) -> None:
    """One .npz with one array per column (columnar, loads lazily by column), read by
    ``np.load`` as any .npz. A column is deflated when a sample of it compresses
    (:func:`_worth_deflating`: constant columns, zero estimation errors), else stored: most
    columns of a flight history are noisy floats that deflate by 4 % at 13 ms per MB, so
    compressing every column cost 50 ms per run for a file 3 % smaller."""
    with atomic_write(path, "wb", durable=durable) as fh:
        with zipfile.ZipFile(fh, mode="w", allowZip64=True, compresslevel=1) as zf:
            for i, c in enumerate(columns):
                column = np.ascontiguousarray(history[:, i])
                deflate = _worth_deflating(column)
                zf.compression = zipfile.ZIP_DEFLATED if deflate else zipfile.ZIP_STORED
                with zf.open(c + ".npy", "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, column, allow_pickle=False)


#: A history column is deflated when HISTORY_SAMPLE of its values, evenly spread, deflate to
#: less than DEFLATE_RATIO of their size.
HISTORY_SAMPLE = 512
DEFLATE_RATIO = 0.8


def _worth_deflating(column: NDArray[np.float64]) -> bool:
    sample = column[:: max(1, column.size // HISTORY_SAMPLE)].tobytes()
    return len(zlib.compress(sample, 1)) < DEFLATE_RATIO * len(sample) if sample else False


MetricRow = tuple[str, str, int, str, str, float]


def write_metrics_csv(path: Path, table: pd.DataFrame | list[MetricRow]) -> None:
    """The tidy metrics table: a DataFrame of METRIC_COLUMNS, or its rows (case, controller,
    sample, channel, metric, value), written by the csv module in the very bytes pandas
    writes (values as %.17g, NaN as an empty field): ``mfcbench run`` needs no pandas."""
    if not isinstance(table, list):
        with atomic_write(path) as fh:
            table.to_csv(fh, index=False, float_format="%.17g", lineterminator="\n")
        return
    with atomic_write(path) as fh:
        csv.writer(fh, lineterminator="\n").writerow(METRIC_COLUMNS)
        fh.write(metrics_csv_lines(table))


def write_metrics_lines(path: Path, lines: list[str]) -> None:
    """metrics.csv from its lines (:func:`metrics_csv_lines` of its rows, in pieces): the
    header, then the pieces in order; the same bytes as :func:`write_metrics_csv` of the
    rows."""
    with atomic_write(path) as fh:
        csv.writer(fh, lineterminator="\n").writerow(METRIC_COLUMNS)
        fh.writelines(lines)


def _csv_fields(*fields: str) -> str:
    """``fields`` as the csv module writes them in a row of more than one field (quoted
    where needed), joined by commas, without the line end."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(fields)
    return out.getvalue()[:-1]


def metrics_csv_lines(rows: list[MetricRow]) -> str:
    """The lines :func:`write_metrics_csv` writes for ``rows`` (after the header), the very
    bytes of the csv module's writer: the text fields of each distinct (case, controller) and
    (channel, metric) pair go through it once, the value as %.17g (NaN as an empty field)."""
    heads: dict[tuple[str, str], str] = {}
    tails: dict[tuple[str, str], str] = {}
    lines = []
    for case, ctrl, sample, channel, metric, value in rows:
        head = heads.get((case, ctrl))
        if head is None:
            head = heads[case, ctrl] = _csv_fields(case, ctrl) + ","
        tail = tails.get((channel, metric))
        if tail is None:
            tail = tails[channel, metric] = "," + _csv_fields(channel, metric)
        v = "" if value != value else "%.17g" % value  # noqa: UP031 - faster than format
        lines.append(f"{head}{sample}{tail},{v}\n")
    return "".join(lines)


@dataclass
class RunDir:
    """Read access to a results folder (for tables, comparisons and reports)."""

    path: Path

    def __post_init__(self) -> None:
        self.path = Path(self.path)

    @property
    def manifest(self) -> dict[str, Any]:
        """The manifest, checked for shape (ResultsError naming the field otherwise)."""
        path = self.path / "manifest.json"
        return check_manifest(read_json_file(path), path)

    @property
    def metrics_path(self) -> Path:
        """metrics.csv, or metrics.csv.gz when only that exists (committed baselines)."""
        plain = self.path / "metrics.csv"
        packed = self.path / "metrics.csv.gz"
        return packed if not plain.exists() and packed.exists() else plain

    @property
    def metrics(self) -> pd.DataFrame:
        """Tidy metrics, value NaN for diverged runs (their flag rows keep 1.0 and the time)."""
        import pandas as pd

        path = self.metrics_path
        try:
            if not path.is_file():
                raise _bad(path, "missing" if not path.exists() else "not a regular file")
            if path.stat().st_size > MAX_RESULT_FILE_BYTES:
                raise _bad(path, f"larger than {MAX_RESULT_FILE_BYTES} bytes")
            frame = pd.read_csv(
                path,
                dtype={c: str for c in ("case", "controller", "channel", "metric")},
                keep_default_na=False,
                na_values={"value": ["", "NaN", "nan"], "sample": [""]},
            )
        except OSError as exc:  # gzip.BadGzipFile is an OSError
            raise _bad(path, f"cannot read ({exc.strerror or exc})") from None
        except (EOFError, zlib.error) as exc:
            raise _bad(path, f"cannot read (damaged gzip data: {exc})") from None
        except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as exc:
            # EmptyDataError is a ValueError
            raise _bad(path, f"not a metrics table ({str(exc).splitlines()[0][:80]})") from None
        return check_metrics(frame, path)

    def history(self, run_id: str) -> pd.DataFrame:
        """Time history of one run (columns as in mfcbench.sim.batch.history_columns)."""
        import pandas as pd

        path = self.path / "histories" / f"{run_id}.npz"
        try:
            with np.load(path, allow_pickle=False) as data:
                frame = pd.DataFrame({k: data[k] for k in data.files})
        except OSError as exc:
            raise _bad(path, f"cannot read ({exc.strerror or exc})") from None
        except (ValueError, EOFError, KeyError, TypeError, zipfile.BadZipFile) as exc:
            raise _bad(path, f"not a history file ({str(exc).splitlines()[0][:80]})") from None
        if "t" not in frame:
            raise _bad(path, "not a history file (no column t)")
        return frame

    def runs(self) -> pd.DataFrame:
        """One row per run: run_id, case, controller, sample, seed, diverged, history."""
        import pandas as pd

        return pd.DataFrame(self.manifest["runs"])

    def complete(self) -> bool:
        return self.metrics_path.exists() and (self.path / "manifest.json").exists()
