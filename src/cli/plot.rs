//! `shatter plot`: the paper's figure types as PNG, or one run's xy views
//! as SVG.

use crate::{InputError, check_file_target, emit};
use anyhow::Context as _;
use std::path::PathBuf;

/// `shatter plot`: SVG views of one run when `out` names an `.svg` file,
/// else the PNG figures of `dirs` side by side into the folder `out`.
pub(crate) fn plot_command(
    dirs: Vec<PathBuf>,
    out: Option<PathBuf>,
    frames: Vec<usize>,
    color: Option<shatter::plot::ColorBy>,
) -> anyhow::Result<()> {
    match out {
        Some(svg) if svg.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) => {
            let [dir] = dirs.as_slice() else {
                return Err(InputError("an SVG picture shows one run".into()).into());
            };
            check_file_target("--out", &svg)?;
            plot(dir, svg, frames, color.unwrap_or(shatter::plot::ColorBy::Material))
        }
        _ if color.is_some() => Err(InputError(
            "--color colours the SVG view (--out FILE.svg); the PNG figures show material and damage both".into(),
        )
        .into()),
        // A picture's name for the figure folder: it made a folder `x.png`.
        Some(p) if p.extension().is_some_and(|e| {
            ["png", "jpg", "jpeg", "pdf", "eps", "ps", "gif", "tif", "tiff", "webp"]
                .contains(&e.to_string_lossy().to_lowercase().as_str())
        }) => Err(InputError(format!(
            "--out {}: give a folder for the PNG figures, or a file ending in .svg for one run's xy view",
            p.display()
        ))
        .into()),
        out => {
            let runs = dirs
                .iter()
                .map(|d| shatter::figures::RunData::load(d))
                .collect::<Result<Vec<_>, _>>()?;
            let out = out.unwrap_or_else(|| dirs[0].join("figures"));
            for f in shatter::figures::all_figures(&runs, &out, &frames)? {
                say!("{}", f.display())?;
            }
            Ok(())
        }
    }
}

/// One run's snapshot panels side by side, titled by their time.
fn plot(
    dir: &std::path::Path,
    out: PathBuf,
    frames: Vec<usize>,
    color: shatter::plot::ColorBy,
) -> anyhow::Result<()> {
    let chosen = shatter::figures::choose_snapshots(dir, &frames)?;
    // Times from summary.csv: row k belongs to snapshot k.
    let times: Vec<f64> = std::fs::read_to_string(dir.join("summary.csv"))
        .unwrap_or_default()
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next()?.parse().ok())
        .collect();
    let mut panels = Vec::new();
    for (k, p) in &chosen {
        let k = *k;
        let title = times
            .get(k)
            .map_or(format!("snapshot {k}"), |t| format!("t = {t:.4e} s"));
        panels.push(shatter::plot::snapshot_panel(p, title, color)?);
    }
    let name = dir.file_name().and_then(|s| s.to_str()).unwrap_or("run");
    let svg = shatter::plot::xy_svg(
        &panels,
        &format!("{name}: xy projection, colour by {color:?}"),
    );
    shatter::output::write_atomic(&out, svg.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    say!("{}", out.display())?;
    Ok(())
}
