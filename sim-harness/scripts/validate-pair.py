#!/usr/bin/env python3
"""Heap-by-heap changes of one `budge-sim validate` run against another of the same settings.

usage: validate-pair.py BASE CANDIDATE [--out FILE]

BASE and CANDIDATE are run folders (a journal.jsonl, or shard folders s0/, s1/, ... each with
one). Pairs every (heap, policy) of the two and prints the totals (pushes, pushes that kept every
promise, stalled pushes, how many pairs plan the same push) and every pair whose outcome moved:
held -> broken, broken -> held, a push gained or lost, a different set of broken promises; each
line says whether the candidate planned the same push (the same target, start within 2 mm,
heading within 2 degrees, as the promise corpus' test judges it) and names its journal.
A paired run is the measure of a change: the same heaps before and after, not a corpus of
broken cases (which any perturbation mends in part).
"""
import argparse
import json
import math
import pathlib
import sys
from collections import Counter, defaultdict


def journals(d):
    d = pathlib.Path(d)
    found = sorted(d.glob("journal.jsonl")) + sorted(d.glob("s[0-9]*/journal.jsonl"))
    if not found:
        raise SystemExit(f"{d}: no journal.jsonl in it or in its shard folders")
    return found


def load(d):
    pushes, settings = {}, None
    for j in journals(d):
        lines = j.read_text().splitlines()
        head = json.loads(lines[0])
        if head.get("format") != "budge-sim-validate-journal":
            raise SystemExit(f"{j}: not a validate journal")
        settings = head["settings"]
        for text in lines[1:]:
            heap = json.loads(text)
            for p in heap["pushes"]:
                pushes[(heap["heap_index"], p["policy"])] = (heap["seed"], p, j)
    return settings, pushes


def outcome(p):
    v = p.get("verdicts")
    if not v:
        return "no push"
    broken = sorted(k for k, x in v.items() if x["verdict"] == "broken")
    return "broken " + "+".join(broken) if broken else "held"


def kind(outcome_text):
    return outcome_text.split(" ")[0] if outcome_text != "no push" else "no push"


def same_push(a, b):
    if a.get("start") is None or b.get("start") is None:
        return a.get("start") is None and b.get("start") is None
    if a.get("target_id") != b.get("target_id"):
        return False
    heading = [math.atan2(p["end"][1] - p["start"][1], p["end"][0] - p["start"][0]) for p in (a, b)]
    turn = abs((math.degrees(heading[0] - heading[1]) + 540) % 360 - 180)
    return math.dist(a["start"], b["start"]) <= 0.002 and turn <= 2.0


def stalled(p):
    return (p.get("executed") or {}).get("stalled_at") is not None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base")
    ap.add_argument("candidate")
    ap.add_argument("--out", type=pathlib.Path, help="also write the listing here")
    a = ap.parse_args()
    base_settings, base = load(a.base)
    cand_settings, cand = load(a.candidate)
    lines = [f"# {a.candidate} against {a.base}"]
    if base_settings != cand_settings:
        lines.append(f"# settings differ: {base_settings} / {cand_settings}")
    only = len(set(base) ^ set(cand))
    if only:
        lines.append(f"# {only} (heap, policy) pairs are in one run only (an unfinished run?)")
    keys = sorted(set(base) & set(cand))
    totals, moves, rows = Counter(), Counter(), defaultdict(list)
    for key in keys:
        (seed, before, _), (seed_after, after, journal) = base[key], cand[key]
        if seed != seed_after:
            raise SystemExit(f"heap {key[0]}: seed {seed} against {seed_after}: not the same heaps")
        was, now = outcome(before), outcome(after)
        for side, p, o in (("base", before, was), ("cand", after, now)):
            totals[f"pushes {side}"] += o != "no push"
            totals[f"kept {side}"] += o == "held"
            totals[f"stalled {side}"] += stalled(p)
        same = same_push(before, after)
        totals["same push"] += same
        if was == now:
            continue
        move = f"{kind(was)} -> {kind(now)}"
        moves[move] += 1
        rows[move].append(
            f"  heap {key[0]} seed {seed} {key[1]}: {was} -> {now} "
            f"({'same push' if same else 'another push'}"
            f"{', was stalled' if stalled(before) else ''}{', stalls' if stalled(after) else ''})"
            f"  {journal}")

    def rate(k, n):
        return f"{100 * k / n:.2f} %" if n else "-"

    lines.append(
        f"pushes {totals['pushes base']} -> {totals['pushes cand']}; kept every promise "
        f"{totals['kept base']} ({rate(totals['kept base'], totals['pushes base'])}) -> "
        f"{totals['kept cand']} ({rate(totals['kept cand'], totals['pushes cand'])}); stalled "
        f"{totals['stalled base']} -> {totals['stalled cand']}; of {len(keys)} (heap, policy) "
        f"pairs {totals['same push']} plan the same push (or none in both)")
    for move in sorted(moves):
        lines.append(f"## {move}: {moves[move]}")
        lines.extend(rows[move])
    text = "\n".join(lines) + "\n"
    if a.out:
        a.out.write_text(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
