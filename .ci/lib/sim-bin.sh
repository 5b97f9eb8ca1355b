# Sourced by the budge-sim steps: moves to the repository root, makes a scratch folder `$out`
# removed on exit, and sets `$bin` to the budge-sim binary the release test step built (built
# here with the tests' features, so nothing rebuilds).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cargo test -q --release -p budge-sim --no-run
bin="${CARGO_TARGET_DIR:-target}/release/budge-sim"
