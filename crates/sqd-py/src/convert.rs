//! Conversion of Python arguments into Rust values, and of results into
//! read-only numpy arrays: the one place every binding converts through, so
//! every entry point follows the same error policy (python/sqd/__init__.py):
//!
//! - an array argument is any array-like numpy turns into float64 (a list, an
//!   int array, ...); one that does not convert, or has the wrong number of
//!   dimensions or the wrong length, raises `sqd.InvalidInputError` naming the
//!   parameter and what it got;
//! - an integer argument ([`Int`]: the signature takes a Python int of any
//!   size) of the wrong sign or too large for its range raises
//!   `sqd.InvalidInputError` naming the parameter and the value; a non-integer
//!   (a float, a string) raises `TypeError` naming the argument, as Python's
//!   own functions do;
//! - floats are taken as Python floats (a non-number is a `TypeError` from the
//!   signature); their ranges are checked by the core, whose errors name them.

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, IxDyn, PyArray1, PyArrayLike, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sqd_core::sqd::Sqd;

use crate::errors;

/// `value` as a float64 array of any shape: its row-major data and shape.
fn array(value: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = value.py();
    let array: PyArrayLike<'_, f64, IxDyn, AllowTypeChange> =
        value.extract().map_err(|e: PyErr| {
            errors::invalid_input(
                py,
                format!(
                    "`{name}` must be an array of numbers (float64), got {}: {}",
                    type_name(value),
                    e.value(py)
                ),
            )
        })?;
    Ok((
        array.as_array().iter().copied().collect(),
        array.shape().to_vec(),
    ))
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `value` as a 1-D float64 vector.
///
/// # Errors
/// `sqd.InvalidInputError` naming `name` if it does not convert or is not 1-D.
pub fn vector(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (data, shape) = array(value, name)?;
    if shape.len() != 1 {
        return Err(errors::invalid_input(
            value.py(),
            format!("`{name}` must be 1-D, got shape {shape:?}"),
        ));
    }
    Ok(data)
}

/// `value` as a 1-D float64 vector of exactly `len` entries.
///
/// # Errors
/// `sqd.InvalidInputError` naming `name` for a wrong type, shape or length.
pub fn vector_of_len(value: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let v = vector(value, name)?;
    if v.len() != len {
        return Err(errors::invalid_input(
            value.py(),
            format!("`{name}` must have shape ({len},), got ({},)", v.len()),
        ));
    }
    Ok(v)
}

/// `value` as `N` floats (a fixed-size vector such as a position (3,)).
///
/// # Errors
/// `sqd.InvalidInputError` naming `name` for a wrong type, shape or length.
pub fn fixed<const N: usize>(value: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let v = vector_of_len(value, name, N)?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// `value` as a 2-D float64 matrix: row-major data and `[rows, cols]`. With
/// `cols = Some(c)` the number of columns must be `c`, with `rows = Some(r)`
/// the number of rows `r`.
///
/// # Errors
/// `sqd.InvalidInputError` naming `name` for a wrong type or shape.
pub fn matrix(
    value: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<(Vec<f64>, [usize; 2])> {
    let (data, shape) = array(value, name)?;
    let want = |n: Option<usize>| n.map_or("n".to_string(), |n| n.to_string());
    let bad = || {
        errors::invalid_input(
            value.py(),
            format!(
                "`{name}` must have shape ({}, {}), got {shape:?}",
                want(rows),
                want(cols)
            ),
        )
    };
    let [r, c] = <[usize; 2]>::try_from(shape.as_slice()).map_err(|_| bad())?;
    if rows.is_some_and(|n| n != r) || cols.is_some_and(|n| n != c) {
        return Err(bad());
    }
    Ok((data, [r, c]))
}

/// An integer argument of any size, as the signature takes it: the value if it
/// fits an `i64`, else its decimal text. Range-checked by [`Int::range`] /
/// [`Int::count`], so a Python int too large for Rust is an
/// `sqd.InvalidInputError` naming the parameter, not an `OverflowError`.
pub struct Int(Result<i64, String>);

impl Int {
    /// A default value for a signature.
    pub const fn new(value: i64) -> Self {
        Self(Ok(value))
    }

    /// The value, in `min..=max`.
    ///
    /// # Errors
    /// `sqd.InvalidInputError` naming `name` and the value otherwise.
    pub fn range(&self, py: Python<'_>, name: &str, min: i64, max: i64) -> PyResult<i64> {
        match &self.0 {
            Ok(v) if (min..=max).contains(v) => Ok(*v),
            Ok(v) => Err(out_of_range(py, name, &v.to_string(), min, max)),
            Err(text) => Err(out_of_range(py, name, text, min, max)),
        }
    }

    /// The value as a count in `min..=max`.
    ///
    /// # Errors
    /// As [`Int::range`].
    pub fn count(&self, py: Python<'_>, name: &str, min: usize, max: usize) -> PyResult<usize> {
        let clamp = |n: usize| i64::try_from(n).unwrap_or(i64::MAX);
        let v = self.range(py, name, clamp(min), clamp(max))?;
        // In range, hence non-negative and at most `max`.
        Ok(usize::try_from(v).unwrap_or(max))
    }

    /// The value as a `u64` (a seed: any integer in `0..2^64`).
    ///
    /// # Errors
    /// `sqd.InvalidInputError` naming `name` and the value otherwise.
    pub fn seed(&self, py: Python<'_>, name: &str) -> PyResult<u64> {
        let parsed = match &self.0 {
            Ok(v) => u64::try_from(*v).ok(),
            Err(text) => text.parse::<u64>().ok(),
        };
        parsed.ok_or_else(|| {
            let shown = match &self.0 {
                Ok(v) => v.to_string(),
                Err(text) => text.clone(),
            };
            errors::invalid_input(py, format!("`{name}` = {shown} is outside [0, 2**64 - 1]"))
        })
    }
}

fn out_of_range(py: Python<'_>, name: &str, shown: &str, min: i64, max: i64) -> PyErr {
    let max = if max == i64::MAX {
        "2**63 - 1".to_string()
    } else {
        max.to_string()
    };
    errors::invalid_input(py, format!("`{name}` = {shown} is outside [{min}, {max}]"))
}

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    /// Any Python int (or object with `__index__`); a `TypeError` for anything else.
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let py = obj.py();
        match obj.extract::<i64>() {
            Ok(v) => Ok(Self(Ok(v))),
            Err(e) if e.is_instance_of::<PyOverflowError>(py) => {
                Ok(Self(Err(obj.str()?.to_string())))
            }
            Err(_) => Err(PyTypeError::new_err(format!(
                "must be an integer, got {}",
                type_name(&obj)
            ))),
        }
    }
}

/// `value` as a float (a Python float or int, a numpy scalar).
///
/// # Errors
/// `TypeError` naming `name` if it is not a number.
pub fn float(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    value.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "`{name}` must be a number, got {}",
            type_name(value)
        ))
    })
}

/// Each `(name, value)` must be finite. The bindings check their float
/// parameters here before handing them to the core, so that a NaN or infinite
/// scalar is reported as such (the core's `NonFinite` carries an element
/// index, 0 for a scalar, and its message reads "element 0 is not").
///
/// # Errors
/// `sqd.InvalidInputError` naming the first non-finite parameter and its value.
pub fn finite(py: Python<'_>, values: &[(&str, f64)]) -> PyResult<()> {
    match values.iter().find(|(_, v)| !v.is_finite()) {
        Some((name, v)) => Err(errors::invalid_input(
            py,
            format!("`{name}` must be finite, got {}", errors::short_float(*v)),
        )),
        None => Ok(()),
    }
}

/// Marks a fresh numpy array read-only (`setflags(write=False)`).
pub fn set_readonly(array: &Bound<'_, PyAny>) -> PyResult<()> {
    let kwargs = PyDict::new(array.py());
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    Ok(())
}

/// A read-only float64 array of shape `(len,)` owning `values`.
pub fn readonly1(py: Python<'_>, values: Vec<f64>) -> PyResult<Bound<'_, PyArray1<f64>>> {
    let array = values.into_pyarray(py);
    set_readonly(array.as_any())?;
    Ok(array)
}

/// A read-only float64 array of shape `(rows, cols)` from row-major `values`
/// (`rows = values.len() / cols`).
///
/// # Errors
/// `sqd.InvalidInputError` if `values.len()` is not a multiple of `cols` (a
/// bug of the caller; never raised for the shapes the bindings build).
pub fn readonly2(py: Python<'_>, values: Vec<f64>, cols: usize) -> PyResult<Bound<'_, PyAny>> {
    let rows = values.len().checked_div(cols).unwrap_or(0);
    let array = Array2::from_shape_vec((rows, cols), values)
        .map_err(|e| errors::invalid_input(py, format!("array shape: {e}")))?
        .into_pyarray(py)
        .into_any();
    set_readonly(&array)?;
    Ok(array)
}

/// A read-only float64 array of shape `(rows.len(), W)` copied from `rows`.
pub fn readonly_rows<'py, const W: usize>(
    py: Python<'py>,
    rows: &[[f64; W]],
) -> PyResult<Bound<'py, PyAny>> {
    readonly2(py, rows.as_flattened().to_vec(), W)
}

/// The SQD model of the bindings' keywords `dx, com_height, beta, eps, g`
/// (m, m, -, m/s, m/s²; see `Sqd::new`).
///
/// # Errors
/// `sqd.InvalidInputError` for a non-finite parameter ([`finite`]) or one
/// outside its range (`sqd_core::sqd::DX_RANGE`, ...).
pub fn sqd_model(
    py: Python<'_>,
    dx: f64,
    com_height: f64,
    beta: f64,
    eps: f64,
    g: f64,
) -> PyResult<Sqd> {
    finite(
        py,
        &[
            ("dx", dx),
            ("com_height", com_height),
            ("beta", beta),
            ("eps", eps),
            ("g", g),
        ],
    )?;
    Sqd::new(dx, com_height, beta, eps, g).map_err(|e| errors::core_error(py, e))
}
