//! `modelDescription.xml` (FMI 2.0, Co-Simulation) of a scenario's FMU.

use crate::variables::{table, Kind, Role, Variable};
use crate::MODEL_IDENTIFIER;
use retarder_core::scenario::Scenario;

/// Escapes text for an XML attribute.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The FMU's GUID: a hash of the program's version and the scenario's resolved parameters,
/// so that a library refuses a model description of another scenario or version.
pub fn guid(scenario_json: &str) -> String {
    // FNV-1a, 128 bits.
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in env!("CARGO_PKG_VERSION").bytes().chain([0]).chain(scenario_json.bytes()) {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let x = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32])
}

fn number(x: f64) -> String {
    // Shortest text that reads back to the same double.
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

fn scalar(k: usize, v: &Variable) -> String {
    let (causality, variability, initial) = match (&v.role, v.kind) {
        (Role::Output(_), _) => ("output", "continuous", None),
        (Role::Input(_), Kind::Integer) => ("input", "discrete", None),
        (Role::Input(_), _) => ("input", "continuous", None),
        (Role::Switch(_) | Role::Parameter(_), _) => ("parameter", "fixed", Some("exact")),
    };
    let mut attrs = String::new();
    if let Some(u) = v.unit.filter(|_| v.kind == Kind::Real) {
        attrs.push_str(&format!(" unit=\"{}\"", escape(u.name)));
    }
    if !matches!(v.role, Role::Output(_)) {
        let start = match v.kind {
            Kind::Boolean => (if v.start != 0.0 { "true" } else { "false" }).to_string(),
            Kind::Integer => format!("{}", v.start as i64),
            Kind::Real => number(v.start),
        };
        attrs.push_str(&format!(" start=\"{start}\""));
    }
    let ty = match v.kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
    };
    let initial = initial.map_or(String::new(), |i| format!(" initial=\"{i}\""));
    format!(
        "    <!-- {} --><ScalarVariable name=\"{}\" valueReference=\"{k}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"{initial}><{ty}{attrs}/></ScalarVariable>\n",
        k + 1,
        escape(&v.name),
        escape(&v.description)
    )
}

/// The model description of the scenario's FMU (its resolved parameters as
/// `scenario_json`), and the GUID in it.
pub fn model_description(sc: &Scenario, scenario_json: &str, generated: &str) -> Result<(String, String), String> {
    let vars = table(sc)?;
    let guid = guid(scenario_json);
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{guid}\" description=\"{}\" generationTool=\"retarder {}\" generationDateAndTime=\"{generated}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
        escape(&sc.name),
        escape(&format!("retarder: {} level of scenario {} (docs/fmu.md)", sc.level.name(), sc.name)),
        env!("CARGO_PKG_VERSION"),
    ));
    x.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>\n"
    ));
    let units: Vec<_> = vars.iter().filter(|v| v.kind == Kind::Real).filter_map(|v| v.unit).collect();
    x.push_str(&crate::units::definitions(&units));
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"0\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
        number(sc.simulation.duration_s),
        number(sc.simulation.output_interval_s)
    ));
    x.push_str("  <ModelVariables>\n");
    for (k, v) in vars.iter().enumerate() {
        x.push_str(&scalar(k, v));
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = (0..vars.len()).filter(|&k| matches!(vars[k].role, Role::Output(_))).collect();
    for k in &outputs {
        x.push_str(&format!("      <Unknown index=\"{}\"/>\n", k + 1));
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for k in &outputs {
        x.push_str(&format!("      <Unknown index=\"{}\"/>\n", k + 1));
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    Ok((x, guid))
}
