//! Taylor-Galerkin FEM (section 3.3, eq. 35-36) on the same two-step Taylor structure, as
//! precomputed operators for the [`crate::Solver`].
//!
//! The mesh is the real-particle lattice: its nodes are the real particles; 1D linear elements
//! join neighbouring nodes, and in 2D every lattice cell is split into two linear triangles T3
//! along one diagonal ([`Diagonal`]). Each element has one Gauss point at its centroid, which
//! plays the role of a virtual particle (the Gauss points of the paper's Taylor-Galerkin).
//!
//! **Step 1** (eq. 19) at each Gauss point: `U_e^{n+1/2} = U_e^n + dt/2 (S - div F)_e^n`, with
//! `U_e^n` the mean of the element's nodal values and `div F` from the shape-function gradients:
//! an interpolation operator with weights `1/(D+1)` and a gradient operator with weights
//! `grad N_j`.
//!
//! **Step 2** (eq. 22, 35): `M dU = dt [int N^T S dV + int grad N F dV - int_Gamma N^T F.n dA]`
//! with `F` and `S` constant per element at `t^{n+1/2}`. With the lumped mass `m_i = int N_i dV`
//! this is, per node, `dU_i = dt (S_i - div F_i)` with
//! `S_i = sum_e (A_e / (D+1)) S_e / m_i` (an interpolation operator) and
//! `div F_i = sum_e g_ie F_e + own_i F_i`, `g_ie = -A_e grad N_i|_e / m_i`, where the boundary
//! term has `own_i = -sum_e g_ie` (the divergence theorem, exact for linear elements: zero at
//! interior nodes) applied to the node's own value at `t^{n+1/2}`, exactly the difference-form
//! gradient of the TSPH operators. So the lumped scheme is the TSPH step with other weights; in
//! the 1D interior both are the two-step Lax-Wendroff scheme (tested).
//!
//! **Consistent mass** (eq. 36): `M dU = r` with `M_ij = int N_i N_j dV` is solved by Jacobi
//! iterations, as the paper says, in the lumped-mass form `x <- x + M_L^-1 (b - M x)` (the
//! diagonal form does not converge on triangles), started from the lumped solution, with the
//! prescribed components held at their boundary values; the iteration stops when the largest change of any
//! component, relative to the largest increment of its kind (stress, velocity, strain), is below
//! the tolerance, or below 16 ulp of the values themselves (round-off, where nothing changes).
//! The solve is `jacobi` below, called by step 2 of [`crate::solver::taylor`] after the lumped update.

pub use crate::domain::mesh::{element_count, mass_entries, operator_entries, Diagonal};
pub use crate::problem::Mass;

use crate::boundary::Boundary;
use crate::error::{Error, Result, Set};
use crate::domain::lattice::Lattice;
use crate::domain::mesh::{element_geometry, element_nodes, elements_of};
use crate::operator::{fits, Filler, Stencil, ENTRIES};
use crate::operator::rows::{GradRows, InterpRows};
use crate::state::Fields;
use crate::workspace::FemWorkspace;
use crate::Real;

/// Builds the four Taylor-Galerkin operators (see the module docs) on the mesh of `lat`.
///
/// # Errors
///
/// [`Error::Capacity`] if the elements (Gauss points) or the nodes exceed `N`, or an operator
/// needs more than `E` entries (the error names the exact number needed, see
/// [`operator_entries`]).
pub fn build_operators<T: Real, const D: usize, const N: usize, const E: usize>(
    lat: &Lattice<T, D>,
    diag: Diagonal,
    r2v: &mut InterpRows<T, N, E>,
    r2v_grad: &mut GradRows<T, D, N, E>,
    v2r: &mut InterpRows<T, N, E>,
    v2r_grad: &mut GradRows<T, D, N, E>,
) -> Result<()> {
    if D > 2 {
        return Err(Error::Invalid {
            what: "Taylor-Galerkin is implemented in 1D and 2D only",
        });
    }
    let ne = element_count(lat);
    let nn = lat.len(Set::Real);
    for (what, need) in [("elements (Gauss points)", ne), ("nodes", nn)] {
        if need > N {
            return Err(Error::Capacity {
                what,
                needed: need,
                capacity: N,
            });
        }
    }
    // Every element has D + 1 nodes: each operator has (D + 1) ne entries.
    fits::<E>(ENTRIES, (D + 1) * ne)?;
    r2v.reset();
    r2v_grad.reset();
    v2r.reset();
    v2r_grad.reset();
    let third = T::ONE / T::of((D + 1) as f64);
    for e in 0..ne {
        let nodes = element_nodes(lat, e, diag);
        let (_, g) = element_geometry(lat, &nodes);
        for k in 0..=D {
            r2v.push_entry(nodes[k], third)?;
            r2v_grad.push_entry(nodes[k], g[k])?;
        }
        r2v.end_row(())?;
        r2v_grad.end_row([T::ZERO; D])?;
    }
    for i in 0..nn {
        let mut m = T::ZERO;
        elements_of(lat, i, diag, |e, _| {
            let (size, _) = element_geometry(lat, &element_nodes(lat, e, diag));
            m += size * third;
            Ok(())
        })?;
        let mut own = [T::ZERO; D];
        elements_of(lat, i, diag, |e, local| {
            let (size, g) = element_geometry(lat, &element_nodes(lat, e, diag));
            v2r.push_entry(e, size * third / m)?;
            let mut w = [T::ZERO; D];
            for k in 0..D {
                w[k] = -size * g[local][k] / m;
                own[k] -= w[k];
            }
            v2r_grad.push_entry(e, w)
        })?;
        v2r.end_row(())?;
        v2r_grad.end_row(own)?;
    }
    r2v.finish()?;
    r2v_grad.finish()?;
    v2r.finish()?;
    v2r_grad.finish()
}

/// Builds the consistent mass matrix `M_ij = int N_i N_j dV` row by row (neighbours in increasing
/// element order, the diagonal included) and the lumped masses `m_i = sum_j M_ij`.
///
/// # Errors
///
/// [`Error::Capacity`] if the nodes exceed `N`, the matrix needs more than `E` entries (the
/// error names the exact number needed, see [`mass_entries`]), or one row has more than 32
/// neighbours.
pub fn build_mass<T: Real, const D: usize, const N: usize, const E: usize>(
    lat: &Lattice<T, D>,
    diag: Diagonal,
    mass: &mut Stencil<T, N, E>,
    lumped: &mut [T; N],
) -> Result<()> {
    if D > 2 {
        return Err(Error::Invalid {
            what: "Taylor-Galerkin is implemented in 1D and 2D only",
        });
    }
    let nn = lat.len(Set::Real);
    let mut fill = Filler::new(mass);
    // For a linear simplex: int N_i N_j = size (1 + delta_ij) / ((D + 1)(D + 2)).
    let denom = T::of(((D + 1) * (D + 2)) as f64);
    for i in 0..nn {
        let mut row = heapless::Vec::<(usize, T), 32>::new();
        elements_of(lat, i, diag, |e, local| {
            let nodes = element_nodes(lat, e, diag);
            let (size, _) = element_geometry(lat, &nodes);
            for k in 0..=D {
                let w = size * if k == local { T::of(2.0) } else { T::ONE } / denom;
                let j = nodes[k];
                match row.iter_mut().find(|(jj, _)| *jj == j) {
                    Some(slot) => slot.1 += w,
                    None => row.push((j, w)).map_err(|_| Error::Capacity {
                        what: "mass matrix row entries",
                        needed: 33,
                        capacity: 32,
                    })?,
                }
            }
            Ok(())
        })?;
        let mut sum = T::ZERO;
        for &(j, w) in row.iter() {
            fill.push(j, w);
            sum += w;
        }
        fill.end_row()?;
        if let Some(l) = lumped.get_mut(i) {
            *l = sum;
        }
    }
    fill.finish()
}

/// Jacobi iterations for the consistent mass (eq. 36): solves `M U^{n+1} = M U^n + m dU_lumped`
/// for `U^{n+1}` (in `real`, which holds `U^n` on entry), starting from the lumped solution, with
/// the prescribed components held at their values at `t1`. Returns the iterations used.
///
/// The iteration is Jacobi's with the lumped mass in place of the diagonal,
/// `x <- x + M_L^-1 (b - M x)` (the form Taylor-Galerkin codes use, after Donea): the plain
/// diagonal iteration does not converge for linear triangles (its iteration matrix has the
/// eigenvalue -1 on the constant mode, since a T3 row's off-diagonal sum equals its diagonal),
/// while this one contracts by 2/3 per iteration in 1D and 3/4 on the T3 lattice (the extreme
/// eigenvalues of `M_L^-1 M` are 1/3 and 1/4).
#[allow(clippy::too_many_arguments)]
pub(crate) fn jacobi<T: Real, const D: usize, const N: usize, const E: usize>(
    f: &mut FemWorkspace<T, N, E>,
    real: &mut [crate::state::Packed<T, D>],
    boundary: &Boundary<T>,
    lat: &Lattice<T, D>,
    t1: T,
    ns: usize,
    tol: T,
    max_iterations: u32,
    step: u64,
) -> Result<u32> {
    let n = real.len().min(N);
    // b = M U^n + m * lumped increment (f.rhs), and the start x = U^n + lumped increment.
    for i in 0..n {
        let (ix, w) = f.mass.row(i);
        let mut b = Fields::ZERO;
        for (&j, &wj) in ix.iter().zip(w.iter()) {
            if let Some(u) = real.get(j as usize) {
                b.add_scaled(wj, &u.unpack());
            }
        }
        let (m, r) = (f.lumped.get(i).copied().unwrap_or(T::ONE), f.rhs.get(i).copied().unwrap_or(Fields::ZERO));
        b.add_scaled(m, &r);
        let mut x = real.get(i).map_or(Fields::ZERO, crate::state::Packed::unpack);
        x.add_scaled(T::ONE, &r);
        // Row i of b needs only rhs[i]: overwrite it in place.
        if let (Some(xs), Some(bs)) = (f.x.get_mut(i), f.rhs.get_mut(i)) {
            *xs = x;
            *bs = b;
        }
    }
    boundary.apply(lat, t1, &mut f.x[..n]);
    // Scale of the increments per kind, for the relative stopping test, and of the values
    // themselves: a change below 16 ulp of the values is round-off and counts as converged.
    let mut scale = [T::ZERO; 3];
    let mut mag = [T::ZERO; 3];
    for i in 0..n {
        if let (Some(x), Some(u)) = (f.x.get(i), real.get(i).map(crate::state::Packed::unpack)) {
            for (a, b) in x.s.iter().zip(u.s.iter()).take(ns) {
                scale[0] = scale[0].r_max((*a - *b).r_abs());
                mag[0] = mag[0].r_max(a.r_abs());
            }
            for c in 0..D {
                scale[1] = scale[1].r_max((x.v[c] - u.v[c]).r_abs());
                mag[1] = mag[1].r_max(x.v[c].r_abs());
            }
            scale[2] = scale[2].r_max((x.evp - u.evp).r_abs());
            mag[2] = mag[2].r_max(x.evp.r_abs());
        }
    }
    let mut limit = [T::ZERO; 3];
    for k in 0..3 {
        limit[k] = (tol * scale[k]).r_max(T::of(16.0) * T::EPS * mag[k]);
    }
    for it in 1..=max_iterations {
        let mut change = [T::ZERO; 3];
        for i in 0..n {
            let (ix, w) = f.mass.row(i);
            // Residual b - M x.
            let mut res = f.rhs.get(i).copied().unwrap_or(Fields::ZERO);
            for (&j, &wj) in ix.iter().zip(w.iter()) {
                if let Some(xj) = f.x.get(j as usize) {
                    res.add_scaled(-wj, xj);
                }
            }
            let mut y = f.x.get(i).copied().unwrap_or(Fields::ZERO);
            let m = f.lumped.get(i).copied().unwrap_or(T::ONE);
            y.add_scaled(T::ONE / m, &res);
            if let Some(slot) = f.y.get_mut(i) {
                *slot = y;
            }
        }
        boundary.apply(lat, t1, &mut f.y[..n]);
        for i in 0..n {
            if let (Some(x), Some(y)) = (f.x.get(i), f.y.get(i)) {
                for (a, b) in y.s.iter().zip(x.s.iter()).take(ns) {
                    change[0] = change[0].r_max((*a - *b).r_abs());
                }
                for c in 0..D {
                    change[1] = change[1].r_max((y.v[c] - x.v[c]).r_abs());
                }
                change[2] = change[2].r_max((y.evp - x.evp).r_abs());
            }
        }
        // Only the used part is copied (the arrays may be far larger than the mesh).
        f.x[..n].copy_from_slice(&f.y[..n]);
        let done = (0..3).all(|k| change[k] <= limit[k]);
        if done {
            for (p, x) in real.iter_mut().zip(f.x.iter()) {
                // `evp` never decreases (eq. 6): where the solve's increment of it is negative
                // (the consistent mass spreads the neighbours' increments), it is taken as zero.
                let evp = p.unpack().evp;
                let mut u = *x;
                if u.evp < evp {
                    u.evp = evp;
                }
                *p = crate::state::Packed::pack(&u);
            }
            return Ok(it);
        }
    }
    Err(Error::NotConverged {
        step,
        iterations: max_iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected: the triangles of the lattice tile it (areas sum to the body's area), each has
    /// positive area, and the shape-function gradients of each sum to zero (partition of unity).
    #[test]
    fn triangles_tile_the_body() {
        for diag in [Diagonal::Up, Diagonal::Down] {
            let lat = Lattice::<f64, 2>::new([4, 3], [0.6, 0.4]).unwrap();
            assert_eq!(element_count(&lat), 12);
            let mut area = 0.0;
            for e in 0..12 {
                let nodes = element_nodes(&lat, e, diag);
                let (a, g) = element_geometry(&lat, &nodes);
                assert!(a > 0.0);
                area += a;
                for k in 0..2 {
                    assert!((g[0][k] + g[1][k] + g[2][k]).abs() < 1e-12);
                }
            }
            assert!((area - 0.24).abs() < 1e-14);
        }
    }

    /// Expected: the consistent mass matrix sums to the body's volume, and its row sums (the
    /// lumped masses) are the nodal volumes `int N_i`.
    #[test]
    fn mass_sums_to_the_volume() {
        let lat = Lattice::<f64, 2>::new([5, 4], [1.0, 0.6]).unwrap();
        let mut m = Stencil::<f64, 64, 512>::new(0.0);
        let mut l = [0.0; 64];
        build_mass(&lat, Diagonal::Up, &mut m, &mut l).unwrap();
        let total: f64 = l[..20].iter().sum();
        assert!((total - 0.6).abs() < 1e-14);
        let lat1 = Lattice::<f64, 1>::new([5], [2.0]).unwrap();
        build_mass(&lat1, Diagonal::Up, &mut m, &mut l).unwrap();
        // h = 0.5: end nodes h/2, interior h; entries h/3 and h/6.
        assert!((l[0] - 0.25).abs() < 1e-15 && (l[2] - 0.5).abs() < 1e-15);
        let (ix, w) = m.row(2);
        assert_eq!(ix, &[1, 2, 3]);
        assert!((w[0] - 0.5 / 6.0).abs() < 1e-15 && (w[1] - 2.0 * 0.5 / 3.0).abs() < 1e-15);
    }

    /// The consistent-mass Jacobi solve against a direct solve (Gaussian elimination with partial
    /// pivoting of the dense matrix, written here) on a small 2D mesh: M x = m r, for each
    /// component, to 1e-10 relative; for `evp` the solution floored at its old value (0 here),
    /// as the step keeps `evp` from decreasing.
    #[test]
    fn jacobi_matches_a_direct_solve() {
        const N: usize = 64;
        const E: usize = 512;
        let lat = Lattice::<f64, 2>::new([5, 4], [1.0, 0.6]).unwrap();
        let n = lat.len(Set::Real);
        let mut f = std::boxed::Box::new(FemWorkspace::<f64, N, E>::new());
        build_mass(&lat, Diagonal::Up, &mut f.mass, &mut f.lumped).unwrap();
        let mut real = [crate::state::Packed::<f64, 2>::ZERO; 20];
        for i in 0..n {
            let x = i as f64;
            f.rhs[i].s[0] = (0.3 * x).sin() * 1e5;
            f.rhs[i].v[1] = (0.7 * x).cos();
            f.rhs[i].evp = 1e-3 * x;
        }
        let rhs: std::vec::Vec<Fields<f64>> = f.rhs[..n].to_vec();
        let lumped = f.lumped;
        let it = jacobi(&mut f, &mut real, &Boundary::new(), &lat, 0.0, 4, 1e-14, 500, 1).unwrap();
        assert!(it > 3 && it < 500, "{it}");
        // Dense M and Gaussian elimination.
        let mut m = std::vec![std::vec![0.0; n]; n];
        for i in 0..n {
            let (ix, w) = f.mass.row(i);
            for (&j, &wj) in ix.iter().zip(w.iter()) {
                m[i][j as usize] = wj;
            }
        }
        for comp in 0..3 {
            let pick = |u: &Fields<f64>| match comp {
                0 => u.s[0],
                1 => u.v[1],
                _ => u.evp,
            };
            let mut a = m.clone();
            let mut b: std::vec::Vec<f64> = (0..n).map(|i| lumped[i] * pick(&rhs[i])).collect();
            for k in 0..n {
                let p = (k..n).max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs())).unwrap();
                a.swap(k, p);
                b.swap(k, p);
                for r in k + 1..n {
                    let q = a[r][k] / a[k][k];
                    for c in k..n {
                        a[r][c] -= q * a[k][c];
                    }
                    b[r] -= q * b[k];
                }
            }
            let mut x = std::vec![0.0; n];
            for k in (0..n).rev() {
                let mut s = b[k];
                for c in k + 1..n {
                    s -= a[k][c] * x[c];
                }
                x[k] = s / a[k][k];
            }
            let scale = x.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            if comp == 2 {
                assert!(x.iter().any(|&v| v < 0.0), "the floor is exercised");
                for v in x.iter_mut() {
                    *v = v.max(0.0);
                }
            }
            for i in 0..n {
                let u = real[i].unpack();
                assert!((pick(&u) - x[i]).abs() <= 1e-10 * scale, "comp {comp} node {i}: {} vs {}", pick(&u), x[i]);
            }
        }
    }
}
