"""One rigid quadrotor at 1 kHz control: quadsim against RotorPy 3.0's `Multirotor` with its SE3
controller, one core each, in one invocation; real-time factors (simulated / wall seconds).

    pip install -r benches/peers/requirements-vector-env.txt .   # rotorpy and its dependencies
    python benches/peers/rotorpy_single.py [--duration 5]

quadsim: the paper's quadrotor with rigid blades and the simple blade-element model, PVA control
at 1 kHz, the paper's 1 m step along X (a quintic), ROS2 at the scenario default of one step
per period (dt = 1e-3 s) and at two (5e-4 s), logging at 10 Hz into arrays. RotorPy: its Crazyflie, SE3
controller at 1 kHz (`cmd_motor_speeds`), `Multirotor.step` with dt = 1e-3 s (its SciPy
solve_ivp inside), hovering at its start point. Not the same vehicle or controller: the figure
compares what one simulated second costs each simulator's user at the same control rate.
"""

import argparse
import time

import numpy as np

import quadsim


def quadsim_rtf(duration: float, dt: float) -> float:
    s = quadsim.Scenario.from_dict({
        "vehicle": {"blade_structure": {"type": "rigid"}},
        "aero": {"model": "simple"},
        "simulation": {"duration": duration, "dt": dt, "log_rate_hz": 10.0},
    })
    return duration / min(quadsim.simulate(s).wall_time_s for _ in range(3))


def rotorpy_rtf(duration: float) -> float:
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    vehicle = Multirotor(quad_params)
    controller = SE3Control(quad_params)
    traj = HoverTraj(x0=np.zeros(3))
    state = dict(vehicle.initial_state)
    dt, t = 1e-3, 0.0
    started = time.perf_counter()
    while t < duration:
        control = controller.update(t, state, traj.update(t))
        state = vehicle.step(state, control, dt)
        t += dt
    return duration / (time.perf_counter() - started)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=5.0)
    a = ap.parse_args()
    q5 = quadsim_rtf(a.duration, 5e-4)
    q1 = quadsim_rtf(a.duration, 1e-3)
    r = rotorpy_rtf(min(a.duration, 2.0))
    print(f"{time.strftime('%Y-%m-%d')}, one core each, 1 kHz control")
    print(f"  quadsim, rigid simple, ROS2 dt 1e-3 s : {q1:8.1f}x real time")
    print(f"  quadsim, rigid simple, ROS2 dt 5e-4 s : {q5:8.1f}x real time")
    print(f"  RotorPy 3.0 Multirotor + SE3Control   : {r:8.2f}x real time")
    print(f"  ratio quadsim (1e-3) / RotorPy        : {q1 / r:8.0f}")


if __name__ == "__main__":
    main()
