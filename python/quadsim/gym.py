"""Gymnasium environments over quadsim's core (install with ``pip install quadsim[gym]``).

- ``QuadsimEnv``: one vehicle; registered as ``quadsim/Hover-v0`` (hold a point 1 m up,
  starting 0.2 m off it) and ``quadsim/Track-v0`` (the paper's 1 m displacement along X).
- ``QuadsimVectorEnv``: n vehicles on ``quadsim.BatchSimulator`` (rayon, the GIL released),
  a ``gymnasium.vector.VectorEnv`` with autoreset mode ``NEXT_STEP``.

**Action** (R,) in [-1, 1]: rotor i's motor torque is ``spin_i * (a_i + 1) / 2 * CM_max`` (N m),
so -1 is no torque, +1 full torque in the rotor's own spin sense, and about 0 holds hover for
the paper's quadrotor (CDM_0 / CM_max = 0.51). Torques are held over one control period (1 ms).

**Observation** (12 + R,) float64: position error to the reference (m, world), velocity error
(m/s), Z-Y-X Euler angles (rad), their rates (rad/s), and the rotor speeds divided by 1000
(signed, rad/s / 1000).

**Reward** per step: ``-(|e_p|^2 + 0.1 |e_v|^2 + 0.01 |euler rates|^2)``.
**Terminated** when the vehicle diverges (quadsim's divergence: non-finite state, tilt beyond
80 degrees, or the position error beyond ``simulation.divergence_limit``) or the position error
exceeds 2 m; **truncated** when the scenario's duration is reached.

The vehicle is the paper's quadrotor with rigid blades and the simple aerodynamic model by
default (the fastest); pass any scenario to use another (elastic blades, other aerodynamics).
The arithmetic above (action mapping, features, reward, terminations, the autoreset) runs in
Rust, in ``BatchSimulator.task_step``, in one call per step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("quadsim.gym needs gymnasium: pip install 'quadsim[gym]'") from e

import quadsim

# Rigid blades and simple aerodynamics, integrated by ROS2 at one step per control period
# (1 ms, the scenario default, set here so that the tasks keep it; with no flap spring ROS2 is
# the explicit midpoint rule): on the paper's 1 m X case its largest position error against
# RK4 at 1e-5 s is 1.2e-7 m and its torque-oscillation metric is within 0.02 %, inside the
# bounds of docs/performance.md with wide margin.
_RIGID_SIMPLE = {
    "vehicle": {"blade_structure": {"type": "rigid"}},
    "aero": {"model": "simple"},
    "simulation": {"dt": 1e-3},
}

TASKS: dict[str, dict[str, Any]] = {
    "hover": {
        **_RIGID_SIMPLE,
        "reference": {"path": {"type": "hold", "position": [0.0, 0.0, 1.0]}},
        "initial": {"type": "state", "position": [0.2, -0.1, 0.9]},
        "simulation": {"dt": 1e-3, "duration": 5.0},
    },
    "track": {**_RIGID_SIMPLE, "simulation": {"dt": 1e-3, "duration": 8.0}},
}

ESCAPE_M = 2.0


def _task_scenario(task: str, scenario: Any) -> Any:
    if scenario is not None:
        return scenario
    if task not in TASKS:
        raise quadsim.InvalidValueError(f"task = {task!r} is not allowed; use one of {sorted(TASKS)}")
    return quadsim.Scenario.from_dict(TASKS[task])


class _Batch:
    """The shared core of both environments: a BatchSimulator, whose ``task_step`` does the
    action mapping, features, rewards, terminations and autoreset in Rust."""

    def __init__(self, scenario: Any, n: int, threads: int | None, randomize: dict | None, seed: int) -> None:
        self.sim = quadsim.BatchSimulator(scenario, n, randomize=randomize, seed=seed, threads=threads)
        self.rotors = self.sim.n_rotors

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.sim.task_step(np.asarray(actions).reshape(-1, self.rotors), ESCAPE_M)


def _spaces(rotors: int) -> tuple[spaces.Box, spaces.Box]:
    obs = spaces.Box(-np.inf, np.inf, shape=(12 + rotors,), dtype=np.float64)
    act = spaces.Box(-1.0, 1.0, shape=(rotors,), dtype=np.float32)
    return obs, act


class QuadsimEnv(gymnasium.Env):
    """One quadsim vehicle as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, task: str = "hover", scenario: Any = None, randomize: dict | None = None) -> None:
        self._scenario = _task_scenario(task, scenario)
        self._randomize = randomize
        self._batch = _Batch(self._scenario, 1, 1, randomize, 0)
        self.observation_space, self.action_space = _spaces(self._batch.rotors)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._batch = _Batch(self._scenario, 1, 1, self._randomize, seed)
        else:
            self._batch.sim.reset()
        return self._batch.sim.task_observe()[0], {}

    def step(self, action):
        f, r, term, trunc = self._batch.step(action)
        return f[0], float(r[0]), bool(term[0]), bool(trunc[0]), {}


class QuadsimVectorEnv(gymnasium.vector.VectorEnv):
    """n quadsim vehicles stepped together on ``quadsim.BatchSimulator``, autoreset NEXT_STEP:
    the step after an episode ends resets that vehicle and returns its first observation with
    reward 0, ignoring its action."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        task: str = "hover",
        scenario: Any = None,
        randomize: dict | None = None,
        threads: int | None = None,
    ) -> None:
        self.num_envs = num_envs
        self._scenario = _task_scenario(task, scenario)
        self._randomize = randomize
        self._threads = threads
        self._batch = _Batch(self._scenario, num_envs, threads, randomize, 0)
        self.single_observation_space, self.single_action_space = _spaces(self._batch.rotors)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._batch = _Batch(self._scenario, self.num_envs, self._threads, self._randomize, seed)
        else:
            self._batch.sim.reset()
        return self._batch.sim.task_observe(), {}

    def step(self, actions):
        f, r, term, trunc = self._batch.step(actions)
        return f, r, term, trunc, {}


gymnasium.register(id="quadsim/Hover-v0", entry_point="quadsim.gym:QuadsimEnv", kwargs={"task": "hover"})
gymnasium.register(id="quadsim/Track-v0", entry_point="quadsim.gym:QuadsimEnv", kwargs={"task": "track"})
