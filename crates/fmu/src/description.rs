//! modelDescription.xml of an FMU, written from its variable table, with a GUID that is a
//! hash of everything else in the file: the same vehicle, scenario and version give the same
//! file byte for byte, and the instance recomputes it from its resources to refuse a
//! mismatched library or description.

use std::fmt::Write as _;

use crate::variables::{Causality, FmuKind, VarType, Variable, UNITS};

/// What the modelDescription says besides the variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Which FMU.
    pub kind: FmuKind,
    /// `modelName`.
    pub model_name: String,
    /// One-line `description`.
    pub description: String,
    /// DefaultExperiment stop time \[s\].
    pub stop_time_s: f64,
    /// DefaultExperiment step size \[s\]: the controller period.
    pub step_size_s: f64,
    /// Whether the outputs depend directly on the inputs at the same instant (the
    /// controller: a sample at a communication point uses that point's inputs).
    pub feedthrough: bool,
}

/// The log categories the FMU reports messages under.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusWarning", "Warnings"),
    ("logStatusDiscard", "A step the FMU could not complete (the run ended: a spin, leaving the course, the end of the scenario)"),
    ("logStatusError", "Errors: a bad argument, a call in the wrong state, a numerical failure"),
    ("logAll", "Everything, including information on initialization"),
];

/// The modelDescription.xml text.
pub fn model_description(header: &Header, vars: &[Variable]) -> String {
    let body = body(header, vars);
    let guid = guid(&body);
    body.replacen(GUID_SLOT, &guid, 1)
}

/// The GUID written into a modelDescription that [`model_description`] made.
pub fn guid_of(xml: &str) -> Option<&str> {
    let start = xml.find("guid=\"")? + 6;
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

const GUID_SLOT: &str = "@GUID@";

fn body(h: &Header, vars: &[Variable]) -> String {
    let mut x = String::with_capacity(400 * vars.len() + 4000);
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{GUID_SLOT}\" \
         description=\"{}\" generationTool=\"multiaxle {}\" variableNamingConvention=\"flat\" \
         numberOfEventIndicators=\"0\">",
        escape(&h.model_name),
        escape(&h.description),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"false\" \
         providesDirectionalDerivative=\"false\"/>",
        h.kind.model_identifier()
    );
    units(&mut x, vars);
    x.push_str("  <LogCategories>\n");
    for (name, what) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            "    <Category name=\"{name}\" description=\"{}\"/>",
            escape(what)
        );
    }
    x.push_str("  </LogCategories>\n");
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"{}\" stepSize=\"{}\"/>",
        real(h.stop_time_s),
        real(h.step_size_s)
    );
    x.push_str("  <ModelVariables>\n");
    for (vr, v) in vars.iter().enumerate() {
        variable(&mut x, vr, v);
    }
    x.push_str("  </ModelVariables>\n");
    structure(&mut x, h, vars);
    x.push_str("</fmiModelDescription>\n");
    x
}

fn units(x: &mut String, vars: &[Variable]) {
    x.push_str("  <UnitDefinitions>\n");
    for (name, exps) in UNITS {
        if !vars.iter().any(|v| v.unit == Some(*name)) {
            continue;
        }
        let _ = write!(x, "    <Unit name=\"{}\"><BaseUnit", escape(name));
        for (base, e) in ["kg", "m", "s", "rad"].iter().zip(exps) {
            if *e != 0 {
                let _ = write!(x, " {base}=\"{e}\"");
            }
        }
        x.push_str("/></Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
}

fn variable(x: &mut String, vr: usize, v: &Variable) {
    let (causality, variability, initial) = match (v.causality, v.discrete) {
        (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
        (Causality::Input, false) => ("input", "continuous", None),
        (Causality::Input, true) => ("input", "discrete", None),
        (Causality::Output, false) => ("output", "continuous", Some("calculated")),
        (Causality::Output, true) => ("output", "discrete", Some("calculated")),
    };
    let _ = write!(
        x,
        "    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
        escape(&v.name),
        escape(&v.description)
    );
    if let Some(i) = initial {
        let _ = write!(x, " initial=\"{i}\"");
    }
    x.push('>');
    let has_start = v.causality != Causality::Output;
    match v.ty {
        VarType::Real => {
            x.push_str("<Real");
            if let Some(u) = v.unit {
                let _ = write!(x, " unit=\"{}\"", escape(u));
            }
            if has_start {
                let _ = write!(x, " start=\"{}\"", real(v.start));
            }
        }
        VarType::Integer => {
            x.push_str("<Integer");
            if has_start {
                let _ = write!(x, " start=\"{}\"", v.start as i32);
            }
        }
        VarType::Boolean => {
            x.push_str("<Boolean");
            if has_start {
                let _ = write!(x, " start=\"{}\"", v.start != 0.0);
            }
        }
    }
    x.push_str("/></ScalarVariable>\n");
}

fn structure(x: &mut String, h: &Header, vars: &[Variable]) {
    let outputs: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Output)
        .collect();
    // Without feedthrough an output depends on no input at the same instant; with it, on
    // every input (an omitted `dependencies` attribute means "all").
    let deps = if h.feedthrough {
        ""
    } else {
        " dependencies=\"\""
    };
    x.push_str("  <ModelStructure>\n    <Outputs>\n");
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{}\"{deps}/>", i + 1);
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{}\"/>", i + 1);
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n");
}

/// An `xs:double` literal that reads back as the same `f64` (Rust's shortest round-trip
/// form).
fn real(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "INF" } else { "-INF" }.into()
    } else {
        format!("{v:?}")
    }
}

/// `s` with the five XML special characters escaped.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A GUID-shaped 128-bit FNV-1a hash of `text` (not cryptographic: it tells versions apart).
pub fn guid(text: &str) -> String {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let mut h = OFFSET;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(PRIME);
    }
    let hex = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_read_back_exactly() {
        for v in [0.1, 1e-10, 0.01, 2.0 / 3.0, 1.0e300, -0.0, 5e-324] {
            let s = real(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(real(f64::INFINITY), "INF");
        assert_eq!(real(f64::NAN), "NaN");
    }

    #[test]
    fn escaping_covers_the_xml_specials() {
        assert_eq!(
            escape("a<b & \"c\" > 'd'"),
            "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;"
        );
    }

    #[test]
    fn fnv_1a_128_matches_its_published_test_vector() {
        // FNV-1a 128-bit of the empty string is the offset basis; of "a" it is
        // d228cb696f1a8caf78912b704e4a8964 (the FNV reference test suite).
        assert_eq!(guid(""), "{6c62272e-07bb-0142-62b8-21756295c58d}");
        assert_eq!(guid("a"), "{d228cb69-6f1a-8caf-7891-2b704e4a8964}");
    }
}
