"""Franka Kitchen's own scene (Gupta et al. 2019, D4RL's kitchen) as gymnasium-robotics ships it,
for both engines.

The scene file `studies/scenes/franka_kitchen.xml` is made by `compose` from the package's MJCF
(`envs/assets/kitchen_franka/kitchen_assets/kitchen_env_model.xml` and the files it includes)
and committed; its meshes and textures are not: `ensure_assets` fetches the pinned wheel once
(pip, so a machine's index and certificates apply; checked against its SHA-256), converts the
kitchen's binary STL meshes to OBJ (Drake's MJCF parser reads OBJ, not STL) and copies the
textures, into $LEGIBLE_CACHE/franka_kitchen-<version>-c<converter>/, then links that folder
beside the scene as `franka_kitchen_assets` (git ignores it). The scene names this source in
`<custom><text name="legible:assets" data="gymnasium-robotics==<version>"/>`, which is how
`legible` knows to call `ensure_assets` before either engine opens the file.

What `compose` changes, and nothing else (studies/README.md, "Franka Kitchen's own scene"):
- The robot is the study's Panda of studies/scenes/kitchen.xml (its primitive links, joint
  names, actuators and end-effector body, which every stage drives), placed where Franka
  Kitchen's Panda stands (base at (0, 0, 1.8), yawed 1.57 rad) on its pedestal cylinder, which
  is drawn but does not collide (a simplification: the arm folded below its base could touch
  its side, and Drake's distance to a cylinder is GJK's, not exact).
  Franka Kitchen's own chain is the same Panda with joint 6 re-zeroed by π/2 and its hand
  yawed; it is left out with its actuators and keyframe.
- Every `<include>` is inlined and every asset reference made a plain file name, so the scene
  is one file; one `<compiler>` with the values MuJoCo ends with for the original (the root's,
  parsed last: `inertiagrouprange="3 5"`).
- Collision bits: a geom that collides with what has conaffinity bit 1 gets bit 2 as well, so
  the study's arm (contype 2, conaffinity 1, which keeps it from colliding with itself) touches
  what Franka Kitchen's Panda touched.
- Names: spaces in body names become underscores ("knob 1" → "knob_1"); every unnamed geom is
  named `<body>_geom<i>` (`world_geom<i>` on the world body), so both engines call it the same
  and `legible scene check` and the collision pairs can name it; every
  joint states its `type` and `range`, so the task reads them without MuJoCo's defaults.
- The `home` keyframe: the arm at `HOME_ARM_Q`, its end effector in front of the knobs pointing
  at the kitchen (the orientation the controller holds), the fingers open as in kitchen.xml,
  then the objects as Franka Kitchen's own keyframe has them, but for the kettle, raised by the
  3.2 mm it starts inside the stove's collision box (`_rested`).
- `<custom><text name="legible:controller" data="clamp-limits wrist"/>`: the controller holds
  a joint at its limit and moves the others (mujoco_sim), where the table scenes' controller
  scales its whole step back; and its action has a fifth number, the wrist angle, which turns
  the held orientation about the approach axis.
- `<option>`: the study's (kitchen.xml's timestep 0.002 s, implicitfast, elliptic cones,
  impratio 10), which its controller is tuned for; Franka Kitchen's default is the same step.

Command line: `python franka_kitchen.py compose` prints the scene (from a fetched wheel);
`python franka_kitchen.py assets SCENE` links its assets.
"""

import copy
import hashlib
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

import numpy as np

PACKAGE = "gymnasium-robotics"
VERSION = "1.4.2"
WHEEL = f"gymnasium_robotics-{VERSION}-py3-none-any.whl"
WHEEL_SHA256 = "a1743530431cb377e6b3b956d284bc96436fc68bac1648ef205054c178e7dc4b"
# Bump when what `_convert` writes changes: the cache folder is keyed by it.
CONVERTER = 1
KITCHEN = "gymnasium_robotics/envs/assets/kitchen_franka/"
SOURCE = f"{PACKAGE}=={VERSION}"
ASSETS_LINK = "franka_kitchen_assets"
# Franka Kitchen's robot base (kitchen_env_model.xml's robot body).
BASE_POS = "0 0 1.8"
BASE_EULER = "0 0 1.57"
# The arm's home (joint1..joint7, rad): the end effector at (-0.25, 0.35, 2.2), in front of the
# stove's knobs, pointing at the kitchen (+y) with the fingers closing along x, the orientation
# the controller holds (mujoco_sim.SceneSim: the end effector's at home). Found by least squares
# on MuJoCo's kinematics from (0, -0.785, 0, -2.356, 0, 3.14, 0.785) (that orientation higher
# up), rounded to 1e-4 rad: 1.3e-5 m and 1e-5 off. Gripper down, the table scenes' pose, cannot
# reach the burner knobs, the light switch or the cabinets (studies/README.md).
HOME_ARM_Q = "-0.4154 -1.327 1.4848 -2.9754 0.6005 3.4726 1.6014"
# The controller's modes for this scene (mujoco_sim): "clamp-limits", a joint at its limit is
# held there while the others go on (here the handles lie near the edge of the arm's reach);
# "wrist", the action's fifth number turns the held orientation about the approach axis (the
# knobs are pinched with the fingers closing along x, the kettle's handle, a bar along x, with
# them closing along z).
CONTROLLER = "clamp-limits wrist"


def cache_root() -> pathlib.Path:
    """$LEGIBLE_CACHE, else ${XDG_CACHE_HOME:-~/.cache}/legible, as python/setup_env.sh."""
    if os.environ.get("LEGIBLE_CACHE"):
        return pathlib.Path(os.environ["LEGIBLE_CACHE"])
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return pathlib.Path(xdg) / "legible"


def _sha256(path: pathlib.Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def fetch_wheel(python: str, folder: pathlib.Path) -> pathlib.Path:
    """The pinned wheel in `folder` (downloaded with `python -m pip download` if absent),
    its SHA-256 checked; ValueError naming both digests if it differs."""
    wheel = folder / WHEEL
    if not wheel.exists():
        folder.mkdir(parents=True, exist_ok=True)
        print(f"legible: fetching Franka Kitchen's scene ({SOURCE}, 26 MB, from the package "
              f"index) into {folder}", file=sys.stderr, flush=True)
        result = subprocess.run(
            [python, "-m", "pip", "download", SOURCE, "--no-deps", "--only-binary", ":all:",
             "--dest", str(folder)], capture_output=True, text=True)
        if result.returncode != 0 or not wheel.exists():
            raise RuntimeError(f"pip download {SOURCE} failed:\n{result.stdout}\n{result.stderr}")
    found = _sha256(wheel)
    if found != WHEEL_SHA256:
        raise ValueError(f"{wheel}: SHA-256 {found}, expected {WHEEL_SHA256}: not the pinned "
                         f"{SOURCE} wheel; delete it to fetch it again")
    return wheel


def stl_to_obj(stl: bytes, name: str) -> str:
    """A binary STL's triangles as OBJ text: identical vertices merged (in sorted order), one
    face a triangle, orientation kept. ValueError for an ASCII or truncated file."""
    if len(stl) < 84:
        raise ValueError(f"{name}: {len(stl)} bytes, shorter than a binary STL header")
    count = int.from_bytes(stl[80:84], "little")
    if len(stl) != 84 + 50 * count:
        raise ValueError(f"{name}: {len(stl)} bytes, but a binary STL of {count} triangles has "
                         f"{84 + 50 * count} (ASCII STL is not read)")
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
    triangles = np.frombuffer(stl, dtype=record, count=count, offset=84)
    vertices = triangles["vertices"].reshape(-1, 3).astype(np.float64)
    unique, index = np.unique(vertices, axis=0, return_inverse=True)
    faces = index.reshape(-1, 3) + 1
    lines = [f"# {name}, converted from binary STL by legible's franka_kitchen.py\n"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in unique]
    lines += [f"f {a} {b} {c}\n" for a, b, c in faces]
    return "".join(lines)


def _convert(wheel: pathlib.Path, out: pathlib.Path) -> None:
    """From the wheel into `out`: the kitchen's meshes as OBJ (meshes/), its textures
    (textures/), and the package's kitchen_franka folder untouched (package/, for `compose`)."""
    with zipfile.ZipFile(wheel) as archive:
        for member in archive.namelist():
            if not member.startswith(KITCHEN) or member.endswith("/"):
                continue
            relative = member[len(KITCHEN):]
            data = archive.read(member)
            copies = [(out / "package" / relative, data)]
            if relative.startswith("kitchen_assets/meshes/") and relative.endswith(".stl"):
                name = pathlib.Path(relative).stem + ".obj"
                copies.append((out / "meshes" / name, stl_to_obj(data, relative).encode()))
            elif relative.startswith("kitchen_assets/textures/"):
                copies.append((out / "textures" / pathlib.Path(relative).name, data))
            for target, content in copies:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(content)


def assets_folder(python: str) -> pathlib.Path:
    """The converted assets in the cache, made once (atomically: a temporary folder renamed)."""
    root = cache_root()
    folder = root / f"franka_kitchen-{VERSION}-c{CONVERTER}"
    if (folder / "meshes").is_dir():
        return folder
    wheel = fetch_wheel(python, root / "wheels")
    root.mkdir(parents=True, exist_ok=True)
    staging = pathlib.Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=root))
    try:
        _convert(wheel, staging)
        try:
            staging.rename(folder)
        except OSError:
            if not (folder / "meshes").is_dir():  # not another process's finished copy
                raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return folder


def ensure_assets(scene: str, source: str, python: str) -> str:
    """Makes `franka_kitchen_assets` beside `scene` point at the converted assets; `source` is
    the scene's `legible:assets` text, which must be this module's SOURCE. Returns the folder."""
    if source != SOURCE:
        raise ValueError(f"{scene}: legible:assets names {source!r}; this legible converts "
                         f"{SOURCE!r}")
    folder = assets_folder(python)
    link = pathlib.Path(scene).parent / ASSETS_LINK
    if link.is_symlink() and pathlib.Path(os.readlink(link)) == folder:
        return str(folder)
    if link.is_symlink() or link.exists():
        if not link.is_symlink():
            raise ValueError(f"{link} exists and is not a link: move it away, legible links "
                             f"the converted assets there")
        link.unlink()
    temporary = link.with_name(f".{ASSETS_LINK}.{os.getpid()}")
    if temporary.is_symlink():
        temporary.unlink()
    temporary.symlink_to(folder, target_is_directory=True)
    temporary.replace(link)
    return str(folder)


# ---------------------------------------------------------------------------------------------
# compose: the committed scene from the package's MJCF and the study's arm


def _inline(element: ET.Element, folder: pathlib.Path, skip) -> None:
    """Replaces every <include file> under `element` by the included root's children, in
    place and recursively; an include `skip(path)` is true of is dropped."""
    for index, child in reversed(list(enumerate(list(element)))):
        if child.tag == "include":
            path = (folder / child.get("file")).resolve()
            element.remove(child)
            if skip(path):
                continue
            included = ET.parse(path).getroot()
            _inline(included, path.parent, skip)
            for offset, grandchild in enumerate(list(included)):
                element.insert(index + offset, grandchild)
        else:
            _inline(child, folder, skip)


def _merge_sections(root: ET.Element) -> None:
    """One <asset>, <default>, <worldbody>, ... each, in the order they first appear (MuJoCo
    merges repeated sections the same way); <compiler> and <size> elements are dropped."""
    merged = {}
    for child in list(root):
        root.remove(child)
        if child.tag in ("compiler", "size"):
            continue
        if child.tag == "visual" and child.tag in merged:
            for setting in child:  # <visual>'s children are unique: later attributes win
                kept = merged["visual"].find(setting.tag)
                if kept is None:
                    merged["visual"].append(setting)
                else:
                    kept.attrib.update(setting.attrib)
        elif child.tag in merged:
            merged[child.tag].extend(list(child))
        else:
            merged[child.tag] = child
    for child in merged.values():
        root.append(child)


def _arm_parts(arm_scene: pathlib.Path) -> dict:
    """The study's arm from `arm_scene` (studies/scenes/kitchen.xml): its option, default
    classes, link0 subtree, tendon, equality, actuators and home pose (arm and fingers)."""
    root = ET.parse(arm_scene).getroot()
    defaults = [d for d in root.find("default") if d.get("class") == "arm"]
    key = root.find("keyframe/key[@name='home']")
    return {
        "option": root.find("option"),
        "defaults": defaults,
        "body": root.find("worldbody/body[@name='link0']"),
        "tendon": root.find("tendon"),
        "equality": root.find("equality"),
        "actuator": root.find("actuator"),
        "qpos": key.get("qpos").split()[:9],
        "ctrl": key.get("ctrl").split(),
    }


def _collides_with_arm(value: str | None) -> str | None:
    """conaffinity with bit 2 added where bit 1 is set (see the module doc)."""
    if value is None:
        return None
    bits = int(value)
    return str(bits | 2) if bits & 1 else value


def _rested(original) -> "np.ndarray":
    """The original model's keyframe qpos with every free body raised (z) by the depth it
    penetrates anything else there, plus 0.1 mm: Franka Kitchen's kettle starts 3.2 mm inside
    the stove's collision box, which MuJoCo would push it out of in its first steps."""
    import mujoco

    m, d = original, mujoco.MjData(original)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    qpos = m.key_qpos[0].copy()
    for joint in range(m.njnt):
        if m.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            continue
        root = int(m.jnt_bodyid[joint])

        def inside(body: int) -> bool:
            while body:
                if body == root:
                    return True
                body = int(m.body_parentid[body])
            return False

        depth = max((-c.dist for c in d.contact[:d.ncon]
                     if inside(int(m.geom_bodyid[c.geom1])) != inside(int(m.geom_bodyid[c.geom2]))),
                    default=0.0)
        if depth > 0:
            qpos[m.jnt_qposadr[joint] + 2] += depth + 1e-4
    return qpos


def compose(mjcf_folder: pathlib.Path, arm_scene: pathlib.Path) -> str:
    """The Franka Kitchen scene, as the module doc describes, from the package's MJCF folder
    (`assets_folder(...)/package`) and the study's arm scene."""
    import mujoco

    kitchen = mjcf_folder / "kitchen_assets"
    entry = kitchen / "kitchen_env_model.xml"
    original = mujoco.MjModel.from_xml_path(str(entry))
    root = ET.parse(entry).getroot()
    robot_files = (mjcf_folder / "franka_assets").resolve()
    _inline(root, kitchen, lambda path: robot_files in path.parents)
    _merge_sections(root)
    for key in root.findall("keyframe"):
        root.remove(key)

    # Asset files: plain names in the linked folder (meshes as OBJ).
    for mesh in root.iter("mesh"):
        mesh.set("file", pathlib.Path(mesh.get("file")).stem + ".obj")
    for texture in root.iter("texture"):
        if texture.get("file"):
            texture.set("file", pathlib.Path(texture.get("file")).name)

    # The robot: Franka Kitchen's body (the one holding the pedestal) replaced by ours.
    worldbody = root.find("worldbody")
    robot = next(body for body in worldbody.findall("body")
                 if body.get("name") is None and body.find("geom[@type='cylinder']") is not None)
    pedestal = robot.find("geom[@type='cylinder']")
    arm = _arm_parts(arm_scene)
    position = list(worldbody).index(robot)
    worldbody.remove(robot)
    stand = ET.Element("geom", {"name": "pedestal", "type": "cylinder",
                                "size": pedestal.get("size"), "contype": "0",
                                "conaffinity": "0", "rgba": "0.3 0.3 0.32 1"})
    # The pedestal in the world frame: the robot body's pose applied to its offset.
    stand.set("pos", "0 -0.04 0.9")  # yaw 1.57 takes (-0.04, 0, -0.9) to (0, -0.04, -0.9)
    link0 = copy.deepcopy(arm["body"])
    link0.set("pos", BASE_POS)
    link0.set("euler", BASE_EULER)
    worldbody.insert(position, link0)
    worldbody.insert(position, stand)

    # Collision bits, names.
    arm_geoms = {id(geom) for geom in link0.iter("geom")}
    for geom in root.iter("geom"):
        if id(geom) not in arm_geoms and geom.get("conaffinity") is not None:
            geom.set("conaffinity", _collides_with_arm(geom.get("conaffinity")))
    for body in root.iter("body"):
        if body.get("name") and " " in body.get("name"):
            body.set("name", body.get("name").replace(" ", "_"))
    arm_bodies = {id(body) for body in link0.iter("body")}
    for body in [worldbody, *worldbody.iter("body")]:
        if id(body) in arm_bodies:
            continue
        owner = body.get("name", "world")
        for index, geom in enumerate(body.findall("geom")):
            if geom.get("name") is None:
                geom.set("name", f"{owner}_geom{index}")
    arm_joints = {id(joint) for joint in link0.iter("joint")}
    for joint in root.iter("joint"):
        if id(joint) in arm_joints or joint.get("name") is None:
            continue
        j = original.joint(joint.get("name"))
        joint.set("type", mujoco.mjtJoint(int(j.type[0])).name.removeprefix("mjJNT_").lower())
        if original.jnt_limited[j.id]:
            joint.set("range", " ".join(f"{v:.9g}" for v in original.jnt_range[j.id]))

    # The defaults: the arm's classes added to the package's.
    default = root.find("default")
    for d in arm["defaults"]:
        default.append(copy.deepcopy(d))
    # Sections of the arm, and the one compiler, option and marker.
    for tag in ("tendon", "equality"):
        section = root.find(tag)
        if section is None:
            root.append(copy.deepcopy(arm[tag]))
        else:
            section.extend(copy.deepcopy(list(arm[tag])))
    for actuator in root.findall("actuator"):
        root.remove(actuator)
    root.append(copy.deepcopy(arm["actuator"]))
    for option in root.findall("option"):
        root.remove(option)
    compiler = ET.Element("compiler", {
        "angle": "radian", "autolimits": "true", "inertiafromgeom": "auto",
        "inertiagrouprange": "3 5", "meshdir": f"{ASSETS_LINK}/meshes",
        "texturedir": f"{ASSETS_LINK}/textures"})
    root.insert(0, compiler)
    root.insert(1, copy.deepcopy(arm["option"]))
    custom = ET.Element("custom")
    ET.SubElement(custom, "text", {"name": "legible:assets", "data": SOURCE})
    ET.SubElement(custom, "text", {"name": "legible:controller", "data": CONTROLLER})
    root.insert(2, custom)

    # The home keyframe: our arm at HOME_ARM_Q with the study's open fingers, then Franka
    # Kitchen's objects as its keyframe has them, each free body raised out of what it sinks
    # into there.
    objects = [f"{v:.9g}" for v in _rested(original)[9:]]
    home = HOME_ARM_Q.split()
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", {"name": "home",
                                    "qpos": " ".join(home + arm["qpos"][7:9] + objects),
                                    "ctrl": " ".join(home + arm["ctrl"][7:])})
    ET.indent(root, space="  ")
    header = ("<!--\n  Franka Kitchen (Gupta et al. 2019; D4RL's kitchen) as gymnasium-robotics "
              f"{VERSION} ships it,\n  with the study's Panda: made by python/franka_kitchen.py "
              "compose (its module doc lists\n  every change); the meshes and textures are "
              f"linked at {ASSETS_LINK}/ on first use.\n  Apache License 2.0 (Google LLC, "
              "Vikash Kumar), as the package's files.\n-->\n")
    return header + ET.tostring(root, encoding="unicode") + "\n"


def main(argv: list[str]) -> int:
    if argv[:1] == ["compose"] and len(argv) == 1:
        folder = assets_folder(sys.executable)
        arm = pathlib.Path(__file__).resolve().parent.parent / "studies/scenes/kitchen.xml"
        sys.stdout.write(compose(folder / "package", arm))
        return 0
    if argv[:1] == ["assets"] and len(argv) == 2:
        print(ensure_assets(argv[1], SOURCE, sys.executable))
        return 0
    print("usage: franka_kitchen.py compose | assets SCENE", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
