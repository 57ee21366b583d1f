//! Hostile input and faults, one regression test per defect found by trying about a hundred bad
//! scenario files, sweep files and arguments: no panic, no hang, no silent loss or wrong result.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use common::{quadsim, quadsim_code, temp};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// A fast run: rigid blades, simple aerodynamics.
const QUICK: &str =
    "[vehicle]\nblade_structure = { type = \"rigid\" }\n[aero]\nmodel = \"simple\"\n";

#[test]
fn inputs_that_used_to_panic_in_the_aba_are_named_errors_or_runs() {
    let dir = temp("panics");
    let out = dir.join("out").display().to_string();
    for (text, key) in [
        ("[aero]\nair_density = 0.0\n", "aero.air_density = 0"),
        ("[vehicle]\ngravity = 0.0\n", "vehicle.gravity = 0"),
        (
            "[vehicle]\nblade_pitch = 0.0\n",
            "positive hover lift coefficient",
        ),
    ] {
        let f = write(&dir, "s.toml", text);
        let (code, _, err) = quadsim_code(&["run", &f, "--out", &out]);
        assert_eq!(code, Some(1), "{text}: {err}");
        assert!(err.contains(key) && err.contains("line 2"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Ten segments: runs (or diverges) without a panic.
    let f = write(
        &dir,
        "s.toml",
        "[vehicle]\nblade_structure = { type = \"elastic\", segments = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1] }\n[simulation]\nduration = 0.1\n",
    );
    let (code, _, err) = quadsim_code(&["run", &f, "--out", &out]);
    assert!(matches!(code, Some(0 | 3)), "{code:?} {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn model_modes_ends_for_every_rotor_count() {
    let dir = temp("modes");
    for n in [5, 6, 8, 16] {
        let f = write(
            &dir,
            "s.toml",
            &format!("[vehicle]\nrotor_count = {n}\nblade_structure = {{ type = \"rigid\" }}\n[controller]\nkind = \"none\"\n"),
        );
        let (code, text, err) = quadsim_code(&["model", "modes", &f]);
        assert!(!err.contains("panicked"), "{n}: {err}");
        if n % 2 == 0 {
            assert_eq!(code, Some(0), "{n} rotors: {err}");
            assert!(text.contains("at hover"), "{text}");
        } else {
            // The modes at rest, then a named error: no hover with an odd rotor count.
            assert_eq!(code, Some(1));
            assert!(
                text.contains("at rest") && err.contains("yaw moment"),
                "{text}{err}"
            );
        }
    }
}

fn small_sweep(dir: &Path, duration: f64) -> String {
    write(
        dir,
        "sweep.toml",
        &format!("[base.vehicle]\nblade_structure = {{ type = \"rigid\" }}\n[base.aero]\nmodel = \"simple\"\n[base.simulation]\nduration = {duration}\n[[axis]]\nkey = \"controller.gains.k1_theta\"\nvalues = [0.3, 0.4, 0.5, 0.6]\n"),
    )
}

#[test]
fn a_sweep_reports_only_its_own_runs_when_the_summary_holds_others() {
    let dir = temp("earlier-base");
    let out = dir.join("out").display().to_string();
    let f = small_sweep(&dir, 1.0);
    assert!(quadsim(&["sweep", &f, "--out", &out]).0);
    let f = small_sweep(&dir, 1.5);
    let (ok, text, err) = quadsim(&["sweep", &f, "--out", &out, "--mcap", "best:3"]);
    assert!(ok, "{err}");
    assert!(text.contains("sweep: 4 runs (4 done now"), "{text}");
    assert!(text.contains("best 4 by"), "{text}");
    assert!(text.contains("also holds 4 rows of other sweeps"), "{text}");
    let ranked: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(ranked.len(), 4, "{text}");
    let logs = std::fs::read_dir(dir.join("out/runs")).unwrap().count();
    assert_eq!(logs, 3, "best:3 writes three logs");
    // Both sweeps' rows stay in the file.
    let summary = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 9);
}

#[test]
fn a_malformed_summary_line_is_moved_aside_and_no_row_is_lost() {
    let dir = temp("malformed");
    let out = dir.join("out");
    let f = small_sweep(&dir, 1.0);
    assert!(quadsim(&["sweep", &f, "--out", &out.display().to_string()]).0);
    let path = out.join("summary.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[1].push_str(",extra");
    // CRLF, as a spreadsheet on Windows writes it.
    std::fs::write(&path, lines.join("\r\n") + "\r\n").unwrap();
    let (ok, stdout, err) = quadsim(&["sweep", &f, "--out", &out.display().to_string()]);
    assert!(ok, "{err}");
    assert!(
        err.contains("summary.rejected.csv") && err.contains("line 2"),
        "{err}"
    );
    assert!(
        stdout.contains("(1 done now"),
        "only the bad line's run is redone: {stdout}"
    );
    let again = std::fs::read_to_string(&path).unwrap();
    assert_eq!(again.lines().count(), 5);
    assert!(!again.contains('\r'));
    let aside = std::fs::read_to_string(out.join("summary.rejected.csv")).unwrap();
    assert!(aside.trim_end().ends_with(",extra"), "{aside}");
}

#[test]
fn a_second_sweep_into_the_same_folder_is_refused() {
    let dir = temp("lock");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let f = small_sweep(&dir, 1.0);
    // Hold the lock as a running sweep would.
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(out.join(".quadsim-sweep.lock"))
        .unwrap();
    lock.lock().unwrap();
    let (ok, _, err) = quadsim(&["sweep", &f, "--out", &out.display().to_string()]);
    assert!(!ok && err.contains("another quadsim sweep"), "{err}");
    drop(lock);
    assert!(quadsim(&["sweep", &f, "--out", &out.display().to_string()]).0);
}

#[test]
fn unbounded_inputs_are_refused_and_threads_are_capped_at_the_runs() {
    let dir = temp("bounds");
    let out = dir.join("out");
    let f = write(&dir, "s.toml", "[simulation]\nduration = 1e9\n");
    let (code, _, err) = quadsim_code(&["run", &f, "--out", &out.display().to_string()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("simulation.duration = 1000000000"), "{err}");
    assert!(!out.exists(), "nothing written");
    for text in [
        "[[axis]]\nkey = \"aero.structure_drag\"\nrange = { from = 0.0, to = 1.0, count = 1000000000 }\n",
        "mode = \"random\"\ncount = 1000000000\n[[axis]]\nkey = \"aero.structure_drag\"\nrange = { from = 0.0, to = 1.0, count = 2 }\n",
    ] {
        let f = write(&dir, "big.toml", text);
        let (code, _, err) = quadsim_code(&["sweep", &f, "--dry-run"]);
        assert_eq!(code, Some(1), "{err}");
        assert!(err.contains("at most 1000000"), "{err}");
    }
    let f = small_sweep(&dir, 0.5);
    let (ok, text, err) = quadsim(&[
        "sweep",
        &f,
        "--out",
        &out.display().to_string(),
        "--jobs",
        "10000",
    ]);
    assert!(ok && text.contains("on 4 threads"), "{text}{err}");
}

#[test]
fn a_killed_run_never_leaves_a_mix_of_two_runs() {
    let dir = temp("killed-run");
    let out = dir.join("out");
    let short = write(
        &dir,
        "short.toml",
        &format!("{QUICK}[simulation]\nduration = 0.5\n"),
    );
    assert!(quadsim(&["run", &short, "--out", &out.display().to_string()]).0);
    let before = std::fs::read(out.join("run.metrics.json")).unwrap();
    let mcap_before = std::fs::read(out.join("run.mcap")).unwrap();
    let long = write(&dir, "long.toml", "[simulation]\nduration = 600\n");
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadsim"))
        .args(["run", &long, "--out", &out.display().to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let partial = out.join("run.mcap.partial");
    let started = std::time::Instant::now();
    while !partial.exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(partial.exists());
    assert_eq!(std::fs::read(out.join("run.metrics.json")).unwrap(), before);
    assert_eq!(std::fs::read(out.join("run.mcap")).unwrap(), mcap_before);
}

#[test]
fn durations_are_simulated_exactly_or_refused() {
    let dir = temp("duration");
    let out = dir.join("out");
    let f = write(
        &dir,
        "s.toml",
        &format!("{QUICK}[simulation]\nduration = 1e-5\n"),
    );
    let (code, _, err) = quadsim_code(&["run", &f, "--out", &out.display().to_string()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("one control period"), "{err}");
    let f = write(
        &dir,
        "s.toml",
        &format!("{QUICK}[simulation]\nduration = 0.0016\n"),
    );
    let (code, _, err) = quadsim_code(&["run", &f, "--out", &out.display().to_string()]);
    assert_eq!(code, Some(0), "{err}");
    let json = std::fs::read_to_string(out.join("run.metrics.json")).unwrap();
    assert!(json.contains("\"simulated_time\": 0.0016"), "{json}");
    // The file says what produced it: the package's version and its numerics'.
    let parsed: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(parsed["quadsim"]["version"], env!("CARGO_PKG_VERSION"));
    assert!(parsed["quadsim"]["numerics"].as_u64() >= Some(1), "{json}");
    assert!(
        err.contains("warning") && err.contains("after the run ends"),
        "a reference longer than the run is warned about: {err}"
    );
}

#[test]
fn linearize_keeps_a_dotted_output_name() {
    let dir = temp("linearize-name");
    let base = dir.join("run_1.5ms");
    let (ok, _, err) = quadsim(&["model", "linearize", "--out", &base.display().to_string()]);
    assert!(ok, "{err}");
    assert!(dir.join("run_1.5ms.json").exists() && dir.join("run_1.5ms.mat").exists());
}

#[test]
fn a_diverged_run_exits_3_and_names_the_stable_step() {
    // RK4 on the paper's elastic blade needs about 1e-4 s (its second flap mode is overdamped,
    // with a real eigenvalue near −2.5e4 /s): at 1e-3 s one step's amplification on the flap
    // dynamics is far above 1, and the hint names the largest stable whole fraction of the
    // control period, the step taken when simulation.dt is unset (9 steps, 1.111e-4 s).
    let dir = temp("diverged");
    let case =
        "[simulation]\nintegrator = \"rk4\"\nduration = 0.5\n[output]\nmcap = false\ncsv = false\n";
    let f_given = write(
        &dir,
        "given.toml",
        &case.replace("duration", "dt = 1e-3\nduration"),
    );
    let out = dir.join("out").display().to_string();
    let (code, _, err) = quadsim_code(&["run", &f_given, "--out", &out]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("diverged at t =")
            && err.contains("spectral radius")
            && err.contains("try simulation.dt = 1.111e-4 s"),
        "{err}"
    );
    // Unset, the step is that one, and the run completes.
    let unset = write(&dir, "unset.toml", case);
    let (code, text, err) = quadsim_code(&["run", &unset, "--out", &out]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        text.contains("RK4 at dt = 1.1111e-4 s, 9 steps per control period"),
        "{text}"
    );
}

#[test]
fn a_ros2_run_on_fast_lightly_damped_blades_takes_a_stable_step_and_names_an_unstable_one() {
    // The eq. (6) dampers leave the flap modes lightly damped, and a low pitch spins the rotors
    // at 587 rad/s: the rotor's centrifugal stiffening, which ROS2 does not treat implicitly,
    // makes one 1 ms step unstable on the second flap mode (spectral radius 1.4 at hover), and
    // a run at 1e-3 s diverges at about 0.09 s. With simulation.dt unset the run takes two
    // steps per control period and completes; with 1e-3 s given, the hint names the step (not
    // the controller) and the one that runs.
    let dir = temp("ros2-centrifugal");
    let case = "[vehicle]\nflap_damper_rule = \"eq6\"\nblade_pitch = 0.085\n[aero]\nmodel = \"elastic_complete\"\n[output]\nmcap = false\ncsv = false\n[simulation]\nduration = 0.5\n";
    let out = dir.join("out").display().to_string();
    let f = write(&dir, "s.toml", case);
    let (code, text, err) = quadsim_code(&["run", &f, "--out", &out]);
    assert_eq!(code, Some(0), "the chosen step runs: {err}");
    assert!(
        text.contains("ROS2 at dt = 5.0000e-4 s, 2 steps per control period"),
        "{text}"
    );
    let f = write(&dir, "given.toml", &format!("{case}dt = 1e-3\n"));
    let (code, _, err) = quadsim_code(&["run", &f, "--out", &out]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("centrifugal") && err.contains("try simulation.dt = 5.000e-4 s"),
        "{err}"
    );
}

#[test]
fn a_one_metre_x_run_in_a_two_metre_per_second_crosswind_completes() {
    let dir = temp("wind");
    let f = write(
        &dir,
        "s.toml",
        "[aero]\nwind = [0.0, 2.0, 0.0]\n[simulation]\nduration = 6.0\n",
    );
    let out = dir.join("out");
    let (code, text, err) = quadsim_code(&["run", &f, "--out", &out.display().to_string()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(text.contains("status: completed"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.metrics.json")).unwrap())
            .unwrap();
    // Blown off course by the wind but held: the PVA law has no integral term, so a steady
    // offset remains; it stays within a few centimetres.
    let max_y = json["metrics"]["max_error"][1].as_f64().unwrap();
    assert!(max_y > 1e-3 && max_y < 0.05, "max y error {max_y} m");
}

#[test]
fn messages_name_the_real_cause_in_the_users_words() {
    let dir = temp("messages");
    let out = dir.join("out").display().to_string();
    for (text, wanted) in [
        ("[vehicle]\nstructure_mass = 10\n", "total mass"),
        ("[vehicle]\nrotor_count = 1\n", "vehicle.rotor_count = 1"),
        ("[output]\nname = \"a/b\"\n", "output.name = \"a/b\""),
    ] {
        let f = write(&dir, "s.toml", text);
        let (code, _, err) = quadsim_code(&["run", &f, "--out", &out]);
        assert_eq!(code, Some(1));
        assert!(err.contains(wanted), "{text}: {err}");
        assert!(!err.contains(" = 0 is not allowed"), "{err}");
    }
    // Errors in a sweep's [base] and in one run cite the user's own lines.
    let f = write(
        &dir,
        "sw.toml",
        "# a comment\n[base.vehicle]\n\nrotor_mass = -1\n[[axis]]\nkey = \"controller.gains.k1_z\"\nvalues = [0.1]\n",
    );
    let (_, _, err) = quadsim(&["sweep", &f, "--dry-run"]);
    assert!(
        err.contains("[base], line 4: vehicle.rotor_mass = -1"),
        "{err}"
    );
    let f = write(
        &dir,
        "sw.toml",
        "# a comment\n\n[[axis]]\nkey = \"vehicle.rotor_mass\"\nvalues = [0.035, -1.0]\n",
    );
    let (_, _, err) = quadsim(&["sweep", &f, "--dry-run"]);
    assert!(err.contains("line 4: vehicle.rotor_mass = -1"), "{err}");
    // The run summary speaks the scenario file's names.
    let f = write(
        &dir,
        "s.toml",
        &format!("{QUICK}[simulation]\nduration = 0.1\n"),
    );
    let (_, text, _) = quadsim(&["run", &f, "--out", &out]);
    assert!(
        text.contains("simple aerodynamics") && text.contains("controller pva"),
        "{text}"
    );
    assert!(
        !text.contains("Simple") && !text.contains("Measured"),
        "{text}"
    );
}

#[test]
fn a_closed_pipe_ends_the_run_quietly() {
    let dir = temp("pipe");
    let f = write(
        &dir,
        "s.toml",
        &format!("{QUICK}[simulation]\nduration = 0.2\n"),
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadsim"))
        .args(["run", &f, "--out", &dir.join("out").display().to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // The reader is gone (as `| head -1` exits).
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(first.starts_with("quadsim run"));
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

#[test]
fn scenario_show_prints_a_file_that_runs_as_is_and_keys_lists_every_key() {
    let dir = temp("show");
    let (ok, shown, err) = quadsim(&["scenario", "show", "../../scenarios/paper/fig17_helix.toml"]);
    assert!(ok, "{err}");
    assert!(
        shown.contains("# arm length d, centre to rotor axis [m]; allowed: >= 0\narm_length = 0.3")
    );
    let f = write(&dir, "shown.toml", &shown);
    let (ok, _, err) = quadsim(&["model", "info", &f]);
    assert!(ok, "the shown file reads back: {err}");
    let (ok, keys, _) = quadsim(&["scenario", "keys"]);
    assert!(
        ok && keys.contains("simulation.dt  [s]") && keys.contains("initial.q"),
        "{keys}"
    );
}

#[test]
fn off_a_terminal_progress_comes_as_plain_lines() {
    let dir = temp("progress");
    let f = write(
        &dir,
        "s.toml",
        &format!("{QUICK}[simulation]\nduration = 2.0\n"),
    );
    let out = Command::new(env!("CARGO_BIN_EXE_quadsim"))
        .args(["run", &f, "--out", &dir.join("out").display().to_string()])
        .env("QUADSIM_PROGRESS_EVERY_S", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success());
    assert!(
        err.lines().filter(|l| l.starts_with("progress: ")).count() >= 2,
        "{err}"
    );
    assert!(!err.contains('\u{1b}'), "no terminal control codes: {err}");
}
