//! The microcontroller's side: entry, semihosting files, the SysTick counter and the painted
//! stack. All of the firmware's `unsafe` is here.

use core::panic::PanicInfo;
use core::ptr;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio, nr, syscall};
use vcm_firmware::{
    CALIBRATION_LOOPS, Firmware, HEADER_BYTES, Header, INPUT_BYTES, InputError, OUTPUT_BYTES, Trailer, output_to_bytes,
    parse_input,
};

/// Samples read and written per semihosting call (each call is a trap to the host).
const CHUNK: usize = 128;
/// The word the stack is painted with.
const PAINT: u32 = 0xA5C3_5A3C;
/// How far below the entry's stack pointer the stack is painted \[bytes\].
const PAINTED: usize = 256 * 1024;
/// SysTick's reload: its counter is 24 bits wide.
const RELOAD: u32 = 0x00FF_FFFF;

#[entry]
fn main() -> ! {
    let bottom = paint_stack();
    let code = match run(bottom) {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(message) => {
            report(message);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run(painted_bottom: usize) -> Result<(), &'static str> {
    let mut cmdline = [0u8; 512];
    let (input_path, output_path) = arguments(&mut cmdline)?;
    let input = File::open(input_path, nr::open::R_BINARY)?;
    let output = File::open(output_path, nr::open::W_TRUNC_BINARY)?;
    let mut header = [0u8; HEADER_BYTES];
    input.read_exact(&mut header)?;
    let header = Header::parse(&header).map_err(|e| match e {
        InputError::NotAnInput => "the input is not a vcm_firmware input of this version",
        InputError::UnknownCode(_) => "the input names a controller or precision this firmware does not carry",
        InputError::Param(e) => e.name,
    })?;
    let mut firmware = Firmware::new(&header).map_err(|_| "a controller parameter was refused")?;
    let controller = firmware.controller();
    let h = header.sample_time;

    let _systick = counter();
    let overhead = {
        let start = SYST::get_current();
        elapsed(start, SYST::get_current())
    };
    let (mut inputs, mut outputs) = ([0u8; CHUNK * INPUT_BYTES], [0u8; CHUNK * OUTPUT_BYTES]);
    // The stack below this frame painted again: what is changed below it after the samples is
    // the controller's (and the loop's few calls').
    let before_loop = deepest(painted_bottom)?;
    let (loop_sp, loop_bottom) = (cortex_m::register::msp::read() as usize, paint_stack());
    let mut left = header.samples as usize;
    while left > 0 {
        let n = left.min(CHUNK);
        input.read_exact(&mut inputs[..n * INPUT_BYTES])?;
        for k in 0..n {
            let mut sample = [0u8; INPUT_BYTES];
            sample.copy_from_slice(&inputs[k * INPUT_BYTES..(k + 1) * INPUT_BYTES]);
            let (setpoint, measurement) = parse_input(&sample);
            let start = SYST::get_current();
            let command = controller.step(setpoint, measurement, h);
            let ticks = elapsed(start, SYST::get_current()).saturating_sub(overhead);
            outputs[k * OUTPUT_BYTES..(k + 1) * OUTPUT_BYTES].copy_from_slice(&output_to_bytes(command, ticks));
        }
        output.write_all(&outputs[..n * OUTPUT_BYTES])?;
        left -= n;
    }
    let calibration = {
        let start = SYST::get_current();
        two_instruction_loop(CALIBRATION_LOOPS);
        elapsed(start, SYST::get_current()).saturating_sub(overhead)
    };
    let controller_stack = loop_sp - deepest(loop_bottom)?;
    let trailer = Trailer {
        stack_bytes: (stack_top() - before_loop.min(deepest(loop_bottom)?)) as u32,
        controller_stack_bytes: controller_stack as u32,
        overhead_ticks: overhead,
        calibration_ticks: calibration,
    };
    output.write_all(&trailer.to_bytes())?;
    output.close();
    input.close();
    Ok(())
}

/// SysTick counting the processor clock down from [`RELOAD`], free running.
fn counter() -> SYST {
    let mut syst = cortex_m::Peripherals::take().map(|p| p.SYST).unwrap_or_else(|| unreachable_peripherals());
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_counter();
    syst
}

fn unreachable_peripherals() -> ! {
    report("the core peripherals were taken twice");
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

/// Ticks from `start` to `end` of the down-counting 24-bit SysTick (one wrap at most).
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & RELOAD
}

/// `turns` turns of `subs; bne`: exactly two instructions a turn, the counter's calibration.
#[inline(never)]
fn two_instruction_loop(turns: u32) {
    // SAFETY: registers only; the loop ends when the counter reaches 0 (`turns` > 0).
    unsafe {
        core::arch::asm!("2:", "subs {0}, {0}, #1", "bne 2b", inout(reg) turns => _, options(nomem, nostack));
    }
}

/// Paints [`PAINTED`] bytes of stack below the current stack pointer (less 16 bytes for this
/// leaf function's own registers); returns the lowest painted address.
#[inline(never)]
fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let (bottom, top) = ((sp - PAINTED) & !3, (sp - 16) & !3);
    let mut addr = bottom;
    while addr < top {
        // SAFETY: RAM below the stack pointer that nothing uses yet (no interrupt is enabled);
        // the stack grows into it later, overwriting the paint.
        unsafe { ptr::write_volatile(addr as *mut u32, PAINT) };
        addr += 4;
    }
    bottom
}

/// cortex-m-rt's initial stack pointer, the top of RAM.
fn stack_top() -> usize {
    unsafe extern "C" {
        static _stack_start: u32;
    }
    ptr::addr_of!(_stack_start) as usize
}

/// The deepest address the stack reached: from the bottom of a paint up to the first word changed.
fn deepest(bottom: usize) -> Result<usize, &'static str> {
    let top = stack_top();
    let mut addr = bottom;
    // SAFETY: painted words, all in RAM below the stack's top.
    while addr < top && unsafe { ptr::read_volatile(addr as *const u32) } == PAINT {
        addr += 4;
    }
    if addr == bottom { Err("the stack grew past its painted region") } else { Ok(addr) }
}

/// The input and output paths: the second and third words of the semihosting command line
/// (QEMU's `-semihosting-config ...,arg=vcm_firmware,arg=IN,arg=OUT`).
fn arguments(buffer: &mut [u8; 512]) -> Result<(&[u8], &[u8]), &'static str> {
    // SAFETY: SYS_GET_CMDLINE writes at most len - 1 bytes and a NUL into `buffer` (the macro
    // passes the host the block [pointer, length]).
    let failed = unsafe { syscall!(GET_CMDLINE, buffer.as_mut_ptr(), buffer.len()) } != 0;
    if failed {
        return Err("no semihosting command line");
    }
    let length = buffer.iter().position(|&b| b == 0).unwrap_or(buffer.len());
    let mut words = buffer[..length].split(|&b| b == b' ').filter(|w| !w.is_empty());
    let (_program, input, output) = (words.next(), words.next(), words.next());
    match (input, output) {
        (Some(input), Some(output)) => Ok((input, output)),
        _ => Err("usage: vcm_firmware INPUT OUTPUT (semihosting arguments)"),
    }
}

/// A host file opened over semihosting.
struct File(usize);

impl File {
    fn open(path: &[u8], mode: usize) -> Result<Self, &'static str> {
        let mut name = [0u8; 256];
        if path.len() >= name.len() {
            return Err("a path is longer than 255 bytes");
        }
        name[..path.len()].copy_from_slice(path);
        // SAFETY: `name` is NUL-terminated and outlives the call.
        let handle = unsafe { syscall!(OPEN, name.as_ptr(), mode, path.len()) } as isize;
        if handle < 0 { Err("a file could not be opened on the host") } else { Ok(Self(handle as usize)) }
    }

    fn read_exact(&self, buffer: &mut [u8]) -> Result<(), &'static str> {
        // SAFETY: the host writes at most buffer.len() bytes into `buffer`; it returns how many it did not.
        let unread = unsafe { syscall!(READ, self.0, buffer.as_mut_ptr(), buffer.len()) };
        if unread == 0 { Ok(()) } else { Err("the input ended early") }
    }

    fn write_all(&self, buffer: &[u8]) -> Result<(), &'static str> {
        // SAFETY: the host reads buffer.len() bytes from `buffer`.
        let unwritten = unsafe { syscall!(WRITE, self.0, buffer.as_ptr(), buffer.len()) };
        if unwritten == 0 { Ok(()) } else { Err("the output could not be written") }
    }

    fn close(self) {
        // SAFETY: a handle this firmware opened, closed once.
        unsafe { syscall!(CLOSE, self.0) };
    }
}

/// A message on the host's stderr.
fn report(message: &str) {
    if let Ok(mut stderr) = hio::hstderr() {
        let _ = stderr.write_all(b"vcm_firmware: ");
        let _ = stderr.write_all(message.as_bytes());
        let _ = stderr.write_all(b"\n");
    }
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    // The message is not formatted: core's formatting would double the firmware's flash.
    report("panicked");
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
