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
    /// For a body that is not the whole box ([`tsph::Lattice::with_body`]): which real particles
    /// (lattice slots, in lattice order) are part of it; empty for the whole box (all are).
    pub present: Vec<bool>,
    /// The same for the virtual particles (the lattice cells, in lattice order).
    pub cells: Vec<bool>,
    /// Total strain of every real particle, `[exx, eyy, ezz, exy, eyz, ezx]` (tensor shear;
    /// [`crate::outputs::strain`]); empty until [`crate::outputs::strain::with_strain`].
    pub strain: Vec<[f64; 6]>,
}

impl Snapshot {
    /// `true` if real particle `i` (a lattice slot) is part of the body: always for the whole
    /// box. The field outputs (`fields.csv`, the VTU, the maps) hold only these.
    pub fn exists(&self, i: usize) -> bool {
        self.present.get(i).copied().unwrap_or(true)
    }

    /// `true` if virtual particle (lattice cell) `c` is part of the body: always for the whole
    /// box. The VTU's cells are these.
    pub fn cell_exists(&self, c: usize) -> bool {
        self.cells.get(c).copied().unwrap_or(true)
    }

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
        let body = lat.body().is_some();
        let mask = |set: Set| if body { (0..lat.len(set)).map(|i| lat.present(set, i)).collect() } else { Vec::new() };
        Snapshot {
            strain: Vec::new(),
            material,
            present: mask(Set::Real),
            cells: mask(Set::Virtual),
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
