"""Loading and plotting `quadsim run` results (pure Python; matplotlib is optional).

``load_csv`` reads a run's CSV into NumPy arrays keyed by column name (units in the names:
``x_m``, ``cm1_Nm``, ...). ``plot_run`` draws the paper's figure types for one run: position
against the reference per axis, the four control torques against ±CM_max, and the pitch
acceleration, and saves them to an image.
"""

from __future__ import annotations

import csv
import os
from typing import Dict

import numpy as np


def load_csv(path: str | os.PathLike[str]) -> Dict[str, np.ndarray]:
    """Columns of a run's CSV as float arrays."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = np.array([[float(x) for x in row] for row in reader], dtype=float)
    if rows.size == 0:
        return {name: np.empty(0) for name in header}
    return {name: rows[:, i] for i, name in enumerate(header)}


def plot_run(csv_path: str | os.PathLike[str], out: str | os.PathLike[str], max_torque: float = 0.11) -> None:
    """Saves a 3-panel figure (tracking, torques, pitch acceleration) of one run to ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = load_csv(csv_path)
    t = d["t_s"]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for axis, colour in zip("xyz", ["C0", "C1", "C2"]):
        ax[0].plot(t, d[f"{axis}_m"], colour, label=f"{axis}")
        ax[0].plot(t, d[f"ref_{axis}_m"], colour + "--", linewidth=0.8, label=f"{axis} reference")
    ax[0].set_ylabel("position (m)")
    ax[0].legend(ncol=3, fontsize=8)
    for i in range(1, 5):
        ax[1].plot(t, d[f"cm{i}_Nm"], linewidth=0.8, label=f"CM{i}")
    for s in (-1, 1):
        ax[1].axhline(s * max_torque, color="k", linestyle=":", linewidth=0.8)
    ax[1].set_ylabel("motor torque (N m)")
    ax[1].legend(ncol=4, fontsize=8)
    ax[2].plot(t, d["pitch_acc_radps2"], linewidth=0.8)
    ax[2].set_ylabel("pitch acceleration (rad/s²)")
    ax[2].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
