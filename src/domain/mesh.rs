//! The lattice as a finite-element mesh (section 3.3): its nodes are the real particles; 1D linear
//! elements join neighbouring nodes, and in 2D every lattice cell is split into two linear
//! triangles T3 along one diagonal ([`Diagonal`]). The element count, each element's nodes and
//! geometry, the elements of a node, and the entries the Taylor-Galerkin operators and mass
//! matrix take on it.

use crate::domain::lattice::Lattice;
use crate::error::{Error, Result, Set};
use crate::num::Real;

/// The diagonal along which each lattice cell is split into two triangles (2D only). It biases a
/// shear band: bands along the diagonals are easier to form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Diagonal {
    /// From the lower-left to the upper-right corner of each cell ("/").
    Up,
    /// From the upper-left to the lower-right corner of each cell ("\\").
    Down,
}

/// Element count of the mesh on `lat`: `n - 1` segments in 1D, `2 (nx - 1)(ny - 1)` triangles.
pub fn element_count<T: Real, const D: usize>(lat: &Lattice<T, D>) -> usize {
    let cells = lat.len(Set::Virtual);
    if D == 1 {
        cells
    } else {
        2 * cells
    }
}

/// Nodes (real-particle indices) of element `e`, counter-clockwise in 2D; `D + 1` of them.
pub(crate) fn element_nodes<T: Real, const D: usize>(lat: &Lattice<T, D>, e: usize, diag: Diagonal) -> [usize; 3] {
    let n = lat.counts();
    if D == 1 {
        return [e, e + 1, 0];
    }
    let cell = e / 2;
    let nx1 = (n[0] - 1).max(1);
    let (ci, cj) = (cell % nx1, cell / nx1);
    let nx = n[0];
    let a = ci + nx * cj; // lower left
    let b = a + 1; // lower right
    let c = a + 1 + nx; // upper right
    let d = a + nx; // upper left
    match (diag, e % 2) {
        (Diagonal::Up, 0) => [a, b, c],
        (Diagonal::Up, _) => [a, c, d],
        (Diagonal::Down, 0) => [a, b, d],
        (Diagonal::Down, _) => [b, c, d],
    }
}

/// Size (length or area) and shape-function gradients of element `e`.
pub(crate) fn element_geometry<T: Real, const D: usize>(
    lat: &Lattice<T, D>,
    nodes: &[usize; 3],
) -> (T, [[T; D]; 3]) {
    let mut g = [[T::ZERO; D]; 3];
    if D == 1 {
        let x0 = lat.position(Set::Real, nodes[0]);
        let x1 = lat.position(Set::Real, nodes[1]);
        let h = x1[0] - x0[0];
        g[0][0] = -T::ONE / h;
        g[1][0] = T::ONE / h;
        return (h, g);
    }
    let p: [[T; D]; 3] = [
        lat.position(Set::Real, nodes[0]),
        lat.position(Set::Real, nodes[1]),
        lat.position(Set::Real, nodes[2]),
    ];
    // Area and gradients of the linear triangle: grad N_k = (y_{k+1} - y_{k+2}, x_{k+2} - x_{k+1}) / 2A.
    let two_a = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        g[k][0] = (p[i][1] - p[j][1]) / two_a;
        g[k][1] = (p[j][0] - p[i][0]) / two_a;
    }
    (T::of(0.5) * two_a, g)
}

/// Calls `f(e, local)` for every element `e` that contains node `i`, in increasing `e`, with the
/// node's local index in the element.
pub(crate) fn elements_of<T: Real, const D: usize, F: FnMut(usize, usize) -> Result<()>>(
    lat: &Lattice<T, D>,
    i: usize,
    diag: Diagonal,
    mut f: F,
) -> Result<()> {
    let n = lat.counts();
    let m = lat.multi_index(Set::Real, i);
    let ne = element_count(lat);
    if D == 1 {
        for e in [m[0].wrapping_sub(1), m[0]] {
            if e < ne {
                f(e, if e + 1 == i { 1 } else { 0 })?;
            }
        }
        return Ok(());
    }
    let nx1 = n[0] - 1;
    for dj in 0..2usize {
        for di in 0..2usize {
            let (ci, cj) = (m[0].wrapping_sub(1 - di), m[1].wrapping_sub(1 - dj));
            if ci >= nx1 || cj >= n[1] - 1 {
                continue;
            }
            for k in 0..2 {
                let e = 2 * (ci + nx1 * cj) + k;
                let nodes = element_nodes(lat, e, diag);
                if let Some(local) = nodes.iter().take(D + 1).position(|&x| x == i) {
                    f(e, local)?;
                }
            }
        }
    }
    Ok(())
}

/// Entries of each of the four Taylor-Galerkin operators on the mesh of `lat`: every element has
/// `D + 1` nodes, so `(D + 1)` times the element count.
pub fn operator_entries<T: Real, const D: usize>(lat: &Lattice<T, D>) -> usize {
    (D + 1) * element_count(lat)
}

/// Entries of the consistent mass matrix [`crate::fem::build_mass`] stores: per node, the distinct nodes of
/// the elements that hold it (itself included).
///
/// # Errors
///
/// [`Error::Capacity`] if one row has more than 32 neighbours.
pub fn mass_entries<T: Real, const D: usize>(lat: &Lattice<T, D>, diag: Diagonal) -> Result<usize> {
    let mut total = 0;
    for i in 0..lat.len(Set::Real) {
        let mut row = heapless::Vec::<usize, 32>::new();
        elements_of(lat, i, diag, |e, _| {
            for j in element_nodes(lat, e, diag).iter().take(D + 1) {
                if !row.contains(j) {
                    row.push(*j).map_err(|_| Error::Capacity {
                        what: "mass matrix row entries",
                        needed: 33,
                        capacity: 32,
                    })?;
                }
            }
            Ok(())
        })?;
        total += row.len();
    }
    Ok(total)
}
