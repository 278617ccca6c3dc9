//! The serialized FMU state: versioned, self-describing, portable, checksummed.
//!
//! Every FMU state, in process or on disk, is held in this form, so `fmi2SetFMUstate` and a
//! restore in a fresh process run the same code. All integers and reals are little-endian;
//! there are no pointers, no padding and no Rust layout in it.
//!
//! ```text
//! offset  size  field
//! 0       8     magic: "FMI2SLVS" (a state of an FMI 2.0 instance) or "FMI3SLVS" (FMI 3.0)
//! 8       2     format version (u16), currently 1
//! 10      4     total length in bytes, checksum included (u32)
//! 14      ...   GUID (text), model name (text)
//!               FMI part: instance state (u8: 0 Instantiated, 1 InitializationMode,
//!               2 StepComplete, 3 StepFailed, 4 Terminated, 5 EventMode,
//!               6 ContinuousTimeMode, 7 ClockActivationMode, 8 ConfigurationMode), interface (u8: 0 Co-Simulation,
//!               1 Model Exchange, 2 Co-Simulation with event mode, 3 Scheduled Execution),
//!               startTime (f64), time (f64: the last communication point, or the last
//!               fmi2SetTime); FMI 3.0 only: the next time event (Co-Simulation, Model
//!               Exchange) or the last activation of the clock (Scheduled Execution): f64, NaN if
//!               none, else finite and not before startTime
//!               variables: count (u32), then fields
//!               model state: count (u32), then fields
//! end-4   4     CRC-32 (IEEE 802.3, as zlib) of every byte before it (u32)
//!
//! text   = length (u16) + UTF-8 bytes
//! field  = name (text) + type tag (u8) + value:
//!          'R' f64 (8 bytes), 'I' i32 (4), 'B' bool (1: 0 or 1), 'U' u64 (8, a count),
//!          'S' String (u32 length + UTF-8 bytes); FMI 3.0's other types: 'f' f32 (4), 'b' i8
//!          (1), 'c' u8 (1), 'h' i16 (2), 'H' u16 (2), 'u' u32 (4), 'l' i64 (8, also an
//!          Enumeration's value), 'q' u64 (8), 'y' Binary (u32 length + bytes); 'A' an
//!          array: count (u32), the elements' type tag (u8, a number's), then the values
//! ```
//!
//! The variables are the settable ones (parameters and inputs) by name; the model state is what
//! the slave's [`crate::Model::state_fields`] visits. Outputs and caches are not stored: they
//! follow from the rest. Nor is `stopTime`: it belongs to the experiment of the instance that
//! restores the state, so a run saved at t1 can be resumed to any later stop time.

use std::fmt;

use crate::calls::{Interface, Standard, State};

/// The first bytes of every serialized FMU state: they name the standard of the instance that
/// saved it, whose GUID or instantiation token follows.
pub(crate) const fn magic(standard: Standard) -> [u8; 8] {
    match standard {
        Standard::Fmi2 => *b"FMI2SLVS",
        Standard::Fmi3 => *b"FMI3SLVS",
    }
}

/// The standard's name as messages give it.
const fn standard_name(standard: Standard) -> &'static str {
    match standard {
        Standard::Fmi2 => "FMI 2.0",
        Standard::Fmi3 => "FMI 3.0",
    }
}
/// The format version this layer writes and reads.
pub(crate) const FORMAT_VERSION: u16 = 1;
/// Magic, version, length.
const HEADER_LEN: usize = 8 + 2 + 4;
const CHECKSUM_LEN: usize = 4;

/// A String's or a Binary's value: u32 length, then the bytes (a text field's u16 would cap them).
fn write_long(bytes: &mut Vec<u8>, data: &[u8]) {
    bytes.extend_from_slice(&(data.len() as u32).to_le_bytes());
    bytes.extend_from_slice(data);
}

macro_rules! define_value {
    ($(($variant:ident, $t:ty, $ctor:ident, $setter:ident, $tag:literal, $name:literal, $get:ident, $set:ident)),* $(,)?) => {
        /// One stored value.
        #[derive(Debug, Clone, PartialEq)]
        pub enum Value {
            /// A String's UTF-8 text.
            String(String),
            /// A Binary's bytes.
            Binary(Vec<u8>),
            /// A Real (Float64).
            Real(f64),
            /// An Integer (Int32).
            Integer(i32),
            /// A Boolean.
            Boolean(bool),
            /// A count of the model's own (samples taken, steps), unsigned.
            Count(u64),
            /// An array's elements, all of one scalar type (no arrays), in row-major order.
            Array(Vec<Value>),
            $(
                #[doc = concat!("An FMI 3.0 `", $name, "`.")]
                $variant($t),
            )*
        }

        impl Value {
            const fn tag(&self) -> u8 {
                match self {
                    Self::String(_) => b'S',
                    Self::Binary(_) => b'y',
                    Self::Real(_) => b'R',
                    Self::Integer(_) => b'I',
                    Self::Boolean(_) => b'B',
                    Self::Count(_) => b'U',
                    Self::Array(_) => b'A',
                    $(Self::$variant(_) => $tag,)*
                }
            }

            /// The type's name, as messages give it.
            pub const fn type_name(&self) -> &'static str {
                match self {
                    Self::String(_) => "String",
                    Self::Binary(_) => "Binary",
                    Self::Real(_) => "Real",
                    Self::Integer(_) => "Integer",
                    Self::Boolean(_) => "Boolean",
                    Self::Count(_) => "Count",
                    Self::Array(_) => "array",
                    $(Self::$variant(_) => $name,)*
                }
            }

            /// The value as a number (for a bound check and the finiteness of the floats);
            /// none for a Boolean.
            #[allow(clippy::cast_lossless, clippy::cast_precision_loss, reason = "a bound check: i64 and u64 beyond 2^53 compare rounded")]
            pub fn number(&self) -> Option<f64> {
                match *self {
                    Self::String(_) | Self::Binary(_) | Self::Array(_) => None,
                    Self::Real(x) => Some(x),
                    Self::Integer(x) => Some(f64::from(x)),
                    Self::Boolean(_) => None,
                    Self::Count(x) => Some(x as f64),
                    $(Self::$variant(x) => Some(x as f64),)*
                }
            }

            fn write_bytes(&self, bytes: &mut Vec<u8>) {
                match *self {
                    Self::String(ref text) => write_long(bytes, text.as_bytes()),
                    Self::Binary(ref data) => write_long(bytes, data),
                    Self::Real(x) => bytes.extend_from_slice(&x.to_le_bytes()),
                    Self::Integer(x) => bytes.extend_from_slice(&x.to_le_bytes()),
                    Self::Boolean(x) => bytes.push(u8::from(x)),
                    Self::Count(x) => bytes.extend_from_slice(&x.to_le_bytes()),
                    // Count, the elements' tag (the Real's for none), the elements' values.
                    Self::Array(ref elements) => {
                        bytes.extend_from_slice(&(elements.len() as u32).to_le_bytes());
                        bytes.push(elements.first().map_or(b'R', Self::tag));
                        for element in elements {
                            element.write_bytes(bytes);
                        }
                    }
                    $(Self::$variant(x) => bytes.extend_from_slice(&x.to_le_bytes()),)*
                }
            }

            /// The value of type `tag` from `reader`; `None` for an unknown tag.
            fn read_tagged(tag: u8, reader: &mut Reader<'_>) -> Option<Result<Self, String>> {
                Some(match tag {
                    b'S' => reader.long_text().map(Self::String),
                    b'y' => reader.long_bytes().map(Self::Binary),
                    b'R' => reader.f64().map(Self::Real),
                    b'I' => reader.array().map(|b| Self::Integer(i32::from_le_bytes(b))),
                    b'B' => reader.bool().map(Self::Boolean),
                    b'U' => reader.array().map(|b| Self::Count(u64::from_le_bytes(b))),
                    b'A' => Self::read_array(reader),
                    $($tag => reader.array().map(|b| Self::$variant(<$t>::from_le_bytes(b))),)*
                    _ => return None,
                })
            }
        }

        impl fmt::Display for Value {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self {
                    Self::String(x) => write!(f, "{x:?}"),
                    Self::Binary(x) => write!(f, "{} bytes", x.len()),
                    Self::Real(x) => write!(f, "{x:?}"),
                    Self::Integer(x) => write!(f, "{x}"),
                    Self::Boolean(x) => write!(f, "{x}"),
                    Self::Count(x) => write!(f, "{x}"),
                    Self::Array(x) => write!(f, "{} elements", x.len()),
                    $(Self::$variant(x) => write!(f, "{x:?}"),)*
                }
            }
        }
    };
}
crate::numeric_types::with_fmi3_numeric_types!(define_value);

impl Value {
    /// An array's count, element tag and elements; nested arrays, Strings and Binaries refused.
    fn read_array(reader: &mut Reader<'_>) -> Result<Self, String> {
        let count = u32::from_le_bytes(reader.array()?) as usize;
        let tag = reader.u8()?;
        if matches!(tag, b'A' | b'S' | b'y') {
            return Err(format!("invalid array element type tag {tag:#04x}"));
        }
        // Each element takes at least a byte: a count beyond the bytes left is corrupt, and
        // checking it first keeps a corrupt count from reserving memory.
        if count > reader.bytes.len().saturating_sub(reader.at) {
            return Err(format!("an array of {count} elements is longer than the serialized FMU state"));
        }
        let mut elements = Vec::with_capacity(count);
        for _ in 0..count {
            match Self::read_tagged(tag, reader) {
                Some(element) => elements.push(element?),
                None => return Err(format!("invalid array element type tag {tag:#04x}")),
            }
        }
        Ok(Self::Array(elements))
    }
}

/// A named value.
pub type Field = (String, Value);

/// The FMI layer's own part of a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FmiPart {
    pub state: State,
    pub interface: Interface,
    pub start_time: f64,
    pub time: f64,
    /// FMI 3.0 only: the next time event the model announced (the last
    /// `fmi3UpdateDiscreteStates`), or in Scheduled Execution the time of the last activation.
    pub next_event: Option<f64>,
}

/// A decoded FMU state.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub guid: String,
    pub model_name: String,
    pub fmi: FmiPart,
    pub variables: Vec<Field>,
    pub model: Vec<Field>,
}

const fn state_code(state: State) -> u8 {
    match state {
        State::Instantiated => 0,
        State::InitializationMode => 1,
        State::StepComplete => 2,
        State::StepFailed => 3,
        State::Terminated => 4,
        State::EventMode => 5,
        State::ContinuousTimeMode => 6,
        State::ClockActivationMode => 7,
        State::ConfigurationMode => 8,
        // Never saved (the instance refuses), and rejected when read.
        State::Error => 255,
    }
}

fn state_from_code(code: u8) -> Option<State> {
    Some(match code {
        0 => State::Instantiated,
        1 => State::InitializationMode,
        2 => State::StepComplete,
        3 => State::StepFailed,
        4 => State::Terminated,
        5 => State::EventMode,
        6 => State::ContinuousTimeMode,
        7 => State::ClockActivationMode,
        8 => State::ConfigurationMode,
        _ => return None,
    })
}

/// Builds a serialized state. Fields are appended as the slave visits them.
#[derive(Debug)]
pub struct StateWriter {
    bytes: Vec<u8>,
    count_at: usize,
    count: u32,
}

impl StateWriter {
    /// Starts a state with the header, the identity and the FMI part, then the variables section.
    pub fn new(standard: Standard, guid: &str, model_name: &str, fmi: &FmiPart) -> Self {
        let mut w = Self { bytes: Vec::with_capacity(512), count_at: 0, count: 0 };
        w.bytes.extend_from_slice(&magic(standard));
        w.bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.bytes.extend_from_slice(&0u32.to_le_bytes()); // length, patched in `finish`
        w.text(guid);
        w.text(model_name);
        w.bytes.push(state_code(fmi.state));
        w.bytes.push(match fmi.interface {
            Interface::CoSimulation => 0,
            Interface::ModelExchange => 1,
            Interface::CoSimulationWithEventMode => 2,
            Interface::ScheduledExecution => 3,
        });
        w.bytes.extend_from_slice(&fmi.start_time.to_le_bytes());
        w.bytes.extend_from_slice(&fmi.time.to_le_bytes());
        if standard == Standard::Fmi3 {
            w.bytes.extend_from_slice(&fmi.next_event.unwrap_or(f64::NAN).to_le_bytes());
        }
        w.begin_section();
        w
    }

    fn text(&mut self, s: &str) {
        // Names and GUIDs are short; a longer text is cut at a character boundary.
        let mut end = s.len().min(u16::MAX as usize);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        self.bytes.extend_from_slice(&(end as u16).to_le_bytes());
        self.bytes.extend_from_slice(&s.as_bytes()[..end]);
    }

    fn begin_section(&mut self) {
        self.count_at = self.bytes.len();
        self.count = 0;
        self.bytes.extend_from_slice(&0u32.to_le_bytes());
    }

    fn end_section(&mut self) {
        self.bytes[self.count_at..self.count_at + 4].copy_from_slice(&self.count.to_le_bytes());
    }

    /// Ends the variables section and starts the model-state section.
    pub fn begin_model_state(&mut self) {
        self.end_section();
        self.begin_section();
    }

    pub fn field(&mut self, name: &str, value: Value) {
        self.text(name);
        self.bytes.push(value.tag());
        value.write_bytes(&mut self.bytes);
        self.count += 1;
    }

    /// Closes the last section, writes the length and appends the checksum.
    pub fn finish(mut self) -> Vec<u8> {
        self.end_section();
        let total = (self.bytes.len() + CHECKSUM_LEN) as u32;
        self.bytes[10..14].copy_from_slice(&total.to_le_bytes());
        let crc = crc32fast::hash(&self.bytes);
        self.bytes.extend_from_slice(&crc.to_le_bytes());
        self.bytes
    }
}

/// Reads a serialized state, checking everything before trusting anything: size, magic,
/// version, length, checksum, then the structure field by field, then the GUID.
pub fn decode(bytes: &[u8], standard: Standard, expected_guid: &str) -> Result<Snapshot, String> {
    if bytes.is_empty() {
        return Err("the serialized FMU state is empty".into());
    }
    if bytes.len() < HEADER_LEN + CHECKSUM_LEN {
        return Err(format!("the serialized FMU state is {} bytes, too short to be one", bytes.len()));
    }
    let other = match standard {
        Standard::Fmi2 => Standard::Fmi3,
        Standard::Fmi3 => Standard::Fmi2,
    };
    if bytes[..8] == magic(other) {
        return Err(format!(
            "it is a state of an {} instance and this one is {}",
            standard_name(other),
            standard_name(standard)
        ));
    }
    if bytes[..8] != magic(standard) {
        let expected = String::from_utf8_lossy(&magic(standard)).into_owned();
        return Err(format!("not a serialized FMU state of this FMU layer (magic number \"{expected}\" missing)"));
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state format version {version} is not supported (this FMU reads {FORMAT_VERSION})"
        ));
    }
    let length = u32::from_le_bytes([bytes[10], bytes[11], bytes[12], bytes[13]]) as usize;
    if length != bytes.len() {
        return Err(format!(
            "the serialized FMU state is {} bytes but its header says {length} (truncated or padded?)",
            bytes.len()
        ));
    }
    let (body, checksum) = bytes.split_at(bytes.len() - CHECKSUM_LEN);
    let stored = u32::from_le_bytes([checksum[0], checksum[1], checksum[2], checksum[3]]);
    let actual = crc32fast::hash(body);
    if stored != actual {
        return Err(format!("the serialized FMU state is corrupt (checksum {actual:08x}, stored {stored:08x})"));
    }
    let mut r = Reader { bytes: body, at: HEADER_LEN };
    let guid = r.text()?;
    let model_name = r.text()?;
    if guid != expected_guid {
        return Err(format!(
            "the serialized FMU state is from another FMU ({model_name}, GUID {guid}), not this one (GUID {expected_guid})"
        ));
    }
    let code = r.u8()?;
    let state = state_from_code(code).ok_or_else(|| format!("invalid instance state code {code}"))?;
    let interface = match r.u8()? {
        0 => Interface::CoSimulation,
        1 => Interface::ModelExchange,
        2 => Interface::CoSimulationWithEventMode,
        3 => Interface::ScheduledExecution,
        other => return Err(format!("invalid interface code {other}")),
    };
    if !interface.reaches(state) {
        return Err(format!("instance state {state:?} is not a state of {}", interface.c_name()));
    }
    let start_time = r.f64()?;
    let time = r.f64()?;
    let next_event = if standard == Standard::Fmi3 { Some(r.f64()?).filter(|t| !t.is_nan()) } else { None };
    if let Some(t) = next_event.filter(|&t| !(t.is_finite() && t >= start_time)) {
        return Err(format!("invalid event time {t} (startTime {start_time})"));
    }
    let fmi = FmiPart { state, interface, start_time, time, next_event };
    let variables = r.fields("variable")?;
    let model = r.fields("model state")?;
    if r.at != body.len() {
        return Err(format!("{} unexpected bytes after the model state", body.len() - r.at));
    }
    Ok(Snapshot { guid, model_name, fmi, variables, model })
}

/// How far past the end the reader's bound lets a read go: 0, or 1 with the feature
/// `broken-length-check` (an off-by-one, the planted bug the blob fuzz target must find with
/// `cargo xtask fuzz --negative-control`). Never enable it in an FMU.
const BROKEN_BY: usize = if cfg!(feature = "broken-length-check") { 1 } else { 0 };

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&end| end <= self.bytes.len() + BROKEN_BY);
        let end =
            end.ok_or_else(|| format!("the serialized FMU state ends early (needs {n} bytes at offset {})", self.at))?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(format!("invalid Boolean byte {other} at offset {}", self.at - 1)),
        }
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    fn text(&mut self) -> Result<String, String> {
        let n = u16::from_le_bytes(self.array()?) as usize;
        let at = self.at;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| format!("invalid UTF-8 text at offset {at}"))
    }

    /// A Binary value: u32 length, then the bytes (`take` checks the length against the blob).
    fn long_bytes(&mut self) -> Result<Vec<u8>, String> {
        let n = u32::from_le_bytes(self.array()?) as usize;
        Ok(self.take(n)?.to_vec())
    }

    /// A String value: u32 length, then UTF-8 bytes (`take` checks the length against the blob).
    fn long_text(&mut self) -> Result<String, String> {
        let at = self.at + 4;
        String::from_utf8(self.long_bytes()?).map_err(|_| format!("invalid UTF-8 string at offset {at}"))
    }

    fn fields(&mut self, what: &str) -> Result<Vec<Field>, String> {
        let n = u32::from_le_bytes(self.array()?) as usize;
        // Each field takes at least 4 bytes, so a count beyond that is corrupt (and must not
        // make us allocate).
        if n > (self.bytes.len() - self.at) / 4 {
            return Err(format!("{what} count {n} exceeds the serialized FMU state"));
        }
        let mut fields: Vec<Field> = Vec::with_capacity(n);
        for _ in 0..n {
            let name = self.text()?;
            let tag = self.u8()?;
            let value =
                Value::read_tagged(tag, self).ok_or_else(|| format!("{what} {name}: unknown type tag {tag}"))??;
            if fields.iter().any(|(n, _)| *n == name) {
                return Err(format!("{what} {name} appears twice"));
            }
            fields.push((name, value));
        }
        Ok(fields)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let fmi = FmiPart {
            state: State::StepComplete,
            interface: Interface::CoSimulation,
            start_time: 0.5,
            time: 0.75,
            next_event: None,
        };
        let mut w = StateWriter::new(Standard::Fmi2, "{guid}", "Toy", &fmi);
        w.field("u", Value::Real(-1.25));
        w.field("on", Value::Boolean(true));
        w.begin_model_state();
        w.field("n", Value::Count(7));
        w.field("m", Value::Integer(-3));
        w.finish()
    }

    #[test]
    fn round_trips_every_value_bit_for_bit() {
        let s = decode(&sample(), Standard::Fmi2, "{guid}").unwrap();
        assert_eq!(
            s.fmi,
            FmiPart {
                state: State::StepComplete,
                interface: Interface::CoSimulation,
                start_time: 0.5,
                time: 0.75,
                next_event: None
            }
        );
        assert_eq!(s.variables, vec![("u".into(), Value::Real(-1.25)), ("on".into(), Value::Boolean(true))]);
        assert_eq!(s.model, vec![("n".into(), Value::Count(7)), ("m".into(), Value::Integer(-3))]);
        assert_eq!(s.model_name, "Toy");
    }

    #[test]
    fn the_layout_is_little_endian_and_documented() {
        let b = sample();
        assert_eq!(&b[..8], b"FMI2SLVS");
        assert_eq!(&b[8..10], &[1, 0]);
        assert_eq!(u32::from_le_bytes(b[10..14].try_into().unwrap()) as usize, b.len());
        assert_eq!(&b[14..16], &[6, 0]); // GUID length
        assert_eq!(&b[16..22], b"{guid}");
        let crc = u32::from_le_bytes(b[b.len() - 4..].try_into().unwrap());
        assert_eq!(crc, crc32fast::hash(&b[..b.len() - 4]));
    }

    #[test]
    fn every_damage_is_reported() {
        let good = sample();
        assert!(decode(&[], Standard::Fmi2, "{guid}").unwrap_err().contains("empty"));
        for n in [1, 13, 17, good.len() - 1] {
            assert!(decode(&good[..n], Standard::Fmi2, "{guid}").is_err(), "truncated to {n}");
        }
        for i in 0..good.len() {
            let mut bad = good.clone();
            bad[i] ^= 0x01;
            assert!(decode(&bad, Standard::Fmi2, "{guid}").is_err(), "byte {i} changed");
        }
        let mut v2 = good.clone();
        v2[8] = 2;
        assert!(decode(&v2, Standard::Fmi2, "{guid}").unwrap_err().contains("version 2"));
        assert!(decode(&good, Standard::Fmi2, "{other}").unwrap_err().contains("another FMU"));
        // The magic names the standard: an FMI 2.0 state is refused by an FMI 3.0 instance, and
        // the reason says so before anything else is read.
        let error = decode(&good, Standard::Fmi3, "{guid}").unwrap_err();
        assert_eq!(error, "it is a state of an FMI 2.0 instance and this one is FMI 3.0");
        let mut padded = good.clone();
        padded.push(0);
        assert!(decode(&padded, Standard::Fmi2, "{guid}").unwrap_err().contains("header says"));
    }

    /// A state of one array field `x` with `elements`, its checksum fitted after `damage`.
    fn with_array(elements: Vec<Value>, damage: impl Fn(&mut Vec<u8>, usize)) -> Result<Snapshot, String> {
        let fmi = FmiPart {
            state: State::ConfigurationMode,
            interface: Interface::CoSimulation,
            start_time: 0.0,
            time: 0.0,
            next_event: None,
        };
        let mut w = StateWriter::new(Standard::Fmi3, "{t}", "A", &fmi);
        w.begin_model_state();
        w.field("x", Value::Array(elements));
        let mut bytes = w.finish();
        // The field: name length (2), "x", tag 'A', then the count (4 bytes) at `at` and the
        // elements' tag at `at + 4`.
        let at = bytes.windows(2).position(|p| p == b"xA").unwrap() + 2;
        bytes.truncate(bytes.len() - 4);
        damage(&mut bytes, at);
        let crc = crc32fast::hash(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
        decode(&bytes, Standard::Fmi3, "{t}")
    }

    /// An array field round-trips (also empty, and in Configuration Mode); a count beyond the
    /// bytes, a nested array and a String element are refused, checksum and length fitted.
    #[test]
    fn an_array_field_round_trips_and_its_damage_is_reported() {
        let reals = vec![Value::Real(1.5), Value::Real(-0.0), Value::Real(f64::MAX)];
        let s = with_array(reals.clone(), |_, _| {}).unwrap();
        assert_eq!((s.fmi.state, s.model), (State::ConfigurationMode, vec![("x".into(), Value::Array(reals.clone()))]));
        let ints = vec![Value::UInt64(u64::MAX), Value::UInt64(0)];
        assert_eq!(with_array(ints.clone(), |_, _| {}).unwrap().model[0].1, Value::Array(ints));
        assert_eq!(with_array(Vec::new(), |_, _| {}).unwrap().model[0].1, Value::Array(Vec::new()));
        let fit = |bytes: &mut Vec<u8>| {
            let n = (bytes.len() + 4) as u32;
            bytes[10..14].copy_from_slice(&n.to_le_bytes());
        };
        let huge = with_array(reals.clone(), |b, at| b[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes()));
        assert!(huge.unwrap_err().contains("longer than the serialized FMU state"));
        for tag in [b'A', b'S', b'y', b'Z'] {
            let bad = with_array(reals.clone(), |b, at| {
                b[at + 4] = tag;
                fit(b);
            });
            assert!(bad.unwrap_err().contains("array element type tag"), "tag {tag}");
        }
    }
}
