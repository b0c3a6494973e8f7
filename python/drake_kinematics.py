"""Drake side of legible: forward kinematics, translational Jacobians and signed distances of the
scene's arm, for the oracle's optimizer.

The scene is an MJCF file (e.g. studies/scenes/block_reach.xml) parsed by Drake's MJCF parser.
The arm side of every collision pair is the collision geometry of link0 and the bodies below it;
the world side is that on the world body, on the bodies welded to it (static furniture) and on
the task's scene objects (bodies named by the caller).
Batch methods take joint angles q of shape (N, 7) (joint1..joint7, radians; a single (7,) row is
taken as N = 1) and reuse one Drake context.
"""

import importlib.metadata
import logging
import xml.etree.ElementTree as ET

import numpy as np
from pydrake.geometry import Box, Capsule, HalfSpace, QueryObject
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

ARM_JOINTS = tuple(f"joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("finger_joint1", "finger_joint2")
EE_BODY = "ee"
ARM_BASE = "link0"
_ORIGIN = np.zeros(3)
# A capsule whose core segment is closer than this to a box is treated as deeply penetrating.
_CORE_CONTACT = 1e-9


def versions() -> dict:
    """Versions of the engines this module uses: {"drake": "1.51.1"}."""
    return {"drake": importlib.metadata.version("drake")}


class _Collect(logging.Handler):
    """Keeps the messages of log records."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def _parse_quietly(plant, mjcf_path: str) -> list[str]:
    """Adds the MJCF file's models to the plant; returns the parser's warnings (Drake ignores
    MuJoCo-only elements such as tendons, keyframes and sites) instead of printing them."""
    logger = logging.getLogger("drake")
    collect, propagate = _Collect(), logger.propagate
    logger.addHandler(collect)
    logger.propagate = False
    try:
        Parser(plant).AddModels(mjcf_path)
    finally:
        logger.removeHandler(collect)
        logger.propagate = propagate
    return collect.messages


def read_home_q(mjcf_path: str) -> np.ndarray:
    """The arm part (first 7 entries) of the MJCF keyframe "home", which Drake ignores: (7,)."""
    for key in ET.parse(mjcf_path).getroot().iter("key"):
        if key.get("name") == "home":
            return np.array([float(v) for v in key.get("qpos").split()[:7]])
    raise ValueError(f'{mjcf_path}: no <key name="home">')


def _as_batch(q) -> np.ndarray:
    """Joint angles as a float array (N, 7); a single (7,) configuration becomes N = 1."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.ndim != 2 or q.shape[1] != 7:
        raise ValueError(f"expected joint angles of shape (N, 7), got {q.shape}")
    return q


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis, broadcasting (np.cross is slow on small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _segment_box(a: np.ndarray, b: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact closest point of segments to origin-centred axis-aligned boxes.

    a, b: segment ends (..., 3); half: box half extents (..., 3). Returns the segment's point
    closest to the box, p (..., 3), and its distance d (...,), 0 where the segment meets the box.
    Along the segment a + t (b - a), t in [0, 1], the squared distance
    sum_i max(|a_i + t u_i| - h_i, 0)^2 is a convex piecewise quadratic whose pieces end where a
    coordinate crosses a face plane; the minimum is the best of the pieces' clamped minima.
    """
    u = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        crossings = np.concatenate([(half - a) / u, (-half - a) / u], axis=-1)
    crossings = np.where(np.isfinite(crossings), crossings, 0.0)
    ends = np.broadcast_to([0.0, 1.0], a.shape[:-1] + (2,))
    t = np.sort(np.clip(np.concatenate([ends, crossings], axis=-1), 0.0, 1.0), axis=-1)
    lo, hi = t[..., :-1], t[..., 1:]  # (..., 7) pieces
    a_, u_, h_ = a[..., None, :], u[..., None, :], half[..., None, :]
    mid = a_ + 0.5 * (lo + hi)[..., None] * u_
    side = np.sign(mid) * (np.abs(mid) > h_)  # -1 / +1 beyond a face plane on that axis, else 0
    active = side != 0
    num = -(u_ * (a_ - side * h_) * active).sum(-1)
    den = (u_ * u_ * active).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_star = np.clip(np.where(den > 0, num / den, lo), lo, hi)
    p = a_ + t_star[..., None] * u_
    d2 = (np.maximum(np.abs(p) - h_, 0.0) ** 2).sum(-1)
    best = np.argmin(d2, axis=-1)[..., None]
    p_best = np.take_along_axis(p, best[..., None], axis=-2)[..., 0, :]
    return p_best, np.sqrt(np.take_along_axis(d2, best, axis=-1)[..., 0])


class DrakeArm:
    """Kinematics and signed distances of the 7-joint arm of an MJCF scene.

    mjcf_path: the scene. finger_position: each finger joint's fixed value in every query (m;
    0.04 is fully open). objects: names of the task's scene objects (bodies of the scene), in
    the task's order; their collision geometry joins the world side of the collision pairs.
    """

    def __init__(self, mjcf_path: str, finger_position: float = 0.04, objects=()):
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
        self._parser_warnings = _parse_quietly(plant, mjcf_path)
        plant.Finalize()
        self._diagram = builder.Build()
        self._plant = plant
        self._root_context = self._diagram.CreateDefaultContext()
        self._context = plant.GetMyMutableContextFromRoot(self._root_context)
        self._home_q = read_home_q(mjcf_path)

        joints = [plant.GetJointByName(name) for name in ARM_JOINTS]
        self._arm_q_index = np.array([j.position_start() for j in joints])
        self._lower = np.array([j.position_lower_limits()[0] for j in joints])
        self._upper = np.array([j.position_upper_limits()[0] for j in joints])
        self._arm_joints = joints
        self._ee_frame = plant.GetBodyByName(EE_BODY).body_frame()
        self._ee_index = int(self._ee_frame.body().index())
        self._world_frame = plant.world_frame()
        self._objects = []
        for name in objects:
            if not plant.HasBodyNamed(name):
                raise ValueError(f"{mjcf_path}: no body {name!r} (named as a scene object)")
            self._objects.append(plant.GetBodyByName(name))
        # The objects set_object_positions moves: the free (floating) ones, in objects order.
        self._free_objects = [b for b in self._objects if b.is_floating_base_body()]
        self._body_poses = plant.get_body_poses_output_port()

        # Full position vector (arm, fingers, objects); only the arm part changes.
        self._q_full = plant.GetPositions(self._context).copy()
        for name in FINGER_JOINTS:
            self._q_full[plant.GetJointByName(name).position_start()] = finger_position
        plant.SetPositions(self._context, self._q_full)

        self._inspector = scene_graph.model_inspector()
        self._make_pairs(self._inspector)

    def _make_pairs(self, inspector) -> None:
        """Builds the fixed pair list: every (arm geometry, world geometry) pair that SceneGraph
        does not filter (filtered pairs, like the base welded onto the table, never change).

        Arm geometries: those on link0 and the bodies below it. World geometries, in column
        order: those on the world body, then on the bodies welded to it (a scene's static
        furniture, as Franka Kitchen's counters and oven), then each object's, in objects order;
        within a body in SceneGraph's (stable) geometry order. A moving body that is neither
        (an object the task does not name) is in no pair, nor is a half space (a floor plane):
        Drake has no capsule or box distance to one, and a scene's arm must not reach its floor
        (Franka Kitchen's is 1.8 m below the arm's base)."""
        plant = self._plant
        arm_bodies = self._arm_subtree()
        world = plant.world_body()
        welded = [b for b in plant.GetBodiesWeldedTo(world)
                  if b.index() != world.index() and int(b.index()) not in arm_bodies]
        world_bodies = [int(world.index())] + [int(b.index()) for b in welded]
        world_bodies += [int(b.index()) for b in self._objects if int(b.index()) not in world_bodies]
        arm, on_body = [], {index: [] for index in world_bodies}
        for gid in inspector.GetAllGeometryIds():
            if inspector.GetProximityProperties(gid) is None:
                continue
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            name = inspector.GetName(gid).rsplit("::", 1)[-1]  # drop the model-instance scope
            if int(body.index()) in on_body:
                if not isinstance(inspector.GetShape(gid), HalfSpace):
                    on_body[int(body.index())].append((name, gid))
            elif int(body.index()) in arm_bodies:
                arm.append((name, gid, body))
            # else: a moving body that is not one of the task's objects: not in any pair.
        world = [entry for index in world_bodies for entry in on_body[index]]
        if not world:
            raise ValueError("scene has no collision geometry on the world body or the objects")

        # Arm bodies with collision geometry, and which arm joints move each of them.
        bodies = list({int(body.index()): body for _, _, body in arm})
        self._arm_body_index = bodies
        slot = {index: b for b, index in enumerate(bodies)}
        self._body_joint_mask = np.array([
            [index in {int(i) for i in plant.GetBodiesKinematicallyAffectedBy([j.index()])}
             for j in self._arm_joints]
            for index in bodies + [self._ee_index]], dtype=float)
        if not self._body_joint_mask[-1].all():
            raise ValueError(f"body {EE_BODY!r} is not moved by every arm joint")
        self._body_joint_mask = self._body_joint_mask[:-1]

        self._world_ids = [gid for _, gid in world]
        shapes = [inspector.GetShape(gid) for gid in self._world_ids]
        self._world_half = [s.size() / 2 if isinstance(s, Box) else None for s in shapes]

        names, arm_ids, world_slot, body_slot, X_BG, capsule = [], [], [], [], [], []
        for name, gid, body in arm:
            shape = inspector.GetShape(gid)
            for w, (world_name, _) in enumerate(world):
                if inspector.CollisionFiltered(gid, self._world_ids[w]):
                    continue
                names.append(f"{name}|{world_name}")
                arm_ids.append(gid)
                world_slot.append(w)
                body_slot.append(slot[int(body.index())])
                X_BG.append(inspector.GetPoseInFrame(gid).GetAsMatrix4())
                # Capsule/box has a closed form (_capsule_distances). SceneGraph answers it
                # by GJK, which for curved shapes was measured up to 7e-4 m off in distance and
                # ~1e-4 m off in witness points: too far for exact gradients.
                if isinstance(shape, Capsule) and self._world_half[w] is not None:
                    capsule.append((shape.radius(), shape.length() / 2))
                else:
                    capsule.append((np.nan, np.nan))
        self._pair_names = names
        self._pair_arm_ids = arm_ids
        self._pair_world_ids = [self._world_ids[w] for w in world_slot]
        self._pair_world = np.array(world_slot)
        self._pair_body = np.array(body_slot)
        self._pair_X_BG = np.array(X_BG)
        self._pair_capsule = np.array(capsule)
        self._capsule_pairs = np.flatnonzero(~np.isnan(self._pair_capsule[:, 0]))
        self._drake_pairs = np.flatnonzero(np.isnan(self._pair_capsule[:, 0]))

    def _arm_subtree(self) -> set[int]:
        """Indices of link0 and every body below it: the arm's bodies."""
        plant = self._plant
        children = {}
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            children.setdefault(int(joint.parent_body().index()), []).append(
                int(joint.child_body().index()))
        found, stack = set(), [int(plant.GetBodyByName(ARM_BASE).index())]
        while stack:
            body = stack.pop()
            found.add(body)
            stack.extend(children.get(body, []))
        return found

    def _set_q(self, q: np.ndarray) -> None:
        """Sets the arm joints (7,) in the shared context."""
        self._q_full[self._arm_q_index] = q
        self._plant.SetPositions(self._context, self._q_full)

    def _query(self) -> QueryObject:
        """SceneGraph's query object at the context's configuration."""
        return self._plant.get_geometry_query_input_port().Eval(self._context)

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position of the `ee` frame origin and its translational Jacobian.

        q: (N, 7). Returns pos (N, 3) in metres and jac (N, 3, 7) = d pos / d q.
        """
        q = _as_batch(q)
        pos = np.empty((len(q), 3))
        jac = np.empty((len(q), 3, 7))
        for i, qi in enumerate(q):
            self._set_q(qi)
            pos[i] = self._plant.EvalBodyPoseInWorld(self._context, self._ee_frame.body()).translation()
            jac[i] = self._plant.CalcJacobianTranslationalVelocity(
                self._context, JacobianWrtVariable.kQDot, self._ee_frame, _ORIGIN,
                self._world_frame, self._world_frame)[:, self._arm_q_index]
        return pos, jac

    def collision_pairs(self) -> list[str]:
        """Names "armgeom|worldgeom" of the pairs signed_distances reports, in its column order."""
        return list(self._pair_names)

    def signed_distances(self, q: np.ndarray, closed_form: bool = True
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Signed distance of every collision pair and its gradient.

        q: (N, 7). closed_form: capsule/box pairs by the exact closed form (default) rather than
        by SceneGraph's GJK, which is up to ~1e-3 m off for capsules (False is for cross-checks).
        Returns, for the P pairs of collision_pairs():
          phi (N, P): signed distance in metres, negative when penetrating;
          normal (N, P, 3): unit witness normal in the world frame, from the world geometry
            towards the arm geometry;
          grad (N, P, 7): d phi / d q = normal . J(witness point on the arm body).
        """
        q = _as_batch(q)
        n, n_pairs = len(q), len(self._pair_names)
        X_WB = np.empty((n, len(self._arm_body_index), 4, 4))  # arm body poses
        p_WE = np.empty((n, 3))  # ee origin
        J_E = np.empty((n, 6, 7))  # ee spatial Jacobian [w; v] at its origin
        phi = np.empty((n, n_pairs))
        normal = np.empty((n, n_pairs, 3))
        p_GC = np.empty((n, n_pairs, 3))  # witness point on the arm geometry, geometry frame
        drake_pairs = self._drake_pairs if closed_form else range(n_pairs)
        for i, qi in enumerate(q):
            self._set_q(qi)
            poses = self._body_poses.Eval(self._context)
            for b, index in enumerate(self._arm_body_index):
                X_WB[i, b] = poses[index].GetAsMatrix4()
            p_WE[i] = poses[self._ee_index].translation()
            J_E[i] = self._plant.CalcJacobianSpatialVelocity(
                self._context, JacobianWrtVariable.kQDot, self._ee_frame, _ORIGIN,
                self._world_frame, self._world_frame)[:, self._arm_q_index]
            self._drake_distances(drake_pairs, phi[i], normal[i], p_GC[i])
        X_WG = X_WB[:, self._pair_body] @ self._pair_X_BG  # (N, P, 4, 4) arm geometry poses
        witness = (X_WG[..., :3, :3] @ p_GC[..., None])[..., 0] + X_WG[..., :3, 3]
        if closed_form and len(self._capsule_pairs):
            self._capsule_distances(q, X_WG, phi, normal, p_GC, witness)

        # Joint j moves every body after it by the same world twist (w_j, v_j), v_j taken at the
        # world origin: v_j = v_E,j - w_j x p_WE. A witness point p then moves at v_j + w_j x p,
        # so d phi / d q_j = n . v_j + (p x n) . w_j, for the joints that move its body.
        w = J_E[:, :3]
        v = J_E[:, 3:] + np.swapaxes(_cross(p_WE[:, None, :], np.swapaxes(w, 1, 2)), 1, 2)
        grad = normal @ v + _cross(witness, normal) @ w
        return phi, normal, grad * self._body_joint_mask[self._pair_body]

    def _drake_distances(self, pairs, phi, normal, p_GC) -> None:
        """SceneGraph's signed distances of the given pair indices at the context's configuration.

        Writes those rows of phi (P,), normal (P, 3) and p_GC (P, 3), the witness point on the
        arm geometry in that geometry's frame."""
        query = self._query()
        for k in pairs:
            arm_id = self._pair_arm_ids[k]
            result = query.ComputeSignedDistancePairClosestPoints(arm_id, self._pair_world_ids[k])
            phi[k] = result.distance
            if result.id_A == arm_id:
                normal[k], p_GC[k] = result.nhat_BA_W, result.p_ACa
            else:
                normal[k], p_GC[k] = -result.nhat_BA_W, result.p_BCb

    def _capsule_distances(self, q, X_WG, phi, normal, p_GC, witness) -> None:
        """Closed-form signed distances of the capsule/box pairs for all N configurations.

        q (N, 7): the configurations; X_WG (N, P, 4, 4): their arm geometry poses. Overwrites the
        capsule pairs' columns of phi (N, P), normal (N, P, 3) and witness (N, P, 3, world).
        A capsule is its core segment grown by its radius, so phi = dist(segment, box) - radius.
        Where the segment itself meets the box that has no normal, and SceneGraph's penetration
        answer is used instead.
        """
        pairs = self._capsule_pairs
        radius, half_length = self._pair_capsule[pairs].T
        query = self._query()
        X_WW = np.array([query.GetPoseInWorld(gid).GetAsMatrix4() for gid in self._world_ids])
        X_WBox = X_WW[self._pair_world[pairs]]  # (K, 4, 4)
        R, origin = X_WBox[:, :3, :3], X_WBox[:, :3, 3]
        half = np.array([self._world_half[w] for w in self._pair_world[pairs]])  # (K, 3)

        X = X_WG[:, pairs]  # (N, K, 4, 4)
        axis = X[..., :3, 2] * half_length[:, None]  # a capsule's axis is its z
        centre = X[..., :3, 3] - origin
        seg_a = np.einsum("kji,nkj->nki", R, centre - axis)  # segment ends in the box frame
        seg_b = np.einsum("kji,nkj->nki", R, centre + axis)
        p, d = _segment_box(seg_a, seg_b, np.broadcast_to(half, seg_a.shape))

        outside = d > _CORE_CONTACT
        n_box = (p - np.clip(p, -half, half)) / np.where(outside, d, 1.0)[..., None]
        n_W = np.einsum("kij,nkj->nki", R, n_box)
        phi[:, pairs] = d - radius
        normal[:, pairs] = n_W
        witness[:, pairs] = np.einsum("kij,nkj->nki", R, p) + origin - radius[:, None] * n_W

        for i in np.flatnonzero(~outside.all(axis=1)):
            deep = pairs[~outside[i]]
            self._set_q(q[i])
            self._drake_distances(deep, phi[i], normal[i], p_GC[i])
            witness[i, deep] = ((X_WG[i, deep, :3, :3] @ p_GC[i, deep, :, None])[..., 0]
                                + X_WG[i, deep, :3, 3])

    def set_object_positions(self, xyz: np.ndarray) -> None:
        """Moves the K free-body objects (in objects order) to the positions xyz (K, 3),
        unrotated."""
        xyz = np.asarray(xyz, dtype=float).reshape(len(self._free_objects), 3)
        for body, p in zip(self._free_objects, xyz):
            self._plant.SetFreeBodyPose(self._context, body, RigidTransform(p))
        self._q_full = self._plant.GetPositions(self._context).copy()

    def object_positions(self) -> np.ndarray:
        """World positions of the K free-body objects' origins, in objects order: (K, 3)."""
        return np.array([self._plant.EvalBodyPoseInWorld(self._context, b).translation()
                         for b in self._free_objects]).reshape(len(self._free_objects), 3)

    def handle_path(self, obj: str, geom: str, positions) -> np.ndarray:
        """Where geometry `geom` (an object's handle) lies with body `obj`'s joint at each of
        `positions` (rad or m), the other joints as in the shared context: (K, 3) world
        positions of the geometry's frame (the Drake counterpart of SceneSim.handle_path;
        a free body's positions are ignored but their count). The context is restored after."""
        plant, inspector = self._plant, self._inspector
        if not plant.HasBodyNamed(obj):
            raise ValueError(f"no body {obj!r}")
        body = plant.GetBodyByName(obj)
        frame = plant.GetBodyFrameIdOrThrow(body.index())
        ids = [g for g in inspector.GetGeometries(frame)
               if inspector.GetName(g).rsplit("::", 1)[-1] == geom]
        if not ids:
            raise ValueError(f"geom {geom!r} is not on body {obj!r}")
        X_BG = inspector.GetPoseInFrame(ids[0])
        joints = [plant.get_joint(j) for j in plant.GetJointIndices()
                  if plant.get_joint(j).child_body().index() == body.index()
                  and plant.get_joint(j).num_positions() == 1]
        saved = plant.GetPositions(self._context).copy()
        out = []
        for value in np.atleast_1d(np.asarray(positions, dtype=float)):
            q = saved.copy()
            if joints:
                q[joints[0].position_start()] = value
            plant.SetPositions(self._context, q)
            out.append((plant.EvalBodyPoseInWorld(self._context, body) @ X_BG).translation())
        plant.SetPositions(self._context, saved)
        return np.array(out).reshape(-1, 3)

    def parser_warnings(self) -> list[str]:
        """The warnings Drake's MJCF parser gave for the scene (about elements it ignores)."""
        return list(self._parser_warnings)

    def home_q(self) -> np.ndarray:
        """The arm's home configuration (the MJCF keyframe "home"): (7,)."""
        return self._home_q.copy()

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits of joint1..joint7: ((7,), (7,)) radians."""
        return self._lower.copy(), self._upper.copy()
