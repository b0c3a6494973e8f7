//! C-BeT's action bins: k-means by Lloyd's iterations, started at k distinct data points drawn
//! from a seeded generator, a centre left without points re-started at a random point (as BeT's
//! `KMeansDiscretizer`). Points and centres are rows of D values.

use rand::Rng;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;

/// k distinct points of `points`, drawn from `rng` (k ≤ N).
pub fn initial_centres(points: &[Vec<f64>], k: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    sample(rng, points.len(), k)
        .into_iter()
        .map(|i| points[i].clone())
        .collect()
}

/// The index of the centre nearest `point` (squared Euclidean distance; the first on ties).
pub fn nearest(point: &[f64], centres: &[Vec<f64>]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (index, centre) in centres.iter().enumerate() {
        let distance: f64 = point.iter().zip(centre).map(|(a, b)| (a - b).powi(2)).sum();
        if distance < best.1 {
            best = (index, distance);
        }
    }
    best.0
}

/// `iterations` Lloyd steps from `centres`: assign every point to its nearest centre, move
/// each centre to the mean of its points (one without points restarts at a point drawn from
/// `rng`). Returns the centres and each point's final assignment.
pub fn lloyd(
    points: &[Vec<f64>],
    mut centres: Vec<Vec<f64>>,
    iterations: usize,
    rng: &mut ChaCha8Rng,
) -> (Vec<Vec<f64>>, Vec<usize>) {
    let dim = centres.first().map_or(0, Vec::len);
    let mut labels: Vec<usize> = points.iter().map(|p| nearest(p, &centres)).collect();
    for _ in 0..iterations {
        let mut sums = vec![vec![0.0; dim]; centres.len()];
        let mut counts = vec![0usize; centres.len()];
        for (point, &label) in points.iter().zip(&labels) {
            counts[label] += 1;
            for (sum, value) in sums[label].iter_mut().zip(point) {
                *sum += value;
            }
        }
        for ((centre, sum), &count) in centres.iter_mut().zip(sums).zip(&counts) {
            *centre = if count == 0 {
                points[rng.random_range(0..points.len())].clone()
            } else {
                sum.into_iter().map(|s| s / count as f64).collect()
            };
        }
        labels = points.iter().map(|p| nearest(p, &centres)).collect();
    }
    (centres, labels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn two_clusters_solved_by_hand() {
        // Points at x = 0, 1 and 10, 11: the means are 0.5 and 10.5 from any start that
        // separates them; from (0, 1) the first step assigns 10 and 11 to centre 1.
        let points: Vec<Vec<f64>> = [0.0, 1.0, 10.0, 11.0].iter().map(|&x| vec![x]).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let (centres, labels) = lloyd(&points, vec![vec![0.0], vec![1.0]], 10, &mut rng);
        assert_eq!(centres, vec![vec![0.5], vec![10.5]]);
        assert_eq!(labels, [0, 0, 1, 1]);
    }

    #[test]
    fn an_empty_centre_restarts_at_a_data_point() {
        let points: Vec<Vec<f64>> = [0.0, 1.0, 10.0, 11.0].iter().map(|&x| vec![x]).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // The centre at 100 gets no point in the first assignment.
        let (centres, _) = lloyd(&points, vec![vec![0.0], vec![100.0]], 1, &mut rng);
        assert_eq!(centres[0], vec![5.5]);
        assert!(points.contains(&centres[1]), "{centres:?}");
    }

    #[test]
    fn initial_centres_are_distinct_points_of_the_seed() {
        let points: Vec<Vec<f64>> = (0..50).map(|i| vec![i as f64]).collect();
        let draw = |seed| initial_centres(&points, 24, &mut ChaCha8Rng::seed_from_u64(seed));
        let mut first = draw(1);
        assert_eq!(first, draw(1));
        assert_ne!(first, draw(2));
        first.sort_by(|a, b| a[0].total_cmp(&b[0]));
        first.dedup();
        assert_eq!(first.len(), 24);
    }
}
