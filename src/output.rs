//! Run outputs: `summary.csv` (one flushed row per output time), particle
//! snapshots and `run.json`, each file written whole to a temporary name and
//! renamed, so a killed run leaves only complete files.

use crate::quote::Num;
use crate::sim::Budget;
use crate::stream::{Cadence, Frame, ParticleFrame, Sink, SinkError};
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Runs `write` into the folder `dir`, made first if it is missing
/// (`on_create` maps a failure to make it). Where `write` fails and `dir` was
/// made here, it is removed again if still empty, so a refused command
/// leaves no empty folder behind; nothing written is ever removed.
pub fn into_dir<T, E>(
    dir: &Path,
    on_create: impl FnOnce(io::Error) -> E,
    write: impl FnOnce() -> Result<T, E>,
) -> Result<T, E> {
    let fresh = !dir.exists();
    folder_possible(dir)
        .and_then(|()| std::fs::create_dir_all(dir))
        .map_err(on_create)?;
    let written = write();
    if written.is_err() && fresh {
        let _ = std::fs::remove_dir(dir);
    }
    written
}

/// Whether `dir` is a folder or could be made one: its nearest existing
/// ancestor must be a folder. The system's own "Not a directory" names
/// neither the file in the way nor what to do.
pub fn folder_possible(dir: &Path) -> io::Result<()> {
    let Some(there) = dir.ancestors().find(|a| a.exists()) else {
        return Ok(()); // a relative path in a folder that exists
    };
    if there.is_dir() {
        return Ok(());
    }
    let what = if there == dir {
        "a file is there, not a folder".to_string()
    } else {
        format!("{} is a file, not a folder", there.display())
    };
    Err(io::Error::new(io::ErrorKind::NotADirectory, what))
}

pub const SUMMARY_HEADER: &str =
    "t_s,dt_s,steps,n_particles,e_kin_j,e_int_j,e_grav_j,e_tot_j,px,py,pz,lx,ly,lz,n_u_negative";

/// `summary.csv`, one row per output time, flushed as written.
pub struct SummaryWriter {
    file: BufWriter<File>,
}

impl SummaryWriter {
    pub fn create(path: &Path) -> io::Result<Self> {
        Self::create_with(path, "")
    }

    /// With extra columns (`extra_header` starts with a comma, or is empty).
    pub fn create_with(path: &Path, extra_header: &str) -> io::Result<Self> {
        let file = OpenOptions::new()
            .create(true)
            .write(true)
            .truncate(true)
            .open(path)?;
        let mut file = BufWriter::new(file);
        writeln!(file, "{SUMMARY_HEADER}{extra_header}")?;
        file.flush()?;
        Ok(Self { file })
    }

    /// Reopens a summary for appending, keeping its header and the first
    /// `rows` data rows (those of the checkpoint being resumed); rows written
    /// after that checkpoint are dropped, since they will be written again.
    /// A summary without those rows whole (a row is flushed before its
    /// checkpoint is written, so a kill cannot cause that; an edit can) is
    /// refused rather than continued with a gap or a cut row.
    pub fn resume(path: &Path, rows: usize) -> io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let kept: Vec<&str> = text.split_inclusive('\n').take(rows + 1).collect();
        let whole = kept.iter().filter(|l| l.ends_with('\n')).count();
        if !kept.first().is_some_and(|h| h.starts_with(SUMMARY_HEADER)) || whole < rows + 1 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: the header and the {rows} rows up to the checkpoint are not all there whole ({whole} whole lines of {}): the file was changed after the run wrote it",
                    path.display(),
                    rows + 1
                ),
            ));
        }
        write_atomic(path, kept.concat().as_bytes())?;
        let file = OpenOptions::new().append(true).open(path)?;
        Ok(Self {
            file: BufWriter::new(file),
        })
    }

    pub fn row(&mut self, t_s: f64, dt_s: f64, steps: u64, n: usize, b: &Budget) -> io::Result<()> {
        self.row_with(t_s, dt_s, steps, n, b, "")
    }

    /// A row with extra values (`extra` starts with a comma, or is empty).
    pub fn row_with(
        &mut self,
        t_s: f64,
        dt_s: f64,
        steps: u64,
        n: usize,
        b: &Budget,
        extra: &str,
    ) -> io::Result<()> {
        let [px, py, pz] = b.momentum;
        let [lx, ly, lz] = b.angular_momentum;
        writeln!(
            self.file,
            "{},{},{steps},{n},{},{},{},{},{},{},{},{},{},{},{}{extra}",
            Num(t_s),
            Num(dt_s),
            Num(b.e_kin_j),
            Num(b.e_int_j),
            Num(b.e_grav_j),
            Num(b.e_tot_j()),
            Num(px),
            Num(py),
            Num(pz),
            Num(lx),
            Num(ly),
            Num(lz),
            b.n_u_negative
        )?;
        self.file.flush()
    }
}

pub const SNAPSHOT_HEADER: &str = "id,x,y,z,vx,vy,vz,mass,rho,p,u,material";

/// A particle snapshot as CSV text (floats as [`Num`] writes them: the
/// shortest form that reads back to the same bits, so equal text means equal
/// bits). With fragments, the columns `body,fragment`
/// follow; then the model's own columns (the solid model's
/// `damage,sxx,syy,szz,sxy,sxz,syz`).
pub fn snapshot_csv(f: &ParticleFrame, material_names: &[String]) -> String {
    let mut out = String::with_capacity(f.len() * 170);
    out.push_str(SNAPSHOT_HEADER);
    if f.fragment.is_some() {
        out.push_str(",body,fragment");
    }
    for (name, _) in &f.columns {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for i in 0..f.len() {
        let [x, y, z] = f.pos_m[i];
        let [vx, vy, vz] = f.vel_mps[i];
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            f.id[i],
            Num(x),
            Num(y),
            Num(z),
            Num(vx),
            Num(vy),
            Num(vz),
            Num(f.mass_kg[i]),
            Num(f.rho_kgm3[i]),
            Num(f.p_pa[i]),
            Num(f.u_jkg[i]),
            material_names[f.material[i] as usize]
        );
        if let Some(frag) = &f.fragment {
            let _ = write!(out, ",{},{}", f.body[i], frag[i]);
        }
        for (_, v) in &f.columns {
            let _ = write!(out, ",{}", Num(v[i]));
        }
        out.push('\n');
    }
    out
}

/// The snapshot folder and its file names `NNNNNN.csv`.
pub fn snapshot_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("snapshots").join(format!("{index:06}.csv"))
}

/// The output index of a snapshot file (`NNNNNN.csv`, as
/// [`snapshot_path`] names it); `None` for any other file.
pub fn snapshot_index(path: &Path) -> Option<usize> {
    if path.extension()? != "csv" {
        return None;
    }
    let stem = path.file_stem()?.to_str()?;
    if stem.is_empty() || !stem.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    stem.parse().ok()
}

/// Writes `summary.csv` from the stream.
pub struct SummarySink {
    writer: SummaryWriter,
}

impl SummarySink {
    /// A new summary; the outcome and damage columns are there when the run
    /// has them.
    pub fn create(path: &Path, fragments: bool, damage: bool) -> io::Result<Self> {
        let extra = format!(
            "{}{}",
            if fragments {
                ",n_frag,m1_frac,m2_frac,m3_frac,water3_frac"
            } else {
                ""
            },
            if damage { ",mean_damage" } else { "" }
        );
        Ok(Self {
            writer: SummaryWriter::create_with(path, &extra)?,
        })
    }

    /// Continues a summary after its first `rows` data rows.
    pub fn resume(path: &Path, rows: usize) -> io::Result<Self> {
        Ok(Self {
            writer: SummaryWriter::resume(path, rows)?,
        })
    }
}

impl Sink for SummarySink {
    fn name(&self) -> &str {
        "summary.csv"
    }

    fn particle_cadence(&self) -> Cadence {
        Cadence::default()
    }

    fn frame(&mut self, f: &Frame) -> Result<(), SinkError> {
        let r = &f.summary;
        let mut extra = String::new();
        if let Some(fr) = &r.fragments {
            let _ = write!(
                extra,
                ",{},{},{},{},{}",
                fr.n_frag,
                Num(fr.m_frac[0]),
                Num(fr.m_frac[1]),
                Num(fr.m_frac[2]),
                Num(fr.water3_frac)
            );
        }
        if let Some(d) = r.mean_damage {
            let _ = write!(extra, ",{}", Num(d));
        }
        self.writer
            .row_with(r.t_s, r.dt_s, r.steps, r.n_particles, &r.budget, &extra)
            .map_err(|e| SinkError::new(self.name(), e))
    }
}

/// Writes particle snapshots `snapshots/NNNNNN.csv` from the stream: every
/// output with `every_output`, else the final one.
pub struct SnapshotSink {
    dir: PathBuf,
    material_names: Vec<String>,
    every_output: bool,
}

impl SnapshotSink {
    pub fn new(dir: &Path, material_names: Vec<String>, every_output: bool) -> Self {
        Self {
            dir: dir.to_path_buf(),
            material_names,
            every_output,
        }
    }
}

impl Sink for SnapshotSink {
    fn name(&self) -> &str {
        "snapshots"
    }

    fn particle_cadence(&self) -> Cadence {
        Cadence {
            every: self.every_output.then_some(1),
            last: true,
        }
    }

    fn frame(&mut self, f: &Frame) -> Result<(), SinkError> {
        let Some(p) = &f.particles else {
            return Ok(());
        };
        if !self.particle_cadence().wants(f.index, f.is_final) {
            return Ok(());
        }
        let path = snapshot_path(&self.dir, f.index);
        write_atomic(&path, snapshot_csv(p, &self.material_names).as_bytes())
            .map_err(|e| SinkError::new(&path.display().to_string(), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`snapshot_index`] reads back what [`snapshot_path`] names, and
    /// nothing else in a snapshot folder.
    #[test]
    fn snapshot_index_inverts_snapshot_path() {
        for k in [0, 7, 123_456, 9_999_999] {
            assert_eq!(snapshot_index(&snapshot_path(Path::new("d"), k)), Some(k));
        }
        for other in [
            "x.csv",
            "000001.csv.tmp",
            "+5.csv",
            ".csv",
            "000001.txt",
            "1e3.csv",
        ] {
            assert_eq!(snapshot_index(Path::new(other)), None, "{other}");
        }
    }

    /// A snapshot's reals read back to the same bits, and a Ceres-scale mass
    /// is written in scientific notation, not as 18 positional digits.
    #[test]
    fn snapshot_reals_are_short_and_read_back_exactly() {
        let reals = [1.2180330970556158e17, 2701.3535589958788, -0.0, 3.0e-7];
        let f = ParticleFrame {
            dimension: 3,
            id: vec![0],
            pos_m: vec![[66770.07227301353, -1.5e6, 1e-300]],
            vel_mps: vec![[-4.5, 507.2, 0.0]],
            mass_kg: vec![reals[0]],
            rho_kgm3: vec![reals[1]],
            p_pa: vec![reals[2]],
            u_jkg: vec![reals[3]],
            material: vec![0],
            body: vec![1],
            fragment: Some(vec![2]),
            damage: None,
            columns: vec![("damage", vec![0.25])],
        };
        let text = snapshot_csv(&f, &["basalt".into()]);
        let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(
            row,
            [
                "0",
                "66770.07227301353",
                "-1500000",
                "1e-300",
                "-4.5",
                "507.2",
                "0",
                "1.2180330970556158e17",
                "2701.3535589958788",
                "-0",
                "3e-7",
                "basalt",
                "1",
                "2",
                "0.25"
            ]
        );
        for (k, x) in reals.iter().enumerate() {
            let back: f64 = row[7 + k].parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{}", row[7 + k]);
        }
    }
}
