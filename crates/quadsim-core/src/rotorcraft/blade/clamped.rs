//! The blade clamped at its root to a hub spinning at a constant rate: its flap equations,
//! statics and modes, on the blade's own multibody model ([`blade_chain`]).

use nalgebra::{DMatrix, DVector, Vector3};

use crate::error::Result;
use crate::math::spatial::Force;
use crate::multibody::data::Data;
use crate::multibody::dynamics::{crba, forward_kinematics, rnea};
use crate::multibody::forces::apply_force_elements;
use crate::multibody::model::{Model, SpringDamper};
use crate::rotorcraft::blade::bodies::blade_chain;
use crate::rotorcraft::blade::FlapMode;
use crate::rotorcraft::vehicle::VehicleParams;

/// The clamped blade: its model and the velocity indices of its flap hinges.
pub(crate) struct ClampedBlade {
    pub(crate) model: Model,
    pub(crate) data: Data,
    /// Velocity (= configuration) indices of the hinges, root to tip.
    pub(crate) flaps: Vec<usize>,
}

impl ClampedBlade {
    /// The blade of `vehicle` with hinges of spring-damper `hinge`.
    pub(crate) fn new(vehicle: &VehicleParams, hinge: SpringDamper) -> Result<Self> {
        let model = blade_chain(vehicle, hinge)?.compile()?;
        let flaps = (1..model.nv).collect();
        let data = Data::new(&model);
        Ok(Self { model, data, flaps })
    }

    /// Flap accelerations with the hub spinning at `omega` and not accelerating, under the
    /// extra wrenches `loads` (body index, wrench in body axes).
    fn flap_accelerations(
        &mut self,
        beta: &[f64],
        beta_dot: &[f64],
        omega: f64,
        loads: &[(usize, Force)],
    ) -> DVector<f64> {
        let m = &self.model;
        let mut q = DVector::zeros(m.nq);
        let mut v = DVector::zeros(m.nv);
        v[0] = omega;
        for (k, &i) in self.flaps.iter().enumerate() {
            q[i] = beta[k];
            v[i] = beta_dot[k];
        }
        forward_kinematics(m, &mut self.data, &q, &v);
        apply_force_elements(m, &mut self.data, &q, &v, &DVector::zeros(m.nv), &[]);
        for (b, f) in loads {
            self.data.f_ext[*b] += *f;
        }
        let tau = self.data.tau.clone();
        rnea(m, &mut self.data, &DVector::zeros(m.nv));
        crba(m, &mut self.data);
        let n = self.flaps.len();
        let h = DMatrix::from_fn(n, n, |r, c| {
            self.data.mass_matrix[(self.flaps[r], self.flaps[c])]
        });
        let rhs = DVector::from_fn(n, |r, _| {
            tau[self.flaps[r]] - self.data.rnea_tau[self.flaps[r]]
        });
        h.cholesky()
            .expect("blade mass matrix is positive definite")
            .solve(&rhs)
    }

    /// Static hinge angles under `loads`, small enough for the response to be linear: the
    /// springs balance the generalised load, `k β = Jᵀ F` (gravity is off).
    pub(crate) fn static_angles(&mut self, loads: &[(usize, Force)]) -> Vec<f64> {
        let m = &self.model;
        let q = DVector::zeros(m.nq);
        let v = DVector::zeros(m.nv);
        forward_kinematics(m, &mut self.data, &q, &v);
        apply_force_elements(m, &mut self.data, &q, &v, &DVector::zeros(m.nv), &[]);
        for (b, f) in loads {
            self.data.f_ext[*b] += *f;
        }
        rnea(m, &mut self.data, &DVector::zeros(m.nv));
        self.flaps
            .iter()
            .map(|&i| {
                let k = m.bodies[i].spring.map(|s| s.stiffness).unwrap_or(f64::NAN);
                -self.data.rnea_tau[i] / k
            })
            .collect()
    }

    /// Height of the blade tip above the hub plane for hinge angles `beta`.
    pub(crate) fn tip_height(&mut self, beta: &[f64], tip_offset: f64) -> f64 {
        let m = &self.model;
        let mut q = DVector::zeros(m.nq);
        for (k, &i) in self.flaps.iter().enumerate() {
            q[i] = beta[k];
        }
        forward_kinematics(m, &mut self.data, &q, &DVector::zeros(m.nv));
        let last = *self.flaps.last().expect("elastic blade has hinges");
        self.data.world_from_body[last]
            .transform_point(&Vector3::new(tip_offset, 0.0, 0.0))
            .z
    }

    /// The clamped flap dynamics at hub speed `omega` (rad/s), linearised about β = 0 by central
    /// differences into `M β̈ + C β̇ + K β = 0` (M = H_ff, K = −M ∂q̈/∂β with the centrifugal
    /// stiffening, C = −M ∂q̈/∂β̇): (M, K, C).
    pub(crate) fn linearised(&mut self, omega: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let blade = self;
        let n = blade.flaps.len();
        let zero = vec![0.0; n];
        blade.flap_accelerations(&zero, &zero, omega, &[]);
        let m = DMatrix::from_fn(n, n, |r, c| {
            blade.data.mass_matrix[(blade.flaps[r], blade.flaps[c])]
        });
        // Central differences; the flap dynamics are smooth and O(1) in β, so h = 1e-6 rad leaves a
        // truncation error ~h² and a rounding error ~1e-16/h, both below 1e-9 relative.
        let h = 1e-6;
        let mut jq = DMatrix::zeros(n, n);
        let mut jv = DMatrix::zeros(n, n);
        for c in 0..n {
            let mut e = zero.clone();
            e[c] = h;
            let me: Vec<f64> = e.iter().map(|x| -x).collect();
            let dq = (blade.flap_accelerations(&e, &zero, omega, &[])
                - blade.flap_accelerations(&me, &zero, omega, &[]))
                / (2.0 * h);
            let dv = (blade.flap_accelerations(&zero, &e, omega, &[])
                - blade.flap_accelerations(&zero, &me, omega, &[]))
                / (2.0 * h);
            jq.set_column(c, &dq);
            jv.set_column(c, &dv);
        }
        let k = -(&m * jq);
        let k = 0.5 * (&k + k.transpose());
        let c = -(&m * jv);
        (m, k, c)
    }

    /// The flap modes of the clamped blade at hub speed `omega` (rad/s), lowest first.
    ///
    /// Frequencies are those of the undamped problem (M, K) of [`Self::linearised`]; each mode's
    /// damping ratio is the modal one, `ζ_r = φᵣᵀ C φᵣ / (2 ω_r φᵣᵀ M φᵣ)`: exact here, since
    /// identical hinges make C proportional to the spring matrix, and meaningful beyond ζ = 1,
    /// where the damped eigenvalues turn real and no longer show a frequency.
    pub(crate) fn modes(&mut self, omega: f64) -> Vec<(FlapMode, DVector<f64>)> {
        let (m, k, c) = self.linearised(omega);
        let n = m.nrows();
        let l = m
            .cholesky()
            .expect("blade mass matrix is positive definite")
            .l();
        let l_inv = l
            .clone()
            .try_inverse()
            .expect("Cholesky factor is invertible");
        let ks = &l_inv * k * l_inv.transpose();
        let cs = &l_inv * c * l_inv.transpose();
        let eig = (0.5 * (&ks + ks.transpose())).symmetric_eigen();
        let mut modes: Vec<(FlapMode, DVector<f64>)> = (0..n)
            .map(|r| {
                let w = eig.eigenvalues[r].max(0.0).sqrt();
                let y = eig.eigenvectors.column(r);
                let mode = FlapMode {
                    frequency: w,
                    damping_ratio: (y.transpose() * &cs * y)[(0, 0)] / (2.0 * w),
                };
                // Back from the mass-weighted coordinates: φ = L⁻ᵀ y, the hinge angles.
                (mode, l_inv.transpose() * y)
            })
            .collect();
        modes.sort_by(|x, y| x.0.frequency.total_cmp(&y.0.frequency));
        modes
    }
}
