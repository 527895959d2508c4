//! Scenario grids: a base scenario and axes of values for its keys, run in
//! every combination and for every model (`scenarios/maindl2015/grid.toml`
//! is the paper's Table 3).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Base scenario, relative to the grid file.
    pub base: PathBuf,
    pub models: Vec<String>,
    pub axes: Vec<Axis>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted scenario key, as for `--set`.
    pub key: String,
    pub values: Vec<f64>,
}

/// One grid point: a name and the `--set` overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    pub name: String,
    pub model: String,
    /// The axis values of this point, (dotted key, value).
    pub values: Vec<(String, f64)>,
    pub overrides: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum GridError {
    #[error("cannot read grid {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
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
        let g: Grid = toml::from_str(&text).map_err(|e| {
            // A scenario given where a grid belongs: say which command takes it.
            let scenario = if toml::from_str::<toml::Table>(&text)
                .is_ok_and(|t| t.contains_key("run") && !t.contains_key("axes"))
            {
                "this is a scenario: `shatter run` runs it; a grid names one in `base`, with `models` and `axes`\n"
            } else {
                ""
            };
            GridError::Parse {
                path: path.into(),
                message: format!("{scenario}{e}"),
            }
        })?;
        if g.models.is_empty() || g.axes.iter().any(|a| a.values.is_empty()) {
            return Err(GridError::Parse {
                path: path.into(),
                message: "models and every axis need at least one value".into(),
            });
        }
        g.check_distinct().map_err(|message| GridError::Parse {
            path: path.into(),
            message,
        })?;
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
            if let Some(v) = first_repeat(&a.values) {
                return Err(format!(
                    "axis `{}`: the value {} is given twice",
                    a.key,
                    crate::quote::Num(*v)
                ));
            }
        }
        Ok(())
    }

    /// Every combination of the axes, for every model, in a fixed order
    /// (models outermost, then the axes as written).
    pub fn points(&self) -> Vec<GridPoint> {
        let mut combos: Vec<Vec<(String, f64)>> = vec![vec![]];
        for a in &self.axes {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    a.values.iter().map(move |&v| {
                        let mut c = c.clone();
                        c.push((a.key.clone(), v));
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
                    // 1e308 in a folder name, not 309 digits (past a file
                    // name's 255 bytes).
                    let v_shown = crate::quote::Num(*v);
                    name.push_str(&format!("_{}{v_shown}", k.rsplit('.').next().unwrap_or(k)));
                    overrides.push(format!("{k}={v:?}"));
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

/// The first item that comes again later in `items`.
fn first_repeat<T: PartialEq>(items: &[T]) -> Option<&T> {
    items
        .iter()
        .enumerate()
        .find(|(i, x)| items[i + 1..].contains(x))
        .map(|(_, x)| x)
}
