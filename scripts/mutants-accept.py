#!/usr/bin/env python3
"""Judge a cargo-mutants run of the core against the equivalent mutants core/mutants.md lists.

A mutant that no test can catch because it changes only work done (a prune that skips less)
or nothing at all (`x / 1.0` for `x * 1.0`) is listed, with a one-line reason, in the
fenced block ```equivalent-mutants of core/mutants.md:

    core/src/clearance/sweep.rs: replace * with / in Difference::vertex
        at: (at(&self.p, i) + at(&self.q, j)) «*» sign
        why: sign is ±1, and x / ±1 is x * ±1 exactly

The first line is cargo-mutants' name of the mutant without its line and column; `at` is
the mutated source line, trimmed, with the mutated span in «» (a span over several lines:
its first line, « at its start and …» at the end). Keyed by text, not line number, an entry
survives edits elsewhere in the file and stops matching when its own line changes.

    mutants-accept.py check OUT_DIR    every missed mutant of the run (OUT_DIR/mutants.out)
                                       must be listed; exit 1 naming each one that is not
    mutants-accept.py stale LIST_JSON  every listed mutant must be one of today's
                                       (`cargo mutants --list --json`); exit 1 naming the
                                       entries whose line changed

Timeouts count as caught (the tests did not pass in the time allowed); unviable mutants do
not count. Standard library only: CI runs it with the system python3.
"""

import json
import re
import sys
from pathlib import Path

RECORD = Path("core/mutants.md")
FENCE = "```equivalent-mutants"


def accepted(record):
    """{(name, at): why} from the record's fenced block; exits on a malformed entry."""
    text = record.read_text(encoding="utf-8")
    start = text.find(FENCE)
    if start < 0:
        sys.exit(f"{record}: no {FENCE} block")
    body = text[start + len(FENCE) :].split("\n```", 1)[0]
    entries, name, at = {}, None, None
    for number, line in enumerate(body.splitlines(), start=text[:start].count("\n") + 2):
        where = f"{record}:{number}"
        stripped = line.strip()
        if not stripped:
            continue
        if not line.startswith(" "):
            if name is not None:
                sys.exit(f"{where}: entry {name!r} has no at/why lines")
            name = stripped
        elif stripped.startswith("at: ") and name is not None and at is None:
            at = stripped[len("at: ") :]
        elif stripped.startswith("why: ") and at is not None:
            why = stripped[len("why: ") :].strip()
            if not why:
                sys.exit(f"{where}: entry {name!r} gives no reason")
            if (name, at) in entries:
                sys.exit(f"{where}: entry {name!r} at {at!r} listed twice")
            entries[(name, at)] = why
            name, at = None, None
        else:
            sys.exit(f"{where}: expected a name, then 'at: ...', then 'why: ...': {line!r}")
    if name is not None:
        sys.exit(f"{record}: entry {name!r} is unfinished")
    return entries


def key(mutant, root):
    """(name without line and column, the mutated line with its span marked)."""
    name = re.sub(r"^([^:]+):\d+:\d+: ", r"\1: ", mutant["name"])
    span = mutant["span"]
    (line, col), (end_line, end_col) = (
        (span["start"]["line"], span["start"]["column"]),
        (span["end"]["line"], span["end"]["column"]),
    )
    lines = (root / mutant["file"]).read_text(encoding="utf-8").splitlines()
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    # Columns are 1-based characters; the end is one past the span.
    if end_line == line:
        marked = text[: col - 1] + "«" + text[col - 1 : end_col - 1] + "»" + text[end_col - 1 :]
    else:
        marked = text[: col - 1] + "«" + text[col - 1 :] + " …»"
    return name, marked.strip()


def show(name, at):
    return f"{name}\n    at: {at}"


def check(out_dir, root, entries):
    outcomes_path = out_dir / "mutants.out" / "outcomes.json"
    if not outcomes_path.exists():
        outcomes_path = out_dir / "outcomes.json"
    outcomes = json.loads(outcomes_path.read_text(encoding="utf-8"))["outcomes"]
    tally = {}
    real = []
    for outcome in outcomes:
        summary = outcome["summary"]
        tally[summary] = tally.get(summary, 0) + 1
        mutant = outcome["scenario"]
        if not isinstance(mutant, dict) or "Mutant" not in mutant:
            if summary not in ("Success",):
                real.append(f"baseline: {summary}")
            continue
        if summary != "MissedMutant":
            continue
        name, at = key(mutant["Mutant"], root)
        why = entries.get((name, at))
        if why is None:
            real.append(show(name, at))
        else:
            print(f"equivalent, accepted: {name}\n    why: {why}")
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(tally.items())))
    if real:
        print(f"\n{len(real)} missed mutant(s) not listed equivalent in {RECORD}:")
        for r in real:
            print(r)
        print(
            f"\nKill each with a test, or, if no test can tell it from the code, list it in"
            f" {RECORD}'s {FENCE} block with a one-line reason."
        )
        return 1
    return 0


def stale(list_json, root, entries):
    mutants = json.loads(list_json.read_text(encoding="utf-8"))
    today = {key(m, root) for m in mutants}
    gone = [k for k in entries if k not in today]
    print(f"{len(entries)} listed equivalent, {len(entries) - len(gone)} of them mutants of today's code")
    if gone:
        print(f"\n{len(gone)} listed mutant(s) no longer made (their line changed): re-run and re-judge them")
        for name, at in gone:
            print(show(name, at))
        return 1
    return 0


def main(argv):
    if len(argv) != 3 or argv[1] not in ("check", "stale"):
        sys.exit(__doc__)
    root = Path.cwd()
    entries = accepted(root / RECORD)
    path = Path(argv[2])
    return check(path, root, entries) if argv[1] == "check" else stale(path, root, entries)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
