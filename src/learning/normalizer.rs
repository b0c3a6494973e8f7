//! Per-dimension min-max scaling to [−1, 1], as diffusion_policy's `LinearNormalizer` in its
//! `limits` mode: y = s x + o with s = 2 / (max − min), o = −1 − s·min; a dimension whose range
//! is below 1e−4 is shifted only (s = 1, o = −min), so it maps to 0.

use tch::Tensor;

/// Ranges below this are treated as constant.
const RANGE_EPS: f64 = 1e-4;

/// The fitted range of each dimension.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MinMax {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl MinMax {
    /// Fits the range of `rows`, each of length `dim`; `None` without rows.
    pub fn fit<'a>(rows: impl IntoIterator<Item = &'a [f64]>, dim: usize) -> Option<Self> {
        let mut min = vec![f64::INFINITY; dim];
        let mut max = vec![f64::NEG_INFINITY; dim];
        let mut any = false;
        for row in rows {
            assert_eq!(row.len(), dim, "rows of the fitted width");
            any = true;
            for (d, &value) in row.iter().enumerate() {
                min[d] = min[d].min(value);
                max[d] = max[d].max(value);
            }
        }
        any.then_some(Self { min, max })
    }

    /// D, the number of dimensions.
    pub fn dim(&self) -> usize {
        self.min.len()
    }

    /// (s, o) of y = s x + o, per dimension.
    pub fn scale_offset(&self) -> (Vec<f64>, Vec<f64>) {
        self.min
            .iter()
            .zip(&self.max)
            .map(|(&low, &high)| {
                if high - low < RANGE_EPS {
                    (1.0, -low)
                } else {
                    let scale = 2.0 / (high - low);
                    (scale, -1.0 - scale * low)
                }
            })
            .unzip()
    }

    /// (..., D) raw → (..., D) in [−1, 1] over the fitted data.
    pub fn normalize(&self, x: &Tensor) -> Tensor {
        let (scale, offset) = self.tensors(x);
        x * scale + offset
    }

    /// The inverse of [`MinMax::normalize`].
    pub fn unnormalize(&self, y: &Tensor) -> Tensor {
        let (scale, offset) = self.tensors(y);
        (y - offset) / scale
    }

    fn tensors(&self, like: &Tensor) -> (Tensor, Tensor) {
        let (scale, offset) = self.scale_offset();
        let convert = |values: &[f64]| {
            Tensor::from_slice(values)
                .to_kind(like.kind())
                .to_device(like.device())
        };
        (convert(&scale), convert(&offset))
    }
}

/// The three normalizers of the goal-conditioned policy, fitted on a dataset.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Normalizer {
    /// Observations, D_o.
    pub observation: MinMax,
    /// Goals (final observations), D_o; the null token is 0 after this scaling.
    pub goal: MinMax,
    /// Actions, D_a.
    pub action: MinMax,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_range_maps_to_minus_one_one_and_back() {
        let rows = [[0.0, 5.0, 2.0], [4.0, 5.0, -2.0], [1.0, 5.0, 0.0]];
        let fitted = MinMax::fit(rows.iter().map(|r| r.as_slice()), 3).unwrap();
        let x = Tensor::from_slice(&rows.concat()).reshape([3, 3]);
        let y = fitted.normalize(&x);
        let values: Vec<f64> = Vec::try_from(y.flatten(0, -1)).unwrap();
        // Column 1 is constant: shifted to 0.
        assert_eq!(values, [-1.0, 0.0, 1.0, 1.0, 0.0, -1.0, -0.5, 0.0, 0.0]);
        let back = fitted.unnormalize(&y);
        assert!(f64::try_from((back - x).abs().max()).unwrap() < 1e-12);
    }
}
