//! Arrays at the Python boundary: Rust rows ↔ numpy `float64` arrays, with shape checks.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use super::EngineError;

/// A `(rows, D)` numpy array from fixed-size rows.
pub fn matrix<'py, const D: usize>(
    py: Python<'py>,
    rows: &[[f64; D]],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    reshaped(py, &flat, &[rows.len(), D])
}

/// A numpy array of shape `shape` from row-major `values`.
pub fn reshaped<'py>(
    py: Python<'py>,
    values: &[f64],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, values)
        .reshape(shape.to_vec())?
        .into_any())
}

/// A `(n,)` numpy array.
pub fn vector<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, values).into_any()
}

/// A numpy array read back: row-major values and shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub values: Vec<f64>,
}

impl Array {
    /// Reads any array-like (converted to `float64` by numpy).
    pub fn extract(value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let numpy = PyModule::import(value.py(), "numpy")?;
        let converted = numpy.call_method1("ascontiguousarray", (value, "float64"))?;
        let array: PyReadonlyArrayDyn<f64> = converted.extract()?;
        Ok(Self {
            shape: array.shape().to_vec(),
            values: array.as_array().iter().copied().collect(),
        })
    }

    /// Reads a tuple of `K` array-likes, as the engine modules return them.
    pub fn unpack<const K: usize>(tuple: &Bound<'_, PyAny>) -> PyResult<[Self; K]> {
        let mut arrays = Vec::with_capacity(K);
        for index in 0..K {
            arrays.push(Self::extract(&tuple.get_item(index)?)?);
        }
        Ok(arrays.try_into().expect("K arrays were read"))
    }

    /// The values, if the shape is exactly `expected`.
    pub fn expect(self, call: &str, expected: &[usize]) -> Result<Vec<f64>, EngineError> {
        if self.shape == expected {
            Ok(self.values)
        } else {
            Err(EngineError::Shape {
                call: call.to_string(),
                expected: format!("{expected:?}"),
                found: self.shape,
            })
        }
    }

    /// The values, if the shape is exactly `(D,)`.
    pub fn expect_vector<const D: usize>(self, call: &str) -> Result<[f64; D], EngineError> {
        let values = self.expect(call, &[D])?;
        Ok(values.try_into().expect("shape (D,) holds D values"))
    }

    /// The values as rows of `D`, if the shape is exactly `(rows, D)`.
    pub fn expect_rows<const D: usize>(
        self,
        call: &str,
        rows: usize,
    ) -> Result<Vec<[f64; D]>, EngineError> {
        Ok(into_rows(self.expect(call, &[rows, D])?))
    }
}

/// Splits row-major values into rows of `D` (the length must be a multiple of `D`).
pub fn into_rows<const D: usize>(values: Vec<f64>) -> Vec<[f64; D]> {
    values
        .chunks_exact(D)
        .map(|chunk| chunk.try_into().expect("chunks_exact yields D values"))
        .collect()
}
