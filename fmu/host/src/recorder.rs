//! What an FMU says back, whatever its standard: the status a call returns and the messages
//! its logger receives, recorded per instance. FMI 2.0 (`fmi2Status`) and FMI 3.0
//! (`fmi3Status`) number the statuses alike; FMI 3.0 has no Pending.

use std::fmt;
use std::sync::Mutex;

/// A status as returned (any `int`, so that a nonsense value is seen, not trusted).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// Not a status of the standard at all.
    Invalid(i32),
}

impl Status {
    pub const fn from_c(s: i32) -> Self {
        match s {
            0 => Self::Ok,
            1 => Self::Warning,
            2 => Self::Discard,
            3 => Self::Error,
            4 => Self::Fatal,
            5 => Self::Pending,
            other => Self::Invalid(other),
        }
    }

    pub const fn to_c(self) -> i32 {
        match self {
            Self::Ok => 0,
            Self::Warning => 1,
            Self::Discard => 2,
            Self::Error => 3,
            Self::Fatal => 4,
            Self::Pending => 5,
            Self::Invalid(i) => i,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Ok => f.write_str("OK"),
            Self::Warning => f.write_str("Warning"),
            Self::Discard => f.write_str("Discard"),
            Self::Error => f.write_str("Error"),
            Self::Fatal => f.write_str("Fatal"),
            Self::Pending => f.write_str("Pending"),
            Self::Invalid(i) => write!(f, "invalid status {i}"),
        }
    }
}

/// One call of the logger.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// The name the FMU logged under (FMI 2.0), or the instance's own (FMI 3.0's logger is not
    /// told it).
    pub instance_name: String,
    pub status: Status,
    pub category: String,
    pub text: String,
    /// Whether the FMU passed its text as the argument of a `"%s"` format, as these FMUs
    /// promise (FMI 2.0). If not, `text` is the format itself (the variadic arguments are not
    /// read). Always true in FMI 3.0, whose logger takes the message itself.
    pub percent_s: bool,
}

/// Collects what the logger receives; the callbacks' environment of one instance.
#[derive(Debug, Default)]
pub struct Recorder {
    messages: Mutex<Vec<Message>>,
}

impl Recorder {
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The messages logged from index `from` on.
    pub fn since(&self, from: usize) -> Vec<Message> {
        self.lock().get(from..).map(<[Message]>::to_vec).unwrap_or_default()
    }

    pub fn all(&self) -> Vec<Message> {
        self.since(0)
    }

    pub fn clear(&self) {
        self.lock().clear();
    }

    /// Records a message (the loggers' entry point).
    pub(crate) fn push(&self, message: Message) {
        self.lock().push(message);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Message>> {
        self.messages.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}
