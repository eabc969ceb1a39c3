//! Real and virtual particle sets on a structured lattice (Fig. 1 and Fig. 2), their Voronoi
//! volumes, and the neighbour search.
//!
//! Real particles sit on the nodes of a regular grid with `n[k]` nodes along axis `k`, spacing
//! `dx[k]`, the first node at the origin. Virtual particles sit at the cell centroids (mid-points in
//! 1D). Volumes follow Fig. 2: a real particle owns the part of the body closer to it than to any
//! other real particle (`dx` per axis, halved on a face), a virtual particle its whole cell.
//!
//! The neighbour search is a cell-grid search whose cells are the lattice cells themselves: the
//! candidates of a ball are the lattice indices inside the ball's bounding box, found by index
//! arithmetic in O(1) per target, so building all neighbour lists is O(N). It runs once, on the
//! reference configuration (Lagrangian kernel).

use crate::error::{positive, Error, Result, Set};
use crate::domain::shape::{box_volume, Measure, Shape};
use crate::num::Real;

/// A face of the lattice's bounding box: `axis` and whether it is the low (`x = 0`) or high side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Face {
    /// 0 = x, 1 = y, 2 = z.
    pub axis: u8,
    /// `false`: the face at coordinate 0; `true`: the face at the far end.
    pub high: bool,
}

impl Face {
    /// Not a face of the box: the surface of the body's shape ([`Lattice::with_body`]), which a
    /// condition reaches on the particles whose Voronoi cell the shape cuts
    /// ([`Lattice::on_surface`]).
    pub const SURFACE: Face = Face { axis: 3, high: false };

    /// The face at coordinate 0 of `axis`.
    pub const fn low(axis: u8) -> Self {
        Face { axis, high: false }
    }
    /// The face at the far end of `axis`.
    pub const fn high(axis: u8) -> Self {
        Face { axis, high: true }
    }
    /// This face's bit in a mask of faces: `1 << (2 axis + high)`; `1 << 6` for
    /// [`Face::SURFACE`] (0 for any other axis above 2).
    pub const fn bit(&self) -> u8 {
        if self.axis == 3 && !self.high {
            return 1 << 6;
        }
        if self.axis > 2 {
            return 0;
        }
        1 << (2 * self.axis + self.high as u8)
    }
}

/// A structured lattice of real particles with the virtual particles at its cell centroids.
///
/// Real particle `i` sits at a lattice node; virtual particle `I` at the centroid of a cell
/// (Fig. 2). Volumes are the Voronoi volumes: a boundary node owns half a cell (a quarter at a
/// 2D corner).
///
/// # Examples
///
/// The paper's specimen: 21 x 41 real particles on 0.5 m x 1 m.
///
/// ```
/// use tsph::{Lattice, Set};
///
/// let lat = Lattice::<f64, 2>::new([21, 41], [0.5, 1.0])?;
/// assert_eq!(lat.len(Set::Real), 861);
/// assert_eq!(lat.len(Set::Virtual), 800);
/// assert_eq!(lat.spacing(), [0.025, 0.025]);
/// assert_eq!(lat.position(Set::Virtual, 0), [0.0125, 0.0125]);
/// # Ok::<(), tsph::Error>(())
/// ```
///
/// **Bodies of other shapes.** [`Lattice::with_body`] restricts the body to a [`Shape`] inside
/// the lattice's box. Particles keep their lattice indices and positions. A real particle is
/// present when the shape reaches its Voronoi cell, with that cell clipped by the shape as its
/// volume ([`clipped_volume`]). A virtual particle (a cell) is present when the shape reaches
/// it *and* all its corner nodes are present, so that no virtual particle lies outside the
/// real particles around it (a cell whose outer corners hold no material would be reached by
/// extrapolation alone, and the step is unstable there: docs/case-files.md, "Bodies"). The
/// material of such an orphan cell goes to its present face neighbour with the largest volume
/// fraction ([`Lattice::volume`]), so that the volumes of each set still sum to the body's
/// measure. An absent particle has no volume, is in no operator, and its state stays zero. A
/// lattice without a body is the whole box, with the volumes above to the bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice<T: Real, const D: usize> {
    n: [usize; D],
    dx: [T; D],
    body: Shape<D>,
}

impl<T: Real, const D: usize> Lattice<T, D> {
    /// A lattice of `n[k] >= 2` real particles along axis `k` covering `[0, extent[k]]`.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if `D` is not 1, 2 or 3; [`Error::OutOfRange`] (`particles`) if an axis
    /// has fewer than 2 particles or the total overflows; [`Error::NonFinite`] or
    /// [`Error::OutOfRange`] (`extent`) if an extent is not finite and positive.
    pub fn new(n: [usize; D], extent: [T; D]) -> Result<Self> {
        if D == 0 || D > 3 {
            return Err(Error::Invalid {
                what: "dimension must be 1, 2 or 3",
            });
        }
        let mut dx = [T::ZERO; D];
        for k in 0..D {
            if n[k] < 2 {
                return Err(Error::OutOfRange {
                    name: "particles",
                    requirement: "at least 2 along every axis",
                });
            }
            positive("extent", extent[k])?;
            dx[k] = extent[k] / T::of((n[k] - 1) as f64);
        }
        let mut total: usize = 1;
        for &nk in &n {
            total = total.checked_mul(nk).ok_or(Error::OutOfRange {
                name: "particles",
                requirement: "a count that fits in memory",
            })?;
        }
        if total > u32::MAX as usize {
            return Err(Error::OutOfRange {
                name: "particles",
                requirement: "fewer than 2^32 in total",
            });
        }
        Ok(Lattice { n, dx, body: Shape::new() })
    }

    /// The same lattice with the body restricted to `shape` (see the type's documentation).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] if the shape has no region, or no particle of the lattice lies in it.
    pub fn with_body(self, shape: Shape<D>) -> Result<Self> {
        if shape.is_empty() {
            return Err(Error::Invalid { what: "the body's shape has no region" });
        }
        let l = Lattice { body: shape, ..self };
        if !(0..l.len(Set::Real)).any(|i| l.present(Set::Real, i)) {
            return Err(Error::Invalid {
                what: "the body's region holds no particle of the lattice",
            });
        }
        Ok(l)
    }

    /// `true` if real particle `i` is on the surface of the body's shape: present, and its
    /// Voronoi cell (within the box) cut by the shape or a corner of a cell (within the box)
    /// that is absent (the surface runs through or along that cell). Always `false` without a
    /// body.
    pub fn on_surface(&self, i: usize) -> bool {
        if self.body.is_empty() || self.deep(Set::Real, i) {
            return false;
        }
        if !self.present(Set::Real, i) {
            return false;
        }
        let cut = self.fraction(Set::Real, i) < 1.0;
        cut || self.corner_of_absent_cell(i)
    }

    /// `true` if one of the cells (within the box) that real node `i` is a corner of is absent.
    fn corner_of_absent_cell(&self, i: usize) -> bool {
        let m = self.multi_index(Set::Real, i);
        for c in 0..(1usize << D) {
            let mut q = m;
            let mut inside = true;
            for (k, x) in q.iter_mut().enumerate() {
                if (c >> k) & 1 == 1 {
                    if *x == 0 {
                        inside = false;
                    } else {
                        *x -= 1;
                    }
                } else if *x + 1 >= self.n[k] {
                    inside = false;
                }
            }
            if inside && !self.present(Set::Virtual, self.linear_index(Set::Virtual, &q)) {
                return true;
            }
        }
        false
    }

    /// `true` if particle `i` of `set` lies so deep inside the body that its cell and every cell
    /// next to it hold material throughout (its lattice point at least two cell diagonals inside
    /// the shape's surface): the answer of every test below without measuring a cell.
    fn deep(&self, set: Set, i: usize) -> bool {
        let x = self.position(set, i);
        let mut p = [0.0; D];
        let mut diag = 0.0;
        for k in 0..D {
            p[k] = x[k].f64();
            let h = self.dx[k].f64();
            diag += h * h;
        }
        self.body.distance(&p).is_ok_and(|d| d < -2.0 * libm::sqrt(diag))
    }

    /// The volume fraction of particle `i`'s Voronoi cell that the shape covers, snapped
    /// ([`snap`]); 0 where it cannot be measured.
    fn fraction(&self, set: Set, i: usize) -> f64 {
        if self.deep(set, i) {
            return 1.0;
        }
        snap(clipped_volume(&self.body, self, set, i).map_or(0.0, |(_, f)| f))
    }

    /// `true` if cell `i` (virtual particle) holds material and every corner node does.
    fn cell_present(&self, i: usize) -> bool {
        if self.deep(Set::Virtual, i) {
            return true;
        }
        self.fraction(Set::Virtual, i) > 0.0 && self.corners_hold_material(i)
    }

    /// `true` if every corner node of cell `i` holds material.
    fn corners_hold_material(&self, i: usize) -> bool {
        let m = self.multi_index(Set::Virtual, i);
        (0..(1usize << D)).all(|c| {
            let mut q = m;
            for (k, x) in q.iter_mut().enumerate() {
                *x += (c >> k) & 1;
            }
            self.fraction(Set::Real, self.linear_index(Set::Real, &q)) > 0.0
        })
    }

    /// The present face neighbour of orphan cell `i` (material, but a corner without) that takes
    /// its material: the one with the largest volume fraction, the first in the order -x, +x,
    /// -y, ... on a tie; `None` if no face neighbour is present.
    fn heir(&self, i: usize) -> Option<usize> {
        let m = self.multi_index(Set::Virtual, i);
        let d = self.dims(Set::Virtual);
        let mut best: Option<(usize, f64)> = None;
        for k in 0..D {
            for up in [false, true] {
                let mut q = m;
                if up {
                    if q[k] + 1 >= d[k] {
                        continue;
                    }
                    q[k] += 1;
                } else {
                    if q[k] == 0 {
                        continue;
                    }
                    q[k] -= 1;
                }
                let j = self.linear_index(Set::Virtual, &q);
                if !self.cell_present(j) {
                    continue;
                }
                let f = self.fraction(Set::Virtual, j);
                if best.is_none_or(|(_, g)| f > g) {
                    best = Some((j, f));
                }
            }
        }
        best.map(|(j, _)| j)
    }

    /// The material of the orphan cells next to cell `i` whose heir it is, as a fraction of one
    /// cell's volume.
    fn inherited(&self, i: usize) -> f64 {
        let m = self.multi_index(Set::Virtual, i);
        let d = self.dims(Set::Virtual);
        let mut sum = 0.0;
        for k in 0..D {
            for up in [false, true] {
                let mut q = m;
                if up {
                    if q[k] + 1 >= d[k] {
                        continue;
                    }
                    q[k] += 1;
                } else {
                    if q[k] == 0 {
                        continue;
                    }
                    q[k] -= 1;
                }
                let j = self.linear_index(Set::Virtual, &q);
                let f = self.fraction(Set::Virtual, j);
                if f > 0.0 && !self.corners_hold_material(j) && self.heir(j) == Some(i) {
                    sum += f;
                }
            }
        }
        sum
    }

    /// The material of cells that hold some but are absent and have no present face neighbour
    /// to take it (lost from the virtual set's volume), as a fraction of one cell; 0 for most
    /// bodies. `tsph check` reports it.
    pub fn orphaned(&self) -> f64 {
        if self.body.is_empty() {
            return 0.0;
        }
        (0..self.len(Set::Virtual))
            .filter(|&i| !self.deep(Set::Virtual, i))
            .map(|i| {
                let f = self.fraction(Set::Virtual, i);
                if f > 0.0 && !self.corners_hold_material(i) && self.heir(i).is_none() {
                    f
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// The outward unit normal of the body's surface nearest to real particle `i` (the
    /// gradient of the shape's signed distance, [`Shape::normal`]), in 3 components (zero beyond
    /// `D`); zero without a body or where the normal is undefined.
    pub fn surface_normal(&self, i: usize) -> [T; 3] {
        let mut n = [T::ZERO; 3];
        if self.body.is_empty() {
            return n;
        }
        if let Ok(g) = self.body.normal(&self.surface_point(i)) {
            for (a, b) in n.iter_mut().zip(g.iter()) {
                *a = T::of(*b);
            }
        }
        n
    }

    /// Where the body's surface near real particle `i` is asked about: its node, or, for a
    /// node on a face of the lattice's box, a point a hair inside the box, so that the body's
    /// own surface through it (a hole's rim meeting a symmetry face) wins over a part of the
    /// shape's boundary that lies on the box face, which the face's conditions govern.
    fn surface_point(&self, i: usize) -> [f64; D] {
        let x = self.position(Set::Real, i);
        let m = self.multi_index(Set::Real, i);
        let mut p = [0.0; D];
        for k in 0..D {
            p[k] = x[k].f64();
            let hair = 1e-6 * self.dx[k].f64();
            if m[k] == 0 {
                p[k] += hair;
            } else if m[k] + 1 == self.n[k] {
                p[k] -= hair;
            }
        }
        p
    }

    /// Where real particle `i` lies against the body's surface: its signed distance from it
    /// (positive outside the body) \[m\], and the curvature tensor of the surfaces parallel to
    /// it there, `K = grad n` (the Hessian of the signed distance: `1 / R` along the tangent of
    /// a convex circle of radius `R`, `-1 / R` for a hole's rim), by central differences of
    /// the outward normal over `1e-3` spacings. `K` is zero where the normal is not smooth
    /// there (an edge or corner of the shape, where two primitives' surfaces meet). `(0, 0)`
    /// without a body.
    pub fn surface_offset(&self, i: usize) -> (f64, [[f64; 3]; 3]) {
        let mut k = [[0.0; 3]; 3];
        if self.body.is_empty() {
            return (0.0, k);
        }
        let p = self.surface_point(i);
        let Ok(d) = self.body.distance(&p) else { return (0.0, k) };
        let Ok(leaf) = self.body.nearest_leaf(&p) else { return (d, k) };
        for a in 0..D {
            let eps = 1e-3 * self.dx[a].f64();
            let (mut lo, mut hi) = (p, p);
            lo[a] -= eps;
            hi[a] += eps;
            let same = |q: &[f64; D]| self.body.nearest_leaf(q).is_ok_and(|l| l == leaf);
            let (Ok(nl), Ok(nh)) = (self.body.normal(&lo), self.body.normal(&hi)) else { return (d, [[0.0; 3]; 3]) };
            if !same(&lo) || !same(&hi) {
                return (d, [[0.0; 3]; 3]);
            }
            for b in 0..D {
                let g = (nh[b] - nl[b]) / (2.0 * eps);
                if !(g.abs() * self.dx[a].f64() < 1.0) {
                    return (d, [[0.0; 3]; 3]);
                }
                if let Some(row) = k.get_mut(a) {
                    if let Some(x) = row.get_mut(b) {
                        *x = g;
                    }
                }
            }
        }
        (d, k)
    }

    /// The node index of the primitive (a leaf of the body's [`Shape`]) whose surface is
    /// nearest to real particle `i` ([`Shape::nearest_leaf`], asked where
    /// [`Lattice::surface_normal`] asks): the part of the body's surface the particle belongs
    /// to. `None` without a body.
    pub fn surface_leaf(&self, i: usize) -> Option<u8> {
        if self.body.is_empty() {
            return None;
        }
        self.body.nearest_leaf(&self.surface_point(i)).ok()
    }

    /// The measure of the body's surface (length in 2D, area in 3D) inside real particle `i`'s
    /// Voronoi cell (within the lattice's box), and the part of it on the primitives `part`
    /// (bit `k`: node `k` of the body's shape) \[m^(D-1)\]: [`Shape::surface_in`] to `depth`
    /// levels of halving. `(0, 0)` without a body.
    pub fn surface_measure(&self, i: usize, part: u16, depth: u32) -> (f64, f64) {
        if self.body.is_empty() {
            return (0.0, 0.0);
        }
        let (lo, hi) = voronoi_cell(self, Set::Real, i);
        self.body.surface_in(&lo, &hi, part, depth).unwrap_or((0.0, 0.0))
    }

    /// The share of real particle `i`'s part of the body's surface (the surface inside its
    /// Voronoi cell) that lies on the primitives `part` (bit `k`: node `k` of the body's
    /// shape), from 0 to 1: a load on that part of the surface acts on the particle with this
    /// share of its traction, so that it integrates to the traction times the part's area.
    ///
    /// 1 for the whole surface (`part` holds every leaf), for a cell that only the part's
    /// primitives cross, and for a particle whose cell no primitive crosses (a corner of a cell
    /// left out of the body) when its nearest surface is the part's
    /// ([`Lattice::surface_leaf`]); 0 for a cell that no primitive of the part crosses (and,
    /// crossed by none, whose nearest surface is another's). Where the part's and other
    /// primitives' surfaces cross one cell (a junction), the ratio of their measures there
    /// ([`Lattice::surface_measure`] to [`SHARE_DEPTH`] levels).
    pub fn surface_share(&self, i: usize, part: u16) -> f64 {
        if self.body.is_empty() {
            return 0.0;
        }
        let all = self.body.leaves();
        if all & !part == 0 {
            return 1.0;
        }
        let nearest = || self.surface_leaf(i).is_some_and(|l| part >> (l as u32 & 15) & 1 == 1);
        let (lo, hi) = voronoi_cell(self, Set::Real, i);
        let crossed = self.body.leaves_crossing(&lo, &hi);
        if crossed == 0 {
            return if nearest() { 1.0 } else { 0.0 };
        }
        if crossed & !part == 0 {
            return 1.0;
        }
        if crossed & part == 0 {
            return 0.0;
        }
        let depth = if D == 3 { SHARE_DEPTH / 2 } else { SHARE_DEPTH };
        match self.body.surface_in(&lo, &hi, part, depth) {
            Ok((total, on)) if total > 0.0 => (on / total).clamp(0.0, 1.0),
            _ => {
                if nearest() {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// The body's shape, if the body is not the whole box.
    pub fn body(&self) -> Option<&Shape<D>> {
        (!self.body.is_empty()).then_some(&self.body)
    }

    /// `true` if particle `i` of `set` is part of the body: always for the whole box; else a real
    /// particle when the shape reaches its Voronoi cell, a virtual one when the shape reaches
    /// its cell and every corner node is present (see the type's documentation).
    pub fn present(&self, set: Set, i: usize) -> bool {
        if self.body.is_empty() {
            return true;
        }
        match set {
            Set::Real => self.fraction(Set::Real, i) > 0.0,
            Set::Virtual => self.cell_present(i),
        }
    }

    /// Real particles per axis.
    pub fn counts(&self) -> [usize; D] {
        self.n
    }

    /// Particle spacing per axis \[m\].
    pub fn spacing(&self) -> [T; D] {
        self.dx
    }

    /// Smallest spacing over the axes \[m\].
    pub fn min_spacing(&self) -> T {
        let mut m = self.dx[0];
        for &d in &self.dx {
            m = m.r_min(d);
        }
        m
    }

    fn dims(&self, set: Set) -> [usize; D] {
        let mut d = self.n;
        if set == Set::Virtual {
            for x in d.iter_mut() {
                *x -= 1;
            }
        }
        d
    }

    /// Number of particles in a set: `prod n[k]` real, `prod (n[k] - 1)` virtual.
    pub fn len(&self, set: Set) -> usize {
        self.dims(set).iter().product()
    }

    /// Multi-index of particle `i` of `set` (x fastest).
    pub fn multi_index(&self, set: Set, i: usize) -> [usize; D] {
        let d = self.dims(set);
        let mut m = [0usize; D];
        let mut r = i;
        for k in 0..D {
            // Counts are at least 1 by construction; `max(1)` lets the compiler see it, so no
            // division-by-zero branch is linked.
            let dk = d[k].max(1);
            m[k] = r % dk;
            r /= dk;
        }
        m
    }

    /// Linear index of a multi-index of `set` (x fastest); no bounds check: an index outside the
    /// set gives an index past its end (at most `usize::MAX`, saturating instead of overflowing).
    pub fn linear_index(&self, set: Set, m: &[usize; D]) -> usize {
        let d = self.dims(set);
        let mut i: usize = 0;
        for k in (0..D).rev() {
            i = i.saturating_mul(d[k]).saturating_add(m[k]);
        }
        i
    }

    /// Reference position of particle `i` of `set` \[m\].
    pub fn position(&self, set: Set, i: usize) -> [T; D] {
        let m = self.multi_index(set, i);
        let off = if set == Set::Virtual {
            T::of(0.5)
        } else {
            T::ZERO
        };
        let mut x = [T::ZERO; D];
        for k in 0..D {
            x[k] = (T::of(m[k] as f64) + off) * self.dx[k];
        }
        x
    }

    /// Voronoi volume of particle `i` of `set` (Fig. 2) [m^D]: `prod dx[k]`, halved per axis on
    /// which a real particle lies on a face; in a body of another shape, that cell clipped by the
    /// shape, plus for a virtual particle the material of the orphan cells it takes (0 for an
    /// absent particle; see the type's documentation).
    pub fn volume(&self, set: Set, i: usize) -> T {
        let cell = self.cell_volume(set, i);
        if self.body.is_empty() {
            return cell;
        }
        // A cell inside the body keeps the lattice's volume to the bit and a cell that an
        // axis-aligned face halves gets exactly half of it (the fraction is snapped), so that
        // rows along such faces share their weights (row classes, lane groups) as on a box.
        if self.deep(set, i) {
            return cell;
        }
        let f = match set {
            Set::Real => self.fraction(Set::Real, i),
            Set::Virtual if self.cell_present(i) => snap(self.fraction(Set::Virtual, i) + self.inherited(i)),
            Set::Virtual => 0.0,
        };
        if f == 1.0 {
            cell
        } else {
            cell * T::of(f)
        }
    }

    /// The volume of particle `i`'s cell in the whole box (Fig. 2), before a body clips it.
    fn cell_volume(&self, set: Set, i: usize) -> T {
        let m = self.multi_index(set, i);
        let mut v = T::ONE;
        for k in 0..D {
            let edge = set == Set::Real && (m[k] == 0 || m[k] + 1 == self.n[k]);
            v *= if edge {
                T::of(0.5) * self.dx[k]
            } else {
                self.dx[k]
            };
        }
        v
    }

    /// Number of real particles on a face.
    pub fn face_len(&self, face: Face) -> usize {
        let a = face.axis as usize;
        if a >= D {
            return 0;
        }
        self.len(Set::Real) / self.n[a].max(1)
    }

    /// Index of the `k`-th real particle on `face` (x fastest over the other axes), if any.
    pub fn face_particle(&self, face: Face, k: usize) -> Option<usize> {
        let a = face.axis as usize;
        if a >= D || k >= self.face_len(face) {
            return None;
        }
        let mut m = [0usize; D];
        let mut r = k;
        for ax in 0..D {
            if ax == a {
                m[ax] = if face.high { self.n[ax] - 1 } else { 0 };
            } else {
                let na = self.n[ax].max(1);
                m[ax] = r % na;
                r /= na;
            }
        }
        Some(self.linear_index(Set::Real, &m))
    }

    /// `true` if real particle `i` lies on `face`.
    pub fn on_face(&self, i: usize, face: Face) -> bool {
        let a = face.axis as usize;
        if a >= D {
            return false;
        }
        let m = self.multi_index(Set::Real, i);
        if face.high {
            m[a] + 1 == self.n[a]
        } else {
            m[a] == 0
        }
    }

    /// The faces real particle `i` lies on, as a mask of [`Face::bit`]s.
    pub fn faces_of(&self, i: usize) -> u8 {
        let m = self.multi_index(Set::Real, i);
        let mut mask = 0;
        for a in 0..D.min(3) {
            if m[a] == 0 {
                mask |= Face::low(a as u8).bit();
            }
            if m[a] + 1 == self.n[a] {
                mask |= Face::high(a as u8).bit();
            }
        }
        mask
    }

    /// Calls `f(j, x_j)` for every particle `j` of `set` with `|x_j - p| < radius`, in increasing
    /// index order (a fixed order: sums over neighbours are reproducible).
    ///
    /// # Errors
    ///
    /// The first error `f` returns; the search stops there.
    pub fn for_each_within<F>(&self, set: Set, p: &[T; D], radius: T, mut f: F) -> Result<()>
    where
        F: FnMut(usize, &[T; D]) -> Result<()>,
    {
        let d = self.dims(set);
        let off = if set == Set::Virtual { 0.5 } else { 0.0 };
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for k in 0..D {
            let a = ((p[k] - radius) / self.dx[k]).f64() - off;
            let b = ((p[k] + radius) / self.dx[k]).f64() - off;
            if !(a.is_finite() && b.is_finite()) {
                return Err(Error::Invalid {
                    what: "non-finite search point",
                });
            }
            let last = d[k] as f64 - 1.0;
            if b < 0.0 || a > last {
                return Ok(());
            }
            lo[k] = libm::ceil(a.max(0.0)) as usize;
            hi[k] = libm::floor(b.min(last)) as usize;
            if lo[k] > hi[k] {
                return Ok(());
            }
        }
        let r2 = radius * radius;
        let mut m = lo;
        loop {
            let j = self.linear_index(set, &m);
            let xj = self.position(set, j);
            let mut s = T::ZERO;
            for k in 0..D {
                let e = xj[k] - p[k];
                s += e * e;
            }
            if s < r2 {
                f(j, &xj)?;
            }
            // Odometer over the box, x fastest.
            let mut k = 0;
            loop {
                if k == D {
                    return Ok(());
                }
                if m[k] < hi[k] {
                    m[k] += 1;
                    break;
                }
                m[k] = lo[k];
                k += 1;
            }
        }
    }
}

/// Levels of halving of a Voronoi cell (half as many in 3D) when [`Lattice::surface_share`]
/// splits the surface a junction cell holds between two parts.
pub const SHARE_DEPTH: u32 = 5;

/// A fraction rounded to a multiple of 2^-40 (a change of at most 4.5e-13): one that the
/// rounding of a cell's ends moves off 1 or 1/2 gets exactly that value back.
pub(crate) fn snap(f: f64) -> f64 {
    let q = 1_099_511_627_776.0;
    libm::round(f * q) / q
}

/// The Voronoi cell of particle `i` of `set` on `lat`, as the box `(lo, hi)` \[m\]: a real
/// particle's node `+- dx / 2`, clipped to the lattice's bounding box (Fig. 2); a virtual
/// particle's lattice cell.
pub fn voronoi_cell<T: Real, const D: usize>(lat: &Lattice<T, D>, set: Set, i: usize) -> ([f64; D], [f64; D]) {
    let x = lat.position(set, i);
    let dx = lat.spacing();
    let n = lat.counts();
    let (mut lo, mut hi) = ([0.0; D], [0.0; D]);
    for k in 0..D {
        let (c, h) = (x[k].f64(), 0.5 * dx[k].f64());
        let top = (n[k].saturating_sub(1)) as f64 * dx[k].f64();
        lo[k] = (c - h).max(0.0);
        hi[k] = (c + h).min(top);
    }
    (lo, hi)
}

/// The volume of particle `i` of `set` in a body of shape `shape` on lattice `lat`: its Voronoi
/// cell ([`voronoi_cell`]) clipped by the shape, and that volume over the whole cell's (the
/// volume fraction, 0 for a slot outside the body).
///
/// # Errors
///
/// As [`Shape::measure_in`].
pub fn clipped_volume<T: Real, const D: usize>(shape: &Shape<D>, lat: &Lattice<T, D>, set: Set, i: usize) -> Result<(Measure, f64)> {
    let (lo, hi) = voronoi_cell(lat, set, i);
    let m = shape.measure_in(&lo, &hi)?;
    let full = box_volume(&lo, &hi);
    let fraction = if full > 0.0 { (m.value / full).clamp(0.0, 1.0) } else { 0.0 };
    Ok((m, fraction))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected: the Voronoi volumes of each set tile the body exactly (their sum is its volume).
    #[test]
    fn volumes_tile_the_body() {
        let l = Lattice::<f64, 2>::new([5, 7], [0.5, 1.0]).unwrap();
        for set in [Set::Real, Set::Virtual] {
            let s: f64 = (0..l.len(set)).map(|i| l.volume(set, i)).sum();
            assert!((s - 0.5).abs() < 1e-14, "{set}: {s}");
        }
        assert_eq!(l.len(Set::Real), 35);
        assert_eq!(l.len(Set::Virtual), 24);
        // A corner owns a quarter cell, an edge particle half a cell (Fig. 2).
        let c = l.spacing()[0] * l.spacing()[1];
        assert!((l.volume(Set::Real, 0) - c / 4.0).abs() < 1e-15);
        assert!((l.volume(Set::Real, 1) - c / 2.0).abs() < 1e-15);
        assert!((l.volume(Set::Real, 6) - c).abs() < 1e-15);
    }

    /// Expected: the O(N) box search finds exactly the particles a brute-force O(N^2) scan finds.
    #[test]
    fn search_matches_brute_force() {
        let l = Lattice::<f64, 2>::new([9, 6], [1.0, 0.5]).unwrap();
        for set in [Set::Real, Set::Virtual] {
            for t in 0..l.len(Set::Real) {
                let p = l.position(Set::Real, t);
                let r = 1.37 * l.spacing()[0];
                let mut found = heapless::Vec::<usize, 64>::new();
                l.for_each_within(set, &p, r, |j, _| {
                    found.push(j).map_err(|_| Error::Invalid { what: "test" })
                })
                .unwrap();
                let brute: heapless::Vec<usize, 64> = (0..l.len(set))
                    .filter(|&j| {
                        let q = l.position(set, j);
                        (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) < r * r
                    })
                    .collect();
                assert_eq!(found, brute);
            }
        }
    }

    #[test]
    fn faces() {
        let l = Lattice::<f64, 2>::new([4, 3], [1.0, 1.0]).unwrap();
        let top: heapless::Vec<usize, 8> = (0..l.face_len(Face::high(1)))
            .filter_map(|k| l.face_particle(Face::high(1), k))
            .collect();
        assert_eq!(&top[..], &[8, 9, 10, 11]);
        let right: heapless::Vec<usize, 8> = (0..l.face_len(Face::high(0)))
            .filter_map(|k| l.face_particle(Face::high(0), k))
            .collect();
        assert_eq!(&right[..], &[3, 7, 11]);
        assert!(l.on_face(11, Face::high(0)) && l.on_face(11, Face::high(1)));
        assert!(Lattice::<f64, 1>::new([1], [1.0]).is_err());
        assert!(Lattice::<f64, 1>::new([3], [-1.0]).is_err());
    }
}
