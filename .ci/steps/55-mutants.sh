#!/usr/bin/env bash
# Mutation testing of the core's changed lines: every mutant cargo-mutants makes of the lines
# the tested commit changes under core/src (its diff against its first parent, or against
# MUTANTS_BASE) must be caught by `cargo test -p budge` alone, without the firmware's golden
# pin (core/mutants.md has the whole-crate record), or be one that core/mutants.md lists as
# equivalent with its reason (scripts/mutants-accept.py; a listed mutant whose line has
# changed fails too, to be judged again). Passes at once, installing nothing, when the
# commit changes nothing under core/src.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never
base="${MUTANTS_BASE:-HEAD~1}"

if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
  # A shallow clone holds only HEAD: fetch its parent.
  git fetch -q --deepen=1 2>/dev/null || true
fi
if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
  echo "no commit $base to diff against: nothing to mutate"
  exit 0
fi
mkdir -p target
diff=target/mutants-core.diff
git diff "$base" HEAD -- core/src >"$diff"
if [[ ! -s "$diff" ]]; then
  echo "no change under core/src since $base: nothing to mutate"
  exit 0
fi
echo "mutating the lines of $(git diff --stat "$base" HEAD -- core/src | tail -n 1)"

command -v cargo-mutants >/dev/null || cargo install cargo-mutants --locked --version '~27.1'
# In place: the release build the test step left in target/ is the baseline's, so only the
# mutated crate recompiles per mutant. unit-costs: budge::unit's steps are mutated too, and
# its tests run. Exit 2 (missed) and 3 (timed out: the tests did not pass in time, counted
# as caught) leave the missed ones to be judged against the record's equivalent list.
export PROPTEST_RNG_SEED=20261213
status=0
rm -rf target/mutants.out
cargo mutants --in-place --in-diff "$diff" -p budge --features unit-costs --profile release \
  --timeout 180 --output target || status=$?
case "$status" in
  0 | 2 | 3) ;;
  *) echo "cargo mutants failed (exit $status)"; exit "$status" ;;
esac
if [[ -f target/mutants.out/outcomes.json ]]; then
  python3 scripts/mutants-accept.py check target
else
  # The changed lines hold no mutant (tests only, say): cargo-mutants writes no outcomes.
  echo "cargo mutants found no mutant in the changed lines"
fi
cargo mutants --list --json -p budge >target/mutants-list.json
python3 scripts/mutants-accept.py stale target/mutants-list.json
