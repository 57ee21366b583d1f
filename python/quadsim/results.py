"""Typed results of ``quadsim.simulate``: the arrays as attributes, the metrics as a dataclass,
pandas and the CLI's files on request."""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadsim import _core


@dataclass(frozen=True)
class Metrics:
    """A run's metrics (SI units; per-rotor lists in rotor order), as ``quadsim run`` writes
    them to ``NAME.metrics.json``."""

    status: str
    """"completed", or "diverged"."""
    diverged_at: float | None
    """Time of the divergence (s), None if completed."""
    reason: str
    """Why it diverged ("" if completed)."""
    simulated_time: float
    rms_error: list[float]
    max_error: list[float]
    final_error: list[float]
    rms_yaw_error: float
    settling_time: float | None
    max_torque: list[float]
    saturation_time: list[float]
    torque_oscillation_rms: list[float]
    oscillation_cutoff_hz: float
    max_tip_deflection: float
    max_flap_angle: float
    stall_fraction: float
    max_pitch_acceleration: float
    steps: int
    evaluations: int
    motor: dict[str, list[float]] | None = None
    """With DC motors: max_current (A), current_limit_time and voltage_limit_time (s) per
    rotor; None with ideal motors."""

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "Metrics":
        status = d["status"]
        fields = {k: v for k, v in d.items() if k != "status"}
        return Metrics(
            status=status.get("status", "completed"),
            diverged_at=status.get("time"),
            reason=status.get("reason", ""),
            **fields,
        )


class Result:
    """What ``quadsim.simulate`` returns: ``time``, ``position``, ... as NumPy arrays at the log
    rate (``arrays`` holds them all, with the names and shapes of the docs), ``metrics`` (a
    ``Metrics``), ``wall_time_s``, ``dt_s`` and ``step`` (the integrator's step and how it was
    chosen), ``files`` (written with ``out=``), and the ``scenario``."""

    def __init__(self, raw: dict[str, Any], scenario: "_core.Scenario") -> None:
        self.arrays: dict[str, np.ndarray] = raw["arrays"]
        self.metrics_dict: dict[str, Any] = raw["metrics"]
        self.metrics = Metrics.from_dict(raw["metrics"])
        self.wall_time_s: float = raw["wall_time_s"]
        # The integrator's step (s) and how it was chosen (simulation.dt, or the stable one
        # taken when it is unset).
        self.dt_s: float = raw["dt_s"]
        self.step: str = raw["step"]
        self.files: list[str] = raw["files"]
        self.scenario = scenario

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"Result has no array or attribute {name!r}; arrays: {sorted(arrays)}")

    def __repr__(self) -> str:
        return f"<quadsim.Result: {len(self.arrays['time'])} samples, {self.metrics.status}, {self.metrics.simulated_time} s>"

    def to_pandas(self):
        """The arrays as a DataFrame indexed by time: one column per scalar series, and
        ``name_0``, ``name_1``, ... for the columns of an (N, k) array (needs pandas)."""
        import pandas as pd

        cols: dict[str, np.ndarray] = {}
        for name, a in self.arrays.items():
            if name == "time":
                continue
            if a.ndim == 1:
                cols[name] = a
            else:
                for j in range(a.shape[1]):
                    cols[f"{name}_{j}"] = a[:, j]
        return pd.DataFrame(cols, index=pd.Index(self.arrays["time"], name="time_s"))

    def _write(self, suffix: str, path: str | os.PathLike[str]) -> Path:
        # The run is deterministic: simulating the same scenario again gives the same file.
        with tempfile.TemporaryDirectory(prefix="quadsim-") as tmp:
            raw = _core.simulate(self.scenario, tmp)
            src = next(Path(f) for f in raw["files"] if f.endswith(suffix))
            dst = Path(path)
            shutil.move(str(src), dst)
        return dst

    def write_mcap(self, path: str | os.PathLike[str]) -> Path:
        """Writes the run's MCAP log to ``path``, the same file ``quadsim run`` writes (the run is
        simulated again: deterministic, so bit-identical)."""
        return self._write(".mcap", path)

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Writes the run's CSV to ``path``, as ``write_mcap``."""
        return self._write(".csv", path)


def simulate(scenario: Any = None, out: str | os.PathLike[str] | None = None) -> Result:
    """Runs a scenario (a ``Scenario``, dict, path, TOML text, or None for the default) and
    returns a ``Result``; with ``out``, also writes NAME.mcap, NAME.csv and NAME.metrics.json
    there, the files of ``quadsim run``. The GIL is released while it runs."""
    s = _core.Scenario.coerce(scenario)
    return Result(_core.simulate(s, out), s)
