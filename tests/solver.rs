//! The two-step Taylor solver on the 1D bar: boundary conditions, symmetry, determinism, exact
//! transport at Courant number 1, failure modes. Expected values say where they come from.

use tsph::{
    Boundary, Error, Face, Kernel, Lattice, Material, Method, Model, Perzyna, Problem, Solver, TimeFunction,
    Workspace,
};

const N: usize = 512;
const E: usize = 2048;
type Ws<T> = Workspace<T, 1, N, E>;

fn material(model: Model<f64>) -> Material<f64> {
    Material {
        density: 2000.0,
        young: 8e7,
        poisson: 0.0,
        model,
    }
}

fn perzyna(n: f64, gamma: f64, h: f64, residual: f64) -> Model<f64> {
    Model::Perzyna(Perzyna {
        yield_stress: 4e5,
        hardening: h,
        fluidity: gamma,
        exponent: n,
        residual_yield: residual,
    })
}

/// The paper's bar (section 4.1): pushed at x = 0 with v0 for tf, fixed at x = L.
fn bar(particles: usize, dt: f64, model: Model<f64>) -> Problem<f64, 1> {
    tsph::cases::bar(1.0, particles, material(model), 1.0, 2.5e-3, dt, Kernel::default()).unwrap()
}

/// Each prescribed component holds exactly after every step.
#[test]
fn boundary_values_hold_after_every_step() {
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(bar(100, 5e-5, perzyna(2.0, 2.0, -8e6, 0.0)), &mut ws).unwrap();
    for _ in 0..240 {
        s.step().unwrap();
        let t = s.time();
        let r: Vec<_> = s.real().iter().collect();
        let expect = if t < 2.5e-3 * (1.0 - 1e-9) { 1.0 } else { 0.0 };
        assert_eq!(r[0].v[0], expect, "t = {t}");
        assert_eq!(r[99].v[0], 0.0);
    }
}

/// Symmetry: a bar pushed inwards equally at both ends is mirror symmetric about its middle,
/// sigma(x) = sigma(L - x) and v(x) = -v(L - x), to round-off.
#[test]
fn symmetric_load_gives_a_mirror_symmetric_solution() {
    let mut p = bar(81, 4e-5, perzyna(1.0, 25.0, -8e6, 0.0));
    let mut b = Boundary::new();
    b.velocity(Face::low(0), 0, TimeFunction::Pulse { value: 1.0, duration: 2.5e-3 })
        .unwrap();
    b.velocity(Face::high(0), 0, TimeFunction::Pulse { value: -1.0, duration: 2.5e-3 })
        .unwrap();
    p.boundary = b;
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(p, &mut ws).unwrap();
    let mut yielded = false;
    for _ in 0..300 {
        s.step().unwrap();
        let r: Vec<_> = s.real().iter().collect();
        for i in 0..81 {
            let (a, m) = (&r[i], &r[80 - i]);
            assert!((a.s[0] - m.s[0]).abs() <= 1e-9 * 8e5, "sigma at {i}: {} vs {}", a.s[0], m.s[0]);
            assert!((a.v[0] + m.v[0]).abs() <= 1e-9, "v at {i}");
            assert!((a.evp - m.evp).abs() <= 1e-12);
            yielded |= a.evp > 0.0;
        }
    }
    assert!(yielded, "the test should exercise the viscoplastic source");
}

/// Determinism: the same problem gives bit-identical states.
/// A restored 1D state with `-0.0` in a component the bar does not use (`yy`, which the
/// workspace stores in 1D next to `xx`) continues exactly as the run itself: the restore writes
/// `+0.0` there, the value the step keeps (expected: the bits of the uninterrupted run).
#[test]
fn restore_normalises_a_signed_zero_in_an_unused_component() {
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(bar(101, 5e-5, Model::Elastic), &mut ws).unwrap();
    for _ in 0..10 {
        s.step().unwrap();
    }
    let (real, disp) = (s.real().iter().collect::<Vec<_>>(), s.displacement().to_vec());
    let mut signed = real.clone();
    signed[3].s[1] = -0.0;
    s.restore(10, &signed, &disp).unwrap();
    assert_eq!(s.real().get(3).map(|f| f.s[1].to_bits()), Some(0.0f64.to_bits()));
    let bits = |s: &Solver<'_, f64, 1, N, E>| s.real().iter().map(|f| f.s.map(f64::to_bits)).collect::<Vec<_>>();
    let mut ws2 = Ws::<f64>::boxed();
    let mut t = Solver::new(bar(101, 5e-5, Model::Elastic), &mut ws2).unwrap();
    for _ in 0..20 {
        t.step().unwrap();
    }
    for _ in 0..10 {
        s.step().unwrap();
    }
    assert_eq!(bits(&s), bits(&t));
}

#[test]
fn runs_are_bit_identical() {
    let run = || {
        let mut ws = Ws::<f64>::boxed();
        let mut s = Solver::new(bar(100, 5e-5, perzyna(2.0, 2.0, -8e6, 0.0)), &mut ws).unwrap();
        for _ in 0..240 {
            s.step().unwrap();
        }
        s.real().iter().map(|f| (f.s[0].to_bits(), f.v[0].to_bits(), f.evp.to_bits())).collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

/// Steps the bar of `particles` particles at `dt` (Courant number 1) for 240 steps and checks the
/// wall stress against `-8e5` Pa on the steps of `plateau`, 0 elsewhere, skipping the steps of
/// `jump` (the wall sits on a jump there).
fn transported_exactly(particles: usize, dt: f64, plateau: core::ops::RangeInclusive<u32>, jump: &[u32]) {
    let mut ws = Ws::<f64>::boxed();
    let p = bar(particles, dt, Model::Elastic);
    assert!((p.courant() - 1.0).abs() < 1e-12);
    let mut s = Solver::new(p, &mut ws).unwrap();
    for n in 1..=240 {
        s.step().unwrap();
        let sigma = s.real().get(particles - 1).unwrap().s[0];
        let expect = if jump.contains(&n) { None } else if plateau.contains(&n) { Some(-8e5) } else { Some(0.0) };
        if let Some(e) = expect {
            assert!((sigma - e).abs() < 1e-6 * 8e5, "step {n}: {sigma}");
        }
    }
}

/// At Courant number 1 the scheme with nearest-neighbour support is the two-step Lax-Wendroff
/// scheme, which transports a discontinuity exactly (its amplification factor is exp(-i k dx)).
/// Expected: the wall stress is exactly 0 before the wave arrives, exactly -2 Z v0 = -8e5 Pa on
/// the plateau (elastic reflection doubles the incident 4e5 Pa, section 4.1.1), exactly 0 after.
#[test]
fn courant_one_transports_the_pulse_exactly() {
    // dx = 1/100 m, c = 200 m/s: dt = dx/c = 5e-5 s. Front at L at t0 = 5 ms (step 100), tail at
    // 7.5 ms (step 150); at steps 100 and 150 the wall sits on the jump.
    transported_exactly(101, 5e-5, 101..=149, &[100, 150]);
}

/// The same with a pulse that ends in the middle of a step: N = 100 particles, dx = 1/99 m,
/// dt = dx/c, so the pulse of 2.5 ms lasts 49.5 steps and its tail reaches the wall at step 148.5.
/// With the boundary data averaged over the step at the half step, the transport stays exact:
/// -8e5 Pa from step 100 to 148, 0 from step 149 (step 99 sits on the front's jump).
#[test]
fn courant_one_with_a_pulse_ending_mid_step() {
    transported_exactly(100, (1.0 / 99.0) / 200.0, 100..=148, &[99]);
}

/// Energy balance of the elastic bar. While the pulse is on, the pushed end works against the
/// incident stress Z v0, so the energy grows as Z v0^2 t (Z = rho c = 4e5 Pa s/m, v0 = 1 m/s),
/// reaching 1000 J per m^2 at tf = 2.5 ms; afterwards both ends are held and do no work, so the
/// exact energy stays 1000 J/m^2. The scheme resolves each jump of the boundary velocity within
/// one step, so it follows the input to within one step's worth, Z v0^2 dt = 20 J/m^2; afterwards
/// it may only lose energy (never rising 0.1 % above its value at tf) and loses less than 5 % by
/// 12 ms.
#[test]
fn elastic_bar_energy_balance() {
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(bar(100, 5e-5, Model::Elastic), &mut ws).unwrap();
    let z = 2000.0 * 200.0;
    for n in 1..=50 {
        s.step().unwrap();
        let t = n as f64 * 5e-5;
        let e = s.energy().total();
        assert!((e - z * t).abs() < z * 5e-5, "step {n}: {e} vs {}", z * t);
    }
    let etf = s.energy().total();
    for n in 51..=240 {
        s.step().unwrap();
        let e = s.energy().total();
        assert!(e <= etf * 1.001, "step {n}: {e} above {etf}");
        assert!(e >= 0.95 * z * 2.5e-3, "step {n}: {e}");
    }
}

/// Softening to zero without a residual strength is an error naming the particle, never a NaN;
/// with a residual strength the run goes on and stays finite.
#[test]
fn softening_to_zero() {
    // H = -4e8: the yield stress 4e5 reaches zero at evp = 1e-3, i.e. after 1 ms of flow at
    // gamma = 1 (N = 0).
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(bar(100, 5e-5, perzyna(0.0, 1.0, -4e8, 0.0)), &mut ws).unwrap();
    let err = (0..240).find_map(|_| s.step().err());
    assert!(matches!(err, Some(Error::YieldExhausted { .. })), "{err:?}");
    // The failed solver keeps failing with the same error.
    assert_eq!(s.step().err(), err);
    let mut ws = Ws::<f64>::boxed();
    let mut s = Solver::new(bar(100, 5e-5, perzyna(0.0, 1.0, -4e8, 8e4)), &mut ws).unwrap();
    for _ in 0..240 {
        s.step().unwrap();
    }
    assert!(s.real().iter().all(|f| f.s[0].is_finite() && f.evp > -1e-300));
}

/// An unstable time step (Courant number 2) blows up; the solver reports a non-finite field at
/// a particle instead of returning NaNs.
#[test]
fn blow_up_is_reported() {
    let mut ws = Ws::<f64>::boxed();
    let mut p = bar(100, 1e-4, Model::Elastic);
    // Without the flag the core refuses the time step (it is twice the stability limit).
    assert!(matches!(Solver::new(p.clone(), &mut ws).err(), Some(Error::OutOfRange { name: "dt", .. })));
    p.allow_unstable = true;
    let mut s = Solver::new(p, &mut ws).unwrap();
    let err = (0..100_000).find_map(|_| s.step().err());
    assert!(matches!(err, Some(Error::NonFiniteState { .. })), "{err:?}");
}

/// Too many particles for the compiled capacity is an error.
#[test]
fn capacity_is_checked() {
    let mut ws = Workspace::<f64, 1, 64, 256>::boxed();
    let e = Solver::new(bar(100, 5e-5, Model::Elastic), &mut ws).err();
    assert!(matches!(e, Some(Error::Capacity { .. })), "{e:?}");
    let mut p = bar(100, 5e-5, Model::Elastic);
    p.dt = -1.0;
    let mut ws = Ws::<f64>::boxed();
    assert_eq!(
        Solver::new(p, &mut ws).err(),
        Some(Error::OutOfRange { name: "dt", requirement: "positive" })
    );
}

/// The capacities can be known before building, and the capacity error names the exact need.
/// Expected: the 251-particle bar has 502 neighbour pairs in its virtual-to-real interpolation
/// (each of the 249 interior real particles has two virtual neighbours, the ends grow their
/// supports to reach two more: 2 * 249 + 2 * 2, found independently by bisection of `E` in the
/// issue that asked for this), 500 in the other three (two neighbours per virtual particle). The
/// operators are stored as row classes (translates share one, `tsph::rows`): each operator has the
/// left end's, the interior's and the right end's class (the end rows' weights come from other
/// inputs: an end real particle owns half a cell, an end real target has a grown support), so
/// 2 + 2 + 2 = 6 entries, except the virtual-to-real gradient's 1 + 2 + 1 = 4 (an end
/// particle's gradient has its one inner neighbour: 500 = 2 * 249 + 2 pairs). So `E = 6` builds;
/// one entry fewer is refused with the exact number, at every capacity below.
#[test]
fn requirements_are_exact_and_the_capacity_error_names_them() {
    let p = bar(251, 1.5e-5, Model::Elastic);
    let need = p.requirements().unwrap();
    assert_eq!(need.operator_entries, [500, 500, 502, 500]);
    assert_eq!(need.class_entries, [6, 6, 6, 4]);
    assert_eq!((need.real, need.virtual_particles, need.particles, need.entries), (251, 250, 251, 6));
    let mut ws = Workspace::<f64, 1, 251, 6>::boxed();
    let s = Solver::new(p.clone(), &mut ws).unwrap();
    assert_eq!(s.operator_entries(), need.operator_entries);
    assert_eq!(s.operator_classes(), [(3, 6), (3, 6), (3, 6), (3, 4)]);
    for e in [5, 3] {
        let want = Some(Error::Capacity { what: "operator class entries", needed: 6, capacity: e });
        let got = match e {
            5 => Solver::new(p.clone(), &mut Workspace::<f64, 1, 251, 5>::boxed()).err(),
            _ => Solver::new(p.clone(), &mut Workspace::<f64, 1, 251, 3>::boxed()).err(),
        };
        assert_eq!(got, want, "E = {e}");
    }
    let mut ws = Workspace::<f64, 1, 250, 6>::boxed();
    assert_eq!(
        Solver::new(p, &mut ws).err(),
        Some(Error::Capacity { what: "real particles", needed: 251, capacity: 250 })
    );
}

/// Taylor-Galerkin: every operator has (D + 1) entries per element; the consistent mass matrix
/// three per interior node and two per end node in 1D (tridiagonal). Expected values from that
/// count; the solver agrees, and refuses one entry fewer with the exact number.
#[test]
fn taylor_galerkin_requirements_are_exact() {
    let mut p = bar(100, 1e-5, Model::Elastic);
    p.method = Method::TaylorGalerkin {
        mass: tsph::Mass::Consistent { tolerance: 1e-10, max_iterations: 200 },
        diagonal: tsph::Diagonal::Up,
    };
    let need = p.requirements().unwrap();
    assert_eq!(need.operator_entries, [198; 4]);
    assert_eq!(need.mass_entries, 3 * 98 + 2 * 2);
    assert_eq!((need.particles, need.entries), (100, 298));
    let mut ws = Workspace::<f64, 1, 100, 298>::boxed();
    let mut fem = tsph::FemWorkspace::<f64, 100, 298>::boxed();
    assert!(Solver::with_fem(p.clone(), &mut ws, &mut fem).is_ok());
    let mut ws = Workspace::<f64, 1, 100, 297>::boxed();
    let mut fem = tsph::FemWorkspace::<f64, 100, 297>::boxed();
    assert_eq!(
        Solver::with_fem(p, &mut ws, &mut fem).err(),
        Some(Error::Capacity { what: "operator entries (neighbour pairs)", needed: 298, capacity: 297 })
    );
}

/// f32 (the Cortex-M4F's hardware type) follows f64 closely on the elastic bar: the wall stress
/// differs by less than 1e-4 of its peak at every step (single precision carries ~7 digits; the
/// scheme is linear and stable, so round-off does not grow).
#[test]
fn f32_follows_f64() {
    let p64 = bar(100, 5e-5, Model::Elastic);
    let mut b = Boundary::<f32>::new();
    b.velocity(Face::low(0), 0, TimeFunction::Pulse { value: 1.0, duration: 2.5e-3 })
        .unwrap();
    b.fixed(Face::high(0), 1).unwrap();
    let p32 = Problem::<f32, 1> {
        lattice: Lattice::new([100], [1.0]).unwrap(),
        material: Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic },
        materials: tsph::Materials::new(),
        boundary: b,
        dt: 5e-5,
        kernel: Kernel::default(),
        method: Method::Tsph,
        allow_unstable: false,
        limiter: tsph::Limiter::None,
    };
    let mut w64 = Ws::<f64>::boxed();
    let mut w32 = Ws::<f32>::boxed();
    let mut a = Solver::new(p64, &mut w64).unwrap();
    let mut c = Solver::new(p32, &mut w32).unwrap();
    for _ in 0..240 {
        a.step().unwrap();
        c.step().unwrap();
        let d = (a.real().get(99).unwrap().s[0] - c.real().get(99).unwrap().s[0] as f64).abs();
        assert!(d < 1e-4 * 8e5, "{d}");
    }
}
