//! Whether a recorded demo did its task, judged from its own arrays (so the same judgement
//! applies to any dataset): the target block lifted, held up to the end, the others left alone.

use super::{Target, positions};
use crate::engine::Demonstration;

/// Thresholds of a kept demo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// The target must rise at least this far above its start (m) — the scene's success.
    pub lift_m: f64,
    /// ... no later than this control step (t_max).
    pub max_lift_step: usize,
    /// Every other block may move at most this far from its start (m).
    pub other_block_shift_m: f64,
}

impl Criteria {
    /// The study's success rule: `scene.lift_m` within `scene.t_max_s`, the other block within
    /// `demos.other_block_shift_m`.
    pub fn of(study: &crate::settings::Study) -> Self {
        Self {
            lift_m: study.scene.lift_m,
            max_lift_step: study.scene.max_steps(),
            other_block_shift_m: study.demos.other_block_shift_m,
        }
    }
}

/// Why a demo was dropped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// The target never rose `lift_m`: the highest it got (m).
    NotLifted { highest_m: f64 },
    /// Lifted, but too late (control step of the lift).
    TooLate { lift_step: usize },
    /// Lifted, then dropped: its height above the start at the end (m).
    Dropped { final_m: f64 },
    /// Another block was pushed this far (m).
    OtherBlockMoved { shift_m: f64 },
}

impl Failure {
    /// A short name, for counting failures by kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Failure::NotLifted { .. } => "not lifted",
            Failure::TooLate { .. } => "lifted too late",
            Failure::Dropped { .. } => "dropped",
            Failure::OtherBlockMoved { .. } => "other block moved",
        }
    }
}

/// Judges `demo` reaching for `target`: `Ok(lift step)` — the first control step at which the
/// target is `lift_m` above its start — or why it failed.
pub fn judge(demo: &Demonstration, target: Target, criteria: &Criteria) -> Result<usize, Failure> {
    let rows: Vec<Vec<[f64; 3]>> = demo.objects.iter().map(|row| positions(row)).collect();
    let first = &rows[0];
    let rise = |row: &Vec<[f64; 3]>| row[target.index()][2] - first[target.index()][2];
    let shift = rows
        .iter()
        .flat_map(|row| {
            (0..row.len())
                .filter(|&block| block != target.index())
                .map(move |block| {
                    let (now, then) = (row[block], first[block]);
                    (0..3)
                        .map(|i| (now[i] - then[i]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
        })
        .fold(0.0, f64::max);
    if shift > criteria.other_block_shift_m {
        return Err(Failure::OtherBlockMoved { shift_m: shift });
    }
    let Some(lift_step) = rows.iter().position(|row| rise(row) >= criteria.lift_m) else {
        let highest_m = rows.iter().map(rise).fold(f64::MIN, f64::max);
        return Err(Failure::NotLifted { highest_m });
    };
    if lift_step > criteria.max_lift_step {
        return Err(Failure::TooLate { lift_step });
    }
    let final_m = rise(rows.last().expect("a demo has a first row"));
    if final_m < criteria.lift_m {
        return Err(Failure::Dropped { final_m });
    }
    Ok(lift_step)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A demo whose left block follows `left_z` and whose right block sits at x = `right_x`.
    fn demo(left_z: &[f64], right_x: &[f64]) -> Demonstration {
        let objects: Vec<Vec<f64>> = left_z
            .iter()
            .zip(right_x)
            .map(|(&z, &x)| vec![0.55, 0.1, z, x, -0.1, 0.025])
            .collect();
        let steps = objects.len();
        Demonstration {
            target: "block_left".into(),
            mode: None,
            ee_position: vec![[0.0; 3]; steps],
            gripper_opening: vec![0.08; steps],
            objects,
            actions: vec![vec![0.0; 4]; steps],
            goal: None,
        }
    }

    const CRITERIA: Criteria = Criteria {
        lift_m: 0.04,
        max_lift_step: 3,
        other_block_shift_m: 0.01,
    };

    #[test]
    fn the_lift_step_is_the_first_step_four_centimetres_up() {
        let still = [0.55; 5];
        let lifted = demo(&[0.025, 0.03, 0.066, 0.08, 0.09], &still);
        // 0.066 − 0.025 = 0.041 ≥ 0.04 first at step 2.
        assert_eq!(judge(&lifted, Target(0), &CRITERIA), Ok(2));
        let low = demo(&[0.025, 0.03, 0.06, 0.064, 0.05], &still);
        assert!(matches!(
            judge(&low, Target(0), &CRITERIA),
            Err(Failure::NotLifted { highest_m }) if (highest_m - 0.039).abs() < 1e-12
        ));
        let dropped = demo(&[0.025, 0.07, 0.08, 0.04, 0.03], &still);
        assert!(matches!(
            judge(&dropped, Target(0), &CRITERIA),
            Err(Failure::Dropped { .. })
        ));
        let late = demo(&[0.025, 0.025, 0.025, 0.025, 0.07], &still);
        assert_eq!(
            judge(&late, Target(0), &CRITERIA),
            Err(Failure::TooLate { lift_step: 4 })
        );
    }

    #[test]
    fn pushing_the_other_block_more_than_a_centimetre_fails() {
        let lift = [0.025, 0.03, 0.066, 0.08, 0.09];
        let nudged = demo(&lift, &[0.55, 0.55, 0.559, 0.559, 0.559]);
        assert_eq!(judge(&nudged, Target(0), &CRITERIA), Ok(2));
        let pushed = demo(&lift, &[0.55, 0.55, 0.58, 0.58, 0.58]);
        assert!(matches!(
            judge(&pushed, Target(0), &CRITERIA),
            Err(Failure::OtherBlockMoved { shift_m }) if (shift_m - 0.03).abs() < 1e-12
        ));
    }
}
