"""Sweeps on a Dask cluster of real worker processes: the same rows as a local sweep, and a
worker killed mid-sweep loses and duplicates nothing once the sweep is resumed."""

import os
import signal
import threading
import time

import pytest

import quadsim

distributed = pytest.importorskip("distributed")

BASE = {"vehicle": {"blade_structure": {"type": "rigid"}}, "aero": {"model": "simple"}, "simulation": {"duration": 2.0}}
AXES = {"controller.gains.k1_theta": [0.3, 0.4, 0.5, 0.6], "controller.gains.k2_theta": [0.2, 0.3, 0.4]}


def _rows(rows):
    return sorted((r.id, r.status, tuple(sorted(r.params.items())), r.metrics["rms_norm_m"]) for r in rows)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_a_sweep_on_two_worker_processes_gives_the_local_rows(client, tmp_path):
    local = quadsim.sweep(BASE, AXES, jobs=1)
    remote = quadsim.sweep(BASE, AXES, client=client, jobs=1, chunk_size=2, out=tmp_path)
    assert _rows(remote) == _rows(local)
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids, "real worker processes"


def test_a_killed_worker_loses_and_duplicates_no_row(client, tmp_path):
    axes = {**AXES, "vehicle.material": ["abs", "pla", "nylon"]}  # 36 runs
    base = {**BASE, "simulation": {"duration": 6.0}}
    summary = tmp_path / "summary.csv"
    at_kill = []

    def kill_one_worker():
        while not summary.exists() or len(summary.read_text().splitlines()) < 4:
            time.sleep(0.02)
        pid = next(iter(client.run(os.getpid).values()))
        os.kill(pid, signal.SIGKILL)
        at_kill.append(len(summary.read_text().splitlines()) - 1)

    killer = threading.Thread(target=kill_one_worker)
    killer.start()
    try:
        quadsim.sweep(base, axes, client=client, jobs=1, chunk_size=3, out=tmp_path)
    except Exception:
        pass  # the scheduler may give up on a chunk (KilledWorker); the resume below finishes
    killer.join()
    assert at_kill and at_kill[0] < 36, f"the kill fell mid-sweep ({at_kill} rows then)"
    rows = quadsim.sweep(base, axes, client=client, jobs=1, chunk_size=3, out=tmp_path)
    ids = [line.split(",")[0] for line in summary.read_text().splitlines()[1:]]
    assert len(ids) == len(set(ids)) == 36, "each run recorded exactly once"
    assert _rows(rows) == _rows(quadsim.sweep(base, axes, jobs=2))
