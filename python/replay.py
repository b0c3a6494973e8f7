"""A 3-D replay of rollouts as one self-contained HTML page (Drake's Meshcat).

write_html() parses the scene MJCF (e.g. studies/scenes/block_reach.xml) into a MultibodyPlant
like drake_kinematics.DrakeArm does, shows it in a Meshcat instance through a MeshcatVisualizer,
records every rollout frame by frame into one Meshcat animation and writes meshcat.StaticHtml()
(three.js and the scene inline, about 2.5 MB, opens offline; it plays on load and loops).

Design: the rollouts play side by side and at the same time. Each rollout gets its own copy
of the scene (its own diagram: plant, scene graph and a visualizer with Meshcat prefix
/drake/rollout<i>); the whole copy, robot base and table included, is moved along y by the
transform of that Meshcat path, SPACING_M apart, rollout 1 leftmost as seen from the starting
camera (at +x, across the table, facing the robots; +y is to the viewer's right). Rollouts of
different lengths or control_dt share one time line: frame t of a rollout is shown at time
t * control_dt, and a finished rollout holds its last pose until the animation loops.
Per copy, under /replay/rollout<i>: a translucent green sphere above the target object and a
red one above the other goal (g-), both following their objects, and the end-effector trace
(one line in the rollout's colour). Meshcat has no text, so a fixed caption <div> injected
before </body> names each rollout (label, arm, seed, position, trace colour) and the markers.

Object mapping: a free object's 7 floats [x, y, z, qw, qx, qy, qz] go to
plant.SetFreeBodyPose(RigidTransform(Quaternion(qw, qx, qy, qz), [x, y, z])); a hinge or slide
object's 1 float is the position of the joint whose child is that body; the arm's seven values
go to joints ARM_JOINTS and each finger joint (FINGER_JOINTS) gets half the gripper opening.
"""

import html
import logging
import math
import os
import shutil
import signal
import subprocess
import tempfile

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.geometry import (Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Rgba,
                              Sphere)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_kinematics import ARM_JOINTS, FINGER_JOINTS, _parse_quietly

SPACING_M = 1.2  # y distance between the copies of the scene (the table is 1.0 m wide)
MARKER_LIFT_M = 0.09  # marker centre above the object's origin
MARKER_RADIUS_M = 0.025
TARGET_RGBA = Rgba(0.1, 0.85, 0.2, 0.6)
OTHER_RGBA = Rgba(0.95, 0.1, 0.1, 0.6)
# Trace colours, one per rollout in turn (no green or red: those are the markers').
TRACE_RGB = [(1.0, 0.6, 0.0), (0.0, 0.8, 1.0), (0.9, 0.3, 0.95), (1.0, 0.95, 0.2),
             (0.55, 0.45, 1.0), (1.0, 0.5, 0.7)]
_KEYS = ("label", "arm", "seed", "control_dt", "joint_path", "object_states", "ee_path",
         "target", "other")


def _rows(rows, width: int, field: str, who: str) -> np.ndarray:
    """rows (T lists of `width` numbers) as a finite float array (T, width), else ValueError."""
    if not isinstance(rows, (list, tuple, np.ndarray)) or len(rows) == 0:
        raise ValueError(f"{who}: {field} must be a non-empty list of rows")
    for t, row in enumerate(rows):
        if not hasattr(row, "__len__") or len(row) != width:
            raise ValueError(f"{who}: {field} row {t} is not {width} floats: {row!r}")
    try:
        a = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{who}: {field} holds non-numbers") from None
    if not np.isfinite(a).all():
        raise ValueError(f"{who}: {field} holds a non-finite value")
    return a


def _check(objects: list, widths: list, rollouts: list) -> list:
    """Validated rollouts: dicts with joint_path (T, 8), ee_path (T, 3) and object_states as
    one (T, width) array per object (width 7 or 1, from widths); ValueError naming the field
    and the rollout otherwise."""
    if not rollouts:
        raise ValueError("rollouts: empty; need at least one rollout")
    checked = []
    for i, r in enumerate(rollouts):
        who = f"rollout {i} ({r.get('label', '?')!r})" if isinstance(r, dict) else f"rollout {i}"
        if not isinstance(r, dict):
            raise ValueError(f"{who}: not a dict")
        missing = [k for k in _KEYS if k not in r]
        if missing:
            raise ValueError(f"{who}: missing field(s) {missing}")
        dt = r["control_dt"]
        if not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"{who}: control_dt must be a positive number of seconds, got {dt!r}")
        joints = _rows(r["joint_path"], 8, "joint_path", who)
        ee = _rows(r["ee_path"], 3, "ee_path", who)
        states = r["object_states"]
        if not isinstance(states, (list, tuple)) or len({len(joints), len(ee), len(states)}) != 1:
            raise ValueError(f"{who}: joint_path, object_states and ee_path must have the same "
                             f"number of rows, got {len(joints)}, "
                             f"{len(states) if hasattr(states, '__len__') else '?'}, {len(ee)}")
        for t, row in enumerate(states):
            if not hasattr(row, "__len__") or len(row) != len(objects):
                raise ValueError(f"{who}: object_states row {t} has "
                                 f"{len(row) if hasattr(row, '__len__') else '?'} entries, "
                                 f"expected one per object ({len(objects)}: {objects})")
        per_object = [_rows([row[j] for row in states], w, f"object_states[:][{j}] ({name})",
                            who) for j, (name, w) in enumerate(zip(objects, widths))]
        for name, w, a in zip(objects, widths, per_object):
            if w == 7:
                norm = np.linalg.norm(a[:, 3:], axis=1)
                if np.abs(norm - 1).max() > 1e-3:
                    t = int(np.abs(norm - 1).argmax())
                    raise ValueError(f"{who}: object_states row {t}: {name}'s quaternion has "
                                     f"norm {norm[t]:.4g}, expected a unit quaternion")
                a[:, 3:] /= norm[:, None]
        for key in ("target", "other"):
            if r[key] not in objects:
                raise ValueError(f"{who}: {key} {r[key]!r} is not among objects {objects}")
        if isinstance(r["seed"], bool) or not isinstance(r["seed"], (int, np.integer)):
            raise ValueError(f"{who}: seed must be an int, got {r['seed']!r}")
        if r["target"] == r["other"]:
            raise ValueError(f"{who}: target and other are both {r['target']!r}")
        checked.append(dict(r, joint_path=joints, ee_path=ee, object_states=per_object))
    return checked


class _Copy:
    """One copy of the scene: a diagram with plant, scene graph and a visualizer publishing to
    the shared meshcat under /drake/<prefix>."""

    def __init__(self, mjcf_path: str, objects: list, meshcat: Meshcat, prefix: str):
        builder = DiagramBuilder()
        self.plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
        _parse_quietly(self.plant, mjcf_path)
        self.plant.Finalize()
        self.viz = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                                  MeshcatVisualizerParams(prefix=prefix))
        self.diagram = builder.Build()
        self.root = self.diagram.CreateDefaultContext()
        self.context = self.plant.GetMyMutableContextFromRoot(self.root)
        self.viz_context = self.viz.GetMyContextFromRoot(self.root)
        plant = self.plant
        self.arm_q = [plant.GetJointByName(n).position_start() for n in ARM_JOINTS]
        self.finger_q = [plant.GetJointByName(n).position_start() for n in FINGER_JOINTS]
        self.bodies, self.object_q, self.widths = [], [], []
        for name in objects:
            if not plant.HasBodyNamed(name):
                raise ValueError(f"objects: {mjcf_path} has no body {name!r}")
            body = plant.GetBodyByName(name)
            self.bodies.append(body)
            if body.is_floating_base_body():
                self.object_q.append(None)
                self.widths.append(7)
                continue
            joints = [plant.get_joint(j) for j in plant.GetJointIndices()
                      if plant.get_joint(j).child_body().index() == body.index()]
            if len(joints) != 1 or joints[0].num_positions() != 1:
                raise ValueError(f"objects: body {name!r} is neither free nor moved by one "
                                 f"hinge or slide joint")
            self.object_q.append(joints[0].position_start())
            self.widths.append(1)

    def pose(self, joints_row: np.ndarray, states: list, t: int) -> None:
        """Puts the copy at frame t: joints_row (8,) = arm (rad) + gripper opening (m); states:
        per object its (T, 7) free pose or (T, 1) joint position."""
        plant, context = self.plant, self.context
        q = plant.GetPositions(context)
        q[self.arm_q] = joints_row[:7]
        q[self.finger_q] = joints_row[7] / 2
        for qi, a in zip(self.object_q, states):
            if qi is not None:
                q[qi] = a[t, 0]
        plant.SetPositions(context, q)
        for body, qi, a in zip(self.bodies, self.object_q, states):
            if qi is None:
                x, y, z, qw, qx, qy, qz = a[t]
                plant.SetFreeBodyPose(context, body,
                                      RigidTransform(Quaternion(qw, qx, qy, qz), [x, y, z]))

    def marker(self, name_index: int) -> RigidTransform:
        """Pose (in the copy's frame) of a marker above object name_index at the current pose."""
        p = self.plant.EvalBodyPoseInWorld(self.context, self.bodies[name_index]).translation()
        return RigidTransform(p + [0.0, 0.0, MARKER_LIFT_M])


def _hex(rgb) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb)


def _caption(rollouts: list) -> str:
    """The page's legend: a fixed <div> naming each rollout, its place and colour."""
    k = len(rollouts)
    items = []
    for i, r in enumerate(rollouts):
        place = "" if k == 1 else ("left, " if i == 0 else "right, " if i == k - 1 else "")
        items.append(
            f'<li><span style="color:{_hex(TRACE_RGB[i % len(TRACE_RGB)])}">&#9632;</span> '
            f"<b>{html.escape(str(r['label']))}</b> &mdash; arm {html.escape(str(r['arm']))}, "
            f"seed {r['seed']} ({place}target {html.escape(r['target'])}, "
            f"other {html.escape(r['other'])})</li>")
    return ('<div id="replay-caption" style="position:fixed;left:8px;bottom:8px;max-width:70vw;'
            "padding:6px 10px;background:rgba(20,22,30,0.78);color:#f3e9cf;"
            'font:12px/1.35 sans-serif;border-radius:4px;z-index:10">'
            "<div>Rollouts, left to right as seen from the start view:</div>"
            f'<ol style="margin:2px 0 4px 18px;padding:0">{"".join(items)}</ol>'
            '<div><span style="color:#1ad933">&#9679;</span> target (g+) &nbsp; '
            '<span style="color:#f21a1a">&#9679;</span> other goal (g&minus;) &nbsp; '
            "line: end-effector trace in the rollout's colour</div></div>")


def write_html(mjcf_path: str, objects: list[str], rollouts: list[dict], out_path: str) -> dict:
    """Writes a self-contained HTML replay of the rollouts in the scene mjcf_path to out_path.

    objects: names of the scene's object bodies, the order of each object_states row.
    Each rollout: label (str), arm (str), seed (int), control_dt (s between rows), joint_path
    (T rows of 8: joint1..joint7 in rad, gripper opening in m), object_states (T rows, one
    entry per object: [x, y, z, qw, qx, qy, qz] for a free body, world m and unit quaternion,
    or [q] for a hinge / slide joint), ee_path (T rows of [x, y, z], world m), target and other
    (names among objects). ValueError on malformed input, naming the field and rollout.
    Returns {"bytes": page size, "frames": animation frames, "rollouts": number of rollouts}.
    """
    objects = list(objects)
    if len(set(objects)) != len(objects):
        raise ValueError(f"objects: {objects} names a body twice")
    if not rollouts:
        raise ValueError("rollouts: empty; need at least one rollout")
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # not "Meshcat listening ...": the page is offline
    try:
        meshcat = Meshcat()
    finally:
        drake_log.setLevel(level)
    copies = [_Copy(mjcf_path, objects, meshcat, f"rollout{i}") for i in range(len(rollouts))]
    rollouts = _check(objects, copies[0].widths, rollouts)
    k = len(rollouts)
    fps = 1.0 / min(r["control_dt"] for r in rollouts)
    frames = 0
    for i, (r, copy) in enumerate(zip(rollouts, copies)):
        offset = RigidTransform([0.0, (i - (k - 1) / 2) * SPACING_M, 0.0])
        group = f"/replay/rollout{i}"
        meshcat.SetObject(f"{group}/target", Sphere(MARKER_RADIUS_M), TARGET_RGBA)
        meshcat.SetObject(f"{group}/other", Sphere(MARKER_RADIUS_M), OTHER_RGBA)
        r_, g_, b_ = TRACE_RGB[i % len(TRACE_RGB)]
        meshcat.SetLine(f"{group}/ee_trace", r["ee_path"].T.copy(), 3.0, Rgba(r_, g_, b_, 1))
        # The first frame, sent live: the page's scene before the animation starts.
        copy.pose(r["joint_path"][0], r["object_states"], 0)
        copy.viz.ForcedPublish(copy.viz_context)
        meshcat.SetTransform(f"/drake/rollout{i}", offset)
        meshcat.SetTransform(group, offset)
        markers = [objects.index(r["target"]), objects.index(r["other"])]
        meshcat.SetTransform(f"{group}/target", copy.marker(markers[0]))
        meshcat.SetTransform(f"{group}/other", copy.marker(markers[1]))
    meshcat.StartRecording(fps, False)
    for r, copy, i in zip(rollouts, copies, range(k)):
        markers = [objects.index(r["target"]), objects.index(r["other"])]
        for t, row in enumerate(r["joint_path"]):
            # MeshcatAnimation floors time * fps: aim at the middle of the frame.
            frame = round(t * r["control_dt"] * fps)
            time = (frame + 0.5) / fps
            frames = max(frames, frame + 1)
            copy.pose(row, r["object_states"], t)
            copy.root.SetTime(time)
            copy.viz.ForcedPublish(copy.viz_context)
            meshcat.SetTransform(f"/replay/rollout{i}/target", copy.marker(markers[0]), time)
            meshcat.SetTransform(f"/replay/rollout{i}/other", copy.marker(markers[1]), time)
    meshcat.StopRecording()
    animation = meshcat.get_mutable_recording()
    animation.set_autoplay(True)
    animation.set_loop_mode(animation.LoopMode.kLoopRepeat)
    animation.set_repetitions(1_000_000)
    meshcat.PublishRecording()
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)
    meshcat.SetProperty("/Background", "top_color", [0.22, 0.24, 0.29])
    meshcat.SetProperty("/Background", "bottom_color", [0.06, 0.07, 0.09])
    d = 0.9 + 0.6 * k  # camera distance (m) that fits k copies of the 1 m wide table
    meshcat.SetCameraPose([0.3 + d, 0.0, 0.5 * d], [0.25, 0.0, 0.15])

    page = meshcat.StaticHtml()
    cut = page.rfind("</body>")
    page = page[:cut] + _caption(rollouts) + "\n" + page[cut:]
    data = page.encode("utf-8")
    directory = os.path.dirname(os.path.abspath(out_path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".replay-", suffix=".html.tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, out_path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return {"bytes": len(data), "frames": frames, "rollouts": k}


# Headless Chromium with software WebGL (SwiftShader): Debian's `chromium` renders the page
# with these on a machine without a GPU.
CHROMIUM_FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                  "--use-angle=swiftshader", "--hide-scrollbars"]
CHROMIUM_TIMEOUT_S = 90


def screenshot(page_path: str, png_path: str, at_ms: int = 1500, size=(1400, 800),
               chromium: str | None = None) -> bool:
    """Writes a PNG of the page after at_ms of (virtual) time, drawn by headless Chromium at
    size (width, height) px; False (and nothing written) if there is no Chromium. chromium: its
    path (default: `chromium` on PATH). Chromium runs in its own process group, killed with its helpers if it takes
    over CHROMIUM_TIMEOUT_S (it hangs on --screenshot when a page stops drawing frames);
    RuntimeError with its stderr's tail if it fails."""
    chromium = chromium or shutil.which("chromium")
    if chromium is None:
        return False
    with tempfile.TemporaryDirectory(prefix="legible-chromium-") as profile:
        process = subprocess.Popen(
            [chromium, *CHROMIUM_FLAGS, f"--window-size={size[0]},{size[1]}",
             f"--user-data-dir={profile}", f"--virtual-time-budget={at_ms}",
             f"--screenshot={os.path.abspath(png_path)}",
             "file://" + os.path.abspath(page_path)],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        try:
            _, err = process.communicate(timeout=CHROMIUM_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"chromium took over {CHROMIUM_TIMEOUT_S} s on {page_path}") from None
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)  # the browser and its helper processes
                process.wait()
        if process.returncode != 0 or not os.path.exists(png_path):
            raise RuntimeError(f"chromium failed on {page_path}: "
                               + err.decode(errors="replace")[-2000:])
    return True
