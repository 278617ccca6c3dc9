//! `Feedthrough`, the Modelica Reference FMUs' model of every variable type (v0.0.41: the same
//! names, value references, start values and default experiment, `time` first at value
//! reference 0): each output is its input, at once (direct feedthrough). FMI 2.0 has its Float64,
//! Int32, Boolean, String and Enumeration variables; FMI 3.0 all, with Float32, the 8- to 64-bit
//! integers and Binary (the FMI 2.0 value references keep FMI 3.0's, with gaps).
#![forbid(unsafe_code)]

use fmi_export::{
    Causality::*, DefaultExperiment, EnumerationItem, EnumerationType, Model, ModelError, StateFields, Var,
    Variability::*,
};

/// The enumeration of `Enumeration_input` and `Enumeration_output`.
static OPTION: EnumerationType = EnumerationType {
    name: "Option",
    items: &[
        EnumerationItem { name: "Option 1", value: 1, description: "First option" },
        EnumerationItem { name: "Option 2", value: 2, description: "Second option" },
    ],
};

/// The inputs (the outputs are read from them) and the parameters.
#[derive(Debug)]
pub struct Feedthrough {
    time: f64,
    f32_continuous: f32,
    f32_discrete: f32,
    fixed: f64,
    tunable: f64,
    f64_continuous: f64,
    f64_discrete: f64,
    i8: i8,
    u8: u8,
    i16: i16,
    u16: u16,
    i32: i32,
    u32: u32,
    i64: i64,
    u64: u64,
    boolean: bool,
    string: String,
    binary: Vec<u8>,
    enumeration: i64,
}

type V = Var<Feedthrough>;

/// An input and its output, of one type: `$ctor`/`$setter` the builders, `$field` the input.
macro_rules! pair {
    ($ctor:ident, $setter:ident, $input:literal, $output:literal, $field:ident $(, $variability:expr)?) => {
        [
            V::$ctor($input, Input, |s| s.$field).$setter(|s, v| s.$field = v)$(.variability($variability))?,
            V::$ctor($output, Output, |s| s.$field).depends_on(&[$input])$(.variability($variability))?,
        ]
    };
}

static VARIABLES: [V; 35] = {
    let [f32ci, f32co] =
        pair!(float32, set_float32, "Float32_continuous_input", "Float32_continuous_output", f32_continuous);
    let [f32di, f32do] =
        pair!(float32, set_float32, "Float32_discrete_input", "Float32_discrete_output", f32_discrete, Discrete);
    let [f64ci, f64co] = pair!(real, set_real, "Float64_continuous_input", "Float64_continuous_output", f64_continuous);
    let [f64di, f64do] =
        pair!(real, set_real, "Float64_discrete_input", "Float64_discrete_output", f64_discrete, Discrete);
    let [i8i, i8o] = pair!(int8, set_int8, "Int8_input", "Int8_output", i8);
    let [u8i, u8o] = pair!(uint8, set_uint8, "UInt8_input", "UInt8_output", u8);
    let [i16i, i16o] = pair!(int16, set_int16, "Int16_input", "Int16_output", i16);
    let [u16i, u16o] = pair!(uint16, set_uint16, "UInt16_input", "UInt16_output", u16);
    let [i32i, i32o] = pair!(integer, set_integer, "Int32_input", "Int32_output", i32);
    let [u32i, u32o] = pair!(uint32, set_uint32, "UInt32_input", "UInt32_output", u32);
    let [i64i, i64o] = pair!(int64, set_int64, "Int64_input", "Int64_output", i64);
    let [u64i, u64o] = pair!(uint64, set_uint64, "UInt64_input", "UInt64_output", u64);
    let [bi, bo] = pair!(boolean, set_boolean, "Boolean_input", "Boolean_output", boolean);
    [
        V::real("time", Independent, |s| s.time).describe("Simulation time"),
        f32ci,
        f32co,
        f32di,
        f32do,
        V::real("Float64_fixed_parameter", Parameter, |s| s.fixed).set_real(|s, v| s.fixed = v),
        V::real("Float64_tunable_parameter", Parameter, |s| s.tunable)
            .set_real(|s, v| s.tunable = v)
            .variability(Tunable),
        f64ci,
        f64co,
        f64di,
        f64do,
        i8i,
        i8o,
        u8i,
        u8o,
        i16i,
        i16o,
        u16i,
        u16o,
        i32i,
        i32o,
        u32i,
        u32o,
        i64i,
        i64o,
        u64i,
        u64o,
        bi,
        bo,
        V::string("String_input", Input, |s| &s.string).set_string(|s, v| s.string = v.to_owned()),
        V::string("String_output", Output, |s| &s.string).depends_on(&["String_input"]),
        V::binary("Binary_input", Input, |s| &s.binary).set_binary(|s, v| s.binary = v.to_vec()),
        V::binary("Binary_output", Output, |s| &s.binary).depends_on(&["Binary_input"]),
        V::enumeration("Enumeration_input", Input, &OPTION, |s| s.enumeration)
            .set_enumeration(|s, v| s.enumeration = v),
        V::enumeration("Enumeration_output", Output, &OPTION, |s| s.enumeration).depends_on(&["Enumeration_input"]),
    ]
};

impl Model for Feedthrough {
    const MODEL_NAME: &'static str = "Feedthrough";
    const DESCRIPTION: &'static str = "A model to test different variable types, causalities, and variabilities";
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::until(2.0);
    const VARIABLES: &'static [Var<Self>] = &VARIABLES;
    const MODEL_EXCHANGE: bool = true;

    fn new() -> Self {
        Self {
            time: 0.0,
            f32_continuous: 0.0,
            f32_discrete: 0.0,
            fixed: 0.0,
            tunable: 0.0,
            f64_continuous: 0.0,
            f64_discrete: 0.0,
            i8: 0,
            u8: 0,
            i16: 0,
            u16: 0,
            i32: 0,
            u32: 0,
            i64: 0,
            u64: 0,
            boolean: false,
            string: "Set me!".into(),
            binary: b"foo".to_vec(),
            enumeration: 1,
        }
    }

    fn enter_initialization(&mut self, start_time: f64) {
        self.time = start_time;
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), ModelError> {
        self.time = current_time + step;
        Ok(())
    }

    /// Everything but `time` is settable, and so saved by the layer.
    fn state_fields(&mut self, fields: &mut StateFields<'_>) {
        fields.real("time", &mut self.time);
    }

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }
}

fmi_export::export_fmu!(Feedthrough);
