//! `cargo xtask sanitize`: the C closed-loop host under AddressSanitizer, UndefinedBehaviorSanitizer
//! and LeakSanitizer, with the FMU libraries themselves built with AddressSanitizer (the nightly
//! toolchain's `-Zsanitizer=address`, installed if missing; the standard library is not
//! instrumented). Not part of `cargo xtask test` yet.
//!
//! The four FMUs are packaged for this machine into `target/sanitize/fmu`, unzipped, and their
//! binaries replaced by the instrumented builds; `tests/c/closed_loop.c` (the ADRC and the PID
//! loop, with FMU states saved, serialized and restored) is compiled with gcc
//! `-fsanitize=address,undefined` (gcc's libasan serves the Rust libraries' instrumentation too)
//! and run with leak detection: any report fails the command.

use std::fs;
use std::path::Path;
use std::process::Command;

use crate::{DynError, nightly_cargo, package, project_root, run, target_dir, venv};

/// Each FMU and the crate it is built from.
const FMUS: [(&str, &str); 4] = [
    ("RoadProfile", "road_profile"),
    ("AdrcController", "adrc_controller"),
    ("PidController", "pid_controller"),
    ("VcmQuarterCar", "vcm_quarter_car"),
];

fn guid(dir: &Path) -> Result<String, DynError> {
    let xml = fs::read_to_string(dir.join("modelDescription.xml"))?;
    let start = xml.find("guid=\"").ok_or("no guid in modelDescription.xml")? + 6;
    let end = xml[start..].find('"').ok_or("unterminated guid")? + start;
    Ok(xml[start..end].to_string())
}

/// The nightly toolchain (the sanitizers are nightly options), installed if missing.
pub fn ensure_nightly() -> Result<(), DynError> {
    if !nightly_cargo().arg("--version").output().is_ok_and(|o| o.status.success()) {
        run(Command::new("rustup").args(["toolchain", "install", "nightly", "--profile", "minimal"]))?;
    }
    Ok(())
}

pub fn check() -> Result<(), DynError> {
    ensure_nightly()?;
    let work = target_dir().join("sanitize");
    let host = package::host_platform().ok_or("sanitize runs this machine's FMUs; FMI 2.0 names no platform for it")?;
    if host != "linux64" {
        return Err(format!("sanitize needs linux64 (gcc's sanitizers and dlopen), not {host}").into());
    }
    // The instrumented libraries.
    let mut build = nightly_cargo();
    build.args(["build", "--quiet", "--release", "--target", "x86_64-unknown-linux-gnu"]);
    for (_, krate) in FMUS {
        build.args(["--package", krate]);
    }
    run(build.env("RUSTFLAGS", "-Zsanitizer=address").env("CARGO_TARGET_DIR", work.join("build")))?;
    let libraries = work.join("build/x86_64-unknown-linux-gnu/release");
    // The FMUs, unzipped, with the instrumented binaries in place.
    let fmus = package::package(true, &work.join("fmu"))?;
    let mut dirs = Vec::new();
    for (id, krate) in FMUS {
        // The FMI 2.0 one (the FMI 3.0 FMUs, of the same file name, are in `fmu/fmi3/`).
        let fmu = fmus.iter().find(|p| *p == &work.join("fmu").join(format!("{id}.fmu")));
        let fmu = fmu.ok_or_else(|| format!("{id}.fmu was not packaged"))?;
        let dir = work.join("unzipped").join(id);
        let _ = fs::remove_dir_all(&dir);
        zip::ZipArchive::new(fs::File::open(fmu)?)?.extract(&dir)?;
        fs::copy(libraries.join(format!("lib{krate}.so")), dir.join(format!("binaries/linux64/{id}.so")))?;
        dirs.push((id, dir));
    }
    // The C host, instrumented.
    let python = venv::ensure(venv::Purpose::Reproduce)?;
    let headers = Command::new(&python)
        .args(["-c", "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"])
        .output()?;
    let headers = String::from_utf8(headers.stdout)?.trim().to_string();
    let exe = work.join("closed_loop");
    run(Command::new("gcc")
        .args(["-std=c99", "-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined"])
        .arg(format!("-I{headers}"))
        .arg(project_root().join("tests/c/closed_loop.c"))
        .arg("-o")
        .arg(&exe)
        .args(["-ldl", "-lm"]))?;
    let dir = |id: &str| dirs.iter().find(|(d, _)| *d == id).map(|(_, p)| p.clone()).ok_or("missing FMU");
    for controller in ["AdrcController", "PidController"] {
        let (road, ctrl, plant) = (dir("RoadProfile")?, dir(controller)?, dir("VcmQuarterCar")?);
        let out = Command::new(&exe)
            .arg(&road)
            .arg(&ctrl)
            .arg(&plant)
            .arg(controller)
            .arg(guid(&road)?)
            .arg(guid(&ctrl)?)
            .arg(guid(&plant)?)
            .env("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1")
            .env("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1")
            .output()?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        let reported = ["ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:"];
        if !out.status.success() || reported.iter().any(|r| stderr.contains(r)) {
            return Err(format!("the {controller} loop under the sanitizers failed ({}):\n{stderr}", out.status).into());
        }
        println!("xtask: sanitize: the {controller} loop with FMU states: no report");
    }
    Ok(())
}
