"""The pure-Python helpers: a run's CSV loads into arrays and plots to an image."""

import numpy as np

import quadsim

SHORT = "[simulation]\nduration = 1.0\n[aero]\nmodel = \"simple\"\n[vehicle]\nblade_structure = { type = \"rigid\" }\n"


def test_csv_loads_and_plots(tmp_path):
    quadsim.run(tmp_path, SHORT)
    d = quadsim.load_csv(tmp_path / "run.csv")
    assert d["t_s"][0] == 0.0 and d["t_s"][-1] == 1.0
    assert np.all(np.abs(d["cm1_Nm"]) < 0.11)
    # Hovering at the trim: the rotor speeds are the hover speed with the spin signs.
    assert abs(d["omega1_radps"][0] - 420.02) < 0.01 and abs(d["omega2_radps"][0] + 420.02) < 0.01
    out = tmp_path / "run.png"
    quadsim.plot_run(tmp_path / "run.csv", out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
