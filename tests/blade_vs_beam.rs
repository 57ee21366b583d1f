//! The paper's discretised blade against an Euler-Bernoulli cantilever (docs/physics.md §4).
//! The tests assert what the model gives; the docs and the issue note report the ratios.

use quadsim_core::rotorcraft::blade::{compare_with_cantilever, flap_modes, southwell_fit};
use quadsim_core::rotorcraft::vehicle::{FlapSpringRule, VehicleParams};

#[test]
fn eq5_blade_is_softer_and_slower_than_the_continuous_cantilever() {
    let c = compare_with_cantilever(&VehicleParams::paper()).unwrap();
    eprintln!(
        "eq. (5) blade: tip-load deflection ratio {:.4}, uniform-load ratio {:.4}, frequencies {:.2} / {:.2} rad/s vs continuous {:.2} / {:.2} (ratios {:.4}, {:.4}), damping ratios {:?}",
        c.tip_load_ratio, c.uniform_load_ratio, c.discrete_frequencies[0], c.discrete_frequencies[1],
        c.continuous_frequencies[0], c.continuous_frequencies[1], c.frequency_ratio(0), c.frequency_ratio(1), c.discrete_damping_ratios
    );
    // Static hinge calculation: tip load (5)'s k = 1.44 EI/L deflects (0.8² + 0.4²)/1.44 × 3 = 5/3
    // of the beam; uniform load 0.288 × 8 / 1.44 = 1.6.
    assert!(
        (c.tip_load_ratio - 5.0 / 3.0).abs() < 1e-6,
        "tip {}",
        c.tip_load_ratio
    );
    assert!(
        (c.uniform_load_ratio - 1.6).abs() < 1e-6,
        "uniform {}",
        c.uniform_load_ratio
    );
    assert!(c.frequency_ratio(0) < 1.0);
}

#[test]
fn matched_springs_reproduce_the_beam() {
    let tip = compare_with_cantilever(&VehicleParams {
        flap_spring_rule: FlapSpringRule::TipDeflection,
        ..VehicleParams::paper()
    })
    .unwrap();
    assert!((tip.tip_load_ratio - 1.0).abs() < 1e-6);
    let freq = VehicleParams {
        flap_spring_rule: FlapSpringRule::FirstFrequency,
        flap_damper_rule: quadsim_core::rotorcraft::vehicle::FlapDamperRule::Eq6,
        ..VehicleParams::paper()
    };
    let f = compare_with_cantilever(&freq).unwrap();
    eprintln!(
        "first-frequency spring b = {:.5} N m/rad: ratios {:.4} / {:.4}, tip {:.4}, damping {:?}",
        freq.hinge_spring(),
        f.frequency_ratio(0),
        f.frequency_ratio(1),
        f.tip_load_ratio,
        f.discrete_damping_ratios
    );
    assert!((f.frequency_ratio(0) - 1.0).abs() < 1e-6);
    // With eq. (6)'s damper the first mode then has the material's damping ratio.
    assert!((f.discrete_damping_ratios[0] - 0.0975).abs() < 1e-3 * 0.0975);
}

#[test]
fn paper_damper_gives_an_equivalent_damping_ratio() {
    let paper = compare_with_cantilever(&VehicleParams::paper()).unwrap();
    let eq6 = compare_with_cantilever(&VehicleParams {
        flap_damper_rule: quadsim_core::rotorcraft::vehicle::FlapDamperRule::Eq6,
        ..VehicleParams::paper()
    })
    .unwrap();
    eprintln!(
        "damping ratios: paper c_n = 0.0009: {:?}; eq. (6) c_n = {:.3e}: {:?}",
        paper.discrete_damping_ratios,
        VehicleParams {
            flap_damper_rule: quadsim_core::rotorcraft::vehicle::FlapDamperRule::Eq6,
            ..VehicleParams::paper()
        }
        .hinge_damper(),
        eq6.discrete_damping_ratios
    );
    // C = (c/k) K for identical hinges: ζ_r = c ω_r / (2k) exactly.
    for (z, w) in paper
        .discrete_damping_ratios
        .iter()
        .zip(&paper.discrete_frequencies)
    {
        assert!(
            (z - 0.0009 * w / (2.0 * 0.0865)).abs() < 1e-6 * z,
            "zeta {z}"
        );
    }
    // The paper's c_n is far above what xi = 0.0975 needs.
    assert!(paper.discrete_damping_ratios[0] > 5.0 * 0.0975);
}

#[test]
fn flap_frequency_rises_with_rotor_speed_as_southwell_predicts() {
    let v = VehicleParams::paper();
    let omegas = [0.0, 100.0, 200.0, 300.0, 420.0, 500.0];
    let (w0, k, misfit) = southwell_fit(&v, &omegas).unwrap();
    let still = flap_modes(
        &VehicleParams {
            hinge_damping: Some(0.0),
            ..v.clone()
        },
        0.0,
    )
    .unwrap()[0]
        .frequency;
    eprintln!("Southwell: omega0 = {w0:.3} rad/s (non-rotating {still:.3}), K = {k:.4}, max misfit {misfit:.2e}");
    assert!((w0 - still).abs() < 1e-3 * still);
    // A hinged blade is stiffened by at least the articulated-rotor value K ≥ 1.
    assert!(k > 1.0 && k < 3.0, "K = {k}");
    assert!(misfit < 0.02, "Southwell form fits within {misfit}");
}
