//! `cargo xtask firmware`: the controllers as firmware (`firmware/`) built for a Cortex-M4F and
//! run under QEMU on the FMUs' recorded closed loops; `firmware/check` compares the commands
//! with the FMUs' and this host's and writes the cost table (`target/firmware/report.md`).

use std::path::PathBuf;

use crate::{DynError, cargo, fmu_dir, nostd, package, run, setup, target_dir};

/// The firmware's cargo profile (the workspace's Cargo.toml): release, without unwinding.
const PROFILE: &str = "firmware";

/// Builds the firmware and its checker, packages this machine's FMUs unless `packaged`, then
/// runs the checker; fails if a command leaves its bound.
pub fn check(packaged: bool) -> Result<(), DynError> {
    setup::rustup_targets(&[nostd::TARGET])?;
    if !setup::on_path("qemu-system-arm") {
        return Err("qemu-system-arm is missing: `cargo xtask setup` installs it (Debian's qemu-system-arm)".into());
    }
    let for_the_target = ["-p", "vcm_firmware", "--target", nostd::TARGET, "--profile", PROFILE];
    // The microcontroller's side (`firmware/src/mcu.rs`) compiles only for the target: linted there.
    run(cargo().args(["clippy", "--quiet"]).args(for_the_target).args(["--", "-D", "warnings"]))?;
    // One build per controller and precision, without the closed loop: what each costs in flash
    // and RAM on its own (each only recompiles this crate); then the whole firmware, which runs.
    let variants = target_dir().join("firmware/elf");
    std::fs::create_dir_all(&variants)?;
    let elf: PathBuf = target_dir().join(nostd::TARGET).join(PROFILE).join("vcm_firmware");
    for controller in ["adrc", "pid", "ladrc"] {
        for precision in ["double", "single"] {
            let features = format!("{controller},{precision}");
            run(cargo()
                .args(["build", "--quiet", "--no-default-features", "--features", &features])
                .args(for_the_target))?;
            std::fs::copy(&elf, variants.join(format!("{controller}-{precision}")))?;
        }
    }
    run(cargo().args(["build", "--quiet"]).args(for_the_target))?;
    run(cargo().args(["build", "--quiet", "--release", "-p", "firmware_check", "-p", "cosim_master"]))?;
    if !packaged {
        package::package(true, &fmu_dir())?;
    }
    run(std::process::Command::new(target_dir().join("release/firmware_check"))
        .arg("--elf")
        .arg(elf)
        .arg("--variants")
        .arg(variants)
        .arg("--master")
        .arg(target_dir().join("release/cosim_master"))
        .arg("--fmu-dir")
        .arg(fmu_dir())
        .arg("--out")
        .arg(target_dir().join("firmware")))
}
