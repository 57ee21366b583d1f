"""Scenarios as objects, simulate to NumPy, and stepping a run from Python."""

import json
import pickle
import subprocess
from pathlib import Path

import numpy as np
import pytest

import quadsim

ROOT = Path(__file__).resolve().parents[2]
QUICK = """
[vehicle]
blade_structure = { type = "rigid" }
[aero]
model = "simple"
[simulation]
duration = 1.0
"""


def test_scenarios_build_from_file_text_and_dict_and_round_trip():
    s = quadsim.Scenario.from_file(ROOT / "scenarios/paper/fig17_helix.toml")
    assert quadsim.Scenario.from_toml(s.to_toml()) == s
    assert quadsim.Scenario.from_dict(s.to_dict()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    changed = s.replace(**{"controller.gains.k1_z": 0.2, "vehicle.material": "cfrp"})
    assert changed.to_dict()["controller"]["gains"]["k1_z"] == 0.2
    assert changed != s
    with pytest.raises(quadsim.ScenarioError, match="rotor_cuont"):
        s.replace(**{"vehicle.rotor_cuont": 6})
    with pytest.raises(quadsim.InvalidValueError, match="vehicle.arm_length"):
        s.replace(**{"vehicle.arm_length": -1.0})


def test_simulate_metrics_equal_the_cli_bit_for_bit(tmp_path):
    path = tmp_path / "quick.toml"
    path.write_text(QUICK)
    # The CLI that ./scripts/test has built (its cargo test builds the debug one); Rust does not
    # contract floating-point operations, so debug and release give the same bits.
    built = [ROOT / f"target/{p}/quadsim" for p in ("release", "debug") if (ROOT / f"target/{p}/quadsim").exists()]
    if not built:
        pytest.skip("the quadsim CLI is not built (cargo build -p quadsim-cli)")
    exe = built[0]
    subprocess.run([exe, "run", path, "--out", tmp_path / "cli"], check=True, capture_output=True)
    cli = json.loads((tmp_path / "cli/run.metrics.json").read_text())["metrics"]
    for scenario in (path, str(path), QUICK, quadsim.Scenario.from_file(path)):
        r = quadsim.simulate(scenario)
        assert r.metrics_dict == cli
        assert r.files == []


def test_arrays_have_the_documented_shapes():
    for text, rotors, hinges in ((QUICK, 4, 0), (QUICK + "[controller]\n", 4, 0)):
        r = quadsim.simulate(text)
        a = r.arrays
        n = len(a["time"])
        assert n == 101  # 1 s at 100 Hz, both ends
        assert a["time"].dtype == np.float64
        for name, width in [("position", 3), ("quaternion", 4), ("euler", 3), ("velocity", 3),
                            ("body_rates", 3), ("acceleration", 3), ("rotor_speed", rotors),
                            ("torque", rotors), ("torque_pitch", rotors), ("thrust", rotors),
                            ("blade_lift", 2 * rotors), ("reference_position", 3)]:
            assert a[name].shape == (n, width), name
        assert a["flap_angle"].shape == (n, hinges)
        np.testing.assert_allclose(np.linalg.norm(a["quaternion"], axis=1), 1.0, atol=1e-12)
    hexa = quadsim.Scenario.from_file(ROOT / "scenarios/vehicles/hexacopter.toml").replace(**{"simulation.duration": 0.5})
    v = hexa.to_dict()["vehicle"]
    hinges = v["rotor_count"] * v["blade_count"] * (len(v["blade_structure"]["segments"]) - 1)
    a = quadsim.simulate(hexa).arrays
    assert a["rotor_speed"].shape[1] == v["rotor_count"] == 6
    assert a["flap_angle"].shape[1] == hinges
    assert a["q"].shape[1] > a["v"].shape[1]


def test_simulate_with_out_writes_the_cli_files(tmp_path):
    r = quadsim.simulate(QUICK, out=tmp_path)
    names = sorted(Path(f).name for f in r.files)
    assert names == ["run.csv", "run.mcap", "run.metrics.json"]
    csv_rows = (tmp_path / "run.csv").read_text().count("\n") - 1
    assert csv_rows == len(r.time)


def test_stepping_with_the_builtin_controller_is_simulate():
    sim = quadsim.Simulator(QUICK, record=True)
    while sim.step():
        pass
    assert sim.status == "completed"
    r = quadsim.simulate(QUICK)
    assert sim.metrics() == r.metrics_dict
    for k, v in r.arrays.items():
        np.testing.assert_array_equal(sim.arrays()[k], v, err_msg=k)


def test_your_own_controller_reproduces_the_builtin_one():
    """Torques from Python, held one period each, give the built-in run's trajectory exactly."""
    builtin = quadsim.Simulator(QUICK)
    own = quadsim.Simulator(QUICK)
    while True:
        more = builtin.step()
        own.step(builtin.observation()["torque"])
        q1, v1 = builtin.state
        q2, v2 = own.state
        np.testing.assert_allclose(q2, q1, rtol=0, atol=1e-12)
        np.testing.assert_allclose(v2, v1, rtol=0, atol=1e-12)
        if not more:
            break
    assert own.time == pytest.approx(1.0)


def test_a_hover_held_by_constant_torques_and_bad_torques_are_named():
    sim = quadsim.Simulator(QUICK)
    hover = sim.observation()["torque"]
    assert sim.n_rotors == 4
    for _ in range(100):
        sim.step(hover)
    assert np.linalg.norm(sim.observation()["position"]) < 1e-3
    with pytest.raises(quadsim.DimensionError, match="torques must be a 1-D array of 4"):
        sim.step([0.0, 0.0])
    with pytest.raises(quadsim.InvalidValueError, match=r"torques\[1\] = NaN"):
        sim.step([0.0, float("nan"), 0.0, 0.0])
    sim.reset()
    assert sim.time == 0.0


def test_a_run_restarted_from_a_csv_row_continues_it(tmp_path):
    """The CSV holds the full state: a run started from row k (time, q, v) with the torques of
    row k - 1 (held into instant k) continues the original to 1e-9."""
    s = quadsim.Scenario.from_toml(QUICK).replace(**{"simulation.log_rate_hz": 1000.0, "simulation.duration": 2.0})
    first = quadsim.simulate(s, out=tmp_path)
    d = quadsim.load_csv(tmp_path / "run.csv")
    k = 700
    q = [float(d[c][k]) for c in d if c.startswith("q:")]
    v = [float(d[c][k]) for c in d if c.startswith("v:")]
    torques = [float(d[f"cm{i}_Nm"][k - 1]) for i in range(1, 5)]
    restart = s.replace(initial={"type": "state", "time": float(d["t_s"][k]), "q": q, "v": v, "torques": torques})
    second = quadsim.simulate(restart)
    a, b = first.arrays, second.arrays
    np.testing.assert_allclose(b["time"], a["time"][k:], rtol=0, atol=1e-12)
    for name in ("position", "velocity", "euler", "rotor_speed", "torque"):
        np.testing.assert_allclose(b[name], a[name][k:], rtol=0, atol=1e-9, err_msg=name)


def test_results_are_typed_and_convert(tmp_path):
    r = quadsim.simulate(QUICK)
    assert isinstance(r.metrics, quadsim.Metrics) and r.metrics.status == "completed"
    assert r.metrics.simulated_time == 1.0 and len(r.metrics.max_torque) == 4
    assert r.position is r.arrays["position"]
    with pytest.raises(AttributeError, match="arrays:"):
        r.nonexistent
    pd = pytest.importorskip("pandas")
    frame = r.to_pandas()
    assert isinstance(frame, pd.DataFrame) and "position_0" in frame and len(frame) == len(r.time)
    path = r.write_csv(tmp_path / "again.csv")
    quadsim.simulate(QUICK, out=tmp_path / "cli")
    assert path.read_bytes() == (tmp_path / "cli/run.csv").read_bytes()
    assert r.write_mcap(tmp_path / "again.mcap").stat().st_size > 0


def test_reset_takes_a_seed_and_a_start_state():
    noisy = quadsim.Scenario.from_toml(QUICK).replace(**{"controller.noise.position": 1e-3})
    sim = quadsim.Simulator(noisy)
    for _ in range(50):
        sim.step()
    first = sim.state[0].copy()
    sim.reset()
    for _ in range(50):
        sim.step()
    np.testing.assert_array_equal(sim.state[0], first)  # deterministic
    sim.reset(seed=99)
    for _ in range(50):
        sim.step()
    assert not np.array_equal(sim.state[0], first)  # another noise sequence
    sim.reset(state={"position": [0.3, 0.0, 0.0], "time": 0.25})
    assert sim.time == 0.25
    np.testing.assert_allclose(sim.observation()["position"], [0.3, 0.0, 0.0], atol=1e-12)
    with pytest.raises(quadsim.ScenarioError, match="positon"):
        sim.reset(state={"positon": [0.0, 0.0, 0.0]})


@pytest.mark.parametrize("model", ["rigid_simple", "elastic_adaptive"])
def test_a_python_controller_calling_quadsim_pva_reproduces_simulate(model):
    """Your controller on top of the built-in one: quadsim.Pva(scenario)(sim) gives its torques
    (you may change them), and stepping with them unchanged is simulate's run to 1e-12, noise,
    the adaptive rule's rigid twin and the model counter-drag included."""
    s = quadsim.Scenario.from_toml(QUICK).replace(**{"controller.noise.position": 1e-4})
    if model == "elastic_adaptive":
        s = quadsim.Scenario.from_file(ROOT / "scenarios/paper/fig13_elastic_corrected.toml").replace(
            **{"simulation.duration": 0.3, "controller.counter_drag": "model", "controller.noise.angular_acceleration": 0.05}
        )
    pva = quadsim.Pva(s)

    def my_controller(sim):
        return pva(sim) + 0.0  # a real one would add its correction here

    sim = quadsim.Simulator(s, record=True)
    while sim.step(my_controller(sim)):
        pass
    reference = quadsim.simulate(s)
    for name in ("position", "euler", "rotor_speed", "torque", "flap_angle"):
        if name in reference.arrays:
            np.testing.assert_allclose(sim.arrays()[name], reference.arrays[name], rtol=0, atol=1e-12, err_msg=name)
    assert sim.metrics()["rms_error"] == reference.metrics.rms_error
    b = pva.breakdown
    np.testing.assert_array_equal(b["total"], sim.observation()["torque"])
    assert set(b) >= {"height", "roll", "pitch", "yaw", "counter_drag", "adaptive_weight"}
    # Reset: the controller starts again, so a second flight is the same flight.
    pva.reset()
    again = quadsim.Simulator(s)
    while again.step(pva(again)):
        pass
    assert again.metrics()["rms_error"] == reference.metrics.rms_error


def test_pva_refuses_a_scenario_without_one_and_a_simulator_of_another_layout():
    s = quadsim.Scenario.from_toml(QUICK)
    with pytest.raises(quadsim.InvalidValueError, match="no PVA controller"):
        quadsim.Pva(s.replace(**{"controller.kind": "none"}))
    elastic = quadsim.Simulator(s.replace(**{"vehicle.blade_structure": {"type": "elastic", "segments": [0.5, 0.5]}}))
    with pytest.raises(quadsim.DimensionError, match="same vehicle layout"):
        quadsim.Pva(s)(elastic)


def test_the_pitt_peters_states_are_logged_and_readable_and_rest_on_uniform_inflow_in_hover():
    pp = quadsim.Scenario.from_toml(QUICK).replace(**{"aero.inflow": "pitt_peters", "aero.model": "complete"})
    a = quadsim.simulate(pp).arrays
    n = len(a["time"])
    assert a["inflow_state"].shape == (n, 12) and a["rotor_inflow"].shape == (n, 4)
    # The logged mean state is the rotor inflow; the run starts from the trim's uniform value.
    np.testing.assert_array_equal(a["inflow_state"][:, 0::3], a["rotor_inflow"])
    uniform = quadsim.simulate(pp.replace(**{"aero.inflow": "uniform"})).arrays
    np.testing.assert_allclose(a["rotor_inflow"][0], uniform["rotor_inflow"][0], rtol=1e-9)
    assert 4.0 < a["rotor_inflow"][0, 0] < 5.0  # momentum theory: 4.44 m/s for the paper's rotor
    sim = quadsim.Simulator(pp)
    assert sim.inflow_state.shape == (4, 3)
    sim.step()
    assert np.all(np.isfinite(sim.inflow_state))
    assert quadsim.Simulator(QUICK).inflow_state.shape == (0, 3)
    assert "inflow_state" not in quadsim.simulate(QUICK).arrays


def test_dc_motor_currents_are_logged_and_their_largest_is_the_metric():
    s = quadsim.Scenario.from_toml(QUICK).replace(**{
        "vehicle.motor": {"type": "dc", "torque_constant": 0.02, "resistance": 0.3, "supply_voltage": 11.1,
                          "current_limit": 10.0, "friction": 0.002, "esc_time_constant": 0.02},
        "simulation.log_rate_hz": 1000.0})
    r = quadsim.simulate(s)
    a = r.arrays
    assert a["motor_current"].shape == (len(a["time"]), 4)
    # Logged at the control rate, the largest logged current is the metric's.
    np.testing.assert_allclose(np.abs(a["motor_current"]).max(axis=0), r.metrics.motor["max_current"], rtol=1e-12)
    # Hover at the paper's torque: I = (tau + c_f) / K_t, about 2.9 A (docs/physics.md §3).
    assert 2.5 < abs(a["motor_current"][0, 0]) < 3.5
    assert "motor_current" not in quadsim.simulate(QUICK).arrays


def test_the_result_names_the_step_and_an_unset_step_is_a_stable_one(tmp_path):
    # The paper's vehicle takes one control period; light (eq. 6) dampers on rotors spun up by
    # induced inflow make that unstable, and with simulation.dt unset the run takes half of it
    # (docs/performance.md, "The step when simulation.dt is unset"); a given step is kept.
    short = {"simulation": {"duration": 0.05}}
    r = quadsim.simulate(quadsim.Scenario.from_dict(short))
    assert r.dt_s == 1e-3 and "one control period" in r.step
    fast = {"vehicle": {"flap_damper_rule": "eq6"}, "aero": {"inflow": "pitt_peters"}, **short}
    r = quadsim.simulate(quadsim.Scenario.from_dict(fast), out=tmp_path)
    assert r.dt_s == 5e-4 and "2 steps per control period" in r.step
    assert r.metrics.steps == 100
    written = json.loads(next(tmp_path.glob("*.metrics.json")).read_text())
    assert written["step"] == {"dt_s": 5e-4, "rule": r.step}
    given = quadsim.Scenario.from_dict({**fast, "simulation": {"duration": 0.05, "dt": 2.5e-4}})
    assert quadsim.simulate(given).step.endswith("(simulation.dt)")
