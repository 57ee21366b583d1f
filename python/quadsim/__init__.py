"""quadsim: an elastic-bladed quadrotor simulator with a Rust core.

The compiled module ``quadsim._core`` holds the physics; this package re-exports it.
"""

from quadsim.plots import load_csv, plot_run
from quadsim.results import Metrics, Result, simulate
from quadsim.sweeps import SweepRow, sweep
from quadsim._core import (
    BatchSimulator,
    DimensionError,
    InvalidValueError,
    LogError,
    Model,
    ModelError,
    Pva,
    QuadsimError,
    Scenario,
    ScenarioError,
    Simulator,
    NUMERICS_VERSION,
    __version__,
    blade_analysis,
    run,
    sweep_file,
    write_linear_model,
)

__all__ = ["BatchSimulator", "DimensionError", "InvalidValueError", "LogError", "Model", "ModelError", "Pva", "QuadsimError", "Scenario", "ScenarioError", "Simulator", "NUMERICS_VERSION", "__version__", "blade_analysis", "run", "simulate", "Result", "Metrics", "sweep", "sweep_file", "SweepRow", "write_linear_model", "load_csv", "plot_run"]
