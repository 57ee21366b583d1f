//! The scenario and sweep parsers survive garbage: 100,000 random mutations of the shipped
//! scenario files and of small sweeps each come back `Ok` or a named error, never a panic, and
//! each in bounded time. Plain loop over a seeded generator (no fuzzing dependency): the same
//! inputs every run, so a failure reproduces from its printed index.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use quadsim_core::math::rng::SplitMix64;
use quadsim_io::{scenario_file, sweep::Sweep};

/// Inputs tried: scenario files, then sweep files.
const SCENARIO_INPUTS: usize = 80_000;
const SWEEP_INPUTS: usize = 20_000;
/// Far above any honest parse (tens of microseconds to a few milliseconds): a hang, not noise.
const SLOW: Duration = Duration::from_secs(5);

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn scenario_seeds() -> Vec<String> {
    let mut out = Vec::new();
    for sub in ["paper", "vehicles"] {
        for e in std::fs::read_dir(scenarios_dir().join(sub)).expect("scenarios exist") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "toml") {
                out.push(std::fs::read_to_string(p).expect("readable"));
            }
        }
    }
    out.sort();
    out
}

const SWEEP_SEEDS: [&str; 3] = [
    r#"
[base.simulation]
duration = 0.5
[[axis]]
key = "controller.gains.k1_theta"
values = [0.3, 0.5]
[[axis]]
key = "vehicle.material"
values = ["abs", { name = "x", youngs_modulus = 2e9, density = 1100.0, damping_ratio = 0.05 }]
"#,
    r#"
mode = "latin_hypercube"
count = 3
seed = 4
base = "../vehicles/paper_rigid.toml"
[[axis]]
key = "aero.structure_drag"
range = { from = 0.001, to = 0.01, count = 2, scale = "log" }
"#,
    r#"
mode = "random"
count = 2
[base.aero]
model = "simple"
[[axis]]
key = "vehicle.blade_structure"
values = [{ type = "rigid" }, { type = "elastic", segments = [0.2, 0.4, 0.4] }]
"#,
];

/// Tokens that TOML and the scenario schema care about, and values at the edges.
const TOKENS: [&str; 24] = [
    "=",
    "[",
    "]",
    "{",
    "}",
    "\"",
    ",",
    ".",
    "\n",
    "#",
    "[[axis]]",
    "[vehicle]",
    "key",
    "values",
    "true",
    "nan",
    "inf",
    "-0.0",
    "1e308",
    "-1",
    "0",
    "18446744073709551616",
    "\"abs\"",
    "{ type = \"elastic\", segments = [] }",
];

fn mutate(rng: &mut SplitMix64, text: &str) -> String {
    let mut b: Vec<u8> = text.as_bytes().to_vec();
    let ops = 1 + (rng.next_f64() * 4.0) as usize;
    for _ in 0..ops {
        let at = |rng: &mut SplitMix64, len: usize| (rng.next_f64() * (len + 1) as f64) as usize;
        let i = at(rng, b.len()).min(b.len());
        match (rng.next_f64() * 6.0) as usize {
            0 => {
                // Replace a byte by a random printable one.
                if i < b.len() {
                    b[i] = 32 + (rng.next_f64() * 95.0) as u8;
                }
            }
            1 => {
                // Delete a span.
                let j = (i + (rng.next_f64() * 40.0) as usize).min(b.len());
                b.drain(i..j);
            }
            2 => {
                // Insert a token.
                let t = TOKENS[(rng.next_f64() * TOKENS.len() as f64) as usize % TOKENS.len()];
                b.splice(i..i, t.bytes());
            }
            3 => {
                // Duplicate a line (duplicate keys and tables).
                let s = String::from_utf8_lossy(&b).into_owned();
                let lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let k = (rng.next_f64() * lines.len() as f64) as usize % lines.len();
                    let mut v: Vec<&str> = lines.clone();
                    v.insert(k, lines[k]);
                    b = v.join("\n").into_bytes();
                }
            }
            4 => {
                // Replace a digit by another (changes numbers and counts).
                if let Some(p) = b[i..].iter().position(|c| c.is_ascii_digit()) {
                    b[i + p] = b'0' + (rng.next_f64() * 10.0) as u8 % 10;
                }
            }
            _ => {
                // A random byte, possibly not UTF-8 (read lossily, as a file would fail to).
                b.insert(i, (rng.next_f64() * 256.0) as u8);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Runs `parse` on `input`, failing the test on a panic or a hang.
fn survives<T, E: std::fmt::Display>(
    what: &str,
    n: usize,
    input: &str,
    parse: impl FnOnce() -> Result<T, E>,
) -> bool {
    let started = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(parse));
    let took = started.elapsed();
    assert!(
        took < SLOW,
        "{what} input {n} took {took:?} to parse:\n{input}"
    );
    match result {
        Ok(Ok(_)) => true,
        Ok(Err(e)) => {
            // A named error says where: never an empty message.
            assert!(
                !e.to_string().trim().is_empty(),
                "{what} input {n}: empty error"
            );
            false
        }
        Err(_) => panic!("{what} input {n} panicked the parser:\n{input}"),
    }
}

#[test]
fn a_hundred_thousand_mutated_scenarios_and_sweeps_parse_or_fail_cleanly() {
    // The panic messages of caught panics would flood the output; the assertion reports them.
    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = SplitMix64::new(2015);
    let seeds = scenario_seeds();
    assert!(seeds.len() >= 15);
    let mut ok = 0;
    for n in 0..SCENARIO_INPUTS {
        let text = mutate(&mut rng, &seeds[n % seeds.len()]);
        ok += survives("scenario", n, &text, || {
            scenario_file::parse(&text, "<fuzz>")
        }) as usize;
    }
    let dir = scenarios_dir().join("sweeps");
    let mut sweeps_ok = 0;
    for n in 0..SWEEP_INPUTS {
        let text = mutate(&mut rng, SWEEP_SEEDS[n % SWEEP_SEEDS.len()]);
        sweeps_ok += survives("sweep", n, &text, || Sweep::parse(&text, "<fuzz>", &dir)) as usize;
    }
    let _ = std::panic::take_hook();
    eprintln!(
        "{SCENARIO_INPUTS} scenario inputs ({ok} parsed), {SWEEP_INPUTS} sweep inputs ({sweeps_ok} parsed)"
    );
    // The mutations are mild enough that some inputs stay valid, so the Ok path is exercised.
    assert!(ok > 100 && sweeps_ok > 10, "{ok} {sweeps_ok}");
}
