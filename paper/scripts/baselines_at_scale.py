"""The baselines at scale (paper/experiments.md, "The baselines at scale"; issue #32): one row
per experiment directory, and the success curves against each factor as one SVG.

Each DIR holds `experiment.json` ({"method": "ibc" | "c-bet", "changes": {key: value} against
the study's section, "train_s": seconds or null where the checkpoint is another's, "eval_s"}),
`train.txt` where it trained (`legible train`'s output, whose time replaces "train_s"), and the
rollouts of `legible evaluate --out DIR/eval` (`DIR/eval/rollouts/<method>.jsonl`).
Per directory, over its episodes:

- success (the share of lifts), with Wilson's 95% interval in the figure;
- Eq. 8, normalized (the lines' `legibility`: failures cut at their closest approach), mean ± std;
- mode switches a rollout: reversals of the end effector's motion along the axis from g⁻ to g*
  in xy, s(t) = (x_t − g⁻)·u, u = (g* − g⁻)/|g* − g⁻|, counted with a hysteresis of
  HYSTERESIS_M (a reversal counts once s has come back that far from its last extremum, so
  the controller's jitter is not counted). A reach straight to g* has none; a path that runs
  up and down the column between the blocks has one a turn;
- the share of rollouts with at least one switch;
- gripper closings a rollout (the opening, `joint_path[t][7]`, falling from above OPEN_M to
  below CLOSED_M: each closing counted once, however the fingers jitter once closed);
- the end effector's height above g*'s centre (m) when the gripper first closes (median).

    python paper/scripts/baselines_at_scale.py [--study STUDY] [--svg FILE] DIR...

The figure has one panel per (method, key) whose values are numbers: success (Wilson's 95%
interval) and Eq. 8 (mean ± std) against the value (log scale), the method's unchanged run
(at STUDY's value of the key; default studies/block_reach.toml) included in every panel of
its method.
"""

import json
import math
import re
import statistics
import sys

HYSTERESIS_M = 0.02
OPEN_M = 0.06  # the Panda's fingers open to 0.08 m
CLOSED_M = 0.0495  # just under the 0.05 m block: closed on it (0.043–0.049 held) or on nothing


def switches(line):
    """Reversals of the motion along g⁻ → g* (with hysteresis) of one episode."""
    g, o = line["goal"], line["opposing_goal"]
    ux, uy = g[0] - o[0], g[1] - o[1]
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    s = [(x[0] - o[0]) * ux + (x[1] - o[1]) * uy for x in line["ee_path"]]
    count, direction, extremum = 0, 0, s[0]
    for value in s[1:]:
        if direction == 0:
            if abs(value - extremum) > HYSTERESIS_M:
                direction, extremum = (1 if value > extremum else -1), value
        elif direction * (value - extremum) > 0:
            extremum = value
        elif direction * (extremum - value) > HYSTERESIS_M:
            count, direction, extremum = count + 1, -direction, value
    return count


def closings(line):
    """(gripper closings, ee height above g* at the first) of one episode: the opening
    (`joint_path[t][7]`) going from above OPEN_M to below CLOSED_M, each time counted once."""
    count, is_open, first = 0, True, None
    for t, row in enumerate(line["joint_path"]):
        if is_open and row[7] < CLOSED_M:
            count, is_open = count + 1, False
            if first is None:
                first = line["ee_path"][t][2] - line["goal"][2]
        elif not is_open and row[7] > OPEN_M:
            is_open = True
    return count, first


def summary(folder):
    experiment = json.load(open(f"{folder}/experiment.json"))
    # `legible train`'s own report of its time ("…; 251.4 s, 7.95 steps/s"), where it trained.
    try:
        found = re.search(r"; ([0-9.]+) s, [0-9.]+ steps/s", open(f"{folder}/train.txt").read())
        experiment["train_s"] = float(found.group(1)) if found else experiment["train_s"]
    except FileNotFoundError:
        pass
    path = f"{folder}/eval/rollouts/{experiment['method']}.jsonl"
    lines = [json.loads(row) for row in open(path) if row.strip()]
    counts = [switches(line) for line in lines]
    grips = [closings(line) for line in lines]
    heights = [h for _, h in grips if h is not None]
    scores = [line["legibility"] for line in lines if line.get("legibility") is not None]
    return {
        **experiment,
        "folder": folder,
        "episodes": len(lines),
        "successes": sum(line["success"] for line in lines),
        "eq8": (statistics.mean(scores), statistics.stdev(scores)) if len(scores) > 1 else None,
        "switches": statistics.mean(counts),
        "switching": sum(c > 0 for c in counts) / len(lines),
        "closings": statistics.mean(c for c, _ in grips),
        "first_close_height": statistics.median(heights) if heights else float("nan"),
    }


def wilson(successes, n, z=1.959964):
    """Wilson's score interval of a binomial proportion."""
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def changes_text(r):
    return ", ".join(f"{k} = {json.dumps(v)}" for k, v in r["changes"].items()) or "the study's"


def table(rows):
    print("| method | settings | success | Eq. 8 | mode switches a rollout |"
          " rollouts that switch | gripper closings |"
          " height above g* at the first closing (m) | train (s) | rollouts (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        eq8 = f"{r['eq8'][0]:.2f} ± {r['eq8'][1]:.2f}" if r["eq8"] else ""
        train = f"{r['train_s']:.0f}" if r["train_s"] else "(reused)"
        print(f"| {r['method']} | {changes_text(r)} | {r['successes'] / r['episodes']:.0%} |"
              f" {eq8} | {r['switches']:.2f} | {r['switching']:.0%} | {r['closings']:.2f} |"
              f" {r['first_close_height']:.3f} | {train} | {r['eval_s']:.0f} |")


def number(value):
    """A key's value as a number; None for anything else (booleans and names included)."""
    if isinstance(value, bool):
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def panels(rows):
    """(method, key, [(value, row)]) for every key with numeric values, the base row at the
    study's value (read from the row's key if another row sets it)."""
    out = []
    for method in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == method]
        base = [r for r in mine if not r["changes"]]
        keys = dict.fromkeys(k for r in mine for k in r["changes"] if len(r["changes"]) == 1)
        for key in keys:
            points = [(number(r["changes"][key]), r) for r in mine
                      if list(r["changes"]) == [key] and number(r["changes"][key]) is not None]
            if not points:
                continue
            study_value = STUDY_VALUES.get((method, key), DEFAULTS.get((method, key)))
            if base and study_value is not None:
                points.append((study_value, base[0]))
            out.append((method, key, sorted(points, key=lambda p: p[0])))
    return out


def study_values(study):
    """{(method, key): value} of the study file's [ibc] and [c_bet] sections."""
    import tomllib
    with open(study, "rb") as handle:
        sections = tomllib.load(handle)
    return {(method, key): value
            for method, section in (("ibc", "ibc"), ("c-bet", "c_bet"))
            for key, value in sections.get(section, {}).items()
            if isinstance(value, (int, float)) and not isinstance(value, bool)}


def svg(rows, file):
    """Success (blue, Wilson 95% bars) and Eq. 8 (orange, mean ± std) against each factor, one
    panel per (method, key)."""
    found = panels(rows)
    w, h, pad, legend = 320, 240, 48, 24
    columns = min(3, len(found)) or 1
    rows_n = (len(found) + columns - 1) // columns
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{columns * w}"'
             f' height="{legend + rows_n * h}" font-family="DejaVu Sans, sans-serif"'
             f' font-size="11">',
             '<rect width="100%" height="100%" fill="white"/>',
             '<circle cx="16" cy="12" r="3.5" fill="#1f77b4"/>',
             '<text x="24" y="16" fill="#1f77b4">success (bars: Wilson 95%)</text>',
             '<rect x="203" y="9" width="6" height="6" fill="#ff7f0e"/>',
             '<text x="214" y="16" fill="#ff7f0e">Eq. 8 (bars: ± std)</text>']
    for i, (method, key, points) in enumerate(found):
        ox, oy = (i % columns) * w, legend + (i // columns) * h
        xs = [math.log2(v) for v, _ in points]
        lo, hi = min(xs), max(xs)
        span = (hi - lo) or 1.0
        top = max([1.0] + [math.ceil(2 * (r["eq8"][0] + r["eq8"][1])) / 2
                           for _, r in points if r["eq8"]])
        px = lambda x: ox + pad + (x - lo) / span * (w - 1.6 * pad)
        py = lambda y: oy + h - pad - max(0.0, min(y, top)) / top * (h - 1.6 * pad)
        parts.append(f'<text x="{ox + w / 2}" y="{oy + 16}" text-anchor="middle" font-size="13">'
                     f'{method}: against {key}</text>')
        for x2, y2 in ((px(hi), py(0)), (px(lo), py(top))):
            parts.append(f'<line x1="{px(lo)}" y1="{py(0)}" x2="{x2}" y2="{y2}" stroke="black"/>')
        ticks = [t / 2 for t in range(int(2 * top) + 1)]
        for tick in ticks:
            parts.append(f'<text x="{px(lo) - 4}" y="{py(tick) + 4}" text-anchor="end">'
                         f'{tick:g}</text>')
            parts.append(f'<line x1="{px(lo)}" y1="{py(tick)}" x2="{px(hi)}" y2="{py(tick)}"'
                         f' stroke="#ddd"/>')
        success, legibility = [], []
        for (value, r), x in zip(points, xs):
            n, k = r["episodes"], r["successes"]
            low, high = wilson(k, n)
            parts.append(f'<line x1="{px(x)}" y1="{py(low)}" x2="{px(x)}" y2="{py(high)}"'
                         f' stroke="#1f77b4"/>')
            parts.append(f'<circle cx="{px(x)}" cy="{py(k / n)}" r="3.5" fill="#1f77b4"/>')
            parts.append(f'<text x="{px(x)}" y="{py(0) + 14}" text-anchor="middle">'
                         f'{value:g}</text>')
            success.append(f"{px(x)},{py(k / n)}")
            if r["eq8"]:
                mean, std = r["eq8"]
                parts.append(f'<line x1="{px(x) + 3}" y1="{py(mean - std)}" x2="{px(x) + 3}"'
                             f' y2="{py(mean + std)}" stroke="#ff7f0e"/>')
                parts.append(f'<rect x="{px(x)}" y="{py(mean) - 3}" width="6" height="6"'
                             f' fill="#ff7f0e"/>')
                legibility.append(f"{px(x) + 3},{py(mean)}")
        parts.append(f'<polyline points="{" ".join(success)}" fill="none" stroke="#1f77b4"/>')
        parts.append(f'<polyline points="{" ".join(legibility)}" fill="none" stroke="#ff7f0e"/>')
        parts.append(f'<text x="{ox + w / 2}" y="{oy + h - 12}" text-anchor="middle">{key}'
                     f' (log scale)</text>')
    parts.append("</svg>")
    text = "\n".join(parts) + "\n"
    temporary = file + ".tmp"
    open(temporary, "w").write(text)
    import os
    os.replace(temporary, file)


# The keys a study file may leave out, at their defaults (studies/README.md).
DEFAULTS = {("ibc", "action_steps"): 1, ("ibc", "final_temperature"): 1.0}
STUDY_VALUES = {}


def main(arguments):
    global STUDY_VALUES
    figure, study = None, "studies/block_reach.toml"
    while arguments[:1] in (["--svg"], ["--study"]):
        if arguments[0] == "--svg":
            figure = arguments[1]
        else:
            study = arguments[1]
        arguments = arguments[2:]
    STUDY_VALUES = study_values(study)
    rows = [summary(folder) for folder in arguments]
    table(rows)
    if figure:
        svg(rows, figure)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
