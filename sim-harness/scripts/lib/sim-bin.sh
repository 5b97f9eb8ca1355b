# Sourced by the long-run scripts: moves to the repository root and sets `$bin` to the
# budge-sim binary, built here unless BIN names one to use instead (e.g. a copy that a rebuild
# during a long run cannot replace).
cd "$(dirname "${BASH_SOURCE[0]}")/../../.."
if [ -z "${BIN:-}" ]; then
  cargo build --release -p budge-sim
fi
bin="${BIN:-${CARGO_TARGET_DIR:-target}/release/budge-sim}"
