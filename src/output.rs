//! Run outputs: `summary.csv` (one flushed row per output time), particle
//! snapshots and `run.json`, each file written whole to a temporary name and
//! renamed, so a killed run leaves only complete files.

use crate::material::Material;
use crate::math::Vector;
use crate::particles::{Fields, Particles};
use crate::sim::Budget;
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
    pub fn resume(path: &Path, rows: usize) -> io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let kept: Vec<&str> = text.lines().take(rows + 1).collect();
        let mut body = kept.join("\n");
        body.push('\n');
        write_atomic(path, body.as_bytes())?;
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
            "{t_s},{dt_s},{steps},{n},{},{},{},{},{px},{py},{pz},{lx},{ly},{lz},{}{extra}",
            b.e_kin_j,
            b.e_int_j,
            b.e_grav_j,
            b.e_tot_j(),
            b.n_u_negative
        )?;
        self.file.flush()
    }
}

pub const SNAPSHOT_HEADER: &str = "id,x,y,z,vx,vy,vz,mass,rho,p,u,material";

fn xyz<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    let mut o = [0.0; 3];
    for d in 0..D.min(3) {
        o[d] = v[d];
    }
    o
}

/// A particle snapshot as CSV text (floats in shortest round-trip form, so
/// equal text means equal bits). `p` is the pressure of each particle; with
/// `fragment`, the columns `body,fragment` follow; then the model's own
/// columns (the solid model's `damage,sxx,syy,szz,sxy,sxz,syz`).
pub fn snapshot_csv<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    p: &[f64],
    materials: &[Material],
    fragment: Option<&[u32]>,
) -> String {
    let mut out = String::with_capacity(s.len() * 170);
    out.push_str(SNAPSHOT_HEADER);
    if fragment.is_some() {
        out.push_str(",body,fragment");
    }
    let extra = s.fields.snapshot_header();
    if !extra.is_empty() {
        out.push(',');
        out.push_str(extra);
    }
    out.push('\n');
    for i in 0..s.len() {
        let [x, y, z] = xyz(&s.pos[i]);
        let [vx, vy, vz] = xyz(&s.vel[i]);
        let _ = write!(
            out,
            "{},{x},{y},{z},{vx},{vy},{vz},{},{},{},{},{}",
            s.id[i], s.mass[i], s.rho[i], p[i], s.u[i], materials[s.material[i] as usize].name
        );
        if let Some(f) = fragment {
            let _ = write!(out, ",{},{}", s.body[i], f[i]);
        }
        s.fields.snapshot_values(i, &mut out);
        out.push('\n');
    }
    out
}

/// The snapshot folder and its file names `NNNNNN.csv`.
pub fn snapshot_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("snapshots").join(format!("{index:06}.csv"))
}
