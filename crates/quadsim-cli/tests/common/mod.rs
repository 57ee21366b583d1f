//! Helpers shared by the command-line tests.

use std::path::PathBuf;
use std::process::Command;

/// Runs `quadsim` with `args`: (exit code, stdout, stderr).
pub fn quadsim_code(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadsim"))
        .args(args)
        .output()
        .expect("run quadsim");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Runs `quadsim` with `args`: (success, stdout, stderr).
pub fn quadsim(args: &[&str]) -> (bool, String, String) {
    let (code, out, err) = quadsim_code(args);
    (code == Some(0), out, err)
}

/// A fresh, empty temporary directory for test `name`.
pub fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadsim-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
