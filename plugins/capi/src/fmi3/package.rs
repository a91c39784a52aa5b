//! Writing an FMU (FMI 3.0, section 2.5): a ZIP archive with `modelDescription.xml`,
//! `binaries/x86_64-linux/vtol.so` (this library) and `resources/` (the aircraft file and
//! the settings). The start values of the inputs are the commands of the trim at the
//! parameters, computed here as the instance will compute them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vtol_dynamics::simulation::{parse_overrides, Simulation, SimulationError};
use vtol_dynamics::trim::FlightCondition;

use super::settings::Settings;
use super::variables::{variables, Causality, Quantity};

/// The model identifier: the library's name inside the FMU.
pub const MODEL_IDENTIFIER: &str = "vtol";

/// Why an FMU cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// The aircraft does not load or trim.
    #[error("{path}")]
    Aircraft {
        /// The aircraft file.
        path: PathBuf,
        /// Why.
        #[source]
        source: SimulationError,
    },
    /// A file cannot be read or written.
    #[error("{what} {}", path.display())]
    Io {
        /// What was being done.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// No engine library where a program looked for it.
    #[error("no libvtol_capi.so beside {}: build it (cargo build --workspace --release) or name it", beside.display())]
    NoLibrary {
        /// The program beside which it was looked for.
        beside: PathBuf,
    },
}

/// The engine's shared library beside the program `exe` (or in `deps/` there, where test
/// builds put it), as `cargo build --workspace` leaves it.
pub fn library_beside(exe: &Path) -> Result<PathBuf, PackageError> {
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join("libvtol_capi.so"), dir.join("deps/libvtol_capi.so")];
    candidates.into_iter().find(|c| c.exists()).ok_or_else(|| PackageError::NoLibrary { beside: exe.to_path_buf() })
}

/// What goes into an FMU.
#[derive(Clone, Debug)]
pub struct FmuSpec {
    /// The aircraft file.
    pub aircraft: PathBuf,
    /// Its `PATH=VALUE` overrides.
    pub overrides: Vec<String>,
    /// The trim the instance starts from (and the parameters' start values).
    pub trim_airspeed_m_s: f64,
    /// Trim climb rate, m/s.
    pub trim_climb_rate_m_s: f64,
    /// Trim altitude, m.
    pub trim_altitude_m: f64,
    /// The engine's fixed step, s.
    pub engine_dt_s: f64,
    /// This library's shared object (libvtol_capi.so).
    pub library: PathBuf,
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuReport {
    /// The aircraft's content hash (the instantiation token without braces).
    pub hash: String,
    /// Number of inputs, outputs and parameters.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
    /// Parameters.
    pub parameters: usize,
}

impl FmuReport {
    /// The line `vtol fmu` prints for the FMU written to `fmu` with the engine step `dt_s`.
    pub fn summary(&self, fmu: &Path, dt_s: f64) -> String {
        let (i, o, p) = (self.inputs, self.outputs, self.parameters);
        format!("wrote {} (FMI 3.0 co-simulation: {i} inputs, {o} outputs, {p} parameters; engine step {dt_s} s)", fmu.display())
    }
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> PackageError + 'a {
    move |source| PackageError::Io { what, path: path.to_path_buf(), source }
}

/// Writes the FMU of `spec` to `output`.
pub fn write_fmu(spec: &FmuSpec, output: &Path) -> Result<FmuReport, PackageError> {
    let aircraft_error = |source| PackageError::Aircraft { path: spec.aircraft.clone(), source };
    let overrides = parse_overrides(&spec.overrides).map_err(aircraft_error)?;
    let mut sim = Simulation::from_file(&spec.aircraft, &overrides, spec.engine_dt_s).map_err(aircraft_error)?;
    let condition = FlightCondition {
        altitude_m: spec.trim_altitude_m,
        ..FlightCondition::with_climb_rate(spec.trim_airspeed_m_s, spec.trim_climb_rate_m_s)
    };
    sim.trim(&condition).map_err(aircraft_error)?;
    let file_name = spec.aircraft.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "aircraft.toml".into());
    let settings = Settings {
        aircraft_file: file_name.clone(),
        overrides: spec.overrides.clone(),
        trim_airspeed_m_s: spec.trim_airspeed_m_s,
        trim_climb_rate_m_s: spec.trim_climb_rate_m_s,
        trim_altitude_m: spec.trim_altitude_m,
        engine_dt_s: spec.engine_dt_s,
    };
    let (xml, report) = model_description(&sim, &settings);
    let aircraft_text = std::fs::read(&spec.aircraft).map_err(io("cannot read", &spec.aircraft))?;
    let library = std::fs::read(&spec.library).map_err(io("cannot read the library", &spec.library))?;
    let settings_text = settings.to_text();
    let entries: [(String, &[u8]); 4] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("binaries/x86_64-linux/{MODEL_IDENTIFIER}.so"), &library),
        (format!("resources/{file_name}"), &aircraft_text),
        ("resources/settings.txt".into(), settings_text.as_bytes()),
    ];
    let archive = zip_stored(&entries);
    std::fs::write(output, archive).map_err(io("cannot write", output))?;
    Ok(report)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The SI units the variables use, as FMI base-unit exponents (kg, m, s, rad).
const UNITS: [(&str, &str); 9] = [
    ("s", r#"s="1""#),
    ("m", r#"m="1""#),
    ("m/s", r#"m="1" s="-1""#),
    ("rad", r#"rad="1""#),
    ("rad/s", r#"rad="1" s="-1""#),
    ("N", r#"kg="1" m="1" s="-2""#),
    ("N.m", r#"kg="1" m="2" s="-2""#),
    ("W", r#"kg="1" m="2" s="-3""#),
    ("1", ""),
];

/// modelDescription.xml of the trimmed `sim` with `settings`.
pub fn model_description(sim: &Simulation, settings: &Settings) -> (String, FmuReport) {
    let vars = variables(sim);
    let ac = sim.aircraft();
    let hash = ac.hash.hex();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{{{hash}}}\" description=\"{} (vtol-sim flight dynamics, RK4 at {} s)\" generationTool=\"vtol {}\" variableNamingConvention=\"flat\">",
        escape(&ac.name),
        escape(&ac.name),
        settings.engine_dt_s,
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" fixedInternalStepSize=\"{:?}\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"false\" hasEventMode=\"false\" providesIntermediateUpdate=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\"/>",
        settings.engine_dt_s
    );
    // The aircraft file's units (rpm, deg, ...) as display units of the SI ones: display =
    // value / scale (FMI 3.0, 2.4.3: display = factor · value + offset).
    let display = |i: usize| {
        let e = &ac.effectors[i];
        let si = vars.iter().find(|v| v.quantity == Quantity::Command(i)).map_or("", |v| v.unit);
        (e.unit != si && e.scale.is_finite() && e.scale != 0.0).then(|| (si, e.unit.clone(), 1.0 / e.scale))
    };
    let mut display_units: Vec<(&str, String, f64)> = Vec::new();
    for d in (0..ac.n_effectors()).filter_map(display) {
        if !display_units.iter().any(|(si, name, _)| *si == d.0 && *name == d.1) {
            display_units.push(d);
        }
    }
    x.push_str("  <UnitDefinitions>\n");
    for (name, exponents) in UNITS {
        let _ = write!(x, "    <Unit name=\"{}\"><BaseUnit {exponents}/>", escape(name));
        for (_, d, factor) in display_units.iter().filter(|(si, _, _)| *si == name) {
            let _ = write!(x, "<DisplayUnit name=\"{}\" factor=\"{factor:?}\"/>", escape(d));
        }
        x.push_str("</Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
    let _ = writeln!(x, "  <DefaultExperiment startTime=\"0\" stopTime=\"10\" stepSize=\"{:?}\"/>", settings.engine_dt_s);
    x.push_str("  <ModelVariables>\n");
    let (mut inputs, mut outputs, mut parameters) = (0, 0, 0);
    for v in &vars {
        let (causality, variability, start) = match (v.causality, v.quantity) {
            (Causality::Independent, _) => ("independent", "continuous", None),
            (Causality::Parameter, Quantity::TrimAirspeed) => ("parameter", "fixed", Some(settings.trim_airspeed_m_s)),
            (Causality::Parameter, Quantity::TrimClimbRate) => ("parameter", "fixed", Some(settings.trim_climb_rate_m_s)),
            (Causality::Parameter, Quantity::EngineStep) => ("parameter", "fixed", Some(settings.engine_dt_s)),
            (Causality::Parameter, _) => ("parameter", "fixed", Some(settings.trim_altitude_m)),
            (Causality::Input, Quantity::Command(i)) => ("input", "continuous", Some(sim.commands()[i])),
            (Causality::Input, _) => ("input", "continuous", Some(0.0)),
            (Causality::Output, _) => ("output", "continuous", None),
        };
        match v.causality {
            Causality::Input => inputs += 1,
            Causality::Output => outputs += 1,
            Causality::Parameter => parameters += 1,
            Causality::Independent => {}
        }
        let start = start.map(|s| format!(" start=\"{s:?}\"")).unwrap_or_default();
        let display_unit = match v.quantity {
            Quantity::Command(i) => display(i).map(|(_, d, _)| format!(" displayUnit=\"{}\"", escape(&d))).unwrap_or_default(),
            _ => String::new(),
        };
        let _ = writeln!(
            x,
            "    <Float64 name=\"{}\" valueReference=\"{}\" causality=\"{causality}\" variability=\"{variability}\" unit=\"{}\"{display_unit} description=\"{}\"{start}/>",
            escape(&v.name),
            v.value_reference,
            escape(v.unit),
            escape(&v.description)
        );
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(x, "    <Output valueReference=\"{}\"/>", v.value_reference);
    }
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"/>", v.value_reference);
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    (x, FmuReport { hash, inputs, outputs, parameters })
}

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) as ZIP uses it.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// A ZIP archive of `entries` stored without compression (PKWARE APPNOTE 6.3: local file
/// headers, then the central directory and its end record; no ZIP64, every entry < 4 GiB).
fn zip_stored(entries: &[(String, &[u8])]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    let le16 = |v: &mut Vec<u8>, x: u16| v.extend_from_slice(&x.to_le_bytes());
    let le32 = |v: &mut Vec<u8>, x: u32| v.extend_from_slice(&x.to_le_bytes());
    for (name, data) in entries {
        let (crc, size, offset) = (crc32(data), data.len() as u32, out.len() as u32);
        // Local file header: version 2.0, no flags, stored, time/date 1980-01-01 00:00.
        le32(&mut out, 0x0403_4b50);
        for v in [20u16, 0, 0, 0, 0x21] {
            le16(&mut out, v);
        }
        for v in [crc, size, size] {
            le32(&mut out, v);
        }
        le16(&mut out, name.len() as u16);
        le16(&mut out, 0);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        // Its central directory entry.
        le32(&mut central, 0x0201_4b50);
        for v in [20u16, 20, 0, 0, 0, 0x21] {
            le16(&mut central, v);
        }
        for v in [crc, size, size] {
            le32(&mut central, v);
        }
        for v in [name.len() as u16, 0, 0, 0, 0] {
            le16(&mut central, v);
        }
        le32(&mut central, 0);
        le32(&mut central, offset);
        central.extend_from_slice(name.as_bytes());
    }
    let (central_offset, central_size) = (out.len() as u32, central.len() as u32);
    out.extend_from_slice(&central);
    le32(&mut out, 0x0605_4b50);
    for v in [0u16, 0, entries.len() as u16, entries.len() as u16] {
        le16(&mut out, v);
    }
    le32(&mut out, central_size);
    le32(&mut out, central_offset);
    le16(&mut out, 0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_standard_check_string() {
        // The CRC-32 check value of "123456789" (every CRC catalogue lists 0xCBF43926).
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }
}
