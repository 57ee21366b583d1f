//! A run's time series in memory, as row-major columns ready to become NumPy arrays: what
//! `quadsim.simulate` returns without writing a file.

use std::collections::BTreeMap;

use quadsim_core::scenario::{Recorder, Sample};

/// One logged quantity: `width` values per sample, row-major, with its unit.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Values per sample (the array's second dimension), or `None` for one value per sample
    /// (a 1-D array).
    pub width: Option<usize>,
    /// All samples, row-major.
    pub values: Vec<f64>,
    /// SI unit, for the docs.
    pub unit: &'static str,
}

/// Collects every logged sample into named [`Series`]:
///
/// | name | shape | unit | what |
/// |---|---|---|---|
/// | `time` | (N,) | s | sample time |
/// | `position`, `velocity`, `acceleration` | (N, 3) | m, m/s, m/s² | structure origin, world axes |
/// | `quaternion` | (N, 4) | - | structure attitude (w, x, y, z), body to world |
/// | `euler`, `euler_rates`, `euler_accelerations` | (N, 3) | rad, rad/s, rad/s² | Z-Y-X roll, pitch, yaw |
/// | `body_rates` | (N, 3) | rad/s | structure angular velocity, body axes |
/// | `rotor_speed` | (N, R) | rad/s | signed about +Z |
/// | `flap_angle`, `flap_rate` | (N, H) | rad, rad/s | every flap hinge, tip up positive |
/// | `torque`, `torque_height`, `torque_roll`, `torque_pitch`, `torque_yaw`, `torque_counter_drag` | (N, R) | N m | control torques by loop, total after saturation |
/// | `thrust`, `rotor_drag_moment` | (N, R) | N, N m | aerodynamic loads per rotor |
/// | `rotor_inflow` | (N, R) | m/s | induced velocity through each disc (its mean with BEMT and Pitt-Peters; 0 without inflow) |
/// | `motor_current` | (N, R) | A | DC motors only: each motor's current over the coming control period |
/// | `inflow_state` | (N, 3R) | m/s | Pitt-Peters only: ν₀, ν_x, ν_y of rotor 1, then rotor 2, … |
/// | `blade_lift`, `blade_drag` | (N, R·B) | N | per blade, index rotor·B + blade |
/// | `reference_position` | (N, 3) | m | reference |
/// | `reference_velocity`, `reference_acceleration`, `reference_jerk` | (N, 3) | m/s, m/s², m/s³ | its derivatives |
/// | `reference_yaw` | (N,) | rad | reference |
/// | `q`, `v` | (N, nq), (N, nv) | - | the full state, restartable |
#[derive(Default)]
pub struct ArrayRecorder {
    /// The series by name.
    pub series: BTreeMap<&'static str, Series>,
}

impl ArrayRecorder {
    fn push(&mut self, name: &'static str, unit: &'static str, width: Option<usize>, xs: &[f64]) {
        let s = self.series.entry(name).or_insert_with(|| Series {
            width,
            values: Vec::new(),
            unit,
        });
        s.values.extend_from_slice(xs);
    }

    /// Samples recorded.
    pub fn len(&self) -> usize {
        self.series.get("time").map_or(0, |s| s.values.len())
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Recorder for ArrayRecorder {
    fn record(&mut self, s: &Sample) {
        let m = s.measurement;
        let r = s.reference;
        let st = &s.layout.structure;
        let v3 = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        self.push("time", "s", None, &[s.t]);
        self.push("position", "m", Some(3), &v3(m.pos));
        self.push("velocity", "m/s", Some(3), &v3(m.vel));
        self.push("acceleration", "m/s^2", Some(3), &v3(m.acc));
        self.push(
            "quaternion",
            "-",
            Some(4),
            &s.q.as_slice()[st.idx_q + 3..st.idx_q + 7],
        );
        self.push("euler", "rad", Some(3), &v3(m.euler[0]));
        self.push("euler_rates", "rad/s", Some(3), &v3(m.euler[1]));
        self.push("euler_accelerations", "rad/s^2", Some(3), &v3(m.euler[2]));
        self.push("body_rates", "rad/s", Some(3), &v3(s.data.vel[st.body].ang));
        let n = s.layout.rotors.len();
        self.push("rotor_speed", "rad/s", Some(n), &m.rotor_speed);
        let hinges: Vec<_> = s.layout.hinges().collect();
        let angles: Vec<f64> = hinges.iter().map(|h| s.q[h.idx_q]).collect();
        let rates: Vec<f64> = hinges.iter().map(|h| s.v[h.idx_v]).collect();
        self.push("flap_angle", "rad", Some(hinges.len()), &angles);
        self.push("flap_rate", "rad/s", Some(hinges.len()), &rates);
        let t = s.torques;
        self.push("torque", "N m", Some(n), &t.total);
        self.push("torque_height", "N m", Some(n), &t.height);
        self.push("torque_roll", "N m", Some(n), &t.roll);
        self.push("torque_pitch", "N m", Some(n), &t.pitch);
        self.push("torque_yaw", "N m", Some(n), &t.yaw);
        self.push("torque_counter_drag", "N m", Some(n), &t.counter_drag);
        let a = s.aero;
        self.push("thrust", "N", Some(a.rotor_thrust.len()), &a.rotor_thrust);
        self.push(
            "rotor_drag_moment",
            "N m",
            Some(a.rotor_drag_moment.len()),
            &a.rotor_drag_moment,
        );
        self.push(
            "rotor_inflow",
            "m/s",
            Some(a.rotor_inflow.len()),
            &a.rotor_inflow,
        );
        if !s.motor_current.is_empty() {
            self.push(
                "motor_current",
                "A",
                Some(s.motor_current.len()),
                s.motor_current,
            );
        }
        if !s.inflow_state.is_empty() {
            self.push(
                "inflow_state",
                "m/s",
                Some(s.inflow_state.len()),
                s.inflow_state,
            );
        }
        self.push("blade_lift", "N", Some(a.blade_lift.len()), &a.blade_lift);
        self.push("blade_drag", "N", Some(a.blade_drag.len()), &a.blade_drag);
        self.push("reference_position", "m", Some(3), &v3(r.pos[0]));
        self.push("reference_velocity", "m/s", Some(3), &v3(r.pos[1]));
        self.push("reference_acceleration", "m/s^2", Some(3), &v3(r.pos[2]));
        self.push("reference_jerk", "m/s^3", Some(3), &v3(r.pos[3]));
        self.push("reference_yaw", "rad", None, &[r.yaw[0]]);
        self.push("q", "-", Some(s.q.len()), s.q.as_slice());
        self.push("v", "-", Some(s.v.len()), s.v.as_slice());
    }
}
