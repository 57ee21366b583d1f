"""The paper's Figures 8-20, three figures it lacks, and the numbers of REPRODUCTION.md, from the
scenario files in ``scenarios/paper/``:

    python -m quadsim.paper --out DIR [--jobs N] [--max-duration S]

Every scenario (and the variants below) is simulated in parallel threads (``quadsim.simulate``
releases the GIL), with a progress bar on stderr; then ``DIR`` receives:

- ``fig08.png`` ... ``fig20.png``: the paper's panels, axes and units, the model variants
  overlaid in the paper's colours (rigid simple black, rigid complete blue, elastic complete
  red, elastic corrected green; references dashed);
- ``spectrum.png``: the amplitude spectrum of rotor 1's control torque for the 1 m X case, with
  and without the adaptive correction (both readings) and the low-pass, with the rotor (1/rev)
  and blade-passing (2/rev) frequencies and the rotating flap modes marked;
- ``blade_modes.png``: the blade's first two flap mode shapes and frequencies against the
  Euler-Bernoulli cantilever, for eq. (5) and for the ``first_frequency`` spring rule;
- ``southwell.png``: the first rotating flap frequency against the rotor speed, with
  Southwell's fit;
- ``metrics.csv``: every run's metrics (one row per run);
- ``figures.json``: per figure, its panels with their line and point counts and whether every
  plotted value is finite;
- ``numbers.json``: the closed-form, blade and pitch-damping numbers REPRODUCTION.md quotes.

The variants beside the paper's files: the 1 m X case with the adaptive rule read as a
recorded rigid-simple time series (``source = "recorded"``), Figs. 11-20's scenarios with
the blades' in-plane drag force (``aero.drag_model = "in_plane"``) instead of the paper's
drag moment (7), and the helix with the counter-drag (33) instead of (34)-(35). ``--max-duration`` caps every run's duration (the test suite uses it).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any, Callable

import numpy as np

import quadsim

# The paper's scenario files: the repository's scenarios/paper/, found from the working
# directory (run from the checkout) or given with --scenarios.
DEFAULT_SCENARIOS = Path("scenarios") / "paper"

COLOURS = {"rigid_simple": "black", "rigid_complete": "blue", "elastic_complete": "red", "elastic_corrected": "green"}

# Figs. 11-14 are drawn from the torque and acceleration at the control rate, so that the
# 1/rev (67 Hz) and 2/rev (134 Hz) content of the spectrum is below the Nyquist frequency.
FULL_RATE = {"simulation.log_rate_hz": 1000.0}

RECORDED = {"controller.acceleration_feedback": {"type": "adaptive", "tolerance": 0.1, "max_weight": 1.0, "source": "recorded"}}
IN_PLANE = {"aero.drag_model": "in_plane"}

# name -> (scenario file, overrides)
RUNS: dict[str, tuple[str, dict[str, Any]]] = {
    # Fig. 9's step kick lasts a few control periods: its runs are logged at the control rate.
    **{f"fig08_{kind}_{d}m": (f"fig08_{kind}_{d}m", FULL_RATE if d in (1, 5) else {}) for kind in ("step", "smooth") for d in (1, 5, 10, 20)},
    "fig11_rigid_simple": ("fig11_rigid_simple", FULL_RATE),
    "fig11_rigid_complete": ("fig11_rigid_complete", FULL_RATE),
    "fig11_elastic_complete": ("fig11_elastic_complete", FULL_RATE),
    "fig13_elastic_corrected": ("fig13_elastic_corrected", FULL_RATE),
    "fig13_elastic_lowpass": ("fig13_elastic_lowpass", FULL_RATE),
    "fig13_elastic_recorded": ("fig13_elastic_corrected", {**FULL_RATE, **RECORDED}),
    "fig15_manoeuvre_simple": ("fig15_manoeuvre_simple", {}),
    "fig15_manoeuvre_corrected": ("fig15_manoeuvre_corrected", {}),
    "fig17_helix": ("fig17_helix", {}),
    "fig18_rectangle": ("fig18_rectangle", {}),
}
IN_PLANE_OF = [
    "fig11_rigid_simple",
    "fig11_rigid_complete",
    "fig11_elastic_complete",
    "fig13_elastic_corrected",
    "fig15_manoeuvre_simple",
    "fig15_manoeuvre_corrected",
    "fig17_helix",
    "fig18_rectangle",
]
RUNS.update({f"{n}__in_plane": (RUNS[n][0], {**RUNS[n][1], **IN_PLANE}) for n in IN_PLANE_OF})
# The helix with the counter-drag of (33) (every rotor's hover CDM_0) instead of the
# model-matched (34)-(35), whose fall with the climb's lower incidence the height loop must
# make up.
RUNS["fig17_helix__hover_counter_drag"] = ("fig17_helix", {"controller.counter_drag": "hover"})

FIGURES = [f"fig{k:02d}" for k in range(8, 21)] + ["spectrum", "blade_modes", "southwell"]


def scenario(paper: Path, name: str, max_duration: float | None) -> quadsim.Scenario:
    """The scenario of run ``name`` from the folder ``paper``, its duration capped at
    ``max_duration``."""
    file, overrides = RUNS[name]
    s = quadsim.Scenario.from_file(paper / f"{file}.toml")
    if overrides:
        s = s.replace(**overrides)
    if max_duration is not None:
        d = s.to_dict().get("simulation", {}).get("duration", 8.0)
        if d > max_duration:
            s = s.replace(**{"simulation.duration": max_duration})
    return s


class Progress:
    """A progress bar on stderr (plain lines when stderr is not a terminal)."""

    def __init__(self, total: int) -> None:
        self.total, self.done, self.started = total, 0, time.perf_counter()
        self.tty = sys.stderr.isatty()

    def tick(self, what: str) -> None:
        self.done += 1
        wall = time.perf_counter() - self.started
        if self.tty:
            filled = int(30 * self.done / self.total)
            sys.stderr.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total} runs, {wall:.0f} s  ")
            if self.done == self.total:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(f"{self.done}/{self.total} {what} ({wall:.1f} s)\n")
        sys.stderr.flush()


def simulate_all(paper: Path, names: list[str], jobs: int | None, max_duration: float | None) -> dict[str, quadsim.Result]:
    """Every run of ``names``, in ``jobs`` threads (None: every core)."""
    progress = Progress(len(names))
    out: dict[str, quadsim.Result] = {}
    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        futures = {pool.submit(quadsim.simulate, scenario(paper, n, max_duration)): n for n in names}
        for f in as_completed(futures):
            n = futures[f]
            out[n] = f.result()
            progress.tick(n)
    return out


# --- the figures ----------------------------------------------------------------------------


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# What each saved figure shows, for figures.json: per panel, its line count, points and whether
# every plotted value is finite (the test suite checks panels and data from it).
_MANIFEST: dict[str, list[dict[str, Any]]] = {}


def _panel(ax) -> dict[str, Any]:
    data = [np.asarray(v, dtype=float) for line in ax.get_lines() for v in line.get_data()]
    data += [np.asarray(line.get_data_3d()[2], dtype=float) for line in ax.get_lines() if hasattr(line, "get_data_3d")]
    points = sum(len(line.get_xdata()) for line in ax.get_lines())
    return {"title": ax.get_title(), "lines": len(ax.get_lines()), "points": points, "finite": bool(all(np.isfinite(d).all() for d in data))}


def _save(fig, path: Path) -> None:
    _MANIFEST[path.stem] = [_panel(a) for a in fig.axes]
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    _plt().close(fig)


def _cm_max(r: quadsim.Result) -> float:
    return r.scenario.to_dict().get("controller", {}).get("max_torque", 0.11)


def fig08(runs, path):
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for a, dists in zip(ax, [(1, 5), (10, 20)]):
        for d, c in zip(dists, ["C0", "C3"]):
            st, sm = runs[f"fig08_step_{d}m"], runs[f"fig08_smooth_{d}m"]
            a.plot(st.time, st.position[:, 0], c, label=f"{d} m step")
            a.plot(sm.time, sm.position[:, 0], c, linestyle="-.", label=f"{d} m smooth")
            a.plot(sm.time, sm.reference_position[:, 0], "k--", linewidth=0.7)
        a.set_xlabel("time (s)")
        a.set_ylabel("X_n position (m)")
        a.legend(fontsize=8)
    ax[0].set_title("(a) 1 and 5 m")
    ax[1].set_title("(b) 10 and 20 m")
    _save(fig, path)


def fig09(runs, path):
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for row, d in enumerate((1, 5)):
        for col, kind in enumerate(("step", "smooth")):
            r = runs[f"fig08_{kind}_{d}m"]
            a = ax[row, col]
            for i in range(r.torque.shape[1]):
                a.plot(r.time, r.torque[:, i], linewidth=0.8, label=f"CM{i + 1}")
            for s in (-1, 1):
                a.axhline(s * _cm_max(r), color="k", linestyle=":", linewidth=0.8)
            a.set_title(f"{d} m, {kind} reference (rigid simple)")
            a.set_ylabel("control moment (N m)")
            a.set_xlim(0, min(r.time[-1], 6.0))
    ax[1, 0].set_xlabel("time (s)")
    ax[1, 1].set_xlabel("time (s)")
    ax[0, 0].legend(ncol=4, fontsize=7)
    _save(fig, path)


def fig10(runs, path):
    plt = _plt()
    r = runs["fig08_smooth_5m"]
    fig, ax = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    for a, (name, label) in zip(
        ax,
        [("reference_position", "position (m)"), ("reference_velocity", "speed (m/s)"), ("reference_acceleration", "acceleration (m/s²)"), ("reference_jerk", "jerk (m/s³)")],
    ):
        a.plot(r.time, getattr(r, name)[:, 0], "k")
        a.set_ylabel(label)
    ax[0].set_title("fifth-order reference, 5 m along X_n")
    ax[-1].set_xlabel("time (s)")
    ax[-1].set_xlim(0, min(r.time[-1], 12.0))
    _save(fig, path)


def _overlay(runs, path, series: Callable[[quadsim.Result], np.ndarray], ylabel: str, members: list[tuple[str, str, str]], title: str, xlim=(0.0, 8.0)):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4))
    for name, label, colour in members:
        r = runs[name]
        ax.plot(r.time, series(r), color=COLOURS[colour], linewidth=0.7, label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_xlim(xlim[0], min(xlim[1], max(runs[m[0]].time[-1] for m in members)))
    ax.legend(fontsize=8)
    _save(fig, path)


def _pitch_acc(r):
    return r.euler_accelerations[:, 1]


def _cm1(r):
    return r.torque[:, 0]


def fig11(runs, path):
    _overlay(
        runs, path, _pitch_acc, "pitch acceleration (rad/s²)",
        [("fig11_elastic_complete", "elastic complete", "elastic_complete"), ("fig11_rigid_complete", "rigid complete", "rigid_complete"), ("fig11_rigid_simple", "rigid simple", "rigid_simple")],
        "1 m along X_n: pitch acceleration",
    )


def fig12(runs, path):
    _overlay(
        runs, path, _cm1, "control moment, rotor 1 (N m)",
        [("fig11_elastic_complete", "elastic complete", "elastic_complete"), ("fig11_rigid_simple", "rigid simple", "rigid_simple")],
        "1 m along X_n: rotor 1's control moment",
    )


def fig13(runs, path):
    _overlay(
        runs, path, _pitch_acc, "pitch acceleration (rad/s²)",
        [("fig11_elastic_complete", "elastic complete", "elastic_complete"), ("fig13_elastic_corrected", "elastic corrected", "elastic_corrected"), ("fig11_rigid_simple", "rigid simple", "rigid_simple")],
        "1 m along X_n: pitch acceleration, corrected",
    )


def fig14(runs, path):
    _overlay(
        runs, path, _cm1, "control moment, rotor 1 (N m)",
        [("fig11_elastic_complete", "elastic complete", "elastic_complete"), ("fig13_elastic_corrected", "elastic corrected", "elastic_corrected"), ("fig11_rigid_simple", "rigid simple", "rigid_simple")],
        "1 m along X_n: rotor 1's control moment, corrected",
    )


def fig15(runs, path):
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    panels = [("(a) X_n", lambda r: r.position[:, 0], lambda r: r.reference_position[:, 0], "m"),
              ("(b) Y_n", lambda r: r.position[:, 1], lambda r: r.reference_position[:, 1], "m"),
              ("(c) Z_n", lambda r: r.position[:, 2], lambda r: r.reference_position[:, 2], "m"),
              ("(d) yaw", lambda r: r.euler[:, 2], lambda r: r.reference_yaw, "rad")]
    for a, (title, f, ref, unit) in zip(ax.flat, panels):
        for name, label, colour in [("fig15_manoeuvre_simple", "rigid simple", "rigid_simple"), ("fig15_manoeuvre_corrected", "elastic corrected", "elastic_corrected")]:
            r = runs[name]
            a.plot(r.time, f(r), color=COLOURS[colour], linewidth=0.9, label=label)
        r = runs["fig15_manoeuvre_simple"]
        a.plot(r.time, ref(r), "k--", linewidth=0.7, label="reference")
        a.set_title(title)
        a.set_ylabel(unit)
    ax[1, 0].set_xlabel("time (s)")
    ax[1, 1].set_xlabel("time (s)")
    ax[0, 0].legend(fontsize=8)
    _save(fig, path)


def fig16(runs, path):
    plt = _plt()
    fig, ax = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for a, rotors, title in zip(ax, [(0, 2), (1, 3)], ["(a) rotors 1 and 3", "(b) rotors 2 and 4"]):
        for name, colour, style in [("fig15_manoeuvre_simple", "rigid_simple", "-"), ("fig15_manoeuvre_corrected", "elastic_corrected", "-")]:
            r = runs[name]
            for i, ls in zip(rotors, (style, ":")):
                a.plot(r.time, r.torque[:, i], color=COLOURS[colour], linestyle=ls, linewidth=0.7, label=f"{colour.replace('_', ' ')}, CM{i + 1}")
        a.axhline(_cm_max(r), color="k", linestyle="--", linewidth=0.8)
        a.axhline(-_cm_max(r), color="k", linestyle="--", linewidth=0.8)
        a.set_title(title)
        a.set_ylabel("control moment (N m)")
        a.legend(fontsize=7, ncol=2)
    ax[1].set_xlabel("time (s)")
    _save(fig, path)


def _three_d(runs, path, name, title):
    plt = _plt()
    r = runs[name]
    fig = plt.figure(figsize=(6.5, 6))
    a = fig.add_subplot(projection="3d")
    a.plot(*r.reference_position.T, "k--", linewidth=0.8, label="reference")
    every = max(1, len(r.time) // 150)
    a.plot(*r.position[::every].T, "r*", markersize=3, label="elastic complete (corrected)")
    a.set_xlabel("X_n (m)")
    a.set_ylabel("Y_n (m)")
    a.set_zlabel("Z_n (m)")
    a.set_title(title)
    a.legend(fontsize=8)
    _save(fig, path)


def fig17(runs, path):
    _three_d(runs, path, "fig17_helix", "helix, 3 m radius, 50 m climb")


def fig18(runs, path):
    _three_d(runs, path, "fig18_rectangle", "rectangle, 10 m side, 3 m height")


def _torques(runs, path, name, title):
    plt = _plt()
    r = runs[name]
    fig, ax = plt.subplots(figsize=(9, 4))
    for i in range(r.torque.shape[1]):
        ax.plot(r.time, r.torque[:, i], linewidth=0.6, label=f"CM{i + 1}")
    ax.axhline(_cm_max(r), color="k", linestyle="--", linewidth=0.8, label="±CM_max")
    ax.axhline(-_cm_max(r), color="k", linestyle="--", linewidth=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("control moment (N m)")
    ax.set_title(title)
    ax.legend(fontsize=8, ncol=5)
    _save(fig, path)


def fig19(runs, path):
    _torques(runs, path, "fig17_helix", "control moments, helix (Fig. 17)")


def fig20(runs, path):
    _torques(runs, path, "fig18_rectangle", "control moments, rectangle (Fig. 18)")


def torque_spectrum(r: quadsim.Result, rotor: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (N m) of a rotor's control torque after the first second
    (the start-up transient left out), Hann-windowed, mean removed."""
    t, x = r.time, r.torque[:, rotor]
    keep = t >= min(1.0, t[-1] / 2)
    x = x[keep] - x[keep].mean()
    dt = float(np.median(np.diff(t)))
    w = np.hanning(len(x))
    amp = 2.0 * np.abs(np.fft.rfft(x * w)) / w.sum()
    return np.fft.rfftfreq(len(x), dt), amp


def spectrum(runs, path, numbers):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name, label, colour in [
        ("fig11_elastic_complete", "elastic complete, measured θ̈", "red"),
        ("fig13_elastic_corrected", "adaptive, online", "green"),
        ("fig13_elastic_recorded", "adaptive, recorded", "darkorange"),
        ("fig13_elastic_lowpass", "10 Hz low-pass", "purple"),
        ("fig11_rigid_simple", "rigid simple", "black"),
    ]:
        f, a = torque_spectrum(runs[name])
        ax.semilogy(f, np.maximum(a, 1e-9), color=colour, linewidth=0.8, label=label)
    one_rev = numbers["hover_speed"] / (2 * math.pi)
    marks = [(one_rev, "1/rev"), (2 * one_rev, "2/rev")]
    marks += [(m["frequency"] / (2 * math.pi), f"flap {k + 1} (rotating)") for k, m in enumerate(numbers["rotating_modes"][:2])]
    ax.set_xlim(0, 500)
    ax.set_ylim(1e-7, 2e-2)
    for x, label in marks:
        ax.axvline(x, color="grey", linestyle="--", linewidth=0.8)
        ax.text(x, 1e-3, " " + label, rotation=90, fontsize=7, va="bottom")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|CM1| amplitude (N m)")
    ax.set_title("rotor 1's control torque, 1 m along X_n (after t = 1 s)")
    ax.legend(fontsize=7, loc="upper right")
    _save(fig, path)


def blade_modes(path, numbers):
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, a in enumerate(ax):
        b = numbers["blade"]["eq5"]
        x = np.asarray(b["beam_x"])
        w_beam = b["cantilever"]["continuous_frequencies"][k]
        a.plot(x, b["beam_shapes"][k], "k", label=f"Euler-Bernoulli, {w_beam:.0f} rad/s")
        for rule, style in [("eq5", "o-"), ("first_frequency", "s--")]:
            d = numbers["blade"][rule]
            m = d["modes"][k]
            root, tip = d["root_radius"], d["root_radius"] + d["blade_length"]
            xi = (np.asarray(m["station"]) - root) / (tip - root)
            a.plot(xi, m["deflection"], style, label=f"{rule} spring: {m['frequency']:.0f} rad/s")
        a.axhline(0, color="grey", linewidth=0.5)
        a.set_title(f"flap mode {k + 1}, not rotating")
        a.set_xlabel("span fraction from the clamp")
        a.set_ylabel("deflection (tip = 1)")
        a.legend(fontsize=8)
    _save(fig, path)


def southwell(path, numbers):
    plt = _plt()
    sw = numbers["blade"]["eq5"]["southwell"]
    om, w = np.asarray(sw["speeds"]), np.asarray(sw["first_frequency"])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(om, w, "ko", label="clamped blade model (undamped)")
    fine = np.linspace(0, om.max(), 200)
    ax.plot(fine, np.sqrt(sw["omega0"] ** 2 + sw["K"] * fine**2), "r-", label=f"ω² = ω₀² + K Ω², ω₀ = {sw['omega0']:.1f} rad/s, K = {sw['K']:.3f}")
    ax.plot(fine, fine, "k:", linewidth=0.8, label="1/rev")
    ax.plot(fine, 2 * fine, "k-.", linewidth=0.8, label="2/rev")
    ax.axvline(numbers["hover_speed"], color="grey", linestyle="--", linewidth=0.8, label="hover Ω0")
    ax.set_xlabel("rotor speed Ω (rad/s)")
    ax.set_ylabel("first flap frequency (rad/s)")
    ax.set_title("Southwell plot, eq. (5) spring")
    ax.legend(fontsize=8)
    _save(fig, path)


# --- numbers ----------------------------------------------------------------------------------


def blade_numbers(paper: Path) -> dict[str, Any]:
    """The blade analysis for eq. (5) and for the first_frequency rule, at rest, and the rotating
    modes at the hover speed."""
    base = quadsim.Scenario.from_file(paper / "fig11_elastic_complete.toml")
    v = base.to_dict()["vehicle"]
    out: dict[str, Any] = {}
    for rule in ("eq5", "first_frequency"):
        s = base.replace(**{"vehicle.flap_spring_rule": rule})
        d = quadsim.blade_analysis(s, omega=0.0)
        d["modes"] = [{k: (x.tolist() if hasattr(x, "tolist") else x) for k, x in m.items()} for m in d["modes"]]
        d["hinge_damper_eq6"] = quadsim.blade_analysis(s.replace(**{"vehicle.flap_damper_rule": "eq6"}))["hinge_damper"]
        d["root_radius"] = v["blade_root_radius"]
        d["blade_length"] = v["blade_length"]
        out[rule] = _plain(d)
    return out


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if hasattr(x, "tolist"):
        return x.tolist()
    return x


def closed_form_numbers(paper: Path) -> dict[str, Any]:
    """Ω0 and CDM_0 / CM_max of the paper's vehicle, from its trimmed hover (rigid simple)."""
    s = quadsim.Scenario.from_file(paper / "fig11_elastic_complete.toml")
    hover = quadsim.simulate(s.replace(**{"reference.path": {"type": "hold", "position": [0.0, 0.0, 0.0]}, "simulation.duration": 0.01, "aero.model": "simple", "vehicle.blade_structure": {"type": "rigid"}}))
    cm_max = s.to_dict()["controller"]["max_torque"]
    return {
        "hover_speed": float(abs(hover.rotor_speed[0, 0])),
        "cdm0": float(abs(hover.torque[0, 0])),
        "cm_max": cm_max,
        "cdm0_over_cm_max": float(abs(hover.torque[0, 0]) / cm_max),
    }


def pitch_damping(paper: Path) -> dict[str, float]:
    """The pitch-rate damping M_q = ∂q̇/∂q (1/s) of each model at hover, from its linear model:
    the part of the measured pitch acceleration that the adaptive rule (36) replaces. With
    weight w, the online reading feeds back (1 − w) M_q + w M_q(rigid simple) and the recorded
    one (1 − w) M_q, so each removes the share w (1 − M_q(rigid simple) / M_q) or w of it."""
    import tempfile

    out = {}
    with tempfile.TemporaryDirectory(prefix="quadsim-paper-") as tmp:
        for name in ("fig11_rigid_simple", "fig11_rigid_complete", "fig11_elastic_complete"):
            j, _ = quadsim.write_linear_model(Path(tmp) / name, paper / f"{name}.toml")
            d = json.loads(Path(j).read_text())
            i = d["states"].index("str.wy")
            out[name.removeprefix("fig11_")] = float(d["A"][i][i])
    return out


def write_metrics(runs: dict[str, quadsim.Result], path: Path) -> None:
    fields = ["run", "status", "final_error_x_m", "rms_error_x_m", "rms_error_y_m", "rms_error_z_m", "max_error_x_m", "max_error_y_m", "max_error_z_m", "max_torque_Nm", "torque_oscillation_rms_cm1_Nm", "torque_oscillation_rms_cm2_Nm", "max_pitch_acceleration_radps2", "max_tip_deflection_m", "max_flap_angle_rad", "stall_fraction", "settling_time_s", "wall_time_s"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for name in sorted(runs):
            m = runs[name].metrics
            w.writerow([name, m.status, m.final_error[0], *m.rms_error, *m.max_error, max(m.max_torque), m.torque_oscillation_rms[0], m.torque_oscillation_rms[1], m.max_pitch_acceleration, m.max_tip_deflection, m.max_flap_angle, m.stall_fraction, "" if m.settling_time is None else m.settling_time, runs[name].wall_time_s])


DRAWN: dict[str, Callable] = {
    "fig08": fig08, "fig09": fig09, "fig10": fig10, "fig11": fig11, "fig12": fig12, "fig13": fig13, "fig14": fig14,
    "fig15": fig15, "fig16": fig16, "fig17": fig17, "fig18": fig18, "fig19": fig19, "fig20": fig20,
}


def regenerate(
    out: str | os.PathLike[str],
    jobs: int | None = None,
    max_duration: float | None = None,
    scenarios: str | os.PathLike[str] = DEFAULT_SCENARIOS,
) -> dict[str, Path]:
    """Simulates every run of the scenario files in ``scenarios`` and writes every figure,
    ``metrics.csv`` and ``numbers.json`` into ``out``. Returns the figure paths by name."""
    paper = Path(scenarios)
    missing = [f for f, _ in RUNS.values() if not (paper / f"{f}.toml").is_file()]
    if missing:
        raise quadsim.ScenarioError(
            f"scenarios = {str(paper)!r}: {missing[0]}.toml is not there; run from the repository root or pass the folder of the paper's scenario files"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    runs = simulate_all(paper, list(RUNS), jobs, max_duration)
    numbers = closed_form_numbers(paper)
    numbers["blade"] = blade_numbers(paper)
    numbers["pitch_damping"] = pitch_damping(paper)
    numbers["rotating_modes"] = _plain(quadsim.blade_analysis(paper / "fig11_elastic_complete.toml", omega=numbers["hover_speed"])["modes"])
    paths = {}
    for name, draw in DRAWN.items():
        paths[name] = out / f"{name}.png"
        draw(runs, paths[name])
    paths["spectrum"] = out / "spectrum.png"
    spectrum(runs, paths["spectrum"], numbers)
    paths["blade_modes"] = out / "blade_modes.png"
    blade_modes(paths["blade_modes"], numbers)
    paths["southwell"] = out / "southwell.png"
    southwell(paths["southwell"], numbers)
    write_metrics(runs, out / "metrics.csv")
    (out / "figures.json").write_text(json.dumps({k: _MANIFEST[k] for k in paths}, indent=1))
    numbers["wall_time_s"] = time.perf_counter() - started
    numbers["max_duration"] = max_duration
    (out / "numbers.json").write_text(json.dumps(numbers, indent=1))
    return paths


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m quadsim.paper", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="folder for the PNGs, metrics.csv and numbers.json")
    ap.add_argument("--jobs", type=int, default=None, help="parallel runs (default: every core)")
    ap.add_argument("--max-duration", type=float, default=None, help="cap every run's duration (s), for a quick look")
    ap.add_argument("--scenarios", default=str(DEFAULT_SCENARIOS), help="folder of the paper's scenario files (default: scenarios/paper)")
    a = ap.parse_args(argv)
    started = time.perf_counter()
    try:
        paths = regenerate(a.out, a.jobs, a.max_duration, a.scenarios)
    except quadsim.QuadsimError as e:
        sys.exit(f"error: {e}")
    print(f"wrote {len(paths)} figures, metrics.csv and numbers.json to {a.out} in {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main()
