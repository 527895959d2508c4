//! Reading a scenario: text, `--set` overrides, then typed deserialisation
//! and validation, every error naming the file, line and key.

use super::Scenario;
use crate::material::{Material, MaterialError};
use crate::tomltext::{line_of, locate, place};
use std::path::{Path, PathBuf};

/// A scenario that cannot be used, with where and what.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{origin}:{line}: {message}")]
    Parse {
        origin: String,
        line: usize,
        message: String,
    },
    #[error("{origin}{}: key `{key}`: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        origin: String,
        line: Option<usize>,
        key: String,
        message: String,
    },
    #[error("--set {arg}: {message}")]
    Override { arg: String, message: String },
    #[error("{origin}: material `{name}`")]
    Material {
        origin: String,
        name: String,
        source: MaterialError,
    },
}

/// The dotted key of a `--set KEY.PATH=VALUE` argument, trimmed (the whole
/// argument when it has no `=`, which applying it refuses).
pub fn override_key(arg: &str) -> &str {
    arg.split_once('=').map_or(arg, |(k, _)| k).trim()
}

/// Applies one `key.path=value` override to the document text. The value is
/// read as TOML (number, boolean, quoted string, array); anything that does
/// not parse as TOML is taken as a bare string.
fn apply_override(doc: &mut toml_edit::DocumentMut, arg: &str) -> Result<(), ScenarioError> {
    let err = |m: &str| ScenarioError::Override {
        arg: arg.to_string(),
        message: m.to_string(),
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY.PATH=VALUE"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|p| p.is_empty()) {
        return Err(err("the key path is empty or has an empty part"));
    }
    // `time.t_end_s=` was taken as the empty string, and refused later as a
    // string where a number belongs.
    if raw.trim().is_empty() {
        return Err(err(
            "no value after `=`: give one (an empty string is written \"\")",
        ));
    }
    let value: toml_edit::Value = raw
        .trim()
        .parse()
        .unwrap_or_else(|_| toml_edit::Value::from(raw.trim()));
    let parts: Vec<&str> = key.split('.').collect();
    let mut table: &mut dyn toml_edit::TableLike = doc.as_table_mut();
    let mut k = 0;
    while k + 1 < parts.len() {
        let part = parts[k];
        let index = parts.get(k + 1).and_then(|p| p.parse::<usize>().ok());
        let entry = table.entry(part).or_insert(toml_edit::table());
        table = match (index, entry) {
            // `bodies.1.x`: an element of an array of tables or inline tables.
            (Some(i), toml_edit::Item::ArrayOfTables(a)) => {
                let len = a.len();
                k += 1;
                a.get_mut(i)
                    .map(|t| t as &mut dyn toml_edit::TableLike)
                    .ok_or_else(|| {
                        err(&format!(
                            "`{part}` has {len} entries, index {i} is out of range"
                        ))
                    })?
            }
            (Some(i), toml_edit::Item::Value(toml_edit::Value::Array(a))) => {
                let len = a.len();
                k += 1;
                match a.get_mut(i) {
                    Some(toml_edit::Value::InlineTable(t)) => t as &mut dyn toml_edit::TableLike,
                    Some(_) => return Err(err(&format!("`{part}.{i}` is a value, not a table"))),
                    None => {
                        return Err(err(&format!(
                            "`{part}` has {len} entries, index {i} is out of range"
                        )));
                    }
                }
            }
            (_, entry) => {
                let array_len = match &*entry {
                    toml_edit::Item::ArrayOfTables(a) => Some(a.len()),
                    toml_edit::Item::Value(toml_edit::Value::Array(a)) => Some(a.len()),
                    _ => None,
                };
                match (array_len, parts.get(k + 1)) {
                    // `bodies.-1.x`, `bodies.first.x`: an array is indexed
                    // from 0.
                    (Some(len), Some(next)) => {
                        return Err(err(&format!(
                            "`{part}` is an array of {len}: `{next}` is not an index of it (0 to {})",
                            len.saturating_sub(1)
                        )));
                    }
                    _ => entry
                        .as_table_like_mut()
                        .ok_or_else(|| err(&format!("`{part}` is a value, not a table")))?,
                }
            }
        };
        k += 1;
    }
    if k >= parts.len() {
        return Err(err(
            "the key path ends in an array index; name a key of the element",
        ));
    }
    let last = parts[k];
    match table.get_mut(last) {
        // A whole table may be replaced by an inline table: `impact={...}`.
        Some(item) if item.is_table_like() && !value.is_inline_table() => {
            return Err(err(&format!(
                "`{last}` is a table, not a value: give an inline table `{{ ... }}` to replace it"
            )));
        }
        Some(item) => *item = toml_edit::Item::Value(value),
        None => {
            table.insert(last, toml_edit::Item::Value(value));
        }
    }
    Ok(())
}

/// Accuracy presets for collision scenes, chosen from the speed-against-error
/// measurements of docs/speed-vs-error.md: `interactive` for the workbench
/// (a frame a second or better on a laptop), `survey` for grids such as
/// Table 3 (minutes per run), `publication` for the paper's resolution.
/// Selected by `run.preset` in a scene or `--set run.preset=NAME`.
pub const PRESETS: &[(&str, &[(&str, &str)])] = &[
    (
        "interactive",
        &[
            ("setup.particles", "2000"),
            ("gravity.theta", "0.7"),
            ("gravity.substeps", "32"),
        ],
    ),
    (
        "survey",
        &[
            ("setup.particles", "5000"),
            ("gravity.theta", "0.5"),
            ("gravity.substeps", "32"),
        ],
    ),
    (
        "publication",
        &[
            ("setup.particles", "20000"),
            ("gravity.theta", "0.5"),
            ("gravity.substeps", "32"),
        ],
    ),
];

/// The values of a preset, or `None` for an unknown name.
pub fn preset(name: &str) -> Option<&'static [(&'static str, &'static str)]> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// The preset a document asks for: the last `--set run.preset=...`, else
/// the file's `run.preset`.
fn preset_name(doc: &toml_edit::DocumentMut, overrides: &[String]) -> Option<String> {
    let from_set = overrides.iter().rev().find_map(|o| {
        let (k, v) = o.split_once('=')?;
        (k.trim() == "run.preset").then(|| v.trim().trim_matches('"').to_string())
    });
    from_set.or_else(|| doc.get("run")?.get("preset")?.as_str().map(str::to_string))
}

/// Writes a preset's values into the document (before `--set`).
fn apply_preset(
    doc: &mut toml_edit::DocumentMut,
    name: &str,
    origin: &str,
    text: &str,
) -> Result<(), ScenarioError> {
    let invalid = |message: String| ScenarioError::Invalid {
        origin: origin.to_string(),
        line: locate(text, "run.preset"),
        key: "run.preset".into(),
        message,
    };
    let values = preset(name).ok_or_else(|| {
        let known: Vec<String> = PRESETS.iter().map(|(n, _)| format!("`{n}`")).collect();
        invalid(format!(
            "unknown preset `{name}`; known: {}",
            known.join(", ")
        ))
    })?;
    let kind = doc
        .get("setup")
        .and_then(|s| s.get("kind"))
        .and_then(|k| k.as_str())
        .unwrap_or("");
    if kind != "collision" {
        return Err(invalid(format!(
            "presets set the resolution of collision scenes (setup.kind = \"collision\"); this scene's setup is `{kind}`"
        )));
    }
    let has_gravity = doc.get("gravity").is_some();
    for (key, value) in values {
        // A preset never switches gravity on in a scene without it.
        if key.starts_with("gravity.") && !has_gravity {
            continue;
        }
        apply_override(doc, &format!("{key}={value}"))?;
    }
    Ok(())
}

/// The scenario's tagged tables, read as their variant (for [`place`]):
/// `[setup]` and a material's inline `eos`.
fn scenario_variant(table: &str, kind: &str, body: &str) -> Option<toml::de::Error> {
    if table == "setup" {
        super::setup::Setup::variant_error(kind, body)
    } else if table.starts_with("materials.") && table.ends_with(".eos") {
        crate::eos::Eos::variant_error(kind, body)
    } else {
        None
    }
}

/// Parses scenario text (with overrides applied) and validates it.
/// `origin` names the source in errors; `base_dir` resolves material paths.
pub fn parse_scenario(
    text: &str,
    origin: &str,
    overrides: &[String],
    base_dir: Option<&Path>,
) -> Result<(Scenario, Vec<Material>), ScenarioError> {
    let mut doc: toml_edit::DocumentMut =
        text.parse()
            .map_err(|e: toml_edit::TomlError| ScenarioError::Parse {
                origin: origin.to_string(),
                line: e.span().map_or(1, |s| line_of(text, s.start)),
                message: e.message().to_string(),
            })?;
    let preset = preset_name(&doc, overrides);
    if let Some(name) = &preset {
        apply_preset(&mut doc, name, origin, text)?;
    }
    for o in overrides {
        apply_override(&mut doc, o)?;
    }
    let effective = if overrides.is_empty() && preset.is_none() {
        text.to_string()
    } else {
        doc.to_string()
    };
    let origin_full = with_sets(origin, overrides);
    let scenario: Scenario = toml::from_str(&effective).map_err(|e| {
        let reread = |t: &str| toml::from_str::<Scenario>(t).err();
        let placed = place(&effective, &e, &scenario_variant, &reread);
        // A grid given where a scenario belongs: say which command takes it.
        let grid = if ["base", "models", "axes"]
            .iter()
            .all(|k| doc.contains_key(k))
        {
            "; this is a grid (base, models, axes): `shatter sweep` runs it"
        } else {
            ""
        };
        ScenarioError::Parse {
            origin: origin_full.clone(),
            line: placed.line,
            message: format!("{placed}{grid}"),
        }
    })?;
    let invalid = |key: String, message: String| ScenarioError::Invalid {
        origin: origin_full.clone(),
        line: locate(&effective, &key),
        key,
        message,
    };
    super::setup::validate(&scenario).map_err(|(k, m)| invalid(k, m))?;
    let materials = resolve_materials(&scenario, base_dir, &origin_full, &effective)?;
    super::setup::validate_with_materials(&scenario, &materials).map_err(|(k, m)| invalid(k, m))?;
    Ok((scenario, materials))
}

/// How errors name a scenario: its origin, marked when `--set` changed it.
fn with_sets(origin: &str, overrides: &[String]) -> String {
    if overrides.is_empty() {
        origin.to_string()
    } else {
        format!("{origin} (with --set)")
    }
}

/// [`ScenarioError::Invalid`] for a check made after loading (`shatter
/// validate`'s): `origin`, the key's line in `text` with the `overrides`
/// applied, as the load's own checks name it.
pub fn invalid_after_load(
    text: &str,
    origin: &str,
    overrides: &[String],
    key: String,
    message: String,
) -> ScenarioError {
    let line = text
        .parse::<toml_edit::DocumentMut>()
        .ok()
        .and_then(|mut doc| {
            for o in overrides {
                apply_override(&mut doc, o).ok()?;
            }
            locate(&doc.to_string(), &key)
        });
    ScenarioError::Invalid {
        origin: with_sets(origin, overrides),
        line,
        key,
        message,
    }
}

/// Reads a scenario file.
pub fn load_scenario(
    path: &Path,
    overrides: &[String],
) -> Result<(Scenario, Vec<Material>), ScenarioError> {
    load_scenario_keeping_text(path, overrides).map(|(s, m, _)| (s, m))
}

/// [`load_scenario`], also returning the file's text (for a check made
/// after loading to find a key's line in: [`invalid_after_load`]).
pub fn load_scenario_keeping_text(
    path: &Path,
    overrides: &[String],
) -> Result<(Scenario, Vec<Material>, String), ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let (s, m) = parse_scenario(&text, &path.display().to_string(), overrides, path.parent())?;
    Ok((s, m, text))
}

/// The run's material table, in the order of the scenario's `materials` keys
/// (their index is the particle's material id).
fn resolve_materials(
    s: &Scenario,
    base_dir: Option<&Path>,
    origin: &str,
    text: &str,
) -> Result<Vec<Material>, ScenarioError> {
    let mut out = Vec::new();
    for (name, spec) in &s.materials {
        let key = format!("materials.{name}");
        let invalid = |k: &str, m: String| ScenarioError::Invalid {
            origin: origin.to_string(),
            line: locate(text, &format!("{key}.{k}")).or_else(|| locate(text, &key)),
            key: format!("{key}.{k}"),
            message: m,
        };
        let mut m = match (&spec.library, &spec.eos) {
            (Some(lib), None) => {
                Material::lookup(lib, base_dir).map_err(|source| ScenarioError::Material {
                    origin: format!(
                        "{origin}{}",
                        locate(text, &format!("{key}.library"))
                            .map(|l| format!(":{l}"))
                            .unwrap_or_default()
                    ),
                    name: name.clone(),
                    source,
                })?
            }
            (None, Some(eos)) => Material {
                name: name.clone(),
                eos: eos.clone(),
                viscosity: Default::default(),
                strength: None,
            },
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "eos",
                    "give either `library` or `eos`, not both".into(),
                ));
            }
            (None, None) => return Err(invalid(
                "library",
                "missing: give `library = \"basalt\"` (a built-in or a file) or an inline `eos`"
                    .into(),
            )),
        };
        m.name = name.clone();
        if let Some(v) = spec.viscosity {
            m.viscosity = v;
        }
        if let Some(st) = spec.strength {
            m.strength = Some(st);
        }
        m.validate().map_err(|(k, msg)| invalid(&k, msg))?;
        if s.run.model == super::ModelKind::Solid {
            if m.strength.is_none() {
                return Err(invalid(
                    "strength",
                    "missing: the solid model (run.model = \"solid\") needs a [strength] table with shear_modulus_pa, yield_stress_pa, weibull_m and weibull_k_m3 for every material".into(),
                ));
            }
            if m.eos.bulk_modulus_pa().is_none() {
                return Err(invalid(
                    "eos.kind",
                    "the solid model needs an EOS with a bulk modulus (tillotson or linear_elastic), not an ideal gas".into(),
                ));
            }
        }
        out.push(m);
    }
    Ok(out)
}
