//! The `no_std` build of `vcm_adrc` (for microcontrollers, float functions from `libm`): it
//! compiles and passes clippy for a Cortex-M4F target, its unit tests pass on the host, and its
//! ADRC closed loop stays within rounding of the std build's.

use std::process::Command;

use crate::{DynError, cargo, run, setup};

/// A bare-metal target with an FPU (Cortex-M4F/M7), the kind of board the ADRC would run on.
pub const TARGET: &str = "thumbv7em-none-eabihf";

/// The largest body-displacement difference accepted between the libm and the std closed loop
/// \[m\]; measured 6.5e-15 m (ISO road), from the plant's no_std matrix exponential and the
/// last-ulp differences of libm's pow, exp, sin and cos.
const BODY_TOLERANCE: f64 = 1e-14;

pub fn check() -> Result<(), DynError> {
    setup::rustup_targets(&[TARGET])?;
    let no_std = ["-p", "vcm_adrc", "--no-default-features", "--lib"];
    // Clippy compiles the crate for the target (all but code generation, which a library's
    // build for a target without std adds nothing to check with).
    run(cargo().args(["clippy", "--quiet", "--target", TARGET]).args(no_std).args(["--", "-D", "warnings"]))?;
    // The unit tests with libm on the host, with and without the heap parts.
    run(cargo().args(["test", "--quiet"]).args(no_std))?;
    run(cargo().args(["test", "--quiet", "--features", "alloc"]).args(no_std))?;
    for scenario in ["step", "bump", "cam", "iso"] {
        let std = trace(scenario, &[])?;
        let libm = trace(scenario, &["--no-default-features", "--features", "alloc"])?;
        let (largest, differing) = body_difference(&std, &libm)?;
        println!("xtask: ADRC {scenario}, libm vs std: {differing} samples differ, by at most {largest:e} m");
        if largest > BODY_TOLERANCE {
            return Err(format!("the libm ADRC loop on {scenario} is {largest:e} m off the std one").into());
        }
        // Identical traces would mean both runs used the same build.
        if differing == 0 {
            return Err(format!("the libm and std ADRC traces on {scenario} are identical: was libm used?").into());
        }
    }
    Ok(())
}

/// The ADRC's native closed-loop trace (CSV) on `scenario`, with the given feature flags.
fn trace(scenario: &str, features: &[&str]) -> Result<String, DynError> {
    let mut command = cargo();
    command.args(["run", "--quiet", "--release", "-p", "vcm_adrc"]).args(features).args([
        "--bin",
        "closed_loop_trace",
        "--",
        "adrc",
        scenario,
    ]);
    output(&mut command)
}

fn output(command: &mut Command) -> Result<String, DynError> {
    let out = command.output().map_err(|e| format!("{command:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!("{command:?} failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr)).into());
    }
    Ok(String::from_utf8(out.stdout)?)
}

/// The largest |x_std - x_libm| over the samples, and how many samples differ at all.
fn body_difference(a: &str, b: &str) -> Result<(f64, usize), DynError> {
    let column = |csv: &str| -> Result<Vec<f64>, DynError> {
        let mut lines = csv.lines();
        let header = lines.next().ok_or("empty trace")?;
        let index = header.split(',').position(|c| c == "body_displacement").ok_or("no body_displacement")?;
        lines.map(|l| Ok(l.split(',').nth(index).ok_or("short row")?.parse::<f64>()?)).collect()
    };
    let (a, b) = (column(a)?, column(b)?);
    if a.len() != b.len() {
        return Err(format!("traces of {} and {} samples", a.len(), b.len()).into());
    }
    let differences = a.iter().zip(&b).map(|(x, y)| (x - y).abs());
    Ok((differences.clone().fold(0.0, f64::max), differences.filter(|&d| d != 0.0).count()))
}
