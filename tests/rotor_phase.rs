//! The rotors' azimuths as a state of their own (docs/physics.md §6): a two-bladed rotor's hub
//! loads carry 2/rev harmonics in phase with its azimuth, so the four rotors' relative azimuths
//! decide how their vibration adds up in the structure and, through the acceleration feedback,
//! in the control torques. Nothing restores an azimuth, so those phases are set by the start
//! and carried by every error in Ω.
//!
//! Checked on the paper's 1 m X case (elastic complete, paper dampers, the default PVA), the
//! first 4 s (the manoeuvre and most of the settling):
//! - turning every rotor by half a turn is a symmetry (the two blades swap), and the run is the
//!   same to rounding;
//! - a start at the trim's own azimuths (zero) is the default run, to the bit;
//! - turning one rotor by a quarter turn leaves the tracking as it was and moves the torque
//!   oscillation by a factor of several.

use quadsim_core::scenario::{
    InitialState, Metrics, NoRecorder, Prepared, Scenario, StateOverrides, Status,
};

fn flight(rotor_angles: Option<[f64; 4]>) -> Metrics {
    let mut s = Scenario::paper();
    s.simulation.duration = 4.0;
    if let Some(a) = rotor_angles {
        s.initial = InitialState::State(Box::new(StateOverrides {
            rotor_angles: Some(a.to_vec()),
            ..StateOverrides::default()
        }));
    }
    let m = Prepared::new(&s)
        .expect("the paper's case")
        .run(&mut NoRecorder, &mut |_| {});
    assert_eq!(m.status, Status::Completed);
    m
}

#[test]
fn a_start_at_the_trims_own_azimuths_is_the_default_run() {
    let (default, zero) = (flight(None), flight(Some([0.0; 4])));
    assert_eq!(default.rms_error, zero.rms_error);
    assert_eq!(default.torque_oscillation_rms, zero.torque_oscillation_rms);
}

#[test]
fn turning_every_rotor_by_half_a_turn_changes_nothing() {
    let pi = std::f64::consts::PI;
    let (zero, half) = (flight(Some([0.0; 4])), flight(Some([pi; 4])));
    // The same flight: the only difference is the rounding of sin π and cos π (1e-16) in the
    // rotor poses, carried through 4 s of closed loop. "The same" is the metrics baseline's
    // rule: each component within 1e-9 of its vector's largest (the y and z tracking errors are
    // rounding themselves, 1e-7 of x's).
    same_to_rounding("rms tracking error", &half.rms_error, &zero.rms_error);
    same_to_rounding(
        "torque oscillation",
        &half.torque_oscillation_rms,
        &zero.torque_oscillation_rms,
    );
}

fn same_to_rounding(what: &str, a: &[f64], b: &[f64]) {
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= 1e-9 * scale, "{what}[{k}]: {x} vs {y}");
    }
}

#[test]
fn the_torque_oscillation_depends_on_the_rotors_relative_azimuths() {
    let quarter = std::f64::consts::FRAC_PI_2;
    let (aligned, turned) = (
        flight(Some([0.0; 4])),
        flight(Some([0.0, 0.0, quarter, 0.0])),
    );
    // The tracking is the rotors' mean thrust and moments, which no azimuth changes: measured
    // 1e-5 relative (the 2/rev loads' small rectified part).
    assert!(
        (turned.rms_error[0] - aligned.rms_error[0]).abs() < 1e-3 * aligned.rms_error[0],
        "x tracking {:?} vs {:?}",
        turned.rms_error,
        aligned.rms_error
    );
    let (osc_a, osc_t) = (
        &aligned.torque_oscillation_rms,
        &turned.torque_oscillation_rms,
    );
    eprintln!("aligned {osc_a:?}\nrotor 3 turned by pi/2 {osc_t:?}");
    // Aligned, rotors 1 and 3 (same spin, opposite arms) shake the structure in opposition and
    // their oscillation nearly cancels in the control torques; a quarter turn of rotor 3 (half
    // a 2/rev period) undoes that. Measured over these 4 s: rotor 1 ×5.0, rotor 2 ×0.60.
    assert!(
        osc_t[0] > 2.0 * osc_a[0],
        "rotor 1: {} vs {}",
        osc_t[0],
        osc_a[0]
    );
    assert!(
        osc_t[1] < 0.8 * osc_a[1],
        "rotor 2: {} vs {}",
        osc_t[1],
        osc_a[1]
    );
}
