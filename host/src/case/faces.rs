//! `[[boundary]]` and `[initial]`: face conditions and the initial state from the case file,
//! validated and resolved into the core's [`tsph::Boundary`] (docs/case-files.md).
//!
//! Every face of the kind carries the conditions of its entries; a face, or the part of a face,
//! that no entry reaches is free (zero traction). Where two entries reach the same particle (a
//! corner, or the shared end of two ranges) both apply, in the order of their types' precedence
//! (lowest first, a later one wins on a component both prescribe):
//! `absorbing` < `free` < `traction` < `symmetry` < `velocity` < `fixed`. Two `velocity` or two
//! `traction` entries that prescribe the same component there with different values are an error
//! naming both.

use crate::case::file::{BoundarySection, Loaded, TimeSection};
use crate::case::file::{clip, short, InputError};
use tsph::boundary::{stress_index, TABLE_POINTS};
use tsph::{Boundary, Component, Condition, Face, Lattice, Material, Real, TimeFunction};

/// The type of a `[[boundary]]` entry, in increasing precedence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// Characteristic, non-reflecting condition.
    Absorbing,
    /// Zero traction.
    Free,
    /// Prescribed traction.
    Traction,
    /// Zero normal velocity and shear traction.
    Symmetry,
    /// Prescribed velocity (and zero shear traction unless `shear` is given).
    Velocity,
    /// Zero velocity.
    Fixed,
}

impl Kind {
    /// Name as written in case files.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Absorbing => "absorbing",
            Kind::Free => "free",
            Kind::Traction => "traction",
            Kind::Symmetry => "symmetry",
            Kind::Velocity => "velocity",
            Kind::Fixed => "fixed",
        }
    }
}

/// One validated `[[boundary]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceSpec {
    /// Index of the entry in the file (0-based).
    pub entry: usize,
    /// The face as written (`x-`, ...).
    pub name: String,
    /// The face.
    pub face: Face,
    /// Type.
    pub kind: Kind,
    /// Normal value times the time function (velocity along the outward normal, or normal
    /// traction, tension positive).
    pub normal: TimeFunction<f64>,
    /// Tangential values times the time function, along the face's other axes in increasing
    /// order (one in 2D, two in 3D), if given; empty if not.
    pub shear: Vec<TimeFunction<f64>>,
    /// Part of the face along its other axes in increasing order [m] (the second `[-inf, inf]`
    /// in 2D), if not all of it.
    pub range: Option<[[f64; 2]; 2]>,
    /// For an entry with `surface = "REGION"` instead of a face ([`Face::SURFACE`]): the region
    /// and the primitives of the body's shape it contributes (its part of the surface).
    pub surface: Option<SurfacePart>,
}

/// The part of the body's surface a `[[boundary]] surface = "REGION"` entry acts on.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfacePart {
    /// The region's name.
    pub region: String,
    /// The leaves of the body's shape built from the region ([`tsph::Condition::part`]).
    pub part: u16,
}

/// The body's surface, against which `surface = "REGION"` entries are checked.
pub struct Surfaces<'a> {
    /// The `[body]` region's name.
    pub body: &'a str,
    /// Every region the body is built from, with its leaves
    /// ([`crate::case::regions::shape_with_parts`]).
    pub parts: &'a [(String, u16)],
    /// The number of real particles a condition on a part reaches: a traction (`true`: the
    /// particles whose nearest surface is the part's, or whose cell holds some of it) or a
    /// velocity (`false`: the former only).
    pub reached: &'a dyn Fn(u16, bool) -> usize,
}

const FACES: [(&str, Face); 6] = [
    ("x-", Face::low(0)),
    ("x+", Face::high(0)),
    ("y-", Face::low(1)),
    ("y+", Face::high(1)),
    ("z-", Face::low(2)),
    ("z+", Face::high(2)),
];

fn face_names(d: usize) -> String {
    FACES[..2 * d].iter().map(|f| format!("`{}`", f.0)).collect::<Vec<_>>().join(", ")
}

/// Validates one `time = { ... }` table: the unit shape (value 1) it describes.
pub fn time_function(l: &Loaded, k: usize, t: Option<&TimeSection>) -> Result<TimeFunction<f64>, InputError> {
    time_function_in(l, ("boundary", k, "time"), t)
}

/// [`time_function`] for the table at key `at.2` of entry `at.1` of `[[at.0]]` (errors name it).
pub fn time_function_in(l: &Loaded, at: (&str, usize, &str), t: Option<&TimeSection>) -> Result<TimeFunction<f64>, InputError> {
    let Some(t) = t else {
        return Ok(TimeFunction::Constant(1.0));
    };
    let err = |m: String| l.error_in(at.0, at.1, at.2, m);
    let used: &[&str] = match t.shape.as_str() {
        "constant" => &[],
        "pulse" => &["duration"],
        "ramp" => &["rise"],
        "table" => &["t", "value"],
        "ricker" => &["frequency", "delay"],
        "sine" => &["frequency", "cycles"],
        other => {
            return Err(err(format!(
                "has shape `{other}`; valid shapes: `constant`, `pulse`, `ramp`, `table`, `ricker`, `sine`"
            )))
        }
    };
    let given = [
        ("duration", t.duration.is_some()),
        ("rise", t.rise.is_some()),
        ("t", t.t.is_some()),
        ("value", t.value.is_some()),
        ("frequency", t.frequency.is_some()),
        ("delay", t.delay.is_some()),
        ("cycles", t.cycles.is_some()),
    ];
    for (key, present) in given {
        if present && !used.contains(&key) {
            return Err(err(format!(
                "key `{key}` is not used by shape `{}`; it takes {}",
                t.shape,
                if used.is_empty() { "no other key".to_string() } else { used.iter().map(|u| format!("`{u}`")).collect::<Vec<_>>().join(", ") }
            )));
        }
    }
    let need = |key: &str, v: Option<f64>| v.ok_or_else(|| err(format!("shape `{}` needs `{key}`", t.shape)));
    let positive = |key: &str, v: f64, unit: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(err(format!("`{key}` must be positive [{unit}] (got {v})")))
        }
    };
    Ok(match t.shape.as_str() {
        "constant" => TimeFunction::Constant(1.0),
        "pulse" => TimeFunction::Pulse {
            value: 1.0,
            duration: positive("duration", need("duration", t.duration)?, "s")?,
        },
        "ramp" => TimeFunction::Ramp {
            value: 1.0,
            rise: positive("rise", need("rise", t.rise)?, "s")?,
        },
        "table" => {
            let (Some(ts), Some(vs)) = (&t.t, &t.value) else {
                return Err(err("shape `table` needs `t = [...]` and `value = [...]`".into()));
            };
            if ts.len() != vs.len() || ts.is_empty() || ts.len() > TABLE_POINTS {
                return Err(err(format!(
                    "`t` and `value` must have the same length, 1 to {TABLE_POINTS} points (got {} and {})",
                    ts.len(),
                    vs.len()
                )));
            }
            if let Some(x) = ts.iter().chain(vs.iter()).find(|x| !x.is_finite()) {
                return Err(err(format!("table entries must be finite numbers (got {x})")));
            }
            if let Some(w) = ts.windows(2).find(|w| w[1] <= w[0]) {
                return Err(err(format!("`t` must be strictly increasing (got {} then {})", w[0], w[1])));
            }
            let mut tt = [0.0; TABLE_POINTS];
            let mut vv = [0.0; TABLE_POINTS];
            tt[..ts.len()].copy_from_slice(ts);
            vv[..vs.len()].copy_from_slice(vs);
            TimeFunction::Table { len: ts.len() as u8, t: tt, value: vv }
        }
        "ricker" => {
            let delay = need("delay", t.delay)?;
            if !(delay.is_finite() && delay >= 0.0) {
                return Err(err(format!("`delay` must be zero or positive [s] (got {})", short(delay))));
            }
            let end = l.case.time.end;
            if end.is_finite() && end > 0.0 && delay > end {
                return Err(err(format!(
                    "`delay` = {} s is after the run's end (time.end = {} s): the wavelet, centred at its delay, would not act during the run",
                    short(delay),
                    short(end)
                )));
            }
            TimeFunction::Ricker {
                amplitude: 1.0,
                frequency: sampled(l, &err, positive("frequency", need("frequency", t.frequency)?, "Hz")?)?,
                delay,
            }
        }
        _ => TimeFunction::Sine {
            amplitude: 1.0,
            frequency: sampled(l, &err, positive("frequency", need("frequency", t.frequency)?, "Hz")?)?,
            cycles: positive("cycles", t.cycles.unwrap_or(1.0), "periods")?,
        },
    })
}

/// Refuses a `frequency` [Hz] of more than one period per time step: `frequency * time.end`
/// periods in the run's `time.end / time.dt` steps, which cannot sample them.
fn sampled(l: &Loaded, err: &dyn Fn(String) -> InputError, f: f64) -> Result<f64, InputError> {
    let t = &l.case.time;
    if t.dt().is_finite() && t.dt() > 0.0 && t.end.is_finite() && t.end > 0.0 && f * t.dt() > 1.0 {
        return Err(err(format!(
            "`frequency` = {} Hz is more than one period per time step: {} periods over the run's {} s in {} steps of time.dt = {} s (at most 1 / time.dt = {:.4e} Hz)",
            short(f),
            short(f * t.end),
            short(t.end),
            short((t.end / t.dt()).ceil()),
            short(t.dt()),
            1.0 / t.dt()
        )));
    }
    Ok(f)
}

/// The largest magnitude a time function takes.
pub fn peak(f: &TimeFunction<f64>) -> f64 {
    use TimeFunction as F;
    match *f {
        F::Constant(v) => v.abs(),
        F::Pulse { value, .. } | F::Ramp { value, .. } => value.abs(),
        F::Table { len, value, .. } => value.iter().take(len as usize).fold(0.0_f64, |a, x| a.max(x.abs())),
        F::Ricker { amplitude, .. } | F::Sine { amplitude, .. } => amplitude.abs(),
    }
}

/// Validates the `[[boundary]]` entries of a case of dimension `d` on the box `[0, extent]`
/// with `counts` real particles per axis; `surfaces`, the body's surface (`None` for the
/// whole box).
pub fn entries(l: &Loaded, d: usize, extent: &[f64], counts: &[usize], surfaces: Option<&Surfaces>) -> Result<Vec<FaceSpec>, InputError> {
    let kind_name = l.case.case.kind.as_str();
    let mut out: Vec<FaceSpec> = Vec::new();
    for (k, b) in l.case.boundary.iter().enumerate() {
        out.push(entry(l, k, b, d, extent, counts, kind_name, surfaces)?);
    }
    // Entries on parts of the surface must not share a primitive.
    for (i, a) in out.iter().enumerate() {
        let Some(sa) = &a.surface else { continue };
        for b in out.iter().skip(i + 1) {
            let Some(sb) = &b.surface else { continue };
            if sa.part & sb.part != 0 {
                let what = if sa.region == sb.region {
                    format!("names the surface of region `{}` as entry {} does", sb.region, a.entry + 1)
                } else {
                    format!(
                        "`{}` shares part of the body's surface with entry {} (`surface = \"{}\"`): a primitive of the body belongs to both regions; name regions whose surfaces are disjoint",
                        sb.region,
                        a.entry + 1,
                        sa.region
                    )
                };
                return Err(l.error_in("boundary", b.entry, "surface", what));
            }
        }
    }
    // Entries on the same face must not overlap (they may touch at a range end).
    for (i, a) in out.iter().enumerate() {
        for b in out.iter().skip(i + 1) {
            if a.face != b.face || a.surface.is_some() || b.surface.is_some() {
                continue;
            }
            let all = [[f64::NEG_INFINITY, f64::INFINITY]; 2];
            let (ra, rb) = (a.range.unwrap_or(all), b.range.unwrap_or(all));
            if (0..2).all(|k| ra[k][0].max(rb[k][0]) < ra[k][1].min(rb[k][1])) {
                return Err(l.error_in(
                    "boundary",
                    b.entry,
                    "range",
                    format!(
                        "overlaps entry {} on face `{}` ({} and {}); entries on one face need disjoint `range`s",
                        a.entry + 1,
                        a.name,
                        describe_range(a.range),
                        describe_range(b.range)
                    ),
                ));
            }
        }
    }
    conflicts(l, &out, d, extent, counts)?;
    Ok(out)
}

fn describe_range(r: Option<[[f64; 2]; 2]>) -> String {
    match r {
        Some([[a, b], [c, e]]) if c.is_finite() => format!("[[{a}, {b}], [{c}, {e}]]"),
        Some([[a, b], _]) => format!("[{a}, {b}]"),
        None => "the whole face".into(),
    }
}

/// The part of the body's surface that `surface = "NAME"` (entry `k`) names, checked: the body
/// exists, the region exists and is one the body is built from, and a condition of `kind` on
/// it reaches a particle.
fn surface_part(l: &Loaded, k: usize, name: &str, d: usize, kind: Kind, surfaces: Option<&Surfaces>) -> Result<SurfacePart, InputError> {
    let err = |m: String| l.error_in("boundary", k, "surface", m);
    let Some(s) = surfaces else {
        return Err(err(if d == 1 {
            "is for the surface of a 2D or 3D body (`[body]`); a bar's ends are its faces `x-`, `x+`".into()
        } else {
            format!(
                "names region `{name}`, but the case has no `[body]`: the body is the lattice's box, whose faces `face = ...` names ({})",
                face_names(d)
            )
        }));
    };
    let regions: Vec<&str> = l.case.region.iter().map(|r| r.name.as_str()).collect();
    if !regions.contains(&name) {
        return Err(err(format!(
            "`{}` is not the name of a [[region]] ({}); a surface is named by the region whose boundary it is",
            clip(name),
            if regions.is_empty() { "the case defines none".to_string() } else { format!("regions: {}", regions.join(", ")) }
        )));
    }
    let Some(&(_, part)) = s.parts.iter().find(|(n, _)| n == name) else {
        let from: Vec<&str> = s.parts.iter().map(|(n, _)| n.as_str()).collect();
        return Err(err(format!(
            "region `{name}` is not part of the body: `[body] region = \"{}\"` is built from {}; a condition acts on the body's surface, the boundary of a region the body is built from",
            s.body,
            from.join(", ")
        )));
    };
    let load = matches!(kind, Kind::Traction | Kind::Free);
    if (s.reached)(part, load) == 0 {
        return Err(err(format!(
            "region `{name}`'s boundary holds no particle of the body's surface (it lies outside the lattice's box, on the box's faces, or inside the body's material, where another region's surface is nearer): name a region whose boundary is part of the body's surface, or a face of the box"
        )));
    }
    Ok(SurfacePart { region: name.to_string(), part })
}

#[allow(clippy::too_many_arguments)]
fn entry(
    l: &Loaded,
    k: usize,
    b: &BoundarySection,
    d: usize,
    extent: &[f64],
    counts: &[usize],
    kind_name: &str,
    surfaces: Option<&Surfaces>,
) -> Result<FaceSpec, InputError> {
    let err = |key: &str, m: String| l.error_in("boundary", k, key, m);
    let on_surface = match (&b.surface, b.face.is_empty()) {
        (Some(_), false) => return Err(err("surface", "names a part of the body's surface; an entry names a `face` or a `surface`, not both".into())),
        (None, true) => {
            return Err(err(
                "face",
                format!("is required: a face of the box ({}), or instead `surface = \"REGION\"`, the part of a body's surface that a region's boundary makes", face_names(d)),
            ))
        }
        (Some(n), true) => Some(n.as_str()),
        (None, false) => None,
    };
    let (name, face) = match on_surface {
        Some(n) => (n, Face::SURFACE),
        None => {
            let Some(&(name, face)) = FACES[..2 * d].iter().find(|f| f.0 == b.face) else {
                return Err(err("face", format!("is `{}`; a {kind_name} case has the faces {}", b.face, face_names(d))));
            };
            (name, face)
        }
    };
    let kind = match b.kind.as_str() {
        "free" => Kind::Free,
        "fixed" => Kind::Fixed,
        "symmetry" => Kind::Symmetry,
        "velocity" => Kind::Velocity,
        "traction" => Kind::Traction,
        "absorbing" => Kind::Absorbing,
        other => {
            return Err(err(
                "type",
                format!("is `{other}`; valid types: `free`, `fixed`, `symmetry`, `velocity`, `traction`, `absorbing`"),
            ))
        }
    };
    if on_surface.is_some() {
        if kind == Kind::Symmetry {
            return Err(err(
                "type",
                "`symmetry` is for the faces of the lattice's box (a body's plane of symmetry is one of them); a surface takes `free`, `fixed`, `velocity`, `traction` or `absorbing`".into(),
            ));
        }
        if b.range.is_some() {
            return Err(err("range", "is for the faces of the box; a surface entry acts on its whole region's part of the body's surface (name a smaller region)".into()));
        }
        if b.shear.is_some() && d == 3 {
            return Err(err("shear", "is not available on a 3D surface (its tangent has no preferred direction); give `normal` only".into()));
        }
    }
    let valued = matches!(kind, Kind::Velocity | Kind::Traction);
    if !valued {
        for (key, present) in [("normal", b.normal.is_some()), ("shear", b.shear.is_some()), ("time", b.time.is_some())] {
            if present {
                return Err(err(key, format!("is not used by type `{}` (only `velocity` and `traction` take values); remove it", kind.name())));
            }
        }
    }
    let unit = if kind == Kind::Velocity { "m/s" } else { "Pa" };
    let shape = time_function(l, k, b.time.as_ref())?;
    let (normal, shear) = if valued {
        let n = b.normal.ok_or_else(|| {
            err("normal", format!("is required for type `{}` ({unit}; 0 for none)", kind.name()))
        })?;
        if !n.is_finite() {
            return Err(err("normal", format!("must be a finite number [{unit}] (got {n})")));
        }
        let s = match &b.shear {
            Some(_) if d == 1 => return Err(err("shear", format!("is not used by a {kind_name} case (no tangential direction); remove it"))),
            Some(sh) if on_surface.is_some() => {
                let v = sh.list();
                if v.len() != 1 || !matches!(sh, crate::case::file::Numbers::One(_)) {
                    return Err(err("shear", format!("must be one number [{unit}] on a surface: along its tangent s = (-n_y, n_x), the outward normal turned counter-clockwise (got {} numbers)", v.len())));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(err("shear", format!("must be a finite number [{unit}] (got {x})")));
                }
                v.iter().map(|&x| shape.scaled(x)).collect()
            }
            Some(sh) => {
                let v = sh.list();
                let axes: Vec<&str> = (0..d).filter(|&x| x != face.axis as usize).map(|x| ["x", "y", "z"][x]).collect();
                let form = if d == 2 { format!("one number (along {})", axes[0]) } else { format!("`[t1, t2]` (along {} and {})", axes[0], axes[1]) };
                if v.len() != d - 1 || (d == 2 && !matches!(sh, crate::case::file::Numbers::One(_))) {
                    return Err(err("shear", format!("must be {form} [{unit}] on face `{name}` of a {kind_name} case (got {} numbers)", v.len())));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(err("shear", format!("must be finite numbers [{unit}] (got {x})")));
                }
                v.iter().map(|&x| shape.scaled(x)).collect()
            }
            None => Vec::new(),
        };
        (shape.scaled(n), s)
    } else {
        (TimeFunction::Constant(0.0), Vec::new())
    };
    let range = match &b.range {
        None => None,
        Some(_) if d == 1 => return Err(err("range", format!("is not used by a {kind_name} case (a face is one particle); remove it"))),
        Some(r) => {
            let others: Vec<usize> = (0..d).filter(|&x| x != face.axis as usize).collect();
            let names: Vec<&str> = others.iter().map(|&x| ["x", "y", "z"][x]).collect();
            let intervals: Vec<Vec<f64>> = match (d, r) {
                (2, crate::case::file::Ranges::One(v)) => vec![v.clone()],
                (3, crate::case::file::Ranges::Many(v)) if v.len() == 2 => v.clone(),
                (2, _) => return Err(err("range", format!("must be `[lo, hi]` along {} [m]", names[0]))),
                _ => {
                    return Err(err(
                        "range",
                        format!("must be `[[lo, hi], [lo, hi]]` along {} and {} [m] on face `{name}` of a {kind_name} case", names[0], names[1]),
                    ))
                }
            };
            let mut out = [[f64::NEG_INFINITY, f64::INFINITY]; 2];
            for (slot, (iv, &other)) in intervals.iter().zip(others.iter()).enumerate() {
                let len = extent[other];
                let axis = names[slot];
                let [lo, hi] = iv[..] else {
                    return Err(err("range", format!("must be `[lo, hi]` along {axis} [m] (got {} numbers)", iv.len())));
                };
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(err("range", format!("must be `[lo, hi]` with lo < hi [m] along {axis} (got [{lo}, {hi}])")));
                }
                let tol = 1e-9 * len;
                if lo < -tol || hi > len + tol {
                    return Err(err("range", format!("[{lo}, {hi}] is outside face `{name}`, which spans {axis} = 0 to {len} m")));
                }
                let h = len / (counts[other] - 1) as f64;
                let first = (lo / h - 1e-6).ceil();
                let last = (hi / h + 1e-6).floor();
                if first > last {
                    return Err(err("range", format!("[{lo}, {hi}] contains no particle of face `{name}` (spacing {h} m along {axis})")));
                }
                out[slot] = [lo, hi];
            }
            Some(out)
        }
    };
    let surface = match on_surface {
        Some(n) => Some(surface_part(l, k, n, d, kind, surfaces)?),
        None => None,
    };
    Ok(FaceSpec {
        entry: k,
        name: name.into(),
        face,
        kind,
        normal,
        shear,
        range,
        surface,
    })
}

/// The core conditions of an entry on part of the body's surface, in dimension `d`
/// (`material`: the part's, for `absorbing`): in the surface's local frame, with the outward
/// normal `n` and, in 2D, the tangent `s = (-n_y, n_x)`.
fn surface_conditions_of<T: Real>(f: &FaceSpec, d: usize, material: &Material<T>) -> Vec<Condition<T>> {
    let Some(sp) = &f.surface else { return Vec::new() };
    let c = |component: Component, value: TimeFunction<T>| Condition::on_surface(sp.part, component, value);
    let zero = TimeFunction::Constant(T::ZERO);
    match f.kind {
        Kind::Free => vec![c(Component::Surface, zero)],
        Kind::Traction => {
            let mut v = vec![c(Component::Surface, convert(&f.normal))];
            if let Some(sh) = f.shear.first() {
                v.push(c(Component::SurfaceShear, convert(sh)));
            }
            v
        }
        Kind::Fixed => (0..d).map(|a| c(Component::Velocity(a as u8), zero)).collect(),
        Kind::Velocity => {
            let mut v = vec![c(Component::SurfaceVelocity(0), convert(&f.normal))];
            match f.shear.first() {
                Some(sh) => v.push(c(Component::SurfaceVelocity(1), convert(sh))),
                None => v.push(c(Component::SurfaceSlip, zero)),
            }
            v
        }
        Kind::Absorbing => {
            let zp = material.density * material.wave_speed(d);
            let zs = (material.density * material.shear_modulus()).r_sqrt();
            vec![c(Component::SurfaceAbsorbing(0), TimeFunction::Constant(zp)), c(Component::SurfaceAbsorbing(1), TimeFunction::Constant(zs))]
        }
        Kind::Symmetry => Vec::new(),
    }
}

/// The conditions on the body's surface ([`Face::SURFACE`]) of `entries` in dimension `d`,
/// to follow the faces' ([`boundary`]) once the lattice has its body: the rest of the surface
/// free (a fill: the particles no entry on a part reaches), then the entries on parts in
/// increasing precedence. `material(entry)` is the material of an entry's particles (an
/// absorbing part's impedance).
pub fn surface_conditions<T: Real>(entries: &[FaceSpec], d: usize, material: &dyn Fn(&FaceSpec) -> Material<T>) -> Vec<Condition<T>> {
    let mut free = Condition::new(Face::SURFACE, Component::Surface, TimeFunction::Constant(T::ZERO));
    free.fill = true;
    let mut out = vec![free];
    let mut sorted: Vec<&FaceSpec> = entries.iter().filter(|e| e.surface.is_some()).collect();
    sorted.sort_by_key(|e| (e.kind, e.entry));
    for e in sorted {
        out.extend(surface_conditions_of(e, d, &material(e)));
    }
    out
}

/// The core conditions of one entry in dimension `d` (`density`, `material` for `absorbing`).
fn conditions_of<T: Real>(f: &FaceSpec, d: usize, material: &Material<T>) -> Vec<Condition<T>> {
    let a = f.face.axis as usize;
    let n = if f.face.high { 1.0 } else { -1.0 };
    let zero = TimeFunction::Constant(T::ZERO);
    let mut out = Vec::new();
    let mut push = |component: Component, value: TimeFunction<T>| {
        let mut c = Condition::new(f.face, component, value);
        if let Some(r) = f.range {
            for (slot, rk) in c.range.iter_mut().zip(r.iter()) {
                *slot = [T::of(rk[0]), T::of(rk[1])];
            }
        }
        out.push(c);
    };
    let others: Vec<usize> = (0..d).filter(|&b| b != a).collect();
    let s = |p: usize, q: usize| Component::Stress(stress_index(p, q) as u8);
    match f.kind {
        Kind::Free => {
            push(s(a, a), zero);
            for &b in &others {
                push(s(a, b), zero);
            }
        }
        Kind::Fixed => {
            for b in 0..d {
                push(Component::Velocity(b as u8), zero);
            }
        }
        Kind::Symmetry => {
            push(Component::Velocity(a as u8), zero);
            for &b in &others {
                push(s(a, b), zero);
            }
        }
        Kind::Velocity => {
            push(Component::Velocity(a as u8), convert(&f.normal.scaled(n)));
            for (k, &b) in others.iter().enumerate() {
                match f.shear.get(k) {
                    Some(sh) => push(Component::Velocity(b as u8), convert(sh)),
                    None => push(s(a, b), zero),
                }
            }
        }
        Kind::Traction => {
            push(s(a, a), convert(&f.normal));
            for (k, &b) in others.iter().enumerate() {
                // Traction t_b = n sigma_ab: the shear value is the traction along +b.
                let sh = f.shear.get(k).map(|x| x.scaled(n)).unwrap_or(TimeFunction::Constant(0.0));
                push(s(a, b), convert(&sh));
            }
        }
        Kind::Absorbing => {
            let mut b = Boundary::<T>::new();
            if b.absorbing(f.face, d, material).is_ok() {
                for c in b.conditions() {
                    push(c.component, c.value);
                }
            }
        }
    }
    out
}

/// A time function in another scalar type.
pub fn convert<T: Real>(f: &TimeFunction<f64>) -> TimeFunction<T> {
    match *f {
        TimeFunction::Constant(v) => TimeFunction::Constant(T::of(v)),
        TimeFunction::Pulse { value, duration } => TimeFunction::Pulse { value: T::of(value), duration: T::of(duration) },
        TimeFunction::Ramp { value, rise } => TimeFunction::Ramp { value: T::of(value), rise: T::of(rise) },
        TimeFunction::Table { len, t, value } => TimeFunction::Table { len, t: t.map(T::of), value: value.map(T::of) },
        TimeFunction::Ricker { amplitude, frequency, delay } => TimeFunction::Ricker {
            amplitude: T::of(amplitude),
            frequency: T::of(frequency),
            delay: T::of(delay),
        },
        TimeFunction::Sine { amplitude, frequency, cycles } => TimeFunction::Sine {
            amplitude: T::of(amplitude),
            frequency: T::of(frequency),
            cycles: T::of(cycles),
        },
    }
}

/// The core boundary of `entries` in dimension `d`: the implicit free conditions (fill) of every
/// face not wholly covered by one entry, then the entries in increasing precedence.
/// `material(face)` is the material of the face's particles (an absorbing face's impedance).
pub fn boundary<T: Real>(entries: &[FaceSpec], d: usize, material: &dyn Fn(Face) -> Material<T>) -> Result<Boundary<T>, tsph::Error> {
    let mut b = Boundary::new();
    for &(name, face) in &FACES[..2 * d] {
        if entries.iter().any(|e| e.face == face && e.range.is_none()) {
            continue;
        }
        let free = FaceSpec {
            entry: usize::MAX,
            name: name.into(),
            face,
            kind: Kind::Free,
            normal: TimeFunction::Constant(0.0),
            shear: Vec::new(),
            range: None,
            surface: None,
        };
        for mut c in conditions_of(&free, d, &material(face)) {
            c.fill = true;
            b.push(c)?;
        }
    }
    let mut sorted: Vec<&FaceSpec> = entries.iter().filter(|e| e.surface.is_none()).collect();
    sorted.sort_by_key(|e| (e.kind, e.entry));
    for e in sorted {
        for c in conditions_of(e, d, &material(e.face)) {
            b.push(c)?;
        }
    }
    Ok(b)
}

/// Two `velocity` or two `traction` entries that prescribe one component of one particle with
/// different values are an error naming both.
fn conflicts(l: &Loaded, entries: &[FaceSpec], d: usize, extent: &[f64], counts: &[usize]) -> Result<(), InputError> {
    match d {
        2 => match Lattice::<f64, 2>::new([counts[0], counts[1]], [extent[0], extent[1]]) {
            Ok(lat) => conflicts_on(l, entries, &lat),
            Err(_) => Ok(()),
        },
        3 => match Lattice::<f64, 3>::new([counts[0], counts[1], counts[2]], [extent[0], extent[1], extent[2]]) {
            Ok(lat) => conflicts_on(l, entries, &lat),
            Err(_) => Ok(()),
        },
        _ => Ok(()),
    }
}

fn conflicts_on<const D: usize>(l: &Loaded, entries: &[FaceSpec], lat: &Lattice<f64, D>) -> Result<(), InputError> {
    let m = Material { density: 1.0, young: 1.0, poisson: 0.0, model: tsph::Model::Elastic };
    let conds: Vec<Vec<Condition<f64>>> = entries.iter().map(|e| if e.surface.is_some() { Vec::new() } else { conditions_of(e, D, &m) }).collect();
    for (i, a) in entries.iter().enumerate() {
        for (j, b) in entries.iter().enumerate().skip(i + 1) {
            if a.kind != b.kind || !matches!(a.kind, Kind::Velocity | Kind::Traction) || a.face == b.face && a.range.is_none() {
                continue;
            }
            // Parts of the surface share no primitive (checked above); their loads add up
            // where they meet.
            if a.surface.is_some() || b.surface.is_some() {
                continue;
            }
            for ca in &conds[i] {
                for cb in &conds[j] {
                    // The same time function, or two that are zero at all times whatever their
                    // form (a constant 0 and a pulse of 0), prescribe the same values.
                    if ca.component != cb.component || ca.value == cb.value || ca.value.is_zero() && cb.value.is_zero() {
                        continue;
                    }
                    // Only the particles of `a`'s face can be reached by both.
                    let hit = (0..lat.face_len(ca.face)).filter_map(|k| lat.face_particle(ca.face, k)).find(|&p| ca.reaches(lat, p) && cb.reaches(lat, p));
                    if let Some(p) = hit {
                        let x = lat.position(tsph::Set::Real, p);
                        let at: Vec<String> = x.iter().map(|v| v.to_string()).collect();
                        let what = match ca.component {
                            Component::Velocity(k) => ["vx", "vy", "vz"][k as usize % 3],
                            Component::Stress(k) => ["sxx", "syy", "szz", "sxy", "syz", "szx"][k as usize % 6],
                            _ => "the characteristic",
                        };
                        return Err(l.error_in(
                            "boundary",
                            b.entry,
                            "face",
                            format!(
                                "`{}` on face `{}` and entry {} (`{}` on face `{}`) both prescribe {what} at ({}) m with different values; \
                                 change one, or restrict one with `range`",
                                b.kind.name(),
                                b.name,
                                a.entry + 1,
                                a.kind.name(),
                                a.name,
                                at.join(", ")
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Validates a reaction probe's `face` (with `field = "force"` or `"traction"`, no position):
/// the face and whether the probe is the mean traction.
pub fn reaction_probe(l: &Loaded, p: &crate::case::file::ProbeSection, face: &str, d: usize) -> Result<(Face, bool), InputError> {
    let Some(&(_, f)) = FACES[..2 * d].iter().find(|f| f.0 == face) else {
        return Err(l.error_at("probe", "face", format!("is `{face}` (probe `{}`); this kind has the faces {}", p.name, face_names(d))));
    };
    if p.x.is_some() || p.y.is_some() || p.z.is_some() {
        return Err(l.error_at("probe", "face", format!("probe `{}` is a reaction on a face: give `face` or a position (`x`, `y`), not both", p.name)));
    }
    match p.field.as_deref() {
        Some("force") => Ok((f, false)),
        Some("traction") => Ok((f, true)),
        other => Err(l.error_at(
            "probe",
            "field",
            format!(
                "is {} for the reaction probe `{}` on face `{face}`; valid: `force` (total normal force on the face) or `traction` (its mean per unit area)",
                other.map_or("missing".to_string(), |o| format!("`{o}`")),
                p.name
            ),
        )),
    }
}

/// The normal reaction on `face` now: `sum_i A_i sigma_aa` over its particles (tension
/// positive, `A_i` the particle's share of the face), or that over the face's area if `mean`.
pub fn reaction_of<T: Real, const D: usize, const N: usize, const E: usize>(solver: &tsph::Solver<T, D, N, E>, face: Face, mean: bool) -> f64 {
    let lat = &solver.problem().lattice;
    let a = face.axis as usize;
    let Some(&h) = lat.spacing().get(a) else { return 0.0 };
    let real = solver.real();
    let (mut force, mut area) = (0.0, 0.0);
    for k in 0..lat.face_len(face) {
        let Some(i) = lat.face_particle(face, k) else { continue };
        let Some(f) = real.get(i) else { continue };
        let w = lat.volume(tsph::Set::Real, i).f64() / (0.5 * h.f64());
        force += w * f.s[stress_index(a, a)].f64();
        area += w;
    }
    if mean && area > 0.0 {
        force / area
    } else {
        force
    }
}
