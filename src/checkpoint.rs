//! Checkpoints: the complete state of a run at an output time, as raw
//! little-endian numbers, so a resumed run continues bit for bit. The
//! model's fields (the solid model's stress and damage) follow the common
//! part; constant data that the set-up rebuilds from the scenario (the
//! solid model's flaws, seeded from the scenario's seed) are not stored.
//!
//! What must be saved beyond the particles: the rates of the last
//! evaluation (the leapfrog's were taken at the *predicted* state and cannot
//! be recomputed from the saved one), the step limit, the RK2 step proposal,
//! the counters and the impact record. Files are written atomically, and
//! end in a CRC-32 of everything before it (format 6): a checkpoint changed
//! on disk is refused rather than resumed into a run that looks sound.

use crate::math::Vector;
use crate::particles::{Fields, Particles, Rates};

const MAGIC: &[u8; 8] = b"SHATCKP6";
/// Format 5: format 6 without the checksum at the end.
const MAGIC_V5: &[u8; 8] = b"SHATCKP5";
/// Format 4: without the last gravity evaluation, which is recomputed from
/// the positions (the interval's end then left them as the tree saw them).
const MAGIC_V4: &[u8; 8] = b"SHATCKP4";
/// Format 3: without the previous gravity evaluation, and (sub-stepped
/// gravity before the third-order scheme) with rates that leave gravity
/// out; a run resumed from it adds the field and starts its history afresh.
const MAGIC_V3: &[u8; 8] = b"SHATCKP3";
/// Format 2: one impact record (the first contact) instead of two.
const MAGIC_V2: &[u8; 8] = b"SHATCKP2";

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("not a shatter checkpoint (bad header)")]
    Magic,
    #[error(
        "checkpoint of an older shatter (format 2) taken after contact: it lacks the contact record at an output time; rerun from the start"
    )]
    OldFormatAfterContact,
    #[error("checkpoint is truncated")]
    Truncated,
    #[error(
        "checkpoint is damaged: its checksum does not match its contents (changed on disk since it was written); resume from an earlier copy or rerun"
    )]
    Checksum,
    #[error("checkpoint has {0} bytes after its end (changed on disk since it was written)")]
    Trailing(usize),
    #[error(
        "checkpoint's particle {index} is {what} {found}, the scenario's is {want}: not a checkpoint of this run's scene"
    )]
    Identity {
        index: usize,
        what: &'static str,
        found: u64,
        want: u64,
    },
    #[error("checkpoint holds fields of another model")]
    ModelMismatch,
    #[error(
        "checkpoint is for {found} particles in {found_dim}D, the scenario has {want} in {want_dim}D"
    )]
    Mismatch {
        found: usize,
        found_dim: usize,
        want: usize,
        want_dim: usize,
    },
}

/// The run's progress: scalars, and the gravity evaluation before the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    pub t_s: f64,
    pub steps: u64,
    pub evaluations: u64,
    pub rejected_steps: u64,
    /// Index of the last output written.
    pub output_index: u64,
    pub next_dt_s: f64,
    pub next_limiter: u8,
    pub next_particle: u64,
    pub rk_dt_s: f64,
    pub e_grav_j: f64,
    /// Impact records ([`crate::outcome::ImpactWatch::to_array`]: first
    /// contact, then contact at an output time), each t, r_km, speed,
    /// speed_vesc, angle, b_km, NaN-filled when none.
    pub impact: [f64; 12],
    /// Sub-stepped gravity: the evaluation before the last, `(t_s, field)`
    /// ([`crate::integrate::GravityHistory`]).
    pub gravity_prev: Option<(f64, Vec<[f64; 3]>)>,
    /// Sub-stepped gravity: the last evaluation's field, taken at the
    /// positions before its interval's position correction, so not
    /// recomputable from the stored ones (format 5; `None` from format 4,
    /// whose positions are those the tree saw).
    pub gravity_last: Option<Vec<[f64; 3]>>,
    /// Whether the stored rates include sub-stepped gravity's field (format
    /// 4); format 3 kept it out of them.
    pub rates_hold_gravity: bool,
}

struct Writer(Vec<u8>);

impl Writer {
    fn f(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn vecs<const D: usize>(&mut self, v: &[Vector<D>]) {
        for x in v {
            for d in 0..D {
                self.f(x[d]);
            }
        }
    }
    fn fs(&mut self, v: &[f64]) {
        for &x in v {
            self.f(x);
        }
    }
}

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], CheckpointError> {
        if self.0.len() < N {
            return Err(CheckpointError::Truncated);
        }
        let (a, b) = self.0.split_at(N);
        self.0 = b;
        Ok(a.try_into().expect("length checked"))
    }
    fn f(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_le_bytes(self.bytes::<8>()?))
    }
    fn u(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.bytes::<8>()?))
    }
    fn vecs<const D: usize>(&mut self, n: usize) -> Result<Vec<Vector<D>>, CheckpointError> {
        (0..n)
            .map(|_| {
                let mut x = Vector::<D>::zeros();
                for d in 0..D {
                    x[d] = self.f()?;
                }
                Ok(x)
            })
            .collect()
    }
    fn fs(&mut self, n: usize) -> Result<Vec<f64>, CheckpointError> {
        (0..n).map(|_| self.f()).collect()
    }
}

/// Serialises a state with its rates and progress.
pub fn encode<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    r: &Rates<D, F::Rates>,
    p: &Progress,
) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(s.len() * (8 * (4 * D + 10) + 8) + 256));
    w.0.extend_from_slice(MAGIC);
    w.u(D as u64);
    w.u(s.len() as u64);
    for x in [p.t_s, p.next_dt_s, p.rk_dt_s, p.e_grav_j] {
        w.f(x);
    }
    for x in [
        p.steps,
        p.evaluations,
        p.rejected_steps,
        p.output_index,
        p.next_limiter as u64,
        p.next_particle,
    ] {
        w.u(x);
    }
    w.fs(&p.impact);
    for i in 0..s.len() {
        w.u(s.id[i] as u64 | (s.material[i] as u64) << 32 | (s.body[i] as u64) << 48);
        w.u(s.frozen[i] as u64);
    }
    w.vecs(&s.pos);
    w.vecs(&s.vel);
    for v in [&s.mass, &s.rho, &s.u] {
        w.fs(v);
    }
    w.vecs(&r.acc);
    for v in [&r.drho, &r.du, &r.vsig, &r.p, &r.cs] {
        w.fs(v);
    }
    let mut extra = Vec::new();
    s.fields.write_f64s(&mut extra);
    F::write_rate_f64s(&r.fields, &mut extra);
    w.u(extra.len() as u64);
    w.fs(&extra);
    match &p.gravity_prev {
        Some((t_s, acc)) => {
            w.u(acc.len() as u64 + 1);
            w.f(*t_s);
            for a in acc {
                w.fs(a);
            }
        }
        None => w.u(0),
    }
    match &p.gravity_last {
        Some(acc) => {
            w.u(acc.len() as u64);
            for a in acc {
                w.fs(a);
            }
        }
        None => w.u(0),
    }
    let crc = crc32fast::hash(&w.0);
    w.u(u64::from(crc));
    w.0
}

/// `bytes` without a format-6 checksum, once it is checked; older formats
/// as they are.
fn checked(bytes: &[u8]) -> Result<&[u8], CheckpointError> {
    if !bytes.starts_with(MAGIC) {
        return Ok(bytes);
    }
    let Some(split) = bytes.len().checked_sub(8).filter(|&k| k >= MAGIC.len()) else {
        return Err(CheckpointError::Truncated);
    };
    let (body, tail) = bytes.split_at(split);
    let stored = u64::from_le_bytes(tail.try_into().expect("8 bytes"));
    if stored != u64::from(crc32fast::hash(body)) {
        return Err(CheckpointError::Checksum);
    }
    Ok(body)
}

/// The simulated time a checkpoint was taken at, read from its header
/// without restoring it (to check a resume's new end time first).
pub fn peek_t_s(bytes: &[u8]) -> Result<f64, CheckpointError> {
    let mut rd = Reader(checked(bytes)?);
    let magic = rd.bytes::<8>()?;
    if ![MAGIC, MAGIC_V5, MAGIC_V4, MAGIC_V3, MAGIC_V2].contains(&&magic) {
        return Err(CheckpointError::Magic);
    }
    let _dim_and_count = (rd.u()?, rd.u()?);
    rd.f()
}

/// Restores what [`encode`] wrote into `s` and `r` (which must hold the
/// scenario's set-up state: each particle's id, material and body must be
/// those the checkpoint has), returning the progress.
pub fn decode<const D: usize, F: Fields>(
    bytes: &[u8],
    s: &mut Particles<D, F>,
    r: &mut Rates<D, F::Rates>,
) -> Result<Progress, CheckpointError> {
    let mut rd = Reader(checked(bytes)?);
    let magic = rd.bytes::<8>()?;
    let (impact_records, has_gravity_prev, has_gravity_last) = match &magic {
        m if m == MAGIC || m == MAGIC_V5 => (2, true, true),
        m if m == MAGIC_V4 => (2, true, false),
        m if m == MAGIC_V3 => (2, false, false),
        m if m == MAGIC_V2 => (1, false, false),
        _ => return Err(CheckpointError::Magic),
    };
    let (dim, n) = (rd.u()? as usize, rd.u()? as usize);
    if dim != D || n != s.len() {
        return Err(CheckpointError::Mismatch {
            found: n,
            found_dim: dim,
            want: s.len(),
            want_dim: D,
        });
    }
    let (t_s, next_dt_s, rk_dt_s, e_grav_j) = (rd.f()?, rd.f()?, rd.f()?, rd.f()?);
    let (steps, evaluations, rejected_steps, output_index) = (rd.u()?, rd.u()?, rd.u()?, rd.u()?);
    let (next_limiter, next_particle) = (rd.u()? as u8, rd.u()?);
    let mut impact = [f64::NAN; 12];
    for x in &mut impact[..6 * impact_records] {
        *x = rd.f()?;
    }
    // A format-2 checkpoint is complete only before contact.
    if impact_records == 1 && !impact[0].is_nan() {
        return Err(CheckpointError::OldFormatAfterContact);
    }
    for i in 0..n {
        // Particles keep their order, material and body for the whole run,
        // so these are the set-up's (a material index beyond the table
        // would panic in the first evaluation).
        let packed = rd.u()?;
        for (what, found, want) in [
            ("id", packed & 0xffff_ffff, u64::from(s.id[i])),
            (
                "material",
                (packed >> 32) & 0xffff,
                u64::from(s.material[i]),
            ),
            ("body", packed >> 48, u64::from(s.body[i])),
        ] {
            if found != want {
                return Err(CheckpointError::Identity {
                    index: i,
                    what,
                    found,
                    want,
                });
            }
        }
        s.frozen[i] = rd.u()? != 0;
    }
    s.pos = rd.vecs(n)?;
    s.vel = rd.vecs(n)?;
    s.mass = rd.fs(n)?;
    s.rho = rd.fs(n)?;
    s.u = rd.fs(n)?;
    r.acc = rd.vecs(n)?;
    r.drho = rd.fs(n)?;
    r.du = rd.fs(n)?;
    r.vsig = rd.fs(n)?;
    r.p = rd.fs(n)?;
    r.cs = rd.fs(n)?;
    let n_extra = rd.u()? as usize;
    if n_extra > rd.0.len() / 8 {
        return Err(CheckpointError::Truncated);
    }
    let extra = rd.fs(n_extra)?;
    let mut it = extra.iter();
    s.fields
        .read_f64s(&mut it)
        .and_then(|()| F::read_rate_f64s(&mut r.fields, &mut it))
        .ok_or(CheckpointError::Truncated)?;
    if it.next().is_some() {
        return Err(CheckpointError::ModelMismatch);
    }
    let gravity_prev = match has_gravity_prev.then(|| rd.u()).transpose()? {
        None | Some(0) => None,
        Some(k) if k == n as u64 + 1 => {
            let t_s = rd.f()?;
            let acc = (0..n)
                .map(|_| Ok([rd.f()?, rd.f()?, rd.f()?]))
                .collect::<Result<Vec<_>, CheckpointError>>()?;
            Some((t_s, acc))
        }
        Some(_) => return Err(CheckpointError::Truncated),
    };
    let gravity_last = match has_gravity_last.then(|| rd.u()).transpose()? {
        None | Some(0) => None,
        Some(k) if k == n as u64 => Some(
            (0..n)
                .map(|_| Ok([rd.f()?, rd.f()?, rd.f()?]))
                .collect::<Result<Vec<_>, CheckpointError>>()?,
        ),
        Some(_) => return Err(CheckpointError::Truncated),
    };
    if !rd.0.is_empty() {
        return Err(CheckpointError::Trailing(rd.0.len()));
    }
    Ok(Progress {
        t_s,
        steps,
        evaluations,
        rejected_steps,
        output_index,
        next_dt_s,
        next_limiter,
        next_particle,
        rk_dt_s,
        e_grav_j,
        impact,
        gravity_prev,
        gravity_last,
        rates_hold_gravity: has_gravity_prev,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::NewParticle;

    fn state() -> Particles<1> {
        let mut s = Particles::<1>::empty();
        for k in 0..3 {
            s.push(NewParticle {
                pos: Vector::<1>::from([k as f64]),
                vel: Vector::<1>::from([0.5]),
                mass: 1.0,
                rho: 2.0,
                u: 3.0,
                material: 0,
                body: k % 2,
                frozen: false,
            });
        }
        s
    }

    fn progress(impact: [f64; 12]) -> Progress {
        Progress {
            t_s: 30.0,
            steps: 7,
            evaluations: 8,
            rejected_steps: 0,
            output_index: 1,
            next_dt_s: 1.5,
            next_limiter: 0,
            next_particle: 2,
            rk_dt_s: 0.0,
            e_grav_j: -1.0,
            impact,
            gravity_prev: None,
            gravity_last: None,
            rates_hold_gravity: true,
        }
    }

    /// The same bytes in format 5: without the checksum.
    fn as_format_5(bytes: &[u8]) -> Vec<u8> {
        let mut old = bytes[..bytes.len() - 8].to_vec();
        old[..8].copy_from_slice(MAGIC_V5);
        old
    }

    /// The same bytes in format 2: one impact record of six numbers, and
    /// no gravity history (`bytes` must have none: two empty blocks).
    fn as_format_2(bytes: &[u8]) -> Vec<u8> {
        let mut bytes = as_format_5(bytes);
        bytes.truncate(bytes.len() - 16);
        // magic, dimension, count, 4 floats, 6 integers, then the records.
        let records = 8 + 16 + 32 + 48;
        let mut old = MAGIC_V2.to_vec();
        old.extend_from_slice(&bytes[8..records + 48]);
        old.extend_from_slice(&bytes[records + 96..]);
        old
    }

    #[test]
    fn both_impact_records_round_trip() {
        let s = state();
        let r = s.zero_rates();
        let mut impact = [f64::NAN; 12];
        impact[..6].copy_from_slice(&[10.0, 1000.0, 1093.0, 2.1, 23.0, 400.0]);
        impact[6..].copy_from_slice(&[30.0, 990.0, 1095.0, 2.12, 23.7, 398.0]);
        let bytes = encode(&s, &r, &progress(impact));
        let (mut s2, mut r2) = (state(), state().zero_rates());
        let p = decode(&bytes, &mut s2, &mut r2).unwrap();
        assert_eq!(p.impact.map(f64::to_bits), impact.map(f64::to_bits));
    }

    /// The last two gravity evaluations come back bit for bit; a format-4
    /// checkpoint (without the last) and a format-3 one (without either)
    /// read as having none.
    #[test]
    fn gravity_history_round_trips() {
        let s = state();
        let r = s.zero_rates();
        let mut p = progress([f64::NAN; 12]);
        let field = vec![[0.1, -0.2, 1.0 / 3.0], [4.0, 5.0, 6.0], [-7.0, 8.5, 9.25]];
        let last = vec![[0.2, -0.1, 2.0 / 3.0], [4.5, 5.5, 6.5], [-7.5, 8.0, 9.0]];
        p.gravity_prev = Some((12.5, field.clone()));
        p.gravity_last = Some(last.clone());
        let bytes = encode(&s, &r, &p);
        let (mut s2, mut r2) = (state(), state().zero_rates());
        let back = decode(&bytes, &mut s2, &mut r2).unwrap();
        assert_eq!(back.gravity_prev, Some((12.5, field.clone())));
        assert_eq!(back.gravity_last, Some(last));
        assert!(back.rates_hold_gravity);
        // Format 5 reads as format 6 does.
        let back = decode(&as_format_5(&bytes), &mut s2, &mut r2).unwrap();
        assert_eq!(back.gravity_last, p.gravity_last);
        // Format 4: the same bytes without the last evaluation's block.
        p.gravity_last = None;
        let mut v4 = as_format_5(&encode(&s, &r, &p));
        v4[..8].copy_from_slice(MAGIC_V4);
        v4.truncate(v4.len() - 8);
        let back = decode(&v4, &mut s2, &mut r2).unwrap();
        assert_eq!(back.gravity_prev, Some((12.5, field)));
        assert_eq!(back.gravity_last, None);
        assert!(back.rates_hold_gravity);
        let mut v3 = as_format_5(&encode(&s, &r, &progress([f64::NAN; 12])));
        v3[..8].copy_from_slice(MAGIC_V3);
        v3.truncate(v3.len() - 16);
        let back = decode(&v3, &mut s2, &mut r2).unwrap();
        assert_eq!((back.gravity_prev, back.gravity_last), (None, None));
        assert!(
            !back.rates_hold_gravity,
            "format 3 kept gravity out of the rates"
        );
        assert_eq!(s2.pos, s.pos);
    }

    /// Any byte changed, one added or one cut is refused with its reason:
    /// a changed byte resumed a run from a state nobody computed, or
    /// panicked on a material index beyond the table.
    #[test]
    fn a_checkpoint_changed_on_disk_is_refused() {
        let s = state();
        let r = s.zero_rates();
        let mut p = progress([f64::NAN; 12]);
        p.gravity_last = Some(vec![[1.0; 3]; 3]);
        let bytes = encode(&s, &r, &p);
        let (mut s2, mut r2) = (state(), state().zero_rates());
        assert!(decode(&bytes, &mut s2, &mut r2).is_ok());
        for k in 8..bytes.len() {
            let mut bad = bytes.clone();
            bad[k] ^= 0x10;
            let e = decode(&bad, &mut s2, &mut r2).unwrap_err();
            assert!(matches!(e, CheckpointError::Checksum), "byte {k}: {e}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(decode(&longer, &mut s2, &mut r2).is_err());
        for cut in [1, 8, 9, bytes.len() - 9] {
            let e = decode(&bytes[..cut], &mut s2, &mut r2).unwrap_err();
            assert!(
                matches!(
                    e,
                    CheckpointError::Truncated | CheckpointError::Checksum | CheckpointError::Magic
                ),
                "{cut}: {e}"
            );
        }
        // Without a checksum (format 5), bytes after the end and a particle
        // that is not the scene's are still caught.
        let mut v5 = as_format_5(&bytes);
        v5.push(0);
        let e = decode(&v5, &mut s2, &mut r2).unwrap_err();
        assert!(matches!(e, CheckpointError::Trailing(1)), "{e}");
        let mut other = state();
        other.material[2] = 1;
        let e = decode(&as_format_5(&bytes), &mut other, &mut r2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "checkpoint's particle 2 is material 0, the scenario's is 1: not a checkpoint of this run's scene"
        );
    }

    /// Format 2 is read where it is complete (before contact) and refused,
    /// with the reason, after it.
    #[test]
    fn format_2_is_read_before_contact_only() {
        let s = state();
        let r = s.zero_rates();
        let before = as_format_2(&encode(&s, &r, &progress([f64::NAN; 12])));
        let (mut s2, mut r2) = (state(), state().zero_rates());
        let p = decode(&before, &mut s2, &mut r2).unwrap();
        assert!(p.impact.iter().all(|x| x.is_nan()));
        assert_eq!(s2.pos, s.pos);
        let mut touched = [f64::NAN; 12];
        touched[..6].copy_from_slice(&[10.0, 1000.0, 1093.0, 2.1, 23.0, 400.0]);
        let after = as_format_2(&encode(&s, &r, &progress(touched)));
        let e = decode(&after, &mut s2, &mut r2).unwrap_err();
        assert!(matches!(e, CheckpointError::OldFormatAfterContact), "{e}");
        assert!(e.to_string().contains("format 2"));
    }
}
