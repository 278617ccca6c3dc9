//! `cargo xtask package [--host-only] [--out DIR]`: builds the FMU crates for every platform
//! in [`PLATFORMS`] and zips each FMU into `target/fmu/<Id>.fmu` (or `DIR/<Id>.fmu`).
//!
//! Every platform is linked by zig (the `ziglang` wheel, driven by cargo-zigbuild, both pinned in
//! `tools/requirements.txt` and installed in a per-user venv, [`venv::zig_tools`]), so no cross
//! compiler or SDK is needed, only the rustup targets, which are added
//! when missing. `--host-only` builds this machine's platform only, with plain
//! `cargo build --release`: what `cargo xtask reproduce` uses; the tests need the full build.
//!
//! Each FMU exports only the C API, on every platform (tested): the ELF build keeps rustc's
//! version script; cargo-zigbuild drops rustc's `.def` file for windows-gnu, so [`Exports::DefFile`]
//! gives zig one of our own; zig's Mach-O linker ignores export lists, so the darwin slices are
//! built as cdylibs with fat LTO ([`Exports::FatLto`]), which internalizes every other symbol.
//!
//! The archives are deterministic: entries in a fixed order, deflated, all dated
//! 1980-01-01 00:00:00 with fixed permissions, and PE link timestamps zeroed ([`zero_pe_timestamp`]),
//! so equal inputs give byte-equal FMUs. Each archive is written atomically
//! ([`archive::write_zip`]): an interrupted `package` leaves the previous complete file or the
//! new complete one, never a half-written one.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::archive::{self, write_zip};
use crate::fmus::{self, Fmu};
use crate::{DynError, cargo, docs, project_root, run, setup, target_dir, venv};

/// How a platform's binary is kept to exporting the C API only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Exports {
    /// The linker honours rustc's own export list (ELF version script; the host's own linker).
    Rustc,
    /// windows-gnu: cargo-zigbuild removes rustc's `list.def` from zig's arguments (zig rejects
    /// it), so the DLL would export every global symbol; a `.def` of the FMI functions, from
    /// the checked-in C header, is passed instead.
    DefFile,
    /// Mach-O: zig 0.17 accepts `-exported_symbols_list` and ignores it (seen here: a C dylib
    /// with one symbol listed exported both). Built as a cdylib only (`cargo rustc
    /// --crate-type cdylib`, so cargo passes `-C lto`) with fat LTO, which internalizes every
    /// symbol rustc does not export.
    FatLto,
}

/// One FMI 2.0 platform: the folder under `binaries/` and how its binary is built.
#[derive(Debug)]
pub struct Platform {
    /// FMI 2.0 platform name: `binaries/<folder>/<id>.<extension>`.
    pub folder: &'static str,
    /// `--target` as given to cargo-zigbuild (a glibc version may follow the triple); none for
    /// the host build. Several are the slices of one universal (fat) Mach-O binary.
    targets: &'static [&'static str],
    /// The FMI 3.0 platform tuple of each target, in the same order: FMI 3.0 keeps one binary
    /// per architecture (`binaries/<tuple>/<id>.<extension>`), so the darwin slices stay apart.
    fmi3: &'static [&'static str],
    /// Cargo's file name is `<prefix><package>.<extension>`.
    prefix: &'static str,
    pub extension: &'static str,
    exports: Exports,
    /// Environment for the build.
    env: &'static [(&'static str, &'static str)],
}

/// Every platform `cargo xtask package` builds; docs/platforms.md's table describes each.
pub const PLATFORMS: [Platform; 4] = [
    Platform {
        folder: "linux64",
        // glibc 2.17 (CentOS 7, 2012): zig links against that version's symbol set.
        targets: &["x86_64-unknown-linux-gnu.2.17"],
        fmi3: &["x86_64-linux"],
        prefix: "lib",
        extension: "so",
        exports: Exports::Rustc,
        env: &[],
    },
    Platform {
        folder: "win64",
        // zig links against its own mingw-w64 import libraries and the Universal CRT; Rust's
        // std is linked statically, so the DLL imports only system DLLs (tested).
        targets: &["x86_64-pc-windows-gnu"],
        fmi3: &["x86_64-windows"],
        prefix: "",
        extension: "dll",
        exports: Exports::DefFile,
        env: &[],
    },
    Platform {
        folder: "win32",
        targets: &["i686-pc-windows-gnu"],
        fmi3: &["x86-windows"],
        prefix: "",
        extension: "dll",
        exports: Exports::DefFile,
        env: &[],
    },
    Platform {
        folder: "darwin64",
        // Both slices are built by zig, and joined here into one universal (fat) Mach-O
        // ([`join_mach_o`]). Not zigbuild's own `universal2-apple-darwin`: cargo-zigbuild 0.24.0
        // pairs the slices of different packages when it builds several at once (seen here:
        // AdrcController.dylib's arm64 slice was VcmQuarterCar's).
        targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        fmi3: &["x86_64-darwin", "aarch64-darwin"],
        prefix: "lib",
        extension: "dylib",
        exports: Exports::FatLto,
        // macOS 11 (Big Sur), the first with Apple silicon, for both slices: zig's own default
        // would be its SDK's version, and an arm64 slice below 11.0 gets an invalid load command.
        env: &[("MACOSX_DEPLOYMENT_TARGET", "11.0"), ("CARGO_PROFILE_RELEASE_LTO", "fat")],
    },
];

/// `--host-only`: this machine's own build, with its own linker.
const HOST: Option<Platform> = {
    let (folder, fmi3, prefix, extension): (_, &[&str], _, _) =
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            ("linux64", &["x86_64-linux"], "lib", "so")
        } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
            ("win64", &["x86_64-windows"], "", "dll")
        } else if cfg!(all(target_os = "windows", target_arch = "x86")) {
            ("win32", &["x86-windows"], "", "dll")
        } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
            ("darwin64", &["x86_64-darwin"], "lib", "dylib")
        } else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
            ("darwin64", &["aarch64-darwin"], "lib", "dylib")
        } else {
            ("", &[], "", "")
        };
    if folder.is_empty() {
        None
    } else {
        Some(Platform { folder, targets: &[], fmi3, prefix, extension, exports: Exports::Rustc, env: &[] })
    }
};

/// The rustup targets of every platform.
pub fn cross_targets() -> impl Iterator<Item = &'static str> {
    PLATFORMS.iter().flat_map(|p| p.targets.iter().map(|t| rust_target(t)))
}

/// The FMI 2.0 platform folder of this machine, if FMI 2.0 names one.
pub fn host_platform() -> Option<&'static str> {
    HOST.as_ref().map(|p| p.folder)
}

/// Builds every FMU of the workspace for every platform (or the host only), writes them to
/// `out_dir` and returns the FMI 2.0 `.fmu` paths.
pub fn package(host_only: bool, out_dir: &Path) -> Result<Vec<PathBuf>, DynError> {
    package_these(&fmus::project()?, host_only, out_dir)
}

/// As [`package`], for `fmus` only; the SSPs of the paper's loops are written when their FMUs
/// are among them.
pub fn package_these(fmus: &[&Fmu], host_only: bool, out_dir: &Path) -> Result<Vec<PathBuf>, DynError> {
    let started = std::time::Instant::now();
    // Check the hand-written and generated inputs first, so a missing one fails fast.
    let inputs = fmus.iter().map(|f| inputs(f)).collect::<Result<Vec<_>, _>>()?;
    let host = HOST;
    let platforms: Vec<&Platform> = if host_only {
        vec![
            host.as_ref()
                .ok_or("--host-only: FMI 2.0 names no platform for this machine; use `cargo xtask package`")?,
        ]
    } else {
        PLATFORMS.iter().collect()
    };
    if host_only {
        let mut command = cargo();
        command.args(["build", "--quiet", "--release"]);
        for fmu in fmus {
            command.args(["-p", &fmu.package]);
        }
        run(&mut command)?;
    } else {
        setup::rustup_targets(&cross_targets().collect::<Vec<_>>())?;
        zig_build(&platforms, fmus)?;
    }

    let licence = read(&project_root().join("LICENSE"))?;
    fs::create_dir_all(out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    archive::remove_stale_temporaries(out_dir)?;
    let mut written = Vec::new();
    // A model that is FMI 3.0 only (no FMI 2.0 description: `Model::FMI2 = false`) has no FMI 2.0 FMU.
    for (fmu, input) in fmus.iter().zip(inputs).filter_map(|(f, i)| Some((f, i?))) {
        let binaries =
            platforms.iter().map(|p| Ok((p.entry(fmu), p.binary(fmu)?))).collect::<Result<Vec<_>, DynError>>()?;
        written.push(write_fmu(out_dir, fmu, &input, &binaries, &licence)?);
    }
    let loops = crate::ssp::COMPONENTS.iter().all(|id| fmus.iter().any(|f| f.id == *id));
    if loops {
        crate::ssp::package(out_dir)?;
    }
    // FMI 3.0: the same binaries (they export both standards' functions), one per architecture.
    let fmi3_dir = out_dir.join("fmi3");
    fs::create_dir_all(&fmi3_dir).map_err(|e| format!("{}: {e}", fmi3_dir.display()))?;
    archive::remove_stale_temporaries(&fmi3_dir)?;
    // The models with a clock also as FMI 3.0 FMUs that add Scheduled Execution (the same
    // binaries, a description with the clock), beside the clock-free ones every importer reads.
    let scheduled_dir = fmi3_dir.join(SCHEDULED_DIR);
    fs::create_dir_all(&scheduled_dir).map_err(|e| format!("{}: {e}", scheduled_dir.display()))?;
    archive::remove_stale_temporaries(&scheduled_dir)?;
    for fmu in fmus {
        let mut binaries = Vec::new();
        for platform in &platforms {
            binaries.extend(platform.fmi3_binaries(fmu)?);
        }
        write_fmu(&fmi3_dir, fmu, &inputs_fmi3(fmu)?, &binaries, &licence)?;
        if let Some(scheduled) = inputs_fmi3_scheduled(fmu)? {
            write_fmu(&scheduled_dir, fmu, &scheduled, &binaries, &licence)?;
        }
    }
    // The same loops of FMI 3.0 FMUs: the interface (names, causalities, types) is the same.
    if loops {
        crate::ssp::package(&fmi3_dir)?;
    }
    let folders: Vec<&str> = platforms.iter().map(|p| p.folder).collect();
    println!("xtask: packaged {} in {:.0} s", folders.join(", "), started.elapsed().as_secs_f64());
    Ok(written)
}

/// Writes `dir/<id>.fmu`: the model description, the binaries (entry name, bytes), the
/// documentation page, the licence and the reference results; returns its path.
fn write_fmu(
    dir: &Path,
    fmu: &Fmu,
    input: &Inputs,
    binaries: &[(String, Vec<u8>)],
    licence: &[u8],
) -> Result<PathBuf, DynError> {
    let index = docs::index_html(&fmu.id, &input.model_description, &input.fragment)
        .map_err(|e| format!("{}: {e}", input.model_description_path.display()))?;
    let mut entries: Vec<(String, &[u8])> = vec![("modelDescription.xml".into(), input.model_description.as_bytes())];
    entries.extend(binaries.iter().map(|(name, data)| (name.clone(), data.as_slice())));
    entries.push(("documentation/index.html".into(), index.as_bytes()));
    entries.push(("documentation/licenses/LICENSE".into(), licence));
    entries.extend(input.reference.iter().map(|(name, data)| (format!("documentation/{name}"), data.as_slice())));
    let path = dir.join(format!("{}.fmu", fmu.id));
    write_zip(&path, &entries).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}", path.display());
    Ok(path)
}

impl Platform {
    /// The binary's name inside the FMU.
    fn entry(&self, fmu: &Fmu) -> String {
        format!("binaries/{}/{}.{}", self.folder, fmu.id, self.extension)
    }

    /// Cargo's target directory for `target`: the workspace's, or for a fat-LTO slice its own
    /// under it (the slices build at the same time, see [`zig_build`]).
    fn cargo_dir(&self, target: &str) -> PathBuf {
        match self.exports {
            Exports::FatLto => target_dir().join(format!("lto-{}", rust_target(target))),
            _ => target_dir(),
        }
    }

    /// Where cargo writes `file` for `triple` (empty: the host build).
    fn output(&self, triple: &str, file: &str) -> PathBuf {
        self.cargo_dir(triple).join(triple).join("release").join(file)
    }

    /// The `--target`s to read, in order: the platform's, or for the host build the one unnamed.
    fn built_targets(&self) -> &[&'static str] {
        if self.targets.is_empty() { &[""] } else { self.targets }
    }

    /// Cargo's output of `fmu` for one `--target` ("" for the host build), as it goes into an
    /// FMU: PE files with their link timestamp zeroed.
    fn built(&self, fmu: &Fmu, target: &str) -> Result<Vec<u8>, DynError> {
        let file = format!("{}{}.{}", self.prefix, fmu.package, self.extension);
        let binary = read(&self.output(rust_target(target), &file))?;
        if self.extension == "dll" {
            zero_pe_timestamp(binary).map_err(|e| format!("{} ({}): {e}", fmu.id, self.folder).into())
        } else {
            Ok(binary)
        }
    }

    /// The FMI 2.0 binary: cargo's output, or the slices joined into one universal Mach-O.
    fn binary(&self, fmu: &Fmu) -> Result<Vec<u8>, DynError> {
        let mut slices =
            self.built_targets().iter().map(|target| self.built(fmu, target)).collect::<Result<Vec<_>, _>>()?;
        match slices.len() {
            1 => Ok(slices.remove(0)),
            _ => join_mach_o(&slices).map_err(|e| format!("{} ({}): {e}", fmu.id, self.folder).into()),
        }
    }

    /// The FMI 3.0 entries of `fmu`: `(binaries/<tuple>/<id>.<extension>, binary)` per target.
    fn fmi3_binaries(&self, fmu: &Fmu) -> Result<Vec<(String, Vec<u8>)>, DynError> {
        self.fmi3
            .iter()
            .zip(self.built_targets())
            .map(|(tuple, target)| {
                Ok((format!("binaries/{tuple}/{}.{}", fmu.id, self.extension), self.built(fmu, target)?))
            })
            .collect()
    }
}

/// The Rust target triple of a `--target` (cargo-zigbuild's `<triple>.<glibc version>`).
fn rust_target(target: &str) -> &str {
    target.split('.').next().unwrap_or(target)
}

/// Sets a PE file's link timestamp (COFF header `TimeDateStamp`) to 0, as GNU ld's
/// `--no-insert-timestamp` does: zig writes the link time there and rejects that option. The
/// loader does not read the field, and DLLs carry no checksum that covers it (`CheckSum` is 0).
fn zero_pe_timestamp(mut pe: Vec<u8>) -> Result<Vec<u8>, String> {
    let at = |i: usize| pe.get(i..i + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let header = at(0x3c).filter(|_| pe.starts_with(b"MZ")).ok_or("not a PE file (no MZ header)")?;
    if pe.get(header..header + 4) != Some(b"PE\0\0".as_slice()) {
        return Err("not a PE file (no PE signature)".into());
    }
    // Signature (4), Machine (2), NumberOfSections (2), then TimeDateStamp.
    let stamp = header + 8;
    pe.get_mut(stamp..stamp + 4).ok_or("PE header cut short")?.fill(0);
    Ok(pe)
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

/// Builds the FMU crates `fmus` for `platforms` with cargo-zigbuild: one `cargo zigbuild build`
/// for every platform whose linker keeps to the C API by itself or with a `.def` file, and one
/// `cargo zigbuild rustc --crate-type cdylib` per crate and target for the fat-LTO ones
/// (`cargo rustc` takes a crate type for one target only).
fn zig_build(platforms: &[&Platform], fmus: &[&Fmu]) -> Result<(), DynError> {
    let zigbuild = zigbuild()?;
    let def = fmi_def_file()?;
    let (lto, plain): (Vec<&Platform>, Vec<&Platform>) = platforms.iter().partition(|p| p.exports == Exports::FatLto);
    let plain_build = (!plain.is_empty()).then(|| {
        let mut command = zigbuild(&["zigbuild", "--release"]);
        for platform in &plain {
            for target in platform.targets {
                command.args(["--target", target]);
                if platform.exports == Exports::DefFile {
                    let variable =
                        format!("CARGO_TARGET_{}_RUSTFLAGS", rust_target(target).to_uppercase().replace('-', "_"));
                    command.env(variable, format!("-C link-arg={}", def.display()));
                }
            }
            command.envs(platform.env.iter().copied());
        }
        for fmu in fmus {
            command.args(["-p", &fmu.package]);
        }
        println!("xtask: building {} (zig)", plain.iter().map(|p| p.folder).collect::<Vec<_>>().join(", "));
        command
    });
    // The fat-LTO slices: one chain of `cargo rustc` per target, each in its own target directory
    // (`cargo_dir`), so the chains and the build above run at the same time: the LTO links are
    // single-threaded, and on two cores they fill the gaps of the others.
    let chains: Vec<(&Platform, &str)> =
        lto.iter().flat_map(|platform| platform.targets.iter().map(move |target| (*platform, *target))).collect();
    for platform in &lto {
        let slices = platform.targets.len();
        println!(
            "xtask: building {} (zig, fat LTO: {} crates x {slices} slices, in parallel)",
            platform.folder,
            fmus.len()
        );
    }
    std::thread::scope(|scope| {
        let zigbuild = &zigbuild;
        let lto_chains: Vec<_> = chains
            .iter()
            .map(|&(platform, target)| {
                scope.spawn(move || -> Result<(), String> {
                    for fmu in fmus {
                        let mut command =
                            zigbuild(&["rustc", "--release", "--lib", "--crate-type", "cdylib", "--target", target]);
                        command.args(["-p", &fmu.package]).envs(platform.env.iter().copied());
                        // The dylib's install name is the one it has inside the FMU
                        // (`binaries/darwin64/<id>.dylib`), not the path it was built at; given
                        // here to this crate's link only, so an FMU crate needs no build script.
                        let install_name = format!("link-arg=-Wl,-install_name,@rpath/{}.dylib", fmu.id);
                        command.args(["--", "-C", &install_name]);
                        command.env("CARGO_TARGET_DIR", platform.cargo_dir(target));
                        run(&mut command).map_err(|e| e.to_string())?;
                    }
                    Ok(())
                })
            })
            .collect();
        let main = plain_build.map(|mut command| scope.spawn(move || run(&mut command).map_err(|e| e.to_string())));
        let mut failures = Vec::new();
        for handle in main.into_iter().chain(lto_chains) {
            match handle.join() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => failures.push(e),
                Err(_) => failures.push("a build thread panicked".to_owned()),
            }
        }
        if failures.is_empty() { Ok(()) } else { Err(failures.join("\n").into()) }
    })
}

/// A `cargo-zigbuild` command from the zig tools' venv ([`venv::zig_tools`]), with zig run as
/// `<that venv's python> -m ziglang`.
fn zigbuild() -> Result<impl Fn(&[&str]) -> Command, DynError> {
    let python = venv::zig_tools()?;
    let bin = python.parent().ok_or("the venv's python has no folder")?.to_path_buf();
    // rustc looks for a macOS SDK through SDKROOT, else through `xcrun`, which it warns about
    // when missing. zig brings its own libSystem stubs and needs no SDK: an empty folder
    // satisfies rustc and changes nothing in the output (seen here: byte-equal dylibs).
    let no_sdk = target_dir().join("zigbuild/no-sdk");
    fs::create_dir_all(&no_sdk).map_err(|e| format!("{}: {e}", no_sdk.display()))?;
    Ok(move |args: &[&str]| {
        let mut command = Command::new(bin.join("cargo-zigbuild"));
        command
            .current_dir(project_root())
            .args(args)
            .env("CARGO_ZIGBUILD_PYTHON_PATH", &python)
            // cargo-zigbuild's wrappers stay under target/; zig's own cache (the C runtimes it
            // compiles once per target: mingw-w64's, glibc stubs, libunwind) is zig's default
            // per-user one, like cargo's registry, so a fresh clone does not rebuild it.
            .env("CARGO_ZIGBUILD_CACHE_DIR", target_dir().join("zigbuild"))
            .env("SDKROOT", &no_sdk);
        command
    })
}

/// A module-definition file exporting the FMI 2.0 and 3.0 functions the C header declares, written under
/// `target/zigbuild/` (the header, `fmu/export/include/fmi_export.h`, is generated and checked in).
fn fmi_def_file() -> Result<PathBuf, DynError> {
    let header = read_text(&project_root().join("fmu/export/include/fmi_export.h"))?;
    let functions = fmi_functions(&header);
    if functions.len() < 40 {
        return Err(format!("fmu/export/include/fmi_export.h declares only {} FMI functions", functions.len()).into());
    }
    if !functions.iter().any(|f| f.starts_with("fmi3")) {
        return Err("fmu/export/include/fmi_export.h declares no FMI 3.0 function".into());
    }
    let text = format!("EXPORTS\n{}\n", functions.join("\n"));
    // Named by its content: the name is in RUSTFLAGS, so cargo relinks when the list changes.
    let path = target_dir().join(format!("zigbuild/fmi2-{:016x}.def", venv::fnv1a(text.as_bytes())));
    fs::create_dir_all(path.parent().ok_or("no parent")?)?;
    if fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(path)
}

/// The `fmi2*` and `fmi3*` functions a C header declares, sorted, each once.
fn fmi_functions(header: &str) -> Vec<&str> {
    let mut names: Vec<&str> = header
        .match_indices("fmi")
        .filter(|(at, _)| header[at + 3..].starts_with(['2', '3']))
        .filter_map(|(at, _)| {
            let rest = &header[at..];
            let name = &rest[..rest.find(|c: char| !c.is_ascii_alphanumeric() && c != '_')?];
            let after_word = !header[..at].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_');
            let declared = rest[name.len()..].starts_with('(') && after_word;
            (declared && name.as_bytes().get(4).is_some_and(u8::is_ascii_uppercase)).then_some(name)
        })
        .collect();
    names.sort_unstable();
    names.dedup();
    names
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

/// The FMI 2.0 inputs; none for a model that is FMI 3.0 only (its FMI 2.0 description absent,
/// as `fmi_export::generated` keeps it for `Model::FMI2 = false`).
fn inputs(fmu: &Fmu) -> Result<Option<Inputs>, DynError> {
    if fmu.descriptions().join(format!("{}.xml", fmu.id)).is_file()
        || !fmu.descriptions().join("fmi3").join(format!("{}.xml", fmu.id)).is_file()
    {
        inputs_from(fmu, &fmu.descriptions()).map(Some)
    } else {
        Ok(None)
    }
}

/// As [`inputs`], with the FMI 3.0 model description (`modelDescription/fmi3/`).
fn inputs_fmi3(fmu: &Fmu) -> Result<Inputs, DynError> {
    inputs_from(fmu, &fmu.descriptions().join("fmi3"))
}

/// As [`inputs_fmi3`], with the description that adds Scheduled Execution
/// (`modelDescription/fmi3/scheduled/`), for a model that has one.
fn inputs_fmi3_scheduled(fmu: &Fmu) -> Result<Option<Inputs>, DynError> {
    let descriptions = fmu.descriptions().join("fmi3").join(SCHEDULED_DIR);
    if descriptions.join(format!("{}.xml", fmu.id)).is_file() {
        inputs_from(fmu, &descriptions).map(Some)
    } else {
        Ok(None)
    }
}

/// The folder of the FMI 3.0 FMUs with Scheduled Execution (`fmi_export::generated::SCHEDULED_DIR`).
pub const SCHEDULED_DIR: &str = "scheduled";

fn inputs_from(fmu: &Fmu, descriptions: &Path) -> Result<Inputs, DynError> {
    let root = project_root();
    let model_description_path = descriptions.join(format!("{}.xml", fmu.id));
    let fragment_path = fmu.dir.join("documentation.html");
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
    let layer_path = root.join("fmu/export/documentation/fmu_state.html");
    // An FMU without any (a new one) ships none; one with results has the reference and its options.
    let mut reference = Vec::new();
    let has_results = root.join("reference").join(format!("{}_ref.csv", fmu.id)).is_file();
    for suffix in ["_ref.csv", "_ref.opt", "_in.csv"] {
        let name = format!("{}{suffix}", fmu.id);
        let path = root.join("reference").join(&name);
        if path.is_file() {
            reference.push((name, read(&path)?));
        } else if suffix == "_ref.opt" && has_results {
            println!("xtask: warning: {} is missing; run tools/reference_results.py", path.display());
        }
    }
    Ok(Inputs {
        reference,
        model_description: read_text(&model_description_path)?,
        fragment: fragment(&fragment_path, &fmu.shared_documentation, &layer_path)?,
        model_description_path,
    })
}

/// The page's hand-written part: the FMU's own fragment, those it shares with other FMUs
/// (`shared-documentation`), then the layer's.
fn fragment(own: &Path, shared: &[PathBuf], layer: &Path) -> Result<String, DynError> {
    let mut parts = vec![read_text(own)?];
    for path in shared {
        parts.push(read_text(path).map_err(|e| format!("shared-documentation: {e}"))?);
    }
    parts.push(read_text(layer)?);
    Ok(parts.join("\n"))
}

fn read(path: &Path) -> Result<Vec<u8>, DynError> {
    fs::read(path).map_err(|e| format!("{}: {e}", path.display()).into())
}

fn read_text(path: &Path) -> Result<String, DynError> {
    fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()).into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_def_file_lists_every_function_the_header_declares() {
        let header = read_text(&project_root().join("fmu/export/include/fmi_export.h")).unwrap();
        let functions = fmi_functions(&header);
        // The 44 of FMI 2.0 and the 75 of FMI 3.0.
        assert_eq!(functions.iter().filter(|f| f.starts_with("fmi2")).count(), 44, "{functions:?}");
        assert_eq!(functions.iter().filter(|f| f.starts_with("fmi3")).count(), 75, "{functions:?}");
        for name in ["fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2DoStep", "fmi3GetVersion", "fmi3GetFloat64"] {
            assert!(functions.contains(&name), "{name}");
        }
        // Types and callbacks are not functions.
        assert!(!functions.iter().any(|f| ["fmi2Status", "fmi2Component", "fmi3Instance", "fmi3Status"].contains(f)));
    }

    #[test]
    fn the_pe_timestamp_is_zeroed_and_nothing_else_changes() {
        let mut pe = vec![0u8; 0x100];
        pe[..2].copy_from_slice(b"MZ");
        pe[0x3c..0x40].copy_from_slice(&0x80u32.to_le_bytes());
        pe[0x80..0x84].copy_from_slice(b"PE\0\0");
        pe[0x88..0x8c].copy_from_slice(&0x6766_5544u32.to_le_bytes());
        pe[0x8c] = 7;
        let zeroed = zero_pe_timestamp(pe.clone()).unwrap();
        assert_eq!(&zeroed[0x88..0x8c], &[0, 0, 0, 0]);
        assert_eq!(zeroed[..0x88], pe[..0x88]);
        assert_eq!(zeroed[0x8c..], pe[0x8c..]);
        assert!(zero_pe_timestamp(b"ELF".to_vec()).is_err());
        assert!(zero_pe_timestamp(pe[..0x84].to_vec()).is_err());
    }
}
