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


def test_any_array_numpy_converts_is_accepted():
    m = quadsim.Model()
    q = m.neutral_configuration()
    reference, _ = m.forward_dynamics(q, np.zeros(m.nv))
    for q_in, v_in in [
        (list(q), [0] * m.nv),  # plain lists, ints
        (q.astype(np.float32), np.zeros(m.nv, dtype=np.int64)),
        (np.repeat(q, 2)[::2], np.zeros(m.nv)),  # a strided view
    ]:
        qdd, _ = m.forward_dynamics(q_in, v_in)
        np.testing.assert_allclose(qdd, reference, rtol=1e-6, atol=1e-6)
    assert m.mass_matrix(list(q)).shape == (m.nv, m.nv)


def test_wrong_shapes_and_types_name_the_argument_shape_and_dtype():
    m = quadsim.Model()
    q = m.neutral_configuration()
    with pytest.raises(quadsim.DimensionError, match=rf"v must be a 1-D array of {m.nv} float64.*got shape \(2, {m.nv}\)"):
        m.forward_dynamics(q, np.zeros((2, m.nv)))
    with pytest.raises(TypeError, match="q must be a 1-D array"):
        m.forward_dynamics(["a"] * m.nq, np.zeros(m.nv))


@pytest.mark.parametrize("name", ["q", "v", "tau", "inputs"])
def test_nan_or_inf_is_refused_by_name(name):
    m = quadsim.Model()
    args = {
        "q": m.neutral_configuration(),
        "v": np.zeros(m.nv),
        "tau": np.zeros(m.nv),
        "inputs": np.zeros(len(m.inputs)),
    }
    args[name] = args[name].copy()
    args[name][-1] = np.inf if name == "v" else np.nan
    with pytest.raises(quadsim.InvalidValueError, match=rf"{name}\[\d+\] = (NaN|inf) is not allowed"):
        m.forward_dynamics(**args)


def test_values_that_used_to_panic_are_catchable_errors():
    for text in ("[aero]\nair_density = 0.0", "[vehicle]\ngravity = 0.0"):
        with pytest.raises(quadsim.InvalidValueError):
            quadsim.run("/tmp/quadsim-never-written", text)
