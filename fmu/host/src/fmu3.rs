//! Loading an FMI 3.0 `.fmu` (unzip, read the model description, `dlopen`
//! `binaries/x86_64-linux/<id>.so`) and calling its functions on an instance, with every
//! logged message recorded (the same [`Recorder`] and [`Message`] as for FMI 2.0).
//!
//! As in [`crate::fmu`], the archive and the binary are loaded by [`crate::loader`], and every
//! call goes through a method whose arguments are slices or `None` for NULL, and a slice always
//! holds at least as many elements as the count passed with it ([`crate::pointers`]).

use std::ffi::{CStr, CString, c_void};
use std::path::{Path, PathBuf};
use std::ptr;

use crate::ffi3::*;
use crate::loader::{self, Layout, c_text, call, fmu_state_methods, free_methods};
use crate::md3::{self, ModelDescription3, VarType};
use crate::pointers::{array, array_mut, c_string, out, strings};
use crate::recorder::{Message, Recorder, Status};
use crate::standard3::Interface;

/// A loaded FMI 3.0 FMU: its model description and its binary's functions.
#[derive(Debug)]
pub struct Fmu3 {
    pub path: PathBuf,
    pub md: ModelDescription3,
    api: Api3,
    dir: PathBuf,
    resource_path: CString,
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        self.remove_files();
    }
}

/// The environment of one instance: its name (FMI 3.0's logger is not told it) and the
/// messages.
#[derive(Debug, Default)]
pub struct Env {
    pub name: String,
    pub recorder: Recorder,
}

/// `fmi3LogMessageCallback`: not variadic in FMI 3.0, so the message is read directly.
unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the `Env` the instance was created with; it outlives the instance.
    let env = unsafe { &*env.cast::<Env>() };
    env.recorder.push(Message {
        instance_name: env.name.clone(),
        status: Status::from_c(status),
        category: c_text(category),
        text: c_text(message),
        percent_s: true,
    });
}

/// The arguments of one `fmi3Instantiate…` (`None` = NULL).
#[derive(Debug, Clone)]
pub struct InstantiateArgs3 {
    pub interface: Interface,
    pub name: Option<CString>,
    pub token: Option<CString>,
    pub resource_path: Option<CString>,
    pub visible: bool,
    pub logging_on: bool,
    /// Only for Co-Simulation: `eventModeUsed` (follows the interface unless overridden).
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    /// Whether `logMessage` is passed (else NULL).
    pub logger: bool,
}

impl Fmu3 {
    /// Unzips `path`, reads `modelDescription.xml` (FMI 3.0) and loads
    /// `binaries/x86_64-linux/<modelIdentifier>.so`, never to be unloaded.
    pub fn load(path: &Path) -> Result<Self, String> {
        let layout = Layout { platform: "x86_64-linux", dir_prefix: "fmi3-host" };
        let identify = |md: &ModelDescription3| {
            if !md.fmi_version.starts_with("3.") {
                return Err(format!("fmiVersion is {}, not 3.x", md.fmi_version));
            }
            md.model_identifier().map(str::to_owned).ok_or_else(|| "no modelIdentifier".to_owned())
        };
        // SAFETY: an FMI 3.0 binary exports its functions with the standard's signatures.
        let resolve = |_: &ModelDescription3, library| unsafe { Api3::resolve(library) };
        let loaded = loader::load(path, layout, md3::parse, identify, resolve)?;
        let resource_path = CString::new(format!("{}/", loaded.resources.display()))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { path: path.to_path_buf(), md: loaded.md, api: loaded.api, dir: loaded.dir, resource_path })
    }

    pub fn remove_files(&self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    /// The archive's name, with its folder when that is `scheduled` (the FMUs that add
    /// Scheduled Execution have the same names as the plain ones).
    pub fn file_name(&self) -> String {
        let name = self.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        match self.path.parent().and_then(|p| p.file_name()).map(|p| p.to_string_lossy().into_owned()) {
            Some(folder) if folder == "scheduled" => format!("{folder}/{name}"),
            _ => name,
        }
    }

    pub fn version(&self) -> String {
        // SAFETY: no arguments; returns a static string.
        c_text(unsafe { (self.api.get_version)() })
    }

    /// The interfaces the model description declares.
    pub fn interfaces(&self) -> Vec<Interface> {
        Interface::ALL.into_iter().filter(|i| i.declared(&self.md)).collect()
    }

    /// The arguments of a correct instantiation for `interface`.
    pub fn instantiate_args(&self, interface: Interface, name: &str) -> InstantiateArgs3 {
        InstantiateArgs3 {
            interface,
            name: Some(CString::new(name).unwrap_or_default()),
            token: Some(CString::new(self.md.instantiation_token.as_str()).unwrap_or_default()),
            resource_path: Some(self.resource_path.clone()),
            visible: false,
            logging_on: false,
            event_mode_used: interface == Interface::CsEvent,
            early_return_allowed: false,
            logger: true,
        }
    }

    /// Calls the interface's `fmi3Instantiate…`. On NULL, the messages logged are returned.
    pub fn try_instantiate(&self, args: &InstantiateArgs3) -> Result<Instance3<'_>, Vec<Message>> {
        let name = args.name.as_ref().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let env = Box::new(Env { name: name.clone(), recorder: Recorder::default() });
        let env_ptr = ptr::from_ref::<Env>(&env).cast_mut().cast::<c_void>();
        // The arguments all three functions begin with.
        let (name_ptr, token, resources) = (c_string(&args.name), c_string(&args.token), c_string(&args.resource_path));
        let (visible, logging_on) = (args.visible, args.logging_on);
        let logger: fmi3LogMessageCallback = if args.logger { Some(record) } else { None };
        // SAFETY: every string is NULL or NUL-terminated and valid for the call; the FMU copies
        // what it keeps. The environment it keeps is boxed and owned by the instance, which
        // frees the FMU instance first.
        let c = unsafe {
            match args.interface {
                Interface::ModelExchange => (self.api.instantiate_model_exchange)(
                    name_ptr, token, resources, visible, logging_on, env_ptr, logger,
                ),
                Interface::CsNoEvent | Interface::CsEvent => (self.api.instantiate_co_simulation)(
                    name_ptr,
                    token,
                    resources,
                    visible,
                    logging_on,
                    args.event_mode_used,
                    args.early_return_allowed,
                    ptr::null(),
                    0,
                    env_ptr,
                    logger,
                    None,
                ),
                Interface::ScheduledExecution => (self.api.instantiate_scheduled_execution)(
                    name_ptr, token, resources, visible, logging_on, env_ptr, logger, None, None, None,
                ),
            }
        };
        if c.is_null() {
            return Err(env.recorder.all());
        }
        Ok(Instance3 { fmu: self, c, name, env, interface: args.interface, freed: false })
    }

    /// A correctly instantiated instance of `interface`.
    pub fn instantiate(&self, interface: Interface, name: &str) -> Result<Instance3<'_>, String> {
        self.try_instantiate(&self.instantiate_args(interface, name)).map_err(|messages| {
            let texts: Vec<_> = messages.into_iter().map(|m| m.text).collect();
            format!("{}: instantiation ({interface}) returned NULL: {texts:?}", self.file_name())
        })
    }

    /// `fmi3FreeInstance(NULL)`.
    pub fn free_null_instance(&self) {
        // SAFETY: "If a null pointer is provided for argument instance, the function call is
        // ignored" (§2.3.1).
        unsafe { (self.api.free_instance)(ptr::null_mut()) }
    }
}

/// The outputs of `fmi3UpdateDiscreteStates`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DiscreteUpdate {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time_defined: bool,
    pub next_event_time: f64,
}

/// The outputs of `fmi3DoStep`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepResult {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// The four `fmi3Get…` array functions of Model Exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeArray {
    Derivatives,
    EventIndicators,
    States,
    Nominals,
}

/// The `fmi3Instance → fmi3Status` functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plain {
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    EnterConfigurationMode,
    ExitConfigurationMode,
    EvaluateDiscreteStates,
    EnterContinuousTimeMode,
    EnterStepMode,
}

/// One FMI 3.0 instance; freed (`fmi3FreeInstance`) when dropped.
#[derive(Debug)]
pub struct Instance3<'a> {
    pub fmu: &'a Fmu3,
    c: fmi3Instance,
    pub name: String,
    env: Box<Env>,
    pub interface: Interface,
    freed: bool,
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        self.free_now();
    }
}

/// Bytes per value of a typed function's `values[]` (String and Binary: a pointer).
const fn width(t: VarType) -> usize {
    match t {
        VarType::Int8 | VarType::UInt8 | VarType::Boolean | VarType::Clock => 1,
        VarType::Int16 | VarType::UInt16 => 2,
        VarType::Float32 | VarType::Int32 | VarType::UInt32 => 4,
        _ => 8,
    }
}

/// `v` in the C representation of `t` (little-endian), for a typed setter.
fn encode(t: VarType, v: f64, bytes: &mut Vec<u8>) {
    match t {
        VarType::Float32 => bytes.extend((v as f32).to_le_bytes()),
        VarType::Float64 => bytes.extend(v.to_le_bytes()),
        VarType::Int8 => bytes.extend((v as i8).to_le_bytes()),
        VarType::UInt8 => bytes.extend((v as u8).to_le_bytes()),
        VarType::Int16 => bytes.extend((v as i16).to_le_bytes()),
        VarType::UInt16 => bytes.extend((v as u16).to_le_bytes()),
        VarType::Int32 => bytes.extend((v as i32).to_le_bytes()),
        VarType::UInt32 => bytes.extend((v as u32).to_le_bytes()),
        VarType::Int64 | VarType::Enumeration => bytes.extend((v as i64).to_le_bytes()),
        VarType::UInt64 => bytes.extend((v as u64).to_le_bytes()),
        VarType::Boolean | VarType::Clock => bytes.push(u8::from(v != 0.0)),
        // A pointer to an empty string / empty binary (never read past its NUL).
        VarType::String | VarType::Binary => bytes.extend((c"".as_ptr() as usize).to_le_bytes()),
    }
}

fn decode(t: VarType, b: &[u8]) -> f64 {
    let a = |n: usize| -> [u8; 8] {
        let mut x = [0u8; 8];
        x[..n].copy_from_slice(&b[..n]);
        x
    };
    match t {
        VarType::Float32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        VarType::Float64 => f64::from_le_bytes(a(8)),
        VarType::Int8 => f64::from(b[0] as i8),
        VarType::UInt8 => f64::from(b[0]),
        VarType::Int16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        VarType::UInt16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        VarType::Int32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        VarType::UInt32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        VarType::Int64 | VarType::Enumeration => i64::from_le_bytes(a(8)) as f64,
        VarType::UInt64 => u64::from_le_bytes(a(8)) as f64,
        // A bool the FMU wrote: its byte as is, so a value that is neither 0 nor 1 shows.
        VarType::Boolean | VarType::Clock => f64::from(b[0]),
        VarType::String | VarType::Binary => f64::from(u8::from(usize::from_le_bytes(a(8)) != 0)),
    }
}

/// `match $t` calling the `fmi3Get<t>` (`get`) or `fmi3Set<t>` (`set`) of each type whose
/// function takes `(vr, nvr, values, nValues)` with `$args`, and `$other` for Binary and Clock:
/// the table of those functions, written once for both directions.
macro_rules! typed_call {
    ($self:ident, $t:expr, $dir:ident $args:tt, { $($other:tt)* }) => {
        typed_call!(@$dir $self, $t, $args, { $($other)* },
            VarType::Float32 => get_float32 set_float32,
            VarType::Float64 => get_float64 set_float64,
            VarType::Int8 => get_int8 set_int8,
            VarType::UInt8 => get_uint8 set_uint8,
            VarType::Int16 => get_int16 set_int16,
            VarType::UInt16 => get_uint16 set_uint16,
            VarType::Int32 => get_int32 set_int32,
            VarType::UInt32 => get_uint32 set_uint32,
            VarType::Int64 | VarType::Enumeration => get_int64 set_int64,
            VarType::UInt64 => get_uint64 set_uint64,
            VarType::Boolean => get_boolean set_boolean,
            VarType::String => get_string set_string,
        )
    };
    (@get $self:ident, $t:expr, $args:tt, { $($other:tt)* }, $($v:pat => $get:ident $set:ident,)+) => {
        match $t { $($v => call!($self, $get $args),)+ $($other)* }
    };
    (@set $self:ident, $t:expr, $args:tt, { $($other:tt)* }, $($v:pat => $get:ident $set:ident,)+) => {
        match $t { $($v => call!($self, $set $args),)+ $($other)* }
    };
}

impl<'a> Instance3<'a> {
    pub fn recorder(&self) -> &Recorder {
        &self.env.recorder
    }

    pub fn md(&self) -> &'a ModelDescription3 {
        &self.fmu.md
    }

    free_methods!();

    pub fn set_debug_logging(&self, on: bool, n: usize, categories: Option<&[Option<&CStr>]>) -> Status {
        let owned = categories.map(strings);
        call!(self, set_debug_logging(on, n, array(owned.as_deref(), n)))
    }

    pub fn enter_initialization_mode(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        call!(
            self,
            enter_initialization_mode(
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0)
            )
        )
    }

    pub fn plain(&self, f: Plain) -> Status {
        match f {
            Plain::ExitInitializationMode => call!(self, exit_initialization_mode()),
            Plain::EnterEventMode => call!(self, enter_event_mode()),
            Plain::Terminate => call!(self, terminate()),
            Plain::Reset => call!(self, reset()),
            Plain::EnterConfigurationMode => call!(self, enter_configuration_mode()),
            Plain::ExitConfigurationMode => call!(self, exit_configuration_mode()),
            Plain::EvaluateDiscreteStates => call!(self, evaluate_discrete_states()),
            Plain::EnterContinuousTimeMode => call!(self, enter_continuous_time_mode()),
            Plain::EnterStepMode => call!(self, enter_step_mode()),
        }
    }

    /// `fmi3Get<t>(vr, n, values, n_values)`, the values converted to f64 (`values` NULL if
    /// `null_values`). Binary also passes a `valueSizes[]` of `n_values`.
    pub fn get(
        &self,
        t: VarType,
        vr: Option<&[u32]>,
        n: usize,
        n_values: usize,
        null_values: bool,
    ) -> (Status, Vec<f64>) {
        let w = width(t);
        let mut buf = vec![0u8; n_values.max(1) * 8];
        let p = if null_values { ptr::null_mut() } else { buf.as_mut_ptr() };
        let vrp = array(vr, n);
        let status = typed_call!(self, t, get(vrp, n, p.cast(), n_values), {
            VarType::Binary => {
                let mut sizes = vec![0usize; n_values.max(1)];
                let sp = if null_values { ptr::null_mut() } else { sizes.as_mut_ptr() };
                call!(self, get_binary(vrp, n, sp, p.cast(), n_values))
            }
            VarType::Clock => {
                let mut clocks = vec![false; n];
                let status = self.get_clock(vr, n, if null_values { None } else { Some(&mut clocks[..]) });
                return (status, clocks.into_iter().map(|c| f64::from(u8::from(c))).collect());
            }
        });
        let values = (0..n_values).map(|k| decode(t, &buf[k * w..])).collect();
        (status, values)
    }

    /// `fmi3Set<t>(vr, n, values, n_values)` from f64 values (`None`: NULL).
    pub fn set(&self, t: VarType, vr: Option<&[u32]>, n: usize, values: Option<&[f64]>, n_values: usize) -> Status {
        let mut bytes = Vec::new();
        if let Some(v) = values {
            assert!(v.len() >= n_values, "host bug: {} values passed with nValues = {n_values}", v.len());
            for &x in v {
                encode(t, x, &mut bytes);
            }
        }
        bytes.resize(bytes.len().max(8), 0);
        let p = if values.is_some() { bytes.as_ptr() } else { ptr::null() };
        let vrp = array(vr, n);
        typed_call!(self, t, set(vrp, n, p.cast(), n_values), {
            VarType::Binary => {
                let sizes = vec![0usize; n_values.max(1)];
                let sp = if values.is_some() { sizes.as_ptr() } else { ptr::null() };
                call!(self, set_binary(vrp, n, sp, p.cast(), n_values))
            }
            VarType::Clock => {
                let v: Option<Vec<bool>> = values.map(|v| v.iter().map(|&x| x != 0.0).collect());
                self.set_clock(vr, n, v.as_deref())
            }
        })
    }

    pub fn get_clock(&self, vr: Option<&[u32]>, n: usize, values: Option<&mut [bool]>) -> Status {
        call!(self, get_clock(array(vr, n), n, array_mut(values, n)))
    }

    pub fn set_clock(&self, vr: Option<&[u32]>, n: usize, values: Option<&[bool]>) -> Status {
        call!(self, set_clock(array(vr, n), n, array(values, n)))
    }

    pub fn get_number_of_variable_dependencies(&self, vr: u32, n: Option<&mut usize>) -> Status {
        call!(self, get_number_of_variable_dependencies(vr, out(n)))
    }

    /// `fmi3GetVariableDependencies` with buffers of `n` elements.
    pub fn get_variable_dependencies(&self, vr: u32, n: usize) -> Status {
        let (mut a, mut b, mut c, mut d) = (vec![0usize; n], vec![0u32; n], vec![0usize; n], vec![0i32; n]);
        call!(self, get_variable_dependencies(vr, a.as_mut_ptr(), b.as_mut_ptr(), c.as_mut_ptr(), d.as_mut_ptr(), n))
    }

    fmu_state_methods!(deserialize_fmu_state);

    /// `fmi3GetDirectionalDerivative` (or, `adjoint`, `fmi3GetAdjointDerivative`).
    #[allow(clippy::too_many_arguments)]
    pub fn derivative(
        &self,
        adjoint: bool,
        unknowns: Option<&[u32]>,
        n_unknowns: usize,
        knowns: Option<&[u32]>,
        n_knowns: usize,
        seed: Option<&[f64]>,
        n_seed: usize,
        sensitivity: Option<&mut [f64]>,
        n_sensitivity: usize,
    ) -> Status {
        let (u, k, s, o) = (
            array(unknowns, n_unknowns),
            array(knowns, n_knowns),
            array(seed, n_seed),
            array_mut(sensitivity, n_sensitivity),
        );
        if adjoint {
            call!(self, get_adjoint_derivative(u, n_unknowns, k, n_knowns, s, n_seed, o, n_sensitivity))
        } else {
            call!(self, get_directional_derivative(u, n_unknowns, k, n_knowns, s, n_seed, o, n_sensitivity))
        }
    }

    pub fn get_interval_decimal(
        &self,
        vr: Option<&[u32]>,
        n: usize,
        intervals: Option<&mut [f64]>,
        qualifiers: Option<&mut [i32]>,
    ) -> Status {
        call!(self, get_interval_decimal(array(vr, n), n, array_mut(intervals, n), array_mut(qualifiers, n)))
    }

    pub fn get_interval_fraction(&self, vr: Option<&[u32]>, n: usize, null: bool) -> Status {
        let (mut c, mut r, mut q) = (vec![0u64; n], vec![0u64; n], vec![0i32; n]);
        let p = |v: &mut Vec<u64>| if null { ptr::null_mut() } else { v.as_mut_ptr() };
        let qp = if null { ptr::null_mut() } else { q.as_mut_ptr() };
        call!(self, get_interval_fraction(array(vr, n), n, p(&mut c), p(&mut r), qp))
    }

    pub fn get_shift_decimal(&self, vr: Option<&[u32]>, n: usize, shifts: Option<&mut [f64]>) -> Status {
        call!(self, get_shift_decimal(array(vr, n), n, array_mut(shifts, n)))
    }

    pub fn get_shift_fraction(&self, vr: Option<&[u32]>, n: usize, null: bool) -> Status {
        let (mut c, mut r) = (vec![0u64; n], vec![0u64; n]);
        let p = |v: &mut Vec<u64>| if null { ptr::null_mut() } else { v.as_mut_ptr() };
        call!(self, get_shift_fraction(array(vr, n), n, p(&mut c), p(&mut r)))
    }

    /// `fmi3SetIntervalDecimal` (or, `shift`, `fmi3SetShiftDecimal`).
    pub fn set_decimal(&self, shift: bool, vr: Option<&[u32]>, n: usize, values: Option<&[f64]>) -> Status {
        if shift {
            call!(self, set_shift_decimal(array(vr, n), n, array(values, n)))
        } else {
            call!(self, set_interval_decimal(array(vr, n), n, array(values, n)))
        }
    }

    /// `fmi3SetIntervalFraction` (or, `shift`, `fmi3SetShiftFraction`).
    pub fn set_fraction(
        &self,
        shift: bool,
        vr: Option<&[u32]>,
        n: usize,
        counters: Option<&[u64]>,
        resolutions: Option<&[u64]>,
    ) -> Status {
        let (c, r) = (array(counters, n), array(resolutions, n));
        if shift {
            call!(self, set_shift_fraction(array(vr, n), n, c, r))
        } else {
            call!(self, set_interval_fraction(array(vr, n), n, c, r))
        }
    }

    /// `fmi3UpdateDiscreteStates` (all six outputs NULL for `None`).
    pub fn update_discrete_states(&self, result: Option<&mut DiscreteUpdate>) -> Status {
        match result {
            None => call!(
                self,
                update_discrete_states(
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut()
                )
            ),
            Some(r) => call!(
                self,
                update_discrete_states(
                    &raw mut r.discrete_states_need_update,
                    &raw mut r.terminate_simulation,
                    &raw mut r.nominals_changed,
                    &raw mut r.values_changed,
                    &raw mut r.next_event_time_defined,
                    &raw mut r.next_event_time
                )
            ),
        }
    }

    pub fn completed_integrator_step(&self, no_set_prior: bool, flags: Option<&mut [bool; 2]>) -> Status {
        match flags {
            None => call!(self, completed_integrator_step(no_set_prior, ptr::null_mut(), ptr::null_mut())),
            Some([a, b]) => call!(self, completed_integrator_step(no_set_prior, ptr::from_mut(a), ptr::from_mut(b))),
        }
    }

    pub fn set_time(&self, t: f64) -> Status {
        call!(self, set_time(t))
    }

    pub fn set_continuous_states(&self, x: Option<&[f64]>, n: usize) -> Status {
        call!(self, set_continuous_states(array(x, n), n))
    }

    pub fn me_array(&self, which: MeArray, values: Option<&mut [f64]>, n: usize) -> Status {
        let p = array_mut(values, n);
        match which {
            MeArray::Derivatives => call!(self, get_continuous_state_derivatives(p, n)),
            MeArray::EventIndicators => call!(self, get_event_indicators(p, n)),
            MeArray::States => call!(self, get_continuous_states(p, n)),
            MeArray::Nominals => call!(self, get_nominals_of_continuous_states(p, n)),
        }
    }

    /// `fmi3GetNumberOfContinuousStates` (or, `indicators`, `…EventIndicators`).
    pub fn get_count(&self, indicators: bool, n: Option<&mut usize>) -> Status {
        if indicators {
            call!(self, get_number_of_event_indicators(out(n)))
        } else {
            call!(self, get_number_of_continuous_states(out(n)))
        }
    }

    pub fn get_output_derivatives(
        &self,
        vr: Option<&[u32]>,
        n: usize,
        orders: Option<&[i32]>,
        values: Option<&mut [f64]>,
        n_values: usize,
    ) -> Status {
        call!(self, get_output_derivatives(array(vr, n), n, array(orders, n), array_mut(values, n_values), n_values))
    }

    pub fn do_step(&self, t: f64, h: f64, no_set_prior: bool, result: Option<&mut StepResult>) -> Status {
        match result {
            None => call!(
                self,
                do_step(t, h, no_set_prior, ptr::null_mut(), ptr::null_mut(), ptr::null_mut(), ptr::null_mut())
            ),
            Some(r) => call!(
                self,
                do_step(
                    t,
                    h,
                    no_set_prior,
                    &raw mut r.event_handling_needed,
                    &raw mut r.terminate_simulation,
                    &raw mut r.early_return,
                    &raw mut r.last_successful_time
                )
            ),
        }
    }

    pub fn activate_model_partition(&self, clock: u32, t: f64) -> Status {
        call!(self, activate_model_partition(clock, t))
    }
}
