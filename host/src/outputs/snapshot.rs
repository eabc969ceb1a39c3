//! [`Snapshot`]: the real particles at one time, in f64, as the driver ([`crate::run`]) hands
//! them to the writers ([`crate::outputs::vtu`], [`crate::outputs::specimen`], [`crate::outputs::block`]).

use tsph::{Fields, Real, Set, Solver};

/// The state of the real particles at one time, in f64.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Time [s].
    pub t: f64,
    /// Real particles per axis (1 for unused axes).
    pub dims: [usize; 2],
    /// Reference positions [m].
    pub reference: Vec<[f64; 2]>,
    /// Displacements [m].
    pub disp: Vec<[f64; 2]>,
    /// Unknowns.
    pub fields: Vec<Fields<f64>>,
    /// Real particles along z (1 below 3D).
    pub nz: usize,
    /// Reference z [m] (3D; empty below).
    pub z_reference: Vec<f64>,
    /// Displacement along z [m] (3D; empty below).
    pub z_disp: Vec<f64>,
    /// Material index of every real particle, for a body of several materials (empty for one).
    pub material: Vec<u8>,
    /// Total strain of every real particle, `[exx, eyy, ezz, exy, eyz, ezx]` (tensor shear;
    /// [`crate::outputs::strain`]); empty until [`crate::outputs::strain::with_strain`].
    pub strain: Vec<[f64; 6]>,
}

impl Snapshot {
    /// The real particles of `s` now.
    pub(crate) fn of<T: Real, const D: usize, const N: usize, const E: usize>(s: &Solver<T, D, N, E>) -> Self {
        let lat = &s.problem().lattice;
        let c = lat.counts();
        let dims = [c[0], if D > 1 { c[1] } else { 1 }];
        let reference = (0..lat.len(Set::Real))
            .map(|i| {
                let x = lat.position(Set::Real, i);
                [x[0].f64(), if D > 1 { x[1].f64() } else { 0.0 }]
            })
            .collect();
        let disp = s
            .displacement()
            .iter()
            .map(|u| [u[0].f64(), if D > 1 { u[1].f64() } else { 0.0 }])
            .collect();
        let fields = s
            .real()
            .iter()
            .map(|f| Fields {
                s: f.s.map(|x| x.f64()),
                v: f.v.map(|x| x.f64()),
                evp: f.evp.f64(),
            })
            .collect();
        let three = D > 2;
        let material = if s.problem().material_count() > 1 { (0..lat.len(Set::Real)).map(|i| s.material_index(Set::Real, i)).collect() } else { Vec::new() };
        Snapshot {
            strain: Vec::new(),
            material,
            t: s.steps() as f64 * s.problem().dt.f64(),
            dims,
            reference,
            disp,
            fields,
            nz: if three { c[D - 1] } else { 1 },
            z_reference: if three { (0..lat.len(Set::Real)).map(|i| lat.position(Set::Real, i)[D - 1].f64()).collect() } else { Vec::new() },
            z_disp: if three { s.displacement().iter().map(|u| u[D - 1].f64()).collect() } else { Vec::new() },
        }
    }

    /// The displacement of particle `i` as 3 components (zero beyond the dimension).
    pub fn displacement3(&self, i: usize) -> [f64; 3] {
        let u = self.disp.get(i).copied().unwrap_or([0.0; 2]);
        [u[0], u[1], self.z_disp.get(i).copied().unwrap_or(0.0)]
    }
}
