"""quadsim against its peers on this machine, in one invocation, through the Python APIs.

    .venv/bin/pip install -r benches/peers/requirements.txt .
    .venv/bin/python benches/peers/run.py

Forward dynamics of the paper's 26-DOF elastic tree (and the 10-DOF rigid one): quadsim's
`Model.forward_dynamics` against Pinocchio's `aba` on the same tree, loaded from quadsim's URDF
export with a free-flyer root, at the same random state. Both are called from Python, so both
times include their binding's call overhead (both keep their scratch between calls: Pinocchio's
`Data`, and the one a `quadsim.Model` holds). Prints the median per call and the ratio quadsim / Pinocchio.
"""

import platform
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import quadsim

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python" / "tests"))
from test_pinocchio import to_pin  # noqa: E402  (the state mapping the cross-check test uses)


def median_call_time(f, n=2000, repeats=7):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - t0) / n)
    return float(np.median(times))


def compare(label, toml):
    m = quadsim.Model(toml)
    pm = pin.buildModelFromXML(m.urdf(), pin.JointModelFreeFlyer())
    pd = pm.createData()
    rng = np.random.default_rng(1)
    q = m.neutral_configuration()
    v = rng.uniform(-1, 1, m.nv)
    tau = rng.uniform(-0.01, 0.01, m.nv)
    pq, pv, ptau, _ = to_pin(m, pm, q, v, tau)
    # Pinocchio's aba takes the joint springs as forces; quadsim adds them itself. At the
    # neutral configuration with zero flap rate only the dampers act: include them in tau.
    qdd, tau_total = m.forward_dynamics(q, v, tau)
    _, _, ptau, vmap = to_pin(m, pm, q, v, tau_total)
    # The same computation on both sides: the accelerations agree to rounding.
    pqdd = pin.aba(pm, pd, pq, pv, ptau)
    assert np.allclose(pqdd[vmap], qdd, rtol=1e-8, atol=1e-8), label
    tq = median_call_time(lambda: m.forward_dynamics(q, v, tau))
    tp = median_call_time(lambda: pin.aba(pm, pd, pq, pv, ptau))
    print(f"| forward dynamics, {label} ({m.nv} DOF) | {tq * 1e6:.2f} µs | {tp * 1e6:.2f} µs | {tq / tp:.2f} |")


print(f"{time.strftime('%Y-%m-%d')}, {platform.machine()}, {platform.python_implementation()} "
      f"{platform.python_version()}, quadsim {quadsim.__version__}, Pinocchio {pin.__version__}")
print("| what | quadsim | Pinocchio | ratio |")
print("|---|---|---|---|")
compare("elastic", None)
compare("rigid", '[vehicle]\nblade_structure = { type = "rigid" }\n')
