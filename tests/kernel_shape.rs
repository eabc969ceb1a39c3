//! The separable kernel (`KernelShape::Product`) reduces a lattice that is uniform along an axis
//! to the lattice without that axis, exactly (docs/method.md, "Kernel shape"): for a field that
//! does not depend on z, the weights of a 3D slab of three z layers with symmetric z faces,
//! summed over each z column, are the 2D lattice's weights. The expected values are therefore
//! the 2D operators themselves, to round-off; the radial kernel (eq. 24) is the counter-check
//! (its weights differ where a support has grown one-sided), so the test can fail.

use std::collections::BTreeMap;
use tsph::lattice::Lattice;
use tsph::operator::{Gradient, GradientOp, Interpolation, InterpolationOp};
use tsph::{KernelShape, Set};

const N: usize = 4000;
const E: usize = 40 * N;

/// The 2D specimen's lattice (21 x 41 over 0.5 m x 1 m) and its slab (three z layers, dz = dx).
fn lattices() -> (Lattice<f64, 2>, Lattice<f64, 3>, f64) {
    let dx = 0.5 / 20.0;
    (Lattice::new([21, 41], [0.5, 1.0]).unwrap(), Lattice::new([21, 41, 3], [0.5, 1.0, 2.0 * dx]).unwrap(), dx)
}

/// Symmetry planes of a real target: x = 0 in both, and the two z faces of the slab.
fn mirror2(lat: &Lattice<f64, 2>, set: Set, i: usize) -> u8 {
    u8::from(set == Set::Real && lat.multi_index(set, i)[0] == 0)
}
fn mirror3(lat: &Lattice<f64, 3>, set: Set, i: usize) -> u8 {
    if set != Set::Real {
        return 0;
    }
    let m = lat.multi_index(set, i);
    u8::from(m[0] == 0) | if m[2] == 0 || m[2] == 2 { 4 } else { 0 }
}

/// Largest difference, over every slab target, between its z-summed in-plane weights (and own
/// weights) and the 2D target's, in units of the largest 2D weight.
fn worst(shape: KernelShape, h_over_dx: f64, src: Set, dst: Set) -> (f64, f64) {
    let (l2, l3, dx) = lattices();
    let h0 = h_over_dx * dx;
    let mut a = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
    let mut b = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
    a.build_mirrored(&l2, src, dst, h0, Interpolation::Linear, shape, |i| mirror2(&l2, dst, i)).unwrap();
    b.build_mirrored(&l3, src, dst, h0, Interpolation::Linear, shape, |i| mirror3(&l3, dst, i)).unwrap();
    let mut ga = tsph::boxed_zeroed::<GradientOp<f64, 2, N, E>>();
    let mut gb = tsph::boxed_zeroed::<GradientOp<f64, 3, N, E>>();
    ga.build_mirrored(&l2, src, dst, h0, Gradient::Difference, shape, |i| mirror2(&l2, dst, i)).unwrap();
    gb.build_mirrored(&l3, src, dst, h0, Gradient::Difference, shape, |i| mirror3(&l3, dst, i)).unwrap();
    let column = |j: u32| {
        let m = l3.multi_index(src, j as usize);
        l2.linear_index(src, &[m[0], m[1]]) as u32
    };
    let (mut di, mut dg) = (0.0_f64, 0.0_f64);
    for t in 0..l3.len(dst) {
        let m = l3.multi_index(dst, t);
        let t2 = l2.linear_index(dst, &[m[0], m[1]]);
        let mut sum: BTreeMap<u32, f64> = BTreeMap::new();
        let (ix, w) = b.stencil.row(t);
        for (&j, &wj) in ix.iter().zip(w) {
            *sum.entry(column(j)).or_default() += wj;
        }
        let (ix, w) = a.stencil.row(t2);
        for (&j, &wj) in ix.iter().zip(w) {
            *sum.entry(j).or_default() -= wj;
        }
        di = sum.values().fold(di, |d, x| d.max(x.abs()));
        let mut gsum: BTreeMap<u32, [f64; 2]> = BTreeMap::new();
        let (ix, w) = gb.stencil.row(t);
        for (&j, wj) in ix.iter().zip(w) {
            let e = gsum.entry(column(j)).or_default();
            e[0] += wj[0];
            e[1] += wj[1];
        }
        let (ix, w) = ga.stencil.row(t2);
        for (&j, wj) in ix.iter().zip(w) {
            let e = gsum.entry(j).or_default();
            e[0] -= wj[0];
            e[1] -= wj[1];
        }
        gsum.insert(u32::MAX, [gb.own[t][0] - ga.own[t2][0], gb.own[t][1] - ga.own[t2][1]]);
        dg = gsum.values().fold(dg, |d, x| d.max(x[0].abs()).max(x[1].abs()));
    }
    // Weights of an interpolation are O(1); of a gradient O(1/dx).
    (di, dg * dx)
}

/// From the virtual particles to the real ones (step 2): these supports grow one-sided on the
/// free (x+) and loaded (y+) faces and at their corners, in 2D and 3D alike.
#[test]
fn product_kernel_reduces_the_slab_to_2d() {
    for h in [0.5, 0.6, 0.7] {
        let (di, dg) = worst(KernelShape::Product, h, Set::Virtual, Set::Real);
        assert!(di < 1e-12 && dg < 1e-12, "product, h0 = {h} dx: {di:e} {dg:e}");
        let (di, dg) = worst(KernelShape::Radial, h, Set::Virtual, Set::Real);
        assert!(di > 1e-3 && dg > 1e-3, "radial, h0 = {h} dx: {di:e} {dg:e} (the grown supports should differ)");
    }
}

/// From the real particles to the virtual ones (step 1): a virtual particle's support is its
/// cell's corners, at `+-dz/2` but with unequal volumes next to the z faces, so the gradient's
/// weights differ from 2D while the gradient with the interpolated own value (what the step
/// computes) does not: the least-squares fit of a z-uniform field is the 2D fit. Checked on a
/// smooth nonlinear field, for both shapes.
#[test]
fn step_one_gradient_of_a_z_uniform_field_is_the_2d_one() {
    let (l2, l3, dx) = lattices();
    let field = |p: [f64; 2]| (3.0 * p[0]).sin() * (2.0 * p[1]).cos() + p[0] * p[0] * p[1];
    for shape in [KernelShape::Product, KernelShape::Radial] {
        let h0 = 0.6 * dx;
        let (src, dst) = (Set::Real, Set::Virtual);
        let mut ia = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
        let mut ib = tsph::boxed_zeroed::<InterpolationOp<f64, N, E>>();
        ia.build_mirrored(&l2, src, dst, h0, Interpolation::Linear, shape, |_| 0).unwrap();
        ib.build_mirrored(&l3, src, dst, h0, Interpolation::Linear, shape, |_| 0).unwrap();
        let mut ga = tsph::boxed_zeroed::<GradientOp<f64, 2, N, E>>();
        let mut gb = tsph::boxed_zeroed::<GradientOp<f64, 3, N, E>>();
        ga.build_mirrored(&l2, src, dst, h0, Gradient::Difference, shape, |_| 0).unwrap();
        gb.build_mirrored(&l3, src, dst, h0, Gradient::Difference, shape, |_| 0).unwrap();
        let f2 = |j: usize| field(l2.position(src, j));
        let f3 = |j: usize| {
            let p = l3.position(src, j);
            field([p[0], p[1]])
        };
        let mut worst = 0.0_f64;
        for t in 0..l3.len(dst) {
            let m = l3.multi_index(dst, t);
            let t2 = l2.linear_index(dst, &[m[0], m[1]]);
            let g3 = gb.apply(t, ib.apply(t, f3), f3);
            let g2 = ga.apply(t2, ia.apply(t2, f2), f2);
            worst = worst.max((g3[0] - g2[0]).abs()).max((g3[1] - g2[1]).abs()).max(g3[2].abs());
        }
        assert!(worst < 1e-11, "{shape:?}: {worst:e}");
    }
}
