"""What each rotor-physics option changes on the paper's experiments (docs/physics.md §5):
the 1 m X (elastic complete, corrected), the helix and the rectangle, with the paper's model;
each inflow model (uniform, BEMT with Prandtl's losses, Pitt-Peters), alone and with the pitch
calibrated to Omega0; the Viterna post-stall polar; the documented example DC motor; ground
effect from a plane 2R below the start; and all together. Prints the Markdown table of
docs/physics.md.

    pip install . && python examples/rotor_physics_study.py     # about 4 min on 2 cores
"""

from concurrent.futures import ThreadPoolExecutor

import quadsim

# The documented example motor (docs/physics.md §3, scenarios/rotor_physics/fig13_dc_motor.toml).
MOTOR = {"type": "dc", "torque_constant": 0.02, "resistance": 0.3, "supply_voltage": 11.1,
         "current_limit": 10.0, "friction": 0.002, "esc_time_constant": 0.02}
cases = {"1 m X": "fig13_elastic_corrected", "helix": "fig17_helix", "rectangle": "fig18_rectangle"}
variants = {
  "paper (none)": {},
  "uniform inflow": {"aero.inflow": "uniform"},
  "uniform + pitch_for_omega0": {"aero.inflow": "uniform", "aero.calibrate": "pitch_for_omega0"},
  "bemt (tip + root loss)": {"aero.inflow": "bemt"},
  "bemt + pitch_for_omega0": {"aero.inflow": "bemt", "aero.calibrate": "pitch_for_omega0"},
  "pitt_peters": {"aero.inflow": "pitt_peters"},
  "pitt_peters + pitch_for_omega0": {"aero.inflow": "pitt_peters", "aero.calibrate": "pitch_for_omega0"},
  "viterna post-stall": {"aero.post_stall": "viterna"},
  "dc motor": {"vehicle.motor": MOTOR},
  "ground 2R below the start": {"aero.ground": {"height": -0.24}},
  "all (pitt_peters + calibrated + viterna + dc motor + ground)": {
    "aero.inflow": "pitt_peters", "aero.calibrate": "pitch_for_omega0", "aero.post_stall": "viterna",
    "vehicle.motor": MOTOR, "aero.ground": {"height": -0.24}},
}
jobs = []
for c, f in cases.items():
    for v, o in variants.items():
        s = quadsim.Scenario.from_file(f"scenarios/paper/{f}.toml")
        if o: s = s.replace(**o)
        jobs.append((c, v, s))
def run(j):
    c, v, s = j
    r = quadsim.simulate(s)
    return c, v, r
with ThreadPoolExecutor(2) as ex:
    res = list(ex.map(run, jobs))
print("| case | variant | hover Ω (rad/s) | RMS error x, y, z (mm) | max \\|CM\\| / CM_max | oscillation RMS CM1, CM2 (N m) | stall fraction | status |")
print("|---|---|---|---|---|---|---|---|")
for c, v, r in res:
    m = r.metrics
    om = abs(r.rotor_speed[0, 0])  # the trim the run starts from
    print(f"| {c} | {v} | {om:.1f} | {', '.join(f'{e*1000:.1f}' for e in m.rms_error)} | {max(m.max_torque)/0.11:.2f} | {m.torque_oscillation_rms[0]:.2e}, {m.torque_oscillation_rms[1]:.2e} | {m.stall_fraction:.3f} | {m.status} |")

# Does the paper's conclusion survive: the adaptive correction (Fig. 13) against the uncorrected
# elastic complete run (Fig. 11), per inflow model.
print()
print("| inflow | oscillation RMS CM1, CM2 uncorrected (N m) | corrected | change CM1, CM2 | RMS x uncorrected, corrected (mm) |")
print("|---|---|---|---|---|")
pairs = []
for name, o in [("none (paper)", {}), ("uniform", {"aero.inflow": "uniform"}),
                ("bemt", {"aero.inflow": "bemt"}), ("pitt_peters", {"aero.inflow": "pitt_peters"})]:
    runs = []
    for f in ["fig11_elastic_complete", "fig13_elastic_corrected"]:
        s = quadsim.Scenario.from_file(f"scenarios/paper/{f}.toml")
        if o: s = s.replace(**o)
        runs.append(s)
    pairs.append((name, runs))
with ThreadPoolExecutor(2) as ex:
    out = [(name, list(ex.map(quadsim.simulate, runs))) for name, runs in pairs]
for name, (u, c) in out:
    ou, oc = u.metrics.torque_oscillation_rms, c.metrics.torque_oscillation_rms
    change = ", ".join(f"{(oc[k] / ou[k] - 1) * 100:+.0f} %" for k in range(2))
    print(f"| {name} | {ou[0]:.2e}, {ou[1]:.2e} | {oc[0]:.2e}, {oc[1]:.2e} | {change} | {u.metrics.rms_error[0]*1000:.1f}, {c.metrics.rms_error[0]*1000:.1f} |")
