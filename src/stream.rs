//! The snapshot stream: the runner publishes one immutable [`Frame`] per
//! output time, and every consumer (summary and snapshot files, the rerun
//! recorder, a GUI) receives it through the same [`Stream`].
//!
//! Two kinds of consumer:
//! - a lossless [`Sink`] runs on its own thread behind a bounded queue: it
//!   sees every frame in order; when it falls behind, `publish` blocks, so a
//!   slow sink slows the solver but never loses a frame;
//! - a lossy [`Latest`] slot keeps only the newest frame (a viewport that
//!   must never hold the solver back).
//!
//! [`Stream::wait_done`] tells when every sink has made a frame durable, so
//! the runner writes a checkpoint only once everything it claims is on disk.

use crate::math::Vector;
use crate::particles::{Fields, Particles};
use crate::sim::Budget;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// What does not change during a run, given to sinks when they start.
#[derive(Clone, Debug)]
pub struct RunInfo {
    /// `hydro` or `solid`.
    pub model: &'static str,
    pub dimension: usize,
    pub material_names: Vec<String>,
    pub smoothing_length_m: f64,
    pub t_end_s: f64,
}

/// The outcome columns of a collision scene's summary row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FragmentRow {
    pub n_frag: usize,
    pub m_frac: [f64; 3],
    pub water3_frac: f64,
}

/// One `summary.csv` row.
#[derive(Clone, Debug)]
pub struct SummaryRow {
    pub t_s: f64,
    pub dt_s: f64,
    pub steps: u64,
    pub n_particles: usize,
    pub budget: Budget,
    pub fragments: Option<FragmentRow>,
    pub mean_damage: Option<f64>,
}

/// The particle state at one output time, in three dimensions (unused
/// components are zero).
#[derive(Clone, Debug, Default)]
pub struct ParticleFrame {
    /// Spatial dimension of the run (the particle size is (m / rho)^(1/D)).
    pub dimension: usize,
    pub id: Vec<u32>,
    pub pos_m: Vec<[f64; 3]>,
    pub vel_mps: Vec<[f64; 3]>,
    pub mass_kg: Vec<f64>,
    pub rho_kgm3: Vec<f64>,
    pub p_pa: Vec<f64>,
    pub u_jkg: Vec<f64>,
    pub material: Vec<u16>,
    pub body: Vec<u16>,
    /// Friends-of-friends fragment of each particle (collision scenes).
    pub fragment: Option<Vec<u32>>,
    /// Damage D in [0, 1] (solid model with damage).
    pub damage: Option<Vec<f64>>,
    /// The model's own columns (the solid model's damage and stress), named
    /// as in the snapshot header.
    pub columns: Vec<(&'static str, Vec<f64>)>,
}

impl ParticleFrame {
    /// The state of `s` with pressures `p_pa` and, in collision scenes, the
    /// fragment of each particle.
    pub fn of<const D: usize, F: Fields>(
        s: &Particles<D, F>,
        p_pa: &[f64],
        fragment: Option<&[u32]>,
        with_damage: bool,
    ) -> Self {
        let xyz = |v: &Vector<D>| {
            let mut o = [0.0; 3];
            for d in 0..D.min(3) {
                o[d] = v[d];
            }
            o
        };
        let columns = s.fields.output_columns();
        let damage = with_damage
            .then(|| {
                columns
                    .iter()
                    .find(|(n, _)| *n == "damage")
                    .map(|c| c.1.clone())
            })
            .flatten();
        Self {
            dimension: D,
            id: s.id.clone(),
            pos_m: s.pos.iter().map(xyz).collect(),
            vel_mps: s.vel.iter().map(xyz).collect(),
            mass_kg: s.mass.clone(),
            rho_kgm3: s.rho.clone(),
            p_pa: p_pa.to_vec(),
            u_jkg: s.u.clone(),
            material: s.material.clone(),
            body: s.body.clone(),
            fragment: fragment.map(<[u32]>::to_vec),
            damage,
            columns,
        }
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

/// What the solver publishes at an output time.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Output index (0 = initial state).
    pub index: usize,
    /// The run's last output.
    pub is_final: bool,
    pub summary: SummaryRow,
    /// Present when some consumer asked for particles at this index.
    pub particles: Option<ParticleFrame>,
}

/// Which frames a sink needs particles in: every `every`-th output index
/// and, with `last`, the final one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cadence {
    pub every: Option<usize>,
    pub last: bool,
}

impl Cadence {
    pub fn wants(&self, index: usize, is_final: bool) -> bool {
        (is_final && self.last) || self.every.is_some_and(|e| e > 0 && index.is_multiple_of(e))
    }
}

/// A consumer that must see every frame, in order.
pub trait Sink: Send {
    /// A name for error messages.
    fn name(&self) -> &str;
    /// The frames this sink needs particles in.
    fn particle_cadence(&self) -> Cadence;
    /// Takes a frame; returns once what it wrote of it is durable.
    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError>;
    /// Called once after the last frame.
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{sink}: {message}")]
pub struct SinkError {
    pub sink: String,
    pub message: String,
}

impl SinkError {
    pub fn new(sink: &str, message: impl std::fmt::Display) -> Self {
        Self {
            sink: sink.to_string(),
            message: message.to_string(),
        }
    }
}

/// Progress of one sink thread: the last frame index it completed, or its error.
#[derive(Default)]
struct Progress {
    done: Option<usize>,
    error: Option<String>,
    exited: bool,
}

struct SinkThread {
    name: String,
    queue: Option<SyncSender<Arc<Frame>>>,
    handle: Option<JoinHandle<()>>,
    progress: Arc<(Mutex<Progress>, Condvar)>,
    cadence: Cadence,
}

/// The newest frame, for consumers that may skip frames.
#[derive(Clone, Default)]
pub struct Latest {
    slot: Arc<Mutex<(u64, Option<Arc<Frame>>)>>,
}

impl std::fmt::Debug for Latest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Latest").finish_non_exhaustive()
    }
}

impl Latest {
    /// The newest frame and its generation (increases with every publish),
    /// or `None` before the first.
    pub fn get(&self) -> Option<(u64, Arc<Frame>)> {
        let g = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        g.1.clone().map(|f| (g.0, f))
    }

    /// Replaces the frame (the previous one is dropped unseen if nobody took it).
    pub fn put(&self, f: Arc<Frame>) {
        let mut g = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        g.0 += 1;
        g.1 = Some(f);
    }
}

/// Frames a lossless sink may lag behind the solver before `publish` blocks.
const QUEUE_FRAMES: usize = 4;

/// Fan-out of frames to sinks and lossy slots.
#[derive(Default)]
pub struct Stream {
    sinks: Vec<SinkThread>,
    latest: Vec<(Latest, bool)>,
}

impl Stream {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a lossless sink on its own thread.
    pub fn add_sink<S: Sink + 'static>(&mut self, sink: S) {
        let name = sink.name().to_string();
        let cadence = sink.particle_cadence();
        let progress = Arc::new((Mutex::new(Progress::default()), Condvar::new()));
        let (tx, rx) = sync_channel::<Arc<Frame>>(QUEUE_FRAMES);
        let p2 = Arc::clone(&progress);
        let handle = std::thread::Builder::new()
            .name(format!("sink {name}"))
            .spawn(move || sink_loop(sink, &rx, &p2))
            .ok();
        if handle.is_none() {
            let mut g = progress.0.lock().unwrap_or_else(|e| e.into_inner());
            g.error = Some("cannot start its thread".into());
            g.exited = true;
        }
        self.sinks.push(SinkThread {
            name,
            queue: Some(tx),
            handle,
            progress,
            cadence,
        });
    }

    /// Adds a lossy slot; with `particles`, every frame carries particles.
    pub fn add_latest(&mut self, slot: Latest, particles: bool) {
        self.latest.push((slot, particles));
    }

    /// Whether any consumer needs particles in frame `index`.
    pub fn wants_particles(&self, index: usize, is_final: bool) -> bool {
        self.latest.iter().any(|(_, p)| *p)
            || self.sinks.iter().any(|s| s.cadence.wants(index, is_final))
    }

    /// Hands a frame to every consumer; blocks while a sink's queue is full.
    pub fn publish(&mut self, frame: Frame) -> Result<(), SinkError> {
        let frame = Arc::new(frame);
        for (slot, _) in &self.latest {
            slot.put(Arc::clone(&frame));
        }
        for s in &mut self.sinks {
            let sent = s
                .queue
                .as_ref()
                .is_some_and(|q| q.send(Arc::clone(&frame)).is_ok());
            if !sent {
                return Err(s.failure());
            }
        }
        Ok(())
    }

    /// Waits until every sink has completed frame `index` (or any later one).
    pub fn wait_done(&self, index: usize) -> Result<(), SinkError> {
        for s in &self.sinks {
            let (lock, cv) = &*s.progress;
            let mut g = lock.lock().unwrap_or_else(|e| e.into_inner());
            while g.done.is_none_or(|d| d < index) && g.error.is_none() && !g.exited {
                g = cv.wait(g).unwrap_or_else(|e| e.into_inner());
            }
            if g.done.is_none_or(|d| d < index) {
                drop(g);
                return Err(s.failure());
            }
        }
        Ok(())
    }

    /// Drains every queue, lets each sink finish, and joins the threads; the
    /// first error any sink met is returned.
    pub fn close(mut self) -> Result<(), SinkError> {
        self.shutdown()
    }

    fn shutdown(&mut self) -> Result<(), SinkError> {
        let mut first = None;
        for s in &mut self.sinks {
            s.queue = None;
            if let Some(h) = s.handle.take()
                && h.join().is_err()
            {
                first.get_or_insert(SinkError::new(&s.name, "its thread panicked"));
            }
            let g = s.progress.0.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(e) = &g.error {
                first.get_or_insert(SinkError::new(&s.name, e));
            }
        }
        first.map_or(Ok(()), Err)
    }
}

impl Drop for Stream {
    fn drop(&mut self) {
        let _ = self.shutdown();
    }
}

impl SinkThread {
    fn failure(&self) -> SinkError {
        let g = self.progress.0.lock().unwrap_or_else(|e| e.into_inner());
        SinkError::new(
            &self.name,
            g.error.clone().unwrap_or_else(|| "stopped".into()),
        )
    }
}

fn sink_loop<S: Sink>(
    mut sink: S,
    rx: &Receiver<Arc<Frame>>,
    progress: &(Mutex<Progress>, Condvar),
) {
    let report = |done: Option<usize>, error: Option<String>, exited: bool| {
        let mut g = progress.0.lock().unwrap_or_else(|e| e.into_inner());
        if done.is_some() {
            g.done = done;
        }
        if error.is_some() {
            g.error = error;
        }
        g.exited |= exited;
        progress.1.notify_all();
    };
    for frame in rx {
        if let Err(e) = sink.frame(&frame) {
            return report(None, Some(e.message), true);
        }
        report(Some(frame.index), None, false);
    }
    let err = sink.finish().err().map(|e| e.message);
    report(None, err, true);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    fn frame(index: usize) -> Frame {
        Frame {
            index,
            is_final: false,
            summary: SummaryRow {
                t_s: index as f64,
                dt_s: 1.0,
                steps: index as u64,
                n_particles: 0,
                budget: Budget::default(),
                fragments: None,
                mean_damage: None,
            },
            particles: None,
        }
    }

    struct Slow {
        seen: Arc<Mutex<Vec<usize>>>,
        fail_at: Option<usize>,
    }

    impl Sink for Slow {
        fn name(&self) -> &str {
            "slow"
        }
        fn particle_cadence(&self) -> Cadence {
            Cadence {
                every: Some(2),
                last: false,
            }
        }
        fn frame(&mut self, f: &Frame) -> Result<(), SinkError> {
            std::thread::sleep(Duration::from_millis(2));
            if Some(f.index) == self.fail_at {
                return Err(SinkError::new("slow", "disk full"));
            }
            self.seen.lock().unwrap().push(f.index);
            Ok(())
        }
    }

    #[test]
    fn a_slow_sink_sees_every_frame_in_order() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let mut s = Stream::new();
        s.add_sink(Slow {
            seen: Arc::clone(&seen),
            fail_at: None,
        });
        let latest = Latest::default();
        s.add_latest(latest.clone(), false);
        for i in 0..50 {
            s.publish(frame(i)).unwrap();
        }
        assert_eq!(latest.get().map(|(g, f)| (g, f.index)), Some((50, 49)));
        s.wait_done(49).unwrap();
        assert_eq!(*seen.lock().unwrap(), (0..50).collect::<Vec<_>>());
        s.close().unwrap();
    }

    #[test]
    fn the_cadence_of_sinks_decides_which_frames_carry_particles() {
        let mut s = Stream::new();
        assert!(!s.wants_particles(0, true));
        s.add_sink(Slow {
            seen: Arc::default(),
            fail_at: None,
        });
        assert!(s.wants_particles(2, false));
        assert!(!s.wants_particles(3, false));
        s.add_latest(Latest::default(), true);
        assert!(s.wants_particles(3, false));
    }

    #[test]
    fn a_failing_sink_stops_the_stream_with_its_error() {
        let mut s = Stream::new();
        s.add_sink(Slow {
            seen: Arc::default(),
            fail_at: Some(3),
        });
        let mut failed = None;
        for i in 0..100 {
            if let Err(e) = s.publish(frame(i)) {
                failed = Some(e);
                break;
            }
        }
        let e = failed
            .or_else(|| s.wait_done(99).err())
            .expect("the error surfaces");
        assert_eq!(e.to_string(), "slow: disk full");
    }

    #[test]
    fn close_runs_finish_once() {
        struct Count(Arc<AtomicUsize>);
        impl Sink for Count {
            fn name(&self) -> &str {
                "count"
            }
            fn particle_cadence(&self) -> Cadence {
                Cadence::default()
            }
            fn frame(&mut self, _: &Frame) -> Result<(), SinkError> {
                Ok(())
            }
            fn finish(&mut self) -> Result<(), SinkError> {
                self.0.fetch_add(1, Ordering::SeqCst);
                Ok(())
            }
        }
        let n = Arc::new(AtomicUsize::new(0));
        let mut s = Stream::new();
        s.add_sink(Count(Arc::clone(&n)));
        s.publish(frame(0)).unwrap();
        s.close().unwrap();
        assert_eq!(n.load(Ordering::SeqCst), 1);
    }
}
