mod common;
use common::{big_stack, tsph_problem};
use tsph::shape::{Primitive, Shape};
use tsph::{Boundary, Face, Fields, Lattice, Limiter, Material, Model, Set, Solver, TimeFunction, Workspace};

fn material() -> Material<f64> {
    Material { density: 2000.0, young: 8e7, poisson: 0.25, model: Model::Elastic }
}

fn run(mode: u8, center: [f64; 2], r: f64, limiter: Limiter, steps: usize, courant: f64) {
    let lat = Lattice::<f64, 2>::new([41, 41], [1.0, 1.0]).unwrap();
    let mut s = Shape::<2>::new();
    let plate = s.primitive(Primitive::Box { lo: [0.0, 0.0], hi: [1.0, 1.0] }).unwrap();
    let hole = if r < 0.0 {
        let o: f64 = std::env::var("OFF").unwrap_or("0.3".into()).parse().unwrap();
        let h = 0.025;
        s.primitive(Primitive::Box { lo: [0.3 - o * h, 0.4 - o * h], hi: [0.7 + o * h, 0.6 + o * h] }).unwrap()
    } else { s.primitive(Primitive::Ball { center, radius: r }).unwrap() };
    s.difference(plate, hole).unwrap();
    let body = lat.with_body(s).unwrap();

    let dx = body.spacing()[0];
    let c = (8e7 * 1.2 / 2000.0f64).sqrt();
    let mut b = Boundary::new();
    for f in [Face::low(0), Face::high(0), Face::low(1), Face::high(1)] {
        b.traction_free(f, 2).unwrap();
    }
    b.surface(TimeFunction::Constant(0.0)).unwrap();
    let mut p = tsph_problem(body, material(), b.clone(), courant * dx / c, limiter);
    if let Ok(h) = std::env::var("HDX") { p.kernel.h_over_dx = h.parse().unwrap(); }
    let mut ws = Workspace::<f64, 2, 1681, 65536>::boxed();
    let mut solver = Solver::new(p, &mut ws).unwrap();
    let n = body.len(Set::Real);
    let mut real = vec![Fields::ZERO; n];
    let mut moved = 0;
    for (k, f) in real.iter_mut().enumerate() {

        if body.present(Set::Real, k) {
            let x = body.position(Set::Real, k);
            f.v[0] = 0.1 * (3.0 * x[0]).sin() * (2.0 * x[1]).cos();
            f.v[1] = 0.05 * (x[0] + x[1]).cos();
        }
    }
    {
        let pr: Vec<usize> = (0..n).filter(|&k| body.present(Set::Real, k)).collect();
        let mut dmin = f64::MAX;
        for &a in &pr { for &b in &pr { if a < b { let (x, y) = (body.position(Set::Real, a), body.position(Set::Real, b)); let d = (x[0]-y[0]).hypot(x[1]-y[1]); if d < dmin { dmin = d; } } } }
        let fr: Vec<f64> = (0..body.len(Set::Virtual)).filter(|&k| body.present(Set::Virtual, k)).map(|k| body.volume(Set::Virtual, k) / (dx*dx)).collect();
        let fmin = fr.iter().cloned().fold(1.0, f64::min);
        let rr: Vec<f64> = pr.iter().map(|&k| body.volume(Set::Real, k) / (dx*dx)).collect();
        let rmin = rr.iter().cloned().fold(1.0, f64::min);
        println!("  min real separation/h {:.3}, min virtual frac {fmin:.4}, min real frac {rmin:.4}", dmin / dx);
    }
    solver.restore(0, &real, &vec![[0.0; 2]; n]).unwrap();
    let e0 = solver.energy().total();
    let mut emax: f64 = 0.0;
    let mut grew = None;
    let mut last = e0;
    for k in 0..steps {
        if solver.step().is_err() { grew = grew.or(Some(k)); break; }
        let e = solver.energy().total();
        emax = emax.max(e);
        last = e;
        if e > 1.01 * e0 && grew.is_none() { grew = Some(k); }
        if e > 3.0 * e0 {
            let mut top: Vec<(f64, usize, Set)> = Vec::new();
            for (set, fs) in [(Set::Real, solver.real().iter().collect::<Vec<_>>()), (Set::Virtual, solver.virtual_fields().collect::<Vec<_>>())] {
                for (i, f) in fs.iter().enumerate() {
                    top.push((f.v[0].hypot(f.v[1]), i, set));
                }
            }
            top.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            for &(v, i, set) in top.iter().take(8) {
                let x = body.position(set, i);
                let m = body.multi_index(set, i);
                let frac = body.volume(set, i) / (dx * dx);
                let d = ((x[0] - center[0]).hypot(x[1] - center[1]) - r) / dx;
                println!("   {set:?} {i} m {m:?} |v| {v:.3e} frac {frac:.3} dist/h {d:.3} moved {}", false);
            }
            break;
        }
    }
    println!("mode {mode} c {center:?} r {r} {limiter:?} C {courant}: moved {moved} max {:.4} end {:.4} grew@{grew:?}", emax / e0, last / e0);
}

#[test]
fn exp() {
    big_stack(|| {

        if let Ok(b) = std::env::var("TAU") { tsph::lattice::TAU.store(b.parse::<f64>().unwrap().to_bits(), std::sync::atomic::Ordering::Relaxed); }
        let modes: Vec<u8> = std::env::var("MODES").unwrap_or("0,1,2".into()).split(',').map(|x| x.parse().unwrap()).collect();
        let steps: usize = std::env::var("STEPS").unwrap_or("1000".into()).parse().unwrap();
        for &mode in &modes {
            let cases: Vec<([f64; 2], f64)> = if std::env::var("BOX").is_ok() { vec![([0.0, 0.0], -1.0)] } else { vec![([0.5, 0.5], 0.2), ([0.503, 0.488], 0.13)] };
            for (c, r) in cases {
                for lim in [Limiter::None, Limiter::MONOTONE] {
                    run(mode, c, r, lim, steps, std::env::var("C").map(|x| x.parse().unwrap()).unwrap_or(0.5));
                }
            }
        }
    });
}
