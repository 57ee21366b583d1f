"""Plots docs/accuracy.csv (written by `cargo run --release --example accuracy_study -- docs/accuracy.csv`)
as docs/accuracy.png: each error against the step, per case and integrator, with the bounds
that decide the default step.

    .venv/bin/python scripts/plot_accuracy.py docs/accuracy.csv docs/accuracy.png
"""

import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src, out = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(src)))
panels = [
    ("max_position_error_m", "max position error (m)", 1e-3),
    ("max_flap_error_rad", "max flap-angle error (rad)", 1e-3),
    ("oscillation_rel_error", "torque-oscillation metric, relative error", 0.02),
]
cases = list(dict.fromkeys(r["case"] for r in rows))
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
markers = {"ROS2": "o-", "RK4": "s--", "DOPRI5 rtol 1e-6": "^"}
for ax, (key, label, bound) in zip(axes, panels):
    for ci, case in enumerate(cases):
        series = defaultdict(list)
        for r in rows:
            if r["case"] == case and float(r[key]) > 0:
                series[r["integrator"]].append((float(r["dt_s"]), float(r[key])))
        for name, pts in series.items():
            pts.sort()
            ax.loglog(*zip(*pts), markers.get(name, "x"), color=f"C{ci}",
                      label=f"{name}, {case}", alpha=0.85)
    ax.axhline(bound, color="k", lw=0.8, ls=":")
    ax.axvline(1e-3, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("dt (s)")
    ax.set_ylabel(label)
    ax.grid(True, which="both", alpha=0.3)
axes[0].legend(fontsize=6, loc="lower right")
fig.suptitle("quadsim: integrator error against an RK4 dt = 1e-5 s reference "
             "(dotted: the bound; dashed: the default step, ROS2 at 1e-3 s)")
fig.tight_layout()
fig.savefig(out, dpi=110)
