//! What an FMU holds: which model (a vehicle with the built-in driver or open-loop pedals, or a
//! bench), the file, and the variables both the model description and the binary derive from it
//! in the same order — so a value reference means the same thing on both sides.
//!
//! Variable order (value references): `0` the independent variable `time`; then every recorded
//! signal as an output (less those that only echo an input); then the inputs; then the FMU's own
//! parameter `fmu.max_step_s`; then every scalar of the file ([`crate::flat`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::flat::{self, Scalar};
use crate::model::Model;
use crate::units;

/// The name of the FMU's own file under `resources/`.
pub const CONFIG_FILE: &str = "tractive-fmu.toml";

/// The C identifier of the binary and of the model (`binaries/<platform>/tractive.so`).
pub const MODEL_IDENTIFIER: &str = "tractive";

/// What the pedals of a vehicle FMU come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriverKind {
    /// The file's (or the default) driver follows the inputs `speed_ref_mps` and
    /// `speed_ref_preview_mps`.
    Builtin,
    /// The inputs `throttle` and `brake` are the pedals.
    OpenLoop,
}

/// What the FMU simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Source {
    /// A vehicle on the road (the dynamic mode), with the VCU.
    Vehicle {
        /// Where the pedals come from.
        driver: DriverKind,
    },
    /// A machine on a test bench, fed by its terminal voltages, with a load torque.
    Bench,
}

/// `resources/tractive-fmu.toml`: the source and the file's name beside it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Config {
    /// The model.
    #[serde(flatten)]
    pub source: Source,
    /// The vehicle or bench file's name under `resources/`.
    pub file: String,
}

/// A variable's causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `time`.
    Independent,
    /// A recorded signal.
    Output,
    /// An input, set at any time.
    Input,
    /// A parameter, set before the end of initialisation (FMI variability `fixed`).
    Parameter,
}

/// One variable of the model description.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name: a signal's column name, an input's name, a parameter's dotted key.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Start value (its type is the variable's type); time and outputs are Real without one.
    pub start: Scalar,
    /// Unit, if any.
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: String,
    /// Allowed range of an input, if bounded.
    pub range: Option<(f64, f64)>,
}

/// The FMU's content and variables.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The model and file name.
    pub config: Config,
    /// The file's text.
    pub text: String,
    /// The file's folder (an unpacked FMU's `resources/`), for relative paths in it.
    pub base_dir: Option<std::path::PathBuf>,
    /// The model's name (the file's `name`).
    pub model_name: String,
    /// All variables; a variable's value reference is its index.
    pub variables: Vec<Variable>,
    /// Per output (in variable order), its position in the model's recorded signals.
    pub output_index: Vec<usize>,
    /// Value reference of the first input.
    pub first_input: usize,
    /// Number of inputs.
    pub n_inputs: usize,
    /// Value reference of `fmu.max_step_s`; the file's scalars follow it.
    pub max_step_vr: usize,
    /// The default (and largest allowed) internal step, s.
    pub default_max_step_s: f64,
    /// The instantiation token (GUID), from the content.
    pub token: String,
}

impl Spec {
    /// The spec of `config` with the file's `text` (the file's folder resolves relative paths in
    /// it). The model is built once with the file as written, to list its signals.
    pub fn new(config: Config, text: String, base_dir: Option<&Path>) -> Result<Self, String> {
        Self::new_named(config, text, base_dir, None)
    }

    /// [`Spec::new`], its errors naming the file `name` (the path a user gave) if given.
    pub fn new_named(
        config: Config,
        text: String,
        base_dir: Option<&Path>,
        name: Option<&str>,
    ) -> Result<Self, String> {
        let model = Model::build_named(config.source, &text, base_dir, name)?;
        let inputs = model.inputs();
        let mut variables = vec![Variable {
            name: "time".into(),
            causality: Causality::Independent,
            start: Scalar::Real(0.0),
            unit: Some("s"),
            description: "simulation time".into(),
            range: None,
        }];
        let mut output_index = Vec::new();
        for (k, s) in model.signals().iter().enumerate() {
            if inputs.iter().any(|i| i.name == s.name) || model.hides(&s.name) {
                continue;
            }
            output_index.push(k);
            variables.push(Variable {
                name: s.name.clone(),
                causality: Causality::Output,
                start: Scalar::Real(0.0),
                unit: Some(s.unit),
                description: s.description.clone(),
                range: None,
            });
        }
        let first_input = variables.len();
        for i in &inputs {
            variables.push(Variable {
                name: i.name.into(),
                causality: Causality::Input,
                start: Scalar::Real(0.0),
                unit: Some(i.unit),
                description: i.description.clone(),
                range: i.range,
            });
        }
        let max_step_vr = variables.len();
        let default_max_step_s = model.recommended_step_s();
        variables.push(Variable {
            name: "fmu.max_step_s".into(),
            causality: Causality::Parameter,
            start: Scalar::Real(default_max_step_s),
            unit: Some("s"),
            description: "largest internal (micro) step inside doStep, s; at most the default, which the model's fastest states allow".into(),
            range: None,
        });
        for (name, value) in flat::scalars(&text)? {
            if variables.iter().any(|v| v.name == name) {
                return Err(format!("the file's key `{name}` has the name of a signal or input"));
            }
            let unit = units::of_key(&flat::without_indices(&name));
            variables.push(Variable {
                name: name.clone(),
                causality: Causality::Parameter,
                start: value,
                unit,
                description: format!("the file's `{name}`"),
                range: None,
            });
        }
        let model_name = match flat::scalars(&text)?.into_iter().find(|(n, _)| n == "name") {
            Some((_, Scalar::String(s))) => s,
            _ => config.file.clone(),
        };
        let token = token(&config, &text);
        Ok(Self {
            config,
            text,
            base_dir: base_dir.map(Path::to_path_buf),
            model_name,
            variables,
            output_index,
            first_input,
            n_inputs: inputs.len(),
            max_step_vr,
            default_max_step_s,
            token,
        })
    }

    /// Reads the spec from an unpacked FMU's `resources/` folder.
    pub fn from_resources(dir: &Path) -> Result<Self, String> {
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name)).map_err(|e| format!("{}: {e}", dir.join(name).display()))
        };
        let config: Config =
            toml::from_str(&read(CONFIG_FILE)?).map_err(|e| format!("{CONFIG_FILE}: {e}"))?;
        let text = read(&config.file)?;
        Self::new(config, text, Some(dir))
    }

    /// The files of `resources/`: the FMU's own file and the vehicle or bench file, by name.
    pub fn resources(&self) -> [(String, String); 2] {
        [(CONFIG_FILE.to_owned(), self.config_text()), (self.config.file.clone(), self.text.clone())]
    }

    /// `resources/tractive-fmu.toml`'s text.
    pub fn config_text(&self) -> String {
        // Two plain strings and a tag: serialising it cannot fail.
        toml::to_string(&self.config).unwrap_or_default()
    }
}

/// A GUID-shaped digest of the content (two 64-bit FNV-1a hashes): the model description and the
/// binary agree when they were made from the same file and source.
fn token(config: &Config, text: &str) -> String {
    let fnv = |seed: u64| {
        let mut h = seed;
        for b in format!("{:?}\n{}\n{text}", config.source, config.file).bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}
