//! Helpers shared by quadsim's end-to-end tests and benchmarks: reproducible random states.

use nalgebra::{DVector, UnitQuaternion, Vector3};
use quadsim_core::model::{JointType, Model};

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, seedable generator, enough for test states.
/// Kept here instead of pulling in `rand` for the suite alone.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A random state of `model`: angles in ±π, positions in ±1 m, unit quaternions, velocities in
/// ±`speed` (rotor spins in ±500 rad/s when `speed` ≥ 1), plus random joint torques and inputs.
pub fn random_state(
    model: &Model,
    seed: u64,
    speed: f64,
) -> (DVector<f64>, DVector<f64>, DVector<f64>, Vec<f64>) {
    let mut rng = SplitMix64::new(seed);
    let mut q = DVector::zeros(model.nq);
    for b in &model.bodies {
        match b.joint {
            JointType::Revolute { .. } => q[b.idx_q] = rng.uniform(-3.1, 3.1),
            JointType::Free => {
                for k in 0..3 {
                    q[b.idx_q + k] = rng.uniform(-1.0, 1.0);
                }
                let axis = Vector3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                );
                let quat = UnitQuaternion::from_scaled_axis(axis * 2.0);
                q[b.idx_q + 3] = quat.w;
                q[b.idx_q + 4] = quat.i;
                q[b.idx_q + 5] = quat.j;
                q[b.idx_q + 6] = quat.k;
            }
        }
    }
    let v = DVector::from_fn(model.nv, |_, _| rng.uniform(-speed, speed));
    let tau = DVector::from_fn(model.nv, |_, _| rng.uniform(-0.01, 0.01));
    let inputs = (0..model.inputs.len())
        .map(|_| rng.uniform(-0.1, 0.1))
        .collect();
    (q, v, tau, inputs)
}
