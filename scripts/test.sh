#!/usr/bin/env bash
# Runs every test of Cactus: the native workspace tests (solver, mesh IO, picking, CLI,
# lavapipe rendering and egui_kittest snapshots), then the web build and the browser tests
# under WebGPU and WebGL2 in headless Chromium, and the solver built for wasm32-wasip1
# against the native one under Node. Installs what it needs first.
#
# The tests that read the real-mesh corpus (the "corpus suite") find it in CACTUS_MESHES
# (relative to the repository root; by default ../shared/meshes beside it). Without it
# they are skipped, each with a line "corpus: skipped ...", and everything else still
# runs; the summary says how many corpus tests ran, or why none did.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh test
# From here on, run every stage even if one fails, and sum up at the end.
set +e

MESHES="${CACTUS_MESHES:-../shared/meshes}"
case "$MESHES" in /*) ;; *) MESHES="$ROOT/$MESHES" ;; esac
MESHES="$(realpath -m "$MESHES")"
export CACTUS_MESHES="$MESHES"

LOG_DIR="$ROOT/target/test-logs"
mkdir -p "$LOG_DIR"
started=$(date +%s)
stage() { echo; echo "==== $1 ($(( $(date +%s) - started )) s)"; }

stage "native tests: cargo test --workspace"
cargo test --workspace --no-fail-fast 2>&1 | tee "$LOG_DIR/cargo-test.log"
cargo_rc=${PIPESTATUS[0]}
stage "native tests: the solver's parallel feature (results independent of the thread count)"
cargo test -p cactus-arap --features parallel --test parallel 2>&1 | tee -a "$LOG_DIR/cargo-test.log"
[ "${PIPESTATUS[0]}" = 0 ] || cargo_rc=1

stage "web build: cargo xtask build-web"
cargo xtask build-web 2>&1 | tee "$LOG_DIR/build-web.log"
build_rc=${PIPESTATUS[0]}

stage "solver as wasm32-wasip1 (for web/tests/solver-wasm.test.mjs)"
cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1 2>&1 | tee "$LOG_DIR/build-wasi.log"
wasi_rc=${PIPESTATUS[0]}

web_rc=1
if [ "$build_rc" = 0 ]; then
  stage "browser tests: WebGPU and WebGL2 in headless Chromium; the solver under Node and Chromium"
  (cd web && timeout 1200 npm test) 2>&1 | tee "$LOG_DIR/browser-test.log"
  web_rc=${PIPESTATUS[0]}
else
  # The editor's tests need the web build; the solver's wasm32 test does not.
  stage "the solver as wasm32 under Node and Chromium (the web build failed)"
  (cd web && timeout 600 node --test tests/solver-wasm.test.mjs) 2>&1 | tee "$LOG_DIR/browser-test.log"
  web_rc=${PIPESTATUS[0]}
fi

passed=$(grep -ho 'test result: [a-zA-Z]*\. [0-9]* passed' "$LOG_DIR/cargo-test.log" | awk '{s+=$4} END {print s+0}')
failed=$(grep -ho '[0-9]* failed;' "$LOG_DIR/cargo-test.log" | awk '{s+=$1} END {print s+0}')
web_passed=$(sed -n 's/^# pass \([0-9]*\)/\1/p' "$LOG_DIR/browser-test.log" 2>/dev/null | tail -1)
web_failed=$(sed -n 's/^# fail \([0-9]*\)/\1/p' "$LOG_DIR/browser-test.log" 2>/dev/null | tail -1)
passed=$(( passed + ${web_passed:-0} ))
failed=$(( failed + ${web_failed:-0} ))
[ "$build_rc" = 0 ] || failed=$(( failed + 1 ))
[ "$wasi_rc" = 0 ] || failed=$(( failed + 1 ))
[ "$web_rc" = 0 ] || [ "${web_failed:-0}" != 0 ] || failed=$(( failed + 1 ))
# A crate that does not compile runs none of its tests: count each one as a failure.
uncompiled=$(grep -c '^error: could not compile' "$LOG_DIR/cargo-test.log")
failed=$(( failed + uncompiled ))
[ "$cargo_rc" = 0 ] || [ "$failed" != 0 ] || failed=$(( failed + 1 ))

# Each corpus test printed "corpus: running TEST on DIR" or "corpus: skipped TEST: why".
corpus_count() { cat "$LOG_DIR/cargo-test.log" "$LOG_DIR/browser-test.log" 2>/dev/null | grep -o "corpus: $1 " | wc -l; }
corpus_ran=$(corpus_count running)
corpus_skipped=$(corpus_count skipped)

stage "done"
if [ -d "$MESHES" ]; then
  corpus_line="corpus: $corpus_ran tests ran from $MESHES"
  [ "$corpus_skipped" = 0 ] || corpus_line="$corpus_line ($corpus_skipped skipped)"
else
  corpus_line="corpus: skipped, $MESHES not found ($corpus_skipped tests skipped; set CACTUS_MESHES to the real-mesh corpus to run them)"
fi
echo "$corpus_line"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
