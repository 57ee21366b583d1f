"""Parameter sweeps from Python: a scenario and a dict of axes, the same engine, ids, resume and
summary as ``quadsim sweep`` (rayon-parallel in Rust, the GIL released)."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from typing import Any

from quadsim._core import sweep_file, sweep_text


@dataclass(frozen=True)
class SweepRow:
    """One finished run: its stable id, how it ended, its axis values (as the summary writes
    them) and its metrics (column name -> float, None where not finite)."""

    id: str
    status: str
    reason: str
    params: dict[str, str]
    metrics: dict[str, float | None] = field(repr=False)
    wall_time_s: float = field(repr=False)


def sweep(
    scenario: Any = None,
    axes: dict[str, Any] | None = None,
    *,
    mode: str = "grid",
    count: int | None = None,
    seed: int | None = None,
    jobs: int | None = None,
    out: str | os.PathLike[str] | None = None,
    as_frame: bool = False,
) -> list[SweepRow] | Any:
    """Runs ``scenario`` (a Scenario, dict, path or TOML text; None: the default) over ``axes``,
    a dict from dotted scenario keys to a list of values or a range
    ``{"from": a, "to": b, "count": n, "scale": "linear" | "log"}``.

    ``mode`` is "grid" (every combination), "random" or "latin_hypercube" (``count`` draws,
    reproducible from ``seed``). ``jobs`` threads (None: every core). With ``out``, the runs'
    ``summary.csv`` is kept there and a rerun resumes; without, a temporary folder is used.
    Returns one ``SweepRow`` per run, or a pandas DataFrame (one row per run, the axis values
    and metrics as columns) with ``as_frame=True``.
    """
    if not axes:
        raise ValueError("axes must name at least one scenario key, e.g. {'controller.gains.k1_z': [0.1, 0.2]}")
    text = sweep_text(scenario, axes, mode, count, seed)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="quadsim-sweep-") as tmp:
            raw = sweep_file(tmp, text, jobs or 0)
    else:
        raw = sweep_file(out, text, jobs or 0)
    rows = [SweepRow(**r) for r in raw]
    if not as_frame:
        return rows
    import pandas as pd  # optional: only for as_frame

    return pd.DataFrame(
        [{"id": r.id, "status": r.status, "reason": r.reason, **r.params, **r.metrics, "wall_time_s": r.wall_time_s} for r in rows]
    )
