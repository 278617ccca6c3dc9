//! The firmware's runs, under QEMU and natively: each recording replayed, and each closed loop
//! on the target, in f64 and in f32.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use vcm_firmware::{Header, Kind, Mode, NoStopwatch, OUTPUT_BYTES, Output, Precision, Road, TRAILER_BYTES, Trailer};

use crate::DynError;
use crate::record::{Recording, SAMPLE_TIME};

/// QEMU's `-icount shift`: every instruction advances the virtual clock by 2^10 ns, so that
/// SysTick, on the board's 25 MHz clock, ticks 25.6 times per instruction and a sample's
/// instructions are its ticks / 25.6 to well within one.
pub const ICOUNT_SHIFT: u32 = 10;
/// mps2-an386's system clock, which SysTick counts \[Hz\].
pub const BOARD_CLOCK: f64 = 25e6;
/// A run that takes longer has hung.
const TIMEOUT: Duration = Duration::from_secs(300);

/// SysTick ticks per instruction under [`ICOUNT_SHIFT`].
pub fn ticks_per_instruction() -> f64 {
    (1u64 << ICOUNT_SHIFT) as f64 * 1e-9 * BOARD_CLOCK
}

/// One run of the firmware, on the emulated microcontroller and on this host.
#[derive(Debug)]
pub struct Run {
    pub header: Header,
    /// The scenario's name.
    pub scenario: &'static str,
    /// The scenario's setpoint \[m\].
    pub setpoint: f64,
    /// For a replay, the index of its recording.
    pub recording: Option<usize>,
    pub mcu: Vec<Output>,
    pub trailer: Trailer,
    /// The same firmware code on this host (std's float functions, no counter).
    pub native: Vec<Output>,
}

impl Run {
    pub fn commands(outputs: &[Output]) -> Vec<f64> {
        outputs.iter().map(|o| o.command).collect()
    }
}

/// Every recording replayed and every closed loop, in both precisions, two QEMUs at a time;
/// inputs and outputs in `dir`.
pub fn all(elf: &Path, recordings: &[Recording], dir: &Path) -> Result<Vec<Run>, DynError> {
    std::fs::create_dir_all(dir)?;
    let elf = std::path::absolute(elf)?;
    let mut jobs: Vec<(Header, &'static str, f64, Option<usize>)> = Vec::new();
    for (i, recording) in recordings.iter().enumerate() {
        for precision in Precision::ALL {
            let header = Header {
                kind: recording.kind,
                precision,
                mode: Mode::Replay,
                samples: recording.measured.len() as u32,
                sample_time: SAMPLE_TIME,
                voltage_limit: recording.voltage_limit,
            };
            let setpoint = recording.setpoint.first().copied().unwrap_or(0.0);
            jobs.push((header, recording.scenario, setpoint, Some(i)));
        }
    }
    for kind in Kind::ALL {
        for road in Road::ALL {
            let scenario = road.scenario()?;
            for precision in Precision::ALL {
                let header = Header {
                    kind,
                    precision,
                    mode: Mode::ClosedLoop(road),
                    samples: (scenario.duration / SAMPLE_TIME).round() as u32 + 1,
                    sample_time: SAMPLE_TIME,
                    voltage_limit: scenario.voltage_limit,
                };
                jobs.push((header, scenario.name, scenario.setpoint, None));
            }
        }
    }
    let mut runs = Vec::new();
    for pair in jobs.chunks(2) {
        let results: Vec<Result<Run, String>> = std::thread::scope(|scope| {
            let handles: Vec<_> = pair
                .iter()
                .map(|&(header, scenario, setpoint, recording)| {
                    let (elf, samples) = (&elf, recording.map(|i| samples_of(&recordings[i])).unwrap_or_default());
                    scope.spawn(move || {
                        one(elf, header, (scenario, setpoint), recording, &samples, dir).map_err(|e| e.to_string())
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err("a run's thread panicked".into()))).collect()
        });
        for result in results {
            runs.push(result?);
        }
    }
    Ok(runs)
}

fn samples_of(recording: &Recording) -> Vec<(f64, f64)> {
    recording.setpoint.iter().copied().zip(recording.measured.iter().copied()).collect()
}

fn one(
    elf: &Path,
    header: Header,
    (scenario, setpoint): (&'static str, f64),
    recording: Option<usize>,
    samples: &[(f64, f64)],
    dir: &Path,
) -> Result<Run, DynError> {
    let how = if recording.is_some() { "replay" } else { "loop" };
    let name = format!("{}_{scenario}_{how}_{}", header.kind.name(), header.precision.name());
    let (input, output) = (format!("{name}.in"), format!("{name}.out"));
    let mut bytes = header.to_bytes().to_vec();
    for &(r, y) in samples {
        bytes.extend(vcm_firmware::input_to_bytes(r, y));
    }
    std::fs::write(dir.join(&input), bytes)?;
    let _ = std::fs::remove_file(dir.join(&output));
    let mut qemu = Command::new("qemu-system-arm");
    qemu.current_dir(dir)
        .args([
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-display",
            "none",
            "-monitor",
            "none",
            "-serial",
            "none",
        ])
        .args(["-icount", &format!("shift={ICOUNT_SHIFT}")])
        .args(["-semihosting-config", &format!("enable=on,target=native,arg=vcm_firmware,arg={input},arg={output}")])
        .arg("-kernel")
        .arg(elf)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = qemu.spawn().map_err(|e| format!("qemu-system-arm: {e} (apt install qemu-system-arm)"))?;
    let started = Instant::now();
    while child.try_wait()?.is_none() {
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            return Err(format!("{name}: QEMU did not finish in {} s", TIMEOUT.as_secs()).into());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let finished = child.wait_with_output()?;
    if !finished.status.success() {
        return Err(format!(
            "{name}: the firmware failed ({}): {}{}",
            finished.status,
            String::from_utf8_lossy(&finished.stdout),
            String::from_utf8_lossy(&finished.stderr)
        )
        .into());
    }
    let out = std::fs::read(dir.join(&output))?;
    let n = header.samples as usize;
    if out.len() != n * OUTPUT_BYTES + TRAILER_BYTES {
        return Err(format!("{name}: {} bytes of output for {n} samples", out.len()).into());
    }
    let mcu = out[..n * OUTPUT_BYTES]
        .chunks_exact(OUTPUT_BYTES)
        .map(|c| c.try_into().map(Output::parse))
        .collect::<Result<_, _>>()?;
    let trailer = Trailer::parse(out[n * OUTPUT_BYTES..].try_into()?);
    let native =
        vcm_firmware::run(&header, samples, &NoStopwatch).map_err(|e| format!("{name} on this host: {e:?}"))?;
    Ok(Run { header, scenario, setpoint, recording, mcu, trailer, native })
}
