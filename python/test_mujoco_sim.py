"""Tests of mujoco_sim: the simulation of studies/scenes/block_reach.xml, its scene objects,
controller and a scripted grasp. Object names come from the scene (its free bodies)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mujoco_sim import SceneSim, free_bodies, versions

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "block_reach.xml")
OBJECTS = tuple(free_bodies(SCENE))  # the two cubes, in body order
OBJECTS_AT_HOME = np.array([[0.55, 0.10, 0.025], [0.55, -0.10, 0.025]])
OPEN, CLOSED = -1.0, 1.0


def run(sim: SceneSim, targets: np.ndarray, gripper: float, seconds: float) -> list[dict]:
    """Holds end-effector targets (N, 3) and one gripper command for some seconds of sim time;
    returns the observation after every control step."""
    steps = int(round(seconds / sim.control_dt))
    command = np.full(sim.n_envs, gripper)
    return [sim.step(targets, command) for _ in range(steps)]


def test_versions():
    assert versions() == {"mujoco": "4.0.1"}


def test_control_rate():
    sim = SceneSim(SCENE, n_envs=1)
    assert sim.model.opt.timestep == 0.002
    assert sim.n_substeps == 25 and sim.control_dt == pytest.approx(0.05)
    with pytest.raises(ValueError):
        SceneSim(SCENE, n_envs=1, control_hz=30.0)


def test_reset_observation():
    sim = SceneSim(SCENE, n_envs=3, objects=OBJECTS)
    obs = sim.reset([0, 1, 2])
    assert obs["ee_pos"].shape == (3, 3) and obs["objects"].shape == (3, 6)
    assert obs["qpos_arm"].shape == (3, 7) and obs["gripper_opening"].shape == (3,)
    np.testing.assert_array_equal(obs["time"], 0.0)
    np.testing.assert_allclose(obs["qpos_arm"], np.tile(sim.home_q(), (3, 1)))
    np.testing.assert_allclose(obs["ee_pos"], np.tile(sim.fk_jacobian(sim.home_q())[0], (3, 1)))
    np.testing.assert_allclose(obs["ee_pos"][0], [0.307, 0.0, 0.487], atol=1e-3)
    np.testing.assert_allclose(obs["gripper_opening"], 0.08)
    np.testing.assert_allclose(obs["objects"], np.tile(OBJECTS_AT_HOME.ravel(), (3, 1)))


def test_the_scene_has_two_free_objects():
    assert len(OBJECTS) == 2
    m = mujoco.MjModel.from_xml_path(SCENE)
    assert [m.body(name).id for name in OBJECTS] == sorted(m.body(name).id for name in OBJECTS)
    assert "finger1" not in OBJECTS and "link1" not in OBJECTS  # slide and hinge bodies


def test_without_objects_the_state_is_empty():
    sim = SceneSim(SCENE, n_envs=2, jitter_m=0.03)
    assert sim.object_widths() == []
    obs = sim.reset([0, 1])
    assert obs["objects"].shape == (2, 0)
    np.testing.assert_allclose(obs["qpos_arm"], np.tile(sim.home_q(), (2, 1)))


def test_object_widths_and_a_slide_object():
    # finger1's first joint is a slide: its state is that joint's position, one number.
    sim = SceneSim(SCENE, n_envs=2, objects=("finger1",) + OBJECTS)
    assert sim.object_widths() == [1, 3, 3]
    obs = sim.reset([0, 1])
    assert obs["objects"].shape == (2, 7)
    np.testing.assert_allclose(obs["objects"][:, 0], 0.04)  # open at home
    np.testing.assert_allclose(obs["objects"][:, 1:], np.tile(OBJECTS_AT_HOME.ravel(), (2, 1)))
    obs = run(sim, obs["ee_pos"], CLOSED, 1.0)[-1]
    finger = sim.model.joint("finger_joint1").qposadr[0]
    np.testing.assert_array_equal(obs["objects"][:, 0], [d.qpos[finger] for d in sim.data])
    assert (obs["objects"][:, 0] < 0.01).all()
    # The poses: the slide's position, then each block's position and its free joint's
    # quaternion (read from qpos, which a free body at the top level shares with its pose).
    assert sim.object_pose_widths() == [1, 7, 7]
    poses = obs["object_poses"]
    assert poses.shape == (2, 15)
    np.testing.assert_array_equal(poses[:, 0], obs["objects"][:, 0])
    for env, d in enumerate(sim.data):
        for start, name in ((1, OBJECTS[0]), (8, OBJECTS[1])):
            adr = sim.model.joint(sim.model.body(name).jntadr[0]).qposadr[0]
            np.testing.assert_allclose(poses[env, start:start + 7], d.qpos[adr:adr + 7],
                                       atol=1e-12)
    np.testing.assert_array_equal(poses[:, [1, 2, 3, 8, 9, 10]], obs["objects"][:, 1:])
    np.testing.assert_allclose(np.linalg.norm(poses[:, 4:8], axis=1), 1.0)
    hinge = SceneSim(SCENE, n_envs=1, objects=("link1",))  # joint1, a hinge
    assert hinge.object_widths() == [1]
    np.testing.assert_array_equal(hinge.reset([0])["objects"], [[hinge.home_q()[0]]])


def test_objects_order_is_respected():
    forward = SceneSim(SCENE, n_envs=1, objects=OBJECTS).reset([0])["objects"]
    backward = SceneSim(SCENE, n_envs=1, objects=OBJECTS[::-1]).reset([0])["objects"]
    np.testing.assert_array_equal(backward, forward[:, [3, 4, 5, 0, 1, 2]])


def test_unknown_and_unusable_objects_are_refused():
    with pytest.raises(ValueError, match=r"block_reach\.xml: no body 'nothing_here'.*'finger1'"):
        SceneSim(SCENE, n_envs=1, objects=(OBJECTS[0], "nothing_here"))
    with pytest.raises(ValueError, match=r"block_reach\.xml: object body 'link0' has no joint"):
        SceneSim(SCENE, n_envs=1, objects=("link0",))
    with pytest.raises(ValueError, match="twice"):
        SceneSim(SCENE, n_envs=1, objects=OBJECTS + OBJECTS[:1])


def test_reset_seeds():
    sim = SceneSim(SCENE, n_envs=3, objects=OBJECTS, jitter_m=0.03)
    first = sim.reset([7, 7, 8])["objects"].reshape(3, 2, 3)
    again = sim.reset([8, 7, 7])["objects"].reshape(3, 2, 3)
    np.testing.assert_array_equal(first[0], first[1])
    np.testing.assert_array_equal(first[0], again[1])
    np.testing.assert_array_equal(first[2], again[0])
    assert np.abs(first[0] - first[2]).max() > 1e-3
    offsets = first - OBJECTS_AT_HOME
    assert np.abs(offsets[..., :2]).max() <= 0.03 and np.abs(offsets[..., :2]).max() > 0.0
    np.testing.assert_array_equal(offsets[..., 2], 0.0)
    # One (n_free, 2) draw per seed, rows in objects order.
    draw = np.random.default_rng(7).uniform(-0.03, 0.03, (2, 2))
    np.testing.assert_array_equal(first[0, :, :2], OBJECTS_AT_HOME[:, :2] + draw)


def test_jitter_follows_the_objects_order_and_skips_jointed_objects():
    home = dict(zip(OBJECTS, OBJECTS_AT_HOME))
    draw = np.random.default_rng(5).uniform(-0.03, 0.03, (2, 2))
    backward = SceneSim(SCENE, n_envs=1, objects=OBJECTS[::-1], jitter_m=0.03).reset([5])
    np.testing.assert_array_equal(backward["objects"][0, :2], home[OBJECTS[1]][:2] + draw[0])
    np.testing.assert_array_equal(backward["objects"][0, 3:5], home[OBJECTS[0]][:2] + draw[1])
    # The slide object is not jittered and takes no draw: one free object, a (1, 2) draw.
    one = np.random.default_rng(5).uniform(-0.03, 0.03, (1, 2))
    mixed = SceneSim(SCENE, n_envs=1, objects=("finger1", OBJECTS[1]), jitter_m=0.03).reset([5])
    assert mixed["objects"][0, 0] == 0.04
    np.testing.assert_array_equal(mixed["objects"][0, 1:3], home[OBJECTS[1]][:2] + one[0])


def test_fk_jacobian_matches_finite_differences():
    sim = SceneSim(SCENE, n_envs=1)
    lower, upper = sim.joint_limits()
    q = np.random.default_rng(0).uniform(lower, upper, (20, 7))
    _, jac = sim.fk_jacobian(q)
    h = 1e-6
    fd = np.stack([(sim.fk_jacobian(q + h * e)[0] - sim.fk_jacobian(q - h * e)[0]) / (2 * h)
                   for e in np.eye(7)], axis=-1)
    # h = 1e-6: ε|x|/h ≈ 2e-10 m of rounding, h²|x‴|/6 of truncation (|x| ≈ 1 m): 1e-6 is
    # three orders above both.
    assert np.abs(jac - fd).max() <= 1e-6


def test_controller_reaches_target_20cm_away():
    directions = np.array([[1, 0, 0], [0, 1, 0], [0, 0, -1], [-1, -1, 1]], dtype=float)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    sim = SceneSim(SCENE, n_envs=4)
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
    sim = SceneSim(SCENE, n_envs=1, objects=OBJECTS)
    sim.reset([0])
    target = np.array([[0.45, 0.0, 0.025]])  # fingertips 5 mm above the table
    run(sim, target + [0.0, 0.0, 0.1], OPEN, 1.5)
    d, m = sim.data[0], sim.model
    table = m.geom("table").id
    objects = {g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name in OBJECTS}
    lowest = np.inf
    for _ in range(40):
        lowest = min(lowest, sim.step(target, np.array([OPEN]))["ee_pos"][0, 2])
        touching = {c.geom1 + c.geom2 - table for c in d.contact[:d.ncon] if table in (c.geom1, c.geom2)}
        assert touching <= objects  # only the objects rest on the table
    assert lowest > target[0, 2] - 0.003


def test_step_joints_tracks_joint_targets():
    sim = SceneSim(SCENE, n_envs=2)
    sim.reset([0, 1])
    rng = np.random.default_rng(1)
    q_target = sim.home_q() + rng.uniform(-0.3, 0.3, (2, 7))
    for _ in range(40):
        obs = sim.step_joints(q_target, np.full(2, OPEN))
    assert np.abs(obs["qpos_arm"] - q_target).max() < 1e-3


def test_velocity_targets_remove_the_servos_lag_on_a_moving_target():
    """A ramp of 0.3 rad/s on every joint: aimed at the point alone, the servos lag it by about
    kv / kp seconds of motion; given its velocity too, they follow it about three times closer
    (what is left: the target is held for a whole control step while the ramp moves on)."""
    dt = 0.05
    lead = np.array([0.1] * 7)  # kv / kp of every servo of the scene (e.g. 450 / 4500)
    errors = {}
    for with_velocity in (False, True):
        sim = SceneSim(SCENE, n_envs=1)
        sim.reset([0])
        start = sim.home_q()
        velocity = np.full(7, 0.3) * np.sign(np.arange(7) % 2 - 0.5)
        for step in range(1, 21):
            target = start + velocity * dt * step
            obs = sim.step_joints(target[None], np.full(1, OPEN),
                                  velocity[None] if with_velocity else None)
        errors[with_velocity] = np.abs(obs["qpos_arm"][0] - target).max()
    assert errors[False] > 0.5 * 0.3 * lead.max(), errors
    assert errors[True] < 0.4 * errors[False], errors


def test_joint_limits_hold_for_unreachable_targets():
    sim = SceneSim(SCENE, n_envs=1)
    sim.reset([0])
    lower, upper = sim.joint_limits()
    for obs in run(sim, np.array([[1.5, 0.0, 0.4]]), OPEN, 3.0):
        assert (obs["qpos_arm"] >= lower - 1e-3).all() and (obs["qpos_arm"] <= upper + 1e-3).all()


def _variant(tmp_path, home_arm: str | None = None, controller: str | None = None) -> str:
    """block_reach.xml with another arm home (7 angles) and/or a legible:controller text."""
    text = Path(SCENE).read_text()
    if home_arm is not None:
        key = text[text.index('<key name="home"'):]
        qpos = key[key.index('qpos="') + 6:]
        old = " ".join(qpos[:qpos.index('"')].split()[:7])
        text = text.replace(" ".join(old.split()), home_arm, 2)
    if controller is not None:
        text = text.replace("<worldbody>", f'<custom><text name="legible:controller" '
                                           f'data="{controller}"/></custom>\n  <worldbody>', 1)
    path = tmp_path / "variant.xml"
    path.write_text(text)
    return str(path)


def test_a_held_orientation_that_is_not_symmetric_is_held(tmp_path):
    # Joint 6 at 3.14 points the gripper forward (+x), joint 7 at 0 turns its fingers 45 deg: a rotation
    # matrix that is not its own transpose, which the controller once crossed row by column,
    # so that it held the transpose instead.
    scene = _variant(tmp_path, home_arm="0 -0.785 0 -2.356 0 3.14 0")
    sim = SceneSim(scene, n_envs=1)
    start = sim.reset([0])["ee_pos"][0]
    held = sim._R_hold.copy()
    assert np.abs(held - held.T).max() > 0.5
    target = start + np.array([-0.1, 0.1, -0.15])
    obs = run(sim, target[None], OPEN, 2.0)[-1]
    np.testing.assert_allclose(obs["ee_pos"][0], target, atol=2e-3)
    d = sim.data[0]
    np.testing.assert_allclose(d.xmat[sim.model.body("ee").id].reshape(3, 3), held, atol=5e-3)


def test_clamp_limits_mode_moves_on_where_the_default_stops_at_a_limit(tmp_path):
    # Joint 4 starts 0.23 rad from its upper limit (-0.07): a target that straightens the elbow
    # drives it there first. Scaling the whole step stops every joint with it; clamping holds
    # joint 4 and moves the rest on.
    home = "0 -0.3 0 -0.3 0 1.571 0.785"
    default = SceneSim(_variant(tmp_path, home_arm=home), n_envs=1)
    clamped = SceneSim(_variant(tmp_path, home_arm=home, controller="clamp-limits"), n_envs=1)
    assert not default.clamp_limits and clamped.clamp_limits
    misses = []
    for sim in (default, clamped):
        start = sim.reset([0])["ee_pos"][0]
        target = start + np.array([0.25, 0.0, -0.05])
        obs = run(sim, target[None], OPEN, 3.0)
        lower, upper = sim.joint_limits()
        for o in obs:
            assert (o["qpos_arm"] >= lower - 1e-3).all() and (o["qpos_arm"] <= upper + 1e-3).all()
        misses.append(np.linalg.norm(obs[-1]["ee_pos"][0] - target))
    assert misses[1] < 0.5 * misses[0], misses
    with pytest.raises(ValueError, match="legible:controller names 'clamp'"):
        SceneSim(_variant(tmp_path, controller="clamp"), n_envs=1)


def test_the_wrist_mode_turns_the_held_orientation_about_the_approach_axis(tmp_path):
    plain = SceneSim(SCENE, n_envs=1)
    assert plain.action_dim() == 4
    plain.reset([0])
    with pytest.raises(ValueError, match="takes no wrist angle"):
        plain.step(np.zeros((1, 3)), np.array([OPEN]), np.array([0.5]))
    sim = SceneSim(_variant(tmp_path, controller="clamp-limits wrist"), n_envs=2)
    assert sim.action_dim() == 5 and sim.wrist and sim.clamp_limits
    start = sim.reset([0, 0])["ee_pos"]
    with pytest.raises(ValueError, match="takes a wrist angle"):
        sim.step(start, np.full(2, OPEN))
    home = sim._R_hold.copy()
    wrist = np.array([0.0, -0.8])
    target = start + np.array([0.0, 0.05, -0.05])
    for _ in range(40):
        obs = sim.step(target, np.full(2, OPEN), wrist)
    np.testing.assert_allclose(obs["ee_pos"], target, atol=2e-3)
    for env, angle in enumerate(wrist):
        R = sim.data[env].xmat[sim.model.body("ee").id].reshape(3, 3)
        # The approach axis (z) is kept; x and y are turned by the angle about it.
        np.testing.assert_allclose(R[:, 2], home[:, 2], atol=5e-3)
        turned = home[:, 0] * np.cos(angle) + home[:, 1] * np.sin(angle)
        np.testing.assert_allclose(R[:, 0], turned, atol=5e-3)


def test_solve_ik_points_the_gripper_down():
    sim = SceneSim(SCENE, n_envs=1)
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


def test_scripted_grasp_lifts_the_first_object():
    sim = SceneSim(SCENE, n_envs=1, objects=OBJECTS)
    start = sim.reset([0])["objects"][0].reshape(2, 3)
    cube = start[0]
    run(sim, [cube + [0, 0, 0.12]], OPEN, 2.0)  # above the cube
    run(sim, [cube + [0, 0, 0.005]], OPEN, 1.5)  # fingertips 2 cm below the TCP: 1 cm above table
    trace = run(sim, [cube + [0, 0, 0.005]], CLOSED, 0.75)
    assert 0.045 < trace[-1]["gripper_opening"][0] < 0.05  # closed on the 5 cm cube
    run(sim, [cube + [0, 0, 0.15]], CLOSED, 1.5)  # lift
    hold = run(sim, [cube + [0, 0, 0.15]], CLOSED, 2.0)
    rise = np.array([o["objects"][0, 2] - cube[2] for o in hold])
    assert rise.min() >= 0.04
    assert np.linalg.norm(hold[-1]["objects"][0, :2] - hold[-1]["ee_pos"][0, :2]) < 0.01
    assert np.linalg.norm(hold[-1]["objects"][0, 3:] - start[1]) < 0.01


def test_scene_geometry_lists_the_objects_and_the_arm_where_they_are():
    sim = SceneSim(SCENE, n_envs=1)
    m = sim.model
    first, second = (m.geom(m.body(name).geomadr[0]).name for name in OBJECTS)
    geoms = {g["name"]: g for g in sim.scene_geometry(sim.home_q())}
    np.testing.assert_allclose(geoms[first]["pos"], [0.55, 0.10, 0.025], atol=1e-12)
    assert geoms[first]["type"] == "box"
    np.testing.assert_allclose(geoms[first]["size"], [0.025, 0.025, 0.025])
    assert any(g["type"] == "capsule" and g["collides"] for g in geoms.values())
    rotation = geoms[second]["mat"].reshape(3, 3)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
