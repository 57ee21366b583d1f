"""What the Python layer costs, in one invocation (the machine is shared, so only ratios
measured together mean anything):

1. ``quadsim.simulate(s, out=DIR)`` against ``quadsim run`` of the same scenario (the CLI's
   wall time as the process reports it in its metrics, so process start-up is not counted);
2. ``quadsim.simulate(s)`` (arrays only) against the same run writing the CLI's files;
3. ``Simulator.step()`` per call against the Rust step, from the same run stepped by
   ``simulate`` (its wall time over its control periods).

    cargo build --release -p quadsim-cli && pip install .
    python benches/python/api_overhead.py [--repeat 5]
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import quadsim

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "quadsim"


def cli_wall(scenario: pathlib.Path, out: pathlib.Path) -> float:
    subprocess.run([str(CLI), "run", str(scenario), "--out", str(out)], check=True, capture_output=True)
    return json.loads(next(out.glob("*.metrics.json")).read_text())["wall_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "paper" / "fig13_elastic_corrected.toml"))
    a = ap.parse_args()
    path = pathlib.Path(a.scenario)
    s = quadsim.Scenario.from_file(path)
    cli, files, arrays, step = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.repeat):
            cli.append(cli_wall(path, pathlib.Path(tmp) / f"cli{k}"))
            files.append(quadsim.simulate(s, out=pathlib.Path(tmp) / f"py{k}").wall_time_s)
            started = time.perf_counter()
            r = quadsim.simulate(s)
            arrays.append(time.perf_counter() - started)
            sim = quadsim.Simulator(s)
            n = 0
            started = time.perf_counter()
            while sim.step():
                n += 1
            step.append((time.perf_counter() - started) / n - r.wall_time_s / n)
    med = statistics.median
    print(f"{path.name}, {a.repeat} repeats, medians")
    print(f"  quadsim run (CLI)           : {med(cli):.3f} s")
    print(f"  simulate(out=...)           : {med(files):.3f} s   ratio to CLI {med(files) / med(cli):.3f}")
    print(f"  simulate() arrays only      : {med(arrays):.3f} s   ratio to CLI {med(arrays) / med(cli):.3f}")
    print(f"  Simulator.step over Rust    : {med(step) * 1e6:+.2f} us per call (spread {min(step) * 1e6:+.2f} .. {max(step) * 1e6:+.2f})")


if __name__ == "__main__":
    main()
