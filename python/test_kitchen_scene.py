"""The kitchen scene (studies/scenes/kitchen.xml) in both engines: it loads, the arm's
kinematics agree, and every object's handle lies where the other engine puts it along its
joint's whole range."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from drake_kinematics import DrakeArm
from mujoco_sim import SceneSim

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "kitchen.xml")
# o1..o7 in Franka Kitchen's order, each with its handle geom (the kettle is its own handle).
HANDLES = {
    "microwave": "microwave_handle",
    "kettle": "kettle",
    "bottom_burner": "bottom_burner_knob",
    "top_burner": "top_burner_knob",
    "light_switch": "light_switch_knob",
    "slide_cabinet": "slide_cabinet_handle",
    "hinge_cabinet": "hinge_cabinet_handle",
}
OBJECTS = tuple(HANDLES)


@pytest.fixture(scope="module")
def engines():
    return (SceneSim(SCENE, n_envs=1, control_hz=12.5, objects=OBJECTS),
            DrakeArm(SCENE, objects=OBJECTS))


def test_every_object_is_observed_with_its_joint_width(engines):
    sim, _ = engines
    assert sim.object_widths() == [1, 3, 1, 1, 1, 1, 1]
    obs = sim.reset([0])
    # At home: every joint closed (0), the kettle on the bottom-left plate.
    np.testing.assert_allclose(obs["objects"][0], [0, 0.42, 0.14, 0.025, 0, 0, 0, 0, 0],
                               atol=1e-9)


def test_the_arm_agrees_between_engines(engines):
    sim, drake = engines
    rng = np.random.default_rng(0)
    lo, hi = drake.joint_limits()
    q = rng.uniform(lo, hi, (20, 7))
    p_d, j_d = drake.fk_jacobian(q)
    p_m, j_m = sim.fk_jacobian(q)
    assert np.abs(p_d - p_m).max() < 1e-9
    assert np.abs(j_d - j_m).max() < 1e-9


@pytest.mark.parametrize("obj", OBJECTS)
def test_each_handle_agrees_along_its_joints_range(engines, obj):
    sim, drake = engines
    m = sim.model
    body = m.body(obj).id
    joint = m.body_jntadr[body]
    if m.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
        values = np.zeros(1)
    else:
        values = np.linspace(*m.jnt_range[joint], 7)
    from_mujoco = sim.handle_path(obj, HANDLES[obj], values)
    from_drake = drake.handle_path(obj, HANDLES[obj], values)
    np.testing.assert_allclose(from_drake, from_mujoco, atol=1e-9)
    if len(values) > 1:
        # The handle moves along the joint: a slide by its travel, a hinge along an arc.
        assert np.linalg.norm(from_mujoco[-1] - from_mujoco[0]) > 0.04


def test_a_handle_of_another_body_is_refused(engines):
    sim, drake = engines
    for engine in (sim, drake):
        with pytest.raises(ValueError, match="not on body 'microwave'"):
            engine.handle_path("microwave", "kettle", [0.0])
    with pytest.raises(ValueError, match="no body 'oven'"):
        sim.handle_path("oven", "kettle", [0.0])
