//! Linear models about an operating point, and their modes.
//!
//! **States** are the tangent coordinates of the configuration about the operating point
//! `q₀` (δθ body-axes rotation and δp world-axes position for the free joint, δ angle for
//! revolute joints; `q = q₀ ⊕ δ` as in [`crate::integrate`]) followed by the velocities `v`:
//! `x = [δ; v; z]`, 2·nv states and then the loads' own first-order states z
//! ([`Loads::aux_len`], e.g. the Pitt-Peters inflow of each rotor). **Inputs** are the model's force-element inputs (the motor torques).
//! **Outputs** are the caller's ([`Observation`]); for a vehicle
//! ([`crate::rotorcraft::observation`]) they are the quantities the PVA controller and the blade
//! studies use.
//!
//! `ẋ = A δx + B δu`, `δy = C δx + D δu` by **central differences** of the full nonlinear model
//! (multibody + aerodynamics), step h = 1e-6 in every state and input. The error is estimated by
//! Richardson: repeating with 2h, the O(h²) truncation error of the h-Jacobian is about
//! |J_h − J_2h| / 3, reported as [`LinearModel::error_estimate`] (relative to the largest entry).
//!
//! **Rotor azimuth.** At hover the rotors turn, so the operating point is a steady rotation, not
//! an equilibrium: `f(x₀, u₀)` is Ω in the rotor-angle rows ([`LinearModel::f0`]). With two
//! blades a rotor's inertia depends on its azimuth, and the linear model is the one at the
//! operating point's azimuth ("frozen azimuth"); for three or more blades per rotor, and for the
//! blade modes in the rotating frame, it is time-invariant. A Floquet analysis would remove the
//! approximation for two-bladed rotors; it is not done here.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{Error, Result};
use crate::integrate::{integrate_configuration, tangent_rate};
use crate::multibody::model::{JointType, Model};
use crate::multibody::system::{Loads, System};

/// A linear state-space model with named signals.
#[derive(Clone, Debug)]
pub struct LinearModel {
    /// State matrix (n × n, n = 2nv + the loads' states).
    pub a: DMatrix<f64>,
    /// Input matrix (n × n_inputs).
    pub b: DMatrix<f64>,
    /// Output matrix.
    pub c: DMatrix<f64>,
    /// Feedthrough matrix.
    pub d: DMatrix<f64>,
    /// State names, e.g. `str.rot_x`, `rotor1_spin.angle`, `blade11_flap2.rate`.
    pub state_names: Vec<String>,
    /// Input names (`motor1` ...).
    pub input_names: Vec<String>,
    /// Output names.
    pub output_names: Vec<String>,
    /// Operating point configuration.
    pub q0: DVector<f64>,
    /// Operating point velocity.
    pub v0: DVector<f64>,
    /// Operating point of the loads' own states (empty without).
    pub z0: DVector<f64>,
    /// Operating point inputs.
    pub u0: Vec<f64>,
    /// State derivative at the operating point (non-zero only in the rotor-angle rows).
    pub f0: DVector<f64>,
    /// Richardson estimate of the largest finite-difference error, relative to the largest entry
    /// of [A B; C D].
    pub error_estimate: f64,
}

/// Names of the 2nv states and then the loads' states.
fn state_names(model: &Model, aux: Vec<String>) -> Vec<String> {
    let mut pos = Vec::new();
    let mut vel = Vec::new();
    for b in &model.bodies {
        match b.joint {
            JointType::Free => {
                for s in ["rot_x", "rot_y", "rot_z", "x", "y", "z"] {
                    pos.push(format!("{}.{s}", b.name));
                }
                for s in ["wx", "wy", "wz", "vx", "vy", "vz"] {
                    vel.push(format!("{}.{s}", b.name));
                }
            }
            JointType::Revolute { .. } => {
                pos.push(format!("{}.angle", b.joint_name));
                vel.push(format!("{}.rate", b.joint_name));
            }
        }
    }
    pos.extend(vel);
    pos.extend(aux);
    pos
}

/// What a linear model observes, supplied by the caller: the analysis knows nothing of what the
/// system is.
pub trait Observation<L: Loads> {
    /// Names of the outputs, in order.
    fn output_names(&self) -> Vec<String>;
    /// Whether output `i` is an angle, differenced on the circle.
    fn is_angle(&self, i: usize) -> bool;
    /// Appends the outputs at `(q, v)` to `out` (cleared first), after `system.evaluate(q, v)`.
    fn outputs(&self, system: &System<L>, q: &DVector<f64>, v: &DVector<f64>, out: &mut Vec<f64>);
}

/// How the velocity coordinates of a model are labelled in its modes, supplied by the caller.
pub trait CoordinateLabels {
    /// A readable label of velocity coordinate `i` ("rigid-body roll", "rotor 1 spin", ...).
    fn label(&self, i: usize) -> String;
    /// Whether coordinate `i` is cyclic (a spinning rotor's angle integrates any speed change,
    /// so it would dominate every slow mode without saying what physically moves).
    fn is_cyclic(&self, i: usize) -> bool;
}

/// State derivative and outputs at `x = [δ; v; z]`, `u`.
fn evaluate<L: Loads>(
    system: &mut System<L>,
    observation: &dyn Observation<L>,
    q0: &DVector<f64>,
    x: &DVector<f64>,
    u: &[f64],
    ydot: &mut DVector<f64>,
    y: &mut Vec<f64>,
) {
    let model = system.model();
    let nv = model.nv;
    let delta = x.rows(0, nv).into_owned();
    let v = x.rows(nv, nv).into_owned();
    let na = x.len() - 2 * nv;
    let mut q = q0.clone();
    integrate_configuration(model, q0, &delta, &mut q);
    system.inputs.copy_from_slice(u);
    system.aux.copy_from(&x.rows(2 * nv, na));
    system.evaluate(&q, &v);
    let mut rate = DVector::zeros(nv);
    tangent_rate(model, &q, &delta, &v, &mut rate);
    ydot.rows_mut(0, nv).copy_from(&rate);
    ydot.rows_mut(nv, nv).copy_from(&system.data.qdd);
    ydot.rows_mut(2 * nv, na)
        .copy_from_slice(system.loads().aux_rate(&system.loads_out));
    observation.outputs(system, &q, &v, y);
}

/// Central-difference Jacobians [A B; C D] with step `h`.
fn jacobians<L: Loads>(
    system: &mut System<L>,
    observation: &dyn Observation<L>,
    q0: &DVector<f64>,
    x0: &DVector<f64>,
    u0: &[f64],
    h: f64,
) -> DMatrix<f64> {
    let (nx, nu) = (x0.len(), u0.len());
    let mut ydot = DVector::zeros(nx);
    let mut y = Vec::new();
    evaluate(system, observation, q0, x0, u0, &mut ydot, &mut y);
    let ny = y.len();
    let mut jac = DMatrix::zeros(nx + ny, nx + nu);
    let (mut fp, mut fm) = (DVector::zeros(nx), DVector::zeros(nx));
    let (mut yp, mut ym) = (Vec::new(), Vec::new());
    for c in 0..nx + nu {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        let (mut up, mut um) = (u0.to_vec(), u0.to_vec());
        if c < nx {
            xp[c] += h;
            xm[c] -= h;
        } else {
            up[c - nx] += h;
            um[c - nx] -= h;
        }
        evaluate(system, observation, q0, &xp, &up, &mut fp, &mut yp);
        evaluate(system, observation, q0, &xm, &um, &mut fm, &mut ym);
        for r in 0..nx {
            jac[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
        for r in 0..ny {
            // Angles wrap: difference them on the circle.
            let mut d = yp[r] - ym[r];
            if observation.is_angle(r) {
                d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
            }
            jac[(nx + r, c)] = d / (2.0 * h);
        }
    }
    jac
}

/// Linearises `system` about `(q0, v0, z0, u0)`, observing `observation`; `z0` are the loads'
/// own states ([`Loads::aux_len`]; empty for loads without).
pub fn linearize<L: Loads>(
    system: &mut System<L>,
    observation: &dyn Observation<L>,
    q0: &DVector<f64>,
    v0: &DVector<f64>,
    z0: &DVector<f64>,
    u0: &[f64],
) -> LinearModel {
    let model = system.model();
    let nv = model.nv;
    let nx = 2 * nv + z0.len();
    let mut x0 = DVector::zeros(nx);
    x0.rows_mut(nv, nv).copy_from(v0);
    x0.rows_mut(2 * nv, z0.len()).copy_from(z0);
    let h = 1e-6;
    let j1 = jacobians(system, observation, q0, &x0, u0, h);
    let j2 = jacobians(system, observation, q0, &x0, u0, 2.0 * h);
    let scale = j1.amax().max(f64::MIN_POSITIVE);
    let error_estimate = (&j1 - &j2).amax() / 3.0 / scale;
    let mut f0 = DVector::zeros(nx);
    let mut y = Vec::new();
    evaluate(system, observation, q0, &x0, u0, &mut f0, &mut y);
    let nu = u0.len();
    let ny = y.len();
    LinearModel {
        a: j1.view((0, 0), (nx, nx)).into_owned(),
        b: j1.view((0, nx), (nx, nu)).into_owned(),
        c: j1.view((nx, 0), (ny, nx)).into_owned(),
        d: j1.view((nx, nx), (ny, nu)).into_owned(),
        state_names: state_names(model, system.loads().aux_names()),
        input_names: model.inputs.clone(),
        output_names: observation.output_names(),
        q0: q0.clone(),
        v0: v0.clone(),
        z0: z0.clone(),
        u0: u0.to_vec(),
        f0,
        error_estimate,
    }
}

/// One mode of a linear model.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Eigenvalue (1/s).
    pub eigenvalue: Complex<f64>,
    /// Natural frequency |λ| (rad/s).
    pub natural_frequency: f64,
    /// Damping ratio −Re λ / |λ| (1 for a real stable root, 0 for λ = 0).
    pub damping_ratio: f64,
    /// What moves most: the state (position part of the eigenvector) of largest magnitude.
    pub dominant_state: String,
    /// A readable label: "flap blade11 hinge 2", "rotor 1 spin", "rigid-body roll", ...
    pub label: String,
}

/// Eigenvalues of `lin.a` with the state that dominates each, sorted by natural frequency: one
/// entry per complex-conjugate pair (the one with Im λ > 0), and one per real eigenvalue (a free
/// rigid-body or spin degree of freedom gives a double zero, an overdamped mode two real roots).
///
/// The eigenvalues come from faer's Hessenberg-QR, which reports non-convergence as an error
/// (nalgebra's Schur iteration loops without bound on the at-rest matrices of some rotor
/// counts, whose many exact zeros and repeated blocks defeat its shifts).
pub fn modes(lin: &LinearModel, labels: &dyn CoordinateLabels) -> Result<Vec<Mode>> {
    let n = lin.a.nrows();
    let nv = lin.v0.len();
    let eig = faer::Mat::<f64>::from_fn(n, n, |i, j| lin.a[(i, j)])
        .eigenvalues()
        .map_err(|e| Error::Numerical {
            what: "the eigenvalues of the linear model's A".into(),
            reason: format!("{e:?}"),
        })?;
    let ac: DMatrix<Complex<f64>> = lin.a.map(|x| Complex::new(x, 0.0));
    let mut out = Vec::new();
    let is_real = |l: &Complex<f64>| l.im.abs() <= 1e-9 * l.norm().max(1.0);
    for lambda in eig
        .iter()
        .map(|l| Complex::new(l.re, l.im))
        .filter(|l| l.im > 0.0 || is_real(l))
    {
        let lambda = &if is_real(&lambda) {
            Complex::new(lambda.re, 0.0)
        } else {
            lambda
        };
        // One step of inverse iteration from a generic start gives the eigenvector.
        let shift =
            lambda + Complex::new(1e-9 * lambda.norm().max(1.0), 1e-9 * lambda.norm().max(1.0));
        let m = &ac - DMatrix::identity(n, n).map(|x: f64| Complex::new(x, 0.0)) * shift;
        let mut x = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.01 * i as f64, 0.0));
        let lu = m.lu();
        for _ in 0..3 {
            if let Some(y) = lu.solve(&x) {
                let norm = y.norm();
                x = y / Complex::new(norm, 0.0);
            }
        }
        // Label by the configuration coordinate that moves most, rotor angles and rates last:
        // a rotor's angle is cyclic and integrates any speed change, so it would dominate every
        // slow mode without saying what physically moves.
        let is_rotor = |i: usize| labels.is_cyclic(i);
        let magnitude = |i: usize| x[i].norm().max(x[nv + i].norm() / lambda.norm().max(1e-12));
        let pick = |allow_rotor: bool| {
            (0..nv)
                .filter(|&i| allow_rotor || !is_rotor(i))
                .map(|i| (i, magnitude(i)))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a })
        };
        let (all_best, all_mag) = pick(true);
        let (other_best, other_mag) = pick(false);
        let best = if other_mag >= 1e-3 * all_mag {
            other_best
        } else {
            all_best
        };
        let state = lin.state_names[best].clone();
        let w = lambda.norm();
        out.push(Mode {
            eigenvalue: *lambda,
            natural_frequency: w,
            damping_ratio: if w > 0.0 { -lambda.re / w } else { 0.0 },
            label: labels.label(best),
            dominant_state: state,
        });
    }
    out.sort_by(|a, b| a.natural_frequency.total_cmp(&b.natural_frequency));
    Ok(out)
}
