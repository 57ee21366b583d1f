//! Writing a [`LinearModel`] as JSON and as a MATLAB .mat file.

use nalgebra::DMatrix;
use quadsim_core::analysis::linearize::LinearModel;

use crate::mat5::{mat_file, MatValue};

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

/// The linear model as pretty JSON: matrices by rows, signal names, operating point.
pub fn linear_json(lin: &LinearModel, operating_point: &str) -> String {
    let value = serde_json::json!({
        "format": "quadsim-linear-model",
        "version": 1,
        "operating_point": operating_point,
        "method": "central differences, h = 1e-6; error_estimate is Richardson's |J_h - J_2h|/3 relative to the largest entry",
        "error_estimate": lin.error_estimate,
        "states": lin.state_names,
        "inputs": lin.input_names,
        "outputs": lin.output_names,
        "A": rows(&lin.a),
        "B": rows(&lin.b),
        "C": rows(&lin.c),
        "D": rows(&lin.d),
        "q0": lin.q0.as_slice(),
        "v0": lin.v0.as_slice(),
        "u0": lin.u0,
        "f0": lin.f0.as_slice(),
    });
    serde_json::to_string_pretty(&value).expect("linear models serialise") + "\n"
}

/// The linear model as MAT-file bytes with variables A, B, C, D, states, inputs, outputs, q0,
/// v0, u0, f0 and error_estimate.
pub fn linear_mat(lin: &LinearModel) -> Vec<u8> {
    let col = |v: &[f64]| DMatrix::from_column_slice(v.len(), 1, v);
    let (q0, v0, u0, f0) = (
        col(lin.q0.as_slice()),
        col(lin.v0.as_slice()),
        col(&lin.u0),
        col(lin.f0.as_slice()),
    );
    let err = DMatrix::from_element(1, 1, lin.error_estimate);
    mat_file(&[
        ("A", MatValue::Matrix(&lin.a)),
        ("B", MatValue::Matrix(&lin.b)),
        ("C", MatValue::Matrix(&lin.c)),
        ("D", MatValue::Matrix(&lin.d)),
        ("states", MatValue::Strings(&lin.state_names)),
        ("inputs", MatValue::Strings(&lin.input_names)),
        ("outputs", MatValue::Strings(&lin.output_names)),
        ("q0", MatValue::Matrix(&q0)),
        ("v0", MatValue::Matrix(&v0)),
        ("u0", MatValue::Matrix(&u0)),
        ("f0", MatValue::Matrix(&f0)),
        ("error_estimate", MatValue::Matrix(&err)),
    ])
}
