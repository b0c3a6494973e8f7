"""MuJoCo side of legible: batched simulation of an MJCF scene (a 7-joint arm with a two-finger
gripper, and the task's scene objects, e.g. studies/scenes/block_reach.xml) with a task-space
controller, for demonstrations and policy rollouts.

One MjModel is shared by n_envs MjData. Physics runs at the model's timestep (500 Hz); every
control step (control_hz, 20 Hz by default) takes one command per environment, then advances
each environment by n_substeps = physics rate / control rate (25) physics steps. All batch
arrays have the environment first (N = n_envs).
"""

import numpy as np
import mujoco

ARM_JOINTS = tuple(f"joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("finger_joint1", "finger_joint2")
EE_BODY = "ee"
GRIPPER_ACTUATOR = "gripper"
HOME_KEY = "home"
CONTROLLER_TEXT = "legible:controller"
CLAMP_LIMITS = "clamp-limits"
WRIST = "wrist"


def versions() -> dict:
    """Versions of the engines this module uses: {"mujoco": "4.0.1"}."""
    return {"mujoco": mujoco.__version__}


def _first_joint_type(model: mujoco.MjModel, body: int):
    """MuJoCo's type (mjtJoint) of a body's first joint, or None if it has no joint."""
    if not model.body_jntnum[body]:
        return None
    return mujoco.mjtJoint(model.jnt_type[model.body_jntadr[body]])


class SceneError(ValueError):
    """A scene MuJoCo refuses to load, said as one line naming the file (no traceback)."""


def _geom_origin(m: mujoco.MjModel, d: mujoco.MjData, g: int) -> np.ndarray:
    """World position (3,) of geom g's frame as the file places it. MuJoCo moves a mesh geom's
    frame to the mesh's own centre and axes (mesh_pos, mesh_quat); that is undone here, so a
    mesh lies where Drake, which keeps the written frame, puts it. Other geoms: geom_xpos."""
    if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH:
        return d.geom_xpos[g].copy()
    mesh = m.geom_dataid[g]
    shift = np.zeros(9)
    mujoco.mju_quat2Mat(shift, m.mesh_quat[mesh])
    written = d.geom_xmat[g].reshape(3, 3) @ shift.reshape(3, 3).T
    return d.geom_xpos[g] - written @ m.mesh_pos[mesh]


def _moves_with(m: mujoco.MjModel, geom_body: int, body: int) -> bool:
    """Whether a geom of `geom_body` is rigidly on `body`: it is that body, or a descendant
    welded to it (no joint on the way up)."""
    while geom_body != body:
        if m.body_jntnum[geom_body] or geom_body == 0:
            return False
        geom_body = int(m.body_parentid[geom_body])
    return True


def _custom_text(m: mujoco.MjModel, name: str) -> str | None:
    """The data of the scene's <custom><text name=name>, None if it has none."""
    index = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, name)
    if index < 0:
        return None
    start = m.text_adr[index]
    return bytes(m.text_data[start:start + m.text_size[index] - 1]).decode()


def load_model(mjcf_path: str) -> mujoco.MjModel:
    """The scene's model; MuJoCo's refusal (a keyframe that does not match the bodies, an XML
    error) as a SceneError naming the file."""
    try:
        return mujoco.MjModel.from_xml_path(mjcf_path)
    except ValueError as error:
        message = " ".join(str(error).split())
        raise SceneError(f"{mjcf_path}: MuJoCo cannot load it: {message}") from None


def free_bodies(mjcf_path: str) -> list[str]:
    """Names of the scene's bodies whose first joint is free, in body-id order."""
    m = load_model(mjcf_path)
    return [m.body(b).name for b in range(m.nbody)
            if _first_joint_type(m, b) == mujoco.mjtJoint.mjJNT_FREE]


def _object_root(m: mujoco.MjModel, body: int, objects: dict) -> str:
    """What a body belongs to: the task object whose subtree holds it (by name), "the arm"
    (link0's subtree), "body <name>" (another top-level body), or "the world" (worldbody
    geoms)."""
    arm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "link0")
    while body > 0:
        name = m.body(body).name
        if name in objects:
            return name
        if body == arm:
            return "the arm"
        parent = int(m.body_parentid[body])
        if parent == 0:
            return f"body {name or body}"
        body = parent
    return "the world"


class _Object:
    """One observed object: its first column in observe()'s "objects", whether its body's
    first joint is free, the body id, that joint's qpos address, and the (qpos address, width)
    of each joint its state is made of (None: the body's own state)."""

    def __init__(self, column: int, free: bool, body: int, adr: int, joints):
        self.column, self.free, self.body, self.adr, self.joints = column, free, body, adr, joints

    def width(self) -> int:
        if self.joints is not None:
            return sum(width for _, width in self.joints)
        return 3 if self.free else 1

    def pose_width(self) -> int:
        if self.joints is not None:
            return self.width()
        return 7 if self.free else 1


class SceneSim:
    """n_envs copies of an MJCF scene.

    mjcf_path: the scene; control_hz: control rate (must divide the physics rate);
    objects: the task's scene objects, in the task's order, each a body of the model (its
    name) or a body with the joints whose positions are its state ((name, [joint, ...]), as
    D4RL's OBS_ELEMENT_INDICES pick them). A named body's state is its world position (3
    numbers) if its first joint is free, the joint's position (1 number) if hinge or slide;
    with joints, their positions concatenated (a free joint's 7: position and quaternion
    w, x, y, z). jitter_m: half-width of the uniform jitter of each free object's (or free
    joint's) x and y at reset (m).
    """

    # Task-space controller, per control step (see _ik_step):
    MAX_STEP = 0.04  # m, largest end-effector displacement asked for in one step
    ROT_WEIGHT = 0.5  # weight of the orientation task (keep the hand as at home) vs position
    DAMPING = 0.05  # lambda of the damped least squares
    NULL_GAIN = 0.1  # fraction of the way back to the home posture, in the task's null space
    LIMIT_MARGIN = 0.01  # rad kept clear of every joint limit

    def __init__(self, mjcf_path: str, n_envs: int, control_hz: float = 20.0,
                 objects=(), jitter_m: float = 0.0):
        self.model = load_model(mjcf_path)
        m = self.model
        ratio = 1.0 / (control_hz * m.opt.timestep)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"control rate {control_hz} Hz does not divide the physics rate "
                             f"{1.0 / m.opt.timestep:g} Hz")
        self.n_substeps = int(round(ratio))
        self.control_dt = self.n_substeps * m.opt.timestep
        self.n_envs = n_envs
        self.jitter_m = jitter_m
        self.data = [mujoco.MjData(m) for _ in range(n_envs)]
        self._scratch = mujoco.MjData(m)

        self._arm_qpos = np.array([m.joint(n).qposadr[0] for n in ARM_JOINTS])
        self._arm_dof = np.array([m.joint(n).dofadr[0] for n in ARM_JOINTS])
        self._finger_qpos = np.array([m.joint(n).qposadr[0] for n in FINGER_JOINTS])
        self._objects = self._object_layout(mjcf_path, list(objects))
        # qpos addresses of the free objects' joints (x, y, z first), in objects order.
        self._free_qpos = [adr for o in self._objects
                           for adr in ([o.adr] if o.joints is None and o.free
                                       else [a for a, width in o.joints or () if width == 7])]
        self._ee_body = m.body(EE_BODY).id
        self._arm_act = np.array([self._actuator_for(n) for n in ARM_JOINTS])
        # kv / kp of each arm servo (s): a position actuator's gain is kp, its bias
        # [0, −kp, −kv].
        self._velocity_lead = -m.actuator_biasprm[self._arm_act, 2] / m.actuator_gainprm[self._arm_act, 0]
        self._gripper_act = m.actuator(GRIPPER_ACTUATOR).id
        self._gripper_range = m.actuator_ctrlrange[self._gripper_act].copy()
        self._home_key = m.key(HOME_KEY).id

        self._lower, self._upper = m.jnt_range[[m.joint(n).id for n in ARM_JOINTS]].T
        self._home_q = m.key_qpos[self._home_key][self._arm_qpos].copy()
        # Orientation the controller holds: the end effector's at home (gripper down in the
        # table scenes, pointing at the kitchen in franka_kitchen.xml).
        mujoco.mj_resetDataKeyframe(m, self._scratch, self._home_key)
        mujoco.mj_kinematics(m, self._scratch)
        self._R_hold = self._scratch.xmat[self._ee_body].reshape(3, 3).copy()
        # The scene's controller modes (<custom><text name="legible:controller" data=…/>, a
        # space-separated set): "clamp-limits" holds a joint at its limit and moves the others
        # (_clamped_step); "wrist" makes the action's fifth number a wrist angle (step).
        modes = (_custom_text(m, CONTROLLER_TEXT) or "").split()
        unknown = [mode for mode in modes if mode not in (CLAMP_LIMITS, WRIST)]
        if unknown:
            raise SceneError(f"{mjcf_path}: {CONTROLLER_TEXT} names {unknown[0]!r}; its modes are "
                             f"{CLAMP_LIMITS!r} and {WRIST!r} (none: the step is scaled back at "
                             "a limit, and the action has no wrist angle)")
        self.clamp_limits = CLAMP_LIMITS in modes
        self.wrist = WRIST in modes

    def _object_layout(self, mjcf_path: str, objects: list) -> list:
        """Per object, an _Object; raises ValueError for a name that is no body, a body
        without a free, hinge or slide first joint, or a joint the model lacks."""
        m = self.model
        names = [entry if isinstance(entry, str) else entry[0] for entry in objects]
        if len(set(names)) != len(names):
            raise ValueError(f"{mjcf_path}: objects {names} name a body twice")
        layout, column = [], 0
        for entry in objects:
            name, joint_names = (entry, None) if isinstance(entry, str) else (entry[0],
                                                                              list(entry[1]))
            body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
            if body < 0:
                jointed = [m.body(b).name for b in range(m.nbody) if m.body_jntnum[b]]
                raise ValueError(f"{mjcf_path}: no body {name!r}; the bodies with a joint are "
                                 f"{jointed}")
            kind = _first_joint_type(m, body)
            if kind not in (mujoco.mjtJoint.mjJNT_FREE, mujoco.mjtJoint.mjJNT_HINGE,
                            mujoco.mjtJoint.mjJNT_SLIDE):
                what = ("no joint" if kind is None
                        else f"a {kind.name.removeprefix('mjJNT_').lower()} joint")
                raise ValueError(f"{mjcf_path}: object body {name!r} has {what}; an object needs "
                                 "a free, hinge or slide (first) joint")
            free = kind == mujoco.mjtJoint.mjJNT_FREE
            joints = None
            if joint_names:
                joints = []
                for joint in joint_names:
                    index = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
                    if index < 0:
                        raise ValueError(f"{mjcf_path}: object {name!r}: no joint {joint!r}")
                    width = 7 if m.jnt_type[index] == mujoco.mjtJoint.mjJNT_FREE else 1
                    joints.append((int(m.jnt_qposadr[index]), width))
            layout.append(_Object(column, free, body, int(m.jnt_qposadr[m.body_jntadr[body]]),
                                  joints))
            column += layout[-1].width()
        return layout

    def object_widths(self) -> list[int]:
        """Width of each object's state in observe()'s "objects", in objects order: 3 for a
        free body (world position), 1 for a hinge or slide joint (its position); with joints,
        the sum of theirs (7 a free joint, 1 a hinge or slide)."""
        return [o.width() for o in self._objects]

    def object_pose_widths(self) -> list[int]:
        """Width of each object's pose in observe()'s "object_poses", in objects order: 7 for a
        free body (world position x, y, z and orientation quaternion w, x, y, z), 1 for a hinge
        or slide joint (its position); with joints, their positions as in its state."""
        return [o.pose_width() for o in self._objects]

    def _actuator_for(self, joint_name: str) -> int:
        """Index of the actuator driving a joint."""
        jid = self.model.joint(joint_name).id
        for a in range(self.model.nu):
            if (self.model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                    and self.model.actuator_trnid[a, 0] == jid):
                return a
        raise ValueError(f"no actuator drives {joint_name}")

    def home_q(self) -> np.ndarray:
        """The arm's home configuration (keyframe "home"): (7,)."""
        return self._home_q.copy()

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits of joint1..joint7: ((7,), (7,)) radians."""
        return self._lower.copy(), self._upper.copy()

    def reset(self, seeds: list[int]) -> dict:
        """Puts every environment at the home keyframe, with each free object's x and y
        jittered uniformly in +-jitter_m by numpy.random.default_rng(seed), one (n_free, 2)
        draw in objects order (same seed, same positions; no draw without free objects).

        seeds: n_envs integers. Returns observe().
        """
        if len(seeds) != self.n_envs:
            raise ValueError(f"expected {self.n_envs} seeds, got {len(seeds)}")
        for d, seed in zip(self.data, seeds):
            mujoco.mj_resetDataKeyframe(self.model, d, self._home_key)
            if self._free_qpos:
                offsets = np.random.default_rng(seed).uniform(-self.jitter_m, self.jitter_m,
                                                              (len(self._free_qpos), 2))
                for adr, offset in zip(self._free_qpos, offsets):
                    d.qpos[adr:adr + 2] += offset
            mujoco.mj_forward(self.model, d)
        return self.observe()

    def action_dim(self) -> int:
        """D_a of the scene's action: end-effector position (3) and gripper (1), and the wrist
        angle (1) where the scene's controller has the "wrist" mode."""
        return 5 if self.wrist else 4

    def held_orientations(self, wrist: np.ndarray) -> np.ndarray:
        """The orientations (N, 3, 3) the controller holds at wrist angles (N,) rad: home's
        end-effector orientation turned by each angle about its own z axis (the approach axis;
        what joint 7 turns), R_home Rz(wrist)."""
        c, s = np.cos(wrist), np.sin(wrist)
        turn = np.zeros((len(wrist), 3, 3))
        turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1] = c, -s, s, c
        turn[:, 2, 2] = 1.0
        return self._R_hold[None] @ turn

    def step(self, ee_targets: np.ndarray, gripper: np.ndarray,
             wrist: np.ndarray | None = None) -> dict:
        """One control step toward end-effector position targets.

        ee_targets: (N, 3) world positions (m); gripper: (N,) in [-1, 1], -1 open, +1 closed;
        wrist: (N,) rad, the held orientation turned about the approach axis
        (held_orientations), required where the scene's controller has the "wrist" mode and
        refused where it has not. Each arm's joint targets move by one damped-least-squares
        step from its current configuration (see _ik_step); then the physics runs one control
        period. Returns observe().
        """
        if self.wrist != (wrist is not None):
            raise ValueError("this scene's controller takes a wrist angle (its legible:controller "
                             "has 'wrist')" if self.wrist else
                             "this scene's controller takes no wrist angle")
        held = None
        if wrist is not None:
            held = self.held_orientations(np.asarray(wrist, dtype=float).reshape(self.n_envs))
        ee_targets = np.asarray(ee_targets, dtype=float).reshape(self.n_envs, 3)
        q = np.array([d.qpos[self._arm_qpos] for d in self.data])
        return self.step_joints(q + self._ik_step(self.data, q, ee_targets, held), gripper)

    def step_joints(self, q_targets: np.ndarray, gripper: np.ndarray,
                    qd_targets: np.ndarray | None = None) -> dict:
        """One control step with joint position targets (e.g. a planned joint trajectory).

        q_targets: (N, 7) radians; gripper: (N,) in [-1, 1]; qd_targets: (N, 7) rad/s, the
        trajectory's velocity at q_targets (None: a target at rest). A position servo exerts
        kp (ctrl − q) − kv q̇, which lags a moving target; aiming it at
        ctrl = q* + (kv / kp) q̇* makes that kp (q* − q) + kv (q̇* − q̇), a PD on position and
        velocity, which follows a planned trajectory without the lag. The servo targets are
        clipped to the joint limits. Returns observe().
        """
        q_targets = np.asarray(q_targets, dtype=float).reshape(self.n_envs, 7)
        if qd_targets is not None:
            q_targets = q_targets + self._velocity_lead * np.asarray(
                qd_targets, dtype=float).reshape(self.n_envs, 7)
        q_targets = np.clip(q_targets, self._lower + self.LIMIT_MARGIN, self._upper - self.LIMIT_MARGIN)
        opening = self._gripper_ctrl(np.asarray(gripper, dtype=float).reshape(self.n_envs))
        for d, q, g in zip(self.data, q_targets, opening):
            d.ctrl[self._arm_act] = q
            d.ctrl[self._gripper_act] = g
            mujoco.mj_step(self.model, d, nstep=self.n_substeps)
            # mj_step leaves positions-derived quantities one integration behind qpos.
            mujoco.mj_kinematics(self.model, d)
            mujoco.mj_comPos(self.model, d)
        return self.observe()

    def _gripper_ctrl(self, command: np.ndarray) -> np.ndarray:
        """Gripper command (N,) in [-1, 1] to the actuator's target (N,): each finger's opening,
        upper end of its range when -1 (open), lower end when +1 (closed)."""
        lo, hi = self._gripper_range
        return hi + (lo - hi) * (np.clip(command, -1.0, 1.0) + 1.0) / 2.0

    def _ik_step(self, datas: list, q: np.ndarray, targets: np.ndarray,
                 held: np.ndarray | None = None) -> np.ndarray:
        """Joint increments (N, 7) toward end-effector targets (N, 3), from the kinematics in
        datas (N MjData, at least mj_kinematics + mj_comPos done) at arm angles q (N, 7).

        Position error clipped to MAX_STEP, stacked with the orientation error to the held
        orientation (held (N, 3, 3); None: the end effector's at home), weighted by ROT_WEIGHT;
        increment
        J^T (J J^T + lambda^2 I)^-1 e plus NULL_GAIN of the way to home projected on the null
        space of J, scaled back so that q + increment stays within the joint limits less
        LIMIT_MARGIN (or, in the scene's clamp-limits mode, re-solved with the crossing joints
        held at their limits: _clamped_step).
        """
        n, m = len(datas), self.model
        J = np.empty((n, 6, 7))
        p = np.empty((n, 3))
        R = np.empty((n, 3, 3))
        jacp = np.empty((3, m.nv))
        jacr = np.empty((3, m.nv))
        for i, d in enumerate(datas):
            p[i] = d.xpos[self._ee_body]
            R[i] = d.xmat[self._ee_body].reshape(3, 3)
            mujoco.mj_jac(m, d, jacp, jacr, p[i], self._ee_body)
            J[i, :3] = jacp[:, self._arm_dof]
            J[i, 3:] = self.ROT_WEIGHT * jacr[:, self._arm_dof]

        e_p = targets - p
        dist = np.linalg.norm(e_p, axis=1, keepdims=True)
        e_p *= np.minimum(1.0, self.MAX_STEP / np.maximum(dist, 1e-12))
        # Small-angle rotation error, 1/2 sum_j R_j x R*_j over the columns j of both (R*[None]:
        # axis 1 of a 3-D array is its rows, so both are crossed column by column).
        held = self._R_hold[None] if held is None else held
        e_r = 0.5 * np.cross(R, held, axis=1).sum(axis=2)
        e = np.concatenate([e_p, self.ROT_WEIGHT * e_r], axis=1)

        Jt = np.swapaxes(J, 1, 2)
        dq = (Jt @ np.linalg.solve(J @ Jt + self.DAMPING ** 2 * np.eye(6), e[..., None]))[..., 0]
        # Exact null-space projector, so the posture pull never disturbs the task.
        null = np.eye(7) - np.linalg.pinv(J) @ J
        dq += (null @ (self.NULL_GAIN * (self._home_q - q))[..., None])[..., 0]

        lo = self._lower + self.LIMIT_MARGIN - q
        hi = self._upper - self.LIMIT_MARGIN - q
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(dq > 0, hi / dq, np.where(dq < 0, lo / dq, np.inf))
        scale = np.clip(room.min(axis=1, keepdims=True), 0.0, 1.0)
        if self.clamp_limits:
            for i in np.flatnonzero(scale[:, 0] < 1.0):
                dq[i] = self._clamped_step(J[i], e[i], q[i], lo[i], hi[i])
                scale[i] = 1.0
        return dq * scale

    def _clamped_step(self, J: np.ndarray, e: np.ndarray, q: np.ndarray, lo: np.ndarray,
                      hi: np.ndarray) -> np.ndarray:
        """The increment (7,) of _ik_step for one arm whose step would cross a joint limit, in
        the scene's `clamp-limits` mode: each joint that would cross is held at its limit and
        the task (J (6, 7), e (6,)) and the posture pull are solved again with the joints left,
        until none crosses. The default mode instead scales the whole step back, which stops
        the arm as soon as one joint reaches its limit."""
        free = np.ones(7, dtype=bool)
        dq = np.zeros(7)
        while free.any():
            Jf = J[:, free]
            rest = e - J[:, ~free] @ dq[~free]
            step = Jf.T @ np.linalg.solve(Jf @ Jf.T + self.DAMPING ** 2 * np.eye(6), rest)
            null = np.eye(free.sum()) - np.linalg.pinv(Jf) @ Jf
            step += null @ (self.NULL_GAIN * (self._home_q - q)[free])
            dq[free] = step
            crossing = free & ((dq > hi) | (dq < lo))
            if not crossing.any():
                break
            dq[crossing] = np.clip(dq[crossing], lo[crossing], hi[crossing])
            free &= ~crossing
        return np.clip(dq, lo, hi)

    def observe(self) -> dict:
        """Observation of every environment, numpy arrays:
        ee_pos (N, 3) m; gripper_opening (N,) m between the finger pads; objects
        (N, sum(object_widths())) the objects' states concatenated in objects order (a free
        body's world position x, y, z in m, a hinge or slide joint's position in rad or m);
        object_poses (N, sum(object_pose_widths())) the same objects' full poses (a free
        body's position and unit quaternion w, x, y, z; a joint's position), for replaying;
        qpos_arm (N, 7) rad; time (N,) s."""
        objects = np.empty((self.n_envs, sum(self.object_widths())))
        poses = np.empty((self.n_envs, sum(self.object_pose_widths())))
        for row, pose, d in zip(objects, poses, self.data):
            at = 0
            for o in self._objects:
                column, body, adr = o.column, o.body, o.adr
                if o.joints is not None:
                    state = np.concatenate([d.qpos[a:a + width] for a, width in o.joints])
                    row[column:column + len(state)] = pose[at:at + len(state)] = state
                    at += len(state)
                elif o.free:
                    row[column:column + 3] = d.xpos[body]
                    pose[at:at + 7] = np.concatenate([d.xpos[body], d.xquat[body]])
                    at += 7
                else:
                    row[column] = pose[at] = d.qpos[adr]
                    at += 1
        return {
            "ee_pos": np.array([d.xpos[self._ee_body] for d in self.data]),
            "gripper_opening": np.array([d.qpos[self._finger_qpos].sum() for d in self.data]),
            "objects": objects,
            "object_poses": poses,
            "qpos_arm": np.array([d.qpos[self._arm_qpos] for d in self.data]),
            "time": np.array([d.time for d in self.data]),
        }

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position of the `ee` body origin and its translational Jacobian, on a scratch
        MjData (the MuJoCo counterpart of DrakeArm.fk_jacobian).

        q: (N, 7). Returns pos (N, 3) and jac (N, 3, 7) = d pos / d q.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        m, d = self.model, self._scratch
        pos = np.empty((len(q), 3))
        jac = np.empty((len(q), 3, 7))
        jacp = np.empty((3, m.nv))
        d.qpos[:] = m.key_qpos[self._home_key]
        for i, qi in enumerate(q):
            d.qpos[self._arm_qpos] = qi
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            pos[i] = d.xpos[self._ee_body]
            mujoco.mj_jac(m, d, jacp, None, pos[i], self._ee_body)
            jac[i] = jacp[:, self._arm_dof]
        return pos, jac

    def pair_distances(self, q, pairs, distmax: float = 10.0) -> np.ndarray:
        """MuJoCo's distance (mj_geomDistance, up to distmax m) of each geom pair "a|b" (as
        DrakeArm.collision_pairs names them) at each arm configuration q (N, 7), the rest of
        the scene at the home keyframe: (N, P) m, negative when penetrating. ValueError naming
        a geom the scene does not have."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        m, d = self.model, self._scratch
        ids = []
        for pair in pairs:
            names = pair.split("|")
            found = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name) for name in names]
            if len(names) != 2 or min(found) < 0:
                raise ValueError(f"pair {pair!r}: not two geoms of the scene")
            ids.append(found)
        out = np.empty((len(q), len(ids)))
        d.qpos[:] = m.key_qpos[self._home_key]
        for i, qi in enumerate(q):
            d.qpos[self._arm_qpos] = qi
            mujoco.mj_kinematics(m, d)
            for k, (a, b) in enumerate(ids):
                out[i, k] = mujoco.mj_geomDistance(m, d, a, b, distmax, None)
        return out

    def handle_offset(self, obj: str, geom: str) -> np.ndarray:
        """Where geom `geom` (a free object's handle) sits from body `obj`'s origin at the home
        keyframe, in world axes: (3,) m. Raises ValueError as handle_path."""
        m, d = self.model, self._scratch
        point = self.handle_path(obj, geom, [0.0])[0]
        return point - d.xpos[m.body(obj).id]

    def handle_path(self, obj: str, geom: str, positions) -> np.ndarray:
        """Where geom `geom` (an object's handle) lies with object `obj`'s first joint at each
        of `positions` (rad or m), the rest of the scene at the home keyframe: (K, 3) world
        positions of the geom's centre. For a free object, positions are ignored but their
        count: its handle at home. Raises ValueError naming an unknown body or geom, or a geom
        not on that body (or on a body welded to it)."""
        m, d = self.model, self._scratch
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, obj)
        if body < 0:
            raise ValueError(f"no body {obj!r}")
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, geom)
        if g < 0:
            raise ValueError(f"no geom {geom!r}")
        if not _moves_with(m, int(m.geom_bodyid[g]), body):
            raise ValueError(f"geom {geom!r} is not on body {obj!r}")
        kind = _first_joint_type(m, body)
        adr = int(m.jnt_qposadr[m.body_jntadr[body]]) if kind is not None else None
        out = []
        for value in np.atleast_1d(np.asarray(positions, dtype=float)):
            d.qpos[:] = m.key_qpos[self._home_key]
            if kind in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                d.qpos[adr] = value
            mujoco.mj_kinematics(m, d)
            out.append(_geom_origin(m, d, g))
        return np.array(out).reshape(-1, 3)

    def scene_geometry(self, q: np.ndarray) -> list[dict]:
        """Every geom in the world frame with the arm at q (7,), the rest at the home keyframe,
        for drawing the scene to scale.

        Returns dicts with name, type (MuJoCo's geom type name: box, capsule, ...), size (3,),
        pos (3,), mat (9,) world_from_geom row-major, and collides (contype or conaffinity set).
        """
        m, d = self.model, self._scratch
        d.qpos[:] = m.key_qpos[self._home_key]
        d.qpos[self._arm_qpos] = np.asarray(q, dtype=float)
        mujoco.mj_kinematics(m, d)
        geoms = []
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
            geoms.append({
                "name": name,
                "type": mujoco.mjtGeom(m.geom_type[g]).name.removeprefix("mjGEOM_").lower(),
                "size": m.geom_size[g].copy(),
                "pos": d.geom_xpos[g].copy(),
                "mat": d.geom_xmat[g].copy(),
                "collides": bool(m.geom_contype[g] or m.geom_conaffinity[g]),
            })
        return geoms

    def solve_ik(self, ee_targets: np.ndarray, q_init: np.ndarray | None = None,
                 iterations: int = 300, tol: float = 1e-7) -> np.ndarray:
        """Arm configurations that put the end effector at the targets with the controller's
        held orientation (the end effector's at home), by iterating the controller's IK step
        kinematically.

        ee_targets: (N, 3); q_init: (N, 7) or (7,), home if None. Returns q (N, 7).
        """
        ee_targets = np.atleast_2d(np.asarray(ee_targets, dtype=float))
        q_init = self._home_q if q_init is None else np.asarray(q_init, dtype=float)
        q = np.array(np.broadcast_to(q_init, (len(ee_targets), 7)))
        m, d = self.model, self._scratch
        d.qpos[:] = m.key_qpos[self._home_key]
        for i, target in enumerate(ee_targets):
            for _ in range(iterations):
                d.qpos[self._arm_qpos] = q[i]
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                dq = self._ik_step([d], q[i:i + 1], target[None])[0]
                q[i] += dq
                if np.abs(dq).max() < tol:
                    break
        return q

    def task_facts(self, objects_json: str, settle_s: float = 0.5) -> str:
        """What a task needs of its scene, as MuJoCo compiles it, everything at the home
        keyframe; the rules that judge the facts are the caller's (crate::scene::fitness).

        objects_json: a JSON list of {"name": body, "point": geom or null, "goal": [..] or
        null}, the task's objects in order: the point is the geom the robot goes for (a
        handle; null: the body's origin), the goal the object's goal state (a hinge's or
        slide's position, a free body's position). Returns JSON:
          {"objects": [{"name", "joint": "free" | "hinge" | "slide" | "ball" | "none",
                        "limited": whether MuJoCo enforces its range, "range": [lo, hi],
                        "initial": its state at home, "point": its point at home,
                        "goal_point": its point at its goal state (null without a goal),
                        "reach_error": how far the controller's IK (home's orientation) stays from
                        the point, "goal_reach_error": from the goal point (null)}],
           "penetrations": [{"a", "b", "geoms": [g1, g2], "depth": m}]: contacts deeper than
                           1 mm at home between an object and anything not part of it,
           "settled": [{"name", "moved": m}]: each free object's displacement after settle_s
                      of physics, the arm's servos holding home}
        """
        import json
        m = self.model
        wanted = json.loads(objects_json)
        names = {o["name"] for o in wanted}
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, self._home_key)
        mujoco.mj_forward(m, d)

        def reach_error(point) -> float:
            q = self.solve_ik(np.asarray(point)[None])[0]
            self._scratch.qpos[:] = m.key_qpos[self._home_key]
            self._scratch.qpos[self._arm_qpos] = q
            mujoco.mj_kinematics(m, self._scratch)
            return float(np.linalg.norm(self._scratch.xpos[self._ee_body] - point))

        facts = []
        for o in wanted:
            body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, o["name"])
            if body < 0:
                raise SceneError(f"no body {o['name']!r}")
            geom = None
            if o.get("point"):
                geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, o["point"])
                if geom < 0:
                    raise SceneError(f"no geom {o['point']!r}")
            kind = _first_joint_type(m, body)
            joint = int(m.body_jntadr[body]) if kind is not None else None
            point = (d.geom_xpos[geom] if geom is not None else d.xpos[body]).copy()
            entry = {"name": o["name"],
                     "joint": "none" if kind is None
                     else kind.name.removeprefix("mjJNT_").lower(),
                     "limited": bool(m.jnt_limited[joint]) if joint is not None else False,
                     "range": m.jnt_range[joint].tolist() if joint is not None else [0.0, 0.0],
                     "initial": [], "point": point.tolist(), "goal_point": None,
                     "reach_error": reach_error(point), "goal_reach_error": None}
            goal = o.get("goal")
            if joint is not None:
                adr = int(m.jnt_qposadr[joint])
                width = 3 if kind == mujoco.mjtJoint.mjJNT_FREE else 1
                entry["initial"] = d.qpos[adr:adr + width].tolist()
                goal_point = None
                if goal is not None and kind in (mujoco.mjtJoint.mjJNT_HINGE,
                                                 mujoco.mjtJoint.mjJNT_SLIDE):
                    scratch = mujoco.MjData(m)
                    mujoco.mj_resetDataKeyframe(m, scratch, self._home_key)
                    scratch.qpos[adr] = goal[0]
                    mujoco.mj_kinematics(m, scratch)
                    goal_point = (scratch.geom_xpos[geom] if geom is not None
                                  else scratch.xpos[body]).copy()
                elif goal is not None and kind == mujoco.mjtJoint.mjJNT_FREE:
                    # The point keeps its offset from the body's origin.
                    goal_point = np.asarray(goal, dtype=float) + point - d.xpos[body]
                if goal_point is not None:
                    entry["goal_point"] = goal_point.tolist()
                    entry["goal_reach_error"] = reach_error(goal_point)
            facts.append(entry)

        # The deepest contact of each pair of geoms (MuJoCo gives a box pair several).
        deepest = {}
        for contact in d.contact[:d.ncon]:
            if contact.dist >= -1e-3:
                continue
            g1, g2 = int(contact.geom1), int(contact.geom2)
            a = _object_root(m, int(m.geom_bodyid[g1]), names)
            b = _object_root(m, int(m.geom_bodyid[g2]), names)
            if a != b and (a in names or b in names):
                geoms = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
                              for g in (g1, g2))
                depth = -float(contact.dist)
                if depth > deepest.get((a, b, geoms), (0.0,))[0]:
                    deepest[(a, b, geoms)] = (depth,)
        penetrations = [{"a": a, "b": b, "geoms": list(geoms), "depth": depth}
                        for (a, b, geoms), (depth,) in deepest.items()]

        free = [(o["name"], m.body(o["name"]).id) for o in facts if o["joint"] == "free"]
        before = {name: d.xpos[body].copy() for name, body in free}
        for _ in range(int(round(settle_s / m.opt.timestep))):
            mujoco.mj_step(m, d)
        settled = [{"name": name, "moved": float(np.linalg.norm(d.xpos[body] - before[name]))}
                   for name, body in free]
        return json.dumps({"objects": facts, "penetrations": penetrations,
                           "settled": settled})
