//! Reference trajectories (paper Section VI, Figs. 8, 10, 17, 18): position and yaw with their
//! exact derivatives up to the fourth, which the PVA outer loop (25)-(28) needs.
//!
//! - **Quintic point-to-point**: `p(t) = p₀ + (p₁ − p₀) s(τ)`, `s = 10τ³ − 15τ⁴ + 6τ⁵`,
//!   τ = (t − t₀)/T: zero velocity and acceleration at both ends (Fig. 10). Set by a duration T,
//!   or by a speed and acceleration limit: the quintic's peaks are `15/8 · D/T` and
//!   `10√3/3 · D/T²`, so T = max(15 D / (8 v_max), √(10√3 D / (3 a_max))).
//! - **Step**: the target from t₀ on, all derivatives zero (Figs. 8-9).
//! - **Waypoints**: quintic segments through a list of points, optionally dwelling (Fig. 18).
//! - **Helix**: radius R, climb H, n turns, its arc parameter timed by a quintic so that it starts
//!   and stops at rest (Fig. 17). Derivatives by Faà di Bruno's formula.
//! - **Yaw**: constant, or a quintic from ψ₀ to ψ₁.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::{check_min, Error, Result};

/// A reference sample: position and yaw with derivatives 0..=4.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefSample {
    /// `pos[k]` is the k-th time derivative of the position (world, m/sᵏ).
    pub pos: [Vector3<f64>; 5],
    /// `yaw[k]` is the k-th time derivative of yaw (rad/sᵏ).
    pub yaw: [f64; 5],
}

/// Timing of a quintic segment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Timing {
    /// Fixed duration (s).
    Duration(f64),
    /// Speed and acceleration limits (m/s, m/s²).
    Limits {
        /// Largest speed.
        max_speed: f64,
        /// Largest acceleration.
        max_acceleration: f64,
    },
}

impl Timing {
    /// The segment duration for a distance `d` (m).
    pub fn duration(&self, d: f64) -> f64 {
        match *self {
            Timing::Duration(t) => t,
            Timing::Limits {
                max_speed,
                max_acceleration,
            } => (15.0 * d / (8.0 * max_speed))
                .max((10.0 * 3f64.sqrt() * d / (3.0 * max_acceleration)).sqrt()),
        }
    }

    fn validate(&self, key: &str) -> Result<()> {
        match *self {
            Timing::Duration(t) => check_min(format!("{key}.duration"), t, 0.0, true),
            Timing::Limits {
                max_speed,
                max_acceleration,
            } => {
                check_min(format!("{key}.limits.max_speed"), max_speed, 0.0, true)?;
                check_min(
                    format!("{key}.limits.max_acceleration"),
                    max_acceleration,
                    0.0,
                    true,
                )
            }
        }
    }
}

/// The position reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    /// Hold `position`.
    Hold {
        /// Position (m).
        position: [f64; 3],
    },
    /// A step from `from` to `to` at `start` (s).
    Step {
        /// Initial position (m).
        from: [f64; 3],
        /// Final position (m).
        to: [f64; 3],
        /// Step time (s).
        #[serde(default)]
        start: f64,
    },
    /// A quintic from `from` to `to`, starting at `start`.
    Quintic {
        /// Initial position (m).
        from: [f64; 3],
        /// Final position (m).
        to: [f64; 3],
        /// Start time (s).
        #[serde(default)]
        start: f64,
        /// Duration or limits.
        timing: Timing,
    },
    /// Quintic segments through `points`, each followed by `dwell` seconds at rest.
    Waypoints {
        /// Points (m), the first is the start.
        points: Vec<[f64; 3]>,
        /// Start time (s).
        #[serde(default)]
        start: f64,
        /// Duration or limits of each segment.
        timing: Timing,
        /// Rest at each point (s).
        #[serde(default)]
        dwell: f64,
    },
    /// A helix about a vertical axis through `center`, starting at angle 0 (on +X of the centre).
    Helix {
        /// Centre of the base circle (m).
        center: [f64; 3],
        /// Radius (m).
        radius: f64,
        /// Climb (m).
        climb: f64,
        /// Turns.
        turns: f64,
        /// Start time (s).
        #[serde(default)]
        start: f64,
        /// Duration (s).
        duration: f64,
    },
}

/// The yaw reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum YawSpec {
    /// Constant yaw (rad).
    Constant {
        /// Yaw (rad).
        yaw: f64,
    },
    /// A quintic from `from` to `to` (rad) over `duration` from `start`.
    Quintic {
        /// Initial yaw (rad).
        from: f64,
        /// Final yaw (rad).
        to: f64,
        /// Start (s).
        #[serde(default)]
        start: f64,
        /// Duration (s).
        duration: f64,
    },
}

/// A reference: a path and a yaw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Position reference.
    pub path: PathSpec,
    /// Yaw reference.
    #[serde(default = "default_yaw")]
    pub yaw: YawSpec,
}

fn default_yaw() -> YawSpec {
    YawSpec::Constant { yaw: 0.0 }
}

impl Default for ReferenceSpec {
    /// The paper's 1 m displacement along X (Figs. 11-14), 4 s quintic from rest at the origin.
    fn default() -> Self {
        Self {
            path: PathSpec::Quintic {
                from: [0.0; 3],
                to: [1.0, 0.0, 0.0],
                start: 0.5,
                timing: Timing::Duration(4.0),
            },
            yaw: default_yaw(),
        }
    }
}

/// The quintic blend s(τ) and its derivatives with respect to τ, 0..=4, clamped outside [0, 1].
fn quintic(tau: f64) -> [f64; 5] {
    if tau <= 0.0 {
        return [0.0; 5];
    }
    if tau >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0, 0.0];
    }
    let (t2, t3) = (tau * tau, tau * tau * tau);
    [
        10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
        30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
        60.0 * tau - 180.0 * t2 + 120.0 * t3,
        60.0 - 360.0 * tau + 360.0 * t2,
        -360.0 + 720.0 * tau,
    ]
}

/// s(t) and its time derivatives for a quintic over [start, start + duration].
fn quintic_time(t: f64, start: f64, duration: f64) -> [f64; 5] {
    let s = quintic((t - start) / duration);
    let mut out = [0.0; 5];
    let mut scale = 1.0;
    for k in 0..5 {
        out[k] = s[k] * scale;
        scale /= duration;
    }
    out
}

fn blend(from: Vector3<f64>, to: Vector3<f64>, s: [f64; 5]) -> [Vector3<f64>; 5] {
    let d = to - from;
    [from + d * s[0], d * s[1], d * s[2], d * s[3], d * s[4]]
}

fn check_point(key: &str, p: &[f64; 3]) -> Result<()> {
    for (i, x) in p.iter().enumerate() {
        check_min(format!("{key}[{i}]"), *x, f64::NEG_INFINITY, false)?;
    }
    Ok(())
}

impl ReferenceSpec {
    /// Checks the reference, naming keys under `prefix` (e.g. `reference`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let key = |k: &str| format!("{prefix}.path.{k}");
        match &self.path {
            PathSpec::Hold { position } => check_point(&key("position"), position)?,
            PathSpec::Step { from, to, start }
            | PathSpec::Quintic {
                from, to, start, ..
            } => {
                check_point(&key("from"), from)?;
                check_point(&key("to"), to)?;
                check_min(key("start"), *start, 0.0, false)?;
                if let PathSpec::Quintic { timing, .. } = &self.path {
                    timing.validate(&key("timing"))?;
                }
            }
            PathSpec::Waypoints {
                points,
                start,
                timing,
                dwell,
            } => {
                if points.len() < 2 {
                    return Err(Error::OutOfRange {
                        key: key("points"),
                        value: points.len() as f64,
                        allowed: "a waypoint path needs at least 2 points".into(),
                    });
                }
                for (i, p) in points.iter().enumerate() {
                    check_point(&key(&format!("points[{i}]")), p)?;
                }
                check_min(key("start"), *start, 0.0, false)?;
                check_min(key("dwell"), *dwell, 0.0, false)?;
                timing.validate(&key("timing"))?;
            }
            PathSpec::Helix {
                center,
                radius,
                climb,
                turns,
                start,
                duration,
            } => {
                check_point(&key("center"), center)?;
                check_min(key("radius"), *radius, 0.0, false)?;
                check_min(key("climb"), *climb, f64::NEG_INFINITY, false)?;
                check_min(key("turns"), *turns, f64::NEG_INFINITY, false)?;
                check_min(key("start"), *start, 0.0, false)?;
                check_min(key("duration"), *duration, 0.0, true)?;
            }
        }
        match &self.yaw {
            YawSpec::Constant { yaw } => {
                check_min(format!("{prefix}.yaw.yaw"), *yaw, f64::NEG_INFINITY, false)
            }
            YawSpec::Quintic {
                from,
                to,
                start,
                duration,
            } => {
                check_min(
                    format!("{prefix}.yaw.from"),
                    *from,
                    f64::NEG_INFINITY,
                    false,
                )?;
                check_min(format!("{prefix}.yaw.to"), *to, f64::NEG_INFINITY, false)?;
                check_min(format!("{prefix}.yaw.start"), *start, 0.0, false)?;
                check_min(format!("{prefix}.yaw.duration"), *duration, 0.0, true)
            }
        }
    }

    /// Where the reference starts (the vehicle's natural initial position).
    pub fn initial_position(&self) -> Vector3<f64> {
        self.sample(0.0).pos[0]
    }

    /// Time at which the reference comes to rest for good (s).
    pub fn end_time(&self) -> f64 {
        let path_end = match &self.path {
            PathSpec::Hold { .. } => 0.0,
            PathSpec::Step { start, .. } => *start,
            PathSpec::Quintic {
                from,
                to,
                start,
                timing,
            } => start + timing.duration((Vector3::from(*to) - Vector3::from(*from)).norm()),
            PathSpec::Waypoints {
                points,
                start,
                timing,
                dwell,
            } => {
                start
                    + points
                        .windows(2)
                        .map(|w| {
                            timing.duration((Vector3::from(w[1]) - Vector3::from(w[0])).norm())
                                + dwell
                        })
                        .sum::<f64>()
            }
            PathSpec::Helix {
                start, duration, ..
            } => start + duration,
        };
        let yaw_end = match &self.yaw {
            YawSpec::Constant { .. } => 0.0,
            YawSpec::Quintic {
                start, duration, ..
            } => start + duration,
        };
        path_end.max(yaw_end)
    }

    /// The reference at time `t` (s).
    pub fn sample(&self, t: f64) -> RefSample {
        let pos = match &self.path {
            PathSpec::Hold { position } => {
                blend(Vector3::from(*position), Vector3::from(*position), [0.0; 5])
            }
            PathSpec::Step { from, to, start } => {
                let p = if t >= *start { *to } else { *from };
                blend(Vector3::from(p), Vector3::from(p), [0.0; 5])
            }
            PathSpec::Quintic {
                from,
                to,
                start,
                timing,
            } => {
                let (a, b) = (Vector3::from(*from), Vector3::from(*to));
                blend(
                    a,
                    b,
                    quintic_time(t, *start, timing.duration((b - a).norm())),
                )
            }
            PathSpec::Waypoints {
                points,
                start,
                timing,
                dwell,
            } => {
                let mut t0 = *start;
                let mut out = None;
                for w in points.windows(2) {
                    let (a, b) = (Vector3::from(w[0]), Vector3::from(w[1]));
                    let d = timing.duration((b - a).norm());
                    if t < t0 + d + dwell {
                        out = Some(blend(a, b, quintic_time(t, t0, d)));
                        break;
                    }
                    t0 += d + dwell;
                }
                out.unwrap_or_else(|| {
                    let last = Vector3::from(*points.last().expect("validated: 2+ points"));
                    blend(last, last, [0.0; 5])
                })
            }
            PathSpec::Helix {
                center,
                radius,
                climb,
                turns,
                start,
                duration,
            } => helix(
                Vector3::from(*center),
                *radius,
                *climb,
                *turns,
                quintic_time(t, *start, *duration),
            ),
        };
        let yaw = match &self.yaw {
            YawSpec::Constant { yaw } => [*yaw, 0.0, 0.0, 0.0, 0.0],
            YawSpec::Quintic {
                from,
                to,
                start,
                duration,
            } => {
                let s = quintic_time(t, *start, *duration);
                let d = to - from;
                [from + d * s[0], d * s[1], d * s[2], d * s[3], d * s[4]]
            }
        };
        RefSample { pos, yaw }
    }
}

/// The helix f(s) = c + (R cos 2πns, R sin 2πns, H s) composed with the timed s(t), by Faà di
/// Bruno: with fₖ = dᵏf/dsᵏ and sₖ = dᵏs/dtᵏ,
/// p' = f₁s₁, p'' = f₂s₁² + f₁s₂, p''' = f₃s₁³ + 3f₂s₁s₂ + f₁s₃,
/// p'''' = f₄s₁⁴ + 6f₃s₁²s₂ + f₂(3s₂² + 4s₁s₃) + f₁s₄.
fn helix(c: Vector3<f64>, r: f64, h: f64, turns: f64, s: [f64; 5]) -> [Vector3<f64>; 5] {
    let w = std::f64::consts::TAU * turns;
    let (sn, cs) = (w * s[0]).sin_cos();
    let f = [
        Vector3::new(r * cs, r * sn, h * s[0]),
        Vector3::new(-r * w * sn, r * w * cs, h),
        Vector3::new(-r * w * w * cs, -r * w * w * sn, 0.0),
        Vector3::new(r * w.powi(3) * sn, -r * w.powi(3) * cs, 0.0),
        Vector3::new(r * w.powi(4) * cs, r * w.powi(4) * sn, 0.0),
    ];
    [
        c + f[0],
        f[1] * s[1],
        f[2] * s[1] * s[1] + f[1] * s[2],
        f[3] * s[1].powi(3) + f[2] * (3.0 * s[1] * s[2]) + f[1] * s[3],
        f[4] * s[1].powi(4)
            + f[3] * (6.0 * s[1] * s[1] * s[2])
            + f[2] * (3.0 * s[2] * s[2] + 4.0 * s[1] * s[3])
            + f[1] * s[4],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each derivative is the central difference of the one below it, to O(h²). (A quintic's
    /// jerk jumps at its ends, so the sample times avoid segment boundaries.)
    fn check_derivatives(spec: &ReferenceSpec, t_end: f64) {
        let h = 1e-5;
        let mut t = 0.0137;
        while t < t_end {
            let (a, b, m) = (spec.sample(t - h), spec.sample(t + h), spec.sample(t));
            for k in 0..4 {
                let fd = (b.pos[k] - a.pos[k]) / (2.0 * h);
                let scale = 1.0 + m.pos[k + 1].norm();
                assert!(
                    (fd - m.pos[k + 1]).norm() < 1e-5 * scale,
                    "t={t} k={k}: {fd} vs {}",
                    m.pos[k + 1]
                );
                let fy = (b.yaw[k] - a.yaw[k]) / (2.0 * h);
                assert!((fy - m.yaw[k + 1]).abs() < 1e-5 * (1.0 + m.yaw[k + 1].abs()));
            }
            t += 0.0731;
        }
    }

    #[test]
    fn quintic_helix_and_waypoint_derivatives_are_exact() {
        let helix = ReferenceSpec {
            path: PathSpec::Helix {
                center: [0.0, 0.0, 1.0],
                radius: 3.0,
                climb: 50.0,
                turns: 2.0,
                start: 0.5,
                duration: 60.0,
            },
            yaw: YawSpec::Quintic {
                from: 0.0,
                to: 1.0,
                start: 1.0,
                duration: 5.0,
            },
        };
        check_derivatives(&helix, 61.0);
        check_derivatives(&ReferenceSpec::default(), 5.0);
        let square = ReferenceSpec {
            path: PathSpec::Waypoints {
                points: vec![[0.0, 0.0, 3.0], [10.0, 0.0, 3.0], [10.0, 10.0, 3.0]],
                start: 0.0,
                timing: Timing::Limits {
                    max_speed: 2.0,
                    max_acceleration: 1.0,
                },
                dwell: 1.0,
            },
            yaw: default_yaw(),
        };
        check_derivatives(&square, square.end_time());
    }

    #[test]
    fn quintic_starts_and_ends_at_rest_and_respects_its_limits() {
        let timing = Timing::Limits {
            max_speed: 2.0,
            max_acceleration: 1.0,
        };
        let spec = ReferenceSpec {
            path: PathSpec::Quintic {
                from: [0.0; 3],
                to: [10.0, 0.0, 0.0],
                start: 0.0,
                timing,
            },
            yaw: default_yaw(),
        };
        let t_end = spec.end_time();
        for t in [0.0, t_end] {
            let s = spec.sample(t);
            assert!(s.pos[1].norm() < 1e-12 && s.pos[2].norm() < 1e-12);
        }
        let (mut vmax, mut amax): (f64, f64) = (0.0, 0.0);
        for k in 0..=10000 {
            let s = spec.sample(t_end * k as f64 / 10000.0);
            vmax = vmax.max(s.pos[1].norm());
            amax = amax.max(s.pos[2].norm());
        }
        assert!(vmax <= 2.0 + 1e-9 && amax <= 1.0 + 1e-6);
        assert!(
            (vmax - 2.0).abs() < 1e-3 || (amax - 1.0).abs() < 1e-3,
            "one limit is reached"
        );
    }
}
