//! Newmark's average acceleration on the 1D bar: exact energy conservation and the energy input.

use tsph::{Material, Model, Newmark, NewmarkBar, NewmarkWorkspace, TimeFunction};

fn bar(dt: f64) -> NewmarkBar<f64> {
    NewmarkBar {
        length: 1.0,
        nodes: 100,
        material: Material { density: 2000.0, young: 8e7, poisson: 0.0, model: Model::Elastic },
        loading: TimeFunction::Pulse { value: 1.0, duration: 2.5e-3 },
        dt,
    }
}

/// The trapezoidal rule conserves `v^T M v / 2 + u^T K u / 2` exactly for a linear undamped
/// system with constant boundary data, which the bar is once the pulse is over (both ends held).
/// Expected: the energy after the pulse is constant to round-off (1e-9 relative), and equals the
/// work done by the pushed end, Z v0^2 tf = 1000 J/m^2 (Z = rho c = 4e5 Pa s/m), to within the
/// discretisation of the jumps (5 %).
#[test]
fn energy_is_conserved_after_the_pulse() {
    let mut ws = NewmarkWorkspace::<f64, 128>::boxed();
    let mut nm = Newmark::new(bar(8e-6), &mut ws).unwrap();
    let pulse_steps = (2.5e-3_f64 / 8e-6).round() as u64;
    let mut e0 = None;
    for n in 1..=1500u64 {
        nm.step().unwrap();
        if n == pulse_steps + 1 {
            e0 = Some(nm.energy());
        }
        if let Some(e0) = e0 {
            let e = nm.energy();
            assert!((e - e0).abs() <= 1e-9 * e0, "step {n}: {e} vs {e0}");
        }
    }
    let e0 = e0.unwrap();
    assert!((e0 - 1000.0).abs() < 50.0, "{e0}");
}

#[test]
fn too_few_nodes_or_capacity_is_an_error() {
    let mut ws = NewmarkWorkspace::<f64, 64>::boxed();
    assert!(matches!(Newmark::new(bar(8e-6), &mut ws).err(), Some(tsph::Error::Capacity { .. })));
    let mut b = bar(8e-6);
    b.nodes = 2;
    let mut ws = NewmarkWorkspace::<f64, 128>::boxed();
    assert!(matches!(Newmark::new(b, &mut ws).err(), Some(tsph::Error::OutOfRange { .. })));
}
