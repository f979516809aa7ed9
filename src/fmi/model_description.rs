//! `modelDescription.xml` generated from the variable table (FMI 2.0, chapter 2.2
//! and 4.3 of the standard): units, log categories, default experiment, model
//! variables, and a ModelStructure listing every output as an output and as an
//! initial unknown.

use super::model::Model;
use super::variables::{Causality, Unit};
use super::LOG_CATEGORIES;
use std::fmt::Write;

/// Escape text for an XML attribute value.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The model description of `model` with the given `guid` (empty when the GUID
/// itself is being computed from this text).
pub fn generate(model: &Model, guid: &str) -> String {
    let mut x = String::new();
    let table = &model.table;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" author="uvlm" version="{}" generationTool="uvlm fmu-build {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&model.name),
        escape(guid),
        escape(&format!(
            "Unsteady vortex-lattice aerodynamics (ABSOLUT method) of the aircraft '{}': \
             flight state in, aerodynamic loads out",
            model.name
        )),
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        escape(&model.model_identifier)
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in Unit::ALL {
        let base: String = u
            .base_units()
            .iter()
            .map(|(n, e)| format!(r#" {n}="{e}""#))
            .collect();
        let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(u.name()));
        let _ = writeln!(x, "      <BaseUnit{base}/>");
        if let Some((name, factor)) = u.display_unit() {
            let _ = writeln!(
                x,
                r#"      <DisplayUnit name="{}" factor="{factor:?}"/>"#,
                escape(name)
            );
        }
        let _ = writeln!(x, "    </Unit>");
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(description)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{:?}" stepSize="{:?}"/>"#,
        model.stop_time, model.step_size
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (vr, v) in table.variables.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", vr + 1);
        let initial = v
            .initial()
            .map(|i| format!(r#" initial="{i}""#))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{}"{initial}>"#,
            escape(&v.name),
            escape(&v.description),
            v.causality.name(),
            v.variability(),
        );
        let mut attrs = String::new();
        if let Some(u) = v.unit {
            let _ = write!(attrs, r#" unit="{}""#, escape(u.name()));
            if let Some((d, _)) = u.display_unit() {
                let _ = write!(attrs, r#" displayUnit="{}""#, escape(d));
            }
        }
        if let Some(start) = &v.start {
            let _ = write!(attrs, r#" start="{}""#, escape(&start.to_xml()));
        }
        if let Some(min) = v.min {
            let min = match v.ty {
                super::variables::Type::Integer => format!("{}", min as i64),
                _ => format!("{min:?}"),
            };
            let _ = write!(attrs, r#" min="{min}""#);
        }
        let _ = writeln!(x, "      <{}{attrs}/>", v.ty.name());
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let outputs: String = table
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| format!("      <Unknown index=\"{}\"/>\n", i + 1))
        .collect();
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = write!(x, "    <Outputs>\n{outputs}    </Outputs>\n");
    let _ = write!(
        x,
        "    <InitialUnknowns>\n{outputs}    </InitialUnknowns>\n"
    );
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
