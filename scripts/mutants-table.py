#!/usr/bin/env python3
"""The crate-wide mutation record of the core: every run's outcome per mutant, and its table.

core/mutants-outcomes.tsv holds one row per mutant cargo-mutants has run on core/src: the
file, its line and column then, the mutant's name without them, the mutated line with its
span in «» (as scripts/mutants-accept.py keys it), the outcome and the commit it was run on.
Keyed by text, a row survives edits to other lines and stops matching when its own changes.

    mutants-table.py merge OUT_DIR COMMIT  add a run's outcomes (OUT_DIR/mutants.out), each
                                           replacing the row of the same mutant
    mutants-table.py table LIST_JSON       today's mutants (`cargo mutants --list --json -p
                                           budge --features unit-costs`) per file: caught,
                                           timeout, missed (listed equivalent or not),
                                           unviable, not run, the commits run on, and the
                                           share of viable mutants caught (timeouts count)

`table` exits 1 when a missed mutant is not listed equivalent in core/mutants.md. Standard
library only.
"""

import importlib.util
import json
import re
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

RECORD = Path("core/mutants-outcomes.tsv")
HEADER = "file\tline:col\tmutant\tat\toutcome\tcommit"
OUTCOMES = {
    "CaughtMutant": "caught",
    "MissedMutant": "missed",
    "Unviable": "unviable",
    "Timeout": "timeout",
}

_spec = importlib.util.spec_from_file_location(
    "mutants_accept", Path(__file__).with_name("mutants-accept.py")
)
accept = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(accept)


def read_record(root):
    path = root / RECORD
    rows = []
    if path.exists():
        lines = path.read_text(encoding="utf-8").splitlines()
        if not lines or lines[0] != HEADER:
            sys.exit(f"{RECORD}: first line must be {HEADER!r}")
        for number, line in enumerate(lines[1:], start=2):
            cols = line.split("\t")
            if len(cols) != 6 or cols[4] not in OUTCOMES.values():
                sys.exit(f"{RECORD}:{number}: malformed row {line!r}")
            rows.append(cols)
    return rows


def write_record(root, rows):
    def order(row):
        line, col = row[1].split(":")
        return (row[0], int(line), int(col), row[2])

    text = "\n".join([HEADER] + ["\t".join(r) for r in sorted(rows, key=order)]) + "\n"
    (root / RECORD).write_text(text, encoding="utf-8")


def source_at(commit):
    """A `key` function reading core/src as of `commit` (a run in place mutates the tree)."""
    cache = {}

    def key(mutant):
        file = mutant["file"]
        if file not in cache:
            cache[file] = subprocess.run(
                ["git", "show", f"{commit}:{file}"], check=True, capture_output=True, text=True
            ).stdout.splitlines()
        lines = cache[file]
        span = mutant["span"]
        (line, col), (end_line, end_col) = (
            (span["start"]["line"], span["start"]["column"]),
            (span["end"]["line"], span["end"]["column"]),
        )
        text = lines[line - 1] if 0 < line <= len(lines) else ""
        if end_line == line:
            marked = text[: col - 1] + "«" + text[col - 1 : end_col - 1] + "»" + text[end_col - 1 :]
        else:
            marked = text[: col - 1] + "«" + text[col - 1 :] + " …»"
        name = re.sub(r"^([^:]+):\d+:\d+: ", r"\1: ", mutant["name"])
        return name, marked.strip()

    return key


def located(mutant):
    start = mutant["span"]["start"]
    return f"{start['line']}:{start['column']}"


def merge(out_dir, commit, root):
    path = out_dir / "mutants.out" / "outcomes.json"
    if not path.exists():
        path = out_dir / "outcomes.json"
    outcomes = json.loads(path.read_text(encoding="utf-8"))["outcomes"]
    new = {}
    key = source_at(commit)
    for outcome in outcomes:
        scenario = outcome["scenario"]
        if not isinstance(scenario, dict) or "Mutant" not in scenario:
            continue
        summary = outcome["summary"]
        if summary not in OUTCOMES:
            sys.exit(f"{path}: outcome {summary!r} of {scenario['Mutant']['name']}")
        mutant = scenario["Mutant"]
        name, at = key(mutant)
        row = [mutant["file"], located(mutant), name.split(": ", 1)[1], at, OUTCOMES[summary], commit]
        new[(row[0], row[1], row[2])] = row
    rows = [r for r in read_record(root) if (r[0], r[1], r[2]) not in new]
    # A row of the same mutant at another place is replaced too (its line moved).
    moved = {(r[0], r[2], r[3]) for r in new.values()}
    rows = [r for r in rows if (r[0], r[2], r[3]) not in moved]
    write_record(root, rows + list(new.values()))
    print(f"{len(new)} outcomes of {path} merged into {RECORD} as run on {commit}")
    return 0


def table(list_json, root):
    key = source_at("HEAD")
    entries = accept.accepted(root / accept.RECORD)
    recorded = defaultdict(list)
    for row in read_record(root):
        recorded[(row[0], row[2], row[3])].append(row)
    today = json.loads(list_json.read_text(encoding="utf-8"))
    per_file = defaultdict(Counter)
    commits = defaultdict(Counter)
    unlisted = []
    for mutant in today:
        name, at = key(mutant)
        file = mutant["file"]
        rows = recorded.get((file, name.split(": ", 1)[1], at))
        if not rows:
            per_file[file]["not run"] += 1
            continue
        row = rows.pop(0) if len(rows) > 1 else rows[0]
        outcome = row[4]
        commits[file][row[5]] += 1
        if outcome == "missed":
            if (name, at) in entries:
                outcome = "equivalent"
            else:
                unlisted.append(f"{file}:{located(mutant)}: {name.split(': ', 1)[1]}\n    at: {at}")
        per_file[file][outcome] += 1

    print("| file | mutants | caught | timeout | missed | of them equivalent | unviable | not run | run on | viable caught |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    total = Counter()
    for file in sorted(per_file):
        c = per_file[file]
        total.update(c)
        print(row_text(f"`{file.removeprefix('core/src/')}`", c, commits[file]))
    print(row_text("**crate**", total, Counter(), bold=True))
    if unlisted:
        print(f"\n{len(unlisted)} missed mutant(s) not listed equivalent in {accept.RECORD}:")
        print("\n".join(unlisted))
        return 1
    return 0


def row_text(label, c, commits, bold=False):
    missed = c["missed"] + c["equivalent"]
    viable = c["caught"] + c["timeout"] + missed
    caught = c["caught"] + c["timeout"]
    score = f"{caught}/{viable} = {100 * caught / viable:.1f} %" if viable else "-"
    if bold:
        score = f"**{score}**"
    run_on = ", ".join(f"`{k}`" for k, _ in commits.most_common())
    mutants = sum(c.values())
    return (
        f"| {label} | {mutants} | {c['caught']} | {c['timeout']} | {missed} | {c['equivalent']}"
        f" | {c['unviable']} | {c['not run']} | {run_on} | {score} |"
    )


def main(argv):
    root = Path.cwd()
    if len(argv) == 4 and argv[1] == "merge":
        return merge(Path(argv[2]), argv[3], root)
    if len(argv) == 3 and argv[1] == "table":
        return table(Path(argv[2]), root)
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
