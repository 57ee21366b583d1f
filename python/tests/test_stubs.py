"""The shipped type stubs match the compiled module (mypy's stubtest, as pydantic-core does)."""

import subprocess
import sys


def test_stubs_match_the_compiled_module():
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "quadsim._core"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
