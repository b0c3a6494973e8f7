"""Franka Kitchen's own scene (studies/scenes/franka_kitchen.xml, python/franka_kitchen.py): the
STL conversion, the committed file against what `compose` makes of the pinned wheel, the kitchen
as the package has it (bodies, joints, masses), and both engines on it.

The wheel is fetched once into the cache (26 MB from the package index), as `legible` does."""

import os
import struct
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

import franka_kitchen
from drake_kinematics import DrakeArm
from mujoco_sim import SceneSim

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "studies" / "scenes" / "franka_kitchen.xml"


def binary_stl(triangles) -> bytes:
    """A binary STL of triangles (T, 3, 3), written field by field as the format lays it out."""
    out = b"legible test".ljust(80, b"\0") + struct.pack("<I", len(triangles))
    for t in triangles:
        out += struct.pack("<3f", 0, 0, 0) + struct.pack("<9f", *np.ravel(t)) + b"\0\0"
    return out


def read_obj(text: str):
    vertices = [list(map(float, line.split()[1:])) for line in text.splitlines()
                if line.startswith("v ")]
    faces = [list(map(int, line.split()[1:])) for line in text.splitlines()
             if line.startswith("f ")]
    return np.array(vertices), np.array(faces)


def test_stl_to_obj_merges_shared_vertices_and_keeps_each_triangle():
    # Two triangles of a unit square sharing an edge: 4 distinct vertices, 2 faces.
    square = [[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0.5]]]
    vertices, faces = read_obj(franka_kitchen.stl_to_obj(binary_stl(square), "square.stl"))
    assert vertices.shape == (4, 3) and faces.shape == (2, 3)
    np.testing.assert_array_equal(vertices[faces - 1], np.array(square, dtype=np.float32))


def test_stl_to_obj_refuses_ascii_and_truncated_files():
    with pytest.raises(ValueError, match="ASCII STL is not read"):
        franka_kitchen.stl_to_obj(b"solid x\n" + b" " * 200, "x.stl")
    with pytest.raises(ValueError, match="shorter than a binary STL header"):
        franka_kitchen.stl_to_obj(b"\0" * 10, "x.stl")


@pytest.fixture(scope="module")
def assets():
    folder = franka_kitchen.assets_folder(sys.executable)
    franka_kitchen.ensure_assets(str(SCENE), franka_kitchen.SOURCE, sys.executable)
    return folder


def test_the_committed_scene_is_what_compose_makes_of_the_pinned_wheel(assets):
    made = franka_kitchen.compose(assets / "package", ROOT / "studies" / "scenes" / "kitchen.xml")
    assert made == SCENE.read_text(), "run: python python/franka_kitchen.py compose > " \
                                      "studies/scenes/franka_kitchen.xml"


def test_the_assets_are_linked_beside_the_scene_and_a_wrong_source_is_refused(assets):
    link = SCENE.parent / franka_kitchen.ASSETS_LINK
    assert link.is_symlink() and Path(os.readlink(link)) == assets
    assert len(list((assets / "meshes").glob("*.obj"))) == 33  # the kitchen's own (the robot's 20 are not used)
    with pytest.raises(ValueError, match="this legible converts"):
        franka_kitchen.ensure_assets(str(SCENE), "gymnasium-robotics==0.1", sys.executable)


def test_the_kitchen_is_the_packages_body_for_body(assets):
    """Every body of Franka Kitchen but its robot: same place, same mass; every joint of its
    objects: same type, axis and range, in the same qpos order after the study's arm."""
    original = mujoco.MjModel.from_xml_path(
        str(assets / "package" / "kitchen_assets" / "kitchen_env_model.xml"))
    ours = mujoco.MjModel.from_xml_path(str(SCENE))
    compared = 0
    for b in range(1, original.nbody):
        name = original.body(b).name
        if not name or name.startswith("panda0"):
            continue
        mine = ours.body(name.replace(" ", "_"))
        np.testing.assert_allclose(mine.pos, original.body(b).pos, atol=1e-12)
        np.testing.assert_allclose(mine.mass, original.body_mass[b], rtol=1e-12)
        compared += 1
    assert compared == 32
    robot_joints = 9  # Franka Kitchen's 7 + 2 fingers, ours likewise
    for j in range(robot_joints, original.njnt):
        mine = ours.joint(original.joint(j).name)
        assert ours.jnt_type[mine.id] == original.jnt_type[j]
        np.testing.assert_allclose(ours.jnt_axis[mine.id], original.jnt_axis[j])
        np.testing.assert_allclose(ours.jnt_range[mine.id], original.jnt_range[j])
        assert ours.jnt_qposadr[mine.id] == original.jnt_qposadr[j]
    # The home keyframe's objects are Franka Kitchen's, but for the kettle raised out of the
    # stove by the 3.2 mm it starts inside it.
    expected = original.key_qpos[0][robot_joints:].copy()
    kettle_z = original.joint("kettle").qposadr[0] + 2 - robot_joints
    expected[kettle_z] += 0.0031786 + 1e-4
    np.testing.assert_allclose(ours.key("home").qpos[robot_joints:], expected, atol=1e-7)
    d = mujoco.MjData(ours)
    mujoco.mj_resetDataKeyframe(ours, d, ours.key("home").id)
    mujoco.mj_forward(ours, d)
    kettle = ours.body("kettle").id
    assert all(c.dist >= 0 for c in d.contact[:d.ncon]
               if kettle in (ours.geom_bodyid[c.geom1], ours.body_parentid[ours.geom_bodyid[c.geom1]],
                             ours.geom_bodyid[c.geom2], ours.body_parentid[ours.geom_bodyid[c.geom2]]))


def test_the_arm_stands_where_franka_kitchens_panda_stands_and_touches_the_kitchen(assets):
    sim = SceneSim(str(SCENE), n_envs=1)
    m, d = sim.model, mujoco.MjData(sim.model)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(d.body("link0").xpos, [0, 0, 1.8])
    # Yawed 1.57 rad: the arm's x axis points along the world's y, toward the counter.
    np.testing.assert_allclose(d.body("link0").xmat.reshape(3, 3)[:, 0],
                               [np.cos(1.57), np.sin(1.57), 0], atol=1e-12)
    hand, handle = m.geom("hand").id, m.geom("microdoorroot_geom8").id
    collides = lambda a, b: bool(m.geom_contype[a] & m.geom_conaffinity[b]
                                 or m.geom_contype[b] & m.geom_conaffinity[a])
    assert collides(hand, handle), "the arm must be able to push the microwave's handle"
    assert not collides(hand, m.geom("link7").id), "the arm does not collide with itself"


def test_both_engines_agree_on_the_objects_and_the_arms_distances_to_the_kitchen(assets):
    sim, arm = SceneSim(str(SCENE), n_envs=1), DrakeArm(str(SCENE))
    m = sim.model
    # Every geom of the microwave door, meshes included (MuJoCo re-centres a mesh; the
    # position compared is the frame the file writes), across the hinge's range.
    low, high = m.jnt_range[m.joint("microwave").id]
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == m.body("microdoorroot").id:
            positions = np.linspace(low, high, 5)
            np.testing.assert_allclose(sim.handle_path("microdoorroot", m.geom(g).name, positions),
                                       arm.handle_path("microdoorroot", m.geom(g).name, positions),
                                       atol=1e-12)
    # The arm against the counters, oven, walls and cabinets: the bodies welded to the world.
    pairs = arm.collision_pairs()
    assert any(p.startswith("hand|counters_geom") for p in pairs)
    assert not any("floor" in p for p in pairs), "Drake has no capsule distance to a plane"
    q = np.random.default_rng(5).uniform(*sim.joint_limits(), (60, 7))
    drake, reference = arm.signed_distances(q)[0], sim.pair_distances(q, pairs)
    near = (reference > 0) & (reference < 0.1)
    assert near.sum() > 10
    np.testing.assert_allclose(drake[near], reference[near], atol=1e-9)


def test_objects_observed_by_their_joints_are_d4rls_elements(assets):
    # D4RL's OBS_ELEMENT_INDICES: the kettle's free joint (7), a knob and its burner (2).
    objects = [("kettle", ["kettle"]), ("knob_2", ["knob_Joint_2", "bottom_left_burner"]),
               "microdoorroot"]
    sim = SceneSim(str(SCENE), n_envs=2, control_hz=12.5, objects=objects, jitter_m=0.01)
    assert sim.object_widths() == [7, 2, 1] and sim.object_pose_widths() == [7, 2, 1]
    obs = sim.reset([0, 1])
    d = sim.data[0]
    np.testing.assert_array_equal(obs["objects"][0, :7], d.qpos[23:30])
    np.testing.assert_array_equal(obs["objects"][0, 7:9], d.qpos[11:13])
    assert obs["objects"][0, 9] == d.qpos[22]
    # The kettle's free joint is jittered like a free body: x and y only, per seed.
    assert not np.array_equal(obs["objects"][0, :2], obs["objects"][1, :2])
    np.testing.assert_array_equal(obs["objects"][0, 2:7], obs["objects"][1, 2:7])
    # Its handle, on a body welded under it, sits 0.259 m above its origin (the keyframe's
    # kettle leans by 3.5e-5 rad: 1.8e-5 m across).
    np.testing.assert_allclose(sim.handle_offset("kettle", "kettleroot_geom8"), [0, 0, 0.259],
                               atol=5e-5)
    with pytest.raises(ValueError, match="object 'knob_2': no joint 'knob_joint_2'"):
        SceneSim(str(SCENE), n_envs=1, objects=[("knob_2", ["knob_joint_2"])])


def test_the_manipulation_script_does_all_seven_objects_as_d4rl_judges_them(assets):
    import subprocess
    result = subprocess.run([sys.executable, str(ROOT / "paper/scripts/franka_kitchen_manipulation.py")],
                            capture_output=True, text=True, check=True)
    assert "7 of 7 within D4RL's threshold 0.3" in result.stdout, result.stdout
