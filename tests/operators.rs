//! Consistency of the corrected operators (eq. 28-30) on both particle sets, in 1D and 2D, at
//! every particle, boundary and corner ones included.
//!
//! Expected values: exact identities. A first-order-complete interpolation reproduces constant and
//! linear fields; a first-order-complete gradient returns the slope of a linear field. Tolerance:
//! relative 1e-12 of the field's scale (round-off only).

use tsph::lattice::Lattice;
use tsph::operator::{Gradient, GradientOp, Interpolation, InterpolationOp};
use tsph::Set;

const N: usize = 2048;
const E: usize = 16384;

fn linear<const D: usize>(x: &[f64; D]) -> f64 {
    let c = [3.0, -1.7, 0.4];
    let mut f = 2.5;
    for k in 0..D {
        f += c[k] * x[k];
    }
    f
}

fn check_lattice<const D: usize>(lat: &Lattice<f64, D>, h_over_dx: f64) {
    let h0 = h_over_dx * lat.min_spacing();
    let c = [3.0, -1.7, 0.4];
    for (src, dst) in [(Set::Real, Set::Virtual), (Set::Virtual, Set::Real)] {
        let mut interp = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
        interp.build(lat, src, dst, h0, Interpolation::Linear).unwrap();
        let mut grad = tsph::boxed_zeroed::<GradientOp<f64, D, N, E>>();
        grad.build(lat, src, dst, h0, Gradient::Difference).unwrap();
        let fsrc: Vec<f64> = (0..lat.len(src)).map(|j| linear(&lat.position(src, j))).collect();
        let scale = fsrc.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..lat.len(dst) {
            let x = lat.position(dst, i);
            let one = interp.apply(i, |_| 1.0);
            assert!((one - 1.0).abs() < 1e-12, "{src}->{dst} {i}: constant gives {one}");
            let fi = interp.apply(i, |j| fsrc[j]);
            let exact = linear(&x);
            assert!(
                (fi - exact).abs() < 1e-12 * scale,
                "{src}->{dst} particle {i} at {x:?}: linear gives {fi}, exact {exact}"
            );
            let g = grad.apply(i, exact, |j| fsrc[j]);
            for k in 0..D {
                assert!(
                    (g[k] - c[k]).abs() < 1e-12 * 4.0,
                    "{src}->{dst} particle {i} at {x:?}: d/dx{k} = {}, exact {}",
                    g[k],
                    c[k]
                );
            }
        }
    }
}

#[test]
fn linear_fields_are_exact_in_1d() {
    for n in [3, 7, 100] {
        let lat = Lattice::<f64, 1>::new([n], [1.3]).unwrap();
        for h in [0.6, 1.0, 1.7] {
            check_lattice(&lat, h);
        }
    }
}

#[test]
fn linear_fields_are_exact_in_2d_including_corners() {
    for (nx, ny) in [(3, 3), (3, 5), (21, 41)] {
        let lat = Lattice::<f64, 2>::new([nx, ny], [0.5, 1.0]).unwrap();
        for h in [0.6, 1.1] {
            check_lattice(&lat, h);
        }
    }
    // Unequal spacings.
    let lat = Lattice::<f64, 2>::new([9, 4], [1.0, 0.2]).unwrap();
    check_lattice(&lat, 0.6);
}

/// The smallest lattice, two particles: the virtual set is one particle, which cannot carry a
/// linear field, so the virtual->real interpolation falls back to Shepard: constants stay exact.
#[test]
fn two_particle_bar_reproduces_constants() {
    let lat = Lattice::<f64, 1>::new([2], [1.0]).unwrap();
    let mut op = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
    op.build(&lat, Set::Virtual, Set::Real, 0.6, Interpolation::Linear).unwrap();
    for i in 0..2 {
        assert!((op.apply(i, |_| 7.0) - 7.0).abs() < 1e-12);
    }
    let mut g = tsph::boxed_zeroed::<GradientOp<f64, 1, N, E>>();
    g.build(&lat, Set::Virtual, Set::Real, 0.6, Gradient::Difference).unwrap();
    // One neighbour at +-dx/2: the difference gradient is (f_v - f_i) / (x_v - x_i).
    assert!((g.apply(0, 1.0, |_| 2.0)[0] - 2.0).abs() < 1e-12);
}

/// docs/method.md, "Gradient in difference form": the printed eq. 29 is not first-order complete at boundary particles.
/// Expected: interior particles get the exact slope, the end particles of a bar do not.
#[test]
fn printed_gradient_fails_only_at_the_boundary() {
    let lat = Lattice::<f64, 1>::new([10], [1.0]).unwrap();
    let h0 = 0.6 * lat.min_spacing();
    let mut grad = tsph::boxed_zeroed::<GradientOp<f64, 1, N, E>>();
    grad.build(&lat, Set::Virtual, Set::Real, h0, Gradient::Printed).unwrap();
    let f: Vec<f64> = (0..lat.len(Set::Virtual))
        .map(|j| linear(&lat.position(Set::Virtual, j)))
        .collect();
    for i in 0..10 {
        let g = grad.apply(i, 0.0, |j| f[j])[0];
        if i == 0 || i == 9 {
            assert!((g - 3.0).abs() > 1.0, "end particle {i}: {g}");
        } else {
            assert!((g - 3.0).abs() < 1e-12, "interior particle {i}: {g}");
        }
    }
}

/// docs/method.md, "Interpolation with a linear correction": Shepard (eq. 28 as printed) reproduces constants everywhere but weights
/// the virtual particle next to a bar end 1 : 1/2 (the end particle owns half a cell), so a linear
/// field is off there; in the interior it is exact.
#[test]
fn shepard_is_biased_next_to_the_end() {
    let lat = Lattice::<f64, 1>::new([10], [9.0]).unwrap();
    let h0 = 0.6;
    let mut op = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
    op.build(&lat, Set::Real, Set::Virtual, h0, Interpolation::Shepard).unwrap();
    let f = |j: usize| j as f64; // f(x) = x on the real particles at x = 0, 1, ..., 9
    let first = op.apply(0, f);
    assert!((first - 2.0 / 3.0).abs() < 1e-12, "{first}: weights 1/3, 2/3 give 2/3, exact 0.5");
    assert!((op.apply(4, f) - 4.5).abs() < 1e-12);
}

/// Overflowing a capacity is an error, not a truncation.
#[test]
fn capacity_overflow_is_an_error() {
    let lat = Lattice::<f64, 1>::new([50], [1.0]).unwrap();
    let mut small = tsph::boxed_zeroed::<InterpolationOp<f64, 16, 1024>>();
    let e = small.build(&lat, Set::Real, Set::Virtual, 0.6 / 49.0, Interpolation::Linear);
    assert!(matches!(e, Err(tsph::Error::Capacity { .. })), "{e:?}");
    let mut few = tsph::boxed_zeroed::<InterpolationOp<f64, 64, 20>>();
    let e = few.build(&lat, Set::Real, Set::Virtual, 0.6 / 49.0, Interpolation::Linear);
    assert!(matches!(e, Err(tsph::Error::Capacity { .. })), "{e:?}");
}

/// Row classes ([`tsph::rows`]) store each operator's rows once per class: every target's row,
/// rebuilt from its class and base, is the per-pair stencil's row to the bit (the same
/// neighbours in the same order, the same weights and own weight). Expected values: the per-pair
/// stencil built by `InterpolationOp`/`GradientOp` (an independent storage of the same weights).
/// On the larger lattices the classes are far fewer than the targets (translates share one).
#[test]
fn row_classes_reproduce_every_row_bit_for_bit() {
    use tsph::rows::{GradRows, InterpRows};
    fn check<const D: usize>(lat: &Lattice<f64, D>, compact: bool) {
        let h0 = 0.6 * lat.min_spacing();
        for (src, dst) in [(Set::Real, Set::Virtual), (Set::Virtual, Set::Real)] {
            let mut interp = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
            interp.build(lat, src, dst, h0, Interpolation::Linear).unwrap();
            let mut rows = tsph::boxed_zeroed::<InterpRows<f64, N, E>>();
            rows.build(lat, src, dst, h0, Interpolation::Linear).unwrap();
            let mut grad = tsph::boxed_zeroed::<GradientOp<f64, D, N, E>>();
            grad.build(lat, src, dst, h0, Gradient::Difference).unwrap();
            let mut grows = tsph::boxed_zeroed::<GradRows<f64, D, N, E>>();
            grows.build(lat, src, dst, h0, Gradient::Difference).unwrap();
            let n = lat.len(dst);
            assert_eq!((rows.targets(), grows.targets()), (n, n));
            assert_eq!((rows.pairs(), grows.pairs()), (interp.stencil.entries(), grad.stencil.entries()));
            for t in 0..n {
                let (ix, w) = interp.stencil.row(t);
                let got: Vec<(usize, u64)> = rows.row(t).pairs().map(|(j, x)| (j, x.to_bits())).collect();
                let want: Vec<(usize, u64)> = ix.iter().zip(w).map(|(&j, x)| (j as usize, x.to_bits())).collect();
                assert_eq!(got, want, "{src}->{dst} interpolation row {t}");
                let (ix, w) = grad.stencil.row(t);
                let r = grows.row(t);
                let got: Vec<(usize, Vec<u64>)> = r.pairs().map(|(j, g)| (j, g.iter().map(|x| x.to_bits()).collect())).collect();
                let want: Vec<(usize, Vec<u64>)> = ix.iter().zip(w).map(|(&j, g)| (j as usize, g.iter().map(|x| x.to_bits()).collect())).collect();
                assert_eq!(got, want, "{src}->{dst} gradient row {t}");
                let own: Vec<u64> = r.own.iter().map(|x| x.to_bits()).collect();
                let own_want: Vec<u64> = grad.own[t].iter().map(|x| x.to_bits()).collect();
                assert_eq!(own, own_want, "{src}->{dst} gradient own weight {t}");
                assert_eq!(rows.shifted(t), interp.shifted(t), "{src}->{dst} interpolation shift {t}");
                assert_eq!(grows.shifted(t), grad.shifted(t), "{src}->{dst} gradient shift {t}");
            }
            // A few classes per lattice line: far fewer than the targets on the larger lattices.
            if compact {
                assert!(rows.classes() * 4 < n && grows.classes() * 4 < n, "{src}->{dst}: {} and {} classes for {n} targets", rows.classes(), grows.classes());
            }
        }
    }
    check(&Lattice::<f64, 1>::new([100], [1.0]).unwrap(), true);
    check(&Lattice::<f64, 2>::new([21, 41], [0.5, 1.0]).unwrap(), true);
    check(&Lattice::<f64, 2>::new([13, 7], [1.2, 0.5]).unwrap(), false);
}
