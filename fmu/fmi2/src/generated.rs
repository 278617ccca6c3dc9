//! Checked-in generated files (model descriptions, the C header): tests regenerate them and
//! fail when the committed copy is stale.

use std::path::Path;

use crate::{Slave, model_description, model_description_fmi3};

/// The environment variable that makes the freshness tests rewrite the files instead of failing.
pub const UPDATE_VAR: &str = "UPDATE_GENERATED";

/// `generationTool` written into every model description.
pub const GENERATION_TOOL: &str = concat!("vcm-adrc fmi2_slave ", env!("CARGO_PKG_VERSION"));

/// Compares `path` with `contents` (ignoring CRLF); on a difference, rewrites the file when
/// `UPDATE_GENERATED` is set and panics with the command to run otherwise. For tests.
pub fn ensure_file_contents(path: &Path, contents: &str) {
    let current = std::fs::read_to_string(path).unwrap_or_default().replace("\r\n", "\n");
    if current == contents {
        return;
    }
    if std::env::var_os(UPDATE_VAR).is_some() {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
        }
        std::fs::write(path, contents).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    } else {
        panic!("{} is out of date: run `cargo xtask codegen` (or set {UPDATE_VAR}=1) and commit", path.display());
    }
}

/// Keeps `<dir>/<MODEL_NAME>.xml` and `<dir>/fmi3/<MODEL_NAME>.xml` equal to the FMI 2.0 and
/// FMI 3.0 model descriptions generated from `S`.
pub fn ensure_model_description_current<S: Slave>(dir: &Path) {
    let path = dir.join(format!("{}.xml", S::MODEL_NAME));
    ensure_file_contents(&path, &model_description::<S>(GENERATION_TOOL));
    let path = dir.join("fmi3").join(format!("{}.xml", S::MODEL_NAME));
    ensure_file_contents(&path, &model_description_fmi3::<S>(GENERATION_TOOL));
}
