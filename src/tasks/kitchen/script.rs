//! The kitchen's scripted demonstrator: the actions of one demo doing its objects in order,
//! from its start observation.
//!
//! For each object, six motions, each timed by a minimum-jerk profile:
//!
//! 1. **transit** (skipped when already there) from where the last one ended to above the object's handle at
//!    `kitchen.transit_height_m`, along the straight line plus `b(u) r ẑ` (a via-point raised
//!    by r at fraction u_v, `b(u) = sin(π u^κ)` as block reach's) and correlated noise faded
//!    in and out;
//! 2. **descend** to the grasp point: the handle at `kitchen.grasp_height_m` (the kettle: its
//!    centre);
//! 3. **close** the gripper, holding still;
//! 4. **drag** the handle along its joint's path from its start to the goal plus
//!    `drag_overshoot` (the joint's range stops it), the path being where the scene puts the
//!    handle at each joint position (`MujocoSim::handle_path`); the kettle is instead
//!    **lifted** by `carry_height_m`, **carried** above its goal and **put down** there;
//! 5. **release**: open, holding still;
//! 6. **rise** back to the transit height.
//!
//! Every motion takes at least as many control steps as keep its peak speed under
//! [`MAX_STEP_M`] a step (the controller moves at most 4 cm a step).

use rand::Rng;

use super::settings::Approach;
use super::{Kitchen, KitchenObject};
use crate::demos::noise::correlated_noise;
use crate::demos::timing::{MINIMUM_JERK_PEAK_SPEED, minimum_jerk_steps, steps_of, via_bump};
use crate::demos::{lerp, uniform};
use crate::engine::{Action, EngineError, Vec3};
use crate::settings::Study;

/// Gripper commands (robomimic's convention).
pub const GRIPPER_OPEN: f64 = -1.0;
pub const GRIPPER_CLOSED: f64 = 1.0;

/// The largest displacement a motion asks of one control step at its peak (m).
pub const MAX_STEP_M: f64 = 0.03;

/// A transit shorter than this is skipped (m).
pub const SKIPPED_TRANSIT_M: f64 = 1e-3;

/// Where a demo starts, as observed at reset.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    pub ee_position: Vec3,
    /// The observation's object part.
    pub objects: Vec<f64>,
}

/// Where each joint object's handle lies at the given joint positions (object index,
/// positions → world points), as the simulator puts it; for a free object, one point: where
/// its handle sits from the body's origin (world axes, at home).
pub type HandlePath<'a> = dyn FnMut(usize, &[f64]) -> Result<Vec<Vec3>, EngineError> + 'a;

/// The actions `(T, D_a)` of a demo doing the objects `order` (indices in sequence order) one
/// after the other. Draws every duration, via-point and the noise from `rng`.
pub fn script(
    kitchen: &Kitchen,
    order: &[usize],
    start: &Start,
    study: &Study,
    handle_path: &mut HandlePath<'_>,
    rng: &mut impl Rng,
) -> Result<Vec<Action>, EngineError> {
    if kitchen.settings().approach == Approach::Front {
        return script_front(kitchen, order, start, study, handle_path, rng);
    }
    let settings = kitchen.settings();
    let demos = &study.demos;
    let dt = study.scene.control_dt();
    let mut actions = Vec::new();
    let mut at = start.ee_position;
    for &index in order {
        let object = &kitchen.objects()[index];
        let grasp = grasp_point(object, index, start, settings.grasp_height_m, handle_path)?;
        let above = [grasp[0], grasp[1], settings.transit_height_m];

        // 1. transit, raised at its via-point, with noise (none when already above it: the
        // oracle's optimized reach ends there).
        if distance(at, above) > SKIPPED_TRANSIT_M {
            let steps = steps_for(uniform(demos.transit_s, rng), distance(at, above), dt);
            for (_, point) in transit(at, above, steps, study, settings, rng) {
                push(kitchen, &mut actions, point, GRIPPER_OPEN);
            }
        }
        // 2. descend, 3. close.
        let mut end = move_to(
            kitchen,
            &mut actions,
            above,
            grasp,
            demos.descend_s,
            dt,
            GRIPPER_OPEN,
        );
        for _ in 0..steps_for(demos.close_s, 0.0, dt) {
            push(kitchen, &mut actions, grasp, GRIPPER_CLOSED);
        }
        // 4. drag the handle, or carry the kettle.
        if object.free {
            let goal = [object.goal[0], object.goal[1], object.goal[2]];
            let lifted = [grasp[0], grasp[1], grasp[2] + settings.carry_height_m];
            let carried = [goal[0], goal[1], lifted[2]];
            let put = [goal[0], goal[1], goal[2] + 0.005];
            end = move_to(
                kitchen,
                &mut actions,
                end,
                lifted,
                demos.descend_s,
                dt,
                GRIPPER_CLOSED,
            );
            let carry = uniform(settings.carry_s, rng);
            end = move_to(
                kitchen,
                &mut actions,
                end,
                carried,
                carry,
                dt,
                GRIPPER_CLOSED,
            );
            end = move_to(
                kitchen,
                &mut actions,
                end,
                put,
                demos.descend_s,
                dt,
                GRIPPER_CLOSED,
            );
        } else {
            let from = object.state(&start.objects)[0];
            let to = object.goal[0] * (1.0 + settings.drag_overshoot);
            let duration = uniform(settings.drag_s, rng);
            // The arc's length is at most the chord's π/2 times; timed on that bound.
            let ends = handle_path(index, &[from, to])?;
            let steps = steps_for(duration, distance(ends[0], ends[1]) * 1.6, dt);
            let positions: Vec<f64> = minimum_jerk_steps(steps)
                .map(|u| from + u * (to - from))
                .collect();
            let lift = grasp[2] - ends[0][2];
            for point in handle_path(index, &positions)? {
                end = [point[0], point[1], point[2] + lift];
                push(kitchen, &mut actions, end, GRIPPER_CLOSED);
            }
        }
        // 5. release, 6. rise.
        for _ in 0..steps_for(settings.release_s, 0.0, dt) {
            push(kitchen, &mut actions, end, GRIPPER_OPEN);
        }
        let risen = [end[0], end[1], settings.transit_height_m];
        at = move_to(
            kitchen,
            &mut actions,
            end,
            risen,
            settings.rise_s,
            dt,
            GRIPPER_OPEN,
        );
    }
    Ok(actions)
}

/// A transit of `steps` control steps from `from` to `to`, as both approaches make it: along
/// the straight line on a minimum-jerk profile, plus `b(u) r ẑ` (a via-point at fraction u_v
/// raised by r, both drawn from `rng` in that order) and correlated noise (drawn next) faded in
/// and out. Returns (u, point) per step.
fn transit(
    from: Vec3,
    to: Vec3,
    steps: usize,
    study: &Study,
    settings: &super::KitchenSettings,
    rng: &mut impl Rng,
) -> Vec<(f64, Vec3)> {
    let demos = &study.demos;
    let dt = study.scene.control_dt();
    let via_fraction = uniform(demos.via_fraction, rng);
    let raise = uniform(settings.raise_m, rng);
    let noise = correlated_noise(steps, dt, demos.noise_m, demos.noise_time_s, rng);
    minimum_jerk_steps(steps)
        .enumerate()
        .map(|(k, u)| {
            let fade = (std::f64::consts::PI * (k + 1) as f64 / steps as f64).sin();
            let bump = via_bump(u, via_fraction);
            let mut point = lerp(from, to, u);
            point[2] += bump * raise;
            for axis in 0..3 {
                point[axis] += fade * noise[k][axis];
            }
            (u, point)
        })
        .collect()
}

/// The direction a front approach moves in onto a handle: +y, toward Franka Kitchen's wall.
pub const FRONT: Vec3 = [0.0, 1.0, 0.0];

/// `kitchen.approach = "front"` (Franka Kitchen): for each object, the same six motions with
/// the gripper coming at the handle along [`FRONT`] instead of down, wherever the handle is:
///
/// 1. **transit** (as above, raised and noisy) to `standoff_m` in front of the grasp point,
///    the wrist turning from where it was to the object's `wrist`;
/// 2. **approach** along +y to the grasp point: the handle's centre plus the object's
///    `grasp_offset_m` along +y (the kettle: its handle, where it sits on the body at the
///    start);
/// 3. **close**; 4. **drag** the handle along its path to the goal plus the object's overshoot
///    (the dragged joint: the handle body's), or lift the kettle by `carry_height_m`, carry
///    its handle above where it is at the goal and set it down; an object with `push_lead`
///    is pushed instead, the fingers closed from the approach on and following the handle's
///    path that far behind it;
/// 5. **release**; 6. **back off** `standoff_m` along −y.
///
/// Motions are paced by `kitchen.max_step_m` (default [`MAX_STEP_M`]).
fn script_front(
    kitchen: &Kitchen,
    order: &[usize],
    start: &Start,
    study: &Study,
    handle_path: &mut HandlePath<'_>,
    rng: &mut impl Rng,
) -> Result<Vec<Action>, EngineError> {
    let settings = kitchen.settings();
    let demos = &study.demos;
    let dt = study.scene.control_dt();
    let standoff = settings
        .standoff_m
        .expect("validated: a front approach has standoff_m");
    let pace = settings.max_step_m.unwrap_or(MAX_STEP_M);
    let steps_for = |duration: f64, distance: f64| paced_steps(duration, distance, dt, pace);
    let along = |point: Vec3, distance: f64| -> Vec3 {
        std::array::from_fn(|axis| point[axis] + distance * FRONT[axis])
    };
    let mut actions = Vec::new();
    let mut at = start.ee_position;
    let mut wrist = 0.0;
    for &index in order {
        let object = &kitchen.objects()[index];
        let state = object.state(&start.objects);
        // A pushed handle: the closed fingers follow its path `lead` behind it.
        let pushed = !object.free && object.push_lead != 0.0;
        let (from, to) = (
            state[object.dragged],
            object.goal[object.dragged] * (1.0 + object.overshoot),
        );
        let lead = if pushed {
            object.push_lead * (to - from).signum()
        } else {
            0.0
        };
        let handle = if object.free {
            let offset = handle_path(index, &[])?[0];
            std::array::from_fn(|axis| state[axis] + offset[axis])
        } else {
            handle_path(index, &[from - lead])?[0]
        };
        let grasp = along(handle, object.grasp_offset_m);
        let front = along(grasp, -standoff);
        let closing = if pushed { GRIPPER_CLOSED } else { GRIPPER_OPEN };

        // 1. transit, the wrist turning.
        if distance(at, front) > SKIPPED_TRANSIT_M || wrist != object.wrist {
            let steps = steps_for(uniform(demos.transit_s, rng), distance(at, front));
            for (u, point) in transit(at, front, steps, study, settings, rng) {
                let turned = wrist + u * (object.wrist - wrist);
                actions.push(kitchen.action(point, GRIPPER_OPEN, turned));
            }
        }
        wrist = object.wrist;
        let moving = |actions: &mut Vec<Action>, from: Vec3, to: Vec3, s: f64, g: f64| {
            for u in minimum_jerk_steps(steps_for(s, distance(from, to))) {
                actions.push(kitchen.action(lerp(from, to, u), g, wrist));
            }
            to
        };
        let hold = |actions: &mut Vec<Action>, point: Vec3, s: f64, g: f64| {
            for _ in 0..steps_for(s, 0.0) {
                actions.push(kitchen.action(point, g, wrist));
            }
        };
        // 2. approach (closed already for a push), 3. close.
        let mut end = moving(&mut actions, front, grasp, demos.descend_s, closing);
        hold(&mut actions, grasp, demos.close_s, GRIPPER_CLOSED);
        // 4. drag or push the handle, or carry the kettle by it.
        if object.free {
            let offset: Vec3 = std::array::from_fn(|axis| grasp[axis] - state[axis]);
            let put: Vec3 = std::array::from_fn(|axis| object.goal[axis] + offset[axis]);
            let lifted: Vec3 = [grasp[0], grasp[1], grasp[2] + settings.carry_height_m];
            let carried: Vec3 = [put[0], put[1], put[2] + settings.carry_height_m];
            end = moving(&mut actions, end, lifted, demos.descend_s, GRIPPER_CLOSED);
            let carry = uniform(settings.carry_s, rng);
            end = moving(&mut actions, end, carried, carry, GRIPPER_CLOSED);
            end = moving(&mut actions, end, put, demos.descend_s, GRIPPER_CLOSED);
        } else {
            let duration = uniform(settings.drag_s, rng);
            let ends = handle_path(index, &[from, to])?;
            let steps = steps_for(duration, distance(ends[0], ends[1]) * 1.6);
            let positions: Vec<f64> = minimum_jerk_steps(steps)
                .map(|u| from + u * (to - from) - lead)
                .collect();
            for point in handle_path(index, &positions)? {
                end = along(point, object.grasp_offset_m);
                actions.push(kitchen.action(end, GRIPPER_CLOSED, wrist));
            }
        }
        // 5. release (a push stays closed), 6. back off.
        let releasing = if pushed { GRIPPER_CLOSED } else { GRIPPER_OPEN };
        hold(&mut actions, end, settings.release_s, releasing);
        at = moving(
            &mut actions,
            end,
            along(end, -standoff),
            settings.rise_s,
            releasing,
        );
    }
    Ok(actions)
}

/// Where the gripper closes on `object`: its handle at the start, at the grasp height; the
/// kettle at its centre.
pub(super) fn grasp_point(
    object: &KitchenObject,
    index: usize,
    start: &Start,
    grasp_height_m: f64,
    handle_path: &mut HandlePath<'_>,
) -> Result<Vec3, EngineError> {
    let state = object.state(&start.objects);
    if object.free {
        return Ok([state[0], state[1], state[2]]);
    }
    let handle = handle_path(index, &[state[0]])?[0];
    Ok([handle[0], handle[1], grasp_height_m])
}

/// A minimum-jerk motion from `from` to `to` over `duration_s` (longer if the distance needs
/// it); returns where it ends.
fn move_to(
    kitchen: &Kitchen,
    actions: &mut Vec<Action>,
    from: Vec3,
    to: Vec3,
    duration_s: f64,
    dt: f64,
    gripper: f64,
) -> Vec3 {
    for u in minimum_jerk_steps(steps_for(duration_s, distance(from, to), dt)) {
        push(kitchen, actions, lerp(from, to, u), gripper);
    }
    to
}

/// Control steps for a motion of `duration_s` covering `distance_m`: at least one, and at
/// least enough that a minimum-jerk profile's peak step stays under [`MAX_STEP_M`].
pub fn steps_for(duration_s: f64, distance_m: f64, dt: f64) -> usize {
    paced_steps(duration_s, distance_m, dt, MAX_STEP_M)
}

/// [`steps_for`] with the peak step `max_step_m` instead of [`MAX_STEP_M`].
fn paced_steps(duration_s: f64, distance_m: f64, dt: f64, max_step_m: f64) -> usize {
    let paced = (distance_m * MINIMUM_JERK_PEAK_SPEED / max_step_m).ceil() as usize;
    steps_of(duration_s, dt).max(paced)
}

fn push(kitchen: &Kitchen, actions: &mut Vec<Action>, point: Vec3, gripper: f64) {
    actions.push(kitchen.action(point, gripper, 0.0));
}

fn distance(a: Vec3, b: Vec3) -> f64 {
    crate::legibility::observer::squared_distance(a, b).sqrt()
}
