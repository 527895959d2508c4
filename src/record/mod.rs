//! Rerun recordings (`.rrd`) of a run, written by a lossless stream sink.
//!
//! Layout, per model (`hydro/…` or `solid/…`), on the `sim_time` timeline
//! (seconds since the start):
//! - `MODEL/particles`: `Points3D` (positions, radii from the particle size,
//!   class ids = material, coloured and labelled by a static annotation
//!   context: red basalt, blue ice as in the paper), with per-particle
//!   `body`, `fragment` and `damage` columns alongside;
//! - `MODEL/damage` (damage runs): the same points coloured by damage
//!   (white intact to black fully damaged), since the viewer colours an
//!   entity by one column;
//! - scalar series `MODEL/n_frag`, `MODEL/m1_frac` … `m3_frac`,
//!   `MODEL/water3_frac`, `MODEL/mean_damage`, `MODEL/energy/{kin,int,grav,tot}_j`.
//!
//! Scalars are logged at every output, particles at the recording's own
//! cadence (see [`RecordOptions`]) so that a 2000-minute run stays a
//! sensible size. Every frame is flushed to the file before the sink reports
//! it done, so a killed run leaves a recording readable up to its last frame.

use std::path::{Path, PathBuf};

#[cfg(feature = "rerun")]
mod rrd;
#[cfg(feature = "rerun")]
pub use rrd::Recorder;

/// Where and how often to record.
#[derive(Clone, Debug)]
pub enum Target {
    File(PathBuf),
    /// A running viewer's gRPC proxy address (`rerun+http://HOST:PORT/proxy`).
    Connect(String),
}

/// Recording options of a run.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    pub target: Target,
    /// Particles every this many outputs (scalars every output).
    pub particles_every: usize,
    /// Recording id shared by the segments of a resumed run, so the viewer
    /// shows them as one recording.
    pub recording_id: String,
}

/// Particle frames a recording aims at over a whole run, when the scenario
/// does not say: 200 frames of 20k particles are about 100 MB.
pub const DEFAULT_PARTICLE_FRAMES: usize = 200;

/// The default particle cadence: every output, or fewer so that the run has
/// at most [`DEFAULT_PARTICLE_FRAMES`].
pub fn default_particles_every(n_outputs: usize) -> usize {
    n_outputs.div_ceil(DEFAULT_PARTICLE_FRAMES).max(1)
}

/// Why `url` is not a viewer's gRPC proxy address (`rerun+http://HOST:PORT/proxy`,
/// `rerun://…` or `rerun+https://…`), in the SDK's words. Checked before a
/// run starts: the stream is opened after the run's folder is written.
#[cfg(feature = "rerun")]
pub fn check_viewer_address(url: &str) -> Result<(), String> {
    use rerun::external::re_uri::RedapUri;
    match url.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(_)) => Ok(()),
        Ok(_) => Err("an address of a dataset or a catalog, not of a viewer's proxy".into()),
        Err(e) => Err(e.to_string()),
    }
}

/// The file a resumed run records into from output `from` on.
pub fn resumed_path(path: &Path, from: usize) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    path.with_file_name(format!("{stem}.resume-{from:06}.rrd"))
}
