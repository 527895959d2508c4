//! Helpers shared by the integration tests.
#![allow(dead_code)]

#[cfg(feature = "rerun")]
pub mod rrd;
#[cfg(feature = "gui")]
pub mod workbench;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn shatter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shatter"))
        .args(args)
        .output()
        .expect("run shatter")
}

/// Runs shatter and fails the test with its stderr unless it succeeds.
pub fn shatter_ok(args: &[&str]) -> Output {
    let out = shatter(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Steps `sim` to exactly `t_s`.
pub fn advance<const D: usize, M: shatter::model::Model<D>>(
    sim: &mut shatter::sim::Simulation<'_, D, M>,
    t_s: f64,
) {
    while sim.t_s < t_s {
        sim.step_toward(t_s).expect("stable step");
    }
}

/// Scenario overrides from the environment variable `var`, comma-separated
/// (`--set` values without the flag), none when it is unset.
pub fn env_overrides(var: &str) -> Vec<String> {
    std::env::var(var)
        .map(|v| {
            v.split(',')
                .filter(|o| !o.is_empty())
                .map(String::from)
                .collect()
        })
        .unwrap_or_default()
}

/// Loads a shipped scenario with overrides.
pub fn scenario(
    path: &str,
    overrides: &[&str],
) -> (
    shatter::scenario::Scenario,
    Vec<shatter::material::Material>,
) {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    shatter::scenario::load_scenario(&repo(path), &o).expect("valid scenario")
}

/// Rows of a CSV file as (header, rows of strings).
pub fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("read csv");
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}
