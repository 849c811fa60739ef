#!/usr/bin/env python3
"""What a robot did step by step in `search` recordings: the share of steps it drove forward,
turned or stood still, read from the pose change between consecutive steps.

`search` records no actions, only poses (the `/gas` topic carries each step's pose), so a step
is classified by what the pose did: a turn if the yaw changed by more than 0.05 rad (a pivot
turns by about 0.26 rad per 0.5 s step), forward if the base moved more than 2 cm without that
(a forward step moves about 0.08 m), still if neither moved (Stop, or a parked robot), other
otherwise. "Turn back" is the share of turns that follow a turn the other way at once (the
robot dithering left and right). An analysis aid for docs/results.md, not part of the library
or of CI.

Needs the `mcap` package (`pip install mcap`). Usage:

    cargo run --release --example search -- --method sac --checkpoint DIR --preset sr-8x8-120 \\
        --episodes 100 --seed 1000 --lidar-columns 360 --cloud-every 0 --out out/act/DIR
    python3 scripts/action_mix.py out/act/*/search.mcap
"""

import json
import math
import sys

from mcap.reader import make_reader

TURN_RAD = 0.05
FORWARD_M = 0.02
STILL_M = 1e-4
STILL_RAD = 1e-3


def step_kinds(path):
    """Counts of forward / turn / still / other steps over every episode of one recording."""
    poses = {}
    with open(path, "rb") as f:
        for _, _, msg in make_reader(f).iter_messages(topics=["/gas"]):
            d = json.loads(msg.data)
            poses.setdefault(d["episode"], []).append((d["step"], d["pose"]))
    counts = {"forward": 0, "turn": 0, "still": 0, "other": 0, "turn_back": 0}
    for steps in poses.values():
        steps.sort(key=lambda s: s[0])
        last_turn = 0.0
        for (_, a), (_, b) in zip(steps, steps[1:]):
            moved = math.hypot(b["x"] - a["x"], b["y"] - a["y"])
            turned = (b["yaw"] - a["yaw"] + math.pi) % (2 * math.pi) - math.pi
            if moved < STILL_M and abs(turned) < STILL_RAD:
                counts["still"] += 1
            elif abs(turned) > TURN_RAD:
                counts["turn"] += 1
                if last_turn * turned < 0.0:
                    counts["turn_back"] += 1
            elif moved > FORWARD_M:
                counts["forward"] += 1
            else:
                counts["other"] += 1
            last_turn = turned if abs(turned) > TURN_RAD else 0.0
    return counts


def main(paths):
    if not paths:
        sys.exit("usage: action_mix.py RECORDING.mcap ...")
    print("| recording | steps | forward % | turn % | still % | other % | turn back % of turns |")
    print("|---|---|---|---|---|---|---|")
    for path in paths:
        counts = step_kinds(path)
        n = sum(counts[k] for k in ("forward", "turn", "still", "other"))
        if n == 0:
            print(f"| {path} | 0 | | | | | |")
            continue
        shares = " | ".join(f"{100 * counts[k] / n:.1f}" for k in ("forward", "turn", "still", "other"))
        back = 100 * counts["turn_back"] / max(counts["turn"], 1)
        print(f"| {path} | {n} | {shares} | {back:.1f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
