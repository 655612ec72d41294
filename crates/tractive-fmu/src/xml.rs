//! `modelDescription.xml` for FMI 2.0 and FMI 3.0 co-simulation, written from a [`Spec`]: the
//! variables in value-reference order with their units (every unit used is declared under
//! `UnitDefinitions`), the capabilities this binary has, and the model structure (every output
//! is an output and an initial unknown). Text is escaped for XML attributes.

use std::fmt::Write;

use crate::flat::Scalar;
use crate::spec::{Causality, MODEL_IDENTIFIER, Spec, Variable};

/// The FMI version of a model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    Two,
    /// FMI 3.0.
    Three,
}

impl FmiVersion {
    /// The folder of the binary inside the FMU (`binaries/<platform>/`).
    pub fn platform_folder(self) -> &'static str {
        match self {
            Self::Two => "linux64",
            Self::Three => "x86_64-linux",
        }
    }
}

/// XML-escaped text for an attribute value.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' => out.push(' '),
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

/// A float as XML Schema `double` text (shortest round-trip form).
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn units(spec: &Spec) -> Vec<&'static str> {
    let mut u: Vec<&'static str> = spec.variables.iter().filter_map(|v| v.unit).collect();
    u.sort_unstable();
    u.dedup();
    u
}

fn causality(v: &Variable) -> (&'static str, &'static str) {
    match v.causality {
        Causality::Independent => ("independent", "continuous"),
        Causality::Output => ("output", "continuous"),
        Causality::Input => ("input", "continuous"),
        Causality::Parameter => ("parameter", "fixed"),
    }
}

fn header(spec: &Spec, version: &str, token_attr: &str, out: &mut String) {
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let what = match spec.config.source {
        crate::spec::Source::Vehicle { driver } => format!("vehicle on the road, {driver:?} pedals"),
        crate::spec::Source::Bench => "machine on a test bench".into(),
    };
    let _ = writeln!(
        out,
        r#"<fmiModelDescription fmiVersion="{version}" modelName="{}" {token_attr}="{}" description="{}" generationTool="tractive {}" variableNamingConvention="flat">"#,
        escape(&spec.model_name),
        spec.token,
        escape(&format!("tractive: {what} ({})", spec.config.file)),
        env!("CARGO_PKG_VERSION"),
    );
}

fn experiment(spec: &Spec, out: &mut String) {
    let _ = writeln!(out, r#"  <DefaultExperiment startTime="0.0" stepSize="{}"/>"#, num(default_step(spec)));
}

/// The default communication step: 0.1 s for a vehicle, the internal step for a bench.
fn default_step(spec: &Spec) -> f64 {
    match spec.config.source {
        crate::spec::Source::Vehicle { .. } => 0.1,
        crate::spec::Source::Bench => spec.default_max_step_s,
    }
}

/// The FMI 2.0 model description.
pub fn fmi2(spec: &Spec) -> String {
    let mut out = String::new();
    header(spec, "2.0", "guid", &mut out);
    let _ = writeln!(
        out,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>"#
    );
    out.push_str("  <UnitDefinitions>\n");
    for u in units(spec) {
        let _ = writeln!(out, r#"    <Unit name="{}"/>"#, escape(u));
    }
    out.push_str("  </UnitDefinitions>\n");
    experiment(spec, &mut out);
    out.push_str("  <ModelVariables>\n");
    for (vr, v) in spec.variables.iter().enumerate() {
        let (c, var) = causality(v);
        let _ = writeln!(
            out,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{c}" variability="{var}">"#,
            escape(&v.name),
            escape(&v.description)
        );
        let unit = v.unit.map(|u| format!(r#" unit="{}""#, escape(u))).unwrap_or_default();
        let range =
            v.range.map(|(lo, hi)| format!(r#" min="{}" max="{}""#, num(lo), num(hi))).unwrap_or_default();
        let has_start = matches!(v.causality, Causality::Input | Causality::Parameter);
        let elem = match (&v.start, has_start) {
            (Scalar::Real(_), false) => format!("<Real{unit}/>"),
            (Scalar::Real(x), true) => format!(r#"<Real{unit}{range} start="{}"/>"#, num(*x)),
            (Scalar::Integer(i), _) => format!(r#"<Integer start="{i}"/>"#),
            (Scalar::Boolean(b), _) => format!(r#"<Boolean start="{b}"/>"#),
            (Scalar::String(s), _) => format!(r#"<String start="{}"/>"#, escape(s)),
        };
        let _ = writeln!(out, "      {elem}\n    </ScalarVariable>");
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k + 1)
        .collect();
    for k in &outputs {
        let _ = writeln!(out, r#"      <Unknown index="{k}"/>"#);
    }
    out.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for k in &outputs {
        let _ = writeln!(out, r#"      <Unknown index="{k}"/>"#);
    }
    out.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The FMI 3.0 model description.
pub fn fmi3(spec: &Spec) -> String {
    let mut out = String::new();
    header(spec, "3.0", "instantiationToken", &mut out);
    let _ = writeln!(
        out,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesIntermediateUpdate="false" hasEventMode="false"/>"#
    );
    out.push_str("  <UnitDefinitions>\n");
    for u in units(spec) {
        let _ = writeln!(out, r#"    <Unit name="{}"/>"#, escape(u));
    }
    out.push_str("  </UnitDefinitions>\n");
    experiment(spec, &mut out);
    out.push_str("  <ModelVariables>\n");
    for (vr, v) in spec.variables.iter().enumerate() {
        let (c, var) = causality(v);
        let common = format!(
            r#"name="{}" valueReference="{vr}" description="{}" causality="{c}" variability="{var}""#,
            escape(&v.name),
            escape(&v.description)
        );
        let unit = v.unit.map(|u| format!(r#" unit="{}""#, escape(u))).unwrap_or_default();
        let range =
            v.range.map(|(lo, hi)| format!(r#" min="{}" max="{}""#, num(lo), num(hi))).unwrap_or_default();
        let has_start = matches!(v.causality, Causality::Input | Causality::Parameter);
        let elem = match (&v.start, has_start) {
            (Scalar::Real(_), false) => format!("<Float64 {common}{unit}/>"),
            (Scalar::Real(x), true) => format!(r#"<Float64 {common}{unit}{range} start="{}"/>"#, num(*x)),
            (Scalar::Integer(i), _) => format!(r#"<Int32 {common} start="{i}"/>"#),
            (Scalar::Boolean(b), _) => format!(r#"<Boolean {common} start="{b}"/>"#),
            (Scalar::String(s), _) => format!(r#"<String {common}><Start value="{}"/></String>"#, escape(s)),
        };
        let _ = writeln!(out, "    {elem}");
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<usize> = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k)
        .collect();
    for vr in &outputs {
        let _ = writeln!(out, r#"    <Output valueReference="{vr}"/>"#);
    }
    for vr in &outputs {
        let _ = writeln!(out, r#"    <InitialUnknown valueReference="{vr}"/>"#);
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn escapes_attribute_text() {
        assert_eq!(escape(r#"a<b & "c" 'd'>"#), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
        assert_eq!(escape("x\ny\u{1}"), "x y");
    }
}
