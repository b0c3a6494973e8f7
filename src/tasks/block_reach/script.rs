//! The scripted demonstrator: the actions of one demo, from its start observation.
//!
//! A demo is five motions, each timed by a minimum-jerk profile, one action per control step:
//!
//! 1. **transit** from the start x₀ to the pre-grasp pose x₁ above the target block, along
//!    `x(u) = x₀ + u (x₁ − x₀) + b(u) (ℓ n + r ẑ)`, where n is the unit vector across the
//!    straight line in the table plane pointing away from the other block (g⁻, the nearest), ℓ and r the mode's
//!    sideways and upward via-point offsets, and `b(u) = sin(π u^κ)` a bump that peaks at the
//!    via-point's fraction u_v (κ = ln ½ / ln u_v) and vanishes at both ends; plus correlated
//!    noise faded in and out by sin(π k / K);
//! 2. **descend** straight down to the grasp pose;
//! 3. **close** the gripper, holding still;
//! 4. **lift**;
//! 5. **hold** the block up.
//!
//! Because n and ẑ are orthogonal to the straight line's projection on the table, the progress
//! along that line at parameter u is exactly u: the via-point offset at mid-way is b(½)·ℓ.

use rand::Rng;

use super::{Mode, Target, opposing};
use crate::demos::noise::correlated_noise;
use crate::demos::timing::{minimum_jerk_steps, steps_of, via_bump};
use crate::demos::{lerp, uniform};
use crate::engine::{Action, Vec3, action};
use crate::settings::DemoSettings;

/// Gripper commands (robomimic's convention).
pub const GRIPPER_OPEN: f64 = -1.0;
pub const GRIPPER_CLOSED: f64 = 1.0;

/// Where a demo starts: the end effector and every block, as observed at reset.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    pub ee_position: Vec3,
    pub blocks: Vec<Vec3>,
}

/// The random draws that shape one transit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transit {
    /// Transit duration, in control steps.
    pub steps: usize,
    /// u_v, where the via-point lies along the transit.
    pub via_fraction: f64,
    /// ℓ, sideways offset of the via-point, positive away from the other block (m).
    pub lateral_m: f64,
    /// r, upward offset of the via-point (m).
    pub raise_m: f64,
}

impl Transit {
    /// Draws the transit of `mode` from the settings' ranges.
    pub fn draw(mode: Mode, settings: &DemoSettings, control_dt: f64, rng: &mut impl Rng) -> Self {
        let mode_settings = mode.settings(&settings.modes);
        let duration = uniform(settings.transit_s, rng);
        Self {
            steps: steps_of(duration, control_dt),
            via_fraction: uniform(settings.via_fraction, rng),
            lateral_m: uniform(mode_settings.lateral_m, rng),
            raise_m: uniform(mode_settings.raise_m, rng),
        }
    }

    /// b(u) = sin(π u^κ), with κ = ln ½ / ln u_v so that b(u_v) = 1 ([`via_bump`]).
    pub fn bump(&self, u: f64) -> f64 {
        via_bump(u, self.via_fraction)
    }
}

/// The actions `(T, 4)` of one demo: end-effector target (m) and gripper command per control
/// step. Draws the transit, then the noise, from `rng`.
pub fn script(
    target: Target,
    mode: Mode,
    start: &Start,
    settings: &DemoSettings,
    control_dt: f64,
    rng: &mut impl Rng,
) -> Vec<Action> {
    let transit = Transit::draw(mode, settings, control_dt, rng);
    let noise = correlated_noise(
        transit.steps,
        control_dt,
        settings.noise_m,
        settings.noise_time_s,
        rng,
    );
    let block = start.blocks[target.index()];
    let pregrasp = [block[0], block[1], block[2] + settings.pregrasp_height_m];
    let across = away_from(
        start.ee_position,
        block,
        start.blocks[opposing(target, &start.blocks).index()],
    );

    let mut actions = Vec::new();
    let mut act = |position: Vec3, gripper: f64| actions.push(action(position, gripper, None));
    for (k, u) in minimum_jerk_steps(transit.steps).enumerate() {
        let fade = (std::f64::consts::PI * (k + 1) as f64 / transit.steps as f64).sin();
        let offset = transit.bump(u);
        let point: Vec3 = std::array::from_fn(|axis| {
            let up = if axis == 2 { transit.raise_m } else { 0.0 };
            start.ee_position[axis]
                + u * (pregrasp[axis] - start.ee_position[axis])
                + offset * (transit.lateral_m * across[axis] + up)
                + fade * noise[k][axis]
        });
        act(point, GRIPPER_OPEN);
    }
    actions.extend(grasp_and_lift(block, settings, control_dt));
    actions
}

/// The actions `(T, 4)` that follow the reach, for demos and the oracle alike: from the
/// pre-grasp pose above `block` descend to the grasp pose, close, lift, hold.
pub fn grasp_and_lift(block: Vec3, settings: &DemoSettings, control_dt: f64) -> Vec<Action> {
    let above = |height: f64| [block[0], block[1], block[2] + height];
    let pregrasp = above(settings.pregrasp_height_m);
    let grasp = above(settings.grasp_height_m);
    let lifted = above(settings.grasp_height_m + settings.lift_height_m);
    let mut actions = Vec::new();
    let mut act = |position: Vec3, gripper: f64| actions.push(action(position, gripper, None));
    for u in minimum_jerk_steps(steps_of(settings.descend_s, control_dt)) {
        act(lerp(pregrasp, grasp, u), GRIPPER_OPEN);
    }
    for _ in 0..steps_of(settings.close_s, control_dt) {
        act(grasp, GRIPPER_CLOSED);
    }
    for u in minimum_jerk_steps(steps_of(settings.lift_s, control_dt)) {
        act(lerp(grasp, lifted, u), GRIPPER_CLOSED);
    }
    for _ in 0..(settings.hold_s / control_dt).round() as usize {
        act(lifted, GRIPPER_CLOSED);
    }
    actions
}

/// n: the unit vector in the table plane across the line from `start` to `target`, on the
/// side away from `other` (z = 0).
pub fn away_from(start: Vec3, target: Vec3, other: Vec3) -> Vec3 {
    let (dx, dy) = (target[0] - start[0], target[1] - start[1]);
    let length = dx.hypot(dy);
    let normal = [-dy / length, dx / length, 0.0];
    let side = normal[0] * (target[0] - other[0]) + normal[1] * (target[1] - other[1]);
    if side >= 0.0 {
        normal
    } else {
        normal.map(|value| -value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The scene's nominal start: end effector at home, blocks at y = ±0.10.
    fn start() -> Start {
        Start {
            ee_position: [0.307, 0.0, 0.487],
            blocks: vec![[0.55, 0.10, 0.025], [0.55, -0.10, 0.025]],
        }
    }

    #[test]
    fn the_bump_peaks_at_the_via_point_and_vanishes_at_the_ends() {
        for via_fraction in [0.35, 0.5, 0.65] {
            let transit = Transit {
                steps: 40,
                via_fraction,
                lateral_m: 0.1,
                raise_m: 0.0,
            };
            assert!((transit.bump(via_fraction) - 1.0).abs() < 1e-12);
            assert!(transit.bump(0.0).abs() < 1e-12 && transit.bump(1.0).abs() < 1e-12);
            // At mid-way at least sin(π · 0.5^κ) with κ = ln ½ / ln 0.65 = 1.609: 0.8572.
            assert!(transit.bump(0.5) > 0.857, "{}", transit.bump(0.5));
        }
    }

    #[test]
    fn across_points_away_from_the_other_block() {
        let s = start();
        let left = away_from(s.ee_position, s.blocks[0], s.blocks[1]);
        let right = away_from(s.ee_position, s.blocks[1], s.blocks[0]);
        assert!(left[1] > 0.9 && right[1] < -0.9, "{left:?} {right:?}");
        assert!((left[0].hypot(left[1]) - 1.0).abs() < 1e-12);
        // Perpendicular to the straight line (0.243, 0.1) in the plane.
        assert!((left[0] * 0.243 + left[1] * 0.1).abs() < 1e-12);
    }

    #[test]
    fn a_script_reaches_grasps_and_lifts_its_target() {
        let settings = DemoSettings::default();
        let dt = 0.05;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let actions = script(Target(1), Mode::Wide, &start(), &settings, dt, &mut rng);
        // transit 32..60 + descend 20 + close 12 + lift 20 + hold 6 steps
        assert!((90..=118).contains(&actions.len()), "{}", actions.len());
        let gripper: Vec<f64> = actions.iter().map(|a| a[3]).collect();
        let closing = gripper.iter().position(|&g| g == GRIPPER_CLOSED).unwrap();
        assert!(gripper[..closing].iter().all(|&g| g == GRIPPER_OPEN));
        assert!(gripper[closing..].iter().all(|&g| g == GRIPPER_CLOSED));
        // Closes at the grasp pose: on the right block's centre.
        let grasp = &actions[closing];
        assert!((grasp[0] - 0.55).abs() < 1e-12 && (grasp[1] + 0.10).abs() < 1e-12);
        assert!((grasp[2] - 0.025).abs() < 1e-12);
        let last = actions.last().unwrap();
        assert!((last[2] - (0.025 + settings.lift_height_m)).abs() < 1e-12);
        // The wide swing goes to −y, away from the left block, by 0.14–0.24 m at its peak.
        let lowest_y = actions.iter().map(|a| a[1]).fold(f64::MAX, f64::min);
        assert!(lowest_y < -0.10 - 0.08, "{lowest_y}");
        // Consecutive targets stay within the controller's 4 cm per step.
        let largest_step = actions
            .windows(2)
            .map(|w| {
                (0..3)
                    .map(|i| (w[1][i] - w[0][i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max);
        assert!(largest_step < 0.04, "{largest_step}");
    }

    #[test]
    fn the_same_generator_gives_the_same_script() {
        let settings = DemoSettings::default();
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            script(
                Target(0),
                Mode::HighArc,
                &start(),
                &settings,
                0.05,
                &mut rng,
            )
        };
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
    }
}
