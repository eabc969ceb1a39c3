//! The core's error type: every fallible call returns `Result<_, Error>`.

use core::fmt;

/// Which of the two particle sets of the paper (section 3.2.2) a particle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Set {
    /// "Real" particles: carry the solution at `t^n`.
    Real,
    /// "Virtual" particles (cell centroids): carry the solution at `t^{n+1/2}`.
    Virtual,
}

impl fmt::Display for Set {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Set::Real => "real",
            Set::Virtual => "virtual",
        })
    }
}

/// A field of the state vector, named for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Stress component (index in [`crate::Fields::s`] order: xx, yy, zz, xy, yz, zx).
    Stress(u8),
    /// Velocity component (x, y, z).
    Velocity(u8),
    /// Equivalent viscoplastic strain.
    Evp,
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const S: [&str; 6] = ["sxx", "syy", "szz", "sxy", "syz", "szx"];
        const V: [&str; 3] = ["vx", "vy", "vz"];
        match *self {
            Field::Stress(k) => f.write_str(S.get(k as usize).copied().unwrap_or("s?")),
            Field::Velocity(k) => f.write_str(V.get(k as usize).copied().unwrap_or("v?")),
            Field::Evp => f.write_str("evp"),
        }
    }
}

/// Everything that can go wrong in the core. `Copy`, no allocation; each variant names what was bad.
///
/// # Examples
///
/// ```
/// use tsph::{Error, Lattice};
///
/// let e = Lattice::<f64, 1>::new([1], [1.0]).unwrap_err();
/// assert_eq!(e, Error::OutOfRange { name: "particles", requirement: "at least 2 along every axis" });
/// assert_eq!(e.to_string(), "parameter `particles` must be at least 2 along every axis");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Error {
    /// A parameter is outside its valid range: "parameter `name` must be `requirement`".
    OutOfRange {
        /// Parameter name, as in the case file where there is one (`young`, `dt`, ...).
        name: &'static str,
        /// What would be valid, e.g. "positive".
        requirement: &'static str,
    },
    /// A parameter is NaN or infinite.
    NonFinite {
        /// Parameter name.
        name: &'static str,
    },
    /// A fixed capacity (a const generic) is too small for the requested problem.
    Capacity {
        /// What overflowed ("real particles", "neighbour entries", ...).
        what: &'static str,
        /// How many were needed (at least).
        needed: usize,
        /// The compiled-in capacity.
        capacity: usize,
    },
    /// The correction matrix of eq. 30 (or the moment matrix of the linear interpolation) stays
    /// singular at this particle even with the largest allowed support.
    IllConditioned {
        /// The particle set of the target particle.
        set: Set,
        /// Index of the target particle in its set.
        particle: usize,
    },
    /// A non-finite value appeared during a step; the state before that step is the last good one.
    NonFiniteState {
        /// Step number (1-based: the step that failed).
        step: u64,
        /// Particle set.
        set: Set,
        /// Particle index in its set.
        particle: usize,
        /// Field that went non-finite.
        field: Field,
    },
    /// Softening drove the yield stress to zero at this particle and the material has no residual
    /// strength (`residual_yield = 0`): Perzyna's `phi = ((F-F0)/F0)^N` is undefined there.
    YieldExhausted {
        /// Step number (1-based: the step that failed).
        step: u64,
        /// Particle set.
        set: Set,
        /// Particle index in its set.
        particle: usize,
    },
    /// The Jacobi iterations of the consistent-mass solve did not reach the tolerance.
    NotConverged {
        /// Step number (1-based: the step that failed).
        step: u64,
        /// Iterations done.
        iterations: u32,
    },
    /// A request that does not fit the problem (an index outside the lattice, a probe outside the
    /// body, a component the dimension does not have).
    Invalid {
        /// What was asked.
        what: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::OutOfRange { name, requirement } => {
                write!(f, "parameter `{name}` must be {requirement}")
            }
            Error::NonFinite { name } => write!(f, "parameter `{name}` must be finite"),
            Error::Capacity {
                what,
                needed,
                capacity,
            } => write!(
                f,
                "capacity exceeded: {needed} {what} needed, at most {capacity} compiled in"
            ),
            Error::IllConditioned { set, particle } => write!(
                f,
                "corrected-kernel matrix singular at {set} particle {particle}, even with the largest support"
            ),
            Error::NonFiniteState {
                step,
                set,
                particle,
                field,
            } => write!(
                f,
                "non-finite {field} at {set} particle {particle} in step {step}"
            ),
            Error::YieldExhausted {
                step,
                set,
                particle,
            } => write!(
                f,
                "yield stress softened to zero at {set} particle {particle} in step {step} \
                 (set a residual yield stress to continue)"
            ),
            Error::NotConverged { step, iterations } => write!(
                f,
                "consistent-mass Jacobi iterations did not converge in {iterations} iterations in step {step}"
            ),
            Error::Invalid { what } => write!(f, "invalid request: {what}"),
        }
    }
}

impl core::error::Error for Error {}

/// Shorthand for the core's results.
pub type Result<T> = core::result::Result<T, Error>;

/// `Ok(x)` if `x` is finite and positive, else the matching error.
pub(crate) fn positive<T: crate::Real>(name: &'static str, x: T) -> Result<T> {
    finite(name, x)?;
    if x > T::ZERO {
        Ok(x)
    } else {
        Err(Error::OutOfRange {
            name,
            requirement: "positive",
        })
    }
}

/// `Ok(x)` if `x` is finite and `>= 0`, else the matching error.
pub(crate) fn non_negative<T: crate::Real>(name: &'static str, x: T) -> Result<T> {
    finite(name, x)?;
    if x >= T::ZERO {
        Ok(x)
    } else {
        Err(Error::OutOfRange {
            name,
            requirement: "zero or positive",
        })
    }
}

/// `Ok(x)` if `x` is finite.
pub(crate) fn finite<T: crate::Real>(name: &'static str, x: T) -> Result<T> {
    if x.r_finite() {
        Ok(x)
    } else {
        Err(Error::NonFinite { name })
    }
}
