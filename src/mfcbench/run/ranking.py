"""The ranking that ``mfcbench run`` prints at the end: the mean of one metric per case and
controller over the samples, ranked within each case (1 = best), from the rows this call
wrote (no pandas) or from a results folder."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

from .results import RunDir

if TYPE_CHECKING:
    import pandas as pd


class RankedRow(NamedTuple):
    """One controller's line in a case's ranking."""

    case: str
    controller: str
    ise: float
    diverged: float
    rank: int


def ranked_rows(
    rows: list[tuple[str, str, int, str, str, float]],
    cases: list[str],
    metric: str = "ise",
    channel: str = "pos3d",
) -> list[RankedRow]:
    """:func:`ranked_table` from the rows of metrics.csv, without pandas (the ``run`` command
    prints it): the mean over samples of the non-NaN values (NaN when all are), the number of
    diverged runs, the rank within the case (1 = best, ties share the lowest, NaN last)."""
    values: dict[tuple[str, str], list[float]] = {}
    diverged: dict[tuple[str, str], float] = {}
    for case, ctrl, _, ch, name, value in rows:
        if ch == channel and name == metric:
            values.setdefault((case, ctrl), []).append(value)
        elif ch == "run" and name == "diverged":
            diverged[case, ctrl] = diverged.get((case, ctrl), 0.0) + value
    means = {}
    for key, vals in values.items():
        ok = [v for v in vals if v == v]
        means[key] = math.fsum(ok) / len(ok) if ok else math.nan
    out = []
    for key, mean in means.items():
        peers = [m for (c, _), m in means.items() if c == key[0] and m == m]
        rank = 1 + (sum(m < mean for m in peers) if mean == mean else len(peers))
        out.append(RankedRow(key[0], key[1], mean, diverged.get(key, 0.0), rank))
    order = {c: i for i, c in enumerate(cases)}
    return sorted(out, key=lambda r: (order[r.case], r.rank))


def ranked_table(run_dir: RunDir, metric: str = "ise", channel: str = "pos3d") -> pd.DataFrame:
    """Mean of one metric per case and controller, ranked within each case (1 = best)."""
    import pandas as pd

    m = run_dir.metrics
    sel = m[(m.metric == metric) & (m.channel == channel)]
    div = m[(m.metric == "diverged") & (m.channel == "run")]
    table = sel.groupby(["case", "controller"], sort=False)["value"].mean().rename(metric)
    diverged = div.groupby(["case", "controller"], sort=False)["value"].sum().rename("diverged")
    out = pd.concat([table, diverged], axis=1).reset_index()
    out["rank"] = out.groupby("case")[metric].rank(method="min", na_option="bottom").astype(int)
    order = {c: i for i, c in enumerate(run_dir.manifest["cases"])}
    out["_case"] = out["case"].map(order)
    out = out.sort_values(["_case", "rank"], kind="stable").drop(columns="_case")
    return out.reset_index(drop=True)
