//! Golden comparisons at the precision their arithmetic has, not the bits one CPU gave
//! (STYLE.md; issue #28).
//!
//! A float64 result that `terms` rounded operations computed from values of magnitude `scale`
//! differs between two correct implementations (another CPU's kernels, another thread count,
//! another summation order) by at most about terms × ε × scale: Higham, *Accuracy and
//! Stability of Numerical Algorithms* (2002), §3.1, |fl(Σ xᵢ) − Σ xᵢ| ≤ γₙ Σ |xᵢ| with
//! γₙ = nε / (1 − nε). `scale` is the *family's*: the largest |value| of every tensor computed
//! the same way (all of a network's gradients together, say), so that a value which is zero in
//! exact arithmetic is held to the family's rounding noise, never to its own.
//! `python/golden.py` applies the same bound when the golden files are regenerated.

use std::path::{Path, PathBuf};

use tch::{Kind, Tensor};

/// Unit roundoff of float64 (2⁻⁵², 2.2e-16).
pub const EPSILON: f64 = f64::EPSILON;

/// A file of `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A tensor's values as float64, flattened.
pub fn values(tensor: &Tensor) -> Vec<f64> {
    Vec::try_from(tensor.to_kind(Kind::Double).flatten(0, -1)).unwrap()
}

/// max |x| over every tensor of a family.
pub fn family_scale<'a>(family: impl IntoIterator<Item = &'a Tensor>) -> f64 {
    family
        .into_iter()
        .flat_map(values)
        .fold(0.0, |m, v| m.max(v.abs()))
}

/// The bound of a float64 kernel: terms × ε × scale.
pub fn float64_bound(terms: f64, scale: f64) -> f64 {
    terms * EPSILON * scale
}

/// max |a − b| over the elements.
pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "the tensors differ in size");
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Asserts max |ours − theirs| ≤ `bound`, naming the tensor; returns the difference.
pub fn assert_within(name: &str, ours: &Tensor, theirs: &Tensor, bound: f64) -> f64 {
    let difference = max_difference(&values(ours), &values(theirs));
    assert!(
        difference <= bound,
        "{name}: max |ours − reference| = {difference:e} above the bound {bound:e}"
    );
    difference
}

/// The terms of one value of a network's forward and backward pass, bounded by layers ×
/// widest reduction: `weights` (every weight tensor, `[out, in, …]`) counted twice (forward and
/// backward), times the longest sum any of them takes: a weight's fan-in (in × kernel), or
/// `positions`, the batch × time steps a weight's gradient sums over.
pub fn network_terms<'a>(weights: impl IntoIterator<Item = &'a Tensor>, positions: i64) -> f64 {
    let (mut layers, mut widest) = (0i64, positions);
    for weight in weights {
        let shape = weight.size();
        if shape.len() >= 2 {
            layers += 1;
            widest = widest.max(shape[1..].iter().product());
        }
    }
    (2 * layers * widest) as f64
}
