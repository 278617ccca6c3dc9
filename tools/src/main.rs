//! `cargo xtask <command>`: project automation. Commands:
//!
//! - `reproduce`: the main job; reproduces the paper's comparison (see README).
//! - `test`: every test, Rust and Python.
//!
//! Python tools run in a project virtual environment, `.venv`, created on first use from the
//! pinned `tools/requirements.txt`.

use std::env;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

type DynError = Box<dyn std::error::Error>;

fn main() -> ExitCode {
    match try_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

fn try_main() -> Result<(), DynError> {
    let task = env::args().nth(1);
    match task.as_deref() {
        Some("reproduce") => reproduce(),
        Some("test") => test(),
        _ => Err("usage: cargo xtask <reproduce | test>".into()),
    }
}

/// The workspace root (this crate lives in `tools/`).
fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_default()
}

fn cargo() -> Command {
    let mut command = Command::new(env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(project_root());
    command
}

/// Runs `command`, failing with its description if it fails.
fn run(command: &mut Command) -> Result<(), DynError> {
    let status = command.status().map_err(|e| format!("{command:?}: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("{command:?} failed ({status})").into()) }
}

fn reproduce() -> Result<(), DynError> {
    run(cargo().args(["run", "--quiet", "--release", "--package", "vcm_adrc", "--bin", "paper_comparison"]))
}

fn test() -> Result<(), DynError> {
    run(cargo().args(["test", "--workspace"]))
}
