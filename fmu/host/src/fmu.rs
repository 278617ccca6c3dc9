//! Loading an `.fmu` (unzip, read the model description, `dlopen` the binary) and calling its
//! functions on an instance, with every logged message recorded.
//!
//! Every FMI call goes through a method of [`Instance`] whose arguments are Rust slices or
//! `None` for a NULL pointer; a slice is always at least as long as the count passed with it,
//! so the host itself never hands an FMU a pointer it may not read ([`crate::pointers`]). The
//! archive and the binary are loaded by [`crate::loader`], the messages kept by
//! [`crate::recorder`], as for FMI 3.0; what is here is FMI 2.0's: its logger (variadic), its
//! callbacks and its calls.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::ptr;

use crate::ffi::*;
use crate::loader::{self, Layout, c_text, call, fmu_state_methods, free_methods};
use crate::md::{self, ModelDescription};
use crate::pointers::{self, array, array_mut, c_string, out, strings};
use crate::recorder::{Message, Recorder, Status};

/// The logger with its variadic tail declared as one `char*`: stable Rust cannot define a
/// C-variadic function, but on x86-64 System V the first variadic pointer argument is passed
/// exactly like a sixth fixed one (register r9). It is read only when the format is `"%s"`.
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the `Recorder` this instance was created with; it outlives the instance.
    let recorder = unsafe { &*env.cast::<Recorder>() };
    // SAFETY: `format` is NULL or a NUL-terminated string (FMI 2.0 §2.1.5).
    let percent_s = !format.is_null() && unsafe { CStr::from_ptr(format) } == c"%s";
    let text = if percent_s { c_text(arg) } else { c_text(format) };
    let message = Message {
        instance_name: c_text(instance_name),
        status: Status::from_c(status),
        category: c_text(category),
        text,
        percent_s,
    };
    recorder.push(message);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    unsafe extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    // SAFETY: calloc has no preconditions.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn deallocate(p: *mut c_void) {
    unsafe extern "C" {
        fn free(p: *mut c_void);
    }
    // SAFETY: `p` came from `allocate` (calloc) or is NULL, as FMI 2.0 requires of the FMU.
    unsafe { free(p) }
}

type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);

fn logger() -> unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...) {
    // SAFETY: see `record`: on this ABI a callee with one fixed `char*` in place of `...` reads
    // the fixed arguments and the first variadic pointer argument correctly.
    unsafe {
        std::mem::transmute::<
            FixedLogger,
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(record)
    }
}

#[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
compile_error!("fmi_host loads linux64 FMU binaries and relies on the x86-64 System V calling convention");

/// How `fmi2Instantiate` gets its callbacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callbacks {
    /// Logger recording into the instance's [`Recorder`], calloc/free memory functions.
    Full,
    /// `functions` is NULL.
    Null,
    /// `functions->logger` is NULL.
    NoLogger,
}

/// The arguments of one `fmi2Instantiate` (`None` = NULL).
#[derive(Debug, Clone)]
pub struct InstantiateArgs {
    pub name: Option<CString>,
    pub fmu_type: fmi2Type,
    pub guid: Option<CString>,
    pub resource_location: Option<CString>,
    pub callbacks: Callbacks,
    pub visible: bool,
    pub logging_on: bool,
}

/// A loaded FMU: its model description and its binary's functions.
#[derive(Debug)]
pub struct Fmu {
    pub path: PathBuf,
    pub md: ModelDescription,
    api: Api,
    /// The Model Exchange functions, resolved when the binary exports all of them (required
    /// if the model description declares `<ModelExchange>`).
    me_api: Option<MeApi>,
    dir: PathBuf,
    resource_uri: CString,
}

impl Drop for Fmu {
    fn drop(&mut self) {
        self.remove_files();
    }
}

impl Fmu {
    /// Unzips `path` into a private temporary directory, reads `modelDescription.xml` and loads
    /// `binaries/linux64/<modelIdentifier>.so`. The binary is never unloaded (so a leak checker
    /// still sees its symbols at exit, and no state an FMU keeps in statics is torn down).
    pub fn load(path: &Path) -> Result<Self, String> {
        let layout = Layout { platform: "linux64", dir_prefix: "fmi-host" };
        let identify = |md: &ModelDescription| {
            if md.fmi_version != "2.0" {
                return Err(format!("fmiVersion is {}, not 2.0", md.fmi_version));
            }
            md.model_identifier.clone().ok_or_else(|| "no <CoSimulation> element".to_owned())
        };
        let resolve = |md: &ModelDescription, library| {
            // SAFETY: an FMI 2.0 binary exports its functions with the standard's signatures.
            let api = unsafe { Api::resolve(library) }?;
            // SAFETY: as for `Api::resolve`.
            let me_api = match unsafe { MeApi::resolve(library) } {
                Ok(me) => Some(me),
                Err(e) if md.model_exchange => return Err(format!("declares <ModelExchange>, but {e}")),
                Err(_) => None,
            };
            Ok((api, me_api))
        };
        let loaded = loader::load(path, layout, md::parse, identify, resolve)?;
        let resource_uri = CString::new(format!("file://{}/", loaded.resources.display()))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let (api, me_api) = loaded.api;
        Ok(Self { path: path.to_path_buf(), md: loaded.md, api, me_api, dir: loaded.dir, resource_uri })
    }

    /// Removes the extracted files. The binary stays mapped (it is never unloaded), so the FMU
    /// stays usable.
    pub fn remove_files(&self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    /// The file name, for reports (never the full path, so generated files do not depend on it).
    pub fn file_name(&self) -> String {
        self.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    }

    pub fn types_platform(&self) -> String {
        // SAFETY: no arguments; returns a static string.
        c_text(unsafe { (self.api.get_types_platform)() })
    }

    pub fn version(&self) -> String {
        // SAFETY: no arguments; returns a static string.
        c_text(unsafe { (self.api.get_version)() })
    }

    /// The arguments of a correct `fmi2Instantiate` for co-simulation.
    pub fn instantiate_args(&self, name: &str) -> InstantiateArgs {
        InstantiateArgs {
            name: Some(CString::new(name).unwrap_or_default()),
            fmu_type: fmi2CoSimulation,
            guid: Some(CString::new(self.md.guid.as_str()).unwrap_or_default()),
            resource_location: Some(self.resource_uri.clone()),
            callbacks: Callbacks::Full,
            visible: false,
            logging_on: false,
        }
    }

    /// Calls `fmi2Instantiate`. On success the instance's recorder holds what was logged; on
    /// NULL, the messages logged are returned.
    pub fn try_instantiate(&self, args: &InstantiateArgs) -> Result<Instance<'_>, Vec<Message>> {
        let recorder = Box::<Recorder>::default();
        let env = ptr::from_ref::<Recorder>(&recorder).cast_mut().cast::<c_void>();
        let full = fmi2CallbackFunctions {
            logger: Some(logger()),
            allocateMemory: Some(allocate),
            freeMemory: Some(deallocate),
            stepFinished: None,
            componentEnvironment: env,
        };
        let no_logger = fmi2CallbackFunctions { logger: None, ..full };
        let functions: *const fmi2CallbackFunctions = match args.callbacks {
            Callbacks::Full => &full,
            Callbacks::Null => ptr::null(),
            Callbacks::NoLogger => &no_logger,
        };
        // SAFETY: every string is NULL or NUL-terminated and `functions` is NULL or valid for the
        // call; the FMU copies what it keeps (FMI 2.0 §2.1.5). The recorder it keeps a pointer
        // to is boxed and owned by the instance, which frees the FMU instance first.
        let c = unsafe {
            (self.api.instantiate)(
                c_string(&args.name),
                args.fmu_type,
                c_string(&args.guid),
                c_string(&args.resource_location),
                functions,
                fmi2Boolean::from(args.visible),
                fmi2Boolean::from(args.logging_on),
            )
        };
        if c.is_null() {
            return Err(recorder.all());
        }
        let name = args.name.as_ref().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        Ok(Instance { fmu: self, c, name, recorder, freed: false })
    }

    /// Whether the binary exports the ten Model Exchange functions.
    pub fn has_me_functions(&self) -> bool {
        self.me_api.is_some()
    }

    /// A correctly instantiated co-simulation instance named `name`.
    pub fn instantiate(&self, name: &str) -> Result<Instance<'_>, String> {
        self.instantiate_as(name, fmi2CoSimulation)
    }

    /// A correctly instantiated Model Exchange instance named `name`.
    pub fn instantiate_me(&self, name: &str) -> Result<Instance<'_>, String> {
        self.instantiate_as(name, fmi2ModelExchange)
    }

    fn instantiate_as(&self, name: &str, fmu_type: fmi2Type) -> Result<Instance<'_>, String> {
        self.try_instantiate(&InstantiateArgs { fmu_type, ..self.instantiate_args(name) }).map_err(|messages| {
            let texts: Vec<_> = messages.into_iter().map(|m| m.text).collect();
            format!("{}: fmi2Instantiate returned NULL: {texts:?}", self.file_name())
        })
    }

    /// Calls a function with `c = NULL` (no instance): the FMU can only return a status.
    pub fn call_without_instance(&self, f: crate::standard::Function) -> Status {
        let nobody = NullInstance { api: &self.api };
        nobody.call(f)
    }

    /// `fmi2FreeInstance(NULL)`.
    pub fn free_null_instance(&self) {
        // SAFETY: FMI 2.0 allows any function to be called with NULL; a correct FMU does nothing.
        unsafe { (self.api.free_instance)(ptr::null_mut()) }
    }
}

/// One FMU instance; freed (`fmi2FreeInstance`) when dropped.
#[derive(Debug)]
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    c: fmi2Component,
    pub name: String,
    recorder: Box<Recorder>,
    freed: bool,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        self.free_now();
    }
}

impl<'a> Instance<'a> {
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    pub fn md(&self) -> &'a ModelDescription {
        &self.fmu.md
    }

    /// `fmi2FreeInstance`; afterwards the instance is gone and must not be used.
    pub fn free(mut self) {
        self.free_now();
    }

    free_methods!();

    pub fn set_debug_logging(&self, on: bool, n: usize, categories: Option<&[Option<&CStr>]>) -> Status {
        let owned = categories.map(strings);
        call!(self, set_debug_logging(fmi2Boolean::from(on), n, array(owned.as_deref(), n)))
    }

    pub fn setup_experiment(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        call!(
            self,
            setup_experiment(
                fmi2Boolean::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(0.0)
            )
        )
    }

    pub fn enter_initialization_mode(&self) -> Status {
        call!(self, enter_initialization_mode())
    }

    pub fn exit_initialization_mode(&self) -> Status {
        call!(self, exit_initialization_mode())
    }

    pub fn terminate(&self) -> Status {
        call!(self, terminate())
    }

    pub fn reset(&self) -> Status {
        call!(self, reset())
    }

    pub fn cancel_step(&self) -> Status {
        call!(self, cancel_step())
    }

    pub fn get_real(&self, vr: Option<&[u32]>, n: usize, out: Option<&mut [f64]>) -> Status {
        call!(self, get_real(array(vr, n), n, array_mut(out, n)))
    }

    pub fn get_integer(&self, vr: Option<&[u32]>, n: usize, out: Option<&mut [i32]>) -> Status {
        call!(self, get_integer(array(vr, n), n, array_mut(out, n)))
    }

    pub fn get_boolean(&self, vr: Option<&[u32]>, n: usize, out: Option<&mut [c_int]>) -> Status {
        call!(self, get_boolean(array(vr, n), n, array_mut(out, n)))
    }

    /// `fmi2GetString`; the returned pointers are not read (no FMU here declares a String).
    pub fn get_string(&self, vr: Option<&[u32]>, n: usize, out: Option<&mut [usize]>) -> Status {
        call!(self, get_string(array(vr, n), n, array_mut(out, n).cast::<fmi2String>()))
    }

    pub fn set_real(&self, vr: Option<&[u32]>, n: usize, values: Option<&[f64]>) -> Status {
        call!(self, set_real(array(vr, n), n, array(values, n)))
    }

    pub fn set_integer(&self, vr: Option<&[u32]>, n: usize, values: Option<&[i32]>) -> Status {
        call!(self, set_integer(array(vr, n), n, array(values, n)))
    }

    pub fn set_boolean(&self, vr: Option<&[u32]>, n: usize, values: Option<&[c_int]>) -> Status {
        call!(self, set_boolean(array(vr, n), n, array(values, n)))
    }

    pub fn set_string(&self, vr: Option<&[u32]>, n: usize, values: Option<&[Option<&CStr>]>) -> Status {
        let owned = values.map(strings);
        call!(self, set_string(array(vr, n), n, array(owned.as_deref(), n)))
    }

    fmu_state_methods!(de_serialize_fmu_state);

    #[allow(clippy::too_many_arguments)]
    pub fn get_directional_derivative(
        &self,
        unknown: Option<&[u32]>,
        n_unknown: usize,
        known: Option<&[u32]>,
        n_known: usize,
        dv_known: Option<&[f64]>,
        dv_unknown: Option<&mut [f64]>,
    ) -> Status {
        call!(
            self,
            get_directional_derivative(
                array(unknown, n_unknown),
                n_unknown,
                array(known, n_known),
                n_known,
                array(dv_known, n_known),
                array_mut(dv_unknown, n_unknown)
            )
        )
    }

    pub fn set_real_input_derivatives(
        &self,
        vr: Option<&[u32]>,
        n: usize,
        order: Option<&[i32]>,
        values: Option<&[f64]>,
    ) -> Status {
        call!(self, set_real_input_derivatives(array(vr, n), n, array(order, n), array(values, n)))
    }

    pub fn get_real_output_derivatives(
        &self,
        vr: Option<&[u32]>,
        n: usize,
        order: Option<&[i32]>,
        out: Option<&mut [f64]>,
    ) -> Status {
        call!(self, get_real_output_derivatives(array(vr, n), n, array(order, n), array_mut(out, n)))
    }

    pub fn do_step(&self, t: f64, h: f64, no_set_prior: bool) -> Status {
        call!(self, do_step(t, h, fmi2Boolean::from(no_set_prior)))
    }

    pub fn get_status(&self, kind: fmi2StatusKind, out: Option<&mut fmi2Status>) -> Status {
        call!(self, get_status(kind, pointers::out(out)))
    }

    pub fn get_real_status(&self, kind: fmi2StatusKind, out: Option<&mut f64>) -> Status {
        call!(self, get_real_status(kind, pointers::out(out)))
    }

    pub fn get_integer_status(&self, kind: fmi2StatusKind, out: Option<&mut i32>) -> Status {
        call!(self, get_integer_status(kind, pointers::out(out)))
    }

    pub fn get_boolean_status(&self, kind: fmi2StatusKind, out: Option<&mut c_int>) -> Status {
        call!(self, get_boolean_status(kind, pointers::out(out)))
    }

    /// `fmi2GetStringStatus`; the returned pointer is not read.
    pub fn get_string_status(&self, kind: fmi2StatusKind, out: Option<&mut usize>) -> Status {
        call!(self, get_string_status(kind, pointers::out(out).cast::<fmi2String>()))
    }
}

macro_rules! me_call {
    ($self:ident, $f:ident ( $($arg:expr),* )) => {{
        let me = $self.fmu.me_api.as_ref().expect("host bug: a Model Exchange call on an FMU without the functions");
        // SAFETY: as for `call!`.
        Status::from_c(unsafe { (me.$f)($self.c, $($arg),*) })
    }};
}

/// The Model Exchange functions (only for an FMU whose binary exports them, see
/// [`Fmu::has_me_functions`]; on a co-simulation instance they must be refused).
impl Instance<'_> {
    pub fn enter_event_mode(&self) -> Status {
        me_call!(self, enter_event_mode())
    }

    pub fn new_discrete_states(&self, info: Option<&mut fmi2EventInfo>) -> Status {
        me_call!(self, new_discrete_states(out(info)))
    }

    pub fn enter_continuous_time_mode(&self) -> Status {
        me_call!(self, enter_continuous_time_mode())
    }

    pub fn completed_integrator_step(
        &self,
        no_set_prior: bool,
        enter_event_mode: Option<&mut fmi2Boolean>,
        terminate_simulation: Option<&mut fmi2Boolean>,
    ) -> Status {
        me_call!(
            self,
            completed_integrator_step(
                fmi2Boolean::from(no_set_prior),
                out(enter_event_mode),
                out(terminate_simulation)
            )
        )
    }

    pub fn set_time(&self, t: f64) -> Status {
        me_call!(self, set_time(t))
    }

    pub fn set_continuous_states(&self, x: Option<&[f64]>, n: usize) -> Status {
        me_call!(self, set_continuous_states(array(x, n), n))
    }

    pub fn get_derivatives(&self, out: Option<&mut [f64]>, n: usize) -> Status {
        me_call!(self, get_derivatives(array_mut(out, n), n))
    }

    pub fn get_event_indicators(&self, out: Option<&mut [f64]>, n: usize) -> Status {
        me_call!(self, get_event_indicators(array_mut(out, n), n))
    }

    pub fn get_continuous_states(&self, out: Option<&mut [f64]>, n: usize) -> Status {
        me_call!(self, get_continuous_states(array_mut(out, n), n))
    }

    pub fn get_nominals_of_continuous_states(&self, out: Option<&mut [f64]>, n: usize) -> Status {
        me_call!(self, get_nominals_of_continuous_states(array_mut(out, n), n))
    }
}

/// Calls with `fmi2Component` NULL.
struct NullInstance<'a> {
    api: &'a Api,
}

impl NullInstance<'_> {
    fn call(&self, f: crate::standard::Function) -> Status {
        use crate::standard::Function::*;
        let c = ptr::null_mut();
        let (x, mut y, mut i, mut b, mut s, mut p): (f64, f64, c_int, c_int, fmi2String, fmi2FMUstate) =
            (0.0, 0.0, 0, 0, ptr::null(), ptr::null_mut());
        let (vr, mut size) = (0u32, 0usize);
        let mut byte: fmi2Byte = 0;
        let api = self.api;
        // SAFETY: `c` is NULL, which FMI 2.0 functions must reject; every other pointer is valid
        // for one element, matching the counts passed.
        let status = unsafe {
            match f {
                SetDebugLogging => (api.set_debug_logging)(c, 0, 0, ptr::null()),
                SetupExperiment => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                EnterInitializationMode => (api.enter_initialization_mode)(c),
                ExitInitializationMode => (api.exit_initialization_mode)(c),
                Terminate => (api.terminate)(c),
                Reset => (api.reset)(c),
                GetReal => (api.get_real)(c, &vr, 1, &mut y),
                GetInteger => (api.get_integer)(c, &vr, 1, &mut i),
                GetBoolean => (api.get_boolean)(c, &vr, 1, &mut b),
                GetString => (api.get_string)(c, &vr, 1, &mut s),
                SetReal => (api.set_real)(c, &vr, 1, &x),
                SetInteger => (api.set_integer)(c, &vr, 1, &i),
                SetBoolean => (api.set_boolean)(c, &vr, 1, &b),
                SetString => (api.set_string)(c, &vr, 1, &c"".as_ptr()),
                GetFmuState => (api.get_fmu_state)(c, &mut p),
                SetFmuState => (api.set_fmu_state)(c, p),
                FreeFmuState => (api.free_fmu_state)(c, &mut p),
                SerializedFmuStateSize => (api.serialized_fmu_state_size)(c, p, &mut size),
                SerializeFmuState => (api.serialize_fmu_state)(c, p, &mut byte, 1),
                DeSerializeFmuState => (api.de_serialize_fmu_state)(c, &byte, 1, &mut p),
                GetDirectionalDerivative => (api.get_directional_derivative)(c, &vr, 1, &vr, 1, &x, &mut y),
                SetRealInputDerivatives => (api.set_real_input_derivatives)(c, &vr, 1, &i, &x),
                GetRealOutputDerivatives => (api.get_real_output_derivatives)(c, &vr, 1, &i, &mut y),
                DoStep => (api.do_step)(c, 0.0, 0.001, 0),
                CancelStep => (api.cancel_step)(c),
                GetStatus => (api.get_status)(c, fmi2DoStepStatus, &mut i),
                GetRealStatus => (api.get_real_status)(c, fmi2LastSuccessfulTime, &mut y),
                GetIntegerStatus => (api.get_integer_status)(c, fmi2DoStepStatus, &mut i),
                GetBooleanStatus => (api.get_boolean_status)(c, fmi2Terminated, &mut b),
                GetStringStatus => (api.get_string_status)(c, fmi2PendingStatus, &mut s),
            }
        };
        Status::from_c(status)
    }
}
