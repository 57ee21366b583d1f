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
//! slope after the first step), to 1e-9 relative. Momentum theory has no solution in the
//! vortex-ring state (descent near the hover induced velocity); there the iteration stops
//! after 50 steps at its last value.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::{AeroModelKind, AeroOutput, Aerodynamics, ElementAir};
use crate::math::arctan::atan2;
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
    /// Pitt & Peters' dynamic inflow: three states per rotor (mean, and linear fore-aft and
    /// lateral gradients over the disc), integrated with the vehicle ([`PittPeters`]).
    PittPeters,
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
            InflowModel::PittPeters => "pitt_peters",
        }
    }

    /// The quasi-steady model whose solution a dynamic model settles on in hover: uniform for
    /// Pitt-Peters (its steady mean state is Glauert's momentum balance, its gradients vanish
    /// under a hover's symmetric load), the model itself otherwise. Trims and the controller's
    /// internal models use it, since they have no inflow states of their own.
    pub fn quasi_steady(&self) -> InflowModel {
        match self {
            InflowModel::PittPeters => InflowModel::Uniform,
            other => *other,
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

/// One section point's air as an affine function of its induced velocity v_i about the solve's
/// starting value g, and what its thrust along the rotor axis needs:
/// `U_T = u_tg + du_t (v_i − g)`, `U_P = u_pg + du_p (v_i − g)`,
/// `dT = q V C_L(α) (ay U_P + az U_T)`, α = θ + atan2(U_P, U_T) = α_g + atan(ε),
/// `ε = (u_tg U_P − u_pg U_T) / (u_tg U_T + u_pg U_P)` (the angle between the air at g and at
/// v_i). From the last evaluation's inflow ε is small, and its arctangent is a short series
/// ([`small_atan`]): the one full `atan2` per point is the gather's, as without inflow.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PointAir {
    /// The starting inflow g (m/s), and U_T, U_P and α there.
    g: f64,
    u_tg: f64,
    u_pg: f64,
    alpha_g: f64,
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
    /// Its place in the rotor's disc, in the structure's axes from the hub (m): where the
    /// Pitt-Peters gradients are evaluated.
    x: f64,
    y: f64,
}

impl Aerodynamics {
    /// Fills `out.point_inflow` (and `out.rotor_inflow`) for the state in `data`.
    pub(super) fn solve_inflow(
        &self,
        data: &Data,
        v: &DVector<f64>,
        aux: &[f64],
        out: &mut AeroOutput,
    ) {
        let inflow = self.params.inflow;
        if inflow == InflowModel::None {
            return;
        }
        let n = self.points_per_blade;
        if inflow == InflowModel::PittPeters {
            self.pitt_peters_inflow(data, aux, out);
            return;
        }
        for r in 0..self.layout.rotors.len() {
            let scratch = (&mut out.points[..], &mut out.elements[..]);
            self.gather(data, v, r, &out.point_inflow, scratch);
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
                            let sin_phi =
                                through / (through * through + omega * omega * rad * rad).sqrt();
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
                InflowModel::None | InflowModel::PittPeters => unreachable!("returned above"),
            }
        }
    }

    /// The air through rotor `r`'s hub: its speed along the axis, V_n (climb positive), and the
    /// square of its in-plane speed, V_t².
    fn hub_air(&self, data: &Data, r: usize) -> (f64, f64) {
        let (v_n, across) = self.hub_flow(data, r);
        (v_n, across.norm_squared())
    }

    /// The hub's motion through the air: its speed along the rotor axis, V_n (climb
    /// positive), and the in-plane velocity of the air across the disc (world axes). Both zero
    /// for the simple model, which by definition sees the rotor's own spin only: its inflow is
    /// the hover's, so that the blade elements (which do not see the vehicle's motion) and the
    /// momentum balance describe the same flow.
    fn hub_flow(&self, data: &Data, r: usize) -> (f64, Vector3<f64>) {
        if self.params.model == AeroModelKind::Simple {
            return (0.0, Vector3::zeros());
        }
        let rotor = &self.layout.rotors[r];
        let rotor_w = data.world_from_body[rotor.body];
        let axis_w = rotor_w.rot * Vector3::z();
        let hub_w = rotor_w.rot * data.vel[rotor.body].lin - Vector3::from(self.params.wind);
        let v_n = hub_w.dot(&axis_w);
        (v_n, -(hub_w - axis_w * v_n))
    }

    /// Each section point of rotor `r`'s blades as a [`PointAir`] about its inflow in
    /// `start` (the last evaluation's), into `points`.
    fn gather(
        &self,
        data: &Data,
        v: &DVector<f64>,
        r: usize,
        start: &[f64],
        (points, elements): (&mut [PointAir], &mut [ElementAir]),
    ) {
        let half_rho_c = 0.5 * self.params.air_density * self.chord;
        let simple = self.params.model == AeroModelKind::Simple;
        let n = self.rule.len();
        for &slot in &self.rotor_blades[r] {
            for (k, el) in self.layout.blades[slot].elements.iter().enumerate() {
                let air = self.element_air(data, v, slot, el);
                elements[self.point_offset[slot] / n + k] = air;
                let (sigma, n_e) = (air.sigma, air.axis_e);
                let first = self.point_offset[slot] + k * n;
                let pts = points[first..first + n].iter_mut();
                for (p, (pt, &g)) in (first..).zip(pts.zip(&start[first..first + n])) {
                    let st = &self.stations;
                    let (s_pt, rad, w) = (st.span[p], st.radius[p], st.weight[p]);
                    let (u_tg, u_pg, du_t, az) = if simple {
                        (air.omega.abs() * rad, -n_e.z * g, 0.0, 1.0)
                    } else {
                        let wg = air.a - air.b * s_pt - n_e * g;
                        (-sigma * wg.y, wg.z, sigma * n_e.y, n_e.z)
                    };
                    let pitch = st.pitch[p];
                    *pt = PointAir {
                        g,
                        u_tg,
                        u_pg,
                        alpha_g: pitch + atan2(u_pg, u_tg),
                        du_t,
                        du_p: -n_e.z,
                        ay: sigma * n_e.y,
                        az,
                        q: half_rho_c * w * el.length,
                        pitch,
                        r: rad,
                        dr: w * el.length,
                        x: 0.0,
                        y: 0.0,
                    };
                }
            }
        }
    }
}

impl PointAir {
    /// U_T, U_P and α at induced velocity `vi`.
    #[inline]
    pub(super) fn at(&self, vi: f64) -> (f64, f64, f64) {
        let d = vi - self.g;
        let u_t = self.u_tg + self.du_t * d;
        let u_p = self.u_pg + self.du_p * d;
        if d == 0.0 {
            return (u_t, u_p, self.alpha_g);
        }
        let (num, den) = (
            self.u_tg * u_p - self.u_pg * u_t,
            self.u_tg * u_t + self.u_pg * u_p,
        );
        let alpha = if den > 0.0 && num.abs() <= 0.01 * den {
            self.alpha_g + small_atan(num / den)
        } else {
            self.pitch + atan2(u_p, u_t)
        };
        (u_t, u_p, alpha)
    }

    /// The point's thrust along the rotor axis (N) at induced velocity `vi`, and its slope in
    /// v_i (N s/m; exact below stall).
    #[inline]
    fn thrust(&self, aero: &Aerodynamics, vi: f64) -> (f64, f64) {
        let (u_t, u_p, alpha) = self.at(vi);
        let v2 = u_t * u_t + u_p * u_p;
        if v2 <= 0.0 {
            return (0.0, 0.0);
        }
        let (speed, inv_v2) = (v2.sqrt(), 1.0 / v2);
        let (cl, _, _) = aero.coefficients(alpha);
        let g = self.ay * u_p + self.az * u_t;
        let thrust = self.q * speed * cl * g;
        let d_alpha = (u_t * self.du_p - u_p * self.du_t) * inv_v2;
        // dV/dv_i over V: the slope's speed term is cl g V · this.
        let d_speed_rel = (u_t * self.du_t + u_p * self.du_p) * inv_v2;
        let d_g = self.ay * self.du_p + self.az * self.du_t;
        // The linear polar's slope also past stall: the Newton steps need a slope of the right
        // sign and size there (a clipped polar has none, and from v_i = 0 in hover nor has the
        // momentum side), and the residual they drive to zero is exact.
        let d_cl = aero.params.lift_slope * d_alpha;
        let slope = self.q * speed * (d_cl * g + cl * (d_speed_rel * g + d_g));
        (thrust, slope)
    }
}

/// atan(ε) for |ε| ≤ 0.01 by its Taylor series to ε⁹ (the remainder ε¹¹/11 < 1e-23).
#[inline]
fn small_atan(e: f64) -> f64 {
    let e2 = e * e;
    e * (1.0 - e2 * (1.0 / 3.0 - e2 * (1.0 / 5.0 - e2 * (1.0 / 7.0 - e2 / 9.0))))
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
/// two iterates the rest (for a slope that leaves a term out): to 1e-9 relative (absolute below
/// 1e-3 m/s), at most 50 steps.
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
        // The solve aims at 1e-9 v_i, far below anything the loads resolve. With the exact slope
        // Newton's error after a step δ is about |f''/2f'| δ² ≤ δ²/(2 v_i) for this residual
        // (f'' ≈ 4ρA against f' ≥ 4ρA v_i in hover): a step below 3e-5 v_i leaves less than
        // 5e-10 v_i, and the confirming evaluation is skipped (from the last evaluation's value
        // one step usually suffices). The secant steps converge superlinearly: the error after
        // a step is well below the step, so a step below 1e-10 v_i ends them.
        let done = if secant { 1e-10 } else { 3e-5 };
        if step.abs() <= done * x.abs().max(1e-3) {
            break;
        }
    }
    x
}

/// Pitt & Peters' dynamic inflow (Pitt & Peters, Vertica 5, 1981; Peters & HaQuang, JAHS 33(4),
/// 1988; docs/physics.md §3), in dimensional form, per rotor. The induced velocity over the disc
/// is linear,
///
/// ```text
/// v_i(x, y) = ν₀ + ν_x x/R + ν_y y/R,
/// ```
///
/// x, y the point's place in the rotor plane from the hub, in the structure's axes, so the
/// states ν = (ν₀, ν_x, ν_y) (m/s) are fixed to the vehicle and independent of the spin
/// sense. They obey
///
/// ```text
/// ρ A R M ν̇ = F − ρ A V L̃⁻¹ ν,     F = (T, Σ dT x/R, Σ dT y/R),
/// M = diag(8/(3π), 16/(45π), 16/(45π)),  V = diag(V_T, V_m, V_m),
/// ```
///
/// F the rotor's thrust and its first moments over the disc (N), V_T = √(μ² + λ²) the total
/// flow through the disc and V_m = (μ² + λ(λ + ν₀)) / V_T the mass-flow parameter, with
/// λ = V_n + ν₀ the normal flow (V_n the hub's speed along the axis, climb positive) and μ the
/// in-plane speed of the air. In the wind axes (c downstream, s across) L̃ is Pitt & Peters'
/// matrix of the wake skew χ = atan2(μ, λ):
///
/// ```text
///       ⎡ 1/2                −(15π/64) tan(χ/2)   0            ⎤
/// L̃ =  ⎢ (15π/64) tan(χ/2)   4 cos χ / (1+cos χ)  0            ⎥   (order 0, c, s),
///       ⎣ 0                   0                    4/(1+cos χ) ⎦
/// ```
///
/// rotated into the structure's axes. With the forcing written as the thrust's own first
/// moments (the same harmonic as each state, so that the diagonal is positive) the coupling is
/// antisymmetric, as in the form with the forcing (C_T, −C_My, C_Mx) (e.g. Johnson,
/// *Rotorcraft Aeromechanics*, 2013, §11): the steady state ν_c = κ ν₀·2V_T/V_m > 0 puts more
/// inflow at the disc's rear, and det = l_cc/2 + κ² > 0 keeps L̃ invertible and the inflow
/// stable at every skew out of the vortex ring (the symmetric reading would be singular at
/// χ ≈ 78°). This is the nondimensional model `M dλ/dψ + V L̃⁻¹ λ = C`
/// multiplied by ρA(ΩR)², so it holds with a varying rotor speed.
///
/// In hover (μ = 0, χ = 0): ν̇₀ = (T − 2ρA ν₀ (V_n + ν₀)) / (ρ A R M₁₁), whose rest is Glauert's
/// momentum balance (the uniform model's), and whose linearisation about it at fixed thrust
/// has the time constant τ = M₁₁ R / (4 ν₀) = 0.849 / (4 λ Ω). With the blades' thrust falling
/// as ν₀ rises (∂T/∂ν₀ < 0) it is τ = M₁₁ R / (4 ν₀ − (∂T/∂ν₀)/(ρA)) (derived in
/// docs/physics.md §3). The gradients, forced by the disc's moments, add the inflow's
/// fore-aft skew in forward flight and the damping of the vehicle's pitch and roll rates.
///
/// Below χ's limits (descent through the vortex ring, 1 + cos χ → 0) the model has no meaning;
/// 1 + cos χ is held above 1e-3 there so that the rates stay finite.
pub struct PittPeters;

impl PittPeters {
    /// Its apparent-mass matrix M (diagonal).
    pub const MASS: [f64; 3] = [
        8.0 / (3.0 * std::f64::consts::PI),
        16.0 / (45.0 * std::f64::consts::PI),
        16.0 / (45.0 * std::f64::consts::PI),
    ];
}

impl Aerodynamics {
    /// The Pitt-Peters point inflow from the states `aux` (three per rotor), and each point's
    /// place in its disc (kept in `out.points` for the rates).
    fn pitt_peters_inflow(&self, data: &Data, aux: &[f64], out: &mut AeroOutput) {
        let n = self.rule.len();
        let s_rot = data.world_from_body[self.layout.structure.body].rot;
        for (r, rotor) in self.layout.rotors.iter().enumerate() {
            let hub = data.world_from_body[rotor.body].pos;
            let (nu0, nux, nuy) = (aux[3 * r], aux[3 * r + 1], aux[3 * r + 2]);
            out.rotor_inflow[r] = nu0;
            for &slot in &self.rotor_blades[r] {
                for (k, el) in self.layout.blades[slot].elements.iter().enumerate() {
                    let body_w = data.world_from_body[el.body];
                    let e = &el.body_from_element;
                    let root = s_rot.transpose() * (body_w.transform_point(&e.pos) - hub);
                    let dir = s_rot.transpose() * (body_w.rot * e.rot.column(0));
                    let first = self.point_offset[slot] + k * n;
                    for i in 0..n {
                        let p = root + dir * self.stations.span[first + i];
                        let pt = &mut out.points[first + i];
                        pt.x = p.x;
                        pt.y = p.y;
                        out.point_inflow[first + i] =
                            nu0 + (nux * p.x + nuy * p.y) / self.tip_radius;
                    }
                }
            }
        }
    }

    /// The Pitt-Peters states' rates into `out.inflow_rate`, from the loads just applied.
    pub(super) fn pitt_peters_rates(&self, data: &Data, aux: &[f64], out: &mut AeroOutput) {
        let rho = self.params.air_density;
        let radius = self.tip_radius;
        let area = std::f64::consts::PI * radius * radius;
        let s_rot = data.world_from_body[self.layout.structure.body].rot;
        for r in 0..self.layout.rotors.len() {
            let nu = Vector3::new(aux[3 * r], aux[3 * r + 1], aux[3 * r + 2]);
            let mut force = Vector3::zeros();
            for &slot in &self.rotor_blades[r] {
                let first = self.point_offset[slot];
                for (pt, &t) in out.points[first..first + self.points_per_blade]
                    .iter()
                    .zip(&out.point_thrust[first..first + self.points_per_blade])
                {
                    force += Vector3::new(t, t * pt.x / radius, t * pt.y / radius);
                }
            }
            out.rotor_disc_moment[2 * r] = force[1];
            out.rotor_disc_moment[2 * r + 1] = force[2];
            // The air's in-plane flow across the disc (downstream, structure axes) and the
            // normal flow through it.
            let (v_n, across_w) = self.hub_flow(data, r);
            let across = s_rot.transpose() * across_w;
            let mu = (across.x * across.x + across.y * across.y).sqrt();
            let lambda = v_n + nu[0];
            let v_t = (mu * mu + lambda * lambda).sqrt();
            let (cos_chi, tan_half) = if v_t > 0.0 {
                (
                    lambda / v_t,
                    if v_t + lambda > 0.0 {
                        mu / (v_t + lambda)
                    } else {
                        f64::MAX
                    },
                )
            } else {
                (1.0, 0.0)
            };
            let one_plus = (1.0 + cos_chi).max(1e-3);
            let kappa = (15.0 * std::f64::consts::PI / 64.0) * tan_half.min(1e3);
            let (l_cc, l_ss) = (4.0 * cos_chi / one_plus, 4.0 / one_plus);
            // Wind axes: c downstream, s across; any direction in hover, where L̃ is isotropic
            // (κ = 0, l_cc = l_ss = 2).
            let (dx, dy) = if mu > 0.0 {
                (across.x / mu, across.y / mu)
            } else {
                (1.0, 0.0)
            };
            let (nu_c, nu_s) = (dx * nu[1] + dy * nu[2], -dy * nu[1] + dx * nu[2]);
            // L̃⁻¹ ν in closed form: the (0, c) block [[½, −κ], [κ, l_cc]] has determinant
            // l_cc/2 + κ² > 0 out of the vortex ring (floored there).
            let det = (0.5 * l_cc + kappa * kappa).max(1e-6);
            let (w0, wc, ws) = (
                (l_cc * nu[0] + kappa * nu_c) / det,
                (-kappa * nu[0] + 0.5 * nu_c) / det,
                nu_s / l_ss,
            );
            let l_inv_nu = Vector3::new(w0, dx * wc - dy * ws, dy * wc + dx * ws);
            let v_m = if v_t > 0.0 {
                (mu * mu + lambda * (lambda + nu[0])) / v_t
            } else {
                0.0
            };
            let damping = Vector3::new(v_t * l_inv_nu[0], v_m * l_inv_nu[1], v_m * l_inv_nu[2]);
            for k in 0..3 {
                out.inflow_rate[3 * r + k] =
                    (force[k] / (rho * area) - damping[k]) / (radius * PittPeters::MASS[k]);
            }
        }
    }
}
