//! A minimal MATLAB Level 5 MAT-file writer (MathWorks, "MAT-File Format", R2024a, ch. 1):
//! real double matrices and cell arrays of strings, uncompressed, little-endian. Enough for
//! `load('linear.mat')` in MATLAB or Octave and `scipy.io.loadmat`.

use nalgebra::DMatrix;

/// A variable to write.
pub enum MatValue<'a> {
    /// A real double matrix.
    Matrix(&'a DMatrix<f64>),
    /// A column cell array of character rows.
    Strings(&'a [String]),
}

const MI_INT8: u32 = 1;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MX_CELL: u32 = 1;
const MX_CHAR: u32 = 4;
const MX_DOUBLE: u32 = 6;

fn element(out: &mut Vec<u8>, ty: u32, data: &[u8]) {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    while !out.len().is_multiple_of(8) {
        out.push(0);
    }
}

fn matrix_element(
    class: u32,
    dims: [usize; 2],
    name: &str,
    body: impl FnOnce(&mut Vec<u8>),
) -> Vec<u8> {
    let mut inner = Vec::new();
    let flags = [class.to_le_bytes(), 0u32.to_le_bytes()].concat();
    element(&mut inner, MI_UINT32, &flags);
    let d: Vec<u8> = dims
        .iter()
        .flat_map(|&x| (x as i32).to_le_bytes())
        .collect();
    element(&mut inner, MI_INT32, &d);
    element(&mut inner, MI_INT8, name.as_bytes());
    body(&mut inner);
    let mut out = Vec::with_capacity(inner.len() + 8);
    element(&mut out, MI_MATRIX, &inner);
    out
}

fn value_element(name: &str, value: &MatValue) -> Vec<u8> {
    match value {
        MatValue::Matrix(m) => matrix_element(MX_DOUBLE, [m.nrows(), m.ncols()], name, |b| {
            // nalgebra stores column-major, as MATLAB does.
            let data: Vec<u8> = m.as_slice().iter().flat_map(|x| x.to_le_bytes()).collect();
            element(b, MI_DOUBLE, &data);
        }),
        MatValue::Strings(list) => matrix_element(MX_CELL, [list.len(), 1], name, |b| {
            for s in list.iter() {
                let units: Vec<u16> = s.encode_utf16().collect();
                let dims = if units.is_empty() {
                    [0, 0]
                } else {
                    [1, units.len()]
                };
                b.extend(matrix_element(MX_CHAR, dims, "", |c| {
                    let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
                    element(c, MI_UINT16, &data);
                }));
            }
        }),
    }
}

/// The bytes of a MAT-file holding `vars`.
pub fn mat_file(vars: &[(&str, MatValue)]) -> Vec<u8> {
    let mut header = format!(
        "MATLAB 5.0 MAT-file, written by quadsim {}",
        env!("CARGO_PKG_VERSION")
    )
    .into_bytes();
    header.resize(116, b' ');
    header.extend_from_slice(&[0u8; 8]);
    header.extend_from_slice(&0x0100u16.to_le_bytes());
    header.extend_from_slice(b"IM");
    for (name, value) in vars {
        header.extend(value_element(name, value));
    }
    header
}
