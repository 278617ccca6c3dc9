//! The microcontroller's side: entry, heap, semihosting files, the SysTick counter and the
//! painted stack. All of the firmware's `unsafe` is here.

use core::mem::MaybeUninit;
use core::panic::PanicInfo;
use core::ptr;

use alloc::vec::Vec;
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio, nr, syscall};
use embedded_alloc::LlffHeap;
use vcm_firmware::{
    CALIBRATION_LOOPS, HEADER_BYTES, HEAP_BYTES, Header, INPUT_BYTES, InputError, Mode, RunError, Stopwatch, Trailer,
    parse_input,
};

extern crate alloc;

#[global_allocator]
static HEAP: LlffHeap = LlffHeap::empty();

/// The word the stack is painted with.
const PAINT: u32 = 0xA5C3_5A3C;
/// How far below the entry's stack pointer the stack is painted \[bytes\].
const PAINTED: usize = 256 * 1024;
/// SysTick's reload: its counter is 24 bits wide.
const RELOAD: u32 = 0x00FF_FFFF;

#[entry]
fn main() -> ! {
    let bottom = paint_stack();
    {
        static mut ARENA: [MaybeUninit<u8>; HEAP_BYTES] = [MaybeUninit::uninit(); HEAP_BYTES];
        // SAFETY: once, before the first allocation; ARENA is used by nothing else.
        unsafe { HEAP.init(ptr::addr_of_mut!(ARENA) as usize, HEAP_BYTES) }
    }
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
    let header = Header::parse(&header).map_err(input_error)?;
    let samples: Vec<(f64, f64)> = match header.mode {
        Mode::Replay => {
            let mut bytes = alloc::vec![0u8; header.samples as usize * INPUT_BYTES];
            input.read_exact(&mut bytes)?;
            bytes.chunks_exact(INPUT_BYTES).map(|c| parse_input(c.try_into().unwrap_or(&[0; INPUT_BYTES]))).collect()
        }
        Mode::ClosedLoop(_) => Vec::new(),
    };
    input.close();

    let clock = SysTick::start();
    // The stack below this frame painted again: what is changed below it after the run is the
    // run's (the controller's, and in closed loop the plant's).
    let before_run = deepest(painted_bottom)?;
    let (run_sp, run_bottom) = (cortex_m::register::msp::read() as usize, paint_stack());
    let outputs = vcm_firmware::run(&header, &samples, &clock).map_err(|e| match e {
        RunError::Input(e) => input_error(e),
        RunError::Loop(_) => "the closed loop stopped (diverged or refused its parameters)",
    })?;
    let run_stack = run_sp - deepest(run_bottom)?;
    let calibration = {
        let start = clock.start();
        two_instruction_loop(CALIBRATION_LOOPS);
        clock.ticks_since(start)
    };
    let mut bytes = Vec::with_capacity(outputs.len() * vcm_firmware::OUTPUT_BYTES);
    for o in &outputs {
        bytes.extend_from_slice(&o.to_bytes());
    }
    output.write_all(&bytes)?;
    let trailer = Trailer {
        stack_bytes: (stack_top() - before_run.min(deepest(run_bottom)?)) as u32,
        run_stack_bytes: run_stack as u32,
        overhead_ticks: clock.overhead,
        calibration_ticks: calibration,
    };
    output.write_all(&trailer.to_bytes())?;
    output.close();
    Ok(())
}

fn input_error(e: InputError) -> &'static str {
    match e {
        InputError::NotAnInput => "the input is not a vcm_firmware input of this version",
        InputError::UnknownCode(_) => "the input names a controller, precision or mode this firmware does not carry",
        InputError::Param(e) => e.name,
        InputError::NotInThisBuild => {
            "this build of the firmware leaves out the controller, precision or mode the input asks for"
        }
    }
}

/// SysTick counting the processor clock down from [`RELOAD`], free running, with its own cost
/// (two reads with nothing between) measured once.
struct SysTick {
    overhead: u32,
}

impl SysTick {
    fn start() -> Self {
        let Some(peripherals) = cortex_m::Peripherals::take() else {
            report("the core peripherals were taken twice");
            debug::exit(debug::EXIT_FAILURE);
            #[allow(clippy::empty_loop)]
            loop {}
        };
        let mut syst = peripherals.SYST;
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        let mut clock = Self { overhead: 0 };
        let start = clock.start();
        clock.overhead = clock.ticks_since(start);
        clock
    }
}

impl Stopwatch for SysTick {
    #[inline(always)]
    fn start(&self) -> u32 {
        SYST::get_current()
    }

    /// The down-counting 24-bit SysTick since `start` (one wrap at most), less the overhead.
    #[inline(always)]
    fn ticks_since(&self, start: u32) -> u32 {
        (start.wrapping_sub(SYST::get_current()) & RELOAD).saturating_sub(self.overhead)
    }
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
    report("panicked (out of heap, or a bug)");
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
