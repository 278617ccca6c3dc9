//! An in-process host for an FMU crate's own tests (feature `testing`): it calls this binary's
//! exported C functions exactly as an importer would, with a recording logger, so FMU crates can
//! test threads, many instances, long runs and FMU state through the real boundary; and
//! [`Toy`], the model of the layer's own tests.
//!
//! The logger relies on the x86-64 System V calling convention (a callee declared with one fixed
//! `char*` in place of `...` reads the first variadic argument): test use only.

use std::ffi::{CStr, CString, c_char};
use std::ptr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::export::*;
use super::types::*;
use crate::Causality::{Input, Output, Parameter};
use crate::{DefaultExperiment, Model, ModelError, Var, Variability};

/// One message an FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// The instance name the FMU passed.
    pub name: String,
    /// Its status.
    pub status: fmi2Status,
    /// Its category (`logStatusError`, ...).
    pub category: String,
    /// Its text.
    pub text: String,
}

/// Messages the FMU logged for one instance.
#[derive(Debug, Default)]
pub struct Log {
    messages: Mutex<Vec<Message>>,
    /// While set, messages are only counted, so that recording them allocates nothing.
    count_only: AtomicBool,
    counted: AtomicUsize,
}

impl Log {
    /// From now on only count the messages (allocation tests); returns the count so far.
    pub fn count_only(&self, on: bool) -> usize {
        self.count_only.store(on, Ordering::Relaxed);
        self.counted.load(Ordering::Relaxed)
    }

    /// Messages received while counting only.
    pub fn counted(&self) -> usize {
        self.counted.load(Ordering::Relaxed)
    }

    /// The texts of every message recorded, oldest first.
    pub fn texts(&self) -> Vec<String> {
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).iter().map(|m| m.text.clone()).collect()
    }

    /// The latest message; panics if there is none (a test bug).
    pub fn last_message(&self) -> Message {
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).last().cloned().expect("a message was logged")
    }

    /// The text of the latest message, if any.
    pub fn last(&self) -> Option<String> {
        self.texts().pop()
    }

    /// How many messages were recorded.
    pub fn len(&self) -> usize {
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// Whether no message was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The texts of the messages recorded after the first `n`.
    pub fn texts_since(&self, n: usize) -> Vec<String> {
        let messages = self.messages.lock().unwrap_or_else(|e| e.into_inner());
        messages.iter().skip(n).map(|m| m.text.clone()).collect()
    }

    /// Forgets the messages recorded so far (an instance reused for many inputs).
    pub fn clear(&self) {
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    // SAFETY: `env` is the `Log` of [`callbacks`], alive while the instance is; the FMU passes
    // NUL-terminated strings and the format "%s" with one string argument.
    unsafe {
        assert_eq!(CStr::from_ptr(format), c"%s", "message must be passed as an argument of %s");
        let log = &*env.cast::<Log>();
        if log.count_only.load(Ordering::Relaxed) {
            log.counted.fetch_add(1, Ordering::Relaxed);
            return;
        }
        let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        let message = Message { name: s(name), status, category: s(category), text: s(arg) };
        log.messages.lock().unwrap_or_else(|e| e.into_inner()).push(message);
    }
}

/// [`record`] as the C-variadic function the logger type is, for Miri, which checks that caller
/// and callee agree on it (its nightly can define one; C-variadic definitions are stable from
/// Rust 1.99, this project's stable is older).
#[cfg(miri)]
unsafe extern "C" fn record_variadic(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    mut args: ...
) {
    // SAFETY: the FMU passes the format "%s" and one NUL-terminated string argument.
    unsafe { record(env, name, status, category, format, args.next_arg::<*const c_char>()) }
}

/// The messages an FMI 3.0 instance logged, for tests that call the `fmi3` exports themselves:
/// pass [`Log3::environment`] as the instance environment and [`record3`] as the logger.
#[derive(Debug, Default)]
pub struct Log3(Mutex<Vec<String>>);

impl Log3 {
    /// The text of the latest message ("" if none).
    pub fn last(&self) -> String {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).last().cloned().unwrap_or_default()
    }

    /// This log as an `fmi3InstanceEnvironment`; it must outlive the instance.
    pub fn environment(&self) -> super::fmi3::fmi3InstanceEnvironment {
        ptr::from_ref(self).cast_mut().cast()
    }
}

/// A Co-Simulation instance (FMI 3.0, no event mode, no early return) of this binary's FMU in
/// state Instantiated, logging into `log`, which must outlive it; panics if that fails. The
/// caller frees it (`fmi3FreeInstance`).
pub fn co_simulation3(name: &str, log: &Log3) -> super::fmi3::fmi3Instance {
    let token = CString::new(super::boundary::factory().token(crate::calls::Standard::Fmi3)).unwrap_or_default();
    let name = CString::new(name).unwrap_or_default();
    // SAFETY: valid strings, a live environment and a logger of the right type.
    let i = unsafe {
        super::fmi3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            false,
            false,
            ptr::null(),
            0,
            log.environment(),
            Some(record3),
            None,
        )
    };
    assert!(!i.is_null(), "fmi3InstantiateCoSimulation failed: {}", log.last());
    i
}

/// The FMI 3.0 logger (`fmi3LogMessageCallback`) that records into the [`Log3`] of the
/// instance environment.
///
/// # Safety
/// `env` is a live [`Log3::environment`]; `message` a NUL-terminated string.
pub unsafe extern "C" fn record3(
    env: super::fmi3::fmi3InstanceEnvironment,
    _: super::fmi3::fmi3Status,
    _: super::fmi3::fmi3String,
    message: super::fmi3::fmi3String,
) {
    // SAFETY: as the function's contract says.
    let (log, text) = unsafe { (&*env.cast::<Log3>(), CStr::from_ptr(message)) };
    log.0.lock().unwrap_or_else(|e| e.into_inner()).push(text.to_string_lossy().into_owned());
}

/// The FMU state of an FMI 3.0 instance (`fmi3GetFMUState`) and its serialization
/// (`fmi3SerializedFMUStateSize`, `fmi3SerializeFMUState`); panics unless every call succeeds.
/// The caller frees the state (`fmi3FreeFMUState`).
///
/// # Safety
/// `i` is a live FMI 3.0 instance.
pub unsafe fn serialized_state3(i: super::fmi3::fmi3Instance) -> (super::fmi3::fmi3FMUState, Vec<u8>) {
    use super::fmi3::*;
    let (mut state, mut size) = (ptr::null_mut(), 0);
    // SAFETY: `i` is live, as the function's contract says; the state, size and bytes are
    // writable, the bytes `size` long.
    unsafe {
        assert_eq!(fmi3GetFMUState(i, &mut state), fmi3OK);
        assert_eq!(fmi3SerializedFMUStateSize(i, state, &mut size), fmi3OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(fmi3SerializeFMUState(i, state, bytes.as_mut_ptr(), size), fmi3OK);
        (state, bytes)
    }
}

/// The callbacks of an instance that logs into `log` (no allocator: FMI 2.0's are unused); `log`
/// must outlive the instance.
pub fn callbacks(log: ptr::NonNull<Log>) -> fmi2CallbackFunctions {
    #[cfg(not(miri))]
    type Fixed =
        unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see the module docs: same ABI for the fixed arguments and the first variadic one.
    #[cfg(not(miri))]
    let logger = unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(record)
    };
    #[cfg(miri)]
    let logger: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ) = record_variadic;
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log.as_ptr().cast(),
    }
}

/// The value reference of variable `name` of slave `S` (panics if there is none: a test bug).
pub fn vr<S: crate::Model>(name: &str) -> u32 {
    let index = S::VARIABLES.iter().position(|v| v.name() == name);
    index.unwrap_or_else(|| panic!("{} has no variable {name}", S::MODEL_NAME)) as u32
}

/// An `fmi2FMUstate` handle as the tests hold it (opaque; the FMU looks it up before use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TestState(fmi2FMUstate);

impl TestState {
    /// A handle the FMU never gave (to see it refused).
    pub fn forged(addr: usize) -> Self {
        Self(ptr::without_provenance_mut(addr))
    }
}

/// One FMU instance created through `fmi2Instantiate`, freed on drop.
#[derive(Debug)]
pub struct TestInstance {
    c: fmi2Component,
    /// The instance's `componentEnvironment`, which its logger reads through a raw pointer: owned
    /// as a raw pointer (`Box::into_raw`), not a `Box`, since moving a `Box` asserts it is the
    /// only way to its `Log` and so invalidates the FMU's copy (as Miri reports).
    log: ptr::NonNull<Log>,
}

// SAFETY: FMI 2.0 lets an instance be used from another thread than the one that created it, as
// long as it is not used concurrently; `&mut self`/ownership gives that, and the FMU's own
// instances are `Send`.
unsafe impl Send for TestInstance {}

impl TestInstance {
    /// Instantiates a co-simulation instance of this binary's FMU; panics if that fails.
    pub fn new(name: &str) -> Self {
        let log = ptr::NonNull::from(Box::leak(Box::<Log>::default()));
        let guid = CString::new(super::boundary::factory().token(crate::calls::Standard::Fmi2)).unwrap_or_default();
        let name = CString::new(name).unwrap_or_default();
        let functions = callbacks(log);
        // SAFETY: valid strings and callbacks; the FMU copies `functions`; `log` outlives the instance.
        let c =
            unsafe { fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), ptr::null(), &functions, 0, 0) };
        let i = Self { c, log };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", i.log().texts());
        i
    }

    /// Instantiated, `setup` run in Initialization Mode (set parameters there), initialised at `start`.
    pub fn initialized(name: &str, start: f64, setup: impl FnOnce(&Self)) -> Self {
        let i = Self::new(name);
        // SAFETY: live instance.
        unsafe {
            assert_eq!(fmi2SetupExperiment(i.c, 0, 0.0, start, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(i.c), fmi2OK);
            setup(&i);
            assert_eq!(fmi2ExitInitializationMode(i.c), fmi2OK, "{:?}", i.log().texts());
        }
        i
    }

    /// The `fmi2Component`, for a test that calls an export this wrapper has no method for
    /// (the fuzz targets' call sequences); valid while `self` lives.
    pub fn component(&self) -> fmi2Component {
        self.c
    }

    /// The messages the FMU logged for this instance.
    pub fn log(&self) -> &Log {
        // SAFETY: from `Box::into_raw`, freed only in `drop`; the FMU only reads through its copy.
        unsafe { self.log.as_ref() }
    }

    /// `fmi2SetReal`; `vr` and `values` must have the same length.
    pub fn set_real(&self, vr: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len());
        // SAFETY: live instance, arrays of `vr.len()` elements.
        unsafe { fmi2SetReal(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// `fmi2SetInteger`; `vr` and `values` must have the same length.
    pub fn set_integer(&self, vr: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vr.len(), values.len());
        // SAFETY: as `set_real`.
        unsafe { fmi2SetInteger(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// Reads into `out` (allocation-free, for the stepping loops of allocation tests).
    pub fn get_real_into(&self, vr: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vr.len(), out.len());
        // SAFETY: live instance, arrays of `vr.len()` elements.
        unsafe { fmi2GetReal(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    /// Reads Reals; panics unless the status is fmi2OK.
    pub fn get_real(&self, vr: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vr.len()];
        assert_eq!(self.get_real_into(vr, &mut out), fmi2OK, "{:?}", self.log().last());
        out
    }

    /// `fmi2GetInteger` into `out`; `vr` and `out` must have the same length.
    pub fn get_integer_into(&self, vr: &[u32], out: &mut [i32]) -> fmi2Status {
        assert_eq!(vr.len(), out.len());
        // SAFETY: live instance, arrays of `vr.len()` elements.
        unsafe { fmi2GetInteger(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    /// `fmi2EnterInitializationMode` (to try it in the wrong state).
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    /// `fmi2ExitInitializationMode` (to see a model's refusal of its parameters).
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    /// `fmi2DoStep` from `t` by `h`.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: live instance, writable out value.
        assert_eq!(unsafe { fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) }, fmi2OK);
        t
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2Terminate(self.c) }
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2Reset(self.c) }
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> Result<TestState, fmi2Status> {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: live instance, writable state variable.
        match unsafe { fmi2GetFMUstate(self.c, &mut state) } {
            fmi2OK => Ok(TestState(state)),
            status => Err(status),
        }
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&self, state: TestState) -> fmi2Status {
        // SAFETY: live instance; the FMU looks the handle up before using it.
        unsafe { fmi2SetFMUstate(self.c, state.0) }
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&self, state: TestState) -> fmi2Status {
        let mut state = state.0;
        // SAFETY: live instance, writable state variable.
        unsafe { fmi2FreeFMUstate(self.c, &mut state) }
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: TestState) -> Result<Vec<u8>, fmi2Status> {
        let mut size = 0;
        // SAFETY: live instance, writable size, a buffer of `size` bytes.
        unsafe {
            match fmi2SerializedFMUstateSize(self.c, state.0, &mut size) {
                fmi2OK => {}
                status => return Err(status),
            }
            let mut bytes = vec![0u8; size];
            match fmi2SerializeFMUstate(self.c, state.0, bytes.as_mut_ptr().cast(), size) {
                fmi2OK => Ok(bytes),
                status => Err(status),
            }
        }
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<TestState, fmi2Status> {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: live instance, `bytes.len()` readable bytes, writable state variable.
        match unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state) } {
            fmi2OK => Ok(TestState(state)),
            status => Err(status),
        }
    }
}

impl Drop for TestInstance {
    fn drop(&mut self) {
        // SAFETY: from fmi2Instantiate (NULL if that failed, which fmi2FreeInstance ignores),
        // freed once; then the log, which the instance no longer uses, from `Box::into_raw`.
        unsafe {
            fmi2FreeInstance(self.c);
            drop(Box::from_raw(self.log.as_ptr()));
        }
    }
}

/// The layer's own test model, for its unit tests and its C ABI tests (which export it with
/// `export_fmu!`): y = k * g * u, sampled at `do_step`. u = 13 panics, u < 0 is a model error
/// whose message contains `%`, k > 100 is refused at initialization, and the input 42 ends the
/// simulation (for the termination tests); the parameter `mode` (0..=3) and the input `w`
/// ([-1, 1]) declare ranges (for the range tests).
#[derive(Debug)]
pub struct Toy {
    /// The input.
    pub u: f64,
    /// The output, k * g * u at the last step.
    pub y: f64,
    /// The fixed gain.
    pub k: f64,
    /// The tunable gain.
    pub g: f64,
    /// The steps taken.
    pub n: i32,
    /// A Boolean input.
    pub on: bool,
    /// A parameter declared in 0..=3.
    pub mode: i32,
    /// An input declared in [-1, 1].
    pub w: f64,
}

/// Written `V::real`, not `Var::real`: the element type cannot reach a closure inside a method chain.
type V = Var<Toy>;

static TOY_VARS: [V; 8] = [
    V::real("u", Input, |s| s.u).set_real(|s, v| s.u = v).unit("m"),
    V::real("y", Output, |s| s.y).unit("m"),
    V::real("k", Parameter, |s| s.k).set_real(|s, v| s.k = v).unit("1"),
    V::real("g", Parameter, |s| s.g).set_real(|s, v| s.g = v).variability(Variability::Tunable),
    V::integer("n", Output, |s| s.n),
    V::boolean("on", Input, |s| s.on).set_boolean(|s, v| s.on = v),
    V::integer("mode", Parameter, |s| s.mode).set_integer(|s, v| s.mode = v).min(0.0).max(3.0),
    V::real("w", Input, |s| s.w).set_real(|s, v| s.w = v).min(-1.0).max(1.0),
];

/// Toy's FMI 2.0 value references, for the tests that address its variables: each the index of
/// the variable of that name in [`Toy::VARIABLES`], found at compile time.
// `cbindgen.toml` excludes `Toy`: cbindgen would write these as #defines, and they are no C API.
impl Toy {
    /// The input `u`.
    pub const U: u32 = Self::vr("u");
    /// The output `y`.
    pub const Y: u32 = Self::vr("y");
    /// The fixed gain `k`.
    pub const K: u32 = Self::vr("k");
    /// The tunable gain `g`.
    pub const G: u32 = Self::vr("g");
    /// The step count `n`, an Integer output.
    pub const N: u32 = Self::vr("n");
    /// The Boolean input `on`.
    pub const ON: u32 = Self::vr("on");
    /// The Integer parameter `mode`, declared in 0..=3.
    pub const MODE: u32 = Self::vr("mode");
    /// The input `w`, declared in [-1, 1].
    pub const W: u32 = Self::vr("w");

    /// The index of variable `name` in the table (the module's [`vr`] at compile time: a name
    /// that is not there fails the build).
    const fn vr(name: &str) -> u32 {
        /// `a == b` (`==` on slices is not `const`).
        const fn same(a: &[u8], b: &[u8]) -> bool {
            match (a, b) {
                ([x, a @ ..], [y, b @ ..]) => *x == *y && same(a, b),
                ([], []) => true,
                _ => false,
            }
        }
        let mut index = 0;
        while index < TOY_VARS.len() {
            if same(TOY_VARS[index].name().as_bytes(), name.as_bytes()) {
                return index as u32;
            }
            index += 1;
        }
        panic!("Toy has no variable of that name")
    }
}

impl Model for Toy {
    const MODEL_NAME: &'static str = "Toy";
    const DESCRIPTION: &'static str = "gain";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(1.0).with_step(0.1);
    const VARIABLES: &'static [Var<Self>] = &TOY_VARS;
    fn new() -> Self {
        Self { u: 0.0, y: 0.0, k: 2.0, g: 1.0, n: 0, on: true, mode: 1, w: 0.0 }
    }
    fn exit_initialization(&mut self, _: f64) -> Result<(), ModelError> {
        if self.k > 100.0 { Err("k too large".into()) } else { Ok(()) }
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<(), ModelError> {
        assert!(self.u != 13.0, "unlucky input");
        if self.u < 0.0 {
            return Err(format!("u = {} < 0 is 100% invalid: %s %n %d", self.u).into());
        }
        self.y = self.k * self.g * self.u;
        self.n += 1;
        Ok(())
    }
    fn state_fields(&mut self, fields: &mut crate::StateFields<'_>) {
        fields.real("y", &mut self.y);
        fields.integer("n", &mut self.n);
    }
    fn terminated(&self) -> bool {
        self.u == 42.0
    }
}

/// A global allocator that counts, per thread, live bytes and allocation calls, for a test
/// binary to install with `#[global_allocator]`: to show that a loop allocates nothing or that
/// memory stays flat. Per thread, so the test harness's own threads do not count.
#[derive(Debug)]
pub struct CountingAllocator;

/// Live bytes over the whole process (every thread's allocations and frees).
static PROCESS_LIVE_BYTES: std::sync::atomic::AtomicIsize = std::sync::atomic::AtomicIsize::new(0);

thread_local! {
    static LIVE_BYTES: std::cell::Cell<isize> = const { std::cell::Cell::new(0) };
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

impl CountingAllocator {
    /// Bytes this thread allocated and freed, net.
    pub fn live_bytes() -> isize {
        LIVE_BYTES.with(std::cell::Cell::get)
    }

    /// Allocation calls (alloc and realloc) this thread made.
    pub fn allocations() -> usize {
        ALLOCATIONS.with(std::cell::Cell::get)
    }

    /// Bytes the whole process allocated and freed, net: for memory handed between threads.
    /// Only meaningful while no other thread of the process allocates (the boundary checks of a
    /// test binary hold one lock, see `checks`).
    pub fn process_live_bytes() -> isize {
        PROCESS_LIVE_BYTES.load(Ordering::SeqCst)
    }

    fn count(bytes: isize, calls: usize) {
        PROCESS_LIVE_BYTES.fetch_add(bytes, Ordering::SeqCst);
        // `try_with`: a thread being torn down has no counters left; its frees are not counted.
        let _ = LIVE_BYTES.try_with(|b| b.set(b.get() + bytes));
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + calls));
    }
}

// SAFETY: forwards to the system allocator unchanged; the counters have no effect on memory.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        Self::count(layout.size() as isize, 1);
        // SAFETY: the caller's layout contract is passed on.
        unsafe { std::alloc::System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        Self::count(-(layout.size() as isize), 0);
        // SAFETY: `ptr` came from `alloc`/`realloc` with this layout.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        Self::count(new_size as isize - layout.size() as isize, 1);
        // SAFETY: as `dealloc` and `alloc`.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

/// The checks every FMU crate runs on itself through the C boundary. `drive(instance, k)` sets
/// the inputs of step k; `outputs` are the value references read after each step.
pub mod checks {
    use super::{CountingAllocator, TestInstance};
    use crate::ffi::types::fmi2OK;
    use crate::fmu_state::live_fmu_states;

    /// Communication step of the checks \[s\].
    const H: f64 = 1e-3;

    /// `full` normally; `miri` under Miri, which interprets every instruction (about a
    /// hundred thousand times slower): the same checks on fewer instances and steps.
    const fn counts(full: usize, miri: usize) -> usize {
        if cfg!(miri) { miri } else { full }
    }

    /// The checks of one test binary run one at a time: the FMU-state store is shared by the
    /// process, so another check growing it would show in this thread's memory counts.
    fn exclusive() -> std::sync::MutexGuard<'static, ()> {
        static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
        ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs `steps` steps from t = 0 (t_k = k*H, as a counting master does) and returns every
    /// output after every step, as bits.
    pub fn trace(
        i: &TestInstance,
        from: usize,
        steps: usize,
        drive: fn(&TestInstance, usize),
        outputs: &[u32],
    ) -> Vec<u64> {
        let mut out = vec![0.0; outputs.len()];
        let mut bits = Vec::with_capacity(steps * outputs.len());
        for k in from..from + steps {
            drive(i, k);
            assert_eq!(i.do_step(k as f64 * H, H), fmi2OK, "step {k}: {:?}", i.log().last());
            assert_eq!(i.get_real_into(outputs, &mut out), fmi2OK);
            bits.extend(out.iter().map(|x| x.to_bits()));
        }
        bits
    }

    /// Instances stepped from four threads at once, interleaved, give exactly the serial traces.
    pub fn threads_match_serial(drive: fn(&TestInstance, usize), outputs: &'static [u32]) {
        let _one = exclusive();
        const STEPS: usize = counts(300, 20);
        let serial: Vec<Vec<u64>> = (0..counts(8, 2))
            .map(|n| trace(&TestInstance::initialized(&format!("serial{n}"), 0.0, |_| {}), 0, STEPS, drive, outputs))
            .collect();
        let threads: Vec<_> = (0..4)
            .map(|t| {
                std::thread::spawn(move || {
                    let pair = [0, 1].map(|n| TestInstance::initialized(&format!("thread{t}.{n}"), 0.0, |_| {}));
                    let mut traces = [Vec::new(), Vec::new()];
                    for chunk in 0..STEPS / 10 {
                        for (instance, trace_of) in pair.iter().zip(traces.iter_mut()) {
                            trace_of.extend(trace(instance, chunk * 10, 10, drive, outputs));
                        }
                    }
                    traces
                })
            })
            .collect();
        for handle in threads {
            for parallel in handle.join().expect("a stepping thread panicked") {
                assert_eq!(parallel, serial[0], "a thread's trace differs from the serial one");
            }
        }
        assert!(serial.iter().all(|t| *t == serial[0]));
    }

    /// 1000 instances alive at once, each stepped, each giving the same outputs; all freed.
    pub fn a_thousand_instances(drive: fn(&TestInstance, usize), outputs: &[u32]) {
        let _one = exclusive();
        let states_before = live_fmu_states();
        let n = counts(1000, 8);
        let all: Vec<TestInstance> = (0..n).map(|n| TestInstance::initialized(&format!("i{n}"), 0.0, |_| {})).collect();
        let states: Vec<_> = all.iter().map(|i| i.get_state().expect("fmi2GetFMUstate")).collect();
        let traces: Vec<_> = all.iter().map(|i| trace(i, 0, 5, drive, outputs)).collect();
        assert!(traces.iter().all(|t| *t == traces[0]));
        assert_eq!(states.len(), n);
        assert_eq!(live_fmu_states(), states_before + n);
        drop(all);
        assert_eq!(live_fmu_states(), states_before, "fmi2FreeInstance frees the instance's states");
    }

    /// Sets every Real input of `S` to 0.01 sin(0.05 k + j) (j: the input's index) before step k.
    pub fn generic_drive<S: crate::Model>(i: &TestInstance, k: usize) {
        let inputs = S::VARIABLES.iter().enumerate().filter(|(_, v)| {
            matches!(v.causality(), crate::Causality::Input) && matches!(v.var_type(), crate::VarType::Real)
        });
        for (j, (vr, _)) in inputs.enumerate() {
            assert_eq!(i.set_real(&[vr as u32], &[0.01 * (0.05 * k as f64 + j as f64).sin()]), fmi2OK);
        }
    }

    /// The value references of every Real output of `S`.
    pub fn real_outputs<S: crate::Model>() -> Vec<u32> {
        let outputs = S::VARIABLES.iter().enumerate().filter(|(_, v)| {
            matches!(v.causality(), crate::Causality::Output) && matches!(v.var_type(), crate::VarType::Real)
        });
        outputs.map(|(vr, _)| vr as u32).collect()
    }

    /// 1000 instances alive at once, stepped from 8 threads in groups (instance k on thread
    /// (k + round) mod 8, so each one moves between threads from round to round), then freed in
    /// a shuffled order: every trace equals the serial one bit for bit, and the process's heap
    /// and the FMU-state store are back where they started.
    pub fn a_thousand_instances_on_eight_threads(drive: fn(&TestInstance, usize), outputs: &'static [u32]) {
        let _one = exclusive();
        const THREADS: usize = 8;
        const ROUNDS: usize = 4;
        const STEPS: usize = 5;
        let n = counts(1000, 16);
        let serial = trace(&TestInstance::initialized("serial", 0.0, |_| {}), 0, ROUNDS * STEPS, drive, outputs);
        type Item = (usize, TestInstance, Vec<u64>);
        let step_groups = |items: Vec<Item>, round: usize| -> Vec<Item> {
            let mut groups: Vec<Vec<Item>> = (0..THREADS).map(|_| Vec::new()).collect();
            for item in items {
                groups[(item.0 + round) % THREADS].push(item);
            }
            let threads: Vec<_> = groups
                .into_iter()
                .map(|mut group| {
                    std::thread::spawn(move || {
                        for (_, instance, trace_of) in &mut group {
                            trace_of.extend(trace(instance, round * STEPS, STEPS, drive, outputs));
                        }
                        group
                    })
                })
                .collect();
            let mut items: Vec<Item> =
                threads.into_iter().flat_map(|t| t.join().expect("a stepping thread panicked")).collect();
            items.sort_by_key(|item| item.0);
            items
        };
        // First use of threads and of the FMU (lazy statics, thread-locals) before measuring.
        drop(step_groups(vec![(0, TestInstance::initialized("warm-up", 0.0, |_| {}), Vec::new())], 0));
        let heap_before = CountingAllocator::process_live_bytes();
        let states_before = live_fmu_states();
        let mut items: Vec<Item> =
            (0..n).map(|k| (k, TestInstance::initialized(&format!("i{k}"), 0.0, |_| {}), Vec::new())).collect();
        for round in 0..ROUNDS {
            items = step_groups(items, round);
        }
        for (k, _, trace_of) in &items {
            assert_eq!(*trace_of, serial, "instance {k}'s trace differs from the serial one");
        }
        // Freed in a shuffled order (a fixed-seed Fisher-Yates shuffle: a failure reproduces).
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        for k in (1..items.len()).rev() {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            items.swap(k, (seed >> 33) as usize % (k + 1));
        }
        while let Some(item) = items.pop() {
            drop(item);
        }
        drop(items);
        assert_eq!(live_fmu_states(), states_before);
        assert_eq!(CountingAllocator::process_live_bytes(), heap_before, "live heap bytes after the thousand");
    }

    /// `cycles` instantiate / initialise / step / save / free cycles leave no memory behind.
    pub fn instantiate_free_cycles_do_not_grow(cycles: usize, drive: fn(&TestInstance, usize), outputs: &[u32]) {
        let _one = exclusive();
        let cycle = |n: usize| {
            let i = TestInstance::initialized("cycle", 0.0, |_| {});
            trace(&i, 0, 2, drive, outputs);
            let state = i.get_state().expect("fmi2GetFMUstate");
            if n % 2 == 0 {
                assert_eq!(i.free_state(state), fmi2OK);
            }
        };
        cycle(0); // first-use allocations (lazy statics, thread-locals) happen here
        let before = CountingAllocator::live_bytes();
        let cycles = counts(cycles, 4);
        for n in 0..cycles {
            cycle(n);
        }
        assert_eq!(CountingAllocator::live_bytes(), before, "live heap bytes after {cycles} cycles");
    }

    /// After initialisation, `steps` set/step/get rounds allocate nothing, and the last
    /// successful time is the master's last communication point plus H.
    pub fn long_run_allocates_nothing(steps: usize, drive: fn(&TestInstance, usize), outputs: &[u32]) -> TestInstance {
        let _one = exclusive();
        let steps = counts(steps, 40);
        let i = TestInstance::initialized("long", 0.0, |_| {});
        trace(&i, 0, 3, drive, outputs); // warm: the plant caches its discretisation for H
        let mut out = vec![0.0; outputs.len()];
        let allocations = CountingAllocator::allocations();
        for k in 3..steps {
            drive(&i, k);
            let status = i.do_step(k as f64 * H, H);
            let read = i.get_real_into(outputs, &mut out);
            if status != fmi2OK || read != fmi2OK || !out.iter().all(|x| x.is_finite()) {
                panic!("step {k}: status {status}/{read}, outputs {out:?}, {:?}", i.log().last());
            }
        }
        assert_eq!(CountingAllocator::allocations(), allocations, "allocations during {steps} steps");
        let expected = (steps - 1) as f64 * H + H;
        assert_eq!(i.last_successful_time(), expected);
        i
    }

    /// A master that changes the communication step: cycling over four sizes (what the plant
    /// caches) and then over seven (more than it caches: a new discretisation at every change)
    /// allocates nothing once each size has been seen, and every step succeeds.
    pub fn variable_steps_allocate_nothing(drive: fn(&TestInstance, usize), outputs: &[u32]) {
        let _one = exclusive();
        let i = TestInstance::initialized("variable", 0.0, |_| {});
        let mut out = vec![0.0; outputs.len()];
        let mut t = 0.0;
        let mut k = 0;
        let mut run = |sizes: &[f64], rounds: usize| {
            for _ in 0..rounds {
                for &h in sizes {
                    drive(&i, k);
                    let status = i.do_step(t, h);
                    let read = i.get_real_into(outputs, &mut out);
                    assert!(status == fmi2OK && read == fmi2OK, "step {k} of {h} at {t}: {:?}", i.log().last());
                    (t, k) = (t + h, k + 1);
                }
            }
        };
        let cached = [H, H / 2.0, 2.0 * H, 1.5 * H];
        let more = [H, H / 2.0, 2.0 * H, 1.5 * H, 0.7 * H, 3.0 * H, 0.25 * H];
        run(&cached, 1); // each size once: the plant computes and caches them
        let allocations = CountingAllocator::allocations();
        run(&cached, counts(2000, 2));
        run(&more, counts(300, 2));
        assert_eq!(CountingAllocator::allocations(), allocations, "allocations while changing step sizes");
    }

    /// Rejected calls with logging off still report (an fmi2Error and a logStatusError message
    /// each) and allocate nothing: a bad value reference, a NaN, a wrong type, a parameter in
    /// Step Complete, an illegal call sequence, a wrong communication point, a step of NaN.
    /// Afterwards the instance steps on as before.
    pub fn rejected_calls_allocate_nothing(drive: fn(&TestInstance, usize), outputs: &[u32], parameter: u32) {
        use crate::ffi::types::fmi2Error;
        let _one = exclusive();
        let i = TestInstance::initialized("rejected", 0.0, |_| {});
        trace(&i, 0, 3, drive, outputs);
        let (a_real, missing) = (outputs[0], u32::MAX);
        let (mut real, mut integer) = ([0.0], [0]);
        let counted = i.log().count_only(true);
        let allocations = CountingAllocator::allocations();
        let rounds = counts(1000, 3);
        for _ in 0..rounds {
            let statuses = [
                i.get_real_into(&[missing], &mut real),
                i.set_real(&[missing], &[1.0]),
                i.set_real(&[parameter], &[f64::NAN]),
                i.get_integer_into(&[a_real], &mut integer),
                i.set_real(&[parameter], &[1.0]),
                i.enter_initialization_mode(),
                i.do_step(1.0, H),
                i.do_step(3.0 * H, f64::NAN),
            ];
            assert_eq!(statuses, [fmi2Error; 8], "{:?}", i.log().last());
        }
        assert_eq!(CountingAllocator::allocations(), allocations, "allocations of {rounds} x 8 rejected calls");
        assert_eq!(i.log().count_only(false) - counted, rounds * 8, "one message per rejected call");
        assert_eq!(trace(&i, 3, 2, drive, outputs).len(), 2 * outputs.len());
    }
}

/// The [`checks`] as `#[test]`s of an FMU crate's test binary, with the counting allocator
/// installed: `model` is the slave type, `outputs` the variables read after every step, `drive`
/// sets the inputs of step k, `long_run` the number of steps of the allocation check,
/// `parameter` a fixed parameter (not settable after initialisation).
#[macro_export]
macro_rules! boundary_checks {
    (model: $model:ty, outputs: [$($output:literal),+ $(,)?], long_run: $steps:expr, parameter: $parameter:literal, drive: $drive:expr $(,)?) => {
        #[global_allocator]
        static ALLOCATOR: $crate::ffi::testing::CountingAllocator = $crate::ffi::testing::CountingAllocator;

        const DRIVE: fn(&$crate::ffi::testing::TestInstance, usize) = $drive;

        fn outputs() -> &'static [u32] {
            static OUTPUTS: ::std::sync::LazyLock<::std::vec::Vec<u32>> =
                ::std::sync::LazyLock::new(|| vec![$($crate::ffi::testing::vr::<$model>($output)),+]);
            &OUTPUTS
        }

        #[test]
        fn threads_give_the_serial_results() {
            $crate::ffi::testing::checks::threads_match_serial(DRIVE, outputs());
        }

        #[test]
        fn a_thousand_instances_at_once() {
            $crate::ffi::testing::checks::a_thousand_instances(DRIVE, outputs());
        }

        #[test]
        fn instantiate_free_cycles_leave_no_memory_behind() {
            $crate::ffi::testing::checks::instantiate_free_cycles_do_not_grow(10_000, DRIVE, outputs());
        }

        #[test]
        fn a_long_run_allocates_nothing_and_keeps_time() {
            $crate::ffi::testing::checks::long_run_allocates_nothing($steps, DRIVE, outputs());
        }

        #[test]
        fn changing_step_sizes_allocates_nothing() {
            $crate::ffi::testing::checks::variable_steps_allocate_nothing(DRIVE, outputs());
        }

        #[test]
        fn rejected_calls_report_and_allocate_nothing() {
            let parameter = $crate::ffi::testing::vr::<$model>($parameter);
            $crate::ffi::testing::checks::rejected_calls_allocate_nothing(DRIVE, outputs(), parameter);
        }
    };
}

/// The scale check of FMU crate model `$model`, alone in its test binary (`tests/scale.rs`):
/// [`checks::a_thousand_instances_on_eight_threads`] compares the whole process's heap before
/// and after, which only holds where no other test runs (a test finishing beside it frees its
/// thread's memory). Every Real input is driven ([`checks::generic_drive`]) and every Real
/// output compared.
#[macro_export]
macro_rules! scale_check {
    ($model:ty) => {
        #[global_allocator]
        static ALLOCATOR: $crate::ffi::testing::CountingAllocator = $crate::ffi::testing::CountingAllocator;

        #[test]
        fn a_thousand_instances_on_eight_threads_match_the_serial_run() {
            // In a static, so that it lives as long as the stepping threads need it.
            static OUTPUTS: ::std::sync::LazyLock<::std::vec::Vec<u32>> =
                ::std::sync::LazyLock::new($crate::ffi::testing::checks::real_outputs::<$model>);
            $crate::ffi::testing::checks::a_thousand_instances_on_eight_threads(
                $crate::ffi::testing::checks::generic_drive::<$model>,
                &OUTPUTS,
            );
        }
    };
}

#[cfg(test)]
mod tests {
    use super::{Model, Toy};

    #[test]
    fn toys_value_references_name_each_variable_in_table_order() {
        let declared = [Toy::U, Toy::Y, Toy::K, Toy::G, Toy::N, Toy::ON, Toy::MODE, Toy::W];
        let indices: Vec<u32> = (0..Toy::VARIABLES.len() as u32).collect();
        assert_eq!(declared[..], indices, "one constant for each variable");
    }
}
