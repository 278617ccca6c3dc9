//! The firmware: one controller replaying a recorded measurement sequence on a Cortex-M4F,
//! QEMU's `mps2-an386`, reading its input from and writing its commands to host files over
//! semihosting (`qemu-system-arm ... -semihosting-config enable=on,target=native,arg=vcm_firmware,arg=IN,arg=OUT`).
//!
//! Each sample is timed with SysTick on the processor clock. QEMU has no timing model: run with
//! `-icount shift=N`, every instruction advances the virtual clock by 2^N ns, so the ticks of a
//! sample are its instructions times 2^N ns times the board's 25 MHz. The stack is painted
//! before the run and its high-water mark read after it.
//!
//! Built for a host, this is a stub: the program is for `thumbv7em-none-eabihf` (`cargo xtask firmware`).

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod mcu;

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    eprintln!(
        "vcm_firmware is the program for thumbv7em-none-eabihf; `cargo xtask firmware` builds it and runs it under QEMU"
    );
    std::process::ExitCode::from(2)
}
