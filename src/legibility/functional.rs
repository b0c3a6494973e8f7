//! The legibility functional and the predictability cost of Dragan & Srinivasa (2013),
//! discretized on the waypoints of an end-effector path, with their analytic gradients.
//!
//! Symbols as in [`super::observer`]: waypoints x_0..x_T (metres) at step dt, D = T·dt, goals G
//! with target G*, P_G(t) = P(G | ξ_{0→t}), λ the rationality. With f(t) = T − t and
//! F = Σ_{t=0}^{T−1} f(t) = T(T + 1)/2,
//!
//! ```text
//! legibility[ξ] = Σ_{t=0}^{T−1} P_G*(t) f(t) / F        (the paper's Eq. 1; f(T) = 0, so t = T adds nothing)
//! C[ξ]          = ½ Σ_{t=0}^{T−1} ‖x_{t+1} − x_t‖² / dt   (½∫‖ẋ‖² dt, Eq. 3)
//! ```
//!
//! Gradient of legibility: with Ḡ(t) = Σ_G P_G(t) G the observer's expected goal and
//! z_G(t) = ln P(G) + λ (V_G(x_0, 0) − V_G(x_t, t)), softmax gives
//! ∂P_G*/∂z_G = P_G* (δ_{G G*} − P_G), ∂z_G/∂x_t = λ (G − x_t)/((T − t) dt) and
//! ∂z_G/∂x_0 = λ (x_0 − G)/D, hence for t = 1..T−1
//!
//! ```text
//! ∂P_G*(t)/∂x_t = λ P_G*(t) (G* − Ḡ(t)) / ((T − t) dt)
//! ∂P_G*(t)/∂x_0 = λ P_G*(t) (Ḡ(t) − G*) / D
//! ```
//!
//! (at t = 0 the two terms cancel: P_G(0) is the prior), and x_T does not enter.

use super::observer::{ObserverModel, goal_probability_series};

/// A translational Jacobian ∂x/∂q of the end effector, 3 × 7, row-major: `jacobian[axis][joint]`.
pub type TranslationalJacobian = [[f64; 7]; 3];

/// legibility\[ξ\] ∈ [0, 1] of `path` (T + 1 waypoints at `dt_secs`) for the goal
/// `goals[target]` (Dragan & Srinivasa 2013; the paper's Eq. 1).
///
/// # Panics
/// As [`goal_probability_series`], or if `target` is not a goal index.
pub fn legibility(
    model: &ObserverModel,
    goals: &[[f64; 3]],
    target: usize,
    path: &[[f64; 3]],
    dt_secs: f64,
) -> f64 {
    assert!(target < goals.len(), "target {target} is not a goal index");
    let series = goal_probability_series(model, goals, path, dt_secs);
    let step_count = series.len();
    let weighted: f64 = series
        .iter()
        .enumerate()
        .map(|(step, row)| row[target] * (step_count - step) as f64)
        .sum();
    weighted / weight_total(step_count)
}

/// ∂legibility\[ξ\]/∂x_t for every waypoint t = 0..T; shape (T + 1) × 3 (row T is zero).
///
/// # Panics
/// As [`legibility`].
pub fn legibility_gradient(
    model: &ObserverModel,
    goals: &[[f64; 3]],
    target: usize,
    path: &[[f64; 3]],
    dt_secs: f64,
) -> Vec<[f64; 3]> {
    assert!(target < goals.len(), "target {target} is not a goal index");
    let series = goal_probability_series(model, goals, path, dt_secs);
    let step_count = series.len();
    let duration_secs = step_count as f64 * dt_secs;
    let weights_sum = weight_total(step_count);
    let target_goal = goals[target];
    let mut gradient = vec![[0.0; 3]; path.len()];
    for (step, row) in series.iter().enumerate().skip(1) {
        // λ P_G*(t) f(t) / F
        let scale = model.rationality * row[target] * (step_count - step) as f64 / weights_sum;
        let time_remaining_secs = (step_count - step) as f64 * dt_secs;
        for axis in 0..3 {
            let expected_goal: f64 = goals.iter().zip(row).map(|(g, p)| p * g[axis]).sum();
            let pull = target_goal[axis] - expected_goal;
            gradient[step][axis] += scale * pull / time_remaining_secs;
            gradient[0][axis] -= scale * pull / duration_secs;
        }
    }
    gradient
}

/// C\[ξ\] = ½ Σ_t ‖x_{t+1} − x_t‖² / dt, in m²/s: the predictability cost (Eq. 3, discretized).
pub fn predictability_cost(path: &[[f64; 3]], dt_secs: f64) -> f64 {
    path.windows(2)
        .map(|pair| super::observer::squared_distance(pair[1], pair[0]))
        .sum::<f64>()
        / (2.0 * dt_secs)
}

/// ∂C\[ξ\]/∂x_t for every waypoint; shape (T + 1) × 3.
pub fn predictability_cost_gradient(path: &[[f64; 3]], dt_secs: f64) -> Vec<[f64; 3]> {
    let mut gradient = vec![[0.0; 3]; path.len()];
    for (step, pair) in path.windows(2).enumerate() {
        for axis in 0..3 {
            let velocity = (pair[1][axis] - pair[0][axis]) / dt_secs;
            gradient[step + 1][axis] += velocity;
            gradient[step][axis] -= velocity;
        }
    }
    gradient
}

/// Chain rule from end-effector to joint space: row t of the result is J_tᵀ ∂/∂x_t, for an
/// end-effector gradient of shape (T + 1) × 3 and one Jacobian per waypoint, (T + 1) × 3 × 7;
/// shape (T + 1) × 7.
///
/// # Panics
/// If there is not one Jacobian per waypoint.
pub fn chain_through_jacobians(
    end_effector_gradient: &[[f64; 3]],
    jacobians: &[TranslationalJacobian],
) -> Vec<[f64; 7]> {
    assert_eq!(
        end_effector_gradient.len(),
        jacobians.len(),
        "one Jacobian per waypoint"
    );
    end_effector_gradient
        .iter()
        .zip(jacobians)
        .map(|(gradient, jacobian)| {
            std::array::from_fn(|joint| {
                (0..3)
                    .map(|axis| jacobian[axis][joint] * gradient[axis])
                    .sum()
            })
        })
        .collect()
}

/// The predictable path: `step_count` + 1 waypoints evenly spaced on the segment from `start`
/// to `end` (constant speed), the minimizer of C\[ξ\] between fixed endpoints.
///
/// # Panics
/// If `step_count` is 0.
pub fn straight_line_path(start: [f64; 3], end: [f64; 3], step_count: usize) -> Vec<[f64; 3]> {
    assert!(step_count >= 1, "a path needs at least one step");
    (0..=step_count)
        .map(|step| {
            let fraction = step as f64 / step_count as f64;
            std::array::from_fn(|axis| start[axis] + fraction * (end[axis] - start[axis]))
        })
        .collect()
}

/// F = Σ_{t=0}^{T−1} (T − t) = T (T + 1) / 2.
fn weight_total(step_count: usize) -> f64 {
    (step_count * (step_count + 1)) as f64 / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::legibility::observer::{DEFAULT_RATIONALITY, cost_to_go};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const START: [f64; 3] = [0.0, 0.0, 0.0];
    const LEFT: [f64; 3] = [0.5, 0.1, 0.0];
    const RIGHT: [f64; 3] = [0.5, -0.1, 0.0];

    /// Largest |analytic − central difference| over all entries, relative to the largest
    /// analytic entry. At h = 1e-6 the difference carries ε|f|/h ≈ 2e-10 |f| of rounding and
    /// h²|f‴|/6 ≈ 2e-13 |f‴| of truncation: the tests' 1e-6 leaves three orders above both, and
    /// a gradient term dropped or mis-signed shows at order 1.
    fn finite_difference_mismatch<const N: usize>(
        objective: impl Fn(&[[f64; N]]) -> f64,
        at: &[[f64; N]],
        analytic: &[[f64; N]],
    ) -> f64 {
        let step = 1e-6;
        let scale = analytic
            .iter()
            .flatten()
            .fold(0.0f64, |acc, g| acc.max(g.abs()));
        assert!(scale > 0.0);
        let mut worst = 0.0f64;
        for row in 0..at.len() {
            for column in 0..N {
                let mut plus = at.to_vec();
                let mut minus = at.to_vec();
                plus[row][column] += step;
                minus[row][column] -= step;
                let numeric = (objective(&plus) - objective(&minus)) / (2.0 * step);
                worst = worst.max((numeric - analytic[row][column]).abs() / scale);
            }
        }
        worst
    }

    /// A path from near START to near `end`, every waypoint jittered by up to 5 cm.
    fn jittered_path(rng: &mut ChaCha8Rng, end: [f64; 3], step_count: usize) -> Vec<[f64; 3]> {
        straight_line_path(START, end, step_count)
            .into_iter()
            .map(|point| point.map(|coordinate| coordinate + rng.random_range(-0.05..0.05)))
            .collect()
    }

    #[test]
    fn hand_computed_two_step_legibility() {
        // T = 2, dt = 1 s: x_1 = (0.25, 0.05, 0). V_left(x_1) = (0.25² + 0.05²)/2 = 0.0325,
        // V_right(x_1) = (0.25² + 0.15²)/2 = 0.0425, V(x_0) equal for both, so the log-odds
        // at t = 1 are 150 (0.0425 − 0.0325) = 1.5 and P_left(1) = 1/(1 + e^-1.5).
        // legibility = (f(0) P(0) + f(1) P(1)) / (f(0) + f(1)) = (2 · 0.5 + 1 · P_left(1)) / 3.
        let model = ObserverModel::uniform(2);
        let path = [START, [0.25, 0.05, 0.0], LEFT];
        let expected = (2.0 * 0.5 + 1.0 / (1.0 + (-1.5f64).exp())) / 3.0;
        let value = legibility(&model, &[LEFT, RIGHT], 0, &path, 1.0);
        assert!((value - expected).abs() < 1e-12);
    }

    #[test]
    fn swinging_away_is_more_legible_than_the_straight_path() {
        let model = ObserverModel::uniform(2);
        let goals = [LEFT, RIGHT];
        let straight = straight_line_path(START, LEFT, 40);
        let swing: Vec<[f64; 3]> = straight
            .iter()
            .enumerate()
            .map(|(step, point)| {
                let bulge = 0.1 * (std::f64::consts::PI * step as f64 / 40.0).sin();
                [point[0], point[1] + bulge, point[2]]
            })
            .collect();
        let straight_value = legibility(&model, &goals, 0, &straight, 0.05);
        let swing_value = legibility(&model, &goals, 0, &swing, 0.05);
        assert!(swing_value > straight_value + 0.05);
        // The price: the swing costs more than the straight path.
        assert!(predictability_cost(&swing, 0.05) > predictability_cost(&straight, 0.05));
        // A path at the midpoint tells the observer nothing.
        let middle = straight_line_path(START, [0.5, 0.0, 0.0], 40);
        assert!((legibility(&model, &goals, 0, &middle, 0.05) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn straight_path_cost_is_the_cost_to_go() {
        // C of the straight constant-speed path = ‖G − x_0‖² / (2 D) = V_G(x_0, 0).
        let path = straight_line_path(START, LEFT, 25);
        let expected = cost_to_go(LEFT, START, 25.0 * 0.08);
        assert!((predictability_cost(&path, 0.08) - expected).abs() < 1e-14);
    }

    #[test]
    fn legibility_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let goals = [LEFT, RIGHT, [0.45, 0.0, 0.15]];
        for _ in 0..4 {
            let priors: Vec<f64> = (0..3).map(|_| rng.random_range(0.2..1.0)).collect();
            let model = ObserverModel {
                rationality: DEFAULT_RATIONALITY,
                priors,
            };
            let target = rng.random_range(0..3);
            let path = jittered_path(&mut rng, goals[target], 20);
            let dt = 0.1;
            let analytic = legibility_gradient(&model, &goals, target, &path, dt);
            assert_eq!(analytic.len(), 21);
            assert_eq!(analytic[20], [0.0; 3]);
            let objective = |path: &[[f64; 3]]| legibility(&model, &goals, target, path, dt);
            let mismatch = finite_difference_mismatch(objective, &path, &analytic);
            assert!(mismatch < 1e-6, "relative mismatch {mismatch}");
        }
    }

    #[test]
    fn predictability_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let path = jittered_path(&mut rng, RIGHT, 15);
        let analytic = predictability_cost_gradient(&path, 0.12);
        let objective = |path: &[[f64; 3]]| predictability_cost(path, 0.12);
        let mismatch = finite_difference_mismatch(objective, &path, &analytic);
        assert!(mismatch < 1e-6, "relative mismatch {mismatch}");
    }

    /// A made-up smooth arm: x_i(q) = Σ_j A_ij sin(q_j) + c_i cos(q_0 + q_1).
    struct ToyArm {
        weights: [[f64; 7]; 3],
        coupling: [f64; 3],
    }

    impl ToyArm {
        fn position(&self, joints: &[f64; 7]) -> [f64; 3] {
            std::array::from_fn(|axis| {
                (0..7)
                    .map(|joint| self.weights[axis][joint] * joints[joint].sin())
                    .sum::<f64>()
                    + self.coupling[axis] * (joints[0] + joints[1]).cos()
            })
        }

        /// ∂x_i/∂q_j = A_ij cos(q_j) − c_i sin(q_0 + q_1) [j ∈ {0, 1}].
        fn jacobian(&self, joints: &[f64; 7]) -> TranslationalJacobian {
            std::array::from_fn(|axis| {
                std::array::from_fn(|joint| {
                    let coupled = if joint < 2 {
                        self.coupling[axis] * (joints[0] + joints[1]).sin()
                    } else {
                        0.0
                    };
                    self.weights[axis][joint] * joints[joint].cos() - coupled
                })
            })
        }
    }

    #[test]
    fn joint_space_chain_rule_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let arm = ToyArm {
            weights: std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-0.1..0.1))),
            coupling: std::array::from_fn(|_| rng.random_range(-0.1..0.1)),
        };
        let joint_path: Vec<[f64; 7]> = (0..=12)
            .map(|step| {
                std::array::from_fn(|joint| {
                    0.1 * step as f64 * (joint as f64 - 3.0) + rng.random_range(-0.2..0.2)
                })
            })
            .collect();
        let goals = [arm.position(&joint_path[12]), [0.1, 0.2, -0.1]];
        let model = ObserverModel {
            rationality: 60.0,
            priors: vec![0.5, 0.5],
        };
        let dt = 0.15;
        // The oracle's kind of objective: legibility minus a multiple of the cost.
        let objective = |joint_path: &[[f64; 7]]| {
            let path: Vec<[f64; 3]> = joint_path.iter().map(|q| arm.position(q)).collect();
            legibility(&model, &goals, 0, &path, dt) - 0.02 * predictability_cost(&path, dt)
        };
        let path: Vec<[f64; 3]> = joint_path.iter().map(|q| arm.position(q)).collect();
        let end_effector_gradient: Vec<[f64; 3]> =
            legibility_gradient(&model, &goals, 0, &path, dt)
                .iter()
                .zip(predictability_cost_gradient(&path, dt))
                .map(|(l, c)| std::array::from_fn(|axis| l[axis] - 0.02 * c[axis]))
                .collect();
        let jacobians: Vec<TranslationalJacobian> =
            joint_path.iter().map(|q| arm.jacobian(q)).collect();
        let analytic = chain_through_jacobians(&end_effector_gradient, &jacobians);
        assert_eq!(analytic.len(), 13);
        let mismatch = finite_difference_mismatch(objective, &joint_path, &analytic);
        assert!(mismatch < 1e-6, "relative mismatch {mismatch}");
    }
}
