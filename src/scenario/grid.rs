//! Scenario grids: a base scenario and axes of values for its keys, run in
//! every combination and for every model (`scenarios/maindl2015/grid.toml`
//! is the paper's Table 3).

use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug)]
pub struct Grid {
    /// Base scenario, relative to the grid file.
    pub base: PathBuf,
    pub models: Vec<String>,
    pub axes: Vec<Axis>,
}

#[derive(Clone, Debug)]
pub struct Axis {
    /// Dotted scenario key, as for `--set`.
    pub key: String,
    pub values: Vec<AxisValue>,
}

/// One value of an axis, of the kind the key takes: a resolution study
/// needs whole numbers (`setup.particles = [5000, 20000]`, which a real
/// 5000.0 is not), a kernel study names (`sph.kernel`), a switch booleans.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValue {
    Integer(i64),
    Real(f64),
    Text(String),
    Bool(bool),
}

impl AxisValue {
    /// As the value of a `--set` (TOML); a real keeps every digit.
    pub fn toml(&self) -> String {
        match self {
            AxisValue::Integer(i) => i.to_string(),
            AxisValue::Real(x) => format!("{x:?}"),
            AxisValue::Text(t) => toml::Value::String(t.clone()).to_string(),
            AxisValue::Bool(b) => b.to_string(),
        }
    }

    /// As in a run's name and folder: `1e308`, not 309 digits (past a
    /// file name's 255 bytes).
    pub fn shown(&self) -> String {
        match self {
            AxisValue::Integer(i) => i.to_string(),
            AxisValue::Real(x) => crate::quote::Num(*x).to_string(),
            AxisValue::Text(t) => t.clone(),
            AxisValue::Bool(b) => b.to_string(),
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            AxisValue::Integer(_) | AxisValue::Real(_) => "a number",
            AxisValue::Text(_) => "a string",
            AxisValue::Bool(_) => "a boolean",
        }
    }
}

impl Axis {
    /// The SQL type of this axis's catalog column.
    pub fn column_type(&self) -> &'static str {
        // Every value is of one kind (`load`), but whole numbers and reals
        // may mix: then the column is real.
        let all = |f: fn(&AxisValue) -> bool| self.values.iter().all(f);
        if all(|v| matches!(v, AxisValue::Integer(_) | AxisValue::Bool(_))) {
            "INTEGER"
        } else if all(|v| matches!(v, AxisValue::Text(_))) {
            "TEXT"
        } else {
            "REAL"
        }
    }
}

/// The file's form, before its values are checked (with their positions).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    base: PathBuf,
    models: Vec<String>,
    axes: Vec<AxisFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    key: String,
    values: Vec<toml::Spanned<toml::Value>>,
}

/// One grid point: a name and the `--set` overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    pub name: String,
    pub model: String,
    /// The axis values of this point, (dotted key, value).
    pub values: Vec<(String, AxisValue)>,
    pub overrides: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum GridError {
    #[error("cannot read grid {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
}

impl Grid {
    /// The base scenario's path (relative to the grid file's folder).
    pub fn base_path(&self, grid_file: &Path) -> PathBuf {
        grid_file
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.base)
    }

    pub fn load(path: &Path) -> Result<Self, GridError> {
        let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
            path: path.into(),
            source,
        })?;
        let parse_error = |line: Option<usize>, message: String| GridError::Parse {
            path: path.into(),
            line,
            message,
        };
        let g: GridFile = toml::from_str(&text).map_err(|e| {
            // A scenario given where a grid belongs: say which command takes it.
            let scenario = if toml::from_str::<toml::Table>(&text)
                .is_ok_and(|t| t.contains_key("run") && !t.contains_key("axes"))
            {
                "this is a scenario: `shatter run` runs it; a grid names one in `base`, with `models` and `axes`\n"
            } else {
                ""
            };
            parse_error(None, format!("{scenario}{e}"))
        })?;
        if g.models.is_empty() || g.axes.iter().any(|a| a.values.is_empty()) {
            return Err(parse_error(
                None,
                "models and every axis need at least one value".into(),
            ));
        }
        let mut axes = Vec::new();
        for a in g.axes {
            let mut values = Vec::new();
            for v in a.values {
                let line = Some(crate::tomltext::line_of(&text, v.span().start));
                let value = axis_value(v.get_ref())
                    .map_err(|m| parse_error(line, format!("axis `{}`: {m}", a.key)))?;
                if let Some(first) = values
                    .first()
                    .filter(|f: &&AxisValue| f.kind() != value.kind())
                {
                    return Err(parse_error(
                        line,
                        format!(
                            "axis `{}`: {} is {}, the values before it {}; give every value of an axis as the same kind",
                            a.key,
                            value.shown(),
                            value.kind(),
                            first.kind()
                        ),
                    ));
                }
                values.push(value);
            }
            axes.push(Axis { key: a.key, values });
        }
        let g = Grid {
            base: g.base,
            models: g.models,
            axes,
        };
        g.check_distinct().map_err(|m| parse_error(None, m))?;
        Ok(g)
    }

    /// Every grid point distinct: a value, model or key given twice made
    /// two runs of one name into one folder (or one run set twice).
    fn check_distinct(&self) -> Result<(), String> {
        if let Some(m) = first_repeat(&self.models) {
            return Err(format!("models: `{m}` is given twice"));
        }
        let keys: Vec<&String> = self.axes.iter().map(|a| &a.key).collect();
        if let Some(k) = first_repeat(&keys) {
            return Err(format!(
                "axes: the key `{k}` has two axes; give one with all its values"
            ));
        }
        if let Some(a) = self.axes.iter().find(|a| a.key == "run.model") {
            return Err(format!(
                "axes: `{}` is set by the grid's `models` list, not by an axis",
                a.key
            ));
        }
        for a in &self.axes {
            // By name: 516 and 516.0 would run into one folder.
            let shown: Vec<String> = a.values.iter().map(AxisValue::shown).collect();
            if let Some(v) = first_repeat(&shown) {
                return Err(format!("axis `{}`: the value {v} is given twice", a.key));
            }
        }
        Ok(())
    }

    /// Every combination of the axes, for every model, in a fixed order
    /// (models outermost, then the axes as written).
    pub fn points(&self) -> Vec<GridPoint> {
        let mut combos: Vec<Vec<(String, AxisValue)>> = vec![vec![]];
        for a in &self.axes {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    a.values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((a.key.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        let mut out = Vec::new();
        for model in &self.models {
            for c in &combos {
                let mut name = model.clone();
                let mut overrides = vec![format!("run.model={model:?}")];
                for (k, v) in c {
                    let key_shown = k.rsplit('.').next().unwrap_or(k);
                    name.push_str(&format!("_{key_shown}{}", v.shown()));
                    overrides.push(format!("{k}={}", v.toml()));
                }
                out.push(GridPoint {
                    name,
                    model: model.clone(),
                    values: c.clone(),
                    overrides,
                });
            }
        }
        out
    }
}

/// An axis value from the grid file: a finite number, a whole number, a
/// boolean, or a string that can stand in a folder name.
fn axis_value(v: &toml::Value) -> Result<AxisValue, String> {
    match v {
        toml::Value::Integer(i) => Ok(AxisValue::Integer(*i)),
        toml::Value::Float(x) if x.is_finite() => Ok(AxisValue::Real(*x)),
        toml::Value::Float(x) => Err(format!("{} is not a finite number", crate::quote::Num(*x))),
        toml::Value::Boolean(b) => Ok(AxisValue::Bool(*b)),
        toml::Value::String(t)
            if !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c)) =>
        {
            Ok(AxisValue::Text(t.clone()))
        }
        toml::Value::String(t) => Err(format!(
            "{t:?} cannot be part of a run's folder name; allowed: letters, digits, `-`, `_`, `.`, `+`"
        )),
        other => Err(format!(
            "{} is not an axis value; allowed: numbers, strings, booleans",
            other.type_str()
        )),
    }
}

/// The first item that comes again later in `items`.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items
        .iter()
        .enumerate()
        .find(|(i, x)| items[i + 1..].contains(x))
        .map(|(_, x)| x)
}
