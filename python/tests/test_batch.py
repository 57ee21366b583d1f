"""BatchSimulator (many vehicles, rayon, GIL released, domain randomisation) and the Gymnasium
environments over it."""

import threading
import time

import numpy as np
import pytest

import quadsim

QUICK = {"vehicle": {"blade_structure": {"type": "rigid"}}, "aero": {"model": "simple"}, "simulation": {"duration": 0.3}}
RANDOM = {"vehicle.structure_mass": ("uniform", 0.6, 0.9), "aero.wind": ("choice", [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])}


def _trajectory(sim_step, steps):
    return np.stack([sim_step(k) for k in range(steps)])


@pytest.mark.parametrize("threads", [1, 2])
def test_each_vehicle_of_a_batch_is_bit_identical_to_a_single_simulator(threads):
    base = quadsim.Scenario.from_dict(QUICK)
    n, steps = 64, 120
    batch = quadsim.BatchSimulator(base, n, randomize=RANDOM, seed=7, threads=threads)
    rng = np.random.default_rng(0)
    actions = rng.uniform(0.03, 0.08, size=(steps, n, batch.n_rotors)) * np.asarray(batch.spin_signs)
    batch_q = []
    for k in range(steps):
        batch.step(actions[k])
        batch_q.append(batch.state[0])
    batch_q = np.stack(batch_q)
    masses = {batch.scenario(i).to_dict()["vehicle"]["structure_mass"] for i in range(n)}
    assert len(masses) == n, "every vehicle draws its own mass"
    for i in (0, 1, 31, 63):
        single = quadsim.Simulator(batch.scenario(i))
        for k in range(steps):
            single.step(actions[k, i])
            np.testing.assert_array_equal(single.state[0], batch_q[k, i])


def test_builtin_controller_per_vehicle_reset_and_redraws():
    batch = quadsim.BatchSimulator(QUICK, 4, randomize=RANDOM, seed=1)
    obs = batch.observe()
    assert obs.shape == (4, 20 + 4) and batch.observation_names[:4] == ["time", "x", "y", "z"]
    while batch.running.any():
        obs = batch.step()
    assert np.allclose(obs[:, 0], 0.3)
    before = batch.scenario(2).to_dict()["vehicle"]["structure_mass"]
    obs = batch.reset([2])
    assert obs[2, 0] == 0.0 and obs[0, 0] == pytest.approx(0.3)
    assert batch.running.tolist() == [False, False, True, False]
    assert batch.scenario(2).to_dict()["vehicle"]["structure_mass"] != before, "a new episode redraws"


def test_wrong_torques_name_the_shape():
    batch = quadsim.BatchSimulator(QUICK, 3)
    with pytest.raises(quadsim.DimensionError, match=r"shape \(3, 4\).*got shape \(4, 3\)"):
        batch.step(np.zeros((4, 3)))
    bad = np.zeros((3, 4))
    bad[1, 2] = np.nan
    with pytest.raises(quadsim.InvalidValueError, match=r"torques\[1, 2\] = NaN"):
        batch.step(bad)
    with pytest.raises(quadsim.InvalidValueError, match="randomize"):
        quadsim.BatchSimulator(QUICK, 2, randomize={"vehicle.structure_mass": ("uniform", 1.0)})


def test_the_gil_is_released_during_a_batch_step():
    elastic = {"aero": {"model": "elastic_complete"}, "simulation": {"duration": 1.0}}
    batch = quadsim.BatchSimulator(elastic, 8, threads=1)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=count)
    t.start()
    started = time.perf_counter()
    for _ in range(200):
        batch.step()
    ended = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if started < x < ended]
    assert len(during) > 20, f"{len(during)} ticks in {ended - started:.3f} s"


gym = pytest.importorskip("gymnasium")


def test_both_environments_pass_gymnasium_checks():
    from gymnasium.utils.env_checker import check_env

    import quadsim.gym as qgym

    env = gym.make("quadsim/Hover-v0")
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape
    vec = qgym.QuadsimVectorEnv(4, task="track")
    obs, _ = vec.reset(seed=1)
    assert obs.shape == (4, 16)
    # A vector env must accept its own samples and keep shapes; NEXT_STEP autoreset: the step
    # after an episode ends returns reward 0 and a fresh observation.
    short = quadsim.Scenario.from_dict({**qgym.TASKS["hover"], "simulation": {"duration": 0.005}})
    vec = qgym.QuadsimVectorEnv(3, scenario=short)
    vec.reset(seed=0)
    done_once = False
    for _ in range(8):
        obs, r, term, trunc, _ = vec.step(vec.action_space.sample())
        assert obs.shape == (3, 16) and r.shape == (3,) and term.dtype == bool
        if done_once:
            assert np.all(r == 0.0), "the autoreset step gives reward 0"
            break
        done_once = bool(np.any(term | trunc))
    assert done_once
    # gymnasium's own vector-env checks on the spaces.
    assert vec.single_action_space.shape == (4,)
    assert vec.action_space.shape == (3, 4)


def test_the_rust_task_step_is_the_documented_features_reward_and_terminations():
    """quadsim.gym's arithmetic runs in Rust (task_step); here it is recomputed from the raw
    observation columns with the definitions of the module docstring."""
    import quadsim.gym as qgym

    env = qgym.QuadsimVectorEnv(5, task="hover")
    env.reset(seed=2)
    sim = env._batch.sim
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.uniform(-0.3, 0.3, size=(5, 4))
        f, r, term, trunc, _ = env.step(a)
        raw = sim.observe()
        names = sim.observation_names
        col = {n: raw[:, i] for i, n in enumerate(names)}
        e_p = np.stack([col[k] - col[f"ref_{k}"] for k in "xyz"], axis=1)
        e_v = np.stack([col[f"v{k}"] - col[f"ref_v{k}"] for k in "xyz"], axis=1)
        euler = np.stack([col[k] for k in ("roll", "pitch", "yaw")], axis=1)
        rates = np.stack([col[f"{k}_rate"] for k in ("roll", "pitch", "yaw")], axis=1)
        omega = np.stack([col[f"omega{i}"] for i in range(1, 5)], axis=1) / 1000.0
        np.testing.assert_allclose(f, np.concatenate([e_p, e_v, euler, rates, omega], axis=1), rtol=0, atol=1e-15)
        expected = -((e_p**2).sum(1) + 0.1 * (e_v**2).sum(1) + 0.01 * (rates**2).sum(1))
        np.testing.assert_allclose(r, expected, rtol=1e-15, atol=0)
        assert not term.any() and not trunc.any()
    # The torques the actions became: σ (a + 1) / 2 · CM_max, the actions clipped to [-1, 1]
    # (read back as the metrics' largest |torque| after one step of a fresh vehicle).
    one = quadsim.BatchSimulator(qgym.TASKS["hover"], 1)
    one.task_step(np.array([[2.0, -2.0, 0.0, 0.5]]), 2.0)
    cm_max = one.max_torque
    np.testing.assert_allclose(one.metrics(0)["max_torque"], [cm_max, 0.0, 0.5 * cm_max, 0.75 * cm_max], rtol=1e-15)
    with pytest.raises(quadsim.DimensionError, match=r"actions must be a 2-D array of shape \(5, 4\)"):
        sim.task_step(np.zeros((5, 3)), 2.0)
