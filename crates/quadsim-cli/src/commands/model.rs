//! `quadsim model info` and `quadsim model export`.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use nalgebra::DVector;
use quadsim_core::math::spatial::RigidInertia;
use quadsim_core::multibody::dynamics::forward_kinematics;
use quadsim_core::multibody::model::{JointKind, Model};
use quadsim_core::rotorcraft::aero::{
    hover_drag_moment, hover_speed, pressure_centre_radius, representative_radius, InflowModel,
    PrandtlLoss,
};
use quadsim_core::Data;

use quadsim_core::rotorcraft::blade::{compare_with_cantilever, southwell_fit};
use quadsim_core::rotorcraft::vehicle::{BladeStructure, FlapDamperRule};
use quadsim_core::scenario::linear::{linearize_scenario, OperatingPoint};
use quadsim_io::app::{operating_point_label, write_linear_model};
use quadsim_io::{model_json, scenario_file, urdf};

use crate::{Format, Point};

/// Prints the body tree and its totals.
pub fn info(scenario: Option<&Path>) -> Result<()> {
    let (scenario, source) = scenario_file::load(scenario)?;
    let model = scenario
        .vehicle
        .build()
        .with_context(|| format!("building the vehicle of {source}"))?
        .model;
    let p = &scenario.vehicle;
    let mut out = String::new();
    out += &format!("model: {}\nfrom:  {source}\n\n", model.name);
    out += &tree(&model);
    let total = composite_inertia(&model);
    out += &format!(
        "\ndegrees of freedom: {} (nq = {}), movable bodies: {}, frames: {}\n",
        model.nv,
        model.nq,
        model.bodies.len(),
        model.frames.len()
    );
    out += &format!(
        "total mass: {:.6} kg, centre of mass: {}\n",
        total.mass,
        fmt3(
            &total
                .com
                .map(|x| if x.abs() < 1e-12 { 0.0 } else { x })
                .into()
        )
    );
    // Entries at rounding level of the largest are printed as zero.
    let i = total.inertia_com.map(|x| {
        if x.abs() < 1e-12 * total.inertia_com.amax() {
            0.0
        } else {
            x
        }
    });
    out += "inertia about the centre of mass (kg m², neutral configuration):\n";
    for r in 0..3 {
        out += &format!(
            "  [{:+.6e} {:+.6e} {:+.6e}]\n",
            i[(r, 0)],
            i[(r, 1)],
            i[(r, 2)]
        );
    }
    out += &format!(
        "blade: material {} (E = {:.3e} Pa, rho = {} kg/m3, xi = {}), mass {:.4e} kg, section I = {:.4e} m4\n",
        p.material.name,
        p.material.youngs_modulus,
        p.material.density,
        p.material.damping_ratio,
        p.blade_mass(),
        p.section_second_moment()
    );
    out += &format!(
        "flap hinge: b_n = {:.6} N m/rad{}, c_n = {:.6e} N m s/rad{}; continuous first flap frequency {:.2} rad/s\n",
        p.hinge_spring(),
        if p.hinge_stiffness.is_some() { " (override)" } else { " (eq. 5)" },
        p.hinge_damper(),
        match (p.hinge_damping, p.flap_damper_rule) {
            (Some(_), _) => " (override)",
            (None, FlapDamperRule::Paper) => " (the paper's printed value)",
            (None, FlapDamperRule::Eq6) => " (eq. 6)",
        },
        p.continuous_flap_frequency()
    );
    let a = &scenario.aero;
    out += &format!(
        "hover (simple model, docs/physics.md §2): Omega0 = {:.3} rad/s, CDM_0 = {:.6} N m, k = {:.5}, r_rep0 = {:.5} m, r_cp0 = {:.5} m\n",
        hover_speed(a, p),
        hover_drag_moment(a, p),
        a.induced_drag_factor(p),
        representative_radius(p.blade_root_radius, p.blade_root_radius + p.blade_length),
        pressure_centre_radius(p.blade_root_radius, p.blade_root_radius + p.blade_length)
    );
    out += &format!(
        "blade elements: {} Gauss-Legendre points each ({})\n",
        a.quadrature_points(),
        match (a.gauss_points, a.inflow) {
            (Some(_), _) => "aero.gauss_points",
            (None, InflowModel::None) => "the default without induced inflow",
            (None, InflowModel::Bemt) if a.prandtl_loss != Some(PrandtlLoss::None) => {
                "the default with BEMT, graded at the ends where Prandtl's loss vanishes"
            }
            (None, InflowModel::Bemt) => "the default with BEMT",
            (None, _) => "the default with induced inflow",
        }
    );
    super::emit(&out);
    Ok(())
}

/// The tree as indented lines: body, joint, mass.
fn tree(model: &Model) -> String {
    let mut out = String::new();
    // Depth-first from the world, children in description order.
    fn walk(model: &Model, parent: Option<&str>, depth: usize, out: &mut String) {
        for b in model
            .description
            .bodies
            .iter()
            .filter(|b| b.parent.as_deref() == parent)
        {
            let joint = match &b.joint {
                JointKind::Free => "free (6 DOF)".to_string(),
                JointKind::Fixed => "fixed (merged)".to_string(),
                JointKind::Revolute { axis, spring } => format!(
                    "revolute about {}{}",
                    fmt3(axis),
                    spring
                        .map(|s| format!(
                            ", spring {:.4} N m/rad, damper {:.3e} N m s/rad",
                            s.stiffness, s.damping
                        ))
                        .unwrap_or_default()
                ),
            };
            out.push_str(&format!(
                "{}{} [{}] {}, {:.4e} kg\n",
                "  ".repeat(depth),
                b.name,
                b.joint_name,
                joint,
                b.inertia.mass
            ));
            walk(model, Some(&b.name), depth + 1, out);
        }
    }
    out.push_str("world\n");
    walk(model, None, 1, &mut out);
    out
}

/// The whole tree's mass properties in world axes at the neutral configuration.
fn composite_inertia(model: &Model) -> RigidInertia {
    let mut data = Data::new(model);
    let q = model.neutral_configuration();
    forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv));
    model
        .bodies
        .iter()
        .zip(&data.world_from_body)
        .fold(RigidInertia::zero(), |acc, (b, pose)| {
            acc.combined(&b.inertia.transformed(pose))
        })
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2])
}

/// Writes the tree as URDF or JSON to `out` or standard output.
pub fn export(scenario: Option<&Path>, format: Format, out: Option<&Path>) -> Result<()> {
    let (scenario, source) = scenario_file::load(scenario)?;
    let model = scenario
        .vehicle
        .build()
        .with_context(|| format!("building the vehicle of {source}"))?
        .model;
    let text = match format {
        Format::Urdf => urdf::to_urdf(&model),
        Format::Json => model_json(&model),
    };
    match out {
        Some(path) => std::fs::write(path, text)
            .with_context(|| format!("cannot write {}", path.display()))?,
        None => std::io::stdout().write_all(text.as_bytes())?,
    }
    Ok(())
}

fn operating_point(at: Point) -> (OperatingPoint, &'static str) {
    let point = match at {
        Point::Hover => OperatingPoint::Hover,
        Point::Rest => OperatingPoint::Rest,
    };
    (point, operating_point_label(point))
}

/// Writes the linear model about `at` as `out.json` and `out.mat`.
pub fn linearize(scenario: Option<&Path>, at: Point, out: &Path) -> Result<()> {
    let (scenario, source) = scenario_file::load(scenario)?;
    let (point, name) = operating_point(at);
    let files = write_linear_model(&scenario, point, out)
        .with_context(|| format!("linearising {source} about {name}"))?;
    let lin = &files.model.linear;
    super::outln!(
        "linear model about {name}: {} states, {} inputs, {} outputs; finite-difference error estimate {:.1e}\nwrote {} and {}",
        lin.a.nrows(),
        lin.b.ncols(),
        lin.c.nrows(),
        lin.error_estimate,
        files.json.display(),
        files.mat.display()
    );
    Ok(())
}

/// Prints the labelled modes at rest and at hover, and the blade comparison.
pub fn modes(scenario: Option<&Path>) -> Result<()> {
    let (scenario, source) = scenario_file::load(scenario)?;
    let mut out = format!("modes of {source}\n");
    for at in [Point::Rest, Point::Hover] {
        let (point, name) = operating_point(at);
        let all = linearize_scenario(&scenario, point)
            .with_context(|| format!("linearising about {name}"))?
            .modes()?;
        // Free degrees of freedom give zero eigenvalues, split by rounding into ±1e-5.
        let (zero, rest): (Vec<_>, Vec<_>) = all.iter().partition(|m| m.natural_frequency < 1e-3);
        out += &format!(
            "\nat {name}: {} eigenvalues |lambda| < 1e-3 /s (free rigid-body and spin motion)\n",
            zero.len()
        );
        out +=
            "  natural frequency          damping   eigenvalue (1/s)           what moves most\n";
        for m in rest {
            let (freq, damping) = if m.eigenvalue.im == 0.0 {
                let kind = if m.eigenvalue.re > 0.0 {
                    "unstable"
                } else {
                    "decay"
                };
                (
                    format!("real root, {kind} rate {:>9.3} /s ", m.eigenvalue.re.abs()),
                    String::from("     -  "),
                )
            } else {
                (
                    format!(
                        "{:>10.3} rad/s {:>8.3} Hz",
                        m.natural_frequency,
                        m.natural_frequency / std::f64::consts::TAU
                    ),
                    format!("{:>8.4}", m.damping_ratio),
                )
            };
            out += &format!(
                "  {freq}  {damping}   {:>+11.4e} {:>+11.4e}i   {}\n",
                m.eigenvalue.re, m.eigenvalue.im, m.label
            );
        }
        out += "  (a negative damping ratio or an unstable rate is open-loop instability: hover without control is unstable)\n";
        // Each operating point as it is done: an error at hover keeps the modes at rest.
        super::emit(&std::mem::take(&mut out));
    }
    let v = &scenario.vehicle;
    if matches!(v.blade_structure, BladeStructure::Elastic { .. }) {
        let c = compare_with_cantilever(v)?;
        out += &format!(
            "\nclamped blade against the Euler-Bernoulli cantilever (discrete / continuous):\n  tip-load deflection {:.4}, uniform-load deflection {:.4}\n",
            c.tip_load_ratio, c.uniform_load_ratio
        );
        for n in 0..2.min(c.discrete_frequencies.len()) {
            out += &format!(
                "  mode {}: {:.2} / {:.2} rad/s = {:.4}, damping ratio {:.4} (material xi = {})\n",
                n + 1,
                c.discrete_frequencies[n],
                c.continuous_frequencies[n],
                c.frequency_ratio(n),
                c.discrete_damping_ratios[n],
                v.material.damping_ratio
            );
        }
        let (w0, k, misfit) = southwell_fit(v, &[0.0, 100.0, 200.0, 300.0, 400.0, 500.0])?;
        out += &format!("  centrifugal stiffening: omega^2 = omega0^2 + K Omega^2 with omega0 = {w0:.2} rad/s, K = {k:.4} (fit within {:.1e})\n", misfit);
    }
    super::emit(&out);
    Ok(())
}
