//! Elasticity and Perzyna viscoplasticity (eq. 2-7), with von Mises `F` and linear
//! hardening/softening of the yield stress.
//!
//! **Sign convention:** stress is Cauchy stress, tension positive (a compressive wave has
//! `sigma < 0`). Velocities are along the coordinate axes.
//!
//! **Stress layout** (`[T; 6]`): `xx, yy, zz, xy, yz, zx`. In 1D only `xx` is used (a bar in
//! uniaxial stress: `d sigma/dt = E dv/dx`, eq. after 15). In 2D (plane strain) `xx, yy, zz, xy`:
//! `sigma_zz` is tracked, a departure from the paper's three-component vector (eq. 9), so that the
//! von Mises invariant of eq. 5 sees the out-of-plane deviator and the viscoplastic flow keeps
//! `eps_zz = 0` in total.
//!
//! **Perzyna** (eq. 3-7): `d eps_vp/dt = gamma <phi(F)> m`, `phi = ((F - F0)/F0)^N`, `m = dF/dsigma`.
//! For von Mises `F = sqrt(3/2 s:s)` and `m = 3/2 s/F`, so the stress source of eq. 12 is
//! `-D^e d eps_vp/dt = -3 G gamma phi s / F` (deviatoric flow) and the equivalent viscoplastic
//! strain grows at `d evp/dt = gamma phi`. In 1D `F = |sigma|`, `m = sign(sigma)` and the source is
//! `-E gamma phi sign(sigma)`. `F0 = sigma0 + H evp` (eq. 6).
//!
//! **Softening to zero** (docs/method.md, "Viscoplasticity"): `F0` never drops below `residual_yield`. If that
//! is zero and `F0` reaches zero, `phi` is undefined and the update returns an error naming the
//! particle: never a NaN.

mod elastic;
mod perzyna;
mod table;

pub use crate::state::Source;
pub(crate) use elastic::{elastic_rate, Elastic};
pub use perzyna::Perzyna;
pub use table::{Materials, MAX_MATERIALS};
pub(crate) use table::{MaterialOf, PerParticle, Props, REAL_MATERIAL_BIT, SHIFT_BITS, VIRT_MATERIAL_BIT};

use crate::error::{finite, positive, Error, Result};
use crate::num::arith::Arith;
use crate::num::lanes::Lane;
use crate::state::Fields;
use crate::Real;

/// Constitutive model.
///
/// # Adding a model
///
/// A model is a type of its own in a file of its own under `src/material/` (as
/// [`Perzyna`] in `perzyna.rs`, the elastic model in `elastic.rs`) that implements the crate's trait `Flow`: its
/// parameter checks, its yield stress, its source (eq. 12) and the lane groups' shortcut that
/// says its source is surely zero. `Flow` has no default methods, and `Model` dispatches to its
/// variants by exhaustive `match`es (no `_` arm, no fallback): add the variant here, and the crate
/// compiles again only once the new type implements every method and each dispatch names it.
/// Then add it to the case files (`host/src/setup.rs`) and test it against an exact answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model<T> {
    /// Linear elasticity: no source term.
    Elastic,
    /// Perzyna elasto-viscoplasticity with von Mises yield surface.
    Perzyna(Perzyna<T>),
}

/// What the step needs of a constitutive model (see [`Model`], "Adding a model"). Every method
/// is required.
pub(crate) trait Flow<T: Real> {
    /// Checks the model's parameters; the error names the first bad one.
    fn validate(&self) -> Result<()>;
    /// Current yield stress `F0` at equivalent viscoplastic strain `evp` (eq. 6); `None` for a
    /// model that never yields.
    fn yield_stress(&self, evp: T) -> Option<T>;
    /// The viscoplastic source (eq. 12) at a particle with stress `s` and equivalent viscoplastic
    /// strain `evp` in dimension `d`, with the material's Young's modulus and moduli; `horizon`
    /// as in [`Material::source`].
    fn source(&self, young: T, m: &Moduli<T>, d: usize, s: &[T; 6], evp: T, horizon: Option<T>) -> core::result::Result<Source<T>, Exhausted>;
    /// True when, for every lane of `u`, [`Flow::source`] in dimension `D` surely returns the
    /// zero source without an error (false says nothing): the lane groups' shortcut, which must
    /// decide exactly as the scalar path.
    fn surely_elastic<const D: usize>(&self, u: &Fields<Lane<T>>) -> bool;
}

/// The dispatch on the model: one exhaustive `match` per method.
impl<T: Real> Flow<T> for Model<T> {
    #[inline]
    fn validate(&self) -> Result<()> {
        match self {
            Model::Elastic => Flow::<T>::validate(&Elastic),
            Model::Perzyna(p) => p.validate(),
        }
    }

    #[inline]
    fn yield_stress(&self, evp: T) -> Option<T> {
        match self {
            Model::Elastic => Flow::<T>::yield_stress(&Elastic, evp),
            Model::Perzyna(p) => p.yield_stress(evp),
        }
    }

    #[inline(always)]
    fn source(&self, young: T, m: &Moduli<T>, d: usize, s: &[T; 6], evp: T, horizon: Option<T>) -> core::result::Result<Source<T>, Exhausted> {
        match self {
            Model::Elastic => Flow::<T>::source(&Elastic, young, m, d, s, evp, horizon),
            Model::Perzyna(p) => p.source(young, m, d, s, evp, horizon),
        }
    }

    #[inline(always)]
    fn surely_elastic<const D: usize>(&self, u: &Fields<Lane<T>>) -> bool {
        match self {
            Model::Elastic => Flow::<T>::surely_elastic::<D>(&Elastic, u),
            Model::Perzyna(p) => p.surely_elastic::<D>(u),
        }
    }
}

/// Material: density, elastic constants and the constitutive model.
///
/// # Examples
///
/// The paper's viscoplastic bar material (section 4.1.2):
///
/// ```
/// use tsph::{Material, Model, Perzyna};
///
/// let m = Material {
///     density: 2000.0,
///     young: 8e7,
///     poisson: 0.0,
///     model: Model::Perzyna(Perzyna {
///         yield_stress: 4e5,
///         hardening: -8e6, // H = -E/10: softening
///         fluidity: 1.0,
///         exponent: 0.0,
///         residual_yield: 0.0,
///     }),
/// };
/// m.validate()?;
/// assert_eq!(m.wave_speed(1), 200.0); // sqrt(E / rho) in a bar
/// # Ok::<(), tsph::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material<T> {
    /// Density `rho` \[kg/m^3\].
    pub density: T,
    /// Young's modulus `E` \[Pa\].
    pub young: T,
    /// Poisson's ratio `nu` \[-\] (not used in 1D).
    pub poisson: T,
    /// Constitutive model.
    pub model: Model<T>,
}

/// Elastic constants derived from a [`Material`], computed once per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moduli<T> {
    /// Shear modulus `G` \[Pa\].
    pub g: T,
    /// Lame's `lambda` \[Pa\].
    pub lam: T,
}

/// Reason a source could not be evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Exhausted;

impl<T: Real> Material<T> {
    /// Checks every parameter; the error names the first bad one.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the first bad parameter: `density`,
    /// `young` (positive), `poisson` (in (-1, 0.5)), and for Perzyna `yield_stress` (positive),
    /// `hardening` (finite), `fluidity`, `exponent`, `residual_yield` (zero or positive,
    /// `residual_yield` below `yield_stress`).
    pub fn validate(&self) -> Result<()> {
        positive("density", self.density)?;
        positive("young", self.young)?;
        finite("poisson", self.poisson)?;
        if !(self.poisson > T::of(-1.0) && self.poisson < T::of(0.5)) {
            return Err(Error::OutOfRange {
                name: "poisson",
                requirement: "in (-1, 0.5)",
            });
        }
        self.model.validate()?;
        Ok(())
    }

    /// Shear modulus `G = E / (2 (1 + nu))` \[Pa\].
    pub fn shear_modulus(&self) -> T {
        self.young / (T::of(2.0) * (T::ONE + self.poisson))
    }

    /// Lame's first parameter `lambda = E nu / ((1 + nu)(1 - 2 nu))` \[Pa\].
    pub fn lame(&self) -> T {
        self.young * self.poisson / ((T::ONE + self.poisson) * (T::ONE - T::of(2.0) * self.poisson))
    }

    /// Stiffness of the longitudinal wave in dimension `d`: `E` (1D bar, uniaxial stress), else
    /// `lambda + 2 G` (plane strain / 3D).
    pub fn p_modulus(&self, d: usize) -> T {
        if d == 1 {
            self.young
        } else {
            self.lame() + T::of(2.0) * self.shear_modulus()
        }
    }

    /// Fastest wave speed [m/s]: `sqrt(p_modulus / rho)` (the eigenvalues of eq. 15).
    pub fn wave_speed(&self, d: usize) -> T {
        (self.p_modulus(d) / self.density).r_sqrt()
    }

    /// The derived constants a step needs, computed once: `G`, `lambda`.
    pub fn moduli(&self) -> Moduli<T> {
        Moduli {
            g: self.shear_modulus(),
            lam: self.lame(),
        }
    }

    /// Elastic stress rate `D^e : sym(grad v)` for the velocity gradient `l[a][b] = dv_a/dx_b`.
    #[inline]
    pub fn elastic_rate<const D: usize>(&self, l: &[[T; D]; D]) -> [T; 6] {
        self.elastic_rate_with(&self.moduli(), l)
    }

    /// [`Material::elastic_rate`] with the moduli precomputed.
    #[inline]
    pub fn elastic_rate_with<const D: usize>(&self, m: &Moduli<T>, l: &[[T; D]; D]) -> [T; 6] {
        elastic::elastic_rate::<T, T, D>(self.young, m, l)
    }

    /// Current yield stress `F0 = max(sigma0 + H evp, residual)` (eq. 6).
    pub fn yield_stress(&self, evp: T) -> Option<T> {
        self.model.yield_stress(evp)
    }

    /// Von Mises effective stress (eq. 5) of a stress in dimension `d` (`|sigma|` in 1D).
    pub fn effective_stress(d: usize, s: &[T; 6]) -> T {
        if d == 1 {
            return s[0].r_abs();
        }
        Self::von_mises_square(s).r_sqrt()
    }

    /// `F^2 = 3 J2` of the stress `s` (3D layout), the square of [`Material::effective_stress`].
    #[inline]
    fn von_mises_square(s: &[T; 6]) -> T {
        von_mises_square_of::<T, T>(s)
    }

    /// Perzyna source (eq. 3-7) at a particle with stress `s` and equivalent viscoplastic strain
    /// `evp`, in dimension `d`.
    ///
    /// With `horizon = Some(dt)` the rate is limited so that, applied over `dt`, it does not
    /// carry the stress past the yield surface: the elastic stiffness times the viscoplastic strain
    /// increment, `E gamma phi dt` (1D) or `3 G gamma phi dt` (von Mises), which is the drop of `F`
    /// it causes, is at most `F - F0`. Below that bound (every shipped case, nearly everywhere)
    /// the source is Perzyna's; above it the explicit update of a stiff source would overshoot the
    /// surface and, for `N > 1` with strong softening, blow up; the limit is the return onto the
    /// yield surface, the rate-independent limit of Perzyna's law.
    pub(crate) fn source(
        &self,
        d: usize,
        s: &[T; 6],
        evp: T,
        horizon: Option<T>,
    ) -> core::result::Result<Source<T>, Exhausted> {
        self.source_with(&self.moduli(), d, s, evp, horizon)
    }

    /// [`Material::source`] with the moduli precomputed.
    #[inline]
    pub(crate) fn source_with(
        &self,
        m: &Moduli<T>,
        d: usize,
        s: &[T; 6],
        evp: T,
        horizon: Option<T>,
    ) -> core::result::Result<Source<T>, Exhausted> {
        // The exhaustive dispatch of `Flow::source` for `Model`, each arm calling its model.
        match &self.model {
            Model::Elastic => Flow::<T>::source(&Elastic, self.young, m, d, s, evp, horizon),
            Model::Perzyna(p) => {
                // By a copy of the stress: where the model's source is not inlined (the step's
                // lane loops), only the copy's address escapes, not the caller's unknowns, which
                // then stay in registers (without it, 1.4 % more instructions on the quick specimen).
                let s = *s;
                p.source(self.young, m, d, &s, evp, horizon)
            }
        }
    }
}

/// [`Material::effective_stress`]'s square `3 J2` on any [`Arith`] (one value per lane for the
/// lane groups): the same operations in the same order.
#[inline(always)]
pub(crate) fn von_mises_square_of<T: Real, V: Arith<T>>(s: &[V; 6]) -> V {
    let (dev, _) = deviator_of::<T, V>(s);
    let j = dev[0] * dev[0]
        + dev[1] * dev[1]
        + dev[2] * dev[2]
        + V::splat(T::of(2.0)) * (dev[3] * dev[3] + dev[4] * dev[4] + dev[5] * dev[5]);
    V::splat(T::of(1.5)) * j
}

/// Deviator `s - p I` (layout xx, yy, zz, xy, yz, zx) and mean stress `p`.
pub fn deviator<T: Real>(s: &[T; 6]) -> ([T; 6], T) {
    deviator_of::<T, T>(s)
}

/// [`deviator`] on any [`Arith`].
#[inline(always)]
fn deviator_of<T: Real, V: Arith<T>>(s: &[V; 6]) -> ([V; 6], V) {
    let p = (s[0] + s[1] + s[2]) / V::splat(T::of(3.0));
    let mut d = *s;
    d[0] = d[0] - p;
    d[1] = d[1] - p;
    d[2] = d[2] - p;
    (d, p)
}

/// True when, for every lane of `u`, [`Material::source_with`] in dimension `D` returns the zero
/// source by its first tests, without an error: the elastic model; or `F0 > 0` and, in 1D,
/// `!(|sigma| > F0)`, in 2D and 3D `3 J2 <= F0^2 (1 - 4 eps)` with `F0^2` normal and finite. The
/// same operations as there, one lane per particle, so "true" is exactly what the scalar path
/// decides; "false" says nothing (each lane's source is then evaluated as before).
#[inline(always)]
pub(crate) fn surely_elastic<T: Real, const D: usize>(mat: &Material<T>, u: &Fields<Lane<T>>) -> bool {
    mat.model.surely_elastic::<D>(u)
}

#[cfg(test)]
mod tests {

    /// A toy model, the fixture of "Adding a model" (see [`Model`]): a constant viscoplastic
    /// strain rate above a fixed yield stress. It is a model once it implements every method of
    /// [`Flow`] (none has a default): leaving one out does not compile.
    struct Toy {
        yield_stress: f64,
        rate: f64,
    }

    impl Flow<f64> for Toy {
        fn validate(&self) -> Result<()> {
            positive("yield_stress", self.yield_stress).map(|_| ())
        }
        fn yield_stress(&self, _evp: f64) -> Option<f64> {
            Some(self.yield_stress)
        }
        fn source(&self, young: f64, _: &Moduli<f64>, _: usize, s: &[f64; 6], _: f64, _: Option<f64>) -> core::result::Result<Source<f64>, Exhausted> {
            let mut out = Source::default();
            if s[0].abs() > self.yield_stress {
                out.evp = self.rate;
                out.stress[0] = -young * self.rate * s[0].signum();
            }
            Ok(out)
        }
        fn surely_elastic<const D: usize>(&self, u: &Fields<Lane<f64>>) -> bool {
            u.s[0].0.iter().all(|x| x.abs() <= self.yield_stress)
        }
    }

    #[test]
    fn a_toy_model_provides_what_the_dispatch_needs() {
        // Expected values: the toy's own definition (rate 2/s above 1 Pa, E = 10 Pa).
        fn run<F: Flow<f64>>(f: &F, s0: f64) -> (bool, Source<f64>) {
            let m = Moduli { g: 0.0, lam: 0.0 };
            let mut u = crate::state::zero::<f64, Lane<f64>>();
            u.s[0] = Lane::splat(s0);
            (f.surely_elastic::<1>(&u), f.source(10.0, &m, 1, &[s0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, None).unwrap())
        }
        let toy = Toy { yield_stress: 1.0, rate: 2.0 };
        assert_eq!(toy.validate(), Ok(()));
        assert!(Toy { yield_stress: 0.0, rate: 2.0 }.validate().is_err());
        assert_eq!(toy.yield_stress(0.5), Some(1.0));
        let (quiet, src) = run(&toy, 0.5);
        assert!(quiet && src == Source::default());
        let (quiet, src) = run(&toy, -3.0);
        assert!(!quiet);
        assert_eq!((src.evp, src.stress[0]), (2.0, 20.0));
        // The shipped models through the same trait, by the exhaustive dispatch of `Model`.
        assert_eq!(run(&Model::<f64>::Elastic, -3.0), (true, Source::default()));
        let p = Model::Perzyna(Perzyna { yield_stress: 1.0, hardening: 0.0, fluidity: 2.0, exponent: 0.0, residual_yield: 0.0 });
        assert_eq!(p.yield_stress(0.0), Some(1.0));
        assert!(!run(&p, -3.0).0 && run(&p, -3.0).1.evp == 2.0);
    }
    use super::*;

    fn perzyna(n: f64) -> Material<f64> {
        Material {
            density: 2000.0,
            young: 8e7,
            poisson: 0.3,
            model: Model::Perzyna(Perzyna {
                yield_stress: 4e5,
                hardening: -8e6,
                fluidity: 2.0,
                exponent: n,
                residual_yield: 0.0,
            }),
        }
    }

    /// Hand-computed: 1D, sigma = -6e5 (compression), evp = 0.01 so F0 = 4e5 - 8e6*0.01 = 3.2e5;
    /// x = (6e5 - 3.2e5)/3.2e5 = 0.875; N = 2: phi = 0.765625; rate = 2 * phi = 1.53125 1/s;
    /// source = -E * rate * sign = +1.225e8 Pa/s (relaxes the compression).
    #[test]
    fn perzyna_1d_by_hand() {
        let m = perzyna(2.0);
        let mut s = [0.0; 6];
        s[0] = -6e5;
        let src = m.source(1, &s, 0.01, None).unwrap();
        assert!((src.evp - 1.53125).abs() < 1e-12);
        assert!((src.stress[0] - 1.225e8).abs() < 1e-4);
        // Below the yield surface: nothing.
        s[0] = -3.0e5;
        assert_eq!(m.source(1, &s, 0.01, None).unwrap(), Source::default());
        // N = 0: phi = 1 above the surface, 0 at or below it (Macaulay brackets).
        let m0 = perzyna(0.0);
        s[0] = 4.0e5 + 1.0;
        assert_eq!(m0.source(1, &s, 0.0, None).unwrap().evp, 2.0);
        s[0] = 4.0e5;
        assert_eq!(m0.source(1, &s, 0.0, None).unwrap().evp, 0.0);
    }

    /// Hand-computed 2D case: pure shear sxy = 3e5 (others 0): s:s = 2*9e10, F = sqrt(3)*3e5 =
    /// 519615.24; F0 = 4e5; N = 1: phi = 0.2990381; rate = 0.5980762; G = 8e7/2.6;
    /// source_xy = -3 G rate sxy / F = -3 * 3.0769231e7 * 0.5980762 * 3e5 / 519615.24.
    #[test]
    fn perzyna_2d_by_hand() {
        let m = perzyna(1.0);
        let mut s = [0.0; 6];
        s[3] = 3e5;
        let f = Material::effective_stress(2, &s);
        assert!((f - 3f64.sqrt() * 3e5).abs() < 1e-6);
        let src = m.source(2, &s, 0.0, None).unwrap();
        let phi = (3f64.sqrt() * 3e5 - 4e5) / 4e5;
        assert!((src.evp - 2.0 * phi).abs() < 1e-12);
        let g = 8e7 / 2.6;
        let expect = -3.0 * g * 2.0 * phi * 3e5 / (3f64.sqrt() * 3e5);
        assert!((src.stress[3] - expect).abs() < 1e-6 * expect.abs());
        assert_eq!(src.stress[0], 0.0);
        // A hydrostatic stress never yields (von Mises is pressure-insensitive).
        let hyd = [-1e7, -1e7, -1e7, 0.0, 0.0, 0.0];
        assert_eq!(m.source(2, &hyd, 0.0, None).unwrap().evp, 0.0);
    }

    /// The flow is deviatoric: the trace of the stress source is zero, and the equivalent rate of
    /// the tensor (sqrt(2/3 e:e)) equals gamma phi.
    #[test]
    fn flow_is_deviatoric_and_consistent() {
        let m = perzyna(1.0);
        let s = [-9e5, -2e5, -3e5, 1.5e5, 0.0, 0.0];
        let src = m.source(2, &s, 0.0, None).unwrap();
        let tr = src.stress[0] + src.stress[1] + src.stress[2];
        assert!(tr.abs() < 1e-6 * src.stress[0].abs());
        let g = m.shear_modulus();
        let e: [f64; 6] = core::array::from_fn(|c| -src.stress[c] / (2.0 * g));
        let ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + 2.0 * e[3] * e[3];
        assert!(((2.0 / 3.0 * ee).sqrt() - src.evp).abs() < 1e-12 * src.evp);
    }

    /// The rate limit: with a horizon, the drop of F over it is at most F - F0. Hand-computed:
    /// 1D, sigma = -6e5, F0 = 4e5 (evp = 0), N = 2: phi = 0.25, rate = 0.5 1/s; over dt = 1 ms
    /// the drop E rate dt = 8e7 * 0.5 * 1e-3 = 4e4 < 2e5: no limit. Over dt = 10 ms it would be
    /// 4e5 > 2e5: the rate is limited to 2e5 / (8e7 * 1e-2) = 0.25 1/s.
    #[test]
    fn rate_limit_returns_onto_the_surface() {
        let m = perzyna(2.0);
        let mut s = [0.0; 6];
        s[0] = -6e5;
        let free = m.source(1, &s, 0.0, Some(1e-3)).unwrap();
        assert!((free.evp - 0.5).abs() < 1e-12);
        let lim = m.source(1, &s, 0.0, Some(1e-2)).unwrap();
        assert!((lim.evp - 0.25).abs() < 1e-12);
        assert!((lim.stress[0] - 8e7 * 0.25).abs() < 1e-6);
    }

    /// Softening to zero: with no residual strength it is an error, with one it is clamped.
    #[test]
    fn softening_to_zero() {
        let m = perzyna(1.0);
        let s = [-1e5, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(m.source(1, &s, 0.03, None), Ok(Source { stress: [0.0; 6], evp: 0.0 }));
        assert_eq!(m.source(1, &s, 0.05 + 1.0, None), Err(Exhausted));
        let mut r = m;
        if let Model::Perzyna(p) = &mut r.model {
            p.residual_yield = 8e4;
        }
        let src = r.source(1, &s, 1.0, None).unwrap();
        assert!((src.evp - 2.0 * 0.25).abs() < 1e-12);
        assert_eq!(r.yield_stress(1.0), Some(8e4));
    }

    #[test]
    fn validation_names_the_parameter() {
        let mut m = perzyna(1.0);
        m.young = -1.0;
        assert_eq!(
            m.validate(),
            Err(Error::OutOfRange { name: "young", requirement: "positive" })
        );
        let mut m = perzyna(1.0);
        m.poisson = 0.5;
        assert!(matches!(m.validate(), Err(Error::OutOfRange { name: "poisson", .. })));
        let mut m = perzyna(-1.0);
        m.density = 1.0;
        assert!(matches!(m.validate(), Err(Error::OutOfRange { name: "exponent", .. })));
    }

    /// Plane-strain elastic rate for uniaxial strain rate: sxx' = (lambda + 2G) e, syy' = szz' =
    /// lambda e (textbook isotropic elasticity).
    #[test]
    fn elastic_rate_plane_strain() {
        let m = perzyna(1.0);
        let r = m.elastic_rate(&[[1e-3, 0.0], [0.0, 0.0]]);
        let (lam, g) = (m.lame(), m.shear_modulus());
        assert!((r[0] - (lam + 2.0 * g) * 1e-3).abs() < 1e-6);
        assert!((r[1] - lam * 1e-3).abs() < 1e-6);
        assert!((r[2] - lam * 1e-3).abs() < 1e-6);
        let s = m.elastic_rate(&[[0.0, 2e-3], [0.0, 0.0]]);
        assert!((s[3] - g * 2e-3).abs() < 1e-6);
        let u = m.elastic_rate(&[[5e-3]]);
        assert_eq!(u[0], 8e7 * 5e-3);
    }

    /// The square-root-free elastic test decides yield exactly as the definition `F > F0` with
    /// `F = sqrt(3 J2)` does, on stress states placed within a few ulp of the yield surface (where
    /// a sloppy shortcut would differ), for yield stresses over 40 orders of magnitude.
    #[test]
    fn elastic_shortcut_is_exact_at_the_surface() {
        let (mut checked, mut yielded) = (0, 0);
        for (e, f0) in [1e-20, 3.7e-3, 1.0, 5e5, 4.1e5, 2.9e12, 7.3e19].iter().enumerate() {
            let m = Material {
                density: 2000.0,
                young: 8e7,
                poisson: 0.3,
                model: Model::Perzyna(Perzyna { yield_stress: *f0, hardening: 0.0, fluidity: 1.0, exponent: 1.0, residual_yield: 0.0 }),
            };
            let shape = [1.0, -0.3 + 0.1 * e as f64, 0.2, 0.45, 0.0, 0.0];
            let unit = Material::<f64>::effective_stress(2, &shape);
            for k in -40..=40 {
                let scale = f0 / unit * (1.0 + k as f64 * f64::EPSILON / 4.0);
                let st = shape.map(|x| x * scale);
                let yielding = Material::<f64>::effective_stress(2, &st) > *f0;
                let src = m.source(2, &st, 0.0, None).unwrap();
                assert_eq!(src.evp > 0.0, yielding, "f0 {f0}, k {k}");
                checked += 1;
                yielded += yielding as usize;
            }
        }
        assert_eq!(checked, 7 * 81);
        assert!(yielded > 100 && yielded < checked - 100, "{yielded} of {checked}: both sides tested");
    }
}
