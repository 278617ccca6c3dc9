//! FMI 3.0 arrays and structural parameters through the exported C functions, in process, as an
//! importer calls them: Configuration Mode, element counts, the bad inputs of each (a count that
//! is not the elements', a NaN element, a size beyond `max`, a structural parameter set outside
//! Configuration Mode, NULLs), a serialized state carrying resized arrays, Model Exchange's
//! state vector of an array state, and no FMI 2.0. Run under Miri too (`cargo xtask miri`).

use std::ffi::CString;
use std::ptr;

use fmi_export::ffi::fmi3::*;
use fmi_export::ffi::testing::{Log3, co_simulation3, record3, serialized_state3};
use state_space::StateSpace;

// The Reference FMUs' value references (`time` 0).
const M: u32 = 1;
const N: u32 = 2;
const R: u32 = 3;
const A: u32 = 4;
const B: u32 = 5;
const C: u32 = 6;
const D: u32 = 7;
const X0: u32 = 8;
const U: u32 = 9;
const Y: u32 = 10;
const X: u32 = 11;

/// Sets `m`, `n`, `r` in Configuration Mode.
///
/// # Safety
/// `i` is a live instance in state Instantiated.
unsafe fn configure(i: fmi3Instance, sizes: [u64; 3]) {
    // SAFETY: `i` is live; the arrays hold the lengths passed.
    unsafe {
        assert_eq!(fmi3EnterConfigurationMode(i), fmi3OK);
        assert_eq!(fmi3SetUInt64(i, [M, N, R].as_ptr(), 3, sizes.as_ptr(), 3), fmi3OK);
        assert_eq!(fmi3ExitConfigurationMode(i), fmi3OK);
    }
}

/// Runs `test` on a Co-Simulation instance in state Instantiated and its log; `test` frees it.
fn instantiated<T>(test: impl FnOnce(fmi3Instance, &Log3) -> T) -> T {
    let log = Log3::default();
    test(co_simulation3("ss", &log), &log)
}

/// [`instantiated`], with `m`, `n`, `r` set to `sizes`.
fn configured<T>(sizes: [u64; 3], test: impl FnOnce(fmi3Instance, &Log3) -> T) -> T {
    instantiated(|i, log| {
        // SAFETY: `i` is a live instance in state Instantiated.
        unsafe { configure(i, sizes) };
        test(i, log)
    })
}

#[test]
fn structural_parameters_are_set_in_configuration_mode_only_and_within_their_range() {
    instantiated(|i, log| {
        // SAFETY: `i` is live; every array holds the lengths passed.
        unsafe {
            assert_eq!(fmi3SetUInt64(i, &N, 1, &2, 1), fmi3Error);
            assert!(log.last().contains("Configuration Mode"), "{}", log.last());
            assert_eq!(fmi3EnterConfigurationMode(i), fmi3OK);
            assert_eq!(fmi3SetUInt64(i, &N, 1, &6, 1), fmi3Error, "beyond max = 5");
            assert!(log.last().contains("outside its declared range"), "{}", log.last());
            assert_eq!(fmi3SetFloat64(i, &A, 1, [0.0; 9].as_ptr(), 9), fmi3Error, "only structural parameters");
            assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3Error, "not from here");
            let mut n = 0u64;
            assert_eq!(fmi3GetUInt64(i, &N, 1, &mut n, 1), fmi3Error, "values are read from Initialization Mode on");
            assert_eq!(fmi3SetUInt64(i, &R, 1, &2, 1), fmi3OK);
            assert_eq!(fmi3ExitConfigurationMode(i), fmi3OK);
            assert_eq!(fmi3ExitConfigurationMode(i), fmi3Error, "not in Configuration Mode");
            assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
            let mut sizes = [0u64; 3];
            assert_eq!(fmi3GetUInt64(i, [M, N, R].as_ptr(), 3, sizes.as_mut_ptr(), 3), fmi3OK);
            assert_eq!(sizes, [3, 3, 2], "the refused n = 6 changed nothing");
            fmi3FreeInstance(i);
        }
    });
}

#[test]
fn an_array_counts_its_elements_and_bad_counts_and_values_are_refused() {
    configured([1, 2, 2], |i, log| {
        // SAFETY: `i` is live; every array holds at least the lengths passed.
        unsafe {
            assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
            let mut a = [0.0; 4];
            assert_eq!(fmi3GetFloat64(i, &A, 1, a.as_mut_ptr(), 4), fmi3OK);
            assert_eq!(a, [1.0, 0.0, 0.0, 1.0], "a 2 x 2 identity");
            let mut nine = [0.0; 9];
            assert_eq!(fmi3GetFloat64(i, &A, 1, nine.as_mut_ptr(), 9), fmi3Error);
            assert!(log.last().contains("nValues = 9") && log.last().contains("4 values"), "{}", log.last());
            // Several variables in one call: their elements in turn (A 4, B 2, u 1).
            let mut abu = [0.0; 7];
            assert_eq!(fmi3GetFloat64(i, [A, B, U].as_ptr(), 3, abu.as_mut_ptr(), 7), fmi3OK);
            assert_eq!(abu, [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0]);
            let a_new = [-1.0, 2.0, 0.0, -3.0];
            assert_eq!(fmi3SetFloat64(i, &A, 1, a_new.as_ptr(), 4), fmi3OK);
            assert_eq!(fmi3SetFloat64(i, &A, 1, [f64::NAN, 0.0, 0.0, 0.0].as_ptr(), 4), fmi3Error);
            assert!(log.last().contains("finite"), "{}", log.last());
            assert_eq!(fmi3SetFloat64(i, [A, X0].as_ptr(), 2, [0.0; 5].as_ptr(), 5), fmi3Error, "A 4 + x0 2 = 6");
            assert_eq!(fmi3SetFloat64(i, &A, 1, ptr::null(), 4), fmi3Error, "NULL values");
            assert_eq!(fmi3GetFloat64(i, &A, 1, a.as_mut_ptr(), 4), fmi3OK);
            assert_eq!(a, a_new, "refused sets change nothing");
            assert_eq!(fmi3SetFloat64(i, &Y, 1, [0.0; 2].as_ptr(), 2), fmi3Error, "an output");
            let mut q = [0u64; 4];
            assert_eq!(fmi3GetUInt64(i, &A, 1, q.as_mut_ptr(), 4), fmi3Error, "A is no UInt64 array");
            fmi3FreeInstance(i);
        }
    });
}

#[test]
fn co_simulation_of_a_resized_system_and_its_state_restored_into_a_fresh_instance() {
    // One state, x' = -x + 2 u, y = (x, 3 u): x(t) = 2 u (1 - e^-t) from x(0) = 0.
    configured([1, 1, 2], |i, log| {
        // SAFETY: `i` and `j` are live; every array holds the lengths passed.
        unsafe {
            assert_eq!(
                fmi3SetFloat64(i, [A, B, C, D].as_ptr(), 4, [-1.0, 2.0, 1.0, 0.0, 0.0, 3.0].as_ptr(), 6),
                fmi3OK
            );
            assert_eq!(fmi3SetFloat64(i, &U, 1, &0.5, 1), fmi3OK);
            assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
            assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            // Ten steps of 0.1 s; one under Miri, which interprets a step's hundred RK4 substeps
            // in seconds.
            let steps = if cfg!(miri) { 1 } else { 10 };
            for k in 0..steps {
                let t = f64::from(k) * 0.1;
                let status = fmi3DoStep(i, t, 0.1, false, &mut event, &mut terminate, &mut early, &mut last);
                assert_eq!(status, fmi3OK);
            }
            let mut y = [0.0; 2];
            assert_eq!(fmi3GetFloat64(i, &Y, 1, y.as_mut_ptr(), 2), fmi3OK);
            let end = f64::from(steps) * 0.1;
            let exact = 1.0 - (-end).exp();
            assert!((y[0] - exact).abs() < 1e-12 && y[1] == 1.5, "{y:?} against {exact}");
            // The state, serialized, into an instance of the default sizes (3, 3, 3).
            let (mut state, mut bytes) = serialized_state3(i);
            let size = bytes.len();
            let j = co_simulation3("ss", log);
            let mut restored: fmi3FMUState = ptr::null_mut();
            assert_eq!(fmi3DeserializeFMUState(j, bytes.as_ptr(), size, &mut restored), fmi3OK);
            assert_eq!(fmi3SetFMUState(j, restored), fmi3OK);
            let mut sizes = [0u64; 3];
            assert_eq!(fmi3GetUInt64(j, [M, N, R].as_ptr(), 3, sizes.as_mut_ptr(), 3), fmi3OK);
            assert_eq!(sizes, [1, 1, 2]);
            let mut again = [0.0; 2];
            assert_eq!(fmi3GetFloat64(j, &Y, 1, again.as_mut_ptr(), 2), fmi3OK);
            assert_eq!(again, y);
            // A flipped byte is refused by the checksum; the restored instance keeps going.
            bytes[size / 2] ^= 0x40;
            assert_eq!(fmi3DeserializeFMUState(j, bytes.as_ptr(), size, &mut restored), fmi3Error);
            let status = fmi3DoStep(j, end, 0.1, false, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!(status, fmi3OK);
            fmi3FreeFMUState(i, &mut state);
            fmi3FreeFMUState(j, &mut restored);
            fmi3FreeInstance(i);
            fmi3FreeInstance(j);
        }
    });
}

#[test]
fn model_exchange_has_the_elements_of_the_array_state_as_its_states() {
    let log = Log3::default();
    let name = CString::new("ss").unwrap();
    let token = CString::new(fmi_export::instantiation_token::<StateSpace>()).unwrap();
    // SAFETY: valid strings and logger; `i` is live; every array holds the lengths passed.
    unsafe {
        let i = fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            log.environment(),
            Some(record3),
        );
        assert!(!i.is_null());
        configure(i, [2, 4, 1]);
        let mut nx = 0;
        assert_eq!(fmi3GetNumberOfContinuousStates(i, &mut nx), fmi3OK);
        assert_eq!(nx, 4, "n");
        assert_eq!(fmi3SetFloat64(i, &X0, 1, [1.0, 2.0, 3.0, 4.0].as_ptr(), 4), fmi3OK);
        assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
        assert_eq!(fmi3EnterContinuousTimeMode(i), fmi3OK);
        let mut x = [0.0; 4];
        assert_eq!(fmi3GetContinuousStates(i, x.as_mut_ptr(), 4), fmi3OK);
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0], "x(0) = x0");
        assert_eq!(fmi3GetContinuousStates(i, x.as_mut_ptr(), 3), fmi3Error);
        assert!(log.last().contains("has 3 elements, but this model has 4"), "{}", log.last());
        assert_eq!(fmi3SetContinuousStates(i, [0.5, 0.0, -1.0, 2.0].as_ptr(), 4), fmi3OK);
        assert_eq!(fmi3SetContinuousStates(i, [0.5, f64::INFINITY, 0.0, 0.0].as_ptr(), 4), fmi3Error);
        // der(x) = I x + B u with B = [[1, 0], [0, 1], [0, 0], [0, 0]], u = (1, 2).
        let mut dx = [0.0; 4];
        assert_eq!(fmi3GetContinuousStateDerivatives(i, dx.as_mut_ptr(), 4), fmi3OK);
        assert_eq!(dx, [1.5, 2.0, -1.0, 2.0]);
        let mut got = [0.0; 4];
        assert_eq!(fmi3GetFloat64(i, &X, 1, got.as_mut_ptr(), 4), fmi3OK);
        assert_eq!(got, [0.5, 0.0, -1.0, 2.0], "the state variable is the state vector");
        fmi3FreeInstance(i);
    }
}

#[test]
fn there_is_no_fmi2_state_space() {
    use fmi_export::ffi::*;
    let name = CString::new("ss").unwrap();
    let guid = CString::new(fmi_export::guid::<StateSpace>()).unwrap();
    // SAFETY: valid strings; without callbacks the layer logs nowhere.
    let c = unsafe { fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), ptr::null(), ptr::null(), 0, 0) };
    assert!(c.is_null(), "StateSpace is FMI 3.0 only");
}

/// `sizes` configured, 100 steps of 10 ms (one under Miri, which is slow): `y` at the end.
fn run(sizes: [u64; 3]) -> Vec<f64> {
    let steps = if cfg!(miri) { 1 } else { 100 };
    configured(sizes, |i, _| {
        // SAFETY: `i` is live; every array holds the lengths passed.
        unsafe {
            assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
            assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            for k in 0..steps {
                let t = f64::from(k) * 0.01;
                assert_eq!(fmi3DoStep(i, t, 0.01, false, &mut event, &mut terminate, &mut early, &mut last), fmi3OK);
            }
            let mut y = vec![0.0; sizes[2] as usize];
            assert_eq!(fmi3GetFloat64(i, &Y, 1, y.as_mut_ptr(), y.len()), fmi3OK);
            fmi3FreeInstance(i);
            y
        }
    })
}

/// Instances of different sizes on threads at once give what each gives alone (for the
/// sanitizers: `cargo xtask sanitize` runs the tests named `thread`).
#[test]
fn instances_of_different_sizes_on_threads_give_the_serial_results() {
    let sizes = [[1, 1, 1], [2, 3, 2], [3, 3, 3], [5, 5, 5], [0, 2, 1]];
    let serial: Vec<Vec<f64>> = sizes.iter().map(|&s| run(s)).collect();
    let threads: Vec<_> = sizes.iter().map(|&s| std::thread::spawn(move || run(s))).collect();
    for (thread, expected) in threads.into_iter().zip(&serial) {
        assert_eq!(&thread.join().unwrap(), expected);
    }
    assert_eq!(serial[4], [0.0], "no inputs, x(0) = 0: y stays 0");
}
