//! Induced inflow (beyond the paper, `aero.inflow`; docs/physics.md §3): the induced velocity
//! v_i at every section point, down its rotor's axis, which then enters U_P of the blade
//! element loads.
//!
//! Both quasi-steady models balance the blade-element thrust against momentum theory at every
//! evaluation. The section air is affine in v_i (the induced velocity is a uniform stream down
//! the rotor axis, `w = w₀ − n v_i` with n the axis in element axes), so one pass over the
//! kinematics ([`Aerodynamics::gather`]) gives each point's `U_T(v_i)`, `U_P(v_i)`, and the
//! solves then evaluate the section thrust alone, without the multibody kinematics, at each
//! iterate ([`PointAir::thrust`]).
//!
//! - **Uniform** (`"uniform"`): one v_i per rotor from Glauert's form of momentum theory,
//!   `T(v_i) = 2ρA v_i √(V_t² + (V_n + v_i)²)`, A = πR² (Leishman, *Principles of Helicopter
//!   Aerodynamics*, 2nd ed., eq. 2.120), V_n the hub's speed through the air along the axis
//!   (climb positive), V_t its in-plane speed.
//! - **BEMT** (`"bemt"`): one v_i per annulus, the annulus being one Gauss point of one element
//!   on every blade of the rotor (radius r, width Δr = w l): `Σ_blades dT(v_i) =
//!   4πρ F r Δr v_i √(V_t² + (V_n + v_i)²)` (Leishman eq. 3.59 with Glauert's mass flow), with
//!   Prandtl's loss factor F = F_tip F_root ([`prandtl_factor`]). In forward flight the annulus
//!   balance uses the blades' loads where they are at that instant: quasi-steady and
//!   azimuth-local, not azimuth-averaged.
//!
//! Each scalar balance is solved by Newton's method from the last evaluation's value (a secant
//! slope after the first step), to 1e-12 relative. Momentum theory has no solution in the
//! vortex-ring state (descent near the hover induced velocity); there the iteration stops
//! after 50 steps at its last value.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::{AeroModelKind, AeroOutput, Aerodynamics};
use crate::multibody::data::Data;
use nalgebra::Vector3;

/// Induced inflow through each rotor disc (beyond the paper, docs/physics.md §3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InflowModel {
    /// None, as in the paper: the blades see only the vehicle's motion and the wind.
    #[default]
    None,
    /// Quasi-steady uniform inflow from momentum theory with Glauert's forward-flight form,
    /// solved at every evaluation: `T = 2ρA v_i √(V_t² + (V_n + v_i)²)`.
    Uniform,
    /// Blade-element momentum theory: one induced velocity per annulus, with Prandtl's tip
    /// and root losses (`aero.prandtl_loss`).
    Bemt,
}

impl InflowModel {
    pub(super) fn is_none(&self) -> bool {
        *self == InflowModel::None
    }

    /// The name a scenario gives it.
    pub fn name(&self) -> &'static str {
        match self {
            InflowModel::None => "none",
            InflowModel::Uniform => "uniform",
            InflowModel::Bemt => "bemt",
        }
    }
}

/// Which of Prandtl's loss factors BEMT applies (`aero.prandtl_loss`; BEMT only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PrandtlLoss {
    /// Tip and root losses, F = F_tip F_root: the default.
    #[default]
    TipAndRoot,
    /// The tip loss only.
    Tip,
    /// Neither: the annuli are independent ideal momentum tubes.
    None,
}

impl PrandtlLoss {
    /// The name a scenario gives it.
    pub fn name(&self) -> &'static str {
        match self {
            PrandtlLoss::TipAndRoot => "tip_and_root",
            PrandtlLoss::Tip => "tip",
            PrandtlLoss::None => "none",
        }
    }
}

/// Prandtl's loss factor for `blades` blades at radius `r` of a blade from `root` to `tip`,
/// with inflow angle φ given as `sin_phi` (Leishman eq. 3.121 in the wind-turbine form
/// `f = (B/2)(R − r)/(r sin φ)`, and the same for the root with r − e):
/// `F = (2/π) acos(e^{−f})`. No through-flow (sin φ ≤ 0) gives F = 1.
pub fn prandtl_factor(
    blades: usize,
    r: f64,
    root: f64,
    tip: f64,
    sin_phi: f64,
    loss: PrandtlLoss,
) -> f64 {
    use std::f64::consts::FRAC_2_PI;
    if sin_phi <= 0.0 || loss == PrandtlLoss::None {
        return 1.0;
    }
    let half_b = 0.5 * blades as f64;
    let factor = |gap: f64| FRAC_2_PI * (-(half_b * gap / (r * sin_phi))).exp().acos();
    let f_tip = factor(tip - r);
    match loss {
        PrandtlLoss::TipAndRoot => f_tip * factor(r - root),
        _ => f_tip,
    }
}

/// One section point's air as an affine function of its induced velocity v_i, and what its
/// thrust along the rotor axis needs: `U_T = u_t0 + du_t v_i`, `U_P = u_p0 + du_p v_i`,
/// `dT = q V C_L(θ + atan2(U_P, U_T)) (ay U_P + az U_T)`.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PointAir {
    u_t0: f64,
    u_p0: f64,
    du_t: f64,
    du_p: f64,
    ay: f64,
    az: f64,
    /// ½ρ c w l: the point's share of the dynamic pressure per V² (m², times ρ/2).
    q: f64,
    pitch: f64,
    /// Radius along the undeflected blade (m).
    r: f64,
    /// Width of its annulus, w l (m).
    dr: f64,
}

impl Aerodynamics {
    /// Fills `out.point_inflow` (and `out.rotor_inflow`) for the state in `data`.
    pub(super) fn solve_inflow(&self, data: &Data, v: &DVector<f64>, out: &mut AeroOutput) {
        let inflow = self.params.inflow;
        if inflow == InflowModel::None {
            return;
        }
        let n = self.points_per_blade;
        for r in 0..self.layout.rotors.len() {
            self.gather(data, v, r, &mut out.points);
            let (v_n, v_t2) = self.hub_air(data, r);
            let rho = self.params.air_density;
            let blades = &self.rotor_blades[r];
            match inflow {
                InflowModel::Uniform => {
                    let two_rho_a = 2.0 * rho * std::f64::consts::PI * self.tip_radius.powi(2);
                    let guess = out.rotor_inflow[r];
                    let vi = solve_scalar(guess, false, |vi| {
                        let (mut t, mut dt) = (0.0, 0.0);
                        for &slot in blades {
                            let first = self.point_offset[slot];
                            for pt in &out.points[first..first + n] {
                                let (a, b) = pt.thrust(self, vi);
                                t += a;
                                dt += b;
                            }
                        }
                        let (m, dm) = glauert(v_n, v_t2, vi);
                        (two_rho_a * m - t, two_rho_a * dm - dt)
                    });
                    out.rotor_inflow[r] = vi;
                    for &slot in blades {
                        let first = self.point_offset[slot];
                        out.point_inflow[first..first + n].fill(vi);
                    }
                }
                InflowModel::Bemt => {
                    let omega = v[self.layout.rotors[r].idx_v].abs();
                    let loss = self.params.prandtl_loss.unwrap_or_default();
                    let b = blades.len();
                    let (mut flow, mut area) = (0.0, 0.0);
                    for j in 0..n {
                        let lead = out.points[self.point_offset[blades[0]] + j];
                        let (rad, dr) = (lead.r, lead.dr);
                        let four_pi_rho_r_dr = 4.0 * std::f64::consts::PI * rho * rad * dr;
                        let guess = out.point_inflow[self.point_offset[blades[0]] + j];
                        let vi = solve_scalar(guess, true, |vi| {
                            let (mut t, mut dt) = (0.0, 0.0);
                            for &slot in blades {
                                let (a, c) =
                                    out.points[self.point_offset[slot] + j].thrust(self, vi);
                                t += a;
                                dt += c;
                            }
                            let through = v_n + vi;
                            let sin_phi = through / through.hypot(omega * rad);
                            let f = prandtl_factor(
                                b,
                                rad,
                                self.root_radius,
                                self.tip_radius,
                                sin_phi,
                                loss,
                            );
                            let (m, dm) = glauert(v_n, v_t2, vi);
                            // F's own slope is left to the secant steps.
                            (four_pi_rho_r_dr * f * m - t, four_pi_rho_r_dr * f * dm - dt)
                        });
                        for &slot in blades {
                            out.point_inflow[self.point_offset[slot] + j] = vi;
                        }
                        flow += vi * rad * dr;
                        area += rad * dr;
                    }
                    out.rotor_inflow[r] = if area > 0.0 { flow / area } else { 0.0 };
                }
                InflowModel::None => unreachable!("returned above"),
            }
        }
    }

    /// The air through rotor `r`'s hub: its speed along the axis, V_n (climb positive), and the
    /// square of its in-plane speed, V_t².
    fn hub_air(&self, data: &Data, r: usize) -> (f64, f64) {
        let rotor = &self.layout.rotors[r];
        let rotor_w = data.world_from_body[rotor.body];
        let axis_w = rotor_w.rot * Vector3::z();
        let hub_w = rotor_w.rot * data.vel[rotor.body].lin - Vector3::from(self.params.wind);
        let v_n = hub_w.dot(&axis_w);
        (v_n, (hub_w - axis_w * v_n).norm_squared())
    }

    /// Each section point of rotor `r`'s blades as a [`PointAir`], into `points`.
    fn gather(&self, data: &Data, v: &DVector<f64>, r: usize, points: &mut [PointAir]) {
        let half_rho_c = 0.5 * self.params.air_density * self.chord;
        let simple = self.params.model == AeroModelKind::Simple;
        let n = self.rule.len();
        for &slot in &self.rotor_blades[r] {
            for (k, el) in self.layout.blades[slot].elements.iter().enumerate() {
                let air = self.element_air(data, v, slot, el);
                let (sigma, n_e) = (air.sigma, air.axis_e);
                let first = self.point_offset[slot] + k * n;
                for (pt, &(x, w)) in points[first..first + n].iter_mut().zip(&self.rule) {
                    let s_pt = x * el.length;
                    let rad = el.r_root + s_pt;
                    let (u_t0, u_p0, du_t, az) = if simple {
                        (air.omega.abs() * rad, 0.0, 0.0, 1.0)
                    } else {
                        let w0 = air.a - air.b * s_pt;
                        (-sigma * w0.y, w0.z, sigma * n_e.y, n_e.z)
                    };
                    *pt = PointAir {
                        u_t0,
                        u_p0,
                        du_t,
                        du_p: -n_e.z,
                        ay: sigma * n_e.y,
                        az,
                        q: half_rho_c * w * el.length,
                        pitch: self.pitch_at(rad),
                        r: rad,
                        dr: w * el.length,
                    };
                }
            }
        }
    }
}

impl PointAir {
    /// The point's thrust along the rotor axis (N) at induced velocity `vi`, and its slope in
    /// v_i (N s/m; exact below stall).
    #[inline]
    fn thrust(&self, aero: &Aerodynamics, vi: f64) -> (f64, f64) {
        let u_t = self.u_t0 + self.du_t * vi;
        let u_p = self.u_p0 + self.du_p * vi;
        let v2 = u_t * u_t + u_p * u_p;
        if v2 <= 0.0 {
            return (0.0, 0.0);
        }
        let speed = v2.sqrt();
        let alpha = self.pitch + u_p.atan2(u_t);
        let (cl, _, _) = aero.coefficients(alpha);
        let g = self.ay * u_p + self.az * u_t;
        let thrust = self.q * speed * cl * g;
        let d_alpha = (u_t * self.du_p - u_p * self.du_t) / v2;
        let d_speed = (u_t * self.du_t + u_p * self.du_p) / speed;
        let d_g = self.ay * self.du_p + self.az * self.du_t;
        // The linear polar's slope also past stall: the Newton steps need a slope of the right
        // sign and size there (a clipped polar has none, and from v_i = 0 in hover nor has the
        // momentum side), and the residual they drive to zero is exact.
        let d_cl = aero.params.lift_slope * d_alpha;
        let slope = self.q * (d_cl * speed * g + cl * d_speed * g + cl * speed * d_g);
        (thrust, slope)
    }
}

/// Glauert's mass-flow term `v_i √(V_t² + (V_n + v_i)²)` and its slope in v_i.
fn glauert(v_n: f64, v_t2: f64, vi: f64) -> (f64, f64) {
    let root = (v_t2 + (v_n + vi).powi(2)).sqrt();
    let slope = root
        + if root > 0.0 {
            vi * (v_n + vi) / root
        } else {
            0.0
        };
    (vi * root, slope)
}

/// The root of `f` (which returns its value and its slope) by Newton's method from `guess`;
/// with `secant`, the slope `f` returns serves the first step only and the secant of the last
/// two iterates the rest (for a slope that leaves a term out): to 1e-12 relative (absolute
/// below 1e-3 m/s), at most 50 steps.
fn solve_scalar(guess: f64, secant: bool, mut f: impl FnMut(f64) -> (f64, f64)) -> f64 {
    let mut x = if guess.is_finite() { guess } else { 0.0 };
    let mut last: Option<(f64, f64)> = None;
    for _ in 0..50 {
        let (fx, mut slope) = f(x);
        if let (Some((x0, f0)), true) = (last, secant) {
            if (x - x0).abs() > 1e-9 * x.abs().max(1e-3) {
                slope = (fx - f0) / (x - x0);
            }
        }
        last = Some((x, fx));
        if slope == 0.0 || !slope.is_finite() {
            break;
        }
        let step = fx / slope;
        x -= step;
        // With the exact slope Newton's error after a step δ is about |f''/2f'| δ² ≤ δ²/(2 v_i)
        // for this residual (f'' ≈ 4ρA against f' ≥ 4ρA v_i in hover): a step below 1e-6 v_i
        // leaves less than 1e-12 v_i, and the confirming evaluation is skipped.
        let done = if secant { 1e-12 } else { 1e-6 };
        if step.abs() <= done * x.abs().max(1e-3) {
            break;
        }
    }
    x
}
