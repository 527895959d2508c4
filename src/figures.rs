//! The paper's figure types as PNG, from a run's `summary.csv` and
//! snapshots: fragment count (Fig. 4), the three largest fragments' mass
//! fractions (Figs. 5/6), mean damage (Fig. 2), water in the three largest
//! fragments (Fig. 11) against time, and xy projections by material (Figs.
//! 7-10). Several runs (hydro and solid of one scene) are drawn side by
//! side, one panel each, on common axes.

use crate::plot::{ColorBy, Panel, PlotError, snapshot_panel};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The labels' font, shipped with the program so that figures need no
/// system fonts (assets/fonts, Bitstream Vera licence).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid; a failure would show as missing labels.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A run's outputs, as far as figures need them.
pub struct RunData {
    pub dir: PathBuf,
    /// "hydro" / "solid" and the scene name, from run.json.
    pub label: String,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn io(path: &Path, source: std::io::Error) -> PlotError {
    PlotError::Io {
        path: path.display().to_string(),
        source,
    }
}

impl RunData {
    /// Reads `dir`'s summary.csv and run.json. A last line without its
    /// newline is a row still being written (a live or killed run) and is
    /// left out; any other row must have a number in every column.
    pub fn load(dir: &Path) -> Result<Self, PlotError> {
        let path = dir.join("summary.csv");
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        let format = |message: String| PlotError::Format {
            path: path.display().to_string(),
            message,
        };
        let mut lines: Vec<&str> = text.lines().collect();
        if !text.ends_with('\n') && lines.len() > 1 {
            lines.pop();
        }
        let Some(first) = lines.first() else {
            return Err(format("empty: no header line".into()));
        };
        let header: Vec<String> = first.split(',').map(String::from).collect();
        if !header.iter().any(|h| h == "t_s") {
            return Err(format(format!(
                "line 1: no `t_s` column: not a shatter summary (header: {first:.80})"
            )));
        }
        let mut rows = Vec::new();
        for (k, line) in lines[1..].iter().enumerate() {
            let row: Vec<f64> = line
                .split(',')
                .map(str::parse::<f64>)
                .collect::<Result<_, _>>()
                .map_err(|e| format(format!("line {}: {e}", k + 2)))?;
            if row.len() != header.len() {
                return Err(format(format!(
                    "line {}: {} columns, the header has {}",
                    k + 2,
                    row.len(),
                    header.len()
                )));
            }
            // A run stops before its state turns non-finite, so such a
            // value was put there since; an infinite one sent the axis's
            // tick search into an endless loop.
            if let Some(c) = row.iter().position(|v| !v.is_finite()) {
                return Err(format(format!(
                    "line {}, column `{}`: {} is not a finite number",
                    k + 2,
                    header[c],
                    row[c]
                )));
            }
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(format("no rows below the header: nothing to draw".into()));
        }
        // The label says which model drew which panel: a run.json that
        // cannot be read would label a solid run `hydro`.
        let run_path = dir.join("run.json");
        let run: serde_json::Value = std::fs::read(&run_path)
            .map_err(|e| io(&run_path, e))
            .and_then(|b| {
                serde_json::from_slice(&b).map_err(|e| PlotError::Format {
                    path: run_path.display().to_string(),
                    message: e.to_string(),
                })
            })?;
        let text_of = |key: &str| run["scenario"]["run"][key].as_str();
        let (Some(model), Some(name)) = (text_of("model"), text_of("name")) else {
            return Err(PlotError::Format {
                path: run_path.display().to_string(),
                message: "no scenario.run.model and scenario.run.name: not a shatter run.json"
                    .into(),
            });
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            label: format!("{model}: {name}"),
            header,
            rows,
        })
    }

    /// A column of summary.csv, if the run has it.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[c]).collect())
    }

    fn t_min(&self) -> Vec<f64> {
        self.column("t_s")
            .unwrap_or_default()
            .iter()
            .map(|t| t / 60.0)
            .collect()
    }
}

/// Line colours of the series in one panel, in order.
pub(crate) const SERIES_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// The series legend every figure uses, at `position`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())
}

fn draw_err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Format {
        path: path.display().to_string(),
        message: format!("drawing failed: {e}"),
    }
}

/// A labelled line of (t [min], value) points.
type Line<'a> = (&'a str, Vec<(f64, f64)>);

/// A time-series figure: file, title, y label, (column, legend) pairs.
type SeriesSpec = (
    &'static str,
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

/// A time-series figure: one panel per run with the named columns against
/// time \[min\]. Returns false (and writes nothing) when no run has them.
pub fn series_figure(
    path: &Path,
    title: &str,
    y_label: &str,
    runs: &[RunData],
    columns: &[(&str, &str)],
) -> Result<bool, PlotError> {
    register_font();
    let data: Vec<Vec<Line<'_>>> = runs
        .iter()
        .map(|r| {
            let t = r.t_min();
            columns
                .iter()
                .filter_map(|(c, label)| {
                    r.column(c)
                        .map(|v| (*label, t.iter().copied().zip(v).collect()))
                })
                .collect()
        })
        .collect();
    // Only the runs that have the columns get a panel (damage: solid runs).
    let (runs, data): (Vec<&RunData>, Vec<_>) =
        runs.iter().zip(data).filter(|(_, d)| !d.is_empty()).unzip();
    if runs.is_empty() {
        return Ok(false);
    }
    let all = || data.iter().flatten().flat_map(|(_, p)| p.iter());
    let t_max = all().map(|p| p.0).fold(0.0_f64, f64::max).max(1e-9);
    let y_max = all().map(|p| p.1).fold(0.0_f64, f64::max);
    let y_min = all().map(|p| p.1).fold(0.0_f64, f64::min);
    let y_top = if y_max > y_min {
        y_max * 1.05
    } else {
        y_min + 1.0
    };
    let (w, h) = (640_u32, 420_u32);
    let root = BitMapBackend::new(path, (w * runs.len() as u32, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
    let panels = root.split_evenly((1, runs.len()));
    for ((area, run), series) in panels.iter().zip(&runs).zip(&data) {
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{title} ({})", run.label), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, y_min..y_top)
            .map_err(|e| draw_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("t [min]")
            .y_desc(y_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| draw_err(path, e))?;
        for (k, (label, pts)) in series.iter().enumerate() {
            let colour = SERIES_COLOURS[k % SERIES_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                .map_err(|e| draw_err(path, e))?
                .label(*label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        if series.len() > 1 {
            draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)
                .map_err(|e| draw_err(path, e))?;
        }
    }
    root.present().map_err(|e| draw_err(path, e))?;
    Ok(true)
}

/// xy projections: one row per run, one column per snapshot, on one common
/// square scale (equal aspect, as the paper's Figs. 7-10).
pub fn xy_figure(path: &Path, rows: &[(String, Vec<Panel>)]) -> Result<(), PlotError> {
    register_font();
    let pts = || rows.iter().flat_map(|r| &r.1).flat_map(|p| &p.points);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y, _) in pts() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let span_km = ((x1 - x0).max(y1 - y0) * 1.04).max(1e-9) / 1e3;
    let (xc, yc) = (0.5e-3 * (x0 + x1), 0.5e-3 * (y0 + y1));
    let cols = rows.iter().map(|r| r.1.len()).max().unwrap_or(1);
    let cell = 360_u32;
    let root = BitMapBackend::new(path, (cell * cols as u32, (cell + 20) * rows.len() as u32))
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
    let n_max = pts().count().max(1) / (rows.len() * cols).max(1);
    let r_px = (0.35 * f64::from(cell) / (n_max as f64).sqrt()).clamp(1.0, 3.0) as i32;
    for (row_area, (label, panels)) in root.split_evenly((rows.len(), 1)).iter().zip(rows) {
        for (area, p) in row_area.split_evenly((1, cols)).iter().zip(panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{label}, {}", p.title), ("sans-serif", 14))
                .margin(6)
                .x_label_area_size(34)
                .y_label_area_size(52)
                .build_cartesian_2d(
                    (xc - span_km / 2.0)..(xc + span_km / 2.0),
                    (yc - span_km / 2.0)..(yc + span_km / 2.0),
                )
                .map_err(|e| draw_err(path, e))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x [km]")
                .y_desc("y [km]")
                .x_labels(4)
                .y_labels(4)
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(|e| draw_err(path, e))?;
            chart
                .draw_series(p.points.iter().map(|&(x, y, [r, g, b])| {
                    Circle::new((x / 1e3, y / 1e3), r_px, RGBColor(r, g, b).filled())
                }))
                .map_err(|e| draw_err(path, e))?;
        }
    }
    root.present().map_err(|e| draw_err(path, e))?;
    Ok(())
}

/// Snapshot files of a run, sorted by index.
pub fn snapshot_files(dir: &Path) -> Result<Vec<(usize, PathBuf)>, PlotError> {
    let snaps = dir.join("snapshots");
    let mut files: Vec<(usize, PathBuf)> = std::fs::read_dir(&snaps)
        .map_err(|e| io(&snaps, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| Some((crate::output::snapshot_index(&p)?, p)))
        .collect();
    files.sort();
    Ok(files)
}

/// The snapshots to draw: `frames` by index, each at most once, or by
/// default the first, the thirds and the last.
pub fn choose_snapshots(dir: &Path, frames: &[usize]) -> Result<Vec<(usize, PathBuf)>, PlotError> {
    let snaps = dir.join("snapshots");
    let err = |message: String| PlotError::Format {
        path: snaps.display().to_string(),
        message,
    };
    let files = snapshot_files(dir).map_err(|e| err(format!("no snapshots ({e})")))?;
    if files.is_empty() {
        return Err(err("no snapshots".into()));
    }
    if frames.is_empty() {
        let n = files.len() - 1;
        let mut k = vec![0, n / 3, 2 * n / 3, n];
        k.dedup();
        return Ok(k.into_iter().map(|k| files[k].clone()).collect());
    }
    // A frame named twice would draw the same panel twice.
    if let Some(f) = frames
        .iter()
        .enumerate()
        .find_map(|(k, f)| frames[..k].contains(f).then_some(f))
    {
        return Err(err(format!(
            "--frames names snapshot {f} twice; give each index once"
        )));
    }
    frames
        .iter()
        .map(|f| {
            files
                .iter()
                .find(|(k, _)| k == f)
                .cloned()
                .ok_or_else(|| err(format!("no snapshot {f:06}.csv")))
        })
        .collect()
}

/// Every figure the runs' outputs allow, into `out_dir`; returns the files
/// written. `frames` picks snapshot indices for the xy figure (default:
/// first, thirds and last of the first run).
pub fn all_figures(
    runs: &[RunData],
    out_dir: &Path,
    frames: &[usize],
) -> Result<Vec<PathBuf>, PlotError> {
    crate::output::into_dir(
        out_dir,
        |source| PlotError::Folder {
            path: out_dir.display().to_string(),
            source,
        },
        || figures_into(runs, out_dir, frames),
    )
}

/// [`all_figures`] into `out_dir`, which exists.
fn figures_into(
    runs: &[RunData],
    out_dir: &Path,
    frames: &[usize],
) -> Result<Vec<PathBuf>, PlotError> {
    // The snapshots first: a frame that is not there is refused before any
    // figure is written.
    let chosen: Vec<Option<Vec<(usize, PathBuf)>>> = runs
        .iter()
        .map(|run| {
            if snapshot_files(&run.dir).map_or(true, |f| f.is_empty()) {
                Ok(None)
            } else {
                choose_snapshots(&run.dir, frames).map(Some)
            }
        })
        .collect::<Result<_, _>>()?;
    // Their particles too: a snapshot that does not read is refused
    // before the series figures are drawn.
    let times = |r: &RunData| r.column("t_s").unwrap_or_default();
    let mut rows = Vec::new();
    let mut damage_rows = Vec::new();
    for (run, chosen) in runs.iter().zip(&chosen) {
        let Some(chosen) = chosen else { continue };
        let t = times(run);
        let minutes = t.last().is_some_and(|t| *t >= 600.0);
        let title = |k: usize| match t.get(k) {
            Some(t) if minutes => format!("t = {:.0} min", t / 60.0),
            Some(t) => format!("t = {t:.3e} s"),
            None => format!("snapshot {k}"),
        };
        let panels: Vec<Panel> = chosen
            .iter()
            .map(|(k, p)| snapshot_panel(p, title(*k), ColorBy::Material))
            .collect::<Result<_, _>>()?;
        rows.push((run.label.clone(), panels));
        if run.column("mean_damage").is_some() {
            let panels: Vec<Panel> = chosen
                .iter()
                .map(|(k, p)| snapshot_panel(p, title(*k), ColorBy::Damage))
                .collect::<Result<_, _>>()?;
            damage_rows.push((run.label.clone(), panels));
        }
    }
    let mut written = Vec::new();
    let specs: [SeriesSpec; 4] = [
        (
            "fragments.png",
            "Fragments (Fig. 4)",
            "n_frag",
            &[("n_frag", "fragments")],
        ),
        (
            "masses.png",
            "Largest fragments (Figs. 5/6)",
            "mass / total mass",
            &[("m1_frac", "m1"), ("m2_frac", "m2"), ("m3_frac", "m3")],
        ),
        (
            "damage.png",
            "Mean damage (Fig. 2)",
            "mean damage",
            &[("mean_damage", "damage")],
        ),
        (
            "water.png",
            "Water in the 3 largest fragments (Fig. 11)",
            "water / all water",
            &[("water3_frac", "water in m1..m3")],
        ),
    ];
    for (file, title, y, cols) in specs {
        let path = out_dir.join(file);
        if series_figure(&path, title, y, runs, cols)? {
            written.push(path);
        }
    }
    if !rows.is_empty() {
        let path = out_dir.join("xy.png");
        xy_figure(&path, &rows)?;
        written.push(path);
    }
    if !damage_rows.is_empty() {
        let path = out_dir.join("xy_damage.png");
        xy_figure(&path, &damage_rows)?;
        written.push(path);
    }
    Ok(written)
}
