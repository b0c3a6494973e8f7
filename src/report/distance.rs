//! How far one end-effector path lies from another: the discrete Fréchet distance (Eiter &
//! Mannila 1994), on paths densified so that it approximates the continuous one.
//!
//! For paths a_0..a_{n−1} and b_0..b_{m−1}, a coupling walks both from start to end, never
//! backwards, one or both advancing a step at a time; the distance is the smallest, over all
//! couplings, of the largest gap ‖a_i − b_j‖ along it:
//!
//! ```text
//! c(0, 0) = ‖a_0 − b_0‖
//! c(i, j) = max(‖a_i − b_j‖, min(c(i−1, j), c(i−1, j−1), c(i, j−1)))   (terms off the grid: ∞)
//! d_F(a, b) = c(n−1, m−1)
//! ```
//!
//! Unlike a pointwise or Hausdorff distance it respects the order of the points: a path that
//! swings out and back is far from a straight one even where it passes over it.

use crate::engine::Vec3;

/// The discrete Fréchet distance d_F(a, b) (module doc), in the units of the points, by the
/// O(n·m) recursion on two rows; `None` if either path is empty.
pub fn discrete_frechet(a: &[Vec3], b: &[Vec3]) -> Option<f64> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let mut previous = vec![f64::INFINITY; b.len()];
    let mut current = vec![f64::INFINITY; b.len()];
    for (i, a_i) in a.iter().enumerate() {
        for (j, b_j) in b.iter().enumerate() {
            let gap = distance(*a_i, *b_j);
            let reachable = match (i, j) {
                (0, 0) => 0.0,
                (0, _) => current[j - 1],
                (_, 0) => previous[0],
                _ => previous[j].min(previous[j - 1]).min(current[j - 1]),
            };
            current[j] = gap.max(reachable);
        }
        std::mem::swap(&mut previous, &mut current);
    }
    Some(previous[b.len() - 1])
}

/// `path` with points inserted evenly on every segment so that no two consecutive points are
/// more than `max_spacing` apart; the original points are kept. On densified paths the
/// discrete Fréchet distance is within `max_spacing` of the continuous one of the polylines.
///
/// # Panics
/// If `max_spacing` is not positive and finite.
pub fn densify(path: &[Vec3], max_spacing: f64) -> Vec<Vec3> {
    assert!(
        max_spacing > 0.0 && max_spacing.is_finite(),
        "the spacing must be positive, got {max_spacing}"
    );
    let mut dense: Vec<Vec3> = path.first().copied().into_iter().collect();
    for segment in path.windows(2) {
        let (start, end) = (segment[0], segment[1]);
        let pieces = (distance(start, end) / max_spacing).ceil().max(1.0) as usize;
        dense.extend((1..=pieces).map(|piece| {
            let u = piece as f64 / pieces as f64;
            std::array::from_fn(|axis| start[axis] + u * (end[axis] - start[axis]))
        }));
    }
    dense
}

/// ‖a − b‖.
fn distance(a: Vec3, b: Vec3) -> f64 {
    crate::legibility::observer::squared_distance(a, b).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_x(xs: &[f64]) -> Vec<Vec3> {
        xs.iter().map(|&x| [x, 0.0, 0.0]).collect()
    }

    #[test]
    fn frechet_by_hand() {
        // a goes 0 → 2 → 1 → 3 along x, b jumps 0 → 3. Gaps to b_0 = 0: 0, 2, 1, 3; to
        // b_1 = 3: 3, 1, 2, 0. A coupling pairs a prefix a_0..a_k with b_0 and the rest with
        // b_1: k = 0 gives max(0; 1, 2, 0) = 2, k = 1 gives max(0, 2; 2, 0) = 2, k = 2 gives
        // max(0, 2, 1; 0) = 2, k = 3 pairs a_3 with b_0 (3). So d_F = 2, while the Hausdorff
        // distance is 1: order matters.
        let a = on_x(&[0.0, 2.0, 1.0, 3.0]);
        let b = on_x(&[0.0, 3.0]);
        assert_eq!(discrete_frechet(&a, &b), Some(2.0));
        assert_eq!(discrete_frechet(&b, &a), Some(2.0));
        // Parallel lines 1 apart: every coupling has gaps ≥ 1, the diagonal exactly 1.
        let above: Vec<Vec3> = a.iter().map(|p| [p[0], 1.0, 0.0]).collect();
        assert_eq!(discrete_frechet(&a, &above), Some(1.0));
        // b_1 = (1, 3) must pair with a_0 = (0, 0) or a_1 = (2, 0): both √10 away, and the
        // ends pair at 1, so d_F = √10.
        let a = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let b = [[0.0, 1.0, 0.0], [1.0, 3.0, 0.0], [2.0, 1.0, 0.0]];
        assert!((discrete_frechet(&a, &b).unwrap() - 10f64.sqrt()).abs() < 1e-15);
        assert_eq!(discrete_frechet(&a, &[]), None);
        assert_eq!(discrete_frechet(&a, &a), Some(0.0));
    }

    #[test]
    fn densify_keeps_the_polyline_and_bounds_the_spacing() {
        // 1 m at 0.3 m spacing: ⌈3.33⌉ = 4 pieces of 0.25; 0.1 m: one piece.
        let dense = densify(&on_x(&[0.0, 1.0, 1.1]), 0.3);
        assert_eq!(dense, on_x(&[0.0, 0.25, 0.5, 0.75, 1.0, 1.1]));
        assert_eq!(densify(&on_x(&[0.4]), 0.3), on_x(&[0.4]));
        assert!(densify(&[], 0.3).is_empty());
        // Densifying a coarse sample of the same line brings d_F to 0 with a fine one; the
        // raw samples are 0.5 apart (one sample's nearest partner is 0.5 away).
        let coarse = on_x(&[0.0, 1.0, 2.0]);
        let fine = on_x(&[0.0, 0.5, 1.5, 2.0]);
        assert_eq!(discrete_frechet(&coarse, &fine), Some(0.5));
        let d = discrete_frechet(&densify(&coarse, 0.01), &densify(&fine, 0.01)).unwrap();
        assert!(d <= 0.01);
    }
}
