#!/usr/bin/env python3
"""Adds every broken promise of `budge-sim validate` run folders to the regression corpus.

usage: promise-corpus.py --status documented|fixed [--limit N] RUN_DIR... [--out DIR]
       promise-corpus.py --refresh "WHAT FIXED THEM"

For each push of each run's journal.jsonl that broke a promise, copies the heap file from
RUN_DIR/broken/ into DIR (default sim-harness/tests/promises) and writes one
PERCEPTION.SEED.POLICY.PROMISE.case.json per broken promise with the measurement and the cause of its
kind (see core/README.md, "What the clearance checker promises, and what it cannot").
`cargo test -p budge-sim --test promises` replays them.

--refresh replays the corpus (that test, with BUDGE_PROMISES_FIXED_BY set) and moves every
documented case that now holds to `fixed`, its cause saying what fixed it; a fixed case that
breaks again still fails the test. Run it after a change meant to fix a cause.
"""
import argparse
import json
import os
import pathlib
import shutil
import subprocess

CAUSES = {
    ("truth", "first_contact_target"):
        "a neighbour is met before the target's contact part (its points at or above the push "
        "height) although its whole footprint lay beyond it: in the cases examined the contact "
        "part is convex and the fingers enter a notch of a concave target where the neighbour "
        "lies (core/README.md, concave targets)",
    ("truth", "target_travel"):
        "the checker promises the pusher's travel past contact; a target that does not give "
        "way (held by friction, not by a chain of footprints into a wall) stalls the 5 N "
        "pusher, mostly with its bottom face sunk into the target and the force turned up "
        "(the detail's stall force; sim-harness/VALIDATE.md), or it turns in place "
        "(core/README.md, target travel)",
    ("truth", "lowered_clear"):
        "a resting object rocks into the fingers' margin (core/README.md, lowered pusher)",
    ("truth", "wall_margin"): "the pusher reaches within collision_margin of a wall",
    ("scan", "first_contact_target"):
        "the scan's cluster misses a hidden or merged neighbour, or the target's footprint "
        "spans its heights (core/README.md, scan perception)",
    ("scan", "target_travel"):
        "a merged or partial cluster misplaces the target's contact; or a held target "
        "stalls the pusher (core/README.md, scan perception)",
    ("scan", "lowered_clear"):
        "an object hidden from the camera (under an overhang or another object) has no "
        "footprint where the pusher is lowered (core/README.md, scan perception)",
    ("scan", "wall_margin"): "the pusher reaches within collision_margin of a wall",
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="*", type=pathlib.Path)
    ap.add_argument("--status", choices=["documented", "fixed"])
    ap.add_argument("--refresh", metavar="WHAT_FIXED_THEM",
                    help="move the documented cases that now hold to fixed, saying why")
    ap.add_argument("--limit", type=int, default=0, help="at most N cases per run (0: all)")
    ap.add_argument("--out", type=pathlib.Path,
                    default=pathlib.Path(__file__).resolve().parent.parent / "tests/promises")
    a = ap.parse_args()
    if a.refresh is not None:
        if a.dirs or not a.refresh.strip():
            ap.error("--refresh takes the reason and no run folders")
        env = dict(os.environ, BUDGE_PROMISES_FIXED_BY=a.refresh.strip())
        cmd = ["cargo", "test", "--release", "-p", "budge-sim", "--test", "promises", "--",
               "--nocapture"]
        raise SystemExit(subprocess.call(cmd, env=env))
    if not a.dirs or a.status is None:
        ap.error("give --status and at least one run folder (or --refresh)")
    a.out.mkdir(parents=True, exist_ok=True)
    for d in a.dirs:
        lines = (d / "journal.jsonl").read_text().splitlines()
        perception = json.loads(lines[0])["settings"]["perception"]
        n = 0
        for text in lines[1:]:
            heap = json.loads(text)
            for push in heap["pushes"]:
                verdicts = push.get("verdicts") or {}
                for promise, v in verdicts.items():
                    if v["verdict"] != "broken" or (a.limit and n >= a.limit):
                        continue
                    seed = heap["seed"]
                    name = f"heap-{seed}.heap.json"
                    shutil.copyfile(d / "broken" / name, a.out / name)
                    case = {
                        "heap": name,
                        "policy": push["policy"],
                        "perception": perception,
                        "promise": promise,
                        "status": a.status,
                        "found": v["detail"],
                        "cause": CAUSES[(perception, promise)],
                    }
                    path = a.out / f"{perception}.{seed}.{push['policy']}.{promise}.case.json"
                    path.write_text(json.dumps(case, indent=2) + "\n")
                    n += 1
        print(f"{d}: {n} cases")


if __name__ == "__main__":
    main()
