//! The FMUs of the workspace, discovered: every member crate whose `Cargo.toml` has
//!
//! ```toml
//! [package.metadata.fmu]
//! model-identifier = "RoadProfile"       # the FMU's file stem and the model's modelIdentifier
//! boundary-tests = ["boundary", "scale"] # optional: its tests through the C boundary, in process
//! example = true                         # optional: an example (fmu/examples/), see below
//! shared-documentation = ["../sampled_fmu/documentation.html"] # optional: fragments it shares
//! ```
//!
//! `shared-documentation` names HTML fragments (relative to the crate) that the FMU's page
//! carries after its own `documentation.html`: what several FMUs share is written once.
//!
//! An example (the re-implemented Reference FMUs) keeps its model descriptions in
//! `modelDescription/examples/` and is packaged by `package --examples` into
//! `target/fmu/examples/` only, not with the project's FMUs.
//!
//! is packaged, regenerated, run under Miri and the sanitizers and fuzzed, with no list to edit
//! here (`cargo xtask new-fmu` makes such a crate). `boundary-tests` names the crate's test
//! targets that drive its exported functions from Rust: `miri` runs them, `sanitize` runs their
//! thread and many-instance checks. Read from `cargo metadata`, so the members' globs are
//! resolved by cargo itself.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use crate::{DynError, project_root};

/// One FMU crate of the workspace.
#[derive(Debug, Clone)]
pub struct Fmu {
    /// The model identifier: `target/fmu/<id>.fmu`, `binaries/<platform>/<id>.<extension>`.
    pub id: String,
    /// The crate (its cdylib is `lib<package>.so` and the like).
    pub package: String,
    /// The crate's folder.
    pub dir: PathBuf,
    /// Its test targets through the C boundary (`boundary-tests`).
    pub boundary_tests: Vec<String>,
    /// An example (`example = true`).
    pub example: bool,
    /// The documentation fragments it shares with other FMUs (`shared-documentation`), resolved.
    pub shared_documentation: Vec<PathBuf>,
}

impl Fmu {
    /// The folder of its checked-in model descriptions (FMI 3.0's in `fmi3/` below it).
    pub fn descriptions(&self) -> PathBuf {
        let root = project_root().join("modelDescription");
        if self.example { root.join("examples") } else { root }
    }
}

/// The project's FMUs (not the examples), in the order of their folders.
pub fn project() -> Result<Vec<&'static Fmu>, DynError> {
    Ok(all()?.iter().filter(|f| !f.example).collect())
}

/// The examples (fmu/examples/).
pub fn examples() -> Result<Vec<&'static Fmu>, DynError> {
    Ok(all()?.iter().filter(|f| f.example).collect())
}

/// Every FMU crate of the workspace, examples included, in the order of their folders.
pub fn all() -> Result<&'static [Fmu], DynError> {
    static FMUS: OnceLock<Result<Vec<Fmu>, String>> = OnceLock::new();
    FMUS.get_or_init(|| discover().map_err(|e| e.to_string())).as_deref().map_err(|e| e.clone().into())
}

/// The FMU with model identifier `id`.
pub fn named(id: &str) -> Result<&'static Fmu, DynError> {
    all()?.iter().find(|f| f.id == id).ok_or_else(|| {
        let known: Vec<&str> = all().map(|a| a.iter().map(|f| f.id.as_str()).collect()).unwrap_or_default();
        format!("no FMU crate with model-identifier {id} in the workspace (there are: {})", known.join(", ")).into()
    })
}

fn discover() -> Result<Vec<Fmu>, DynError> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(project_root())
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .output()
        .map_err(|e| format!("cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr)).into());
    }
    let metadata: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    let mut fmus = Vec::new();
    for package in metadata["packages"].as_array().ok_or("cargo metadata: no packages")? {
        let fmu = &package["metadata"]["fmu"];
        if fmu.is_null() {
            continue;
        }
        let name = package["name"].as_str().ok_or("cargo metadata: a package without a name")?;
        let bad = |what: &str| format!("{name}: [package.metadata.fmu] {what}");
        let id = fmu["model-identifier"].as_str().ok_or_else(|| bad("needs model-identifier = \"<Id>\""))?;
        if !is_model_identifier(id) {
            return Err(bad(&format!("model-identifier {id:?} is not a C identifier")).into());
        }
        let strings = |key: &str| -> Result<Vec<String>, String> {
            match &fmu[key] {
                serde_json::Value::Null => Ok(Vec::new()),
                serde_json::Value::Array(items) => items
                    .iter()
                    .map(|t| t.as_str().map(str::to_owned).ok_or_else(|| bad(&format!("{key} must be strings"))))
                    .collect(),
                _ => Err(bad(&format!("{key} must be a list of strings"))),
            }
        };
        let boundary_tests = strings("boundary-tests")?;
        let example = match &fmu["example"] {
            serde_json::Value::Null => false,
            serde_json::Value::Bool(example) => *example,
            _ => return Err(bad("example must be true or false").into()),
        };
        let manifest = PathBuf::from(package["manifest_path"].as_str().ok_or_else(|| bad("no manifest_path"))?);
        let dir = manifest.parent().ok_or_else(|| bad("manifest without a folder"))?.to_path_buf();
        let shared_documentation = strings("shared-documentation")?.iter().map(|f| dir.join(f)).collect();
        fmus.push(Fmu {
            id: id.to_owned(),
            package: name.to_owned(),
            dir,
            boundary_tests,
            example,
            shared_documentation,
        });
    }
    fmus.sort_by(|a, b| a.dir.cmp(&b.dir));
    let mut ids: Vec<&str> = fmus.iter().map(|f| f.id.as_str()).collect();
    ids.sort_unstable();
    if let Some(twice) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("two FMU crates have model-identifier {}", twice[0]).into());
    }
    Ok(fmus)
}

/// What FMI asks of a `modelIdentifier` (it names C functions' prefix and the binary): a C
/// identifier.
pub fn is_model_identifier(id: &str) -> bool {
    let mut chars = id.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
