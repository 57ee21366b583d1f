"""Sweeps from Python: the same engine as `quadsim sweep`."""

import quadsim

SWEEP = """
[base.vehicle]
blade_structure = { type = "rigid" }
[base.aero]
model = "simple"
[base.simulation]
duration = 1.0
[[axis]]
key = "controller.gains.k1_theta"
values = [0.4, 0.5]
[[axis]]
key = "vehicle.material"
values = ["abs", "cfrp"]
"""


def test_sweep_returns_one_row_per_run_and_resumes(tmp_path):
    rows = quadsim.sweep(tmp_path, SWEEP, jobs=2)
    assert len(rows) == 4
    assert {r["status"] for r in rows} == {"completed"}
    assert {r["params"]["vehicle.material"] for r in rows} == {"abs", "cfrp"}
    assert all(0 < r["metrics"]["max_torque_Nm"] < 0.11 for r in rows)
    again = quadsim.sweep(tmp_path, SWEEP, jobs=1)
    key = lambda r: r["id"]
    strip = lambda rs: [{k: v for k, v in r.items() if k != "wall_time_s"} for r in sorted(rs, key=key)]
    assert strip(again) == strip(rows)


def test_rows_of_an_earlier_base_are_not_returned(tmp_path):
    quadsim.sweep(tmp_path, SWEEP, jobs=2)
    longer = SWEEP.replace("duration = 1.0", "duration = 1.5")
    rows = quadsim.sweep(tmp_path, longer, jobs=2)
    assert len(rows) == 4
    summary = (tmp_path / "summary.csv").read_text().splitlines()
    assert len(summary) == 9, "the earlier rows stay in the file"


def test_ctrl_c_stops_a_sweep_between_runs_and_it_resumes(tmp_path):
    import _thread
    import threading

    many = SWEEP.replace("values = [0.4, 0.5]", "values = [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65]").replace(
        "duration = 1.0", "duration = 20.0"
    )
    threading.Timer(0.5, _thread.interrupt_main).start()
    try:
        quadsim.sweep(tmp_path, many, jobs=1)
    except KeyboardInterrupt:
        pass
    else:
        raise AssertionError("the sweep finished before the interrupt: make it longer")
    done = len((tmp_path / "summary.csv").read_text().splitlines()) - 1
    assert 0 < done < 16
    rows = quadsim.sweep(tmp_path, many, jobs=2)
    assert len(rows) == 16
