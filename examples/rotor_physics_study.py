"""What each rotor-physics option changes on the paper's experiments (docs/physics.md §4):
the 1 m X (elastic complete, corrected), the helix and the rectangle, with the paper's model,
uniform inflow, uniform inflow with the pitch calibrated to Omega0, the Viterna post-stall
polar, and all together. Prints the Markdown table of docs/physics.md.

    pip install . && python examples/rotor_physics_study.py     # about 70 s on 2 cores
"""

from concurrent.futures import ThreadPoolExecutor

import quadsim

cases = {"1 m X": "fig13_elastic_corrected", "helix": "fig17_helix", "rectangle": "fig18_rectangle"}
variants = {
  "paper (none)": {},
  "uniform inflow": {"aero.inflow": "uniform"},
  "uniform + pitch_for_omega0": {"aero.inflow": "uniform", "aero.calibrate": "pitch_for_omega0"},
  "viterna post-stall": {"aero.post_stall": "viterna"},
  "all (uniform + calibrated + viterna)": {"aero.inflow": "uniform", "aero.calibrate": "pitch_for_omega0", "aero.post_stall": "viterna"},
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
