#!/usr/bin/env bash
# Bounded fuzzing of the targets (core planner over raw bytes, PLY, PCD, TIFF, scene JSON,
# ROS 2 bags)
# from the committed seeds in fuzz/seeds/<target>/. Any crash fails CI and leaves the input in
# fuzz/artifacts/<target>/. FUZZ_SECONDS (default 45) bounds each target's run.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never
seconds="${FUZZ_SECONDS:-45}"

# cargo-fuzz needs nightly (sanitizers); the repository pins stable for everything else.
if ! rustup toolchain list | grep -q '^nightly'; then
  rustup toolchain install nightly --profile minimal
fi
if ! command -v cargo-fuzz >/dev/null; then
  cargo install cargo-fuzz --locked
fi

cd fuzz
targets=(plan_bytes ply pcd tiff scene_json bag)
build="${CARGO_TARGET_DIR:-target}"
[[ $build == /* ]] || build="$PWD/$build"
# Overflow checks on: an arithmetic overflow in a parser is a finding too.
cargo +nightly fuzz build --debug-assertions
# plan_bytes is the package in core/, which depends on budge alone, built without comparison
# tracing (-sanitizer-coverage-trace-compares) in a target directory of its own: with it,
# 44 % of the time goes to the callbacks of the planner's integer compares (loop bounds,
# option tags: nothing the input bytes steer); without it the target runs 3 times as fast at
# the same coverage (measured in fuzz/README.md). Its own package keeps this second build
# to the core's few dependencies instead of the host's.
cargo +nightly fuzz build --fuzz-dir core --debug-assertions --no-trace-compares \
  --target-dir "$build/core" plan_bytes
host="$(rustc +nightly -vV | sed -n 's/^host: //p')"
summary=()
for t in "${targets[@]}"; do
  work="target/ci-corpus/$t"
  mkdir -p "$work" "artifacts/$t"
  log="target/ci-fuzz-$t.log"
  echo "--- fuzz $t for ${seconds}s"
  # The built libFuzzer binary directly: `cargo fuzz run` would re-check the build each time.
  binary="$build/$host/release/$t"
  [[ $t == plan_bytes ]] && binary="$build/core/$host/release/$t"
  if ! "$binary" "$work" "seeds/$t" -max_total_time="$seconds" -timeout=20 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="artifacts/$t/" >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "fuzz target $t failed; reproduce: cd fuzz && cargo +nightly fuzz run $t artifacts/$t/<file>" >&2
    exit 1
  fi
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)"
  cov="$(grep -oE 'cov: [0-9]+' "$log" | tail -n 1 || true)"
  summary+=("$t: ${runs:-?} executions, ${cov:-cov ?}, no crash")
done
printf '%s\n' "${summary[@]}"
