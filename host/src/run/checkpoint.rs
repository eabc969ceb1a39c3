//! Checkpoints: a versioned, checksummed binary snapshot of a run, enough to resume it and
//! produce the same bytes as an uninterrupted run.
//!
//! Layout (little-endian): the magic `TSPHCKPT`, a format version (`u32`), the payload length
//! (`u64`), the payload, and the FNV-1a 64 hash of the payload (`u64`). The payload holds the
//! tsph version (for messages only), the build's numerics fingerprint (see [`numerics`]), the case
//! hash (see [`case_hash`]), the case (file name, text and `--set` overrides: the resumed run is
//! rebuilt from them, not from the file as it may be now), the checkpoint interval (0: none, the
//! checkpoint was written at an interrupt), the step reached, the history rows so far, their
//! checksum, the largest speed, the first-yield time, the Jacobi iteration count, the wall-clock
//! seconds of the pieces run so far, the VTU snapshots written, and the solver's state arrays (as
//! `f64`, exact for `f32` runs too).
//!
//! A checkpoint of another format version, of a build with other numerics, whose case hash does
//! not match its case, or holding a non-finite value is refused with a message saying which.

use std::path::Path;

/// Format version of the checkpoint files this build reads and writes.
pub const VERSION: u32 = 2;
const MAGIC: &[u8; 8] = b"TSPHCKPT";
/// Largest checkpoint file read [bytes]: 64 GiB (a checkpoint holds the history rows and the
/// solver's state, which the run holds in memory too).
const CHECKPOINT_MAX: u64 = 64 << 30;
/// Checkpoint file name inside the output directory.
pub const FILE: &str = "checkpoint.bin";

/// `true` for a snapshot name a run writes: `vtu/<file name>.vtu`, no other folder.
fn valid_vtu_name(n: &str) -> bool {
    n.strip_prefix("vtu/")
        .is_some_and(|f| f.ends_with(".vtu") && !f.contains('/') && !f.contains('\\') && f != ".." && !f.starts_with(".."))
}

/// Everything a checkpoint holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Case file name as given.
    pub case_file: String,
    /// Case file text at the time of the run.
    pub case_text: String,
    /// `--set` overrides.
    pub overrides: Vec<String>,
    /// Steps between checkpoints (0: none; the checkpoint was written when the run was
    /// interrupted).
    pub every: u64,
    /// Steps taken.
    pub step: u64,
    /// History rows `(t, samples)`.
    pub rows: Vec<(f64, Vec<f64>)>,
    /// Running history checksum.
    pub checksum: u64,
    /// Largest speed so far.
    pub max_speed: f64,
    /// First yield time so far.
    pub first_yield: Option<f64>,
    /// Largest Jacobi iteration count so far.
    pub iterations: u32,
    /// Wall-clock seconds of the time loop over all the pieces run so far.
    pub wall: f64,
    /// VTU snapshots written: time and file name.
    pub vtu: Vec<(f64, String)>,
    /// Solver state arrays.
    pub state: Vec<Vec<f64>>,
}

fn fnv_more(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn fnv(bytes: &[u8]) -> u64 {
    fnv_more(0xcbf2_9ce4_8422_2325, bytes)
}

/// The case hash: FNV-1a 64 of the case text, then of each `--set` override (each preceded by a
/// separator byte no UTF-8 text holds). Stored in checkpoints and in `summary.json`.
pub fn case_hash(text: &str, overrides: &[String]) -> u64 {
    let mut h = fnv(text.as_bytes());
    for o in overrides {
        h = fnv_more(h, &[0xff]);
        h = fnv_more(h, o.as_bytes());
    }
    h
}

/// The numerics fingerprint of this build: a hash of the solver core's sources, of the host's
/// problem setup and of the numeric crates' versions, computed when tsph is built (`build.rs`).
/// Two builds with the same fingerprint compute the same numbers.
pub fn numerics() -> u64 {
    u64::from_str_radix(env!("TSPH_NUMERICS"), 16).unwrap_or(0)
}

/// The history checksum of `rows`: FNV-1a 64 over the samples, as [`tsph::Checksum`].
pub fn rows_checksum(rows: &[(f64, Vec<f64>)]) -> u64 {
    let mut h = tsph::Checksum::new();
    for (_, r) in rows {
        for &x in r {
            h.push(x);
        }
    }
    h.value()
}

struct W(Vec<u8>);

impl W {
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        self.list(v, |w, &x| w.f64(x));
    }
    /// A sequence: its length, then each item as `item` writes it.
    fn list<I>(&mut self, items: &[I], item: impl Fn(&mut Self, &I)) {
        self.u64(items.len() as u64);
        for i in items {
            item(self, i);
        }
    }
}

struct R<'a> {
    b: &'a [u8],
    at: usize,
}

impl R<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or("truncated payload")?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().map_err(|_| "bad u32")?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "bad u64")?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "bad f64")?))
    }
    fn len(&mut self) -> Result<usize, String> {
        let n = self.u64()?;
        if n > (self.b.len() - self.at) as u64 {
            return Err("a length runs past the end of the payload".into());
        }
        Ok(n as usize)
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len()?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a string is not UTF-8".into())
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        self.list(Self::f64)
    }
    /// A sequence [`W::list`] wrote, each item read by `item`.
    fn list<I>(&mut self, item: impl Fn(&mut Self) -> Result<I, String>) -> Result<Vec<I>, String> {
        let n = self.len()?;
        (0..n).map(|_| item(self)).collect()
    }
}

impl Checkpoint {
    /// The file's bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut p = W(Vec::new());
        p.str(env!("CARGO_PKG_VERSION"));
        p.u64(numerics());
        p.u64(case_hash(&self.case_text, &self.overrides));
        p.str(&self.case_file);
        p.str(&self.case_text);
        p.list(&self.overrides, |p, o| p.str(o));
        p.u64(self.every);
        p.u64(self.step);
        p.list(&self.rows, |p, (t, r)| {
            p.f64(*t);
            p.f64s(r);
        });
        p.u64(self.checksum);
        p.f64(self.max_speed);
        p.u32(self.first_yield.is_some() as u32);
        p.f64(self.first_yield.unwrap_or(0.0));
        p.u32(self.iterations);
        p.f64(self.wall);
        p.list(&self.vtu, |p, (t, n)| {
            p.f64(*t);
            p.str(n);
        });
        p.list(&self.state, |p, a| p.f64s(a));
        let mut out = W(Vec::with_capacity(p.0.len() + 28));
        out.0.extend_from_slice(MAGIC);
        out.u32(VERSION);
        out.u64(p.0.len() as u64);
        let h = fnv(&p.0);
        out.0.extend_from_slice(&p.0);
        out.u64(h);
        out.0
    }

    /// Reads a checkpoint, refusing a file that is not one, of another version, truncated or
    /// corrupted (checksum mismatch).
    pub fn decode(b: &[u8]) -> Result<Self, String> {
        if b.len() < 28 || &b[..8] != MAGIC {
            return Err("not a tsph checkpoint (bad magic)".into());
        }
        let mut r = R { b, at: 8 };
        let v = r.u32()?;
        if v != VERSION {
            return Err(format!("checkpoint format version {v}; this tsph reads version {VERSION}"));
        }
        let n = r.u64()?;
        let want = n.checked_add(28).filter(|&w| w == b.len() as u64);
        let Some(end) = want.map(|w| w as usize - 8) else {
            return Err(format!("checkpoint is {} bytes, its header says {}", b.len(), n as u128 + 28));
        };
        let payload = &b[20..end];
        let stored = u64::from_le_bytes(b[end..].try_into().map_err(|_| "bad trailer")?);
        if fnv(payload) != stored {
            return Err("checkpoint is corrupted (checksum mismatch)".into());
        }
        let mut p = R { b: payload, at: 0 };
        let version = p.str()?;
        let build = p.u64()?;
        if build != numerics() {
            return Err(format!(
                "checkpoint written by a build with other numerics (tsph {version}, fingerprint {build:016x}; this build {:016x}): resume it with the build that wrote it, or run the case again",
                numerics()
            ));
        }
        let hash = p.u64()?;
        let case_file = p.str()?;
        let case_text = p.str()?;
        let overrides = p.list(R::str)?;
        if case_hash(&case_text, &overrides) != hash {
            return Err(format!("checkpoint's case hash {hash:016x} does not match its case text (corrupted or forged)"));
        }
        let every = p.u64()?;
        let step = p.u64()?;
        let rows = p.list(|p| Ok((p.f64()?, p.f64s()?)))?;
        let checksum = p.u64()?;
        let max_speed = p.f64()?;
        let has = p.u32()? != 0;
        let fy = p.f64()?;
        let iterations = p.u32()?;
        let wall = p.f64()?;
        let vtu = p.list(|p| Ok((p.f64()?, p.str()?)))?;
        let state = p.list(R::f64s)?;
        if p.at != payload.len() {
            return Err("checkpoint has trailing data".into());
        }
        if Some(rows.len() as u64) != step.checked_add(1) {
            return Err(format!("checkpoint holds {} history rows for step {step}", rows.len()));
        }
        let finite = rows.iter().all(|(t, r)| t.is_finite() && r.iter().all(|x| x.is_finite()))
            && state.iter().flatten().all(|x| x.is_finite())
            && max_speed.is_finite()
            && wall.is_finite()
            && wall >= 0.0
            && fy.is_finite()
            && vtu.iter().all(|(t, _)| t.is_finite());
        if !finite {
            return Err("checkpoint holds a non-finite value (forged: a run stops before any)".into());
        }
        if rows_checksum(&rows) != checksum {
            return Err("checkpoint's history checksum does not match its rows (corrupted or forged)".into());
        }
        if let Some((_, n)) = vtu.iter().find(|(_, n)| !valid_vtu_name(n)) {
            return Err(format!("checkpoint names a snapshot outside vtu/ ({n:?}; forged)"));
        }
        Ok(Checkpoint {
            case_file,
            case_text,
            overrides,
            every,
            step,
            rows,
            checksum,
            max_speed,
            first_yield: has.then_some(fy),
            iterations,
            wall,
            vtu,
            state,
        })
    }

    /// Reads `dir/checkpoint.bin`.
    pub fn load(dir: &Path) -> Result<Self, String> {
        let p = dir.join(FILE);
        let b = crate::case::file::read_regular(&p, CHECKPOINT_MAX).map_err(|e| format!("{}: cannot read the checkpoint: {e}", p.display()))?;
        Self::decode(&b).map_err(|e| format!("{}: {e}", p.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        Checkpoint {
            case_file: "a.toml".into(),
            case_text: "[case]\nkind = \"bar1d\"\n".into(),
            overrides: vec!["time.dt=1e-5".into()],
            every: 5,
            step: 2,
            rows: vec![(0.0, vec![1.0, -2.5]), (1e-5, vec![f64::MIN_POSITIVE, 3.0]), (2e-5, vec![0.1, 0.2])],
            checksum: rows_checksum(&[(0.0, vec![1.0, -2.5]), (1e-5, vec![f64::MIN_POSITIVE, 3.0]), (2e-5, vec![0.1, 0.2])]),
            max_speed: 1.25,
            first_yield: Some(1e-5),
            iterations: 7,
            wall: 0.5,
            vtu: vec![(0.0, "vtu/x_000000.vtu".into())],
            state: vec![vec![1.0, 2.0], vec![]],
        }
    }

    /// Round trip, bit for bit.
    #[test]
    fn round_trip() {
        let c = sample();
        assert_eq!(Checkpoint::decode(&c.encode()).unwrap(), c);
    }

    /// Every single-byte corruption and every truncation is refused, never a panic.
    #[test]
    fn corruption_is_refused() {
        let b = sample().encode();
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x5a;
            assert!(Checkpoint::decode(&c).is_err(), "flipped byte {i} accepted");
        }
        for n in 0..b.len() {
            assert!(Checkpoint::decode(&b[..n]).is_err(), "truncation to {n} accepted");
        }
    }

    /// Forged lengths and counters give errors, not overflows (debug builds check them): a
    /// header length of `u64::MAX`, a step of `u64::MAX` (checksum-valid), a non-finite sample,
    /// another build's numerics, and a case text that does not match its hash.
    #[test]
    fn forged_fields_are_refused() {
        let mut b = sample().encode();
        b[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(Checkpoint::decode(&b).unwrap_err().contains("header says"));
        let c = Checkpoint { step: u64::MAX, ..sample() };
        assert!(Checkpoint::decode(&c.encode()).unwrap_err().contains("history rows"));
        let mut c = sample();
        c.rows[1].1[0] = f64::NAN;
        c.checksum = rows_checksum(&c.rows);
        assert!(Checkpoint::decode(&c.encode()).unwrap_err().contains("non-finite"));
        let c = Checkpoint { checksum: 1, ..sample() };
        assert!(Checkpoint::decode(&c.encode()).unwrap_err().contains("checksum does not match"));
        let c = Checkpoint { vtu: vec![(0.0, "../../x.vtu".into())], ..sample() };
        assert!(Checkpoint::decode(&c.encode()).unwrap_err().contains("outside vtu/"));
        // Re-seal a payload with another numerics fingerprint or a case text edited after hashing.
        let reseal = |edit: &dyn Fn(&mut Vec<u8>)| {
            let b = sample().encode();
            let mut p = b[20..b.len() - 8].to_vec();
            edit(&mut p);
            let mut out = b[..12].to_vec();
            out.extend_from_slice(&(p.len() as u64).to_le_bytes());
            out.extend_from_slice(&p);
            out.extend_from_slice(&fnv(&p).to_le_bytes());
            Checkpoint::decode(&out).unwrap_err()
        };
        let v = 8 + env!("CARGO_PKG_VERSION").len();
        assert!(reseal(&|p| p[v] ^= 1).contains("other numerics"));
        let text_at = v + 16 + 8 + "a.toml".len() + 8;
        assert!(reseal(&|p| p[text_at] ^= 1).contains("case hash"));
    }
}
