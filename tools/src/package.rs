//! `cargo xtask package [--host-only]`: builds the FMU crates for every platform in
//! [`PLATFORMS`] and zips each FMU into `target/fmu/<Id>.fmu`.
//!
//! Each platform is built once, release profile: one cargo invocation per builder builds all
//! four FMU crates for all of that builder's targets (cargo runs the targets in parallel).
//! `--host-only` builds for this machine only (`binaries/linux64` from a plain
//! `cargo build --release`): quick, for development; the tests need the full build.
//!
//! The archives are deterministic: entries in a fixed order, deflated, all dated
//! 1980-01-01 00:00:00 with fixed permissions, so equal inputs give byte-equal FMUs.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{DynError, FMUS, Fmu, cargo, docs, fmu_dir, project_root, run, target_dir, venv};

/// What drives the build of a platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Builder {
    /// `cargo build`, with the target's default linker (for windows-gnu: Debian's mingw-w64 gcc).
    Cargo,
    /// `cargo zigbuild` (cargo-zigbuild with zig from the `ziglang` wheel, both in `.venv`):
    /// links against zig's glibc and macOS stubs, no SDK needed.
    Zigbuild,
}

/// One FMI 2.0 platform: the folder under `binaries/` and how its binary is built.
#[derive(Debug)]
pub struct Platform {
    /// FMI 2.0 platform name: `binaries/<folder>/<id>.<extension>`.
    pub folder: &'static str,
    /// `--target` as given to the builder (a glibc version may follow the triple); none for
    /// the host build. Several are the slices of one universal (fat) Mach-O binary.
    targets: &'static [&'static str],
    /// Cargo's file name is `<prefix><package>.<extension>`.
    prefix: &'static str,
    pub extension: &'static str,
    builder: Builder,
    /// Environment for the build (linker choice, flags).
    env: &'static [(&'static str, &'static str)],
    /// A program that must be on PATH, with the hint how to get it.
    needs: Option<(&'static str, &'static str)>,
}

const MINGW_HINT: &str = "Debian's mingw-w64 (apt-get install mingw-w64; .ci/run does)";

/// Every platform `cargo xtask package` builds; README's platform table describes each.
pub const PLATFORMS: [Platform; 4] = [
    Platform {
        folder: "linux64",
        // glibc 2.17 (CentOS 7, 2012): zig links against that version's symbol set.
        targets: &["x86_64-unknown-linux-gnu.2.17"],
        prefix: "lib",
        extension: "so",
        builder: Builder::Zigbuild,
        env: &[],
        needs: None,
    },
    Platform {
        folder: "win64",
        targets: &["x86_64-pc-windows-gnu"],
        prefix: "",
        extension: "dll",
        builder: Builder::Cargo,
        // Rust's windows-gnu std links libgcc_eh and winpthread statically: the DLL imports only
        // system DLLs (tested). No link timestamp, so equal sources give equal DLLs.
        env: &[
            ("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", "x86_64-w64-mingw32-gcc"),
            ("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS", "-C link-arg=-Wl,--no-insert-timestamp"),
        ],
        needs: Some(("x86_64-w64-mingw32-gcc", MINGW_HINT)),
    },
    Platform {
        folder: "win32",
        targets: &["i686-pc-windows-gnu"],
        prefix: "",
        extension: "dll",
        builder: Builder::Cargo,
        env: &[
            ("CARGO_TARGET_I686_PC_WINDOWS_GNU_LINKER", "i686-w64-mingw32-gcc"),
            ("CARGO_TARGET_I686_PC_WINDOWS_GNU_RUSTFLAGS", "-C link-arg=-Wl,--no-insert-timestamp"),
        ],
        needs: Some(("i686-w64-mingw32-gcc", MINGW_HINT)),
    },
    Platform {
        folder: "darwin64",
        // Both slices are built by zig, and joined here into one universal (fat) Mach-O
        // ([`join_mach_o`]). Not zigbuild's own `universal2-apple-darwin`: cargo-zigbuild 0.24.0
        // pairs the slices of different packages when it builds several at once (seen here:
        // AdrcController.dylib's arm64 slice was VcmQuarterCar's).
        targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        prefix: "lib",
        extension: "dylib",
        builder: Builder::Zigbuild,
        // macOS 11 (Big Sur), the first with Apple silicon, for both slices: zig's own default
        // would be its SDK's version, and an arm64 slice below 11.0 gets an invalid load command.
        env: &[("MACOSX_DEPLOYMENT_TARGET", "11.0")],
        needs: None,
    },
];

/// `--host-only`: this machine's own build, into `binaries/linux64`.
const HOST: Platform = Platform {
    folder: "linux64",
    targets: &[],
    prefix: "lib",
    extension: "so",
    builder: Builder::Cargo,
    env: &[],
    needs: None,
};

/// Builds every FMU for every platform (or the host only) and returns the `.fmu` paths.
pub fn package(host_only: bool) -> Result<Vec<PathBuf>, DynError> {
    let started = std::time::Instant::now();
    // Check the hand-written and generated inputs first, so a missing one fails fast.
    let inputs = FMUS.iter().map(inputs).collect::<Result<Vec<_>, _>>()?;
    let platforms: Vec<&Platform> = if host_only {
        if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            return Err("--host-only packages binaries/linux64 and needs an x86_64 Linux host".into());
        }
        vec![&HOST]
    } else {
        PLATFORMS.iter().collect()
    };
    if !host_only {
        prepare(&platforms)?;
    }
    for builder in [Builder::Zigbuild, Builder::Cargo] {
        let group: Vec<&Platform> = platforms.iter().copied().filter(|p| p.builder == builder).collect();
        if !group.is_empty() {
            build(builder, &group)?;
        }
    }

    let licence = read(&project_root().join("LICENSE"))?;
    let out_dir = fmu_dir();
    fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let mut written = Vec::new();
    for (fmu, input) in FMUS.iter().zip(inputs) {
        let binaries =
            platforms.iter().map(|p| Ok((p.entry(fmu), p.binary(fmu)?))).collect::<Result<Vec<_>, DynError>>()?;
        let index = docs::index_html(fmu.id, &input.model_description, &input.fragment)
            .map_err(|e| format!("{}: {e}", input.model_description_path.display()))?;
        let mut entries: Vec<(String, &[u8])> =
            vec![("modelDescription.xml".into(), input.model_description.as_bytes())];
        entries.extend(binaries.iter().map(|(name, data)| (name.clone(), data.as_slice())));
        entries.push(("documentation/index.html".into(), index.as_bytes()));
        entries.push(("documentation/licenses/LICENSE".into(), &licence));
        entries.extend(input.reference.iter().map(|(name, data)| (format!("documentation/{name}"), data.as_slice())));
        let path = out_dir.join(format!("{}.fmu", fmu.id));
        write_zip(&path, &entries).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", path.display());
        written.push(path);
    }
    crate::ssp::package(&out_dir)?;
    println!("xtask: packaged {} platform(s) in {:.0} s", platforms.len(), started.elapsed().as_secs_f64());
    Ok(written)
}

impl Platform {
    /// The binary's name inside the FMU.
    fn entry(&self, fmu: &Fmu) -> String {
        format!("binaries/{}/{}.{}", self.folder, fmu.id, self.extension)
    }

    /// The binary as it goes into the FMU: cargo's output, or the slices joined.
    fn binary(&self, fmu: &Fmu) -> Result<Vec<u8>, DynError> {
        let file = format!("{}{}.{}", self.prefix, fmu.package, self.extension);
        let out = |triple: &str| target_dir().join(triple).join("release").join(&file);
        match self.targets {
            [] => read(&out("")),
            [target] => read(&out(rust_target(target))),
            slices => {
                let slices = slices.iter().map(|t| read(&out(rust_target(t)))).collect::<Result<Vec<_>, _>>()?;
                join_mach_o(&slices).map_err(|e| format!("{} ({}): {e}", fmu.id, self.folder).into())
            }
        }
    }
}

/// The Rust target triple of a `--target` (cargo-zigbuild's `<triple>.<glibc version>`).
fn rust_target(target: &str) -> &str {
    target.split('.').next().unwrap_or(target)
}

/// Joins single-architecture 64-bit Mach-O files into one universal ("fat") file, as `lipo
/// -create` does: a big-endian fat header with one `fat_arch` per slice, each slice aligned to
/// 2^14 bytes (the page size of arm64 macOS).
fn join_mach_o(slices: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    const FAT_MAGIC: u32 = 0xcafe_babe;
    const MH_MAGIC_64: u32 = 0xfeed_facf;
    const ALIGN_LOG2: u32 = 14;
    let align = 1usize << ALIGN_LOG2;
    let le = |b: &[u8], at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let mut header = Vec::new();
    header.extend(FAT_MAGIC.to_be_bytes());
    header.extend(u32::try_from(slices.len()).map_err(|e| e.to_string())?.to_be_bytes());
    let mut offset = align;
    let mut body = Vec::new();
    for slice in slices {
        if slice.len() < 32 || le(slice, 0) != MH_MAGIC_64 {
            return Err("a slice is not a 64-bit little-endian Mach-O file".into());
        }
        let (cputype, cpusubtype) = (le(slice, 4), le(slice, 8));
        let size = u32::try_from(slice.len()).map_err(|e| e.to_string())?;
        for field in [cputype, cpusubtype, u32::try_from(offset).map_err(|e| e.to_string())?, size, ALIGN_LOG2] {
            header.extend(field.to_be_bytes());
        }
        body.resize(offset - align, 0);
        body.extend_from_slice(slice);
        offset = (align + body.len()).next_multiple_of(align);
    }
    let mut fat = header;
    fat.resize(align, 0);
    fat.extend(body);
    Ok(fat)
}

/// Installs the missing rustup targets and checks the cross linkers are there.
fn prepare(platforms: &[&Platform]) -> Result<(), DynError> {
    for platform in platforms {
        if let Some((program, hint)) = platform.needs
            && !on_path(program)
        {
            return Err(format!("{program} not found, needed for {}: install {hint}", platform.folder).into());
        }
    }
    let targets: Vec<&str> = platforms.iter().flat_map(|p| p.targets.iter().map(|t| rust_target(t))).collect();
    add_targets(&targets)
}

/// Installs those of the rustup `targets` that are missing.
pub(crate) fn add_targets(targets: &[&str]) -> Result<(), DynError> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup: {e} (the cross targets are installed with rustup)"))?;
    let installed = String::from_utf8_lossy(&installed.stdout);
    let missing: Vec<&str> =
        targets.iter().copied().filter(|t| !installed.lines().any(|line| line.trim() == *t)).collect();
    if !missing.is_empty() {
        println!("xtask: rustup target add {}", missing.join(" "));
        run(Command::new("rustup").args(["target", "add", "--quiet"]).args(&missing))?;
    }
    Ok(())
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|path| std::env::split_paths(&path).any(|dir| dir.join(program).is_file()))
}

/// Builds all four FMU crates for `platforms`, all built by `builder`, in one cargo invocation.
fn build(builder: Builder, platforms: &[&Platform]) -> Result<(), DynError> {
    let mut command = cargo();
    match builder {
        Builder::Cargo => {
            command.args(["build", "--release"]);
        }
        Builder::Zigbuild => {
            let python = venv::ensure()?;
            let bin = python.parent().ok_or("the venv's python has no folder")?;
            command = Command::new(bin.join("cargo-zigbuild"));
            command.current_dir(project_root()).args(["zigbuild", "--release"]);
            // zig runs as `<venv python> -m ziglang`; its caches stay under target/.
            command
                .env("CARGO_ZIGBUILD_PYTHON_PATH", &python)
                .env("CARGO_ZIGBUILD_CACHE_DIR", target_dir().join("zigbuild"))
                .env("ZIG_GLOBAL_CACHE_DIR", target_dir().join("zigbuild/zig-global"))
                .env("ZIG_LOCAL_CACHE_DIR", target_dir().join("zigbuild/zig-local"));
        }
    }
    let mut names = Vec::new();
    for platform in platforms {
        for target in platform.targets {
            command.args(["--target", target]);
        }
        // Each platform's variables concern its own targets only (CARGO_TARGET_<TRIPLE>_*, or
        // MACOSX_DEPLOYMENT_TARGET, which only Apple targets read).
        command.envs(platform.env.iter().copied());
        names.push(platform.folder);
    }
    for fmu in FMUS {
        command.args(["-p", fmu.package]);
    }
    println!("xtask: building {} ({builder:?})", names.join(", "));
    run(&mut command)
}

/// What an FMU crate must provide besides its cdylib.
struct Inputs {
    model_description_path: PathBuf,
    model_description: String,
    fragment: String,
    /// The FMI cross-check reference results (`reference/<Id>_ref.csv`, `_ref.opt`, `_in.csv`
    /// where the FMU has inputs; `tools/reference_results.py` generates them from the FMUs),
    /// shipped under `documentation/`: (file name, contents), those present.
    reference: Vec<(String, Vec<u8>)>,
}

fn inputs(fmu: &Fmu) -> Result<Inputs, DynError> {
    let root = project_root();
    let model_description_path = root.join("modelDescription").join(format!("{}.xml", fmu.id));
    let fragment_path = root.join(fmu.dir).join("documentation.html");
    let missing =
        |path: &Path, what: &str| -> DynError { format!("{}: {what} of {} is missing", path.display(), fmu.id).into() };
    if !model_description_path.is_file() {
        let hint = "the model description; run `cargo xtask codegen` to generate it";
        return Err(missing(&model_description_path, hint));
    }
    if !fragment_path.is_file() {
        return Err(missing(&fragment_path, "the hand-written documentation fragment"));
    }
    // What the FMI layer does the same way for every FMU (FMU state, its serialized form).
    let layer_path = root.join("fmu/fmi2/documentation/fmu_state.html");
    let mut reference = Vec::new();
    for suffix in ["_ref.csv", "_ref.opt", "_in.csv"] {
        let name = format!("{}{suffix}", fmu.id);
        let path = root.join("reference").join(&name);
        if path.is_file() {
            reference.push((name, read(&path)?));
        } else if suffix != "_in.csv" {
            println!("xtask: warning: {} is missing; run tools/reference_results.py", path.display());
        }
    }
    Ok(Inputs {
        reference,
        model_description: read_text(&model_description_path)?,
        fragment: read_text(&fragment_path)? + "\n" + &read_text(&layer_path)?,
        model_description_path,
    })
}

pub(crate) fn write_zip(path: &Path, entries: &[(String, &[u8])]) -> Result<(), DynError> {
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::DEFAULT)
        .unix_permissions(0o644);
    let mut zip = ZipWriter::new(File::create(path)?);
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)?;
        zip.write_all(data)?;
    }
    zip.finish()?.sync_all()?;
    Ok(())
}

fn read(path: &Path) -> Result<Vec<u8>, DynError> {
    fs::read(path).map_err(|e| format!("{}: {e}", path.display()).into())
}

fn read_text(path: &Path) -> Result<String, DynError> {
    fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()).into())
}
