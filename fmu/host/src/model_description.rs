//! What reading a `modelDescription.xml` is in both standards: the walk through its elements,
//! the attribute helpers, and the elements FMI 2.0 and FMI 3.0 write alike (the root's
//! attributes, `<DefaultExperiment>`, `<LogCategories>`) with the `variability`, `causality`
//! and `start` values they share.
//! [`crate::md`] and [`crate::md3`] read the rest, each its standard's.

use std::collections::BTreeMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// `variability`: the same five values in FMI 2.0 and FMI 3.0 (their defaults differ; each
/// standard's reader applies its own).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    /// A `variability` attribute's value (each standard applies its own default where there
    /// is none).
    pub(crate) fn parse(s: &str) -> Result<Self, String> {
        Ok(match s {
            "constant" => Self::Constant,
            "fixed" => Self::Fixed,
            "tunable" => Self::Tunable,
            "discrete" => Self::Discrete,
            "continuous" => Self::Continuous,
            other => return Err(format!("unknown variability \"{other}\"")),
        })
    }
}

/// `causality`: FMI 2.0's six values, and `structuralParameter`, which FMI 3.0 adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    /// FMI 3.0 only.
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// A `causality` attribute's value (`local`, both standards' default, where there is none);
    /// `structuralParameter` only where the standard has it (`structural`).
    pub(crate) fn parse(s: Option<&str>, structural: bool) -> Result<Self, String> {
        Ok(match s.unwrap_or("local") {
            "parameter" => Self::Parameter,
            "calculatedParameter" => Self::CalculatedParameter,
            "structuralParameter" if structural => Self::StructuralParameter,
            "input" => Self::Input,
            "output" => Self::Output,
            "local" => Self::Local,
            "independent" => Self::Independent,
            other => return Err(format!("unknown causality \"{other}\"")),
        })
    }
}

/// A `start` attribute as a number (`None` if there is none or it does not parse).
pub(crate) fn start_number<T: std::str::FromStr>(start: Option<&str>) -> Option<T> {
    start.and_then(|s| s.trim().parse().ok())
}

/// A `start` attribute as a Boolean (`true`/`1`, `false`/`0`).
pub(crate) fn start_boolean(start: Option<&str>) -> Option<bool> {
    match start.map(str::trim) {
        Some("true" | "1") => Some(true),
        Some("false" | "0") => Some(false),
        _ => None,
    }
}

/// The `<DefaultExperiment>` element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
}

pub(crate) type Attrs = BTreeMap<String, String>;

pub(crate) fn attributes(element: &BytesStart) -> Result<Attrs, String> {
    let mut attrs = Attrs::new();
    for attr in element.attributes() {
        let attr = attr.map_err(|e| e.to_string())?;
        let value = attr.normalized_value(XmlVersion::Implicit1_0).map_err(|e| e.to_string())?;
        attrs.insert(attr.key.as_ref().to_owned(), value.into_owned());
    }
    Ok(attrs)
}

pub(crate) fn number(attrs: &Attrs, key: &str) -> Result<Option<f64>, String> {
    attrs.get(key).map(|v| v.trim().parse().map_err(|_| format!("{key}=\"{v}\" is not a number"))).transpose()
}

/// One step of the walk: an element opens (`is_empty` for `<x/>`) or closes.
pub(crate) enum Tag<'x> {
    Start { name: String, element: BytesStart<'x>, is_empty: bool },
    End(String),
}

/// Walks `xml`, handing every element's start and end to `each`, in document order.
pub(crate) fn walk(xml: &str, mut each: impl FnMut(Tag<'_>) -> Result<(), String>) -> Result<(), String> {
    let mut reader = Reader::from_str(xml);
    loop {
        let event = reader.read_event().map_err(|e| format!("XML error at byte {}: {e}", reader.buffer_position()))?;
        let tag = match event {
            Event::Start(element) => Tag::Start { name: element.name().as_ref().to_owned(), element, is_empty: false },
            Event::Empty(element) => Tag::Start { name: element.name().as_ref().to_owned(), element, is_empty: true },
            Event::End(e) => Tag::End(e.name().as_ref().to_owned()),
            Event::Eof => return Ok(()),
            _ => continue,
        };
        each(tag)?;
    }
}

/// The elements both standards write alike, read as the walk passes them.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    root: Option<Attrs>,
    pub default_experiment: DefaultExperiment,
    pub log_categories: Vec<String>,
    in_log_categories: bool,
}

impl Shared {
    /// Reads the element if it is one of the shared ones (and says so).
    pub fn start(&mut self, name: &str, element: &BytesStart, is_empty: bool) -> Result<bool, String> {
        match name {
            "fmiModelDescription" => self.root = Some(attributes(element)?),
            "DefaultExperiment" => {
                let a = attributes(element)?;
                self.default_experiment = DefaultExperiment {
                    start_time: number(&a, "startTime")?,
                    stop_time: number(&a, "stopTime")?,
                    step_size: number(&a, "stepSize")?,
                };
            }
            "LogCategories" => self.in_log_categories = !is_empty,
            "Category" if self.in_log_categories => {
                if let Some(name) = attributes(element)?.remove("name") {
                    self.log_categories.push(name);
                }
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// Notes the end of a shared element (and says whether it was one).
    pub fn end(&mut self, name: &str) -> bool {
        let shared = name == "LogCategories";
        if shared {
            self.in_log_categories = false;
        }
        shared
    }

    /// The root element's `fmiVersion`, `modelName` and the standard's identity attribute
    /// `token` (`guid`, `instantiationToken`), which both standards require.
    pub fn identity(&self, token: &str) -> Result<(String, String, String), String> {
        Ok((self.required("fmiVersion")?, self.required("modelName")?, self.required(token)?))
    }

    /// The root element's attribute `key`, which the standard requires.
    fn required(&self, key: &str) -> Result<String, String> {
        let root = self.root.as_ref().ok_or("no <fmiModelDescription> element")?;
        root.get(key).cloned().ok_or_else(|| format!("<fmiModelDescription> has no {key}"))
    }

    /// The root element's attribute `key`, if there is a root element and it has one.
    pub fn optional(&self, key: &str) -> Option<&String> {
        self.root.as_ref().and_then(|root| root.get(key))
    }
}
