//! The scenario's PVA controller with the models it evaluates at the vehicle's state: the
//! rigid-simple twin of the adaptive correction (36) and the model-matched counter-drag
//! (34)-(35). A run owns one ([`super::run`]); `quadsim.Pva` in Python owns another, so a
//! controller written around it steps the vehicle exactly as the built-in loop does.

use nalgebra::{DVector, Vector3};

use crate::control::reference::RefSample;
use crate::control::{
    euler_derivatives, ControllerKind, CounterDrag, Measurement, Pva, TorqueBreakdown,
};
use crate::multibody::data::Data;
use crate::multibody::dynamics::{
    body_acceleration, forward_kinematics, forward_velocities, frame_kinematics,
};
use crate::multibody::model::Model;
use crate::multibody::system::{Loads, System};
use crate::rotorcraft::aero::{AeroOutput, Aerodynamics, InflowModel};
use crate::rotorcraft::layout::{RotorLayout, StructureLayout};
use crate::rotorcraft::Vehicle;
use crate::scenario::prepared::Prepared;

/// The PVA loop of one run: the controller's state (filters, noise generator, acceleration
/// history), its auxiliary models and buffers sized once, so an update does not allocate.
pub struct PvaLoop<'a> {
    p: &'a Prepared,
    pva: Pva,
    counter_drag: Option<CounterDragModel<'a>>,
    rigid: Option<RigidModel<'a>>,
    /// The measurement with the configured noise added.
    measured: Measurement,
}

impl<'a> PvaLoop<'a> {
    /// The loop of `p`'s scenario, at its first update; None when the scenario has no PVA
    /// controller.
    pub fn new(p: &'a Prepared) -> Option<Self> {
        let s = &p.scenario;
        if s.controller.kind != ControllerKind::Pva {
            return None;
        }
        let (model, layout) = (&p.vehicle.model, &p.vehicle.layout);
        let n_rotors = layout.rotors.len();
        let rigid = p.rigid.as_ref().map(|(rv, ra)| RigidModel {
            vehicle: rv,
            system: System::with_loads(
                &rv.model,
                ra,
                DVector::zeros(rv.model.nv),
                vec![0.0; rv.model.inputs.len()],
            )
            .expect("rigid model has the same inputs"),
            state: RigidState::new(&p.vehicle, rv),
            measurement: Measurement::default(),
        });
        let spin: Vec<f64> = layout.rotors.iter().map(|r| r.spin_sign).collect();
        let counter_drag = (s.controller.counter_drag == CounterDrag::Model).then(|| {
            let hover: Vec<f64> = layout
                .rotors
                .iter()
                .map(|r| r.spin_sign * p.hover_speed)
                .collect();
            match p.aero.spin_only_drag_moments(&hover) {
                // The simple model's drag moment at σΩ0 depends on nothing else: the same
                // numbers as evaluating it at every update, once.
                Some(drag) => CounterDragModel::Constant(drag.iter().map(|m| -m).collect()),
                // The complete models without inflow: the kinematics and the drag moments
                // alone, the same bits as the whole evaluation's.
                None if p.aero.has_drag_moments_alone() => CounterDragModel::DragMoments {
                    data: Box::new(Data::new(model)),
                    scratch: Box::new(p.aero.output()),
                    v_hover: DVector::zeros(model.nv),
                    moments: vec![0.0; n_rotors],
                },
                None => CounterDragModel::Evaluated {
                    system: Box::new(
                        System::with_loads(
                            model,
                            &p.aero,
                            DVector::zeros(model.nv),
                            vec![0.0; model.inputs.len()],
                        )
                        .expect("same model"),
                    ),
                    v_hover: DVector::zeros(model.nv),
                    moments: vec![0.0; n_rotors],
                },
            }
        });
        Some(Self {
            p,
            pva: Pva::new(&s.controller, &spin, p.cdm0),
            counter_drag,
            rigid,
            measured: Measurement {
                rotor_speed: vec![0.0; n_rotors],
                ..Default::default()
            },
        })
    }

    /// The prepared scenario the loop was built for (its vehicle fixes the state's layout).
    pub fn prepared(&self) -> &'a Prepared {
        self.p
    }

    /// One update at time `t` and state (q, v) with the true measurement `truth`, the reference there and
    /// the torques `held` over the last interval (the rigid twin is evaluated under them): the
    /// noise, the adaptive rule's rigid-model acceleration, the counter-drag, then the torques
    /// to hold, by loop, into `out` (sized by [`TorqueBreakdown::zeros`]).
    ///
    /// `posed`, when given, is the vehicle's data of an evaluation at this q (the measurement's):
    /// the counter-drag takes its poses instead of making them (the same bits either way).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        aux: &DVector<f64>,
        truth: &Measurement,
        reference: &RefSample,
        held: &[f64],
        posed: Option<&Data>,
        out: &mut TorqueBreakdown,
    ) {
        let p = self.p;
        let pva = &mut self.pva;
        pva.corrupt(truth, &mut self.measured);
        let model_acc = match self.rigid.as_mut() {
            Some(rigid) if pva.needs_model_acceleration() => {
                rigid.state.update(q, v);
                rigid.system.inputs.copy_from_slice(held);
                rigid.system.evaluate(&rigid.state.q, &rigid.state.v);
                // Only the Euler accelerations are used; the rigid model's rotors are not read.
                measure(
                    &rigid.vehicle.model,
                    &rigid.vehicle.layout.structure,
                    &[],
                    &rigid.system.data,
                    &rigid.state.v,
                    &mut rigid.measurement,
                );
                Some(rigid.measurement.euler[2])
            }
            _ if pva.needs_model_acceleration() => p.recorded.as_ref().map(|r| r.at(t)),
            _ => None,
        };
        let hover = |v_hover: &mut DVector<f64>| {
            v_hover.copy_from(v);
            for r in &p.vehicle.layout.rotors {
                v_hover[r.idx_v] = r.spin_sign * p.hover_speed;
            }
        };
        let cdm = self.counter_drag.as_mut().map(|cd| {
            let (system, v_hover, moments) = match cd {
                CounterDragModel::Constant(moments) => return moments.as_slice(),
                CounterDragModel::DragMoments {
                    data,
                    scratch,
                    v_hover,
                    moments,
                } => {
                    hover(v_hover);
                    match posed {
                        Some(posed) => forward_velocities(&p.vehicle.model, data, posed, v_hover),
                        None => forward_kinematics(&p.vehicle.model, data, q, v_hover),
                    }
                    p.aero.drag_moments(data, v_hover, scratch, moments);
                    moments.iter_mut().for_each(|m| *m = -*m);
                    return moments.as_slice();
                }
                CounterDragModel::Evaluated {
                    system,
                    v_hover,
                    moments,
                } => (system, v_hover, moments),
            };
            hover(v_hover);
            // At the run's inflow states (Pitt-Peters; none otherwise). Only the drag moments
            // are read: no accelerations needed.
            system.aux.copy_from(aux);
            system.evaluate_loads(q, v_hover);
            let out = &system.loads_out;
            // With induced inflow the tilted lift's torque (the induced power) is part of what
            // the motors must hold at σΩ0 too; without it the paper's (34)-(35) drag moment.
            let inflow = p.scenario.aero.inflow != InflowModel::None;
            for (i, m) in moments.iter_mut().enumerate() {
                *m = if inflow {
                    -(out.rotor_drag_moment[i] + out.rotor_lift_moment[i])
                } else {
                    -out.rotor_drag_moment[i]
                };
            }
            moments.as_slice()
        });
        pva.update(&self.measured, reference, model_acc, cdm, out);
    }
}

/// The adaptive correction's rigid-simple model, evaluated at the elastic vehicle's state.
struct RigidModel<'a> {
    vehicle: &'a Vehicle,
    system: System<'a, Aerodynamics>,
    state: RigidState,
    measurement: Measurement,
}

/// The model-matched counter-drag (34)-(35): the scenario's aerodynamics with every rotor at
/// σΩ0, one moment per rotor (N m).
enum CounterDragModel<'a> {
    /// Constants, where the model makes them so ([`Aerodynamics::spin_only_drag_moments`]).
    Constant(Vec<f64>),
    /// The kinematics at the vehicle's state with every rotor at σΩ0 (`v_hover`) and the drag
    /// moments alone, where the model allows it ([`Aerodynamics::drag_moments`]).
    DragMoments {
        data: Box<Data>,
        scratch: Box<AeroOutput>,
        v_hover: DVector<f64>,
        moments: Vec<f64>,
    },
    /// Evaluated at each update at the vehicle's state, with `v_hover` its velocity with every
    /// rotor at σΩ0 (boxed: a `System` is large beside a vector).
    Evaluated {
        system: Box<System<'a, Aerodynamics>>,
        v_hover: DVector<f64>,
        moments: Vec<f64>,
    },
}

/// Writes the structure's measurement from the last evaluation into `out`: position, velocity
/// and acceleration (world), Z-Y-X Euler angles with their rates and accelerations, and the
/// speeds of `rotors` (into `out.rotor_speed`, of the same length).
pub(super) fn measure(
    model: &Model,
    structure: &StructureLayout,
    rotors: &[RotorLayout],
    data: &Data,
    v: &DVector<f64>,
    out: &mut Measurement,
) {
    let b = structure.body;
    let k = frame_kinematics(model, data, structure.frame);
    let rot = nalgebra::Rotation3::from_matrix_unchecked(k.world_from_frame.rot);
    let (roll, pitch, yaw) = rot.euler_angles();
    let euler = Vector3::new(roll, pitch, yaw);
    let alpha = body_acceleration(model, data, b).ang;
    let (rates, accs) = euler_derivatives(&euler, &data.vel[b].ang, &alpha);
    out.pos = k.world_from_frame.pos;
    out.vel = k.linear_velocity;
    out.acc = k.linear_acceleration;
    out.euler = [euler, rates, accs];
    for (w, r) in out.rotor_speed.iter_mut().zip(rotors) {
        *w = v[r.idx_v];
    }
}

/// Copies the elastic vehicle's structure and rotor coordinates into the rigid vehicle's state
/// (the blades are dropped): index ranges resolved once from the two layouts, buffers reused,
/// so the control loop does not allocate.
struct RigidState {
    /// (source offset, destination offset, length) in q, then in v.
    q_map: Vec<(usize, usize, usize)>,
    v_map: Vec<(usize, usize, usize)>,
    q: DVector<f64>,
    v: DVector<f64>,
}

impl RigidState {
    fn new(elastic: &Vehicle, rigid: &Vehicle) -> Self {
        let (from, to) = (&elastic.layout, &rigid.layout);
        let mut q_map = vec![(from.structure.idx_q, to.structure.idx_q, 7)];
        let mut v_map = vec![(from.structure.idx_v, to.structure.idx_v, 6)];
        for (a, b) in from.rotors.iter().zip(&to.rotors) {
            q_map.push((a.idx_q, b.idx_q, 1));
            v_map.push((a.idx_v, b.idx_v, 1));
        }
        Self {
            q_map,
            v_map,
            q: rigid.model.neutral_configuration(),
            v: DVector::zeros(rigid.model.nv),
        }
    }

    fn update(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        for &(src, dst, n) in &self.q_map {
            self.q.rows_mut(dst, n).copy_from(&q.rows(src, n));
        }
        for &(src, dst, n) in &self.v_map {
            self.v.rows_mut(dst, n).copy_from(&v.rows(src, n));
        }
    }
}
