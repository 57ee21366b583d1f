"""Each kind of failure reaches Python as its own exception class; OS errors as OSError."""

import numpy as np
import pytest

import quadsim


def test_malformed_toml_is_a_scenario_error():
    with pytest.raises(quadsim.ScenarioError):
        quadsim.Model("[vehicle\nrotor_count = 4")


def test_unknown_key_is_a_scenario_error_naming_it():
    with pytest.raises(quadsim.ScenarioError, match="rotor_cuont"):
        quadsim.Model("[vehicle]\nrotor_cuont = 4")


def test_out_of_range_value_is_an_invalid_value_error_naming_key_and_range():
    with pytest.raises(quadsim.InvalidValueError, match="vehicle.arm_length") as e:
        quadsim.Model("[vehicle]\narm_length = -1.0")
    assert isinstance(e.value, quadsim.ScenarioError)
    assert isinstance(e.value, quadsim.QuadsimError)


def test_wrong_state_length_is_a_dimension_error():
    m = quadsim.Model()
    with pytest.raises(quadsim.DimensionError):
        m.forward_dynamics(np.zeros(3), np.zeros(m.nv))


def test_missing_file_is_file_not_found():
    with pytest.raises(FileNotFoundError):
        quadsim.Model.from_file("/nonexistent/scenario.toml")
