//! Calls the exported `extern "C"` functions in-process, as an importer would, on the layer's toy
//! slave (`ffi::testing::Toy`: y = k * g * u at each step; u = 13 panics, u < 0 is a model error
//! whose message contains `%`).

use std::ffi::{CStr, CString};
use std::ptr;

use fmi_export::Model;
use fmi_export::ffi::testing::{Log, Toy, callbacks};
use fmi_export::ffi::*;

fmi_export::export_fmu!(Toy);

fn guid() -> CString {
    CString::new(fmi_export::guid::<Toy>()).unwrap()
}

fn instantiate(name: &CStr, recorder: &Log) -> fmi2Component {
    let functions = callbacks(recorder.into());
    // SAFETY: valid strings and callbacks; `functions` is copied by the FMU.
    unsafe { fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), &functions, 0, 0) }
}

/// A test instance, freed on drop.
struct Fmu(fmi2Component);

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: from fmi2Instantiate, freed once.
        unsafe { fmi2FreeInstance(self.0) }
    }
}

impl Fmu {
    fn new(recorder: &Log) -> Self {
        let c = instantiate(c"toy", recorder);
        assert!(!c.is_null(), "{:?}", recorder.texts());
        Fmu(c)
    }

    fn initialized(recorder: &Log) -> Self {
        let fmu = Self::new(recorder);
        // SAFETY: live instance.
        unsafe {
            assert_eq!(fmi2SetupExperiment(fmu.0, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(fmu.0), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(fmu.0), fmi2OK);
        }
        fmu
    }

    fn set_real(&self, vr: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len());
        // SAFETY: arrays of nvr elements.
        unsafe { fmi2SetReal(self.0, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    fn get_real(&self, vr: u32) -> f64 {
        let mut value = f64::NAN;
        // SAFETY: arrays of one element.
        assert_eq!(unsafe { fmi2GetReal(self.0, &vr, 1, &mut value) }, fmi2OK);
        value
    }

    fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2DoStep(self.0, t, h, 1) }
    }
}

#[test]
fn version_and_platform() {
    // SAFETY: no arguments; static strings.
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()), c"2.0");
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()), c"default");
    }
}

#[test]
fn wrong_guid_returns_null_and_says_why() {
    let recorder = Log::default();
    let functions = callbacks((&recorder).into());
    // SAFETY: valid arguments.
    let c =
        unsafe { fmi2Instantiate(c"toy".as_ptr(), fmi2CoSimulation, c"{0}".as_ptr(), ptr::null(), &functions, 0, 0) };
    assert!(c.is_null());
    let m = recorder.last_message();
    assert!(m.text.starts_with("fmi2Instantiate: Wrong GUID {0}. Expected {"), "{}", m.text);
    assert_eq!((m.status, m.category.as_str(), m.name.as_str()), (fmi2Error, "logStatusError", "toy"));
}

#[test]
fn instantiate_rejects_model_exchange_and_nulls() {
    let recorder = Log::default();
    let functions = callbacks((&recorder).into());
    let no_logger = fmi2CallbackFunctions { logger: None, ..functions };
    // SAFETY: valid or NULL arguments, as the tests intend.
    unsafe {
        let me = fmi2Instantiate(c"toy".as_ptr(), fmi2ModelExchange, guid().as_ptr(), ptr::null(), &functions, 0, 0);
        assert!(me.is_null());
        assert!(recorder.last_message().text.contains("co-simulation only"));
        assert!(
            fmi2Instantiate(c"toy".as_ptr(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), ptr::null(), 0, 0)
                .is_null()
        );
        assert!(
            fmi2Instantiate(c"toy".as_ptr(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), &no_logger, 0, 0)
                .is_null()
        );
        assert!(
            fmi2Instantiate(ptr::null(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), &functions, 0, 0).is_null()
        );
        assert!(recorder.last_message().text.contains("instanceName is NULL"));
        assert!(
            fmi2Instantiate(c"toy".as_ptr(), fmi2CoSimulation, ptr::null(), ptr::null(), &functions, 0, 0).is_null()
        );
        assert!(recorder.last_message().text.contains("fmuGUID is NULL"));
    }
}

#[test]
fn null_component_is_an_error_everywhere() {
    let c = ptr::null_mut();
    let mut x = 0.0;
    let mut b: fmi2Boolean = 0;
    // SAFETY: NULL component is exactly what is tested.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), fmi2Error);
        assert_eq!(fmi2GetReal(c, &0, 1, &mut x), fmi2Error);
        assert_eq!(fmi2GetBooleanStatus(c, fmi2Terminated, &mut b), fmi2Error);
        assert_eq!(fmi2GetFMUstate(c, ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn do_step_before_initialization_is_an_illegal_call() {
    let recorder = Log::default();
    let fmu = Fmu::new(&recorder);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error);
    let m = recorder.last_message();
    assert_eq!(m.text, "fmi2DoStep: Illegal call sequence (state Instantiated).");
    assert_eq!((m.status, m.category.as_str()), (fmi2Error, "logStatusError"));
}

#[test]
fn a_full_run_produces_outputs() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    assert_eq!(fmu.set_real(&[Toy::U], &[1.5]), fmi2OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(fmu.do_step(t, 0.1), fmi2OK, "{:?}", recorder.texts());
        t += 0.1;
    }
    assert_eq!(fmu.get_real(Toy::Y), 3.0);
    let (mut n, mut last_time, mut terminated) = (0, 0.0, 1);
    // SAFETY: live instance, one-element arrays.
    unsafe {
        assert_eq!(fmi2GetInteger(fmu.0, &Toy::N, 1, &mut n), fmi2OK);
        assert_eq!(fmi2GetRealStatus(fmu.0, fmi2LastSuccessfulTime, &mut last_time), fmi2OK);
        assert_eq!(fmi2GetBooleanStatus(fmu.0, fmi2Terminated, &mut terminated), fmi2OK);
        assert_eq!(fmi2GetBooleanStatus(fmu.0, 42, &mut terminated), fmi2Error);
        assert_eq!(fmi2Terminate(fmu.0), fmi2OK);
    }
    assert_eq!((n, terminated), (10, 0));
    assert!((last_time - 1.0).abs() < 1e-12);
    let expected = ["fmi2GetBooleanStatus: 42 is not an fmi2StatusKind"];
    assert_eq!(recorder.texts(), expected, "with logging off only errors are logged");
}

#[test]
fn bad_value_references_and_types_are_rejected() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    let mut out = [0.0; 2];
    let mut flag: fmi2Boolean = 7;
    // SAFETY: live instance; arrays of nvr elements, or NULL with nvr = 0 / > 0 as tested.
    unsafe {
        assert_eq!(fmi2GetReal(fmu.0, [Toy::Y, 99].as_ptr(), 2, out.as_mut_ptr()), fmi2Error);
        assert!(recorder.last_message().text.contains("value reference 99 does not exist"));
        assert_eq!(fmi2GetReal(fmu.0, [Toy::Y, Toy::N].as_ptr(), 2, out.as_mut_ptr()), fmi2Error);
        assert!(recorder.last_message().text.contains("variable n (vr 4) is Integer, not Real"));
        assert_eq!(fmi2GetReal(fmu.0, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2GetReal(fmu.0, ptr::null(), 1, out.as_mut_ptr()), fmi2Error);
        assert!(recorder.last_message().text.contains("NULL"));
        assert_eq!(fmi2GetString(fmu.0, &Toy::U, 1, &mut ptr::null()), fmi2Error);
        assert_eq!(fmi2GetString(fmu.0, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2GetBoolean(fmu.0, &Toy::ON, 1, &mut flag), fmi2OK);
        assert_eq!(flag, fmi2True);
        assert_eq!(fmi2SetBoolean(fmu.0, &Toy::ON, 1, &-5), fmi2OK); // nonzero is true
        assert_eq!(fmi2SetInteger(fmu.0, &Toy::N, 1, &1), fmi2Error);
        assert!(recorder.last_message().text.ends_with("variable n (vr 4) cannot be set"));
    }
    assert_eq!(fmu.set_real(&[Toy::Y], &[1.0]), fmi2Error);
    assert!(recorder.last_message().text.ends_with("variable y (vr 1) cannot be set"));
    assert_eq!(fmu.set_real(&[Toy::K], &[1.0]), fmi2Error, "fixed parameter in step mode");
    assert!(
        recorder.last_message().text.contains("variable k (vr 2) is fixed and cannot be set in state StepComplete")
    );
}

#[test]
fn non_finite_reals_are_rejected_before_anything_is_written() {
    let recorder = Log::default();
    let fmu = Fmu::new(&recorder);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(fmu.set_real(&[Toy::K, Toy::U], &[5.0, bad]), fmi2Error);
        assert!(recorder.last_message().text.contains("variable u (vr 0): a Real value must be finite"));
    }
    // SAFETY: live instance.
    unsafe { assert_eq!(fmi2EnterInitializationMode(fmu.0), fmi2OK) };
    assert_eq!(fmu.get_real(Toy::K), 2.0, "k untouched");
}

#[test]
fn a_panicking_model_poisons_only_its_instance() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    let other = Fmu::initialized(&recorder);
    assert_eq!(fmu.set_real(&[Toy::U], &[13.0]), fmi2OK);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error);
    let m = recorder.last_message();
    assert_eq!((m.status, m.category.as_str()), (fmi2Error, "logStatusError"));
    assert_eq!(m.text, "fmi2DoStep: panic: unlucky input");
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error);
    assert_eq!(recorder.last_message().text, "fmi2DoStep: Illegal call sequence (state Error).");
    assert_eq!(fmu.get_real(Toy::U), 13.0, "getters still work for debugging");
    assert_eq!(other.set_real(&[Toy::U], &[1.0]), fmi2OK);
    assert_eq!(other.do_step(0.0, 0.1), fmi2OK);
    // SAFETY: live instance.
    unsafe { assert_eq!(fmi2Reset(fmu.0), fmi2OK) };
}

#[test]
fn model_errors_are_logged_verbatim_even_with_percent_signs() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    assert_eq!(fmu.set_real(&[Toy::U], &[-1.0]), fmi2OK);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error);
    assert_eq!(recorder.last_message().text, "fmi2DoStep: u = -1 < 0 is 100% invalid: %s %n %d");
    // SAFETY: live instance.
    unsafe { assert_eq!(fmi2Terminate(fmu.0), fmi2Error, "state Error allows only reset/free") };
}

#[test]
fn instances_are_independent() {
    let (ra, rb) = (Log::default(), Log::default());
    let (a, b) = (Fmu::initialized(&ra), Fmu::initialized(&rb));
    a.set_real(&[Toy::U], &[1.0]);
    b.set_real(&[Toy::U], &[4.0]);
    assert_eq!((a.do_step(0.0, 0.5), b.do_step(0.0, 0.25)), (fmi2OK, fmi2OK));
    assert_eq!((a.get_real(Toy::Y), b.get_real(Toy::Y)), (2.0, 8.0));
    assert_eq!(b.do_step(0.5, 0.25), fmi2Error, "b is at t = 0.25, not a's 0.5");
    assert!(rb.last_message().text.contains("currentCommunicationPoint 0.5 does not match"));
    assert!(ra.texts().is_empty(), "a's logger saw nothing of b");
}

#[test]
fn reset_returns_to_start_values() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    fmu.set_real(&[Toy::U], &[1.0]);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2OK);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Reset(fmu.0), fmi2OK);
        assert_eq!(fmi2SetupExperiment(fmu.0, 0, 0.0, 5.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(fmu.0), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(fmu.0), fmi2OK);
    }
    assert_eq!((fmu.get_real(Toy::U), fmu.get_real(Toy::Y)), (0.0, 0.0));
    assert_eq!(fmu.do_step(5.0, 0.1), fmi2OK, "new start time");
}

#[test]
fn communication_point_mismatch_and_bad_steps_are_errors() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    assert_eq!(fmu.do_step(0.2, 0.1), fmi2Error);
    assert!(recorder.last_message().text.contains("does not match the end of the previous step (0)"));
    assert_eq!(fmu.do_step(0.0, -0.1), fmi2Error);
    assert_eq!(fmu.do_step(0.0, f64::NAN), fmi2Error);
    assert_eq!(fmu.do_step(0.0, 2.0), fmi2Error);
    assert!(recorder.last_message().text.contains("would pass stopTime 1"));
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2OK, "argument errors leave the instance usable");
    assert_eq!(fmu.do_step(0.1 + 1e-13, 0.1), fmi2OK, "master drift is tolerated");
}

#[test]
fn environment_and_copied_instance_name_are_passed_back() {
    let recorder = Log::default();
    let mut name = CString::new("first-name").unwrap().into_bytes_with_nul();
    // SAFETY: `name` is NUL-terminated.
    let c = instantiate(unsafe { CStr::from_bytes_with_nul_unchecked(&name) }, &recorder);
    name.fill(b'x'); // the FMU must have copied the name
    *name.last_mut().unwrap() = 0;
    let fmu = Fmu(c);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2Error);
    assert_eq!(recorder.last_message().name, "first-name"); // and `record` found its Log via env
}

#[test]
fn debug_logging_controls_call_messages() {
    let recorder = Log::default();
    let fmu = Fmu::new(&recorder);
    let categories = [c"logCalls".as_ptr()];
    let unknown = [c"logEverythingPlease".as_ptr()];
    // SAFETY: live instance; arrays of the given lengths.
    unsafe {
        assert_eq!(fmi2SetDebugLogging(fmu.0, 1, 1, categories.as_ptr()), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(fmu.0), fmi2OK);
        let m = recorder.last_message();
        assert_eq!(
            (m.text.as_str(), m.category.as_str(), m.status),
            ("fmi2EnterInitializationMode()", "logCalls", fmi2OK)
        );
        assert_eq!(fmi2SetDebugLogging(fmu.0, 1, 1, unknown.as_ptr()), fmi2Error);
        assert!(recorder.last_message().text.contains("unknown log category \"logEverythingPlease\""));
        assert_eq!(fmi2SetDebugLogging(fmu.0, 1, 1, ptr::null()), fmi2Error);
        assert_eq!(fmi2SetDebugLogging(fmu.0, 0, 0, ptr::null()), fmi2OK);
        let before = recorder.texts().len();
        assert_eq!(fmi2ExitInitializationMode(fmu.0), fmi2OK);
        assert_eq!(recorder.texts().len(), before, "calls no longer logged");
    }
}

#[test]
fn unsupported_functions_explain_themselves() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    let mut status: fmi2Status = -1;
    // SAFETY: live instance; the pointers are never dereferenced by unsupported functions.
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(fmu.0, ptr::null(), 0, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(fmi2SetRealInputDerivatives(fmu.0, &Toy::U, 1, &1, &0.0), fmi2Error);
        assert!(recorder.last_message().text.contains("canInterpolateInputs=false"));
        assert_eq!(fmi2CancelStep(fmu.0), fmi2Error);
        assert_eq!(fmi2GetStatus(fmu.0, fmi2DoStepStatus, &mut status), fmi2Discard);
    }
    assert_eq!(status, -1, "nothing written on discard");
}

#[test]
fn fmu_state_through_the_c_functions() {
    let recorder = Log::default();
    let fmu = Fmu::initialized(&recorder);
    assert_eq!(fmu.set_real(&[Toy::U], &[1.5]), fmi2OK);
    assert_eq!(fmu.do_step(0.0, 0.1), fmi2OK);
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: live instances; every pointer is valid or deliberately NULL.
    unsafe {
        assert_eq!(fmi2GetFMUstate(fmu.0, ptr::null_mut()), fmi2Error);
        assert!(recorder.last_message().text.contains("FMUstate is NULL"));
        assert_eq!(fmi2GetFMUstate(fmu.0, &mut state), fmi2OK);
        assert!(!state.is_null());
        assert_eq!(fmi2SerializedFMUstateSize(fmu.0, state, ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2SerializedFMUstateSize(fmu.0, state, &mut size), fmi2OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(fmi2SerializeFMUstate(fmu.0, state, ptr::null_mut(), size), fmi2Error);
        assert_eq!(fmi2SerializeFMUstate(fmu.0, state, bytes.as_mut_ptr(), size), fmi2OK);
        assert_eq!(fmu.do_step(0.1, 0.1), fmi2OK);
        let after_two = fmu.get_real(Toy::Y);
        // The state goes into a second instance, fresh from initialization.
        let other = Fmu::initialized(&recorder);
        let mut copy: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(other.0, bytes.as_ptr(), size, ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2DeSerializeFMUstate(other.0, ptr::null(), size, &mut copy), fmi2Error);
        assert_eq!(fmi2DeSerializeFMUstate(other.0, bytes.as_ptr(), size - 1, &mut copy), fmi2Error);
        assert!(copy.is_null(), "nothing written on error");
        assert_eq!(fmi2DeSerializeFMUstate(other.0, bytes.as_ptr(), size, &mut copy), fmi2OK);
        assert_eq!(fmi2SetFMUstate(other.0, copy), fmi2OK);
        assert_eq!(other.do_step(0.1, 0.1), fmi2OK, "continues at t = 0.1 without initialization");
        assert_eq!(other.get_real(Toy::Y).to_bits(), after_two.to_bits());
        assert_eq!(fmi2SetFMUstate(other.0, ptr::null_mut()), fmi2Error);
        let forged: fmi2FMUstate = ptr::without_provenance_mut(0x1000);
        assert_eq!(fmi2SetFMUstate(other.0, forged), fmi2Error);
        assert!(recorder.last_message().text.contains("not a live FMU state"));
        assert_eq!(fmi2FreeFMUstate(other.0, &mut copy), fmi2OK);
        assert!(copy.is_null(), "freed states are set to NULL");
        assert_eq!(fmi2FreeFMUstate(other.0, &mut copy), fmi2OK, "freeing NULL does nothing");
        assert_eq!(fmi2FreeFMUstate(other.0, ptr::null_mut()), fmi2Error);
        // `state` is left for fmi2FreeInstance to free.
    }
}

#[test]
fn empty_or_null_instance_name_returns_null() {
    let recorder = Log::default();
    let functions = callbacks((&recorder).into());
    // SAFETY: valid arguments apart from the names under test.
    unsafe {
        let c = fmi2Instantiate(c"".as_ptr(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), &functions, 0, 0);
        assert!(c.is_null());
        assert!(recorder.last_message().text.contains("instanceName is empty"), "{:?}", recorder.last_message());
        let c = fmi2Instantiate(ptr::null(), fmi2CoSimulation, guid().as_ptr(), ptr::null(), &functions, 0, 0);
        assert!(c.is_null());
        assert!(recorder.last_message().text.contains("instanceName is NULL"));
    }
}

#[test]
fn model_description_matches_the_table() {
    use quick_xml::events::Event;
    let xml = fmi_export::model_description::<Toy>("fmi_export tests");
    let mut reader = quick_xml::Reader::from_str(&xml);
    let (mut variables, mut outputs, mut guid) = (Vec::new(), Vec::new(), String::new());
    let attr = |e: &quick_xml::events::BytesStart, key: &str| {
        e.try_get_attribute(key)
            .unwrap()
            .map(|a| a.normalized_value(quick_xml::XmlVersion::Implicit1_0).unwrap().into_owned())
    };
    let mut section = String::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                "fmiModelDescription" => guid = attr(&e, "guid").unwrap(),
                "ScalarVariable" => variables.push((attr(&e, "name").unwrap(), attr(&e, "valueReference").unwrap())),
                "Outputs" | "InitialUnknowns" => section = e.name().as_ref().to_owned(),
                "Unknown" if section == "Outputs" => {
                    outputs.push((attr(&e, "index").unwrap(), attr(&e, "dependencies").unwrap()))
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(guid, fmi_export::guid::<Toy>());
    let expected: Vec<_> =
        Toy::VARIABLES.iter().enumerate().map(|(vr, v)| (v.name().to_owned(), vr.to_string())).collect();
    assert_eq!(variables, expected);
    assert_eq!(outputs, [("2".into(), String::new()), ("5".into(), String::new())]);
    assert!(xml.contains("<CoSimulation modelIdentifier=\"Toy\" canHandleVariableCommunicationStepSize=\"true\""));
    assert!(xml.contains("<Unit name=\"m\">\n      <BaseUnit m=\"1\"/>"));
}
