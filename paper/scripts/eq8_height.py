"""Why Eq. 8 in 3-D ranks the arms differently from Eq. 8 in xy (paper/experiments.md).

Reads a block-reach run's rollout lines (`rollouts/<arm>.jsonl`, as `legible report` rescored
them is not needed: the lines hold the paths) and, per arm, over each line's scored samples
s_k = x_{k τ_a}, k = 1 … K (K from the line's `scored.last_step`), prints

- the 1/k-weighted mean height of the end effector above g⁻ (m): what the 3-D norm adds;
- the 1/k-weighted mean distance from g⁻ across the table (m): all that xy measures;
- the share of the first sample's weight in Σ 1/k;

and, over all lines of the learned and planned arms, Pearson's r of each line's raw 3-D score
with its weighted height and with its raw xy score.

    python paper/scripts/eq8_height.py runs/block_reach/full
"""

import json
import math
import sys
from pathlib import Path

TAU = 8  # score.action_steps of studies/block_reach.toml


def terms(line):
    """(weighted height, weighted xy distance, raw 3-D, raw xy) of one line."""
    path, last = line["ee_path"], line["scored"]["last_step"]
    approached = line["scored"]["approached"]
    goal, other = line["goal"], line["opposing_goal"]
    # Scored against the block opposing the one approached (two blocks: the other one).
    g_minus = other if approached == line["target"] else goal
    height = across = three_d = xy = weights = 0.0
    for k in range(1, last // TAU + 1):
        s = path[k * TAU]
        dz = s[2] - g_minus[2]
        dxy = math.hypot(s[0] - g_minus[0], s[1] - g_minus[1])
        height += dz / k
        across += dxy / k
        three_d += math.hypot(dxy, dz) / k
        xy += dxy / k
        weights += 1.0 / k
    if weights == 0.0:
        return None
    return height / weights, across / weights, three_d, xy, 1.0 / weights


def pearson(a, b):
    n = len(a)
    ma, mb = sum(a) / n, sum(b) / n
    cov = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    return cov / math.sqrt(sum((x - ma) ** 2 for x in a) * sum((y - mb) ** 2 for y in b))


def main(run):
    rows, pooled = [], []
    for file in sorted((Path(run) / "rollouts").glob("*.jsonl")):
        scored = [t for t in (terms(json.loads(l)) for l in file.open()) if t]
        if not scored:
            continue
        mean = lambda i: sum(t[i] for t in scored) / len(scored)
        rows.append((file.stem, mean(0), mean(1), mean(4), len(scored)))
        pooled.extend(scored)
    print("| arm | weighted height above g⁻ (m) | weighted distance across the table (m) | first sample's share of the weight | n |")
    print("|---|---|---|---|---|")
    for arm, height, across, share, n in rows:
        print(f"| {arm} | {height:.3f} | {across:.3f} | {share:.2f} | {n} |")
    three_d = [t[2] for t in pooled]
    print()
    print(f"Pearson r over {len(pooled)} lines: raw 3-D score with weighted height "
          f"{pearson(three_d, [t[0] for t in pooled]):.2f}, with raw xy score "
          f"{pearson(three_d, [t[3] for t in pooled]):.2f}")


if __name__ == "__main__":
    main(sys.argv[1])
