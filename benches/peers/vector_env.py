"""Batched-environment throughput: quadsim's QuadsimVectorEnv against RotorPy's QuadrotorEnv, in
the same invocation, same number of vehicles, 1 kHz simulation, random actions, CPU.

    pip install -r benches/peers/requirements-vector-env.txt   # rotorpy (with torch), gymnasium
    pip install .                                              # quadsim
    python benches/peers/vector_env.py [--envs 64] [--steps 500]

quadsim: the paper's quadrotor with rigid blades and the simple blade-element model, motor-torque
actions, 1 kHz control, the rotor dynamics integrated (ROS2). RotorPy 3.0: its Crazyflie with
`cmd_motor_speeds`, `sim_rate = 1000`, its default aerodynamic wrenches. Not the same vehicle:
the figure compares the cost per vehicle-step of two batched simulators at the same rate.
"""

import argparse
import time

import numpy as np


def quadsim_rate(envs: int, steps: int, threads) -> float:
    from quadsim.gym import QuadsimVectorEnv

    env = QuadsimVectorEnv(envs, task="hover", threads=threads)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, size=(steps, envs, env.single_action_space.shape[0])).astype(np.float32)
    started = time.perf_counter()
    for k in range(steps):
        env.step(actions[k])
    return envs * steps / (time.perf_counter() - started)


def rotorpy_rate(envs: int, steps: int) -> float:
    import torch
    from rotorpy.learning.quadrotor_environments import QuadrotorEnv
    from rotorpy.vehicles.crazyflie_params import quad_params

    init = {
        "x": np.zeros((envs, 3)),
        "v": np.zeros((envs, 3)),
        "q": np.tile([0.0, 0.0, 0.0, 1.0], (envs, 1)),
        "w": np.zeros((envs, 3)),
        "wind": np.zeros((envs, 3)),
        "rotor_speeds": np.full((envs, 4), 1788.53),
    }
    init = {k: torch.tensor(v, dtype=torch.float64) for k, v in init.items()}
    env = QuadrotorEnv(envs, initial_states=init, control_mode="cmd_motor_speeds", quad_params=dict(quad_params), sim_rate=1000, max_time=steps / 1000.0 + 1.0)
    env.reset()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, size=(steps, envs, 4))
    started = time.perf_counter()
    for k in range(steps):
        env.step(actions[k])
    return envs * steps / (time.perf_counter() - started)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    import torch

    torch.set_num_threads(a.threads or torch.get_num_threads())
    q = quadsim_rate(a.envs, a.steps, a.threads)
    r = rotorpy_rate(a.envs, a.steps)
    q2 = quadsim_rate(a.envs, a.steps, a.threads)  # again, to see the drift of a shared machine
    print(f"{a.envs} vehicles, {a.steps} steps at 1 kHz, threads={a.threads or 'all'}")
    print(f"  quadsim QuadsimVectorEnv : {q:>10,.0f} / {q2:>10,.0f} vehicle-steps/s (before / after)")
    print(f"  RotorPy QuadrotorEnv     : {r:>10,.0f} vehicle-steps/s")
    print(f"  ratio quadsim / RotorPy  : {min(q, q2) / r:.1f} (the lower quadsim figure)")


if __name__ == "__main__":
    main()
