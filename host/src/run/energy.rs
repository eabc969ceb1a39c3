//! `energy.csv`: the energy ledger of a run, step by step.
//!
//! Per step: kinetic energy and stored elastic energy of the real particles (their Voronoi
//! volumes, [`tsph::Solver::energy`]); energy dissipated by viscoplastic flow,
//! `sum_steps sum_i V_i F_i (evp_i^{n+1} - evp_i^n)` with the effective stress `F` averaged over the
//! step (for von Mises and Perzyna `sigma : d eps_vp = F d evp`, module docs of `tsph::material`),
//! plus, with mass-proportional damping of rate `alpha` (`[damping]`), the energy it removes,
//! `sum_steps dt alpha (K^n + K^{n+1})` (its power is `sum_i V_i rho alpha v_i^2 = 2 alpha K`);
//! work done on the body through its faces and its surface; and the balance
//! `kinetic + elastic + dissipated - work - (kinetic + elastic at t = 0)`, zero for the exact
//! solution. Units: J per unit cross-section (1D) or per unit thickness (2D).
//!
//! The work of a step is summed over the face particles `i` (each face of each, `A_i` its share of
//! the face: its Voronoi volume over half a spacing normal to the face, `n = +-1` the outward
//! normal of a face of axis `a`) and the components `b`, by what the step prescribes there:
//!
//! - a velocity (`v_b` prescribed): the trapezoid rule over the end-of-step values,
//!   `A_i n dt (sigma_ab^n v_b^n + sigma_ab^{n+1} v_b^{n+1}) / 2` (the datum times the reaction);
//! - a traction (`sigma_ab` prescribed): the force times the displacement,
//!   `A_i n tbar_ab (u_b^{n+1} - u_b^n)`, where `tbar` is the condition's mean over the step times
//!   the particle's share of a partial load ([`tsph::Condition::share`]; the impulse the step
//!   applies, exactly unless the limited scheme meets a jump inside a step) and the displacement
//!   is what the step advanced it by, with the half-step velocity (the interpolation of the
//!   virtual particles, [`tsph::Solver::displacement`]);
//! - anything else (an absorbing face, nothing prescribed): the mean end-of-step stress times the
//!   displacement, `A_i n (sigma_ab^n + sigma_ab^{n+1}) / 2 (u_b^{n+1} - u_b^n)`.
//!
//! On the body's own surface (a particle [`tsph::Lattice::on_surface`], `A_i` the measure of the
//! surface inside its Voronoi cell, [`tsph::Lattice::surface_measure`], `n_i` the outward normal
//! there): a surface traction does the prescribed traction's work, `tbar A_i (n_i . du)` for a
//! normal traction and `tbar A_i (s_i . du)` for a tangential one (`s = (-n_y, n_x)`), `tbar` the
//! condition's mean over the step times the particle's share of the part; a free part of the
//! surface does none; under a surface velocity, slip or absorbing condition the traction is the
//! body's reaction, `A_i (sigma^n + sigma^{n+1}) / 2 . n_i . du`.
//!
//! Why the displacement and not the face particle's own velocity for a traction:
//! docs/validation.md, "The energy ledger". In short, a traction that jumps along a face (the edge
//! of a patch) excites an odd-even (two-spacing) mode in the real face particles' velocities
//! (25 % of the velocity under a 20 mm patch at 2.5 mm spacing) that the virtual particles, and so
//! the step's fluxes, do not see; the traction times that velocity counted work the body never
//! received (the balance error fell with the patch width's inverse and only at first order under
//! refinement). The half-step velocity is the one the fluxes see; with it the ledger's work
//! converges at second order to the exact work of a strip load on a half-plane.

use tsph::boundary::stress_index;
use tsph::{Material, Real, Set, Solver};

/// The largest `energy_balance_error` of a run that is not flagged (`summary.json`
/// `energy_balance_exceeded`, and a warning on stderr): 5 % of the largest energy in play.
pub const BALANCE_LIMIT: f64 = 0.05;

/// The ledger of one run.
#[derive(Debug, Clone, Default)]
pub struct Ledger {
    /// `[t, kinetic, elastic, dissipated, work, balance]` per step.
    pub rows: Vec<[f64; 6]>,
    prev: Vec<(f64, f64)>,
    /// The face particles, what is prescribed on them (fixed for a run), and their state at the
    /// last record (the start of the next step). Not saved in a checkpoint: the restored state
    /// gives it ([`Ledger::rebase`]).
    face: Vec<FaceParticle>,
    work: f64,
    dissipated: f64,
    e0: f64,
}

/// One face particle of the ledger.
#[derive(Debug, Clone)]
struct FaceParticle {
    /// Its index among the real particles.
    i: usize,
    /// Per face it lies on: the face's axis and `A_i n` (area times outward normal) [m^2 in 3D].
    faces: Vec<(usize, f64)>,
    /// On the body's surface (not a face of the box): `A_i n_i`, the surface's measure inside
    /// the particle's Voronoi cell times its outward normal [m^2 in 3D].
    surface: Option<[f64; 3]>,
    /// The surface tractions that reach it: the condition's index, the particle's share of its
    /// part, and `true` for a tangential one ([`tsph::Component::SurfaceShear`]).
    surface_loads: Vec<(usize, f64, bool)>,
    /// A surface velocity, slip or absorbing condition reaches it: the traction there is the
    /// body's reaction, and its work the particle's own `sigma . n` times the displacement.
    surface_reaction: bool,
    /// Per velocity component: prescribed (a velocity condition is the last to reach it).
    velocity: [bool; 3],
    /// Per stress component: the condition prescribing it (the last to reach it) and the
    /// particle's share of it.
    stress: [Option<(usize, f64)>; 6],
    /// Displacement [m], stress [Pa] and velocity [m/s] at the last record.
    u: [f64; 3],
    s: [f64; 6],
    v: [f64; 3],
}

impl Ledger {
    /// Records the state of `solver` at its current time (the first call sets the reference).
    pub fn record<T: Real, const D: usize, const N: usize, const E: usize>(&mut self, solver: &Solver<T, D, N, E>) {
        let p = solver.problem();
        let lat = &p.lattice;
        let first = self.rows.is_empty();
        if first {
            self.prev = vec![(0.0, 0.0); solver.real().len()];
            self.rebase(solver);
        }
        let mut ddiss = 0.0;
        for (i, f) in solver.real().iter().enumerate() {
            let vol = lat.volume(Set::Real, i).f64();
            let s: [f64; 6] = f.s.map(|x| x.f64());
            let eff = Material::<f64>::effective_stress(D, &s);
            let evp = f.evp.f64();
            if let Some(prev) = self.prev.get_mut(i) {
                if !first {
                    ddiss += vol * 0.5 * (eff + prev.1) * (evp - prev.0);
                }
                *prev = (evp, eff);
            }
        }
        let e = solver.energy();
        let (kinetic, elastic) = (e.kinetic.f64(), e.strain.f64());
        if first {
            self.e0 = kinetic + elastic;
        } else {
            self.work += self.step_work(solver);
            self.dissipated += ddiss;
            let alpha = p.boundary.damping_rate().f64();
            if alpha > 0.0 {
                let before = self.rows.last().map_or(0.0, |r| r[1]);
                self.dissipated += p.dt.f64() * alpha * (before + kinetic);
            }
            self.take_state(solver);
        }
        let t = solver.steps() as f64 * p.dt.f64();
        let balance = kinetic + elastic + self.dissipated - self.work - self.e0;
        self.rows.push([t, kinetic, elastic, self.dissipated, self.work, balance]);
    }

    /// The work done through the faces in the step just taken (module docs).
    fn step_work<T: Real, const D: usize, const N: usize, const E: usize>(&self, solver: &Solver<T, D, N, E>) -> f64 {
        let p = solver.problem();
        let dt = p.dt.f64();
        let step = solver.steps();
        let (t0, t1) = (T::of(step.saturating_sub(1) as f64) * p.dt, T::of(step as f64) * p.dt);
        let mean: Vec<f64> = p.boundary.conditions().iter().map(|c| c.value.mean(t0, t1).f64()).collect();
        let (real, disp) = (solver.real(), solver.displacement());
        let mut work = 0.0;
        for fp in &self.face {
            let (Some(f), Some(u1)) = (real.get(fp.i), disp.get(fp.i)) else {
                continue;
            };
            for &(a, an) in &fp.faces {
                for (b, ub) in u1.iter().enumerate() {
                    let k = stress_index(a, b);
                    let (s1, v1, du) = (f.s[k].f64(), f.v[b].f64(), ub.f64() - fp.u[b]);
                    let w = if fp.velocity[b] {
                        0.5 * (fp.s[k] * fp.v[b] + s1 * v1) * dt
                    } else if let Some((c, share)) = fp.stress[k] {
                        mean.get(c).copied().unwrap_or(0.0) * share * du
                    } else {
                        0.5 * (fp.s[k] + s1) * du
                    };
                    work += an * w;
                }
            }
            if let Some(an) = fp.surface {
                let du: [f64; 3] = core::array::from_fn(|b| u1.get(b).map_or(0.0, |x| x.f64() - fp.u[b]));
                if fp.surface_reaction {
                    // The mean traction (sigma^n + sigma^{n+1}) / 2 . (A n) times the displacement.
                    for (b, dub) in du.iter().enumerate().take(D) {
                        let mut t = 0.0;
                        for (a, na) in an.iter().enumerate().take(D) {
                            let k = stress_index(a, b);
                            t += 0.5 * (fp.s[k] + f.s[k].f64()) * na;
                        }
                        work += t * dub;
                    }
                } else {
                    // The prescribed traction (the condition's mean over the step times the share)
                    // times the area and the displacement: `value n` (normal) or `value s`,
                    // `s = (-n_y, n_x)` (tangential, 2D); a free surface does no work.
                    for &(c, share, shear) in &fp.surface_loads {
                        let dir = if shear { [-an[1], an[0], 0.0] } else { an };
                        let m = mean.get(c).copied().unwrap_or(0.0) * share;
                        work += m * (0..D).map(|b| dir[b] * du[b]).sum::<f64>();
                    }
                }
            }
        }
        work
    }

    /// Finds the face particles of `solver`'s lattice and what is prescribed on them, and takes
    /// their current state as the start of the next step (the first record, and after a
    /// checkpoint is restored).
    pub fn rebase<T: Real, const D: usize, const N: usize, const E: usize>(&mut self, solver: &Solver<T, D, N, E>) {
        let p = solver.problem();
        let (lat, b) = (&p.lattice, &p.boundary);
        let h = lat.spacing();
        self.face.clear();
        for i in 0..solver.real().len() {
            let on = lat.faces_of(i);
            let surface = body_surface(lat, i);
            if on == 0 && surface.is_none() {
                continue;
            }
            let vol = lat.volume(Set::Real, i).f64();
            let mut faces = Vec::new();
            for (a, ha) in h.iter().enumerate() {
                for high in [false, true] {
                    let face = if high { tsph::Face::high(a as u8) } else { tsph::Face::low(a as u8) };
                    if on & face.bit() != 0 {
                        faces.push((a, vol / (0.5 * ha.f64()) * if high { 1.0 } else { -1.0 }));
                    }
                }
            }
            let mask = b.mask_of(lat, i);
            let (mut velocity, mut stress) = ([false; 3], [None; 6]);
            let (mut surface_loads, mut surface_reaction) = (Vec::new(), false);
            for (k, c) in b.conditions().iter().enumerate() {
                if k >= 32 || mask & (1u32 << k) == 0 {
                    continue;
                }
                match c.component {
                    tsph::Component::Velocity(x) => {
                        if let Some(v) = velocity.get_mut(x as usize) {
                            *v = true;
                        }
                    }
                    tsph::Component::Absorbing(x) => {
                        // The characteristic sets both the velocity and the traction.
                        if let Some(v) = velocity.get_mut(x as usize) {
                            *v = false;
                        }
                        if let Some(s) = stress.get_mut(stress_index(c.face.axis as usize, x as usize)) {
                            *s = None;
                        }
                    }
                    tsph::Component::Stress(x) => {
                        let share = if c.is_partial() { c.share(lat, i).f64() } else { 1.0 };
                        if let Some(s) = stress.get_mut(x as usize) {
                            *s = Some((k, share));
                        }
                    }
                    // On the body's surface, as `tsph::Boundary::apply` does: a traction on the
                    // whole surface (not extrapolated) sets it, one on a part adds its share.
                    tsph::Component::Surface | tsph::Component::SurfaceShear => {
                        let shear = c.component == tsph::Component::SurfaceShear;
                        let whole = c.part == tsph::boundary::ALL_PARTS;
                        if whole && !shear && !b.extrapolates_surface() {
                            surface_loads.clear();
                        }
                        let share = if whole { 1.0 } else { lat.surface_share(i, c.part) };
                        surface_loads.push((k, share, shear));
                    }
                    tsph::Component::SurfaceSlip | tsph::Component::SurfaceVelocity(_) | tsph::Component::SurfaceAbsorbing(_) => {
                        surface_reaction = true;
                    }
                }
            }
            self.face.push(FaceParticle { i, faces, surface, surface_loads, surface_reaction, velocity, stress, u: [0.0; 3], s: [0.0; 6], v: [0.0; 3] });
        }
        self.take_state(solver);
    }

    /// The face particles' displacement, stress and velocity now, for the next step's work.
    fn take_state<T: Real, const D: usize, const N: usize, const E: usize>(&mut self, solver: &Solver<T, D, N, E>) {
        let (real, disp) = (solver.real(), solver.displacement());
        for fp in &mut self.face {
            if let (Some(f), Some(u)) = (real.get(fp.i), disp.get(fp.i)) {
                fp.u = core::array::from_fn(|k| u.get(k).map_or(0.0, |x| x.f64()));
                fp.s = f.s.map(|x| x.f64());
                fp.v = f.v.map(|x| x.f64());
            }
        }
    }

    /// The ledger as numbers, for a checkpoint: `[0, work, dissipated, e0, rows, 6 x rows...,
    /// particles, 2 x particles...]` (the first slot held the last step's face power of an
    /// earlier ledger; unused). The face particles' state at the last record is the
    /// checkpoint's own state: [`Ledger::rebase`] takes it after a restore.
    pub fn save(&self) -> Vec<f64> {
        let mut o = vec![0.0, self.work, self.dissipated, self.e0, self.rows.len() as f64];
        o.extend(self.rows.iter().flatten());
        o.push(self.prev.len() as f64);
        o.extend(self.prev.iter().flat_map(|&(a, b)| [a, b]));
        o
    }

    /// The ledger [`Ledger::save`] wrote, or `None` if `x` is not one (wrong lengths or counts).
    pub fn restore(x: &[f64]) -> Option<Ledger> {
        let count = |v: f64| (v >= 0.0 && v.fract() == 0.0 && v < 1e15).then_some(v as usize);
        let (head, rest) = x.split_at_checked(5)?;
        let nrows = count(head[4])?;
        let (rows, rest) = rest.split_at_checked(nrows.checked_mul(6)?)?;
        let (np, prev) = rest.split_first()?;
        let np = count(*np)?;
        if prev.len() != np.checked_mul(2)? {
            return None;
        }
        Some(Ledger {
            rows: rows.chunks_exact(6).map(|c| core::array::from_fn(|k| c[k])).collect(),
            prev: prev.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
            face: Vec::new(),
            work: head[1],
            dissipated: head[2],
            e0: head[3],
        })
    }

    /// Largest `|balance|` over the run relative to the largest energy in play (the initial
    /// energy, kinetic plus elastic, the work, the dissipation), if anything was in play.
    pub fn balance_error(&self) -> Option<f64> {
        let scale = self
            .rows
            .iter()
            .map(|r| (r[1] + r[2]).max(r[3].abs()).max(r[4].abs()))
            .fold(self.e0, f64::max);
        let worst = self.rows.iter().map(|r| r[5].abs()).fold(0.0, f64::max);
        (scale > 0.0).then(|| worst / scale)
    }

    /// The CSV text of `energy.csv`.
    pub fn csv(&self) -> String {
        let mut o = String::from("t,kinetic,elastic,dissipated,work,balance\n");
        for r in &self.rows {
            o.push_str(&format!("{:e},{:e},{:e},{:e},{:e},{:e}\n", r[0], r[1], r[2], r[3], r[4], r[5]));
        }
        o
    }
}

/// `A_i n_i` of real particle `i` on the body's curved or cut surface (not a face of the box):
/// the measure of the surface inside its Voronoi cell ([`tsph::Lattice::surface_measure`], to
/// the depth the loads' shares use) times the outward normal there; `None` off the surface.
fn body_surface<T: Real, const D: usize>(lat: &tsph::Lattice<T, D>, i: usize) -> Option<[f64; 3]> {
    if !lat.on_surface(i) {
        return None;
    }
    let depth = if D == 3 { tsph::lattice::SHARE_DEPTH / 2 } else { tsph::lattice::SHARE_DEPTH };
    let (area, _) = lat.surface_measure(i, tsph::boundary::ALL_PARTS, depth);
    if area <= 0.0 {
        return None;
    }
    let n = lat.surface_normal(i);
    Some(core::array::from_fn(|a| area * n[a].f64()))
}
