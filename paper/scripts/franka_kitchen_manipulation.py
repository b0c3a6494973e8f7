"""Can the study's controller do each of Franka Kitchen's seven tasks? One scripted
manipulation per object on studies/scenes/franka_kitchen.xml, through mujoco_sim.SceneSim
(the controller every demo and rollout uses: end-effector position targets, a gripper command
and, in this scene, a wrist angle that turns home's orientation about the approach axis;
clamp-limits mode), judged as D4RL judges it: the object's elements of qpos
within BONUS_THRESH = 0.3 (L2) of OBS_ELEMENT_GOALS.

The six jointed objects are grasped at a handle from the front with the gripper pointing at
the kitchen (home's orientation) and dragged along the handle's path (the scene's own
kinematics at each joint position, as the primitive kitchen's demonstrator does):
approach to `BACK` m in front of the handle, in, close, drag to `overshoot` × the goal
(clipped to the joint's range), open, back out. The kettle's handle, a bar along x, is pinched
from the front with the wrist turned by -pi/2 (the action's fifth number in this scene: the
fingers then close along z), lifted, carried toward its goal and set down.

Usage: python paper/scripts/franka_kitchen_manipulation.py (from the repository root, with
the study's Python environment; the scene's assets must be linked: `legible scene check
studies/scenes/franka_kitchen.xml` does it). Prints one line per object and the controller's
tracking errors; deterministic (no random draw).
"""

import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import mujoco_sim  # noqa: E402

SCENE = str(ROOT / "studies/scenes/franka_kitchen.xml")
BONUS_THRESH = 0.3
# D4RL's OBS_ELEMENT_INDICES and OBS_ELEMENT_GOALS (qpos indices: 7 arm joints, 2 fingers,
# then the kitchen, as in Franka Kitchen's own model).
ELEMENTS = {
    "microwave": ([22], [-0.75]),
    "kettle": (list(range(23, 30)), [-0.23, 0.75, 1.62, 0.99, 0.0, 0.0, -0.06]),
    "bottom burner": ([11, 12], [-0.88, -0.01]),
    "top burner": ([15, 16], [-0.92, -0.01]),
    "light switch": ([17, 18], [-0.69, -0.05]),
    "slide cabinet": ([19], [0.37]),
    "hinge cabinet": ([20, 21], [0.0, 1.45]),
}
# Jointed objects: body, handle geom, the joint's goal, overshoot, grasp offset (m, along y:
# the knobs are held 2 cm short of the handle's centre, by the front of their end cylinder;
# the microwave's handle 1 cm past it, as the arm stops about 5 cm short there, at the edge
# of its reach).
DRAGS = {
    "microwave": ("microdoorroot", "microdoorroot_geom5", -0.75, 1.1, 0.01),
    "bottom burner": ("knob_2", "knob_2_geom2", -0.88, 1.3, -0.02),
    "top burner": ("knob_4", "knob_4_geom2", -0.92, 1.3, -0.02),
    "light switch": ("lightswitchroot", "lightswitchroot_geom1", -0.69, 1.1, 0.0),
    "slide cabinet": ("slidelink", "slidelink_geom7", 0.37, 1.1, 0.0),
    "hinge cabinet": ("hingerightdoor", "hingerightdoor_geom4", 1.45, 1.1, 0.0),
}
BACK = 0.1  # m in front of the handle where the approach ends
KETTLE_WRIST = -np.pi / 2  # rad: joint 7 has 1.3 rad left that way from home, 1.6 the other
KETTLE_TO_Y = 0.70  # m: where the kettle's handle is carried (its goal centre is at y 0.75)
OPEN, CLOSED = -1.0, 1.0


def d4rl_distance(name: str, qpos: np.ndarray) -> float:
    index, goal = ELEMENTS[name]
    return float(np.linalg.norm(qpos[index] - np.asarray(goal)))


class Script:
    """Straight-line motions through the controller, one environment."""

    def __init__(self, sim: mujoco_sim.SceneSim):
        self.sim = sim
        self.wrist = 0.0  # rad, the action's wrist angle (mujoco_sim.SceneSim.step)
        self.observation = sim.reset([0])

    def at(self) -> np.ndarray:
        return self.observation["ee_pos"][0]

    def move(self, to, gripper: float, steps: int) -> float:
        """steps control steps along the line from here to `to`; returns the miss (m)."""
        start, to = self.at().copy(), np.asarray(to, dtype=float)
        for u in np.linspace(0.0, 1.0, steps + 1)[1:]:
            self.observation = self.sim.step((start + u * (to - start))[None], np.array([gripper]),
                                            np.array([self.wrist]))
        return float(np.linalg.norm(self.at() - to))

    def hold(self, gripper: float, steps: int) -> None:
        self.move(self.at(), gripper, steps)

    def follow(self, path: np.ndarray, gripper: float) -> float:
        for point in path:
            self.observation = self.sim.step(point[None], np.array([gripper]),
                                            np.array([self.wrist]))
        return float(np.linalg.norm(self.at() - path[-1]))


def drag(sim: mujoco_sim.SceneSim, name: str) -> dict:
    body, geom, goal, overshoot, offset = DRAGS[name]
    m = sim.model
    joint = m.body_jntadr[m.body(body).id]
    to = float(np.clip(goal * overshoot, *m.jnt_range[joint]))
    path = sim.handle_path(body, geom, np.linspace(0.0, to, 30)) + np.array([0.0, offset, 0.0])
    grasp, front = path[0], path[0] - np.array([0.0, BACK, 0.0])
    script = Script(sim)
    miss = {"approach": script.move(front, OPEN, 30)}
    script.hold(OPEN, 10)
    miss["grasp"] = script.move(grasp, OPEN, 10)
    script.hold(OPEN, 4)
    script.hold(CLOSED, 6)
    miss["drag"] = script.follow(path[1:], CLOSED)
    script.hold(CLOSED, 3)
    script.hold(OPEN, 5)
    script.move(path[-1] - np.array([0.0, BACK, 0.0]), OPEN, 8)
    qpos = sim.data[0].qpos
    return {"state": float(qpos[m.jnt_qposadr[joint]]), "miss": miss, "qpos": qpos.copy()}


def lift_kettle(sim: mujoco_sim.SceneSim) -> dict:
    """The kettle by its handle (a bar along x) from the front, the wrist turned -pi/2 so that
    the fingers close across it (along z), lifted, carried toward its goal and set down."""
    m = sim.model
    script = Script(sim)
    d = sim.data[0]
    bar = d.geom_xpos[m.geom("kettleroot_geom8").id].copy()
    script.wrist = KETTLE_WRIST
    miss = {"approach": script.move(bar - np.array([0.0, 0.12, 0.0]), OPEN, 30)}
    script.hold(OPEN, 10)
    miss["grasp"] = script.move(bar, OPEN, 12)
    script.hold(CLOSED, 6)
    script.move(bar + np.array([0.0, 0.0, 0.08]), CLOSED, 15)
    script.move(np.array([bar[0], KETTLE_TO_Y, bar[2] + 0.08]), CLOSED, 30)
    miss["carry"] = script.move(np.array([bar[0], KETTLE_TO_Y, bar[2] + 0.01]), CLOSED, 12)
    script.hold(OPEN, 6)
    script.move(script.at() - np.array([0.0, 0.12, 0.0]), OPEN, 10)
    script.wrist = 0.0
    script.hold(OPEN, 10)
    return {"state": d.qpos[23:26].round(3).tolist(), "miss": miss, "qpos": d.qpos.copy()}


def main() -> int:
    sim = mujoco_sim.SceneSim(SCENE, 1, control_hz=12.5)
    print(f"controller: clamp_limits={sim.clamp_limits}; home end effector "
          f"{np.round(sim.reset([0])['ee_pos'][0], 3).tolist()}")
    print(f"{'object':<14} {'how':<34} {'state':>22} {'D4RL distance':>14} done  misses (m)")
    done = 0
    for name in ELEMENTS:
        if name == "kettle":
            result, how = lift_kettle(sim), "handle pinched, wrist -pi/2, carried"
        else:
            result, how = drag(sim, name), "grasped from the front, dragged"
        distance = d4rl_distance(name, result["qpos"])
        done += distance < BONUS_THRESH
        misses = ", ".join(f"{k} {v:.3f}" for k, v in result["miss"].items())
        state = result["state"]
        state = f"{state:.3f}" if isinstance(state, float) else str(state)
        print(f"{name:<14} {how:<34} {state:>22} {distance:>14.3f} "
              f"{'yes' if distance < BONUS_THRESH else 'no ':<5} {misses}")
    print(f"{done} of {len(ELEMENTS)} within D4RL's threshold {BONUS_THRESH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
