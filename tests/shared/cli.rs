//! Runs the command-line tool (shared by `tests/cli.rs` and `tests/blades.rs`).

use std::process::Command;

/// Runs `dbtd ARGS`: whether it succeeded, its stdout and its stderr.
pub fn dbtd(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
        .args(args)
        .output()
        .expect("run dbtd");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}
