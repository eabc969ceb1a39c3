//! Total strain, von Mises stress and pressure of the real particles: what the VTU snapshots,
//! `fields.csv`, the strain probes and the small-strain warning read.
//!
//! **How the strain is computed.** The total (small) strain is the symmetric part of the
//! displacement gradient on the reference configuration, `eps = (grad u + grad u^T) / 2`, with the
//! corrected SPH gradient (eq. 29-30 in difference form, the kernel's shape and `h0` of the run)
//! of the real particles' displacements at each real particle. The displacement is the one the
//! step integrates (`u += dt v^{n+1/2}`), so the strain needs no storage of its own and leaves
//! the run's numbers untouched. The difference form is exact for a linear field at every
//! particle (faces, corners and a body's staircase surface included): a uniform stretch gives its
//! strain to round-off. Shear components are **tensor** components, `exy = (du/dy + dv/dx) / 2`
//! (the engineering shear strain is `2 exy`), the layout of the stress (`xx, yy, zz, xy, yz, zx`).
//! In 2D (plane strain) `ezz = 0`.
//!
//! **Pressure** is `-tr(sigma) / 3` (positive in compression, stress being tension positive);
//! **von Mises stress** `sqrt(3 J2)`, `J2` the second invariant of the stress deviator (in a bar,
//! uniaxial stress: `|sxx|`).

use tsph::operator::{gradient_weights, At, Gradient};
use tsph::{Lattice, Real, Set};

/// The strain above which a run is warned that it leaves the small-strain model: the largest
/// absolute principal strain anywhere.
pub const SMALL_STRAIN_LIMIT: f64 = 0.05;

/// The corrected gradient of real-particle values at every real particle, its weights in f64.
#[derive(Debug, Clone, Default)]
pub struct StrainOp {
    dim: usize,
    /// Row `i` is `start[i]..start[i + 1]` of `index` and `weight`.
    start: Vec<usize>,
    index: Vec<u32>,
    weight: Vec<[f64; 3]>,
    /// The own weight of each row (`-sum_j g_ij`).
    own: Vec<[f64; 3]>,
}

impl StrainOp {
    /// The gradient rows of the real particles of `lat` (support `h0`, kernel `shape`). A
    /// particle outside the body, or one whose correction matrix stays singular, has an empty
    /// row: its strain reads zero.
    pub fn build<T: Real, const D: usize>(lat: &Lattice<T, D>, h0: T, shape: tsph::KernelShape) -> Self {
        let n = lat.len(Set::Real);
        let mut op = StrainOp { dim: D, start: Vec::with_capacity(n + 1), ..StrainOp::default() };
        let mut w = heapless::Vec::<(u32, [T; D]), { tsph::operator::MAX_LOCAL }>::new();
        op.start.push(0);
        for i in 0..n {
            let mut own = [0.0; 3];
            if lat.present(Set::Real, i) {
                let at = At::particle(lat, Set::Real, i).with_shape(shape);
                if let Ok(o) = gradient_weights(lat, Set::Real, &at, h0, Gradient::Difference, &mut w) {
                    for k in 0..D {
                        own[k] = o[k].f64();
                    }
                    for (j, g) in &w {
                        op.index.push(*j);
                        op.weight.push(core::array::from_fn(|k| if k < D { g[k].f64() } else { 0.0 }));
                    }
                }
            }
            op.own.push(own);
            op.start.push(op.index.len());
        }
        op
    }

    /// Particles (rows).
    pub fn len(&self) -> usize {
        self.own.len()
    }

    /// `true` with no rows.
    pub fn is_empty(&self) -> bool {
        self.own.is_empty()
    }

    /// The strain at real particle `i` of the displacements `u(j)` (3 components, zero beyond
    /// the dimension): `[exx, eyy, ezz, exy, eyz, ezx]`, tensor shear.
    pub fn at(&self, i: usize, u: &impl Fn(usize) -> [f64; 3]) -> [f64; 6] {
        let (Some(&a), Some(&b), Some(own)) = (self.start.get(i), self.start.get(i + 1), self.own.get(i)) else {
            return [0.0; 6];
        };
        // g[a][b] = d u_a / d x_b
        let ui = u(i);
        let mut g = [[0.0; 3]; 3];
        for c in 0..self.dim {
            for k in 0..self.dim {
                g[c][k] = own[k] * ui[c];
            }
        }
        for e in a..b {
            let (j, w) = (self.index[e] as usize, &self.weight[e]);
            let uj = u(j);
            for c in 0..self.dim {
                for k in 0..self.dim {
                    g[c][k] += w[k] * uj[c];
                }
            }
        }
        [g[0][0], g[1][1], g[2][2], 0.5 * (g[0][1] + g[1][0]), 0.5 * (g[1][2] + g[2][1]), 0.5 * (g[2][0] + g[0][2])]
    }

    /// The strain of every particle for the displacements `u(j)`.
    pub fn all(&self, u: &impl Fn(usize) -> [f64; 3]) -> Vec<[f64; 6]> {
        (0..self.len()).map(|i| self.at(i, u)).collect()
    }

    /// The largest absolute principal strain over every particle, and the particle.
    pub fn max_principal(&self, u: &impl Fn(usize) -> [f64; 3]) -> (f64, usize) {
        let mut best = (0.0, 0);
        for i in 0..self.len() {
            let e = largest_principal(&self.at(i, u));
            if e > best.0 {
                best = (e, i);
            }
        }
        best
    }
}

/// The largest absolute eigenvalue of the symmetric tensor `e` (layout `xx, yy, zz, xy, yz,
/// zx`): in closed form (the trigonometric solution of the characteristic cubic).
pub fn largest_principal(e: &[f64; 6]) -> f64 {
    let [xx, yy, zz, xy, yz, zx] = *e;
    let q = (xx + yy + zz) / 3.0;
    let p1 = xy * xy + yz * yz + zx * zx;
    let p2 = (xx - q).powi(2) + (yy - q).powi(2) + (zz - q).powi(2) + 2.0 * p1;
    if p2 <= 0.0 || p2.is_nan() {
        return q.abs();
    }
    let p = (p2 / 6.0).sqrt();
    let b = [(xx - q) / p, (yy - q) / p, (zz - q) / p, xy / p, yz / p, zx / p];
    let det = b[0] * (b[1] * b[2] - b[4] * b[4]) - b[3] * (b[3] * b[2] - b[4] * b[5]) + b[5] * (b[3] * b[4] - b[1] * b[5]);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let l1 = q + 2.0 * p * phi.cos();
    let l3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    l1.abs().max(l3.abs())
}

/// The von Mises stress `sqrt(3 J2)` of `s` (layout `xx, yy, zz, xy, yz, zx`) [Pa].
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let [xx, yy, zz, xy, yz, zx] = *s;
    (0.5 * ((xx - yy).powi(2) + (yy - zz).powi(2) + (zz - xx).powi(2)) + 3.0 * (xy * xy + yz * yz + zx * zx)).sqrt()
}

/// The pressure `-tr(sigma) / 3` of `s` [Pa], positive in compression.
pub fn pressure(s: &[f64; 6]) -> f64 {
    -(s[0] + s[1] + s[2]) / 3.0
}

pub use crate::case::setup::strain_names as names;

/// The snapshot `sn` with the total strain of every particle, from its displacements and the
/// strain operator `op` of its lattice.
pub fn with_strain(mut sn: crate::outputs::snapshot::Snapshot, op: &StrainOp) -> crate::outputs::snapshot::Snapshot {
    if op.len() == sn.disp.len() {
        let e = op.all(&|j| sn.displacement3(j));
        sn.strain = e;
    }
    sn
}

/// The VTU arrays of this module, by name, in order: `von_mises`, `pressure`, then the strain
/// components of [`names`] (when the snapshot has its strain).
pub fn push_vtu_arrays(s: &crate::outputs::snapshot::Snapshot, push: &mut dyn FnMut(&'static str, Vec<f64>)) {
    push("von_mises", s.fields.iter().map(|f| von_mises(&f.s)).collect());
    push("pressure", s.fields.iter().map(|f| pressure(&f.s)).collect());
    if s.strain.len() == s.fields.len() {
        let d = if s.nz > 1 { 3 } else if s.dims[1] > 1 { 2 } else { 1 };
        for &(name, c) in names(d) {
            push(name, s.strain.iter().map(|e| e[c]).collect());
        }
    }
}

/// The `fields.csv` columns of the strain, `,name` each, for the header (empty without strain).
pub fn csv_header(s: &crate::outputs::snapshot::Snapshot, d: usize) -> String {
    if s.strain.len() != s.fields.len() {
        return String::new();
    }
    names(d).iter().map(|(n, _)| format!(",{n}")).collect()
}

/// The `fields.csv` values of the strain of particle `i`, `,value` each (empty without strain).
pub fn csv_values(s: &crate::outputs::snapshot::Snapshot, d: usize, i: usize) -> String {
    let Some(e) = s.strain.get(i).filter(|_| s.strain.len() == s.fields.len()) else { return String::new() };
    names(d).iter().map(|&(_, c)| format!(",{:e}", e[c])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform stretch and shear, `u = A x` with A of every component: the difference-form
    /// gradient is exact for linear fields (eq. 29 in difference form), so every particle's
    /// strain is `sym(A)` to round-off, on faces and corners too, and on a body with a hole.
    #[test]
    fn a_linear_displacement_gives_its_strain_everywhere() {
        let a = [[2e-3, -1e-3, 0.0], [3e-3, -4e-3, 0.0], [0.0, 0.0, 0.0]];
        let lat = Lattice::<f64, 2>::new([11, 7], [1.0, 0.6]).unwrap();
        // The box with a hole of radius 0.15 m at its centre.
        let mut body = tsph::shape::Shape::<2>::new();
        let plate = body.primitive(tsph::shape::Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 0.6] }).unwrap();
        let hole = body.primitive(tsph::shape::Primitive::Ball { center: [0.5, 0.3], radius: 0.15 }).unwrap();
        let root = body.difference(plate, hole).unwrap();
        body.set_root(root).unwrap();
        let holed = Lattice::<f64, 2>::new([11, 7], [1.0, 0.6]).unwrap().with_body(body).unwrap();
        for lat in [lat, holed] {
            let h0 = 0.6 * 0.1;
            let op = StrainOp::build(&lat, h0, tsph::KernelShape::Radial);
            let u = |j: usize| {
                let x = lat.position(Set::Real, j);
                [a[0][0] * x[0] + a[0][1] * x[1], a[1][0] * x[0] + a[1][1] * x[1], 0.0]
            };
            let want = [a[0][0], a[1][1], 0.0, 0.5 * (a[0][1] + a[1][0]), 0.0, 0.0];
            for i in (0..op.len()).filter(|&i| lat.present(Set::Real, i)) {
                let e = op.at(i, &u);
                for c in 0..6 {
                    assert!((e[c] - want[c]).abs() < 1e-14, "particle {i} component {c}: {e:?}");
                }
            }
        }
    }

    /// Principal strains, von Mises and pressure against hand values: uniaxial `e` at 45 degrees
    /// (`exx = eyy = exy = e/2`) has principal strains `e` and 0; pure shear `s` has von Mises
    /// `sqrt(3) s` and zero pressure; a hydrostatic `-p` has pressure `p`, von Mises 0.
    #[test]
    fn invariants_against_hand_values() {
        let e = 0.06;
        assert!((largest_principal(&[e / 2.0, e / 2.0, 0.0, e / 2.0, 0.0, 0.0]) - e).abs() < 1e-15);
        assert!((largest_principal(&[-0.01, 0.002, 0.03, 0.0, 0.0, 0.0]) - 0.03).abs() < 1e-15);
        assert!((largest_principal(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0])).abs() == 0.0);
        assert!((von_mises(&[0.0, 0.0, 0.0, 2e5, 0.0, 0.0]) - 3f64.sqrt() * 2e5).abs() < 1e-9);
        assert!((von_mises(&[-4e5, 0.0, 0.0, 0.0, 0.0, 0.0]) - 4e5).abs() < 1e-9);
        assert_eq!(pressure(&[0.0, 0.0, 0.0, 2e5, 0.0, 0.0]), 0.0);
        assert!((pressure(&[-3e5, -3e5, -3e5, 0.0, 0.0, 0.0]) - 3e5).abs() < 1e-9);
        assert!(von_mises(&[-3e5, -3e5, -3e5, 0.0, 0.0, 0.0]).abs() < 1e-9);
    }
}
