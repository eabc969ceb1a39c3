//! `[initial]` and `[[initial]]`: the state the body starts in, uniform or per region.
//!
//! ```toml
//! [[initial]]                 # no region: the rest of the body (default: at rest, unstressed)
//! stress = { yy = -1.0e5 }
//!
//! [[initial]]
//! region = "layer"            # a [[region]] (2D, 3D); a bar: x = [a, b]
//! velocity = [0.0, -5.0]      # m/s
//! ```
//!
//! A real particle takes each region's state in proportion to the share of its body material
//! (its Voronoi cell clipped by the body) that the region holds, and the rest from the entry
//! without a region: a particle whose cell an interface halves starts with the mean of the two
//! states, so the momentum of the body is that of the states given, wherever the interfaces fall.
//! Regions of two entries may touch but not overlap (refused, naming both entries and a
//! particle). A single `[initial]` table keeps its meaning: the uniform state of every particle.

use crate::case::file::{clip, InitialSection, InputError, Loaded};
use tsph::lattice::{clipped_volume, voronoi_cell};
use tsph::shape::Shape;
use tsph::{Boundary, Fields, Lattice, Real, Set};

/// Where an `[[initial]]` entry's state is.
#[derive(Debug, Clone, PartialEq)]
pub enum Place {
    /// A bar's interval `x = [a, b]` \[m\].
    Interval([f64; 2]),
    /// A region of a 2D case (intersected with the body's region, if any).
    Two(Box<Shape<2>>),
    /// A region of a 3D case (intersected with the body's region, if any).
    Three(Box<Shape<3>>),
}

/// The state of one region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionState {
    /// Index of the `[[initial]]` entry (0-based).
    pub entry: usize,
    /// Where.
    pub place: Place,
    /// m/s
    pub velocity: [f64; 3],
    /// Pa, layout `xx, yy, zz, xy, yz, zx`, tension positive.
    pub stress: [f64; 6],
}

/// A validated initial state: uniform, and the states of regions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Initial {
    /// The uniform state's velocity (of `[initial]`, or of the `[[initial]]` entry without a
    /// region) \[m/s\].
    pub velocity: [f64; 3],
    /// The uniform state's stress \[Pa\], layout `xx, yy, zz, xy, yz, zx`, tension positive.
    pub stress: [f64; 6],
    /// The regions' states (`[[initial]]` entries with `region` or `x`).
    pub regions: Vec<RegionState>,
}

/// An error at `key` of `[initial]` (`index` `None`) or of the `index`-th `[[initial]]` entry.
fn at(l: &Loaded, index: Option<usize>, key: &str, m: String) -> InputError {
    match index {
        Some(k) => l.error_in("initial", k, key, m),
        None => l.error_at("initial", key, m),
    }
}

/// The velocity and stress of one table, checked for dimension `d`.
#[allow(clippy::type_complexity)]
fn state(l: &Loaded, index: Option<usize>, s: &InitialSection, d: usize) -> Result<([f64; 3], [f64; 6]), InputError> {
    let (mut v3, mut s6) = ([0.0; 3], [0.0; 6]);
    if let Some(v) = &s.velocity {
        if v.len() != d {
            return Err(at(l, index, "velocity", format!("must have {d} component(s) [m/s] for this kind (got {})", v.len())));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(at(l, index, "velocity", format!("must be finite numbers [m/s] (got {x})")));
        }
        v3[..d].copy_from_slice(v);
    }
    if let Some(st) = &s.stress {
        let comps = [("xx", st.xx, 0), ("yy", st.yy, 1), ("zz", st.zz, 2), ("xy", st.xy, 3), ("yz", st.yz, 4), ("zx", st.zx, 5)];
        for (name, v, idx) in comps {
            let Some(v) = v else { continue };
            if d == 1 && idx != 0 {
                return Err(at(l, index, "stress", format!("component `{name}` is not used by a bar1d case (only `xx`)")));
            }
            if d == 2 && idx > 3 {
                return Err(at(l, index, "stress", format!("component `{name}` is not used by a 2D case (`xx`, `yy`, `zz`, `xy`)")));
            }
            if !v.is_finite() {
                return Err(at(l, index, "stress", format!("component `{name}` must be a finite number [Pa] (got {v})")));
            }
            s6[idx] = v;
        }
    }
    Ok((v3, s6))
}

/// The shape of region `name` for entry `k`, intersected with the body's region `body`.
fn region_shape<const D: usize>(l: &Loaded, k: usize, name: &str, body: Option<&str>) -> Result<Shape<D>, InputError> {
    use crate::case::regions::{shape, RegionSection};
    let regions = &l.case.region;
    if !regions.iter().any(|r| r.name == name) {
        let names: Vec<&str> = regions.iter().map(|r| r.name.as_str()).collect();
        return Err(l.error_in(
            "initial",
            k,
            "region",
            format!(
                "`{}` is not the name of a [[region]] ({})",
                clip(name),
                if names.is_empty() { "the case defines none".to_string() } else { format!("regions: {}", names.join(", ")) }
            ),
        ));
    }
    let located = |e: crate::case::regions::RegionError| match e.index {
        Some(i) if i < regions.len() => l.error_in("region", i, e.key, e.message),
        _ => l.error_in("initial", k, "region", e.message),
    };
    let Some(body) = body else {
        return shape::<D>(regions, name).map_err(located);
    };
    // The region within the body: an intersection of the two, built as one more region.
    let mut all = regions.clone();
    let tag = format!("\u{0}initial {k}");
    all.push(RegionSection { name: tag.clone(), kind: "intersection".into(), of: Some(vec![body.to_string(), name.to_string()]), ..Default::default() });
    shape::<D>(&all, &tag).map_err(located)
}

/// Validates `[initial]` or the `[[initial]]` entries of a case of `geometry` whose body is the
/// region `body` (`None`: the lattice's box).
pub fn initial(l: &Loaded, geometry: &Grid, body: Option<&str>) -> Result<Option<Initial>, InputError> {
    let Some(list) = &l.case.initial else {
        return Ok(None);
    };
    let d = geometry.counts.len();
    let mut out = Initial::default();
    if !list.array {
        let s = &list.entries[0];
        for (key, given) in [("region", s.region.is_some()), ("x", s.x.is_some())] {
            if given {
                return Err(at(l, None, key, "is for [[initial]] entries (one table per region); a single [initial] table is the uniform state of the whole body".into()));
            }
        }
        (out.velocity, out.stress) = state(l, None, s, d)?;
        return Ok(Some(out));
    }
    let mut base: Option<usize> = None;
    for (k, s) in list.entries.iter().enumerate() {
        let (velocity, stress) = state(l, Some(k), s, d)?;
        let place = match (&s.region, &s.x) {
            (None, None) => {
                if let Some(b) = base {
                    return Err(l.error_in(
                        "initial",
                        k,
                        "region",
                        format!("is missing, as in entry {}: only one [[initial]] entry gives the state of the rest of the body; give this one a `region`{}", b + 1, if d == 1 { " (a bar: `x`)" } else { "" }),
                    ));
                }
                base = Some(k);
                (out.velocity, out.stress) = (velocity, stress);
                continue;
            }
            (Some(_), Some(_)) => return Err(l.error_in("initial", k, "x", "and `region` both say where; give one (`x` in a bar, `region` in 2D and 3D)".into())),
            (Some(_), None) if d == 1 => return Err(l.error_in("initial", k, "region", "is for 2D and 3D cases; a bar's entry gives `x = [a, b]`".into())),
            (None, Some(_)) if d != 1 => return Err(l.error_in("initial", k, "x", "is for a bar (bar1d); a 2D or 3D entry gives `region = \"NAME\"`".into())),
            (None, Some(x)) => {
                let &[a, b] = x.as_slice() else {
                    return Err(l.error_in("initial", k, "x", format!("must be `[a, b]` [m] (got {} numbers)", x.len())));
                };
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(l.error_in("initial", k, "x", format!("must be `[a, b]` with a < b [m] (got [{a}, {b}])")));
                }
                Place::Interval([a, b])
            }
            (Some(r), None) => match d {
                2 => Place::Two(Box::new(region_shape::<2>(l, k, r, body)?)),
                _ => Place::Three(Box::new(region_shape::<3>(l, k, r, body)?)),
            },
        };
        out.regions.push(RegionState { entry: k, place, velocity, stress });
    }
    overlaps(l, &out, geometry, body)?;
    Ok(Some(out))
}

/// Refuses regions that overlap (a particle's material more than filled by them) or hold no
/// particle of the body.
fn overlaps(l: &Loaded, init: &Initial, geometry: &Grid, body: Option<&str>) -> Result<(), InputError> {
    fn check<const D: usize>(l: &Loaded, init: &Initial, lat: Lattice<f64, D>) -> Result<(), InputError> {
        let mut held = vec![false; init.regions.len()];
        for i in 0..lat.len(Set::Real) {
            if !lat.present(Set::Real, i) {
                continue;
            }
            let w = init.weights(&lat, i);
            for (h, &x) in held.iter_mut().zip(w.iter()) {
                *h |= x > 0.0;
            }
            if w.iter().sum::<f64>() > 1.0 + 1e-9 {
                let mut on = init.regions.iter().zip(w.iter()).filter(|(_, &x)| x > 0.0).map(|(r, _)| r.entry);
                let (Some(a), Some(b)) = (on.next(), on.next()) else { continue };
                let x = lat.position(Set::Real, i);
                let at: Vec<String> = x.iter().map(|v| format!("{v}")).collect();
                return Err(l.error_in(
                    "initial",
                    b,
                    if D == 1 { "x" } else { "region" },
                    format!("overlaps entry {}'s at the particle at ({}) m: the regions of two [[initial]] entries may touch, not overlap", a + 1, at.join(", ")),
                ));
            }
        }
        if let Some((r, _)) = init.regions.iter().zip(held.iter()).find(|(_, h)| !**h) {
            return Err(l.error_in("initial", r.entry, if D == 1 { "x" } else { "region" }, "holds no particle of the body".into()));
        }
        Ok(())
    }
    let body_shape = |d: usize| -> Option<Box<dyn std::any::Any>> {
        let b = body?;
        match d {
            2 => crate::case::regions::shape::<2>(&l.case.region, b).ok().map(|s| Box::new(s) as Box<dyn std::any::Any>),
            _ => crate::case::regions::shape::<3>(&l.case.region, b).ok().map(|s| Box::new(s) as Box<dyn std::any::Any>),
        }
    };
    let (c, w) = (geometry.counts, geometry.lengths);
    match (c, w) {
        (&[particles], &[length]) => match Lattice::<f64, 1>::new([particles], [length]) {
            Ok(lat) => check(l, init, lat),
            Err(_) => Ok(()),
        },
        (&[nx, ny], &[width, height]) => {
            let Ok(mut lat) = Lattice::<f64, 2>::new([nx, ny], [width, height]) else { return Ok(()) };
            if let Some(s) = body_shape(2).and_then(|b| b.downcast_ref::<Shape<2>>().copied()) {
                let Ok(b) = lat.with_body(s) else { return Ok(()) };
                lat = b;
            }
            check(l, init, lat)
        }
        (&[nx, ny, nz], &[width, height, depth]) => {
            let Ok(mut lat) = Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]) else { return Ok(()) };
            if let Some(s) = body_shape(3).and_then(|b| b.downcast_ref::<Shape<3>>().copied()) {
                let Ok(b) = lat.with_body(s) else { return Ok(()) };
                lat = b;
            }
            check(l, init, lat)
        }
        _ => Ok(()),
    }
}

/// The lattice's box of a case (from its `[geometry]`): the real particles per axis and the
/// lengths \[m\], one entry per axis (1 to 3).
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    /// Real particles per axis.
    pub counts: &'a [usize],
    /// The box's length per axis \[m\].
    pub lengths: &'a [f64],
}

impl Initial {
    /// The share of real particle `i`'s material (its Voronoi cell, clipped by the body) that
    /// each region holds, in the order of [`Initial::regions`].
    pub fn weights<T: Real, const D: usize>(&self, lat: &Lattice<T, D>, i: usize) -> Vec<f64> {
        let (lo, hi) = voronoi_cell(lat, Set::Real, i);
        let cell = match lat.body() {
            Some(b) => clipped_volume(b, lat, Set::Real, i).map_or(0.0, |(m, _)| m.value),
            None => (0..D).map(|k| (hi[k] - lo[k]).max(0.0)).product(),
        };
        self.regions
            .iter()
            .map(|r| {
                if cell.is_nan() || cell <= 0.0 {
                    return 0.0;
                }
                let held = match &r.place {
                    Place::Interval([a, b]) => {
                        let (Some(&l0), Some(&h0)) = (lo.first(), hi.first()) else { return 0.0 };
                        (h0.min(*b) - l0.max(*a)).max(0.0)
                    }
                    Place::Two(s) => measure::<2, D>(s, &lo, &hi),
                    Place::Three(s) => measure::<3, D>(s, &lo, &hi),
                };
                (held / cell).clamp(0.0, 1.0)
            })
            .collect()
    }

    /// The largest initial speed of any particle \[m/s\].
    pub fn peak_speed(&self) -> f64 {
        let speed = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        self.regions.iter().map(|r| speed(&r.velocity)).fold(speed(&self.velocity), f64::max)
    }

    /// The largest magnitude of an initial stress component \[Pa\].
    pub fn peak_stress(&self) -> f64 {
        let big = |s: &[f64; 6]| s.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        self.regions.iter().map(|r| big(&r.stress)).fold(big(&self.stress), f64::max)
    }

    /// The initial unknowns of every real particle of `lat`, with the boundary data at `t = 0`.
    /// Without regions every particle takes the uniform state; with them a particle takes each
    /// region's state with its weight ([`Initial::weights`]), the uniform state for the rest, and
    /// a particle outside the body none.
    pub fn fields<T: Real, const D: usize>(&self, lat: &Lattice<T, D>, boundary: &Boundary<T>) -> Vec<Fields<T>> {
        let ns = tsph::state::stress_count(D);
        let of = |v: &[f64; 3], s: &[f64; 6], w: f64| {
            let mut f = Fields::ZERO;
            for (fs, sk) in f.s.iter_mut().zip(s).take(ns) {
                *fs = T::of(w * sk);
            }
            for (fv, vk) in f.v.iter_mut().zip(v).take(D.min(3)) {
                *fv = T::of(w * vk);
            }
            f
        };
        let mut all = if self.regions.is_empty() {
            vec![of(&self.velocity, &self.stress, 1.0); lat.len(Set::Real)]
        } else {
            (0..lat.len(Set::Real))
                .map(|i| {
                    if !lat.present(Set::Real, i) {
                        return Fields::ZERO;
                    }
                    let w = self.weights(lat, i);
                    let rest = (1.0 - w.iter().sum::<f64>()).max(0.0);
                    let (mut v, mut s) = ([0.0; 3], [0.0; 6]);
                    for (r, &x) in self.regions.iter().zip(w.iter()) {
                        for (vk, rv) in v.iter_mut().zip(&r.velocity) {
                            *vk += x * rv;
                        }
                        for (sk, rs) in s.iter_mut().zip(&r.stress) {
                            *sk += x * rs;
                        }
                    }
                    for (vk, sv) in v.iter_mut().zip(&self.velocity) {
                        *vk += rest * sv;
                    }
                    for (sk, ss) in s.iter_mut().zip(&self.stress) {
                        *sk += rest * ss;
                    }
                    of(&v, &s, 1.0)
                })
                .collect()
        };
        boundary.apply(lat, T::ZERO, &mut all);
        all
    }
}

/// The measure of a shape of dimension `A` in the box `lo..hi` of dimension `D` (0 unless
/// `A == D`).
fn measure<const A: usize, const D: usize>(s: &Shape<A>, lo: &[f64; D], hi: &[f64; D]) -> f64 {
    let (Ok(a), Ok(b)) = (<[f64; A]>::try_from(&lo[..]), <[f64; A]>::try_from(&hi[..])) else { return 0.0 };
    s.measure_in(&a, &b).map_or(0.0, |m| m.value)
}
