//! The core's unit tests, on `Toy`, the layer's test model, which other modules' tests use too.
use std::sync::{Arc, Mutex};

use super::*;
use crate::calls::StatusKind;
use crate::model::{guid, instantiation_token};
use crate::var::CBool;

// In `ffi::testing`, since the C ABI tests (tests/abi.rs) export it too.
use crate::ffi::testing::Toy;

type Messages = Arc<Mutex<Vec<(Status, String, String)>>>;

/// An instance whose logger records into the messages returned.
fn instance() -> (Instance<Toy>, Messages) {
    let messages = Messages::default();
    let sink = messages.clone();
    let logger = Logger::new(
        Box::new(move |s, c, m| sink.lock().unwrap().push((s, c.name().into(), m.to_string_lossy().into()))),
        false,
    );
    (Instance::new(logger), messages)
}

fn initialized() -> (Instance<Toy>, Messages) {
    let (mut i, m) = instance();
    assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    (i, m)
}

fn last(m: &Messages) -> String {
    m.lock().unwrap().last().map(|(_, c, msg)| format!("{c}: {msg}")).unwrap_or_default()
}

#[test]
fn state_table_matches_fmi_2_0_4() {
    use Function::*;
    assert!(DoStep.is_allowed_in(State::StepComplete));
    for s in [State::Instantiated, State::InitializationMode, State::StepFailed, State::Terminated, State::Error] {
        assert!(!DoStep.is_allowed_in(s), "{s:?}");
    }
    assert!(Reset.is_allowed_in(State::Error) && SetDebugLogging.is_allowed_in(State::Error));
    assert!(!GetReal.is_allowed_in(State::Instantiated) && GetReal.is_allowed_in(State::Error));
    assert!(SetReal.is_allowed_in(State::Instantiated) && !SetReal.is_allowed_in(State::Terminated));
    assert!(Terminate.is_allowed_in(State::StepFailed) && !Terminate.is_allowed_in(State::Instantiated));
    assert_eq!(CancelStep.allowed_states(), 0);
    // Model Exchange: only Reals in Continuous-Time Mode (found by fmi_host's ME matrix).
    assert!(SetReal.is_allowed_in(State::ContinuousTimeMode));
    for f in [SetInteger, SetBoolean, SetString] {
        assert!(!f.is_allowed_in(State::ContinuousTimeMode) && f.is_allowed_in(State::EventMode), "{f:?}");
    }
}

#[test]
fn normal_sequence_steps_and_terminates() {
    let (mut i, _) = initialized();
    assert_eq!(i.set_real(&[Toy::U], &[1.5]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    let mut out = [0.0];
    assert_eq!(i.get_real(&[Toy::Y], &mut out), Status::Ok);
    assert_eq!(out, [3.0]);
    assert_eq!(i.real_status(StatusKind::LastSuccessfulTime), Ok(0.5));
    assert_eq!(i.boolean_status(StatusKind::Terminated), Ok(false));
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.state(), State::Terminated);
}

#[test]
fn a_model_that_ends_the_simulation_discards_the_step_in_fmi2() {
    let (mut i, _) = initialized();
    assert_eq!(i.set_real(&[Toy::U], &[42.0]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.25), Status::Discard);
    assert_eq!(i.state(), State::StepFailed);
    assert_eq!(i.boolean_status(StatusKind::Terminated), Ok(true));
    assert_eq!(i.real_status(StatusKind::LastSuccessfulTime), Ok(0.25));
    let mut out = [0.0];
    assert_eq!(i.get_real(&[Toy::Y], &mut out), Status::Ok, "the results stay readable");
    assert_eq!(i.do_step(0.25, 0.25), Status::Error, "no step after the end");
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn illegal_call_is_logged_and_changes_nothing() {
    let (mut i, m) = instance();
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(last(&m), "logStatusError: fmi2DoStep: Illegal call sequence (state Instantiated).");
    assert_eq!(i.state(), State::Instantiated);
}

#[test]
fn set_validates_everything_before_writing() {
    let (mut i, m) = instance();
    assert_eq!(i.set_real(&[Toy::U, Toy::K], &[1.0, f64::NAN]), Status::Error);
    assert!(last(&m).contains("variable k (vr 2)"), "{}", last(&m));
    assert_eq!(i.slave().u, 0.0);
    assert_eq!(i.set_real(&[Toy::U, Toy::Y], &[1.0, 1.0]), Status::Error);
    assert!(last(&m).ends_with("variable y (vr 1) cannot be set"));
    assert_eq!(i.set_real(&[Toy::U, Toy::N], &[1.0, 1.0]), Status::Error);
    assert!(last(&m).contains("is Integer, not Real"));
    assert_eq!(i.set_real(&[99], &[1.0]), Status::Error);
    assert_eq!(i.set_real(&[], &[]), Status::Ok);
    assert_eq!(i.set_boolean(&[Toy::ON], &[CBool(0)]), Status::Ok);
    assert!(!i.slave().on);
    assert_eq!(i.slave().u, 0.0);
}

#[test]
fn fixed_parameters_are_frozen_in_step_mode() {
    let (mut i, m) = initialized();
    assert_eq!(i.set_real(&[Toy::K], &[3.0]), Status::Error);
    assert!(last(&m).contains("is fixed and cannot be set in state StepComplete"));
    assert_eq!(i.set_real(&[Toy::G, Toy::U], &[2.0, 1.0]), Status::Ok);
}

#[test]
fn model_error_poisons_until_reset() {
    let (mut i, m) = initialized();
    i.set_real(&[Toy::U], &[-1.0]);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(last(&m), "logStatusError: fmi2DoStep: u = -1 < 0 is 100% invalid: %s %n %d");
    assert_eq!(i.state(), State::Error);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!((i.state(), i.slave().u), (State::Instantiated, 0.0));
}

#[test]
fn exit_initialization_reports_model_errors() {
    let (mut i, _) = instance();
    i.set_real(&[Toy::K], &[1000.0]);
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.state(), State::Error);
}

#[test]
fn do_step_checks_time_arguments() {
    let (mut i, m) = initialized();
    assert_eq!(i.do_step(0.0, 0.0), Status::Error);
    assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
    assert_eq!(i.do_step(0.1, 0.1), Status::Error);
    assert!(last(&m).contains("does not match"));
    assert_eq!(i.do_step(0.0, 1.5), Status::Error);
    assert!(last(&m).contains("stopTime"));
    assert_eq!(i.state(), State::StepComplete, "argument errors do not poison");
    // Infinite or far-off points are never close, however large the step (found by fmi_host).
    for (t, h) in [(f64::INFINITY, 0.1), (f64::NEG_INFINITY, 0.1), (f64::NAN, 0.1), (1.0, 1e300), (0.0, f64::MAX)] {
        assert_eq!(i.do_step(t, h), Status::Error, "t = {t}, h = {h}");
        assert_eq!((i.state(), i.time), (State::StepComplete, 0.0));
    }
    // A master that accumulates t += 0.1 drifts off 0.1 * k; that must still be accepted.
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(i.do_step(t, 0.1), Status::Ok, "t = {t:e}");
        t += 0.1;
    }
    assert_ne!(t, 1.0);
}

#[test]
fn debug_logging_filters_calls_but_never_errors() {
    let (mut i, m) = instance();
    i.enter_initialization_mode();
    assert!(m.lock().unwrap().is_empty());
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
    i.exit_initialization_mode();
    assert_eq!(last(&m), "logCalls: fmi2ExitInitializationMode()");
    assert_eq!(i.set_debug_logging(true, &["logNonsense"]), Status::Error);
    assert!(last(&m).contains("unknown log category \"logNonsense\""));
    assert_eq!(i.set_debug_logging(false, &[]), Status::Ok);
    assert_eq!(i.set_debug_logging(true, &["logAll"]), Status::Ok);
}

#[test]
fn strings_and_unsupported_functions_fail_cleanly() {
    let (mut i, m) = initialized();
    assert_eq!(i.get_string(&[]).map(<[_]>::len), Ok(0));
    assert_eq!(i.get_string(&[Toy::U]).err(), Some(Status::Error), "u is a Real");
    assert_eq!(i.unsupported(Function::GetDirectionalDerivative), Status::Error);
    assert_eq!(
        last(&m),
        "logStatusError: fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=false)"
    );
    assert_eq!(i.no_status(Function::GetStatus, StatusKind::DoStepStatus), Status::Discard);
}

#[test]
fn factory_checks_the_guid() {
    let factory = FactoryOf::<Toy>::NEW;
    let quiet = || Logger::new(Box::new(|_, _, _| {}), false);
    let Err((_, message)) = factory.instantiate(Standard::Fmi2, "{nope}", Interface::CoSimulation, quiet()) else {
        panic!()
    };
    assert!(message.starts_with("Wrong GUID {nope}"));
    assert!(factory.instantiate(Standard::Fmi2, &guid::<Toy>(), Interface::CoSimulation, quiet()).is_ok());
    // FMI 3.0 takes the instantiation token, which is not the GUID.
    let token = instantiation_token::<Toy>();
    assert_ne!(token, guid::<Toy>());
    assert!(factory.instantiate(Standard::Fmi3, &token, Interface::CoSimulation, quiet()).is_ok());
    let Err((_, message)) = factory.instantiate(Standard::Fmi3, &guid::<Toy>(), Interface::CoSimulation, quiet())
    else {
        panic!()
    };
    assert!(message.starts_with("Wrong instantiationToken"), "{message}");
}

fn run(i: &mut Instance<Toy>, from: usize, to: usize) -> Vec<(f64, i32)> {
    (from..to)
        .map(|k| {
            assert_eq!(i.set_real(&[Toy::U], &[k as f64 * 0.25]), Status::Ok);
            assert_eq!(i.do_step(k as f64 * 0.1, 0.1), Status::Ok);
            let (mut y, mut n) = ([0.0], [0]);
            i.get_real(&[Toy::Y], &mut y);
            i.get_integer(&[Toy::N], &mut n);
            (y[0], n[0])
        })
        .collect()
}

#[test]
fn a_saved_state_replays_bit_for_bit_here_and_in_another_instance() {
    let (mut i, _) = initialized();
    run(&mut i, 0, 3);
    let saved = i.get_fmu_state(None).unwrap();
    let first = run(&mut i, 3, 8);
    assert_eq!(i.set_fmu_state(saved), Status::Ok);
    assert_eq!(run(&mut i, 3, 8), first);
    let (mut other, _) = instance();
    assert_eq!(other.set_fmu_state(saved), Status::Ok);
    assert_eq!(other.state(), State::StepComplete);
    assert_eq!(run(&mut other, 3, 8), first);
    // Reuse: overwrite the saved state with the current one.
    assert_eq!(i.get_fmu_state(Some(saved)), Ok(saved));
    let size = i.serialized_fmu_state_size(saved).unwrap();
    let mut bytes = vec![0; size];
    assert_eq!(i.serialize_fmu_state(saved, &mut bytes), Status::Ok);
    let copy = other.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(other.set_fmu_state(copy), Status::Ok);
    assert_eq!(run(&mut other, 8, 10), run(&mut i, 8, 10));
}

#[test]
fn a_state_keeps_the_instance_state_and_parameters() {
    let (mut i, _) = instance();
    i.set_real(&[Toy::K], &[5.0]);
    let fresh = i.get_fmu_state(None).unwrap();
    i.setup_experiment(None, 0.0, Some(1.0));
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    run(&mut i, 0, 2);
    assert_eq!(i.set_fmu_state(fresh), Status::Ok);
    assert_eq!((i.state(), i.slave().k, i.slave().n), (State::Instantiated, 5.0, 0));
    assert_eq!(i.terminate(), Status::Error, "Instantiated again");
}

#[test]
fn bad_blobs_are_refused_and_change_nothing() {
    let (mut i, m) = initialized();
    run(&mut i, 0, 2);
    let saved = i.get_fmu_state(None).unwrap();
    let mut good = vec![0; i.serialized_fmu_state_size(saved).unwrap()];
    i.serialize_fmu_state(saved, &mut good);
    let before = (i.slave().y, i.slave().n, i.time);
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 0x40;
    let mut version = good.clone();
    version[8] = 9;
    for (bad, why) in [
        (&good[..good.len() - 1], "header says"),
        (&flipped[..], "corrupt"),
        (&version[..], "version 9"),
        (&[][..], "empty"),
        (&b"garbage!garbage!garbage!"[..], "magic"),
    ] {
        assert_eq!(i.deserialize_fmu_state(bad), Err(Status::Error));
        assert!(last(&m).contains(why), "{why}: {}", last(&m));
        assert_eq!((i.slave().y, i.slave().n, i.time), before);
        assert_eq!(i.state(), State::StepComplete);
    }
    assert_eq!(i.set_fmu_state(12345), Status::Error);
    assert!(last(&m).contains("not a live FMU state"), "{}", last(&m));
    let mut short = vec![0; good.len() - 1];
    assert_eq!(i.serialize_fmu_state(saved, &mut short), Status::Error);
}

#[test]
fn states_are_freed_by_free_and_with_their_instance() {
    let (mut i, _) = initialized();
    let owner = i.owner;
    let a = i.get_fmu_state(None).unwrap();
    let _b = i.get_fmu_state(None).unwrap();
    assert_eq!(store::count_of(owner), 2);
    assert_eq!(i.free_fmu_state(a), Status::Ok);
    assert_eq!(i.free_fmu_state(a), Status::Error, "double free is refused");
    assert_eq!(i.set_fmu_state(a), Status::Error, "use after free is refused");
    assert_eq!(store::count_of(owner), 1);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(store::count_of(owner), 1, "fmi2Reset keeps states");
    drop(i);
    assert_eq!(store::count_of(owner), 0);
}

#[test]
fn an_instance_in_state_error_is_not_saved_but_can_be_restored() {
    let (mut i, m) = initialized();
    let good = i.get_fmu_state(None).unwrap();
    i.set_real(&[Toy::U], &[-1.0]);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(i.get_fmu_state(None), Err(Status::Error));
    assert!(last(&m).contains("state Error"));
    assert_eq!(i.set_fmu_state(good), Status::Ok);
    assert_eq!((i.state(), i.slave().u), (State::StepComplete, 0.0));
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
}

#[test]
fn stop_time_belongs_to_the_restoring_instance() {
    let (mut i, _) = initialized(); // stopTime 1
    run(&mut i, 0, 9);
    let saved = i.get_fmu_state(None).unwrap();
    assert_eq!(i.do_step(0.9, 0.2), Status::Error, "past this instance's stopTime");
    let (mut fresh, _) = instance(); // no stopTime
    assert_eq!(fresh.set_fmu_state(saved), Status::Ok);
    assert_eq!(fresh.do_step(0.9, 0.2), Status::Ok, "resumed to a later stop time");
}

#[test]
fn an_overflowed_value_is_an_error_not_a_result() {
    let (mut i, m) = initialized();
    assert_eq!(i.set_real(&[Toy::U, Toy::G], &[1e308, 10.0]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    let mut y = [0.0];
    assert_eq!(i.get_real(&[Toy::Y], &mut y), Status::Error, "y = 2*10*1e308 overflows");
    assert!(last(&m).contains("variable y (vr 1) evaluates to inf"), "{}", last(&m));
    assert_eq!(i.state(), State::StepComplete);
    assert_eq!(i.set_real(&[Toy::U], &[1.0]), Status::Ok);
    assert_eq!(i.do_step(0.1, 0.1), Status::Ok);
    assert_eq!((i.get_real(&[Toy::Y], &mut y), y), (Status::Ok, [20.0]));
}

#[test]
fn a_value_outside_the_declared_range_is_refused_at_set_whatever_the_path() {
    let (mut i, messages) = instance();
    for (mode, accepted) in [(0, true), (3, true), (4, false), (-1, false)] {
        assert_eq!(i.set_integer(&[Toy::MODE], &[mode]) == Status::Ok, accepted, "mode = {mode}");
    }
    assert!(
        last(&messages).contains("variable mode (vr 6): -1 is outside its declared range [0, 3]"),
        "{}",
        last(&messages)
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let mut mode = [0];
    assert_eq!((i.get_integer(&[Toy::MODE], &mut mode), mode), (Status::Ok, [3]), "the refused sets wrote nothing");
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    // While stepping, the one-value and the many-value sets of the bounded input, quiet or not.
    assert_eq!(i.set_real(&[Toy::W], &[0.5]), Status::Ok);
    assert_eq!(i.set_real(&[Toy::W], &[1.5]), Status::Error);
    assert!(
        last(&messages).contains("variable w (vr 7): 1.5 is outside its declared range [-1, 1]"),
        "{}",
        last(&messages)
    );
    assert_eq!(i.set_real(&[Toy::W, Toy::W], &[-0.25, -2.0]), Status::Error);
    let mut w = [0.0];
    assert_eq!((i.get_real(&[Toy::W], &mut w), w), (Status::Ok, [0.5]), "nothing written");
    assert_eq!(i.set_real(&[Toy::W, Toy::W], &[-0.25, -1.0]), Status::Ok);
    assert_eq!((i.get_real(&[Toy::W], &mut w), w), (Status::Ok, [-1.0]));
}
