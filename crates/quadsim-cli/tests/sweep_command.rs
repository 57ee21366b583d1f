//! `quadsim sweep` end to end: determinism across thread counts, kill and resume, divergence,
//! bad axis keys.

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};

use common::{quadsim, temp};

/// Starts a one-thread sweep in the background and waits until `summary.csv` has `lines` lines.
fn start_and_wait(file: &str, out: &Path, lines: usize, piped: bool) -> Child {
    let io = || if piped { Stdio::piped() } else { Stdio::null() };
    let child = Command::new(env!("CARGO_BIN_EXE_quadsim"))
        .args([
            "sweep",
            file,
            "--out",
            &out.display().to_string(),
            "--jobs",
            "1",
        ])
        .stdout(io())
        .stderr(io())
        .spawn()
        .unwrap();
    let summary = out.join("summary.csv");
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&summary)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < lines
        && started.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

/// A quick sweep: rigid simple model, `duration` s, two gains × `n` values.
fn sweep_file(dir: &Path, n: usize, duration: f64, extra: &str) -> String {
    let vals: Vec<String> = (0..n)
        .map(|i| format!("{}", 0.3 + 0.1 * i as f64))
        .collect();
    let text = format!(
        "[base.vehicle]\nblade_structure = {{ type = \"rigid\" }}\n[base.aero]\nmodel = \"simple\"\n[base.simulation]\nduration = {duration}\n\n[[axis]]\nkey = \"controller.gains.k1_theta\"\nvalues = [{}]\n\n[[axis]]\nkey = \"controller.gains.k2_theta\"\nvalues = [0.2, 0.3]\n{extra}",
        vals.join(", ")
    );
    let p = dir.join("sweep.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// Summary rows sorted by id, without the wall-time column.
fn rows(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let mut r: Vec<String> = text
        .lines()
        .skip(1)
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    r.sort();
    r
}

#[test]
fn jobs_one_and_two_give_bit_identical_rows() {
    let dir = temp("jobs");
    let f = sweep_file(&dir, 3, 1.5, "");
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert!(
        quadsim(&[
            "sweep",
            &f,
            "--out",
            &a.display().to_string(),
            "--jobs",
            "1"
        ])
        .0
    );
    assert!(
        quadsim(&[
            "sweep",
            &f,
            "--out",
            &b.display().to_string(),
            "--jobs",
            "2"
        ])
        .0
    );
    let (ra, rb) = (rows(&a), rows(&b));
    assert_eq!(ra.len(), 6);
    assert_eq!(ra, rb);
}

#[test]
fn a_killed_sweep_resumes_with_only_the_unfinished_runs() {
    let dir = temp("resume");
    let f = sweep_file(&dir, 6, 2.0, "");
    let reference = dir.join("reference");
    assert!(
        quadsim(&[
            "sweep",
            &f,
            "--out",
            &reference.display().to_string(),
            "--jobs",
            "2"
        ])
        .0
    );
    let out = dir.join("killed");
    // A few rows, then kill -9 (no chance to clean up).
    let mut child = start_and_wait(&f, &out, 4, false);
    child.kill().unwrap();
    child.wait().unwrap();
    let before = rows(&out).len();
    assert!((3..12).contains(&before), "{before} rows before the kill");
    let (ok, text, err) = quadsim(&[
        "sweep",
        &f,
        "--out",
        &out.display().to_string(),
        "--jobs",
        "2",
    ]);
    assert!(ok, "{err}");
    let expected = format!("({} done now", 12 - before);
    assert!(
        text.contains(&expected) && text.contains(&format!("{before} already complete")),
        "{text}"
    );
    assert_eq!(rows(&out), rows(&reference));
    // A third start has nothing left to do.
    let (_, text, _) = quadsim(&["sweep", &f, "--out", &out.display().to_string()]);
    assert!(
        text.contains("(0 done now") && text.contains("12 already complete"),
        "{text}"
    );
}

#[test]
fn a_diverging_run_is_a_row_and_the_sweep_goes_on() {
    let dir = temp("diverge");
    let f = sweep_file(
        &dir,
        1,
        3.0,
        "\n[[axis]]\nkey = \"controller.gains.k1_phi\"\nvalues = [0.5, -80.0]\n",
    );
    let out = dir.join("out").display().to_string();
    let (ok, text, err) = quadsim(&["sweep", &f, "--out", &out]);
    assert!(ok, "diverged runs do not fail the sweep by default: {err}");
    let summary = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    let diverged: Vec<&str> = summary
        .lines()
        .filter(|l| l.contains(",diverged,"))
        .collect();
    assert_eq!(diverged.len(), 2, "{summary}");
    assert!(
        diverged.iter().all(|l| l.contains("at t = ")),
        "reason with time: {diverged:?}"
    );
    assert_eq!(
        summary
            .lines()
            .filter(|l| l.contains(",completed,"))
            .count(),
        2
    );
    assert!(text.contains("2 diverged or failed"), "{text}");
    let (ok, _, err) = quadsim(&["sweep", &f, "--out", &out, "--fail-on-diverged"]);
    assert!(!ok && err.contains("diverged"), "{err}");
}

#[test]
fn a_bad_axis_key_is_rejected_before_any_run_with_the_nearest_keys() {
    let dir = temp("badkey");
    let text = "[[axis]]\nkey = \"controller.gains.k1_thetaa\"\nvalues = [0.5]\n";
    let f = dir.join("bad.toml");
    std::fs::write(&f, text).unwrap();
    let out = dir.join("out");
    let (ok, _, err) = quadsim(&[
        "sweep",
        &f.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("'controller.gains.k1_thetaa' is not a scenario key")
            && err.contains("controller.gains.k1_theta"),
        "{err}"
    );
    assert!(!out.exists(), "nothing ran");
    // A bad value is named with its run, also before anything runs.
    std::fs::write(
        &f,
        "[[axis]]\nkey = \"controller.rate_hz\"\nvalues = [1000.0, -5.0]\n",
    )
    .unwrap();
    let (ok, _, err) = quadsim(&[
        "sweep",
        &f.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(!ok && err.contains("controller.rate_hz = -5"), "{err}");
    assert!(!out.exists());
}

#[test]
fn dry_run_lists_the_default_sweep() {
    let (ok, text, _) = quadsim(&["sweep", "--dry-run"]);
    assert!(ok);
    assert!(text.starts_with("108 runs over controller.gains.k1_theta, controller.gains.k2_theta, controller.gains.k3_theta, vehicle.material"), "{text}");
    let ids: std::collections::HashSet<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(ids.len(), 108, "ids are unique");
    // Any scenario key is an axis: a model name, a reference parameter, the step.
    let dir = temp("keys");
    let f = dir.join("keys.toml");
    std::fs::write(
        &f,
        "[base.vehicle]\nblade_structure = { type = \"rigid\" }\n[[axis]]\nkey = \"aero.model\"\nvalues = [\"simple\", \"complete\"]\n[[axis]]\nkey = \"reference.path.to\"\nvalues = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\n[[axis]]\nkey = \"simulation.dt\"\nrange = { from = 1e-4, to = 5e-4, count = 2 }\n",
    )
    .unwrap();
    let (ok, text, err) = quadsim(&["sweep", &f.display().to_string(), "--dry-run"]);
    assert!(
        ok && text.starts_with("8 runs over aero.model, reference.path.to, simulation.dt"),
        "{text}{err}"
    );
}

#[test]
fn ctrl_c_finishes_the_runs_in_flight_and_the_sweep_resumes() {
    let dir = temp("sigint");
    let f = sweep_file(&dir, 6, 2.0, "");
    let out = dir.join("out");
    let child = start_and_wait(&f, &out, 3, true);
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let output = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(130),
        "an interrupted sweep exits with SIGINT's shell code"
    );
    assert!(text.contains("INTERRUPTED"), "{text}");
    let done = rows(&out).len();
    assert!(done < 12, "stopped early ({done} rows)");
    // Every row written is whole, and the next start finishes the rest.
    let (ok, text, _) = quadsim(&["sweep", &f, "--out", &out.display().to_string()]);
    assert!(
        ok && text.contains(&format!("{done} already complete")),
        "{text}"
    );
    assert_eq!(rows(&out).len(), 12);
}

#[test]
fn twenty_kills_at_random_moments_lose_and_duplicate_no_row() {
    let dir = temp("kill20");
    // 80 runs of 10 s: about 2 s of work on 2 threads, so that most of the 20 kills (5-205 ms
    // apart, each resuming the last) fall mid-sweep.
    let f = sweep_file(&dir, 40, 10.0, "");
    let reference = dir.join("reference");
    assert!(quadsim(&["sweep", &f, "--out", &reference.display().to_string()]).0);
    let out = dir.join("killed");
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut mid_sweep = 0;
    for _ in 0..20 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_quadsim"))
            .args([
                "sweep",
                &f,
                "--out",
                &out.display().to_string(),
                "--jobs",
                "2",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // xorshift: reproducible "random" moments between 5 and 205 ms.
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        std::thread::sleep(std::time::Duration::from_millis(5 + state % 200));
        let _ = child.kill(); // SIGKILL; harmless if it already finished
        child.wait().unwrap();
        if !out.join("summary.csv").exists() {
            continue; // killed before it started writing
        }
        // Every row in the file is whole and appears once.
        let r = rows(&out);
        if r.len() < 80 {
            mid_sweep += 1;
        }
        let mut ids: Vec<&str> = r.iter().map(|l| l.split(',').next().unwrap()).collect();
        ids.dedup();
        assert_eq!(ids.len(), r.len(), "a duplicated row");
    }
    assert!(mid_sweep >= 10, "only {mid_sweep} kills fell mid-sweep");
    let (ok, _, err) = quadsim(&["sweep", &f, "--out", &out.display().to_string()]);
    assert!(ok, "{err}");
    assert_eq!(rows(&out), rows(&reference));
}
