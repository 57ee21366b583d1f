//! The one table of a run's summary metrics: name (with its unit), unit, meaning, and how it is
//! read from [`Metrics`]. The sweep's CSV header, the Python result and the README's metric list
//! are all made from it. Lower is better for every one, so any of them can rank a sweep.
//!
//! The per-rotor torque-oscillation columns follow the vehicle's rotor count
//! (`torque_osc_1_Nm` … `torque_osc_N_Nm`), so a hexacopter's rotors 5 and 6 are not dropped.

use quadsim_core::scenario::Metrics;

/// One summary metric.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricColumn {
    /// Column name, ending in its unit (`rms_x_m`).
    pub name: String,
    /// SI unit ("" for a ratio).
    pub unit: &'static str,
    /// What it measures.
    pub meaning: String,
}

/// A scalar metric of the table.
struct Scalar {
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    value: fn(&Metrics) -> f64,
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().cloned().fold(0.0, f64::max)
}

/// The metrics before the per-rotor columns.
const BEFORE_ROTORS: [Scalar; 11] = [
    Scalar {
        name: "rms_x_m",
        unit: "m",
        meaning: "RMS tracking error along x",
        value: |m| m.rms_error[0],
    },
    Scalar {
        name: "rms_y_m",
        unit: "m",
        meaning: "RMS tracking error along y",
        value: |m| m.rms_error[1],
    },
    Scalar {
        name: "rms_z_m",
        unit: "m",
        meaning: "RMS tracking error along z",
        value: |m| m.rms_error[2],
    },
    Scalar {
        name: "rms_norm_m",
        unit: "m",
        meaning: "norm of the three RMS errors",
        value: |m| norm(m.rms_error),
    },
    Scalar {
        name: "max_x_m",
        unit: "m",
        meaning: "largest absolute error along x",
        value: |m| m.max_error[0],
    },
    Scalar {
        name: "max_y_m",
        unit: "m",
        meaning: "largest absolute error along y",
        value: |m| m.max_error[1],
    },
    Scalar {
        name: "max_z_m",
        unit: "m",
        meaning: "largest absolute error along z",
        value: |m| m.max_error[2],
    },
    Scalar {
        name: "final_norm_m",
        unit: "m",
        meaning: "position error norm at the end",
        value: |m| norm(m.final_error),
    },
    Scalar {
        name: "settling_time_s",
        unit: "s",
        meaning: "time after which the error stays in the settling band (inf if never)",
        value: |m| m.settling_time.unwrap_or(f64::INFINITY),
    },
    Scalar {
        name: "max_torque_Nm",
        unit: "N m",
        meaning: "largest absolute rotor torque over rotors and time",
        value: |m| max_of(&m.max_torque),
    },
    Scalar {
        name: "saturation_time_s",
        unit: "s",
        meaning: "time at ±CM_max, summed over rotors",
        value: |m| m.saturation_time.iter().sum(),
    },
];

/// The metrics after the per-rotor columns.
const AFTER_ROTORS: [Scalar; 5] = [
    Scalar {
        name: "torque_osc_max_Nm",
        unit: "N m",
        meaning: "largest per-rotor torque oscillation",
        value: |m| max_of(&m.torque_oscillation_rms),
    },
    Scalar {
        name: "max_tip_deflection_m",
        unit: "m",
        meaning: "largest blade tip deflection from the rotor plane",
        value: |m| m.max_tip_deflection,
    },
    Scalar {
        name: "max_flap_angle_rad",
        unit: "rad",
        meaning: "largest absolute flap angle",
        value: |m| m.max_flap_angle,
    },
    Scalar {
        name: "stall_fraction",
        unit: "",
        meaning: "fraction of blade section evaluations beyond stall",
        value: |m| m.stall_fraction,
    },
    Scalar {
        name: "simulated_time_s",
        unit: "s",
        meaning: "simulated time reached",
        value: |m| m.simulated_time,
    },
];

fn column(s: &Scalar) -> MetricColumn {
    MetricColumn {
        name: s.name.into(),
        unit: s.unit,
        meaning: s.meaning.into(),
    }
}

/// How many columns [`metric_columns`] has besides the per-rotor ones.
pub const METRICS_WITHOUT_ROTORS: usize = BEFORE_ROTORS.len() + AFTER_ROTORS.len();

/// The summary columns for a vehicle of `rotors` rotors.
pub fn metric_columns(rotors: usize) -> Vec<MetricColumn> {
    let per_rotor = (1..=rotors).map(|i| MetricColumn {
        name: format!("torque_osc_{i}_Nm"),
        unit: "N m",
        meaning: format!("RMS of rotor {i}'s torque above the oscillation cut-off"),
    });
    BEFORE_ROTORS
        .iter()
        .map(column)
        .chain(per_rotor)
        .chain(AFTER_ROTORS.iter().map(column))
        .collect()
}

/// The values of [`metric_columns`]`(rotors)` for `m`; a rotor the run does not have is NaN.
pub fn metric_values(m: &Metrics, rotors: usize) -> Vec<f64> {
    let osc = &m.torque_oscillation_rms;
    BEFORE_ROTORS
        .iter()
        .map(|s| (s.value)(m))
        .chain((0..rotors).map(|i| osc.get(i).copied().unwrap_or(f64::NAN)))
        .chain(AFTER_ROTORS.iter().map(|s| (s.value)(m)))
        .collect()
}

/// The table as Markdown, for the docs (the README's list is checked against it). The
/// per-rotor rows are shown for a vehicle of `rotors` rotors.
pub fn markdown(rotors: usize) -> String {
    let mut s = String::from("| metric | unit | meaning |\n|---|---|---|\n");
    for c in metric_columns(rotors) {
        s.push_str(&format!("| `{}` | {} | {} |\n", c.name, c.unit, c.meaning));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quadrotor_table_has_the_historical_columns_in_order() {
        let names: Vec<String> = metric_columns(4).into_iter().map(|c| c.name).collect();
        assert_eq!(names.len(), 20);
        assert_eq!(names[0], "rms_x_m");
        assert_eq!(
            &names[11..15],
            [
                "torque_osc_1_Nm",
                "torque_osc_2_Nm",
                "torque_osc_3_Nm",
                "torque_osc_4_Nm"
            ]
        );
        assert_eq!(names[19], "simulated_time_s");
    }

    /// The README's metric list is this table (regenerate it with
    /// `QUADSIM_WRITE_README=1 cargo test -p quadsim-io readme`).
    #[test]
    fn the_readme_lists_the_metric_table() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
        let readme = std::fs::read_to_string(&path).unwrap();
        let (begin, end) = (
            "<!-- metric table: begin -->\n",
            "<!-- metric table: end -->",
        );
        let a = readme
            .find(begin)
            .expect("README has the metric table markers")
            + begin.len();
        let b = readme.find(end).expect("README has the end marker");
        let table = markdown(4);
        if std::env::var_os("QUADSIM_WRITE_README").is_some() {
            std::fs::write(&path, format!("{}{table}{}", &readme[..a], &readme[b..])).unwrap();
            return;
        }
        assert_eq!(&readme[a..b], table, "README's metric table is stale");
    }

    #[test]
    fn a_hexacopter_gets_six_rotor_columns() {
        let names: Vec<String> = metric_columns(6).into_iter().map(|c| c.name).collect();
        assert!(names.contains(&"torque_osc_6_Nm".to_string()));
        assert_eq!(names.len(), 22);
    }
}
