//! A tree's equations of motion: the bodies, their force elements and joint springs, and any
//! state-dependent external loads, under generalised forces and inputs that the caller holds.
//!
//! The engine knows nothing of rotors: the loads reach it through the [`Loads`] trait, which the
//! rotorcraft layer's aerodynamics implement, so this layer imports nothing above it.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::math::spatial::Force;
use crate::multibody::data::Data;
use crate::multibody::dynamics::{
    aba, aba_at_same_state, complete_kinematics, make_kinematics, Extent,
};
use crate::multibody::forces::add_force_elements;
use crate::multibody::model::{JointType, Model};

/// State-dependent external loads on the tree (aerodynamics, contact, ...).
///
/// [`Loads::apply`] runs after the kinematics of the state are in [`Data`], and adds its
/// wrenches to [`Data::f_ext`] (zeroed before it; the force elements are added after it). It
/// must not allocate: it runs at every integrator stage. The loads are a function of the state
/// alone (the kinematics, q̇ and `aux`), never of the inputs or joint torques: a [`System`]
/// reuses them when it evaluates the same state again ([`System::evaluate`]).
pub trait Loads {
    /// What one evaluation reports besides the wrenches (for logs and metrics), preallocated by
    /// [`Loads::output`] and overwritten by every [`Loads::apply`].
    type Output;

    /// An output buffer sized for this model.
    fn output(&self) -> Self::Output;

    /// Adds the loads for the state whose kinematics are in `data`, with the loads' own
    /// first-order states `aux` (length [`Loads::aux_len`]), to [`Data::f_ext`], and leaves
    /// those states' rates in `out` ([`Loads::aux_rate`]).
    fn apply(&self, data: &mut Data, v: &DVector<f64>, aux: &[f64], out: &mut Self::Output);

    /// How many first-order states the loads carry beside the tree's (q, v), such as a rotor's
    /// dynamic inflow: integrated with the tree, logged and linearised with it. None by
    /// default.
    fn aux_len(&self) -> usize {
        0
    }

    /// Names of the loads' states, for linear models and logs (length [`Loads::aux_len`]).
    fn aux_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// The rates of the loads' states that the last [`Loads::apply`] left in `out` (length
    /// [`Loads::aux_len`]).
    fn aux_rate<'o>(&self, _out: &'o Self::Output) -> &'o [f64] {
        &[]
    }

    /// Whether [`Loads::apply`] reads the kinematics in [`Data`] (poses, velocities) of a body
    /// that is not a root; a root's (a vehicle's structure) are always made. Loads that do not
    /// let an integrator stage make only the kinematics the dynamics read
    /// ([`System::evaluate_stage`]). True by default, the safe answer.
    fn reads_non_root_kinematics(&self) -> bool {
        true
    }
}

/// No external loads: the bare tree.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoLoads;

impl Loads for NoLoads {
    type Output = ();

    fn output(&self) {}

    fn apply(&self, _: &mut Data, _: &DVector<f64>, _: &[f64], _: &mut ()) {}

    fn reads_non_root_kinematics(&self) -> bool {
        false
    }
}

/// A tree's equations of motion for the integrators: the tree, its force elements and springs,
/// and the loads `L`, under generalised forces `tau` and force-element `inputs` that the caller
/// holds (constant for a passive run; a controller's zero-order hold otherwise).
pub struct System<'a, L: Loads = NoLoads> {
    model: &'a Model,
    loads: &'a L,
    /// Scratch, holding the kinematics and loads of the last evaluated state. Read it; what is
    /// written to its kinematics is not seen by a later [`System::evaluate`] of the same state,
    /// which reuses them. After an integrator's stage ([`System::evaluate_stage`]) it may hold
    /// only the part of the kinematics the dynamics read: [`System::evaluate`] the state to
    /// read the rest.
    pub data: Data,
    /// What the loads reported at the last evaluated stage.
    pub loads_out: L::Output,
    /// The loads' own states ([`Loads::aux_len`]) at which [`System::evaluate`] evaluates: the
    /// integrators set it at every stage, callers that evaluate by hand set it too.
    pub aux: DVector<f64>,
    /// Generalised forces (length nv).
    pub tau: DVector<f64>,
    /// Force-element inputs (length of [`Model::inputs`]).
    pub inputs: Vec<f64>,
    cache: LoadsCache,
}

/// The state the kinematics and loads in [`System::data`] were last evaluated at, and the
/// wrenches the loads gave there, when that evaluation was kept for reuse ([`Keep`]: every
/// evaluation but an integrator's ordinary stage); invalid after one that was not.
///
/// Why: a run evaluates the state at every control instant to measure it, and the integrator's
/// first stage then evaluates the same state again under the new torques. The loads (the
/// aerodynamics, most of an evaluation's cost) and the kinematics depend on the state alone, so
/// the second evaluation takes them from here and redoes only the force elements (where the
/// torques enter) and ABA's force sweeps (its articulated inertias depend on the state alone
/// too). The match is on the bits of (q, q̇, aux), so a reused evaluation is the one a fresh
/// evaluation of the state would give; the one difference is that a quasi-steady inflow solve,
/// which starts from the last evaluation's inflow, is not started again from its own result
/// (which would move it by less than its 1e-9 tolerance).
struct LoadsCache {
    valid: bool,
    /// Whether the kinematics in the system's data are complete (`Extent::Full`), not a
    /// stage's part of them.
    complete: bool,
    /// Whether [`aba`] has run on the system's data at this state (its articulated inertias
    /// are then reused, [`aba_at_same_state`]).
    articulated: bool,
    q: DVector<f64>,
    v: DVector<f64>,
    aux: DVector<f64>,
    f_ext: Vec<Force>,
}

/// Whether an evaluation that does not reuse the kept one keeps its own state for reuse.
#[derive(Clone, Copy, PartialEq)]
enum Keep {
    Yes,
    No,
}

impl LoadsCache {
    fn holds(&self, q: &DVector<f64>, v: &DVector<f64>, aux: &DVector<f64>) -> bool {
        fn same(a: &DVector<f64>, b: &DVector<f64>) -> bool {
            let (a, b) = (a.as_slice(), b.as_slice());
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        }
        self.valid && same(&self.q, q) && same(&self.v, v) && same(&self.aux, aux)
    }
}

impl<'a> System<'a, NoLoads> {
    /// The bare tree with joint torques `tau` (length nv) and inputs (length of
    /// [`Model::inputs`]); no external loads.
    pub fn passive(model: &'a Model, tau: DVector<f64>, inputs: Vec<f64>) -> Result<Self> {
        Self::with_loads(model, &NoLoads, tau, inputs)
    }
}

impl<'a, L: Loads> System<'a, L> {
    /// The tree with the external loads `loads`.
    pub fn with_loads(
        model: &'a Model,
        loads: &'a L,
        tau: DVector<f64>,
        inputs: Vec<f64>,
    ) -> Result<Self> {
        check_len("tau", tau.len(), model.nv)?;
        check_len("inputs", inputs.len(), model.inputs.len())?;
        for (i, x) in tau.iter().chain(inputs.iter()).enumerate() {
            if !x.is_finite() {
                return Err(Error::OutOfRange {
                    key: format!("tau/inputs[{i}]"),
                    value: *x,
                    allowed: "joint torques and inputs must be finite".into(),
                });
            }
        }
        let data = Data::new(model);
        let cache = LoadsCache {
            valid: false,
            complete: false,
            articulated: false,
            q: DVector::zeros(model.nq),
            v: DVector::zeros(model.nv),
            aux: DVector::zeros(loads.aux_len()),
            f_ext: data.f_ext.clone(),
        };
        Ok(Self {
            model,
            loads,
            data,
            loads_out: loads.output(),
            aux: DVector::zeros(loads.aux_len()),
            tau,
            inputs,
            cache,
        })
    }

    /// The model.
    pub fn model(&self) -> &'a Model {
        self.model
    }

    /// The external loads.
    pub fn loads(&self) -> &'a L {
        self.loads
    }

    /// Evaluates the accelerations at `(q, v)` and [`System::aux`] into [`Data::qdd`] (and
    /// every body's kinematics and loads into `data`, `loads_out`).
    ///
    /// The kinematics, loads and articulated inertias of the state last evaluated are reused
    /// when the state is the same to the bit (see `LoadsCache`): then only the force elements,
    /// under the present `tau` and `inputs`, and ABA's force sweeps are evaluated again.
    pub fn evaluate(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        self.evaluate_to(q, v, Extent::Full, Keep::Yes);
    }

    /// [`System::evaluate`] for an integrator's stage, which reads q̈ alone: where the loads
    /// read no kinematics but the roots' ([`Loads::reads_non_root_kinematics`]; a bare tree, a
    /// vehicle without rotor aerodynamics), only the kinematics ABA, the force elements and
    /// the loads read are made. [`Data::qdd`] is the same bits as
    /// [`System::evaluate`]'s; `data`'s other bodies' world poses and velocities are left as
    /// they were.
    ///
    /// A stage's state is not kept for reuse (see `LoadsCache`): no later evaluation is at it,
    /// and copying the state and the loads' wrenches at every stage was a fiftieth of a bare
    /// tree's step. It still reuses a kept evaluation of its own state.
    pub fn evaluate_stage(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        self.evaluate_to(q, v, self.stage_extent(), Keep::No);
    }

    /// [`System::evaluate_stage`] at a state that is evaluated again next (an FSAL method's
    /// last stage, the new state a run then measures): kept for reuse.
    pub fn evaluate_stage_kept(&mut self, q: &DVector<f64>, v: &DVector<f64>) {
        self.evaluate_to(q, v, self.stage_extent(), Keep::Yes);
    }

    fn stage_extent(&self) -> Extent {
        match self.loads.reads_non_root_kinematics() {
            true => Extent::Full,
            false => Extent::Stage,
        }
    }

    fn evaluate_to(&mut self, q: &DVector<f64>, v: &DVector<f64>, extent: Extent, keep: Keep) {
        if self.evaluate_loads_to(q, v, extent, keep) && self.cache.articulated {
            aba_at_same_state(self.model, &mut self.data);
        } else {
            aba(self.model, &mut self.data);
            self.cache.articulated = true;
        }
    }

    /// Evaluates only the kinematics, the loads and the force elements at `(q, v)` (into `data`
    /// and `loads_out`), not the accelerations: for callers that need what the loads report,
    /// such as the counter-drag moments, and not the motion.
    ///
    /// Returns whether the kinematics and loads were the last evaluation's.
    pub fn evaluate_loads(&mut self, q: &DVector<f64>, v: &DVector<f64>) -> bool {
        self.evaluate_loads_to(q, v, Extent::Full, Keep::Yes)
    }

    fn evaluate_loads_to(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        extent: Extent,
        keep: Keep,
    ) -> bool {
        let reused = self.cache.holds(q, v, &self.aux);
        if reused {
            self.data.f_ext.copy_from_slice(&self.cache.f_ext);
            if extent == Extent::Full && !self.cache.complete {
                complete_kinematics(self.model, &mut self.data, v);
                self.cache.complete = true;
            }
        } else {
            make_kinematics(self.model, &mut self.data, q, v, extent);
            Force::zero_all(&mut self.data.f_ext);
            self.loads
                .apply(&mut self.data, v, self.aux.as_slice(), &mut self.loads_out);
            let c = &mut self.cache;
            c.valid = keep == Keep::Yes;
            if c.valid {
                c.q.copy_from(q);
                c.v.copy_from(v);
                c.aux.copy_from(&self.aux);
                c.f_ext.copy_from_slice(&self.data.f_ext);
                c.complete = extent == Extent::Full;
                c.articulated = false;
            }
        }
        add_force_elements(self.model, &mut self.data, q, v, &self.tau, &self.inputs);
        reused
    }
}

/// Checks that `(q, v)` is a valid state of `model`: right lengths, finite, unit quaternions.
pub fn check_state(model: &Model, q: &DVector<f64>, v: &DVector<f64>) -> Result<()> {
    check_len("q", q.len(), model.nq)?;
    check_len("v", v.len(), model.nv)?;
    for (i, x) in q.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::OutOfRange {
                key: format!("q[{i}]"),
                value: *x,
                allowed: "it must be finite".into(),
            });
        }
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::OutOfRange {
                key: format!("v[{i}]"),
                value: *x,
                allowed: "it must be finite".into(),
            });
        }
    }
    for b in &model.bodies {
        if b.joint == JointType::Free {
            let n = q.rows(b.idx_q + 3, 4).norm();
            if (n - 1.0).abs() > 1e-6 {
                return Err(Error::OutOfRange {
                    key: format!(
                        "q[{}..{}] (quaternion of joint '{}')",
                        b.idx_q + 3,
                        b.idx_q + 7,
                        b.joint_name
                    ),
                    value: n,
                    allowed: "the attitude quaternion must have norm 1 (within 1e-6)".into(),
                });
            }
        }
    }
    Ok(())
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what,
            got,
            expected,
        })
    }
}
