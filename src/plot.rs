//! Pictures of a run from its outputs: xy projections of snapshots, as the
//! paper's Figs. 7-10, written as SVG (no fonts or system libraries
//! needed, so it works on a bare CI machine).

use std::fmt::Write;
use std::path::Path;

/// How particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorBy {
    /// Basalt red, ice blue (as the paper's figures), other materials from a palette.
    Material,
    /// Damage from grey (intact) to dark red (fully damaged), solid runs.
    Damage,
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot read {path}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Format { path: String, message: String },
    #[error("cannot make the figure folder {path}")]
    Folder {
        path: String,
        source: std::io::Error,
    },
}

/// One panel: a title and particles as (x, y, colour).
pub struct Panel {
    pub title: String,
    pub points: Vec<(f64, f64, [u8; 3])>,
}

const PALETTE: [[u8; 3]; 6] = [
    [39, 174, 96],
    [142, 68, 173],
    [243, 156, 18],
    [22, 160, 133],
    [127, 140, 141],
    [211, 84, 0],
];

/// The colour of a material as in the paper's figures: red basalt, blue
/// ice (or water); any other material from a fixed palette by `index`.
/// Shared by the SVG and PNG views, the rerun recorder and the workbench.
pub fn material_rgb(name: &str, index: usize) -> [u8; 3] {
    match name {
        n if n.contains("basalt") => [192, 57, 43],
        n if n.contains("ice") || n.contains("water") => [46, 134, 222],
        _ => PALETTE[index % PALETTE.len()],
    }
}

/// A snapshot names its materials only: others are numbered as they appear.
fn material_colour(name: &str, others: &mut Vec<String>) -> [u8; 3] {
    let k = others.iter().position(|o| o == name).unwrap_or_else(|| {
        others.push(name.to_string());
        others.len() - 1
    });
    material_rgb(name, k)
}

fn damage_colour(d: f64) -> [u8; 3] {
    let d = d.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * d).round() as u8;
    [lerp(200.0, 150.0), lerp(200.0, 0.0), lerp(200.0, 0.0)]
}

/// Reads a snapshot CSV into a panel coloured as asked.
pub fn snapshot_panel(path: &Path, title: String, color: ColorBy) -> Result<Panel, PlotError> {
    let csv = SnapshotCsv::read(path)?;
    let (cx, cy) = (csv.column("x")?, csv.column("y")?);
    let cc = match color {
        ColorBy::Material => csv.column("material")?,
        ColorBy::Damage => csv.column("damage").map_err(|e| match e {
            PlotError::Format { path, message } => PlotError::Format {
                path,
                message: format!(
                    "{message}: a hydro run has no damage; --color damage is for solid runs"
                ),
            },
            other => other,
        })?,
    };
    let mut others = Vec::new();
    let mut points = Vec::new();
    for k in 0..csv.len() {
        let rgb = match color {
            ColorBy::Material => material_colour(csv.text(k, cc), &mut others),
            ColorBy::Damage => damage_colour(csv.number(k, cc)?),
        };
        points.push((csv.number(k, cx)?, csv.number(k, cy)?, rgb));
    }
    Ok(Panel { title, points })
}

/// A snapshot CSV (`DIR/snapshots/NNNNNN.csv`) read whole, its columns found
/// by name; errors name the file, the line and the column.
pub struct SnapshotCsv {
    path: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl SnapshotCsv {
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PlotError::Io {
            path: shown.clone(),
            source,
        })?;
        let format = |message: &str| PlotError::Format {
            path: shown.clone(),
            message: message.into(),
        };
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format("empty: no header line"))?
            .split(',')
            .map(String::from)
            .collect();
        if let Some((first, i, h)) = header.iter().enumerate().find_map(|(i, h)| {
            let first = header[..i].iter().position(|x| x == h)?;
            Some((first, i, h))
        }) {
            return Err(format(&format!(
                "the header gives column `{h}` twice (columns {} and {}): which one holds it?",
                first + 1,
                i + 1
            )));
        }
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        if rows.is_empty() {
            return Err(format("no particles below the header"));
        }
        // A run writes every line whole: a short or long one was cut or
        // changed since (a cut line read as missing values).
        if let Some((k, r)) = rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != header.len())
        {
            return Err(format(&format!(
                "line {} has {} fields, the header {}: the file was cut or changed since its run wrote it",
                k + 2,
                r.len(),
                header.len()
            )));
        }
        // A file cut at a line's end reads whole: its run (DIR/run.json of
        // DIR/snapshots/NNNNNN.csv) knows how many particles it wrote.
        if let Some(n) = run_particles(path).filter(|&n| n != rows.len()) {
            return Err(format(&format!(
                "holds {} particles, its run {n} (run.json `n_particles`): the file was cut or changed since its run wrote it",
                rows.len()
            )));
        }
        Ok(Self {
            path: shown,
            header,
            rows,
        })
    }

    /// Particles (data lines).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Result<usize, PlotError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| PlotError::Format {
                path: self.path.clone(),
                message: format!("no `{name}` column (columns: {})", self.header.join(",")),
            })
    }

    /// Column `c` of particle `k` as text ("" where the line is short).
    pub fn text(&self, k: usize, c: usize) -> &str {
        self.rows[k].get(c).map_or("", String::as_str)
    }

    /// Column `c` of particle `k` as a finite number (a run writes no
    /// other: an `inf` or `NaN` here was put there since).
    pub fn number(&self, k: usize, c: usize) -> Result<f64, PlotError> {
        self.text(k, c)
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| PlotError::Format {
                path: self.path.clone(),
                message: format!(
                    "line {}: `{}` is not a finite number: {:?}",
                    k + 2,
                    self.header[c],
                    self.text(k, c)
                ),
            })
    }
}

/// The particle count of the finished run whose snapshot `path`
/// (`DIR/snapshots/NNNNNN.csv`) is, from `DIR/run.json`; `None` for a
/// snapshot kept elsewhere or a run that has not finished.
fn run_particles(path: &Path) -> Option<usize> {
    let dir = path
        .parent()
        .filter(|d| d.ends_with("snapshots"))?
        .parent()?;
    let run: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).ok()?).ok()?;
    run["n_particles"]
        .as_u64()
        .and_then(|n| usize::try_from(n).ok())
}

/// Panels side by side on one common scale (equal aspect), as SVG text.
pub fn xy_svg(panels: &[Panel], caption: &str) -> String {
    let (size, pad, top) = (360.0, 12.0, 28.0);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in panels {
        for &(x, y, _) in &p.points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let span = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE) * 1.04;
    let (xc, yc) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let scale = size / span;
    let n = panels.len().max(1) as f64;
    let width = n * (size + pad) + pad;
    let height = size + top + 2.0 * pad + 18.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let count = panels.iter().map(|p| p.points.len()).max().unwrap_or(1) as f64;
    let r = (0.35 * size / count.sqrt()).clamp(0.4, 3.0);
    for (k, p) in panels.iter().enumerate() {
        let ox = pad + k as f64 * (size + pad);
        let _ = writeln!(
            s,
            r##"<rect x="{ox}" y="{top}" width="{size}" height="{size}" fill="none" stroke="#999"/>"##
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ox + 0.5 * size,
            top - 8.0,
            p.title
        );
        // One path per colour of zero-length round-capped segments: a dot
        // per particle in about 14 bytes.
        let mut by_colour: Vec<([u8; 3], String)> = Vec::new();
        for &(x, y, rgb) in &p.points {
            let px = ox + 0.5 * size + (x - xc) * scale;
            let py = top + 0.5 * size - (y - yc) * scale;
            let k = by_colour
                .iter()
                .position(|(c, _)| *c == rgb)
                .unwrap_or_else(|| {
                    by_colour.push((rgb, String::new()));
                    by_colour.len() - 1
                });
            let _ = write!(by_colour[k].1, "M{px:.1} {py:.1}h0");
        }
        for ([cr, cg, cb], d) in by_colour {
            let _ = writeln!(
                s,
                r#"<path d="{d}" stroke="rgb({cr},{cg},{cb})" stroke-width="{:.2}" stroke-linecap="round"/>"#,
                2.0 * r
            );
        }
    }
    let _ = writeln!(
        s,
        r#"<text x="{pad}" y="{}">{caption} (frame {:.3e} m wide)</text>"#,
        height - pad,
        span
    );
    s.push_str("</svg>\n");
    s
}
