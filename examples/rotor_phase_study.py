"""How much of the torque-oscillation metric is the rotors' relative azimuth (docs/physics.md §6).

A two-bladed rotor's hub loads carry 2/rev harmonics in phase with its azimuth, so the four
rotors' relative azimuths decide how their vibration adds up in the structure and, through the
acceleration feedback, in the control torques. The trim starts every rotor at azimuth 0; this
study starts the paper's 1 m X case (Fig. 11, uncorrected; Fig. 13, the adaptive correction)
from other azimuths (`[initial] type = "state"`, `rotor_angles`) and prints, per start, the
oscillation RMS of each rotor's torque, the tracking, and what the correction removes.

With `--rectangle` it also flies the rectangle (Figs. 18 and 20) with Pitt-Peters inflow, with
RK4 at 1e-4 s (the converged reference), from four starts: the spread that an integrator's own
azimuth drift over 92 s moves that metric within (docs/performance.md).

    pip install . && python examples/rotor_phase_study.py               # about 10 s on 2 cores
    python examples/rotor_phase_study.py --rectangle                    # adds about 4 min
"""

import math
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import quadsim

QUARTER = math.pi / 2
rng = np.random.default_rng(2026)
starts = {
    "aligned (the trim's)": [0.0, 0.0, 0.0, 0.0],
    "every rotor half a turn": [math.pi] * 4,
    "rotor 2 a quarter turn": [0.0, QUARTER, 0.0, 0.0],
    "rotor 3 a quarter turn": [0.0, 0.0, QUARTER, 0.0],
}
for k in range(4):
    starts[f"random {k + 1}"] = [round(float(x), 3) for x in rng.uniform(-math.pi, math.pi, 4)]


def started(path, angles, **extra):
    s = quadsim.Scenario.from_file(path)
    return s.replace(initial={"type": "state", "rotor_angles": angles}, **extra)


def table(cases):
    jobs = [(name, case, started(path, a)) for name, a in starts.items() for case, path in cases.items()]
    with ThreadPoolExecutor(2) as ex:
        results = list(ex.map(lambda j: (j[0], j[1], quadsim.simulate(j[2])), jobs))
    return {(name, case): r for name, case, r in results}


cases = {"uncorrected": "scenarios/paper/fig11_elastic_complete.toml",
         "corrected": "scenarios/paper/fig13_elastic_corrected.toml"}
res = table(cases)
print("| start: rotor azimuths (rad) | oscillation RMS CM1-CM4, uncorrected (N m) | corrected | change CM1, CM2 | RMS x uncorrected, corrected (mm) |")
print("|---|---|---|---|---|")
changes = []
for name, a in starts.items():
    u, c = res[(name, "uncorrected")].metrics, res[(name, "corrected")].metrics
    ou, oc = u.torque_oscillation_rms, c.torque_oscillation_rms
    ch = [100 * (oc[r] / ou[r] - 1) for r in range(4)]
    changes.append(ch)
    fmt = lambda xs: ", ".join(f"{x:.2e}" for x in xs)
    print(f"| {name}: {', '.join(f'{x:.3g}' for x in a)} | {fmt(ou)} | {fmt(oc)} | "
          f"{ch[0]:+.0f} %, {ch[1]:+.0f} % | {1e3 * u.rms_error[0]:.2f}, {1e3 * c.rms_error[0]:.2f} |")
lo, hi = np.min(changes), np.max(changes)
unc = [x for name in starts for x in res[(name, "uncorrected")].metrics.torque_oscillation_rms]
print(f"\nuncorrected oscillation RMS over every start and rotor: {min(unc):.2e} to {max(unc):.2e} N m; "
      f"the correction's change on any rotor: {lo:+.0f} % to {hi:+.0f} %")

if "--rectangle" in sys.argv:
    four = ["aligned (the trim's)", "rotor 3 a quarter turn", "random 1", "random 2"]
    jobs = [(n, started("scenarios/paper/fig18_rectangle.toml", starts[n],
                        **{"aero.inflow": "pitt_peters", "simulation.integrator": "rk4", "simulation.dt": 1e-4}))
            for n in four]
    with ThreadPoolExecutor(2) as ex:
        rect = list(ex.map(lambda j: (j[0], quadsim.simulate(j[1])), jobs))
    print("\n| rectangle, Pitt-Peters, RK4 at 1e-4 s: start | oscillation RMS CM1-CM4 (N m) | RMS x, y (mm) |")
    print("|---|---|---|")
    for n, r in rect:
        m = r.metrics
        print(f"| {n} | {', '.join(f'{x:.4e}' for x in m.torque_oscillation_rms)} | "
              f"{1e3 * m.rms_error[0]:.2f}, {1e3 * m.rms_error[1]:.2f} |")
