"""Tests of mujoco_sim: the block-reach simulation, its controller and a scripted grasp."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mujoco_sim import BlockReachSim, versions

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "block_reach.xml")
BLOCKS_AT_HOME = np.array([[0.55, 0.10, 0.025], [0.55, -0.10, 0.025]])
OPEN, CLOSED = -1.0, 1.0


def run(sim: BlockReachSim, targets: np.ndarray, gripper: float, seconds: float) -> list[dict]:
    """Holds end-effector targets (N, 3) and one gripper command for some seconds of sim time;
    returns the observation after every control step."""
    steps = int(round(seconds / sim.control_dt))
    command = np.full(sim.n_envs, gripper)
    return [sim.step(targets, command) for _ in range(steps)]


def test_versions():
    assert versions() == {"mujoco": "4.0.1"}


def test_control_rate():
    sim = BlockReachSim(SCENE, n_envs=1)
    assert sim.model.opt.timestep == 0.002
    assert sim.n_substeps == 25 and sim.control_dt == pytest.approx(0.05)
    with pytest.raises(ValueError):
        BlockReachSim(SCENE, n_envs=1, control_hz=30.0)


def test_reset_observation():
    sim = BlockReachSim(SCENE, n_envs=3)
    obs = sim.reset([0, 1, 2])
    assert obs["ee_pos"].shape == (3, 3) and obs["blocks"].shape == (3, 2, 3)
    assert obs["qpos_arm"].shape == (3, 7) and obs["gripper_opening"].shape == (3,)
    np.testing.assert_array_equal(obs["time"], 0.0)
    np.testing.assert_allclose(obs["qpos_arm"], np.tile(sim.home_q(), (3, 1)))
    np.testing.assert_allclose(obs["ee_pos"], np.tile(sim.fk_jacobian(sim.home_q())[0], (3, 1)))
    np.testing.assert_allclose(obs["ee_pos"][0], [0.307, 0.0, 0.487], atol=1e-3)
    np.testing.assert_allclose(obs["gripper_opening"], 0.08)
    np.testing.assert_allclose(obs["blocks"], np.tile(BLOCKS_AT_HOME, (3, 1, 1)))


def test_reset_seeds():
    sim = BlockReachSim(SCENE, n_envs=3, jitter_m=0.03)
    first = sim.reset([7, 7, 8])["blocks"]
    again = sim.reset([8, 7, 7])["blocks"]
    np.testing.assert_array_equal(first[0], first[1])
    np.testing.assert_array_equal(first[0], again[1])
    np.testing.assert_array_equal(first[2], again[0])
    assert np.abs(first[0] - first[2]).max() > 1e-3
    offsets = first - BLOCKS_AT_HOME
    assert np.abs(offsets[..., :2]).max() <= 0.03 and np.abs(offsets[..., :2]).max() > 0.0
    np.testing.assert_array_equal(offsets[..., 2], 0.0)


def test_fk_jacobian_matches_finite_differences():
    sim = BlockReachSim(SCENE, n_envs=1)
    lower, upper = sim.joint_limits()
    q = np.random.default_rng(0).uniform(lower, upper, (20, 7))
    _, jac = sim.fk_jacobian(q)
    h = 1e-6
    fd = np.stack([(sim.fk_jacobian(q + h * e)[0] - sim.fk_jacobian(q - h * e)[0]) / (2 * h)
                   for e in np.eye(7)], axis=-1)
    assert np.abs(jac - fd).max() <= 1e-6


def test_controller_reaches_target_20cm_away():
    directions = np.array([[1, 0, 0], [0, 1, 0], [0, 0, -1], [-1, -1, 1]], dtype=float)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    sim = BlockReachSim(SCENE, n_envs=4)
    start = sim.reset([0, 1, 2, 3])["ee_pos"]
    targets = start + 0.2 * directions
    trace = run(sim, targets, OPEN, 4.0)
    error = np.array([np.linalg.norm(o["ee_pos"] - targets, axis=1) for o in trace])  # (T, N)
    time = np.array([o["time"][0] for o in trace])
    # Settled: within 1 cm from some step on, to the end; that step comes by 3 s.
    for e in range(4):
        outside = np.flatnonzero(error[:, e] >= 0.01)
        settled_from = outside[-1] + 1 if len(outside) else 0
        assert settled_from < len(time) and time[settled_from] <= 3.0
    assert error[-1].max() < 1e-3
    # No overshoot on the way down.
    assert min(o["ee_pos"][2, 2] for o in trace) > targets[2, 2] - 0.003


def test_descending_to_the_table_does_not_hit_it():
    sim = BlockReachSim(SCENE, n_envs=1)
    sim.reset([0])
    target = np.array([[0.45, 0.0, 0.025]])  # fingertips 5 mm above the table
    run(sim, target + [0.0, 0.0, 0.1], OPEN, 1.5)
    d, m = sim.data[0], sim.model
    table = m.geom("table").id
    blocks = {m.geom(name).id for name in ("block_left", "block_right")}
    lowest = np.inf
    for _ in range(40):
        lowest = min(lowest, sim.step(target, np.array([OPEN]))["ee_pos"][0, 2])
        touching = {c.geom1 + c.geom2 - table for c in d.contact[:d.ncon] if table in (c.geom1, c.geom2)}
        assert touching <= blocks  # only the blocks rest on the table
    assert lowest > target[0, 2] - 0.003


def test_step_joints_tracks_joint_targets():
    sim = BlockReachSim(SCENE, n_envs=2)
    sim.reset([0, 1])
    rng = np.random.default_rng(1)
    q_target = sim.home_q() + rng.uniform(-0.3, 0.3, (2, 7))
    for _ in range(40):
        obs = sim.step_joints(q_target, np.full(2, OPEN))
    assert np.abs(obs["qpos_arm"] - q_target).max() < 1e-3


def test_joint_limits_hold_for_unreachable_targets():
    sim = BlockReachSim(SCENE, n_envs=1)
    sim.reset([0])
    lower, upper = sim.joint_limits()
    for obs in run(sim, np.array([[1.5, 0.0, 0.4]]), OPEN, 3.0):
        assert (obs["qpos_arm"] >= lower - 1e-3).all() and (obs["qpos_arm"] <= upper + 1e-3).all()


def test_solve_ik_points_the_gripper_down():
    sim = BlockReachSim(SCENE, n_envs=1)
    targets = np.array([[0.45, 0.0, 0.02], [0.55, 0.1, 0.2], [0.3, -0.3, 0.4]])
    q = sim.solve_ik(targets)
    pos, _ = sim.fk_jacobian(q)
    np.testing.assert_allclose(pos, targets, atol=1e-6)
    d = mujoco.MjData(sim.model)
    for qi in q:
        d.qpos[:7] = qi
        mujoco.mj_kinematics(sim.model, d)
        np.testing.assert_allclose(d.xmat[sim.model.body("ee").id].reshape(3, 3)[:, 2],
                                   [0, 0, -1], atol=1e-5)


def test_scripted_grasp_lifts_the_left_block():
    sim = BlockReachSim(SCENE, n_envs=1)
    start = sim.reset([0])["blocks"][0]
    block = start[0]
    run(sim, [block + [0, 0, 0.12]], OPEN, 2.0)  # above the block
    run(sim, [block + [0, 0, 0.005]], OPEN, 1.5)  # fingertips 2 cm below the TCP: 1 cm above table
    trace = run(sim, [block + [0, 0, 0.005]], CLOSED, 0.75)
    assert 0.045 < trace[-1]["gripper_opening"][0] < 0.05  # closed on the 5 cm cube
    run(sim, [block + [0, 0, 0.15]], CLOSED, 1.5)  # lift
    hold = run(sim, [block + [0, 0, 0.15]], CLOSED, 2.0)
    rise = np.array([o["blocks"][0, 0, 2] - block[2] for o in hold])
    assert rise.min() >= 0.04
    assert np.linalg.norm(hold[-1]["blocks"][0, 0, :2] - hold[-1]["ee_pos"][0, :2]) < 0.01
    assert np.linalg.norm(hold[-1]["blocks"][0, 1] - start[1]) < 0.01


def test_scene_geometry_lists_the_blocks_and_the_arm_where_they_are():
    sim = BlockReachSim(SCENE, n_envs=1)
    geoms = {g["name"]: g for g in sim.scene_geometry(sim.home_q())}
    np.testing.assert_allclose(geoms["block_left"]["pos"], [0.55, 0.10, 0.025], atol=1e-12)
    assert geoms["block_left"]["type"] == "box"
    np.testing.assert_allclose(geoms["block_left"]["size"], [0.025, 0.025, 0.025])
    assert any(g["type"] == "capsule" and g["collides"] for g in geoms.values())
    rotation = geoms["block_right"]["mat"].reshape(3, 3)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
