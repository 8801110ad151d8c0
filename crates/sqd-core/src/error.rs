//! The error type of sqd-core: small, `Copy`, with structured fields that name
//! the offending parameter, so bindings can turn it into a precise message.

use core::fmt;
use core::ops::RangeInclusive;

/// Which ends of an allowed range `min … max` are allowed values
/// ([`Error::OutOfRange`]; printed as interval brackets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bounds {
    /// `[min, max]`: both bounds allowed.
    Closed,
    /// `(min, max)`: neither bound allowed (e.g. a strictly positive step).
    Open,
    /// `[min, max)`: `min` allowed, `max` not.
    ClosedOpen,
    /// `(min, max]`: `max` allowed, `min` not.
    OpenClosed,
}

/// Everything that can go wrong in sqd-core when it is given bad input.
///
/// "It ran and here is the status" (a solver that hit its iteration limit) is
/// not an error: such outcomes are reported as a status in the result.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A value that must be finite is NaN or infinite.
    NonFinite {
        /// Name of the parameter or array.
        name: &'static str,
        /// Index of the first bad element (0 for a scalar).
        index: usize,
    },
    /// A value lies outside its allowed range from `min` to `max` (bounds may
    /// be infinite; [`Bounds`] says which of them belong to the range).
    OutOfRange {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Lower bound of the allowed range.
        min: f64,
        /// Upper bound of the allowed range.
        max: f64,
        /// Which bounds are allowed values themselves (e.g. [`Bounds::Open`]
        /// for `dx > 0`, [`Bounds::ClosedOpen`] for `0 ≤ d < L/2`).
        bounds: Bounds,
    },
    /// A buffer or array has the wrong length.
    LengthMismatch {
        /// Name of the buffer or array.
        name: &'static str,
        /// Required length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A problem needs at least `min` nodes or samples but got `got`.
    TooFewNodes {
        /// Name of the array.
        name: &'static str,
        /// Minimum number of nodes.
        min: usize,
        /// Number given.
        got: usize,
    },
    /// The initial guess of an optimisation is infeasible or unstable: its eq 6
    /// rollout (without the `eps` floor) reaches a speed below `eps`, or a
    /// non-finite speed, at node `node`.
    InfeasibleStart {
        /// Name of the initial guess.
        name: &'static str,
        /// First node whose speed is infeasible.
        node: usize,
        /// The speed reached there (m/s).
        speed: f64,
        /// The lowest allowed speed (m/s).
        eps: f64,
    },
    /// A matrix that must be symmetric is not (asymmetry above its tolerance).
    NotSymmetric {
        /// Name of the matrix.
        name: &'static str,
    },
    /// A matrix that must be positive definite (`semidefinite = false`) or
    /// positive semidefinite (`semidefinite = true`) is not.
    NotPositiveDefinite {
        /// Name of the matrix.
        name: &'static str,
        /// `true` when only positive semidefiniteness was required.
        semidefinite: bool,
    },
    /// The discrete algebraic Riccati equation has no stabilising solution:
    /// `(A, B)` is not stabilisable (a mode that `Q` penalises cannot be
    /// controlled) or `(A, Q)` is not detectable (a mode with `|λ| >= 1` is not
    /// seen by `Q`, so the optimal feedback leaves it unstable).
    NoStabilizingSolution,
    /// The Riccati iteration did not reach its tolerance.
    RiccatiNoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// Relative residual of the last iterate.
        residual: f64,
    },
    /// An index list names the same entry twice.
    Duplicate {
        /// Name of the index list.
        name: &'static str,
        /// The index given twice.
        value: usize,
    },
    /// A parameter lies within its documented tolerance of a value at which
    /// a quantity the computation divides by vanishes (e.g. the control
    /// period at which the cart-table ZMP no longer responds to the jerk).
    Singular {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The value at which `what` vanishes.
        singular: f64,
        /// The quantity that vanishes there.
        what: &'static str,
    },
}

impl Error {
    /// `value` must be finite and strictly positive.
    pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), Error> {
        if !value.is_finite() {
            return Err(Error::NonFinite { name, index: 0 });
        }
        if value <= 0.0 {
            return Err(Error::OutOfRange {
                name,
                value,
                min: 0.0,
                max: f64::INFINITY,
                bounds: Bounds::Open,
            });
        }
        Ok(())
    }

    /// `value` must be finite.
    pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<(), Error> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(Error::NonFinite { name, index: 0 })
        }
    }

    /// Every element of `values` must be finite.
    pub(crate) fn check_all_finite(name: &'static str, values: &[f64]) -> Result<(), Error> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(Error::NonFinite { name, index }),
            None => Ok(()),
        }
    }

    /// `value` must be finite and lie in `range` (bounds included).
    pub(crate) fn check_range(
        name: &'static str,
        value: f64,
        range: &RangeInclusive<f64>,
    ) -> Result<(), Error> {
        Error::check_finite(name, value)?;
        if range.contains(&value) {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name,
                value,
                min: *range.start(),
                max: *range.end(),
                bounds: Bounds::Closed,
            })
        }
    }

    /// The count or index `value` must lie in `range` (bounds included).
    pub(crate) fn check_index(
        name: &'static str,
        value: usize,
        range: RangeInclusive<usize>,
    ) -> Result<(), Error> {
        if range.contains(&value) {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name,
                value: value as f64,
                min: *range.start() as f64,
                max: *range.end() as f64,
                bounds: Bounds::Closed,
            })
        }
    }

    /// `value` must be finite and `>= min`.
    pub(crate) fn check_at_least(name: &'static str, value: f64, min: f64) -> Result<(), Error> {
        Error::check_range(name, value, &(min..=f64::INFINITY))
    }

    /// Every element of `values` must be finite and lie in `range`.
    pub(crate) fn check_all_in(
        name: &'static str,
        values: &[f64],
        range: &RangeInclusive<f64>,
    ) -> Result<(), Error> {
        Error::check_all_finite(name, values)?;
        values
            .iter()
            .try_for_each(|&v| Error::check_range(name, v, range))
    }

    /// `got` must equal `expected`.
    pub(crate) fn check_len(name: &'static str, expected: usize, got: usize) -> Result<(), Error> {
        if expected == got {
            Ok(())
        } else {
            Err(Error::LengthMismatch {
                name,
                expected,
                got,
            })
        }
    }
}

/// A float for messages: positional between 1e-4 and 1e16 in magnitude, as
/// `{}` writes it (`0.002`, `20000.5`, `10`), else in exponent form (`1e300`,
/// `5e-7`), never the 301 digits that `{}` writes for `1e300` (the rule of
/// Python's `repr`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortFloat(pub f64);

impl fmt::Display for ShortFloat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let magnitude = v.abs();
        if v.is_nan() || magnitude == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&magnitude) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { name, index } => {
                write!(f, "`{name}` must be finite, but element {index} is not")
            }
            Error::OutOfRange {
                name,
                value,
                min,
                max,
                bounds,
            } => {
                let (lo, hi) = match bounds {
                    Bounds::Closed => ("[", "]"),
                    Bounds::Open => ("(", ")"),
                    Bounds::ClosedOpen => ("[", ")"),
                    Bounds::OpenClosed => ("(", "]"),
                };
                write!(
                    f,
                    "`{name}` = {} is outside {lo}{}, {}{hi}",
                    ShortFloat(value),
                    ShortFloat(min),
                    ShortFloat(max)
                )
            }
            Error::LengthMismatch {
                name,
                expected,
                got,
            } => write!(f, "`{name}` has length {got}, expected {expected}"),
            Error::TooFewNodes { name, min, got } => {
                write!(f, "`{name}` has {got} nodes, at least {min} are needed")
            }
            Error::InfeasibleStart {
                name,
                node,
                speed,
                eps,
            } => write!(
                f,
                "`{name}` is an infeasible start: its eq 6 rollout gives v_{node} = {speed}, \
                 which is below eps = {eps} or not finite"
            ),
            Error::NotSymmetric { name } => write!(f, "`{name}` must be symmetric"),
            Error::NotPositiveDefinite { name, semidefinite } => {
                let what = if semidefinite {
                    "semidefinite"
                } else {
                    "definite"
                };
                write!(f, "`{name}` must be positive {what}")
            }
            Error::NoStabilizingSolution => write!(
                f,
                "the Riccati equation has no stabilising solution: \
                 (A, B) is not stabilisable or (A, Q) is not detectable"
            ),
            Error::RiccatiNoConvergence {
                iterations,
                residual,
            } => write!(
                f,
                "the Riccati iteration did not converge in {iterations} iterations \
                 (relative residual {residual:e})"
            ),
            Error::Duplicate { name, value } => {
                write!(f, "`{name}` names index {value} more than once")
            }
            Error::Singular {
                name,
                value,
                singular,
                what,
            } => write!(
                f,
                "`{name}` = {value} is too close to {singular}, where {what} vanishes"
            ),
        }
    }
}

impl core::error::Error for Error {}
