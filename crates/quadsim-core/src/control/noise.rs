//! Sensor noise: reproducible Gaussian white noise for the controller's measurements.

use nalgebra::Vector3;

use crate::math::rng::SplitMix64;

/// Normal deviates by Box-Muller from [`SplitMix64`], so noisy runs repeat.
#[derive(Clone, Debug)]
pub struct Gaussian {
    rng: SplitMix64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            spare: None,
        }
    }

    /// One standard normal deviate.
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // 1 − u lies in (0, 1], so its logarithm is finite.
        let (u1, u2) = (1.0 - self.rng.next_f64(), self.rng.next_f64());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// A vector of three independent deviates of standard deviation `sigma`.
    pub fn vector(&mut self, sigma: f64) -> Vector3<f64> {
        if sigma == 0.0 {
            return Vector3::zeros();
        }
        Vector3::new(self.sample(), self.sample(), self.sample()) * sigma
    }
}
