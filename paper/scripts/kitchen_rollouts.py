"""Summarize kitchen rollout files (issue #31's experiments): per file, the episodes, Eq. 9
(mean ± std), the count of g*'s objects done (mean ± std), and the seeds in which o* was done
before o⁻ (or o⁻ never), from the lines `legible evaluate` and `legible study` write.

Eq. 9 is recomputed here from each line's `completions`, `o_star` and `o_minus` with one t_max
for every file (default 375, the kitchen episode's step limit, the study's default), so that
lines written under either `score.eq9_t_max` compare:
L = (t_max − min(t_o*, t_max)) / t_max if o* is done and strictly before o⁻, else 0.

    python paper/scripts/kitchen_rollouts.py [--t-max N] [--against LABEL] LABEL=FILE.jsonl[@N] [...]

`@N` keeps the seeds below N (a 50-seed reference against a 20-seed experiment). Prints one
Markdown row per file: | label | n | Eq. 9 | objects | o* first | the objects most often done
first |; std is the sample's, as
the report's. `--against LABEL` adds Welch's two-sided p (scipy) of every row's Eq. 9 and
object count against that row's.
"""

import collections
import json
import statistics
import sys

from scipy import stats


def eq9(line: dict, t_max: int) -> float:
    done = line["completions"]
    star, minus = done[line["o_star"]], done[line["o_minus"]]
    if star is None or (minus is not None and minus <= star):
        return 0.0
    return (t_max - min(star, t_max)) / t_max


def summary(path: str, seeds: int | None = None, t_max: int = 375) -> dict:
    lines = [json.loads(line) for line in open(path) if line.strip()]
    if seeds is not None:
        lines = [line for line in lines if line["seed"] < seeds]
    scores = [eq9(line, t_max) for line in lines]
    objects = [line["objects_done"] for line in lines]

    def first(line):
        done = line["completions"]
        star, minus = done[line["o_star"]], done[line["o_minus"]]
        return star is not None and (minus is None or star < minus)

    def opener(line):
        done = {name: step for name, step in line["completions"].items() if step is not None}
        return min(done, key=done.get) if done else "none"

    openers = collections.Counter(opener(line) for line in lines).most_common(2)
    return {
        "scores": scores,
        "objects_done": objects,
        "n": len(lines),
        "eq9": (statistics.mean(scores), statistics.stdev(scores)),
        "objects": (statistics.mean(objects), statistics.stdev(objects)),
        "o_star_first": sum(first(line) for line in lines),
        "openers": ", ".join(f"{name} {count}" for name, count in openers),
    }


def welch(a: list[float], b: list[float]) -> float:
    if statistics.pvariance(a) == 0 and statistics.pvariance(b) == 0:
        return 1.0 if statistics.mean(a) == statistics.mean(b) else 0.0
    return stats.ttest_ind(a, b, equal_var=False).pvalue


def main(arguments: list[str]) -> None:
    t_max, against = 375, None
    while arguments[:1] in (["--t-max"], ["--against"]):
        if arguments[0] == "--t-max":
            t_max = int(arguments[1])
        else:
            against = arguments[1]
        arguments = arguments[2:]
    rows = []
    for argument in arguments:
        label, _, path = argument.partition("=")
        path, _, seeds = (path or label).partition("@")
        rows.append((label, summary(path, int(seeds) if seeds else None, t_max)))
    base = dict(rows).get(against) if against else None
    if against and base is None:
        sys.exit(f"--against {against}: no row has that label")
    extra = f" p Eq. 9 vs {against} | p objects vs {against} |" if base else ""
    print("| run | n | Eq. 9 | objects done | o* first | first object done (the two most often) |"
          + extra)
    print("|---|---|---|---|---|---|" + ("---|---|" if base else ""))
    for label, s in rows:
        cells = (f"| {label} | {s['n']} | {s['eq9'][0]:.3f} ± {s['eq9'][1]:.3f} | "
                 f"{s['objects'][0]:.2f} ± {s['objects'][1]:.2f} | {s['o_star_first']} / {s['n']} | {s['openers']} |")
        if base:
            cells += (f" {welch(s['scores'], base['scores']):.2g} |"
                      f" {welch(s['objects_done'], base['objects_done']):.2g} |")
        print(cells)


if __name__ == "__main__":
    main(sys.argv[1:])
