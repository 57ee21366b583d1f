"""The linear model's MATLAB file, read back by SciPy, against its JSON twin."""

import json

import numpy as np
import pytest
import scipy.io

import quadsim


@pytest.mark.parametrize("at", ["hover", "rest"])
def test_mat_file_loads_in_scipy_and_matches_the_json(tmp_path, at):
    json_path, mat_path = quadsim.write_linear_model(tmp_path / "linear", at=at)
    with open(json_path) as f:
        j = json.load(f)
    m = scipy.io.loadmat(mat_path)
    for name in ["A", "B", "C", "D"]:
        np.testing.assert_array_equal(m[name], np.array(j[name]))
    assert m["A"].shape == (52, 52) and m["B"].shape == (52, 4)
    states = [str(s[0]) for s in m["states"].ravel()]
    assert states == j["states"]
    assert states[0] == "str.rot_x" and "blade11_flap2.angle" in states
    assert [str(s[0]) for s in m["inputs"].ravel()] == ["motor1", "motor2", "motor3", "motor4"]
    assert float(m["error_estimate"][0, 0]) == j["error_estimate"] < 1e-5


def test_bad_operating_point_is_rejected(tmp_path):
    with pytest.raises(quadsim.ScenarioError, match="'cruise' is not an operating point; use 'hover' or 'rest'"):
        quadsim.write_linear_model(tmp_path / "x", at="cruise")
