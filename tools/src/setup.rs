//! What a command needs from the machine beyond rustup, Python 3 and a C compiler, installed
//! before any long build: the rustup targets (`rustup target add`), and for `cargo xtask test`
//! the system packages of its tests (Debian's apt when it runs as root or with a password-less
//! sudo). When something cannot be installed here, the command stops at once and prints the one
//! command that would install it.

use std::path::Path;
use std::process::{Command, Stdio};

use crate::{DynError, run};

/// Installs those of the rustup `targets` that are missing.
///
/// Plain `rustup target add <targets>`: the form every rustup from 1.25 on accepts (rustup 1.29
/// dropped `--quiet` from `target add`).
pub fn rustup_targets(targets: &[&str]) -> Result<(), DynError> {
    let listed = Command::new("rustup").args(["target", "list", "--installed"]).stderr(Stdio::inherit()).output();
    let installed = match listed {
        Ok(output) if output.status.success() => String::from_utf8_lossy(&output.stdout).into_owned(),
        _ => {
            return Err(format!(
                "`rustup target list --installed` failed: the targets {} are installed through rustup \
                 (https://rustup.rs); with another Rust installation, add them by its own means",
                targets.join(", ")
            )
            .into());
        }
    };
    let mut missing: Vec<&str> =
        targets.iter().copied().filter(|t| !installed.lines().any(|line| line.trim() == *t)).collect();
    missing.dedup();
    if !missing.is_empty() {
        println!("xtask: rustup target add {}", missing.join(" "));
        run(Command::new("rustup").args(["target", "add"]).args(&missing))?;
    }
    Ok(())
}

/// One thing the tests need from the system, and the Debian package that provides it.
#[derive(Debug)]
pub struct Requirement {
    pub package: &'static str,
    /// What the tests use it for (printed when it is missing).
    pub purpose: &'static str,
    check: Check,
}

#[derive(Debug)]
enum Check {
    /// A program on PATH.
    Program(&'static str),
    /// A file that the package installs (for programs not on PATH).
    File(&'static str),
    /// A shared library the dynamic loader finds (`ldconfig -p`).
    Library(&'static str),
    /// Python 3 can create a virtual environment (`venv` and `ensurepip` import).
    PythonVenv,
    /// The Debian package itself is installed (`dpkg-query`): for development files whose
    /// paths carry a version (libclang's).
    Installed,
}

/// What `cargo xtask test` needs besides rustup, Python 3 and gcc. The cross-platform builds
/// need nothing here: zig, from `.venv`, links every platform.
pub const TEST_REQUIREMENTS: &[Requirement] = &[
    Requirement { package: "gcc", purpose: "the C test hosts", check: Check::Program("gcc") },
    Requirement {
        package: "valgrind",
        purpose: "memcheck of the C host, instruction counts",
        check: Check::Program("valgrind"),
    },
    Requirement {
        package: "binutils",
        purpose: "objdump reads the linux64 and Windows binaries; size, the firmware's",
        check: Check::Program("objdump"),
    },
    Requirement {
        package: "wine64",
        purpose: "runs the win64 closed loop",
        check: Check::File("/usr/lib/wine/wine64"),
    },
    Requirement { package: "wine", purpose: "the `wine` launcher", check: Check::Program("wine") },
    Requirement { package: "python3-venv", purpose: "the project's .venv", check: Check::PythonVenv },
    Requirement {
        package: "libclang-dev",
        purpose: "bindgen, for rust-fmi's `fmi` crate (the FMI 3.0 importer of tests/rust_fmi)",
        check: Check::Installed,
    },
    Requirement {
        package: "libtbb12",
        purpose: "ecospy's native library (the SSP tests)",
        check: Check::Library("libtbb.so.12"),
    },
    Requirement {
        package: "qemu-system-arm",
        purpose: "runs the firmware on an emulated Cortex-M4F (mps2-an386)",
        check: Check::Program("qemu-system-arm"),
    },
];

impl Check {
    fn holds(&self, package: &str) -> bool {
        match self {
            Check::Program(program) => on_path(program),
            Check::File(path) => Path::new(path).exists(),
            Check::Library(soname) => Command::new("/sbin/ldconfig").arg("-p").output().is_ok_and(|o| {
                String::from_utf8_lossy(&o.stdout).lines().any(|l| l.trim_start().starts_with(&format!("{soname} ")))
            }),
            Check::PythonVenv => crate::venv::python3()
                .args(["-c", "import venv, ensurepip"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success()),
            Check::Installed => Command::new("dpkg-query")
                .args(["-W", "-f=${Status}", package])
                .output()
                .is_ok_and(|o| o.status.success() && o.stdout.ends_with(b" installed")),
        }
    }
}

pub fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|path| std::env::split_paths(&path).any(|dir| dir.join(program).is_file()))
}

/// Installs the missing `requirements` with apt (as root, or through a sudo that needs no
/// password), or fails with the command that would.
pub fn system_packages(requirements: &[Requirement]) -> Result<(), DynError> {
    let missing: Vec<&Requirement> = requirements.iter().filter(|r| !r.check.holds(r.package)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let packages: Vec<&str> = missing.iter().map(|r| r.package).collect();
    for requirement in &missing {
        println!("xtask: missing {} ({})", requirement.package, requirement.purpose);
    }
    let command = format!("sudo apt-get install -y {}", packages.join(" "));
    if !on_path("apt-get") {
        return Err(format!(
            "this machine has no apt-get; install the equivalents of Debian's {} with its package manager, \
             then run the command again",
            packages.join(" ")
        )
        .into());
    }
    let prefix: &[&str] = if is_root() {
        &[]
    } else if on_path("sudo")
        && Command::new("sudo").args(["-n", "true"]).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
    {
        &["sudo"]
    } else {
        return Err(format!(
            "not root and no password-less sudo, so nothing was installed; run\n    {command}\nthen this command again"
        )
        .into());
    };
    let apt = |args: &[&str]| {
        let mut line = prefix.iter().chain(args).copied();
        let mut command = Command::new(line.next().unwrap_or("apt-get"));
        command.args(line).env("DEBIAN_FRONTEND", "noninteractive");
        command
    };
    println!("xtask: apt-get install {}", packages.join(" "));
    run(&mut apt(&["apt-get", "update", "-qq"]))?;
    run(apt(&["apt-get", "install", "-y", "-qq"]).args(&packages).stdout(Stdio::null()))
        .map_err(|e| format!("{e}\n(the command to install them by hand: {command})"))?;
    let still: Vec<&str> = missing.iter().filter(|r| !r.check.holds(r.package)).map(|r| r.package).collect();
    if still.is_empty() {
        Ok(())
    } else {
        Err(format!("apt-get installed {} but these are still missing: {}", packages.join(" "), still.join(" ")).into())
    }
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}
