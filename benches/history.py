"""quadsim against an earlier quadsim, on this machine, in one invocation.

    python3 benches/history.py                  # against f145881, the code issue 9 measured
    python3 benches/history.py --commit REV --rounds 7 --sweep

Why: this project's development machine is shared, and its speed moves by 2-3x between
days (the same binary's run took 1.97 s on the day issue 9 was filed and 6.0-6.8 s a week
later). A real-time factor measured one day cannot be set against a goal written another day;
a speed-up measured in one invocation, both binaries alternating, can. Issue 9's goals were
written as real-time factors on the day of f145881: elastic complete 4x -> 50x (a speed-up of
12.5), rigid simple 17x -> 300x (17.6), the default sweep 81 s -> 10 s (8.1).

The earlier commit is checked out with `git worktree` under target/history/ and built there
(`cargo build --release -p quadsim-cli`, kept for the next invocation). Each binary runs each
case at its own default integrator and step, as a user would have run it on that day: the
paper's 1 m X case for 8 s with elastic blades and the complete model, and for 20 s with rigid
blades and the simple model, without logs (only the metrics file, whose `wall_time_s` is the
run's own time without process start-up). With `--sweep`, the built-in default sweep on 2
threads once each (the earlier one can take minutes), and its results compared: the best run,
the material order at every gain set, the largest relative difference of its metrics.

Standard library only: it needs git, cargo and this checkout.
"""

import argparse
import csv
import json
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# The cases (scenario TOML: every key the earlier code also knows) and issue 9's goal for each,
# as the speed-up its figures imply.
CASES = {
    "elastic complete, 1 m X, 8 s": (
        """[aero]
model = "elastic_complete"
[simulation]
duration = 8.0
log_rate_hz = 1.0
[output]
mcap = false
csv = false
""",
        50.0 / 4.0,
    ),
    "rigid simple, 1 m X, 20 s": (
        """[vehicle]
blade_structure = { type = "rigid" }
[aero]
model = "simple"
[simulation]
duration = 20.0
log_rate_hz = 1.0
[output]
mcap = false
csv = false
""",
        300.0 / 17.0,
    ),
}
SWEEP_GOAL = 81.0 / 10.0


def build(tree: Path) -> Path:
    """Builds the CLI of the checkout at `tree` in release mode; returns its binary."""
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "quadsim-cli"], cwd=tree, check=True
    )
    return tree / "target" / "release" / "quadsim"


def earlier_tree(commit: str) -> Path:
    """A worktree of `commit` under target/history/ (made once, then reused)."""
    rev = subprocess.run(
        ["git", "rev-parse", "--short", commit], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout.strip()
    tree = ROOT / "target" / "history" / rev
    if not tree.exists():
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(tree), rev],
            cwd=ROOT, check=True, capture_output=True,
        )
    return tree


def run_time(binary: Path, scenario: Path, out: Path) -> float:
    """The wall time (s) of one `quadsim run` of `scenario`, as its metrics file gives it."""
    subprocess.run([str(binary), "run", str(scenario), "-o", str(out)], check=True, capture_output=True)
    return json.loads((out / "run.metrics.json").read_text())["wall_time_s"]


def sweep(binary: Path, out: Path) -> tuple[float, dict]:
    """The elapsed time (s) of the built-in default sweep on 2 threads, and its rows by
    (gains, material): (rms_norm_m, torque_osc_max_Nm)."""
    t0 = time.perf_counter()
    subprocess.run([str(binary), "sweep", "--jobs", "2", "-o", str(out)], check=True, capture_output=True)
    elapsed = time.perf_counter() - t0
    rows = {}
    with open(out / "summary.csv") as f:
        for r in csv.DictReader(f):
            key = tuple(r[f"controller.gains.k{i}_theta"] for i in (1, 2, 3)) + (r["vehicle.material"],)
            rows[key] = (float(r["rms_norm_m"]), float(r["torque_osc_max_Nm"]))
    return elapsed, rows


def compare_sweeps(old: dict, new: dict) -> list[str]:
    """The best run, the material order per gain set and the largest metric differences."""
    if old.keys() != new.keys():
        return ["the two sweeps ran different runs"]

    def ranking(rows):
        return sorted(rows, key=lambda k: rows[k][0])

    def materials(rows, gains):
        return [k[3] for k in ranking(rows) if k[:3] == gains]

    def largest_difference(i):
        return max(abs(old[k][i] - new[k][i]) / abs(old[k][i]) for k in old)

    gain_sets = sorted({k[:3] for k in old})
    same = sum(materials(old, g) == materials(new, g) for g in gain_sets)
    return [
        f"best run: earlier {ranking(old)[0]}, now {ranking(new)[0]}",
        f"material order by rms_norm_m the same at {same} of {len(gain_sets)} gain sets; "
        f"the whole ranking the same: {ranking(old) == ranking(new)}",
        f"largest relative difference: rms_norm_m {largest_difference(0):.2e}, "
        f"torque_osc_max_Nm {largest_difference(1):.2e}",
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", default="f145881", help="the earlier commit (default: issue 9's)")
    ap.add_argument("--rounds", type=int, default=5, help="alternating rounds per case")
    ap.add_argument("--sweep", action="store_true", help="also the default sweep, once each")
    args = ap.parse_args()
    binaries = {"earlier": build(earlier_tree(args.commit)), "now": build(ROOT)}
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout.strip()
    print(f"{time.strftime('%Y-%m-%d')}: {args.commit} against {head}, fastest of "
          f"{args.rounds} alternating rounds, each binary at its own default integrator and step")
    print("| case | earlier | now | speed-up | issue 9's goal |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for label, (toml, goal) in CASES.items():
            scenario = tmp / "case.toml"
            scenario.write_text(toml)
            times = {name: [] for name in binaries}
            for _ in range(args.rounds):
                for name, binary in binaries.items():
                    times[name].append(run_time(binary, scenario, tmp / name))
            old, new = min(times["earlier"]), min(times["now"])
            medians = statistics.median(times["earlier"]) / statistics.median(times["now"])
            print(f"| {label} | {old:.3f} s | {new:.3f} s | {old / new:.1f} (medians {medians:.1f}) "
                  f"| {goal:.1f} |")
        if args.sweep:
            (t_old, rows_old), (t_new, rows_new) = (
                sweep(binaries[name], tmp / f"sweep_{name}") for name in ("earlier", "now")
            )
            print(f"| default sweep, 108 runs, 2 threads | {t_old:.1f} s | {t_new:.2f} s "
                  f"| {t_old / t_new:.1f} | {SWEEP_GOAL:.1f} |")
            for line in compare_sweeps(rows_old, rows_new):
                print(f"- {line}")


if __name__ == "__main__":
    main()
