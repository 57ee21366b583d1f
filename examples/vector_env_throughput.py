"""A PD hover policy through quadsim's Gymnasium vector environment, with its throughput.

    python examples/vector_env_throughput.py [--envs 64] [--steps 2000] [--threads N]

Nothing is trained: the point is the stepping rate of the batched environment (rigid blades,
simple aerodynamics, 1 kHz control), in vehicle-steps per second of wall time.
"""

import argparse
import time

import numpy as np

from quadsim.gym import QuadsimVectorEnv


def pd_policy(obs: np.ndarray) -> np.ndarray:
    """Thrust from the height error and rate damping on each axis, mixed onto the four rotors
    (action 0 is about hover); deliberately crude."""
    e_p, e_v, euler, rates = obs[:, 0:3], obs[:, 3:6], obs[:, 6:9], obs[:, 9:12]
    thrust = -0.8 * e_p[:, 2] - 0.5 * e_v[:, 2]
    roll = -0.3 * euler[:, 0] - 0.05 * rates[:, 0]
    pitch = -0.3 * euler[:, 1] - 0.05 * rates[:, 1]
    mix = np.stack([thrust + pitch, thrust - roll, thrust - pitch, thrust + roll], axis=1)
    return np.clip(mix, -1.0, 1.0).astype(np.float32)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    env = QuadsimVectorEnv(a.envs, task="hover", threads=a.threads)
    obs, _ = env.reset(seed=0)
    started = time.perf_counter()
    total = 0.0
    for _ in range(a.steps):
        obs, reward, terminated, truncated, _ = env.step(pd_policy(obs))
        total += float(reward.sum())
    wall = time.perf_counter() - started
    rate = a.envs * a.steps / wall
    print(f"{a.envs} envs x {a.steps} steps in {wall:.2f} s: {rate:,.0f} vehicle-steps/s "
          f"({rate / 1000:.0f}x real time summed over vehicles at 1 kHz); mean reward {total / (a.envs * a.steps):.4f}")


if __name__ == "__main__":
    main()
