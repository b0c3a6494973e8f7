"""Issue 15: why one block fails more than the other. Per learned arm, target and outcome: how
far the end effector swings away from the other block (beyond the target, sideways), the
smallest joint-limit margin on the way (Franka Panda's limits) and which joint it is; then
the same swing for the run's demos.

    python block_sides.py RUN
"""
import argparse
import json
from collections import Counter

import h5py
import numpy as np

LOWER = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
UPPER = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
ARMS = ["diffusion-policy", "legibility-diffuser"]


def swing(path, target_y, other_y):
    """The largest sideways excursion beyond the target, away from the other block (m)."""
    away = np.sign(target_y - other_y)
    return max(away * (point[1] - target_y) for point in path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run")
    args = parser.parse_args()
    groups = {}
    for arm in ARMS:
        with open(f"{args.run}/rollouts/{arm}.jsonl") as lines:
            for line in lines:
                e = json.loads(line)
                q = np.array(e["joint_path"])[:, :7]
                margins = np.minimum(q - LOWER, UPPER - q).min(axis=0)
                row = (
                    swing(e["ee_path"], e["goal"][1], e["opposing_goal"][1]),
                    margins.min(),
                    f"q{int(np.argmin(margins)) + 1}",
                )
                groups.setdefault((arm, e["target"], e["success"]), []).append(row)
    print("| arm | target | outcome | n | swing away, median (m) | joint-limit margin, median (rad) | joint nearest its limit |")
    print("|---|---|---|---|---|---|---|")
    for (arm, target, success), rows in sorted(groups.items()):
        joint, count = Counter(r[2] for r in rows).most_common(1)[0]
        print(
            f"| {arm} | {target} | {'success' if success else 'failure'} | {len(rows)} "
            f"| {np.median([r[0] for r in rows]):.3f} | {np.median([r[1] for r in rows]):.3f} "
            f"| {joint} ({count} of {len(rows)}) |"
        )
    with h5py.File(f"{args.run}/dataset.hdf5", "r") as f:
        swings = {}
        for name in f["data"]:
            demo = f["data"][name]
            target = demo.attrs["target"]
            blocks = demo["obs"]["object"][0].reshape(-1, 3)
            # Block reach's two blocks: the target is the one the demo's name says.
            k = 0 if target == "block_left" else 1
            ee = demo["obs"]["robot0_eef_pos"][:]
            swings.setdefault(target, []).append(swing(ee, blocks[k][1], blocks[1 - k][1]))
    for target, values in sorted(swings.items()):
        print(
            f"demos to {target}: n = {len(values)}, swing away median {np.median(values):.3f}, "
            f"90th percentile {np.percentile(values, 90):.3f}, max {max(values):.3f} m"
        )


if __name__ == "__main__":
    main()
