"""Where a trained IBC energy puts the gripper's close (paper/experiments.md, "The baselines at
scale"; issue #32): p(close | s) = ∫ exp E(s, a) 1[a_grip > 0] da / ∫ exp E(s, a) da, estimated
with M uniform actions in the normalized box (the proposal of DFO's first pass), at the demos'
own states, grouped by what the demo does there:

- transit: the demo's gripper open, the end effector more than 8 cm above the target block's
  centre (the reach and the hover);
- descent: open, 3 cm or less above it (the last steps before the grasp);
- grasp: the demo's gripper closed (closing and lifting);
- shut in transit: the transit states with the fingers' opening in both observations set to
  0 (what the robot sees after closing on nothing at hover height; no demo has it).

A well-shaped energy closes with probability near 0 in transit and near 1 in grasp. A policy
that draws afresh every control step (IBC's) closes somewhere in a demo's transit with
probability 1 − Π_t (1 − p_t(close)) over its transit states: the table's last column, the mean
over the demos. The
condition is the training's: [o_{t−1}, o_t, g, g] normalized, g the demo's final observation
(block reach's training goal), o = [end effector (3), gripper opening (1), blocks (2 × 3)].

    python paper/scripts/ibc_gripper_probability.py DATASET CHECKPOINT... [--demos N] [--samples M]
"""

import sys
from pathlib import Path

import h5py
import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
from diffusion_reference import load_safetensors  # noqa: E402

TRANSIT_M = 0.08
DESCENT_M = 0.03


def normalize(x, low, high):
    """legible's MinMax: [low, high] → [−1, 1]; a constant dimension only shifted."""
    span = high - low
    scale = np.where(span < 1e-12, 1.0, 2.0 / np.where(span < 1e-12, 1.0, span))
    offset = np.where(span < 1e-12, -low, -1.0 - scale * low)
    return x * scale + offset


def energy(tensors):
    """The energy MLP (dense0 .. denseL, ReLU between; no dropout at inference)."""
    layers = sorted({int(name.split(".")[1][5:]) for name in tensors
                     if name.startswith("model.dense")})
    weights = [(torch.from_numpy(tensors[f"model.dense{i}.weight"]),
                torch.from_numpy(tensors[f"model.dense{i}.bias"])) for i in layers]

    def forward(x):
        for i, (w, b) in enumerate(weights):
            x = x @ w.T + b
            if i + 1 < len(weights):
                x = torch.relu(x)
        return x.squeeze(-1)
    return forward


def probe(dataset, checkpoint, demos, samples, rng):
    tensors = load_safetensors(checkpoint)
    forward = energy(tensors)
    n = {part: (tensors[f"normalizer.{part}.min"], tensors[f"normalizer.{part}.max"])
         for part in ("observation", "goal", "action")}
    groups = {"transit": [], "descent": [], "grasp": [], "shut in transit": []}
    early = []
    with h5py.File(dataset, "r") as file:
        names = sorted(file["data"].keys(), key=lambda name: int(name.split("_")[1]))
        for name in names[:demos]:
            demo = file["data"][name]
            obs = np.concatenate([demo["obs/robot0_eef_pos"][:],
                                  demo["obs/robot0_gripper_qpos"][:], demo["obs/object"][:]],
                                 axis=1)
            actions = demo["actions"][:]
            goal = obs[-1]
            blocks = obs[0, 4:].reshape(-1, 3)
            target = blocks[np.argmin(np.linalg.norm(blocks[:, :2] - goal[None, :2], axis=1))]
            on = normalize(obs, *n["observation"])
            gn = normalize(goal, *n["goal"])
            stays_open = 1.0
            shut = obs.copy()
            shut[:, 3] = 0.0
            sn = normalize(shut, *n["observation"])

            def p_close(previous, current):
                condition = np.concatenate([previous, current, gn, gn])
                a = rng.uniform(-1.0, 1.0, (samples, actions.shape[1]))
                x = torch.from_numpy(np.concatenate(
                    [np.repeat(condition[None], samples, 0), a], 1).astype(np.float32))
                with torch.no_grad():
                    p = torch.softmax(forward(x).double(), 0).numpy()
                return float(p[a[:, 3] > 0].sum())

            for t in range(1, len(obs)):
                close = p_close(on[t - 1], on[t])
                height = obs[t, 2] - target[2]
                if actions[t, 3] > 0:
                    groups["grasp"].append(close)
                elif height > TRANSIT_M:
                    groups["transit"].append(close)
                    groups["shut in transit"].append(p_close(sn[t - 1], sn[t]))
                    stays_open *= 1.0 - close
                elif height <= DESCENT_M:
                    groups["descent"].append(close)
            early.append(1.0 - stays_open)
    return groups, early


def main(arguments):
    demos, samples = 20, 2048
    for flag in ("--demos", "--samples"):
        if flag in arguments:
            at = arguments.index(flag)
            value = int(arguments[at + 1])
            del arguments[at:at + 2]
            demos, samples = (value, samples) if flag == "--demos" else (demos, value)
    if len(arguments) < 2:
        sys.exit(__doc__)
    torch.set_num_threads(1)
    dataset, checkpoints = arguments[0], arguments[1:]
    print("| checkpoint | p(close), transit | p(close), descent | p(close), grasp |"
          " p(close), shut in transit | states | a close in the transit |")
    print("|---|---|---|---|---|---|---|")
    for checkpoint in checkpoints:
        groups, early = probe(dataset, checkpoint, demos, samples, np.random.default_rng(0))
        cells = [f"{np.mean(v):.2f} (median {np.median(v):.2f})" for v in groups.values()]
        count = " / ".join(str(len(v)) for v in groups.values())
        print(f"| {checkpoint} | {' | '.join(cells)} | {count} | {np.mean(early):.2f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
