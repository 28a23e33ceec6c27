#!/usr/bin/env bash
# Runs the fuzz targets one after another at low priority, each for SECONDS (default
# 600), logging to fuzz/logs/<target>.log. Usage: fuzz/run_all.sh [SECONDS] [TARGETS...]
# Needs cargo-fuzz (`cargo +nightly install cargo-fuzz`). The crate requires Rust 1.100,
# newer than the installed nightly, so the pinned toolchain is used with
# RUSTC_BOOTSTRAP=1 (it enables the -Z sanitizer flags cargo-fuzz passes).
set -u
cd "$(dirname "$0")"
secs=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(obj off ply stl detect gz scene wire session)
mkdir -p logs
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t"
  RUSTC_BOOTSTRAP=1 nice -n 19 cargo +1.100.0 fuzz run -O -a "$t" "corpus/$t" "seeds/$t" -- \
    -max_total_time="$secs" -dict="dicts/$t.dict" -max_len=4096 > "logs/$t.log" 2>&1
  echo "exit $?" >> "logs/$t.log"
  grep -E "^Done|^#[0-9]+.*DONE|SUMMARY|panicked|exit " "logs/$t.log" | tail -3
  echo "$t: corpus $(ls "corpus/$t" | wc -l) files"
done
