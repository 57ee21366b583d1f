//! `quadsim model info` and `quadsim model export` end to end.

mod common;

use std::path::PathBuf;

use common::{quadsim, temp};

fn scenario(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/vehicles")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn info_reports_dofs_mass_and_flap_spring() {
    let (ok, out, err) = quadsim(&["model", "info"]);
    assert!(ok, "{err}");
    assert!(out.contains("degrees of freedom: 26"), "{out}");
    assert!(out.contains("total mass: 0.890000 kg"), "{out}");
    assert!(out.contains("b_n = 0.086500 N m/rad (eq. 5)"), "{out}");
    let (ok, out, _) = quadsim(&["model", "info", &scenario("paper_rigid.toml")]);
    assert!(ok && out.contains("degrees of freedom: 10"), "{out}");
    // The written-out defaults are the defaults.
    let (_, a, _) = quadsim(&["model", "info"]);
    let (_, b, _) = quadsim(&["model", "info", &scenario("paper_elastic.toml")]);
    let strip = |s: &str| {
        s.lines()
            .filter(|l| !l.starts_with("from:"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&a), strip(&b));
}

#[test]
fn json_export_round_trips_to_the_same_model() {
    let (ok, out, err) = quadsim(&[
        "model",
        "export",
        "--format",
        "json",
        &scenario("hexacopter.toml"),
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["nv"], 6 + 6 + 6 * 3 * 3);
    let desc: quadsim_core::multibody::model::ModelDescription =
        serde_json::from_value(v["description"].clone()).unwrap();
    let model = desc.compile().unwrap();
    assert_eq!(model.nv, 66);
    assert!(out.contains("\"stiffness\""), "springs are in the JSON");
}

#[test]
fn urdf_export_has_every_link_and_joint() {
    let (ok, out, _) = quadsim(&["model", "export", "--format", "urdf"]);
    assert!(ok);
    // 1 structure + 4 hubs + 8 blades × 3 segments; joints: 4 spins + 8 fixed roots + 16 flaps.
    assert_eq!(out.matches("<link name=").count(), 29);
    assert_eq!(out.matches("<joint name=").count(), 28);
    assert_eq!(out.matches("type=\"continuous\"").count(), 4);
    assert_eq!(out.matches("<springStiffness>0.0865").count(), 16);
}

#[test]
fn bad_scenarios_are_rejected_with_file_key_and_line() {
    let dir = temp("bad");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let f = write(
        "unknown.toml",
        "[vehicle]\nrotor_count = 4\nblade_colour = \"red\"\n",
    );
    let (ok, _, err) = quadsim(&["model", "info", &f]);
    assert!(!ok);
    assert!(
        err.contains("unknown.toml") && err.contains("blade_colour") && err.contains("line 3"),
        "{err}"
    );
    let f = write("type.toml", "[vehicle]\nrotor_count = \"four\"\n");
    let (ok, _, err) = quadsim(&["model", "info", &f]);
    assert!(
        !ok && err.contains("type.toml") && err.contains("rotor_count") && err.contains("line 2"),
        "{err}"
    );
    let f = write("range.toml", "[vehicle]\nblade_chord = 0.0\n");
    let (ok, _, err) = quadsim(&["model", "info", &f]);
    assert!(
        !ok && err.contains("range.toml") && err.contains("vehicle.blade_chord = 0"),
        "{err}"
    );
    let f = write("material.toml", "[vehicle]\nmaterial = \"balsa\"\n");
    let (ok, _, err) = quadsim(&["model", "info", &f]);
    assert!(!ok && err.contains("balsa") && err.contains("abs"), "{err}");
    let (ok, _, err) = quadsim(&["model", "info", "/nonexistent/scenario.toml"]);
    assert!(!ok && err.contains("/nonexistent/scenario.toml"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn linearize_writes_json_and_mat_and_modes_prints_the_blade_comparison() {
    let dir = temp("lin");
    let out = dir.join("hover.mat");
    let (ok, text, err) = quadsim(&["model", "linearize", "--out", &out.display().to_string()]);
    assert!(ok, "{err}");
    assert!(text.contains("52 states, 4 inputs"), "{text}");
    let mat = std::fs::read(dir.join("hover.mat")).unwrap();
    assert!(mat.starts_with(b"MATLAB 5.0 MAT-file") && &mat[126..128] == b"IM");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("hover.json")).unwrap()).unwrap();
    assert_eq!(json["A"].as_array().unwrap().len(), 52);
    let (ok, text, err) = quadsim(&["model", "modes"]);
    assert!(ok, "{err}");
    assert!(
        text.contains("tip-load deflection 1.6667") && text.contains("K = 2.68"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_aero_values_name_their_key() {
    let dir = temp("aero");
    for (text, key) in [
        ("[aero]\nair_density = -1.2\n", "aero.air_density = -1.2"),
        ("[aero]\nstall_angle = 0.0\n", "aero.stall_angle = 0"),
        ("[aero]\ngauss_points = 0\n", "aero.gauss_points = 0"),
        ("[vehicle]\nblade_structure = { type = \"rigid\" }\n[aero]\nmodel = \"elastic_complete\"\n", "line 4: aero.model = \"elastic_complete\" is not allowed; it needs elastic blades"),
        ("[aero]\nmodel = \"vortex\"\n", "unknown variant `vortex`"),
        ("[controller]\nrate_hz = 1000.0\n[controller.gains]\nk1_theta = 0.5\nk2_theta = nan\n", "line 5: controller.gains.k2_theta = NaN"),
        ("[controller.gains]\nk1_thta = 0.5\n", "unknown field `k1_thta`"),
        ("[controller]\nmax_torque = 0.0\n", "line 2: controller.max_torque = 0"),
        ("[controller]\nacceleration_feedback = { type = \"adaptive\", tolerance = 0.1, max_weight = 2.0 }\n", "controller.acceleration_feedback.max_weight = 2"),
        ("[simulation]\nduration = -1.0\n", "line 2: simulation.duration = -1"),
        ("[simulation]\ndt = 0.01\n", "simulation.dt = 0.01 is not allowed; it must not exceed the control period"),
        // A step longer than a faster control rate's period (unset, the step is that period).
        ("[controller]\nrate_hz = 2000.0\n[simulation]\ndt = 1e-3\n", "simulation.dt = 0.001 is not allowed; it must not exceed the control period 1/controller.rate_hz = 0.0005 s (leave it unset"),
        ("[reference.path]\ntype = \"helix\"\ncenter = [0.0, 0.0, 0.0]\nradius = 3.0\nclimb = 50.0\nturns = 2.0\nduration = 0.0\n", "line 7: reference.path.duration = 0"),
        ("[output]\nname = \"a/b\"\n", "line 2: output.name = \"a/b\" is not allowed"),
    ] {
        let f = dir.join("a.toml");
        std::fs::write(&f, text).unwrap();
        let (ok, _, err) = quadsim(&["model", "info", &f.display().to_string()]);
        assert!(!ok && err.contains(key), "expected '{key}' in {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn info_names_the_quadrature_and_where_its_count_comes_from() {
    let dir = temp("quadrature-info");
    let line = |text: &str| {
        let f = dir.join("s.toml");
        std::fs::write(&f, text).unwrap();
        let (ok, out, err) = quadsim(&["model", "info", &f.display().to_string()]);
        assert!(ok, "{err}");
        out.lines()
            .find(|l| l.starts_with("blade elements:"))
            .unwrap_or_default()
            .to_string()
    };
    let bemt = "[aero]\nmodel = \"complete\"\ninflow = \"bemt\"\n";
    let graded = line(bemt);
    assert!(
        graded.contains("8 Gauss-Legendre points") && graded.contains("graded"),
        "{graded}"
    );
    // Without a loss factor nothing vanishes at the ends, and nothing is graded.
    let plain = line(&format!("{bemt}prandtl_loss = \"none\"\n"));
    assert!(
        plain.contains("8 Gauss-Legendre points") && !plain.contains("graded"),
        "{plain}"
    );
    let named = line(&format!("{bemt}gauss_points = 4\n"));
    assert!(
        named.contains("4 Gauss-Legendre points each (aero.gauss_points)"),
        "{named}"
    );
}
