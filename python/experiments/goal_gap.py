"""Issue 15: how far the goal the sampler synthesizes (`tasks::block_reach::goal_observation`)
sits from the demos' real final observations (the goals training conditions on).

Each demo's goal is rebuilt from its own start as the sampler builds an episode's: the end
effector at the lift pose above the lifted block, the gripper at the demos' mean final opening,
that block raised by the lift height, the others where they started. Printed per dimension as a
Markdown table, in the goal normalizer's units (min-max to [-1, 1]; a dimension whose range is
below 1e-4 is shifted only, as `learning::normalizer` does) and in millimetres.

    python goal_gap.py RUN/dataset.hdf5 [--lift 0.10]
"""
import argparse

import h5py
import numpy as np


def observations(demo):
    obs = demo["obs"]
    ee = obs["robot0_eef_pos"][:]
    gripper = obs["robot0_gripper_qpos"][:].reshape(len(ee), -1)[:, :1]
    return np.concatenate([ee, gripper, obs["object"][:]], axis=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--lift", type=float, default=0.10, help="demos.lift_height_m")
    args = parser.parse_args()
    with h5py.File(args.dataset, "r") as f:
        runs = [observations(f["data"][name]) for name in f["data"]]
    starts = np.array([run[0] for run in runs])
    finals = np.array([run[-1] for run in runs])
    closed = finals[:, 3].mean()
    low, high = finals.min(0), finals.max(0)
    scale = np.where(high - low < 1e-4, 1.0, 2.0 / np.maximum(high - low, 1e-12))
    gaps = []
    for start, final in zip(starts, finals):
        blocks = start[4:].reshape(-1, 3)
        lifted = int(np.argmax(final[4:].reshape(-1, 3)[:, 2] - blocks[:, 2]))
        moved = blocks.copy()
        moved[lifted, 2] += args.lift
        above = [blocks[lifted, 0], blocks[lifted, 1], blocks[lifted, 2] + args.lift]
        synthesized = np.concatenate([above, [closed], moved.ravel()])
        gaps.append(np.abs(synthesized - final))
    gaps = np.array(gaps)
    names = ["ee x", "ee y", "ee z", "gripper"] + [
        f"block{b} {axis}" for b in range(blocks.shape[0]) for axis in "xyz"
    ]
    print("| goal dimension | median gap | 90th percentile | max | in metres: median (max) |")
    print("|---|---|---|---|---|")
    for i, name in enumerate(names):
        normalized = gaps[:, i] * scale[i]
        mm = gaps[:, i] * 1000
        print(
            f"| {name} | {np.median(normalized):.4f} | {np.percentile(normalized, 90):.4f} "
            f"| {normalized.max():.4f} | {np.median(mm):.2f} mm (max {mm.max():.2f}) |"
        )


if __name__ == "__main__":
    main()
