//! Each recording through the firmware, in f64 and in f32, under QEMU and natively.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use vcm_adrc::control::Controller;
use vcm_firmware::{Firmware, Header, OUTPUT_BYTES, Precision, TRAILER_BYTES, Trailer};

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

/// One recording replayed in one precision.
#[derive(Debug)]
pub struct Run {
    /// Index into the recordings.
    pub recording: usize,
    pub precision: Precision,
    /// The commands on the emulated microcontroller \[V\].
    pub mcu: Vec<f64>,
    /// SysTick ticks of each of its samples, the counter's overhead taken off.
    pub ticks: Vec<u32>,
    pub trailer: Trailer,
    /// The same firmware code's commands on this host \[V\].
    pub native: Vec<f64>,
}

pub fn header(recording: &Recording, precision: Precision) -> Header {
    Header {
        kind: recording.kind,
        precision,
        samples: recording.measured.len() as u32,
        sample_time: SAMPLE_TIME,
        voltage_limit: recording.voltage_limit,
    }
}

/// Every recording in both precisions, two QEMUs at a time; inputs and outputs in `dir`.
pub fn all(elf: &Path, recordings: &[Recording], dir: &Path) -> Result<Vec<Run>, DynError> {
    std::fs::create_dir_all(dir)?;
    let elf = std::path::absolute(elf)?;
    let jobs: Vec<(usize, Precision)> = (0..recordings.len()).flat_map(|i| Precision::ALL.map(|p| (i, p))).collect();
    let mut runs = Vec::new();
    for pair in jobs.chunks(2) {
        let results: Vec<Result<Run, String>> = std::thread::scope(|scope| {
            let handles: Vec<_> = pair
                .iter()
                .map(|&(i, precision)| {
                    let elf = &elf;
                    scope.spawn(move || one(elf, &recordings[i], i, precision, dir).map_err(|e| e.to_string()))
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err("a replay thread panicked".into()))).collect()
        });
        for result in results {
            runs.push(result?);
        }
    }
    Ok(runs)
}

fn one(elf: &Path, recording: &Recording, index: usize, precision: Precision, dir: &Path) -> Result<Run, DynError> {
    let header = header(recording, precision);
    let name = format!("{}_{}_{}", recording.kind.name(), recording.scenario, precision.name());
    let (input, output) = (format!("{name}.in"), format!("{name}.out"));
    let mut bytes = header.to_bytes().to_vec();
    for (r, y) in recording.setpoint.iter().zip(&recording.measured) {
        bytes.extend(vcm_firmware::input_to_bytes(*r, *y));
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
    let n = recording.measured.len();
    if out.len() != n * OUTPUT_BYTES + TRAILER_BYTES {
        return Err(format!("{name}: {} bytes of output for {n} samples", out.len()).into());
    }
    let (mut mcu, mut ticks) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for chunk in out[..n * OUTPUT_BYTES].chunks_exact(OUTPUT_BYTES) {
        let (command, t) = vcm_firmware::parse_output(chunk.try_into()?);
        mcu.push(command);
        ticks.push(t);
    }
    let trailer = Trailer::parse(out[n * OUTPUT_BYTES..].try_into()?);
    Ok(Run { recording: index, precision, mcu, ticks, trailer, native: native(&header, recording)? })
}

fn replay_with(controller: &mut dyn Controller, recording: &Recording, h: f64) -> Vec<f64> {
    recording.setpoint.iter().zip(&recording.measured).map(|(r, y)| controller.step(*r, *y, h)).collect()
}

/// The firmware's loop on this host: the same library code, with std's float functions.
fn native(header: &Header, recording: &Recording) -> Result<Vec<f64>, DynError> {
    let mut firmware = Firmware::new(header).map_err(|e| format!("{e:?}"))?;
    Ok(replay_with(firmware.controller(), recording, header.sample_time))
}
