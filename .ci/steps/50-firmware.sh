#!/usr/bin/env bash
# Embedded proof: the Cortex-M4F firmware plans the embedded corpus under QEMU mps2-an386;
# its bits must equal the committed golden records and the host build's; no allocation (the
# allocator fails the run); panic sites only those allowlisted; README bounds table current.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never

need_apt=()
command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm)
for t in llvm-size llvm-objdump llvm-addr2line; do
  command -v "$t" >/dev/null || { need_apt+=(llvm); break; }
done
if ((${#need_apt[@]})); then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi
rustup target add thumbv7em-none-eabihf
host="$(rustc -vV | sed -n 's/^host: //p')"

echo "--- corpus crate: committed scenes.bin equals the generator, reader refuses bad bytes"
(cd firmware/corpus && CARGO_TARGET_DIR="$PWD/../target/host" cargo test --release --target "$host")

echo "--- firmware project: format and lints"
(cd firmware && cargo fmt -p budge-firmware -p budge-corpus -- --check && cargo clippy --release --all-targets -- -D warnings)

echo "--- firmware under QEMU against firmware/golden/records.txt"
scripts/firmware-run.sh

echo "--- host build against this firmware run"
BUDGE_FIRMWARE_LOG="$PWD/firmware/target/firmware.log" \
  cargo test --release -p budge-tests --test firmware_bits

echo "--- panic-site allowlist check (made-up firmwares: a new site at a listed line fails)"
python3 scripts/panic-sites-test.py

echo "--- panic-never"
allowed="$(grep -cvE '^\s*(#|$)' firmware/panic-allowlist.txt || true)"
if [[ "$allowed" == "0" ]]; then
  (cd firmware && CARGO_TARGET_DIR="$PWD/target/panic-never" cargo build --release --features panic-never)
  echo "panic-never image links: no panic branch on the planning path"
else
  echo "panic branches remain at $allowed allowlisted parry2d source lines (firmware/panic-allowlist.txt),"
  echo "so the panic-never image cannot link yet; scripts/bounds-table.sh fails on any other site"
fi

echo "--- README bounds table"
scripts/bounds-table.sh --check
