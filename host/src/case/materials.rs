//! `[[material]]` entries: a body of several materials, each filling a region of the body,
//! resolved into a material index per particle.
//!
//! ```toml
//! [[material]]
//! name = "steel"
//! model = "elastic"
//! density = 7850.0
//! young = 200e9
//! x = [0.0, 0.5]          # a bar: the interval of x it fills; 2D/3D: region = "name"
//!
//! [[material]]
//! name = "aluminium"
//! model = "elastic"
//! density = 2700.0
//! young = 70e9
//! x = [0.5, 1.0]
//! priority = 1            # wins where it overlaps a material of lower priority (x = 0.5)
//! ```
//!
//! A real particle takes the material whose region holds its lattice node, a virtual particle
//! the one whose region holds its cell's centroid; where an interface cuts a particle's cell
//! (its Voronoi cell for a real particle, its lattice cell for a virtual one: the points just
//! inside the cell's corners are of another material than the particle's position), the
//! particle takes the interface material [`mixture`] of the two, an entry of the core's table
//! named `a|b` (`a` the material at the particle). Without it the scheme is unstable at Courant
//! numbers above about 0.95 once the impedances differ by a factor 4 (docs/validation.md, "Two
//! materials"). An
//! entry with neither `region` nor `x` fills the whole body (a matrix around inclusions of higher
//! priority). Refused, with the key named: a missing or repeated `name`, a particle in no
//! material's region, a particle in two regions of equal priority, a material that ends up with
//! no particle, more materials than the core's table holds, an absorbing face whose particles
//! are of more than one material.

use crate::case::file::{clip, short, InputError, Loaded, MaterialSection};
use tsph::shape::Shape;
use tsph::{Lattice, Material, Set, MAX_MATERIALS};

/// One material of a body of several, as `tsph check` reports it.
#[derive(Debug, Clone)]
pub struct MaterialEntry {
    /// `name`.
    pub name: String,
    /// Its constants.
    pub material: Material<f64>,
    /// Real particles of this material.
    pub real: usize,
    /// Virtual particles of this material.
    pub virt: usize,
    /// For an interface entry, the two materials (indices) it mixes; `None` for an entry of the
    /// file.
    pub mixture: Option<(usize, usize)>,
    /// Where it is, as the entry says: `region = "name"` (the name), `x = [a, b]` or neither (the
    /// whole body); `None` for an interface entry.
    pub zone: Option<String>,
    /// The `[[region]]` it fills (`region = "name"`), if it names one.
    pub region: Option<String>,
}

impl MaterialEntry {
    /// Where the material is, in words: `region `name``, `x = [a, b]`, `the whole body` or, for
    /// an interface entry, `the interface of a and b`.
    pub fn zone_text(&self, all: &[MaterialEntry]) -> String {
        match (&self.mixture, &self.zone) {
            (Some((a, b)), _) => {
                let n = |k: &usize| all.get(*k).map_or("?", |m| m.name.as_str());
                format!("the interface of {} and {} (cells cut by it)", n(a), n(b))
            }
            (None, Some(z)) => z.clone(),
            (None, None) => "the whole body".into(),
        }
    }
}

/// The material index of every particle (indices into the case's materials, in file order).
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Per real particle.
    pub real: Vec<u8>,
    /// Per virtual particle.
    pub virt: Vec<u8>,
}

impl Assignment {
    /// The index of particle `i` of `set` (0 beyond the arrays).
    pub fn of(&self, set: Set, i: usize) -> u8 {
        let v = if set == Set::Real { &self.real } else { &self.virt };
        v.get(i).copied().unwrap_or(0)
    }
}

/// Where a material is.
enum Zone<const D: usize> {
    /// The whole body.
    All,
    /// `x = [a, b]` (a bar).
    Interval(f64, f64),
    /// A `[[region]]`.
    Shape(Box<Shape<D>>),
}

impl<const D: usize> Zone<D> {
    fn contains(&self, x: &[f64; D]) -> Result<bool, String> {
        match self {
            Zone::All => Ok(true),
            Zone::Interval(a, b) => Ok(x.first().is_some_and(|&x| *a <= x && x <= *b)),
            Zone::Shape(s) => s.contains(x).map_err(|e| e.to_string()),
        }
    }
}

/// The case's `[[material]]` entries checked, each entry's material parsed by `parse` (given the
/// entry's index); `None` for one `[material]`. Their particles are counted by [`assign`].
///
/// # Errors
///
/// An [`InputError`] naming the entry and key (see the module docs).
pub fn entries(l: &Loaded, parse: impl Fn(Option<usize>, &MaterialSection) -> Result<Material<f64>, InputError>) -> Result<Option<Vec<MaterialEntry>>, InputError> {
    let list = &l.case.material;
    if !list.array {
        for (key, present) in [("region", list.region.is_some()), ("x", list.x.is_some()), ("priority", list.priority.is_some())] {
            if present {
                return Err(l.error_at("material", key, "belongs to `[[material]]` entries (a body of several materials); one `[material]` fills the whole body".into()));
            }
        }
        return Ok(None);
    }
    if list.entries.len() > MAX_MATERIALS {
        return Err(l.error_in("material", MAX_MATERIALS, "name", format!("is one material too many: at most {MAX_MATERIALS} `[[material]]` entries")));
    }
    let mut entries = Vec::new();
    for (k, m) in list.entries.iter().enumerate() {
        let name = m.name.clone().ok_or_else(|| l.error_in("material", k, "name", "is required in a `[[material]]` entry".into()))?;
        if name.is_empty() {
            return Err(l.error_in("material", k, "name", "must not be empty".into()));
        }
        if let Some(j) = list.entries[..k].iter().position(|o| o.name.as_deref() == Some(name.as_str())) {
            return Err(l.error_in("material", k, "name", format!("`{}` is already the name of entry {}", clip(&name), j + 1)));
        }
        let zone = match (&m.region, &m.x) {
            (Some(r), _) => Some(format!("region `{}`", clip(r))),
            (None, Some(x)) => Some(format!("x = [{}]", x.iter().map(|v| short(*v)).collect::<Vec<_>>().join(", "))),
            (None, None) => None,
        };
        entries.push(MaterialEntry { name, material: parse(Some(k), m)?, real: 0, virt: 0, mixture: None, zone, region: m.region.clone() });
    }
    Ok(Some(entries))
}

/// Every particle of `lat` (the case's lattice, `bar` for a `bar1d` case) given its material
/// (see the module docs); counts them in `entries`, appending the interface materials.
///
/// # Errors
///
/// An [`InputError`] naming the entry and key (see the module docs).
pub fn assign<const D: usize>(l: &Loaded, lat: &Lattice<f64, D>, bar: bool, entries: &mut Vec<MaterialEntry>) -> Result<Assignment, InputError> {
    assign_zones(l, lat, &zones::<D>(l, bar)?, entries)
}

/// Each entry's zone and priority.
fn zones<const D: usize>(l: &Loaded, bar: bool) -> Result<Vec<(Zone<D>, i64)>, InputError> {
    let list = &l.case.material;
    let mut out = Vec::new();
    for (k, m) in list.entries.iter().enumerate() {
        let zone = match (&m.region, &m.x) {
            (Some(_), Some(_)) => return Err(l.error_in("material", k, "x", "and `region` both given: give one".into())),
            (None, None) => Zone::All,
            (None, Some(x)) => {
                if !bar {
                    return Err(l.error_in("material", k, "x", "is for a bar (`bar1d`); a 2D or 3D material takes `region = \"name\"` of a `[[region]]`".into()));
                }
                let &[a, b] = x.as_slice() else {
                    return Err(l.error_in("material", k, "x", format!("must be two numbers `[a, b]` (got {})", x.len())));
                };
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(l.error_in("material", k, "x", format!("must be an interval `[a, b]` with a < b (got [{}, {}])", short(a), short(b))));
                }
                Zone::Interval(a, b)
            }
            (Some(r), None) => {
                if bar {
                    return Err(l.error_in("material", k, "region", "is for 2D and 3D cases; a bar's material takes `x = [a, b]`".into()));
                }
                let s = crate::case::regions::shape::<D>(&l.case.region, r).map_err(|e| l.error_in("material", k, "region", format!("`{}`: {}", clip(r), e.message)))?;
                Zone::Shape(Box::new(s))
            }
        };
        out.push((zone, m.priority.unwrap_or(0)));
    }
    Ok(out)
}

/// The material of an interface cell between materials `a` (the one at the particle) and `b`,
/// each filling half of it: density the mean (the cell's mass), compliance the mean (Reuss:
/// exact for a wave normal to the interface), Poisson's ratio the mean, `a`'s model.
pub fn mixture(a: &Material<f64>, b: &Material<f64>) -> Material<f64> {
    Material {
        density: 0.5 * (a.density + b.density),
        young: 2.0 / (1.0 / a.young + 1.0 / b.young),
        poisson: 0.5 * (a.poisson + b.poisson),
        model: a.model,
    }
}

/// The zone of highest priority that holds `x` (the first of equal priorities), if any.
fn zone_at<const D: usize>(zones: &[(Zone<D>, i64)], x: &[f64; D]) -> Result<Option<usize>, (usize, String)> {
    let mut best: Option<(usize, i64)> = None;
    for (k, (zone, prio)) in zones.iter().enumerate() {
        if zone.contains(x).map_err(|e| (k, e))? && best.is_none_or(|(_, p)| *prio > p) {
            best = Some((k, *prio));
        }
    }
    Ok(best.map(|b| b.0))
}

/// The other material than `main` that most of the points just inside the corners of particle
/// `i`'s cell (of `set`) are of, if any: the cell is then cut by an interface.
fn other_in_cell<const D: usize>(lat: &Lattice<f64, D>, zones: &[(Zone<D>, i64)], set: Set, i: usize, main: usize) -> Result<Option<usize>, (usize, String)> {
    let (lo, hi) = tsph::lattice::voronoi_cell(lat, set, i);
    let mut count = vec![0usize; zones.len()];
    for corner in 0..(1usize << D) {
        let mut p = [0.0; D];
        for k in 0..D {
            // A millionth of the cell inside the corner: a cell that only touches an interface
            // is not cut by it.
            let w = 1e-6 * (hi[k] - lo[k]);
            p[k] = if corner & (1 << k) != 0 { hi[k] - w } else { lo[k] + w };
        }
        if let Some(m) = zone_at(zones, &p)? {
            if m != main {
                count[m] += 1;
            }
        }
    }
    let best = count.iter().enumerate().filter(|(_, &c)| c > 0).max_by_key(|(k, &c)| (c, usize::MAX - k)).map(|(k, _)| k);
    Ok(best)
}

/// A particle's position for messages.
fn at<const D: usize>(x: &[f64; D]) -> String {
    let p: Vec<String> = x.iter().map(|v| format!("{v:.6}")).collect();
    format!("({})", p.join(", "))
}

/// Every present particle's material: the zone of highest priority that holds it.
fn assign_zones<const D: usize>(l: &Loaded, lat: &Lattice<f64, D>, zones: &[(Zone<D>, i64)], entries: &mut Vec<MaterialEntry>) -> Result<Assignment, InputError> {
    let mut a = Assignment { real: Vec::new(), virt: Vec::new() };
    for set in [Set::Real, Set::Virtual] {
        let what = if set == Set::Real { "real particle" } else { "virtual particle (cell centroid)" };
        for i in 0..lat.len(set) {
            let mut best: Option<(usize, i64)> = None;
            if lat.present(set, i) {
                let x = lat.position(set, i);
                for (k, (zone, prio)) in zones.iter().enumerate() {
                    if !zone.contains(&x).map_err(|e| l.error_in("material", k, "region", e))? {
                        continue;
                    }
                    match best {
                        Some((j, p)) if p == *prio => {
                            return Err(l.error_in(
                                "material",
                                k,
                                "priority",
                                format!(
                                    "`{}` overlaps `{}` (entry {}) at the {what} {i} at x = {}, with the same priority {p}: give the one that should win a higher `priority`",
                                    entries[k].name,
                                    entries[j].name,
                                    j + 1,
                                    at(&x)
                                ),
                            ))
                        }
                        Some((_, p)) if p > *prio => {}
                        _ => best = Some((k, *prio)),
                    }
                }
                let Some((main, _)) = best else {
                    return Err(l.error_in("material", 0, "region", format!("covers, with the other entries, not the {what} {i} at x = {}: every particle needs a material", at(&x))));
                };
                let other = other_in_cell(lat, zones, set, i, main).map_err(|(k, e)| l.error_in("material", k, "region", e))?;
                let k = match other {
                    None => main,
                    Some(o) => {
                        let pair = (main.min(o), main.max(o));
                        match entries.iter().position(|e| e.mixture == Some((main, o))) {
                            Some(k) => k,
                            None => {
                                if entries.len() >= MAX_MATERIALS {
                                    return Err(l.error_in(
                                        "material",
                                        pair.1,
                                        "region",
                                        format!("makes one interface too many: the materials and the interfaces between them (one per pair in contact and side) take at most {MAX_MATERIALS} entries of the core's table"),
                                    ));
                                }
                                let material = mixture(&entries[main].material, &entries[o].material);
                                let name = format!("{}|{}", entries[main].name, entries[o].name);
                                entries.push(MaterialEntry { name, material, real: 0, virt: 0, mixture: Some((main, o)), zone: None, region: None });
                                entries.len() - 1
                            }
                        }
                    }
                };
                if set == Set::Real {
                    entries[k].real += 1;
                } else {
                    entries[k].virt += 1;
                }
                best = Some((k, 0));
            }
            let k = best.map_or(0, |b| b.0) as u8;
            if set == Set::Real {
                a.real.push(k);
            } else {
                a.virt.push(k);
            }
        }
    }
    for (k, e) in entries.iter().enumerate().filter(|(_, e)| e.mixture.is_none()) {
        if e.real == 0 && e.virt == 0 {
            let key = if l.case.material.entries[k].x.is_some() { "x" } else { "region" };
            return Err(l.error_in("material", k, key, format!("gives material `{}` no particle (its region holds none, or materials of higher priority take them all)", e.name)));
        }
    }
    Ok(a)
}
