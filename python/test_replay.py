"""Tests of replay.write_html on studies/scenes/block_reach.xml with two short synthetic rollouts:
the page is self-contained and names the rollouts, headless Chromium draws the robots and the
animation plays (two screenshots at different times differ), and malformed input is refused.

Chromium: /usr/bin/chromium (Debian's package). Running as root without it, the test installs
it with apt-get (saying so on stderr); otherwise the rendering test is skipped. WebGL renders
through SwiftShader (software), so the screenshots take a few seconds each; they run in
turn. The whole file takes about 15 s on 2 cores. Pillow, which reads the screenshots, comes
with drake (through matplotlib).
"""

import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from drake_kinematics import DrakeArm, read_home_q
from replay import screenshot, write_html

SCENE = str(Path(__file__).resolve().parent.parent / "studies" / "scenes" / "block_reach.xml")
OBJECTS = ["block_left", "block_right"]
T, DT = 40, 0.05  # frames, s: a 2 s animation


def _keyframe_blocks() -> list[list[float]]:
    """The blocks' free poses [x, y, z, qw, qx, qy, qz] in the MJCF's home keyframe."""
    key = next(k for k in ET.parse(SCENE).getroot().iter("key") if k.get("name") == "home")
    qpos = [float(v) for v in key.get("qpos").split()]
    return [qpos[9:16], qpos[16:23]]


def _rollout(arm: DrakeArm, label: str, arm_name: str, seed: int, target: str) -> dict:
    """T frames: the arm from home toward the target's side, the gripper closing from 0.08 to
    0.02 m, the target block rising 0.1 m over the last 10 frames; ee_path by Drake's FK."""
    home = read_home_q(SCENE)
    side = 1.0 if target == "block_left" else -1.0
    goal = home + np.array([0.25 * side, 0.5, 0.0, 0.55, 0.0, -0.1, 0.0])
    s = np.linspace(0.0, 1.0, T)[:, None]
    q = home + s * (goal - home)
    blocks = _keyframe_blocks()
    states = []
    for t in range(T):
        row = [list(b) for b in blocks]
        row[OBJECTS.index(target)][2] += 0.1 * max(0, t - (T - 11)) / 10
        states.append(row)
    return {"label": label, "arm": arm_name, "seed": seed, "control_dt": DT,
            "joint_path": np.c_[q, 0.08 - 0.06 * s].tolist(), "object_states": states,
            "ee_path": arm.fk_jacobian(q)[0].tolist(), "target": target,
            "other": OBJECTS[1 - OBJECTS.index(target)]}


@pytest.fixture(scope="module")
def rollouts() -> list[dict]:
    arm = DrakeArm(SCENE)
    return [_rollout(arm, "legibility-diffuser · seed 3", "legibility-diffuser", 3, "block_right"),
            _rollout(arm, "baseline-bc · seed 5", "baseline-bc", 5, "block_left")]


@pytest.fixture(scope="module")
def page(rollouts, tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("replay") / "replay.html"
    return out, write_html(SCENE, OBJECTS, rollouts, str(out))


@pytest.fixture(scope="module")
def chromium() -> str:
    """Path of Chromium, installed with apt-get when missing and running as root."""
    path = shutil.which("chromium")
    if path is None and hasattr(os, "geteuid") and os.geteuid() == 0:
        print("test_replay: chromium missing; installing it with apt-get", file=sys.stderr)
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "update", "-qq"], env=env, check=False)
        subprocess.run(["apt-get", "install", "-y", "-qq", "chromium"], env=env, check=False)
        path = shutil.which("chromium")
    if path is None:
        pytest.skip("chromium is not installed (apt-get install chromium needs root)")
    return path


def test_page_is_self_contained_and_names_the_rollouts(page, rollouts):
    out, result = page
    text = out.read_text(encoding="utf-8")
    assert result == {"bytes": out.stat().st_size, "frames": T, "rollouts": 2}
    assert 1_000_000 < result["bytes"] < 10_000_000
    assert not re.search(r"<script[^>]*\bsrc\s*=\s*[\"']?\s*(https?:)?//", text, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?\s*(https?:)?//", text, re.I)
    assert 'id="replay-caption"' in text
    for r in rollouts:
        assert r["label"] in text
        assert f"arm {r['arm']}, seed {r['seed']}" in text
    assert "target (g+)" in text and "other goal (g&minus;)" in text
    assert not list(out.parent.glob(".replay-*"))  # no temporary file left behind


def _robot_pixels(png: Path) -> np.ndarray:
    """Mask of the pixels of the arm's colour, rgba 0.92 0.92 0.95 in the MJCF, shaded: light,
    nearly grey, slightly blue (the caption's warm text and the black controls bar are not)."""
    a = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    return (a.min(-1) > 100) & (np.abs(r - g) <= 12) & (b - r >= 1) & (b - r <= 30)


def test_page_renders_the_robots_and_plays(page, chromium, tmp_path):
    out, _ = page
    shots = {ms: tmp_path / f"at_{ms}ms.png" for ms in (300, 1500)}
    for ms, png in shots.items():
        assert screenshot(str(out), str(png), at_ms=ms, size=(800, 600), chromium=chromium)
    early, late = (_robot_pixels(png) for png in shots.values())
    half = early.shape[1] // 2
    for mask in (early, late):  # both copies of the arm are drawn, left and right
        assert mask[:, :half].sum() > 300 and mask[:, half:].sum() > 300, mask.sum()
    a, b = (np.asarray(Image.open(png).convert("RGB")).astype(int) for png in shots.values())
    assert (np.abs(a - b).sum(-1) > 40).sum() > 500  # the arms moved between the shots
    assert (early ^ late).sum() > 300


def _bad(rollouts, change):
    """A deep-enough copy of rollouts with change(first rollout) applied."""
    copied = [dict(r) for r in rollouts]
    change(copied[0])
    return copied


@pytest.mark.parametrize("change, message", [
    (lambda r: r.update(joint_path=[*r["joint_path"][:5], [0.0] * 7, *r["joint_path"][6:]]),
     r"rollout 0 .*joint_path row 5 is not 8 floats"),
    (lambda r: r.update(object_states=[row[:1] for row in r["object_states"]]),
     r"rollout 0 .*object_states row 0 has 1 entries, expected one per object \(2"),
    (lambda r: r.update(target="block_middle"),
     r"rollout 0 .*target 'block_middle' is not among objects"),
    (lambda r: r.update(other=r["target"]), r"rollout 0 .*target and other are both"),
    (lambda r: r.update(ee_path=r["ee_path"][:-1]),
     r"rollout 0 .*joint_path, object_states and ee_path must have the same number of rows, "
     r"got 40, 40, 39"),
    (lambda r: r.update(object_states=[[row[0][:3], row[1]] for row in r["object_states"]]),
     r"rollout 0 .*object_states\[:\]\[0\] \(block_left\) row 0 is not 7 floats"),
    (lambda r: r.update(object_states=[[[*row[0][:3], 2, 0, 0, 0], row[1]]
                                       for row in r["object_states"]]),
     r"rollout 0 .*block_left's quaternion has norm 2"),
    (lambda r: r.update(control_dt=0), r"rollout 0 .*control_dt must be a positive number"),
    (lambda r: r.update(seed="3"), r"rollout 0 .*seed must be an int"),
    (lambda r: r.pop("ee_path"), r"rollout 0 .*missing field\(s\) \['ee_path'\]"),
], ids=["joint_row", "object_count", "target", "target_is_other", "lengths", "object_width",
        "quaternion", "control_dt", "seed", "missing"])
def test_malformed_rollout_is_refused(rollouts, tmp_path, change, message):
    out = tmp_path / "replay.html"
    with pytest.raises(ValueError, match=message):
        write_html(SCENE, OBJECTS, _bad(rollouts, change), str(out))
    assert not out.exists()


def test_empty_rollouts_are_refused(tmp_path):
    with pytest.raises(ValueError, match="rollouts: empty"):
        write_html(SCENE, OBJECTS, [], str(tmp_path / "replay.html"))


def test_unknown_object_is_refused(rollouts, tmp_path):
    with pytest.raises(ValueError, match="objects: .* has no body 'block_middle'"):
        write_html(SCENE, ["block_left", "block_middle"], rollouts, str(tmp_path / "r.html"))


def test_without_chromium_no_screenshot_is_written(page, tmp_path, monkeypatch):
    out, _ = page
    monkeypatch.setattr("replay.shutil.which", lambda name: None)
    png = tmp_path / "frame.png"
    assert screenshot(str(out), str(png)) is False
    assert not png.exists()
