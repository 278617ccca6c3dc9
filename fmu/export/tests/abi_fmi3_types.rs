//! FMI 3.0's types through the exported C functions, in process, as an importer calls them: a
//! feedthrough of Float32, Int8, UInt64, String, Binary and an Enumeration, with the bad inputs
//! of each (NULLs, lengths, non-UTF-8 text, a NULL binary with a size, NaN, a value that is no
//! item's) and a serialized state. Run under Miri too (`cargo xtask miri`): this is the unsafe
//! boundary code of the types.

use std::ffi::{CStr, c_char};
use std::ptr;

use fmi_export::ffi::fmi3::*;
use fmi_export::ffi::testing::{Log3, co_simulation3, serialized_state3};
use fmi_export::{Causality::*, DefaultExperiment, EnumerationItem, EnumerationType, Model, Var};

/// Each output is its input.
#[derive(Debug)]
pub struct Types {
    f: f32,
    b: i8,
    q: u64,
    s: String,
    bytes: Vec<u8>,
    e: i64,
}

static OPTION: EnumerationType = EnumerationType {
    name: "Option",
    items: &[
        EnumerationItem { name: "One", value: 1, description: "" },
        EnumerationItem { name: "Two", value: 2, description: "" },
    ],
};

type V = Var<Types>;

static VARS: [V; 12] = [
    V::float32("f_in", Input, |s| s.f).set_float32(|s, v| s.f = v),
    V::float32("f_out", Output, |s| s.f).depends_on(&["f_in"]),
    V::int8("b_in", Input, |s| s.b).set_int8(|s, v| s.b = v),
    V::int8("b_out", Output, |s| s.b).depends_on(&["b_in"]),
    V::uint64("q_in", Input, |s| s.q).set_uint64(|s, v| s.q = v),
    V::uint64("q_out", Output, |s| s.q).depends_on(&["q_in"]),
    V::string("s_in", Input, |s| &s.s).set_string(|s, v| s.s = v.to_owned()),
    V::string("s_out", Output, |s| &s.s).depends_on(&["s_in"]),
    V::binary("y_in", Input, |s| &s.bytes).set_binary(|s, v| s.bytes = v.to_vec()),
    V::binary("y_out", Output, |s| &s.bytes).depends_on(&["y_in"]),
    V::enumeration("e_in", Input, &OPTION, |s| s.e).set_enumeration(|s, v| s.e = v),
    V::enumeration("e_out", Output, &OPTION, |s| s.e).depends_on(&["e_in"]),
];

impl Model for Types {
    const MODEL_NAME: &'static str = "Types";
    const DESCRIPTION: &'static str = "FMI 3.0's types through the C boundary";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(1.0).with_step(0.1);
    const VARIABLES: &'static [Var<Self>] = &VARS;
    fn new() -> Self {
        Self { f: 0.5, b: 0, q: 0, s: "Set me!".into(), bytes: b"foo".to_vec(), e: 1 }
    }
    fn do_step(&mut self, _: f64, _: f64) -> Result<(), fmi_export::ModelError> {
        Ok(())
    }
    fn state_fields(&mut self, _: &mut fmi_export::StateFields<'_>) {}
}

fmi_export::export_fmu!(Types);

// FMI 3.0 value references: the table's index plus one.
const F_IN: u32 = 1;
const F_OUT: u32 = 2;
const B_IN: u32 = 3;
const Q_IN: u32 = 5;
const Q_OUT: u32 = 6;
const S_IN: u32 = 7;
const S_OUT: u32 = 8;
const Y_IN: u32 = 9;
const Y_OUT: u32 = 10;
const E_IN: u32 = 11;
const E_OUT: u32 = 12;

/// Runs `test` on an initialized Co-Simulation instance and the log it logs into, then frees
/// the instance.
fn initialized(test: impl FnOnce(fmi3Instance, &Log3)) {
    let log = Log3::default();
    let i = instantiate(&log);
    test(i, &log);
    // SAFETY: `i` is live, and `test` is done with it.
    unsafe { fmi3FreeInstance(i) };
}

/// An initialized Co-Simulation instance logging into `log`.
fn instantiate(log: &Log3) -> fmi3Instance {
    let i = co_simulation3("types", log);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
        i
    }
}

#[test]
fn numbers_pass_and_bad_ones_are_refused() {
    initialized(|i, log| {
        // SAFETY: `i` is live; every array holds the lengths passed.
        unsafe {
            assert_eq!(fmi3SetFloat32(i, &F_IN, 1, &1.25, 1), fmi3OK);
            let mut f = 0.0f32;
            assert_eq!(fmi3GetFloat32(i, &F_OUT, 1, &mut f, 1), fmi3OK);
            assert_eq!(f, 1.25);
            assert_eq!(fmi3SetFloat32(i, &F_IN, 1, &f32::NAN, 1), fmi3Error);
            assert!(log.last().contains("finite"), "{}", log.last());
            assert_eq!(fmi3SetFloat32(i, &F_IN, 1, ptr::null(), 1), fmi3Error, "NULL values");
            assert_eq!(fmi3SetInt8(i, &B_IN, 1, &-128, 1), fmi3OK);
            assert_eq!(fmi3SetInt8(i, &F_IN, 1, &1, 1), fmi3Error, "a Float32");
            assert_eq!(fmi3SetUInt64(i, &Q_IN, 1, &u64::MAX, 1), fmi3OK);
            let mut q = 0u64;
            assert_eq!(fmi3GetUInt64(i, &Q_OUT, 1, &mut q, 1), fmi3OK);
            assert_eq!(q, u64::MAX);
            let mut two = [0u64; 2];
            assert_eq!(fmi3GetUInt64(i, &Q_OUT, 1, two.as_mut_ptr(), 2), fmi3Error, "nValues != nValueReferences");
            // Enumerations are Int64s here, and only items are values.
            assert_eq!(fmi3SetInt64(i, &E_IN, 1, &2, 1), fmi3OK);
            let mut e = 0i64;
            assert_eq!(fmi3GetInt64(i, &E_OUT, 1, &mut e, 1), fmi3OK);
            assert_eq!(e, 2);
            assert_eq!(fmi3SetInt64(i, &E_IN, 1, &3, 1), fmi3Error);
            assert!(log.last().contains("not an item of Option"), "{}", log.last());
            let mut wrong = 0i32;
            assert_eq!(fmi3GetInt32(i, &E_OUT, 1, &mut wrong, 1), fmi3Error, "not an Int32");
        }
    });
}

#[test]
fn strings_pass_and_bad_ones_are_refused() {
    initialized(|i, log| {
        // SAFETY: `i` is live; every array holds the lengths passed; the strings are NUL-terminated.
        unsafe {
            assert_eq!(fmi3SetString(i, &S_IN, 1, &c"grüße".as_ptr(), 1), fmi3OK);
            let mut out: fmi3String = ptr::null();
            assert_eq!(fmi3GetString(i, &S_OUT, 1, &mut out, 1), fmi3OK);
            assert_eq!(CStr::from_ptr(out).to_str().unwrap(), "grüße");
            let null: *const c_char = ptr::null();
            assert_eq!(fmi3SetString(i, &S_IN, 1, &null, 1), fmi3Error);
            assert!(log.last().contains("value[0] is NULL"), "{}", log.last());
            let latin1 = [b'g', 0xfc, b'e', 0];
            assert_eq!(fmi3SetString(i, &S_IN, 1, &latin1.as_ptr().cast::<c_char>(), 1), fmi3Error);
            assert!(log.last().contains("not UTF-8"), "{}", log.last());
            assert_eq!(fmi3GetString(i, &S_OUT, 1, &mut out, 1), fmi3OK);
            assert_eq!(CStr::from_ptr(out).to_str().unwrap(), "grüße", "a refused set changes nothing");
            assert_eq!(fmi3GetString(i, &S_OUT, 1, ptr::null_mut(), 1), fmi3Error, "NULL values");
        }
    });
}

#[test]
fn binaries_pass_and_bad_ones_are_refused() {
    initialized(|i, log| {
        // SAFETY: `i` is live; every array holds the lengths passed, each binary its size.
        unsafe {
            let data: Vec<u8> = (0..=255).collect();
            assert_eq!(fmi3SetBinary(i, &Y_IN, 1, &data.len(), &data.as_ptr(), 1), fmi3OK);
            let (mut size, mut out): (usize, fmi3Binary) = (0, ptr::null());
            assert_eq!(fmi3GetBinary(i, &Y_OUT, 1, &mut size, &mut out, 1), fmi3OK);
            assert_eq!(std::slice::from_raw_parts(out, size), &data[..]);
            let empty: fmi3Binary = ptr::null();
            assert_eq!(fmi3SetBinary(i, &Y_IN, 1, &0, &empty, 1), fmi3OK, "no bytes, no pointer");
            assert_eq!(fmi3SetBinary(i, &Y_IN, 1, &3, &empty, 1), fmi3Error, "NULL with a size");
            assert!(log.last().contains("NULL with size 3"), "{}", log.last());
            assert_eq!(fmi3GetBinary(i, &Y_OUT, 1, &mut size, &mut out, 1), fmi3OK);
            assert_eq!(size, 0);
        }
    });
}

#[test]
fn a_serialized_state_keeps_every_type() {
    initialized(|i, log| {
        // SAFETY: `i` and then `j` are live; every array holds the lengths passed.
        unsafe {
            assert_eq!(fmi3SetString(i, &S_IN, 1, &c"saved".as_ptr(), 1), fmi3OK);
            assert_eq!(fmi3SetBinary(i, &Y_IN, 1, &2, &[7u8, 9].as_ptr(), 1), fmi3OK);
            assert_eq!(fmi3SetFloat32(i, &F_IN, 1, &-3.5, 1), fmi3OK);
            let (mut state, blob) = serialized_state3(i);
            let size = blob.len();
            let j = instantiate(log);
            let mut restored: fmi3FMUState = ptr::null_mut();
            assert_eq!(fmi3DeserializeFMUState(j, blob.as_ptr(), size, &mut restored), fmi3OK);
            assert_eq!(fmi3SetFMUState(j, restored), fmi3OK);
            let mut out: fmi3String = ptr::null();
            assert_eq!(fmi3GetString(j, &S_OUT, 1, &mut out, 1), fmi3OK);
            assert_eq!(CStr::from_ptr(out).to_str().unwrap(), "saved");
            let (mut n, mut bytes): (usize, fmi3Binary) = (0, ptr::null());
            assert_eq!(fmi3GetBinary(j, &Y_OUT, 1, &mut n, &mut bytes, 1), fmi3OK);
            assert_eq!(std::slice::from_raw_parts(bytes, n), [7, 9]);
            let mut f = 0.0f32;
            assert_eq!(fmi3GetFloat32(j, &F_OUT, 1, &mut f, 1), fmi3OK);
            assert_eq!(f, -3.5);
            // A String whose length runs past the blob (the checksum made to fit) is refused.
            let mut cut = blob.clone();
            let at = cut.windows(5).position(|w| w == b"saved").unwrap();
            cut[at - 4] = 200;
            let end = cut.len() - 4;
            let crc = crc32fast::hash(&cut[..end]);
            cut[end..].copy_from_slice(&crc.to_le_bytes());
            let mut rejected: fmi3FMUState = ptr::null_mut();
            assert_eq!(fmi3DeserializeFMUState(j, cut.as_ptr(), size, &mut rejected), fmi3Error);
            assert!(log.last().contains("ends early (needs 200 bytes"), "{}", log.last());
            fmi3FreeFMUState(i, &mut state);
            fmi3FreeFMUState(j, &mut restored);
            fmi3FreeInstance(j);
        }
    });
}
