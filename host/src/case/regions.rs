//! `[[region]]` tables and `[body]`: named shapes of the case file, built into the core's
//! [`Shape`] tree.
//!
//! ```toml
//! [[region]]
//! name = "plate"
//! kind = "box"            # box, ball, cylinder, half_space, polygon, union, intersection, difference
//! min = [0.0, 0.0]
//! max = [0.2, 0.2]
//!
//! [[region]]
//! name = "hole"
//! kind = "ball"           # a circle in 2D, a sphere in 3D
//! center = [0.0, 0.0]
//! radius = 0.01
//!
//! [[region]]
//! name = "specimen"
//! kind = "difference"     # the first minus all the others
//! of = ["plate", "hole"]
//!
//! [body]
//! region = "specimen"
//! ```
//!
//! Every region may say `side = "out"` (its complement), `translate = [dx, dy(, dz)]` and, in 2D,
//! `rotate = degrees` (counter-clockwise about `pivot`, default the origin; applied before the
//! translation). A composite region's transformation applies to every region it names. Regions
//! may name regions defined later in the file; a region that names itself, directly or through
//! others, is refused.

#![allow(clippy::needless_range_loop)] // small fixed-size vectors and matrices read best by index

use serde::Deserialize;
use tsph::shape::{Primitive, Shape};

/// `[[region]]`
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RegionSection {
    /// Name other regions and `[body]` refer to.
    pub name: String,
    /// `box`, `ball`, `cylinder`, `half_space`, `polygon`, `union`, `intersection`, `difference`.
    pub kind: String,
    /// Box: low corner \[m\].
    pub min: Option<Vec<f64>>,
    /// Box: high corner \[m\].
    pub max: Option<Vec<f64>>,
    /// Ball, cylinder: centre \[m\] (a cylinder's middle).
    pub center: Option<Vec<f64>>,
    /// Ball, cylinder: radius \[m\].
    pub radius: Option<f64>,
    /// Cylinder: direction of the axis (3D; normalised).
    pub axis: Option<Vec<f64>>,
    /// Cylinder: length along the axis \[m\]; default unbounded.
    pub length: Option<f64>,
    /// Half-space: a point of its plane \[m\].
    pub point: Option<Vec<f64>>,
    /// Half-space: outward normal of its plane (normalised); the region is behind it.
    pub normal: Option<Vec<f64>>,
    /// Polygon (2D): vertices \[m\], closed (the last repeats the first).
    pub vertices: Option<Vec<Vec<f64>>>,
    /// Union, intersection, difference: the regions combined, by name.
    pub of: Option<Vec<String>>,
    /// `in` (default) or `out` (the complement).
    pub side: Option<String>,
    /// Translation \[m\].
    pub translate: Option<Vec<f64>>,
    /// Rotation (2D) \[degrees\], counter-clockwise.
    pub rotate: Option<f64>,
    /// Centre of the rotation \[m\]; default the origin.
    pub pivot: Option<Vec<f64>>,
}

/// `[body]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// The region the body fills (within the lattice's box).
    pub region: String,
    /// The normal traction of the body's surface particles: `"nodes"` (default: the traction
    /// itself at each surface node) or `"extrapolated"` (carried from the surface to the node
    /// by the stress gradient of static equilibrium at a curved surface,
    /// [`tsph::Boundary::extrapolate_surface`]).
    pub traction: Option<String>,
}

/// The kinds of region, as case files name them.
pub const KINDS: [&str; 8] = ["box", "ball", "cylinder", "half_space", "polygon", "union", "intersection", "difference"];

/// What is wrong with a region: the `[[region]]` entry (`None`: `[body]`), the key and the
/// message (to be located in the file by the caller).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionError {
    /// Index of the `[[region]]` entry, or `None` for `[body]`.
    pub index: Option<usize>,
    /// The key at fault.
    pub key: &'static str,
    /// What is wrong and what would be valid.
    pub message: String,
}

fn err(index: Option<usize>, key: &'static str, message: String) -> RegionError {
    RegionError { index, key, message }
}

/// A rigid motion of the plane or space: `x -> R (x - pivot) + pivot + t`.
#[derive(Debug, Clone, Copy)]
struct Motion<const D: usize> {
    /// Rotation matrix rows (2D rotations only; identity otherwise).
    r: [[f64; D]; D],
    pivot: [f64; D],
    t: [f64; D],
}

impl<const D: usize> Motion<D> {
    fn identity() -> Self {
        let mut r = [[0.0; D]; D];
        for (k, row) in r.iter_mut().enumerate() {
            row[k] = 1.0;
        }
        Motion { r, pivot: [0.0; D], t: [0.0; D] }
    }

    fn is_rotation(&self) -> bool {
        (0..D).any(|i| (0..D).any(|j| self.r[i][j] != if i == j { 1.0 } else { 0.0 }))
    }

    fn direction(&self, v: &[f64; D]) -> [f64; D] {
        let mut o = [0.0; D];
        for i in 0..D {
            for j in 0..D {
                o[i] += self.r[i][j] * v[j];
            }
        }
        o
    }

    fn point(&self, x: &[f64; D]) -> [f64; D] {
        let mut d = [0.0; D];
        for k in 0..D {
            d[k] = x[k] - self.pivot[k];
        }
        let mut o = self.direction(&d);
        for k in 0..D {
            o[k] += self.pivot[k] + self.t[k];
        }
        o
    }

    /// `outer` after `self` (`self` is the region's own motion, `outer` its parent's).
    fn then(&self, outer: &Motion<D>) -> Motion<D> {
        // outer(self(x)) = Ro (Rs (x - ps) + ps + ts - po) + po + to = Ro Rs x + c
        let mut r = [[0.0; D]; D];
        for i in 0..D {
            for j in 0..D {
                for k in 0..D {
                    r[i][j] += outer.r[i][k] * self.r[k][j];
                }
            }
        }
        let zero = [0.0; D];
        let c = outer.point(&self.point(&zero));
        Motion { r, pivot: [0.0; D], t: c }
    }
}

fn vector<const D: usize>(index: usize, key: &'static str, v: &Option<Vec<f64>>) -> Result<[f64; D], RegionError> {
    let Some(v) = v else {
        return Err(err(Some(index), key, "is required for this kind of region".into()));
    };
    if v.len() != D {
        return Err(err(Some(index), key, format!("must have {D} components (this is a {D}D case), not {}", v.len())));
    }
    let mut o = [0.0; D];
    for k in 0..D {
        if !v[k].is_finite() {
            return Err(err(Some(index), key, "must be finite".into()));
        }
        o[k] = v[k];
    }
    Ok(o)
}

fn scalar(index: usize, key: &'static str, v: Option<f64>) -> Result<f64, RegionError> {
    match v {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(_) => Err(err(Some(index), key, "must be finite and positive".into())),
        None => Err(err(Some(index), key, "is required for this kind of region".into())),
    }
}

/// Builds the shape of the region named `name` (the body's region).
///
/// # Errors
///
/// A [`RegionError`] naming the entry and key: an unknown kind or name, a missing or malformed
/// key, a key that does not belong to the kind, a region that names itself, a polygon that is
/// open or intersects itself, a shape too large for the core's capacity.
pub fn shape<const D: usize>(regions: &[RegionSection], name: &str) -> Result<Shape<D>, RegionError> {
    shape_with_parts(regions, name).map(|(s, _)| s)
}

/// [`shape`], and for every region the body is built from (the region named and every region
/// it names, directly or through others) the leaves of the shape built from it: bit `k` for
/// node `k` (a primitive), the part of the body's surface that `[[boundary]] surface = NAME`
/// names. In the order of the file.
///
/// # Errors
///
/// As [`shape`].
pub fn shape_with_parts<const D: usize>(regions: &[RegionSection], name: &str) -> Result<(Shape<D>, Vec<(String, u16)>), RegionError> {
    let mut names = std::collections::HashMap::new();
    for (i, r) in regions.iter().enumerate() {
        if r.name.trim().is_empty() {
            return Err(err(Some(i), "name", "must not be empty".into()));
        }
        if names.insert(r.name.as_str(), i).is_some() {
            return Err(err(Some(i), "name", format!("`{}` names two regions", r.name)));
        }
    }
    let Some(&root) = names.get(name) else {
        return Err(err(None, "region", format!("`{name}` is not the name of a [[region]] ({})", list(regions))));
    };
    let mut s = Shape::<D>::new();
    let mut path = Vec::new();
    let mut leaves = vec![0u16; regions.len()];
    let id = build(regions, &names, root, &Motion::identity(), &mut s, &mut path, &mut leaves)?;
    s.set_root(id).map_err(|e| err(Some(root), "of", e.to_string()))?;
    let parts = regions.iter().zip(leaves).filter(|(_, m)| *m != 0).map(|(r, m)| (r.name.clone(), m)).collect();
    Ok((s, parts))
}

/// The leaves among the nodes `from..` of `s` (bit `k`: node `k`).
fn leaves_from<const D: usize>(s: &Shape<D>, from: usize) -> u16 {
    let mut m = 0u16;
    for (k, n) in s.nodes().iter().enumerate().skip(from) {
        if matches!(n, tsph::shape::Node::Leaf(_)) && k < 16 {
            m |= 1 << k;
        }
    }
    m
}

fn list(regions: &[RegionSection]) -> String {
    if regions.is_empty() {
        "the case defines none".into()
    } else {
        let n: Vec<&str> = regions.iter().map(|r| r.name.as_str()).collect();
        format!("regions: {}", n.join(", "))
    }
}

fn build<const D: usize>(
    regions: &[RegionSection],
    names: &std::collections::HashMap<&str, usize>,
    i: usize,
    outer: &Motion<D>,
    s: &mut Shape<D>,
    path: &mut Vec<usize>,
    leaves: &mut [u16],
) -> Result<u8, RegionError> {
    let first = s.nodes().len();
    let id = build_nodes(regions, names, i, outer, s, path, leaves)?;
    // The nodes pushed for this region (its subtree) hold its leaves.
    if let Some(m) = leaves.get_mut(i) {
        *m |= leaves_from(s, first);
    }
    Ok(id)
}

fn build_nodes<const D: usize>(
    regions: &[RegionSection],
    names: &std::collections::HashMap<&str, usize>,
    i: usize,
    outer: &Motion<D>,
    s: &mut Shape<D>,
    path: &mut Vec<usize>,
    leaves: &mut [u16],
) -> Result<u8, RegionError> {
    let r = &regions[i];
    if path.contains(&i) {
        return Err(err(Some(i), "of", format!("region `{}` contains itself (through {})", r.name, path.iter().map(|&p| regions[p].name.as_str()).collect::<Vec<_>>().join(" -> "))));
    }
    let core = |e: tsph::Error| err(Some(i), "kind", e.to_string());
    // The region's own motion, then its parent's.
    let mut own = Motion::<D>::identity();
    if let Some(deg) = r.rotate {
        if D != 2 {
            return Err(err(Some(i), "rotate", "is available in 2D cases only".into()));
        }
        if !deg.is_finite() {
            return Err(err(Some(i), "rotate", "must be finite".into()));
        }
        let a = deg.to_radians();
        let (sn, cs) = (a.sin(), a.cos());
        own.r[0][0] = cs;
        own.r[0][1] = -sn;
        own.r[1][0] = sn;
        own.r[1][1] = cs;
        if r.pivot.is_some() {
            own.pivot = vector::<D>(i, "pivot", &r.pivot)?;
        }
    } else if r.pivot.is_some() {
        return Err(err(Some(i), "pivot", "is the centre of a rotation: give `rotate` too".into()));
    }
    if r.translate.is_some() {
        own.t = vector::<D>(i, "translate", &r.translate)?;
    }
    let m = own.then(outer);
    let inside = match r.side.as_deref() {
        None | Some("in") => true,
        Some("out") => false,
        Some(o) => return Err(err(Some(i), "side", format!("must be \"in\" or \"out\", not {o:?}"))),
    };
    // Keys that do not belong to the kind.
    let given: [(&'static str, bool); 10] = [
        ("min", r.min.is_some()),
        ("max", r.max.is_some()),
        ("center", r.center.is_some()),
        ("radius", r.radius.is_some()),
        ("axis", r.axis.is_some()),
        ("length", r.length.is_some()),
        ("point", r.point.is_some()),
        ("normal", r.normal.is_some()),
        ("vertices", r.vertices.is_some()),
        ("of", r.of.is_some()),
    ];
    let allowed: &[&str] = match r.kind.as_str() {
        "box" => &["min", "max"],
        "ball" => &["center", "radius"],
        "cylinder" => &["center", "radius", "axis", "length"],
        "half_space" => &["point", "normal"],
        "polygon" => &["vertices"],
        "union" | "intersection" | "difference" => &["of"],
        k => return Err(err(Some(i), "kind", format!("must be one of {}, not {k:?}", KINDS.join(", ")))),
    };
    if let Some((key, _)) = given.iter().find(|(k, g)| *g && !allowed.contains(k)) {
        return Err(err(Some(i), key, format!("does not belong to a region of kind `{}` (its keys: {})", r.kind, allowed.join(", "))));
    }
    let id = match r.kind.as_str() {
        "box" => {
            let (lo, hi) = (vector::<D>(i, "min", &r.min)?, vector::<D>(i, "max", &r.max)?);
            if (0..D).any(|k| hi[k] <= lo[k]) {
                return Err(err(Some(i), "max", "must be above `min` along every axis".into()));
            }
            if m.is_rotation() {
                // A rotated rectangle is a polygon.
                let c = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]], [lo[0], lo[1]]];
                let v: Vec<[f64; 2]> = c
                    .iter()
                    .map(|p| {
                        let mut x = [0.0; D];
                        x[0] = p[0];
                        x[1] = p[1];
                        let y = m.point(&x);
                        [y[0], y[1]]
                    })
                    .collect();
                s.polygon(&v).map_err(core)?
            } else {
                let (mut a, mut b) = (m.point(&lo), m.point(&hi));
                for k in 0..D {
                    if a[k] > b[k] {
                        std::mem::swap(&mut a[k], &mut b[k]);
                    }
                }
                s.primitive(Primitive::Box { lo: a, hi: b }).map_err(core)?
            }
        }
        "ball" => {
            let c = vector::<D>(i, "center", &r.center)?;
            let radius = scalar(i, "radius", r.radius)?;
            s.primitive(Primitive::Ball { center: m.point(&c), radius }).map_err(core)?
        }
        "cylinder" => {
            if D != 3 {
                return Err(err(Some(i), "kind", "a cylinder is a 3D region; in 2D a circle is `kind = \"ball\"`".into()));
            }
            let c = vector::<D>(i, "center", &r.center)?;
            let radius = scalar(i, "radius", r.radius)?;
            let axis = vector::<D>(i, "axis", &r.axis)?;
            let half = match r.length {
                None => f64::INFINITY,
                Some(_) => 0.5 * scalar(i, "length", r.length)?,
            };
            s.primitive(Primitive::Cylinder { center: m.point(&c), axis: m.direction(&axis), radius, half_length: half })
                .map_err(|e| err(Some(i), "axis", e.to_string()))?
        }
        "half_space" => {
            let p = vector::<D>(i, "point", &r.point)?;
            let n = vector::<D>(i, "normal", &r.normal)?;
            s.primitive(Primitive::HalfSpace { point: m.point(&p), normal: m.direction(&n) })
                .map_err(|e| err(Some(i), "normal", e.to_string()))?
        }
        "polygon" => {
            if D != 2 {
                return Err(err(Some(i), "kind", "a polygon is a 2D region".into()));
            }
            let Some(vs) = &r.vertices else {
                return Err(err(Some(i), "vertices", "is required for a polygon: a closed list [[x, y], ...]".into()));
            };
            let mut v = Vec::with_capacity(vs.len());
            for p in vs {
                let x = vector::<D>(i, "vertices", &Some(p.clone()))?;
                let y = m.point(&x);
                v.push([y[0], y[1]]);
            }
            s.polygon(&v).map_err(|e| err(Some(i), "vertices", e.to_string()))?
        }
        _ => {
            let Some(of) = &r.of else {
                return Err(err(Some(i), "of", format!("is required for a {}: the names of the regions it combines", r.kind)));
            };
            if of.len() < 2 {
                return Err(err(Some(i), "of", "must name at least two regions".into()));
            }
            path.push(i);
            let mut acc: Option<u8> = None;
            for n in of {
                let Some(&j) = names.get(n.as_str()) else {
                    return Err(err(Some(i), "of", format!("`{n}` is not the name of a [[region]] ({})", list(regions))));
                };
                let c = build(regions, names, j, &m, s, path, leaves)?;
                acc = Some(match acc {
                    None => c,
                    Some(a) => match r.kind.as_str() {
                        "union" => s.union(a, c),
                        "intersection" => s.intersection(a, c),
                        _ => s.difference(a, c),
                    }
                    .map_err(|e| err(Some(i), "of", e.to_string()))?,
                });
            }
            path.pop();
            acc.unwrap_or(0)
        }
    };
    if inside {
        Ok(id)
    } else {
        s.complement(id).map_err(|e| err(Some(i), "side", e.to_string()))
    }
}

/// What `tsph check` says of a body: particle counts per set, the particles' volumes against
/// the shape's measure, the smallest volume fraction, the surface particles.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BodyReport {
    /// Real particles present (their Voronoi cell holds material).
    pub real: usize,
    /// Virtual particles present.
    pub virtual_particles: usize,
    /// Lattice slots of each set (present or not).
    pub slots: [usize; 2],
    /// Sum of the real particles' volumes \[m^D\].
    pub volume_particles: f64,
    /// The same for the virtual particles.
    pub volume_particles_virtual: f64,
    /// The shape's measure inside the lattice's box \[m^D\].
    pub volume_shape: f64,
    /// `true` if `volume_shape` and every particle volume are closed forms (exact to
    /// round-off); `false`: adaptive quadrature.
    pub exact: bool,
    /// Smallest volume fraction of a present real particle (its volume over its whole cell's).
    pub smallest_fraction: f64,
    /// The real particle of the smallest fraction (its index in the lattice).
    pub smallest_particle: usize,
    /// Its reference position \[m\].
    pub smallest_at: Vec<f64>,
    /// Smallest volume fraction of a present virtual particle (its volume, with the material of
    /// the cells it took, over a whole cell's).
    pub smallest_fraction_virtual: f64,
    /// Real particles on the body's surface (cells the shape cuts).
    pub surface: usize,
    /// Cells left out of the body (a corner node without material) that no face neighbour in
    /// the body took the material of, as whole cells (0: the virtual volumes add up).
    pub orphaned_cells: f64,
}

/// The report of the body of `lat` ([`tsph::Lattice::with_body`]); `None` for the whole box.
pub fn report<T: tsph::Real, const D: usize>(lat: &tsph::Lattice<T, D>) -> Option<BodyReport> {
    use tsph::lattice::clipped_volume;
    use tsph::Set;
    let shape = lat.body()?;
    let mut r = BodyReport {
        real: 0,
        virtual_particles: 0,
        slots: [lat.len(Set::Real), lat.len(Set::Virtual)],
        volume_particles: 0.0,
        volume_particles_virtual: 0.0,
        volume_shape: 0.0,
        exact: true,
        smallest_fraction: 1.0,
        smallest_particle: 0,
        smallest_at: Vec::new(),
        smallest_fraction_virtual: f64::INFINITY,
        surface: 0,
        orphaned_cells: lat.orphaned(),
    };
    for set in [Set::Real, Set::Virtual] {
        for i in 0..lat.len(set) {
            let Ok((m, f)) = clipped_volume(shape, lat, set, i) else { continue };
            r.exact &= m.exact;
            if !lat.present(set, i) {
                continue;
            }
            let v = lat.volume(set, i).f64();
            if set == Set::Real {
                r.real += 1;
                r.volume_particles += v;
                if f < r.smallest_fraction || r.smallest_at.is_empty() {
                    r.smallest_fraction = f;
                    r.smallest_particle = i;
                    r.smallest_at = lat.position(Set::Real, i).iter().map(|x| x.f64()).collect();
                }
                r.surface += lat.on_surface(i) as usize;
            } else {
                r.virtual_particles += 1;
                r.volume_particles_virtual += v;
                let cell: f64 = lat.spacing().iter().map(|x| x.f64()).product();
                r.smallest_fraction_virtual = r.smallest_fraction_virtual.min(v / cell);
            }
        }
    }
    let n = lat.counts();
    let h = lat.spacing();
    let mut hi = [0.0; D];
    for k in 0..D {
        hi[k] = (n[k] - 1) as f64 * h[k].f64();
    }
    if let Ok(m) = shape.measure_in(&[0.0; D], &hi) {
        r.volume_shape = m.value;
        r.exact &= m.exact;
    }
    if !r.smallest_fraction_virtual.is_finite() {
        r.smallest_fraction_virtual = 0.0;
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region(name: &str, kind: &str) -> RegionSection {
        RegionSection {
            name: name.into(),
            kind: kind.into(),
            ..Default::default()
        }
    }

    /// Expected: a plate minus a hole contains the plate's points and not the hole's; a rotated
    /// square is the polygon of its rotated corners; errors name the entry and key.
    #[test]
    fn builds_and_refuses() {
        let mut plate = region("plate", "box");
        plate.min = Some(vec![0.0, 0.0]);
        plate.max = Some(vec![1.0, 1.0]);
        let mut hole = region("hole", "ball");
        hole.center = Some(vec![0.0, 0.0]);
        hole.radius = Some(0.3);
        let mut body = region("body", "difference");
        body.of = Some(vec!["plate".into(), "hole".into()]);
        let rs = vec![body.clone(), plate.clone(), hole.clone()];
        let s = shape::<2>(&rs, "body").unwrap();
        assert!(s.contains(&[0.5, 0.5]).unwrap());
        assert!(!s.contains(&[0.1, 0.1]).unwrap());

        let mut sq = region("sq", "box");
        sq.min = Some(vec![-1.0, -1.0]);
        sq.max = Some(vec![1.0, 1.0]);
        sq.rotate = Some(45.0);
        sq.translate = Some(vec![5.0, 0.0]);
        let s = shape::<2>(&[sq], "sq").unwrap();
        let r2 = 2f64.sqrt();
        assert!(s.contains(&[5.0 + r2 - 1e-9, 0.0]).unwrap());
        assert!(!s.contains(&[5.0 + 1.1, 1.1]).unwrap());

        let e = shape::<2>(&rs, "bdy").unwrap_err();
        assert_eq!((e.index, e.key), (None, "region"));
        assert!(e.message.contains("regions: body, plate, hole"), "{}", e.message);
        let mut selfish = body.clone();
        selfish.of = Some(vec!["plate".into(), "body".into()]);
        let e = shape::<2>(&[selfish, plate.clone()], "body").unwrap_err();
        assert_eq!((e.index, e.key), (Some(0), "of"));
        assert!(e.message.contains("contains itself"));
        let mut bad = plate.clone();
        bad.radius = Some(1.0);
        let e = shape::<2>(&[bad], "plate").unwrap_err();
        assert_eq!(e.key, "radius");
        let mut open = region("p", "polygon");
        open.vertices = Some(vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]]);
        let e = shape::<2>(&[open], "p").unwrap_err();
        assert_eq!(e.key, "vertices");
        assert!(e.message.contains("not closed"), "{}", e.message);
        let mut c = region("c", "cylinder");
        c.center = Some(vec![0.0, 0.0]);
        assert_eq!(shape::<2>(&[c], "c").unwrap_err().key, "kind");
    }
}
