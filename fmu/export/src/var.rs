//! One declared variable: its FMI attributes and how to read/write it on the slave.
//!
//! The value reference of a variable is its index in the slave's table, so the table
//! is the single source of truth for the C functions, the GUID and the XML.

use std::fmt;

use crate::calls::State;
use crate::fmu_state::format::Value;
use crate::numeric_types::with_fmi3_numeric_types;

/// FMI 2.0 `causality`, also used for FMI 3.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// The independent variable, time: a continuous Real without a setter, which the model
    /// keeps equal to the time of its equations. Optional: without it the FMI 2.0 description
    /// declares no time and the FMI 3.0 one adds `time` after the model's variables. A table
    /// that declares it has the same value references in both standards (its index; the
    /// Reference FMUs' layout, `time` first at 0), at most one.
    Independent,
    /// Set by the importer (with a setter) until initialization ends, and later if `Tunable`.
    Parameter,
    /// FMI 3.0 only (FMI 2.0 leaves it out): a parameter that sizes arrays ([`Dimension::Of`]),
    /// set by the importer in Configuration Mode only (`fmi3EnterConfigurationMode`), before
    /// initialization; `variability="fixed"` (a tunable one would need Reconfiguration Mode).
    StructuralParameter,
    /// Computed by the model from parameters; read-only.
    CalculatedParameter,
    /// Set by the importer, from outside the model.
    Input,
    /// Computed by the model, for the importer to read.
    Output,
    /// Internal, readable but not part of the connection interface (e.g. a state or derivative).
    Local,
}

/// FMI 2.0 `variability`: when the value may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never.
    Constant,
    /// Only until initialization ends (the default for parameters).
    Fixed,
    /// Between steps or at events: a parameter the importer may change after initialization.
    Tunable,
    /// Only at communication points or events (the default for an Integer or Boolean input,
    /// output or local).
    Discrete,
    /// At any time (the default for a Real that is not a parameter).
    Continuous,
}

/// FMI 2.0 `initial`: how the start value is meant (FMI 2.0.4 §2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the initial value (written to the XML).
    Exact,
    /// The start value is a guess the model may improve (written to the XML).
    Approx,
    /// The model computes the initial value; no start value is written.
    Calculated,
}

/// An enumeration type, declared once and referenced by its variables (`declaredType`): the
/// `<TypeDefinitions>` of both standards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnumerationType {
    /// The type's name (`declaredType` of its variables).
    pub name: &'static str,
    /// The items, each a name, a value and a description.
    pub items: &'static [EnumerationItem],
}

/// One item of an [`EnumerationType`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnumerationItem {
    /// The item's name.
    pub name: &'static str,
    /// Its value, what the importer gets and sets (FMI 2.0 as an Integer, FMI 3.0 as an Int64).
    pub value: i64,
    /// Its description.
    pub description: &'static str,
}

impl EnumerationType {
    /// Whether `value` is one of the items'.
    pub fn has(&self, value: i64) -> bool {
        self.items.iter().any(|item| item.value == value)
    }
}

/// One dimension of an FMI 3.0 array variable ([`Var::array`]): a `<Dimension>` element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// A size fixed in the model description (`start`).
    Fixed(u64),
    /// The value of a structural parameter ([`Causality::StructuralParameter`], a UInt64 declared
    /// before the array in the table), by name: `valueReference`. The importer sizes the array in
    /// Configuration Mode; the model resizes its storage in the parameter's setter.
    Of(&'static str),
}

macro_rules! define_var_type {
    ($(($variant:ident, $t:ty, $ctor:ident, $setter:ident, $tag:literal, $name:literal, $get:ident, $set:ident)),* $(,)?) => {
        /// The scalar types a model can declare (no strings yet).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum VarType {
            /// `f64`: FMI 2.0 `Real`, FMI 3.0 `Float64`.
            Real,
            /// `i32`: FMI 2.0 `Integer`, FMI 3.0 `Int32`.
            Integer,
            /// `bool`: `Boolean` in both.
            Boolean,
            /// UTF-8 text: `String` in both.
            String,
            /// An [`EnumerationType`]'s item value: `Enumeration` in both, got and set as FMI
            /// 2.0's Integer and FMI 3.0's Int64.
            Enumeration,
            /// Bytes: FMI 3.0 `Binary` (FMI 3.0 only).
            Binary,
            $(
                #[doc = concat!("`", stringify!($t), "`: FMI 3.0 `", $name, "` (FMI 3.0 only).")]
                $variant,
            )*
        }

        impl VarType {
            /// The FMI 2.0 element name (`"Real"`), which the GUID also hashes; a type FMI 2.0
            /// does not have by its FMI 3.0 name.
            pub const fn as_str(self) -> &'static str {
                match self {
                    Self::Real => "Real",
                    Self::Integer => "Integer",
                    Self::Boolean => "Boolean",
                    Self::String => "String",
                    Self::Enumeration => "Enumeration",
                    Self::Binary => "Binary",
                    $(Self::$variant => $name,)*
                }
            }

            /// The FMI 3.0 element name (`"Float64"`).
            pub const fn fmi3_name(self) -> &'static str {
                match self {
                    Self::Real => "Float64",
                    Self::Integer => "Int32",
                    other => other.as_str(),
                }
            }
        }
    };
}
with_fmi3_numeric_types!(define_var_type);

impl VarType {
    /// Whether FMI 2.0 has the type: a variable of another is FMI 3.0 only, left out of the
    /// FMI 2.0 description and refused by its functions.
    pub const fn in_fmi2(self) -> bool {
        matches!(self, Self::Real | Self::Integer | Self::Boolean | Self::String | Self::Enumeration)
    }

    /// Whether the type is a floating-point one, which may be continuous and must be finite.
    pub const fn is_float(self) -> bool {
        matches!(self, Self::Real | Self::Float32)
    }
}

impl Causality {
    /// The attribute value in the model description (`"calculatedParameter"`).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Independent => "independent",
            Self::Parameter => "parameter",
            Self::StructuralParameter => "structuralParameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
        }
    }
}

impl Variability {
    /// The attribute value in the model description (`"tunable"`).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

impl Initial {
    /// The attribute value in the model description (`"exact"`).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// The methods of [`Scalar`] that reach a variable's accessor, for the type of [`Access`] and
/// [`Elements`] variant `$variant`: the same for every type but Boolean (an `fmi2Boolean` is
/// converted).
macro_rules! table_access {
    ($variant:ident) => {
        fn read<S>(access: &Access<S>, slave: &S) -> Option<Self> {
            match access {
                Access::$variant { get, .. } => Some(get(slave)),
                _ => None,
            }
        }
        fn write<S>(access: &Access<S>, slave: &mut S, value: Self) -> bool {
            match access {
                Access::$variant { set: Some(set), .. } => {
                    set(slave, value);
                    true
                }
                _ => false,
            }
        }
        fn read_array<'a, S>(access: &Access<S>, slave: &'a S) -> Option<&'a [Self]> {
            match access {
                Access::Array { get: Elements::$variant(get), .. } => Some(get(slave)),
                _ => None,
            }
        }
        fn write_array<S>(access: &Access<S>, slave: &mut S, values: &[Self]) -> bool {
            match access {
                Access::Array { set: Some(SetElements::$variant(set)), .. } => {
                    set(slave, values);
                    true
                }
                _ => false,
            }
        }
    };
}

/// A scalar type's builder `$ctor` (read-only) and `$setter`, which makes such a variable
/// settable and panics on a variable of another type; in `impl<S> Var<S>`.
macro_rules! scalar_builders {
    ($(#[$ctor_doc:meta])* $ctor:ident, $(#[$setter_doc:meta])* $setter:ident, $variant:ident($t:ty)) => {
        $(#[$ctor_doc])*
        pub const fn $ctor(name: &'static str, causality: Causality, get: fn(&S) -> $t) -> Self {
            Self::new(name, causality, Access::$variant { get, set: None })
        }

        $(#[$setter_doc])*
        pub const fn $setter(self, f: fn(&mut S, $t)) -> Self {
            match self.access {
                Access::$variant { get, .. } => {
                    Self { access: Access::$variant { get, set: Some(f) }, ..self }.with_settable_states()
                }
                _ => panic!(concat!(stringify!($setter), " on a variable that is not ", stringify!($variant))),
            }
        }
    };
}

macro_rules! define_access {
    ($(($variant:ident, $t:ty, $ctor:ident, $setter:ident, $tag:literal, $name:literal, $get:ident, $set:ident)),* $(,)?) => {
        /// An array variable's getter ([`Var::array`]), by element type: the elements in
        /// row-major order, as many as its dimensions make now.
        #[derive(Debug)]
        pub enum Elements<S> {
            /// `Float64` elements.
            Real(fn(&S) -> &[f64]),
            /// `Int32` elements.
            Integer(fn(&S) -> &[i32]),
            $(
                #[doc = concat!("`", $name, "` elements.")]
                $variant(fn(&S) -> &[$t]),
            )*
        }

        /// An array variable's setter ([`Var::set_array`]): it receives as many elements as the
        /// getter returns (the layer checks the count, finiteness and bounds first).
        #[derive(Debug)]
        pub enum SetElements<S> {
            /// `Float64` elements.
            Real(fn(&mut S, &[f64])),
            /// `Int32` elements.
            Integer(fn(&mut S, &[i32])),
            $(
                #[doc = concat!("`", $name, "` elements.")]
                $variant(fn(&mut S, &[$t])),
            )*
        }

        // By hand: a derive would ask `S: Copy`, and only the function pointers are copied.
        impl<S> Clone for Elements<S> {
            fn clone(&self) -> Self {
                *self
            }
        }
        impl<S> Copy for Elements<S> {}
        impl<S> Clone for SetElements<S> {
            fn clone(&self) -> Self {
                *self
            }
        }
        impl<S> Copy for SetElements<S> {}

        impl<S> Elements<S> {
            /// The element type.
            pub const fn var_type(&self) -> VarType {
                match self {
                    Self::Real(_) => VarType::Real,
                    Self::Integer(_) => VarType::Integer,
                    $(Self::$variant(_) => VarType::$variant,)*
                }
            }

            /// The elements now, as an FMU state stores them.
            fn values(&self, slave: &S) -> Vec<Value> {
                match self {
                    Self::Real(get) => get(slave).iter().map(|&v| Value::Real(v)).collect(),
                    Self::Integer(get) => get(slave).iter().map(|&v| Value::Integer(v)).collect(),
                    $(Self::$variant(get) => get(slave).iter().map(|&v| Value::$variant(v)).collect(),)*
                }
            }

            /// The number of elements now.
            pub(crate) fn len(&self, slave: &S) -> usize {
                match self {
                    Self::Real(get) => get(slave).len(),
                    Self::Integer(get) => get(slave).len(),
                    $(Self::$variant(get) => get(slave).len(),)*
                }
            }

            /// The start value as the XML writes it: the elements, separated by spaces.
            fn start_text(&self, slave: &S) -> String {
                let texts: Vec<String> = match self {
                    Self::Real(get) => get(slave).iter().map(|&v| format_real(v)).collect(),
                    Self::Integer(get) => get(slave).iter().map(|v| v.to_string()).collect(),
                    $(Self::$variant(get) => get(slave).iter().map(|&v| XmlText::xml_text(v)).collect(),)*
                };
                texts.join(" ")
            }
        }

        impl<S> SetElements<S> {
            /// The element type.
            pub const fn var_type(&self) -> VarType {
                match self {
                    Self::Real(_) => VarType::Real,
                    Self::Integer(_) => VarType::Integer,
                    $(Self::$variant(_) => VarType::$variant,)*
                }
            }

            /// Writes stored elements if every one has the element type; whether it did.
            fn write_values(&self, slave: &mut S, values: &[Value]) -> bool {
                match self {
                    Self::Real(set) => collect(values, |v| if let Value::Real(x) = *v { Some(x) } else { None }).map(|xs| set(slave, &xs)).is_some(),
                    Self::Integer(set) => collect(values, |v| if let Value::Integer(x) = *v { Some(x) } else { None }).map(|xs| set(slave, &xs)).is_some(),
                    $(Self::$variant(set) => collect(values, |v| if let Value::$variant(x) = *v { Some(x) } else { None }).map(|xs| set(slave, &xs)).is_some(),)*
                }
            }
        }

        #[derive(Debug)]
        pub(crate) enum Access<S> {
            /// An array of a numeric type (FMI 3.0 only).
            Array { get: Elements<S>, set: Option<SetElements<S>> },
            Real { get: fn(&S) -> f64, set: Option<fn(&mut S, f64)> },
            Integer { get: fn(&S) -> i32, set: Option<fn(&mut S, i32)> },
            Boolean { get: fn(&S) -> bool, set: Option<fn(&mut S, bool)> },
            String { get: fn(&S) -> &str, set: Option<fn(&mut S, &str)> },
            Enumeration { get: fn(&S) -> i64, set: Option<fn(&mut S, i64)>, of: &'static EnumerationType },
            Binary { get: fn(&S) -> &[u8], set: Option<fn(&mut S, &[u8])> },
            $($variant { get: fn(&S) -> $t, set: Option<fn(&mut S, $t)> },)*
        }

        impl<S> Var<S> {
            $(
                scalar_builders! {
                    #[doc = concat!("An FMI 3.0 `", $name, "` variable (FMI 3.0 only: not in the FMI 2.0 description); read-only until [`Var::", stringify!($setter), "`].")]
                    $ctor,
                    #[doc = concat!("Makes a `", $name, "` variable settable. Panics on another type, as [`Var::set_real`].")]
                    $setter,
                    $variant($t)
                }
            )*

            /// The type, fixed by the builder ([`Var::real`], [`Var::integer`], [`Var::boolean`],
            /// [`Var::float32`] and the other FMI 3.0 ones).
            pub const fn var_type(&self) -> VarType {
                match self.access {
                    Access::Real { .. } => VarType::Real,
                    Access::Integer { .. } => VarType::Integer,
                    Access::Boolean { .. } => VarType::Boolean,
                    Access::String { .. } => VarType::String,
                    Access::Enumeration { .. } => VarType::Enumeration,
                    Access::Binary { .. } => VarType::Binary,
                    Access::Array { get, .. } => get.var_type(),
                    $(Access::$variant { .. } => VarType::$variant,)*
                }
            }

            /// Whether the variable has a setter.
            const fn has_setter(&self) -> bool {
                match self.access {
                    Access::Real { set, .. } => set.is_some(),
                    Access::Integer { set, .. } => set.is_some(),
                    Access::Boolean { set, .. } => set.is_some(),
                    Access::String { set, .. } => set.is_some(),
                    Access::Enumeration { set, .. } => set.is_some(),
                    Access::Binary { set, .. } => set.is_some(),
                    Access::Array { set, .. } => set.is_some(),
                    $(Access::$variant { set, .. } => set.is_some(),)*
                }
            }

            /// The current value, as an FMU state stores it.
            pub(crate) fn value(&self, slave: &S) -> Value {
                match self.access {
                    Access::Real { get, .. } => Value::Real(get(slave)),
                    Access::Integer { get, .. } => Value::Integer(get(slave)),
                    Access::Boolean { get, .. } => Value::Boolean(get(slave)),
                    Access::String { get, .. } => Value::String(get(slave).to_owned()),
                    Access::Enumeration { get, .. } => Value::Int64(get(slave)),
                    Access::Binary { get, .. } => Value::Binary(get(slave).to_vec()),
                    Access::Array { get, .. } => Value::Array(get.values(slave)),
                    $(Access::$variant { get, .. } => Value::$variant(get(slave)),)*
                }
            }

            /// Writes `value` if it has the variable's type and the variable a setter (the value
            /// itself checked by the caller); whether it did.
            fn write_value(&self, slave: &mut S, value: &Value) -> bool {
                match (&self.access, value) {
                    (Access::Real { set: Some(set), .. }, &Value::Real(v)) => set(slave, v),
                    (Access::Integer { set: Some(set), .. }, &Value::Integer(v)) => set(slave, v),
                    (Access::Boolean { set: Some(set), .. }, &Value::Boolean(v)) => set(slave, v),
                    (Access::String { set: Some(set), .. }, Value::String(v)) => set(slave, v),
                    (Access::Enumeration { set: Some(set), of, .. }, &Value::Int64(v)) if of.has(v) => set(slave, v),
                    (Access::Binary { set: Some(set), .. }, Value::Binary(v)) => set(slave, v),
                    (Access::Array { set: Some(set), get }, Value::Array(v)) => {
                        return v.len() == get.len(slave) && set.write_values(slave, v);
                    }
                    $((Access::$variant { set: Some(set), .. }, &Value::$variant(v)) => set(slave, v),)*
                    _ => return false,
                }
                true
            }

            /// The start value as it is written in XML, read from a fresh slave.
            pub(crate) fn start_text(&self, slave: &S) -> String {
                match self.access {
                    Access::Real { get, .. } => format_real(get(slave)),
                    Access::Integer { get, .. } => get(slave).to_string(),
                    Access::Boolean { get, .. } => get(slave).to_string(),
                    Access::String { get, .. } => get(slave).to_owned(),
                    Access::Enumeration { get, .. } => get(slave).to_string(),
                    // FMI 3.0 writes a Binary's start as hexadecimal digits.
                    Access::Binary { get, .. } => get(slave).iter().map(|b| format!("{b:02x}")).collect(),
                    Access::Array { get, .. } => get.start_text(slave),
                    $(Access::$variant { get, .. } => XmlText::xml_text(get(slave)),)*
                }
            }
        }

        $(
            impl Scalar for $t {
                const TYPE: VarType = VarType::$variant;
                table_access!($variant);
                fn reject(self) -> Option<&'static str> {
                    (!self.is_valid()).then_some("a Float32 value must be finite")
                }
                #[allow(clippy::cast_lossless, clippy::cast_precision_loss, reason = "a bound check: i64 and u64 beyond 2^53 compare rounded")]
                fn number(self) -> Option<f64> {
                    Some(self as f64)
                }
                #[inline]
                #[allow(clippy::cast_lossless, clippy::cast_precision_loss, reason = "finite for every integer type")]
                fn is_valid(self) -> bool {
                    (self as f64).abs() <= f64::MAX
                }
                // FMI 3.0 gets and sets Enumerations as Int64s: only that type converts.
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, clippy::cast_precision_loss, clippy::cast_lossless, reason = "Int64 to Int64")]
                fn from_enumeration(value: i64) -> Option<Self> {
                    matches!(VarType::$variant, VarType::Int64).then(|| value as $t)
                }
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, clippy::cast_possible_wrap, reason = "Int64 to Int64")]
                fn to_enumeration(self) -> Option<i64> {
                    matches!(VarType::$variant, VarType::Int64).then(|| self as i64)
                }
            }
        )*
    };
}
with_fmi3_numeric_types!(define_access);

/// Collects stored values of one type, `None` if one has another.
fn collect<T>(values: &[Value], of: impl Fn(&Value) -> Option<T>) -> Option<Vec<T>> {
    values.iter().map(of).collect()
}

/// One declared variable, built with const builder methods so a table can be a `static`.
pub struct Var<S> {
    name: &'static str,
    /// An array's dimensions ([`Var::array`]); empty for a scalar.
    dimensions: &'static [Dimension],
    causality: Causality,
    variability: Option<Variability>,
    initial: Option<Initial>,
    unit: Option<&'static str>,
    description: Option<&'static str>,
    depends_on: &'static [&'static str],
    min: Option<f64>,
    max: Option<f64>,
    reinit: bool,
    pub(crate) access: Access<S>,
    /// The states in which the importer may set it: [`Var::settable_in`] for every state,
    /// computed once when the table is built, so the check on every set is one bit test.
    settable_states: u16,
}

impl<S> Var<S> {
    const fn new(name: &'static str, causality: Causality, access: Access<S>) -> Self {
        Self {
            name,
            dimensions: &[],
            causality,
            variability: None,
            initial: None,
            unit: None,
            description: None,
            depends_on: &[],
            min: None,
            max: None,
            reinit: false,
            access,
            settable_states: 0,
        }
        .with_settable_states()
    }

    const fn with_settable_states(self) -> Self {
        let mut mask = 0;
        let mut i = 0;
        while i < State::ALL.len() {
            if self.settable_in(State::ALL[i]) {
                mask |= State::ALL[i].bit();
            }
            i += 1;
        }
        Self { settable_states: mask, ..self }
    }

    /// Whether the importer may set this variable in `state` (the function itself being
    /// allowed there): after initialization only inputs and tunable parameters (FMI 2.0.4 §4.5,
    /// §3.2.3), and in Continuous-Time Mode only continuous inputs.
    const fn settable_in(&self, state: State) -> bool {
        let input = matches!(self.causality, Causality::Input);
        let structural = matches!(self.causality, Causality::StructuralParameter);
        let variability = self.get_variability();
        self.is_settable()
            && match state {
                // FMI 3.0 §3.2: structural parameters in Configuration Mode, and only there.
                State::ConfigurationMode => structural,
                _ if structural => false,
                State::StepComplete | State::EventMode | State::ClockActivationMode => {
                    input || matches!(variability, Variability::Tunable)
                }
                State::ContinuousTimeMode => input && matches!(variability, Variability::Continuous),
                _ => true,
            }
    }

    /// The states in which the importer may set it, as bits of [`State::bit`].
    pub(crate) const fn settable_states(&self) -> u16 {
        self.settable_states
    }

    #[inline]
    pub(crate) const fn is_settable_now(&self, state: State) -> bool {
        self.settable_states & state.bit() != 0
    }

    scalar_builders! {
        /// A Real variable named `name`, read by `get`; read-only until [`Var::set_real`].
        real,
        /// Makes a Real variable settable. Panics (at compile time in a `static`) on another type.
        set_real,
        Real(f64)
    }

    scalar_builders! {
        /// An Integer variable; read-only until [`Var::set_integer`].
        integer,
        /// Makes an Integer variable settable. Panics on another type, as [`Var::set_real`].
        set_integer,
        Integer(i32)
    }

    scalar_builders! {
        /// A Boolean variable; read-only until [`Var::set_boolean`].
        boolean,
        /// Makes a Boolean variable settable. Panics on another type, as [`Var::set_real`].
        set_boolean,
        Boolean(bool)
    }

    scalar_builders! {
        /// A String variable (UTF-8 text; as a C string it may hold no NUL); read-only until
        /// [`Var::set_string`].
        string,
        /// Makes a String variable settable. Panics on another type, as [`Var::set_real`].
        set_string,
        String(&str)
    }

    /// An Enumeration variable of type `of`, whose value is an item's; read-only until
    /// [`Var::set_enumeration`]. The importer gets and sets it as FMI 2.0's Integer (so the
    /// items' values must fit an `i32`) and FMI 3.0's Int64; a value that is no item's is refused.
    pub const fn enumeration(
        name: &'static str,
        causality: Causality,
        of: &'static EnumerationType,
        get: fn(&S) -> i64,
    ) -> Self {
        Self::new(name, causality, Access::Enumeration { get, set: None, of })
    }

    /// Makes an Enumeration variable settable. Panics on another type, as [`Var::set_real`].
    pub const fn set_enumeration(self, f: fn(&mut S, i64)) -> Self {
        match self.access {
            Access::Enumeration { get, of, .. } => {
                Self { access: Access::Enumeration { get, set: Some(f), of }, ..self }.with_settable_states()
            }
            _ => panic!("set_enumeration on a variable that is not Enumeration"),
        }
    }

    /// An Enumeration variable's type.
    pub const fn enumeration_type(&self) -> Option<&'static EnumerationType> {
        match self.access {
            Access::Enumeration { of, .. } => Some(of),
            _ => None,
        }
    }

    /// An Enumeration variable's value.
    pub(crate) fn enumeration_value(&self, slave: &S) -> Option<i64> {
        match self.access {
            Access::Enumeration { get, .. } => Some(get(slave)),
            _ => None,
        }
    }

    /// Sets an Enumeration variable to `value` if it is one of its items'; whether it did.
    pub(crate) fn set_enumeration_value(&self, slave: &mut S, value: i64) -> bool {
        match self.access {
            Access::Enumeration { set: Some(set), of, .. } if of.has(value) => {
                set(slave, value);
                true
            }
            _ => false,
        }
    }

    scalar_builders! {
        /// A Binary variable (bytes; FMI 3.0 only, not in the FMI 2.0 description); read-only until
        /// [`Var::set_binary`].
        binary,
        /// Makes a Binary variable settable. Panics on another type, as [`Var::set_real`].
        set_binary,
        Binary(&[u8])
    }

    /// An FMI 3.0 array (FMI 3.0 only: not in the FMI 2.0 description) of `dimensions` (at least
    /// one) whose elements `get` returns in row-major order; read-only until
    /// [`Var::set_array`]. Its count is the product of the dimensions, and the getter must return
    /// that many (a model whose getter disagrees gets an error at the call). The start value is
    /// the elements of a fresh model.
    pub const fn array(
        name: &'static str,
        causality: Causality,
        dimensions: &'static [Dimension],
        get: Elements<S>,
    ) -> Self {
        assert!(!dimensions.is_empty(), "an array has at least one dimension");
        Self { dimensions, ..Self::new(name, causality, Access::Array { get, set: None }) }
    }

    /// Makes an array settable, with a setter of its element type. Panics (at compile time in a
    /// `static`) on a scalar or another element type.
    pub const fn set_array(self, set: SetElements<S>) -> Self {
        match self.access {
            Access::Array { get, .. } if get.var_type() as u8 == set.var_type() as u8 => {
                Self { access: Access::Array { get, set: Some(set) }, ..self }.with_settable_states()
            }
            _ => panic!("set_array on a variable that is not an array of the setter's element type"),
        }
    }

    /// An array's dimensions (empty for a scalar).
    pub const fn dimensions(&self) -> &'static [Dimension] {
        self.dimensions
    }

    /// Whether it is an array ([`Var::array`]).
    pub const fn is_array(&self) -> bool {
        matches!(self.access, Access::Array { .. })
    }

    /// Whether the FMI 2.0 description declares it: its type is one FMI 2.0 has, and it is
    /// neither an array nor a structural parameter (FMI 3.0's alone).
    pub const fn in_fmi2(&self) -> bool {
        self.var_type().in_fmi2() && !self.is_array() && !matches!(self.causality, Causality::StructuralParameter)
    }

    /// An array's element count now: the product of its dimensions, each a fixed size or a
    /// structural parameter's value in `vars`; checked against what its getter returns.
    pub(crate) fn element_count(&self, vars: &[Var<S>], slave: &S) -> Result<usize, String> {
        let Access::Array { get, .. } = &self.access else { return Ok(1) };
        let mut count: u64 = 1;
        for dimension in self.dimensions {
            let size = match *dimension {
                Dimension::Fixed(n) => n,
                Dimension::Of(name) => match vars.iter().find(|v| v.name == name).map(|v| v.value(slave)) {
                    Some(Value::UInt64(n)) => n,
                    _ => return Err(format!("array {}: dimension {name} is not a UInt64 of the table", self.name)),
                },
            };
            count = count.saturating_mul(size);
        }
        let returned = get.len(slave);
        if u64::try_from(returned).ok() != Some(count) {
            return Err(format!(
                "array {} has {returned} elements, but its dimensions make {count} (the model's getter and its \
                 structural parameters disagree)",
                self.name
            ));
        }
        Ok(returned)
    }

    /// A Binary variable's bytes (none for another type).
    pub(crate) fn bytes<'a>(&self, slave: &'a S) -> &'a [u8] {
        match self.access {
            Access::Binary { get, .. } => get(slave),
            _ => &[],
        }
    }

    /// Sets a Binary variable through its setter, if it has one.
    pub(crate) fn set_bytes(&self, slave: &mut S, bytes: &[u8]) {
        if let Access::Binary { set: Some(set), .. } = self.access {
            set(slave, bytes);
        }
    }

    /// A String variable's text (empty for another type).
    pub(crate) fn text<'a>(&self, slave: &'a S) -> &'a str {
        match self.access {
            Access::String { get, .. } => get(slave),
            _ => "",
        }
    }

    /// Sets a String variable through its setter, if it has one.
    pub(crate) fn set_text(&self, slave: &mut S, text: &str) {
        if let Access::String { set: Some(set), .. } = self.access {
            set(slave, text);
        }
    }

    /// The `unit` (e.g. `"m/s2"`), declared in `<UnitDefinitions>`; SI units the layer knows
    /// get their `<BaseUnit>` exponents. Part of the GUID.
    pub const fn unit(self, unit: &'static str) -> Self {
        Self { unit: Some(unit), ..self }
    }

    /// The variable's `description` in the model description.
    pub const fn describe(self, text: &'static str) -> Self {
        Self { description: Some(text), ..self }
    }

    /// Overrides the default variability ([`Var::get_variability`]).
    pub const fn variability(self, v: Variability) -> Self {
        Self { variability: Some(v), ..self }.with_settable_states()
    }

    /// Overrides the default `initial` ([`Var::get_initial`]); written only if it differs.
    pub const fn initial(self, i: Initial) -> Self {
        Self { initial: Some(i), ..self }.with_settable_states()
    }

    /// The knowns (by name) this unknown depends on, written as its `dependencies` in
    /// `<ModelStructure>`: for an output, the inputs it depends on directly at the same
    /// communication point; for a calculated parameter, the inputs and `initial="exact"`
    /// variables (parameters) it is computed from in Initialization Mode.
    pub const fn depends_on(self, knowns: &'static [&'static str]) -> Self {
        Self { depends_on: knowns, ..self }
    }

    /// The declared `min`: written to the XML, and a set (or a restored FMU state) below it is
    /// refused with `fmi2Error`.
    pub const fn min(self, v: f64) -> Self {
        Self { min: Some(v), ..self }
    }

    /// The declared `max`, checked as [`Var::min`].
    pub const fn max(self, v: f64) -> Self {
        Self { max: Some(v), ..self }
    }

    /// Marks a continuous state that the model may change at an event (`reinit="true"`: a
    /// bouncing ball's velocity), for Model Exchange's importer.
    pub const fn reinit(self) -> Self {
        Self { reinit: true, ..self }
    }

    /// Whether [`Var::reinit`] marked it.
    pub const fn is_reinit(&self) -> bool {
        self.reinit
    }

    /// The name, unique in the table.
    pub const fn name(&self) -> &'static str {
        self.name
    }

    /// The causality it was built with.
    pub const fn causality(&self) -> Causality {
        self.causality
    }

    /// The declared variability, or the FMI default for this causality and type.
    pub const fn get_variability(&self) -> Variability {
        match (self.variability, self.causality) {
            (Some(v), _) => v,
            (None, Causality::Parameter | Causality::StructuralParameter | Causality::CalculatedParameter) => {
                Variability::Fixed
            }
            (None, _) => match self.var_type() {
                VarType::Real | VarType::Float32 => Variability::Continuous,
                _ => Variability::Discrete,
            },
        }
    }

    /// The declared `initial`, or the FMI 2.0 default (table in §2.2.7); `None` for inputs,
    /// which have no `initial` attribute.
    pub const fn get_initial(&self) -> Option<Initial> {
        if let Some(i) = self.initial {
            return Some(i);
        }
        Self::default_initial(self.causality, self.get_variability())
    }

    const fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
        use Causality as C;
        match (causality, variability) {
            (C::Input | C::Independent, _) => None,
            (_, Variability::Constant) | (C::Parameter | C::StructuralParameter, _) => Some(Initial::Exact),
            _ => Some(Initial::Calculated),
        }
    }

    /// Whether `initial` differs from the default and therefore must be written.
    pub(crate) fn initial_is_explicit(&self) -> bool {
        self.initial.is_some() && self.initial != Self::default_initial(self.causality, self.get_variability())
    }

    /// The declared unit, if any.
    pub const fn get_unit(&self) -> Option<&'static str> {
        self.unit
    }

    /// The declared description, if any.
    pub const fn description(&self) -> Option<&'static str> {
        self.description
    }

    /// The names given to [`Var::depends_on`].
    pub const fn dependencies(&self) -> &'static [&'static str] {
        self.depends_on
    }

    /// The declared `min`, if any.
    pub const fn get_min(&self) -> Option<f64> {
        self.min
    }

    /// The declared `max`, if any.
    pub const fn get_max(&self) -> Option<f64> {
        self.max
    }

    /// Whether it declares a `min` or a `max`: its sets then take the checked path, which
    /// refuses a value outside them.
    pub(crate) const fn is_bounded(&self) -> bool {
        self.min.is_some() || self.max.is_some()
    }

    /// Why `value` cannot be this variable's value: it is outside the declared `min`..`max`.
    pub(crate) fn out_of_range(&self, value: f64) -> Option<String> {
        let below = self.min.is_some_and(|min| value < min);
        let above = self.max.is_some_and(|max| value > max);
        (below || above).then(|| {
            let bound = |b: Option<f64>, none: &str| b.map_or_else(|| none.to_owned(), format_real);
            format!("{value} is outside its declared range [{}, {}]", bound(self.min, "-INF"), bound(self.max, "INF"))
        })
    }

    /// FMI rule: a start value is written for inputs and for `initial` exact/approx.
    pub fn has_start(&self) -> bool {
        self.causality == Causality::Input || matches!(self.get_initial(), Some(Initial::Exact | Initial::Approx))
    }

    /// Whether the importer may ever set this variable: it has a setter, is not constant, and
    /// is a parameter or an input, or an output or local with an explicit `initial` exact or
    /// approx (a start value the importer may change before initialization ends, FMI 2.0.4
    /// §3.2.3: a state's initial value).
    pub const fn is_settable(&self) -> bool {
        self.has_setter()
            && (matches!(self.causality, Causality::Parameter | Causality::StructuralParameter | Causality::Input)
                || self.has_initial_value())
            && !matches!(self.get_variability(), Variability::Constant)
    }

    /// Whether it is an output or local, not constant, with an `initial` exact or approx
    /// declared: a start value the importer may set before initialization ends.
    pub(crate) const fn has_initial_value(&self) -> bool {
        matches!(self.causality, Causality::Output | Causality::Local)
            && matches!(self.initial, Some(Initial::Exact | Initial::Approx))
            && !matches!(self.get_variability(), Variability::Constant)
    }

    /// Writes a value read from an FMU state: the type must match and Reals must be finite,
    /// as for `fmi2SetReal`.
    pub(crate) fn restore(&self, slave: &mut S, value: Value) -> Result<(), String> {
        let elements = match &value {
            Value::Array(elements) => elements.as_slice(),
            scalar => std::slice::from_ref(scalar),
        };
        for value in elements {
            if let Some(why) = value.number().filter(|v| v.is_finite()).and_then(|v| self.out_of_range(v)) {
                return Err(format!("variable {} is stored as {why}", self.name));
            }
            if value.number().is_some_and(|v| !v.is_finite()) {
                return Err(format!("variable {} is stored as {value}, which is not finite", self.name));
            }
        }
        if !self.write_value(slave, &value) {
            return Err(format!(
                "variable {} is stored as {} = {value}, but it is a settable {}",
                self.name,
                value.type_name(),
                self.var_type().fmi3_name()
            ));
        }
        Ok(())
    }

    /// Checks the causality × variability × initial combination and the type rules of FMI 2.0.
    pub(crate) fn check(&self) -> Result<(), String> {
        use Causality as C;
        use Variability as V;
        let (c, v) = (self.causality, self.get_variability());
        if c == C::Independent {
            return if self.var_type() != VarType::Real || self.is_array() || v != V::Continuous {
                Err("the independent variable must be a continuous Real".into())
            } else if self.has_setter() || self.initial.is_some() || self.min.is_some() || self.max.is_some() {
                Err("the independent variable has no setter, initial, min or max".into())
            } else if !self.depends_on.is_empty() {
                Err("the independent variable depends on nothing".into())
            } else {
                Ok(())
            };
        }
        if c == C::StructuralParameter && v != V::Fixed {
            return Err("a structural parameter is fixed (a tunable one needs Reconfiguration Mode, which this layer does not offer)".into());
        }
        let legal_pair = match v {
            V::Constant => matches!(c, C::Output | C::Local),
            V::Fixed | V::Tunable => {
                matches!(c, C::Parameter | C::StructuralParameter | C::CalculatedParameter | C::Local)
            }
            V::Discrete | V::Continuous => matches!(c, C::Input | C::Output | C::Local),
        };
        if !legal_pair {
            return Err(format!("causality {} with variability {} is not allowed", c.as_str(), v.as_str()));
        }
        if matches!(self.var_type(), VarType::Boolean | VarType::String | VarType::Enumeration | VarType::Binary)
            && (self.min.is_some() || self.max.is_some())
        {
            return Err("min and max are for numbers (an Enumeration's range is its items)".into());
        }
        if let Some(of) = self.enumeration_type() {
            if of.items.is_empty() || of.items.iter().any(|item| i32::try_from(item.value).is_err()) {
                return Err(format!("enumeration {} needs items, with values that fit FMI 2.0's Integer", of.name));
            }
        }
        if v == V::Continuous && !self.var_type().is_float() {
            return Err("only floating-point variables (Real, Float32) can be continuous".into());
        }
        let legal_initial = match (c, self.initial) {
            (_, None) => true,
            (C::Input, Some(_)) => false,
            (C::Parameter | C::StructuralParameter, Some(i)) => i == Initial::Exact,
            (_, Some(i)) if v == V::Constant => i == Initial::Exact,
            (C::CalculatedParameter, Some(i)) => i != Initial::Exact,
            (C::Local, Some(i)) if v != V::Continuous && v != V::Discrete => i != Initial::Exact,
            _ => true,
        };
        if !legal_initial {
            let i = self.initial.map_or("", Initial::as_str);
            return Err(format!(
                "initial {i} is not allowed for causality {} and variability {}",
                c.as_str(),
                v.as_str()
            ));
        }
        if !self.depends_on.is_empty() && !matches!(c, C::Output | C::CalculatedParameter | C::Local) {
            return Err("depends_on is only meaningful for outputs, state derivatives and calculated parameters".into());
        }
        Ok(())
    }
}

impl<S> fmt::Debug for Var<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Var")
            .field("name", &self.name)
            .field("type", &self.var_type())
            .field("causality", &self.causality)
            .field("variability", &self.get_variability())
            .field("unit", &self.unit)
            .finish_non_exhaustive()
    }
}

/// The most continuous states the table-driven Model Exchange defaults of [`crate::Model`] serve.
pub(crate) const MAX_TABLE_STATES: usize = 64;

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The index in `vars` of each continuous state of `states` (with `derivative`: of each state's
/// derivative), in state-vector order; evaluated at compile time by the defaults of
/// [`crate::Model::continuous_states`] and its siblings.
pub(crate) const fn state_slots<S>(
    vars: &[Var<S>],
    states: &[(&str, &str)],
    derivative: bool,
) -> [usize; MAX_TABLE_STATES] {
    assert!(states.len() <= MAX_TABLE_STATES, "more than 64 continuous states: implement Model's state methods");
    let mut slots = [usize::MAX; MAX_TABLE_STATES];
    let mut i = 0;
    while i < states.len() {
        let name = if derivative { states[i].1 } else { states[i].0 };
        let mut j = 0;
        while j < vars.len() && !same(vars[j].name, name) {
            j += 1;
        }
        assert!(j < vars.len(), "Model::CONTINUOUS_STATES names a variable that is not in the table");
        slots[i] = j;
        i += 1;
    }
    slots
}

/// Whether some index `$i` below `$n` meets `$condition`: a loop, for the `const fn`s on tables
/// and their states, where iterators are not available.
macro_rules! any_index {
    ($n:expr, |$i:ident| $condition:expr) => {{
        let n = $n;
        let mut $i = 0;
        while $i < n && !$condition {
            $i += 1;
        }
        $i < n
    }};
}

/// Whether every continuous state of `states` has a Real setter in `vars` (an array one's for
/// an array).
pub(crate) const fn states_settable<S>(vars: &[Var<S>], states: &[(&str, &str)]) -> bool {
    let slots = state_slots(vars, states, false);
    !any_index!(states.len(), |i| !matches!(
        vars[slots[i]].access,
        Access::Real { set: Some(_), .. } | Access::Array { set: Some(SetElements::Real(_)), .. }
    ))
}

/// Whether a continuous state of `states` is an array.
pub(crate) const fn states_have_arrays<S>(vars: &[Var<S>], states: &[(&str, &str)]) -> bool {
    let slots = state_slots(vars, states, false);
    any_index!(states.len(), |i| vars[slots[i]].is_array())
}

/// The values of the variables at `slots` into `x` in turn, an array's elements in row-major
/// order (the layer sized `x` by [`crate::Model::continuous_state_count`]).
pub(crate) fn read_states<S>(vars: &[Var<S>], slots: &[usize], slave: &S, x: &mut [f64]) {
    let mut at = 0;
    for &slot in slots {
        let var = &vars[slot];
        let values = f64::read_array(&var.access, slave).unwrap_or(&[]);
        let n = if var.is_array() { values.len() } else { 1 };
        let Some(out) = x.get_mut(at..at + n) else { return };
        if var.is_array() {
            out.copy_from_slice(values);
        } else {
            out[0] = var.real_value(slave);
        }
        at += n;
    }
}

/// Sets the variables at `slots` from `x`, laid out as [`read_states`].
pub(crate) fn write_states<S>(vars: &[Var<S>], slots: &[usize], slave: &mut S, x: &[f64]) {
    let mut at = 0;
    for &slot in slots {
        let var = &vars[slot];
        let n = if var.is_array() { f64::read_array(&var.access, slave).map_or(0, <[f64]>::len) } else { 1 };
        let Some(values) = x.get(at..at + n) else { return };
        if var.is_array() {
            f64::write_array(&var.access, slave, values);
        } else {
            var.set_real_value(slave, values[0]);
        }
        at += n;
    }
}

impl<S> Var<S> {
    /// A Real variable's value (NaN for another type: the table check makes states Real).
    #[inline]
    pub(crate) fn real_value(&self, slave: &S) -> f64 {
        f64::read(&self.access, slave).unwrap_or(f64::NAN)
    }

    /// Sets a Real variable through its setter, if it has one.
    #[inline]
    pub(crate) fn set_real_value(&self, slave: &mut S, value: f64) {
        f64::write(&self.access, slave, value);
    }
}

/// Whether the table has a structural parameter (then FMI 3.0's Configuration Mode is offered).
pub(crate) const fn has_structural_parameters<S>(vars: &[Var<S>]) -> bool {
    any_index!(vars.len(), |i| matches!(vars[i].causality, Causality::StructuralParameter))
}

/// Whether the table has an array ([`Var::array`]): then an FMI 3.0 get or set counts values,
/// not value references.
pub(crate) const fn has_arrays<S>(vars: &[Var<S>]) -> bool {
    any_index!(vars.len(), |i| vars[i].is_array())
}

/// Whether the table declares its independent variable ([`Causality::Independent`]): then both
/// standards number it and the others by their index, and FMI 3.0 adds no `time`.
pub(crate) const fn declares_time<S>(vars: &[Var<S>]) -> bool {
    any_index!(vars.len(), |i| matches!(vars[i].causality, Causality::Independent))
}

/// A value as the XML writes it (a start value).
trait XmlText {
    fn xml_text(self) -> String;
}

impl XmlText for f32 {
    fn xml_text(self) -> String {
        format_float32(self)
    }
}

macro_rules! integer_xml_text {
    ($($t:ty),*) => { $(impl XmlText for $t { fn xml_text(self) -> String { self.to_string() } })* };
}
integer_xml_text!(i8, u8, i16, u16, u32, i64, u64);

/// The shortest round-trip text of `$x`, a float of type `$t`, with XML's special values;
/// exponent notation outside [1e-5, 1e16) (in `$t`'s own precision).
macro_rules! float_text {
    ($x:ident: $t:ident) => {
        match $x {
            $t::INFINITY => "INF".into(),
            $t::NEG_INFINITY => "-INF".into(),
            _ if $x.is_nan() => "NaN".into(),
            _ if $x != 0.0 && !(1e-5..1e16).contains(&$x.abs()) => format!("{:e}", $x),
            _ => format!("{}", $x),
        }
    };
}

/// Shortest round-trip text of an `xs:float`, as [`format_real`] writes an `xs:double`.
pub(crate) fn format_float32(x: f32) -> String {
    float_text!(x: f32)
}

/// Shortest round-trip text of an `xs:double`: `0.001`, `420`, `8.2`, `1e-9`, `INF`.
pub(crate) fn format_real(x: f64) -> String {
    float_text!(x: f64)
}

/// Type-directed access used by the generic get/set code of the instance.
pub(crate) trait Scalar: Copy {
    const TYPE: VarType;
    fn read<S>(access: &Access<S>, slave: &S) -> Option<Self>;
    /// Writes if the variable has this type and a setter; returns whether it did.
    fn write<S>(access: &Access<S>, slave: &mut S, value: Self) -> bool;
    /// An array's elements, if the variable is an array of this type.
    fn read_array<'a, S>(_access: &Access<S>, _slave: &'a S) -> Option<&'a [Self]> {
        None
    }
    /// Writes an array's elements if it is a settable array of this type; whether it did.
    fn write_array<S>(_access: &Access<S>, _slave: &mut S, _values: &[Self]) -> bool {
        false
    }
    /// Why this value cannot be written at all (e.g. NaN), if so.
    fn reject(self) -> Option<&'static str> {
        None
    }
    /// `reject().is_none()` in a compare or two, for the calls' fast paths.
    fn is_valid(self) -> bool {
        true
    }
    /// The value as a number, to compare with a declared `min` and `max` (none for a Boolean).
    fn number(self) -> Option<f64> {
        None
    }
    /// An Enumeration's value as this type, for the type an importer gets Enumerations as (FMI
    /// 2.0's Integer, FMI 3.0's Int64); `None` for the others.
    fn from_enumeration(_value: i64) -> Option<Self> {
        None
    }
    /// This value as an Enumeration's, where [`Scalar::from_enumeration`] converts.
    fn to_enumeration(self) -> Option<i64> {
        None
    }
}

impl Scalar for f64 {
    const TYPE: VarType = VarType::Real;
    table_access!(Real);
    fn reject(self) -> Option<&'static str> {
        (!self.is_valid()).then_some("a Real value must be finite")
    }
    fn number(self) -> Option<f64> {
        Some(self)
    }
    #[inline]
    fn is_valid(self) -> bool {
        // `is_finite()` as one compare (NaN fails it); LLVM lowers `is_finite` to integer bit tests.
        self.abs() <= f64::MAX
    }
}

impl Scalar for i32 {
    const TYPE: VarType = VarType::Integer;
    table_access!(Integer);
    fn number(self) -> Option<f64> {
        Some(f64::from(self))
    }
    fn from_enumeration(value: i64) -> Option<Self> {
        i32::try_from(value).ok()
    }
    fn to_enumeration(self) -> Option<i64> {
        Some(i64::from(self))
    }
}

/// An `fmi2Boolean` as it crosses the C ABI (`int`, nonzero = true).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(transparent)]
pub struct CBool(pub std::ffi::c_int);

impl Scalar for CBool {
    const TYPE: VarType = VarType::Boolean;
    fn read<S>(access: &Access<S>, slave: &S) -> Option<Self> {
        match access {
            Access::Boolean { get, .. } => Some(CBool(get(slave).into())),
            _ => None,
        }
    }
    fn write<S>(access: &Access<S>, slave: &mut S, value: Self) -> bool {
        match access {
            Access::Boolean { set: Some(set), .. } => {
                set(slave, value.0 != 0);
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Causality::*;

    struct M {
        x: f64,
        n: i32,
    }

    /// Written `V::real`, not `Var::real`: the element type cannot reach a closure inside a method chain.
    type V = Var<M>;

    static VARS: [V; 4] = [
        V::real("u", Input, |m| m.x).set_real(|m, v| m.x = v),
        V::real("y", Output, |m| m.x),
        V::real("k", Parameter, |m| m.x).set_real(|m, v| m.x = v),
        V::integer("n", Output, |m| m.n),
    ];

    #[test]
    fn defaults_follow_fmi2_tables() {
        let [u, y, k, n] = &VARS;
        assert_eq!((u.get_variability(), u.get_initial()), (Variability::Continuous, None));
        assert_eq!((y.get_variability(), y.get_initial()), (Variability::Continuous, Some(Initial::Calculated)));
        assert_eq!((k.get_variability(), k.get_initial()), (Variability::Fixed, Some(Initial::Exact)));
        assert_eq!(n.get_variability(), Variability::Discrete);
        assert!(u.has_start() && k.has_start() && !y.has_start());
        assert!(u.is_settable() && k.is_settable() && !y.is_settable());
        assert!(VARS.iter().all(|v| v.check().is_ok()));
    }

    #[test]
    fn illegal_combinations_are_reported() {
        let fixed_input = Var::<M>::real("u", Input, |m| m.x).variability(Variability::Fixed);
        assert!(fixed_input.check().is_err());
        let continuous_int = Var::<M>::integer("n", Output, |m| m.n).variability(Variability::Continuous);
        assert!(continuous_int.check().is_err());
        let approx_param = Var::<M>::real("k", Parameter, |m| m.x).initial(Initial::Approx);
        assert!(approx_param.check().is_err());
        let exact_output = Var::<M>::real("y", Output, |m| m.x).initial(Initial::Exact);
        assert!(exact_output.check().is_ok() && exact_output.has_start() && exact_output.initial_is_explicit());
    }

    #[test]
    fn reals_are_formatted_shortest() {
        let cases = [(0.001, "0.001"), (420.0, "420"), (8.2, "8.2"), (0.0, "0"), (-1.5, "-1.5"), (1e-9, "1e-9")];
        for (x, text) in cases {
            assert_eq!(format_real(x), text);
            assert_eq!(format_real(x).parse::<f64>().ok(), Some(x));
        }
        assert_eq!(format_real(f64::INFINITY), "INF");
    }
}
