"""Tests of drake_kinematics: Drake's kinematics and signed distances of
studies/scenes/block_reach.xml with its free bodies as the scene objects, checked against MuJoCo
(the other engine), finite differences and exact geometry."""

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from drake_kinematics import DrakeArm, _segment_box, versions
from mujoco_sim import SceneSim, free_bodies

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "block_reach.xml")
OBJECTS = tuple(free_bodies(SCENE))
_MODEL = mujoco.MjModel.from_xml_path(SCENE)
# Each object's collision geometry names (one cube each here): the world side of the pairs.
OBJECT_GEOMS = [[_MODEL.geom(g).name for g in range(_MODEL.ngeom)
                 if _MODEL.geom_bodyid[g] == _MODEL.body(name).id] for name in OBJECTS]
# Franka's datasheet limits, joint1..joint7.
LOWER = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
UPPER = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])


@pytest.fixture(scope="module")
def arm():
    return DrakeArm(SCENE, objects=OBJECTS)


@pytest.fixture(scope="module")
def sim():
    return SceneSim(SCENE, n_envs=1, objects=OBJECTS)


def random_q(n: int, seed: int = 0) -> np.ndarray:
    """n configurations uniform within the joint limits: (n, 7)."""
    return np.random.default_rng(seed).uniform(LOWER, UPPER, (n, 7))


def central_difference(f, q: np.ndarray, h: float) -> np.ndarray:
    """d f / d q by central differences; f maps (N, 7) to (N, ...). Returns (N, ..., 7)."""
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(7)], axis=-1)


def test_versions():
    assert versions() == {"drake": "1.51.1"}


# What Drake's MJCF parser may ignore in the scene: simulation options, MuJoCo-only elements
# (sites, keyframes, the gripper's tendon, equality and actuator) and contact details. None of
# them touch the kinematics or the collision shapes.
HARMLESS_WARNINGS = [
    r"The attribute '(timestep|integrator|cone|impratio)' found in a 'option' tag",
    r"The attribute 'gravcomp' found in a 'body' tag",
    r"The tag '(site|keyframe|tendon)' found as a child of",
    r"The tag 'joint' found as a child of 'equality'",
    r"The motor 'gripper' does not use the 'joint' transmission",
    r"The torsional and rolling friction specified in the friction attribute",
    r"geom \w+ specified condim=4, which is not supported",
    r"geom \w+ specified contype=\d+ and conaffinity=\d+; but collision filter groups",
]


def test_parser_warnings_are_harmless(arm):
    warnings = arm.parser_warnings()
    assert warnings
    unexpected = [w for w in warnings if not any(re.search(p, w) for p in HARMLESS_WARNINGS)]
    assert unexpected == []


def test_home_and_limits(arm):
    lower, upper = arm.joint_limits()
    np.testing.assert_array_equal(lower, LOWER)
    np.testing.assert_array_equal(upper, UPPER)
    np.testing.assert_allclose(arm.home_q(), [0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    pos, _ = arm.fk_jacobian(arm.home_q())
    # The Panda's ready pose puts its TCP at about (0.307, 0, 0.487).
    np.testing.assert_allclose(pos[0], [0.307, 0.0, 0.487], atol=1e-3)


def test_fk_and_jacobian_match_mujoco(arm, sim):
    q = random_q(100)
    pos_d, jac_d = arm.fk_jacobian(q)
    pos_m, jac_m = sim.fk_jacobian(q)
    assert pos_d.shape == (100, 3) and jac_d.shape == (100, 3, 7)
    assert np.abs(pos_d - pos_m).max() <= 1e-9
    assert np.abs(jac_d - jac_m).max() <= 1e-9


def test_jacobian_matches_finite_differences(arm):
    q = random_q(50, seed=1)
    _, jac = arm.fk_jacobian(q)
    fd = central_difference(lambda x: arm.fk_jacobian(x)[0], q, 1e-6)
    # h = 1e-6: ε|x|/h ≈ 2e-10 m of rounding, h²|x‴|/6 of truncation (|x| ≈ 1 m): 1e-6 is
    # three orders above both.
    assert np.abs(jac - fd).max() <= 1e-6


def test_collision_pairs(arm):
    pairs = arm.collision_pairs()
    arm_geoms = ["link0", "link1", "link2", "link3", "link3_elbow", "link4", "link4_arm",
                 "link5", "link6", "link7", "hand", "finger1", "finger2"]
    # Arm geometries in scene order; world side: the world body's (the table), then each
    # object's, in objects order.
    world = ["table"] + [g for geoms in OBJECT_GEOMS for g in geoms]
    expected = [f"{a}|{w}" for a in arm_geoms for w in world]
    expected.remove("link0|table")  # the base stands on the table
    assert pairs == expected
    phi, normal, grad = arm.signed_distances(random_q(3))
    assert phi.shape == (3, len(pairs))
    assert normal.shape == (3, len(pairs), 3) and grad.shape == (3, len(pairs), 7)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=-1), 1.0, atol=1e-12)


def capsule_radii(sim, pairs: list[str]) -> np.ndarray:
    """Radius of each pair's arm geometry if it is a capsule, else 0: (P,)."""
    m = sim.model
    return np.array([m.geom(p.split("|")[0]).size[0]
                     if m.geom(p.split("|")[0]).type == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0
                     for p in pairs])


def segment_box_depth(a: np.ndarray, b: np.ndarray, half: np.ndarray) -> float:
    """Penetration depth of a segment a-b (3,) into an origin-centred box (3,) by the separating
    axis theorem: the least overlap over the box's face normals and the segment x edge axes."""
    u = b - a
    axes = list(np.eye(3)) + [np.cross(u, e) / np.linalg.norm(np.cross(u, e)) for e in np.eye(3)]
    return min(min(np.abs(n) @ half - min(a @ n, b @ n), max(a @ n, b @ n) + np.abs(n) @ half)
               for n in axes)


def test_signed_distances_match_mujoco(arm, sim):
    """MuJoCo's mj_geomDistance on the same geometry is the independent reference, except where
    a capsule's core segment is inside a box (deep penetration: MuJoCo does not return the least
    separating translation there); those are checked by the separating axis theorem."""
    m, d = sim.model, mujoco.MjData(sim.model)
    pairs = arm.collision_pairs()
    geoms = [[m.geom(name).id for name in pair.split("|")] for pair in pairs]
    radius = capsule_radii(sim, pairs)
    q = random_q(100, seed=2)
    phi, _, _ = arm.signed_distances(q)
    deep = (radius > 0) & (phi < -radius)
    assert (phi < 0).any() and deep.any(), "the sample should include penetrating pairs"
    for i, qi in enumerate(q):
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        d.qpos[:7] = qi
        mujoco.mj_kinematics(m, d)
        for k, (g1, g2) in enumerate(geoms):
            if not deep[i, k]:
                reference = mujoco.mj_geomDistance(m, d, g1, g2, 10.0, None)
                tol = 1e-12 if phi[i, k] > 0 else 1e-9
                assert abs(phi[i, k] - reference) <= tol, (pairs[k], phi[i, k], reference)
                continue
            R_box, p_box = d.geom_xmat[g2].reshape(3, 3), d.geom_xpos[g2]
            axis = d.geom_xmat[g1].reshape(3, 3)[:, 2] * m.geom_size[g1, 1]
            ends = [R_box.T @ (d.geom_xpos[g1] + s * axis - p_box) for s in (-1, 1)]
            reference = -segment_box_depth(*ends, m.geom_size[g2]) - radius[k]
            assert abs(phi[i, k] - reference) <= 1e-7, (pairs[k], phi[i, k], reference)


def test_segment_box_is_exact():
    rng = np.random.default_rng(3)
    a, b = rng.uniform(-1, 1, (2, 200, 3))
    half = rng.uniform(0.05, 0.4, (200, 3))
    p, d = _segment_box(a, b, half)

    def distance(t, i):
        x = a[i] + t * (b[i] - a[i])
        return np.linalg.norm(np.maximum(np.abs(x) - half[i], 0.0))

    assert (d == 0).any() and (d > 0).any()
    for i in range(200):
        best = minimize_scalar(distance, bounds=(0, 1), args=(i,), method="bounded",
                               options={"xatol": 1e-12})
        reference = min(best.fun, distance(0.0, i), distance(1.0, i))
        assert abs(d[i] - reference) <= 1e-9
        assert np.linalg.norm(np.maximum(np.abs(p[i]) - half[i], 0.0)) == pytest.approx(d[i])


def test_signed_distance_signs(arm, sim):
    lift = sim.solve_ik([[0.45, 0.0, 0.3]])
    touch = sim.solve_ik([[0.45, 0.0, 0.02]])  # fingertips 2 cm below the TCP: on the table
    press = sim.solve_ik([[0.45, 0.0, 0.01]])  # 1 cm into it
    pairs = arm.collision_pairs()
    fingers = [pairs.index("finger1|table"), pairs.index("finger2|table")]

    phi, _, _ = arm.signed_distances(np.vstack([arm.home_q(), lift, touch, press]))
    assert (phi[:2] > 0).all()
    assert np.abs(phi[2, fingers]).max() < 1e-3
    assert (phi[3, fingers] < 0).all()
    np.testing.assert_allclose(phi[3, fingers], -0.01, atol=1e-3)

    # Closed fingers lowered onto the top of the first object (a 5 cm cube).
    closed = DrakeArm(SCENE, finger_position=0.0, objects=OBJECTS)
    cube = closed.object_positions()[0]
    on_cube = sim.solve_ik([cube + [0.0, 0.0, 0.025 + 0.02]])
    phi, normal, _ = closed.signed_distances(on_cube)
    k = pairs.index(f"finger1|{OBJECT_GEOMS[0][0]}")
    assert abs(phi[0, k]) < 1e-3
    np.testing.assert_allclose(normal[0, k], [0, 0, 1], atol=1e-3)


def test_signed_distance_gradient_matches_finite_differences(arm, sim):
    rng = np.random.default_rng(4)
    lower, upper = arm.joint_limits()
    # Generic poses: near home, anywhere, and with the fingers pressed into the table.
    press = sim.solve_ik([[0.45, 0.0, 0.01]])
    q = np.vstack([
        np.clip(arm.home_q() + rng.normal(0, 0.3, (10, 7)), lower + 1e-3, upper - 1e-3),
        rng.uniform(lower + 1e-3, upper - 1e-3, (10, 7)),
        press + rng.normal(0, 0.02, (5, 7)),
    ])
    phi, _, grad = arm.signed_distances(q)
    fd = central_difference(lambda x: arm.signed_distances(x)[0], q, 1e-6)
    err = np.abs(grad - fd).max(axis=-1)
    scale = np.abs(fd).max(axis=-1)
    # Deep penetration (a capsule's core inside a box) comes from Drake's EPA, good to ~1e-5.
    radius = capsule_radii(sim, arm.collision_pairs())
    deep = (radius > 0) & (phi < -radius)
    assert (phi < 0).any() and deep.any()
    assert ((err <= 1e-7) | (err <= 1e-6 * scale))[~deep].all(), err[~deep].max()
    assert (err <= 1e-4 * scale)[deep].all(), err[deep].max()


def test_set_object_positions(arm):
    moved = DrakeArm(SCENE, objects=OBJECTS)
    start = moved.object_positions()
    np.testing.assert_allclose(start, [[0.55, 0.10, 0.025], [0.55, -0.10, 0.025]])
    pairs = moved.collision_pairs()
    k = pairs.index(f"hand|{OBJECT_GEOMS[0][0]}")
    before, _, _ = moved.signed_distances(moved.home_q())
    moved.set_object_positions(start + [0.0, 0.0, 0.1])
    np.testing.assert_allclose(moved.object_positions(), start + [0.0, 0.0, 0.1])
    after, _, _ = moved.signed_distances(moved.home_q())
    assert after[0, k] < before[0, k] - 0.05
    # The arm's kinematics do not depend on where the objects are.
    np.testing.assert_array_equal(moved.fk_jacobian(moved.home_q())[0], arm.fk_jacobian(arm.home_q())[0])


def test_objects_order_sets_the_world_columns(arm):
    backward = DrakeArm(SCENE, objects=OBJECTS[::-1])
    a, b = OBJECT_GEOMS[0][0], OBJECT_GEOMS[1][0]
    swap = {a: b, b: a}
    pairs = arm.collision_pairs()
    swapped = [f"{g}|{swap.get(w, w)}" for g, w in (p.split("|") for p in pairs)]
    assert backward.collision_pairs() == swapped
    order = [pairs.index(p) for p in backward.collision_pairs()]
    q = random_q(5, seed=5)
    np.testing.assert_array_equal(backward.signed_distances(q)[0],
                                  arm.signed_distances(q)[0][:, order])
    np.testing.assert_array_equal(backward.object_positions(), arm.object_positions()[::-1])


def test_without_objects_only_the_world_body_collides():
    bare = DrakeArm(SCENE)
    assert {p.split("|")[1] for p in bare.collision_pairs()} == {"table"}
    assert bare.object_positions().shape == (0, 3)


def test_unknown_objects_are_refused():
    with pytest.raises(ValueError, match=r"block_reach\.xml: no body 'nothing_here'"):
        DrakeArm(SCENE, objects=OBJECTS + ("nothing_here",))
