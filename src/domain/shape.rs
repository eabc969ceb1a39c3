//! Shapes of bodies: primitives (box, ball, cylinder, half-space, polygon) combined by union,
//! intersection, difference and complement, and the measure of a shape inside an axis-aligned box
//! (the clipped Voronoi volume of a particle).
//!
//! A [`Shape`] is a small tree stored in a fixed-capacity array: every node refers only to nodes
//! pushed before it, so the tree has no cycles by construction and is evaluated bottom-up, in
//! index order, without recursion. The last node pushed is the root unless [`Shape::set_root`]
//! says otherwise.
//!
//! Geometry is set-up work, done once before a run: it is computed in `f64` whatever scalar the
//! solver steps in (the results are converted once), with `libm` for the transcendental functions,
//! so the same shape gives the same volumes on every target.
//!
//! **Measure of a shape in a box** ([`Shape::measure_in`]). The box is classified against every
//! primitive (inside, outside or crossed by its surface). Where the tree's value is then known, the
//! measure is the box's or zero. Where exactly one primitive's surface crosses the box, the tree is
//! that primitive or its complement there, and the measure is computed in closed form where one is
//! implemented: boxes, half-spaces with an axis-aligned normal and 1D intervals in any dimension,
//! polygons and circles in 2D (Green's theorem over the clipped edges; the circle's area integral),
//! cylinders whose axis is a lattice axis in 3D. Otherwise the box is split in `2^D` halves, down
//! to [`MAX_DEPTH`] levels, and the last level takes the fraction of the half-space tangent to the
//! surface at its centre (second order in the leaf size). [`Measure::exact`] says whether the
//! value used no such approximation: polygons, boxes and circles in 2D, and blocks with
//! axis-aligned cylinders in 3D, are exact to round-off wherever their surfaces do not cross each
//! other inside one cell.

use crate::error::{Error, Result};

/// Most nodes (primitives and operations) of a [`Shape`].
pub const MAX_NODES: usize = 16;
/// Most polygon vertices of a [`Shape`], all polygons together.
pub const MAX_VERTICES: usize = 64;
/// Levels of halving of a box in [`Shape::measure_in`] before a leaf is approximated.
pub const MAX_DEPTH: u32 = 8;

/// A primitive region. "Inside" is the closed set described; the outward normal points away from
/// it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive<const D: usize> {
    /// The axis-aligned box `lo <= x <= hi`.
    Box {
        /// Low corner \[m\].
        lo: [f64; D],
        /// High corner \[m\].
        hi: [f64; D],
    },
    /// The ball `|x - center| <= radius` (an interval in 1D, a disk in 2D, a sphere in 3D).
    Ball {
        /// Centre \[m\].
        center: [f64; D],
        /// Radius \[m\].
        radius: f64,
    },
    /// 3D only: the finite cylinder of `radius` around the line through `center` along the unit
    /// vector `axis`, `|(x - center) . axis| <= half_length` (`f64::INFINITY` for an unbounded one).
    Cylinder {
        /// A point on the axis, the middle of the cylinder \[m\].
        center: [f64; D],
        /// Unit vector along the axis.
        axis: [f64; D],
        /// Radius \[m\].
        radius: f64,
        /// Half the length along the axis \[m\].
        half_length: f64,
    },
    /// The half-space `(x - point) . normal <= 0`; `normal` is a unit vector, the outward normal
    /// of its plane.
    HalfSpace {
        /// A point on the plane \[m\].
        point: [f64; D],
        /// Outward unit normal.
        normal: [f64; D],
    },
    /// 2D only: a simple polygon, vertices `start .. start + len` of the shape's vertex list, in
    /// either orientation.
    Polygon {
        /// Index of the first vertex in [`Shape::vertices`].
        start: u16,
        /// Number of vertices (the closing vertex is not repeated).
        len: u16,
    },
}

/// A node of a [`Shape`]: a primitive or an operation on earlier nodes (by index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node<const D: usize> {
    /// A primitive.
    Leaf(Primitive<D>),
    /// Points inside either.
    Union(u8, u8),
    /// Points inside both.
    Intersection(u8, u8),
    /// Points inside the first and not inside the second.
    Difference(u8, u8),
    /// Points not inside (`side = "out"`).
    Complement(u8),
}

/// Where a box lies against a region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Every point of the box is inside.
    Inside,
    /// No point of the box is inside (up to a set of zero measure).
    Outside,
    /// The region's surface may cross the box.
    Crossed,
}

/// A measure and whether it is exact (no leaf approximation was needed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measure {
    /// Length, area or volume \[m^D\].
    pub value: f64,
    /// `true` if only closed forms were used (exact to round-off).
    pub exact: bool,
}

/// A region of space built from primitives; see the module documentation.
///
/// Fixed capacity ([`MAX_NODES`] nodes, [`MAX_VERTICES`] polygon vertices) and `Copy`, so that a
/// [`Lattice`](crate::Lattice) can carry its body: about 2.2 KB in 3D.
#[derive(Clone, Copy)]
pub struct Shape<const D: usize> {
    nodes: [Node<D>; MAX_NODES],
    n_nodes: u8,
    vertices: [[f64; 2]; MAX_VERTICES],
    n_vertices: u16,
    root: u8,
}

impl<const D: usize> PartialEq for Shape<D> {
    fn eq(&self, o: &Self) -> bool {
        self.root == o.root && self.nodes() == o.nodes() && self.vertices() == o.vertices()
    }
}

impl<const D: usize> core::fmt::Debug for Shape<D> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Shape")
            .field("nodes", &self.nodes())
            .field("vertices", &self.vertices())
            .field("root", &self.root)
            .finish()
    }
}

impl<const D: usize> Default for Shape<D> {
    fn default() -> Self {
        Self::new()
    }
}

fn invalid(what: &'static str) -> Error {
    Error::Invalid { what }
}

fn finite_all<const D: usize>(name: &'static str, x: &[f64; D]) -> Result<()> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { name })
    }
}

fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

fn norm<const D: usize>(a: &[f64; D]) -> f64 {
    libm::sqrt(dot(a, a))
}

fn unit<const D: usize>(name: &'static str, a: &[f64; D]) -> Result<[f64; D]> {
    finite_all(name, a)?;
    let n = norm(a);
    if !(n > 0.0 && n.is_finite()) {
        return Err(Error::OutOfRange {
            name,
            requirement: "a non-zero vector",
        });
    }
    let mut u = *a;
    for x in u.iter_mut() {
        *x /= n;
    }
    Ok(u)
}

fn positive(name: &'static str, x: f64) -> Result<f64> {
    if !x.is_finite() && x != f64::INFINITY {
        return Err(Error::NonFinite { name });
    }
    if x > 0.0 {
        Ok(x)
    } else {
        Err(Error::OutOfRange {
            name,
            requirement: "positive",
        })
    }
}

pub(crate) fn box_volume<const D: usize>(lo: &[f64; D], hi: &[f64; D]) -> f64 {
    let mut v = 1.0;
    for k in 0..D {
        v *= (hi[k] - lo[k]).max(0.0);
    }
    v
}

/// The edges `(v[i], v[i + 1])` of a closed polygon, the last one back to the first vertex.
fn edges(v: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    v.iter().copied().zip(v.iter().copied().cycle().skip(1))
}

/// Twice the signed area of a closed polygon (positive counter-clockwise).
fn area2(v: &[[f64; 2]]) -> f64 {
    edges(v).map(|(a, b)| a[0] * b[1] - b[0] * a[1]).sum()
}

/// `true` if segments `a b` and `c d` share a point.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    fn orient(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    }
    fn on(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> bool {
        r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
    }
    let (d1, d2, d3, d4) = (orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on(c, d, a)) || (d2 == 0.0 && on(c, d, b)) || (d3 == 0.0 && on(a, b, c)) || (d4 == 0.0 && on(a, b, d))
}

/// `∫ (clamp(y(x), y0, y1) - y0) dx` over the part of the segment `a -> b` whose `x` lies in
/// `[x0, x1]`, signed by the direction of travel in `x` (negative from right to left).
fn edge_integral(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let (xa, xb) = (a[0], b[0]);
    if xa == xb {
        return 0.0;
    }
    let l = xa.min(xb).max(lo[0]);
    let r = xa.max(xb).min(hi[0]);
    if l >= r {
        return 0.0;
    }
    let slope = (b[1] - a[1]) / (xb - xa);
    let y = |x: f64| a[1] + (x - xa) * slope;
    // Break points where the edge crosses y0 or y1, inside (l, r), in increasing order.
    let cut = |yc: f64| {
        let xc = xa + (yc - a[1]) / slope;
        (slope != 0.0 && xc > l && xc < r).then_some(xc)
    };
    let (mut c0, mut c1) = (cut(lo[1]).unwrap_or(r), cut(hi[1]).unwrap_or(r));
    if c1 < c0 {
        core::mem::swap(&mut c0, &mut c1);
    }
    let piece = |u: f64, v: f64| {
        if v <= u {
            return 0.0;
        }
        let ym = y(0.5 * (u + v));
        if ym <= lo[1] {
            0.0
        } else if ym >= hi[1] {
            (hi[1] - lo[1]) * (v - u)
        } else {
            (0.5 * (y(u) + y(v)) - lo[1]) * (v - u)
        }
    };
    let s = piece(l, c0) + piece(c0, c1) + piece(c1, r);
    if xa < xb {
        s
    } else {
        -s
    }
}

/// `∫_0^x min(y, sqrt(r^2 - u^2)) du` for `x, y >= 0` (zero where `u > r`): the area of the part
/// of the quarter disk of radius `r` in `[0, x] x [0, y]`.
fn quarter_disk(x: f64, y: f64, r: f64) -> f64 {
    let x = x.min(r);
    let y = y.min(r);
    if x <= 0.0 || y <= 0.0 {
        return 0.0;
    }
    // sqrt((r - u)(r + u)) and atan2 keep their accuracy where the edge is tangent to the
    // circle (asin(u / r) near 1 would lose half the digits).
    let root = |u: f64| libm::sqrt(((r - u) * (r + u)).max(0.0));
    let prim = |u: f64| 0.5 * (u * root(u) + r * r * libm::atan2(u, root(u)));
    let ustar = root(y);
    if x <= ustar {
        x * y
    } else {
        ustar * y + prim(x) - prim(ustar)
    }
}

/// Area of the disk (centre `c`, radius `r`) inside the rectangle `lo..hi`.
fn disk_in_rect(c: [f64; 2], r: f64, lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let g = |x: f64, y: f64| {
        let s = if (x < 0.0) != (y < 0.0) { -1.0 } else { 1.0 };
        s * quarter_disk(x.abs(), y.abs(), r)
    };
    let (x0, x1, y0, y1) = (lo[0] - c[0], hi[0] - c[0], lo[1] - c[1], hi[1] - c[1]);
    (g(x1, y1) - g(x0, y1) - g(x1, y0) + g(x0, y0)).max(0.0)
}

impl<const D: usize> Shape<D> {
    /// An empty shape (no nodes; every query on it is an error until a node is pushed).
    pub const fn new() -> Self {
        Shape {
            nodes: [Node::Complement(0); MAX_NODES],
            n_nodes: 0,
            vertices: [[0.0; 2]; MAX_VERTICES],
            n_vertices: 0,
            root: 0,
        }
    }

    /// The nodes, in the order pushed.
    pub fn nodes(&self) -> &[Node<D>] {
        self.nodes.get(..self.n_nodes as usize).unwrap_or(&[])
    }

    /// `true` if the shape has no node (no region: the whole lattice is the body).
    pub fn is_empty(&self) -> bool {
        self.n_nodes == 0
    }

    /// The vertices of every polygon.
    pub fn vertices(&self) -> &[[f64; 2]] {
        self.vertices.get(..self.n_vertices as usize).unwrap_or(&[])
    }

    /// Index of the root node.
    pub fn root(&self) -> u8 {
        self.root
    }

    /// Makes node `id` the root (the region the shape describes).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if there is no node `id`.
    pub fn set_root(&mut self, id: u8) -> Result<()> {
        if id < self.n_nodes {
            self.root = id;
            Ok(())
        } else {
            Err(invalid("shape node index past the last node"))
        }
    }

    fn push_node(&mut self, n: Node<D>) -> Result<u8> {
        let id = self.n_nodes as usize;
        let slot = self.nodes.get_mut(id).ok_or(Error::Capacity {
            what: "shape nodes",
            needed: id + 1,
            capacity: MAX_NODES,
        })?;
        *slot = n;
        self.n_nodes += 1;
        self.root = id as u8;
        Ok(id as u8)
    }

    fn child(&self, a: u8) -> Result<u8> {
        if a < self.n_nodes {
            Ok(a)
        } else {
            Err(invalid("shape operation on a node that does not exist"))
        }
    }

    /// Adds a primitive (checked: finite numbers, positive sizes, unit-normalised directions;
    /// polygons through [`Shape::polygon`]) and returns its node index.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`], [`Error::NonFinite`] or [`Error::OutOfRange`] naming what is wrong;
    /// [`Error::Capacity`] when the shape is full.
    pub fn primitive(&mut self, p: Primitive<D>) -> Result<u8> {
        if D == 0 || D > 3 {
            return Err(invalid("dimension must be 1, 2 or 3"));
        }
        let p = match p {
            Primitive::Box { lo, hi } => {
                finite_all("box.min", &lo)?;
                finite_all("box.max", &hi)?;
                if (0..D).any(|k| hi[k] <= lo[k]) {
                    return Err(Error::OutOfRange {
                        name: "box.max",
                        requirement: "above box.min along every axis",
                    });
                }
                Primitive::Box { lo, hi }
            }
            Primitive::Ball { center, radius } => {
                finite_all("ball.center", &center)?;
                if !radius.is_finite() {
                    return Err(Error::NonFinite { name: "ball.radius" });
                }
                positive("ball.radius", radius)?;
                Primitive::Ball { center, radius }
            }
            Primitive::Cylinder {
                center,
                axis,
                radius,
                half_length,
            } => {
                if D != 3 {
                    return Err(invalid("a cylinder is a 3D region (in 2D use a ball)"));
                }
                finite_all("cylinder.center", &center)?;
                let axis = unit("cylinder.axis", &axis)?;
                if !radius.is_finite() {
                    return Err(Error::NonFinite { name: "cylinder.radius" });
                }
                positive("cylinder.radius", radius)?;
                positive("cylinder.length", half_length)?;
                Primitive::Cylinder {
                    center,
                    axis,
                    radius,
                    half_length,
                }
            }
            Primitive::HalfSpace { point, normal } => {
                finite_all("half_space.point", &point)?;
                Primitive::HalfSpace {
                    point,
                    normal: unit("half_space.normal", &normal)?,
                }
            }
            Primitive::Polygon { .. } => return Err(invalid("add a polygon with Shape::polygon")),
        };
        self.push_node(Node::Leaf(p))
    }

    /// Adds a simple polygon (2D only). `vertices` is a closed list: its last vertex repeats the
    /// first. At least 3 distinct vertices, no two consecutive equal, a non-zero area, and no
    /// edge that meets another except its neighbours at their shared vertex.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] naming the defect ("polygon is not closed", "polygon intersects
    /// itself", ...); [`Error::Capacity`] when the vertex list is full.
    pub fn polygon(&mut self, vertices: &[[f64; 2]]) -> Result<u8> {
        if D != 2 {
            return Err(invalid("a polygon is a 2D region"));
        }
        for v in vertices {
            finite_all("polygon.vertices", v)?;
        }
        let (Some(first), Some(last)) = (vertices.first(), vertices.last()) else {
            return Err(invalid("polygon is not closed: its last vertex must repeat the first"));
        };
        if vertices.len() < 2 || first != last {
            return Err(invalid("polygon is not closed: its last vertex must repeat the first"));
        }
        let v = vertices.get(..vertices.len() - 1).unwrap_or(&[]);
        let n = v.len();
        if n < 3 {
            return Err(invalid("polygon needs at least 3 distinct vertices"));
        }
        if edges(v).any(|(a, b)| a == b) {
            return Err(invalid("polygon has two equal consecutive vertices"));
        }
        for (i, (a, b)) in edges(v).enumerate() {
            for (j, (c, d)) in edges(v).enumerate().skip(i + 1) {
                if j == i + 1 || (i == 0 && j == n - 1) {
                    // Neighbours share one vertex; they must not fold back onto each other.
                    let (p, q, r) = if j == i + 1 { (a, b, d) } else { (c, a, b) };
                    let cross = (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0]);
                    let back = (q[0] - p[0]) * (r[0] - q[0]) + (q[1] - p[1]) * (r[1] - q[1]);
                    if cross == 0.0 && back < 0.0 {
                        return Err(invalid("polygon intersects itself"));
                    }
                } else if segments_meet(a, b, c, d) {
                    return Err(invalid("polygon intersects itself"));
                }
            }
        }
        if !(area2(v).abs() > 0.0) {
            return Err(invalid("polygon has zero area"));
        }
        let start = self.n_vertices as usize;
        let Some(slots) = self.vertices.get_mut(start..start + n) else {
            return Err(Error::Capacity {
                what: "polygon vertices",
                needed: start + n,
                capacity: MAX_VERTICES,
            });
        };
        slots.copy_from_slice(v);
        self.n_vertices += n as u16;
        let leaf = Primitive::Polygon {
            start: start as u16,
            len: n as u16,
        };
        match self.push_node(Node::Leaf(leaf)) {
            Ok(id) => Ok(id),
            Err(e) => {
                self.n_vertices = start as u16;
                Err(e)
            }
        }
    }

    /// Points in `a` or `b`.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] for a node that does not exist; [`Error::Capacity`] when full.
    pub fn union(&mut self, a: u8, b: u8) -> Result<u8> {
        let (a, b) = (self.child(a)?, self.child(b)?);
        self.push_node(Node::Union(a, b))
    }

    /// Points in both `a` and `b`.
    ///
    /// # Errors
    ///
    /// As [`Shape::union`].
    pub fn intersection(&mut self, a: u8, b: u8) -> Result<u8> {
        let (a, b) = (self.child(a)?, self.child(b)?);
        self.push_node(Node::Intersection(a, b))
    }

    /// Points in `a` and not in `b`.
    ///
    /// # Errors
    ///
    /// As [`Shape::union`].
    pub fn difference(&mut self, a: u8, b: u8) -> Result<u8> {
        let (a, b) = (self.child(a)?, self.child(b)?);
        self.push_node(Node::Difference(a, b))
    }

    /// Points not in `a`.
    ///
    /// # Errors
    ///
    /// As [`Shape::union`].
    pub fn complement(&mut self, a: u8) -> Result<u8> {
        let a = self.child(a)?;
        self.push_node(Node::Complement(a))
    }

    fn check(&self) -> Result<usize> {
        if self.n_nodes == 0 {
            return Err(invalid("shape has no region"));
        }
        Ok(self.root as usize)
    }

    fn polygon_vertices(&self, start: u16, len: u16) -> &[[f64; 2]] {
        let (s, n) = (start as usize, len as usize);
        self.vertices.get(s..s + n).unwrap_or(&[])
    }

    /// Evaluates the tree bottom-up: `leaf(index, primitive)` at the leaves, `combine(node, a, b)`
    /// at the operations (`b` unused by a complement); returns the root's value.
    fn fold<V: Copy + Default>(&self, mut leaf: impl FnMut(usize, &Primitive<D>) -> V, combine: impl Fn(&Node<D>, V, V) -> V) -> Result<V> {
        let root = self.check()?;
        let mut val = [V::default(); MAX_NODES];
        let get = |val: &[V; MAX_NODES], a: &u8| val.get(*a as usize).copied().unwrap_or_default();
        for (i, n) in self.nodes().iter().enumerate().take(root + 1) {
            let x = match n {
                Node::Leaf(p) => leaf(i, p),
                Node::Union(a, b) | Node::Intersection(a, b) | Node::Difference(a, b) => combine(n, get(&val, a), get(&val, b)),
                Node::Complement(a) => combine(n, get(&val, a), V::default()),
            };
            if let Some(slot) = val.get_mut(i) {
                *slot = x;
            }
        }
        Ok(val.get(root).copied().unwrap_or_default())
    }

    /// `true` if `p` is inside the shape (closed primitives; a point on a surface may go either
    /// way after a difference).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node.
    pub fn contains(&self, p: &[f64; D]) -> Result<bool> {
        self.fold(
            |_, leaf| self.leaf_contains(leaf, p),
            |n, a, b| match n {
                Node::Union(..) => a || b,
                Node::Intersection(..) => a && b,
                Node::Difference(..) => a && !b,
                Node::Complement(_) => !a,
                Node::Leaf(_) => a,
            },
        )
    }

    fn leaf_contains(&self, leaf: &Primitive<D>, p: &[f64; D]) -> bool {
        match *leaf {
            Primitive::Box { lo, hi } => (0..D).all(|k| p[k] >= lo[k] && p[k] <= hi[k]),
            Primitive::Ball { center, radius } => {
                let mut s = 0.0;
                for k in 0..D {
                    s += (p[k] - center[k]) * (p[k] - center[k]);
                }
                s <= radius * radius
            }
            Primitive::Cylinder { .. } | Primitive::HalfSpace { .. } | Primitive::Polygon { .. } => self.leaf_distance(leaf, p).0 <= 0.0,
        }
    }

    /// Signed distance to the surface of a primitive (negative inside; exact for every primitive
    /// but the box's and the cylinder's corners, where it is a lower bound of the distance) and
    /// its gradient, the outward normal of the nearest surface point (zero where undefined).
    fn leaf_distance(&self, leaf: &Primitive<D>, p: &[f64; D]) -> (f64, [f64; D]) {
        let mut g = [0.0; D];
        match *leaf {
            Primitive::Box { lo, hi } => {
                // Per axis: q = |p - c| - h (positive outside that slab).
                let mut outside = 0.0;
                let mut inside = f64::NEG_INFINITY;
                let mut arg = 0;
                let mut q = [0.0; D];
                for k in 0..D {
                    let c = 0.5 * (lo[k] + hi[k]);
                    let h = 0.5 * (hi[k] - lo[k]);
                    let s = if p[k] >= c { 1.0 } else { -1.0 };
                    q[k] = (p[k] - c).abs() - h;
                    if q[k] > 0.0 {
                        outside += q[k] * q[k];
                        g[k] = s * q[k];
                    }
                    if q[k] > inside {
                        inside = q[k];
                        arg = k;
                    }
                }
                if outside > 0.0 {
                    let d = libm::sqrt(outside);
                    for x in g.iter_mut() {
                        *x /= d;
                    }
                    (d, g)
                } else {
                    let c = 0.5 * (lo[arg] + hi[arg]);
                    g[arg] = if p[arg] >= c { 1.0 } else { -1.0 };
                    (inside, g)
                }
            }
            Primitive::Ball { center, radius } => {
                let mut e = [0.0; D];
                for k in 0..D {
                    e[k] = p[k] - center[k];
                }
                let r = norm(&e);
                if r > 0.0 {
                    for k in 0..D {
                        g[k] = e[k] / r;
                    }
                }
                (r - radius, g)
            }
            Primitive::Cylinder {
                center,
                axis,
                radius,
                half_length,
            } => {
                let mut e = [0.0; D];
                for k in 0..D {
                    e[k] = p[k] - center[k];
                }
                let t = dot(&e, &axis);
                let mut perp = e;
                for k in 0..D {
                    perp[k] -= t * axis[k];
                }
                let r = norm(&perp);
                let dr = r - radius;
                let da = t.abs() - half_length;
                let mut gr = [0.0; D];
                if r > 0.0 {
                    for k in 0..D {
                        gr[k] = perp[k] / r;
                    }
                }
                let sa = if t >= 0.0 { 1.0 } else { -1.0 };
                if dr > 0.0 && da > 0.0 {
                    let d = libm::sqrt(dr * dr + da * da);
                    for k in 0..D {
                        g[k] = (dr * gr[k] + da * sa * axis[k]) / d;
                    }
                    (d, g)
                } else if dr >= da {
                    (dr, gr)
                } else {
                    for k in 0..D {
                        g[k] = sa * axis[k];
                    }
                    (da, g)
                }
            }
            Primitive::HalfSpace { point, normal } => {
                let mut e = [0.0; D];
                for k in 0..D {
                    e[k] = p[k] - point[k];
                }
                (dot(&e, &normal), normal)
            }
            Primitive::Polygon { start, len } => {
                let v = self.polygon_vertices(start, len);
                let q = [p[0], p.get(1).copied().unwrap_or(0.0)];
                let orient = if area2(v) > 0.0 { 1.0 } else { -1.0 };
                let mut best = f64::INFINITY;
                let mut away = [0.0, 0.0];
                let mut edge_normal = [0.0, 0.0];
                let mut inside = false;
                for (a, b) in edges(v) {
                    // Crossing number along +x.
                    if (a[1] > q[1]) != (b[1] > q[1]) {
                        let xc = a[0] + (q[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                        if q[0] < xc {
                            inside = !inside;
                        }
                    }
                    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                    let t = (((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
                    let (dx, dy) = (q[0] - (a[0] + t * ex), q[1] - (a[1] + t * ey));
                    let d = libm::sqrt(dx * dx + dy * dy);
                    if d < best {
                        best = d;
                        away = [dx, dy];
                        // Right of the travel for a counter-clockwise polygon.
                        let l = libm::sqrt(ex * ex + ey * ey);
                        edge_normal = [orient * ey / l, -orient * ex / l];
                    }
                }
                // The gradient of the signed distance: away from the nearest surface point
                // outside, towards it inside; on the surface, the edge's normal.
                let dir = if best > 0.0 {
                    let s = if inside { -1.0 } else { 1.0 };
                    [s * away[0] / best, s * away[1] / best]
                } else {
                    edge_normal
                };
                if D == 2 {
                    g[0] = dir[0];
                    g[1] = dir[1];
                }
                (if inside { -best } else { best }, g)
            }
        }
    }

    /// Signed distance from `p` to the shape's surface (negative inside): the usual min / max
    /// combination of the primitives' distances, exact where one primitive's surface is nearest
    /// and a lower bound near edges where surfaces meet.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node.
    pub fn distance(&self, p: &[f64; D]) -> Result<f64> {
        self.distance_and_normal(p).map(|(d, _)| d)
    }

    /// The outward unit normal of the surface nearest to `p` (the gradient of [`Shape::distance`]).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node, or the normal is undefined at `p` (the centre
    /// of a ball, a point on a cylinder's axis).
    pub fn normal(&self, p: &[f64; D]) -> Result<[f64; D]> {
        let (_, n) = self.distance_and_normal(p)?;
        if norm(&n) > 0.5 {
            Ok(n)
        } else {
            Err(invalid("surface normal undefined at this point"))
        }
    }

    fn distance_and_normal(&self, p: &[f64; D]) -> Result<(f64, [f64; D])> {
        self.distance_normal_leaf(p).map(|(d, n, _)| (d, n))
    }

    /// The node index of the leaf (primitive) whose surface is nearest to `p` in the sense of
    /// [`Shape::distance`]: the primitive whose signed distance the min / max combination took,
    /// the same one whose gradient [`Shape::normal`] gives.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node.
    pub fn nearest_leaf(&self, p: &[f64; D]) -> Result<u8> {
        self.distance_normal_leaf(p).map(|(_, _, l)| l)
    }

    /// The leaves (bit `k`: node `k`, a [`Node::Leaf`]) whose surface may cross the box
    /// `lo..hi` (conservative, as [`Shape::measure_in`] classifies), among the nodes up to the
    /// root.
    pub fn leaves_crossing(&self, lo: &[f64; D], hi: &[f64; D]) -> u16 {
        let mut mask = 0u16;
        for (i, n) in self.nodes().iter().enumerate().take(self.root as usize + 1) {
            if let Node::Leaf(p) = n {
                if self.classify_leaf(p, lo, hi) == Class::Crossed {
                    mask |= 1u16 << (i as u32 & 15);
                }
            }
        }
        mask
    }

    /// The leaves of the tree under the root (bit `k`: node `k`).
    pub fn leaves(&self) -> u16 {
        let mut mask = 0u16;
        for (i, n) in self.nodes().iter().enumerate().take(self.root as usize + 1) {
            if let Node::Leaf(_) = n {
                mask |= 1u16 << (i as u32 & 15);
            }
        }
        mask
    }

    /// The measure of the shape's surface (length in 2D, area in 3D) inside the box `lo..hi`,
    /// and the part of it on the surfaces of the leaves in `part` (bit `k`: node `k`) \[m^(D-1)\].
    ///
    /// Computed as [`Shape::measure_in`] computes volumes, without closed forms: the box is
    /// halved down to `depth` levels (at most [`MAX_DEPTH`]) where the shape's surface may cross
    /// it, and at the last level the plane tangent to the surface at the nearest point to the
    /// leaf box's centre is clipped to the leaf box (its length or area), attributed to the
    /// primitive whose surface is nearest ([`Shape::nearest_leaf`]). Second order in the leaf
    /// size: at 8 levels in 2D (4 in 3D) the error is far below 1e-4 relative for curvature radii
    /// of a few boxes. A surface lying exactly on a face of the box is counted by neither side
    /// (the box is classified inside or outside).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node or the box is not finite.
    pub fn surface_in(&self, lo: &[f64; D], hi: &[f64; D], part: u16, depth: u32) -> Result<(f64, f64)> {
        self.check()?;
        finite_all("box", lo)?;
        finite_all("box", hi)?;
        let mut acc = (0.0, 0.0);
        self.surface_rec(lo, hi, 0, depth.min(MAX_DEPTH), part, &mut acc)?;
        Ok(acc)
    }

    fn surface_rec(&self, lo: &[f64; D], hi: &[f64; D], depth: u32, max: u32, part: u16, acc: &mut (f64, f64)) -> Result<()> {
        if box_volume(lo, hi) <= 0.0 {
            return Ok(());
        }
        let mut leaves = [Class::Outside; MAX_NODES];
        let (c, _, _) = self.classify(lo, hi, &mut leaves)?;
        if c != Class::Crossed {
            return Ok(());
        }
        if depth >= max {
            let mut mid = [0.0; D];
            for k in 0..D {
                mid[k] = 0.5 * (lo[k] + hi[k]);
            }
            let (d, n, leaf) = self.distance_normal_leaf(&mid)?;
            if norm(&n) < 0.5 {
                return Ok(());
            }
            let mut y = mid;
            for k in 0..D {
                y[k] -= d * n[k];
            }
            let a = plane_in_box(&y, &n, lo, hi);
            acc.0 += a;
            if part >> (leaf as u32 & 15) & 1 == 1 {
                acc.1 += a;
            }
            return Ok(());
        }
        for corner in 0..(1usize << D) {
            let (mut a, mut b) = (*lo, *hi);
            for k in 0..D {
                let m = 0.5 * (lo[k] + hi[k]);
                if corner >> k & 1 == 0 {
                    b[k] = m;
                } else {
                    a[k] = m;
                }
            }
            self.surface_rec(&a, &b, depth + 1, max, part, acc)?;
        }
        Ok(())
    }

    fn distance_normal_leaf(&self, p: &[f64; D]) -> Result<(f64, [f64; D], u8)> {
        #[derive(Clone, Copy)]
        struct Dn<const D: usize>(f64, [f64; D], u8);
        impl<const D: usize> Default for Dn<D> {
            fn default() -> Self {
                Dn(0.0, [0.0; D], 0)
            }
        }
        let neg = |x: Dn<D>| {
            let mut g = x.1;
            for v in g.iter_mut() {
                *v = -*v;
            }
            Dn(-x.0, g, x.2)
        };
        let r = self.fold(
            |i, leaf| {
                let (d, g) = self.leaf_distance(leaf, p);
                Dn(d, g, i as u8)
            },
            |n, a, b| match n {
                Node::Union(..) => {
                    if b.0 < a.0 {
                        b
                    } else {
                        a
                    }
                }
                Node::Intersection(..) => {
                    if b.0 > a.0 {
                        b
                    } else {
                        a
                    }
                }
                Node::Difference(..) => {
                    let nb = neg(b);
                    if nb.0 > a.0 {
                        nb
                    } else {
                        a
                    }
                }
                Node::Complement(_) => neg(a),
                Node::Leaf(_) => a,
            },
        )?;
        Ok((r.0, r.1, r.2))
    }

    /// Where the box `lo..hi` lies against one primitive (conservative: `Crossed` may be said of
    /// a box the surface only nearly touches).
    fn classify_leaf(&self, leaf: &Primitive<D>, lo: &[f64; D], hi: &[f64; D]) -> Class {
        match *leaf {
            Primitive::Box { lo: a, hi: b } => {
                if (0..D).any(|k| hi[k] <= a[k] || lo[k] >= b[k]) {
                    Class::Outside
                } else if (0..D).all(|k| lo[k] >= a[k] && hi[k] <= b[k]) {
                    Class::Inside
                } else {
                    Class::Crossed
                }
            }
            Primitive::Ball { center, radius } => {
                let (mut near, mut far) = (0.0, 0.0);
                for k in 0..D {
                    let c = center[k].max(lo[k]).min(hi[k]) - center[k];
                    near += c * c;
                    let f = (lo[k] - center[k]).abs().max((hi[k] - center[k]).abs());
                    far += f * f;
                }
                if near >= radius * radius {
                    Class::Outside
                } else if far <= radius * radius {
                    Class::Inside
                } else {
                    Class::Crossed
                }
            }
            Primitive::HalfSpace { point, normal } => {
                // Support of the box along the normal.
                let (mut min, mut max) = (0.0, 0.0);
                for k in 0..D {
                    let (u, v) = ((lo[k] - point[k]) * normal[k], (hi[k] - point[k]) * normal[k]);
                    min += u.min(v);
                    max += u.max(v);
                }
                if min >= 0.0 {
                    Class::Outside
                } else if max <= 0.0 {
                    Class::Inside
                } else {
                    Class::Crossed
                }
            }
            Primitive::Cylinder { .. } | Primitive::Polygon { .. } => {
                let mut c = [0.0; D];
                let mut h2 = 0.0;
                for k in 0..D {
                    c[k] = 0.5 * (lo[k] + hi[k]);
                    h2 += 0.25 * (hi[k] - lo[k]) * (hi[k] - lo[k]);
                }
                // The distance is exact or a lower bound of the true distance, so a ball of the
                // box's half-diagonal that it clears is clear of the surface.
                let (d, _) = self.leaf_distance(leaf, &c);
                let r = libm::sqrt(h2) * (1.0 + 1e-12);
                if d > r {
                    Class::Outside
                } else if d < -r {
                    Class::Inside
                } else {
                    Class::Crossed
                }
            }
        }
    }

    /// The measure of one primitive inside the box, in closed form where one is implemented.
    fn leaf_measure(&self, leaf: &Primitive<D>, lo: &[f64; D], hi: &[f64; D]) -> Option<f64> {
        match *leaf {
            Primitive::Box { lo: a, hi: b } => {
                let mut v = 1.0;
                for k in 0..D {
                    v *= (hi[k].min(b[k]) - lo[k].max(a[k])).max(0.0);
                }
                Some(v)
            }
            Primitive::Ball { center, radius } => match D {
                1 => Some((hi[0].min(center[0] + radius) - lo[0].max(center[0] - radius)).max(0.0)),
                2 => Some(disk_in_rect([center[0], center[1]], radius, [lo[0], lo[1]], [hi[0], hi[1]])),
                _ => None,
            },
            Primitive::HalfSpace { point, normal } => {
                // Axis-aligned normal (any dimension), or any normal in 2D (a polygon clip).
                let axis = (0..D).find(|&k| normal[k].abs() == 1.0);
                if let Some(k) = axis {
                    let (mut a, mut b) = (*lo, *hi);
                    if normal[k] > 0.0 {
                        b[k] = b[k].min(point[k]);
                    } else {
                        a[k] = a[k].max(point[k]);
                    }
                    return Some(box_volume(&a, &b));
                }
                if D == 2 {
                    // The half-plane inside the box is a polygon: integrate over the box's
                    // boundary clipped by a large square around the box.
                    let (n, q) = ([normal[0], normal[1]], [point[0], point[1]]);
                    let big = 4.0 * (hi[0] - lo[0]).abs().max((hi[1] - lo[1]).abs()) + (q[0] - lo[0]).abs() + (q[1] - lo[1]).abs();
                    let t = [-n[1], n[0]];
                    // The big square's side inside the half-plane: a rectangle along the line.
                    let p0 = [q[0] - big * t[0], q[1] - big * t[1]];
                    let p1 = [q[0] + big * t[0], q[1] + big * t[1]];
                    let p2 = [p1[0] - 2.0 * big * n[0], p1[1] - 2.0 * big * n[1]];
                    let p3 = [p0[0] - 2.0 * big * n[0], p0[1] - 2.0 * big * n[1]];
                    let poly = [p0, p3, p2, p1];
                    return Some(polygon_in_rect(&poly, [lo[0], lo[1]], [hi[0], hi[1]]));
                }
                None
            }
            Primitive::Cylinder {
                center,
                axis,
                radius,
                half_length,
            } => {
                let k = (0..D).find(|&k| axis[k].abs() == 1.0)?;
                let (i, j) = ((k + 1) % D, (k + 2) % D);
                let len = (hi[k].min(center[k] + half_length) - lo[k].max(center[k] - half_length)).max(0.0);
                let at = |x: &[f64; D], a: usize| x.get(a).copied().unwrap_or(0.0);
                Some(len * disk_in_rect([at(&center, i), at(&center, j)], radius, [at(lo, i), at(lo, j)], [at(hi, i), at(hi, j)]))
            }
            Primitive::Polygon { start, len } => {
                if D != 2 {
                    return None;
                }
                Some(polygon_in_rect(self.polygon_vertices(start, len), [lo[0], lo[1]], [hi[0], hi[1]]))
            }
        }
    }

    /// Classifies the box against every primitive, and the tree from those classes; `crossed`
    /// receives the index of the last crossed primitive and their number.
    fn classify(&self, lo: &[f64; D], hi: &[f64; D], leaves: &mut [Class; MAX_NODES]) -> Result<(Class, usize, usize)> {
        let mut count = 0;
        let mut last = 0;
        for (i, (n, slot)) in self.nodes().iter().zip(leaves.iter_mut()).enumerate() {
            if let Node::Leaf(p) = n {
                *slot = self.classify_leaf(p, lo, hi);
                if *slot == Class::Crossed {
                    count += 1;
                    last = i;
                }
            }
        }
        let c = self.tree_class(leaves)?;
        Ok((c, last, count))
    }

    fn tree_class(&self, leaves: &[Class; MAX_NODES]) -> Result<Class> {
        #[derive(Clone, Copy, PartialEq)]
        struct C(Class);
        impl Default for C {
            fn default() -> Self {
                C(Class::Outside)
            }
        }
        let r = self.fold(
            |i, _| C(leaves.get(i).copied().unwrap_or(Class::Crossed)),
            |n, a, b| {
                use Class::*;
                C(match n {
                    Node::Union(..) => match (a.0, b.0) {
                        (Inside, _) | (_, Inside) => Inside,
                        (Outside, Outside) => Outside,
                        _ => Crossed,
                    },
                    Node::Intersection(..) => match (a.0, b.0) {
                        (Outside, _) | (_, Outside) => Outside,
                        (Inside, Inside) => Inside,
                        _ => Crossed,
                    },
                    Node::Difference(..) => match (a.0, b.0) {
                        (Outside, _) | (_, Inside) => Outside,
                        (Inside, Outside) => Inside,
                        _ => Crossed,
                    },
                    Node::Complement(_) => match a.0 {
                        Inside => Outside,
                        Outside => Inside,
                        Crossed => Crossed,
                    },
                    Node::Leaf(_) => a.0,
                })
            },
        )?;
        Ok(r.0)
    }

    /// The measure of the shape inside the box `lo..hi` (see the module documentation).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no node or the box is not finite.
    pub fn measure_in(&self, lo: &[f64; D], hi: &[f64; D]) -> Result<Measure> {
        self.check()?;
        finite_all("box", lo)?;
        finite_all("box", hi)?;
        let mut m = Measure { value: 0.0, exact: true };
        self.measure_rec(lo, hi, 0, &mut m)?;
        Ok(m)
    }

    fn measure_rec(&self, lo: &[f64; D], hi: &[f64; D], depth: u32, m: &mut Measure) -> Result<()> {
        let vol = box_volume(lo, hi);
        if vol <= 0.0 {
            return Ok(());
        }
        let mut leaves = [Class::Outside; MAX_NODES];
        let (c, last, count) = self.classify(lo, hi, &mut leaves)?;
        match c {
            Class::Inside => {
                m.value += vol;
                return Ok(());
            }
            Class::Outside => return Ok(()),
            Class::Crossed => {}
        }
        if count == 1 {
            // The tree is the crossed primitive or its complement inside this box.
            let set = |c: Class, leaves: &mut [Class; MAX_NODES]| {
                if let Some(x) = leaves.get_mut(last) {
                    *x = c;
                }
            };
            set(Class::Inside, &mut leaves);
            let with = self.tree_class(&leaves)?;
            set(Class::Outside, &mut leaves);
            let without = self.tree_class(&leaves)?;
            if let Some(Node::Leaf(p)) = self.nodes().get(last) {
                if let Some(v) = self.leaf_measure(p, lo, hi) {
                    let v = v.max(0.0).min(vol);
                    m.value += match (with, without) {
                        (Class::Inside, Class::Outside) => v,
                        (Class::Outside, Class::Inside) => vol - v,
                        (Class::Inside, Class::Inside) => vol,
                        _ => 0.0,
                    };
                    return Ok(());
                }
            }
        }
        if depth >= MAX_DEPTH || (D == 3 && depth >= MAX_DEPTH / 2) {
            // The half-space tangent to the surface at the centre.
            let mut c = [0.0; D];
            for k in 0..D {
                c[k] = 0.5 * (lo[k] + hi[k]);
            }
            let (d, n) = self.distance_and_normal(&c)?;
            let mut w = 0.0;
            for k in 0..D {
                w += n[k].abs() * (hi[k] - lo[k]);
            }
            let f = if w > 0.0 {
                (0.5 - d / w).clamp(0.0, 1.0)
            } else if self.contains(&c)? {
                1.0
            } else {
                0.0
            };
            m.value += f * vol;
            m.exact = false;
            return Ok(());
        }
        // Split in 2^D halves.
        for corner in 0..(1usize << D) {
            let (mut a, mut b) = (*lo, *hi);
            for k in 0..D {
                let mid = 0.5 * (lo[k] + hi[k]);
                if corner >> k & 1 == 0 {
                    b[k] = mid;
                } else {
                    a[k] = mid;
                }
            }
            self.measure_rec(&a, &b, depth + 1, m)?;
        }
        Ok(())
    }
}

/// Area of a simple polygon (either orientation) inside the rectangle `lo..hi`: Green's theorem
/// over its edges clipped to the rectangle's `x` range, each edge's height clamped to its `y`
/// range.
fn polygon_in_rect(v: &[[f64; 2]], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let s: f64 = edges(v).map(|(a, b)| edge_integral(a, b, lo, hi)).sum();
    // Counter-clockwise: the top edges run right to left, so the sum is minus the area.
    let a = if area2(v) > 0.0 { -s } else { s };
    a.max(0.0)
}

/// Area of the half-plane `(x - q) . n <= 0` (`n` any non-zero vector) inside the rectangle
/// `lo..hi`: the polygon of a large rectangle along the line, clipped (Green's theorem).
fn half_plane_in_rect(n: [f64; 2], q: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let l = libm::sqrt(n[0] * n[0] + n[1] * n[1]);
    if !(l > 0.0) {
        return 0.0;
    }
    let n = [n[0] / l, n[1] / l];
    let big = 4.0 * (hi[0] - lo[0]).abs().max((hi[1] - lo[1]).abs()) + (q[0] - lo[0]).abs() + (q[1] - lo[1]).abs();
    let t = [-n[1], n[0]];
    let p0 = [q[0] - big * t[0], q[1] - big * t[1]];
    let p1 = [q[0] + big * t[0], q[1] + big * t[1]];
    let p2 = [p1[0] - 2.0 * big * n[0], p1[1] - 2.0 * big * n[1]];
    let p3 = [p0[0] - 2.0 * big * n[0], p0[1] - 2.0 * big * n[1]];
    polygon_in_rect(&[p0, p3, p2, p1], lo, hi)
}

/// The measure of the plane (a line in 2D) through `y` with unit normal `n` inside the box
/// `lo..hi`: the clipped segment's length in 2D, the clipped polygon's area in 3D (its
/// projection on the axis plane most nearly parallel to it, over `|n_k|`), the box's length in
/// 1D if the point lies in it (a point of the line counts once).
fn plane_in_box<const D: usize>(y: &[f64; D], n: &[f64; D], lo: &[f64; D], hi: &[f64; D]) -> f64 {
    match D {
        2 => {
            // The line y + s t, t = (-n1, n0), clipped by the box's slabs (Liang-Barsky).
            let t = [-n[1], n[0]];
            let (mut s0, mut s1) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..2 {
                if t[k] == 0.0 {
                    if y[k] < lo[k] || y[k] > hi[k] {
                        return 0.0;
                    }
                    continue;
                }
                let (a, b) = ((lo[k] - y[k]) / t[k], (hi[k] - y[k]) / t[k]);
                s0 = s0.max(a.min(b));
                s1 = s1.min(a.max(b));
            }
            (s1 - s0).max(0.0)
        }
        3 => {
            let mut k = 0;
            for j in 1..3 {
                if n[j].abs() > n[k].abs() {
                    k = j;
                }
            }
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let nk = n[k];
            if nk == 0.0 {
                return 0.0;
            }
            // x_k(u, v) = y_k - (n_i (u - y_i) + n_j (v - y_j)) / n_k on the plane; the
            // projection is the rectangle where lo_k <= x_k <= hi_k.
            let (rlo, rhi) = ([lo[i], lo[j]], [hi[i], hi[j]]);
            let s = nk.signum();
            // x_k <= H  <=>  -s (n_i u + n_j v) <= -s (n_i y_i + n_j y_j) + |n_k| (H - y_k)
            let below = |h: f64| {
                let a = [-s * n[i], -s * n[j]];
                let c = -s * (n[i] * y[i] + n[j] * y[j]) + nk.abs() * (h - y[k]);
                let aa = a[0] * a[0] + a[1] * a[1];
                if aa == 0.0 {
                    return if c >= 0.0 { (rhi[0] - rlo[0]) * (rhi[1] - rlo[1]) } else { 0.0 };
                }
                half_plane_in_rect(a, [a[0] * c / aa, a[1] * c / aa], rlo, rhi)
            };
            ((below(hi[k]) - below(lo[k])) / nk.abs()).max(0.0)
        }
        _ => {
            if (0..D).all(|k| y[k] >= lo[k] && y[k] < hi[k]) {
                1.0
            } else {
                0.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::lattice::{clipped_volume, Lattice};
    use crate::error::Set;
    use core::f64::consts::PI;

    fn grid_sum<const D: usize>(s: &Shape<D>, lo: [f64; D], hi: [f64; D], n: usize) -> Measure {
        // Sum of the measures over an n^D grid of boxes tiling lo..hi.
        let mut total = Measure { value: 0.0, exact: true };
        let cells = n.pow(D as u32);
        for c in 0..cells {
            let mut a = [0.0; D];
            let mut b = [0.0; D];
            let mut r = c;
            for k in 0..D {
                let i = r % n;
                r /= n;
                let h = (hi[k] - lo[k]) / n as f64;
                a[k] = lo[k] + i as f64 * h;
                b[k] = lo[k] + (i + 1) as f64 * h;
            }
            let m = s.measure_in(&a, &b).unwrap();
            total.value += m.value;
            total.exact &= m.exact;
        }
        total
    }

    /// Expected: the exact areas of a polygon (shoelace formula), of a square with a disk removed
    /// (`1 - pi r^2`) and of an annulus (`pi (R^2 - r^2)`), summed over cells that cut them
    /// anywhere, to round-off.
    #[test]
    fn areas_of_polygons_and_disks_are_exact() {
        let mut s = Shape::<2>::new();
        // An L-shaped notched rectangle: 1 x 0.5 minus a 0.2 x 0.13 notch, plus a slanted edge.
        let v = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.6, 0.5], [0.5, 0.37], [0.4, 0.5], [0.0, 0.5], [0.0, 0.0]];
        s.polygon(&v).unwrap();
        let exact = 0.5 - 0.5 * 0.2 * 0.13;
        let m = grid_sum(&s, [-0.05, -0.05], [1.05, 0.55], 37);
        assert!(m.exact);
        assert!((m.value - exact).abs() < 1e-13, "{} vs {exact}", m.value);
        // Clockwise, the same area.
        let mut cw = Shape::<2>::new();
        let mut w = v;
        w.reverse();
        cw.polygon(&w).unwrap();
        assert!((grid_sum(&cw, [-0.05, -0.05], [1.05, 0.55], 23).value - exact).abs() < 1e-13);

        let mut h = Shape::<2>::new();
        let b = h.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
        let d = h.primitive(Primitive::Ball { center: [0.43, 0.51], radius: 0.21 }).unwrap();
        h.difference(b, d).unwrap();
        let m = grid_sum(&h, [0.0, 0.0], [1.0, 1.0], 40);
        assert!(m.exact);
        assert!((m.value - (1.0 - PI * 0.21 * 0.21)).abs() < 1e-13, "{}", m.value);

        let mut a = Shape::<2>::new();
        let outer = a.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 1.0 }).unwrap();
        let inner = a.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 0.5 }).unwrap();
        a.difference(outer, inner).unwrap();
        let m = grid_sum(&a, [-1.1, -1.1], [1.1, 1.1], 41);
        assert!(m.exact);
        assert!((m.value - PI * 0.75).abs() < 1e-13, "{}", m.value);
    }

    /// Expected: a half-plane cuts a square into the trapezoid of the closed-form area.
    #[test]
    fn slanted_half_plane() {
        let mut s = Shape::<2>::new();
        s.primitive(Primitive::HalfSpace { point: [0.5, 0.5], normal: [1.0, 2.0] }).unwrap();
        // In the unit square: the part with x + 2y <= 1.5: area = 1 - area above.
        // Line y = (1.5 - x) / 2: y from 0.75 (x=0) to 0.25 (x=1): area below = mean height 0.5.
        let m = s.measure_in(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
        assert!((m.value - 0.5).abs() < 1e-14, "{}", m.value);
        let g = grid_sum(&s, [0.0, 0.0], [1.0, 1.0], 13);
        assert!((g.value - 0.5).abs() < 1e-13);
    }

    /// Expected: a block with a cylindrical hole along z (exact: `V - pi r^2 L`), and a ball
    /// (`4/3 pi r^3`, adaptive: within 1e-4 relative at 10 cells per radius).
    #[test]
    fn volumes_in_3d() {
        let mut s = Shape::<3>::new();
        let b = s.primitive(Primitive::Box { lo: [0.0; 3], hi: [1.0, 1.0, 0.4] }).unwrap();
        let c = s
            .primitive(Primitive::Cylinder { center: [0.5, 0.45, 0.2], axis: [0.0, 0.0, 1.0], radius: 0.2, half_length: f64::INFINITY })
            .unwrap();
        s.difference(b, c).unwrap();
        let m = grid_sum(&s, [0.0; 3], [1.0, 1.0, 0.4], 20);
        assert!(m.exact);
        assert!((m.value - (0.4 - PI * 0.04 * 0.4)).abs() < 1e-13, "{}", m.value);

        let mut ball = Shape::<3>::new();
        ball.primitive(Primitive::Ball { center: [0.5; 3], radius: 0.3 }).unwrap();
        let m = grid_sum(&ball, [0.0; 3], [1.0; 3], 33);
        let exact = 4.0 / 3.0 * PI * 0.027;
        assert!(!m.exact);
        assert!(((m.value - exact) / exact).abs() < 1e-4, "{} vs {exact}", m.value);
    }

    /// Expected: the outward normal of a hole's rim points into the hole (out of the body), of
    /// a polygon's edge away from it.
    #[test]
    fn normals_point_out_of_the_body() {
        let mut s = Shape::<2>::new();
        let b = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
        let d = s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 0.3 }).unwrap();
        s.difference(b, d).unwrap();
        let n = s.normal(&[0.3 * 0.6, 0.3 * 0.8]).unwrap();
        assert!((n[0] + 0.6).abs() < 1e-12 && (n[1] + 0.8).abs() < 1e-12, "{n:?}");
        let n = s.normal(&[1.0, 0.5]).unwrap();
        assert_eq!(n, [1.0, 0.0]);
        let mut p = Shape::<2>::new();
        p.polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]).unwrap();
        let n = p.normal(&[0.5, 0.5]).unwrap();
        let r = 0.5f64.sqrt();
        assert!((n[0] - r).abs() < 1e-12 && (n[1] - r).abs() < 1e-12, "{n:?}");
        assert!(p.contains(&[0.2, 0.2]).unwrap() && !p.contains(&[0.6, 0.6]).unwrap());
    }

    /// Expected: each defect of a polygon is refused with its own message.
    #[test]
    fn bad_polygons_are_refused() {
        let mut s = Shape::<2>::new();
        let e = |r: Result<u8>| match r {
            Err(Error::Invalid { what }) => what,
            other => panic!("{other:?}"),
        };
        assert!(e(s.polygon(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])).contains("not closed"));
        assert!(e(s.polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])).contains("at least 3"));
        assert!(e(s.polygon(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])).contains("intersects itself"));
        // Collinear vertices: the closing edge runs back over the others.
        assert!(e(s.polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 0.0]])).contains("intersects itself"));
        assert!(matches!(s.primitive(Primitive::Ball { center: [0.0, 0.0], radius: -1.0 }), Err(Error::OutOfRange { .. })));
        assert!(matches!(s.contains(&[0.0, 0.0]), Err(Error::Invalid { .. })));
        assert!(s.union(0, 1).is_err());
    }

    /// Sum of the clipped volumes of one particle set of a lattice, and whether all were exact.
    fn set_volume<const D: usize>(s: &Shape<D>, lat: &Lattice<f64, D>, set: Set) -> (f64, bool, f64) {
        let (mut v, mut exact, mut smallest) = (0.0, true, 1.0f64);
        for i in 0..lat.len(set) {
            let (m, f) = clipped_volume(s, lat, set, i).unwrap();
            v += m.value;
            exact &= m.exact;
            if f > 0.0 {
                smallest = smallest.min(f);
            }
        }
        (v, exact, smallest)
    }

    /// Expected (the acceptance's four bodies, 20 spacings per radius): both particle sets'
    /// volumes sum to the exact measure: a disk with a hole (`pi (R^2 - r^2)`, off-centre hole),
    /// a quarter annulus (`pi (b^2 - a^2) / 4`), a V-notched rectangle (shoelace) and a block
    /// with a cylindrical hole along z (`V - pi r^2 L`), all to 1e-12 relative: closed forms.
    #[test]
    fn particle_volumes_sum_to_the_body() {
        let close = |a: f64, b: f64| ((a - b) / b).abs() < 1e-12;
        // Disk of radius 1 with a hole of radius 0.25 at (0.3, 0.1); dx = 0.25 / 20.
        let mut s = Shape::<2>::new();
        let d = s.primitive(Primitive::Ball { center: [1.0, 1.0], radius: 1.0 }).unwrap();
        let h = s.primitive(Primitive::Ball { center: [1.3, 1.1], radius: 0.25 }).unwrap();
        s.difference(d, h).unwrap();
        let lat = Lattice::<f64, 2>::new([161, 161], [2.0, 2.0]).unwrap();
        let exact = PI * (1.0 - 0.0625);
        for set in [Set::Real, Set::Virtual] {
            let (v, ex, _) = set_volume(&s, &lat, set);
            assert!(ex && close(v, exact), "{set}: {v} vs {exact}");
        }
        // Quarter annulus a = 1, b = 2, 20 spacings across the wall.
        let mut q = Shape::<2>::new();
        let o = q.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 2.0 }).unwrap();
        let i = q.primitive(Primitive::Ball { center: [0.0, 0.0], radius: 1.0 }).unwrap();
        q.difference(o, i).unwrap();
        let lat = Lattice::<f64, 2>::new([41, 41], [2.0, 2.0]).unwrap();
        let exact = PI * 3.0 / 4.0;
        for set in [Set::Real, Set::Virtual] {
            let (v, ex, smallest) = set_volume(&q, &lat, set);
            assert!(ex && close(v, exact), "{set}: {v} vs {exact}");
            assert!(smallest > 0.0);
        }
        // V-notched rectangle 0.5 x 1, notch 0.1 deep and 0.1 wide at mid-height of x = 0.
        let mut n = Shape::<2>::new();
        n.polygon(&[[0.0, 0.0], [0.5, 0.0], [0.5, 1.0], [0.0, 1.0], [0.0, 0.55], [0.1, 0.5], [0.0, 0.45], [0.0, 0.0]]).unwrap();
        let lat = Lattice::<f64, 2>::new([21, 41], [0.5, 1.0]).unwrap();
        let exact = 0.5 - 0.5 * 0.1 * 0.1;
        for set in [Set::Real, Set::Virtual] {
            let (v, ex, _) = set_volume(&n, &lat, set);
            assert!(ex && close(v, exact), "{set}: {v} vs {exact}");
        }
        // Block 1 x 1 x 0.2 with a hole of radius 0.25 along z through (0.5, 0.5).
        let mut b = Shape::<3>::new();
        let bx = b.primitive(Primitive::Box { lo: [0.0; 3], hi: [1.0, 1.0, 0.2] }).unwrap();
        let c = b
            .primitive(Primitive::Cylinder { center: [0.5, 0.5, 0.1], axis: [0.0, 0.0, 1.0], radius: 0.25, half_length: f64::INFINITY })
            .unwrap();
        b.difference(bx, c).unwrap();
        let lat = Lattice::<f64, 3>::new([81, 81, 17], [1.0, 1.0, 0.2]).unwrap();
        let exact = 0.2 * (1.0 - PI * 0.0625);
        for set in [Set::Real, Set::Virtual] {
            let (v, ex, _) = set_volume(&b, &lat, set);
            assert!(ex && close(v, exact), "{set}: {v} vs {exact}");
        }
    }

    /// Expected: a sphere's particle volumes (adaptive, not closed form) within 1e-3 of
    /// `4/3 pi r^3` at 20 spacings per radius (the acceptance's bound for curved shapes).
    #[test]
    fn sphere_volumes_within_the_stated_accuracy() {
        let mut s = Shape::<3>::new();
        s.primitive(Primitive::Ball { center: [0.5; 3], radius: 0.4 }).unwrap();
        let lat = Lattice::<f64, 3>::new([41, 41, 41], [1.0; 3]).unwrap();
        let exact = 4.0 / 3.0 * PI * 0.064;
        let (v, ex, _) = set_volume(&s, &lat, Set::Real);
        assert!(!ex);
        assert!(((v - exact) / exact).abs() < 1e-3, "{v} vs {exact}");
    }
}
