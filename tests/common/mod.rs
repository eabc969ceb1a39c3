//! Helpers shared by the core's integration tests (`mod common;` in each).
#![allow(dead_code)] // each test crate uses some of them

use tsph::{Exec, Parts, Result, Solver};

/// Runs the chunks of `size` targets last to first, as a parallel run may finish them.
pub struct Reversed(pub usize);

impl Exec for Reversed {
    fn run<P: Parts, V: Send, F: Fn(usize, P) -> Result<V> + Sync>(&self, parts: P, f: F, join: fn(V, V) -> V) -> Result<V> {
        let mut chunks = Vec::new();
        let (mut rest, mut off) = (parts, 0);
        while rest.len() > self.0 {
            let (a, b) = rest.split_at(self.0);
            chunks.push((off, a));
            off += self.0;
            rest = b;
        }
        chunks.push((off, rest));
        let mut results: Vec<(usize, Result<V>)> = Vec::new();
        while let Some((off, c)) = chunks.pop() {
            results.push((off, f(off, c)));
        }
        results.sort_by_key(|r| r.0);
        let mut it = results.into_iter().map(|r| r.1);
        let first = it.next().expect("at least one chunk");
        it.fold(first, |a, b| tsph::exec::join_results(a, b, join))
    }
}

/// Runs `f` on a thread with a stack large enough for the workspaces built there.
pub fn big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new().stack_size(256 << 20).spawn(f).unwrap().join().unwrap();
}

/// The bits of every real and virtual particle's unknowns and of the displacements.
pub fn bits<const D: usize, const N: usize, const E: usize, const L: usize>(s: &Solver<'_, f64, D, N, E, L>) -> Vec<u64> {
    let mut b: Vec<u64> = Vec::new();
    for f in s.real().iter().chain(s.virtual_fields()) {
        b.extend(f.s.iter().chain(f.v.iter()).chain([f.evp].iter()).map(|x| x.to_bits()));
    }
    for d in s.displacement() {
        b.extend(d.iter().map(|x| x.to_bits()));
    }
    b
}

/// A 3D block `0.3 x 0.6 x 0.2` m on `n` particles per axis, pressed down on its top (velocity
/// pulse) and fixed at the bottom; symmetric at `x = 0`, the other sides free: every kind of
/// face, edge and corner, with virtual particles in the interior and on every boundary.
pub fn block(n: [usize; 3], material: tsph::Material<f64>, dt: f64, limiter: tsph::Limiter) -> tsph::Problem<f64, 3> {
    use tsph::{Boundary, Face, Lattice, TimeFunction};
    let mut b = Boundary::new();
    b.traction_free(Face::high(0), 3).unwrap();
    b.traction_free(Face::low(2), 3).unwrap();
    b.traction_free(Face::high(2), 3).unwrap();
    b.symmetry(Face::low(0), 3).unwrap();
    b.velocity(Face::high(1), 1, TimeFunction::Pulse { value: -1.0, duration: 5e-3 }).unwrap();
    b.stress(Face::high(1), 3, TimeFunction::Constant(0.0)).unwrap();
    b.stress(Face::high(1), 4, TimeFunction::Constant(0.0)).unwrap();
    b.fixed(Face::low(1), 3).unwrap();
    tsph_problem(Lattice::new(n, [0.3, 0.6, 0.2]).unwrap(), material, b, dt, limiter)
}

/// A problem of the Taylor-SPH method with the default kernel and a `dt` that must be stable.
pub fn tsph_problem<const D: usize>(
    lattice: tsph::Lattice<f64, D>,
    material: tsph::Material<f64>,
    boundary: tsph::Boundary<f64>,
    dt: f64,
    limiter: tsph::Limiter,
) -> tsph::Problem<f64, D> {
    tsph::Problem { lattice, material, materials: tsph::Materials::new(), boundary, dt, kernel: tsph::Kernel::default(), method: tsph::Method::Tsph, allow_unstable: false, limiter }
}
