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
