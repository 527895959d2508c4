//! The recorder itself (needs the `rerun` feature).

use super::{RecordOptions, Target, resumed_path};
use crate::stream::{Cadence, Frame, RunInfo, Sink, SinkError};
use rerun::external::arrow::array::{ArrayRef, Float32Array, UInt16Array, UInt32Array};
use rerun::{
    AnnotationContext, Points3D, RecordingStream, RecordingStreamBuilder, Rgba32, Scalars,
};
use std::sync::Arc;

pub struct Recorder {
    rec: RecordingStream,
    model: &'static str,
    dimension: usize,
    every: usize,
    name: String,
}

fn material_colour(name: &str, index: usize) -> Rgba32 {
    let [r, g, b] = crate::plot::material_rgb(name, index);
    Rgba32::from_rgb(r, g, b)
}

fn err(e: impl std::fmt::Display) -> SinkError {
    SinkError::new("recording", e)
}

impl Recorder {
    /// Opens the recording; `segment` > 0 names the file of a resumed run's
    /// continuation (`run.rrd` -> `run.resume-000123.rrd`).
    pub fn open(
        info: &RunInfo,
        opts: &RecordOptions,
        resumed_at: Option<usize>,
    ) -> Result<Self, SinkError> {
        let builder =
            RecordingStreamBuilder::new("shatter").recording_id(opts.recording_id.clone());
        let (rec, name) = match &opts.target {
            Target::File(path) => {
                let path = match resumed_at {
                    Some(k) => resumed_path(path, k + 1),
                    None => path.clone(),
                };
                let rec = builder
                    .save(&path)
                    .map_err(|e| SinkError::new(&path.display().to_string(), e))?;
                (rec, path.display().to_string())
            }
            Target::Connect(url) => (
                builder.connect_grpc_opts(url.clone()).map_err(err)?,
                url.clone(),
            ),
        };
        Self::with_stream(rec, name, info, opts.particles_every)
    }

    /// A recorder on an open stream (several runs may share one stream, as
    /// the workbench's Record button does: each logs under its model's name).
    pub fn with_stream(
        rec: RecordingStream,
        name: String,
        info: &RunInfo,
        particles_every: usize,
    ) -> Result<Self, SinkError> {
        let classes: Vec<(u16, &str, Rgba32)> = info
            .material_names
            .iter()
            .enumerate()
            .map(|(i, n)| (i as u16, n.as_str(), material_colour(n, i)))
            .collect();
        rec.log_static(info.model, &AnnotationContext::new(classes))
            .map_err(err)?;
        rec.log_static(info.model, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
        Ok(Self {
            rec,
            model: info.model,
            dimension: info.dimension,
            every: particles_every.max(1),
            name,
        })
    }

    fn scalar(&self, path: &str, v: f64) -> Result<(), SinkError> {
        self.rec
            .log(format!("{}/{path}", self.model), &Scalars::single(v))
            .map_err(err)
    }
}

/// Damage D in [0, 1] as grey: white intact, black fully damaged.
fn damage_colour(d: f64) -> Rgba32 {
    let g = (255.0 * (1.0 - d.clamp(0.0, 1.0))).round() as u8;
    Rgba32::from_rgb(g, g, g)
}

impl Sink for Recorder {
    fn name(&self) -> &str {
        &self.name
    }

    fn particle_cadence(&self) -> Cadence {
        Cadence {
            every: Some(self.every),
            last: true,
        }
    }

    fn frame(&mut self, f: &Frame) -> Result<(), SinkError> {
        let r = &f.summary;
        self.rec.set_duration_secs("sim_time", r.t_s);
        if let Some(fr) = &r.fragments {
            self.scalar("n_frag", fr.n_frag as f64)?;
            for (k, m) in fr.m_frac.iter().enumerate() {
                self.scalar(&format!("m{}_frac", k + 1), *m)?;
            }
            self.scalar("water3_frac", fr.water3_frac)?;
        }
        if let Some(d) = r.mean_damage {
            self.scalar("mean_damage", d)?;
        }
        let b = &r.budget;
        self.scalar("energy/kin_j", b.e_kin_j)?;
        self.scalar("energy/int_j", b.e_int_j)?;
        self.scalar("energy/grav_j", b.e_grav_j)?;
        self.scalar("energy/tot_j", b.e_tot_j())?;
        if let Some(p) = f
            .particles
            .as_ref()
            .filter(|_| self.particle_cadence().wants(f.index, f.is_final))
        {
            let pos: Vec<[f32; 3]> = p.pos_m.iter().map(|x| x.map(|c| c as f32)).collect();
            let inv_d = 1.0 / self.dimension as f64;
            let radii: Vec<f32> = p
                .mass_kg
                .iter()
                .zip(&p.rho_kgm3)
                .map(|(m, rho)| (0.5 * (m / rho).powf(inv_d)) as f32)
                .collect();
            let points = Points3D::new(pos.clone())
                .with_radii(radii.clone())
                .with_class_ids(p.material.clone());
            let mut extra = rerun::AnyValues::default().with_component_from_data(
                "body",
                Arc::new(UInt16Array::from(p.body.clone())) as ArrayRef,
            );
            if let Some(frag) = &p.fragment {
                extra = extra.with_component_from_data(
                    "fragment",
                    Arc::new(UInt32Array::from(frag.clone())) as ArrayRef,
                );
            }
            if let Some(d) = &p.damage {
                let d32: Vec<f32> = d.iter().map(|x| *x as f32).collect();
                extra = extra.with_component_from_data(
                    "damage",
                    Arc::new(Float32Array::from(d32)) as ArrayRef,
                );
            }
            let entity = format!("{}/particles", self.model);
            self.rec
                .log(
                    entity.as_str(),
                    &[&points as &dyn rerun::AsComponents, &extra],
                )
                .map_err(err)?;
            if let Some(d) = &p.damage {
                let colours: Vec<Rgba32> = d.iter().map(|x| damage_colour(*x)).collect();
                self.rec
                    .log(
                        format!("{}/damage", self.model),
                        &Points3D::new(pos).with_radii(radii).with_colors(colours),
                    )
                    .map_err(err)?;
            }
        }
        self.rec.flush_blocking().map_err(err)
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        self.rec.flush_blocking().map_err(err)
    }
}
