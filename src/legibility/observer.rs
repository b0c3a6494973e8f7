//! The observer of Dragan & Srinivasa (2013): which goal does someone watching the prefix
//! ξ_{0→t} of a path think the robot is reaching for?
//!
//! Symbols (shared with [`super::functional`]): x_t ∈ ℝ³ the end-effector position at
//! waypoint t = 0..T (metres), dt the time step, so waypoint t is at time t·dt and the motion
//! lasts D = T·dt; G ∈ ℝ³ a goal; λ the observer's rationality; P(G) its prior.
//!
//! The observer expects the cost C = ½∫‖ẋ‖² dt. Its cheapest way from x to G in the time
//! left, (T − t)·dt, is the straight constant-speed path, of cost
//!
//! ```text
//! V_G(x, t) = ‖G − x‖² / (2 (T − t) dt)                                   [m²/s]
//! P(G | ξ_{0→t}) ∝ exp(λ (V_G(x_0, 0) − V_G(x_t, t))) P(G)                [λ in s/m²]
//! ```
//!
//! (the paper's Eq. 2 with ζ = C; the cost of the prefix, C[ξ_{0→t}], is the same for every
//! goal and cancels in the normalization). The normalization over goals is a log-sum-exp.
//!
//! Time: at t = T no time is left and V_G is singular, so probabilities are defined for
//! t = 0..T−1 only. Nothing is lost: the legibility weight f(T) = T − T is zero
//! ([`super::functional::legibility`]).

use thiserror::Error;

/// Default observer rationality λ, in s/m² (the inverse unit of V_G).
///
/// With λ = 1 an observer of a metre-scale, ~2 s motion stays at its prior: along a path
/// straight at one of two goals that are equidistant from the start and w apart, at constant
/// speed over D seconds, the log-odds after a fraction s of the motion are
///
/// ```text
/// ln P(G*)/P(G⁻) = λ (V_G⁻(x_t) − V_G*(x_t)) = λ s w² / (2 D (1 − s))
/// ```
///
/// which for w = 0.2 m, D = 2 s, s = 0.6 is 0.015 λ: P(G*) = 0.504 at λ = 1. The paper's users
/// call the goal early, so λ is chosen to make that observer decisive: P(G*) ≥ 0.9 by 60% of the
/// way needs λ ≥ ln 9 · 2D(1 − s)/(s w²) = 146.5, rounded up to 150 (then P(G*) = 0.62, 0.82,
/// 0.905, 0.998 at s = 0.25, 0.5, 0.6, 0.8). The log-odds scale with w²/D, so for goals much
/// closer or farther apart, or a much slower or faster motion, λ ∝ D / w² keeps the same
/// decisiveness.
pub const DEFAULT_RATIONALITY: f64 = 150.0;

/// Settings of the observer: rationality λ and one prior P(G) per goal.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObserverModel {
    /// λ in s/m²; 0 leaves the observer at its prior, larger is more decisive.
    pub rationality: f64,
    /// P(G), one per goal in the order of the goal list; positive, need not sum to 1.
    pub priors: Vec<f64>,
}

/// A setting of [`ObserverModel`] that cannot be used.
#[derive(Debug, Error, PartialEq)]
pub enum ObserverError {
    #[error("observer rationality must be finite and non-negative, got {0}")]
    Rationality(f64),
    #[error("the observer has {found} priors for {expected} goals: give one prior per goal")]
    PriorCount { expected: usize, found: usize },
    #[error("observer prior {index} must be finite and positive, got {value}")]
    Prior { index: usize, value: f64 },
}

impl ObserverModel {
    /// The default rationality ([`DEFAULT_RATIONALITY`]) and a uniform prior over `goal_count` goals.
    pub fn uniform(goal_count: usize) -> Self {
        Self {
            rationality: DEFAULT_RATIONALITY,
            priors: vec![1.0 / goal_count as f64; goal_count],
        }
    }

    /// Checks the settings for a scene with `goal_count` goals.
    pub fn validate(&self, goal_count: usize) -> Result<(), ObserverError> {
        if !self.rationality.is_finite() || self.rationality < 0.0 {
            return Err(ObserverError::Rationality(self.rationality));
        }
        if self.priors.len() != goal_count {
            return Err(ObserverError::PriorCount {
                expected: goal_count,
                found: self.priors.len(),
            });
        }
        match self
            .priors
            .iter()
            .position(|prior| !prior.is_finite() || *prior <= 0.0)
        {
            Some(index) => Err(ObserverError::Prior {
                index,
                value: self.priors[index],
            }),
            None => Ok(()),
        }
    }
}

/// V_G(x, t) = ‖G − x‖² / (2 τ), the cost of the straight constant-speed path from `position`
/// to `goal` in `time_remaining_secs` τ = (T − t)·dt.
pub fn cost_to_go(goal: [f64; 3], position: [f64; 3], time_remaining_secs: f64) -> f64 {
    squared_distance(goal, position) / (2.0 * time_remaining_secs)
}

/// P(G | ξ_{0→t}) for every goal, at waypoint `step` = t of `path` (T + 1 waypoints, step
/// `dt_secs`); shape: one probability per goal, summing to 1.
///
/// # Panics
/// If the path has fewer than 2 waypoints, `step` ≥ T (no time left, see the module doc),
/// there are no goals, or `model` does not have one prior per goal.
pub fn goal_probabilities(
    model: &ObserverModel,
    goals: &[[f64; 3]],
    path: &[[f64; 3]],
    dt_secs: f64,
    step: usize,
) -> Vec<f64> {
    let step_count = check_shapes(model, goals, path);
    assert!(
        step < step_count,
        "P(G | ξ_0→t) is defined for t < T = {step_count}, got t = {step}"
    );
    let start_costs = start_costs(goals, path[0], step_count as f64 * dt_secs);
    posterior(
        model,
        goals,
        &start_costs,
        path[step],
        (step_count - step) as f64 * dt_secs,
    )
}

/// P(G | ξ_{0→t}) for t = 0..T−1; shape T × (number of goals), row t summing to 1.
///
/// # Panics
/// As [`goal_probabilities`].
pub fn goal_probability_series(
    model: &ObserverModel,
    goals: &[[f64; 3]],
    path: &[[f64; 3]],
    dt_secs: f64,
) -> Vec<Vec<f64>> {
    let step_count = check_shapes(model, goals, path);
    let start_costs = start_costs(goals, path[0], step_count as f64 * dt_secs);
    (0..step_count)
        .map(|step| {
            posterior(
                model,
                goals,
                &start_costs,
                path[step],
                (step_count - step) as f64 * dt_secs,
            )
        })
        .collect()
}

/// ‖a − b‖².
pub(crate) fn squared_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|axis| (a[axis] - b[axis]).powi(2)).sum()
}

/// Asserts the shapes every observer function needs; returns T.
fn check_shapes(model: &ObserverModel, goals: &[[f64; 3]], path: &[[f64; 3]]) -> usize {
    assert!(path.len() >= 2, "a path needs at least 2 waypoints");
    assert!(!goals.is_empty(), "the observer needs at least one goal");
    assert_eq!(
        model.priors.len(),
        goals.len(),
        "the observer needs one prior per goal"
    );
    path.len() - 1
}

/// V_G(x_0, 0) for every goal.
fn start_costs(goals: &[[f64; 3]], start: [f64; 3], duration_secs: f64) -> Vec<f64> {
    goals
        .iter()
        .map(|goal| cost_to_go(*goal, start, duration_secs))
        .collect()
}

/// Normalized exp(λ (V_G(x_0, 0) − V_G(x, t))) P(G), through log-sum-exp.
fn posterior(
    model: &ObserverModel,
    goals: &[[f64; 3]],
    start_costs: &[f64],
    position: [f64; 3],
    time_remaining_secs: f64,
) -> Vec<f64> {
    let log_weights: Vec<f64> = goals
        .iter()
        .zip(start_costs)
        .zip(&model.priors)
        .map(|((goal, start_cost), prior)| {
            let cost = cost_to_go(*goal, position, time_remaining_secs);
            prior.ln() + model.rationality * (start_cost - cost)
        })
        .collect();
    let largest = log_weights
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log_weights.iter().map(|w| (w - largest).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::legibility::functional::straight_line_path;

    /// Start at the origin, goals 20 cm apart, both 0.51 m away: the geometry of
    /// [`DEFAULT_RATIONALITY`]'s doc comment.
    const START: [f64; 3] = [0.0, 0.0, 0.0];
    const LEFT: [f64; 3] = [0.5, 0.1, 0.0];
    const RIGHT: [f64; 3] = [0.5, -0.1, 0.0];

    fn left_right() -> Vec<[f64; 3]> {
        vec![LEFT, RIGHT]
    }

    #[test]
    fn probabilities_sum_to_one_and_start_at_the_prior() {
        let model = ObserverModel {
            rationality: DEFAULT_RATIONALITY,
            priors: vec![0.2, 0.5, 0.3],
        };
        let goals = [LEFT, RIGHT, [0.4, 0.0, 0.2]];
        let path: Vec<[f64; 3]> = (0..=20)
            .map(|t| {
                let s = t as f64 / 20.0;
                [0.45 * s, 0.15 * (3.0 * s).sin(), 0.1 * s * s]
            })
            .collect();
        let series = goal_probability_series(&model, &goals, &path, 0.1);
        assert_eq!(series.len(), 20);
        for row in &series {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(row.iter().all(|p| (0.0..=1.0).contains(p)));
        }
        for (p, prior) in series[0].iter().zip([0.2, 0.5, 0.3]) {
            assert!((p - prior).abs() < 1e-12);
        }
        assert_eq!(goal_probabilities(&model, &goals, &path, 0.1, 7), series[7]);
    }

    #[test]
    fn straight_path_at_the_target_becomes_certain() {
        let model = ObserverModel::uniform(2);
        let path = straight_line_path(START, LEFT, 100);
        let series = goal_probability_series(&model, &left_right(), &path, 0.02);
        let target: Vec<f64> = series.iter().map(|row| row[0]).collect();
        assert!((target[0] - 0.5).abs() < 1e-12);
        // Strictly increasing until it rounds to 1 (log-odds 48.5 at t = 97).
        assert!(
            target
                .windows(2)
                .all(|pair| pair[1] > pair[0] || pair[1] == 1.0)
        );
        assert!(target[90] < 1.0);
        assert!(target[99] > 1.0 - 1e-12);
    }

    #[test]
    fn default_rationality_is_decisive_by_sixty_percent() {
        // D = 100 · 0.02 s = 2 s; log-odds at s = 0.6 are 150 · 0.6 · 0.04 / (2 · 2 · 0.4) = 2.25,
        // P = 1 / (1 + e^-2.25) = 0.9047; at s = 0.5 they are 1.5, P = 0.8176.
        let model = ObserverModel::uniform(2);
        let path = straight_line_path(START, LEFT, 100);
        let at = |step| goal_probabilities(&model, &left_right(), &path, 0.02, step)[0];
        assert!((at(60) - 1.0 / (1.0 + (-2.25f64).exp())).abs() < 1e-12);
        assert!(at(60) >= 0.9);
        assert!((at(50) - 1.0 / (1.0 + (-1.5f64).exp())).abs() < 1e-12);
        assert!(at(50) < 0.9);
    }

    #[test]
    fn swapping_goals_swaps_probabilities() {
        let model = ObserverModel {
            rationality: 40.0,
            priors: vec![0.5, 0.5],
        };
        let path: Vec<[f64; 3]> = (0..=10)
            .map(|t| [0.05 * t as f64, 0.01 * t as f64, 0.0])
            .collect();
        let forward = goal_probability_series(&model, &[LEFT, RIGHT], &path, 0.2);
        let swapped = goal_probability_series(&model, &[RIGHT, LEFT], &path, 0.2);
        for (a, b) in forward.iter().zip(&swapped) {
            assert!((a[0] - b[1]).abs() < 1e-15 && (a[1] - b[0]).abs() < 1e-15);
        }
        assert!(forward[9][0] > 0.9);
    }

    #[test]
    fn log_sum_exp_survives_huge_costs() {
        // V_G near the end of a 1 ms-step path is ~1e4; exp of λ V alone would overflow.
        let model = ObserverModel::uniform(2);
        let path = straight_line_path(START, [2.0, 3.0, 0.0], 10);
        let row = goal_probabilities(&model, &left_right(), &path, 0.001, 9);
        assert!(row.iter().all(|p| p.is_finite()));
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn validate_reports_bad_settings() {
        let mut model = ObserverModel::uniform(2);
        assert_eq!(model.validate(2), Ok(()));
        assert_eq!(
            model.validate(3),
            Err(ObserverError::PriorCount {
                expected: 3,
                found: 2
            })
        );
        model.priors[1] = 0.0;
        assert_eq!(
            model.validate(2),
            Err(ObserverError::Prior {
                index: 1,
                value: 0.0
            })
        );
        model.rationality = f64::NAN;
        assert!(matches!(
            model.validate(2),
            Err(ObserverError::Rationality(_))
        ));
    }
}
