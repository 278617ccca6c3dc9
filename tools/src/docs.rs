//! `documentation/index.html` of an FMU: the crate's hand-written fragment, then tables
//! generated from its `modelDescription.xml` (GUID, default experiment, variables).

use std::collections::BTreeMap;
use std::fmt::Write;

use quick_xml::escape::partial_escape as escape;
use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::DynError;

type Attrs = BTreeMap<String, String>;

/// What the page shows of a model description.
#[derive(Debug, Default)]
struct ModelDescription {
    root: Attrs,
    model_identifier: Option<String>,
    default_experiment: Option<Attrs>,
    variables: Vec<Variable>,
}

#[derive(Debug, Default)]
struct Variable {
    attrs: Attrs,
    /// `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    type_name: String,
    type_attrs: Attrs,
}

fn attributes(element: &BytesStart) -> Result<Attrs, DynError> {
    let mut attrs = Attrs::new();
    for attr in element.attributes() {
        let attr = attr?;
        let key = attr.key.as_ref().to_owned();
        attrs.insert(key, attr.normalized_value(XmlVersion::Implicit1_0)?.into_owned());
    }
    Ok(attrs)
}

fn parse(xml: &str) -> Result<ModelDescription, DynError> {
    let mut reader = Reader::from_str(xml);
    let mut md = ModelDescription::default();
    let mut in_variable = false;
    loop {
        let (element, is_empty) = match reader.read_event()? {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                if e.name().as_ref() == "ScalarVariable" {
                    in_variable = false;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match element.name().as_ref() {
            "fmiModelDescription" => md.root = attributes(&element)?,
            "CoSimulation" => md.model_identifier = attributes(&element)?.remove("modelIdentifier"),
            "DefaultExperiment" => md.default_experiment = Some(attributes(&element)?),
            "ScalarVariable" => {
                md.variables.push(Variable { attrs: attributes(&element)?, ..Variable::default() });
                in_variable = !is_empty;
            }
            name @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration") if in_variable => {
                if let Some(v) = md.variables.last_mut() {
                    v.type_name = name.to_owned();
                    v.type_attrs = attributes(&element)?;
                }
            }
            // FMI 3.0: one element per variable, named by its type, with every attribute on it.
            name @ ("Float64" | "Float32" | "Int32" | "Int64" | "Boolean" | "String") => {
                let attrs = attributes(&element)?;
                md.variables.push(Variable { type_name: name.to_owned(), type_attrs: attrs.clone(), attrs });
            }
            _ => {}
        }
    }
    if md.root.is_empty() {
        return Err("no <fmiModelDescription> element".into());
    }
    Ok(md)
}

/// The complete page for FMU `id` (values escaped for element content only: none goes into an
/// attribute); fails if the XML does not parse or describes another FMU.
pub fn index_html(id: &str, model_description: &str, fragment: &str) -> Result<String, DynError> {
    let md = parse(model_description)?;
    if md.model_identifier.as_deref() != Some(id) {
        let found = md.model_identifier.as_deref().unwrap_or("none");
        return Err(format!("CoSimulation modelIdentifier is {found}, expected {id}").into());
    }
    let get = |attrs: &Attrs, key: &str| escape(attrs.get(key).map(String::as_str).unwrap_or("")).into_owned();
    let name = get(&md.root, "modelName");
    let fmi3 = md.root.get("fmiVersion").is_some_and(|v| v.starts_with('3'));
    let (title, identity) = if fmi3 {
        ("FMI 3.0 FMU (Co-Simulation)", "instantiationToken")
    } else {
        ("FMI 2.0 FMU (Model Exchange and Co-Simulation)", "guid")
    };
    let mut page = String::new();
    // Writing to a String cannot fail: the `fmt::Result`s below are ignored on purpose.
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}: {title}</title>\n\
         <style>\nbody {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; padding: 0 1em; }}\n\
         table {{ border-collapse: collapse; }}\nth, td {{ border: 1px solid #999; padding: 0.2em 0.5em; text-align: left; }}\n\
         code {{ font-family: monospace; }}\n</style>\n</head>\n<body>\n<h1>{name}</h1>\n<p>{}</p>\n",
        get(&md.root, "description")
    );
    page.push_str(fragment.trim_end());
    page.push_str("\n<h2>Model</h2>\n<table>\n");
    let mut row = |key: &str, value: String| {
        let _ = writeln!(page, "<tr><th>{key}</th><td><code>{value}</code></td></tr>");
    };
    row("modelIdentifier", escape(id).into_owned());
    for key in [identity, "fmiVersion", "generationTool"] {
        row(key, get(&md.root, key));
    }
    page.push_str("</table>\n<h2>Default experiment</h2>\n");
    match &md.default_experiment {
        Some(experiment) => {
            page.push_str("<table>\n");
            for key in ["startTime", "stopTime", "tolerance", "stepSize"] {
                if let Some(value) = experiment.get(key) {
                    let _ = writeln!(page, "<tr><th>{key}</th><td>{}</td></tr>", escape(value.as_str()));
                }
            }
            page.push_str("</table>\n");
        }
        None => page.push_str("<p>None declared.</p>\n"),
    }
    page.push_str(
        "<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>causality</th><th>variability</th>\
         <th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    for v in &md.variables {
        // FMI 2.0 defaults when the attribute is left out.
        let or = |attrs: &Attrs, key: &str, default: &str| {
            escape(attrs.get(key).map_or(default, String::as_str)).into_owned()
        };
        let _ = writeln!(
            page,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            get(&v.attrs, "name"),
            or(&v.attrs, "causality", "local"),
            or(&v.attrs, "variability", "continuous"),
            escape(v.type_name.as_str()),
            get(&v.type_attrs, "unit"),
            get(&v.type_attrs, "start"),
            get(&v.attrs, "description"),
        );
    }
    page.push_str(
        "</table>\n<p>Licence: see <a href=\"licenses/LICENSE\">licenses/LICENSE</a> (MIT).</p>\n</body>\n</html>\n",
    );
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{abc}" description="y = k &lt; u">
  <CoSimulation modelIdentifier="Gain"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="1" description="gain" causality="parameter" variability="fixed">
      <Real start="2"/>
    </ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
"#;

    #[test]
    fn page_has_fragment_guid_experiment_and_variables() {
        let page = index_html("Gain", XML, "<p>fragment</p>\n").unwrap();
        assert!(page.contains("<title>Gain: FMI 2.0 FMU (Model Exchange and Co-Simulation)</title>"));
        assert!(page.contains("<p>y = k &lt; u</p>\n<p>fragment</p>"));
        assert!(page.contains("<tr><th>guid</th><td><code>{abc}</code></td></tr>"));
        assert!(page.contains("<tr><th>stepSize</th><td>0.01</td></tr>"));
        assert!(page.contains(
            "<tr><td><code>u</code></td><td>input</td><td>continuous</td><td>Real</td><td>m</td><td>0</td><td></td></tr>"
        ));
        assert!(page.contains(
            "<tr><td><code>k</code></td><td>parameter</td><td>fixed</td><td>Real</td><td></td><td>2</td><td>gain</td></tr>"
        ));
    }

    #[test]
    fn an_fmi3_page_shows_the_token_and_the_typed_variables() {
        const XML3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Gain" instantiationToken="{tok}" description="d">
  <CoSimulation modelIdentifier="Gain"/>
  <ModelVariables>
    <Float64 name="time" valueReference="2" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" causality="input" variability="continuous" unit="m" start="0"/>
    <Boolean name="b" valueReference="1" causality="parameter" variability="fixed" start="true"/>
  </ModelVariables>
</fmiModelDescription>
"#;
        let page = index_html("Gain", XML3, "").unwrap();
        assert!(page.contains("<title>Gain: FMI 3.0 FMU (Co-Simulation)</title>"));
        assert!(page.contains("<tr><th>instantiationToken</th><td><code>{tok}</code></td></tr>"));
        assert!(page.contains(
            "<tr><td><code>u</code></td><td>input</td><td>continuous</td><td>Float64</td><td>m</td><td>0</td><td></td></tr>"
        ));
        assert!(
            page.contains(
                "<td><code>b</code></td><td>parameter</td><td>fixed</td><td>Boolean</td><td></td><td>true</td>"
            )
        );
        assert!(page.contains("<td><code>time</code></td><td>independent</td>"));
    }

    #[test]
    fn wrong_model_identifier_is_an_error() {
        let error = index_html("Other", XML, "").unwrap_err().to_string();
        assert_eq!(error, "CoSimulation modelIdentifier is Gain, expected Other");
    }
}
