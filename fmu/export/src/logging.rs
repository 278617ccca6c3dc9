//! Logging policy: the categories of `<LogCategories>` and the filter `fmi2SetDebugLogging` sets.

use std::ffi::CStr;
use std::fmt::{self, Write as _};

use crate::calls::Status;

/// Log categories declared in `<LogCategories>` and accepted by `fmi2SetDebugLogging`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    StatusError,
    StatusWarning,
    Calls,
}

impl Category {
    pub const ALL: [Category; 3] = [Self::StatusError, Self::StatusWarning, Self::Calls];
    /// Selects every category in `fmi2SetDebugLogging`.
    pub const LOG_ALL: &str = "logAll";

    pub const fn name(self) -> &'static str {
        match self {
            Self::StatusError => "logStatusError",
            Self::StatusWarning => "logStatusWarning",
            Self::Calls => "logCalls",
        }
    }

    /// The name as the importer's logger receives it.
    pub const fn c_name(self) -> &'static CStr {
        match self {
            Self::StatusError => c"logStatusError",
            Self::StatusWarning => c"logStatusWarning",
            Self::Calls => c"logCalls",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Self::StatusError => "Messages of calls that return fmi2Error (always sent)",
            Self::StatusWarning => "Messages of calls that return fmi2Warning or fmi2Discard",
            Self::Calls => "Every FMI function call with its arguments",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// Where messages go: the importer's logger, already bound to its instance name and environment.
/// Both strings are NUL-terminated already, so sending one allocates nothing.
pub type Sink = Box<dyn Fn(Status, Category, &CStr) + Send>;

/// The importer's logger plus the filter set by `loggingOn` and `fmi2SetDebugLogging`.
pub struct Logger {
    sink: Sink,
    enabled: u8,
}

impl Logger {
    pub fn new(sink: Sink, logging_on: bool) -> Self {
        let mut logger = Self { sink, enabled: 0 };
        logger.set_all(logging_on);
        logger
    }

    fn set_all(&mut self, on: bool) {
        self.enabled = if on { Category::ALL.iter().fold(0, |m, c| m | c.bit()) } else { 0 };
    }

    /// Errors always reach the importer, which does its own filtering; the rest only if enabled.
    pub fn log(&self, status: Status, category: Category, message: &mut Message) {
        if category == Category::StatusError || self.enabled & category.bit() != 0 {
            (self.sink)(status, category, message.as_c_str());
        }
    }

    pub(crate) fn is_enabled(&self, category: Category) -> bool {
        self.enabled & category.bit() != 0
    }

    pub(crate) fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.set_all(on);
            return Ok(());
        }
        let mut mask = 0;
        for &name in categories {
            mask |= match Category::ALL.iter().find(|c| c.name() == name) {
                Some(c) => c.bit(),
                None if name == Category::LOG_ALL => u8::MAX,
                None => {
                    let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                    return Err(format!(
                        "unknown log category \"{name}\" (known: {}, {})",
                        known.join(", "),
                        Category::LOG_ALL
                    ));
                }
            };
        }
        if on {
            self.enabled |= mask
        } else {
            self.enabled &= !mask
        }
        Ok(())
    }
}

impl fmt::Debug for Logger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Logger").field("enabled", &self.enabled).finish_non_exhaustive()
    }
}

const MESSAGE_CAPACITY: usize = 512;

/// A log message formatted on the stack, so that a rejected call reports itself without
/// allocating (the hot path's calls stay allocation-free even when the importer errs). Longer
/// messages are cut at a character boundary and end in "..."; a NUL in the text is written as
/// `\0`, so the C string the logger receives is the whole message.
pub struct Message {
    bytes: [u8; MESSAGE_CAPACITY],
    len: usize,
    truncated: bool,
}

impl Message {
    /// Room for the text and its NUL; the longest message the layer writes is well under half.
    const CAPACITY: usize = MESSAGE_CAPACITY;
    const ELLIPSIS: &str = "...";

    pub const fn new() -> Self {
        Self { bytes: [0; Self::CAPACITY], len: 0, truncated: false }
    }

    /// `text` formatted into a new message.
    pub fn of(text: impl fmt::Display) -> Self {
        let mut message = Self::new();
        let _ = write!(message, "{text}"); // never fails: a full message truncates instead
        message
    }

    pub fn as_str(&self) -> &str {
        // Only whole characters are ever copied in (see `push`).
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or_default()
    }

    /// The text with its terminating NUL, ready for the C logger.
    pub fn as_c_str(&mut self) -> &CStr {
        self.bytes[self.len] = 0;
        CStr::from_bytes_until_nul(&self.bytes[..=self.len]).unwrap_or_default()
    }

    fn push(&mut self, s: &str) {
        if self.truncated {
            return;
        }
        // Room is kept for the NUL and for the ellipsis of a cut text.
        let room = Self::CAPACITY - 1 - Self::ELLIPSIS.len() - self.len;
        let (part, cut) = match s.len() <= room {
            true => (s, false),
            false => (&s[..(0..=room).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0)], true),
        };
        self.bytes[self.len..self.len + part.len()].copy_from_slice(part.as_bytes());
        self.len += part.len();
        if cut {
            self.bytes[self.len..self.len + Self::ELLIPSIS.len()].copy_from_slice(Self::ELLIPSIS.as_bytes());
            self.len += Self::ELLIPSIS.len();
            self.truncated = true;
        }
    }
}

impl Default for Message {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        // A NUL would end the C string early: the importer would see only part of the text.
        for (i, piece) in s.split('\0').enumerate() {
            if i > 0 {
                self.push("\\0");
            }
            self.push(piece);
        }
        Ok(())
    }
}

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_keeps_its_text_and_ends_in_one_nul() {
        let mut m = Message::of(format_args!("fmi2DoStep: {} {}%s", 1.5, "x"));
        assert_eq!(m.as_str(), "fmi2DoStep: 1.5 x%s");
        assert_eq!(m.as_c_str().to_bytes(), b"fmi2DoStep: 1.5 x%s");
    }

    #[test]
    fn a_nul_in_the_text_is_escaped_not_an_early_end() {
        let mut m = Message::of("a\0b");
        assert_eq!(m.as_c_str().to_str(), Ok("a\\0b"));
    }

    #[test]
    fn a_long_text_is_cut_at_a_character_boundary_with_an_ellipsis() {
        let long = "\u{e9}".repeat(Message::CAPACITY); // two bytes each
        let mut m = Message::of(&long);
        let text = m.as_c_str().to_str().expect("whole characters only").to_owned();
        assert!(text.ends_with("...") && text.len() < Message::CAPACITY, "{}", text.len());
        assert!(text.trim_end_matches("...").chars().all(|c| c == '\u{e9}'));
        let _ = write!(m, "more"); // nothing is added after the cut
        assert_eq!(m.as_str(), text);
    }
}
