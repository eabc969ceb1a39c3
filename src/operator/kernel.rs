//! Eq. 24: the cubic B-spline kernel of Monaghan and Lattanzio, with its gradient; and its
//! separable (tensor-product) form, [`KernelShape::Product`].

use crate::Real;

/// Support radius in units of the smoothing length: `W = 0` for `r >= KAPPA h` (eq. 24, `kappa = 2`).
pub const KAPPA: f64 = 2.0;

/// Normalisation factor `C` of eq. 24 for dimension `d`: `1/h`, `15/(7 pi h^2)`, `3/(2 pi h^3)`.
///
/// Returns 0 for unsupported dimensions (callers validate `d` in 1..=3 first).
pub fn factor<T: Real>(d: usize, h: T) -> T {
    let pi = T::of(core::f64::consts::PI);
    match d {
        1 => T::ONE / h,
        2 => T::of(15.0) / (T::of(7.0) * pi * h * h),
        3 => T::of(3.0) / (T::of(2.0) * pi * h * h * h),
        _ => T::ZERO,
    }
}

/// Eq. 24 without its factor: `w(xi)`, with `xi = r / h`.
#[inline]
pub fn shape<T: Real>(xi: T) -> T {
    let two = T::of(2.0);
    if xi < T::ONE {
        T::of(2.0 / 3.0) - xi * xi + T::of(0.5) * xi * xi * xi
    } else if xi < two {
        let q = two - xi;
        q * q * q / T::of(6.0)
    } else {
        T::ZERO
    }
}

/// `dw/dxi` of [`shape`].
#[inline]
pub fn shape_slope<T: Real>(xi: T) -> T {
    let two = T::of(2.0);
    if xi < T::ONE {
        -T::of(2.0) * xi + T::of(1.5) * xi * xi
    } else if xi < two {
        let q = two - xi;
        -T::of(0.5) * q * q
    } else {
        T::ZERO
    }
}

/// Kernel value `W(x_i - x_j, h)` for the separation `dx = x_i - x_j` in `D` dimensions.
pub fn value<T: Real, const D: usize>(dx: &[T; D], h: T) -> T {
    factor(D, h) * shape(norm(dx) / h)
}

/// Kernel gradient with respect to the first point, `grad_i W(x_i - x_j, h) = W'(r)/h * dx / r`
/// (the `grad W_IJ` after eq. 27), for `dx = x_i - x_j`. Zero at `r = 0`.
pub fn gradient<T: Real, const D: usize>(dx: &[T; D], h: T) -> [T; D] {
    let r = norm(dx);
    let mut g = [T::ZERO; D];
    if r > T::ZERO {
        let s = factor(D, h) * shape_slope(r / h) / (h * r);
        for (gk, &xk) in g.iter_mut().zip(dx.iter()) {
            *gk = s * xk;
        }
    }
    g
}

/// How the kernel is extended to several dimensions.
///
/// The paper's kernel (eq. 24) is radial: `W = C_D w(|x| / h)` with a ball as support. The
/// product form `W = prod_k w(|x_k| / h) / h` (the 1D kernel along each axis; support the box
/// `|x_k| < 2h`) is separable: where every neighbour's offset along an axis takes the same
/// values for every position along the other axes (a lattice that is uniform along that axis),
/// that axis contributes one common factor, which the corrections (eq. 28-30) divide out. A
/// field uniform along the axis then gets exactly the weights of the lower-dimensional lattice:
/// a 3D slab with symmetric faces computes the 2D problem to round-off, a 2D strip the 1D bar,
/// also where supports have grown one-sided (docs/method.md, "Kernel shape"). With the radial
/// kernel the offset along the uniform axis changes the relative weights of neighbours at
/// different distances (`w(sqrt(r^2 + z^2))` is not proportional to `w(r)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelShape {
    /// Eq. 24 as printed: radial, `C_D w(|x| / h)`. Default.
    #[default]
    Radial,
    /// Tensor product of the 1D kernel: `prod_k w(|x_k| / h) / h`.
    Product,
}

/// Kernel value of [`KernelShape`] `s` (see [`value`]).
#[inline]
pub fn value_of<T: Real, const D: usize>(s: KernelShape, dx: &[T; D], h: T) -> T {
    match s {
        KernelShape::Radial => value(dx, h),
        KernelShape::Product => {
            let mut w = T::ONE;
            for &x in dx {
                w *= shape(x.r_abs() / h) / h;
            }
            w
        }
    }
}

/// Kernel gradient of [`KernelShape`] `s` with respect to the first point (see [`gradient`]).
#[inline]
pub fn gradient_of<T: Real, const D: usize>(s: KernelShape, dx: &[T; D], h: T) -> [T; D] {
    match s {
        KernelShape::Radial => gradient(dx, h),
        KernelShape::Product => {
            let mut g = [T::ZERO; D];
            for (k, gk) in g.iter_mut().enumerate() {
                let mut p = T::ONE;
                for (a, &x) in dx.iter().enumerate() {
                    let xi = x.r_abs() / h;
                    if a == k {
                        // d/dx_k w(|x_k| / h) = w'(xi) sign(x_k) / h (zero at x_k = 0: w'(0) = 0).
                        let sign = if x < T::ZERO { -T::ONE } else { T::ONE };
                        p *= shape_slope(xi) * sign / (h * h);
                    } else {
                        p *= shape(xi) / h;
                    }
                }
                *gk = p;
            }
            g
        }
    }
}

/// True when the offset `dx` lies inside the support of shape `s` for the smoothing length `h`:
/// the ball `|dx| < 2h` (radial) or the box `|dx_k| < 2h` (product).
#[inline]
pub fn inside<T: Real, const D: usize>(s: KernelShape, dx: &[T; D], h: T) -> bool {
    let r = T::of(KAPPA) * h;
    match s {
        KernelShape::Radial => norm(dx) < r,
        KernelShape::Product => dx.iter().all(|x| x.r_abs() < r),
    }
}

/// Euclidean length.
#[inline]
pub fn norm<T: Real, const D: usize>(x: &[T; D]) -> T {
    let mut s = T::ZERO;
    for &xk in x {
        s += xk * xk;
    }
    s.r_sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected values: the kernel integrates to 1 in 1D, 2D and 3D (condition (ii) after eq. 23),
    /// integrated here with the midpoint rule in the radial variable.
    #[test]
    fn normalised_in_1d_2d_3d() {
        let h = 0.37_f64;
        let n = 200_000;
        let dr = KAPPA * h / n as f64;
        let (mut i1, mut i2, mut i3) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let r = (k as f64 + 0.5) * dr;
            let w = shape(r / h);
            i1 += 2.0 * w * dr * factor::<f64>(1, h);
            i2 += 2.0 * core::f64::consts::PI * r * w * dr * factor::<f64>(2, h);
            i3 += 4.0 * core::f64::consts::PI * r * r * w * dr * factor::<f64>(3, h);
        }
        assert!((i1 - 1.0).abs() < 1e-9, "{i1}");
        assert!((i2 - 1.0).abs() < 1e-9, "{i2}");
        assert!((i3 - 1.0).abs() < 1e-9, "{i3}");
    }

    /// Compact support (condition (iii)), positivity (i), continuity at xi = 1 and evenness.
    #[test]
    fn support_positivity_continuity_symmetry() {
        let h = 0.5_f64;
        assert_eq!(value(&[2.0 * h], h), 0.0);
        assert_eq!(value(&[3.0 * h, 0.0], h), 0.0);
        for k in 0..400 {
            let x = -2.0 * h + k as f64 * 0.01 * h;
            assert!(value(&[x], h) >= 0.0);
            assert_eq!(value(&[x], h), value(&[-x], h));
            let g = gradient(&[x], h)[0];
            assert_eq!(g, -gradient(&[-x], h)[0]);
        }
        let eps = 1e-12_f64;
        assert!((shape::<f64>(1.0 - eps) - shape(1.0 + eps)).abs() < 1e-11);
        assert!((shape_slope::<f64>(1.0 - eps) - shape_slope(1.0 + eps)).abs() < 1e-11);
        assert!(shape_slope(2.0 - 1e-9) > -1e-15);
    }

    /// The product kernel: it integrates to 1 (the 1D kernel does, and the integral of a product
    /// over a box is the product of the integrals), it is the 1D kernel in 1D, separable (the
    /// property docs/method.md "Kernel shape" rests on), and its gradient is its derivative.
    #[test]
    fn product_kernel() {
        let h = 0.37_f64;
        let n = 4000;
        let d = KAPPA * h / n as f64;
        let mut i1 = 0.0;
        for k in 0..n {
            i1 += 2.0 * value_of(KernelShape::Product, &[(k as f64 + 0.5) * d], h) * d;
        }
        assert!((i1 - 1.0).abs() < 1e-6, "{i1}");
        for x in [-0.7, -0.2, 0.0, 0.31, 0.6, 0.9] {
            let (p, r) = (value_of(KernelShape::Product, &[x], h), value(&[x], h));
            assert!((p - r).abs() <= 1e-15 * r, "1D at {x}: {p} {r}");
            let (a, b) = (value_of(KernelShape::Product, &[x, 0.1, -0.2], h), value_of(KernelShape::Product, &[x, 0.3], h));
            let (fa, fb) = (value_of(KernelShape::Product, &[0.1, -0.2], h), value_of(KernelShape::Product, &[0.3], h));
            assert!((a / fa - b / fb).abs() <= 1e-12 * (a / fa).abs().max(1e-300), "separable at {x}");
        }
        let p = [0.3, -0.5, 0.11];
        let g = gradient_of(KernelShape::Product, &p, h);
        let e = 1e-7;
        for k in 0..3 {
            let (mut a, mut b) = (p, p);
            a[k] += e;
            b[k] -= e;
            let fd = (value_of(KernelShape::Product, &a, h) - value_of(KernelShape::Product, &b, h)) / (2.0 * e);
            assert!((fd - g[k]).abs() < 1e-6 * g[k].abs().max(1.0), "{k}: {fd} {}", g[k]);
        }
        assert!(inside(KernelShape::Product, &[0.7, 0.7], h) && !inside(KernelShape::Radial, &[0.7, 0.7], h));
        assert!(!inside(KernelShape::Product, &[0.74, 0.0], h));
    }

    /// The gradient is the derivative of the value (central differences).
    #[test]
    fn gradient_is_derivative() {
        let h = 0.8_f64;
        let p = [0.3, -0.7];
        let g = gradient(&p, h);
        let e = 1e-6;
        for k in 0..2 {
            let mut a = p;
            let mut b = p;
            a[k] += e;
            b[k] -= e;
            let fd = (value(&a, h) - value(&b, h)) / (2.0 * e);
            assert!((fd - g[k]).abs() < 1e-7 * g[k].abs().max(1.0), "{fd} {}", g[k]);
        }
    }
}
