//! `energy.csv`: the energy ledger of a run, step by step.
//!
//! Per step: kinetic energy and stored elastic energy of the real particles (their Voronoi
//! volumes, [`tsph::Solver::energy`]); energy dissipated by viscoplastic flow,
//! `sum_steps sum_i V_i F_i (evp_i^{n+1} - evp_i^n)` with the effective stress `F` averaged over the
//! step (for von Mises and Perzyna `sigma : d eps_vp = F d evp`, module docs of `tsph::material`),
//! plus, with mass-proportional damping of rate `alpha` (`[damping]`), the energy it removes,
//! `sum_steps dt alpha (K^n + K^{n+1})` (its power is `sum_i V_i rho alpha v_i^2 = 2 alpha K`);
//! work done on the body through its faces, `sum_steps dt (P^n + P^{n+1}) / 2` with the power
//! `P = sum_faces sum_i A_i sum_b t_b v_b`, `t_b = n_a sigma_ab` the traction on face particle `i`
//! and `A_i` its share of the face (its Voronoi volume over half a spacing normal to the face); and
//! the balance `kinetic + elastic + dissipated - work - (kinetic + elastic at t = 0)`, zero for the
//! exact solution. Units: J per unit cross-section (1D) or per unit thickness (2D).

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
    power: f64,
    work: f64,
    dissipated: f64,
    e0: f64,
}

impl Ledger {
    /// Records the state of `solver` at its current time (the first call sets the reference).
    pub fn record<T: Real, const D: usize, const N: usize, const E: usize>(&mut self, solver: &Solver<T, D, N, E>) {
        let p = solver.problem();
        let lat = &p.lattice;
        let h = lat.spacing();
        let first = self.rows.is_empty();
        if first {
            self.prev = vec![(0.0, 0.0); solver.real().len()];
        }
        let (mut power, mut ddiss) = (0.0, 0.0);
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
            let faces = lat.faces_of(i);
            if faces == 0 {
                continue;
            }
            for a in 0..D {
                for high in [false, true] {
                    let face = if high { tsph::Face::high(a as u8) } else { tsph::Face::low(a as u8) };
                    if faces & face.bit() == 0 {
                        continue;
                    }
                    let area = vol / (0.5 * h[a].f64());
                    let n = if high { 1.0 } else { -1.0 };
                    let mut tv = 0.0;
                    for b in 0..D {
                        tv += n * s[stress_index(a, b)] * f.v[b].f64();
                    }
                    power += area * tv;
                }
            }
        }
        let e = solver.energy();
        let (kinetic, elastic) = (e.kinetic.f64(), e.strain.f64());
        if first {
            self.e0 = kinetic + elastic;
        } else {
            self.work += 0.5 * (self.power + power) * p.dt.f64();
            self.dissipated += ddiss;
            let alpha = p.boundary.damping_rate().f64();
            if alpha > 0.0 {
                let before = self.rows.last().map_or(0.0, |r| r[1]);
                self.dissipated += p.dt.f64() * alpha * (before + kinetic);
            }
        }
        self.power = power;
        let t = solver.steps() as f64 * p.dt.f64();
        let balance = kinetic + elastic + self.dissipated - self.work - self.e0;
        self.rows.push([t, kinetic, elastic, self.dissipated, self.work, balance]);
    }

    /// The ledger as numbers, for a checkpoint: `[power, work, dissipated, e0, rows, 6 x rows...,
    /// particles, 2 x particles...]`.
    pub fn save(&self) -> Vec<f64> {
        let mut o = vec![self.power, self.work, self.dissipated, self.e0, self.rows.len() as f64];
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
            power: head[0],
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
