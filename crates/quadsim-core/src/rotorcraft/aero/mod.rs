//! Blade-element aerodynamics (paper Section V, docs/physics.md §3), one formulation with the paper's
//! three models as settings.
//!
//! **Elements.** Every blade body is an aerodynamic element: a rigid blade is one element from
//! the root radius e to the tip R = e + l_b; an elastic blade has one element per segment (the
//! fixed root segment included), each in its own, flapped, frame. Along each element the loads
//! are integrated with an n-point Gauss-Legendre rule (settable; by default 2 points without
//! induced inflow and 4 with it, [`AeroParams::quadrature_points`]).
//!
//! **Section velocities.** At each Gauss point the air velocity relative to the blade, `w`,
//! comes from the multibody kinematics (vehicle translation and rotation, rotor spin, flap rate)
//! and a constant wind. In the element frame (x along the span, y in the rotor plane, z normal
//! to the segment) the tangential and normal parts are `U_T = −σ w_y` and `U_P = w_z`, with σ = +1
//! for a counter-clockwise rotor (blade moving +y) and −1 for a clockwise one. The spanwise part
//! is dropped (the usual blade-element assumption). Then
//! `α = α_s + α_i`, `α_i = atan2(U_P, U_T)` (12): air arriving from below raises α. (The
//! arctangent is [`crate::math::arctan::atan2`], within an ulp of libm's and a fraction of its
//! cost.)
//!
//! **Coefficients**, (3)-(4): `C_L = C_L0 + C_Lα α`, `C_D = c_d + k C_L²`. Beyond the stall angle
//! (default 12°) a point is counted as stalled and, by default, its C_L is held at its value at
//! the stall angle (with the sign of α): a continuous "clipped-linear" lift, chosen because a
//! drop in lift would make the right-hand side discontinuous for the integrators, and because
//! the paper's cases should never reach it (a stall count above zero is a warning sign).
//! `aero.post_stall = "viterna"` replaces the clipping by the Viterna-Corrigan polar to ±180°
//! ([`Viterna`]), in which C_D rises past stall and reverse flow is continuous.
//!
//! **Loads per point**, (1)-(2) per unit span: `dL = ½ρ c C_L V² dr`, `dD = ½ρ c C_D V² dr`, with
//! `V² = U_T² + U_P²`. Lift is perpendicular to the relative air in the section plane:
//! `(0, σU_P, U_T)/V` in the element frame. The lift forces are applied at their Gauss points,
//! so their resultant acts at the element's pressure centre.
//!
//! **Drag** is either the paper's moment about the rotor axis (7): `MD = −sgn(Ω) Σ dD · r`, r the
//! radius along the undeflected blade, a pure moment on the rotor; or, beyond the paper, an
//! in-plane force `dD (0, −σU_T, U_P)/V` at each point, which also gives the rotor's H-force.
//!
//! **The models.**
//! - `simple`, (8)-(9): only the rotor's own spin Ω (relative to the structure) and α = α_s;
//!   `V = Ω r` along the undeflected radius; lift along the rotor axis. For one element from e
//!   to R this is exactly (8)-(9) with r_rep0 and r_cp0 of [`representative_radius`] and
//!   [`pressure_centre_radius`], since the quadrature integrates r² and r³ exactly. Without
//!   induced inflow each point's coefficients are fixed, so every load is Ω² (lift) or Ω|Ω|
//!   (drag) times a constant: the sums are taken once, when the model is compiled, and an
//!   evaluation only scales them (the same loads as point by point, to rounding).
//! - `complete`, (10)-(12): the full kinematic velocity and α_i, lift normal to the relative air;
//!   pressure centre and representative point move.
//! - `elastic_complete`, (13)-(14): the complete model on an elastic blade, per segment. It is the
//!   same code as `complete` (which on elastic blades already works per segment); naming it makes
//!   the scenario check that the blades are elastic. The default is `complete`, so a scenario with
//!   rigid blades needs no aero section.
//!
//! **Induced inflow** (beyond the paper, `aero.inflow`; docs/physics.md §3): none by default;
//! `uniform` (momentum theory with Glauert's form, per rotor) and `bemt` (per annulus, with
//! Prandtl's losses) solve for the induced velocity v_i at every evaluation (the `inflow`
//! module); it is air moving down the rotor axis, added to the air each section point sees.
//!
//! **Twist** (`vehicle.blade_twist`): the section pitch θ(r) replaces α_s in α = θ(r) + α_i.
//!
//! **Structure drag**: `TD = −c_TD (v − wind)` at the structure's origin (Section III).
//!
//! No allocation happens in [`Aerodynamics::apply`].

mod ground;
mod inflow;
mod polar;
mod quadrature;

pub use ground::{ground_effect_factor, GroundPlane};
pub use inflow::{prandtl_factor, InflowModel, PittPeters, PrandtlLoss};
pub use polar::{PostStall, Viterna};
pub use quadrature::{gauss_legendre_unit, graded, EndGrading};

use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{check_min, Error, Result};
use crate::math::arctan::atan2_each;
use crate::math::spatial::{Force, Pose};
use crate::multibody::data::Data;
use crate::multibody::system::Loads;
use crate::rotorcraft::layout::{BladeElement, VehicleLayout};
use crate::rotorcraft::vehicle::{BladeStructure, BladeTwist, VehicleParams};

/// Which of the paper's aerodynamic models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AeroModelKind {
    /// No aerodynamic loads at all (for engine comparisons).
    None,
    /// (8)-(9): rotational speed only.
    Simple,
    /// (10)-(12): adds translation and incidence.
    Complete,
    /// (13)-(14): the complete model per segment of elastic blades.
    ElasticComplete,
}

/// How blade drag acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragModel {
    /// The paper's (7): a moment about the rotor axis.
    RotorMoment,
    /// In-plane forces at the section points (gives the H-force too).
    InPlane,
}

/// What the scenario adjusts so that models stay comparable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Calibration {
    /// Nothing: the blade pitch is `vehicle.blade_pitch`.
    #[default]
    None,
    /// The blade pitch α_s is solved so that the hover trim (with this scenario's inflow and
    /// aerodynamic model) is at the paper model's Ω0, the closed form of [`hover_speed`]: a
    /// controller tuned on the paper's model then meets the same hover.
    PitchForOmega0,
}

impl Calibration {
    fn is_none(&self) -> bool {
        *self == Calibration::None
    }
}

/// The induced-drag factor k of (4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum InducedDrag {
    /// k chosen so that the simple model's hover drag moment at Ω0 is this value (N m);
    /// docs/physics.md §2: CDM_0 = 0.0561 N m gives k ≈ 0.255.
    FromHoverMoment(f64),
    /// k given directly.
    Factor(f64),
}

/// The most Gauss-Legendre points an element may have ([`AeroParams::gauss_points`]): an
/// element's per-point scratch lives on the stack, sized by it.
pub const MAX_GAUSS_POINTS: usize = 16;

/// Aerodynamic parameters (docs/physics.md §2 defaults). Every field is optional in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AeroParams {
    /// Model level.
    pub model: AeroModelKind,
    /// Air density ρ (kg/m³).
    pub air_density: f64,
    /// C_L0 of (3).
    pub lift_coefficient_zero: f64,
    /// C_Lα of (3) (1/rad).
    pub lift_slope: f64,
    /// Profile drag c_d of (4).
    pub profile_drag: f64,
    /// Induced-drag factor k of (4).
    pub induced_drag: InducedDrag,
    /// Stall angle (rad), > 0.
    pub stall_angle: f64,
    /// Drag as rotor moment (paper) or in-plane force.
    pub drag_model: DragModel,
    /// Gauss-Legendre points per element, 1..=[`MAX_GAUSS_POINTS`]; when left out,
    /// [`AeroParams::quadrature_points`] chooses (and a serialised scenario leaves it out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_points: Option<usize>,
    /// Structure translational drag coefficient c_TD (N s/m).
    pub structure_drag: f64,
    /// Constant wind in world axes (m/s).
    pub wind: [f64; 3],
    /// Induced inflow (the paper has none). Left out of a serialised scenario when "none", so
    /// the paper's scenarios (and their sweep run ids) are unchanged.
    #[serde(skip_serializing_if = "InflowModel::is_none")]
    pub inflow: InflowModel,
    /// Prandtl's losses for `inflow = "bemt"` (tip and root when left out; refused with any
    /// other inflow, where it would mean nothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prandtl_loss: Option<PrandtlLoss>,
    /// A calibration of the blade pitch (none by default, then left out of a serialised
    /// scenario).
    #[serde(skip_serializing_if = "Calibration::is_none")]
    pub calibrate: Calibration,
    /// The polar beyond stall (clipped by default, then left out of a serialised scenario).
    #[serde(skip_serializing_if = "PostStall::is_clip")]
    pub post_stall: PostStall,
    /// A ground plane for ground effect (none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundPlane>,
}

impl Default for AeroParams {
    fn default() -> Self {
        Self {
            model: AeroModelKind::Complete,
            air_density: 1.225,
            lift_coefficient_zero: 0.0,
            lift_slope: 5.7,
            profile_drag: 0.03,
            induced_drag: InducedDrag::FromHoverMoment(0.0561),
            stall_angle: 12f64.to_radians(),
            drag_model: DragModel::RotorMoment,
            gauss_points: None,
            structure_drag: 0.005,
            wind: [0.0; 3],
            inflow: InflowModel::None,
            prandtl_loss: None,
            calibrate: Calibration::None,
            post_stall: PostStall::Clip,
            ground: None,
        }
    }
}

impl AeroParams {
    /// The Gauss-Legendre points per element: [`AeroParams::gauss_points`] when given, else
    /// 2 without induced inflow, 8 with BEMT and 4 with the other inflows.
    ///
    /// Why these defaults (docs/performance.md, "The quadrature"): without induced inflow a
    /// section's loads along an element are a cubic in the span but for terms in (U_P/U_T)²,
    /// and the 2-point rule integrates a cubic exactly: on every paper scenario and the
    /// hexacopter its flights differ from 16 points' by at most 3.4e-10 m, 1.8e-10 rad and
    /// 8e-11 N m, where 1 point errs by centimetres, and it halves an evaluation's section
    /// points. An induced inflow bends the integrand (v_i/Ωr grows toward the root): 2 points
    /// then differ by up to 1e-5 N m in the torques, 4 points by 2e-8 N m (uniform and
    /// Pitt-Peters). BEMT's annuli are its section points, and Prandtl's loss factor makes its
    /// loads vanish like a square root at the tip and the root cut-out: its points there are
    /// graded ([`graded`]), and 8 of them put the hover speed within 1.4e-5 of its converged
    /// value on the rigid blade (one element, both ends graded) and 2.4e-8 on the paper's
    /// elastic one, where 4 ungraded points erred by 6.5e-3 and 1.9e-3 (4 graded: 1.3e-3 and
    /// 5e-5; 6 graded: 2.0e-4 and 1.0e-6).
    pub fn quadrature_points(&self) -> usize {
        match (self.gauss_points, self.inflow) {
            (Some(n), _) => n,
            (None, InflowModel::None) => 2,
            (None, InflowModel::Bemt) => 8,
            (None, _) => 4,
        }
    }

    /// Checks the values, naming keys under `prefix` (e.g. `aero`).
    pub fn validate(&self, prefix: &str, vehicle: &VehicleParams) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        check_min(key("air_density"), self.air_density, 0.0, false)?;
        check_min(
            key("lift_coefficient_zero"),
            self.lift_coefficient_zero,
            f64::NEG_INFINITY,
            false,
        )?;
        check_min(key("lift_slope"), self.lift_slope, 0.0, false)?;
        check_min(key("profile_drag"), self.profile_drag, 0.0, false)?;
        check_min(key("stall_angle"), self.stall_angle, 0.0, true)?;
        if self.stall_angle >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::OutOfRange {
                key: key("stall_angle"),
                value: self.stall_angle,
                allowed: "it must lie in (0, pi/2) rad".into(),
            });
        }
        check_min(key("structure_drag"), self.structure_drag, 0.0, false)?;
        if let Some(g) = self.ground {
            check_min(key("ground.height"), g.height, f64::NEG_INFINITY, false)?;
        }
        for (i, w) in self.wind.iter().enumerate() {
            check_min(key(&format!("wind[{i}]")), *w, f64::NEG_INFINITY, false)?;
        }
        if !(1..=MAX_GAUSS_POINTS).contains(&self.quadrature_points()) {
            return Err(Error::OutOfRange {
                key: key("gauss_points"),
                value: self.quadrature_points() as f64,
                allowed: format!("it must be an integer from 1 to {MAX_GAUSS_POINTS}"),
            });
        }
        match self.induced_drag {
            InducedDrag::FromHoverMoment(m) => {
                check_min(key("induced_drag.from_hover_moment"), m, 0.0, true)?;
                let omega0 = hover_speed(self, vehicle);
                // Without a hover (no weight, air or lift) k is undefined; the scenario's hover
                // check names the cause instead.
                let k = self.induced_drag_factor(vehicle);
                if omega0 > 0.0 && omega0.is_finite() && k < 0.0 {
                    let profile = self.profile_drag * self.hover_moment_per_cd(vehicle);
                    let mass = vehicle.total_mass();
                    return Err(Error::OutOfRange {
                        key: key("induced_drag.from_hover_moment"),
                        value: m,
                        allowed: format!(
                            "at this vehicle's hover speed Omega0 = {omega0:.1} rad/s (set by its total mass {mass:.3} kg, gravity and blades) the profile drag alone gives a hover drag moment of {profile:.4e} N m, more than this, so the induced-drag factor k would be {k:.4} < 0; set from_hover_moment above {profile:.4e} N m, or give aero.induced_drag = {{ factor = ... }} (the default 0.0561 N m is the paper's CDM_0, for the paper's vehicle)"
                        ),
                    });
                }
            }
            InducedDrag::Factor(k) => check_min(key("induced_drag.factor"), k, 0.0, false)?,
        }
        if let (Some(loss), false) = (self.prandtl_loss, self.inflow == InflowModel::Bemt) {
            return Err(Error::NotAllowed {
                key: key("prandtl_loss"),
                value: format!("\"{}\"", loss.name()),
                allowed: format!(
                    "Prandtl's losses belong to blade-element momentum theory; set aero.inflow = \"bemt\" with it, or leave it out (aero.inflow is \"{}\" here)",
                    self.inflow.name()
                ),
            });
        }
        if self.model == AeroModelKind::ElasticComplete
            && vehicle.blade_structure == BladeStructure::Rigid
        {
            return Err(Error::NotAllowed {
                key: key("model"),
                value: "\"elastic_complete\"".into(),
                allowed: "it needs elastic blades (vehicle.blade_structure = { type = \"elastic\", ... }); use \"complete\" for rigid blades".into(),
            });
        }
        Ok(())
    }

    /// C_L at the structural angle of attack, `C_L(α_s)`.
    pub fn hover_lift_coefficient(&self, vehicle: &VehicleParams) -> f64 {
        self.lift_coefficient_zero + self.lift_slope * vehicle.blade_pitch
    }

    /// The hover drag moment per unit C_D: `B ½ρ S r_cp0 (r_rep0 Ω0)²` (N m).
    fn hover_moment_per_cd(&self, vehicle: &VehicleParams) -> f64 {
        let (e, r) = blade_span(vehicle);
        let omega0 = hover_speed(self, vehicle);
        vehicle.blade_count as f64
            * 0.5
            * self.air_density
            * vehicle.blade_chord
            * (r.powi(4) - e.powi(4))
            / 4.0
            * omega0
            * omega0
    }

    /// The induced-drag factor k of (4).
    pub fn induced_drag_factor(&self, vehicle: &VehicleParams) -> f64 {
        match self.induced_drag {
            InducedDrag::Factor(k) => k,
            InducedDrag::FromHoverMoment(m) => {
                let cl = self.hover_lift_coefficient(vehicle);
                (m / self.hover_moment_per_cd(vehicle) - self.profile_drag) / (cl * cl)
            }
        }
    }
}

/// Root and tip radius (e, R) of the blades.
fn blade_span(vehicle: &VehicleParams) -> (f64, f64) {
    (
        vehicle.blade_root_radius,
        vehicle.blade_root_radius + vehicle.blade_length,
    )
}

/// The representative radius r_rep0 = √((R³ − e³) / (3(R − e))): a uniform lift at r_rep0's
/// speed equals the integrated lift ∝ r² (docs/physics.md §2; 0.08737 m for the paper).
pub fn representative_radius(e: f64, r: f64) -> f64 {
    ((r.powi(3) - e.powi(3)) / (3.0 * (r - e))).sqrt()
}

/// The pressure centre r_cp0 = ¾ (R⁴ − e⁴)/(R³ − e³) of a lift ∝ r² (0.09409 m for the paper).
pub fn pressure_centre_radius(e: f64, r: f64) -> f64 {
    0.75 * (r.powi(4) - e.powi(4)) / (r.powi(3) - e.powi(3))
}

/// The hover speed Ω0 (rad/s) of the simple model: N·B·½ρ S C_L(α_s) (r_rep0 Ω0)² = M g.
pub fn hover_speed(aero: &AeroParams, vehicle: &VehicleParams) -> f64 {
    let (e, r) = blade_span(vehicle);
    let s = vehicle.blade_chord * vehicle.blade_length;
    let per_unit = (vehicle.rotor_count * vehicle.blade_count) as f64
        * 0.5
        * aero.air_density
        * s
        * aero.hover_lift_coefficient(vehicle)
        * representative_radius(e, r).powi(2);
    (vehicle.total_mass() * vehicle.gravity / per_unit).sqrt()
}

/// The simple model's drag moment per rotor at Ω0, (9) = CDM_0 of (33) (N m).
pub fn hover_drag_moment(aero: &AeroParams, vehicle: &VehicleParams) -> f64 {
    let cl = aero.hover_lift_coefficient(vehicle);
    let cd = aero.profile_drag + aero.induced_drag_factor(vehicle) * cl * cl;
    cd * aero.hover_moment_per_cd(vehicle)
}

/// The compiled aerodynamics of one vehicle: elements, rule, coefficients. Immutable, shared.
#[derive(Clone, Debug)]
pub struct Aerodynamics {
    params: AeroParams,
    induced_drag: f64,
    chord: f64,
    pitch: f64,
    twist: BladeTwist,
    layout: VehicleLayout,
    rule: Vec<(f64, f64)>,
    /// e, the root radius.
    root_radius: f64,
    /// R = e + l_b, the radius of the momentum disc.
    tip_radius: f64,
    /// The Viterna post-stall polar, with C_D,max = 1.11 + 0.018 AR, AR = l_b / c (at most 50).
    viterna: Viterna,
    /// Index of each blade's first section point in the per-point buffers of [`AeroOutput`]
    /// (points run element by element, root first, Gauss point by Gauss point).
    point_offset: Vec<usize>,
    /// Section points per blade (the same on every blade: the builder makes them alike).
    points_per_blade: usize,
    /// Each section point's element, as an index into the per-element buffers.
    point_element: Vec<usize>,
    /// Each section point's place and pitch, in the per-point buffers' order.
    stations: Stations,
    /// The blades of each rotor, as indices into the layout's blades.
    rotor_blades: Vec<Vec<usize>>,
    /// The simple model without inflow as constants, one per element (blade by blade, root to
    /// tip, as [`AeroOutput`]'s element order); empty for every other model and inflow.
    simple_elements: Vec<SimpleElement>,
    /// Those of the simple elements that their hubs carry, summed rotor by rotor (one per
    /// rotor; empty where `simple_elements` is).
    rotor_hubs: Vec<RotorHub>,
    /// Whether the hubs carry every element (rigid blades under the simple model): then no
    /// element is left to evaluate one by one.
    hubs_carry_all: bool,
}

/// Per-step aerodynamic results, preallocated (for logs and metrics).
#[derive(Clone, Debug, Default)]
pub struct AeroOutput {
    /// Lift on each blade (N), index `rotor * B + blade`.
    pub blade_lift: Vec<f64>,
    /// Drag on each blade (N).
    pub blade_drag: Vec<f64>,
    /// Each blade's Σ dL r and Σ dL α (N m, N rad), whose ratios to its lift are read by
    /// [`AeroOutput::blade_pressure_centres`] and [`AeroOutput::blade_alphas`].
    ///
    /// Why the sums and not the ratios: the ratios are read only where a tick is logged, and
    /// two divisions per blade at every integrator stage were a fiftieth of a rigid run.
    blade_lift_r: Vec<f64>,
    blade_lift_alpha: Vec<f64>,
    /// Thrust of each rotor along its axis (N).
    pub rotor_thrust: Vec<f64>,
    /// Aerodynamic drag moment on each rotor about +Z of its axis (N m).
    pub rotor_drag_moment: Vec<f64>,
    /// Moment of the blades' lift forces about each rotor's axis (+Z, N m): the induced torque
    /// (in hover with uniform inflow, Ω times it is −T v_i) and the torque of the incidence
    /// the vehicle's motion causes.
    pub rotor_lift_moment: Vec<f64>,
    /// Induced velocity through each rotor disc, along −axis (m/s); 0 without inflow. With
    /// BEMT the area-weighted mean over the annuli the blades sweep.
    pub rotor_inflow: Vec<f64>,
    /// Induced velocity at every section point (m/s; see [`Aerodynamics`]'s point order): the
    /// inflow the loads used, and the next evaluation's starting guess.
    pub point_inflow: Vec<f64>,
    /// Each section point's thrust along its rotor's axis (N), for the Pitt-Peters forcing.
    pub point_thrust: Vec<f64>,
    /// The rates of the Pitt-Peters states, three per rotor (m/s²; empty for other inflows).
    pub inflow_rate: Vec<f64>,
    /// Pitt-Peters' forcing moments, two per rotor: the thrust's first moments over the disc
    /// Σ dT x/R and Σ dT y/R (N; structure axes from the hub; empty for other inflows).
    pub rotor_disc_moment: Vec<f64>,
    /// Section points beyond the stall angle in this evaluation.
    pub stalled_points: usize,
    /// All section points evaluated.
    pub total_points: usize,
    /// The inflow solve's scratch: each point's air as an affine function of its inflow, and
    /// each element's frame quantities (index blade · elements per blade + element), which the
    /// loads then reuse.
    points: Vec<inflow::PointAir>,
    elements: Vec<ElementAir>,
    /// Every point's incidence (scratch of [`Aerodynamics::all_incidences`]).
    incidence: Incidences,
}

impl AeroOutput {
    /// Each blade's lift-weighted pressure-centre radius (m, along the undeflected blade),
    /// blade by blade (index `rotor * B + blade`).
    pub fn blade_pressure_centres(&self) -> impl Iterator<Item = f64> + '_ {
        lift_weighted(&self.blade_lift_r, &self.blade_lift)
    }

    /// Each blade's lift-weighted mean angle of attack (rad), blade by blade.
    pub fn blade_alphas(&self) -> impl Iterator<Item = f64> + '_ {
        lift_weighted(&self.blade_lift_alpha, &self.blade_lift)
    }
}

/// Each `sum / lift`, or the sum itself where the lift is exactly zero.
fn lift_weighted<'a>(sums: &'a [f64], lift: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    sums.iter()
        .zip(lift)
        .map(|(&s, &l)| if l != 0.0 { s / l } else { s })
}

impl Aerodynamics {
    /// Compiles the aerodynamics of `vehicle`, laid out as `layout`.
    pub fn new(
        layout: &VehicleLayout,
        vehicle: &VehicleParams,
        params: &AeroParams,
    ) -> Result<Self> {
        params.validate("aero", vehicle)?;
        let rule = gauss_legendre_unit(params.quadrature_points());
        let counts: Vec<usize> = layout
            .blades
            .iter()
            .map(|b| b.elements.len() * rule.len())
            .collect();
        let points_per_blade = counts.first().copied().unwrap_or(0);
        let points_per_element = rule.len();
        if counts.iter().any(|&c| c != points_per_blade) {
            return Err(Error::NotAllowed {
                key: "vehicle.blade_structure".into(),
                value: format!("{counts:?} section points per blade"),
                allowed: "every blade must have the same elements (the annuli of the inflow models are shared by a rotor's blades)".into(),
            });
        }
        let mut rotor_blades = vec![Vec::new(); layout.rotors.len()];
        for (slot, b) in layout.blades.iter().enumerate() {
            rotor_blades[b.rotor].push(slot);
        }
        let (e, tip) = blade_span(vehicle);
        let induced_drag = params.induced_drag_factor(vehicle);
        let mut aero = Self {
            params: params.clone(),
            induced_drag,
            chord: vehicle.blade_chord,
            pitch: vehicle.blade_pitch,
            twist: vehicle.blade_twist,
            layout: layout.clone(),
            rule,
            root_radius: e,
            tip_radius: tip,
            viterna: Viterna::new(
                params.lift_coefficient_zero,
                params.lift_slope,
                params.profile_drag,
                induced_drag,
                params.stall_angle,
                1.11 + 0.018 * (vehicle.blade_length / vehicle.blade_chord).min(50.0),
            ),
            point_offset: (0..layout.blades.len())
                .map(|k| k * points_per_blade)
                .collect(),
            points_per_blade,
            point_element: (0..layout.blades.len() * points_per_blade)
                .map(|p| p / points_per_element)
                .collect(),
            stations: Stations::default(),
            rotor_blades,
            simple_elements: Vec::new(),
            rotor_hubs: Vec::new(),
            hubs_carry_all: false,
        };
        for el in layout.blades.iter().flat_map(|b| &b.elements) {
            for (x, w) in graded(&aero.rule, aero.end_grading(el)) {
                let s = x * el.length;
                let r = el.r_root + s;
                aero.stations.span.push(s);
                aero.stations.radius.push(r);
                aero.stations.pitch.push(aero.pitch_at(r));
                aero.stations.weight.push(w);
            }
        }
        if params.model == AeroModelKind::Simple && params.inflow == InflowModel::None {
            aero.simple_elements = layout
                .blades
                .iter()
                .flat_map(|b| {
                    let hub = layout.rotors[b.rotor].body;
                    b.elements.iter().map(move |el| (el, hub))
                })
                .enumerate()
                .map(|(index, (el, hub))| {
                    SimpleElement::new(&aero, el, index * aero.rule.len(), hub)
                })
                .collect();
            aero.rotor_hubs = RotorHub::sum(&aero);
            aero.hubs_carry_all = aero.simple_elements.iter().all(|s| s.hub.is_some());
        }
        Ok(aero)
    }

    /// Which ends of element `el` BEMT's Prandtl loss factor vanishes at, like √(distance):
    /// the blade's tip for the tip loss, its root cut-out for the root loss. Its section
    /// points there are graded ([`graded`]); every other element's, and every element of the
    /// other inflow models (whose loads are smooth along the span), keep the Gauss-Legendre
    /// rule.
    fn end_grading(&self, el: &BladeElement) -> EndGrading {
        if self.params.inflow != InflowModel::Bemt {
            return EndGrading::None;
        }
        let loss = self.params.prandtl_loss.unwrap_or_default();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * self.tip_radius;
        let outer = loss != PrandtlLoss::None && near(el.r_root + el.length, self.tip_radius);
        let inner = loss == PrandtlLoss::TipAndRoot && near(el.r_root, self.root_radius);
        match (inner, outer) {
            (false, false) => EndGrading::None,
            (false, true) => EndGrading::Outer,
            (true, false) => EndGrading::Inner,
            (true, true) => EndGrading::Both,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &AeroParams {
        &self.params
    }

    /// The induced-drag factor k in use.
    pub fn induced_drag_factor(&self) -> f64 {
        self.induced_drag
    }

    /// Output buffers sized for this vehicle.
    fn output_buffers(&self) -> AeroOutput {
        let nb = self.layout.blades.len();
        let nr = self.layout.rotors.len();
        let np = nb * self.points_per_blade;
        AeroOutput {
            blade_lift: vec![0.0; nb],
            blade_drag: vec![0.0; nb],
            blade_lift_r: vec![0.0; nb],
            blade_lift_alpha: vec![0.0; nb],
            rotor_thrust: vec![0.0; nr],
            rotor_drag_moment: vec![0.0; nr],
            rotor_lift_moment: vec![0.0; nr],
            rotor_inflow: vec![0.0; nr],
            point_inflow: vec![0.0; np],
            point_thrust: vec![0.0; np],
            inflow_rate: vec![0.0; self.aux_states()],
            rotor_disc_moment: vec![0.0; 2 * self.aux_states() / 3],
            stalled_points: 0,
            total_points: 0,
            points: vec![inflow::PointAir::default(); np],
            elements: vec![ElementAir::default(); np / self.rule.len().max(1)],
            incidence: Incidences {
                u_t: vec![0.0; np],
                u_p: vec![0.0; np],
                alpha: vec![0.0; np],
            },
        }
    }

    /// The inflow states ([`Loads::aux_len`]) at rest on a hover whose rotors have induced
    /// velocities `rotor_inflow` (a trim's): Pitt-Peters' mean states there, gradients zero.
    pub fn hover_states(&self, rotor_inflow: &[f64]) -> DVector<f64> {
        let mut z = DVector::zeros(self.aux_states());
        if self.params.inflow == InflowModel::PittPeters {
            for (r, vi) in rotor_inflow.iter().enumerate() {
                z[3 * r] = *vi;
            }
        }
        z
    }

    /// Each rotor's drag moment (N m, about +Z of its axis) with the rotors at `speeds`
    /// (rad/s, one per rotor), when the model makes it a function of the spin alone: the
    /// simple model without induced inflow and with the paper's rotor-moment drag (7), where it
    /// is −Ω|Ω| Σ q_w r³ C_D over the rotor's section points, whatever the vehicle's state. The
    /// same sums in the same order as [`Loads::apply`], so the same bits. None for every other
    /// model.
    pub fn spin_only_drag_moments(&self, speeds: &[f64]) -> Option<Vec<f64>> {
        if self.simple_elements.is_empty() || self.params.drag_model != DragModel::RotorMoment {
            return None;
        }
        // The hubs' sums first, then the other elements blade by blade, as `apply_loads`.
        let mut moments: Vec<f64> = (self.rotor_hubs.iter().zip(speeds))
            .map(|(hub, omega)| 0.0 + hub.drag_moment * (omega * omega.abs()))
            .collect();
        let mut elements = self.simple_elements.iter();
        for blade in &self.layout.blades {
            let omega = speeds[blade.rotor];
            for (_, simple) in blade.elements.iter().zip(elements.by_ref()) {
                if simple.hub.is_none() {
                    moments[blade.rotor] += -(omega * omega.abs()) * simple.drag_r;
                }
            }
        }
        Some(moments)
    }

    /// How many inflow states the model carries: three per rotor for Pitt-Peters (none without
    /// aerodynamic loads, where they would mean nothing).
    fn aux_states(&self) -> usize {
        if self.params.inflow == InflowModel::PittPeters && self.params.model != AeroModelKind::None
        {
            3 * self.layout.rotors.len()
        } else {
            0
        }
    }

    /// The blade pitch θ(r) at radius r (α_s without twist).
    #[inline]
    fn pitch_at(&self, r: f64) -> f64 {
        self.twist
            .pitch_at(self.pitch, r, self.root_radius, self.tip_radius)
    }

    /// Lift and drag coefficients at α, and whether α is beyond stall.
    #[inline]
    fn coefficients(&self, alpha: f64) -> (f64, f64, bool) {
        let p = &self.params;
        let stalled = alpha.abs() > p.stall_angle;
        if p.post_stall == PostStall::Viterna {
            let (cl, cd) = self.viterna.coefficients(alpha);
            return (cl, cd, stalled);
        }
        let a = if stalled {
            p.stall_angle.copysign(alpha)
        } else {
            alpha
        };
        let cl = p.lift_coefficient_zero + p.lift_slope * a;
        (cl, p.profile_drag + self.induced_drag * cl * cl, stalled)
    }

    /// Adds the aerodynamic wrenches to [`Data::f_ext`] for the state whose kinematics are in
    /// `data` (after [`crate::multibody::forces::apply_force_elements`]), and fills `out`.
    fn apply_loads(&self, data: &mut Data, v: &DVector<f64>, aux: &[f64], out: &mut AeroOutput) {
        let p = &self.params;
        let wind = Vector3::from(p.wind);
        // Structure drag at the structure's origin.
        let s = self.layout.structure.body;
        let wind_s = data.world_from_body[s].rot.transpose() * wind;
        data.f_ext[s] += Force::new(
            Vector3::zeros(),
            -p.structure_drag * (data.vel[s].lin - wind_s),
        );
        if p.model == AeroModelKind::None {
            // Without rotor aerodynamics nothing writes `out`: it keeps the zeros it was made
            // with ([`Loads::output`]), and clearing its seven buffers at every stage was a
            // call to `memset` each.
            return;
        }
        out.blade_lift.fill(0.0);
        out.blade_drag.fill(0.0);
        out.blade_lift_r.fill(0.0);
        out.blade_lift_alpha.fill(0.0);
        out.rotor_thrust.fill(0.0);
        out.rotor_drag_moment.fill(0.0);
        out.rotor_lift_moment.fill(0.0);
        out.stalled_points = 0;
        out.total_points = 0;
        self.solve_inflow(data, v, aux, out);
        // The point inflow (and the quasi-steady solves' point air) is read while `out` takes
        // the loads: moved out and back, no copy.
        let point_inflow = std::mem::take(&mut out.point_inflow);
        let points = std::mem::take(&mut out.points);
        let mut elements = std::mem::take(&mut out.elements);
        let solved = matches!(p.inflow, InflowModel::Uniform | InflowModel::Bemt);
        if self.simple_elements.is_empty() {
            // Every element's loads are point sums: every point's incidence first.
            let solved_points = solved.then_some(&points[..]);
            let scratch = (&mut elements[..], &mut out.incidence);
            self.all_incidences(data, v, (&point_inflow, solved_points), scratch);
        }
        for (r, hub) in self.rotor_hubs.iter().enumerate() {
            let lift_factor = self.ground_factor(data, r);
            hub.apply(r, data, v[self.layout.rotors[r].idx_v], lift_factor, out);
        }
        let blades = match self.hubs_carry_all {
            true => &[][..],
            false => &self.layout.blades[..],
        };
        for (slot, blade) in blades.iter().enumerate() {
            let ground = self.ground_factor(data, blade.rotor);
            let n = self.rule.len();
            for (k, el) in blade.elements.iter().enumerate() {
                let first = self.point_offset[slot] + k * n;
                // The element's index in the per-element buffers (elements run as points do).
                let index = slot * blade.elements.len() + k;
                if self
                    .simple_elements
                    .get(index)
                    .is_some_and(|s| s.hub.is_some())
                {
                    continue; // in its rotor's hub sums, above
                }
                let vi = &point_inflow[first..first + n];
                self.element(
                    data,
                    v,
                    (slot, index, first),
                    el,
                    (vi, &elements),
                    ground,
                    out,
                );
            }
        }
        out.point_inflow = point_inflow;
        out.points = points;
        out.elements = elements;
        if p.inflow == InflowModel::PittPeters {
            self.pitt_peters_rates(data, aux, out);
        }
    }

    /// The ground effect's lift factor on rotor `r` at its hub's height (1 without a ground).
    #[inline]
    fn ground_factor(&self, data: &Data, r: usize) -> f64 {
        match self.params.ground {
            None => 1.0,
            Some(g) => {
                let hub = data.world_from_body[self.layout.rotors[r].body].pos;
                ground_effect_factor(hub.z - g.height, self.tip_radius)
            }
        }
    }

    /// The element's frame quantities every section point uses: the relative air at its root
    /// and its rate along the span (element axes, `w(s) = a − b s`; zero for the simple model,
    /// which does not use them), the rotor axis in the
    /// element's axes, and the rotor's signed spin.
    ///
    /// Inlined into its callers, which store the result in their buffers: returned from a call,
    /// it was written to the stack piecewise and read back as whole vectors, a store-forwarding
    /// stall on every element (an eighth of `all_incidences`' time in the profile).
    #[inline(always)]
    fn element_air(
        &self,
        data: &Data,
        v: &DVector<f64>,
        slot: usize,
        el: &BladeElement,
    ) -> ElementAir {
        let blade = &self.layout.blades[slot];
        let rotor = &self.layout.rotors[blade.rotor];
        let e = &el.body_from_element;
        let body_w = &data.world_from_body[el.body];
        // The rotor's z axis in world axes: its rotation's last column (the product with e_z
        // without its products by zero).
        let axis_w = data.world_from_body[rotor.body].rot.column(2).into_owned();
        // Rotor axis in carrier-body axes (the simple model's lift direction).
        let axis_b = body_w.rot.transpose() * axis_w;
        // The simple model sees its rotor's speed alone: it needs no relative air.
        let (a, b) = if self.params.model == AeroModelKind::Simple {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            let vb = data.vel[el.body];
            let x_hat = e.rot.column(0).into_owned();
            // In still air (the default) the wind's term is a zero, not a product with one.
            let wind_b = match self.params.wind {
                [0.0, 0.0, 0.0] => Vector3::zeros(),
                wind => body_w.rot.transpose() * Vector3::from(wind),
            };
            (
                e.rot.transpose() * (wind_b - vb.lin - vb.ang.cross(&e.pos)),
                e.rot.transpose() * vb.ang.cross(&x_hat),
            )
        };
        ElementAir {
            a,
            b,
            axis_b,
            // The induced velocity is air moving down the rotor axis: in element axes it adds
            // −n v_i to the relative air.
            axis_e: e.rot.transpose() * axis_b,
            sigma: rotor.spin_sign,
            omega: v[rotor.idx_v],
        }
    }

    /// The loads of one element `el` of blade `slot` (`index` in the per-element buffers, its
    /// first section point `first` in the per-point buffers), its section points in induced
    /// velocities `vi` (m/s down the rotor axis, one per Gauss point), with lift multiplied by
    /// `lift_factor` (ground effect): its point forces summed into one wrench on the carrier
    /// body, its drag moment on the hub, and its share of `out`. Where the loads are point sums,
    /// `elements` holds every element's air and `out` every point's incidence
    /// ([`Aerodynamics::all_incidences`]). Not for the simple model's hub elements, which
    /// their [`RotorHub`] carries.
    #[allow(clippy::too_many_arguments)]
    fn element(
        &self,
        data: &mut Data,
        v: &DVector<f64>,
        (slot, index, first): (usize, usize, usize),
        el: &BladeElement,
        (vi, elements): (&[f64], &[ElementAir]),
        lift_factor: f64,
        out: &mut AeroOutput,
    ) {
        let blade = &self.layout.blades[slot];
        let rotor = &self.layout.rotors[blade.rotor];
        let n = self.rule.len();
        let point_thrust = &mut out.point_thrust[first..first + n];
        let simple = self.simple_elements.get(index);
        let air = match simple {
            Some(_) => self.element_air(data, v, slot, el),
            None => elements[index],
        };
        let frame = ElementFrame {
            e: &el.body_from_element,
            x_hat: el.body_from_element.rot.column(0).into_owned(),
            body_w: &data.world_from_body[el.body],
            rotor_w: &data.world_from_body[rotor.body],
        };
        let sums = match simple {
            Some(simple) => {
                let mut sums = simple.scaled(air.omega, &air.axis_e, lift_factor, point_thrust);
                if self.params.drag_model == DragModel::InPlane {
                    sums.drag_moment = frame.in_plane_drag_moment(&sums);
                }
                sums
            }
            None => self.point_sums(
                el,
                first,
                &air,
                &frame,
                vi,
                lift_factor,
                (point_thrust, &out.incidence),
            ),
        };
        // The element is straight and rigid: a point s along it is p(s) = p₀ + x̂ s, so the
        // wrench of the point forces is Σ F about p₀ plus x̂ × Σ s F. The sums are in element
        // axes, where the complete models' lift has no spanwise part, and are turned to body
        // axes once.
        let (e, x_hat, body_w, rotor_w) = (frame.e, &frame.x_hat, frame.body_w, frame.rotor_w);
        let (lift_sum, lift_s_sum) = (e.rot * sums.lift_f, e.rot * sums.lift_fs);
        let (f_sum, fs_sum) = match self.params.drag_model {
            DragModel::RotorMoment => (lift_sum, lift_s_sum),
            DragModel::InPlane => (
                lift_sum + e.rot * sums.drag_f,
                lift_s_sum + e.rot * sums.drag_fs,
            ),
        };
        // The lift's moment about the rotor axis, from its resultant about the carrier body's
        // origin (as the wrench below) moved to the hub.
        let hub_b = body_w.rot.transpose() * (rotor_w.pos - body_w.pos);
        let lift_moment = air
            .axis_b
            .dot(&(e.pos.cross(&lift_sum) + x_hat.cross(&lift_s_sum) - hub_b.cross(&lift_sum)));
        let wrench = Force::new(e.pos.cross(&f_sum) + x_hat.cross(&fs_sum), f_sum);
        data.f_ext[el.body] += wrench;
        self.finish_element(data, out, slot, &sums, lift_moment);
    }

    /// The paper's drag moment (7) on the hub, and one element's sums, with its lift's moment
    /// about the rotor axis, into `out`.
    #[inline(always)]
    fn finish_element(
        &self,
        data: &mut Data,
        out: &mut AeroOutput,
        slot: usize,
        sums: &ElementSums,
        lift_moment: f64,
    ) {
        let rotor = self.layout.blades[slot].rotor;
        if self.params.drag_model == DragModel::RotorMoment {
            data.f_ext[self.layout.rotors[rotor].body] +=
                Force::new(Vector3::new(0.0, 0.0, sums.drag_moment), Vector3::zeros());
        }
        out.stalled_points += sums.stalled_points;
        out.total_points += self.rule.len();
        out.rotor_thrust[rotor] += sums.thrust;
        out.rotor_drag_moment[rotor] += sums.drag_moment;
        out.rotor_lift_moment[rotor] += lift_moment;
        out.blade_lift[slot] += sums.lift;
        out.blade_drag[slot] += sums.drag;
        out.blade_lift_r[slot] += sums.lift_r;
        out.blade_lift_alpha[slot] += sums.lift_alpha;
    }

    /// The sums of one element's section points, whose first is `first`, point by point at
    /// their incidences in `incidence`: the general case (any model, any inflow). Writes each
    /// point's thrust into `point_thrust`.
    #[allow(clippy::too_many_arguments)]
    fn point_sums(
        &self,
        el: &BladeElement,
        first: usize,
        air: &ElementAir,
        frame: &ElementFrame,
        vi: &[f64],
        lift_factor: f64,
        (point_thrust, incidence): (&mut [f64], &Incidences),
    ) -> ElementSums {
        let p = &self.params;
        let &ElementAir {
            axis_e,
            sigma,
            omega,
            ..
        } = air;
        let mut sums = ElementSums::default();
        let points = self.element_points(first, vi.len(), incidence);
        for (((place, (u_t, u_p, alpha)), &vi), thrust) in points.zip(vi).zip(point_thrust) {
            let Section {
                s: s_pt,
                r,
                v2,
                cl,
                cd,
                q_w,
                dl,
                dd,
                stalled,
            } = self.section(el, place, (u_t, u_p, alpha), lift_factor);
            sums.stalled_points += stalled as usize;
            // The simple model without inflow needs no V (lift along the axis, drag in-plane): a
            // square root per point saved on its hot path.
            let axis_only = p.model == AeroModelKind::Simple && vi == 0.0;
            // |V|, so that dL (U_P, U_T)/V = q_w C_L |V| (U_P, U_T): no division per point.
            let speed = if axis_only { 0.0 } else { v2.sqrt() };
            let k = q_w * cl * lift_factor * speed;
            let lift_e = match p.model {
                AeroModelKind::Simple if vi == 0.0 => axis_e * dl,
                AeroModelKind::Simple => {
                    Vector3::new(0.0, sigma * u_p * k, 0.0) + axis_e * (u_t * k)
                }
                _ => Vector3::new(0.0, sigma * u_p * k, u_t * k),
            };
            *thrust = axis_e.dot(&lift_e);
            sums.thrust += *thrust;
            match p.drag_model {
                DragModel::RotorMoment => sums.drag_moment += rotor_moment_drag(omega, dd, r),
                DragModel::InPlane => {
                    let drag_e = if axis_only {
                        Vector3::new(0.0, -omega.signum() * dd, 0.0)
                    } else {
                        Vector3::new(0.0, -sigma * u_t, u_p) * (q_w * cd * speed)
                    };
                    let (lever_w, drag_w) = frame.lever_and_force(&drag_e, s_pt);
                    sums.drag_moment += frame.rotor_axis().dot(&lever_w.cross(&drag_w));
                    sums.drag_f += drag_e;
                    sums.drag_fs += drag_e * s_pt;
                }
            }
            sums.lift_f += lift_e;
            sums.lift_fs += lift_e * s_pt;
            sums.lift += dl;
            sums.drag += dd;
            sums.lift_r += dl * r;
            sums.lift_alpha += dl * alpha;
        }
        sums
    }

    /// Every section point's (U_T, U_P, α) into `inc` and every element's air into
    /// `elements`, for the point-by-point sums, at the state whose kinematics are in `data`,
    /// in the points' induced velocities `vi`; where the inflow solve has just made the
    /// elements' and points' air (`solved`), the angles from its point air.
    ///
    /// All the vehicle's points at once, and in three loops: the points' velocities element by
    /// element, then every point's arctangent in one loop of its own ([`atan2_each`]), then
    /// the pitch. The arctangent is the largest single cost of an evaluation of the complete
    /// models and each one a chain of dependent operations: one element's few points (2 by
    /// default) left the chains waiting on each other, where the whole vehicle's (48 for the
    /// paper's elastic blades) run side by side in the vector lanes. The velocity loops are
    /// branch-free over the points (the model and inflow chosen before them), so that they
    /// store what the arctangents load in the same widths. Each point's arithmetic is what it
    /// was point by point.
    fn all_incidences(
        &self,
        data: &Data,
        v: &DVector<f64>,
        (vi, solved): (&[f64], Option<&[inflow::PointAir]>),
        (elements, inc): (&mut [ElementAir], &mut Incidences),
    ) {
        if let Some(air) = solved {
            // The angle from the solve's point air, which has its full atan2 already.
            for (i, (air, &vi)) in air.iter().zip(vi).enumerate() {
                (inc.u_t[i], inc.u_p[i], inc.alpha[i]) = air.at(vi);
            }
            return;
        }
        let st = &self.stations;
        let carried = self
            .layout
            .blades
            .iter()
            .enumerate()
            .flat_map(|(slot, blade)| blade.elements.iter().map(move |el| (slot, el)));
        for (air, (slot, el)) in elements.iter_mut().zip(carried) {
            *air = self.element_air(data, v, slot, el);
        }
        // Then every point from its element's air, in one loop over the vehicle's points (its
        // element's index precomputed): element by element, the loops of two points cost more
        // in their set-up than in their arithmetic.
        let points = (inc.u_t.iter_mut().zip(inc.u_p.iter_mut()))
            .zip(self.point_element.iter().map(|&e| &elements[e]))
            .zip(st.span.iter().zip(&st.radius).zip(vi));
        if self.params.model == AeroModelKind::Simple {
            // The simple model sees the rotor's own speed and the induced velocity.
            for (((u_t, u_p), air), ((_, &radius), &vi)) in points {
                *u_t = air.omega.abs() * radius;
                *u_p = -vi * air.axis_e.z;
            }
        } else if self.params.inflow == InflowModel::None {
            // The relative air in element axes, w(s) = a − b s.
            for (((u_t, u_p), air), ((&span, _), _)) in points {
                *u_t = -air.sigma * (air.a.y - air.b.y * span);
                *u_p = air.a.z - air.b.z * span;
            }
        } else {
            // The induced velocity is air moving down the rotor axis: −n v_i more.
            for (((u_t, u_p), air), ((&span, _), &vi)) in points {
                *u_t = -air.sigma * (air.a.y - air.b.y * span - air.axis_e.y * vi);
                *u_p = air.a.z - air.b.z * span - air.axis_e.z * vi;
            }
        }
        atan2_each(&inc.u_p, &inc.u_t, &mut inc.alpha);
        for (alpha, pitch) in inc.alpha.iter_mut().zip(&st.pitch) {
            *alpha += pitch;
        }
    }

    /// The `n` section points of one element from `first` in the per-point buffers: each
    /// one's station (span position, radius, quadrature weight) and incidence `(U_T, U_P, α)`
    /// from `incidence`, the element's slices taken once (indexing the buffers point by point
    /// was a bounds check per quantity and point).
    #[inline]
    fn element_points<'a>(
        &'a self,
        first: usize,
        n: usize,
        incidence: &'a Incidences,
    ) -> impl Iterator<Item = ((f64, f64, f64), (f64, f64, f64))> + 'a {
        let range = first..first + n;
        let st = &self.stations;
        let places = (st.span[range.clone()].iter())
            .zip(&st.radius[range.clone()])
            .zip(&st.weight[range.clone()])
            .map(|((&s, &r), &w)| (s, r, w));
        let angles = (incidence.u_t[range.clone()].iter())
            .zip(&incidence.u_p[range.clone()])
            .zip(&incidence.alpha[range])
            .map(|((&u_t, &u_p), &alpha)| (u_t, u_p, alpha));
        places.zip(angles)
    }

    /// The section quantities of a section point of element `el` at span position `s`,
    /// radius `r` and quadrature weight `w` (its station's) and incidence `(U_T, U_P, α)`,
    /// with lift multiplied by `lift_factor`: (1)-(4) at one point.
    #[inline]
    fn section(
        &self,
        el: &BladeElement,
        (s, r, w): (f64, f64, f64),
        (u_t, u_p, alpha): (f64, f64, f64),
        lift_factor: f64,
    ) -> Section {
        let v2 = u_t * u_t + u_p * u_p;
        let (cl, cd, stalled) = self.coefficients(alpha);
        // Dynamic pressure per V² over the point's share of the span: dL = q_w V² C_L.
        let q_w = 0.5 * self.params.air_density * self.chord * w * el.length;
        Section {
            s,
            r,
            v2,
            cl,
            cd,
            q_w,
            dl: q_w * v2 * cl * lift_factor,
            dd: q_w * v2 * cd,
            stalled,
        }
    }

    /// Whether [`Aerodynamics::drag_moments`] applies: a complete model without induced inflow
    /// (whose solve needs the thrust) and with the paper's rotor-moment drag (7).
    pub fn has_drag_moments_alone(&self) -> bool {
        matches!(
            self.params.model,
            AeroModelKind::Complete | AeroModelKind::ElasticComplete
        ) && self.params.inflow == InflowModel::None
            && self.params.drag_model == DragModel::RotorMoment
    }

    /// The drag moment (7) on each rotor (N m, about +Z of its axis) at the state whose
    /// kinematics are in `data`, into `moments`, where [`Aerodynamics::has_drag_moments_alone`]
    /// holds: what [`AeroOutput::rotor_drag_moment`] of a whole evaluation holds, by the same
    /// operations in the same order (the same bits), without the lift, the wrenches or the
    /// other outputs.
    ///
    /// Why: the model-matched counter-drag (34)-(35) evaluates the aerodynamics at σΩ0 at
    /// every control update and reads only these moments.
    pub fn drag_moments(
        &self,
        data: &Data,
        v: &DVector<f64>,
        scratch: &mut AeroOutput,
        moments: &mut [f64],
    ) {
        debug_assert!(self.has_drag_moments_alone());
        moments.fill(0.0);
        // No induced inflow here (the complete models' velocities do not read it).
        let vi = &scratch.point_inflow;
        let elements = &mut scratch.elements;
        self.all_incidences(data, v, (vi, None), (elements, &mut scratch.incidence));
        let n = self.rule.len();
        for (slot, blade) in self.layout.blades.iter().enumerate() {
            for (k, el) in blade.elements.iter().enumerate() {
                let first = self.point_offset[slot] + k * n;
                let omega = scratch.elements[slot * blade.elements.len() + k].omega;
                let mut drag_moment = 0.0;
                for (place, angles) in self.element_points(first, n, &scratch.incidence) {
                    let section = self.section(el, place, angles, 1.0);
                    drag_moment += rotor_moment_drag(omega, section.dd, section.r);
                }
                moments[blade.rotor] += drag_moment;
            }
        }
    }
}

/// One section point's span position `s` along its element and radius `r` (m), V² (m²/s²),
/// coefficients, `q_w = ½ρ c w l` (its share of the span), its lift and drag dL, dD (N), and
/// whether it is beyond stall.
struct Section {
    s: f64,
    r: f64,
    v2: f64,
    cl: f64,
    cd: f64,
    q_w: f64,
    dl: f64,
    dd: f64,
    stalled: bool,
}

/// Each section point's constants of the geometry, point by point in the per-point buffers'
/// order, side by side so that the incidences' loops run in vector lanes.
#[derive(Clone, Debug, Default)]
struct Stations {
    /// Span position s along its element (m).
    span: Vec<f64>,
    /// Radius along the undeflected blade, r = r_root + s (m).
    radius: Vec<f64>,
    /// Section pitch θ(r) (rad): α_s, or the twisted blade's.
    pitch: Vec<f64>,
    /// Quadrature weight on the element's [0, 1]: the Gauss-Legendre weight, or its graded
    /// one at a loss end ([`Aerodynamics::end_grading`]). The point's share of the span is
    /// `weight · l`.
    weight: Vec<f64>,
}

/// Every section point's U_T, U_P (m/s) and α (rad), in the per-point buffers' order, side by
/// side so that their arctangents run in vector lanes.
#[derive(Clone, Debug, Default)]
struct Incidences {
    u_t: Vec<f64>,
    u_p: Vec<f64>,
    alpha: Vec<f64>,
}

/// A point's drag dD at radius r as the paper's moment on its rotor (7), against the spin Ω.
#[inline]
fn rotor_moment_drag(omega: f64, dd: f64, r: f64) -> f64 {
    -omega.signum() * dd * r
}

/// What one element's section points add up to, in element axes, before they become its
/// wrench and its share of [`AeroOutput`].
#[derive(Clone, Copy, Debug, Default)]
struct ElementSums {
    /// Σ lift force and Σ s · lift force (element axes).
    lift_f: Vector3<f64>,
    lift_fs: Vector3<f64>,
    /// The same for the in-plane drag force (zero with the paper's rotor-moment drag).
    drag_f: Vector3<f64>,
    drag_fs: Vector3<f64>,
    /// Σ dL, Σ dD, Σ dL r, Σ dL α.
    lift: f64,
    drag: f64,
    lift_r: f64,
    lift_alpha: f64,
    /// Σ thrust along the rotor axis, the drag moment about it.
    thrust: f64,
    drag_moment: f64,
    stalled_points: usize,
}

/// An element's frame and its carrier's and rotor's poses in the world, for the sums.
struct ElementFrame<'a> {
    e: &'a Pose,
    /// The span direction x̂ of the element, carrier-body axes.
    x_hat: Vector3<f64>,
    body_w: &'a Pose,
    rotor_w: &'a Pose,
}

impl ElementFrame<'_> {
    /// The rotor axis, world axes.
    fn rotor_axis(&self) -> Vector3<f64> {
        self.rotor_w.rot * Vector3::z()
    }

    /// The lever from the hub to the point s along the element and a force `f_e` given in
    /// element axes, both in world axes (for the in-plane drag's moment about the rotor axis).
    fn lever_and_force(&self, f_e: &Vector3<f64>, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let lever = self.body_w.transform_point(&(self.e.pos + self.x_hat * s)) - self.rotor_w.pos;
        (lever, self.body_w.rot * (self.e.rot * f_e))
    }

    /// The moment about the rotor axis of in-plane drag forces summed as `sums.drag_f` and
    /// `sums.drag_fs` (element axes): the lever is affine in s, so Σ (l₀ + x̂ s) × dD =
    /// l₀ × Σ dD + x̂ × Σ s dD.
    fn in_plane_drag_moment(&self, sums: &ElementSums) -> f64 {
        let (l0, d0) = self.lever_and_force(&sums.drag_f, 0.0);
        let (_, d1) = self.lever_and_force(&sums.drag_fs, 0.0);
        let x_w = self.body_w.rot * self.x_hat;
        self.rotor_axis().dot(&(l0.cross(&d0) + x_w.cross(&d1)))
    }
}

/// One element's section points under the simple model without induced inflow, (8)-(9) as
/// constants. Every point sees `U_T = |Ω| r`, `U_P = 0` and `α = θ(r)`, so its coefficients are
/// fixed and each of its loads is Ω² (lift) or Ω|Ω| (drag) times a constant of the geometry
/// and the polar: the sums
/// are taken once, when the aerodynamics are compiled, and an evaluation scales them. The
/// rounding differs from summing point by point (Ω² is factored out of the sums), by an ulp or
/// so of each load.
#[derive(Clone, Debug, Default)]
struct SimpleElement {
    /// Per unit Ω²: Σ q_w r² C_L, Σ q_w r² C_L s, Σ q_w r² C_L r, Σ q_w r² C_L α, with
    /// `q_w = ½ρ c w l` the point's share of the span.
    lift: f64,
    lift_s: f64,
    lift_r: f64,
    lift_alpha: f64,
    /// Per unit Ω² (Ω|Ω| with its sign of action): Σ q_w r² C_D, Σ q_w r² C_D s, Σ q_w r² C_D r.
    drag: f64,
    drag_s: f64,
    drag_r: f64,
    /// Each point's q_w r² C_L (its thrust per unit Ω², before the axis projection).
    point_lift: Vec<f64>,
    stalled_points: usize,
    /// The whole wrench when the element is carried by its rotor's hub (a rigid blade, an
    /// elastic blade's root).
    hub: Option<HubElement>,
}

/// A simple-model element on its hub: everything in the hub's axes is constant but for Ω.
#[derive(Clone, Debug)]
struct HubElement {
    /// The squared length of the rotor axis in element axes (1 up to rounding): the lift's
    /// projection on the axis is this times the lift.
    axis2: f64,
    /// The lift's wrench about the hub per unit Ω² (times the ground-effect factor) and the
    /// in-plane drag's per unit Ω|Ω| (zero with the rotor-moment drag).
    lift: Force,
    drag: Force,
    /// The lift's moment about the rotor axis per unit Ω², and the in-plane drag's per Ω|Ω|.
    lift_moment: f64,
    drag_moment: f64,
}

/// The simple model's elements that one rotor's hub carries (every element of a rigid blade,
/// an elastic blade's root), summed: their whole wrench on the hub and every output are
/// constants times Ω² (lift) and Ω|Ω| (drag), in the hub's axes.
///
/// Why per rotor: element by element, those constants cost a wrench and nine outputs per
/// element, sixteen times on the rigid quadrotor, and were a sixth of its whole step; per rotor
/// they are one wrench, the rotor's outputs and a few sums per blade. The sums are of the
/// elements' constants, before Ω enters, so the loads differ from the elements' own sums only
/// by rounding (`simple_model_constants_equal_the_point_by_point_sums`).
#[derive(Clone, Debug, Default)]
struct RotorHub {
    /// The hub's body.
    body: usize,
    /// The lift's wrench per unit Ω² (times the ground-effect factor) and the drag's per unit
    /// Ω|Ω| (in-plane drag's wrench, or the paper's drag moment (7) about the axis), hub axes.
    lift: Force,
    drag: Force,
    /// Thrust along the axis and lift moment about it per unit Ω², drag moment per Ω|Ω|.
    thrust: f64,
    lift_moment: f64,
    drag_moment: f64,
    stalled_points: usize,
    points: usize,
    /// The blades with hub elements: their sums per unit Ω².
    blades: Vec<HubBlade>,
    /// Each hub point's index in the per-point buffers and thrust per unit Ω².
    point_thrust: Vec<(usize, f64)>,
}

/// One blade's share of its [`RotorHub`]: Σ lift, Σ drag, Σ lift r, Σ lift α per unit Ω².
#[derive(Clone, Debug, Default)]
struct HubBlade {
    slot: usize,
    lift: f64,
    drag: f64,
    lift_r: f64,
    lift_alpha: f64,
}

impl RotorHub {
    /// The hub sums of every rotor of `aero`, from its simple elements.
    fn sum(aero: &Aerodynamics) -> Vec<RotorHub> {
        let layout = &aero.layout;
        let n = aero.rule.len();
        let mut hubs: Vec<RotorHub> = (layout.rotors.iter())
            .map(|r| RotorHub {
                body: r.body,
                ..RotorHub::default()
            })
            .collect();
        let mut elements = aero.simple_elements.iter();
        for (slot, blade) in layout.blades.iter().enumerate() {
            let rotor = &mut hubs[blade.rotor];
            let mut share = HubBlade {
                slot,
                ..HubBlade::default()
            };
            let mut carried = false;
            for (k, simple) in (0..blade.elements.len()).zip(elements.by_ref()) {
                let Some(el) = &simple.hub else { continue };
                carried = true;
                rotor.lift += el.lift;
                // The paper's drag moment (7) about the axis, or the in-plane drag's wrench.
                let (drag_moment, drag) = match aero.params.drag_model {
                    DragModel::RotorMoment => {
                        let m = -simple.drag_r;
                        (m, Force::new(Vector3::new(0.0, 0.0, m), Vector3::zeros()))
                    }
                    DragModel::InPlane => (el.drag_moment, el.drag),
                };
                rotor.drag += drag;
                rotor.thrust += el.axis2 * simple.lift;
                rotor.lift_moment += el.lift_moment;
                rotor.drag_moment += drag_moment;
                rotor.stalled_points += simple.stalled_points;
                rotor.points += n;
                share.lift += simple.lift;
                share.drag += simple.drag;
                share.lift_r += simple.lift_r;
                share.lift_alpha += simple.lift_alpha;
                let first = aero.point_offset[slot] + k * n;
                let points = simple.point_lift.iter().enumerate();
                rotor
                    .point_thrust
                    .extend(points.map(|(i, c)| (first + i, el.axis2 * c)));
            }
            if carried {
                rotor.blades.push(share);
            }
        }
        hubs
    }

    /// The loads of rotor `r`'s hub at spin `omega` with lift multiplied by `lift_factor`, into
    /// the hub's external wrench and `out`.
    #[inline]
    fn apply(&self, r: usize, data: &mut Data, omega: f64, lift_factor: f64, out: &mut AeroOutput) {
        let omega2 = omega * omega;
        let (lift_scale, drag_scale) = (omega2 * lift_factor, omega * omega.abs());
        data.f_ext[self.body] += self.lift * lift_scale + self.drag * drag_scale;
        for b in &self.blades {
            out.blade_lift[b.slot] += lift_scale * b.lift;
            out.blade_drag[b.slot] += omega2 * b.drag;
            out.blade_lift_r[b.slot] += lift_scale * b.lift_r;
            out.blade_lift_alpha[b.slot] += lift_scale * b.lift_alpha;
        }
        for &(i, c) in &self.point_thrust {
            out.point_thrust[i] = lift_scale * c;
        }
        out.rotor_thrust[r] += self.thrust * lift_scale;
        out.rotor_drag_moment[r] += self.drag_moment * drag_scale;
        out.rotor_lift_moment[r] += self.lift_moment * lift_scale;
        out.stalled_points += self.stalled_points;
        out.total_points += self.points;
    }
}

impl SimpleElement {
    /// The sums of element `el`, whose first section point is `first` (its stations'), on
    /// the rotor body `rotor_body`.
    fn new(aero: &Aerodynamics, el: &BladeElement, first: usize, rotor_body: usize) -> Self {
        let half_rho_c = 0.5 * aero.params.air_density * aero.chord;
        let mut sums = SimpleElement::default();
        let st = &aero.stations;
        for p in first..first + aero.rule.len() {
            let (s, r, w, alpha) = (st.span[p], st.radius[p], st.weight[p], st.pitch[p]);
            let (cl, cd, stalled) = aero.coefficients(alpha);
            let q = half_rho_c * w * el.length * r * r;
            sums.lift += q * cl;
            sums.lift_s += q * cl * s;
            sums.lift_r += q * cl * r;
            sums.lift_alpha += q * cl * alpha;
            sums.drag += q * cd;
            sums.drag_s += q * cd * s;
            sums.drag_r += q * cd * r;
            sums.point_lift.push(q * cl);
            sums.stalled_points += stalled as usize;
        }
        if el.body == rotor_body {
            // In the hub's axes at unit spin: the body is the rotor, so the lever from the hub
            // is the element's own position, and the rotor axis is z.
            let e = &el.body_from_element;
            let x_hat = e.rot.column(0).into_owned();
            let axis_e = e.rot.transpose() * Vector3::z();
            let lift_f = e.rot * (axis_e * sums.lift);
            let lift_fs = e.rot * (axis_e * sums.lift_s);
            let (drag_f, drag_fs) = match aero.params.drag_model {
                DragModel::RotorMoment => (Vector3::zeros(), Vector3::zeros()),
                DragModel::InPlane => (
                    e.rot * Vector3::new(0.0, -sums.drag, 0.0),
                    e.rot * Vector3::new(0.0, -sums.drag_s, 0.0),
                ),
            };
            let moment = |f: &Vector3<f64>, fs: &Vector3<f64>| e.pos.cross(f) + x_hat.cross(fs);
            let (lift_m, drag_m) = (moment(&lift_f, &lift_fs), moment(&drag_f, &drag_fs));
            sums.hub = Some(HubElement {
                axis2: axis_e.dot(&axis_e),
                lift: Force::new(lift_m, lift_f),
                drag: Force::new(drag_m, drag_f),
                lift_moment: lift_m.z,
                drag_moment: drag_m.z,
            });
        }
        sums
    }

    /// The sums at spin `omega` with the rotor axis `axis_e` (element axes) and lift multiplied
    /// by `lift_factor`; each point's thrust into `point_thrust`. Lift is along the rotor axis;
    /// the in-plane drag along −sgn(Ω) ŷ, its moment about the axis left to the caller (it
    /// needs the element's place).
    fn scaled(
        &self,
        omega: f64,
        axis_e: &Vector3<f64>,
        lift_factor: f64,
        point_thrust: &mut [f64],
    ) -> ElementSums {
        let omega2 = omega * omega;
        let lift_scale = omega2 * lift_factor;
        let lift = lift_scale * self.lift;
        // The lift's projection on the axis: |n|² dL (1 up to rounding, as point by point).
        let axis2 = axis_e.dot(axis_e);
        for (t, c) in point_thrust.iter_mut().zip(&self.point_lift) {
            *t = axis2 * (lift_scale * c);
        }
        let drag_scale = omega * omega.abs();
        ElementSums {
            lift_f: axis_e * lift,
            lift_fs: axis_e * (lift_scale * self.lift_s),
            drag_f: Vector3::new(0.0, -drag_scale * self.drag, 0.0),
            drag_fs: Vector3::new(0.0, -drag_scale * self.drag_s, 0.0),
            lift,
            drag: omega2 * self.drag,
            lift_r: lift_scale * self.lift_r,
            lift_alpha: lift_scale * self.lift_alpha,
            thrust: axis2 * lift,
            drag_moment: -drag_scale * self.drag_r,
            stalled_points: self.stalled_points,
        }
    }
}

/// What every section point of one element shares ([`Aerodynamics::element_air`]).
#[derive(Clone, Copy, Debug, Default)]
struct ElementAir {
    a: Vector3<f64>,
    b: Vector3<f64>,
    axis_b: Vector3<f64>,
    axis_e: Vector3<f64>,
    sigma: f64,
    omega: f64,
}

impl Loads for Aerodynamics {
    type Output = AeroOutput;

    fn output(&self) -> AeroOutput {
        self.output_buffers()
    }

    fn apply(&self, data: &mut Data, v: &DVector<f64>, aux: &[f64], out: &mut AeroOutput) {
        self.apply_loads(data, v, aux, out);
    }

    fn aux_len(&self) -> usize {
        self.aux_states()
    }

    fn aux_names(&self) -> Vec<String> {
        (0..self.aux_states())
            .map(|k| format!("rotor{}_inflow.{}", k / 3 + 1, ["mean", "x", "y"][k % 3]))
            .collect()
    }

    fn aux_rate<'o>(&self, out: &'o AeroOutput) -> &'o [f64] {
        &out.inflow_rate
    }

    /// Without rotor aerodynamics only the structure's drag acts, from the structure's (the
    /// root's) pose and velocity.
    fn reads_non_root_kinematics(&self) -> bool {
        self.params.model != AeroModelKind::None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::dynamics::forward_kinematics;
    use crate::multibody::model::JointType;

    /// A moving, tilted state: rotors spinning both ways, flap hinges deflected, the structure
    /// translating and turning (the simple model must ignore all but the spin).
    fn moving_state(model: &crate::multibody::model::Model) -> (DVector<f64>, DVector<f64>) {
        let mut q = model.neutral_configuration();
        let mut v = DVector::zeros(model.nv);
        for (i, b) in model.bodies.iter().enumerate() {
            match b.joint {
                JointType::Free => {
                    let quat = nalgebra::UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
                    q[b.idx_q + 2] = 0.15;
                    (q[b.idx_q + 3], q[b.idx_q + 4]) = (quat.w, quat.i);
                    (q[b.idx_q + 5], q[b.idx_q + 6]) = (quat.j, quat.k);
                    for k in 0..6 {
                        v[b.idx_v + k] = 0.3 * (k as f64 - 2.5);
                    }
                }
                JointType::Revolute { .. } if b.spring.is_some() => {
                    q[b.idx_q] = 0.02 * (i % 5) as f64 - 0.04;
                    v[b.idx_v] = 0.5 * (i % 3) as f64 - 0.5;
                }
                JointType::Revolute { .. } => {
                    q[b.idx_q] = 0.7 * i as f64;
                    v[b.idx_v] = if i % 2 == 0 { 410.0 } else { -437.0 };
                }
            }
        }
        (q, v)
    }

    /// `vehicle` built, with its velocity and its kinematics at [`moving_state`].
    fn at_moving_state(
        vehicle: &VehicleParams,
    ) -> (crate::rotorcraft::Vehicle, DVector<f64>, Data) {
        let built = vehicle.build().unwrap();
        let (q, v) = moving_state(&built.model);
        let mut data = Data::new(&built.model);
        forward_kinematics(&built.model, &mut data, &q, &v);
        (built, v, data)
    }

    /// Without rotor aerodynamics the loads are the structure's drag alone, and the output that
    /// `apply` no longer clears stays at the zeros it was made with, stage after stage.
    #[test]
    fn no_rotor_aerodynamics_leaves_the_output_at_zero() {
        let vehicle = VehicleParams::paper();
        let (built, v, mut data) = at_moving_state(&vehicle);
        let params = AeroParams {
            model: AeroModelKind::None,
            ..AeroParams::default()
        };
        let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
        let mut out = aero.output();
        for _ in 0..3 {
            Force::zero_all(&mut data.f_ext);
            aero.apply(&mut data, &v, &[], &mut out);
            let buffers = [
                &out.blade_lift,
                &out.blade_drag,
                &out.blade_lift_r,
                &out.blade_lift_alpha,
                &out.rotor_thrust,
                &out.rotor_drag_moment,
                &out.rotor_lift_moment,
            ];
            assert!(buffers.iter().all(|b| b.iter().all(|&x| x == 0.0)));
            assert_eq!((out.stalled_points, out.total_points), (0, 0));
            let s = built.layout.structure.body;
            for (i, f) in data.f_ext.iter().enumerate() {
                assert_eq!(i == s, *f != Force::ZERO, "body {i}");
            }
        }
    }

    /// The simple model's constants against its point-by-point sums: every wrench and output
    /// to 1e-13 relative (the two differ only in where Ω² is multiplied), on rigid and elastic
    /// blades, with both drag models and ground effect.
    #[test]
    fn simple_model_constants_equal_the_point_by_point_sums() {
        for vehicle in [VehicleParams::paper_rigid(), VehicleParams::paper()] {
            let (built, v, mut data) = at_moving_state(&vehicle);
            for drag_model in [DragModel::RotorMoment, DragModel::InPlane] {
                let params = AeroParams {
                    model: AeroModelKind::Simple,
                    drag_model,
                    ground: Some(GroundPlane { height: 0.0 }),
                    ..AeroParams::default()
                };
                let fast = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
                assert_eq!(
                    fast.simple_elements.len(),
                    built.layout.blades.len() * built.layout.blades[0].elements.len()
                );
                let slow = Aerodynamics {
                    simple_elements: Vec::new(),
                    rotor_hubs: Vec::new(),
                    hubs_carry_all: false,
                    ..fast.clone()
                };
                let mut results = Vec::new();
                for aero in [&fast, &slow] {
                    Force::zero_all(&mut data.f_ext);
                    let mut out = aero.output_buffers();
                    aero.apply_loads(&mut data, &v, &[], &mut out);
                    results.push((data.f_ext.clone(), out));
                }
                let close = |a: f64, b: f64, scale: f64, what: &str| {
                    assert!(
                        (a - b).abs() <= 1e-13 * scale,
                        "{drag_model:?} {what}: {a} vs {b}"
                    );
                };
                let (fa, oa) = &results[0];
                let (fb, ob) = &results[1];
                let scale = fb.iter().map(|f| f.to_vector().amax()).fold(0.0, f64::max);
                assert!(scale > 0.1, "loads act: {scale}");
                for (a, b) in fa.iter().zip(fb) {
                    for (x, y) in a.to_vector().iter().zip(b.to_vector().iter()) {
                        close(*x, *y, scale, "wrench");
                    }
                }
                let centres: [Vec<f64>; 2] = [oa, ob].map(|o| o.blade_pressure_centres().collect());
                let alphas: [Vec<f64>; 2] = [oa, ob].map(|o| o.blade_alphas().collect());
                let pairs = [
                    (&oa.blade_lift, &ob.blade_lift),
                    (&oa.blade_drag, &ob.blade_drag),
                    (&centres[0], &centres[1]),
                    (&alphas[0], &alphas[1]),
                    (&oa.rotor_thrust, &ob.rotor_thrust),
                    (&oa.rotor_drag_moment, &ob.rotor_drag_moment),
                    (&oa.rotor_lift_moment, &ob.rotor_lift_moment),
                    (&oa.point_thrust, &ob.point_thrust),
                ];
                for (a, b) in pairs {
                    // A floor for outputs that are zero but for rounding (the simple model's lift
                    // moment about its own axis).
                    let scale = b.iter().fold(1e-6_f64, |m, x| m.max(x.abs()));
                    for (x, y) in a.iter().zip(b) {
                        close(*x, *y, scale, "output");
                    }
                }
                assert_eq!(
                    (oa.stalled_points, oa.total_points),
                    (ob.stalled_points, ob.total_points)
                );
            }
        }
    }

    /// `params` with, in turn, the model `model`, the in-plane drag and uniform inflow: each
    /// rules out a counter-drag shortcut that `params` allows.
    fn each_other_choice(params: &AeroParams, model: AeroModelKind) -> [AeroParams; 3] {
        [
            AeroParams {
                model,
                ..params.clone()
            },
            AeroParams {
                drag_model: DragModel::InPlane,
                ..params.clone()
            },
            AeroParams {
                inflow: InflowModel::Uniform,
                ..params.clone()
            },
        ]
    }

    /// The counter-drag's drag moments alone against a whole evaluation's: the same operations
    /// in the same order, so equal to the bit; only where the model allows them.
    #[test]
    fn drag_moments_alone_are_the_evaluated_ones_to_the_bit() {
        for (vehicle, model) in [
            (VehicleParams::paper_rigid(), AeroModelKind::Complete),
            (VehicleParams::paper(), AeroModelKind::Complete),
            (VehicleParams::paper(), AeroModelKind::ElasticComplete),
        ] {
            let (built, v, mut data) = at_moving_state(&vehicle);
            let params = AeroParams {
                model,
                ground: Some(GroundPlane { height: 0.0 }),
                ..AeroParams::default()
            };
            let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
            assert!(aero.has_drag_moments_alone());
            let mut out = aero.output_buffers();
            aero.apply_loads(&mut data, &v, &[], &mut out);
            let mut moments = vec![f64::NAN; built.layout.rotors.len()];
            let mut scratch = aero.output_buffers();
            aero.drag_moments(&data, &v, &mut scratch, &mut moments);
            assert_eq!(moments, out.rotor_drag_moment, "{model:?}");
            assert!(moments.iter().all(|m| m.abs() > 1e-3), "{moments:?}");
            for other in each_other_choice(&params, AeroModelKind::Simple) {
                let aero = Aerodynamics::new(&built.layout, &vehicle, &other).unwrap();
                assert!(!aero.has_drag_moments_alone(), "{other:?}");
            }
        }
    }

    /// The counter-drag's shortcut: the simple model's drag moments from the spin alone are
    /// the evaluated ones to the bit, at a state that moves every other way; other models and
    /// the in-plane drag have none.
    #[test]
    fn spin_only_drag_moments_are_the_evaluated_ones_to_the_bit() {
        for vehicle in [VehicleParams::paper_rigid(), VehicleParams::paper()] {
            let (built, v, mut data) = at_moving_state(&vehicle);
            let params = AeroParams {
                model: AeroModelKind::Simple,
                ..AeroParams::default()
            };
            let aero = Aerodynamics::new(&built.layout, &vehicle, &params).unwrap();
            let mut out = aero.output_buffers();
            aero.apply_loads(&mut data, &v, &[], &mut out);
            let speeds: Vec<f64> = built.layout.rotors.iter().map(|r| v[r.idx_v]).collect();
            let moments = aero.spin_only_drag_moments(&speeds).unwrap();
            assert_eq!(moments, out.rotor_drag_moment);
            assert!(moments.iter().all(|m| m.abs() > 1e-3), "{moments:?}");
            for other in each_other_choice(&params, AeroModelKind::Complete) {
                let aero = Aerodynamics::new(&built.layout, &vehicle, &other).unwrap();
                assert!(aero.spin_only_drag_moments(&speeds).is_none(), "{other:?}");
            }
        }
    }
}
