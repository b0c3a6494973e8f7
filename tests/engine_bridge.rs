//! The engine bridge on the block-reach scene: both engines through pyo3, numbers asserted.
//! (The physics itself — controller settling, grasp and lift — is asserted in
//! `python/test_mujoco_sim.py`, next to the controller.)

use std::path::{Path, PathBuf};

use legible::engine::{DrakeArm, EngineError, Joints, MjcfError, MujocoSim, SceneObject, action};
use legible::scene::{compare_engines, random_configurations};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

mod common;
use common::{block_reach_objects, block_reach_scene};

#[test]
fn drake_and_mujoco_agree_on_kinematics_to_1e_9() {
    let drake = DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap();
    let mujoco = MujocoSim::load(
        &block_reach_scene(),
        &SceneObject::bodies(&block_reach_objects()),
        1,
        20.0,
        0.0,
    )
    .unwrap();
    let agreement = compare_engines(&drake, &mujoco, 100, 7).unwrap();
    assert_eq!(agreement.configurations, 100);
    // DESIGN.md's target, not a rounding bound: two engines' chains of seven transforms are
    // some hundred operations on values ≤ 1 m (about 1e-14 m); 1e-9 leaves the room of the
    // scene's printed digits, and a link offset that differs by more than that fails it.
    assert!(agreement.max_position_error <= 1e-9, "{agreement:?}");
    assert!(agreement.max_jacobian_error <= 1e-9, "{agreement:?}");
}

fn configurations(drake: &DrakeArm, count: usize, seed: u64) -> Vec<Joints> {
    let (lower, upper) = drake.joint_limits().unwrap();
    random_configurations(&lower, &upper, count, &mut ChaCha8Rng::seed_from_u64(seed))
}

/// Central differences of `f` along each joint, step `h`.
fn central_difference<const D: usize>(
    q: &Joints,
    h: f64,
    f: impl Fn(&[Joints]) -> Vec<[f64; D]>,
) -> [[f64; 7]; D] {
    let mut shifted = Vec::new();
    for joint in 0..7 {
        for sign in [1.0, -1.0] {
            let mut p = *q;
            p[joint] += sign * h;
            shifted.push(p);
        }
    }
    let values = f(&shifted);
    std::array::from_fn(|row| {
        std::array::from_fn(|joint| {
            (values[2 * joint][row] - values[2 * joint + 1][row]) / (2.0 * h)
        })
    })
}

#[test]
fn the_drake_jacobian_is_the_derivative_of_forward_kinematics() {
    let drake = DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap();
    for q in configurations(&drake, 10, 3) {
        let analytic = drake.fk_jacobian(&[q]).unwrap()[0].jacobian;
        let numeric = central_difference(&q, 1e-6, |batch| {
            drake
                .fk_jacobian(batch)
                .unwrap()
                .iter()
                .map(|k| k.position)
                .collect()
        });
        for row in 0..3 {
            for joint in 0..7 {
                let error = (analytic[row][joint] - numeric[row][joint]).abs();
                assert!(
                    error <= 1e-6,
                    "J[{row}][{joint}]: {} vs {}",
                    analytic[row][joint],
                    numeric[row][joint]
                );
            }
        }
    }
}

#[test]
fn signed_distance_gradients_match_finite_differences() {
    let drake = DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap();
    let pairs = drake.pair_names().len();
    assert!(pairs > 0);
    assert!(drake.pair_names().iter().any(|name| name.contains("table")));
    let mut checked = 0;
    for q in configurations(&drake, 10, 11) {
        let at = drake.signed_distances(&[q]).unwrap();
        assert_eq!(at.distance.len(), pairs);
        for (pair, normal) in at.normal.iter().enumerate() {
            let length = normal.iter().map(|n| n * n).sum::<f64>().sqrt();
            assert!((length - 1.0).abs() < 1e-9, "pair {pair}: |n| = {length}");
        }
        // Central differences at h = 1e-6: ε|φ|/h ≈ 2e-10 |φ| of rounding, h²|φ‴|/6 of
        // truncation; 1e-6 (of the slope, at least 1) is three orders above both.
        let h = 1e-6;
        for pair in 0..pairs {
            // Skip pairs whose closest features may switch under the step (deep contact).
            if at.distance[pair] < 1e-3 {
                continue;
            }
            let gradient = central_difference::<1>(&q, h, |batch| {
                let d = drake.signed_distances(batch).unwrap();
                (0..batch.len())
                    .map(|i| [d.distance[i * pairs + pair]])
                    .collect()
            })[0];
            for joint in 0..7 {
                let error = (gradient[joint] - at.gradient[pair][joint]).abs();
                let scale = gradient[joint].abs().max(1.0);
                assert!(
                    error <= 1e-6 * scale,
                    "{}: dφ/dq{joint} {} vs {}",
                    drake.pair_names()[pair],
                    at.gradient[pair][joint],
                    gradient[joint]
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} pairs checked");
}

#[test]
fn home_is_clear_of_the_world() {
    let drake = DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap();
    let home = drake.home().unwrap();
    let distances = drake.signed_distances(&[home]).unwrap();
    let (pair, phi) = distances.closest(0);
    assert!(
        phi > 0.0,
        "{} penetrates at home: {phi}",
        drake.pair_names()[pair]
    );
}

#[test]
fn a_batch_steps_every_environment_and_seeds_repeat() {
    let sim = MujocoSim::load(
        &block_reach_scene(),
        &SceneObject::bodies(&block_reach_objects()),
        3,
        20.0,
        0.02,
    )
    .unwrap();
    let first = sim.reset(&[1, 2, 1]).unwrap();
    assert_eq!(first.objects[0], first.objects[2]);
    assert_ne!(first.objects[0], first.objects[1]);
    let start = first.ee_position[0];
    let target = [start[0], start[1] + 0.05, start[2]];
    assert_eq!(sim.action_dim(), 4, "block reach has no wrist");
    let after = sim.step(&vec![action(target, -1.0, None); 3]).unwrap();
    for env in 0..3 {
        assert!(
            (after.time[env] - 0.05).abs() < 1e-9,
            "one control step is 50 ms"
        );
        assert!(
            after.ee_position[env][1] > start[1] + 0.005,
            "moved toward +y"
        );
    }
    let wrong = sim.step(&vec![action(target, -1.0, None); 2]).unwrap_err();
    assert!(matches!(wrong, EngineError::Input { .. }), "{wrong}");
    let wide = sim
        .step(&vec![action(target, -1.0, Some(0.3)); 3])
        .unwrap_err();
    assert!(
        wide.to_string()
            .contains("an action of 5 numbers, where this scene's have 4"),
        "{wide}"
    );
}

fn write_scene(name: &str, text: &str) -> PathBuf {
    let dir = tempfile::tempdir().unwrap().keep();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bad_scenes_are_errors_not_aborts() {
    let missing = DrakeArm::load(Path::new("/no/such/scene.xml"), &[])
        .err()
        .unwrap();
    assert!(
        matches!(missing, EngineError::Mjcf(MjcfError::Read { .. })),
        "{missing}"
    );
    let malformed = DrakeArm::load(&write_scene("bad.xml", "<mujoco><worldbody>"), &[])
        .err()
        .unwrap();
    assert!(
        matches!(malformed, EngineError::Mjcf(MjcfError::Malformed { .. })),
        "{malformed}"
    );
    let text = std::fs::read_to_string(block_reach_scene()).unwrap();
    let massless = zero_first_inertial_mass(&text);
    let error = DrakeArm::load(&write_scene("massless.xml", &massless), &[])
        .err()
        .unwrap();
    assert!(error.to_string().contains("must be positive"), "{error}");
    let stl = text.replacen(
        "<worldbody>",
        "<asset><mesh name=\"hand\" file=\"hand.stl\"/></asset><worldbody>",
        1,
    );
    let error = MujocoSim::load(&write_scene("stl.xml", &stl), &[], 1, 20.0, 0.0)
        .err()
        .unwrap();
    assert!(
        error.to_string().contains("<mesh name=\"hand\">"),
        "{error}"
    );
}

/// The scene with the first `<inertial>`'s mass set to 0.
fn zero_first_inertial_mass(text: &str) -> String {
    let tag = text.find("<inertial").expect("the scene has an inertial");
    let value = tag + text[tag..].find("mass=\"").unwrap() + "mass=\"".len();
    let end = value + text[value..].find('"').unwrap();
    format!("{}0{}", &text[..value], &text[end..])
}
