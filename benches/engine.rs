//! `cargo bench --bench engine`: the bridge's cost per call. Drake FK + Jacobian (one
//! configuration, and 64 per call), signed distances (64 configurations per call), and one
//! control step of 50 MuJoCo environments.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use legible::engine::{DrakeArm, MujocoSim, SceneObject, action};
use legible::scene::random_configurations;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn engine(c: &mut Criterion) {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/block_reach.xml");
    let objects = legible::engine::mjcf::free_bodies(&scene).unwrap();
    let drake = DrakeArm::load(&scene, &objects).unwrap();
    let (lower, upper) = drake.joint_limits().unwrap();
    let batch = random_configurations(&lower, &upper, 64, &mut ChaCha8Rng::seed_from_u64(0));

    c.bench_function("drake fk+jacobian, 1 configuration", |b| {
        b.iter(|| drake.fk_jacobian(&batch[..1]).unwrap())
    });
    c.bench_function("drake fk+jacobian, 64 configurations", |b| {
        b.iter(|| drake.fk_jacobian(&batch).unwrap())
    });
    c.bench_function("drake signed distances, 64 configurations", |b| {
        b.iter(|| drake.signed_distances(&batch).unwrap())
    });

    let environments = 50;
    let sim = MujocoSim::load(
        &scene,
        &SceneObject::bodies(&objects),
        environments,
        20.0,
        0.0,
    )
    .unwrap();
    let seeds: Vec<u64> = (0..environments as u64).collect();
    let start = sim.reset(&seeds).unwrap();
    let actions: Vec<Vec<f64>> = start
        .ee_position
        .iter()
        .map(|p| action([p[0] + 0.05, p[1], p[2]], -1.0, None))
        .collect();
    c.bench_function("mujoco step, 50 environments", |b| {
        b.iter(|| sim.step(&actions).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = engine
}
criterion_main!(benches);
