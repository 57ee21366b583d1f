//! `quadsim.blade_analysis`: the vehicle's discretised elastic blade against the Euler-Bernoulli
//! cantilever (statics, modes and mode shapes) and its centrifugal stiffening (Southwell), from
//! the blade's own clamped multibody model (docs/physics.md §4).

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use quadsim_core::rotorcraft::blade::{
    cantilever_mode_shape, compare_with_cantilever, flap_mode_shapes, flap_modes, southwell_fit,
};
use quadsim_core::rotorcraft::materials::{BETA1_L, BETA2_L};
use quadsim_core::rotorcraft::vehicle::VehicleParams;

use crate::core_err;
use crate::scenario::scenario_arg;

/// The blade of `scenario`'s vehicle (elastic blades needed): a dict with `hinge_spring` b_n
/// (N m/rad) and `hinge_damper` c_n (N m s/rad) of its rules,
/// `cantilever` (tip_load_ratio, uniform_load_ratio, discrete and continuous frequencies
/// (rad/s), damping ratios), `modes` at hub speed `omega` (rad/s; each with frequency,
/// damping_ratio, station (m from the hub axis) and deflection (tip = 1)), `beam_shapes`
/// (the cantilever's first two shapes at 101 span fractions, `beam_x`), and `southwell`
/// (omega0, K, misfit, and the undamped first flap frequency at each of `speeds` (rad/s)).
#[pyfunction]
#[pyo3(signature = (scenario=None, omega=0.0, speeds=None))]
pub fn blade_analysis<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    omega: f64,
    speeds: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario_arg(scenario)?;
    s.vehicle.validate("vehicle").map_err(core_err)?;
    let v = &s.vehicle;
    let speeds = speeds.unwrap_or_else(|| (0..=10).map(|k| 50.0 * k as f64).collect());
    let (cmp, shapes, fit, curve) = py
        .allow_threads(|| -> quadsim_core::error::Result<_> {
            let undamped = VehicleParams {
                hinge_damping: Some(0.0),
                ..v.clone()
            };
            let curve = speeds
                .iter()
                .map(|&w| Ok(flap_modes(&undamped, w)?[0].frequency))
                .collect::<quadsim_core::error::Result<Vec<f64>>>()?;
            Ok((
                compare_with_cantilever(v)?,
                flap_mode_shapes(v, omega)?,
                southwell_fit(v, &speeds)?,
                curve,
            ))
        })
        .map_err(core_err)?;
    let d = PyDict::new(py);
    let c = PyDict::new(py);
    c.set_item("tip_load_ratio", cmp.tip_load_ratio)?;
    c.set_item("uniform_load_ratio", cmp.uniform_load_ratio)?;
    c.set_item(
        "discrete_frequencies",
        cmp.discrete_frequencies.clone().into_pyarray(py),
    )?;
    c.set_item(
        "continuous_frequencies",
        cmp.continuous_frequencies.to_vec().into_pyarray(py),
    )?;
    c.set_item(
        "damping_ratios",
        cmp.discrete_damping_ratios.clone().into_pyarray(py),
    )?;
    d.set_item("cantilever", c)?;
    d.set_item("hinge_spring", v.hinge_spring())?;
    d.set_item("hinge_damper", v.hinge_damper())?;
    let modes = PyList::empty(py);
    for m in shapes {
        let e = PyDict::new(py);
        e.set_item("frequency", m.mode.frequency)?;
        e.set_item("damping_ratio", m.mode.damping_ratio)?;
        e.set_item("station", m.station.into_pyarray(py))?;
        e.set_item("deflection", m.deflection.into_pyarray(py))?;
        modes.append(e)?;
    }
    d.set_item("omega", omega)?;
    d.set_item("modes", modes)?;
    let x: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
    let beams = PyList::empty(py);
    for b in [BETA1_L, BETA2_L] {
        beams.append(cantilever_mode_shape(b, &x).into_pyarray(py))?;
    }
    d.set_item("beam_x", x.into_pyarray(py))?;
    d.set_item("beam_shapes", beams)?;
    let sw = PyDict::new(py);
    sw.set_item("omega0", fit.0)?;
    sw.set_item("K", fit.1)?;
    sw.set_item("misfit", fit.2)?;
    sw.set_item("speeds", speeds.into_pyarray(py))?;
    sw.set_item("first_frequency", curve.into_pyarray(py))?;
    d.set_item("southwell", sw)?;
    Ok(d)
}
