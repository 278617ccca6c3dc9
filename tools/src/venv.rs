//! The project's Python virtual environment, `.venv` at the repository root.
//!
//! Created with `python3 -m venv` and filled with `pip install -r tools/requirements.txt`
//! (fully pinned). A stamp file, `.venv/xtask-requirements.hash`, records a hash of the
//! requirements it was filled from; when the file changes, the venv is rebuilt from scratch,
//! so it never holds packages left over from an older pin.

use std::fs;
use std::path::PathBuf;
use std::process::Command;

use crate::{DynError, project_root, run};

const STAMP: &str = "xtask-requirements.hash";

/// Makes sure `.venv` is current and returns the path of its Python interpreter.
pub fn ensure() -> Result<PathBuf, DynError> {
    let root = project_root();
    let venv = root.join(".venv");
    let python = venv.join("bin/python");
    let requirements = root.join("tools/requirements.txt");
    let text = fs::read(&requirements).map_err(|e| format!("{}: {e}", requirements.display()))?;
    let hash = format!("{:016x}\n", fnv1a(&text));
    let stamp = venv.join(STAMP);
    if python.is_file() && fs::read_to_string(&stamp).is_ok_and(|s| s == hash) {
        return Ok(python);
    }

    println!("xtask: creating {} from {}", venv.display(), requirements.display());
    let python3 = std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into());
    run(Command::new(&python3).current_dir(&root).args(["-m", "venv", "--clear"]).arg(&venv)).map_err(|e| {
        format!("{e}\n(creating a venv needs Python 3 with venv and ensurepip, e.g. Debian's python3-venv)")
    })?;
    run(Command::new(&python)
        .current_dir(&root)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input", "-r"])
        .arg(&requirements))?;
    fs::write(&stamp, hash).map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(python)
}

/// 64-bit FNV-1a: a hash that, unlike std's, is specified and stable across Rust releases.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    #[test]
    fn fnv1a_matches_the_reference_values() {
        assert_eq!(super::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(super::fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
