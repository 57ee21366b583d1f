"""One integrator step of the paper's 26-DOF elastic tree: quadsim's RK4 and ROS2 against
MuJoCo's RK4 and implicitfast, in one invocation.

    pip install -r benches/peers/requirements-mujoco.txt .
    python benches/peers/mujoco_step.py

The tree is quadsim's URDF export loaded by MuJoCo with a free joint added at the root, contacts
and joint limits off, and the flap hinges' springs (stiffness b_n, the URDF's <gazebo>
extension, which MuJoCo does not read) and dampers set; no aerodynamics and no motor torques on
either side, rotors spinning at the hover speed, every flap hinge released from 0.05 rad, gravity on. quadsim's per-step time is its
Rust-measured wall time over its step count for 1 s of flight with control every 0.1 s (so the
per-period work is amortised over 1000 or 100 steps); MuJoCo's is `mujoco.rollout` over the
same number of steps (C++ loop, no Python per step). The two sides alternate, one run each per
round, and the ratio reported is the median of the rounds' ratios. The two trajectories are
compared after 0.01 s as a check that the trees are the same.
"""

import platform
import time

import mujoco
import numpy as np
from mujoco import rollout

import quadsim

OMEGA0 = 420.0


def mujoco_model(dt: float, integrator: str) -> mujoco.MjModel:
    urdf = quadsim.Model().urdf().replace(
        '<link name="str">', '<mujoco><compiler discardvisual="true" fusestatic="false"/></mujoco>\n  <link name="str">', 1
    )
    spec = mujoco.MjSpec.from_string(urdf)
    spec.body("str").add_freejoint()
    stiffness = quadsim.blade_analysis(None)["hinge_spring"]
    for j in spec.joints:
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        if "flap" in j.name:
            j.stiffness = [stiffness, 0.0, 0.0]  # MuJoCo 4: linear, quadratic, cubic terms
    spec.option.timestep = dt
    spec.option.integrator = {"RK4": mujoco.mjtIntegrator.mjINT_RK4, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}[integrator]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return spec.compile()


FLAP0 = 0.05  # rad: every hinge starts deflected, so the springs and dampers act


def spin_state(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
        if name.endswith("_spin"):
            sign = 1.0 if int(name[5]) % 2 == 1 else -1.0
            data.qvel[model.jnt_dofadr[j]] = sign * OMEGA0
        if "flap" in name:
            data.qpos[model.jnt_qposadr[j]] = FLAP0
    return data


ROUNDS = 7  # alternating rounds of the two sides; the shared host's speed drifts between minutes


def mujoco_stepper(dt: float, integrator: str, steps: int):
    """A function that times one MuJoCo rollout of `steps` steps: seconds per step."""
    model = mujoco_model(dt, integrator)
    data = spin_state(model)
    state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    rollout.rollout(model, data, state, nstep=10)  # warm up

    def once() -> float:
        t0 = time.perf_counter()
        rollout.rollout(model, data, state, nstep=steps)
        return (time.perf_counter() - t0) / steps

    return once


def quadsim_scenario(dt: float, integrator: str, duration: float = 1.0, rate: float = 10.0) -> quadsim.Scenario:
    return quadsim.Scenario.from_dict({
        "aero": {"model": "none"},
        "controller": {"kind": "none", "rate_hz": rate},
        "initial": {"type": "state", "rotor_speeds": [OMEGA0, -OMEGA0, OMEGA0, -OMEGA0], "flap_angles": [FLAP0] * 16},
        "simulation": {"integrator": integrator, "dt": dt, "duration": duration, "log_rate_hz": rate, "divergence_limit": 1e6},
    })


def quadsim_step_time(dt: float, integrator: str) -> float:
    """One quadsim run of 1 s: seconds per step."""
    r = quadsim.simulate(quadsim_scenario(dt, integrator))
    return r.wall_time_s / r.metrics.steps


def interleaved(dt: float, q_int: str, m_int: str) -> tuple[float, float, float, float, float]:
    """quadsim's and MuJoCo's step times alternating over ROUNDS rounds: the fastest of each,
    and the smallest, median and largest of the rounds' ratios (each round's two sides a few
    seconds apart, so a drift of the host's speed moves both)."""
    mujoco_once = mujoco_stepper(dt, m_int, int(round(1.0 / dt)))
    tq, tm = [], []
    for _ in range(ROUNDS):
        tq.append(quadsim_step_time(dt, q_int))
        tm.append(mujoco_once())
    ratios = sorted(a / b for a, b in zip(tq, tm))
    return min(tq), min(tm), ratios[0], ratios[len(ratios) // 2], ratios[-1]


def check_same_tree() -> tuple[float, float]:
    """The differences of the structure's position (m) and of blade 11's root flap angle (rad)
    after 0.01 s, every hinge released from 0.05 rad with the rotors spinning (springs, dampers,
    centrifugal stiffening and the hub's reaction all act), both with RK4 at 1e-5 s."""
    r = quadsim.simulate(quadsim_scenario(1e-5, "rk4", duration=0.01, rate=100.0))
    model = mujoco_model(1e-5, "RK4")
    data = spin_state(model)
    for _ in range(1000):
        mujoco.mj_step(model, data)
    flap = data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "blade11_flap2")]]
    return float(np.abs(data.qpos[:3] - r.position[-1]).max()), float(abs(flap - r.flap_angle[-1, 0]))


def main() -> None:
    print(f"{time.strftime('%Y-%m-%d')}, {platform.machine()}, quadsim {quadsim.__version__}, MuJoCo {mujoco.__version__}")
    dp, df = check_same_tree()
    print(f"same tree: after 0.01 s the structure's position differs by {dp:.2e} m, blade 11's root flap angle by {df:.2e} rad")
    print(f"fastest of {ROUNDS} alternating rounds each; ratio: the median of the rounds' ratios [smallest, largest]")
    print("| step | quadsim | MuJoCo | ratio |")
    print("|---|---|---|---|")
    times = {}
    for dt, (q_int, m_int) in [(1e-4, ("rk4", "RK4")), (1e-3, ("ros2", "implicitfast")), (5e-4, ("ros2", "implicitfast"))]:
        tq, tm, lo, med, hi = interleaved(dt, q_int, m_int)
        times[(q_int, dt)], times[(m_int, dt)] = tq, tm
        print(f"| quadsim {q_int} vs MuJoCo {m_int}, dt = {dt:g} s | {tq * 1e6:.2f} µs | {tm * 1e6:.2f} µs | {med:.2f} [{lo:.2f}, {hi:.2f}] |")
    # A step's cost does not depend on its length: quadsim's step as a user takes it (ROS2 at its
    # default 1e-3 s) against MuJoCo's RK4 step (at 1e-4 s, where it is stable on this tree);
    # the two were timed in different rounds, so this is the ratio of the fastest.
    tq, tm = times[("ros2", 1e-3)], times[("RK4", 1e-4)]
    print(f"| quadsim ros2 (dt = 0.001 s) vs MuJoCo RK4 (dt = 0.0001 s), per step, fastest of each | {tq * 1e6:.2f} µs | {tm * 1e6:.2f} µs | {tq / tm:.2f} |")


if __name__ == "__main__":
    main()
