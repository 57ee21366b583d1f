"""Parameter sweeps from Python: a scenario and a dict of axes, the same engine, ids, resume and
summary as ``quadsim sweep`` (rayon-parallel in Rust, the GIL released), on this machine or on a
Dask cluster (``client=``; install with ``pip install quadsim[dask]``).

On a cluster, the runs still to do are cut into chunks; each chunk runs on a worker with rayon
(``jobs`` threads there) and writes nothing; its rows come back to this process, which appends
them to ``out/summary.csv`` as they arrive (synced, the folder locked), so a sweep interrupted by
a lost worker or a lost driver resumes where it stopped, and a chunk retried by the scheduler is
never recorded twice. A real cluster::

    dask scheduler                          # on one machine: prints tcp://HOST:8786
    dask worker tcp://HOST:8786 --nthreads 1 --nworkers 1   # on each machine (quadsim installed)

    from dask.distributed import Client
    rows = quadsim.sweep(scenario, axes, client=Client("tcp://HOST:8786"), out="sweep-out")

``--nthreads 1`` leaves the cores to quadsim's own threads (``jobs``, default every core).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from typing import Any

from quadsim._core import SweepOutput, sweep_file, sweep_run_ids, sweep_text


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
    client: Any = None,
    chunk_size: int | None = None,
) -> list[SweepRow] | Any:
    """Runs ``scenario`` (a Scenario, dict, path or TOML text; None: the default) over ``axes``,
    a dict from dotted scenario keys to a list of values or a range
    ``{"from": a, "to": b, "count": n, "scale": "linear" | "log"}``.

    ``mode`` is "grid" (every combination), "random" or "latin_hypercube" (``count`` draws,
    reproducible from ``seed``). ``jobs`` threads (None: every core). With ``out``, the runs'
    ``summary.csv`` is kept there and a rerun resumes; without, a temporary folder is used.
    Returns one ``SweepRow`` per run, or a pandas DataFrame (one row per run, the axis values
    and metrics as columns) with ``as_frame=True``. With ``client`` (a
    ``dask.distributed.Client``) the runs go to its workers in chunks of ``chunk_size`` runs
    (default: about four chunks per worker).
    """
    if not axes:
        raise ValueError("axes must name at least one scenario key, e.g. {'controller.gains.k1_z': [0.1, 0.2]}")
    text = sweep_text(scenario, axes, mode, count, seed)
    run = (lambda o: _on_dask(client, text, o, jobs or 0, chunk_size)) if client is not None else (lambda o: sweep_file(o, text, jobs or 0))
    if out is None:
        with tempfile.TemporaryDirectory(prefix="quadsim-sweep-") as tmp:
            raw = run(tmp)
    else:
        raw = run(out)
    rows = [SweepRow(**{k: v for k, v in r.items() if k != "line"}) for r in raw]
    if not as_frame:
        return rows
    import pandas as pd  # optional: only for as_frame

    return pd.DataFrame(
        [{"id": r.id, "status": r.status, "reason": r.reason, **r.params, **r.metrics, "wall_time_s": r.wall_time_s} for r in rows]
    )


def _on_dask(client: Any, text: str, out: str | os.PathLike[str], jobs: int, chunk_size: int | None) -> list[dict]:
    from distributed import as_completed

    output = SweepOutput(out, text)
    try:
        todo = output.todo()
        if todo:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            size = chunk_size or max(1, -(-len(todo) // (4 * workers)))
            chunks = [todo[i : i + size] for i in range(0, len(todo), size)]
            futures = [client.submit(sweep_run_ids, text, c, jobs, pure=False) for c in chunks]
            for future in as_completed(futures):
                output.append([r["line"] for r in future.result()])
        return output.rows()
    finally:
        output.close()
