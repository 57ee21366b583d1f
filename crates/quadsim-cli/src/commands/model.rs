//! `quadsim model info` and `quadsim model export`.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use nalgebra::DVector;
use quadsim_core::aero::{
    hover_drag_moment, hover_speed, pressure_centre_radius, representative_radius,
};
use quadsim_core::dynamics::forward_kinematics;
use quadsim_core::model::{JointKind, Model};
use quadsim_core::spatial::RigidInertia;
use quadsim_core::Data;

use quadsim_io::{model_json, scenario_file, urdf};

use crate::Format;

/// Prints the body tree and its totals.
pub fn info(scenario: Option<&Path>) -> Result<()> {
    let (scenario, source) = scenario_file::load(scenario)?;
    let model = scenario
        .model()
        .with_context(|| format!("building the vehicle of {source}"))?;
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
        if p.hinge_damping.is_some() { " (override)" } else { " (eq. 6)" },
        p.continuous_flap_frequency()
    );
    let a = &scenario.aero;
    out += &format!(
        "hover (simple model, PHYSICS.md §2): Omega0 = {:.3} rad/s, CDM_0 = {:.6} N m, k = {:.5}, r_rep0 = {:.5} m, r_cp0 = {:.5} m\n",
        hover_speed(a, p),
        hover_drag_moment(a, p),
        a.induced_drag_factor(p),
        representative_radius(p.blade_root_radius, p.blade_root_radius + p.blade_length),
        pressure_centre_radius(p.blade_root_radius, p.blade_root_radius + p.blade_length)
    );
    print!("{out}");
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
        .model()
        .with_context(|| format!("building the vehicle of {source}"))?;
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
