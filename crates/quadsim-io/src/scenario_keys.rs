//! Every scenario key with its unit, allowed values and meaning: what `quadsim scenario keys`
//! lists and `quadsim scenario show` writes as comments beside the resolved values, so that a
//! new user finds the keys without reading the API docs.
//!
//! The table is written by hand (the doc comments of the core's parameter structs are the
//! source); a test checks that every key the scenarios of every kind serialise has an entry, so
//! a new key cannot be added without one.

use quadsim_core::scenario::Scenario;

/// One key (or a family: `*` stands for one dotted segment).
pub struct KeyInfo {
    /// Dotted key, e.g. `vehicle.arm_length`.
    pub key: &'static str,
    /// SI unit, or "-" for a number without one, or "" for a name or a table.
    pub unit: &'static str,
    /// Allowed values, in words.
    pub allowed: &'static str,
    /// What it sets.
    pub about: &'static str,
    /// Whether it may be absent (then the rule named in `about` applies).
    pub optional: bool,
}

const fn k(
    key: &'static str,
    unit: &'static str,
    allowed: &'static str,
    about: &'static str,
) -> KeyInfo {
    KeyInfo {
        key,
        unit,
        allowed,
        about,
        optional: false,
    }
}

const fn opt(
    key: &'static str,
    unit: &'static str,
    allowed: &'static str,
    about: &'static str,
) -> KeyInfo {
    KeyInfo {
        optional: true,
        ..k(key, unit, allowed, about)
    }
}

/// The table, section by section in file order.
pub const KEYS: &[KeyInfo] = &[
    k("vehicle.structure_mass", "kg", "> 0", "structure (STR) mass M_STR"),
    k("vehicle.structure_inertia", "kg m^2", "three values > 0", "structure principal inertias Ixx, Iyy, Izz"),
    k("vehicle.rotor_count", "-", "integer >= 1 (even and >= 4 with the PVA controller)", "number of rotors N, evenly spaced in azimuth, spins alternating"),
    k("vehicle.arm_length", "m", ">= 0", "arm length d, centre to rotor axis"),
    k("vehicle.first_rotor_spin", "", "\"ccw\" | \"cw\" (seen from above)", "spin sense of rotor 1; the others alternate"),
    k("vehicle.rotor_mass", "kg", "> the blades' mass", "rotor mass M_S including its blades"),
    k("vehicle.rotor_spin_inertia", "kg m^2", "> the blades' spin inertia", "rotor spin inertia J_r including its blades"),
    k("vehicle.blade_count", "-", "integer >= 1", "blades per rotor B"),
    k("vehicle.blade_root_radius", "m", ">= 0", "blade root radius e"),
    k("vehicle.blade_length", "m", "> 0", "blade length l_b"),
    k("vehicle.blade_chord", "m", "> 0", "blade chord c (uniform)"),
    k("vehicle.blade_thickness", "m", "> 0", "blade thickness h; the section's second moment is c h^3 / 12"),
    k("vehicle.blade_pitch", "rad", "|x| < pi/2, with a positive hover lift coefficient", "structural angle of attack alpha_s (blade pitch, nose up); with twist, the pitch at 0.75 R"),
    k("vehicle.blade_twist", "", "{ type = \"none\" } (paper) | { type = \"linear\", tip_minus_root = ... } | { type = \"ideal\" }", "the blades' geometric twist seen by the aerodynamics: flat; linear from root to tip (rad); or hyperbolic alpha_s 0.75R/r"),
    k("vehicle.blade_twist.type", "", "\"none\" (default) | \"linear\" | \"ideal\"", "flat blades, a linear twist, or the hyperbolic ideal twist"),
    k("vehicle.blade_twist.tip_minus_root", "rad", "finite; the pitch must stay within +-pi/2 along the span", "tip pitch minus root pitch of a linear twist"),
    k("vehicle.blade_structure", "", "{ type = \"rigid\" } | { type = \"elastic\", segments = [...] }", "rigid blades, or a fixed root plus flap-hinged segments"),
    k("vehicle.blade_structure.type", "", "\"rigid\" | \"elastic\"", "rigid blades, or a fixed root plus flap-hinged segments"),
    k("vehicle.blade_structure.segments", "-", "2 or more fractions > 0 summing to 1, root first", "segment lengths as fractions of the blade (paper: [0.2, 0.4, 0.4])"),
    k("vehicle.material", "", "\"abs\" | \"pla\" | \"nylon\" | \"cfrp\" | { name, youngs_modulus, density, damping_ratio }", "blade material"),
    k("vehicle.material.name", "", "any name", "a user material's name"),
    k("vehicle.material.youngs_modulus", "Pa", "> 0", "a user material's Young's modulus E"),
    k("vehicle.material.density", "kg/m^3", "> 0", "a user material's density"),
    k("vehicle.material.damping_ratio", "-", ">= 0", "a user material's damping ratio xi, for eq. (6)"),
    k("vehicle.flap_spring_rule", "", "\"eq5\" | \"tip_deflection\" | \"first_frequency\"", "how the hinge spring follows from the material when hinge_stiffness is unset"),
    opt("vehicle.hinge_stiffness", "N m/rad", "> 0", "hinge spring b_n; unset: flap_spring_rule's value"),
    k("vehicle.flap_damper_rule", "", "\"paper\" (c_n = 0.0009) | \"eq6\"", "how the hinge damper is chosen when hinge_damping is unset (with \"eq6\" the flap modes are lightly damped: above about 540 rad/s of hover rotor speed, which any induced inflow gives, ROS2 needs simulation.dt = 5e-4)"),
    opt("vehicle.hinge_damping", "N m s/rad", ">= 0", "hinge damper c_n; unset: flap_damper_rule's value"),
    k("vehicle.gravity", "m/s^2", ">= 0 (> 0 with aerodynamics or the PVA controller)", "gravitational acceleration g, along -Z"),
    k("vehicle.motor", "", "{ type = \"ideal\" } | { type = \"dc\", torque_constant = ..., ... }", "the motors: the command is the torque (paper), or a brushed-DC motor behind an ESC lag"),
    k("vehicle.motor.type", "", "\"ideal\" (default) | \"dc\"", "the motors: the command is the torque (paper), or a brushed-DC motor behind an ESC lag"),
    k("vehicle.motor.torque_constant", "N m/A", "> 0", "K_t = K_e; 60 / (2 pi K_v) for K_v in rpm/V"),
    k("vehicle.motor.resistance", "ohm", "> 0", "winding resistance R"),
    k("vehicle.motor.supply_voltage", "V", "> 0", "supply voltage V_s"),
    k("vehicle.motor.current_limit", "A", "> 0", "current limit I_max"),
    k("vehicle.motor.friction", "N m", ">= 0", "Coulomb friction torque opposing the spin"),
    k("vehicle.motor.esc_time_constant", "s", ">= 0", "ESC first-order lag on the torque command (0: none)"),
    k("aero.model", "", "\"none\" | \"simple\" | \"complete\" | \"elastic_complete\"", "aerodynamic model: none, (8)-(9), (10)-(12), (13)-(14)"),
    k("aero.air_density", "kg/m^3", ">= 0 (> 0 with aerodynamics)", "air density rho"),
    k("aero.lift_coefficient_zero", "-", "finite", "C_L0 of (3)"),
    k("aero.lift_slope", "1/rad", ">= 0", "C_L alpha of (3)"),
    k("aero.profile_drag", "-", ">= 0", "profile drag c_d of (4)"),
    k("aero.induced_drag", "", "{ from_hover_moment = N m } | { factor = k }", "induced-drag factor k of (4), or the hover drag moment CDM_0 that sets it"),
    k("aero.induced_drag.from_hover_moment", "N m", "> the profile-drag moment at hover", "k chosen so that the simple model's hover drag moment is this (paper: 0.0561)"),
    k("aero.induced_drag.factor", "-", ">= 0", "k given directly"),
    k("aero.stall_angle", "rad", "in (0, pi/2)", "angle of attack past which C_L is held and the point counted as stalled"),
    k("aero.drag_model", "", "\"rotor_moment\" (paper (7)) | \"in_plane\"", "blade drag as a moment about the rotor axis, or as in-plane forces (with the H-force)"),
    k("aero.gauss_points", "-", "integer 1..=16", "Gauss-Legendre points per blade element (default 2 without induced inflow, 8 with BEMT, graded at the loss ends, 4 with the other inflows)"),
    k("aero.structure_drag", "N s/m", ">= 0", "structure translational drag coefficient c_TD"),
    k("aero.inflow", "", "\"none\" (paper) | \"uniform\" | \"bemt\" | \"pitt_peters\"", "induced inflow through each rotor disc: none, as in the paper; quasi-steady momentum theory (Glauert), solved at every evaluation; blade-element momentum per annulus with Prandtl's losses; or Pitt-Peters dynamic inflow, three states per rotor integrated with the vehicle"),
    k("aero.prandtl_loss", "", "\"tip_and_root\" (default) | \"tip\" | \"none\"; only with inflow = \"bemt\"", "Prandtl's loss factors of the BEMT annuli"),
    k("aero.calibrate", "", "\"none\" | \"pitch_for_omega0\"", "solve the blade pitch so that the hover trim is at the paper model's Omega0 (for comparing controllers across inflow models)"),
    k("aero.post_stall", "", "\"clip\" (default) | \"viterna\"", "the polar past the stall angle: C_L held (and C_D with it), or Viterna-Corrigan to +-180 deg (C_D rising to 1.11 + 0.018 AR at 90 deg, continuous in reverse flow)"),
    k("aero.ground", "", "{ height = ... }", "a ground plane for ground effect (Cheeseman-Bennett thrust factor on each rotor's lift); none by default"),
    k("aero.ground.height", "m", "finite", "height of the ground plane in world Z"),
    k("aero.wind", "m/s", "three finite values", "constant wind in world axes; it acts from t = 0 on a vehicle trimmed in still air"),
    k("controller.kind", "", "\"pva\" | \"none\"", "the paper's PVA controller, or constant torques"),
    k("controller.rate_hz", "Hz", "> 0", "control rate; torques are held between updates"),
    k("controller.max_torque", "N m", "> 0", "saturation CM_max per rotor"),
    k("controller.counter_drag", "", "\"model\" | \"hover\"", "counter-drag moment: (33)-(35) matched to the aerodynamic model, or the constant (33)"),
    k("controller.gains.*", "per loop (Table 1)", "finite", "PVA gains: k1..k3 of each loop (theta, phi, psi, z, x, y), kd and kdd of the outer loops"),
    k("controller.acceleration_feedback", "", "{ type = \"measured\" | \"low_pass\" | \"adaptive\", ... }", "angular-acceleration feedback: (19), a low-pass, or the adaptive correction (36)"),
    k("controller.acceleration_feedback.type", "", "\"measured\" | \"low_pass\" | \"adaptive\"", "angular-acceleration feedback: (19), a low-pass, or the adaptive correction (36)"),
    k("controller.acceleration_feedback.cutoff_hz", "Hz", "> 0", "low-pass cut-off"),
    k("controller.acceleration_feedback.tolerance", "m", "> 0", "adaptive rule's position-error tolerance"),
    k("controller.acceleration_feedback.max_weight", "-", "in [0, 1]", "adaptive rule's largest weight on the rigid-simple model's acceleration"),
    k("controller.acceleration_feedback.source", "", "\"online\" (default) | \"recorded\"", "adaptive rule's model acceleration: the rigid-simple twin at the current state, or a rigid-simple run of the same reference recorded first"),
    k("controller.noise.position", "m/sqrt(Hz)", ">= 0", "position measurement noise density"),
    k("controller.noise.velocity", "m/s/sqrt(Hz)", ">= 0", "velocity measurement noise density"),
    k("controller.noise.acceleration", "m/s^2/sqrt(Hz)", ">= 0", "linear acceleration measurement noise density"),
    k("controller.noise.attitude", "rad/sqrt(Hz)", ">= 0", "Euler angle measurement noise density"),
    k("controller.noise.rate", "rad/s/sqrt(Hz)", ">= 0", "Euler rate measurement noise density"),
    k("controller.noise.angular_acceleration", "rad/s^2/sqrt(Hz)", ">= 0", "Euler acceleration measurement noise density"),
    k("controller.noise.seed", "-", "integer", "noise generator seed"),
    opt("controller.constant_torques", "N m", "one finite value per rotor", "motor torques for kind = \"none\" (signed about +Z); unset: zero"),
    k("reference.path", "", "{ type = \"hold\" | \"step\" | \"quintic\" | \"waypoints\" | \"helix\", ... }", "the position reference"),
    k("reference.path.type", "", "\"hold\" | \"step\" | \"quintic\" | \"waypoints\" | \"helix\"", "the position reference's shape"),
    k("reference.path.position", "m", "three finite values", "hold: the position held"),
    k("reference.path.from", "m", "three finite values", "step, quintic: initial position"),
    k("reference.path.to", "m", "three finite values", "step, quintic: final position"),
    k("reference.path.start", "s", ">= 0", "when the manoeuvre starts"),
    k("reference.path.timing", "", "{ duration = s } | { limits = { max_speed, max_acceleration } }", "quintic, waypoints: each segment's duration, or speed and acceleration limits"),
    k("reference.path.timing.duration", "s", "> 0", "quintic segment duration"),
    k("reference.path.timing.limits", "", "{ max_speed, max_acceleration }", "quintic segments timed by limits"),
    k("reference.path.timing.limits.max_speed", "m/s", "> 0", "largest speed of a quintic segment"),
    k("reference.path.timing.limits.max_acceleration", "m/s^2", "> 0", "largest acceleration of a quintic segment"),
    k("reference.path.points", "m", "2 or more points of three finite values", "waypoints: the points, the first is the start"),
    k("reference.path.dwell", "s", ">= 0", "waypoints: rest at each point"),
    k("reference.path.center", "m", "three finite values", "helix: centre of the base circle"),
    k("reference.path.radius", "m", "> 0", "helix: radius"),
    k("reference.path.climb", "m", "finite", "helix: climb"),
    k("reference.path.turns", "-", "> 0", "helix: turns"),
    k("reference.path.duration", "s", "> 0", "helix: duration"),
    k("reference.yaw", "", "{ type = \"constant\", yaw } | { type = \"quintic\", from, to, start, duration }", "the yaw reference"),
    k("reference.yaw.type", "", "\"constant\" | \"quintic\"", "the yaw reference's shape"),
    k("reference.yaw.yaw", "rad", "finite", "constant yaw"),
    k("reference.yaw.from", "rad", "finite", "quintic: initial yaw"),
    k("reference.yaw.to", "rad", "finite", "quintic: final yaw"),
    k("reference.yaw.start", "s", ">= 0", "quintic: start"),
    k("reference.yaw.duration", "s", "> 0", "quintic: duration"),
    k("simulation.integrator", "", "\"ros2\" | \"rk4\" | \"dopri5\"", "integrator: ROS2 (implicit in the flap hinges; default), RK4, adaptive Dormand-Prince 5(4)"),
    k("simulation.dt", "s", "> 0, at most 1/controller.rate_hz; unset: chosen", "step (RK4, ROS2) or largest step (DOPRI5); unset: the control period, or the largest whole fraction of it stable on the blades' flap dynamics at 1.1 x hover speed"),
    k("simulation.rtol", "-", "> 0", "DOPRI5 relative tolerance"),
    k("simulation.atol", "-", "> 0", "DOPRI5 absolute tolerance"),
    k("simulation.duration", "s", "from 1/controller.rate_hz to 1e7 control periods", "simulated time, exactly"),
    k("simulation.log_rate_hz", "Hz", "> 0, at most controller.rate_hz", "logging rate (MCAP, CSV)"),
    k("simulation.divergence_limit", "m", "> 0", "a position error beyond this stops the run as diverged"),
    k("simulation.settle_band", "m", "> 0", "settling band on the position error"),
    opt("simulation.oscillation_cutoff_hz", "Hz", "> 0", "the torque-oscillation metric is the RMS above this; unset: half the hover rotor frequency"),
    k("output.mcap", "", "true | false", "write the MCAP log"),
    k("output.csv", "", "true | false", "write the CSV time series"),
    k("output.name", "", "a non-empty file name without directory separators", "name of the run's files, without extension"),
    opt("initial", "", "{ type = \"hover\" | \"rest\" | \"state\", ... }", "where the run starts; unset: trimmed hover in still air (rest without aerodynamics)"),
    k("initial.type", "", "\"hover\" | \"rest\" | \"state\"", "trimmed hover, rest, or the hover trim with parts replaced"),
    k("initial.time", "s", "in [0, simulation.duration), a control period before its end", "state: the time the run starts at (the reference is sampled at absolute time)"),
    k("initial.position", "m", "three finite values", "state: structure position, world"),
    k("initial.attitude", "rad", "three finite values", "state: Z-Y-X Euler roll, pitch, yaw"),
    k("initial.velocity", "m/s", "three finite values", "state: structure velocity, world axes"),
    k("initial.body_rates", "rad/s", "three finite values", "state: structure angular velocity, body axes"),
    k("initial.rotor_speeds", "rad/s", "one finite value per rotor", "state: rotor speeds signed about +Z"),
    k("initial.rotor_angles", "rad", "one finite value per rotor", "state: rotor spin angles (trim: 0), which set the phases of the rotors' 2/rev loads"),
    k("initial.flap_angles", "rad", "one finite value per hinge", "state: flap angles, hinges in layout order"),
    k("initial.flap_rates", "rad/s", "one finite value per hinge", "state: flap rates"),
    k("initial.q", "-", "nq finite values, unit quaternion", "state: the full configuration [x y z qw qx qy qz, joints]"),
    k("initial.v", "-", "nv finite values", "state: the full velocity [omega; v] body axes, then joints"),
    k("initial.torques", "N m", "one finite value per rotor", "state: motor torques held until the first control update"),
];

/// The entry for `key`: an exact match, else a family whose `*` matches one segment, else the
/// entry of the key with its list indices removed (`reference.path.points[2]`).
pub fn info(key: &str) -> Option<&'static KeyInfo> {
    let key = key.split('[').next().unwrap_or(key);
    KEYS.iter().find(|i| i.key == key).or_else(|| {
        KEYS.iter().find(|i| {
            i.key.strip_suffix('*').is_some_and(|prefix| {
                key.strip_prefix(prefix)
                    .is_some_and(|rest| !rest.is_empty() && !rest.contains('.'))
            })
        })
    })
}

fn comment(i: &KeyInfo) -> String {
    let unit = if i.unit.is_empty() || i.unit == "-" {
        String::new()
    } else {
        format!(" [{}]", i.unit)
    };
    format!("# {}{unit}; allowed: {}", i.about, i.allowed)
}

/// The scenario as TOML, every value with its meaning, unit and allowed values as a comment
/// above it, and the optional keys it leaves unset as commented-out lines: a file that can be
/// edited and run as is.
pub fn annotated(s: &Scenario, source: &str) -> String {
    let text = toml::to_string(s).expect("a scenario serialises as TOML");
    let mut out = format!("# The scenario of {source}, fully resolved: every key with its value.\n# Units are SI; `quadsim scenario keys` lists every key.\n");
    let mut section = String::new();
    let flush_optional = |section: &str, out: &mut String, present: &str| {
        for i in KEYS.iter().filter(|i| i.optional) {
            if let Some(name) = i.key.strip_prefix(&format!("{section}.")) {
                if !name.contains('.') && !present.contains(&format!("\n{name} = ")) {
                    out.push_str(&format!("{}\n# {name} = (unset)\n", comment(i)));
                }
            }
        }
    };
    let mut body = String::from("\n");
    for line in text.lines() {
        if let Some(h) = line.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            flush_optional(&section, &mut out, &body);
            section = h.to_string();
            body = String::from("\n");
            if let Some(i) = info(&section) {
                out.push_str(&comment(i));
                out.push('\n');
            }
            out.push_str(line);
            out.push('\n');
            continue;
        }
        if let Some((name, _)) = line.split_once(" = ") {
            body.push_str(&format!("{line}\n"));
            let key = if section.is_empty() {
                name.to_string()
            } else {
                format!("{section}.{name}")
            };
            if let Some(i) = info(&key) {
                out.push_str(&comment(i));
                out.push('\n');
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    flush_optional(&section, &mut out, &body);
    out
}

/// `quadsim scenario keys`: one line per key.
pub fn key_list() -> String {
    let mut out = String::from("key  [unit]  allowed  -- meaning\n");
    for i in KEYS {
        let unit = if i.unit.is_empty() {
            String::new()
        } else {
            format!("  [{}]", i.unit)
        };
        out.push_str(&format!(
            "{}{unit}  {}  -- {}{}\n",
            i.key,
            i.allowed,
            i.about,
            if i.optional { " (optional)" } else { "" }
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaves(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
        if let toml::Value::Table(t) = v {
            for (k, x) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.push(key.clone());
                leaves(x, &key, out);
            }
        }
    }

    /// Scenarios that between them use every variant of every tagged table and every optional
    /// key.
    fn variants() -> Vec<Scenario> {
        let texts = [
            "",
            "[vehicle]\nblade_structure = { type = \"rigid\" }\nhinge_stiffness = 0.1\nhinge_damping = 0.001\nmaterial = { name = \"x\", youngs_modulus = 2e9, density = 1000.0, damping_ratio = 0.02 }\n[aero]\ninduced_drag = { factor = 0.2 }\n[controller]\nkind = \"none\"\nconstant_torques = [0.0, 0.0, 0.0, 0.0]\nacceleration_feedback = { type = \"low_pass\", cutoff_hz = 20.0 }\n[simulation]\noscillation_cutoff_hz = 30.0\ndt = 5e-4\n[reference]\npath = { type = \"waypoints\", points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], timing = { limits = { max_speed = 1.0, max_acceleration = 1.0 } }, dwell = 1.0 }\nyaw = { type = \"quintic\", from = 0.0, to = 1.0, duration = 2.0 }\n",
            "[controller]\nacceleration_feedback = { type = \"adaptive\", tolerance = 0.05, max_weight = 0.9, source = \"recorded\" }\n[reference]\npath = { type = \"helix\", center = [0.0, 0.0, 0.0], radius = 1.0, climb = 1.0, turns = 1.0, duration = 10.0 }\n",
            "[vehicle]\nmotor = { type = \"dc\", torque_constant = 0.02, resistance = 0.3, supply_voltage = 11.1, current_limit = 10.0, friction = 0.002, esc_time_constant = 0.02 }\n[aero]\ninflow = \"uniform\"\ncalibrate = \"pitch_for_omega0\"\npost_stall = \"viterna\"\nground = { height = 0.0 }\n[reference]\npath = { type = \"hold\", position = [0.0, 0.0, 1.0] }\n",
            "[reference]\npath = { type = \"step\", from = [0.0, 0.0, 0.0], to = [1.0, 0.0, 0.0] }\n",
            "[vehicle]\nblade_twist = { type = \"linear\", tip_minus_root = -0.1 }\n[aero]\ninflow = \"bemt\"\nprandtl_loss = \"tip\"\n",
            "[vehicle]\nblade_twist = { type = \"ideal\" }\n[aero]\ninflow = \"pitt_peters\"\ngauss_points = 6\n",
            "[initial]\ntype = \"state\"\ntime = 0.5\nposition = [0.0, 0.0, 1.0]\nattitude = [0.1, 0.0, 0.0]\nvelocity = [0.0, 0.0, 0.0]\nbody_rates = [0.0, 0.0, 0.0]\nrotor_speeds = [1.0, -1.0, 1.0, -1.0]\nrotor_angles = [0.0, 0.5, 1.0, 1.5]\nflap_angles = []\nflap_rates = []\nq = []\nv = []\ntorques = [0.0, 0.0, 0.0, 0.0]\n",
        ];
        texts
            .iter()
            .map(|t| crate::scenario_file::parse(t, "<variant>").unwrap_or_else(|e| panic!("{e}")))
            .collect()
    }

    #[test]
    fn every_key_that_scenarios_serialise_has_an_entry() {
        for s in variants() {
            let mut keys = Vec::new();
            leaves(&toml::Value::try_from(&s).unwrap(), "", &mut keys);
            for key in keys {
                let section = [
                    "vehicle",
                    "aero",
                    "controller",
                    "reference",
                    "simulation",
                    "output",
                ];
                if section.contains(&key.as_str())
                    || key == "controller.gains"
                    || key == "controller.noise"
                {
                    continue;
                }
                assert!(info(&key).is_some(), "no entry for scenario key '{key}'");
            }
        }
    }

    #[test]
    fn every_entry_is_a_key_of_some_scenario() {
        let mut all = Vec::new();
        for s in variants() {
            leaves(&toml::Value::try_from(&s).unwrap(), "", &mut all);
        }
        for i in KEYS {
            let prefix = i.key.trim_end_matches('*');
            assert!(
                all.iter()
                    .any(|k| k == i.key || (i.key.ends_with('*') && k.starts_with(prefix))),
                "entry '{}' is no scenario key",
                i.key
            );
        }
    }

    #[test]
    fn the_annotated_scenario_reads_back_as_the_same_scenario() {
        for s in variants() {
            let text = annotated(&s, "<test>");
            let back = crate::scenario_file::parse(&text, "<annotated>").unwrap();
            assert_eq!(back, s);
            assert!(
                text.contains(
                    "# arm length d, centre to rotor axis [m]; allowed: >= 0\narm_length = 0.3"
                ),
                "{text}"
            );
        }
        let text = annotated(&Scenario::paper(), "<test>");
        assert!(text.contains("# hinge_stiffness = (unset)"), "{text}");
    }
}
