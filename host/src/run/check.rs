//! `tsph check`: a dry run. Validates a case as `tsph run` does (the particles are set up too, so
//! a lattice the core refuses is caught), then prints what the run would be: Courant numbers and
//! the stability limit, particle counts, steps, memory, every file the run writes with its size,
//! and the run's wall time estimated from what [`crate::run::estimate`] measures (a few timed
//! steps, outputs written into a temporary folder it removes). Writes nothing else.

use crate::error::RunError;
use crate::case::setup::{Geometry, Setup};
use std::fmt::Write as _;
use std::path::Path;
use tsph::Set;

/// Bytes per real particle and snapshot of a VTU, measured on the 201 x 401 specimen (11
/// snapshots of 80 601 particles, 10 ms, docs/outputs.md): binary with `Float32` arrays (the
/// default) 29.8 MB, with `Float64` 57.7 MB; ASCII 140.3 MB and 204.5 MB.
const VTU_BINARY_BYTES: [f64; 2] = [33.6, 65.0];
const VTU_ASCII_BYTES: [f64; 2] = [158.0, 231.0];
/// The same for a 3D block (hexahedra, nine point arrays), measured on `block3d_pulse` (11
/// snapshots of 4 961 particles): binary 1.79 MB (`Float32`) and 3.32 MB (`Float64`), ASCII
/// 10.8 MB and 15.9 MB.
const VTU3_BINARY_BYTES: [f64; 2] = [32.9, 60.8];
const VTU3_ASCII_BYTES: [f64; 2] = [197.0, 291.0];
/// Bytes per sample in `history.csv`.
const SAMPLE_BYTES: f64 = 23.0;
/// Bytes of one probe plot (about 7 kB measured on the shipped cases; one with an exact solution
/// drawn, a bar's, about 60 kB).
const PLOT_BYTES: f64 = 8000.0;

fn size(b: f64) -> String {
    match b {
        b if b >= 1e9 => format!("{:.2} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.1} MB", b / 1e6),
        b if b >= 1e3 => format!("{:.0} kB", b / 1e3),
        b => format!("{b:.0} B"),
    }
}

fn duration(s: f64) -> String {
    match s {
        s if s >= 3600.0 => format!("{:.1} h", s / 3600.0),
        s if s >= 60.0 => format!("{:.1} min", s / 60.0),
        s if s >= 1.0 => format!("{s:.2} s"),
        s if s >= 1e-3 => format!("{:.2} ms", s * 1e3),
        s => format!("{:.2} us", s * 1e6),
    }
}

/// The fastest P-wave speed of the case's materials \[m/s\] (interface materials included).
pub fn wave_speed(s: &Setup) -> f64 {
    let d = s.geometry.dim();
    s.materials.iter().map(|m| m.material.wave_speed(d)).fold(s.material.wave_speed(d), f64::max)
}

/// The stability limit on `dt` \[s\] (the fastest material's), `None` for an unconditionally
/// stable method.
pub fn dt_limit(s: &Setup) -> Option<f64> {
    s.method.courant_limit().map(|cmax| cmax * s.geometry.min_spacing() / wave_speed(s))
}

/// The sum of the real particles' volumes of each material \[m^D\] (by material index; one
/// entry for a body of one material), on the case's lattice restricted to its body.
pub fn material_volumes(s: &Setup) -> Vec<f64> {
    fn of<const D: usize>(lat: Option<tsph::Lattice<f64, D>>, s: &Setup) -> Vec<f64> {
        let Some(lat) = lat else { return Vec::new() };
        let lat = match s.shape::<D>() {
            Some(sh) => match lat.with_body(sh) {
                Ok(l) => l,
                Err(_) => return Vec::new(),
            },
            None => lat,
        };
        let mut v = vec![0.0; s.materials.len().max(1)];
        for i in (0..lat.len(Set::Real)).filter(|&i| lat.present(Set::Real, i)) {
            let k = s.assignment.as_ref().map_or(0, |a| usize::from(a.of(Set::Real, i)));
            if let Some(x) = v.get_mut(k) {
                *x += lat.volume(Set::Real, i);
            }
        }
        v
    }
    match s.geometry {
        Geometry::Bar { length, particles } => of(tsph::Lattice::<f64, 1>::new([particles], [length]).ok(), s),
        Geometry::Specimen { width, height, nx, ny } => of(tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).ok(), s),
        Geometry::Block { width, height, depth, nx, ny, nz } => of(tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).ok(), s),
    }
}

/// Writes the picture of the case's discretised body to `path` (`tsph check --picture FILE`;
/// as `body.svg` of a run, [`crate::outputs::picture`]).
///
/// # Errors
///
/// A bar (no picture), or a file that cannot be written.
pub fn picture(s: &Setup, path: &Path, normals: bool) -> Result<(), RunError> {
    let Some(svg) = crate::outputs::picture::body_svg(s, normals) else {
        return Err(RunError::Input(crate::case::file::InputError {
            location: "--picture".into(),
            message: "a bar (`bar1d`) has no picture: it is drawn for 2D and 3D cases".into(),
        }));
    };
    crate::outputs::write::write_atomic(path, svg.as_bytes()).map_err(crate::error::io(path))
}

/// The unit of a measure in `d` dimensions.
fn unit(d: usize) -> &'static str {
    match d {
        1 => "m",
        2 => "m2",
        _ => "m3",
    }
}

/// The report of a valid case (the case is set up and a few steps timed).
pub fn check(s: &Setup) -> Result<String, RunError> {
    let d = s.geometry.dim();
    let (nr, nv) = s.geometry.counts_for(&s.method);
    let c = wave_speed(s);
    let mut o = String::new();
    let _ = writeln!(o, "{}: {} case, method {}, {}", s.name, s.geometry.kind(), s.method.name(), s.precision);
    let _ = writeln!(o, "  particles      {nr} real + {nv} virtual");
    if let Some(b) = s.body_report() {
        let unit = if d == 2 { "m2 (per m of thickness: an area)" } else { "m3" };
        let _ = writeln!(o, "  body           {} real + {} virtual particles in the body (of the lattice's {} + {}), {} on its surface", b.real, b.virtual_particles, b.slots[0], b.slots[1], b.surface);
        let _ = writeln!(
            o,
            "  body volume    {:.9e} {unit} from the real particles, {:.9e} from the virtual ones, the shape's {:.9e} ({})",
            b.volume_particles,
            b.volume_particles_virtual,
            b.volume_shape,
            if b.exact { "closed forms: exact to round-off" } else { "adaptive quadrature" }
        );
        let at: Vec<String> = b.smallest_at.iter().map(|x| format!("{x:.6e}")).collect();
        let _ = writeln!(
            o,
            "  smallest cell  {:.4} of a whole cell (the smallest volume fraction of a real particle: particle {} at ({}) m); of a virtual particle {:.4}",
            b.smallest_fraction,
            b.smallest_particle,
            at.join(", "),
            b.smallest_fraction_virtual
        );
        if b.orphaned_cells > 0.0 {
            let _ = writeln!(
                o,
                "  warning        {:.4} cells of material lie in cells left out of the body (a corner without material) with no neighbour in the body to take it: the virtual volumes fall short by that much",
                b.orphaned_cells
            );
        }
    }
    if !s.materials.is_empty() {
        let _ = writeln!(o, "  materials      {} (`[[material]]` entries; stability limit of each alone):", s.materials.len());
        let cmax = s.method.courant_limit().unwrap_or(1.0);
        let vols = material_volumes(s);
        for (k, m) in s.materials.iter().enumerate() {
            let cm = m.material.wave_speed(d);
            let z = m.material.density * cm;
            let _ = writeln!(
                o,
                "                   {}: {} real + {} virtual particles ({:.6e} {} from the real ones) in {}, c = {cm:.2} m/s, Z = rho c = {z:.4e} Pa s/m, dt <= {:.6e} s",
                m.name,
                m.real,
                m.virt,
                vols.get(k).copied().unwrap_or(0.0),
                unit(d),
                m.zone_text(&s.materials),
                cmax * s.geometry.min_spacing() / cm
            );
        }
    }
    let _ = writeln!(o, "  time           {} steps of dt = {:e} s to t = {:e} s", s.steps, s.dt, s.steps as f64 * s.dt);
    if let Some(k) = s.courant {
        let _ = writeln!(o, "  time step      dt = {:e} s chosen by time.courant = {k} x the stability limit below", s.dt);
    }
    let spacing: Vec<(&str, f64)> = match s.geometry {
        Geometry::Bar { length, particles } => vec![("dx", length / (particles - 1) as f64)],
        Geometry::Specimen { width, height, nx, ny } => {
            vec![("dx", width / (nx - 1) as f64), ("dy", height / (ny - 1) as f64)]
        }
        Geometry::Block { width, height, depth, nx, ny, nz } => {
            vec![("dx", width / (nx - 1) as f64), ("dy", height / (ny - 1) as f64), ("dz", depth / (nz - 1) as f64)]
        }
    };
    for w in narrow_loads(s) {
        let _ = writeln!(o, "  warning        {w}");
    }
    let _ = writeln!(o, "  wave speed     c = {c:.2} m/s (fastest, P wave)");
    for (axis, h) in &spacing {
        let _ = writeln!(o, "  Courant        c dt / {axis} = {:.4} ({axis} = {h:.4e} m)", c * s.dt / h);
    }
    match s.method.courant_limit() {
        Some(cmax) => {
            let limit = cmax * s.geometry.min_spacing() / c;
            let verdict = if s.dt <= limit * (1.0 + 1e-12) { "stable" } else { "UNSTABLE (time.allow_unstable)" };
            let _ = writeln!(o, "  stability      dt <= {cmax:.4} min(dx)/c = {limit:.6e} s: {verdict}");
        }
        None => {
            let _ = writeln!(o, "  stability      {} is unconditionally stable", s.method.name());
        }
    }
    let timing = crate::run::estimate(s)?;
    let used = timing.used_bytes;
    let history = (s.steps + 1) as f64 * (s.probes.len() + 1) as f64;
    let _ = writeln!(
        o,
        "  memory         {} solver + {} history in memory",
        if used > 0 { size(used as f64) } else { "(not measured for Newmark)".into() },
        size(8.0 * history + 24.0 * (s.steps + 1) as f64)
    );
    let _ = writeln!(o, "  output         about {} in all (every file the run writes):", size(output_files(s, nr, &timing).iter().map(|f| f.1).sum()));
    for (f, b) in output_files(s, nr, &timing) {
        let _ = writeln!(o, "                   {f}: about {}", size(b));
    }
    let total = timing.total(s.steps);
    let _ = writeln!(
        o,
        "  run time       about {} on this machine: setup {} + {} steps x {} ({} per particle and step, {} particles, {} steps timed) + {} VTU snapshots x {} + end outputs {} + {} small files x {} (each output is synced to disk)",
        duration(total),
        duration(timing.setup),
        s.steps,
        duration(timing.per_step),
        duration(timing.per_particle_step()),
        timing.particles,
        timing.steps_timed,
        timing.snapshots,
        duration(timing.per_snapshot),
        duration(timing.end),
        timing.small_files,
        duration(timing.per_file)
    );
    Ok(o)
}

/// The narrowest load, in lattice spacings, whose energy the ledger (`energy.csv`) balances:
/// measured on a strip load on a half-plane (docs/validation.md, "The energy ledger"), the
/// balance error is under 3 % from 8 spacings across the load (1.4 % with the load's edges on
/// particles, 2.8 % at 9 with its edges between particles, 0.9 % with the edges anywhere else)
/// and exceeds the 5 % flag below 4 to 7 (5 spacings with the edges between particles: 7.5 %;
/// 3: 20 %).
pub const LEDGER_SPACINGS: f64 = 8.0;

/// A warning per `[[boundary]]` traction or velocity on part of a face (`range`) narrower than
/// [`LEDGER_SPACINGS`] lattice spacings along one of the face's axes. A range from a face's end
/// that is a `symmetry` face counts twice (the load's mirror image is loaded too).
fn narrow_loads(s: &Setup) -> Vec<String> {
    use crate::case::faces::Kind;
    let (lengths, counts): (Vec<f64>, Vec<usize>) = match s.geometry {
        Geometry::Bar { .. } => return Vec::new(),
        Geometry::Specimen { width, height, nx, ny } => (vec![width, height], vec![nx, ny]),
        Geometry::Block { width, height, depth, nx, ny, nz } => (vec![width, height, depth], vec![nx, ny, nz]),
    };
    let Some(entries) = &s.boundary else { return Vec::new() };
    let symmetric = |axis: usize, high: bool| entries.iter().any(|e| e.kind == Kind::Symmetry && e.face.axis as usize == axis && e.face.high == high);
    let names = ["x", "y", "z"];
    let mut o = Vec::new();
    for e in entries {
        let (Some(range), true) = (e.range, matches!(e.kind, Kind::Traction | Kind::Velocity)) else { continue };
        let a = e.face.axis as usize;
        for (slot, j) in (0..lengths.len()).filter(|&j| j != a).enumerate() {
            let (Some(&len), Some(&n), Some(&[lo, hi])) = (lengths.get(j), counts.get(j), range.get(slot)) else { continue };
            let h = len / (n.max(2) - 1) as f64;
            let (lo, hi) = (lo.max(0.0), hi.min(len));
            let mut width = (hi - lo).max(0.0);
            let tol = 1e-6 * h;
            if lo <= tol && symmetric(j, false) || hi >= len - tol && symmetric(j, true) {
                width *= 2.0;
            }
            if width < LEDGER_SPACINGS * h * (1.0 - 1e-9) {
                o.push(format!(
                    "`{}` on face `{}` (entry {}) is {:.3} spacings wide along {} ({width:.4e} m, spacing {h:.4e} m): the energy ledger needs about {LEDGER_SPACINGS} to balance within a few percent, so energy.csv's balance and summary.json's energy_balance_error may exceed 5 % (docs/validation.md, \"The energy ledger\")",
                    e.kind.name(),
                    e.name,
                    e.entry + 1,
                    width / h,
                    names.get(j).copied().unwrap_or("?"),
                ));
            }
        }
    }
    o
}

/// Every file a complete run of `s` writes at its folder's top level, with its estimated bytes:
/// `history.csv` (from the samples), the probe plots, `summary.json`, the VTU series (its size per
/// particle measured on the shipped cases, a bar's from the snapshot written by
/// [`crate::run::estimate`]), and the kind's field outputs and `energy.csv` as the estimate wrote
/// them from the last state it timed.
fn output_files(s: &Setup, nr: usize, timing: &crate::run::Timing) -> Vec<(String, f64)> {
    let history = (s.steps + 1) as f64 * (s.probes.len() + 1) as f64;
    let mut files = vec![("history.csv".to_string(), SAMPLE_BYTES * history)];
    if !s.probes.is_empty() {
        let names: Vec<String> = s.probes.iter().map(|p| format!("{}.svg", p.name)).collect();
        files.push((format!("probe plots ({})", names.join(", ")), PLOT_BYTES * s.probes.len() as f64));
    }
    files.push(("summary.json".into(), 1500.0));
    if timing.snapshots > 0 {
        let mut vtu = match s.geometry {
            Geometry::Bar { .. } => {
                let kind = format!("{}, {}", if s.vtu_ascii { "ascii" } else { "binary" }, if s.vtu_f64 { "f64" } else { "f32" });
                (format!("{} VTU snapshots ({kind})", timing.snapshots), timing.snapshots as f64 * timing.snapshot_bytes as f64)
            }
            Geometry::Specimen { .. } => vtu_volume(s, nr, VTU_BINARY_BYTES, VTU_ASCII_BYTES),
            Geometry::Block { .. } => vtu_volume(s, nr, VTU3_BINARY_BYTES, VTU3_ASCII_BYTES),
        };
        vtu.0 = format!("vtu/: {}", vtu.0);
        files.push(vtu);
        files.push((format!("{}.pvd", s.name), 100.0 * timing.snapshots as f64));
    }
    if s.geometry.dim() > 1 {
        files.push((crate::outputs::picture::FILE.into(), 3200.0));
    }
    files.extend(timing.files.iter().map(|(n, b)| (n.clone(), *b as f64)));
    files
}

/// The VTU snapshots of a run of `nr` real particles in the case's encoding and precision, with
/// `binary` and `ascii` bytes per particle and snapshot (`[Float32, Float64]`): their line of the
/// output volume and its bytes.
fn vtu_volume(s: &Setup, nr: usize, binary: [f64; 2], ascii: [f64; 2]) -> (String, f64) {
    let snaps = crate::run::snapshot_count(s);
    let per = if s.vtu_ascii { ascii } else { binary }[usize::from(s.vtu_f64)];
    let kind = format!("{}, {}", if s.vtu_ascii { "ascii" } else { "binary" }, if s.vtu_f64 { "f64" } else { "f32" });
    (format!("{snaps} VTU snapshots ({kind})"), snaps as f64 * per * nr as f64)
}

/// Per material (one entry, `material`, for a body of one `[material]`): `name`, `zone` (where
/// it is, in words), `region` (the `[[region]]` it fills, or `null`), `interface_of` (the two
/// materials an interface entry mixes, by name, or `null`), `real` and `virtual` (its particles),
/// `volume` (its real particles' volumes summed \[m^D\]), `wave_speed` \[m/s\], `impedance`
/// (`rho c` \[Pa s/m\]) and `dt_limit` \[s\] (the stability limit of that material alone; `null`
/// for an unconditionally stable method). `counts`: the particles of a body of one material.
fn materials_json(s: &Setup, counts: [usize; 2]) -> serde_json::Value {
    use serde_json::json;
    let d = s.geometry.dim();
    let vols = material_volumes(s);
    let entry = |name: &str, m: &tsph::Material<f64>, zone: String, region: Option<String>, interface: Option<[String; 2]>, real: usize, virt: usize, vol: f64| {
        let c = m.wave_speed(d);
        json!({
            "name": name,
            "zone": zone,
            "region": region,
            "interface_of": interface,
            "real": real,
            "virtual": virt,
            "volume": vol,
            "wave_speed": c,
            "impedance": m.density * c,
            "dt_limit": s.method.courant_limit().map(|cmax| cmax * s.geometry.min_spacing() / c),
        })
    };
    if s.materials.is_empty() {
        return json!([entry("material", &s.material, "the whole body".into(), None, None, counts[0], counts[1], vols.first().copied().unwrap_or(0.0))]);
    }
    let name = |k: usize| s.materials.get(k).map_or(String::new(), |m| m.name.clone());
    let list: Vec<serde_json::Value> = s
        .materials
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let region = m.region.clone();
            let interface = m.mixture.map(|(a, b)| [name(a), name(b)]);
            entry(&m.name, &m.material, m.zone_text(&s.materials), region, interface, m.real, m.virt, vols.get(k).copied().unwrap_or(0.0))
        })
        .collect();
    serde_json::Value::Array(list)
}

/// The report of [`check`] as one JSON object (`tsph check --json`): the case's numbers
/// (`name`, `kind`, `method`, `precision`, `n_real`, `n_virtual`, `steps`, `dt`, `end_time`
/// \[s\], `wave_speed` \[m/s\] (the fastest material's), `courant` per axis, `dt_limit` \[s\]
/// (the fastest material's) or `null` for an unconditionally stable method, `stable`), the body
/// of a case with `[body]` (`body`: particle counts, `volume_particles` and
/// `volume_particles_virtual` against `volume_shape`, `exact`, `smallest_fraction` with
/// `smallest_particle` and `smallest_at`, `smallest_fraction_virtual`, `surface`,
/// `orphaned_cells`; `null` for the whole box), every material (`materials`, see
/// [`materials_json`]), every line of the printed report by its heading (`report`: a list where
/// a heading repeats or a line continues) and the printed text (`text`).
pub fn check_json(s: &Setup) -> Result<serde_json::Value, RunError> {
    use serde_json::{json, Map, Value};
    let text = check(s)?;
    let (nr, nv) = s.geometry.counts_for(&s.method);
    let c = wave_speed(s);
    let limit = dt_limit(s);
    let body = s.body_report();
    let mut report = Map::new();
    let mut courant = Map::new();
    let mut last: Option<String> = None;
    for line in text.lines().skip(1) {
        let (head, value) = (line.get(..17).unwrap_or(line).trim(), line.get(17..).unwrap_or("").trim());
        let key = if head.is_empty() { last.clone() } else { Some(head.replace(' ', "_").to_lowercase()) };
        let Some(key) = key else { continue };
        if key == "courant" {
            // `c dt / dx = 0.9900 (dx = ...)`
            if let Some((axis, rest)) = value.strip_prefix("c dt / ").and_then(|r| r.split_once(" = ")) {
                if let Some(x) = rest.split_whitespace().next().and_then(|x| x.parse::<f64>().ok()) {
                    courant.insert(axis.into(), json!(x));
                }
            }
        }
        let v = Value::String(value.into());
        match report.get_mut(&key) {
            Some(Value::Array(a)) => a.push(v),
            Some(old) => *old = Value::Array(vec![old.clone(), v]),
            None => {
                report.insert(key.clone(), v);
            }
        }
        last = Some(key);
    }
    Ok(json!({
        "name": s.name,
        "kind": s.geometry.kind(),
        "method": s.method.name(),
        "precision": s.precision,
        "n_real": nr,
        "n_virtual": nv,
        "steps": s.steps,
        "dt": s.dt,
        "end_time": s.steps as f64 * s.dt,
        "wave_speed": c,
        "courant": courant,
        "dt_limit": limit,
        "stable": limit.is_none_or(|l| s.dt <= l * (1.0 + 1e-12)),
        "body": body,
        "materials": materials_json(s, body.as_ref().map_or([nr, nv], |b| [b.real, b.virtual_particles])),
        "report": report,
        "text": text.trim_end(),
    }))
}
